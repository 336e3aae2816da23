"""Optimal collective flare (issue 5): symbolic physics == numpy physics, the OCP, its replay
through the fast path and the FMU co-simulation, failure reports, CLI, notebook."""
import contextlib
import io
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

casadi = pytest.importorskip("casadi")

from autorotation import control as oc  # noqa: E402
from autorotation.studies import flare as fl  # noqa: E402
from autorotation.physics import inflow, rotor  # noqa: E402
from autorotation.physics.backend import CASADI, NUMPY  # noqa: E402
from autorotation.simulation.descent import G0, Design, DescentModel, Scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DESIGN = Design()
SCENARIO = Scenario()


# --------------------------------------------------------------------------------------------
# the same expressions, numpy and casadi
# --------------------------------------------------------------------------------------------
def analytic_polar(xp):
    """A smooth full-circle polar written with the namespace ops: identical on both sides."""
    def polar_fn(alpha, Re):
        cl = 1.8 * xp.sin(alpha) * xp.cos(alpha) + 0.02 * xp.sqrt(Re) / 1000.0
        cd = 0.01 + 1.9 * xp.sin(alpha) * xp.sin(alpha) + xp.abs(xp.minimum(alpha, 0.0)) * 0.01
        return cl, cd
    return polar_fn


def _random_states(n, seed=1):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-5, 30, n), rng.uniform(0, 120, n),
                            np.radians(rng.uniform(-15, 25, n)), rng.uniform(0.9, 1.3, n),
                            rng.uniform(1.6e-5, 1.8e-5, n)])


def _geometry():
    g = DESIGN.geometry()
    return g, float(g.nb), float(g.chord_m), np.asarray(g.x_m).ravel(), float(g.dx_m)


