#!/usr/bin/env python
"""Run every study notebook (studies/*.ipynb) with papermill and render HTML reports.

    .venv/bin/python build_tools/run_studies.py                 # all studies, full size
    .venv/bin/python build_tools/run_studies.py --quick         # CI size (each <~60 s)
    .venv/bin/python build_tools/run_studies.py --only theta_sweep flare -p seed=3
    .venv/bin/python build_tools/run_studies.py --out /tmp/reports --no-html

For each study: the executed notebook ``<out>/<name>.ipynb``, its results ``<out>/<name>_results.json``,
its figures ``<out>/figures/<name>-*.png`` (``rep.figure``; the study's old ones are deleted before it
runs) and the HTML report ``<out>/<name>.html`` (nbconvert, code cells included); then
``<out>/index.html`` linking them and ``<out>/summary.json`` (status, wall time and figures per study).
The notebooks run with ``<out>`` as their working directory.  ``reports/`` (the default) is
git-ignored.  Progress: one bar over the studies and papermill's bar over each notebook's cells.
Exit status 1 if any study failed (the others still run; the failed notebook is kept, with the
error, for inspection).

Parameters are checked before anything runs (exit status 2): every parameter a notebook's
``parameters`` cell assigns must be one papermill can pass (papermill silently skips a line it
cannot parse, e.g. one with a second ``=`` in its comment), and every ``-p`` name must be declared
by at least one of the selected notebooks -- a parameter is never dropped silently.  A ``-p`` name
goes to the notebooks that declare it; ``summary.json`` lists, per study, the ``-p`` names it does
not declare (``not_declared``).
"""
from __future__ import annotations

import argparse
import ast
import html
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"
# the kernel logs only errors: ipykernel warns at every start that its local TCP sockets are not
# encrypted (true of every local kernel; noise between the studies' lines)
KERNEL_ARGUMENTS = ["--IPKernelApp.log_level=ERROR"]
ORDER = ("verification", "radius_sweep", "blades_sweep", "theta_sweep", "ga_optimisation", "flare",
         "inflow_validation", "robust_design", "recovery_trade", "wind_drift", "stability", "closed_loop_flare")


def available_studies():
    found = sorted(p.stem for p in STUDIES.glob("*.ipynb") if not p.stem.startswith("_"))
    return [n for n in ORDER if n in found] + [n for n in found if n not in ORDER]


def parse_parameter(text):
    """``name=value`` with value a Python literal (else kept as a string)."""
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected name=value, got {text!r}")
    name, value = text.split("=", 1)
    name = name.strip()
    if not name.isidentifier():
        raise argparse.ArgumentTypeError(f"not a parameter name: {name!r}")
    try:
        value = ast.literal_eval(value)
    except (ValueError, SyntaxError):
        pass
    return name, value


def render_html(executed: Path, target: Path):
    import nbformat
    from nbconvert import HTMLExporter

    nb = nbformat.read(str(executed), as_version=4)
    body, _ = HTMLExporter().from_notebook_node(nb)
    target.write_text(body)


def notebook_parameters(path: Path):
    """Names of the parameters a notebook declares; ValueError if papermill cannot pass one of them
    (papermill's inspection must see exactly the names the ``parameters`` cell assigns)."""
    from autorotation.studies.report import check_parameter_cell

    return set(check_parameter_cell(path))


def check_parameters(names, extra):
    """{study: declared names}; raises ValueError for a notebook papermill cannot fully parameterise
    or a ``-p`` name that none of the selected notebooks declares."""
    declared, problems = {}, []
    for name in names:
        try:
            declared[name] = notebook_parameters(STUDIES / f"{name}.ipynb")
        except ValueError as exc:
            problems.append(str(exc))
    if problems:
        raise ValueError("; ".join(problems))
    unknown = sorted(k for k in extra if not any(k in d for d in declared.values()))
    if unknown:
        raise ValueError(f"parameter(s) {unknown} declared by none of the studies {list(names)}")
    return declared


