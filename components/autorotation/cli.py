"""Command line: autorotation descent | cosim | optimal-flare (degrees at this interface only).

Invalid input gives one line ``autorotation: error: ...`` on stderr, naming the flag as typed, and
exit status 2; a co-simulation that fails or diverges exits with status 1 (one line too).
Scenarios that run but mean little (the rotor deploys below the flare height, never slows the
descent, stays fully stalled, spins backwards, lands in a transient rather than in its terminal
equilibrium: :mod:`autorotation.simulation.equilibrium`) print ``autorotation: warning: ...`` lines on
stderr, so that ``--json`` output stays one JSON object on stdout.

All sub-commands live here (what they check and print: :mod:`autorotation.cli_output`); the
modules they drive (:mod:`autorotation.simulation.descent`,
:mod:`autorotation.fmi.master`, :mod:`autorotation.control`) do not import this one.  Start-up
stays short: the parser of the sub-command typed is the only one built (:func:`main`), and every
module behind a command (numpy, scipy, casadi, fmpy, matplotlib) is imported inside the command
function, so ``autorotation --version`` imports none of them.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys

from . import __version__
from .cli_output import UsageError, check_output_path, check_result, print_summary, write_outputs
from .cli_stage import add_stage_options, start_state
from .cli_validation import check_design_flags, check_fmu_dir, typed_values
from .cli_wind import add_wind_options, wind_profile

DESCRIPTION = ("Axial autorotative descent of a sounding-rocket stage under a self-rotating rotor "
               "(Blade Element Theory with momentum inflow, after Marques' MSc thesis): simulate "
               "it in-process (descent), through the three FMI component FMUs (cosim), or "
               "optimise the collective flare (optimal-flare).")


# names in the core's ValueError messages -> the flags a user types (whole words only)
FLAG_NAMES = {
    "nb": "--nb", "radius_m": "--radius", "chord_m": "--chord", "theta": "--theta-deg",
    "root_cutout_m": "--root-cutout", "n_sections": "--sections", "h0_m": "--h0",
    "t_deploy_s": "--t-deploy", "flare_height_m": "--flare-height",
    "flare_theta": "--flare-theta-deg", "rtol": "--rtol", "fixed step": "--fixed-step",
    "max_g": "--max-g", "rate_limit_deg_s": "--rate-limit-deg-s",
    "theta_min_deg": "--theta-min-deg", "theta_max_deg": "--theta-max-deg",
    "max_touchdown_speed_m_s": "--max-touchdown-speed", "n_elements": "--elements",
    "temperature_offset_K": "--temperature-offset", "mass_factor": "--mass-factor",
    "induced_power_factor": "--induced-power-factor", "blade_tip_loss": "--blade-tip-loss",
    "dynamic_inflow": "--dynamic-inflow", "tip_loss": "--tip-loss", "flare_theta_rad": "--flare-theta-deg",
    "total_mass_kg": "--mass-kg", "v0_m_s": "--v0", "vx0_m_s": "--vx0", "vy0_m_s": "--vy0",
}
_FLAG_RE = re.compile(r"(?<![\w-])(" + "|".join(sorted(map(re.escape, FLAG_NAMES), key=len,
                                                           reverse=True)) + r")(?![\w-])")


def flag_names(message: str) -> str:
    """``message`` with the core's parameter names replaced by the CLI flags (R= -> --radius)."""
    message = _FLAG_RE.sub(lambda m: FLAG_NAMES[m.group(1)], message)
    message = message.replace("thrust-consistent inflow model", "thrust-consistent --inflow")
    return message.replace("(got c=", "(got --chord ").replace(", R=", ", --radius ") \
        .replace("(R=", "(--radius ")


