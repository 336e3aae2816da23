"""The native FMUs (C, no Python inside) as an FMI user sees them: fmpy validate and simulate of all six
(FMI 2.0 fmus/*.fmu and FMI 3.0 fmus/fmi3/*.fmu), FMI 3 through fmpy's FMU3Slave, numerical agreement
with the Python core on a >= 1,000-point rotor grid, a whole descent under our master equal to the same
run through the pythonfmu FMUs, the FMI error semantics (Error / Discard with the state untouched /
wrong-state calls / bounds), touchdown, FMU-state round trips, fmpy compile of the sources and the
binaries of the other platforms.

The pythonfmu FMUs are loaded only in a subprocess that ends with os._exit (pythonfmu 0.7.0 can crash
the interpreter at exit), never in this process.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import struct
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from autorotation.physics.atmosphere import get_atmosphere
from autorotation.physics.body import recovery_mass
from autorotation.physics.rotor import Rotor, RotorGeometry
from conftest import DISCARD, ERROR, OK, Native, compiled_from_sources, fmu_path

ROOT = Path(__file__).resolve().parents[1]
FMUS = ROOT / "fmus"
COMPONENTS = ("atmosphere", "rotor", "body")
ALL = [(c, 2) for c in COMPONENTS] + [(c, 3) for c in COMPONENTS]
THETA = math.radians(-2.8123)


def _rotor_inputs():
    air = get_atmosphere("thesis")(3000.0)
    weight = (19.0 + float(recovery_mass(4, 1.9213))) * float(air.g)
    return dict(V_c=20.0, rho=float(air.rho), mu=float(air.mu), theta=THETA, weight=weight)


# --- fmpy: validate, simulate, FMI 3 ---------------------------------------------------------------

@pytest.mark.parametrize("name, fmi", ALL)
def test_fmpy_validate_and_simulate(name, fmi):
    path = fmu_path(name, fmi)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.fmiVersion == f"{fmi}.0" and md.coSimulation.needsExecutionTool is False
    result = simulate_fmu(str(path))
    for col in result.dtype.names:
        assert np.all(np.isfinite(result[col].astype(float))), col
    if name == "rotor":
        assert result["omega"][0] == 0.0 and result["omega"][-1] > 10.0 and result["rotor_deployed"][-1]
    if name == "body":
        assert result["touched_down"][-1] and result["h"].min() == 0.0


@pytest.mark.parametrize("name", COMPONENTS)
def test_fmi3_variant_gives_the_fmi2_numbers(name):
    a = simulate_fmu(str(fmu_path(name, 2)), start_values={"deployed": True} if name == "rotor" else {})
    b = simulate_fmu(str(fmu_path(name, 3)), start_values={"deployed": True} if name == "rotor" else {})
    assert a.dtype.names == b.dtype.names
    for col in a.dtype.names:
        assert np.array_equal(a[col], b[col]), col


def test_fmi3_model_description_tells_the_truth():
    md = read_model_description(str(fmu_path("body", 3)))
    vars_ = {v.name: v for v in md.modelVariables}
    assert vars_["time"].causality == "independent"
    outs = {u.variable.name: u for u in md.outputs}
    assert outs["h"].dependencies == [] and outs["v"].dependencies == []  # states: no feedthrough
    # with dof = 6 also the in-plane hub force and the stage's wind (body6_spec.SIX_DOF_LOAD_DEPS)
    assert {d.name for d in outs["a_v"].dependencies} == {"thrust", "rho", "g", "m_recovery", "hub_force_x",
                                                          "hub_force_y", "wind_u", "wind_v"}
    init = {u.variable.name for u in md.initialUnknowns}
    assert {"h", "v", "a_v", "mass", "weight"} <= init and "touched_down" not in init
    text = zipfile.ZipFile(fmu_path("body", 3)).read("modelDescription.xml").decode()
    assert 'canGetAndSetFMUState="true"' in text and 'canSerializeFMUState="true"' in text


def test_fmi2_dependencies_break_the_rotor_body_loop():
    rot = {u.variable.name: u for u in read_model_description(str(fmu_path("rotor"))).outputs}
    bod = {u.variable.name: u for u in read_model_description(str(fmu_path("body"))).outputs}
    assert bod["h"].dependencies == [] and bod["v"].dependencies == []
    assert rot["omega"].dependencies == []
    assert {d.name for d in rot["thrust"].dependencies} >= {"V_c", "rho", "mu", "theta", "weight"}


# --- the rotor equals the Python core on a grid ----------------------------------------------------

DESIGNS = [(4, 1.9213, 0.0926, 0.1, 20), (3, 1.5, 0.12, 0.2, 12), (6, 2.4, 0.08, 0.05, 31)]


def test_rotor_grid_equals_the_python_core():
    """1,080 operating points: 3 designs x 2 inflow models x 5 omega x 6 V_c x 3 theta x 2 airs.
    Tolerance 1e-9 relative to each quantity's largest magnitude on the design's grid (values cross
    zero: torque changes sign between driving and braking, so a pointwise relative bound is
    meaningless at the crossing)."""
    airs = [get_atmosphere("thesis")(h) for h in (100.0, 3000.0)]
    V_c = np.array([2.0, 8.0, 15.0, 25.0, 40.0, 60.0])
    thetas = np.radians([-6.0, -2.8123, 3.0])
    omegas = [5.0, 15.0, 30.0, 55.0, 90.0]
    n = 0
    worst = 0.0
    for design in DESIGNS:
        for inflow in ("paper", "momentum"):
            core = Rotor(RotorGeometry.create(*design), inflow)
            fmu = Native("rotor", nb=design[0], radius=design[1], chord=design[2], root_cutout=design[3],
                         n_sections=design[4], inflow=inflow)
            try:
                got, ref = [], []
                for omega in omegas:
                    fmu.fmu.reset()
                    fmu.set(nb=design[0], radius=design[1], chord=design[2], root_cutout=design[3],
                            n_sections=design[4], inflow=inflow, omega0=omega)
                    fmu.init(deployed=True)
                    for air in airs:
                        weight = 400.0
                        for th in thetas:
                            for vc in V_c:
                                fmu.set(V_c=vc, rho=float(air.rho), mu=float(air.mu), theta=th, weight=weight)
                                got.append(fmu.get("thrust", "torque", "v_i"))
                                p = core.performance(vc, omega, th, float(air.rho), float(air.mu), weight)
                                ref.append([float(p["thrust"]), float(p["torque"]), float(p["v_i"])])
                got, ref = np.array(got), np.array(ref)
                scale = np.max(np.abs(ref), axis=0)
                err = np.max(np.abs(got - ref) / scale)
                worst = max(worst, err)
                assert err <= 1e-9, (design, inflow, err)
                assert np.all(np.abs(ref[:, 0]) > 0)  # real loads, not a stowed rotor
                n += len(got)
            finally:
                fmu.close()
    print(f"{n} points, worst error {worst:.2e} of the grid's largest magnitude")
    assert n >= 1000


INFLOW_CASES = [("johnson", {}), ("johnson", dict(tip_loss=True, induced_power_factor=1.15)),
                ("momentum", dict(tip_loss=True)), ("johnson", dict(ground_effect=True, rotor_height=2.0)),
                ("paper", dict(ground_effect=True))]


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("inflow, options", INFLOW_CASES, ids=lambda v: v if isinstance(v, str) else
                         "-".join(f"{k}={x}" for k, x in v.items()) or "defaults")
def test_rotor_inflow_options_equal_the_python_core(fmi, inflow, options):
    """The new parameters (inflow 'johnson', tip_loss, induced_power_factor, ground_effect with
    rotor_height and the input h) give Rotor's numbers: 5 omega x 6 V_c x 3 theta x 3 heights,
    1e-9 of the grid's largest magnitude; the negative-thrust branch of 'johnson' included."""
    design = DESIGNS[0]
    air = get_atmosphere("thesis")(100.0)
    core_opts = {k: v for k, v in options.items() if k != "rotor_height"}
    core = Rotor(RotorGeometry.create(*design), inflow, **core_opts)
    pars = dict(nb=design[0], radius=design[1], chord=design[2], root_cutout=design[3], n_sections=design[4],
                inflow=inflow, **options)
    fmu = Native("rotor", fmi, **pars)
    try:
        got, ref = [], []
        for omega in (0.0, 5.0, 20.0, 55.0, 90.0):
            fmu.fmu.reset()
            fmu.set(omega0=omega, **pars)
            fmu.init(deployed=True)
            for h in (0.0, 2.0, 50.0):
                z = h + options.get("rotor_height", 3.0) if options.get("ground_effect") else None
                for th in np.radians([-12.0, -2.8123, 6.0]):
                    for vc in (-3.0, 0.0, 4.0, 10.0, 25.0, 40.0):
                        fmu.set(V_c=vc, rho=float(air.rho), mu=float(air.mu), theta=th, weight=700.0, h=h)
                        got.append(fmu.get("thrust", "torque", "v_i"))
                        p = core.performance(vc, omega, th, float(air.rho), float(air.mu), 700.0, z)
                        ref.append([float(p["thrust"]), float(p["torque"]), float(p["v_i"])])
        got, ref = np.array(got), np.array(ref)
        err = np.max(np.abs(got - ref) / np.max(np.abs(ref), axis=0))
        assert err <= 1e-9, err
        if inflow == "johnson":
            assert np.any(ref[:, 0] < 0) and np.any(ref[:, 2] < 0)
    finally:
        fmu.close()


