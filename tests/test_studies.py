"""The studies (studies/*.ipynb) executed with papermill at quick size, and their support code.

Each notebook runs once per test session (module-scoped fixtures) through build_tools/run_studies.py
(``--quick --no-html``) with *every* parameter its parameters cell declares passed explicitly as
``-p name=value`` (its default, or a cheaper value where noted), so each declared parameter is shown to
pass through run_studies.py and papermill into the notebook; the tests
assert on the results JSON what the study establishes in our model (trends, optima, the paper's
findings the model reproduces -- and, where it disagrees with the paper, what the model computes,
see docs/studies.md).  Bad parameters must stop a notebook at its validation cell with a clear
message.  The sweep runner must give the same numbers on a Dask LocalCluster as in-process.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

papermill = pytest.importorskip("papermill")

from autorotation.studies import parameters as prm  # noqa: E402
from autorotation.studies import execution as exe  # noqa: E402
from autorotation.studies import analyses as ana  # noqa: E402
from autorotation.studies.results import write_results  # noqa: E402
from autorotation.studies import report as rp  # noqa: E402
from autorotation.simulation.descent import Design, Scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"
NOTEBOOKS = ("verification", "radius_sweep", "blades_sweep", "theta_sweep", "ga_optimisation", "flare",
             "optimal_flare", "inflow_validation", "recovery_trade", "wind_drift", "stability")
PAPER_THETAS = [-10, -5, -4, -3, -2.9, -2.8, -2]

import importlib.util  # noqa: E402

_spec = importlib.util.spec_from_file_location("run_studies", ROOT / "build_tools" / "run_studies.py")
run_studies = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(run_studies)
_spec = importlib.util.spec_from_file_location("render_studies_docs", ROOT / "build_tools" / "render_studies_docs.py")
render_docs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(render_docs)


def execute(name, tmp_dir, **parameters):
    """Run studies/<name>.ipynb in ``tmp_dir`` (its CWD); returns the results JSON document."""
    tmp_dir = Path(tmp_dir)
    results = tmp_dir / f"{name}_results.json"
    params = dict(quick=True, results_json=str(results))
    params.update(parameters)
    papermill.execute_notebook(str(STUDIES / f"{name}.ipynb"), str(tmp_dir / f"{name}_out.ipynb"),
                               parameters=params, kernel_name="python3", cwd=str(tmp_dir),
                               progress_bar=False, log_output=False,
                               extra_arguments=run_studies.KERNEL_ARGUMENTS)
    doc = json.loads(results.read_text())
    doc["run_dir"] = str(tmp_dir)   # the run's folder (its results_json is relative to it)
    return doc


def run_through_run_studies(name, tmp_dir, **overrides):
    """Run one notebook with ``run_studies.py --quick`` passing every declared parameter (except
    quick and results_json, which the runner sets) as ``-p name=value``; returns the results JSON."""
    declared = rp.parameter_cell(STUDIES / f"{name}.ipynb")
    args = ["--quick", "--no-html", "--only", name, "--out", str(tmp_dir)]
    for k, p in declared.items():
        if k in ("quick", "results_json"):
            continue
        args += ["-p", f"{k}={overrides.get(k, p['default'])!r}"]
    assert run_studies.main(args) == 0, (Path(tmp_dir) / "summary.json").read_text()
    summary = json.loads((Path(tmp_dir) / "summary.json").read_text())
    assert summary[0]["status"] == "ok" and summary[0]["not_declared"] == []
    doc = json.loads((Path(tmp_dir) / f"{name}_results.json").read_text())
    for k in declared:  # every declared parameter arrived (the effective values are recorded)
        assert k in doc["parameters"], k
    assert doc["parameters"]["results_json"] == f"{name}_results.json"   # relative: no machine path recorded
    doc["run_dir"] = str(tmp_dir)
    return doc


def _fixture(name, **overrides):
    @pytest.fixture(scope="module")
    def run(tmp_path_factory):
        return run_through_run_studies(name, tmp_path_factory.mktemp(name), **overrides)
    return run


verification = _fixture("verification")
radius = _fixture("radius_sweep")
blades = _fixture("blades_sweep")
theta = _fixture("theta_sweep")
ga = _fixture("ga_optimisation", popsize=2)   # 8 per generation (not the quick 16): popsize passes
flare = _fixture("flare")
optimal_flare = _fixture("optimal_flare")
stability = _fixture("stability")


def cosimulation_expected():
    """True where the FMU co-simulation must run: the committed FMUs (fmus/, in git) carry binaries for
    this platform (linux64, darwin64, win64 on x86_64).  There a study whose co-simulation is "not
    available" is a failure, not a skip."""
    import platform
    import zipfile

    from autorotation.fmi.master import COMPONENTS

    plat = {"Linux": "linux64", "Darwin": "darwin64", "Windows": "win64"}.get(platform.system())
    if plat is None or platform.machine().lower() not in ("x86_64", "amd64"):
        return False
    fmus = [ROOT / "fmus" / f"{c}.fmu" for c in COMPONENTS]
    return all(f.exists() and any(n.startswith(f"binaries/{plat}/") for n in zipfile.ZipFile(f).namelist()) for f in fmus)


def verdicts(doc):
    return {v["id"]: v for v in doc["results"]["report"]["verdicts"]}


def agrees(doc, vid):
    return verdicts(doc)[vid]["verdict"] == "agree"


# --------------------------------------------------------------------------------------------
# notebook hygiene
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_is_committed_clean_with_parameters_cell(name):
    nb = json.loads((STUDIES / f"{name}.ipynb").read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert "parameters" in code[0].get("metadata", {}).get("tags", []), "first code cell must be tagged"
    src = "".join(code[0]["source"])
    assert "quick = False" in src and "results_json = " in src
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in code), \
        "commit notebooks without outputs"


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_papermill_sees_every_declared_parameter(name):
    path = STUDIES / f"{name}.ipynb"
    assert set(rp.papermill_parameters(path)) == set(rp.parameter_cell(path))
    assert rp.check_parameter_cell(path)


def test_parameter_comments_are_read_whole():
    """A parameter's comment that goes on over indented comment lines is its whole meaning in
    docs/studies.md (theta_sweep's ``quick`` stopped mid-sentence), and none stops inside brackets."""
    quick = rp.parameter_cell(STUDIES / "theta_sweep.ipynb")["quick"]["comment"]
    assert quick.endswith("its ~8 s are the kernel and worker start-up)"), quick
    for name in NOTEBOOKS:
        for param, p in rp.parameter_cell(STUDIES / f"{name}.ipynb").items():
            assert p["comment"].count("(") == p["comment"].count(")"), (name, param, p["comment"])