def main(argv=None):
    studies = available_studies()
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", nargs="+", metavar="STUDY", choices=studies,
                    help=f"studies to run (default: all of {', '.join(studies)})")
    ap.add_argument("--quick", action="store_true", help="CI-sized runs (quick=True)")
    ap.add_argument("-p", "--parameter", action="append", type=parse_parameter, default=[],
                    metavar="NAME=VALUE",
                    help="parameter for every study that declares it (e.g. -p workers=2)")
    ap.add_argument("--out", type=Path, default=ROOT / "reports", help="output folder (default reports/)")
    ap.add_argument("--kernel", default="python3", help="Jupyter kernel (default python3)")
    ap.add_argument("--no-html", action="store_true", help="skip the HTML rendering")
    a = ap.parse_args(argv)

    import papermill as pm
    from tqdm import tqdm

    names = a.only or studies
    extra = dict(a.parameter)
    try:
        declared_by = check_parameters(names, extra)
    except ValueError as exc:
        ap.error(str(exc))  # exit status 2, before anything runs
    out = a.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    summary = []
    bar = tqdm(names, desc="studies", unit="notebook", file=sys.stderr)
    for name in bar:
        bar.set_postfix_str(name)
        src = STUDIES / f"{name}.ipynb"
        executed = out / f"{name}.ipynb"
        results = out / f"{name}_results.json"
        declared = declared_by[name]
        # relative to the kernel's folder (papermill's cwd is ``out``): the results record no machine path
        params = dict(quick=a.quick, results_json=results.name)
        params.update({k: v for k, v in extra.items() if k in declared})
        skipped = sorted(k for k in extra if k not in declared)
        for png in (out / "figures").glob(f"{name}-*.png"):  # a figure the notebook no longer draws must not linger
            png.unlink()
        t0 = time.perf_counter()
        status, error = "ok", None
        try:
            pm.execute_notebook(str(src), str(executed), parameters=params, kernel_name=a.kernel,
                                cwd=str(out), progress_bar=True, log_output=False,
                                extra_arguments=KERNEL_ARGUMENTS)
        except pm.PapermillExecutionError as exc:
            status, error = "failed", f"{exc.ename}: {exc.evalue}"
        except Exception as exc:  # kernel died, bad notebook ...
            status, error = "failed", f"{type(exc).__name__}: {exc}"
        wall = time.perf_counter() - t0
        if not a.no_html and executed.exists():
            try:
                render_html(executed, out / f"{name}.html")
            except Exception as exc:  # noqa: BLE001 - report, keep going
                error = (error + "; " if error else "") + f"HTML rendering failed: {exc}"
        summary.append(dict(study=name, status=status, wall_time_s=round(wall, 2), error=error,
                            parameters={k: v for k, v in params.items() if k != "results_json"},
                            not_declared=skipped,
                            notebook=executed.name, results=results.name if results.exists() else None,
                            figures=sorted(p.name for p in (out / "figures").glob(f"{name}-*.png")),
                            html=f"{name}.html" if (out / f"{name}.html").exists() else None))
        tqdm.write(f"{name}: {status} in {wall:.1f} s" + (f" -- {error}" if error else ""), file=sys.stderr)
    bar.close()

    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    rows = "\n".join(
        f"<tr><td>{html.escape(s['study'])}</td><td>{s['status']}</td><td>{s['wall_time_s']:.1f}</td>"
        f"<td>{'<a href=%s>report</a>' % s['html'] if s['html'] else ''}</td>"
        f"<td>{'<a href=%s>results</a>' % s['results'] if s['results'] else ''}</td>"
        f"<td>{' '.join('<a href=figures/%s>%s</a>' % (f, f[len(s['study']) + 1:-4]) for f in s['figures'])}</td>"
        f"<td>{html.escape(s['error'] or '')}</td></tr>" for s in summary)
    (out / "index.html").write_text(
        "<!doctype html><meta charset=utf-8><title>autorotation studies</title>"
        "<h1>autorotation studies</h1>"
        f"<p>{'quick' if a.quick else 'full-size'} run, {time.strftime('%Y-%m-%d %H:%M:%S')}</p>"
        "<table border=1 cellpadding=4><tr><th>study</th><th>status</th><th>wall [s]</th>"
        f"<th>HTML</th><th>JSON</th><th>figures</th><th>error</th></tr>{rows}</table>\n")
    total = sum(s["wall_time_s"] for s in summary)
    failed = [s["study"] for s in summary if s["status"] != "ok"]
    print(f"{len(summary)} studies in {total:.1f} s -> {out}/index.html"
          + (f"; FAILED: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