def test_casadi_rotor_expressions_equal_numpy_ones():
    g, nb, chord, x, dx = _geometry()
    sym = casadi.SX.sym("s", 5)
    T, Q = rotor.thrust_torque(sym[0], sym[1], sym[2], sym[3], sym[4], nb, chord, casadi.DM(x), dx,
                               analytic_polar(CASADI), xp=CASADI)
    f = casadi.Function("tq", [sym], [T, Q])
    for s in _random_states(200):
        Tn, Qn = rotor.thrust_torque(s[0], s[1], s[2], s[3], s[4], nb, chord, x, dx,
                                     analytic_polar(NUMPY))
        Tc, Qc = (float(a) for a in f(s))
        assert Tc == pytest.approx(Tn, rel=1e-12, abs=1e-9)
        assert Qc == pytest.approx(Qn, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("smooth_width", [None, 0.05, 0.2])
def test_casadi_inflow_equals_numpy(smooth_width):
    V, vh = casadi.SX.sym("V"), casadi.SX.sym("vh")
    f = casadi.Function("vi", [V, vh], [inflow.induced_velocity(V, vh, CASADI, smooth_width)])
    Vc = np.linspace(-12, 30, 841)
    for vh_ in (2.0, 3.46, 6.0):
        ref = inflow.induced_velocity(Vc, vh_, smooth_width=smooth_width)
        got = np.array([float(f(v, vh_)) for v in Vc])
        assert np.allclose(got, ref, rtol=1e-13, atol=1e-13)


def test_smooth_inflow_is_c1_and_close_to_the_exact_curve():
    vh, sw = 3.46, 0.05
    Vc = np.linspace(-2 * vh, 4 * vh, 600001)
    exact = inflow.induced_velocity(Vc, vh)
    smooth = inflow.induced_velocity(Vc, vh, smooth_width=sw)
    # identical (to the positive-part error, < 1e-4 relative) outside the two blend windows
    w = sw * vh
    away = (np.abs(Vc - 2 * vh) > w) & (np.abs(Vc) > w / 2)
    assert np.max(np.abs(smooth - exact)[away] / exact[away]) < 1e-4
    # exactly the climb branch for V_c < -w/2
    assert np.array_equal(smooth[Vc < -w], exact[Vc < -w]) or \
        np.allclose(smooth[Vc < -w], exact[Vc < -w], rtol=1e-14)
    # C1: the slope has no jumps (the exact curve's slope jumps at 0 and is unbounded at 2 v_h)
    slope = np.diff(smooth) / np.diff(Vc)
    assert np.max(np.abs(np.diff(slope))) < 1e-2
    assert np.all(np.isfinite(slope))
    with pytest.raises(ValueError, match="smooth_width"):
        inflow.induced_velocity(1.0, vh, smooth_width=1.5)


def test_casadi_polar_equals_numpy_lookup_at_the_nodes_and_is_close_between():
    from autorotation.physics.polars import default_polar

    P = default_polar()
    fn = oc.casadi_polar_fn(P)
    rng = np.random.default_rng(3)
    i = rng.integers(0, P.alpha_deg.size, 300)
    j = rng.integers(0, P.log10_re.size, 300)
    a = casadi.SX.sym("a", 300)
    r = casadi.SX.sym("r", 300)
    f = casadi.Function("p", [a, r], list(fn(a, r)))
    alpha = np.radians(P.alpha_deg[i])
    re = 10.0 ** P.log10_re[j]
    cl, cd = (np.asarray(o).ravel() for o in f(alpha, re))
    cl_n, cd_n = P.coefficients(alpha, re)
    assert np.allclose(cl, cl_n, atol=1e-10) and np.allclose(cd, cd_n, atol=1e-10)
    # between the nodes: cubic B-spline vs bilinear; alpha periodic, Re clipped alike
    alpha = rng.uniform(-4 * np.pi, 4 * np.pi, 300)
    re = 10.0 ** rng.uniform(2.0, 8.0, 300)
    cl, cd = (np.asarray(o).ravel() for o in f(alpha, re))
    cl_n, cd_n = P.coefficients(alpha, re)
    assert np.max(np.abs(cl - cl_n)) < 0.1 and np.percentile(np.abs(cl - cl_n), 90) < 0.01
    assert np.max(np.abs(cd - cd_n)) < 0.05


def test_flare_rates_match_the_descent_model():
    """Symbolic rates (B-spline polar, smoothed inflow, linear atmosphere) vs the numpy model."""
    dyn = oc.flare_dynamics(DESIGN, SCENARIO, 20.0, 0.05)
    m = DescentModel(DESIGN.geometry(), SCENARIO)
    rng = np.random.default_rng(7)
    vh = 3.46
    n = 0
    for _ in range(60):
        h, v = rng.uniform(0, 20), rng.uniform(0.5, 9.0)
        if abs(v - 2 * vh) < 0.3 or v < 0.2:  # outside the inflow blend windows
            continue
        w, th = rng.uniform(60, 85), math.radians(rng.uniform(-5, 8))
        xd, a_v, T, Q, _ = dyn.rates([h, v, w, th], 0.0)
        _, dv, dw = m.rates(h, v, w, th, True)
        T_n = (-dv + float(m.atmosphere.rho_mu_g(h)[2])) * m.mass_kg \
            - 0.5 * float(m.atmosphere.rho_mu_g(h)[0]) * m.drag_area_m2 * v * v
        assert float(T) == pytest.approx(T_n, rel=0.01)       # B-spline vs bilinear polar
        assert float(Q) / m.rotor.inertia == pytest.approx(dw, abs=0.05 + 0.02 * abs(dw))
        n += 1
    assert n > 30
    assert max(dyn.atmosphere_error()) < 1e-5  # linear rho, mu, g over the last 20 m


def test_flare_dynamics_use_the_scenarios_hot_day_and_mass():
    """The optimal control problem sees the scenario's ISA+dT air and dispersed mass, as the descent."""
    from dataclasses import replace
    sc = replace(SCENARIO, temperature_offset_K=15.0, mass_factor=1.05)
    dyn, nominal = oc.flare_dynamics(DESIGN, sc, 20.0, 0.05), oc.flare_dynamics(DESIGN, SCENARIO, 20.0, 0.05)
    m = DescentModel(DESIGN.geometry(), sc)
    rho0 = dyn.rho_mu_g_ends[0][0]
    assert rho0 == pytest.approx(float(m.atmosphere.rho_mu_g(0.0, temperature_offset_K=15.0)[0]), rel=1e-12)
    assert rho0 < 0.96 * nominal.rho_mu_g_ends[0][0]   # rho T/(T + 15 K): about 5 % thinner
    assert dyn.mass_kg == pytest.approx(1.05 * nominal.mass_kg, rel=1e-12)
    assert max(dyn.atmosphere_error()) < 1e-5


def test_momentum_inflow_residual_vanishes_at_the_numpy_fixed_point():
    """Momentum inflow: v_i is an NLP variable with the fixed-point residual as a constraint; at
    the numpy solver's v_i the symbolic residual is ~0 (B-spline polar, smoothing apart)."""
    sc = Scenario(inflow="momentum")
    dyn = oc.flare_dynamics(DESIGN, sc, 20.0, 0.1)
    m = DescentModel(DESIGN.geometry(), sc)
    for h, v, w, th_deg in ((15.0, 8.5, 79.0, -2.8), (8.0, 5.0, 75.0, 2.0), (3.0, 2.0, 70.0, 3.5)):
        rho, mu, g = (float(a) for a in m.atmosphere.rho_mu_g(h))
        vi = float(m.rotor.induced_velocity(v, w, math.radians(th_deg), rho, mu, m.mass_kg * g))
        out = dyn.rates([h, v, w, math.radians(th_deg)], 0.0, vi)
        assert abs(float(out[5])) < 0.02 * max(vi, 1.0)
        assert float(out[4]) == vi


def test_flare_rates_with_dynamic_inflow_match_the_rotor():
    """Dynamic inflow: v_i is a fifth state; its rate is Rotor.dynamic_inflow_rate (Johnson's
    curve, not smoothed in either, tip loss, ground effect; B-spline vs bilinear polar apart)."""
    sc = Scenario(inflow="johnson", tip_loss=True, ground_effect=True, dynamic_inflow=True)
    dyn = oc.flare_dynamics(DESIGN, sc, 20.0, 0.1)
    assert dyn.n_x == 5 and dyn.rates.n_in() == 2           # no algebraic v_i
    m = DescentModel(DESIGN.geometry(), sc)
    rng = np.random.default_rng(11)
    for _ in range(25):
        h, v, w = rng.uniform(0, 20), rng.uniform(0.5, 9.0), rng.uniform(60, 85)
        th, vi = math.radians(rng.uniform(-5, 8)), rng.uniform(-1.0, 6.0)
        rho, mu, g = (float(a) for a in m.atmosphere.rho_mu_g(h))
        T, Q, rate = m.rotor.dynamic_inflow_rate(v, vi, w, th, rho, mu, m.mass_kg * g, m._height(h))
        xd, a_v, T_c, Q_c, vi_c = dyn.rates([h, v, w, th, vi], 0.0)
        assert float(vi_c) == vi
        assert float(T_c) == pytest.approx(float(T), rel=0.01, abs=1.0)
        # d v_i/dt = (v_qs - v_i) / tau: the thrust enters through v_qs and tau
        assert float(xd[4]) == pytest.approx(float(rate), rel=0.02, abs=0.05)
        assert float(xd[1]) == pytest.approx(-float(a_v))


# --------------------------------------------------------------------------------------------
# the optimal-control problem
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def comparison():
    return fl.compare_flares(DESIGN, SCENARIO)


@pytest.fixture(scope="module")
def g_limited():
    """A g limit below the kinematic need (0.184 g): the touchdown speed is > 0 and binds."""
    return oc.solve_optimal_flare(DESIGN, SCENARIO, max_g=0.15, max_touchdown_speed_m_s=None)


def test_ocp_solves_at_defaults_and_constraints_hold(comparison):
    o = comparison.optimal
    st = o.settings
    assert o.success and o.converged, o.message
    assert o.status == "Solve_Succeeded"
    assert o.peak_g <= st.max_g + 1e-6
    assert np.max(np.abs(o.theta_dot)) <= math.radians(st.rate_limit_deg_s) + 1e-9
    assert np.all(np.degrees(o.theta) >= st.theta_min_deg - 1e-6)
    assert np.all(np.degrees(o.theta) <= st.theta_max_deg + 1e-6)
    assert np.all(o.v >= -1e-8) and np.all(o.omega >= 0)
    assert abs(o.h[-1]) < 1e-9 and o.h[0] == pytest.approx(20.0, abs=1e-6)
    assert o.theta[0] == pytest.approx(DESIGN.theta_rad)
    assert o.violations["dynamics (collocation defect, scaled)"] < 1e-6
    # theta is the integral of the piecewise-constant rate
    th_end = o.theta[0] + np.cumsum(o.theta_dot * np.diff(o.t_elements))
    assert np.allclose(th_end, o.theta[st.degree::st.degree], atol=1e-9)
    assert o.touchdown_speed_m_s <= 1.0


def test_optimal_beats_step_flare_at_lower_peak_deceleration(comparison):
    rows = comparison.table()
    opt, step, none = rows["optimal_flare"], rows["step_flare"], rows["no_flare"]
    assert opt["touchdown_speed_m_s"] < step["touchdown_speed_m_s"] < none["touchdown_speed_m_s"]
    assert opt["peak_g"] <= step["peak_g"]
    rp = rows["optimal_flare_replay"]
    assert rp["touchdown_speed_m_s"] < step["touchdown_speed_m_s"]
    assert rp["peak_g"] <= comparison.optimal.settings.max_g * 1.05


def test_optimal_also_wins_with_the_g_limit_set_to_the_step_flare_peak(comparison):
    step_peak = comparison.table()["step_flare"]["peak_g"]
    o = oc.solve_optimal_flare(DESIGN, SCENARIO, max_g=step_peak, warm_start=comparison.optimal)
    assert o.success and o.peak_g <= step_peak + 1e-6
    assert o.touchdown_speed_m_s < comparison.table()["step_flare"]["touchdown_speed_m_s"]


def test_replay_through_the_fast_path(comparison, g_limited):
    o = comparison.optimal
    rp = comparison.table()["optimal_flare_replay"]
    # at the defaults the OCP lands at v = 0, where a relative error is undefined: the replay must
    # land within 5 % of the flare-entry speed (and below the 1 m/s target)
    assert abs(rp["touchdown_speed_m_s"] - o.touchdown_speed_m_s) <= 0.05 * o.start["v"]
    assert rp["touchdown_speed_m_s"] <= 1.0
    # a non-zero prediction (g limit binding): within 5 %, relative
    assert g_limited.converged and g_limited.touchdown_speed_m_s > 3.0
    assert "peak deceleration" in g_limited.binding[0]
    r = oc.flare_metrics(oc.replay_fast(g_limited), g_limited.start["t"])
    assert r["touchdown_speed_m_s"] == pytest.approx(g_limited.touchdown_speed_m_s, rel=0.05)
    # and the kinematic bound is respected (and nearly reached)
    bound = oc.kinematic_touchdown_bound(g_limited.start["v"], 20.0, 0.15)
    assert bound <= g_limited.touchdown_speed_m_s <= bound * 1.1


def test_replay_through_the_fmu_cosimulation(comparison, g_limited):
    from autorotation.studies import cosimulation

    ok, reason, _ = cosimulation.cosimulation_status()
    if not ok:
        pytest.skip(reason)
    o = comparison.optimal
    c = oc.replay_cosim(o, rtol=1e-4)
    v = c.summary["touchdown_speed_m_s"]
    assert abs(v - o.touchdown_speed_m_s) <= 0.05 * o.start["v"]
    assert c.table["theta"][-1] == pytest.approx(o.theta[-1], abs=math.radians(0.05))
    c = oc.replay_cosim(g_limited, rtol=1e-4)
    assert c.summary["touchdown_speed_m_s"] == pytest.approx(g_limited.touchdown_speed_m_s,
                                                             rel=0.05)


def test_impossible_g_limit_is_reported_not_raised():
    o = oc.solve_optimal_flare(DESIGN, SCENARIO, max_g=0.1)
    assert o.converged and not o.success
    assert "cannot be met" in o.message and "peak deceleration a_v <= 0.1 g" in o.message
    assert "no schedule lands slower than 5.7" in o.message
    assert o.binding[0].startswith("peak deceleration")
    # a solver failure (iteration limit) is reported with IPOPT's status, not raised
    o = oc.solve_optimal_flare(DESIGN, SCENARIO, max_iter=2)
    assert not o.success and not o.converged
    assert o.status == "Maximum_Iterations_Exceeded"
    assert "no optimal flare: IPOPT returned Maximum_Iterations_Exceeded" in o.message


@pytest.mark.parametrize("kw, match", [
    (dict(max_g=0.0), "max_g"), (dict(max_g=float("nan")), "max_g"),
    (dict(rate_limit_deg_s=-1.0), "rate_limit"), (dict(theta_min_deg=5.0, theta_max_deg=1.0), "theta_min"),
    (dict(theta_max_deg=45.0), "theta_max"), (dict(n_elements=1), "n_elements"),
    (dict(smooth_width=2.0), "smooth_width"), (dict(theta_min_deg=-1.0), "design pitch"),
])
def test_bad_settings_raise_value_error(kw, match):
    with pytest.raises(ValueError, match=match):
        oc.solve_optimal_flare(DESIGN, SCENARIO, **kw)


# --------------------------------------------------------------------------------------------
# command line and notebook
# --------------------------------------------------------------------------------------------
def _cli(argv):
    from autorotation.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(argv)
    return rc, out.getvalue()


def test_cli_json(tmp_path):
    png = tmp_path / "flare.png"
    rc, out = _cli(["optimal-flare", "--json", "--plot", str(png)])
    assert rc == 0
    d = json.loads(out)
    for k in ("touchdown_speed_m_s", "peak_g", "flare_duration_s", "replay_touchdown_speed_m_s",
              "solver_status", "success", "message", "step_flare_touchdown_speed_m_s",
              "no_flare_touchdown_speed_m_s", "solve_time_s"):
        assert k in d, k
    assert d["solver_status"] == "Solve_Succeeded" and d["success"]
    assert d["touchdown_speed_m_s"] < d["step_flare_touchdown_speed_m_s"]
    assert d["peak_g"] <= 2.24 + 1e-6
    assert png.stat().st_size > 10000


def test_cli_impossible_limit_exits_1_with_a_report():
    rc, out = _cli(["optimal-flare", "--json", "--max-g", "0.1", "--no-replay"])
    assert rc == 1
    d = json.loads(out)
    assert d["success"] is False and "peak deceleration" in d["message"]


@pytest.mark.filterwarnings("ignore::autorotation.simulation.flags.StalledDescentWarning")
def test_a_release_too_low_for_the_flare_names_the_least_h0():
    """From 60 m the GA design deploys at 13.3 m (46.7 m of free fall in 3.09 s), below the 20 m
    flare height; the error's least h0_m (flare height + that drop, ~66.7 m) is where the flare
    becomes possible: 0.5 m above it the flare starts at 20 m."""
    from autorotation.control.references import no_flare_descent

    with pytest.raises(ValueError, match=r"h0_m 60 m: the rotor deploys at 13\.\d m, below flare_height_m 20 m") as e:
        no_flare_descent(Design(), Scenario(h0_m=60.0), 20.0)
    h_min = float(re.search(r"h0_m must exceed ~([\d.]+) m", str(e.value)).group(1))
    assert 60.0 < h_min < 70.0
    _, start = no_flare_descent(Design(), Scenario(h0_m=h_min + 0.5), 20.0)
    assert start["h"] == pytest.approx(20.0, abs=1e-6)


def test_cli_bad_option_is_a_one_line_error(capsys):
    with pytest.raises(SystemExit) as e:
        _cli(["optimal-flare", "--rate-limit-deg-s", "-3"])
    assert e.value.code == 2
    assert "--rate-limit-deg-s must be > 0" in capsys.readouterr().err  # the flag as typed


# the notebook's quick run (studies/optimal_flare.ipynb): tests/test_studies_flare.py


def test_notebook_rejects_bad_parameters(tmp_path):
    pm = pytest.importorskip("papermill")
    with pytest.raises(pm.PapermillExecutionError, match="max_g"):
        pm.execute_notebook(str(ROOT / "studies" / "optimal_flare.ipynb"), str(tmp_path / "o.ipynb"),
                            parameters=dict(quick=True, max_g=-1.0,
                                            results_json=str(tmp_path / "r.json")),
                            kernel_name="python3", progress_bar=False, cwd=str(tmp_path))


# --------------------------------------------------------------------------------------------
# the optimal flare with dynamic inflow (v_i a fifth collocation state)
# --------------------------------------------------------------------------------------------
DYN_SCENARIO = Scenario(inflow="johnson", tip_loss=True, ground_effect=True)


@pytest.fixture(scope="module")
def dynamic_flares():
    """(quasi-steady, dynamic) optimal flares of the GA design with johnson + tip loss + ground
    effect, at the defaults (2.24 g) and with the g limit binding (0.15 g)."""
    from dataclasses import replace

    out = {}
    for dyn in (False, True):
        sc = replace(DYN_SCENARIO, dynamic_inflow=dyn)
        out[dyn] = (oc.solve_optimal_flare(DESIGN, sc),
                    oc.solve_optimal_flare(DESIGN, sc, max_g=0.15, max_touchdown_speed_m_s=None))
    return out


def test_optimal_flare_with_dynamic_inflow_solves_within_its_bounds(dynamic_flares):
    o, lim = dynamic_flares[True]
    st = o.settings
    for r in (o, lim):
        assert r.converged, r.message
        assert r.violations["dynamics (collocation defect, scaled)"] < 1e-6
        assert r.peak_g <= r.settings.max_g + 1e-6
        assert np.max(np.abs(r.theta_dot)) <= math.radians(st.rate_limit_deg_s) + 1e-9
        assert np.all(np.degrees(r.theta) >= st.theta_min_deg - 1e-6)
        assert np.all(np.degrees(r.theta) <= st.theta_max_deg + 1e-6)
        assert np.all(r.v >= -1e-8) and np.all(r.omega >= 0) and abs(r.h[-1]) < 1e-9
        # v_i starts from the (dynamic-inflow) descent's state at the flare height
        assert r.v_i[0] == pytest.approx(r.start["v_i"], abs=1e-12)
    assert o.success and o.touchdown_speed_m_s <= 1.0


def test_dynamic_inflow_changes_the_optimal_flare_little(dynamic_flares):
    """tau = 2R/(3 pi v_h) ~ 0.1 s against a 3-4 s flare: the lag changes the optimum by
    O(tau / t_f).  With the g limit binding below the kinematic need, both land near the kinematic
    bound, which no schedule and no inflow model can beat; the replay through the numpy
    simulation (its own dynamic-inflow state) lands where the OCP says."""
    (qs, qs_lim), (dy, dy_lim) = dynamic_flares[False], dynamic_flares[True]
    assert dy.flare_duration_s == pytest.approx(qs.flare_duration_s, rel=0.1)
    assert abs(dy.touchdown_speed_m_s - qs.touchdown_speed_m_s) <= 0.05 * qs.start["v"]
    bound = oc.kinematic_touchdown_bound(dy_lim.start["v"], dy_lim.start["h"], 0.15)
    assert bound > 3.0
    for r in (qs_lim, dy_lim):
        assert bound - 1e-6 <= r.touchdown_speed_m_s <= 1.1 * bound
        assert any(b.startswith("peak deceleration") for b in r.binding)
    assert dy_lim.touchdown_speed_m_s == pytest.approx(qs_lim.touchdown_speed_m_s, rel=0.05)
    for r in (dy, dy_lim):
        rp = oc.flare_metrics(oc.replay_fast(r), r.start["t"])
        assert abs(rp["touchdown_speed_m_s"] - r.touchdown_speed_m_s) <= 0.05 * r.start["v"]


# --------------------------------------------------------------------------------------------
# the compiled replay (a pitch-schedule table in the C scenario) and the wind (issue 30, item 4)
# --------------------------------------------------------------------------------------------
def _native_or_skip():
    from autorotation.native import descent as native

    if not native.available():
        pytest.skip("no compiled kernel here")
    return native


def test_compiled_replay_lands_where_the_numpy_replay_did(comparison):
    """The replay runs on the compiled path; in still air it lands where the numpy (scipy LSODA,
    Python schedule) replay did: docs/flare.md's 0.140 m/s, within 0.002 m/s (measured: 0.1403
    against 0.1399 m/s, each schedule timed from its own flare crossing)."""
    from dataclasses import replace as _replace

    from autorotation.simulation.descent import simulate_descent

    _native_or_skip()
    o = comparison.optimal
    rp = comparison.replay
    assert rp.summary["integrator"].startswith("compiled C kernel")
    # the previous replay: numpy, its schedule clock from its own flare crossing (a shift of the
    # clock by the 0.13 ms between the two integrations' crossings moves the touchdown by 0.01 m/s)
    sc = _replace(SCENARIO, flare_height_m=20.0, flare_theta_rad=DESIGN.theta_rad)
    t_x = simulate_descent(DESIGN, sc, rtol=oc.REFERENCE_RTOL, backend="numpy").summary["flare_start_time_s"]
    ref = simulate_descent(DESIGN, sc, rtol=oc.REFERENCE_RTOL, output_dt=0.01, backend="numpy",
                           theta_schedule=lambda t, h: float(o.theta_of_time(t - t_x)))
    assert ref.summary["integrator"] == "numpy model, scipy LSODA"
    got = oc.flare_metrics(rp, rp.summary["flare_start_time_s"])
    old = oc.flare_metrics(ref, ref.summary["flare_start_time_s"])
    assert got["touchdown_speed_m_s"] == pytest.approx(old["touchdown_speed_m_s"], abs=0.002)
    assert got["touchdown_speed_m_s"] == pytest.approx(0.140, abs=0.002)  # docs/flare.md
    assert got["flare_duration_s"] == pytest.approx(old["flare_duration_s"], abs=0.002)
    assert got["peak_g"] == pytest.approx(old["peak_g"], abs=1e-3)
    # the table's theta column is the schedule, against the time since the compiled flare crossing
    t = rp.table["t"] - rp.summary["flare_start_time_s"]
    on = t >= 0
    assert np.allclose(rp.table["theta"][on], o.theta_of_time(t[on]), atol=1e-12)
    assert np.all(rp.table["theta"][~on] == DESIGN.theta_rad)


def test_the_c_schedule_is_a_table_in_the_rates():
    """A constant schedule is the step flare to the bit (the schedule's clock, a state of the
    integrator, stays out of the error norms); a bad table is refused by the kernel."""
    from autorotation.control.replay import ScheduledScenario
    from autorotation.simulation.descent import _simulate_descent_native

    _native_or_skip()
    sc = Scenario(flare_height_m=20.0, flare_theta_rad=0.0).validate()
    step = _simulate_descent_native(DESIGN, sc, 1e-7, 0.05)
    for kind in ("time", "height"):  # the schedule replaces the flare pitch (0.3 rad here)
        r = _simulate_descent_native(DESIGN, ScheduledScenario(flare_height_m=20.0, flare_theta_rad=0.3,
                                                               pitch_schedule=(kind, [0.0], [0.0])), 1e-7, 0.05)
        assert r.summary["touchdown_speed_m_s"] == step.summary["touchdown_speed_m_s"]
        assert r.summary["touchdown_time_s"] == step.summary["touchdown_time_s"]
    with pytest.raises(RuntimeError, match="bad pitch schedule"):
        _simulate_descent_native(DESIGN, ScheduledScenario(flare_height_m=20.0,
                                                           pitch_schedule=("time", [0.0, 0.0], [0.0, 0.1])), 1e-7, 0.05)


def test_no_lsoda_path_and_a_budget_instead_of_a_hang(comparison, monkeypatch):
    """With the compiled kernel, the replay (in a wind too) and the no-flare descent in a wind do
    not go through scipy (the still-air start state does: 1.2 s, no Python schedule); a step
    budget (compiled) or a wall-clock budget (numpy fallback) ends a replay with a one-line
    ReplayBudgetExceeded instead of running on."""
    import time

    from autorotation.control import replay as rpl
    from autorotation.physics.wind import WindProfile
    from autorotation.simulation import descent as sd

    _native_or_skip()
    o = comparison.optimal
    windy = Scenario(wind=WindProfile("constant", 8.0, 270.0))

    def no_scipy(*a, **k):
        raise AssertionError("solve_ivp called")

    monkeypatch.setattr(sd, "solve_ivp", no_scipy)
    assert oc.no_flare_descent.__wrapped__(DESIGN, windy, 20.0)[0].summary["integrator"].startswith("compiled")
    r = oc.replay_fast(o, scenario=windy)
    assert r.table["h"][-1] == 0.0 and math.isfinite(r.summary["touchdown_speed_m_s"])
    assert np.max(np.abs(r.table["x"])) > 100.0  # flown in the wind: it drifted
    with pytest.raises(oc.ReplayBudgetExceeded, match="budget of 50 integrator steps") as e:
        oc.replay_fast(o, max_steps=50)
    assert "\n" not in str(e.value)
    monkeypatch.undo()
    monkeypatch.setattr(rpl, "_use_native", lambda *a: False)
    t0 = time.monotonic()
    with pytest.raises(oc.ReplayBudgetExceeded, match="exceeded its 0.2 s budget") as e:
        oc.replay_fast(o, max_wall_s=0.2)
    assert time.monotonic() - t0 < 10.0 and "\n" not in str(e.value)
    with pytest.raises(oc.ReplayBudgetExceeded, match="in a wind needs the compiled kernel"):
        oc.replay_fast(o, scenario=windy)


def test_solve_refuses_a_wind():
    from autorotation.physics.wind import WindProfile

    with pytest.raises(ValueError, match="model is axial") as e:
        oc.solve_optimal_flare(DESIGN, Scenario(wind=WindProfile("constant", 8.0, 270.0)))
    assert "\n" not in str(e.value) and "constant 8 m/s" in str(e.value)
    with pytest.raises(ValueError, match="horizontal start velocity"):
        oc.solve_optimal_flare(DESIGN, Scenario(vx0_m_s=5.0))


def _cli_subprocess(args, timeout):
    import os
    import subprocess
    import sys

    env = dict(os.environ, PYTHONPATH=str(ROOT / "components"))
    return subprocess.run([sys.executable, "-m", "autorotation", "optimal-flare", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout, env=env)


def test_cli_wind_ends_in_time_and_says_what_it_did():
    """`optimal-flare --wind 8` used to run for over 12 minutes inside the replay's LSODA: now it
    ends (about 13 s here, bound 120 s) with exit 0 or 2 (2: one line), and its JSON says that the
    schedule was optimised in still air and flown in the wind, where it lands otherwise."""
    proc = _cli_subprocess(["--wind", "8", "--json"], timeout=120)
    assert proc.returncode in (0, 2), proc.stderr[-2000:]
    if proc.returncode == 2:
        assert len(proc.stderr.strip().splitlines()) == 1 and proc.stdout == ""
        return
    d = json.loads(proc.stdout)
    assert d["optimised_in_still_air"] is True and d["wind"].startswith("constant 8 m/s")
    assert "flown in the wind" in d["message"].lower() and "axial" in d["message"]
    # the replay is the wind's: it does not land where the still-air replay does (0.140 m/s)
    assert abs(d["replay_touchdown_speed_m_s"] - 0.140) > 0.1
    assert d["success"] == (d["replay_touchdown_speed_m_s"] <= 1.0)


def test_cli_wind_without_the_replay_is_a_one_line_error(capsys):
    """Refused before anything is solved: in-process (the subprocess it once ran in cost a fresh
    interpreter's imports, ~12 s under load, for an argument check)."""
    from autorotation.cli import main

    with pytest.raises(SystemExit) as e:
        main(["optimal-flare", "--wind", "8", "--no-replay"])
    cap = capsys.readouterr()
    assert e.value.code == 2 and cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and "--no-replay" in lines[0] and "axial" in lines[0]