def test_unparsable_parameter_line_is_an_error(tmp_path):
    nb = json.loads((STUDIES / "ga_optimisation.ipynb").read_text())
    src = "".join(nb["cells"][1]["source"]).replace("# population: 4 x popsize", "# population = 4 x popsize")
    nb["cells"][1]["source"] = src.splitlines(keepends=True)
    p = tmp_path / "bad.ipynb"
    p.write_text(json.dumps(nb))
    with pytest.raises(ValueError, match=r"cannot pass the parameter\(s\) \['popsize'\]"):
        rp.check_parameter_cell(p)


def test_run_studies_rejects_a_parameter_no_study_declares(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        run_studies.main(["--quick", "--only", "flare", "--out", str(tmp_path), "-p", "popsise=8"])
    assert exc.value.code == 2
    assert "['popsise'] declared by none" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # nothing ran


# --------------------------------------------------------------------------------------------
# the report: verdicts on the paper's claims, and docs/studies.md generated from full-size results
# --------------------------------------------------------------------------------------------
def test_docs_match_the_committed_results():
    old = render_docs.DOC.read_text()
    assert render_docs.render(old, render_docs.blocks(render_docs.load())) == old, \
        "docs/studies.md is stale: run build_tools/render_studies_docs.py"


def _strings(obj, where=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _strings(v, f"{where}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _strings(v, f"{where}[{i}]")
    elif isinstance(obj, str):
        yield where, obj


def test_committed_results_hold_no_absolute_machine_paths():
    """No value of docs/results/*.json is an absolute path (a worktree, /tmp, a home folder) or names
    one: the results record repo-relative paths only (render_studies_docs.portable_parameters)."""
    import re

    machine = re.compile(r"(^|[\s'\"(=])(/(work|tmp|home|root|Users|var|mnt)/|[A-Za-z]:\\|~/)")
    files = sorted(render_docs.RESULTS.glob("*.json"))
    assert len(files) >= len(NOTEBOOKS)
    bad = [(f.name, w, v) for f in files for w, v in _strings(json.loads(f.read_text()))
           if Path(v).is_absolute() or machine.search(v)]
    assert bad == []
    assert render_docs.portable_parameters({"results_json": "/tmp/x/y_results.json", "n": 3,
                                            "out": str(ROOT / "reports" / "a.json")}) == \
        {"results_json": "y_results.json", "n": 3, "out": "reports/a.json"}


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_committed_results_are_full_size_default_runs(name):
    doc = json.loads((render_docs.RESULTS / f"{name}.json").read_text())
    declared = rp.parameter_cell(STUDIES / f"{name}.ipynb")
    for k, p in declared.items():
        if k == "results_json":
            continue
        got, want = doc["parameters"][k], p["default"]
        if isinstance(want, (list, tuple)) and isinstance(got, list) and all(isinstance(x, str) for x in want):
            assert got == list(want), (k, got, want)   # choices (polars, models): in order
        elif isinstance(want, (list, tuple)) and isinstance(got, list):
            assert sorted(map(float, got)) == sorted(map(float, want)), (k, got, want)
        else:
            assert got == want or (isinstance(want, (int, float)) and not isinstance(want, bool)
                                   and math.isclose(float(got), float(want))), (k, got, want)
    assert doc["parameters"]["quick"] is False


def test_committed_verdicts_are_the_notebooks_current_ones(verification, radius, blades, theta, ga, flare):
    for doc in (verification, radius, blades, theta, ga, flare):
        committed = json.loads((render_docs.RESULTS / f"{doc['study']}.json").read_text())
        assert set(verdicts(doc)) == {v["id"] for v in committed["report"]["verdicts"]}, doc["study"]
        for v in verdicts(doc).values():
            assert v["verdict"] in ("agree", "disagree") and (v["verdict"] == "agree" or v["reason"])
            assert v["kind"] in rp.RULES and v["source"] in rp.SOURCES and v["tolerance"].strip(), v["id"]


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_committed_verdicts_state_their_rule_and_tolerance(name):
    """Every verdict of docs/results/*.json names its rule (one per kind of claim) and its tolerance,
    and the docs' tables print them; ref. [11]'s values and our targets are not the paper's claims."""
    rep_ = json.loads((render_docs.RESULTS / f"{name}.json").read_text())["report"]
    for v in rep_["verdicts"]:
        assert v["kind"] in rp.RULES and v["source"] in rp.SOURCES and v["tolerance"].strip(), v["id"]
        assert (v["source"] == "textbook") == ("ref. [11]" in v["section"]), v["id"]
        assert (v["source"] == "target") == v["section"].startswith("issue") or "issue 18" in v["claim"], v["id"]
    table = rp.render_verdicts(rep_)
    assert all(f"| {rp._cell(v['tolerance'])} |" in table for v in rep_["verdicts"])
    t = rp.tally(rep_["verdicts"])
    assert t["n_verdicts"] == sum(v["source"] == "paper" for v in rep_["verdicts"])


# --------------------------------------------------------------------------------------------
# verification (paper 2.2.2-2.2.3)
# --------------------------------------------------------------------------------------------
def test_verification_two_peaks_and_stall_states(verification):
    r = verification["results"]
    d = r["descent"]
    assert d["two_a_v_peaks"] and d["two_a_ang_peaks"]
    assert d["second_a_v_peak"]["t_s"] > d["first_a_v_peak"]["t_s"] + 30
    # paper: 100 % stalled between the peaks, partially at max a_v, ~30 % (model 15 %) at the end
    sa = r["spanwise_alpha"]
    assert sa["between the peaks"]["stalled_fraction"] > 0.99
    assert 0.2 < sa["at max a_v"]["stalled_fraction"] < 0.9
    assert sa["end (touchdown)"]["stalled_fraction"] < 0.35
    # CdR rises steeply below lambda ~0.35 (paper: partially stalled for lambda < 0.5)
    assert r["cdr_lambda"]["lambda_at_a_v_rise"] < 0.5
    assert r["cdr_lambda"]["cdr_max"] > r["cdr_lambda"]["cdr_final"] > 0.5
    # fig. 7 by the sign and origin of dQ: stall (axis to D), driving (D to B, dQ > 0), driven (B to tip)
    reg = r["regions_end"]
    assert reg["root_cutout_fraction_of_R"] < reg["D_r_over_R"] < reg["B_r_over_R"] < 1.0
    assert abs(reg["driven_fraction_of_R"] - 0.30) < 0.075          # the paper's ~30 % at the tip
    assert reg["driving_torque_Nm"] > 0 > reg["driven_torque_Nm"]
    # autorotation: driving and driven torques balance; the stalled root carries ~no torque
    assert abs(reg["driving_torque_Nm"] + reg["driven_torque_Nm"] + reg["stall_torque_Nm"]) < 0.05 * reg["driving_torque_Nm"]
    assert abs(reg["stall_torque_Nm"]) < 0.05 * reg["driving_torque_Nm"]
    assert reg["stall_alpha_stalled_share"] == 1.0
    # T follows a_v, Q follows a_ang (Q = I a_ang)
    tq = r["thrust_torque"]
    assert tq["corr_torque_a_ang"] > 0.999 and tq["corr_thrust_a_v"] > 0.9
    assert abs(tq["max_thrust_t_s"] - d["second_a_v_peak"]["t_s"]) < 5
    v = verdicts(verification)
    assert agrees(verification, "two-peaks") and agrees(verification, "alpha-between-peaks")
    assert agrees(verification, "fig7-driven-30") and not agrees(verification, "fig7-stall-25-decelerates")
    # ref. [11]'s textbook values are labelled as such, not as the paper's results; alpha-end names its design
    for vid in ("fig7-driven-30", "fig7-driving-25-70", "fig7-stall-25-decelerates"):
        assert "ref. [11]" in v[vid]["section"] and "not a result of the paper" in v[vid]["claim"]
    assert "R 1.9213 m" in v["alpha-end"]["claim"] and "unstated" in v["alpha-end"]["claim"]
    assert set(v) >= {"dx-0.1", "dt-0.1", "dt-0.01-mandatory", "T-Q-second-peak", "cdr-rise-lambda-0.5", "alpha-end"}
    assert "T-Q-follow" not in v   # an identity of the equations of motion (Q = I a_ang), not a claim to judge


def test_verification_mesh_study_converges(verification):
    m = verification["results"]["mesh"]
    by_n = {x["n_sections"]: x for x in m["n_sections"]}
    assert by_n[max(by_n)]["rel_error_vs_finest"] == 0
    fine = [x for x in m["n_sections"] if x["n_sections"] >= 15]
    assert all(x["rel_error_vs_finest"] < 2e-3 for x in fine)
    assert by_n[min(by_n)]["rel_error_vs_finest"] > 0.1  # 5 sections are too coarse: stays stalled
    tight = [x for x in m["rtol"] if x["rtol"] <= 1e-4]
    assert all(x["rel_error_vs_tightest"] < 1e-4 for x in tight)
    evals = [x["n_rhs_evaluations"] for x in sorted(m["rtol"], key=lambda x: x["rtol"])]
    assert evals == sorted(evals, reverse=True)
    assert all(x["rel_diff_vs_adaptive"] < 1e-3 for x in m["fixed_step"])
    # the paper's "dt <= 0.01 s is mandatory with v_i": both inflow models converge at dt = 0.1 s here
    assert m["fixed_step_momentum"] and all(x["rel_diff_vs_adaptive"] < 1e-3 for x in m["fixed_step_momentum"])
    # what the time step changes is the sampled acceleration peaks, not the terminal speed: they converge
    # as dt shrinks, and at dt = 0.1 s they are beyond the 1 % tolerance of the dt verdicts
    worst = {x["dt_s"]: x["peak_rel_diff_vs_adaptive"]["worst"] for x in m["fixed_step"]}
    assert [worst[d] for d in sorted(worst, reverse=True)] == sorted(worst.values(), reverse=True)
    assert worst[max(worst)] > m["tolerances"]["fixed_step_peaks_rel"] > worst[min(worst)]
    assert not agrees(verification, "dt-0.1")
    # the coarsest mesh never transitions: no second peak is reported for it
    coarse = by_n[min(by_n)]
    assert coarse["n_a_v_peaks"] == 1
    # the transition time (second a_v peak, 2 ms grid) converges from above, more slowly than the touchdown speed:
    # dx-0.1 is judged on both, and the transition time is not converged at dx ~ 0.1 m
    tr = [x["transition_time_s"] for x in m["n_sections"] if x["transition_time_s"] is not None]
    assert len(tr) >= 3 and tr == sorted(tr, reverse=True)
    o = m["transition_order"]
    assert o["monotone"] and 0 < o["p"] < 8 and abs(o["extrapolated"] - tr[-1]) < 0.05 * tr[-1]
    v = verdicts(verification)["dx-0.1"]
    assert "transition" in v["claim"] and v["verdict"] == "disagree" and "transition time is not" in v["reason"]
    assert m["tolerances"] == dict(touchdown_speed_rel=2e-3, transition_time_rel=1e-2, fixed_step_peaks_rel=1e-2)


def test_verification_inflow_and_cosimulation(verification):
    r = verification["results"]
    assert r["inflow"]["touchdown_speed_rel_diff"] < 0.01
    cs = r["cosimulation"]
    if cosimulation_expected():   # the committed FMUs run here: "not available" is a failure
        assert cs["available"], cs["reason"]
    if cs["available"]:
        assert abs(cs["touchdown_speed_diff_m_s"]) < 0.05
        assert abs(cs["touchdown_time_diff_s"]) < 2.0
    else:
        assert cs["reason"]


# --------------------------------------------------------------------------------------------
# parametric studies
# --------------------------------------------------------------------------------------------
def test_radius_sweep_findings(radius):
    f = radius["results"]["findings"]
    assert f["R0p4_positive_first_peak"] is False          # paper: R = 0.4 m cannot decelerate
    assert f["R0p4_speed_over_max_other"] > 2.0
    # paper: R = 3 m worse than R = 2 m (mass); ours lands slower too, but by less than the ordering rule's 1 %
    assert 0 < f["R3_minus_R2_m_s"] < 0.01 * 8.5 and f["R3_worse_than_R2"] is False
    assert not agrees(radius, "R3-worse-than-R2")
    assert f["R3_both_peaks_lower_than_R2"] is True
    assert f["speed_decreases_with_R"] and f["second_peak_later_with_R"]
    assert f["second_peak_decreases_with_R"] and f["max_a_ang_decreases_with_R"]
    assert f["omega_touchdown_decreases_with_R"]
    assert f["best_R_m"] == 2.0
    assert agrees(radius, "R3-peaks-lower-T-higher") and agrees(radius, "curves-converge-R")
    assert not agrees(radius, "first-peak-higher-R")   # R = 0.8 m: the first peak comes late, above R = 1 m's


def test_blades_sweep_findings(blades):
    r = blades["results"]
    # model, at the GA pitch: N_b = 4 best, N_b = 5 stays fully stalled (paper: N_b = 5 best)
    assert r["best_nb_main"] == 4
    rows = {(x["theta_deg"], x["nb"]): x for x in r["rows"]}
    assert rows[(-2.8123, 5)]["stays_fully_stalled"]
    # at theta = -3 deg the stall boundary is out of the way and N_b = 5 is best, as in the paper
    assert r["best_by_theta"]["-3"]["nb"] == 5
    speeds = [rows[(-3.0, n)]["touchdown_speed_m_s"] for n in (2, 3, 4, 5)]
    assert speeds == sorted(speeds, reverse=True)
    # fig. 9: CdR grows with sigma, nearly in proportion
    ratio = [rows[(-3.0, n)]["cdr_max_over_sigma"] for n in (2, 3, 4, 5)]
    assert max(ratio) / min(ratio) < 1.1
    assert r["trends_unstalled_main"]["cdr_max_increases_with_sigma"]
    # more blades do not delay the transition at table 1's pitch (N_b 2 transitions later than N_b 3)
    assert rows[(-2.8123, 2)]["second_peak_t_s"] > rows[(-2.8123, 3)]["second_peak_t_s"]
    assert not agrees(blades, "transition-later-nb@-2p8123") and agrees(blades, "transition-later-nb@-3")
    assert not agrees(blades, "nb5-best")


def test_theta_sweep_findings(theta):
    r = theta["results"]
    assert theta["parameters"]["thetas_deg"] == [float(x) for x in PAPER_THETAS]
    assert r["best_in_grid_interior"] and r["best_grid_theta_deg"] == -2.8
    assert r["stalled_thetas_deg"] == [-2.0]                # paper: -2.8 and -2 (boundary 0.03 deg apart)
    b = r["stall_boundary"]
    assert b["grid_bracket_deg"] == [-2.8, -2.0]
    assert b["hi_deg"] - b["lo_deg"] <= 0.01 + 1e-12
    assert -2.8 < b["boundary_deg"] < -2.7
    assert set(r["negative_a_v_period_thetas_deg"]) == {-10.0, -5.0}
    assert r["max_omega_star_theta_deg"] == -2.8 == r["highest_unstalled_theta_deg"]
    sp = r["spanwise"]
    assert sp["-2"]["stalled_fraction"] > 0.99 and sp["-4"]["stalled_fraction"] < 0.2
    assert sp["-10"]["stalled_fraction"] > sp["-4"]["stalled_fraction"]
    rows = {x["theta_deg"]: x for x in r["rows"]}
    assert rows[-2.0]["omega_star_end"] < 0.2 * rows[-2.8]["omega_star_end"]   # sudden drop (fig. 12)
    # lambda plateau before the transition (paper ~0.4) for -3 and -2.9 deg
    lp = r["lambda_plateau"]
    assert all(0.3 < lp[k]["lambda_plateau"] < 0.45 and lp[k]["duration_s"] > 5 for k in ("-3", "-2.9"))
    # the negative-a_v period of -10 / -5 deg comes after the second peak: an overshoot below the final speed
    for th in (-10.0, -5.0):
        assert rows[th]["v_min_after_second_peak_m_s"] < rows[th]["touchdown_speed_m_s"] - 1.0
    assert r["negative_a_v_between_peaks_thetas_deg"] == []
    # the second peak does not shrink with theta; the transition does come later
    assert not agrees(theta, "second-peak-smaller-with-theta") and agrees(theta, "second-peak-later-with-theta")
    c = r["study_comparison"]
    assert c["radius"]["best"] < c["theta"]["best"]      # on the paper's grids R edges out theta ...
    # ... by less than the stated tolerance: no study is distinguishably best, so the claim is not confirmed
    assert abs(c["theta_margin_rel"]) <= c["trend_tolerance"] and not agrees(theta, "theta-largest-reduction")
    # along theta a later transition means a lower speed; over all the parametric studies' designs it does not
    assert r["delay_vs_speed"]["theta_only_monotone"] and not r["delay_vs_speed"]["all_monotone"]
    assert not agrees(theta, "later-transition-lower-speed")
    assert {d["design"].split()[0] for d in r["delay_vs_speed"]["designs"]} == {"theta", "R", "nb"}
    # a pitch that lands during its transition (next to the stall boundary) is reported, never ranked:
    # the best evaluated pitch lands in equilibrium, the transients lie just below the boundary and look "better"
    tr = {float(k): v for k, v in r["transient_thetas"].items()}
    assert tr and all(b["boundary_deg"] - 0.05 < th < b["boundary_deg"] for th in tr)
    assert r["best_evaluated_theta_deg"] not in tr
    assert min(v["touchdown_speed_m_s"] for v in tr.values()) < r["best_evaluated_touchdown_speed_m_s"]
    # the a_ang peaks on the fine grid: the second peak from -2.9 to -2.8 deg is flat within 1 %
    fine = r["a_ang_peaks_fine"]
    assert r["a_ang_peaks_fine_output_dt_s"] <= 0.002
    assert abs(fine["-2.8"][1][1] / fine["-2.9"][1][1] - 1) < 0.01 and agrees(theta, "a_ang-omega-higher-lower-theta")
    assert {f["paper_figure"] for f in r["report"]["figures"]} >= {"fig. 10", "fig. 11", "fig. 12"}


# --------------------------------------------------------------------------------------------
# GA and flare
# --------------------------------------------------------------------------------------------
def test_ga_optimum_no_worse_than_paper_design(ga):
    r = ga["results"]
    g = r["ga"]
    assert ga["parameters"]["popsize"] == 2                 # passed with -p through run_studies.py
    assert g["n_evaluations"] == 8 * 7 and g["n_failures"] == 0   # 4 x popsize, a power of 2 (Sobol init)
    obj = g["objective"]
    n_points = len(obj["altitudes_m"]) * len(obj["pitch_offsets_deg"])
    assert g["n_descents"] == g["n_evaluations"] * n_points == 56 * 6
    best = g["best"]
    assert best["nb"] in (2, 3, 4, 5) and 1.0 <= best["radius_m"] <= 3.0
    # the objective is the worst case over altitudes and pitch neighbours: never below the nominal speed
    assert best["objective_at_rtol_m_s"] >= r["optimum_descent"]["summary"]["touchdown_speed_m_s"] - 1e-9
    assert r["vs_paper"]["ours_objective_no_worse_than_paper_design"]
    p = r["paper_design"]
    assert abs(p["model_touchdown_speed_m_s"] - 8.24) < 0.5
    # table 1 lies ~0.045 deg below its stall boundary: its +0.05 deg neighbour lands stalled, ~2x faster
    assert 0.0 < p["stall_margin_deg"] < 0.05 and p["objective_worst_speed_m_s"] > 1.5 * p["model_touchdown_speed_m_s"]
    assert len(g["generations"]) == 6
    bests = [x["best_f"] for x in g["generations"]]
    assert bests == sorted(bests, reverse=True)
    # the bound test is relative to each bound's span
    for k, (lo, hi) in zip(("radius_m", "chord_m", "theta_deg"), (ga["parameters"][n] for n in
                                                                  ("radius_bounds_m", "chord_bounds_m", "theta_bounds_deg"))):
        near = min(best[k] - lo, hi - best[k]) <= 0.01 * (hi - lo)
        assert (g["at_bound"][k] is not None) == near, k
    # the verification re-runs: every altitude and pitch neighbour, and the targets computed from them
    runs = r["verification"]["runs"]
    assert len(runs) == n_points
    v = [x["touchdown_speed_m_s"] for x in runs]
    v0 = next(x["touchdown_speed_m_s"] for x in runs if x["dtheta_deg"] == 0.0 and x["h0_m"] == obj["altitudes_m"][0])
    assert r["verification"]["targets"]["pitch_neighbours_rel_spread"] == pytest.approx(max(abs(x / v0 - 1) for x in v))
    cs = r["cosimulation"]
    if cosimulation_expected():   # the committed FMUs run here: "not available" is a failure
        assert cs["available"], cs["reason"]
    if cs["available"]:
        # GA optima sit next to the stall boundary, where the transition time (and with it the
        # touchdown speed) is hypersensitive: agreement to 10 % only is asked of the FMU path here
        assert abs(cs["touchdown_speed_diff_m_s"]) < 0.1 * r["optimum_descent"]["summary"]["touchdown_speed_m_s"]
    # robustness: every point at rtol, the optimum (dtheta 0) included
    rob = {x["dtheta_deg"]: x["touchdown_speed_m_s"] for x in r["robustness"] if x["h0_m"] == obj["altitudes_m"][0]}
    assert 0.0 in rob and abs(rob[0.0] - r["optimum_descent"]["summary"]["touchdown_speed_m_s"]) < 0.05
    e = r["end_state"]["table 1 design (our model)"]
    assert abs(e["knee_lambda"] - 0.33) < 0.05 and abs(e["cdr_max"] - 1.45) < 0.1
    # table 1 lands in equilibrium in our model (the paper's lands before it settles)
    assert not agrees(ga, "no-time-for-equilibrium") and agrees(ga, "goal-not-met-without-flare")
    assert not agrees(ga, "ga-optimum-is-robust")
    assert {f["name"] for f in r["report"]["figures"]} >= {"convergence", "descent", "pitch-sensitivity"}


def test_ga_under_the_structural_mass_model(ga):
    """The GA's second run, under Scenario(mass_model="structural"): the chord costs mass there (the
    scan's total mass rises with the chord, while the thesis model's stays constant), a breaking blade is
    infeasible, and the optimum is checked like the first one."""
    s = ga["results"]["structural_ga"]
    cs = s["chord_scan"]
    m_struct, m_thesis = np.asarray(cs["structural"]["total_mass_kg"]), np.asarray(cs["thesis"]["total_mass_kg"])
    assert np.all(np.diff(cs["structural"]["chord_m"]) > 0)
    assert np.all(np.diff(m_struct) > 0)
    np.testing.assert_allclose(m_thesis, m_thesis[0], rtol=1e-12)
    # the narrowest chords of the scan break at the deployment peak: their best J carries the penalty
    assert cs["structural"]["n_infeasible"][0] > 0 and cs["structural"]["best_objective_m_s"][0] > 100
    assert all(n == 0 for n in cs["thesis"]["n_infeasible"])
    best = s["best"]
    lo, hi = ga["parameters"]["structural_chord_bounds_m"]
    assert lo <= best["chord_m"] <= hi
    runs = s["verification"]
    assert len(runs) == len(ga["results"]["ga"]["objective"]["altitudes_m"]) * len(
        ga["results"]["ga"]["objective"]["pitch_offsets_deg"])
    v = [r_["touchdown_speed_m_s"] for r_ in runs]
    assert best["objective_at_rtol_m_s"] >= max(v) - 1e-3 or not all(r_["structurally_feasible"] for r_ in runs)


def test_flare_lowers_touchdown_speed(flare):
    r = flare["results"]
    p = r["paper_flare"]
    assert p["flare_touchdown_speed_m_s"] < p["no_flare_touchdown_speed_m_s"]
    assert p["reduction_vs_no_flare_percent"] > 10
    sw = r["sweep"]
    v = np.array(sw["touchdown_speed_m_s"], dtype=float)
    assert v.shape == (len(sw["heights_m"]), len(sw["thetas_deg"]))
    assert sw["best"]["touchdown_speed_m_s"] <= p["flare_touchdown_speed_m_s"]
    # a steeper flare pitch decelerates harder at the switch
    g = np.array(sw["peak_g"], dtype=float)
    assert np.all(np.diff(g[:, :3], axis=1) > 0)
    # climb-and-drop cells (v < 0 after the flare start): the steep pitches, flagged and never the "best"
    climb = np.array(sw["climb_and_drop"], dtype=bool)
    steep = np.array(sw["thetas_deg"]) >= 4.0
    assert climb.any() and np.array_equal(climb, np.broadcast_to(steep, climb.shape))
    assert all(c["climb_m"] > 0 for c in sw["climb_and_drop_cells"])
    b = sw["best"]
    assert not climb[sw["heights_m"].index(b["height_m"]), sw["thetas_deg"].index(b["theta_deg"])]
    assert sw["best_including_climb_and_drop"]["touchdown_speed_m_s"] <= b["touchdown_speed_m_s"]
    # the paper's 3.89 m/s is the thesis script's vortex-ring bug: emulated, the same flare lands near it
    assert abs(p["thesis_vrs_bug"]["touchdown_speed_m_s"] - 3.89) < 0.5
    assert p["flare_touchdown_speed_m_s"] > p["thesis_vrs_bug"]["touchdown_speed_m_s"] + 2.0
    assert not p["meets_goal"] and not agrees(flare, "flare-meets-goal")
    vr = p["vortex_ring_entry"]
    assert vr and 0 <= vr["t_s"] - p["flare_start_time_s"] < 1.0 and vr["v_m_s"] < 2 * vr["v_h_m_s"] + 0.05
    o = r["optimal_flare"]
    # the optimal flare needs autorotation.control (casadi, a hard dependency): it must be available and
    # solve; a flare that fails is a failure here, not a skipped check
    assert o["available"] and o.get("success"), o
    if o["available"] and o.get("success"):
        assert 0.3 < o["vortex_ring_entry"]["t_s"] - p["flare_start_time_s"] < 2.0   # the a_v kink of the optimal flare
        assert o["replay_touchdown_speed_m_s"] < p["flare_touchdown_speed_m_s"]
        assert o["replay_peak_g"] <= o["max_g"] * 1.05


def test_optimal_flare_beats_the_step_flare(optimal_flare):
    r = optimal_flare["results"]
    t = r["table"]
    assert t["optimal_flare_replay"]["touchdown_speed_m_s"] < t["step_flare"]["touchdown_speed_m_s"] - 2.0
    assert t["optimal_flare_replay"]["peak_g"] <= optimal_flare["parameters"]["max_g"] * 1.05
    nums = {n["quantity"]: n for n in r["report"]["numbers"]}
    assert nums["touchdown speed, step flare"]["paper"] == 3.89


# --------------------------------------------------------------------------------------------
# bad parameters stop the notebook at the validation cell
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name, params, message", [
    ("theta_sweep", dict(thetas_deg="[]"), "needs at least 1 value"),
    ("radius_sweep", dict(radii_m=[1.0, -2.0]), "outside [0.15, 10]"),
    ("ga_optimisation", dict(radius_bounds_m=[3.0, 1.0]), "inverted or empty bounds"),
    ("flare", dict(quick="maybe"), "expected a boolean"),
    ("blades_sweep", dict(bladez=[2, 3]), "unknown parameter(s) ['bladez']"),
    ("inflow_validation", dict(polars=["naca0012", "naca0013"]), "got 'naca0013'"),
    ("blades_sweep", dict(blades=[2, 64], chord_m=0.2), "the solidity N_b c / (pi R) must be <= 1"),
])
def test_bad_parameters_fail_at_validation(tmp_path, name, params, message):
    with pytest.raises(papermill.PapermillExecutionError) as exc:
        execute(name, tmp_path, **params)
    err = exc.value
    assert err.ename == "ParameterError"
    assert message in str(err.evalue)
    assert err.source.lstrip().startswith("# Parameter validation")  # the cell after the parameters
    assert not (tmp_path / f"{name}_results.json").exists()
    # item 9: the notebook's traceback is the one line of the message, not the call stack
    assert [ln for ln in err.traceback if ln.strip()] == [f"ParameterError: {err.evalue}"], err.traceback


def test_quick_run_cells_carry_no_progress_bars(radius):
    """item 9: a papermill kernel's stderr is the cell output: the sweeps' tqdm bars stay out of it
    (they show where stderr is a terminal), and the results JSON is beside the executed notebook."""
    import nbformat

    out = Path(radius["run_dir"])
    nb = nbformat.read(str(out / "radius_sweep.ipynb"), as_version=4)
    stderr = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs
                     if o.get("name") == "stderr")
    assert "it/s" not in stderr and "\r" not in stderr and "%|" not in stderr, stderr[:500]


