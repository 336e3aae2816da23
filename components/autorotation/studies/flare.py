"""The flare study: no flare, the paper's step flare and the optimal flare of one design side by
side (:func:`compare_flares`, :class:`FlareComparison`, its table and plot).  The optimal-control
problem itself is the product's :mod:`autorotation.control`."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..simulation.descent import G0, Design, Scenario
from ..control import (REPLAY_MODE, FlareSettings, OptimalFlareResult, flare_metrics,
                       no_flare_descent, replay_fast, solve_optimal_flare, step_flare_descent,
                       still_air)


def flare_status():
    """(available: bool, reason: str, module or None) for the optimal flare,
    :mod:`autorotation.control`."""
    try:
        import importlib

        control = importlib.import_module("autorotation.control")
    except Exception as exc:  # noqa: BLE001
        return False, f"autorotation.control not importable ({type(exc).__name__}: {exc})", None
    return True, "autorotation.control importable", control


@dataclass
class FlareComparison:
    """No flare, the paper's step flare and the optimal flare of one design (DescentResults for
    the first two and for the replay of the third).  ``scenario``: the scenario flown (no flare,
    step flare, replay); with a wind it differs from the optimum's (still air, see
    :func:`compare_flares`)."""

    optimal: OptimalFlareResult
    no_flare: object
    step: object
    replay: object | None
    replay_mode: str
    step_theta_rad: float
    scenario: Scenario | None = None

    @property
    def windy(self) -> bool:
        """The flown scenario has horizontal motion (a wind): the optimum is the still-air one."""
        return self.scenario is not None and self.scenario.horizontal

    def table(self) -> dict:
        rows = dict(no_flare=flare_metrics(self.no_flare, self.no_flare.summary["flare_start_time_s"]),
                    step_flare=flare_metrics(self.step, self.step.summary["flare_start_time_s"]))
        o = self.optimal
        rows["optimal_flare"] = dict(touchdown_speed_m_s=o.touchdown_speed_m_s, peak_g=o.peak_g,
                                     flare_duration_s=o.flare_duration_s,
                                     omega_touchdown_rad_s=o.omega_touchdown_rad_s)
        if self.replay is not None:
            rows["optimal_flare_replay"] = flare_metrics(
                self.replay, self.replay.summary["flare_start_time_s"])
        return rows

    def summary(self) -> dict:
        o = self.optimal
        out = o.summary()
        rows = self.table()
        rp = rows.get("optimal_flare_replay")
        out.update(
            replay_mode=self.replay_mode,
            replay_touchdown_speed_m_s=None if rp is None else rp["touchdown_speed_m_s"],
            replay_peak_g=None if rp is None else rp["peak_g"],
            replay_error_m_s=None if rp is None else rp["touchdown_speed_m_s"] - o.touchdown_speed_m_s,
            step_flare_theta_deg=math.degrees(self.step_theta_rad),
            step_flare_touchdown_speed_m_s=rows["step_flare"]["touchdown_speed_m_s"],
            step_flare_peak_g=rows["step_flare"]["peak_g"],
            step_flare_duration_s=rows["step_flare"]["flare_duration_s"],
            no_flare_touchdown_speed_m_s=rows["no_flare"]["touchdown_speed_m_s"],
            no_flare_peak_g_last_metres=rows["no_flare"]["peak_g"],
            comparison=rows,
            wind=None, optimised_in_still_air=False,
        )
        if self.windy:
            sc = self.scenario
            w = (sc.wind.describe() if sc.wind is not None and not sc.wind.calm else
                 f"no wind, horizontal start velocity ({sc.vx0_m_s:g}, {sc.vy0_m_s:g}) m/s")
            req = o.settings.max_touchdown_speed_m_s
            met = rp is not None and (req is None or rp["touchdown_speed_m_s"] <= req + 1e-6)
            out.update(wind=w, optimised_in_still_air=True, success_still_air=o.success,
                       success=bool(o.success and met))
            head = (f"optimised in still air (the flare model is axial: it cannot include the wind): "
                    f"{o.message}. ")
            out["message"] = head + (
                f"Not flown in the wind ({w}): the solve did not converge" if rp is None else
                f"Flown in the wind ({w}; compiled 3-D descent, oblique rotor): touchdown at "
                f"{rp['touchdown_speed_m_s']:.3f} m/s after {rp['flare_duration_s']:.3f} s, peak "
                f"{rp['peak_g']:.3f} g" + ("" if met else f", missing the {req:g} m/s requirement"))
        return out

    def plot(self, path=None):
        """theta, v, a_v, omega against the time since the flare start, for the three flares."""
        import matplotlib

        if path is not None:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        o = self.optimal
        t0 = o.start["t"]
        fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
        series = [("no flare", self.no_flare, t0, "0.5", "-"),
                  (f"step flare ({math.degrees(self.step_theta_rad):g} deg)", self.step,
                   self.step.summary["flare_start_time_s"], "tab:blue", "-")]
        if self.replay is not None:
            series.append(("optimal, replayed", self.replay,
                           self.replay.summary["flare_start_time_s"], "tab:red", "-"))
        lead = 0.5
        for (ax, key, scale, label) in zip(axes.ravel(), ("theta", "v", "a_v", "omega"),
                                           (180 / math.pi, 1.0, 1 / G0, 1.0),
                                           ("theta [deg]", "v [m/s]", "a_v [g]", "omega [rad/s]")):
            for name, res, ts, color, ls in series:
                tab = res.table
                on = tab["t"] >= ts - lead
                ax.plot(tab["t"][on] - ts, tab[key][on] * scale, color=color, ls=ls, label=name)
            arr = {"theta": o.theta, "v": o.v, "a_v": o.a_v, "omega": o.omega}[key]
            ax.plot(o.t, arr * scale, "o", ms=2.5, color="tab:red", label="optimal (OCP nodes)")
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        axes[1, 0].axhline(o.settings.max_g, color="k", lw=0.8, ls="--",
                           label=f"g limit {o.settings.max_g:g} g")
        for ax in axes[1]:
            ax.set_xlabel("time since the flare start [s]")
        axes[0, 1].legend(fontsize=8)
        axes[1, 0].legend(handles=[ln for ln in axes[1, 0].get_lines() if ln.get_label().startswith("g limit")],
                          fontsize=8, loc="upper left")
        d = o.design
        rp = self.table().get("optimal_flare_replay")   # the replay's touchdown: what the descent lands at
        flown = ("" if rp is None else f", replayed {rp['touchdown_speed_m_s']:.2f} m/s at {rp['peak_g']:.2f} g")
        fig.suptitle(f"optimal collective flare below {o.settings.flare_height_m:g} m (casadi + IPOPT, "
                     f"replayed through the descent): touchdown {o.touchdown_speed_m_s:.2f} m/s (OCP), "
                     f"peak {o.peak_g:.2f} g{flown}\nN_b {d.nb}, R {d.radius_m:g} m, c {d.chord_m:g} m, "
                     f"theta {math.degrees(d.theta_rad):.4g} deg", fontsize=10)
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
            plt.close(fig)
        return fig


def compare_flares(design: Design = Design(), scenario: Scenario = Scenario(),
                   settings: FlareSettings | None = None, step_theta_rad: float = 0.0,
                   replay: bool = True, replay_mode: str = REPLAY_MODE, **overrides):
    """Solve the optimal flare and put it next to no flare and the step flare (to
    ``step_theta_rad`` at the same height); replay the optimum through the compiled descent.

    In a scenario with horizontal motion (a wind) the optimum is solved in still air (the flare's
    model is axial: :func:`autorotation.control.check_still_air`) and flown in the wind: the
    no-flare descent, the step flare and the replay are the wind's (the compiled 3-D descent with
    the oblique rotor), and the summary says so (``wind``, ``optimised_in_still_air``; ``success``
    then needs the replay in the wind to meet the touchdown requirement).  Without the replay no
    row of the optimal flare would see the wind, so ``replay=False`` with a wind raises
    ValueError."""
    scenario = scenario.validate()
    windy = scenario.horizontal
    if windy and not replay:
        raise ValueError("a wind needs the replay: the optimal flare is solved in still air (its model is "
                         "axial), so only the replay flies it in the wind; drop --no-replay (replay=False)")
    opt = solve_optimal_flare(design, still_air(scenario) if windy else scenario, settings, **overrides)
    sc = replace(scenario, flare_height_m=None)
    hf = opt.settings.flare_height_m
    try:
        nf = no_flare_descent(design, sc, hf)[0]
        step = step_flare_descent(design, sc, hf, float(step_theta_rad))
    except TypeError:  # a scenario that cannot be hashed (a wind table): uncached
        nf = no_flare_descent.__wrapped__(design, sc, hf)[0]
        step = step_flare_descent.__wrapped__(design, sc, hf, float(step_theta_rad))
    rp = replay_fast(opt, replay_mode, scenario=sc) if (replay and opt.converged) else None
    return FlareComparison(opt, nf, step, rp, replay_mode, float(step_theta_rad), sc)
