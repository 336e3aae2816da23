"""Shared test helpers: one native FMU instance through fmpy (FMI 2.0 or 3.0) with its log."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

# before numpy's first import: the same float64 math kernels on every x86-64 machine, so that the
# staleness checks (polar database, FMUs) and the cached numpy references reproduce bit for bit
# (build_tools/reproducible_numpy.py says why)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "build_tools"))
import reproducible_numpy  # noqa: E402

reproducible_numpy.pin()

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

FMUS = Path(__file__).resolve().parents[1] / "fmus"
OK, DISCARD, ERROR = 0, 2, 3


def fmu_path(name, fmi=2):
    return FMUS / (f"{name}.fmu" if fmi == 2 else f"fmi3/{name}.fmu")


def made_up_schedule():
    """A made-up optimal-flare result (the fields the tracking laws read): pitch rising 0 -> 4 deg
    and speed falling 8 -> 0.5 m/s as the height falls 20 -> 0 m, rotor speed 80 -> 70 rad/s."""
    from types import SimpleNamespace

    import numpy as np

    from autorotation.simulation.descent import Design

    h = np.linspace(20.0, 0.0, 21)
    return SimpleNamespace(h=h, v=np.linspace(8.0, 0.5, 21), omega=np.linspace(80.0, 70.0, 21),
                           theta=np.radians(np.linspace(0.0, 4.0, 21)), design=Design(), start=dict(h=20.0))


def compiled_from_sources(name, fmi, tmp_path) -> Path:
    """The FMU with its Linux binary rebuilt from its sources/ by fmpy (build_platform_binary)."""
    from fmpy.build import build_platform_binary
    from fmpy.util import create_zip_archive

    unzip = Path(tmp_path) / "x"
    extract(str(fmu_path(name, fmi)), unzipdir=str(unzip))
    for lib in (unzip / "binaries").rglob("*.so"):
        lib.unlink()  # the Linux binary must come from the sources
    (Path(tmp_path) / "build").mkdir()
    build_platform_binary(unzipdir=unzip, build_dir=Path(tmp_path) / "build")
    compiled = Path(tmp_path) / f"{name}.fmu"
    create_zip_archive(str(compiled), str(unzip))
    return compiled


class Native:
    """One instance of a native FMU (FMI 2 or 3) through fmpy, with its log and raw status codes."""

    def __init__(self, name, fmi=2, logging_on=False, **parameters):
        self.path = fmu_path(name, fmi)
        self.fmi = fmi
        self.md = read_model_description(str(self.path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.dir = extract(str(self.path))
        self.messages = []
        kw = dict(guid=self.md.guid, unzipDirectory=self.dir, instanceName=name,
                  modelIdentifier=self.md.coSimulation.modelIdentifier)
        if fmi == 2:
            from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                                   fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
            from fmpy import calloc, free

            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, st, cat, msg: self.messages.append(
                (st, msg.decode())))
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._cb = cb
            self.fmu = FMU2Slave(**kw)
            self.fmu.instantiate(callbacks=cb, loggingOn=logging_on)
            self.fmu.setupExperiment(startTime=0.0)
        else:
            self.fmu = FMU3Slave(**kw)
            self.fmu.instantiate(loggingOn=logging_on, logMessage=lambda env, st, cat, msg: self.messages.append(
                (st, msg.decode())))
        self.set(**parameters)
        self.t = 0.0

    def init(self, **inputs):
        self.fmu.enterInitializationMode()
        self.set(**inputs)
        self.fmu.exitInitializationMode()
        return self

    def _typed(self, name):
        v = self.vars[name]
        t = {"Float64": "Real", "Int32": "Integer"}.get(v.type, v.type)
        if self.fmi == 2:
            return v, t, dict(Real=(self.fmu.getReal, self.fmu.setReal), Integer=(self.fmu.getInteger, self.fmu.setInteger),
                              Boolean=(self.fmu.getBoolean, self.fmu.setBoolean),
                              String=(self.fmu.getString, self.fmu.setString))[t]
        return v, t, dict(Real=(self.fmu.getFloat64, self.fmu.setFloat64), Integer=(self.fmu.getInt32, self.fmu.setInt32),
                          Boolean=(self.fmu.getBoolean, self.fmu.setBoolean),
                          String=(self.fmu.getString, self.fmu.setString))[t]

    def set(self, **values):
        for name, value in values.items():
            v, t, (_, setter) = self._typed(name)
            value = dict(Real=float, Integer=int, Boolean=bool, String=str)[t](value)
            setter([v.valueReference], [value])

    def get(self, *names):
        out = [self._typed(n)[2][0]([self.vars[n].valueReference])[0] for n in names]
        return out[0] if len(out) == 1 else out

    def outputs(self):
        return {n: self.get(n) for n, v in self.vars.items() if v.causality == "output"}

    def step(self, h):
        self.fmu.doStep(self.t, h)
        self.t += h

    def status_of(self, call, *args, **kwargs):
        try:
            call(*args, **kwargs)
        except FMICallException as e:
            return e.status
        return OK

    def log_text(self):
        return "\n".join(m for _, m in self.messages)

    def errors(self, status=ERROR):
        return [m for s, m in self.messages if s == status]

    def serialized(self):
        if self.fmi == 2:
            s = self.fmu.getFMUstate()
            data = self.fmu.serializeFMUstate(s)
            self.fmu.freeFMUstate(s)
        else:
            s = self.fmu.getFMUState()
            data = self.fmu.serializeFMUState(s)
            self.fmu.freeFMUState(s)
        return bytes(data)

    def close(self):
        if self.fmu is not None:
            try:
                self.fmu.terminate()
            except FMICallException:
                pass
            self.fmu.freeInstance()
            self.fmu = None
        shutil.rmtree(self.dir, ignore_errors=True)


@pytest.fixture
def native():
    made = []

    def make(name, fmi=2, **kw):
        s = Native(name, fmi, **kw)
        made.append(s)
        return s

    yield make
    for s in made:
        s.close()




# --- the order the two xdist workers take the files in (pyproject addopts: --dist loadfile
# --no-loadscope-reorder) ----------------------------------------------------------------------------
# A worker takes the next file when it is nearly through its own, so the longest files go first and
# the short ones fill the end (longest first, the classic list-scheduling rule); xdist's own order
# (most tests first) started test_flare.py, the longest file, in the middle of the run.  Ranked by
# the per-file sums of a --durations=0 run of the whole suite (2026-12-25, 2 workers); the files not
# named follow in collection order.  The order changes no result: each file still runs whole, in
# its own order, on one worker.
LONG_FILES_FIRST = (
    "test_flare.py", "test_external_tools.py", "test_fast_path.py", "test_turbulence.py", "test_robust.py",
    "test_master.py", "test_six_dof_descent.py", "test_inflow_johnson.py", "test_six_dof.py", "test_fmus.py",
    "test_studies_stability.py", "test_studies_inflow.py", "test_studies_flare.py", "test_studies_sweeps.py",
    "test_footprint.py", "test_trade.py", "test_stability_flap.py", "test_closed_loop.py",
    "test_stability_map.py", "test_six_dof_compiled.py", "test_cosim_wind.py", "test_studies_verification.py",
    "test_studies_ga.py", "test_studies_closed_loop.py", "test_studies.py",
)


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(LONG_FILES_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))   # stable: a file keeps its order


# --- cached references (tests/reference_cache.py) -------------------------------------------------
def pytest_addoption(parser):
    parser.addoption("--regenerate-references", action="store_true", default=False,
                     help="recompute the cached slow references under tests/references/ (numpy "
                          "LSODA descents, the paper's reproduction table), compare each with the old "
                          "value and write it; a change beyond tests/reference_cache.py's "
                          "REGENERATE_RTOL fails unless the reference is named with --accept-reference")
    parser.addoption("--accept-reference", action="append", default=[], metavar="NAME",
                     help="with --regenerate-references: accept a change of this reference (its file "
                          "name without .json; comma-separated, repeatable, shell patterns like "
                          "'numpy-descent-*')")


def pytest_configure(config):
    import os

    if config.getoption("--regenerate-references"):
        os.environ["AUTOROTATION_REGENERATE_REFERENCES"] = "1"
    names = [n for a in config.getoption("--accept-reference") for n in a.split(",") if n]
    if names and not config.getoption("--regenerate-references"):
        raise pytest.UsageError("--accept-reference needs --regenerate-references")
    os.environ["AUTOROTATION_ACCEPT_REFERENCES"] = ",".join(names)


def pytest_terminal_summary(terminalreporter):
    """The references whose (accepted) change --regenerate-references wrote: old against new."""
    try:
        from reference_cache import ACCEPTED
    except ImportError:
        return
    for name, diff in ACCEPTED:
        terminalreporter.write_line(f"reference {name} changed (accepted):")
        for p, a, b in diff:
            terminalreporter.write_line(f"  {p}: old {a!r} -> new {b!r}")