# --------------------------------------------------------------------------------------------
# support code
# --------------------------------------------------------------------------------------------
def test_validation_helpers():
    assert prm.as_float_list("x", "[-10, -2.9]") == [-10.0, -2.9]
    assert prm.as_float_list("x", "1, 2") == [1.0, 2.0]
    assert prm.as_float_list("x", 3) == [3.0]
    assert prm.as_bool("q", "true") is True and prm.as_bool("q", False) is False
    assert prm.as_int("n", 4.0) == 4
    assert prm.as_bounds("b", "[1, 3]") == (1.0, 3.0)
    for call, msg in ((lambda: prm.as_float_list("x", []), "at least 1"),
                      (lambda: prm.as_float_list("x", [1, 1]), "repeated"),
                      (lambda: prm.as_float_list("x", [1, math.nan]), "finite"),
                      (lambda: prm.as_int("n", 2.5), "integer"),
                      (lambda: prm.as_int("n", True), "integer"),
                      (lambda: prm.as_bounds("b", [2, 2]), "inverted"),
                      (lambda: prm.as_choice("c", "x", ("a", "b")), "one of"),
                      (lambda: prm.as_path("p", "/nonexistent/dir/r.json", ".json"), "does not exist")):
        with pytest.raises(prm.ParameterError, match=msg):
            call()
    known = dict(a=1)
    prm.check_unknown_parameters(dict(a=1, PARAMETERS=known, np=np, _x=3, In=[]), known)
    with pytest.raises(prm.ParameterError, match=r"unknown parameter\(s\) \['b'\]"):
        prm.check_unknown_parameters(dict(a=1, b=2.0), known)


