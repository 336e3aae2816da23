"""Figures and statements of the docs that the code can check (issue 12, item 9; issue 22).

The reproduction table of docs/reproduction.md is build_tools/reproduce_paper.py's output, pasted
between markers (``--update-docs``); a run must give the same block, so the figures quoted cannot
drift (the run is cached under tests/references/ with the digest of what it is computed from:
tests/reference_cache.py).  The README is a short page: its two set-up commands, examples that call
the venv, links that resolve, and docs/README.md indexes every page.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from reference_cache import cached

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
DOCS = ROOT / "docs"
CLI_DOC = (DOCS / "cli.md").read_text()


@pytest.fixture(scope="module")
def reproduce_paper():
    sys.path.insert(0, str(ROOT / "build_tools"))
    try:
        import reproduce_paper
    finally:
        sys.path.pop(0)
    return reproduce_paper


def test_reproduction_table_is_this_run(reproduce_paper):
    block = reproduce_paper.doc_block((DOCS / "reproduction.md").read_text())
    fresh = "\n".join(cached("reproduce-paper-table", {}, reproduce_paper.table_lines,
                             depends=("../build_tools/reproduce_paper.py",)))   # and all it imports
    assert block == fresh, ("docs/reproduction.md's table is stale: "
                            ".venv/bin/python build_tools/reproduce_paper.py --update-docs")
    row = {ln.split(" | ")[0].lstrip("| "): ln for ln in block.splitlines() if ln.startswith("| ")}
    assert "| 14.16 |" in row["a_ang second peak [rad/s2]"]  # the figure the page's text quotes


def test_readme_starts_with_the_two_setup_commands():
    code = README.split("```bash\n", 1)[1].split("```", 1)[0].splitlines()
    assert len(code) == 2
    assert code[0].endswith("pip install -e . && .venv/bin/fmpy simulate fmus/descent.fmu "
                            "--output-file descent.csv")
    assert code[1].endswith('pip install -e ".[test]" && .venv/bin/python -m pytest -q')
    ci = (ROOT / ".ci" / "run").read_text()
    assert 'pip install --quiet -e ".[test]"' in ci and "python -m pytest -q" in ci


def test_docs_count_the_notebooks_and_name_no_issue_numbers():
    n = len(list((ROOT / "studies").glob("*.ipynb")))
    words = {6: "Six", 7: "Seven", 8: "Eight", 9: "Nine", 10: "Ten", 11: "Eleven", 12: "Twelve", 13: "Thirteen"}
    studies = (ROOT / "docs" / "studies.md").read_text()
    assert studies.count(f"{words[n]} papermill notebooks") == 1
    assert f"{words[n].lower()} papermill notebooks" in README
    for name in (p.stem for p in (ROOT / "studies").glob("*.ipynb")):
        assert f"{name}.ipynb`" in (DOCS / "highlights.md").read_text(), name
    for doc in (ROOT / "docs").glob("*.md"):
        heading = doc.read_text().splitlines()[0]
        assert not re.search(r"\bissue\s*\d", heading, re.I), doc.name


def test_cli_doc_documents_every_descent_fmu_output():
    from fmpy import read_model_description

    md = read_model_description(str(ROOT / "fmus" / "descent.fmu"))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    table = CLI_DOC.split("`descent.csv` (fmpy's layout", 1)[1].split("\n\n", 2)[1]
    documented = set(re.findall(r"`(\w+)`", table))
    assert set(outputs) <= documented, set(outputs) - documented


def test_cli_doc_lists_every_csv_column():
    """docs/cli.md's `--csv` table names every column the descent writes, in the table's order, in
    still air and in a wind, and it and `--help` give both counts."""
    from autorotation.cli import build_parser
    from autorotation.physics.wind import WindProfile
    from autorotation.simulation.descent import simulate_descent, Scenario

    cols = list(simulate_descent(scenario=Scenario(h0_m=100.0)).table)
    wind_cols = list(simulate_descent(scenario=Scenario(h0_m=100.0, wind=WindProfile("constant", 8.0))).table)
    table = CLI_DOC.split("## `autorotation descent --csv FILE`", 1)[1].split("\n## ", 1)[0]
    documented = re.findall(r"`(\w+)`", "".join(ln.split("|")[1] for ln in table.splitlines()
                                                if ln.startswith("| `")))
    assert documented == wind_cols and wind_cols[:len(cols)] == cols, (documented, cols, wind_cols)
    assert f"{len(cols)} in still\nair, {len(wind_cols)} with horizontal motion" in table
    csv_help = " ".join(next(x.help for x in build_parser("descent")._subcommands["descent"]._actions
                             if "--csv" in x.option_strings).split())
    assert f"{len(cols)} columns, {len(wind_cols)} in a wind" in csv_help


def _links(text):
    return [m for m in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text) if "://" not in m]


def test_readme_is_a_short_page_whose_links_resolve():
    assert len(README.splitlines()) <= 100, "README.md is a page: details go to docs/"
    for doc in [ROOT / "README.md", *DOCS.glob("*.md")]:
        for link in _links(doc.read_text()):
            assert (doc.parent / link).exists(), f"{doc.relative_to(ROOT)} links to missing {link}"
    index = (DOCS / "README.md").read_text()
    listed = set(_links(index))
    for page in DOCS.glob("*.md"):
        if page.name != "README.md":
            assert page.name in listed, f"docs/README.md does not list {page.name}"
    assert "docs/README.md" in _links(README)


def test_examples_call_the_venv_or_say_to_activate_it():
    """item 2: after the install nothing is on PATH: every command of the README and of docs/cli.md
    calls .venv/bin/..., and the README says so (or how to activate the venv)."""
    assert "source .venv/bin/activate" in README and "PATH" in README
    for text in (README, CLI_DOC):
        for block in re.findall(r"```bash\n(.*?)```", text, re.S):
            for line in block.splitlines():
                cmd = line.strip()
                if not cmd or cmd.startswith(("#", "mkdir -p ")) or line.startswith(" "):
                    continue
                assert cmd.startswith((".venv/bin/", "python3 -m venv")), cmd


def test_dependencies_doc_names_every_package_of_pyproject():
    """docs/dependencies.md says what each package of pyproject.toml (core and extras) is for."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    text = (DOCS / "dependencies.md").read_text()
    for req in [*project["dependencies"], *sum(project["optional-dependencies"].values(), [])]:
        name = re.match(r"[A-Za-z0-9_.-]+", req).group(0)
        if name != "autorotation":
            assert re.search(rf"(?<![\w-]){re.escape(name)}(?![\w-])", text), name


def test_readme_tour_writes_into_the_git_ignored_out_folder():
    """The tour's output files (--plot, --csv, the notebook's output, results JSON and figures via
    papermill's --cwd) all go into out/, which .gitignore ignores."""
    tour = README.split("## A short tour", 1)[1].split("```bash\n", 1)[1].split("```", 1)[0]
    assert tour.splitlines()[0].startswith("mkdir -p out ")
    outputs = re.findall(r"--(?:plot|csv) (\S+)", tour)
    assert outputs and all(p.startswith("out/") for p in outputs), outputs
    for line in tour.splitlines():
        if "papermill" in line:
            assert "--cwd out" in line and re.search(r"\.ipynb (out/\S+\.ipynb)", line), line
    assert "/out/" in (ROOT / ".gitignore").read_text().split()