# --------------------------------------------------------------------------------------------
# shared options
# --------------------------------------------------------------------------------------------
def add_design_options(p: argparse.ArgumentParser, flare_theta_help=None, flare_height_help=None):
    g = p.add_argument_group("rotor design (defaults: the paper's GA optimum, table 1)")
    g.add_argument("--nb", type=int, default=4,
                   help="number of blades N_b, 1..64, with the solidity N_b c / (pi R) <= 1 "
                        "(default %(default)s)")
    g.add_argument("--radius", type=float, default=1.9213, metavar="M",
                   help="blade radius R [m], at most 10 (the thesis mass model's range) "
                        "(default %(default)s)")
    g.add_argument("--chord", type=float, default=0.0926, metavar="M",
                   help="blade chord c [m], at most 1 (the polar's Reynolds range) "
                        "(default %(default)s)")
    g.add_argument("--theta-deg", type=float, default=-2.8123, metavar="DEG",
                   help="collective pitch theta [deg], negative in autorotation "
                        "(default %(default)s)")
    g.add_argument("--root-cutout", type=float, default=0.1, metavar="M",
                   help="root cut-out [m] (default %(default)s)")
    g.add_argument("--sections", type=int, default=20,
                   help="blade elements per blade, 1..1000 (default %(default)s)")
    s = p.add_argument_group("scenario (defaults: the paper's, section 3.4.1)")
    add_stage_options(s)
    s.add_argument("--flare-height", type=float, default=None, metavar="M",
                   help=flare_height_help or "collective flare below this height [m] "
                                             "(default: no flare)")
    s.add_argument("--flare-theta-deg", type=float, default=None, metavar="DEG",
                   help=flare_theta_help or "collective pitch during the flare [deg] (default 0; "
                                            "needs --flare-height)")
    from .physics.inflow import INFLOW_MODELS, THRUST_CONSISTENT_MODELS

    s.add_argument("--inflow", choices=INFLOW_MODELS, default="paper",
                   help="induced-velocity model: paper (v_h from the weight), momentum (v_h from "
                        "the BET thrust) or johnson (Johnson's empirical vortex-ring-state model, "
                        "v_h from the BET thrust) or castles_gray-calibrated (Castles & Gray's "
                        "curve fitted to TN-2474, v_h from the BET thrust) (default %(default)s)")
    s.add_argument("--blade-tip-loss", default=None, metavar="B|wheatley",
                   type=lambda v: v if v == "wheatley" else float(v),
                   help="tip loss on the blade: the loads outboard of B R dropped, B in [0.5, 1] or "
                        "wheatley (B = 1 - c/(2R)) (default: none)")
    s.add_argument("--tip-loss", action="store_true",
                   help="Prandtl tip loss in the momentum balance (inflow "
                        f"{', '.join(THRUST_CONSISTENT_MODELS)})")
    s.add_argument("--induced-power-factor", type=float, default=1.0, metavar="KAPPA",
                   help="induced-power factor kappa of the johnson inflow (default %(default)s)")
    s.add_argument("--ground-effect", action="store_true",
                   help="Cheeseman-Bennett ground effect on the induced velocity")
    s.add_argument("--dynamic-inflow", action="store_true",
                   help="one-state dynamic inflow (apparent-mass lag of v_i; descent, FMU "
                        "co-simulation and optimal flare)")
    s.add_argument("--atmosphere", choices=("thesis", "isa"), default="thesis",
                   help="atmosphere: thesis (the thesis' table, 0-200 km) or isa (ISO 2533 "
                        "standard atmosphere) (default %(default)s)")
    s.add_argument("--temperature-offset", type=float, default=0.0, metavar="K",
                   help="off-standard day ISA+dT: the atmosphere's temperature + dT at its own "
                        "pressure, in [-100, 100] K (default %(default)s)")
    s.add_argument("--mass-factor", type=float, default=None, metavar="F",
                   help="total descending mass x F, rotor inertia unchanged, in [0.1, 10] "
                        "(default 1; not with --mass-kg)")
    s.add_argument("--mass-model", choices=("thesis", "structural"), default="thesis",
                   help="rotor mass and inertia: thesis (N_b 0.4 R^2.6 + 2.75 R^1.8, chord-free; the "
                        "paper) or structural (blade mass from its section, every structural check in "
                        "the summary's structure_checks; physics/structure.py) (default %(default)s)")
    s.add_argument("--blade-section", choices=("d_spar", "skin_core"), default="d_spar",
                   help="with --mass-model structural: the blade's section, d_spar (carbon D-spar, +-45 "
                        "glass skin and web, ROHACELL 71 WF, tungsten nose balance) or skin_core (issue "
                        "18's 1 mm UD glass skin on ROHACELL 51 WF; fails its checks) (default %(default)s)")
    add_wind_options(p)