def test_report_rules():
    """The rules of report.py, one per kind of claim, on closed cases."""
    assert rp.value_tolerance(8.24, 2) == pytest.approx(0.1648)          # 2 % dominates
    assert rp.value_tolerance(0.4, 1) == pytest.approx(0.05)             # half the last printed digit
    assert rp.value_tolerance(0.3, 2, resolution=0.07) == 0.07           # the model's resolution
    assert rp.within(8.40, 8.24, 0.1648) and not rp.within(8.485, 8.24, 0.1648) and not rp.within(None, 1, 1)
    # a trend: steps against it up to 1 % of the range, a first-to-last change above 1 % of the values
    assert rp.monotone([1.0, 2.0, 1.995, 3.0], "up") and not rp.monotone([1.0, 2.0, 1.9, 3.0], "up")
    assert rp.monotone([3, 2, 1], "down") and not rp.monotone([3, 2, 1], "up")
    assert not rp.monotone([7.32, 7.26, 7.19, 7.20, 7.27], "down")      # second-peak-smaller-with-theta
    assert not rp.monotone([100.0, 100.5], "up")                          # +0.5 %: flat, no trend
    assert not rp.monotone([1.0], "up") and not rp.monotone([1.0, float("nan")], "up")
    with pytest.raises(ValueError):
        rp.monotone([1, 2], "sideways")
    assert rp.ordered(8.0, 8.5) and not rp.ordered(8.429, 8.495) and not rp.ordered(8.5, 8.0)
    assert rp.span_resolution(1.9213, 20) == pytest.approx(1.5 * 1.8213 / (20 * 1.9213))
    r = rp.Report("x")
    with pytest.raises(ValueError, match="kind"):
        r.verdict("a", "1", "c", "p", "o", True, kind="vibe", tolerance="t")
    with pytest.raises(ValueError, match="tolerance"):
        r.verdict("a", "1", "c", "p", "o", True, kind="value", tolerance=" ")
    r.verdict("a", "1", "c", "p", "o", True, kind="value", tolerance="1 %")
    r.verdict("b", "2.1, ref. [11]", "c", "p", "o", False, "why", kind="value", tolerance="1 %", source="textbook")
    assert r.summary() == dict(n_verdicts=1, n_agree=1, n_disagree=0, n_other_verdicts=1, n_other_agree=0,
                               n_other_disagree=1)
    assert rp.source_of(dict(section="issue 19")) == "target" and rp.source_of(dict(section="2.1, ref. [11]")) == "textbook"


