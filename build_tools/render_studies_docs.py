#!/usr/bin/env python
"""Render the generated blocks of docs/studies.md from the studies' results JSON.

    .venv/bin/python build_tools/run_studies.py                       # full size -> reports/
    .venv/bin/python build_tools/render_studies_docs.py --from reports # import its results, render
    .venv/bin/python build_tools/render_studies_docs.py --check        # exit 1 if the docs are stale

The numbers of docs/studies.md are never typed: they come from ``docs/results/<study>.json``, the
report part (``results["report"]``: the paper's numbers beside ours and the verdicts) of a
full-size run's results JSON with its parameters and meta.  ``--from DIR`` first copies them from a
``run_studies.py`` output folder (the studies it holds; each must have run with its default,
full-size parameters).  The blocks between ``<!-- BEGIN GENERATED: key -->`` and ``<!-- END GENERATED: key -->``
are replaced: ``parameters`` (every notebook's parameters cell), ``summary`` (verdict counts and
wall times), ``<study>`` (numbers, the conclusions a notebook prints from them
(``report["conclusions"]``, where it has them), figures and verdicts).  tests/test_studies.py checks that the docs match
the committed JSON, that the JSON comes from default parameters and that its verdicts are the ones
the notebooks now produce.

Figures: a notebook saves each figure with ``rep.figure(...)`` as ``figures/<study>-<name>.png`` in
its working directory and records it (name, file, caption, the paper's figure) in its report.
``--from DIR`` copies the recorded PNGs of the studies it imports from ``DIR/figures`` into
docs/figures/ (re-encoded with a 256-colour palette: a few tens of kB each) and deletes the PNGs
there that no committed results JSON records; each study's block shows its figures as Markdown
images with the caption and the paper's figure number.  ``--check`` also fails if a recorded figure
is missing from docs/figures or a PNG there is recorded by no study (:func:`figure_problems`).
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"
DOC = ROOT / "docs" / "studies.md"
RESULTS = ROOT / "docs" / "results"
FIGURES = ROOT / "docs" / "figures"
ORDER = ("verification", "radius_sweep", "blades_sweep", "theta_sweep", "ga_optimisation", "flare", "optimal_flare",
         "inflow_validation", "robust_design", "recovery_trade", "wind_drift", "stability")
TITLES = dict(verification="Verification and mesh study (sections 2.2.2-2.2.3, figs. 5-7)",
              radius_sweep="Radius R (section 3.2.1, fig. 8)", blades_sweep="Number of blades N_b (section 3.2.2, fig. 9)",
              theta_sweep="Pitch theta (section 3.2.3, figs. 10-12)",
              ga_optimisation="Genetic optimisation (sections 3.3-3.4, table 1, figs. 13-16)",
              flare="Collective flare (section 3.4.1, fig. 17)", optimal_flare="Optimal flare (not in the paper)",
              inflow_validation="Inflow models against NACA TN-2474 (not in the paper)",
              robust_design="Robust design and dispersion (not in the paper)",
              recovery_trade="Rotor against parachute (not in the paper)",
              wind_drift="Wind drift and the landing footprint (not in the paper)",
              stability="Stability of the six-degree-of-freedom descent (the paper's open question)")

sys.path.insert(0, str(ROOT / "components"))
from autorotation.studies import report as rp  # noqa: E402


def studies():
    found = sorted(p.stem for p in STUDIES.glob("*.ipynb") if not p.stem.startswith("_"))
    return [n for n in ORDER if n in found] + [n for n in found if n not in ORDER]


def import_results(src: Path):
    """Copy the report part of ``src/<study>_results.json`` into docs/results/<study>.json (the
    studies ``src`` holds; the others keep their committed results, e.g. after
    ``run_studies.py --only robust_design``)."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    found = [n for n in studies() if (src / f"{n}_results.json").exists()]
    if not found:
        raise SystemExit(f"no <study>_results.json in {src}: run build_tools/run_studies.py (full size) first")
    keep = {}
    for name in found:  # every study and its figures checked before anything is written
        p = src / f"{name}_results.json"
        doc = json.loads(p.read_text())
        if doc["parameters"].get("quick"):
            raise SystemExit(f"{p} is a quick run; the docs take full-size runs")
        keep[name] = dict(study=doc["study"], parameters=portable_parameters(doc["parameters"]), meta=doc["meta"],
                          report=doc["results"].get("report"))
        for f in recorded_figures(keep[name]):
            if not (src / "figures" / f["file"]).exists():
                raise SystemExit(f"{p} records figure {f['file']!r}, but {src / 'figures' / f['file']} does not exist")
    for name, k in keep.items():
        (RESULTS / f"{name}.json").write_text(json.dumps(k, indent=1) + "\n")
        for f in recorded_figures(k):
            copy_figure(src / "figures" / f["file"], FIGURES / f["file"])
    recorded = {f["file"] for d in load_all().values() if d for f in recorded_figures(d)} | set(other_figures())
    for png in FIGURES.glob("*.png"):
        if png.name not in recorded:  # a figure no committed results JSON records any more
            png.unlink()