def design_and_scenario(a, flare_theta_needs_height=True):
    """Design and Scenario from the parsed flags; ValueError naming the flag if invalid."""
    from .simulation.descent import Design, Scenario

    if flare_theta_needs_height and a.flare_theta_deg is not None and a.flare_height is None:
        raise UsageError(f"--flare-theta-deg {a.flare_theta_deg:g} has no effect without "
                         "--flare-height (the height below which the flare pitch applies)")
    flare_theta = 0.0 if a.flare_theta_deg is None else a.flare_theta_deg
    from .physics.structure import BLADE_SECTIONS
    section = getattr(a, "blade_section", "d_spar")
    if section != "d_spar" and a.mass_model != "structural":
        raise UsageError(f"--blade-section {section} has no effect without --mass-model structural "
                         "(the thesis mass model has no section)")
    design = Design.from_deg(a.theta_deg, nb=a.nb, radius_m=a.radius, chord_m=a.chord,
                             root_cutout_m=a.root_cutout, n_sections=a.sections)
    design.geometry()  # validates
    check_design_flags(a)  # the design envelope, bounds with their physical reasons
    kw = dict(flare_height_m=a.flare_height, flare_theta_rad=math.radians(flare_theta), inflow=a.inflow,
              tip_loss=a.tip_loss, induced_power_factor=a.induced_power_factor,
              ground_effect=a.ground_effect, dynamic_inflow=a.dynamic_inflow,
              blade_tip_loss=getattr(a, "blade_tip_loss", None),
              atmosphere=a.atmosphere, temperature_offset_K=a.temperature_offset,
              mass_model=a.mass_model, structure=BLADE_SECTIONS[section], wind=wind_profile(a))
    try:
        sc = Scenario(**start_state(a), **kw).validate()
    except ValueError as e:   # --deploy-height sets the start height: name it as typed
        if getattr(a, "deploy_height", None) is None or isinstance(e, UsageError):
            raise
        raise UsageError(flag_names(str(e)).replace("--h0", "--deploy-height")) from None
    return design, sc


# --------------------------------------------------------------------------------------------
# descent
# --------------------------------------------------------------------------------------------
def cmd_descent(a):
    from .simulation.descent import simulate_descent
    from .simulation.flags import quiet

    design, sc = design_and_scenario(a)
    check_output_path("--csv", a.csv)
    check_output_path("--plot", a.plot, plot=True)
    gust, turb, seed = (getattr(a, k, None) for k in ("gust", "turbulence", "seed"))
    if a.dof != 6 and (gust or turb or seed is not None):
        flag = "--gust" if gust else "--turbulence" if turb else "--seed"
        raise UsageError(f"{flag} needs --dof 6: gusts and turbulence act on the 6-DOF model only")
    attitude = [f for f, k in (("--max-tilt", "max_tilt"), ("--stowed", "stowed"),
                               ("--folded-drag-area", "folded_drag_area")) if getattr(a, k, None) is not None]
    if a.dof != 6 and attitude:
        raise UsageError(f"{attitude[0]} needs --dof 6: the attitude is the 6-DOF model's")
    if a.dof == 6:
        from .cli_six_dof import run_descent  # the 6-DOF descent's checks, progress bar and warning
        return run_descent(a, design, sc)
    with quiet():   # the CLI prints the summary's flags itself (check_result)
        res = simulate_descent(design, sc, rtol=a.rtol)
    check_result(res, a)
    write_outputs(res, a)
    print_summary(res.summary, a.json, f"descent ({res.summary['integrator']})")
    return 0


# --------------------------------------------------------------------------------------------
# cosim
# --------------------------------------------------------------------------------------------
COSIM_DESCRIPTION = (
    "Co-simulation of the descent through the three FMI 2.0 component FMUs in fmus/ "
    "(atmosphere.fmu, rotor.fmu, body.fmu), run by our master (autorotation.fmi.master, over "
    "fmpy): Gauss-Seidel coupling atmosphere -> rotor -> body each communication step, either "
    "adaptive (default: step doubling with FMU-state rollback, PI step-size control, deployment, "
    "flare start and touchdown located exactly) or with a fixed step (--fixed-step; a step "
    "beyond the explicit coupling's stability limit is detected and reported, exit 1).  "
    "--wind SPEED[@DIR] [--wind-exponent A] sets atmosphere.fmu's wind and couples the horizontal "
    "channels (wind_u/v, the body's air velocity into the rotor's V_h_x/y, the rotor's H_x/y into "
    "the body); the summary then has landing_x_m, landing_y_m, drift_m.")


