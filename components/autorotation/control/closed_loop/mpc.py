"""(c) The receding-horizon flare (MPC): the casadi optimal-flare problem re-solved on line on the
estimated state, on a shrinking horizon to touchdown, warm-started.

The problem solved at every re-solve is the optimal flare of :mod:`autorotation.control` (the
same transcription, :class:`autorotation.control.collocation.FlareNLP`, the same dynamics
:mod:`autorotation.control.dynamics` written once against ``xp``): from the start state
x0 = (h, v, omega, theta) to the touchdown h(t_f) = 0 with t_f free,

    min v(t_f)^2 + eps int (u/u_max)^2 dt,  a_v <= a_max g0, |d theta/dt| <= u_max, theta in travel

so the horizon shrinks with the height left (t_f -> 0 at touchdown).  x0 is a parameter of the
casadi problem, which is built once per design/scenario/mesh (cached); a re-solve costs the solver's
iterations only.

Made fast by measured means (docs/closed_loop.md, "MPC"): a coarse mesh (N = 8 Radau elements of
degree 2, 16 collocation points, 73 unknowns, against the offline problem's 30 x 3), and casadi's
``sqpmethod`` with the active-set QP ``qrqp`` and the exact Hessian of the SX problem instead of
IPOPT (an interior-point method warm-starts poorly: it re-enters the barrier; SQP from the
previous optimum needs 2-4 iterations), with a budget of 5 SQP iterations per re-solve (with
10, the CPU time's p99 over 20 nominal samples was 190-305 ms against the 0.2 s period).
Warm start: the previous solution shifted by the time since it was computed (its trajectory
interpolated at the new node times, t_f shortened by the elapsed time) and its multipliers.

The law, per sample: latched at h_est <= the trigger height (the optimal problem's flare height,
plus the sample's trigger offset), like the tracking law; a re-solve every ``period_s`` while
h_est > ``h_freeze_m`` (latched: below it, and for a climbing stage, v_est <= 0, the plan is held)
; between re-solves and once held, the pitch command follows the last plan against the time
since it was solved, taken at the end of the control period (over which the servo ramps):

    theta_cmd(t) = theta_plan(t + dt - t_solve) + k_v (v_est - v_plan(t - t_solve))

with the tracking law's speed feedback on the plan, k_v = 1 deg per m/s (its gain, not tuned for
the MPC; without it, p95 was 3.50 m/s instead of 0.85 m/s on 20 nominal samples, the plan
alone being flown open loop between re-solves and in the held last 0.5 m)

(the plan against the height instead, as the tracking law flies its schedule, landed at 0.54 m/s
with perfect knowledge instead of 0.027 m/s: the coarse plan's 17 nodes interpolated in height
miss the steep pitch rise of the last metre).

The start pitch of a re-solve is the law's own previous command (the controller does not measure
the pitch; with an ideal servo it is the pitch).  The solve is taken as instantaneous (the plan
applies from the period it was solved in); the benchmark measures that its time is below the
period.  A failed solve (no convergence within the iteration budget, e.g. from a state where the g
limit cannot be met) keeps the previous plan on its own clock (the nominal plan for a first
solve) and is retried one period later; :attr:`MPC.log` counts them.  (Taking the last
iterate instead flew one sample of four into the ground at 16 m/s.)

Real-time safeguards (a bounded solve, the standard real-time-iteration fallback): a CPU budget
per solve (``cpu_budget_s``, 0.1 s = half the period): casadi's iteration callback stops the SQP
at its next step once the budget is spent, and the stopped solve is a failed one (the previous
plan is kept); the bound is the budget plus one SQP step.  Optionally (``tube_v_m_s``,
``tube_h_m``, off by default: it halves the solves, but small runs disagree on its touchdown
cost and it raises the share of failed solves; docs/closed_loop.md, "Real-time safeguards") a due
re-solve is skipped while the estimate stays in a tube about the plan that narrows in
proportion to the height left.

The model the MPC holds is the nominal one (the design's mass, the standard day, the scenario's
inflow model); the samples' dispersions are what its feedback must absorb.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from ...simulation.descent import Design, Scenario
from ..collocation import flare_nlp
from ..problem import FlareSettings

DEFAULT_PERIOD_S = 0.2        # the re-solve rate: 5 Hz
DEFAULT_ELEMENTS = 8
DEFAULT_DEGREE = 2
DEFAULT_H_FREEZE_M = 0.5      # below it no re-solve: the plan is held (t_f -> 0 degenerates)
DEFAULT_MAX_ITER = 5            # SQP iterations per re-solve: a bounded solve time (10 gave CPU p99 190-305 ms)
QP_MAX_ITER = 100             # qrqp's active-set iterations per QP (a degenerate QP took 1.5 s)
DEFAULT_CPU_BUDGET_S = 0.1    # CPU time after which the SQP stops at its next iteration's end
DEFAULT_MAX_ITER_LS = 3       # line-search steps per SQP iteration (casadi's default)
DEFAULT_TUBE_V_M_S = 0.0      # re-solve only when |v_est - v_plan| exceeds it (0: every period)
DEFAULT_TUBE_H_M = 0.0        # ... or |h_est - h_plan| exceeds it


@dataclass(frozen=True)
class MPCSettings:
    """The MPC's tuning (SI units): re-solve period, mesh, freeze height, the SQP's iteration
    budget and tolerances; ``cpu_budget_s``: the CPU time (process_time) after which the SQP
    stops at the end of its current iteration (inf: none; a stopped solve is a failed one);
    ``max_iter_ls``, ``qp_max_iter``: the line search's and qrqp's iteration caps;
    ``tube_v_m_s``, ``tube_h_m``: a due re-solve is skipped while the estimate stays within the
    plan's tube (|v_est - v_plan| and |h_est - h_plan| both within them times h_est / the trigger
    height, a tube that narrows to the ground; 0: re-solve every period);
    ``k_v_deg_per_m_s``: the speed feedback on the plan between re-solves
    (0: none); ``flare``: the optimal-flare problem's limits (:class:`FlareSettings`)."""

    period_s: float = DEFAULT_PERIOD_S
    n_elements: int = DEFAULT_ELEMENTS
    degree: int = DEFAULT_DEGREE
    h_freeze_m: float = DEFAULT_H_FREEZE_M
    max_iter: int = DEFAULT_MAX_ITER
    cpu_budget_s: float = DEFAULT_CPU_BUDGET_S
    max_iter_ls: int = DEFAULT_MAX_ITER_LS
    qp_max_iter: int = QP_MAX_ITER
    tube_v_m_s: float = DEFAULT_TUBE_V_M_S
    tube_h_m: float = DEFAULT_TUBE_H_M
    k_v_deg_per_m_s: float = 1.0
    tol_pr: float = 1e-7
    tol_du: float = 1e-6
    flare: FlareSettings = FlareSettings()

    def __post_init__(self):
        if not (math.isfinite(self.period_s) and 0.005 <= self.period_s <= 2.0):
            raise ValueError(f"period_s must lie in [0.005, 2] s, got {self.period_s!r}")
        if not (math.isfinite(self.h_freeze_m) and 0.0 <= self.h_freeze_m < self.flare.flare_height_m):
            raise ValueError(f"h_freeze_m must lie in [0, flare height), got {self.h_freeze_m!r}")
        for name in ("cpu_budget_s", "tube_v_m_s", "tube_h_m"):
            x = getattr(self, name)
            if not (isinstance(x, (int, float)) and not isinstance(x, bool) and x >= 0.0 and x == x):
                raise ValueError(f"{name} must be a number >= 0 (inf: none), got {x!r}")
        for name, lo, hi in (("n_elements", 2, 60), ("degree", 1, 5), ("max_iter", 1, 1000),
                             ("max_iter_ls", 0, 100), ("qp_max_iter", 1, 10_000)):
            x = getattr(self, name)
            if isinstance(x, bool) or int(x) != x or not lo <= int(x) <= hi:
                raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {x!r}")
        self.flare.validate()