def portable_parameters(parameters):
    """``parameters`` without the running machine's absolute paths: a path inside the repository
    becomes repo-relative, any other absolute path its file name (relative to the run's folder)."""
    out = {}
    for k, v in parameters.items():
        if isinstance(v, str) and Path(v).is_absolute():
            p = Path(v)
            try:
                v = p.resolve().relative_to(ROOT).as_posix()
            except ValueError:
                v = p.name
        out[k] = v
    return out


def recorded_figures(doc):
    """The figures a results document records (``report["figures"]``; [] for none)."""
    return list(((doc or {}).get("report") or {}).get("figures") or [])


def other_figures() -> dict:
    """file -> results file of the figures that a docs/results/*.json of no notebook records in its
    top-level ``figures`` list (e.g. blade_structure.json's Campbell diagram, written by
    ``python -m autorotation.studies.blade_scan``, not by a notebook)."""
    out = {}
    for p in sorted(RESULTS.glob("*.json")):
        if p.stem not in studies():
            for f in json.loads(p.read_text()).get("figures") or []:
                out[f["file"]] = p.name
    return out


def copy_figure(src: Path, dst: Path):
    """Copy a PNG into docs/figures, re-encoded with an adaptive 256-colour palette (line plots and
    heatmaps keep their look at a third to a quarter of matplotlib's RGBA size)."""
    from PIL import Image

    dst.parent.mkdir(parents=True, exist_ok=True)
    with Image.open(src) as im:
        im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(dst, optimize=True)


def load_all():
    """Every committed docs/results/*.json by name: the notebooks' and the build tools' (e.g.
    build_tools/stall_boundary.py), whose figures docs/figures holds too."""
    return {p.stem: json.loads(p.read_text()) for p in sorted(RESULTS.glob("*.json"))}


def figure_problems(docs=None):
    """Messages for every recorded figure missing from docs/figures and every PNG there that no
    committed results JSON records ([] when they match)."""
    docs = load_all() if docs is None else docs
    recorded = {f["file"]: n for n, d in docs.items() for f in recorded_figures(d)}
    recorded.update({f: n for f, n in other_figures().items() if f not in recorded})
    present = {p.name for p in FIGURES.glob("*.png")}
    return ([f"docs/figures/{f} (recorded by {n}) is missing: run render_studies_docs.py --from reports"
             for f, n in sorted(recorded.items()) if f not in present]
            + [f"docs/figures/{f} is recorded by no docs/results/*.json: delete it or re-render"
               for f in sorted(present - set(recorded))])


def render_figures(report):
    """Markdown images of a study's figures, each with the paper's figure number and the caption."""
    out = []
    for f in report.get("figures") or []:
        paper = f"paper's {f['paper_figure']}" if f.get("paper_figure") else "not in the paper"
        out.append(f"![{rp._cell(f['caption'])}](figures/{f['file']})\n\n"
                   f"*`{f['name']}` ({paper}): {rp._cell(f['caption'])}*")
    return "\n\n".join(out)