def cmd_cosim(a):
    from .fmi.master import DEFAULT_RTOL, CosimDivergedError, CosimError, simulate_cosim

    if getattr(a, "wind_profile", None) is not None:
        raise UsageError(f"--wind-profile {a.wind_profile}: atmosphere.fmu has no wind table (the co-simulation "
                         "takes --wind SPEED[@DIR] [--wind-exponent A]); use 'autorotation descent --wind-profile'")
    design, sc = design_and_scenario(a)
    if a.fixed_step is not None and not (math.isfinite(a.fixed_step) and a.fixed_step > 0):
        raise UsageError(f"--fixed-step must be > 0 s, got {a.fixed_step!r}")
    check_output_path("--csv", a.csv)
    check_output_path("--plot", a.plot, plot=True)
    check_fmu_dir(a.fmu_dir)
    rtol = DEFAULT_RTOL if a.rtol is None else a.rtol
    from .simulation.flags import quiet

    try:
        with quiet():   # the CLI prints the summary's flags itself (check_result)
            res = simulate_cosim(design, sc, fixed_step=a.fixed_step, rtol=rtol, fmu_dir=a.fmu_dir,
                                 coupling=a.coupling)
    except CosimDivergedError as e:
        msg = str(e).replace("fixed step", "--fixed-step").replace("adaptive mode",
                                                                     "adaptive mode (the default)")
        print(f"autorotation: error: {msg}", file=sys.stderr)
        return 1
    except (CosimError, FileNotFoundError) as e:
        print(f"autorotation: error: {e}", file=sys.stderr)
        return 1
    check_result(res, a)
    write_outputs(res, a)
    s = res.summary
    if a.json:
        print(json.dumps(s, default=float))
        return 0
    mode = (f"fixed step {a.fixed_step:g} s" if a.fixed_step is not None else
            f"adaptive, rtol {rtol:g}") + f", coupling {a.coupling}"
    print_summary(s, False, f"co-simulation of atmosphere.fmu, rotor.fmu, body.fmu ({mode})")
    print(f"  {'communication steps':24s} {s['n_steps_accepted']:7d} accepted, "
          f"{s['n_steps_rejected']} rejected")
    print(f"  {'wall time [s]':24s} {s['wall_time_s']:12.3f}")
    return 0


def register_cosim(sub):
    from .fmi.coupling import COUPLINGS
    from .fmi.step_control import DEFAULT_RTOL

    p = sub.add_parser("cosim", help=COMMANDS["cosim"][0], description=COSIM_DESCRIPTION)
    add_design_options(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--fixed-step", type=float, default=None, metavar="DT",
                   help="fixed communication step [s] (default: adaptive)")
    g.add_argument("--rtol", type=float, default=None, metavar="TOL",
                   help=f"adaptive step control relative tolerance (default {DEFAULT_RTOL:g})")
    p.add_argument("--coupling", choices=COUPLINGS, default="gs",
                   help="gs: Gauss-Seidel, inputs held at their start values (first order, "
                        "default); pc: predictor-corrector Gauss-Seidel (second order, 2x cost)")
    p.add_argument("--fmu-dir", default=None, metavar="DIR",
                   help="directory holding atmosphere.fmu, rotor.fmu, body.fmu (default: fmus/)")
    _add_output_options(p)
    p.set_defaults(func=cmd_cosim)