@pytest.mark.parametrize("fmi", [2, 3])
def test_rotor_dynamic_inflow_state_equals_the_python_core(fmi):
    """dynamic_inflow: (omega, v_i) integrated by the FMU (RK4, dt_internal 1 ms, inputs held) over
    1 s from v_i = 0 equal scipy's integration of Rotor.dynamic_inflow_rate (rtol 1e-11) to 1e-7."""
    from scipy.integrate import solve_ivp

    air = get_atmosphere("thesis")(100.0)
    rho, mu, V_c, theta, W, h = float(air.rho), float(air.mu), 12.0, math.radians(-2.8123), 700.0, 5.0
    core = Rotor(RotorGeometry.create(*DESIGNS[0]), "johnson", tip_loss=True, ground_effect=True)
    fmu = Native("rotor", fmi, inflow="johnson", tip_loss=True, ground_effect=True, dynamic_inflow=True,
                 omega0=40.0, dt_internal=1e-3)
    try:
        fmu.init(deployed=True, V_c=V_c, rho=rho, mu=mu, theta=theta, weight=W, h=h)
        assert fmu.get("v_i") == 0.0
        for _ in range(10):
            fmu.step(0.1)
        got = fmu.get("omega", "v_i")
    finally:
        fmu.close()

    def f(t, y):
        T, Q, dvi = core.dynamic_inflow_rate(V_c, y[1], y[0], theta, rho, mu, W, h + 3.0)
        return [float(Q) / float(core.inertia), float(dvi)]
    ref = solve_ivp(f, (0.0, 1.0), [40.0, 0.0], rtol=1e-11, atol=1e-11).y[:, -1]
    assert got[1] > 0.5  # v_i has grown from 0 (tau ~ 0.1 s)
    np.testing.assert_allclose(got, ref, rtol=1e-7)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("parameters, word", [
    (dict(inflow="paper", tip_loss=True), "tip_loss"),
    (dict(inflow="johnson", induced_power_factor=2.5), "induced_power_factor"),
    (dict(inflow="momentum", induced_power_factor=1.2), "induced_power_factor"),
    (dict(inflow="johnson", ground_effect=True, rotor_height=-1.0), "rotor_height"),
])
def test_invalid_inflow_option_is_fmi_error_naming_it(native, fmi, parameters, word):
    s = native("rotor", fmi, logging_on=False, **parameters)
    s.fmu.enterInitializationMode()
    assert s.status_of(s.fmu.exitInitializationMode) == ERROR
    assert s.errors() and word in s.errors()[0], s.messages


