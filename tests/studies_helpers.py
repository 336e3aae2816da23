"""The studies' notebooks at quick size for the tests/test_studies*.py files (one file per notebook
group, so that pytest-xdist's ``--dist loadfile`` spreads them over its workers; each notebook runs
once per session on the worker of its file, in a module-scoped fixture of :func:`notebook_fixture`).

Each notebook runs through build_tools/run_studies.py (``--quick --no-html``) with *every* parameter
its parameters cell declares passed explicitly as ``-p name=value`` (its default, or a cheaper value
where noted), so each declared parameter is shown to pass through run_studies.py and papermill into
the notebook.  :func:`check_verdicts_current` and :func:`check_figures_recorded` hold a quick run to
the committed full-size results (docs/results/*.json): the same verdicts, the same figures.
"""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

papermill = pytest.importorskip("papermill")

from autorotation.studies import report as rp  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"
NOTEBOOKS = ("verification", "radius_sweep", "blades_sweep", "theta_sweep", "ga_optimisation", "flare",
             "optimal_flare", "inflow_validation", "recovery_trade", "wind_drift", "stability", "closed_loop_flare")


def _load(name: str):
    """build_tools/<name>.py as a module (build_tools is not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "build_tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


run_studies = _load("run_studies")
render_docs = _load("render_studies_docs")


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


def notebook_fixture(name, **overrides):
    """A module-scoped fixture: the results JSON of studies/<name>.ipynb run once at quick size
    (:func:`run_through_run_studies`, ``overrides`` for declared parameters)."""
    @pytest.fixture(scope="module")
    def run(tmp_path_factory):
        return run_through_run_studies(name, tmp_path_factory.mktemp(name), **overrides)
    return run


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


def check_verdicts_current(doc):
    """The quick run's verdicts are the committed results' (the same ids), each a clear agree or a
    disagree with its reason, of a known rule and source, with its tolerance."""
    committed = json.loads((render_docs.RESULTS / f"{doc['study']}.json").read_text())
    assert set(verdicts(doc)) == {v["id"] for v in committed["report"]["verdicts"]}, doc["study"]
    for v in verdicts(doc).values():
        assert v["verdict"] in ("agree", "disagree") and (v["verdict"] == "agree" or v["reason"])
        assert v["kind"] in rp.RULES and v["source"] in rp.SOURCES and v["tolerance"].strip(), v["id"]


def check_figures_recorded(doc):
    """A figure added to (or dropped from) a notebook without re-rendering the docs fails here: the
    quick run records the committed results' figures (less those it cannot draw here) and writes them."""
    committed = json.loads((render_docs.RESULTS / f"{doc['study']}.json").read_text())
    skip = _unavailable_figures(doc)
    assert figure_names(doc) == figure_names(committed) - skip, doc["study"]
    out = Path(doc["run_dir"]) / "figures"
    for f in render_docs.recorded_figures(doc["results"]):
        assert (out / f["file"]).stat().st_size > 1000, f["file"]   # written by rep.figure