_SOLVERS: dict = {}


class FlareMPCProblem:
    """The shrinking-horizon problem of the module docstring for one design/scenario/settings:
    the cached :class:`FlareNLP` and its ``sqpmethod``/``qrqp`` solver, a nominal solution (from
    the nominal flare start, the first guess of every sample), :meth:`solve` from any start state
    and :meth:`shift` (the warm start)."""

    def __init__(self, design: Design, scenario: Scenario, settings: MPCSettings, guess=None):
        import casadi as ca

        from ..solve import solve_optimal_flare, still_air

        self.design, self.scenario, self.settings = design, still_air(scenario), settings
        st = settings.flare
        self.nlp = nlp = flare_nlp(design, replace(self.scenario, flare_height_m=None),
                                   float(st.flare_height_m), int(settings.n_elements), int(settings.degree),
                                   float(st.smooth_width))
        if nlp.momentum or nlp.dynamic:
            raise ValueError("the MPC supports the paper inflow model (v_i explicit) only")
        self.u_max = st.rate_limit_rad_s
        self.p_tail = np.array([st.regularisation, self.u_max])
        key = (id(nlp), settings.max_iter, settings.tol_pr, settings.tol_du, settings.cpu_budget_s,
               settings.max_iter_ls, settings.qp_max_iter)
        if key not in _SOLVERS:
            budget = _CPUBudget(float(settings.cpu_budget_s), nlp.nlp)
            opts = dict(qpsol="qrqp", qpsol_options=dict(print_iter=False, print_header=False,
                                                          error_on_fail=False,
                                                          max_iter=int(settings.qp_max_iter)),
                        max_iter_ls=int(settings.max_iter_ls),
                        print_time=False, print_header=False, print_iteration=False, print_status=False,
                        max_iter=int(settings.max_iter), tol_pr=float(settings.tol_pr),
                        tol_du=float(settings.tol_du), error_on_fail=False,
                        show_eval_warnings=False)   # NaN probes of the line search (SQP backs off)
            if math.isfinite(budget.budget_s):
                opts["iteration_callback"] = budget
            _SOLVERS[key] = (ca.nlpsol("flare_mpc", "sqpmethod", nlp.nlp, opts), budget)
        self.solver, self._budget = _SOLVERS[key]
        # the nominal solution (the first guess of every sample): from ``guess``, an optimal flare
        # on any mesh interpolated onto this one, or solved here (IPOPT) on this mesh; then
        # converged by this solver from the nominal start
        if guess is None:
            guess = solve_optimal_flare(design, self.scenario, st, n_elements=settings.n_elements,
                                        degree=settings.degree)
            if not guess.converged:
                raise RuntimeError(f"the MPC's nominal flare did not solve: {guess.message}")
        tf = guess.flare_duration_s
        tn = nlp.tau_nodes[1:] * tf
        X = np.vstack([np.interp(tn, guess.t, a) for a in (guess.h, guess.v, guess.omega, guess.theta)])
        th_e = np.interp(np.linspace(0.0, tf, nlp.N + 1), guess.t, guess.theta)
        w = nlp.pack(X, np.clip(np.diff(th_e) / (tf / nlp.N), -self.u_max, self.u_max), tf)
        self.x0_nominal = np.array([guess.h[0], guess.v[0], guess.omega[0], guess.theta[0]])
        lam_x = lam_g = None
        for _ in range(max(3, 60 // int(settings.max_iter))):
            sol = self.solve(self.x0_nominal, w, lam_x, lam_g)
            w, lam_x, lam_g = sol["w"], sol["lam_x"], sol["lam_g"]
            if sol["success"]:
                break
        if not sol["success"]:
            raise RuntimeError(f"the MPC's nominal flare did not converge ({sol['status']})")
        self.w_nominal, self.lam_x_nominal, self.lam_g_nominal = w, lam_x, lam_g
        self.nominal_plan = dict(t=sol["t"], theta=sol["theta"], v=sol["v"], h=sol["h"])
        self.nominal_touchdown_m_s = float(w[nlp.iX][nlp.n_x * (nlp.n_col - 1) + 1] * nlp.scale[1])

    def unpack(self, w):
        """(node times (1 + N d,) s from the solve, states at the nodes (4, N d) excluding x0,
        pitch rate per element (N,), t_f)."""
        nlp = self.nlp
        X = w[nlp.iX].reshape(nlp.n_col, nlp.n_x).T * nlp.scale[:, None]
        tf = float(w[nlp.itf])
        return nlp.tau_nodes * tf, X, w[nlp.iU], tf

    def shift(self, w, x0_prev, elapsed):
        """The warm start for a re-solve ``elapsed`` seconds after the solve that gave ``w`` (from
        ``x0_prev``): the trajectory interpolated at the new node times, t_f shortened."""
        nlp = self.nlp
        t, X, U, tf = self.unpack(w)
        tf_new = max(tf - elapsed, 0.05 * tf, 1e-3)
        nodes = np.hstack([np.asarray(x0_prev, dtype=float)[:, None], X])
        tn = elapsed + nlp.tau_nodes[1:] * tf_new
        Xn = np.vstack([np.interp(tn, t, row) for row in nodes])
        te = np.linspace(0.0, tf, nlp.N + 1)
        mid = elapsed + (np.arange(nlp.N) + 0.5) / nlp.N * tf_new
        Un = U[np.clip(np.searchsorted(te, mid) - 1, 0, nlp.N - 1)]
        return nlp.pack(Xn, Un, tf_new)

    def solve(self, x0, w0, lam_x0, lam_g0):
        """One solve from x0 = (h, v, omega, theta); returns dict w, lam_x, lam_g, the plan (t,
        theta at the nodes), success, iterations, status and the CPU and wall time (s)."""
        nlp = self.nlp
        x0 = np.asarray(x0, dtype=float)
        lbx, ubx, lbg, ubg = nlp.bounds(self.settings.flare, x0, 1.0)
        # the problem's floor on t_f, 0.02 h / v, exceeds its ceiling for a stage that has
        # (nearly) stopped above the ground: floor it at a hundredth of the ceiling there
        lbx[nlp.itf] = min(lbx[nlp.itf], 0.01 * ubx[nlp.itf])
        args = dict(x0=np.clip(w0, lbx, ubx), p=np.concatenate([x0, self.p_tail]), lbx=lbx, ubx=ubx,
                    lbg=lbg, ubg=ubg)
        if lam_x0 is not None:
            args.update(lam_x0=lam_x0, lam_g0=lam_g0)
        c0, t0 = time.process_time(), time.perf_counter()
        self._budget.start = c0
        sol = self.solver(**args)
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
        stats = self.solver.stats()
        w = np.asarray(sol["x"], dtype=float).ravel()
        ok = bool(stats.get("success", False))
        finite = bool(np.all(np.isfinite(w)))
        t, X, _, tf = self.unpack(w if finite else args["x0"])
        return dict(w=w if finite else args["x0"], lam_x=np.asarray(sol["lam_x"], dtype=float).ravel(),
                    lam_g=np.asarray(sol["lam_g"], dtype=float).ravel(), t=t,
                    theta=np.concatenate([[x0[3]], X[3]]), v=np.concatenate([[x0[1]], X[1]]),
                    h=np.concatenate([[x0[0]], X[0]]),
                    success=ok, finite=finite, tf=tf,
                    iterations=int(stats.get("iter_count", 0)), status=str(stats.get("return_status")),
                    cpu_s=cpu, wall_s=wall)


class MPC:
    """(c) of :mod:`.controllers`: the receding-horizon law of the module docstring.  ``flare``:
    an optimal-flare result (any mesh) for the first guess (default: solved on the MPC's mesh);
    ``tuning``: fields of :class:`MPCSettings`.  ``log``: one (cpu_s, wall_s, iterations,
    success) per solve, in this process."""

    name = "mpc"

    def __init__(self, design: Design = Design(), scenario: Scenario = Scenario(),
                 settings: MPCSettings | None = None, flare=None, **tuning):
        self.settings = replace(settings or MPCSettings(), **tuning)
        self.design, self.scenario, self.flare = design, scenario, flare
        self._problem = None
        self.log = []
        st = self.settings.flare
        self.p = dict(theta_design=float(design.theta_rad), trigger_m=float(st.flare_height_m))

    @property
    def problem(self) -> FlareMPCProblem:
        if self._problem is None:
            self._problem = FlareMPCProblem(self.design, self.scenario, self.settings, self.flare)
        return self._problem

    def __getstate__(self):      # the casadi solver stays in its process (workers rebuild it)
        d = dict(self.__dict__)
        d["_problem"], d["log"] = None, []
        return d

    def init(self, n, trigger_offset_m=0.0):
        pr = self.problem
        n_nodes = 1 + pr.nlp.n_col
        return dict(fired=np.zeros(n, dtype=bool), trigger=self.p["trigger_m"] + trigger_offset_m,
                    t_solve=np.full(n, -np.inf), t_try=np.full(n, -np.inf), x0=np.zeros((n, 4)),
                    cmd=np.full(n, self.p["theta_design"]),
                    w=np.repeat(pr.w_nominal[None, :], n, axis=0),
                    lam_x=np.repeat(pr.lam_x_nominal[None, :], n, axis=0),
                    lam_g=np.repeat(pr.lam_g_nominal[None, :], n, axis=0),
                    held=np.zeros(n, dtype=bool), plan_t=np.tile(np.arange(n_nodes, dtype=float), (n, 1)),
                    plan_v=np.zeros((n, n_nodes)), plan_h=np.zeros((n, n_nodes)), plan_theta=np.full((n, n_nodes), self.p["theta_design"]))

    def command(self, state, est, p, xp=np):
        pr, s = self.problem, self.settings
        t, dt = float(est["t"]), float(est["dt"])
        h, v, w = (np.asarray(est[k], dtype=float) for k in ("h", "v", "omega"))
        first = np.logical_and(~state["fired"], h <= state["trigger"])
        fired = np.logical_or(state["fired"], first)
        held = state["held"] | (fired & (h <= s.h_freeze_m))
        # no re-solve once held, nor for a climbing stage (v >= 0 is a bound of the problem)
        due = fired & ~held & (v > 0.0) & (t - state["t_try"] >= s.period_s - 1e-9)
        st = {k: (a.copy() if isinstance(a, np.ndarray) else a) for k, a in state.items()}
        if s.tube_v_m_s > 0.0 or s.tube_h_m > 0.0:
            # within the plan's tube: no re-solve this period (the first solve is always made)
            # the tube narrows in proportion to the height left (a re-solve every period at the ground)
            age, f = t - st["t_solve"], np.clip(h / st["trigger"], 0.0, 1.0)
            inside = ((np.abs(v - interp_rows(age, st["plan_t"], st["plan_v"])) <= s.tube_v_m_s * f)
                      & (np.abs(h - interp_rows(age, st["plan_t"], st["plan_h"])) <= s.tube_h_m * f))
            skip = due & ~first & inside
            st["t_try"][skip] = t
            due = due & ~skip
        for i in np.flatnonzero(due):
            x0 = np.array([h[i], v[i], w[i], st["cmd"][i]])
            if first[i]:
                w0 = pr.w_nominal
            else:
                w0 = pr.shift(st["w"][i], st["x0"][i], t - st["t_solve"][i])
            sol = pr.solve(x0, w0, st["lam_x"][i], st["lam_g"][i])
            st["t_try"][i] = t
            self.log.append((sol["cpu_s"], sol["wall_s"], sol["iterations"], sol["success"]))
            if not sol["success"]:
                if not first[i]:
                    continue   # keep the previous plan, on its own clock
                sol = dict(pr.nominal_plan, w=pr.w_nominal, lam_x=pr.lam_x_nominal, lam_g=pr.lam_g_nominal)
            st["w"][i], st["lam_x"][i], st["lam_g"][i] = sol["w"], sol["lam_x"], sol["lam_g"]
            st["plan_t"][i], st["plan_theta"][i], st["plan_v"][i] = sol["t"], sol["theta"], sol["v"]
            st["plan_h"][i] = sol["h"]
            st["x0"][i], st["t_solve"][i] = x0, t
        tau = t + dt - st["t_solve"]
        k_v = math.radians(s.k_v_deg_per_m_s)
        plan = (interp_rows(tau, st["plan_t"], st["plan_theta"])
                + k_v * (v - interp_rows(tau - dt, st["plan_t"], st["plan_v"])))
        planned = np.where(fired, plan, p["theta_design"])
        st["cmd"], st["fired"], st["held"] = planned, fired, held
        return planned, st


class _CPUBudget:
    """The solve's CPU budget: a casadi iteration callback (called with the iterate before every
    SQP step) that returns 1, casadi's request to stop, once the process's CPU
    time since :attr:`start` exceeds ``budget_s``.  The bound is thus the budget plus one
    iteration (a QP and its line search), not a hard deadline."""

    def __new__(cls, budget_s, nlp):
        import casadi as ca

        class Budget(ca.Callback):
            def __init__(self):
                ca.Callback.__init__(self)
                self.budget_s, self.start = budget_s, math.inf
                x, g, p = (nlp[k] for k in ("x", "g", "p"))
                self._sp = dict(f=ca.Sparsity.dense(1), x=ca.Sparsity.dense(x.numel()),
                                lam_x=ca.Sparsity.dense(x.numel()), g=ca.Sparsity.dense(g.numel()),
                                lam_g=ca.Sparsity.dense(g.numel()), lam_p=ca.Sparsity.dense(p.numel()))
                self.construct("mpc_cpu_budget", {})

            def get_n_in(self):
                return ca.nlpsol_n_out()

            def get_n_out(self):
                return 1

            def get_name_in(self, i):
                return ca.nlpsol_out(i)

            def get_name_out(self, i):
                return "stop"

            def get_sparsity_in(self, i):
                return self._sp.get(ca.nlpsol_out(i), ca.Sparsity(0, 0))

            def eval(self, arg):
                return [1 if time.process_time() - self.start > self.budget_s else 0]

        return Budget()


def interp_rows(x, xs, ys):
    """np.interp of x[i] on the row (xs[i], ys[i]) for every i at once (xs rows increasing; held
    at the end values outside)."""
    x = np.asarray(x, dtype=float)
    j = np.clip(np.sum(xs <= x[:, None], axis=1) - 1, 0, xs.shape[1] - 2)
    r = np.arange(xs.shape[0])
    x0, x1 = xs[r, j], xs[r, j + 1]
    f = np.clip((x - x0) / np.where(x1 > x0, x1 - x0, 1.0), 0.0, 1.0)
    return ys[r, j] + f * (ys[r, j + 1] - ys[r, j])


def solve_time_stats(log) -> dict:
    """p50/p99/max of the CPU and wall time per solve (s), iterations and failures of an
    :attr:`MPC.log`."""
    a = np.array([r[:3] for r in log], dtype=float).reshape(-1, 3)
    q = lambda x, pc: float(np.percentile(x, pc)) if x.size else math.nan
    return dict(solves=int(a.shape[0]), cpu_p50_s=q(a[:, 0], 50), cpu_p99_s=q(a[:, 0], 99),
                cpu_max_s=float(a[:, 0].max()) if a.size else math.nan,
                wall_p50_s=q(a[:, 1], 50), wall_p99_s=q(a[:, 1], 99),
                iterations_p50=q(a[:, 2], 50), iterations_max=int(a[:, 2].max()) if a.size else 0,
                failures=int(sum(1 for r in log if not r[3])))