def test_bisect_boundary():
    r = ana.bisect_boundary(lambda x: x > 0.3, 0.0, 1.0, 1e-3)
    assert r["lo"] <= 0.3 < r["hi"] and r["hi"] - r["lo"] <= 1e-3
    with pytest.raises(ValueError):
        ana.bisect_boundary(lambda x: True, 0.0, 1.0, 1e-3)


@pytest.mark.parametrize("knee", [0.32, 0.5])
def test_cdr_knee_lambda_finds_the_bend_of_the_curve(knee):
    """A curve flat above ``knee`` and steep below it, with a rise to its maximum at the left (the
    shape of figs. 6 and 16), samples in any order: the knee is found to the sampling step; the
    a_v-rise lambda it replaces in the figures is not needed for it."""
    lam = np.linspace(0.02, 1.5, 741)                 # step 0.002
    cdr = np.where(lam < knee, 0.2 + 4.0 * (knee - lam), 0.2 - 0.05 * (lam - knee))
    cdr = np.where(lam < 0.07, cdr[np.searchsorted(lam, 0.07)] * lam / 0.07, cdr)   # the rise to the maximum
    order = np.random.default_rng(1).permutation(lam.size)
    assert ana.cdr_knee_lambda(lam[order], cdr[order]) == pytest.approx(knee, abs=0.003)
    assert ana.cdr_knee_lambda(lam[:2], cdr[:2]) is None


