"""The component FMUs in external FMI tools: libcosim (Open Simulation Platform, via libcosimpy),
the SSP package fmus/descent.ssp (libcosim, fmpy.ssp), a plain C host (tests/hosts/fmi2_host.c:
Linux with gcc, and win64 with mingw-w64 under wine) and fmu-manipulation-toolbox's checker.

libcosim's fixed-step algorithm is a Jacobi scheme: every slave steps [t, t + H] on the outputs of
the others as they are at t (the rotor's thrust of the step start, evaluated at the previous step's
V_c; the atmosphere at h(t - H)), where our master (Gauss-Seidel, atmosphere -> rotor -> body) hands
the body the thrust at the step end, at V_c = v(t), and every FMU the atmosphere at h(t).  Both
schemes are first order in H with opposite lags: with the plain connections libcosim landed 0.054 %
before our master at H = 0.05 s (202.020 s against 202.130 s), of which 0.013 % from the deployment
transient, 0.029 % from the stall exit near 68 s and 0.012 % from the atmosphere's lag.  descent.ssp
now also connects where the rotor's and the atmosphere's outputs are evaluated, with their
derivatives (build_tools/build_ssp.py, issue 30), so the body and the rotor hold what our master
gives them: libcosim, ecos and OMSimulator must land within TIME_TOL = 0.01 % of our master's
touchdown time at the same step (measured: +0.0024 % libcosim, -0.0005 % OMSimulator) and
SPEED_TOL = 0.05 % of its speed; TOL = 0.2 % stays for the fast path (another integration) and
the hand-wired runs.

The C host runs our master's own fixed-step Gauss-Seidel loop (same order of calls, same
arithmetic) on the same FMU binaries, so it must give our master's numbers to the last bits:
C_TOL = 1e-12 relative (measured: bit-identical touchdown time and speed, and the same number of
steps, at H = 0.05 and 0.1 s, with and without the flare).  Under wine the win64 binaries
(x86_64-w64-mingw32-gcc, another C runtime and its libm) must give the Linux numbers to
WINE_TOL = 1e-9 relative, the agreement the issue asks of the native FMUs with the Python core:
a libm may round exp/pow/atan differently in the last bit, and a 4,500-step descent may amplify
that by a few orders of magnitude but not to 1e-9 (measured under wine 8.0: bit-identical too).

libcosim runs in this process; ``autorotation`` is imported first so that pythonfmu FMUs (if
fmus/ still holds them) use this package.  Everything that can crash at process exit runs in a
subprocess: the SSP without a step size (a segfault there must fail the test, not kill pytest)
and every C host.
"""
from __future__ import annotations

import gc
import math
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import autorotation  # noqa: F401  (before any FMU)
from autorotation.simulation.descent import Design, Scenario, simulate_descent
from autorotation.fmi.master import COMPONENTS, default_fmu_dir, simulate_cosim

ROOT = Path(__file__).resolve().parents[1]
FMUS = default_fmu_dir()  # fmus/, or $AUTOROTATION_FMU_DIR as for the master
SSP = FMUS / "descent.ssp"
H = 0.05
TOL = 2e-3
NS = 1_000_000_000

libcosim = pytest.importorskip("libcosimpy")
pytestmark = pytest.mark.skipif(not all((FMUS / f"{c}.fmu").is_file() for c in COMPONENTS),
                                reason="component FMUs not built (build_tools/build_fmus.py)")

sys.path.insert(0, str(ROOT / "build_tools"))
import build_ssp  # noqa: E402

sys.path.insert(0, str(ROOT / "tests" / "hosts"))
import fmi2_host  # noqa: E402

C_TOL = 1e-12
WINE_TOL = 1e-9
# descent.fmu integrates adaptively (Dormand-Prince / ROS34PW2 with error control and Brent's event
# location): a last-bit difference of mingw's libm changes the accepted step sizes, so its touchdown
# moves by far more than the fixed-step components' (measured under wine 8.0: 6.7e-7 in the touchdown
# time, 7e-10 in the speed; with the radial flow's friction drag, whose Re**-0.2 takes mingw's pow, in
# the 8 m/s wind 1.37e-6 in the time, 1.5e-7 in the speed).  2e-6: twice issue 30's 1e-6 for
# descent.fmu against the compiled descent, a step-size sensitivity, not a model difference.
WINE_DESCENT_TOL = 2e-6
INSTALL_WINE = ("needs wine and mingw-w64: on Debian/Ubuntu `apt-get install -y "
                "--no-install-recommends gcc-mingw-w64-x86-64 wine wine64` (.ci/run does this)")

CONNECTIONS = build_ssp.CONNECTIONS
SCENARIO = build_ssp.SSP_SCENARIO  # the SSP's bindings, all different from the FMUs' defaults
SPEED_TOL = 5e-4  # issue 21: every tool's touchdown speed within 0.05 % of our master's at 0.05 s
TIME_TOL = 1e-4   # issue 30: every tool's touchdown time within 0.01 % of our master's at 0.05 s


def _quiet():
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)


def run_libcosim(execution, t_max=400.0):
    """Run until the body has landed; touchdown (time, speed), h and v sampled every 10 s."""
    from libcosimpy.CosimObserver import CosimObserver

    idx = {i.name.decode(): i.index for i in execution.slave_infos()}
    vr = {n: {v.name.decode(): v.reference for v in execution.slave_variables(i)}
          for n, i in idx.items()}
    obs = CosimObserver.create_last_value()
    execution.add_observer(obs)
    b = idx["body"]
    samples, t = [], 0.0
    while t < t_max:
        t += 10.0
        assert execution.simulate_until(int(round(t * NS))), execution.status()
        h, v = obs.last_real_values(b, [vr["body"]["h"], vr["body"]["v"]])
        samples.append((t, h, v))
        if obs.last_boolean_values(b, [vr["body"]["touched_down"]])[0]:
            break
    t_td, v_td = obs.last_real_values(b, [vr["body"]["touchdown_time"],
                                          vr["body"]["touchdown_speed"]])
    landed = obs.last_boolean_values(b, [vr["body"]["touched_down"]])[0]
    del obs
    return dict(landed=landed, touchdown_time_s=t_td, touchdown_speed_m_s=v_td,
                samples=np.array(samples))


@pytest.fixture(scope="module")
def master_fixed():
    return simulate_cosim(Design(), SCENARIO, fixed_step=H)


@pytest.fixture(scope="module")
def reference():
    return simulate_descent(Design(), SCENARIO, rtol=1e-8).summary


@pytest.fixture(scope="module")
def libcosim_run():
    """rotor.fmu with our atmosphere.fmu and body.fmu, wired by hand in a libcosim execution."""
    return _libcosim_by_hand(SCENARIO)


def _libcosim_by_hand(scenario):
    """The three FMUs wired as descent.ssp (CONNECTIONS, build_ssp.bindings of ``scenario``) in a
    libcosim execution at H, run to the touchdown (run_libcosim)."""
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    _quiet()
    ex = CosimExecution.from_step_size(int(round(H * NS)))
    idx, slaves = {}, []
    for c in COMPONENTS:
        s = CosimLocalSlave(fmu_path=str(FMUS / f"{c}.fmu"), instance_name=c)
        slaves.append(s)
        idx[c] = ex.add_local_slave(s)
        assert idx[c] >= 0, c
    variables = {c: {v.name: v for v in read_model_description(str(FMUS / f"{c}.fmu")).modelVariables}
                 for c in COMPONENTS}
    vr = {n: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for n, i in idx.items()}
    for c, params in build_ssp.bindings(variables, Design(), scenario).items():
        for name, value in params.items():
            t = variables[c][name].type
            setter = {"Real": ex.real_initial_value, "Integer": ex.integer_initial_value,
                      "Boolean": ex.boolean_initial_value, "String": ex.string_initial_value}[t]
            assert setter(idx[c], vr[c][name], value), (c, name, value)
    for a, ao, b, bi in CONNECTIONS:
        connect = {"Real": ex.connect_real_variables, "Boolean": ex.connect_boolean_variables}[
            variables[a][ao].type]
        assert connect(idx[a], vr[a][ao], idx[b], vr[b][bi]) == 0, (a, ao, b, bi)
    out = run_libcosim(ex)
    del ex, slaves
    gc.collect()
    return out