@pytest.mark.parametrize("options", [
    dict(h0_m=400.0, inflow="johnson", tip_loss=True, induced_power_factor=1.15, ground_effect=True,
         flare_height_m=20.0),
    dict(inflow="johnson", tip_loss=True, ground_effect=True, dynamic_inflow=True)],
    ids=["johnson-tip_loss-kappa-ground_effect-flare", "johnson-tip_loss-ground_effect-dynamic_inflow"])
def test_descent_through_the_fmus_with_johnson_agrees_with_the_fast_path(options):
    """The master passes the inflow options (and the stage height for the ground effect): the
    co-simulation with johnson, tip loss, kappa and ground effect (and with the dynamic inflow, the
    rotor FMU's second state) lands where simulate_descent does."""
    from autorotation.fmi.master import simulate_cosim
    from autorotation.simulation.descent import Design, Scenario, simulate_descent

    sc = Scenario(**options)
    co = simulate_cosim(Design(), sc).summary
    ref = simulate_descent(Design(), sc, rtol=1e-8).summary
    plain = simulate_descent(Design(), Scenario(h0_m=sc.h0_m, flare_height_m=sc.flare_height_m), rtol=1e-8).summary
    for k in ("touchdown_speed_m_s", "touchdown_time_s", "omega_touchdown_rad_s"):
        assert co[k] == pytest.approx(ref[k], rel=5e-3), k
    # and the options matter by far more than that
    assert max(abs(ref[k] / plain[k] - 1) for k in ("touchdown_speed_m_s", "max_decel_m_s2")) > 0.02


# --- the released interface (the former pythonfmu FMUs), recorded in tests/data ---------------------

