"""docs/fmi.md's variable tables, rendered from :mod:`autorotation.fmi.native_spec` (the source of
the model descriptions) by build_tools/build_fmus.py, which also checks them with --check."""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "fmi.md"


def render_docs(text: str) -> str:
    """docs/fmi.md with its variable tables (between ``<!-- BEGIN GENERATED: variables-<fmu> -->`` and
    ``<!-- END GENERATED: ... -->``) rendered from native_spec, the source of the model descriptions."""
    import fmu_specs as native_spec

    for c in native_spec.COMPONENTS + (native_spec.DESCENT, native_spec.CONTROLLER):
        pat = re.compile(rf"(<!-- BEGIN GENERATED: variables-{c} -->\n).*?(<!-- END GENERATED: variables-{c} -->)", re.S)
        if not pat.search(text):
            raise SystemExit(f"docs/fmi.md has no block variables-{c} (add the BEGIN/END GENERATED markers)")
        text = pat.sub(lambda m: m.group(1) + native_spec.markdown_table(c) + "\n" + m.group(2), text)
    return text
