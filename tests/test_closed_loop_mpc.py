"""The MPC of the closed-loop flare (autorotation.control.closed_loop.mpc, docs/closed_loop.md
"MPC"): with perfect knowledge it lands as the open-loop replay does or softer, and a warm-started
re-solve reaches the cold solve's optimum."""
import numpy as np
import pytest

from autorotation.control.closed_loop import simulate_closed_loop
from autorotation.control.closed_loop import actuator as act
from autorotation.control.closed_loop import dispersion as dsp
from autorotation.control.closed_loop import sensors as sen
from autorotation.control.closed_loop.mpc import MPC, solve_time_stats

# the compiled replay of the default optimal flare (docs/flare.md; tests/test_flare.py checks it to
# 0.002 m/s): the open-loop reference of issue 28's "within 0.05 m/s"
REPLAY_TOUCHDOWN_M_S = 0.140


@pytest.fixture(scope="module")
def mpc_perfect():
    """The MPC (5 Hz re-solves, 8 x 2 Radau mesh, SQP) flown once with perfect knowledge."""
    c = MPC()
    res = simulate_closed_loop(c, n=1, sensors=sen.PERFECT, actuator=act.IDEAL, dispersion=dsp.NONE)
    return c, res


def test_mpc_with_perfect_knowledge_lands_within_the_replay(mpc_perfect):
    """With the true state and an ideal servo the MPC re-solves the flare every 0.2 s on the state
    and lands no faster than the open-loop replay + 0.05 m/s and under the 2.24 g limit, every
    re-solve converged.  Like the tracking law it lands softer than the replay (measured 0.043 m/s
    against 0.140 m/s): the re-solves on the true state take out the replay's model gap."""
    c, res = mpc_perfect
    assert res.landed[0]
    assert 0.0 <= res.touchdown_speed_m_s[0] <= REPLAY_TOUCHDOWN_M_S + 0.05
    assert res.peak_g[0] <= c.settings.flare.max_g + 0.05
    st = solve_time_stats(c.log)
    assert st["solves"] >= 10 and st["failures"] == 0   # ~4 s below 20 m at 5 Hz


def test_mpc_warm_start_gives_the_cold_solution(mpc_perfect):
    """A re-solve 0.2 s into the flare from a state off the plan (v + 0.3 m/s): warm-started (the
    nominal plan shifted by 0.2 s, its multipliers) and cold (the unshifted nominal guess, no
    multipliers) reach the same optimum: t_f within 1 ms, the pitch plan within 0.01 deg; the warm
    start takes no more SQP iterations."""
    pr = mpc_perfect[0].problem
    t, X, _, _ = pr.unpack(pr.w_nominal)
    nodes = np.hstack([pr.x0_nominal[:, None], X])
    x1 = np.array([np.interp(0.2, t, row) for row in nodes]) + np.array([0.0, 0.3, 0.0, 0.0])
    warm = pr.solve(x1, pr.shift(pr.w_nominal, pr.x0_nominal, 0.2), pr.lam_x_nominal, pr.lam_g_nominal)
    cold, w, lam, iters = None, pr.w_nominal, (None, None), 0
    for _ in range(6):
        cold = pr.solve(x1, w, *lam)
        w, lam, iters = cold["w"], (cold["lam_x"], cold["lam_g"]), iters + cold["iterations"]
        if cold["success"]:
            break
    assert warm["success"] and cold["success"]
    assert warm["tf"] == pytest.approx(cold["tf"], abs=1e-3)
    assert np.degrees(np.max(np.abs(warm["theta"] - cold["theta"]))) < 0.01
    assert warm["iterations"] <= iters


def test_mpc_cpu_budget_stops_the_sqp_at_an_iteration_end(mpc_perfect):
    """The CPU budget (casadi's iteration callback): with a zero budget the SQP from a state off
    the plan stops at its first check (casadi calls it before every step) and reports failure (the law then keeps its previous
    plan); with the default budget the same re-solve converges."""
    pr = mpc_perfect[0].problem
    t, X, _, _ = pr.unpack(pr.w_nominal)
    nodes = np.hstack([pr.x0_nominal[:, None], X])
    x1 = np.array([np.interp(0.2, t, row) for row in nodes]) + np.array([0.0, 0.3, 0.0, 0.0])
    w0 = pr.shift(pr.w_nominal, pr.x0_nominal, 0.2)
    budget = pr._budget.budget_s
    try:
        pr._budget.budget_s = 0.0
        stopped = pr.solve(x1, w0, pr.lam_x_nominal, pr.lam_g_nominal)
    finally:
        pr._budget.budget_s = budget
    full = pr.solve(x1, w0, pr.lam_x_nominal, pr.lam_g_nominal)
    assert not stopped["success"] and stopped["status"] == "User_Requested_Stop"
    assert full["success"] and stopped["iterations"] <= 1 < full["iterations"]


def test_mpc_tube_solves_less_and_still_lands_within_the_replay(mpc_perfect):
    """Re-solving only when the estimate leaves the plan's tube (narrowing with the height left):
    with perfect knowledge fewer re-solves than every period, and the landing still within the
    open-loop replay + 0.05 m/s."""
    c, _ = mpc_perfect
    tube = MPC(tube_v_m_s=0.3, tube_h_m=0.3)
    tube._problem = c.problem     # the same problem and solver (the tube is the law's, not the solve's)
    res = simulate_closed_loop(tube, n=1, sensors=sen.PERFECT, actuator=act.IDEAL, dispersion=dsp.NONE)
    assert res.landed[0]
    assert 0.0 <= res.touchdown_speed_m_s[0] <= REPLAY_TOUCHDOWN_M_S + 0.05
    assert 1 <= solve_time_stats(tube.log)["solves"] < solve_time_stats(c.log)["solves"]