RELEASED = json.loads((ROOT / "tests" / "data" / "released_fmu_interface.json").read_text())

# variables the native FMUs added to the released (pythonfmu) interface, never renamed ones
ADDED_VARIABLES = {"rotor": {"landed", "tip_loss", "induced_power_factor", "ground_effect", "rotor_height", "h",
                             "dynamic_inflow", "mass_model", "structure_core_density", "structure_skin_density",
                             "structure_thickness_ratio", "structure_skin_thickness", "structure_k_A",
                             "structure_k_P", "blade_tip_loss", "airfoil",
                             # oblique flow (VR 50-59)
                             "V_h_x", "V_h_y", "n_psi", "inflow_gradient", "H_x", "H_y", "advance_ratio",
                             "rolling_moment", "hub_moment_x", "hub_moment_y",
                             # Integer twins of the String parameters (VR 60-63)
                             "inflow_model", "mass_model_index", "airfoil_index", "inflow_gradient_index",
                             # blade flapping (VR 75-90, tests/test_rotor_fmu_flap.py)
                             "p", "q", "r", "phi", "theta_b", "psi_b", "hinge_offset", "flap_spring", "precone",
                             "delta3", "beta_0", "beta_1c", "beta_1s", "flap_hub_moment_x", "flap_hub_moment_y",
                             "tpp_tilt"},
                   "atmosphere": {"temperature_offset"}, "body": {"mass_factor"}}


@pytest.mark.parametrize("name", COMPONENTS)
def test_the_interface_of_the_pythonfmu_fmus_is_kept(name):
    """Every variable of the released FMU (its recorded table) exists with the same value reference,
    type, causality, variability, unit and start value (calculated outputs carry no start any more,
    see native_spec)."""
    old = {o["name"]: o for o in RELEASED[name]}
    new = {v.name: v for v in read_model_description(str(fmu_path(name))).modelVariables}
    assert set(old) <= set(new)
    for n, o in old.items():
        v = new[n]
        assert (v.valueReference, v.type, v.causality, v.variability, v.unit) == \
            (o["valueReference"], o["type"], o["causality"], o["variability"], o["unit"]), n
        if v.start is not None:
            assert (float(v.start) == float(o["start"])) if v.type == "Real" else (v.start == o["start"]), n
        else:
            assert v.initial == "calculated" and v.causality == "output", n
    added = set(new) - set(old)
    assert ADDED_VARIABLES[name] <= added, name
    # additions never take a released value reference
    released_vrs = {o["valueReference"] for o in old.values()}
    assert all(new[n].valueReference not in released_vrs for n in added), name


@pytest.mark.parametrize("fmi", [2, 3])
def test_rotor_structural_mass_model_equals_the_python_core(native, fmi):
    """rotor.fmu's mass_model = 'structural' (new parameters 34-40): m_recovery and I_rotor are the
    core's physics.structure.mass_properties (generated arx_structure), and the thesis default is kept."""
    from autorotation.fmi.master import STRUCTURE_PARAMETERS
    from autorotation.physics.structure import BladeStructure, mass_properties

    st = BladeStructure(section="solid", thickness_ratio=0.15)
    params = dict(nb=5, radius=2.5, chord=0.2, mass_model="structural",
                  **dict(zip(STRUCTURE_PARAMETERS, st.mass_parameters())))
    s = native("rotor", fmi, **params).init()
    ref = mass_properties(st, 5, 2.5, 0.2, 0.1)
    assert s.get("m_recovery") == pytest.approx(float(ref["recovery_mass_kg"]), rel=1e-13)
    assert s.get("I_rotor") == pytest.approx(float(ref["inertia_kg_m2"]), rel=1e-13)
    thesis = native("rotor", fmi, nb=5, radius=2.5, chord=0.2).init()
    assert thesis.get("m_recovery") == pytest.approx(float(recovery_mass(5, 2.5)), rel=1e-13)


# --- FMI semantics ----------------------------------------------------------------------------------