# --- (a) libcosim, programmatic ------------------------------------------------------------------
def test_libcosim_lands_like_our_master_at_the_same_fixed_step(libcosim_run, master_fixed, reference):
    lc, m = libcosim_run, master_fixed.summary
    assert lc["landed"]
    for k in ("touchdown_time_s", "touchdown_speed_m_s"):
        assert lc[k] == pytest.approx(m[k], rel=TOL), k
        # and both close to the fast path (first-order coupling error at H = 0.05 s)
        assert lc[k] == pytest.approx(reference[k], rel=1e-3), k
    assert lc["touchdown_speed_m_s"] == pytest.approx(m["touchdown_speed_m_s"], rel=SPEED_TOL)
    assert lc["touchdown_time_s"] == pytest.approx(m["touchdown_time_s"], rel=TIME_TOL)


@pytest.mark.parametrize("t_deploy", [4.01, 4.03])
def test_libcosim_with_the_deployment_inside_a_step_lands_like_our_master(t_deploy):
    """t_deploy between two communication points: our master cuts its step there, libcosim cannot;
    the body's deployment event carries the thrust of [t_deploy, t] into its next step (without it:
    +0.021 % at 4.01 s, +0.011 % at 4.03 s; measured with it: +0.0014 %, +0.0009 %)."""
    import dataclasses

    sc = dataclasses.replace(SCENARIO, t_deploy_s=t_deploy)
    m = simulate_cosim(Design(), sc, fixed_step=H).summary
    lc = _libcosim_by_hand(sc)
    assert lc["landed"]
    assert lc["touchdown_time_s"] == pytest.approx(m["touchdown_time_s"], rel=TIME_TOL)
    assert lc["touchdown_speed_m_s"] == pytest.approx(m["touchdown_speed_m_s"], rel=SPEED_TOL)


def test_libcosim_trajectory_follows_our_master(libcosim_run, master_fixed):
    tb = master_fixed.table
    s = libcosim_run["samples"]
    s = s[s[:, 0] < libcosim_run["touchdown_time_s"]]
    h_m = np.interp(s[:, 0], tb["t"], tb["h"])
    v_m = np.interp(s[:, 0], tb["t"], tb["v"])
    assert np.all(np.abs(s[:, 1] - h_m) < 2.0)  # m; ~0.1 s timing differences at ~10-30 m/s
    quasi_steady = (s[:, 0] >= 50) & (s[:, 0] <= 120)
    assert np.allclose(s[quasi_steady, 2], v_m[quasi_steady], rtol=TOL)


# --- (b) SSP ---------------------------------------------------------------------------------------
def test_descent_ssp_is_up_to_date(tmp_path):
    assert SSP.is_file(), "run build_tools/build_ssp.py"
    fresh = build_ssp.build_ssp(FMUS, tmp_path / "descent.ssp")
    assert fresh.read_bytes() == SSP.read_bytes(), "fmus/descent.ssp is stale: build_tools/build_ssp.py"


def test_descent_ssp_is_valid_ssp_1_0():
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(SSP), validate=True)  # against the SSP 1.0 schema shipped with fmpy
    assert sorted(e.name for e in ssd.system.elements) == sorted(COMPONENTS)
    assert len(ssd.system.connections) == len(CONNECTIONS)


def test_libcosim_runs_the_ssp_like_the_programmatic_setup(libcosim_run):
    from libcosimpy.CosimExecution import CosimExecution

    _quiet()
    ex = CosimExecution.from_ssp_file(str(SSP), step_size=int(round(H * NS)))
    assert ex.num_slaves() == 3
    out = run_libcosim(ex)
    del ex
    gc.collect()
    assert out["landed"]
    for k in ("touchdown_time_s", "touchdown_speed_m_s"):  # same FMUs, values, wiring, algorithm
        assert out[k] == pytest.approx(libcosim_run[k], rel=1e-9), k


SSP_DEFAULT_STEP_SCRIPT = textwrap.dedent("""
    import json, sys
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(sys.argv[1])  # no step size: the SSD's osp:FixedStepAlgorithm
    idx = {i.name.decode(): i.index for i in ex.slave_infos()}
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx["body"])}
    obs = CosimObserver.create_last_value(); ex.add_observer(obs)
    assert ex.step(1)
    first_step_ns = ex.status().current_time
    t = 0
    while t < 400:
        t += 10
        assert ex.simulate_until(int(t * 1e9))
        if obs.last_boolean_values(idx["body"], [vr["touched_down"]])[0]:
            break
    t_td, v_td = obs.last_real_values(idx["body"], [vr["touchdown_time"], vr["touchdown_speed"]])
    landed = bool(obs.last_boolean_values(idx["body"], [vr["touched_down"]])[0])
    rvr = {v.name.decode(): v.reference for v in ex.slave_variables(idx["rotor"])}
    omega_td = obs.last_real_values(idx["rotor"], [rvr["omega"]])[0]
    assert ex.simulate_until(int(400 * 1e9))  # on to the SSD's stop time, 170 s after touchdown
    thrust_end, omega_end = obs.last_real_values(idx["rotor"], [rvr["thrust"], rvr["omega"]])
    print(json.dumps(dict(first_step_ns=first_step_ns, touchdown_time_s=t_td, touchdown_speed_m_s=v_td,
                          landed=landed, autorotation_imported="autorotation" in sys.modules,
                          omega_td=omega_td, omega_end=omega_end, thrust_end=thrust_end)))
    del obs, ex
""")


