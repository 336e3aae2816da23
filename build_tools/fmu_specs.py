"""The interface tables of every native FMU the build writes: :mod:`autorotation.fmi.native_spec`'s
(atmosphere, rotor, body, descent) and controller.fmu's, which lives in the control layer
(:mod:`autorotation.control.closed_loop.fmu_spec`: its defaults are the closed loop's figures, and
the fmi layer may not import the control layer).  build_fmus.py and fmi_doc_tables.py read the
tables only through this module."""
from __future__ import annotations

from autorotation.control.closed_loop import fmu_spec as _controller
from autorotation.fmi import native_spec as _native

CONTROLLER = "controller"
COMPONENTS, DESCENT = _native.COMPONENTS, _native.DESCENT
MODEL_IDENTIFIERS = {**_native.MODEL_IDENTIFIERS, CONTROLLER: _controller.MODEL_IDENTIFIER}
DESCRIPTIONS = {**_native.DESCRIPTIONS, CONTROLLER: _controller.DESCRIPTION}
DEFAULT_EXPERIMENTS = {**_native.DEFAULT_EXPERIMENTS, CONTROLLER: _controller.DEFAULT_EXPERIMENT}
TABLES = {**_native.TABLES, CONTROLLER: ()}


def variables(component: str) -> list:
    return _controller.controller_variables() if component == CONTROLLER else _native.variables(component)


def header_constants(component: str) -> dict:
    return _controller.header_constants() if component == CONTROLLER else _native.header_constants(component)


def markdown_table(component: str) -> str:
    return _native.markdown_table(component, variables(component))