# --------------------------------------------------------------------------------------------
# optimal-flare
# --------------------------------------------------------------------------------------------
def cmd_optimal_flare(a):
    from .control import DEFAULT_FLARE_HEIGHT_M, FlareSettings, ReplayBudgetExceeded
    from .studies.flare import compare_flares
    from .studies.results import to_jsonable

    design, sc = design_and_scenario(a, flare_theta_needs_height=False)
    if sc.horizontal and a.no_replay:
        raise UsageError("--no-replay with a wind: the optimal flare is solved in still air (its model is "
                         "axial), so only the replay flies it in the wind; drop --no-replay, or drop the wind")
    check_output_path("--plot", a.plot, plot=True)
    settings = FlareSettings(
        max_g=a.max_g, rate_limit_deg_s=a.rate_limit_deg_s,
        flare_height_m=a.flare_height if a.flare_height is not None else DEFAULT_FLARE_HEIGHT_M,
        max_touchdown_speed_m_s=None if a.max_touchdown_speed < 0 else a.max_touchdown_speed,
        theta_min_deg=a.theta_min_deg, theta_max_deg=a.theta_max_deg,
        n_elements=a.elements).validate()
    step_theta = 0.0 if a.flare_theta_deg is None else a.flare_theta_deg
    from .simulation.flags import quiet

    try:
        with quiet():   # the comparison's descents: its table says what they are
            cmp_ = compare_flares(design, sc, settings, step_theta_rad=math.radians(step_theta),
                                  replay=not a.no_replay, replay_mode=a.replay_mode)
    except ReplayBudgetExceeded as e:
        raise UsageError(str(e)) from None
    if a.plot:
        try:
            cmp_.plot(a.plot)
        except OSError as e:
            raise UsageError(f"cannot write {e.filename or a.plot}: {e.strerror or e}") from None
    s = cmp_.summary()
    if a.json:
        print(json.dumps(to_jsonable(s)))
    else:
        print("optimal collective flare (casadi + IPOPT, Radau collocation)"
              + (", optimised in still air, flown in the wind" if s["optimised_in_still_air"] else ""))
        print(f"  {s['message']}")
        fmt = lambda x: "-" if x is None else f"{x:10.4f}"
        print(f"  {'':24s} {'touchdown m/s':>14s} {'peak g':>10s} {'duration s':>11s}")
        for name, row in s["comparison"].items():
            print(f"  {name:24s} {fmt(row['touchdown_speed_m_s']):>14s} {fmt(row['peak_g']):>10s}"
                  f" {fmt(row['flare_duration_s']):>11s}")
        print(f"  solve time {s['solve_time_s']:.2f} s ({s['iterations']} iterations), "
              f"build {s['build_time_s']:.2f} s")
    return 0 if s["success"] else 1


def register_optimal_flare(sub):
    from .control.problem import FlareSettings
    from .control.references import PAPER_FLARE_MAX_G, REPLAY_MODE

    p = sub.add_parser("optimal-flare", help=COMMANDS["optimal-flare"][0],
                       description="Solve for the collective-pitch schedule over the last metres "
                                   "(--flare-height, default 20 m) that minimises the touchdown "
                                   "speed under a peak-deceleration and a pitch-rate limit, and "
                                   "compare it with no flare and with the paper's step flare. The "
                                   "flare model is axial: with --wind the schedule is optimised in "
                                   "still air and flown in the wind (the replay, compiled 3-D "
                                   "descent), as are the no-flare and step-flare rows.")
    add_design_options(p, flare_theta_help="pitch of the step flare compared with [deg] "
                                           "(default 0, the paper's)",
                       flare_height_help="height where the optimised flare (and the step flare "
                                         "compared with) starts [m] (default 20)")
    g = p.add_argument_group("optimal flare (--flare-height: where it starts, default 20 m)")
    g.add_argument("--max-g", type=float, default=PAPER_FLARE_MAX_G, metavar="G",
                   help="peak deceleration limit a_v/g0 (default %(default)s, the paper's "
                        "step-flare peak)")
    g.add_argument("--rate-limit-deg-s", type=float, default=30.0, metavar="DEG_S",
                   help="pitch actuator rate limit [deg/s] (default %(default)s)")
    g.add_argument("--theta-min-deg", type=float, default=-10.0, metavar="DEG",
                   help="lowest collective pitch the schedule may use [deg] (default %(default)s)")
    g.add_argument("--theta-max-deg", type=float, default=20.0, metavar="DEG",
                   help="highest collective pitch the schedule may use [deg] (default %(default)s)")
    g.add_argument("--max-touchdown-speed", type=float, default=1.0, metavar="M_S",
                   help="touchdown-speed requirement [m/s] (exit status 1 if not met; "
                        "negative: none) (default %(default)s)")
    g.add_argument("--elements", type=int, default=FlareSettings.n_elements,
                   help="collocation elements (default %(default)s)")
    g.add_argument("--replay-mode", choices=("time", "height"), default=REPLAY_MODE,
                   help="replay the pitch schedule against time since the flare start or height "
                        "(default %(default)s)")
    g.add_argument("--no-replay", action="store_true",
                   help="skip the replay through the compiled descent (not with a wind)")
    p.add_argument("--json", action="store_true", help="print the results as one JSON object")
    p.add_argument("--plot", metavar="FILE.png", help="theta, v, a_v, omega panels to FILE.png")
    p.set_defaults(func=cmd_optimal_flare)


