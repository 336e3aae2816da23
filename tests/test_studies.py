"""The studies (studies/*.ipynb) executed with papermill at quick size, and their support code.

This file: the notebooks' hygiene (committed clean, every declared parameter seen by papermill), the
committed full-size results and docs/studies.md generated from them, bad parameters stopping a
notebook at its validation cell with a clear message, and the support code (the sweep runner must
give the same numbers on a Dask LocalCluster as in-process).  The notebooks' quick runs, and what
their results JSON establishes in our model (trends, optima, the paper's findings the model
reproduces -- and, where it disagrees with the paper, what the model computes, see
docs/studies.md), are one file per notebook group, tests/test_studies_*.py, so that the two
pytest-xdist workers share them (their runner: tests/studies_helpers.py).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from autorotation.simulation.descent import Design, Scenario
from autorotation.studies import analyses as ana
from autorotation.studies import execution as exe
from autorotation.studies import parameters as prm
from autorotation.studies import report as rp
from autorotation.studies.results import write_results
from studies_helpers import NOTEBOOKS, ROOT, STUDIES, execute, papermill, render_docs, run_studies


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
# figures: rep.figure in the notebooks -> docs/figures and docs/studies.md (render_studies_docs.py)
# --------------------------------------------------------------------------------------------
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