@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name, parameter, value", [
    ("rotor", "radius", -1.0), ("rotor", "n_sections", 1001), ("rotor", "nb", 65), ("rotor", "inflow", "vortex"),
    ("rotor", "dt_internal", math.inf), ("body", "stage_length", 0.0), ("atmosphere", "model", "mars"),
    ("atmosphere", "temperature_offset", 150.0), ("atmosphere", "temperature_offset", math.nan),
    ("body", "mass_factor", 0.0), ("rotor", "mass_model", "chordless"),
])
def test_invalid_parameter_is_fmi_error_naming_it_even_with_logging_off(native, fmi, name, parameter, value):
    s = native(name, fmi, logging_on=False, **{parameter: value})
    s.fmu.enterInitializationMode()
    assert s.status_of(s.fmu.exitInitializationMode) == ERROR
    assert s.errors() and parameter in s.errors()[0], s.messages
    # the instance is not dead: fix the parameter, initialise, step
    good = {"radius": 1.9213, "n_sections": 20, "nb": 4, "inflow": "paper", "dt_internal": 0.05,
            "stage_length": 3.0, "model": "thesis", "temperature_offset": 15.0, "mass_factor": 1.05,
            "mass_model": "structural"}[parameter]
    s.set(**{parameter: good})
    s.fmu.exitInitializationMode()
    s.step(0.1)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name, bad", [
    ("rotor", dict(rho=-1.0)), ("rotor", dict(weight=math.nan)), ("body", dict(m_recovery=-3.0)),
    ("atmosphere", dict(h=3.0e5)),
])
def test_bad_input_is_discard_with_the_state_untouched(native, fmi, name, bad):
    s = native(name, fmi).init(**({"deployed": True} if name == "rotor" else {}))
    s.step(0.5)
    before_out = s.outputs()
    s.set(**bad)
    assert s.outputs() == before_out  # the last valid outputs are kept
    before_state = s.serialized()  # (the state holds the inputs too, the bad one included)
    assert s.status_of(s.fmu.doStep, s.t, 0.5) == DISCARD
    assert any(list(bad)[0] in m for m in s.errors(DISCARD)), s.messages
    assert s.serialized() == before_state and s.outputs() == before_out
    assert all(np.isfinite(float(v)) for v in s.outputs().values())  # never NaN


@pytest.mark.parametrize("name, fmi", ALL)
def test_do_step_at_a_time_other_than_the_fmus_own_is_error_naming_both(native, name, fmi):
    """Reference-FMU time semantics: after 0 -> 0.05, doStep(t = 10, h = 0.05) is Error with a
    message naming the expected and the given time; the state is untouched (the rotor does not
    deploy) and the FMU goes on from its own time."""
    s = native(name, fmi).init(**({"deployed": True} if name == "rotor" else {}))
    s.step(0.05)
    before = s.serialized()
    for t_bad in (10.0, 0.0, 0.05 + 1e-3 * 0.05):
        assert s.status_of(s.fmu.doStep, t_bad, 0.05) == ERROR
        msg = s.errors()[-1]
        assert "expected currentCommunicationPoint = 0.05 s" in msg and f"but was {t_bad:.16g} s" in msg, msg
        assert s.serialized() == before
    # within the tolerance (1e-5 of the step, plus rounding of the master's clock): accepted
    assert s.status_of(s.fmu.doStep, 0.05 + 1e-7 * 0.05, 0.05) == OK
    t = 0.1
    for _ in range(1000):  # a clock summed in steps of 0.1 s: 0.1 + 0.1 + ... rounds, still accepted
        assert s.status_of(s.fmu.doStep, t, 0.1) == OK
        t += 0.1


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name, string, value, twin, index, extra", [
    ("atmosphere", "model", "isa", "atmosphere_model", 1, {}),
    ("atmosphere", "wind_profile", "power_law", "wind_profile_index", 2, {"wind_speed": 8.0}),
    ("atmosphere", "wind_profile", "logarithmic", "wind_profile_index", 3, {"wind_speed": 8.0}),
    ("rotor", "inflow", "momentum", "inflow_model", 1, {}),
    ("rotor", "inflow", "johnson", "inflow_model", 2, {}),
    ("rotor", "inflow", "castles_gray-calibrated", "inflow_model", 3, {}),
    ("rotor", "mass_model", "structural", "mass_model_index", 1, {}),
    ("rotor", "airfoil", "naca0015", "airfoil_index", 1, {"omega0": 80.0}),   # unstalled: the polars differ
    ("rotor", "inflow_gradient", "drees", "inflow_gradient_index", 1, {})])
def test_integer_twin_of_a_string_parameter_selects_the_same_model(native, fmi, name, string, value, twin, index,
                                                                    extra):
    """The Integer twins (issue 21, for SSP tools without String bindings): index k gives the
    outputs of the String's k-th choice, bit for bit, and differs from the default (``extra``: the
    parameters under which the choice matters, e.g. a wind speed)."""
    inputs = {"deployed": True, "V_h_x": 6.0} if name == "rotor" else {}
    runs = {}
    for key, params in (("string", {string: value}), ("twin", {twin: index}), ("default", {})):
        s = native(name, fmi, **params, **extra).init(**inputs)
        s.step(0.5)
        runs[key] = s.outputs()
    assert runs["twin"] == runs["string"]
    assert runs["twin"] != runs["default"]


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name, twin", [("atmosphere", "atmosphere_model"), ("atmosphere", "wind_profile_index"),
                                        ("rotor", "inflow_model"), ("rotor", "mass_model_index"),
                                        ("rotor", "airfoil_index"), ("rotor", "inflow_gradient_index")])
