"""The robust design objective for ``differential_evolution`` (a capability: the uncertainty model,
the Monte Carlo and its statistics are :mod:`autorotation.studies.robust`, whose module docstring
states the training set and the objective).

J = max (or the 95th percentile) of the touchdown speeds over the training points (the tolerance
box's corners and the nominal scenario at pitch -tol, 0, +tol, from every deploy altitude, each
with every inflow model of the uncertainty's ``inflow_models``: the model-form uncertainty)
+ ``stall_penalty_m_s`` x (stalled points, stall-margin points included)
+ ``transient_penalty_m_s`` x (tolerance points landing out of their terminal equilibrium)
+ ``infeasible_penalty_m_s`` x (tolerance points whose blade fails any structural check: structural
mass model only, :func:`autorotation.physics.structure.structural_margins` (every check of
:mod:`autorotation.physics.blade_checks`) at the touchdown rotor speed and the deployment peak of
each descent).

Screening (``screen_scenarios`` k > 0, statistic "max" only): ``differential_evolution`` keeps a trial
only if its J is <= its parent's (``updating="deferred"``: trial i against member i), so a trial whose
J provably exceeds the parent's is rejected whatever its exact value.  J is bounded below by the
same formula over any subset of the training scenarios (the max of a subset <= the max; the penalty
counts only grow; a design with a failed descent scores max(``penalty``, the formula over the
points that ran), which only grows too), so J >= J_subset with no exception.  Each
trial is first run at the k scenarios that most often held the worst tolerance point so far; only
the trials whose bound does not exceed their parent's J are run at the rest.  The optimiser's
trajectory, and so its optimum, is unchanged (the rejected trials' returned J is the bound, flagged
in ``history``).  The parents' J come from ``differential_evolution``'s own callback
(``intermediate_result.population_energies``, :meth:`RobustEvaluator.callback`); those of the first
generation are the initial population's own J, in the order ``differential_evolution`` keeps them
(:meth:`RobustEvaluator._evaluate_kwargs`), so only the initial population is run in full.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..simulation.flags import quiet
from ..simulation.descent import Design, Scenario, simulate_batch, simulate_descent
from ..simulation.touchdown import touchdown_state
from .population import INFEASIBLE_PENALTY_M_S, PopulationEvaluator, batch_feasible

__all__ = ["RobustEvaluator", "robust_group_task", "STALLED_FRACTION", "DESIGN_KEYS"]

STALLED_FRACTION = 0.99  # stalled span fraction at touchdown above which the descent counts as stalled
DESIGN_KEYS = ("nb", "radius_m", "chord_m", "theta_deg")


def robust_group_task(args):
    """One scenario of the training set for a whole population: (touchdown speeds, stalled flags,
    omega at touchdown, equilibrium flags at touchdown, structurally feasible flags), each of shape
    (n,), for designs (nb, R, c, theta_rad) in ``scenario``.  A batch that raises is redone design
    by design; a design that still fails gets nan."""
    nb, R, c, th, scenario, rtol = args
    fe = np.ones(len(R), dtype=bool)
    try:
        out = simulate_batch(nb, R, c, th, scenario, rtol=rtol)
        v, w = np.asarray(out["touchdown_speed_m_s"], float), np.asarray(out["omega_touchdown_rad_s"], float)
        fe = batch_feasible(scenario, nb, R, c, out)
    except (ValueError, RuntimeError):
        v, w = np.full(len(R), np.nan), np.full(len(R), np.nan)
        for k in range(len(R)):
            try:
                with quiet():
                    s = simulate_descent(Design(nb=int(nb[k]), radius_m=float(R[k]), chord_m=float(c[k]),
                                                theta_rad=float(th[k])), scenario, rtol=rtol, output_dt=1.0).summary
                v[k], w[k] = s["touchdown_speed_m_s"], s["omega_touchdown_rad_s"]
                fe[k] = s.get("structurally_feasible", True)
            except (ValueError, RuntimeError):
                pass
    ok = np.isfinite(v)
    sf, eq = np.ones(len(R)), np.zeros(len(R), dtype=bool)
    if ok.any():
        st = touchdown_state(nb[ok], R[ok], c[ok], th[ok], scenario, v[ok], w[ok])
        sf[ok], eq[ok] = st["stalled_fraction"], st["equilibrium"]
    return v, sf >= STALLED_FRACTION, w, eq, fe


class RobustEvaluator(PopulationEvaluator):
    """Robust objective for ``differential_evolution(..., vectorized=True)`` (module docstring).

    ``uncertainty``: an :class:`autorotation.studies.robust.Uncertainty` (its ``corners`` around
    ``base`` and ``pitch_deg`` define the training set: every other field of ``base`` is kept).

    Called with x of shape (4, S) -- rows N_b, R (m), c (m), theta (deg) -- it runs one
    ``simulate_batch`` per training scenario with the S designs at every pitch level (S x levels
    rotors per call; the calls are spread over ``executor`` if given) and returns J, shape (S,).
    ``history`` rows: nb, R, c, theta_deg, J, worst-case speed, number of stalled points, number of
    transient touchdowns, complete (1: every training point run; 0: screened out, J its lower bound)
    (``n_evaluations`` and ``best_so_far`` as for the GA's :class:`PopulationEvaluator`).
    ``screen_scenarios``: the screening of the module docstring (0: off), fed by :meth:`callback`.
    """

    def __init__(self, uncertainty, base: Scenario = Scenario(),
                 rtol: float = 1e-4, statistic: str = "max", stall_margin_deg: float = 0.15,
                 stall_penalty_m_s: float = 10.0, executor=None, penalty: float = 1e3,
                 altitudes_m=(3000.0, 6000.0), transient_penalty_m_s: float = 10.0,
                 infeasible_penalty_m_s: float = INFEASIBLE_PENALTY_M_S, screen_scenarios: int = 0):
        if statistic not in ("max", "p95"):
            raise ValueError(f"statistic must be 'max' or 'p95', got {statistic!r}")
        self.uncertainty, self.base, self.rtol = uncertainty, base, rtol
        self.statistic = statistic
        self.stall_margin_deg = float(stall_margin_deg)
        self.stall_penalty_m_s = float(stall_penalty_m_s)
        self.executor = executor
        self.penalty = float(penalty)
        self.altitudes_m = tuple(float(h) for h in altitudes_m) or (float(base.h0_m),)
        self.transient_penalty_m_s = float(transient_penalty_m_s)
        self.infeasible_penalty_m_s = float(infeasible_penalty_m_s)
        self.scenarios = [sc for h in self.altitudes_m for sc in uncertainty.corners(replace(base, h0_m=h))]
        p = uncertainty.pitch_deg
        self.pitch_levels = sorted({-p, 0.0, p})            # in the speed statistic and the stall count
        self.margin_levels = [p + self.stall_margin_deg] if self.stall_margin_deg > 0 else []  # stall count only
        self.screen_scenarios = int(screen_scenarios) if statistic == "max" else 0
        self.parent_J = None          # the parents' J for the next call (set by callback)
        self.worst_counts = np.zeros(len(self.scenarios))   # scenario holding a design's worst point
        self.n_screened = 0           # trials rejected on their bound
        self.history = []
        self.n_calls = 0
        self.n_simulations = 0
        self.wall_s = 0.0
        self._de_init = None          # "armed" by callback(), then the initial population's J

    def callback(self, progress=None):
        """A ``differential_evolution`` callback that records the population's J (the next trials'
        parents, member by member) for the screening, then calls ``progress`` (e.g. a GAProgress).
        Creating it also arms the screening of the first generation (:meth:`_evaluate_kwargs`)."""
        self._de_init = "armed" if self.n_calls == 0 else None

        def cb(intermediate_result):
            self.parent_J = np.array(intermediate_result.population_energies, dtype=float)
            return progress(intermediate_result) if progress is not None else None
        return cb

    def _evaluate_kwargs(self):
        """The parents' J of this call: the last callback's population energies; for the first
        generation (no callback yet) the initial population's J, as ``differential_evolution``
        stores them: its first call is the initial population (every member feasible, no
        constraints) and it then swaps the lowest energy into member 0
        (``DifferentialEvolutionSolver._promote_lowest_energy``)."""
        t, self.parent_J = self.parent_J, None
        init, self._de_init = self._de_init, None
        if isinstance(init, np.ndarray) and t is None:
            t = init.copy()
            l = int(np.argmin(t))
            t[[0, l]] = t[[l, 0]]
        return dict(parent_J=t, _record_init=isinstance(init, str))

    def _run(self, nb, R, c, th, rows, cols, out):
        """Run designs ``rows`` at training scenarios ``cols`` (every pitch level) into ``out``."""
        levels = self.pitch_levels + self.margin_levels
        L = len(levels)
        th_all = np.radians((th[rows][:, None] + np.asarray(levels)[None, :]).ravel())
        rep = lambda a: np.repeat(a[rows], L)
        tasks = [(rep(nb), rep(R), rep(c), th_all, self.scenarios[k], self.rtol) for k in cols]
        if self.executor is None or len(tasks) == 1:
            res = [robust_group_task(t) for t in tasks]
        else:
            res = [f.result() for f in [self.executor.submit(robust_group_task, t) for t in tasks]]
        for k, r in zip(cols, res):
            for name, a in zip(("V", "ST", "W", "EQ", "FE"), r):
                out[name][rows, k, :] = np.asarray(a).reshape(len(rows), L)
            out["done"][rows, k] = True
        self.n_simulations += len(rows) * L * len(cols)

    def _objective(self, o, S):
        """J (exact where every scenario ran, else the lower bound of the module docstring) and its parts."""
        V, ST, EQ, FE = o["V"], o["ST"], o["EQ"], o["FE"]
        nl = len(self.pitch_levels)
        E = np.broadcast_to(o["done"][:, :, None], V.shape)
        fin = np.isfinite(V) & E
        box, ebox = V[:, :, :nl].reshape(S, -1), E[:, :, :nl].reshape(S, -1)
        bad = (ebox & ~np.isfinite(box)).any(axis=1)
        worst_run = np.max(np.where(ebox & np.isfinite(box), box, -np.inf), axis=1)   # over the points that ran
        worst = np.where(bad, np.inf, worst_run)
        stat = np.where(np.isfinite(worst_run), worst_run, 0.0) if self.statistic == "max" else \
            np.percentile(np.where(np.isfinite(box), box, 1e3), 95, axis=1)
        n_stalled = (ST & E).reshape(S, -1).sum(axis=1) + (E & ~np.isfinite(V)).reshape(S, -1).sum(axis=1)
        n_transient = (~EQ[:, :, :nl] & fin[:, :, :nl]).reshape(S, -1).sum(axis=1)
        n_infeasible = (~FE[:, :, :nl] & fin[:, :, :nl]).reshape(S, -1).sum(axis=1)
        J = stat + self.stall_penalty_m_s * n_stalled + self.transient_penalty_m_s * n_transient \
            + self.infeasible_penalty_m_s * n_infeasible
        J = np.where(bad, np.maximum(self.penalty, J), J)   # a failed descent: at least the penalty
        complete = o["done"].all(axis=1)
        return J, worst, n_stalled, n_transient, n_infeasible, complete

    @property
    def n_points(self):
        """Training points per design (scenarios x pitch levels, margin points included)."""
        return len(self.scenarios) * (len(self.pitch_levels) + len(self.margin_levels))

    def evaluate(self, x, parent_J=None, _record_init=False):
        """Per-design details: dict of arrays speeds (S, n_scen, n_levels), stalled (same), omega,
        equilibrium, levels (pitch offsets, the margin ones last), J, worst (max over the training
        points of the tolerances), n_stalled, n_transient, complete (every scenario run; False: a
        trial screened out against ``parent_J``, its J the lower bound, its unrun points nan)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if x.shape[0] != 4 and x.shape[-1] == 4:
            x = x.T
        nb, R, c, th = np.round(x[0]), x[1], x[2], x[3]
        S, n = x.shape[1], len(self.scenarios)
        levels = self.pitch_levels + self.margin_levels
        shape = (S, n, len(levels))
        o = dict(V=np.full(shape, np.nan), ST=np.zeros(shape, bool), W=np.full(shape, np.nan),
                 EQ=np.ones(shape, bool), FE=np.ones(shape, bool), done=np.zeros((S, n), bool))
        rows = np.arange(S)
        k = self.screen_scenarios
        if parent_J is None or not 0 < k < n or len(parent_J) != S:
            self._run(nb, R, c, th, rows, list(range(n)), o)
        else:
            order = [int(i) for i in np.argsort(-self.worst_counts, kind="stable")]
            need, start, size = rows, 0, k
            while len(need) and start < n:   # blocks of k, 2k, 4k, ... scenarios, most often worst first
                self._run(nb, R, c, th, need, order[start:start + size], o)
                start, size = start + size, 2 * size
                bound = self._objective(o, S)[0]
                need = need[~(bound[need] > np.asarray(parent_J, dtype=float)[need])]
        J, worst, n_stalled, n_transient, n_infeasible, complete = self._objective(o, S)
        self.n_screened += int((~complete).sum())
        if _record_init:
            self._de_init = J.copy()
        nl = len(self.pitch_levels)
        box = np.where(np.isfinite(o["V"][:, :, :nl]), o["V"][:, :, :nl], -np.inf).max(axis=2)  # (S, n)
        for i in rows[complete & np.isfinite(worst)]:
            self.worst_counts[int(np.argmax(box[i]))] += 1
        return dict(x=x, speeds=o["V"], stalled=o["ST"], omega=o["W"], equilibrium=o["EQ"], feasible=o["FE"],
                    levels=levels, J=J, worst=worst, n_stalled=n_stalled, n_transient=n_transient,
                    n_infeasible=n_infeasible, complete=complete)

    def _history_columns(self, e):
        return [e["J"], e["worst"], e["n_stalled"], e["n_transient"], e["complete"].astype(float)]

    def training_table(self, design: dict) -> list:
        """The training points of one design as rows (scenario fields, pitch offset, speed, stalled)."""
        x = np.array([[design[k]] for k in DESIGN_KEYS], dtype=float)
        e = self.evaluate(x)
        rows = []
        for k, sc in enumerate(self.scenarios):
            for l, lev in enumerate(e["levels"]):
                rows.append(dict(h0_m=sc.h0_m, inflow=sc.inflow, atmosphere=sc.atmosphere, temperature_offset_K=sc.temperature_offset_K,
                                 mass_factor=sc.mass_factor, t_deploy_s=sc.t_deploy_s, dtheta_deg=lev,
                                 margin_point=l >= len(self.pitch_levels),
                                 touchdown_speed_m_s=float(e["speeds"][0, k, l]),
                                 omega_touchdown_rad_s=float(e["omega"][0, k, l]),
                                 stalled=bool(e["stalled"][0, k, l]), equilibrium=bool(e["equilibrium"][0, k, l]),
                                 structurally_feasible=bool(e["feasible"][0, k, l])))
        return rows