def load():
    out = {}
    for name in studies():
        p = RESULTS / f"{name}.json"
        out[name] = json.loads(p.read_text()) if p.exists() else None
    return out


def blocks(docs):
    b = {}
    b["rules"] = rp.render_rules()
    b["parameters"] = "\n\n".join(f"`{n}`:\n\n" + rp.render_parameters(STUDIES / f"{n}.ipynb") for n in studies())
    rows = ["| study | the paper's claims checked | agree | disagree | textbook values and our targets: agree / checked "
            "| wall time of the full-size notebook [s] |",
            "| --- | --- | --- | --- | --- | --- |"]
    tot_w, tot = 0.0, [0, 0, 0, 0, 0]
    for n, d in docs.items():
        if d is None:
            rows.append(f"| `{n}` | (no results) | | | | |")
            continue
        r = rp.tally(((d.get("report") or {}).get("verdicts")) or [])
        w = d["meta"].get("wall_time_s") or 0.0
        tot_w += w
        tot = [tot[0] + r["n_verdicts"], tot[1] + r["n_agree"], tot[2] + r["n_disagree"],
               tot[3] + r["n_other_agree"], tot[4] + r["n_other_verdicts"]]
        rows.append(f"| `{n}` | {r['n_verdicts']} | {r['n_agree']} | {r['n_disagree']} | "
                    f"{r['n_other_agree']} / {r['n_other_verdicts']} | {w:.1f} |")
    rows.append(f"| all | {tot[0]} | {tot[1]} | {tot[2]} | {tot[3]} / {tot[4]} | {tot_w:.1f} |")
    commits = sorted({(d["meta"].get("git_commit") or "?")[:10] for d in docs.values() if d})
    dates = sorted({(d["meta"].get("written_utc") or "?")[:10] for d in docs.values() if d})
    b["summary"] = "\n".join(rows) + (f"\n\n(generated from docs/results/*.json: runs of {', '.join(dates)}, "
                                      f"commit(s) {', '.join(commits)})")
    for n, d in docs.items():
        rep = (d or {}).get("report")
        if not rep:
            b[n] = f"({n}: no report in its results)"
            continue
        b[n] = "Numbers (paper beside ours):\n\n" + rp.render_numbers(rep)
        if rep.get("conclusions"):   # sentences the notebook printed from its own numbers
            b[n] += "\n\nConclusions (printed by the notebook from these numbers):\n\n" + "\n".join(
                f"* {c}" for c in rep["conclusions"])
        if rep.get("figures"):
            b[n] += "\n\nFigures (docs/figures/):\n\n" + render_figures(rep)
        if rep["verdicts"]:
            b[n] += "\n\nVerdicts:\n\n" + rp.render_verdicts(rep)
    return b


def render(text, blocks_):
    for key, body in blocks_.items():
        pat = re.compile(rf"(<!-- BEGIN GENERATED: {re.escape(key)} -->\n).*?(<!-- END GENERATED: {re.escape(key)} -->)", re.S)
        if not pat.search(text):
            raise SystemExit(f"docs/studies.md has no block {key!r} (add the BEGIN/END GENERATED markers)")
        text = pat.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text)
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--from", dest="src", type=Path, help="import the results JSON of a run_studies.py output folder first")
    ap.add_argument("--check", action="store_true", help="exit 1 if docs/studies.md differs from the rendering")
    a = ap.parse_args(argv)
    if a.src:
        import_results(a.src.resolve())
    old = DOC.read_text()
    new = render(old, blocks(load()))
    if a.check:
        problems = figure_problems()
        if new != old or problems:
            for msg in problems + (["docs/studies.md is stale: run build_tools/render_studies_docs.py"] if new != old else []):
                print(msg, file=sys.stderr)
            return 1
        print("docs/studies.md and docs/figures are up to date")
        return 0
    DOC.write_text(new)
    print(f"rendered {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