def test_an_integer_twin_out_of_range_is_error_naming_it(native, fmi, name, twin):
    s = native(name, fmi, **{twin: 7})
    s.fmu.enterInitializationMode()
    assert s.status_of(s.fmu.exitInitializationMode) == ERROR
    assert any(twin in m for m in s.errors()), s.messages


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_rollback_moves_the_fmus_time_back_with_its_state(native, fmi):
    s = native("rotor", fmi).init(deployed=True)
    state = s.fmu.getFMUstate() if fmi == 2 else s.fmu.getFMUState()
    s.step(0.5)
    assert s.status_of(s.fmu.doStep, 0.0, 0.5) == ERROR  # time is 0.5 now
    (s.fmu.setFMUstate if fmi == 2 else s.fmu.setFMUState)(state)
    assert s.status_of(s.fmu.doStep, 0.0, 0.5) == OK  # back at 0


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("h", [0.0, -0.1, math.nan, math.inf])
def test_do_step_with_a_bad_step_size_is_error(native, fmi, h):
    s = native("body", fmi).init()
    assert s.status_of(s.fmu.doStep, 0.0, h) == ERROR
    assert s.errors() and "communication step" in s.errors()[-1]
    s.step(0.1)  # still usable


@pytest.mark.parametrize("fmi", [2, 3])
def test_calls_in_the_wrong_state_are_errors_with_a_message(native, fmi):
    s = native("rotor", fmi)
    assert s.status_of(s.fmu.doStep, 0.0, 0.1) == ERROR  # before initialisation
    assert "not allowed in state 'instantiated'" in s.errors()[-1]
    s.init()
    assert s.status_of(s.set, radius=2.0) == ERROR  # fixed parameter after initialisation
    assert "radius is a fixed parameter" in s.errors()[-1]
    assert s.status_of(s.set, thrust=1.0) == ERROR  # an output
    assert "thrust is an output" in s.errors()[-1]
    assert s.get("radius") == 1.9213
    s.fmu.terminate()
    assert s.status_of(s.fmu.doStep, 0.0, 0.1) == ERROR  # after terminate
    s.fmu.freeInstance()
    s.fmu = None


def test_too_many_substeps_per_do_step_is_discard_not_minutes(native):
    s = native("rotor", dt_internal=1e-4).init(deployed=True)
    state = s.serialized()
    assert s.status_of(s.fmu.doStep, 0.0, 10.0) == DISCARD  # 100,000 substeps > 10,000
    assert "10000" in s.errors(DISCARD)[-1]
    assert s.serialized() == state
    s.step(0.5)  # 5,000 substeps: fine
    assert s.get("omega") > 0


def test_initial_values_before_initialisation_end_are_calculated(native):
    s = native("rotor", omega0=12.0)
    s.fmu.enterInitializationMode()
    assert s.get("omega") == 12.0  # initial="calculated": follows the parameter in initialisation mode
    s.set(deployed=True, **_rotor_inputs())
    assert s.get("thrust") > 0
    b = native("body", h0=1234.0)
    b.fmu.enterInitializationMode()
    assert b.get("h") == 1234.0


@pytest.mark.parametrize("fmi", [2, 3])
def test_state_round_trip_and_deserialize_replays_identically(native, fmi):
    s = native("body", fmi, h0=40.0).init(thrust=50.0)
    s.step(0.3)
    state = s.fmu.getFMUstate() if fmi == 2 else s.fmu.getFMUState()
    data = s.fmu.serializeFMUstate(state) if fmi == 2 else s.fmu.serializeFMUState(state)
    t0 = s.t
    first = []
    for _ in range(40):
        s.step(0.1)
        first.append(s.outputs())
    restored = s.fmu.deSerializeFMUstate(data) if fmi == 2 else s.fmu.deserializeFMUState(data)
    (s.fmu.setFMUstate if fmi == 2 else s.fmu.setFMUState)(restored)
    s.t = t0
    again = []
    for _ in range(40):
        s.step(0.1)
        again.append(s.outputs())
    assert again == first and first[-1]["touched_down"] and not first[0]["touched_down"]
    assert s.status_of((s.fmu.deSerializeFMUstate if fmi == 2 else s.fmu.deserializeFMUState),
                       bytes(data[:-1])) == ERROR  # wrong size: rejected
    for st in (state, restored):
        (s.fmu.freeFMUstate if fmi == 2 else s.fmu.freeFMUState)(st)