def test_write_results_is_plain_json(tmp_path):
    p = write_results(tmp_path / "r.json", "s", dict(a=np.int64(2)),
                         dict(x=np.array([1.0, np.nan]), t=(1, 2), f=np.float32(0.5), b=np.bool_(True)))
    doc = json.loads(Path(p).read_text())
    assert doc["results"] == dict(x=[1.0, None], t=[1, 2], f=0.5, b=True)
    assert doc["parameters"] == dict(a=2) and doc["study"] == "s"


def _cases():
    return [dict(design=Design.from_deg(th), scenario=Scenario(), label=th, columns=("t", "v"))
            for th in (-4.0, -3.0, -2.0)]


def test_sweep_runner_on_dask_matches_in_process():
    local = exe.run_sweep(ana.descent_task, _cases(), executor=None, progress=False)
    with exe.local_dask_client(n_workers=2, processes=False) as client:
        via_client = exe.run_sweep(ana.descent_task, _cases(), executor=client, progress=False)
        via_executor = exe.run_sweep(ana.descent_task, _cases(), executor=exe.dask_executor(client),
                                    progress=False)
    for a, b, c in zip(local, via_client, via_executor):
        assert a["label"] == b["label"] == c["label"]
        assert a["summary"]["touchdown_speed_m_s"] == b["summary"]["touchdown_speed_m_s"] \
            == c["summary"]["touchdown_speed_m_s"]
        np.testing.assert_array_equal(a["table"]["v"], b["table"]["v"])