def test_libcosim_runs_the_ssp_with_its_own_step_size_in_a_fresh_process(tmp_path, libcosim_run,
                                                                         master_fixed):
    """``CosimExecution.from_ssp_file(path)`` without a step size: what an external user does.
    libcosim then takes the algorithm from ssd:DefaultExperiment (osp:FixedStepAlgorithm, 0.05 s)
    and, without it, crashes the process (libcosimpy 0.0.6 dereferences the missing algorithm):
    hence a fresh process, whose crash fails this test instead of killing pytest."""
    import json

    r = subprocess.run([sys.executable, "-c", SSP_DEFAULT_STEP_SCRIPT, str(SSP)], capture_output=True,
                       text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, (f"libcosim process died with status {r.returncode}"
                               + (" (segfault)" if r.returncode == -11 else ""), r.stderr[-2000:])
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["first_step_ns"] == int(round(build_ssp.BASE_STEP * NS)) == int(round(H * NS))
    assert out["landed"]
    # body.touched_down -> rotor.landed: at 400 s the rotor is parked (omega held within the
    # step of the touchdown, no thrust), not an airborne rotor on a landed stage (-5691 N before)
    assert out["thrust_end"] == 0.0
    assert out["omega_end"] == pytest.approx(out["omega_td"], rel=1e-3) and out["omega_end"] > 10.0
    # native FMUs bring no Python; pythonfmu FMUs import their own copy of the package
    assert out["autorotation_imported"] is not _native_fmus()
    for k in ("touchdown_time_s", "touchdown_speed_m_s"):
        # same FMUs, values, wiring, algorithm and step as the hand-wired execution ...
        assert out[k] == pytest.approx(libcosim_run[k], rel=1e-9), k
        # ... and as our master (Jacobi vs Gauss-Seidel, module docstring)
        assert out[k] == pytest.approx(master_fixed.summary[k], rel=TOL), k
    assert out["touchdown_speed_m_s"] == pytest.approx(master_fixed.summary["touchdown_speed_m_s"],
                                                       rel=SPEED_TOL)
    assert out["touchdown_time_s"] == pytest.approx(master_fixed.summary["touchdown_time_s"], rel=TIME_TOL)


def test_the_ssp_without_the_algorithm_annotation_does_not_run_in_libcosim(tmp_path):
    """The control: the same SSP with the osp annotation removed from ssd:DefaultExperiment makes
    ``from_ssp_file(path)`` without a step size fail (libcosimpy 0.0.6: a segfault; a fixed
    libcosimpy could raise instead: either way a non-zero exit), so the annotation is what runs it."""
    import re
    import zipfile

    bare = tmp_path / "descent.ssp"
    with zipfile.ZipFile(SSP) as src, zipfile.ZipFile(bare, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "SystemStructure.ssd":
                text, n = re.subn(r"<ssd:DefaultExperiment([^>]*)>.*?</ssd:DefaultExperiment>",
                                  r"<ssd:DefaultExperiment\1 />", data.decode(), flags=re.S)
                assert n == 1 and "osp:FixedStepAlgorithm" not in text
                data = text.encode()
            dst.writestr(info, data)
    r = subprocess.run([sys.executable, "-c", SSP_DEFAULT_STEP_SCRIPT, str(bare)], capture_output=True,
                       text=True, timeout=300, cwd=tmp_path)
    assert r.returncode != 0, r.stdout[-500:]


def test_descent_ssp_declares_its_units_and_libcosim_algorithm():
    import xml.etree.ElementTree as ET
    import zipfile

    from fmpy import read_model_description

    ns = {"ssd": build_ssp.SSD_NS, "ssc": build_ssp.SSC_NS, "osp": build_ssp.OSP_NS}
    with zipfile.ZipFile(SSP) as zf:
        root = ET.fromstring(zf.read("SystemStructure.ssd"))
    alg = root.findall("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/"
                       "osp:FixedStepAlgorithm", ns)
    assert len(alg) == 1 and float(alg[0].get("baseStepSize")) == build_ssp.BASE_STEP
    # the System's own annotations: OMSimulator's only (its system type; libcosim never looks there)
    sys_ann = root.findall("ssd:System/ssd:Annotations/ssc:Annotation", ns)
    assert [a.get("type") for a in sys_ann] == ["org.openmodelica"]
    master = sys_ann[0].find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster",
                             {"oms": build_ssp.OMS_NS})
    assert float(master.get("stepSize")) == build_ssp.BASE_STEP and master.get("description") == "oms-ma"
    declared = {u.get("name"): {k: int(v) for k, v in u.find("ssc:BaseUnit", ns).attrib.items()}
                for u in root.findall("ssd:Units/ssc:Unit", ns)}
    used = set()
    for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", ns):
        md = read_model_description(str(FMUS / f"{comp.get('name')}.fmu"))
        fmu_units = {u.name: u.baseUnit for u in md.unitDefinitions}
        var = {v.name: v for v in md.modelVariables}
        for con in comp.findall("ssd:Connectors/ssd:Connector", ns):
            real = con.find("ssc:Real", ns)
            if real is None:
                continue
            unit = real.get("unit")
            assert unit == var[con.get("name")].unit, (comp.get("name"), con.get("name"))
            used.add(unit)
            b = fmu_units[unit]  # the SSD's definition is the FMU's
            assert declared[unit] == {k: getattr(b, k) for k in build_ssp.BASE_UNITS
                                      if getattr(b, k)}, unit
    assert used == set(declared) and {"m", "m/s", "N", "kg/m3"} <= used



def _ssd_bindings():
    import xml.etree.ElementTree as ET
    import zipfile

    ns = {"ssd": build_ssp.SSD_NS, "ssv": build_ssp.SSV_NS}
    with zipfile.ZipFile(SSP) as zf:
        root = ET.fromstring(zf.read("SystemStructure.ssd"))
    out = {}
    for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", ns):
        for p in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/"
                              "ssv:ParameterSet/ssv:Parameters/ssv:Parameter", ns):
            (typed,) = list(p)
            out.setdefault(comp.get("name"), {})[p.get("name")] = (typed.tag.split("}")[1], typed.get("value"))
    return out


def test_descent_ssp_bindings_differ_from_the_fmu_defaults_and_need_no_string():
    """Every component has a binding whose value is not the FMU's start value, and no binding is an
    ssv:String (OMSimulator has none): a tool that drops the bindings runs another case."""
    from fmpy import read_model_description

    bound = _ssd_bindings()
    assert set(bound) == set(COMPONENTS)
    differ = {}
    for c, params in bound.items():
        start = {v.name: v.start for v in read_model_description(str(FMUS / f"{c}.fmu")).modelVariables}
        assert all(tag != "String" for tag, _ in params.values()), (c, params)
        differ[c] = sorted(n for n, (tag, value) in params.items()
                           if (float(value) != float(start[n]) if tag == "Real" else value != start[n]))
    assert differ == {"atmosphere": ["atmosphere_model"], "body": ["h0", "mass_factor"],
                      "rotor": ["inflow_model", "mass_model_index", "output_rates", "t_deploy"]}, differ


def test_dropping_the_ssp_bindings_would_change_the_touchdown_far_beyond_the_tolerance(master_fixed):
    default = simulate_cosim(Design(), Scenario(), fixed_step=H).summary
    for k in ("touchdown_time_s", "touchdown_speed_m_s"):
        assert abs(default[k] / master_fixed.summary[k] - 1) > 20 * SPEED_TOL, k


ECOS_SCRIPT = textwrap.dedent("""
    import json, sys
    from ecospy import EcosSimulation
    sim = EcosSimulation(step_size=float(sys.argv[2]), ssp_path=sys.argv[1])
    assert sim.init(parameter_set=sys.argv[3])  # ecos applies SSP parameter sets by name
    while sim.get_time() < 400 and not sim.get_bool("body::touched_down"):
        sim.step(20)
    out = dict(landed=sim.get_bool("body::touched_down"), t=sim.get_time(),
               touchdown_time_s=sim.get_real("body::touchdown_time"),
               touchdown_speed_m_s=sim.get_real("body::touchdown_speed"),
               h0=sim.get_real("body::h0"), t_deploy=sim.get_real("rotor::t_deploy"))
    sim.terminate(); sim.free()
    print("RESULT", json.dumps(out), flush=True)
""")
INSTALL_ECOS = ("needs ecospy (pip install ecospy, in the test extra) and the Debian package libtbb12 "
                "(`apt-get install -y libtbb12`; .ci/run does this): ecospy loads libtbb.so.12")