def test_after_touchdown_nothing_integrates(native):
    body = native("body", h0=50.0).init(thrust=0.0)
    while not body.get("touched_down"):
        body.step(0.5)
    td = body.get("touchdown_time", "touchdown_speed")
    for _ in range(400):
        body.step(0.5)
    assert body.get("h", "v", "a_v") == [0.0, 0.0, 0.0] and body.get("touchdown_time", "touchdown_speed") == td
    # the rotor, told that the stage landed, is parked: omega held, no loads, for ever
    rot = native("rotor").init(deployed=True, **_rotor_inputs())
    for _ in range(20):
        rot.step(0.5)
    omega = rot.get("omega")
    rot.set(V_c=0.0, landed=True)
    for _ in range(800):
        rot.step(0.5)
    assert rot.get("omega") == omega and rot.get("thrust", "torque") == [0.0, 0.0]
    assert all(np.isfinite(float(v)) for v in rot.outputs().values())


def test_instantiation_with_a_wrong_guid_fails_with_a_message():
    md = read_model_description(str(fmu_path("rotor")))
    d = extract(str(fmu_path("rotor")))
    try:
        fmu = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=d,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
        with pytest.raises(Exception):
            fmu.instantiate()
    finally:
        shutil.rmtree(d, ignore_errors=True)


# --- sources and the other platforms ----------------------------------------------------------------

@pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy compile needs cmake (apt-get install cmake)")
@pytest.mark.parametrize("fmi", [2, 3])
def test_fmpy_compile_of_the_sources_gives_the_same_numbers(tmp_path, fmi):
    src, compiled = fmu_path("rotor", fmi), compiled_from_sources("rotor", fmi, tmp_path)
    kw = dict(stop_time=5.0, start_values={"deployed": True})
    a, b = simulate_fmu(str(src), **kw), simulate_fmu(str(compiled), **kw)
    assert b["omega"][-1] > 10
    for col in ("omega", "thrust", "torque"):
        assert np.allclose(a[col], b[col], rtol=1e-12, atol=0), col


def test_win64_binaries_import_only_system_dlls():
    objdump = shutil.which("x86_64-w64-mingw32-objdump")
    if objdump is None:
        pytest.skip("needs x86_64-w64-mingw32-objdump (apt-get install binutils-mingw-w64-x86-64)")
    system = {"kernel32.dll", "msvcrt.dll", "user32.dll", "advapi32.dll"}
    for name, fmi in ALL:
        with zipfile.ZipFile(fmu_path(name, fmi)) as zf:
            dll = [n for n in zf.namelist() if n.endswith(".dll")]
            assert len(dll) == 1
            path = Path(extract(str(fmu_path(name, fmi)))) / dll[0]
        out = subprocess.run([objdump, "-p", str(path)], capture_output=True, text=True).stdout
        imports = {line.split()[-1].lower() for line in out.splitlines() if "DLL Name:" in line}
        assert imports and imports <= system, (name, fmi, imports)
        exports = out[out.find("[Ordinal/Name Pointer] Table"):]
        assert "fmi%dDoStep" % fmi in exports and "ar_rotor_init" not in exports
        shutil.rmtree(path.parents[2], ignore_errors=True)


@pytest.mark.parametrize("name", COMPONENTS)
def test_darwin_binaries_are_mach_o_for_both_architectures(name):
    """Built (zig cc), not run here: check the headers."""
    with zipfile.ZipFile(fmu_path(name, 2)) as zf:
        fat = zf.read(f"binaries/darwin64/Autorotation{name.capitalize()}.dylib")
    magic, n = struct.unpack(">II", fat[:8])
    assert magic == 0xCAFEBABE and n == 2
    cpus = {struct.unpack(">i", fat[8 + 20 * k: 12 + 20 * k])[0] for k in range(n)}
    assert cpus == {0x01000007, 0x0100000C}  # x86_64, arm64
    with zipfile.ZipFile(fmu_path(name, 3)) as zf:
        for arch, cpu in (("x86_64", 0x01000007), ("aarch64", 0x0100000C)):
            lib = zf.read(f"binaries/{arch}-darwin/Autorotation{name.capitalize()}.dylib")
            assert struct.unpack("<Ii", lib[:8]) == (0xFEEDFACF, cpu)
            assert b"_fmi3DoStep" in lib and b"_fmi3InstantiateCoSimulation" in lib  # exported
    assert b"_fmi2DoStep" in fat and b"/tmp/" not in fat  # exported; no build path inside