def test_sweep_runner_processes_and_errors():
    cases = _cases()[:2] + [dict(design=Design(radius_m=0.05, chord_m=0.01), label="bad")]
    out = exe.run_sweep(ana.descent_task, cases, executor="processes", max_workers=2, progress=False)
    assert [o["label"] for o in out] == [-4.0, -3.0, "bad"]
    assert out[0]["error"] is None and "root_cutout" in out[2]["error"]
    with pytest.raises(ValueError, match="executor"):
        exe.run_sweep(ana.descent_task, cases, executor="threads")


# --------------------------------------------------------------------------------------------
# inflow_validation (issue 10): TN-2474 comparison and the consequences of the new inflow models
# (a separate block: the notebook's fixture, hygiene and findings)
# --------------------------------------------------------------------------------------------
inflow_validation = _fixture("inflow_validation")


def test_inflow_validation_findings(inflow_validation):
    r = inflow_validation["results"]
    tn = r["tn2474"]
    assert r["tn2474_polar"] == "naca0015" and r["tn2474"] == r["tn2474_by_polar"]["naca0015"]
    mom, jon, floor = tn["momentum"], tn["johnson"], tn["measured lambda_1 imposed"]
    assert [row["n"] for row in mom] == [44, 14, 6]
    # VRS/hover: Johnson's model cuts the gap to the measured pitch; 1.7-2.0: it is worse in
    # lambda_1 than Leishman's polynomial; windmill brake: both far from the data (docs/inflow.md)
    assert jon[0]["theta_mae_deg"] < 1.0 < mom[0]["theta_mae_deg"]
    assert mom[1]["lambda1_mae"] < 0.2 < 0.5 < jon[1]["lambda1_mae"]
    assert min(mom[2]["lambda1_mae"], jon[2]["lambda1_mae"]) > 0.45
    # the floor (measured lambda_1 imposed): lower with the test rotor's NACA 0015 than the 0012
    floor_12 = r["tn2474_by_polar"]["naca0012"]["measured lambda_1 imposed"]
    assert all(0.3 < row["theta_mae_deg"] < 0.8 for row in floor)
    assert all(a["theta_mae_deg"] < b["theta_mae_deg"] - 0.2 for a, b in zip(floor, floor_12))
    # the 3 g step-flare spike: with the paper inflow (v_i fixed by the weight) and with the
    # dynamic inflow (v_i lagging), not with a quasi-steady thrust-consistent inflow
    steps = r["step_flare"]
    assert steps["paper"]["max_g"] > 2.5 and steps["johnson+tip+ground+dynamic"]["max_g"] > 2.5
    assert steps["johnson+tip+ground"]["max_g"] < 1.0
    # the GA design's touchdown speed moves by < 1 m/s (it descends in the windmill brake state,
    # where the new model is momentum theory too)
    d = r["descent"]
    assert abs(d["johnson+tip+ground"]["touchdown_speed_m_s"] - d["paper"]["touchdown_speed_m_s"]) < 1.0


