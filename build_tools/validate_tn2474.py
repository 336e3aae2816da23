#!/usr/bin/env python
"""Per-regime errors of every inflow model against NACA TN-2474 (markdown table, docs/inflow.md).

    .venv/bin/python build_tools/validate_tn2474.py [--sections 40] [--polar naca0015 naca0012]

Each cell: mean |lambda_1 error| / mean |theta_0.75 error| / mean |delta C_Q error|, the rotor solved
for the measured thrust at the measured descent rate (autorotation.studies.validation), one table
per section polar (default: both, NACA 0015 -- the test rotor's section -- first).  The last row of
each imposes the measured lambda_1: the floor set by the blade-element model and that polar.
"""
import argparse

from autorotation.physics.polars import PACKAGED_POLARS
from autorotation.studies import validation as V


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sections", type=int, default=40)
    ap.add_argument("--polar", nargs="+", choices=tuple(PACKAGED_POLARS),
                    default=[V.DEFAULT_POLAR] + [p for p in PACKAGED_POLARS if p != V.DEFAULT_POLAR])
    a = ap.parse_args(argv)
    configs = V.DEFAULT_CONFIGS + (V.REFERENCE_CONFIG,)
    for polar in a.polar:
        print(f"polar {polar}:\n")
        print(V.error_table([V.compare(c, n_sections=a.sections, polar=polar) for c in configs]))
        print()


if __name__ == "__main__":
    main()