MACOS_MAX_MINOS = {"x86_64": (10, 13, 0), "arm64": (11, 0, 0)}  # docs/fmi.md, build_fmus.MACOS_MIN


def test_every_darwin_binary_loads_on_macos_11_arm64_and_10_13_x86_64():
    """LC_BUILD_VERSION / LC_VERSION_MIN_MACOSX of every Mach-O in fmus/*.fmu and fmus/fmi3/*.fmu
    (inside the FMI 2 universal binary too): minos <= 11.0 (arm64) / 10.13 (x86_64)."""
    sys.path.insert(0, str(ROOT / "tests" / "hosts"))
    try:
        import macho
    finally:
        sys.path.remove(str(ROOT / "tests" / "hosts"))
    fmus = sorted(FMUS.glob("*.fmu")) + sorted((FMUS / "fmi3").glob("*.fmu"))
    seen = []
    for fmu in fmus:
        with zipfile.ZipFile(fmu) as zf:
            for n in zf.namelist():
                if n.startswith("binaries/") and "darwin" in n and not n.endswith("/"):
                    found = macho.min_macos(zf.read(n))
                    assert sorted(f["arch"] for f in found) == \
                        (["arm64", "x86_64"] if "darwin64" in n else
                         ["arm64" if "aarch64" in n else "x86_64"]), (fmu.name, n, found)
                    for f in found:
                        assert f["platform"] == macho.PLATFORM_MACOS, (fmu.name, n, f)
                        assert f["minos"] <= MACOS_MAX_MINOS[f["arch"]], (fmu.name, n, f)
                        seen.append((fmu.name, n, f["arch"]))
    # the three components in FMI 2 (2 archs each) and FMI 3 (2 binaries)
    assert len([x for x in seen if x[0] != "descent.fmu"]) >= 12, seen


def test_the_mach_o_reader_sees_zigs_default_macos_15(tmp_path):
    """The reader on a binary built without a deployment target (zig's default minos 15.0): the
    test above could fail."""
    sys.path.insert(0, str(ROOT / "tests" / "hosts"))
    try:
        import macho
    finally:
        sys.path.remove(str(ROOT / "tests" / "hosts"))
    src = tmp_path / "f.c"
    src.write_text("int f(int x) { return x + 1; }\n")
    out = {}
    for target in ("aarch64-macos", "x86_64-macos.10.13"):
        lib = tmp_path / f"{target}.dylib"
        subprocess.run([sys.executable, "-m", "ziglang", "cc", "-target", target, "-shared", "-fPIC", "-O2",
                        str(src), "-o", str(lib)], check=True, capture_output=True, timeout=300)
        out[target] = macho.min_macos(lib.read_bytes())
    assert out["aarch64-macos"][0]["minos"] > (11, 0, 0)  # zig's default is its newest SDK's
    assert out["x86_64-macos.10.13"] == [dict(arch="x86_64", command="LC_VERSION_MIN_MACOSX", platform=1,
                                              minos=(10, 13, 0))]


def test_no_python_in_the_component_fmus():
    for name, fmi in ALL:
        with zipfile.ZipFile(fmu_path(name, fmi)) as zf:
            for n in zf.namelist():
                assert not n.endswith((".py", ".pyc")), n
                if n.endswith(".so"):
                    assert b"libpython" not in zf.read(n) and b"Py_Initialize" not in zf.read(n)


@pytest.mark.parametrize("inflow", ["paper", "momentum"])
def test_random_inputs_never_give_nan_outputs_or_an_error(native, inflow):
    """400 random input sets, good and bad (negative speeds, reversed or huge omega, NaN, zero air):
    every doStep is OK or Discard, and every output stays finite."""
    rng = np.random.default_rng(8)
    s = native("rotor", inflow=inflow, omega0=float(rng.uniform(0, 80))).init(deployed=True)
    statuses = set()
    for _ in range(400):
        inputs = dict(V_c=rng.uniform(-50, 300), rho=rng.choice([rng.uniform(1e-4, 3), 0.0, math.nan]),
                      mu=rng.uniform(1e-6, 5e-5), theta=rng.uniform(-0.7, 0.7), weight=rng.uniform(-10, 1e5))
        s.set(**inputs)
        h = float(rng.uniform(1e-3, 2.0))
        st = s.status_of(s.fmu.doStep, s.t, h)
        statuses.add(st)
        if st == 0:  # a discarded step leaves the FMU at its time
            s.t += h
        out = s.outputs()
        assert all(np.isfinite(float(v)) for v in out.values()), (inputs, out)
    assert statuses <= {0, DISCARD} and DISCARD in statuses and 0 in statuses