def test_ecos_runs_the_ssp_with_its_bindings_like_our_master(tmp_path, master_fixed):
    """Vico/ecos (ecospy) loads descent.ssp, applies its parameter set and runs its fixed-step
    (Jacobi) master at 0.05 s: the touchdown speed within 0.05 % of our master's.  In a fresh
    process (ecos loads the FMUs into it; a crash fails this test, not pytest)."""
    import json

    probe = subprocess.run([sys.executable, "-c", "import ecospy"], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"{INSTALL_ECOS} ({probe.stderr.strip().splitlines()[-1] if probe.stderr else ''})")
    r = subprocess.run([sys.executable, "-c", ECOS_SCRIPT, str(SSP), str(H), build_ssp.PARAMETER_SET],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads([x for x in r.stdout.splitlines() if x.startswith("RESULT ")][-1][7:])
    assert out["landed"] and out["h0"] == SCENARIO.h0_m and out["t_deploy"] == SCENARIO.t_deploy_s
    m = master_fixed.summary
    assert out["touchdown_speed_m_s"] == pytest.approx(m["touchdown_speed_m_s"], rel=SPEED_TOL)
    assert out["touchdown_time_s"] == pytest.approx(m["touchdown_time_s"], rel=TIME_TOL)

# --- OMSimulator (built from pinned sources by build_tools/build_omsimulator.sh, outside CI) -----
OMS_C_SCRIPT = textwrap.dedent("""
    import ctypes, json, sys
    lib = ctypes.CDLL(sys.argv[1])
    c, d, b = ctypes.c_char_p, ctypes.c_double, ctypes.c_bool
    lib.oms_setTempDirectory(b"oms-tmp")
    lib.oms_setLogFile(b"oms.log")
    cref = c()
    assert lib.oms_importFile(sys.argv[2].encode(), ctypes.byref(cref)) == 0, "oms_importFile failed"
    model = cref.value
    sysname = model + b"." + model  # the SSD's System is named like the model
    val, flag = d(), b()
    def real(v):
        assert lib.oms_getReal(sysname + b"." + v, ctypes.byref(val)) == 0, v
        return val.value
    def step_to_touchdown(t_end, dt):   # communication points every dt until body.touched_down or t_end
        t = 0.0
        while t < t_end:
            t += dt
            assert lib.oms_stepUntil(model, d(t)) == 0, f"oms_stepUntil({t}) failed"
            assert lib.oms_getBoolean(sysname + b".body.touched_down", ctypes.byref(flag)) == 0
            if flag.value:
                break
    assert lib.oms_instantiate(model) == 0, "oms_instantiate failed"
    assert lib.oms_initialize(model) == 0, "oms_initialize failed"
    step_to_touchdown(400.0, 5.0)
    out = dict(landed=bool(flag.value), touchdown_time_s=real(b"body.touchdown_time"),
               touchdown_speed_m_s=real(b"body.touchdown_speed"), h0=real(b"body.h0"),
               t_deploy=real(b"rotor.t_deploy"), mass_factor=real(b"body.mass_factor"))
    lib.oms_terminate(model)
    lib.oms_delete(model)
    print("RESULT", json.dumps(out), flush=True)
""")


def _omsimulator_prefix():
    """The OMSimulator installation: $OMSIMULATOR_PREFIX or build/omsimulator/install (the
    default of build_tools/build_omsimulator.sh); None if it holds no libOMSimulator."""
    p = Path(os.environ.get("OMSIMULATOR_PREFIX") or ROOT / "build" / "omsimulator" / "install")
    libs = sorted(p.glob("lib*/**/libOMSimulator.so"))
    return (p, libs[0]) if libs else None


def _omsimulator_python_dir(prefix: Path):
    """The folder holding OMSimulator's Python package: lib/ (--lib-only) or lib/<multiarch>/ (the
    full install, beside libOMSimulator.so); None without one."""
    found = sorted(d.parent.parent for d in prefix.glob("lib/**/OMSimulator/__init__.py"))
    return found[0] if found else None


INSTALL_OMS = ("OMSimulator is not built: run build_tools/build_omsimulator.sh (pinned sources, 14 to 30 "
               "min on 2 shared cores; docs/fmi.md) or point $OMSIMULATOR_PREFIX at an installation")


def test_omsimulator_c_api_imports_and_runs_the_ssp_like_our_master(tmp_path, master_fixed):
    """OMSimulator's C API (oms_importFile, oms_instantiate, oms_initialize, oms_stepUntil) on
    descent.ssp: 0 import errors, 0 algebraic-loop reports (true InitialUnknowns dependencies), the
    SSP's non-default bindings applied, and the touchdown speed within 0.05 % of our master's."""
    import json

    found = _omsimulator_prefix()
    if found is None:
        pytest.skip(INSTALL_OMS)
    r = subprocess.run([sys.executable, "-c", OMS_C_SCRIPT, str(found[1]), str(SSP)], capture_output=True,
                       text=True, timeout=600, cwd=tmp_path)
    log = (tmp_path / "oms.log").read_text(errors="replace") if (tmp_path / "oms.log").exists() else ""
    text = log + r.stdout + r.stderr
    assert r.returncode == 0, text[-3000:]
    assert "error:" not in text.lower(), [ln for ln in text.splitlines() if "error" in ln.lower()][:5]
    assert "alg. loop" not in text.lower(), [ln for ln in text.splitlines() if "loop" in ln.lower()][:5]
    out = json.loads([x for x in r.stdout.splitlines() if x.startswith("RESULT ")][-1][7:])
    assert (out["h0"], out["t_deploy"], out["mass_factor"]) == \
        (SCENARIO.h0_m, SCENARIO.t_deploy_s, SCENARIO.mass_factor)
    assert out["landed"]
    m = master_fixed.summary
    assert out["touchdown_speed_m_s"] == pytest.approx(m["touchdown_speed_m_s"], rel=SPEED_TOL)
    assert out["touchdown_time_s"] == pytest.approx(m["touchdown_time_s"], rel=TIME_TOL)

OMS_PY_SCRIPT = textwrap.dedent("""
    import json, sys
    sys.path.insert(0, sys.argv[1])
    from OMSimulator import SSP, CRef
    ssp = SSP(sys.argv[2], temp_dir="oms-py-tmp")
    if sys.argv[3] != "-":  # the Integer twin of atmosphere.model, set through the API
        ssp.setValue(CRef("descent", "atmosphere", "atmosphere_model"), int(sys.argv[3]))
    inst = ssp.instantiate()
    inst.setFixedStepSize(float(sys.argv[4]))
    inst.setStopTime(400.0)
    inst.initialize()
    get = lambda c, v: inst.getValue(CRef("descent", c, v))
    rho0 = get("atmosphere", "rho")
    t = 0.0
    while t < 400.0 and not get("body", "touched_down"):
        t += 5.0
        inst.stepUntil(t)
    print("RESULT", json.dumps(dict(landed=bool(get("body", "touched_down")), rho0=rho0,
                                    touchdown_time_s=get("body", "touchdown_time"),
                                    touchdown_speed_m_s=get("body", "touchdown_speed"))), flush=True)
    inst.terminate()
""")


def _run_oms_python(tmp_path, atmosphere_model="-"):
    import json

    found = _omsimulator_prefix()
    package = _omsimulator_python_dir(found[0]) if found else None
    if package is None:
        pytest.skip(INSTALL_OMS)
    r = subprocess.run([sys.executable, "-c", OMS_PY_SCRIPT, str(package), str(SSP), atmosphere_model,
                        str(H)], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, (r.returncode, (r.stdout + r.stderr)[-3000:])
    assert "alg. loop" not in (r.stdout + r.stderr).lower()
    return json.loads([x for x in r.stdout.splitlines() if x.startswith("RESULT ")][-1][7:])


def test_omsimulator_python_api_runs_the_ssp_like_our_master(tmp_path, master_fixed):
    out = _run_oms_python(tmp_path)
    assert out["landed"]
    m = master_fixed.summary
    assert out["touchdown_speed_m_s"] == pytest.approx(m["touchdown_speed_m_s"], rel=SPEED_TOL)
    assert out["touchdown_time_s"] == pytest.approx(m["touchdown_time_s"], rel=TIME_TOL)


def test_omsimulator_python_api_selects_the_atmosphere_by_its_integer_twin(tmp_path):
    """The workaround for the reserved name (docs/fmi.md): atmosphere_model = 1 through the API gives
    the ISA at the start height (our physics core's value), where the String model would crash it."""
    from autorotation.physics.atmosphere import get_atmosphere

    isa = _run_oms_python(tmp_path, "1")["rho0"]
    assert isa == pytest.approx(float(get_atmosphere("isa")(SCENARIO.h0_m).rho), rel=1e-12)
    assert abs(isa / float(get_atmosphere("thesis")(SCENARIO.h0_m).rho) - 1) > 1e-3


def test_omsimulator_reports_an_algebraic_loop_without_initial_unknown_dependencies(tmp_path):
    """The control of the 0-loop test: the same FMUs with the InitialUnknowns' dependencies removed
    from their model descriptions make OMSimulator report 'Alg. loop'."""
    import re
    import zipfile

    found = _omsimulator_prefix()
    if found is None:
        pytest.skip(INSTALL_OMS)
    fmus = tmp_path / "fmus"
    fmus.mkdir()
    for c in COMPONENTS:
        with zipfile.ZipFile(FMUS / f"{c}.fmu") as src, zipfile.ZipFile(fmus / f"{c}.fmu", "w") as dst:
            for info in src.infolist():
                data = src.read(info)
                if info.filename == "modelDescription.xml":
                    text = data.decode()
                    head, init = text.split("<InitialUnknowns>")
                    data = (head + "<InitialUnknowns>" + re.sub(r' dependencies="[^"]*"', "", init)).encode()
                dst.writestr(info, data)
    ssp = build_ssp.build_ssp(fmus, fmus / "descent.ssp")
    r = subprocess.run([sys.executable, "-c", OMS_C_SCRIPT, str(found[1]), str(ssp)], capture_output=True,
                       text=True, timeout=600, cwd=tmp_path)
    assert "Alg. loop" in (tmp_path / "oms.log").read_text(errors="replace") + r.stdout + r.stderr

def _omsimulator_exe():
    found = _omsimulator_prefix()
    exe = [p for p in ((found[0] / "bin" / "OMSimulator") if found else None,
                       ROOT / "build" / "omsimulator" / "build" / "src" / "OMSimulator" / "OMSimulator")
           if p is not None and p.is_file()]
    if not exe:
        pytest.skip(INSTALL_OMS + " (with the command line: without --lib-only)")
    return exe[0]


def _run_oms_command_line(tmp_path, *flags):
    """``OMSimulator [flags] --resultFile=descent_res.csv descent.ssp`` in tmp_path: (output, the
    result table's last row by variable name)."""
    import csv
    import re

    shutil.copyfile(SSP, tmp_path / "descent.ssp")
    r = subprocess.run([str(_omsimulator_exe()), *flags, "--resultFile=descent_res.csv", "descent.ssp"],
                       capture_output=True, text=True, timeout=600, cwd=tmp_path)
    text = r.stdout + r.stderr
    assert r.returncode == 0, text[-3000:]
    # its summary ("info: N warnings", "info: N errors") is printed only when there is something
    assert not re.search(r"^error:|^info:\s+[1-9]\d* errors", text, re.M), text[-3000:]
    assert "alg. loop" not in text.lower(), text[-3000:]
    with open(tmp_path / "descent_res.csv", newline="") as f:
        rows = list(csv.reader(f))
    last = {name.removeprefix("descent.descent."): float(x) for name, x in zip(rows[0], rows[-1])}
    return text, last


def test_omsimulator_command_line_runs_the_shipped_ssp_like_our_master(tmp_path, master_fixed):
    """The command docs/fmi.md gives, ``OMSimulator --stopTime=400 descent.ssp`` (its own stop
    time, default 1 s, replaces the SSD's): exit 0, 0 errors, no schema warning (the install tree
    puts the schemas where neither the library nor the executable looks:
    build_tools/build_omsimulator.sh copies them there), and the touchdown of our master."""
    text, last = _run_oms_command_line(tmp_path, "--stopTime=400")
    assert "could not load the ssd schema" not in text, (
        "OMSimulator found no SSD schema: copy <prefix>/lib/<multiarch>/OMSimulator/schema to "
        "<prefix>/bin/schema and <prefix>/lib/<multiarch>/schema (build_tools/build_omsimulator.sh does)")
    assert last["time"] == 400.0 and last["body.touched_down"] == 1.0
    m = master_fixed.summary
    assert last["body.touchdown_speed"] == pytest.approx(m["touchdown_speed_m_s"], rel=SPEED_TOL)
    assert last["body.touchdown_time"] == pytest.approx(m["touchdown_time_s"], rel=TIME_TOL)


def test_omsimulator_command_line_without_stop_time_runs_one_second(tmp_path):
    """The trap docs/fmi.md names: without --stopTime the command line runs 1 s (its default),
    ignoring the SSD's DefaultExperiment (0 .. 400 s), and still exits 0 without an error."""
    _, last = _run_oms_command_line(tmp_path)
    assert last["time"] == 1.0 and last["body.touched_down"] == 0.0 and last["body.h"] > 2400.0


def test_omsimulator_command_line_runs_descent_fmu_to_the_compiled_touchdown(tmp_path):
    """`OMSimulator descent.fmu --stopTime=400` (the pythonfmu descent.fmu was Fatal there: `cannot load
    DescentCosimPython.so`): exit 0 and, in its result file, the touchdown speed within 0.05 % of
    simulate_descent's (issue 30's target).  Not run where OMSimulator is not built."""
    import csv as csv_module

    exe = _omsimulator_exe()
    shutil.copyfile(FMUS / "descent.fmu", tmp_path / "descent.fmu")
    r = subprocess.run([str(exe), "descent.fmu", "--stopTime=400", "--resultFile=descent_res.csv"],
                       capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, (r.stdout + r.stderr)[-3000:]
    with open(tmp_path / "descent_res.csv") as f:
        rows = list(csv_module.DictReader(f))
    col = next(k for k in rows[0] if k.endswith("touchdown_speed"))
    ref = simulate_descent(Design(), Scenario(flare_height_m=20.0)).summary["touchdown_speed_m_s"]
    assert float(rows[-1][col]) == pytest.approx(ref, rel=5e-4), rows[-1]


class SimulateSspZeroStart(Exception):
    """fmpy's simulate_ssp fed a component all-zero inputs at t = 0, which it rejected."""


@pytest.mark.xfail(strict=True, raises=SimulateSspZeroStart,
                   reason="fmpy 0.3.32's simulate_ssp starts every connector at 0.0 (connections applied after "
                          "the step, no SSD parameter bindings): rotor/body reject rho = 0, g = 0 at the first doStep")
def test_fmpy_simulate_ssp(libcosim_run):
    """fmpy 0.3.32's simulate_ssp initialises every connector to 0.0 and copies outputs to inputs
    only after each step, so the first doStep of every component runs on inputs of 0; our rotor and
    body reject rho = 0 and g = 0 (fmi2Discard, by design) -- and simulate_ssp applies no SSD
    parameter bindings either.  A strict xfail: the test checks that exactly this happens (any other
    failure is a failure) and raises SimulateSspZeroStart; a future fmpy that runs the system makes
    it pass, compared with libcosim, and the strict xfail then fails the suite: drop the mark."""
    import fmpy.ssp.simulation as fs
    from fmpy.fmi1 import FMICallException

    seen = []
    original = fs.do_step

    def recording_do_step(component, time, step_size):
        seen.append((component.name, time, {c.name: c.value for c in component.connectors
                                             if c.kind == "input"}))
        return original(component, time, step_size)

    fs.do_step = recording_do_step
    try:
        result = fs.simulate_ssp(str(SSP), stop_time=240.0, step_size=H)
    except FMICallException as e:
        name, time, inputs = seen[-1]
        assert e.status in (2, 3) and time == 0.0, (e, seen[-1])  # fmi2Discard or fmi2Error
        assert name in ("rotor", "body") and all(v == 0.0 for v in inputs.values()), seen[-1]
        raise SimulateSspZeroStart(f"fmpy.ssp.simulate_ssp cannot run this system: its first step feeds {name}.fmu "
                                   f"all-zero inputs {sorted(inputs)} (connectors start at 0.0, connections are "
                                   f"applied after the step), which the component rejects (fmi2Discard/fmi2Error)") from e
    finally:
        fs.do_step = original
    h = result["body.h"]
    landed = np.flatnonzero(h <= 0.0)
    assert len(landed), "no touchdown within 240 s"
    assert result["time"][landed[0]] == pytest.approx(libcosim_run["touchdown_time_s"], abs=2 * H)


# --- (c) a plain C host, (d) its win64 build under wine --------------------------------------------
def _native_fmus() -> bool:
    """True if fmus/rotor.fmu's linux64 binary is a native FMU (no libpython dependence)."""
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        unzipped = fmi2_host.unzip_fmu(FMUS / "rotor.fmu", Path(d))
        so = fmi2_host.binary_of(FMUS / "rotor.fmu", unzipped)
        return so.is_file() and not fmi2_host.depends_on_libpython(so)


NOT_NATIVE = ("fmus/rotor.fmu is a pythonfmu FMU (its binary needs libpython in the host); the plain "
              "C host runs the native FMUs (build_tools/build_fmus.py)")


@pytest.fixture(scope="module")
def c_host(tmp_path_factory):
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("needs a C compiler (apt-get install gcc)")
    if not _native_fmus():
        pytest.skip(NOT_NATIVE)
    d = tmp_path_factory.mktemp("c_host")
    return fmi2_host.compile_host(d / "fmi2_host", cc), d


def _run(cmd, env, timeout=120):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env,
                       timeout=timeout)
    assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
    return r.stdout.split()


SCENARIOS = {"no-flare": Scenario(), "flare": Scenario(flare_height_m=20.0, flare_theta_rad=0.0)}


@pytest.fixture(scope="module")
def c_descent(c_host):
    """{scenario: (config, host output)} of a descent at H in the Linux C host."""
    exe, d = c_host
    out = {}
    for name, sc in SCENARIOS.items():
        cfg = fmi2_host.write_config(d / f"descent-{name}.cfg", FMUS, d / f"fmus-{name}",
                                     scenario=sc, options=fmi2_host.descent_options(scenario=sc, step=H))
        out[name] = cfg, _run([exe, "descent", cfg], fmi2_host.clean_env())
    return out


def test_c_host_runs_rotor_fmu_with_no_python_in_its_process(c_host):
    """rotor.fmu's linux64 binary, dlopen'ed by a C program with a clean environment (no
    LD_PRELOAD, no PYTHON*), spins the rotor up exactly as fmpy does in this process."""
    from autorotation.fmi.master import Component, _LogSink

    exe, d = c_host
    cfg = fmi2_host.write_config(d / "rotor.cfg", FMUS, d / "fmus-rotor", components=("rotor",),
                                 options=fmi2_host.SPIN_UP_INPUTS)
    so = fmi2_host.binary_of(FMUS / "rotor.fmu", d / "fmus-rotor" / "rotor")
    if shutil.which("ldd"):
        for binary in (exe, so):
            deps = subprocess.run(["ldd", str(binary)], capture_output=True, text=True).stdout
            assert "python" not in deps.lower(), deps
    env = fmi2_host.clean_env()
    assert not any(k.startswith(("LD_", "PYTHON")) for k in env)
    omega, thrust = map(float, _run([exe, "rotor", cfg], env))
    c = Component("rotor", FMUS / "rotor.fmu", _LogSink(), lambda: 0.0)
    try:
        c.initialize()
        for n, v in fmi2_host.SPIN_UP_INPUTS.items():
            c.set(n, v)
        c.set("deployed", True)
        t = 0.0
        for _ in range(20):
            c.do_step(t, 0.1)
            t += 0.1
        assert omega == pytest.approx(c.get("omega"), rel=C_TOL) and omega > 5.0  # rad/s after 2 s (from rest)
        assert thrust == pytest.approx(c.get("thrust"), rel=C_TOL) and thrust > 1.0
    finally:
        c.free()


@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
def test_c_host_descent_lands_like_our_master_at_the_same_fixed_step(c_descent, scenario):
    """atmosphere + rotor + body in the C host (our master's fixed-step Gauss-Seidel loop, written
    again in C) against our master at the same step: same binaries, same calls -> C_TOL."""
    m = simulate_cosim(Design(), SCENARIOS[scenario], fixed_step=H).summary
    t_td, v_td, n = c_descent[scenario][1]
    assert int(n) == m["n_steps_accepted"]
    assert float(t_td) == pytest.approx(m["touchdown_time_s"], rel=C_TOL)
    assert float(v_td) == pytest.approx(m["touchdown_speed_m_s"], rel=C_TOL)
    assert 150.0 < float(t_td) < 300.0 and 1.0 < float(v_td) < 20.0  # a real descent, not a stub


def test_c_host_descent_exits_with_status_0_in_20_of_20_runs(c_host, c_descent):
    """20 fresh processes, each loading, running, freeing and unloading the three FMUs and then
    returning from main (static destructors and exit handlers run): no crash at exit, and the
    same bits every time."""
    exe, _ = c_host
    cfg, first = c_descent["no-flare"]
    runs = [subprocess.run([str(exe), "descent", str(cfg)], capture_output=True, text=True,
                           env=fmi2_host.clean_env(), timeout=120) for _ in range(20)]
    assert [r.returncode for r in runs] == [0] * 20, [r.stderr[-300:] for r in runs if r.returncode]
    assert all(r.stdout.split() == first for r in runs)


WHOLE = [{}, {"flare_height": 0.0}, {"wind_speed": 8.0, "wind_profile": "constant"}, {"stage_mass": 50.0, "v0": 30.0}]


def _whole_config(d: Path, tag: str, values: dict, style: str = "posix") -> Path:
    return fmi2_host.write_config(d / f"whole-{tag}.cfg", FMUS, d / f"fmus-whole-{tag}", components=("descent",),
                                  options={"step": 0.5}, style=style, extra_params={"descent": values})


@pytest.mark.parametrize("values", WHOLE, ids=lambda v: "-".join(map(str, v.values())) or "default")
def test_c_host_runs_descent_fmu_alone_with_no_python_to_the_compiled_touchdown(c_host, values):
    """descent.fmu (native since issue 30) in the plain C host, clean environment: the step that
    lands is fmi2Discard with fmi2Terminated, fmi2LastSuccessfulTime the touchdown, which is
    simulate_descent's to 1e-6 (the pythonfmu one could not load here: DescentCosimPython.so needed
    _Py_NoneStruct); exit 0 after freeing and unloading."""
    from test_descent_fmu import reference

    exe, d = c_host
    tag = "-".join(map(str, values.values())) or "default"
    t_td, v_td, lst, n = _run([exe, "whole", _whole_config(d, tag, values)], fmi2_host.clean_env())
    ref = reference(values)
    assert float(t_td) == float(lst) and int(n) == math.ceil(float(t_td) / 0.5)
    assert float(t_td) == pytest.approx(ref["touchdown_time_s"], rel=1e-6)
    assert float(v_td) == pytest.approx(ref["touchdown_speed_m_s"], rel=1e-6)


@pytest.fixture(scope="module")
def wine_host(tmp_path_factory, c_host):
    wine, mingw = fmi2_host.find_wine()
    if wine is None or mingw is None:
        pytest.skip(f"{INSTALL_WINE}; found wine={wine}, mingw={mingw}")
    d = tmp_path_factory.mktemp("wine_host")
    exe = fmi2_host.compile_host(d / "fmi2_host.exe", mingw)
    env = fmi2_host.wine_env(d / "prefix")
    # the first start creates the prefix (~15 s); a failure here is a broken wine, not our FMUs
    r = subprocess.run([wine, str(exe)], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 2 and "usage" in r.stderr, (r.returncode, r.stderr[-2000:])
    yield wine, exe, d, env
    wineserver = shutil.which("wineserver") or "/usr/lib/wine/wineserver"
    if os.path.exists(wineserver):  # this prefix's server only
        subprocess.run([wineserver, "-k"], env=env, capture_output=True, timeout=60)


def test_win64_binaries_under_wine_give_the_linux_numbers(wine_host, c_host, c_descent):
    """The mingw-built host under wine loads each FMU's win64 binary with LoadLibrary: the rotor
    spin-up and both descents give the Linux C host's numbers to WINE_TOL (different compiler
    target and C runtime: libm results may differ in the last bit; measured: bit-identical)."""
    wine, exe, d, env = wine_host
    linux_exe, ld = c_host
    cfg = fmi2_host.write_config(d / "rotor.cfg", FMUS, d / "fmus-rotor", components=("rotor",),
                                 options=fmi2_host.SPIN_UP_INPUTS, style="wine")
    win = list(map(float, _run([wine, exe, "rotor", fmi2_host.wine_path(cfg)], env, timeout=300)))
    lcfg = fmi2_host.write_config(ld / "rotor-l.cfg", FMUS, ld / "fmus-rotor-l", components=("rotor",),
                                  options=fmi2_host.SPIN_UP_INPUTS)
    lin = list(map(float, _run([linux_exe, "rotor", lcfg], fmi2_host.clean_env())))
    assert win == pytest.approx(lin, rel=WINE_TOL) and lin[0] > 5.0
    # the rotor in oblique flow (the generated azimuth loop), without and with the blade tip loss:
    # the same numbers, and not the axial ones
    for extra in ({"V_h_x": 6.0, "V_h_y": -2.0}, {"V_h_x": 6.0, "V_h_y": -2.0, "blade_tip_loss": 0.97}):
        tag = "-tip" if "blade_tip_loss" in extra else ""
        cfg = fmi2_host.write_config(d / f"oblique{tag}.cfg", FMUS, d / f"fmus-oblique{tag}", components=("rotor",),
                                     options=fmi2_host.SPIN_UP_INPUTS, style="wine", extra_params={"rotor": extra})
        win_o = list(map(float, _run([wine, exe, "rotor", fmi2_host.wine_path(cfg)], env, timeout=300)))
        lcfg = fmi2_host.write_config(ld / f"oblique{tag}-l.cfg", FMUS, ld / f"fmus-oblique{tag}-l",
                                      components=("rotor",), options=fmi2_host.SPIN_UP_INPUTS,
                                      extra_params={"rotor": extra})
        lin_o = list(map(float, _run([linux_exe, "rotor", lcfg], fmi2_host.clean_env())))
        assert win_o == pytest.approx(lin_o, rel=WINE_TOL) and abs(lin_o[1] / lin[1] - 1) > 1e-3, (extra, lin, lin_o)
    for name, sc in SCENARIOS.items():
        wcfg = fmi2_host.write_config(d / f"descent-{name}.cfg", FMUS, d / f"fmus-{name}", scenario=sc,
                                      options=fmi2_host.descent_options(scenario=sc, step=H),
                                      style="wine")
        t_w, v_w, n_w = _run([wine, exe, "descent", fmi2_host.wine_path(wcfg)], env, timeout=300)
        t_l, v_l, n_l = c_descent[name][1]
        rel = (abs(float(t_w) / float(t_l) - 1), abs(float(v_w) / float(v_l) - 1))
        assert int(n_w) == int(n_l), name
        assert max(rel) <= WINE_TOL, (name, rel)


def test_win64_descent_fmu_under_wine_gives_the_linux_touchdown(wine_host, c_host):
    """descent.fmu's win64 binary (the pythonfmu one imported python3.dll) under wine, through the
    mingw-built host and a file:///Z:/... resource URI: the Linux C host's touchdown to WINE_TOL."""
    wine, exe, d, env = wine_host
    linux_exe, ld = c_host
    for values in (WHOLE[0], WHOLE[2]):
        tag = "-".join(map(str, values.values())) or "default"
        win = list(map(float, _run([wine, exe, "whole", fmi2_host.wine_path(_whole_config(d, tag, values, "wine"))],
                                   env, timeout=300)))
        lin = list(map(float, _run([linux_exe, "whole", _whole_config(ld, tag + "-l", values)],
                                   fmi2_host.clean_env())))
        assert win == pytest.approx(lin, rel=WINE_DESCENT_TOL) and 200.0 < lin[0] < 300.0, (values, win, lin)


# --- (e) fmu-manipulation-toolbox's checker --------------------------------------------------------
ALL_FMUS = sorted(FMUS.glob("*.fmu")) + sorted((FMUS / "fmi3").glob("*.fmu"))


def _fmutool():
    pytest.importorskip("fmu_manipulation_toolbox",
                        reason="pip install fmu-manipulation-toolbox (in the test extra)")
    exe = Path(sys.executable).parent / "fmutool"
    return [str(exe)] if exe.is_file() else [sys.executable, "-c", "import sys; from "
                                             "fmu_manipulation_toolbox.cli.fmutool import fmutool; "
                                             "sys.exit(fmutool())"]


@pytest.mark.parametrize("fmu", ALL_FMUS, ids=lambda p: str(p.relative_to(FMUS)))
def test_fmutool_check_passes(fmu):
    """``fmutool -input X.fmu -check``: the FMI 2.0 / 3.0 XSD schema and the semantic rules the
    schema cannot express (causality/variability/initial combinations, ModelStructure)."""
    from fmpy import read_model_description

    version = read_model_description(str(fmu)).fmiVersion
    assert version == ("3.0" if fmu.parent.name == "fmi3" else "2.0")
    r = subprocess.run([*_fmutool(), "-input", str(fmu), "-check"], capture_output=True, text=True,
                       timeout=120)
    log = r.stdout + r.stderr
    assert r.returncode == 0, log[-3000:]
    assert f"seems to be compliant with FMI-{version}" in log, log[-3000:]
    assert f"No semantic error against the FMI-{version[0]} standard" in log, log[-3000:]


def test_fmutool_check_catches_a_broken_model_description(tmp_path):
    """The checker is not a rubber stamp: an output turned into a local (still listed in
    ModelStructure/Outputs) fails the check."""
    import re
    import zipfile

    broken = tmp_path / "rotor.fmu"
    with zipfile.ZipFile(FMUS / "rotor.fmu") as src, zipfile.ZipFile(broken, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "modelDescription.xml":
                text, n = re.subn(r'(name="thrust"[^>]*?)causality="output"', r'\1causality="local"',
                                  data.decode(), count=1)
                if n == 0:
                    text, n = re.subn(r'causality="output"([^>]*?name="thrust")', r'causality="local"\1',
                                      data.decode(), count=1)
                assert n == 1
                data = text.encode()
            dst.writestr(info, data)
    r = subprocess.run([*_fmutool(), "-input", str(broken), "-check"], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode != 0 and "error" in (r.stdout + r.stderr).lower()


# --- closed_loop.ssp (issue 28): controller.fmu in the loop, in OMSimulator ----------------------
# descent.ssp's import (up to the instantiation), then the parameters set from the command line
OMS_CLOSED_LOOP_SCRIPT = OMS_C_SCRIPT.split("assert lib.oms_instantiate")[0] + textwrap.dedent("""
    for spec in sys.argv[3:]:   # kind:component.variable=value before instantiation
        kind, rest = spec.split(":", 1)
        name, value = rest.split("=")
        ref = sysname + b"." + name.encode()
        ok = {"r": lambda: lib.oms_setReal(ref, d(float(value))), "i": lambda: lib.oms_setInteger(ref, ctypes.c_int(int(value))),
              "b": lambda: lib.oms_setBoolean(ref, b(value == "1"))}[kind]()
        assert ok == 0, name
    assert lib.oms_instantiate(model) == 0, "oms_instantiate failed"
    assert lib.oms_initialize(model) == 0, "oms_initialize failed"
    step_to_touchdown(30.0, 0.5)
    out = dict(landed=bool(flag.value), touchdown_speed_m_s=real(b"body.touchdown_speed"),
               touchdown_time_s=real(b"body.touchdown_time"))
    lib.oms_terminate(model)
    lib.oms_delete(model)
    print("RESULT", json.dumps(out), flush=True)
""")


def test_omsimulator_runs_the_closed_loop_ssp_like_our_master(tmp_path):
    """closed_loop.ssp in OMSimulator's C API: no error, no algebraic loop (controller.theta depends
    on the states h, v, omega only), and with perfect sensors and an ideal servo (set through the
    API) the tracking flare lands within 0.005 m/s and 0.05 s of controller.fmu under our master
    (measured: 0.012824 against 0.012613 m/s, 7.53470 against 7.53486 s); with the SSP's nominal
    sensors it lands too, under 2 m/s (0.492 m/s at seed 0)."""
    import json

    from autorotation.control.closed_loop import actuator as act
    from autorotation.control.closed_loop.cosim import simulate_closed_loop_cosim

    ssp = FMUS / "closed_loop.ssp"
    found = _omsimulator_prefix()
    if found is None:
        pytest.skip(INSTALL_OMS)
    if not ssp.is_file():
        pytest.skip("fmus/closed_loop.ssp not built (python build_tools/build_ssp.py --closed-loop)")
    ideal = dict(perfect_sensors=True, servo_rate_limit=act.IDEAL.rate_limit_deg_s,
                 servo_bandwidth=act.IDEAL.bandwidth_hz, servo_deadband=act.IDEAL.deadband_deg,
                 servo_theta_min=act.IDEAL.theta_min_deg, servo_theta_max=act.IDEAL.theta_max_deg)
    args = [f"{'b' if isinstance(v, bool) else 'r'}:controller.{k}={int(v) if isinstance(v, bool) else v}"
            for k, v in ideal.items()]
    runs = {}
    for case, extra in (("ideal", args), ("nominal", [])):
        r = subprocess.run([sys.executable, "-c", OMS_CLOSED_LOOP_SCRIPT, str(found[1]), str(ssp), *extra],
                           capture_output=True, text=True, timeout=600, cwd=tmp_path)
        log = (tmp_path / "oms.log").read_text(errors="replace") if (tmp_path / "oms.log").exists() else ""
        text = log + r.stdout + r.stderr
        assert r.returncode == 0, text[-3000:]
        assert "error:" not in text.lower() and "alg. loop" not in text.lower()
        runs[case] = json.loads([x for x in r.stdout.splitlines() if x.startswith("RESULT ")][-1][7:])
    ours = simulate_closed_loop_cosim("tracking", controller_parameters=ideal)
    assert runs["ideal"]["landed"] and runs["nominal"]["landed"]
    assert runs["ideal"]["touchdown_speed_m_s"] == pytest.approx(ours["touchdown_speed_m_s"], abs=0.005)
    assert runs["ideal"]["touchdown_time_s"] == pytest.approx(ours["touchdown_time_s"], abs=0.05)
    assert 0.0 < runs["nominal"]["touchdown_speed_m_s"] < 2.0


def test_libcosim_runs_the_closed_loop_ssp_to_a_soft_landing():
    """closed_loop.ssp in libcosim (its Jacobi fixed-step master at the SSD's 0.02 s): with perfect
    sensors and an ideal servo the tracking flare lands softly, under 0.1 m/s (the optimum is 0;
    the step flare lands at 6.6 m/s, no flare at 8.5 m/s); measured 0.0687 m/s at 7.978 s against
    0.0126 m/s at 7.535 s under our master and in OMSimulator (libcosim's Jacobi step hands every
    FMU the others' outputs of the step start).  (With the SSP's nominal sensors, seed 0: 0.547 m/s
    at 7.041 s; not run here, to save the CI's time.)"""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    from autorotation.control.closed_loop import actuator as act

    ssp = FMUS / "closed_loop.ssp"
    if not ssp.is_file():
        pytest.skip("fmus/closed_loop.ssp not built (python build_tools/build_ssp.py --closed-loop)")
    _quiet()
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(build_ssp.CLOSED_LOOP_STEP * NS)))
    idx = {i.name.decode(): i.index for i in ex.slave_infos()}
    vr = {n: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for n, i in idx.items()}
    c, b = idx["controller"], idx["body"]
    assert ex.boolean_initial_value(c, vr["controller"]["perfect_sensors"], True)
    for name, value in (("servo_rate_limit", act.IDEAL.rate_limit_deg_s), ("servo_bandwidth", act.IDEAL.bandwidth_hz),
                        ("servo_deadband", act.IDEAL.deadband_deg), ("servo_theta_min", act.IDEAL.theta_min_deg),
                        ("servo_theta_max", act.IDEAL.theta_max_deg)):
        assert ex.real_initial_value(c, vr["controller"][name], value), name
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    t = 0.0
    while t < build_ssp.CLOSED_LOOP_STOP and not obs.last_boolean_values(b, [vr["body"]["touched_down"]])[0]:
        t += 0.5
        assert ex.simulate_until(int(round(t * NS))), ex.status()
    landed = obs.last_boolean_values(b, [vr["body"]["touched_down"]])[0]
    v_td = obs.last_real_values(b, [vr["body"]["touchdown_speed"]])[0]
    del obs, ex
    gc.collect()
    assert landed and 0.0 < v_td < 0.1, v_td