# --------------------------------------------------------------------------------------------
# figures: rep.figure in the notebooks -> docs/figures and docs/studies.md (render_studies_docs.py)
# --------------------------------------------------------------------------------------------
def figure_names(doc):
    """Names of the figures of a results JSON (a notebook's, or a committed docs/results one)."""
    return {f["name"] for f in render_docs.recorded_figures(doc["results"] if "results" in doc else doc)}


def _unavailable_figures(doc):
    """Figures a quick run cannot draw here because an optional component is unavailable."""
    r = doc["results"]
    if doc["study"] == "verification" and not (r.get("cosimulation") or {}).get("available"):
        assert not cosimulation_expected(), "the co-simulation must run here (committed FMUs for this platform)"
        return {"cosim"}
    if doc["study"] == "flare" and not ((r.get("optimal_flare") or {}).get("available")
                                        and r["optimal_flare"].get("success")):
        return {"optimal"}
    return set()


def test_committed_figures_are_in_docs_figures_and_linked():
    docs = render_docs.load()
    assert render_docs.figure_problems() == []   # every recorded PNG present (notebooks and build tools), none unrecorded
    text = render_docs.DOC.read_text()
    total = 0
    for name, d in docs.items():
        for f in render_docs.recorded_figures(d):
            assert f["file"] == f"{name}-{f['name']}.png" and f["caption"]
            assert f"](figures/{f['file']})" in text, f"docs/studies.md does not show {f['file']}"
            size = (render_docs.FIGURES / f["file"]).stat().st_size
            assert size < 150_000, (f["file"], size)   # ~100 dpi, palette PNG: a few tens of kB
            total += size
    assert total < 4_000_000


def test_quick_runs_record_the_committed_figures(verification, radius, blades, theta, ga, flare, optimal_flare,
                                                 inflow_validation):
    """A figure added to (or dropped from) a notebook without re-rendering the docs fails here."""
    for doc in (verification, radius, blades, theta, ga, flare, optimal_flare, inflow_validation):
        committed = json.loads((render_docs.RESULTS / f"{doc['study']}.json").read_text())
        skip = _unavailable_figures(doc)
        assert figure_names(doc) == figure_names(committed) - skip, doc["study"]
        out = Path(doc["run_dir"]) / "figures"
        for f in render_docs.recorded_figures(doc["results"]):
            assert (out / f["file"]).stat().st_size > 1000, f["file"]   # written by rep.figure


def test_render_copies_recorded_figures_and_removes_stale_ones(tmp_path, monkeypatch):
    from PIL import Image

    monkeypatch.setattr(render_docs, "RESULTS", tmp_path / "results")
    monkeypatch.setattr(render_docs, "FIGURES", tmp_path / "figures")
    src = tmp_path / "reports"
    (src / "figures").mkdir(parents=True)
    (tmp_path / "figures").mkdir()
    Image.new("RGBA", (40, 30), (200, 10, 10, 255)).save(src / "figures" / "flare-x.png")
    Image.new("RGB", (4, 3)).save(tmp_path / "figures" / "gone-y.png")
    fig = dict(name="x", file="flare-x.png", caption="c", paper_figure="fig. 17")
    doc = dict(study="flare", parameters=dict(quick=False), meta={}, results=dict(report=dict(
        numbers=[], verdicts=[], figures=[fig], n_verdicts=0, n_agree=0, n_disagree=0)))
    (src / "flare_results.json").write_text(json.dumps(doc))
    render_docs.import_results(src)
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == ["flare-x.png"]   # copied; the stale one gone
    assert render_docs.figure_problems() == []
    assert "![c](figures/flare-x.png)" in render_docs.render_figures(doc["results"]["report"])
    (src / "figures" / "flare-x.png").unlink()
    with pytest.raises(SystemExit, match="does not exist"):
        render_docs.import_results(src)
    (tmp_path / "figures" / "flare-x.png").unlink()
    assert "missing" in render_docs.figure_problems()[0]


def test_observed_order_of_convergence():
    from autorotation.studies.convergence import observed_order

    ns = [5, 10, 15, 40, 160]
    r = observed_order(ns, [None, 9.0] + [100 + 500 * n ** -1.5 for n in ns[2:]])
    assert r["n"] == [15, 40, 160] and abs(r["p"] - 1.5) < 1e-9 and abs(r["extrapolated"] - 100) < 1e-9
    assert observed_order([10, 20, 40], [3.0, 1.0, 2.0])["monotone"] is False   # oscillating: no order
    assert observed_order([10, 20], [3.0, 1.0]) is None


def test_stability_study_findings(stability):
    """studies/stability.ipynb (quick): table 1 as designed diverges (the drift / pendulum mode,
    doubling in ~3 s); the ballast at the base found by bisection is a boundary where the
    simulated nonlinear response neither grows nor decays (tilt within 1 % after 20 s) while the
    stable case decays and the design as built grows; the one-build map agrees with a
    stability_analysis and costs a fraction of it per point."""
    res = stability["results"]
    t1 = res["designs"][next(iter(res["designs"]))]
    assert t1["stable"] is False and t1["least_damped"]["name"].startswith("drift / pendulum")
    assert t1["least_damped"]["eigenvalue"][0] > 0.1
    assert 30.0 < t1["boundary_ballast_kg"] < 100.0 and t1["stable_ballast_kg"]
    r = res["responses"]
    tilt = lambda k: np.asarray(r[k]["tilt_deg"])
    assert tilt("table 1 as designed")[-1] > 3.0 * tilt("table 1 as designed")[0]
    assert abs(tilt("on the ballast boundary")[-1] / tilt("on the ballast boundary")[0] - 1.0) < 0.01
    assert tilt("stable case")[-1] < 0.95 * tilt("stable case")[0] and r["stable case"]["stable"]
    assert res["timing"]["map_s_per_point"] < 0.5 * res["timing"]["stability_analysis_s"]
    flat = np.asarray(res["maps"]["inertia_ratio"]["max_real"])
    assert np.ptp(flat) < 1e-9 * np.max(np.abs(flat))