# --------------------------------------------------------------------------------------------
# parser
# --------------------------------------------------------------------------------------------
def _add_output_options(p):
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--csv", metavar="FILE",
                   help="write the time series to FILE: one row per output step and one at each "
                        "event (deployment, flare start, touchdown), in SI units, named in the "
                        "header: 20 columns, 26 in a wind (+ x, y, v_x, v_y, wind_u, wind_v; "
                        "docs/cli.md lists them)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="write the paper's four panels and the last 30 m to FILE.png")


COMMANDS = {  # name -> (help, register); the help is what ``autorotation --help`` lists
    "descent": ("simulate a descent with the fast in-process path", lambda sub: register_descent(sub)),
    "cosim": ("simulate a descent by co-simulation of the three component FMUs (our adaptive "
              "master over fmpy)", lambda sub: register_cosim(sub)),
    "optimal-flare": ("optimal collective-pitch flare (casadi + IPOPT) vs step flare",
                      lambda sub: register_optimal_flare(sub)),
    "stability": ("trim and linearised modes of the six-degree-of-freedom descent",
                  lambda sub: _register_stability(sub)),
    "closed-loop-flare": ("the flare by feedback on sensed states: Monte Carlo of touchdown speed and "
                          "peak g", lambda sub: _register_closed_loop(sub)),
}


def _register_closed_loop(sub):
    from .cli_closed_loop import register  # its own module (cli_closed_loop.py)

    register(sub)


def _register_stability(sub):
    from .cli_stability import register  # its own module (cli_stability.py)

    register(sub, add_design_options, design_and_scenario)


def register_descent(sub):
    d = sub.add_parser("descent", help=COMMANDS["descent"][0],
                       description="Simulate one descent in-process: the compiled integrator "
                                   "(C generated from the physics core; Dormand-Prince 5(4), "
                                   "Rosenbrock ROS34PW2 where stiff) when a C compiler is there, "
                                   "else scipy's LSODA on the numpy model; the events "
                                   "(deployment, flare start, touchdown) are located exactly. "
                                   "The summary's heading names the integrator that ran.")
    add_design_options(d)
    d.add_argument("--rtol", type=float, default=1e-6,
                   help="solver relative tolerance (default %(default)s)")
    d.add_argument("--dof", type=int, choices=(3, 6), default=3,
                   help="3: translation only, the rotor disk held horizontal (default); 6: the rigid "
                        "stage with its flapping rotor after deployment (numpy, slow; docs/cli.md)")
    from .cli_six_dof import add_attitude_options, add_disturbance_options

    add_attitude_options(d)
    add_disturbance_options(d)
    _add_output_options(d)
    d.set_defaults(func=cmd_descent)


class _Parser(argparse.ArgumentParser):
    """argparse, with every negative number a value, not an option: ``--vx0 -inf``, ``--v0 -1e3``
    (argparse's own pattern takes only -12 and -1.5, so ``-inf`` read as an unknown flag and gave
    "expected one argument"); no option of this command line looks like a number.  Python 3.11's
    argparse reads the pattern from ``_negative_number_matcher`` (the sub-parsers are this class)."""

    _NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = self._NEGATIVE_NUMBER


def build_parser(command=None):
    """The parser; with ``command`` (the sub-command typed; "" none) only that sub-command's
    options are built (the others are listed by name: their options import what they need, e.g. the FMI
    coupling tables), which keeps ``--version`` and ``--help`` free of numpy."""
    p = _Parser(prog="autorotation", description=DESCRIPTION)
    p.add_argument("--version", action="version", version=f"autorotation {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (help_, register) in COMMANDS.items():
        if command is None or command == name:
            register(sub)
        else:
            sub.add_parser(name, help=help_, add_help=False)
    p._subcommands = sub.choices  # name -> sub-parser, for errors in a sub-command's usage
    return p


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    typed = next((x for x in argv if not x.startswith("-")), None)  # no top-level option takes a value
    parser = build_parser(typed if typed in COMMANDS else "")  # "": none (--version, --help)
    a, extra = parser.parse_known_args(argv)
    a._typed = typed_values(argv)  # the values as typed, for the errors that name them
    sub = parser._subcommands[a.command]
    if extra:
        sub.error(f"unrecognized arguments: {' '.join(extra)}")  # the sub-command's usage, exit 2
    try:
        return a.func(a)
    except ValueError as e:  # UsageError and the core's range checks
        msg = str(e) if isinstance(e, UsageError) else flag_names(str(e))
        sub.exit(2, f"autorotation: error: {msg}\n")


if __name__ == "__main__":
    sys.exit(main())
