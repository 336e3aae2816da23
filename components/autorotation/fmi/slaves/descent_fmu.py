"""descent.fmu: the whole descent as one co-simulation FMU that runs our master inside.

The FMU carries atmosphere.fmu, rotor.fmu and body.fmu in its ``resources/`` and, from its own
``do_step``, advances an :class:`autorotation.fmi.master.CoSimulation` (adaptive communication step,
step doubling, exact events) to the importer's communication time.  The importer's grid does not
constrain the internal steps: the master cuts its last internal step to land on each requested
time and then resumes with its own step-size proposal.

Defaults run the paper's scenario (section 3.4.1): the GA design (table 1) released at rest from
3000 m, rotor deployed after 3.09 s, collective flare to theta = 0 below 20 m; ``flare_height <= 0``
disables the flare.  ``fmpy simulate descent.fmu --output-file d.csv`` runs it (touchdown ~ 226.5 s).

End of the run: the communication step in which the stage touches down ends there: it returns
fmi2Discard with the touchdown values (h = 0, v = the touchdown speed, ``touched_down`` true,
``touchdown_time`` the located instant), fmi2GetRealStatus(fmi2LastSuccessfulTime) gives that
instant and fmi2GetBooleanStatus(fmi2Terminated) is true (the FMI 2.0 way for a slave to end the
simulation inside a step; fmpy's ``simulate_fmu`` then records the last point at the touchdown
time and stops), and the FMU logs a one-line summary (touchdown speed and time).  A host that
steps on anyway gets fmi2Discard again.  The summary and every error are also written to stderr: pythonfmu 0.7.0
passes log messages to the importer's logger only when it instantiated the FMU with
loggingOn = true (``fmpy simulate --debug-logging``), errors included, so without this a user of
the plain command would see nothing (with --debug-logging the line appears twice).

Wind (issue 20; new variables appended, none renamed): parameters ``wind_profile`` ('none',
'constant', 'power_law', 'logarithmic'), ``wind_speed`` (m/s at ``wind_h_ref``), ``wind_direction``
(rad, where the wind blows from), ``wind_h_ref``, ``wind_alpha``, ``wind_z0``, ``vx0``, ``vy0``; the
internal master then couples the horizontal channels (autorotation.fmi.coupling) and the outputs
``x``, ``y``, ``landing_x``, ``landing_y``, ``drift`` (m) give the ground track and the landing point.

Needs a host with Python 3.11, numpy, scipy and fmpy (pythonfmu's runtime is inside); the component
FMUs inside are the native C ones (build_tools/build_fmus.py), stepped through fmpy.
"""
from __future__ import annotations

import math
import os
import sys

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu import Boolean, Integer, Real, String
from pythonfmu.enums import Fmi2Status

# FMUs loaded into one Python process share sys.modules: if the ``autorotation`` imported by an
# FMU whose extracted folder has since been deleted (fmpy.simulate_fmu cleans up) is there, forget
# it, so that this FMU imports its own copy (already-running FMUs keep the modules they hold).
_loaded = sys.modules.get("autorotation")
if _loaded is not None and not os.path.isdir(os.path.dirname(_loaded.__file__ or "")):
    for _name in [n for n in sys.modules if n == "autorotation" or n.startswith("autorotation.")]:
        del sys.modules[_name]
from autorotation.fmi.fmu_support import fail_initialisation
from autorotation.fmi.master import DEFAULT_RTOL

_HERE = os.path.dirname(os.path.abspath(__file__))

OUTPUTS = ("h", "v", "a_v", "omega", "thrust", "torque", "CdR", "lambda_axial",
           "touchdown_speed", "touchdown_time")

# names in the core's ValueError messages -> this FMU's parameter names
PARAMETER_NAMES = (("radius_m", "radius"), ("chord_m", "chord"), ("h0_m", "h0"),
                   ("t_deploy_s", "t_deploy"), ("flare_height_m", "flare_height"),
                   ("flare_theta", "flare_theta"), ("root_cutout_m", "root_cutout"),
                   ("speed_ref_m_s", "wind_speed"), ("h_ref_m", "wind_h_ref"), ("alpha", "wind_alpha"),
                   ("z0_m", "wind_z0"), ("vx0_m_s", "vx0"), ("vy0_m_s", "vy0"))
WIND_PROFILES = ("none", "constant", "power_law", "logarithmic")  # as atmosphere.fmu's wind_profile
# the wind and the landing point (issue 20), appended after the released variables (new value references)
WIND_PARAMETERS = (("wind_speed", 0.0, "wind speed at wind_h_ref [m/s]"),
                   ("wind_direction", 1.5 * math.pi, "direction the wind blows FROM, clockwise from north "
                                                      "[rad] (3 pi/2: a west wind)"),
                   ("wind_h_ref", 10.0, "reference height of wind_speed [m]"),
                   ("wind_alpha", 1.0 / 7.0, "power-law exponent (wind_profile 'power_law') [1]"),
                   ("wind_z0", 0.03, "roughness length (wind_profile 'logarithmic') [m]"),
                   ("vx0", 0.0, "horizontal velocity towards east at release [m/s]"),
                   ("vy0", 0.0, "horizontal velocity towards north at release [m/s]"))
POSITION_OUTPUTS = (("x", "position east of the release point's ground track [m]"),
                    ("y", "position north of the release point's ground track [m]"),
                    ("landing_x", "landing point east [m] (0 before touchdown)"),
                    ("landing_y", "landing point north [m] (0 before touchdown)"),
                    ("drift", "distance of the landing point from the release's ground track [m] "
                              "(0 before touchdown)"))


def wind_scenario(profile: str, speed, direction_rad, h_ref, alpha, z0):
    """The :class:`~autorotation.physics.wind.WindProfile` of descent.fmu's wind parameters (None: still
    air); ValueError naming the FMU's parameter."""
    from autorotation.physics.wind import WindProfile

    if profile not in WIND_PROFILES:
        raise ValueError(f"parameter wind_profile must be one of {', '.join(WIND_PROFILES)}, got {profile!r}")
    if profile == "none":
        return None
    if not (math.isfinite(direction_rad) and 0.0 <= direction_rad <= 2.0 * math.pi):
        raise ValueError(f"parameter wind_direction must lie in [0, 2 pi] rad, got {direction_rad!r}")
    return WindProfile(profile, float(speed), math.degrees(float(direction_rad)), h_ref_m=float(h_ref),
                       alpha=float(alpha), z0_m=float(z0))


def _parameter_names(message: str) -> str:
    import re

    for core, fmu in PARAMETER_NAMES:
        message = re.sub(rf"(?<![\w-]){core}(?![\w-])", fmu, message)
    return message


def _shim(resources):
    """The FMU's own binary (fmi/c/descent_shim.c) beside its resources folder, through ctypes, or
    None (e.g. a plain pythonfmu build without it)."""
    import ctypes

    folder, ext = ("win64", ".dll") if sys.platform == "win32" else ("linux64", ".so")
    lib = os.path.join(os.path.dirname(resources or ""), "binaries", folder, "DescentCosim" + ext)
    try:
        return ctypes.CDLL(lib)
    except OSError:
        return None


def _stderr(message: str):
    """The line on stderr too (module docstring: pythonfmu drops log messages without loggingOn)."""
    try:
        print(message, file=sys.stderr, flush=True)
    except Exception:  # a host without a usable stderr
        pass


class _SavedMaster:
    """An internal master state held by an FMU state of descent.fmu; frees the nested FMU states
    when the FMU state is freed (garbage-collected)."""

    def __init__(self, master, state):
        self.master, self.state = master, state

    def __del__(self):
        try:
            self.master.free_saved_state(self.state)
        except Exception:
            pass


def _register_variables(slave):
    """Register the FMU's variables on ``slave`` in their value-reference order (released ones
    first, never renamed; issue 20's wind and landing point after them)."""
    P, F = Fmi2Causality.parameter, Fmi2Variability.fixed
    slave.register_variable(Integer("nb", causality=P, variability=F,
                                   description="number of blades N_b [1]"))
    for name, desc in (("radius", "blade radius R [m]"), ("chord", "blade chord c [m]"),
                       ("theta", "collective pitch before the flare [rad], negative"),
                       ("flare_height", "flare below this height [m]; <= 0: no flare"),
                       ("flare_theta", "collective pitch during the flare [rad]"),
                       ("h0", "release height [m] (at rest)"),
                       ("t_deploy", "free-fall time before the rotor deploys [s]"),
                       ("rtol", "relative tolerance of the internal master [1]")):
        slave.register_variable(Real(name, causality=P, variability=F, description=desc))
    O, C = Fmi2Causality.output, Fmi2Variability.continuous
    for name, desc in (("h", "height above ground [m]"),
                       ("v", "descent speed, positive down [m/s]"),
                       ("a_v", "vertical acceleration, positive up [m/s2]"),
                       ("omega", "rotor speed [rad/s]"), ("thrust", "rotor thrust [N]"),
                       ("torque", "rotor torque [N.m]"),
                       ("CdR", "rotor drag coefficient (eq. 21) [1]"),
                       ("lambda_axial", "axial advance ratio (eq. 22) [1]"),
                       ("touchdown_speed", "descent speed at touchdown [m/s] (0 before)"),
                       ("touchdown_time", "time of touchdown [s] (0 before)")):
        slave.register_variable(Real(name, causality=O, variability=C, description=desc))
    slave.register_variable(Real("pitch", causality=O, variability=C,
                                description="collective pitch theta now: the parameter theta, "
                                            "flare_theta from the flare start on [rad]"))
    D = Fmi2Variability.discrete
    slave.register_variable(Boolean("touched_down", causality=O, variability=D,
                                   description="true once h = 0 was reached [1]"))
    slave.register_variable(Boolean("deployed", causality=O, variability=D,
                                   description="true once the rotor is deployed "
                                               "(t >= t_deploy) [1]"))
    for name, what in (("n_steps_accepted", "accepted"), ("n_steps_rejected", "rejected")):
        slave.register_variable(Integer(name, causality=O, variability=D,
                                       description=f"internal master's {what} communication "
                                                   "steps so far [1]"))
    # issue 20: the wind and the landing point (new variables, after the released ones)
    slave.register_variable(String("wind_profile", causality=P, variability=F,
                                  description="horizontal wind: 'none', 'constant', 'power_law' or "
                                              "'logarithmic' (as atmosphere.fmu) [1]"))
    for name, _, desc in WIND_PARAMETERS:
        slave.register_variable(Real(name, causality=P, variability=F, description=desc))
    for name, desc in POSITION_OUTPUTS:
        slave.register_variable(Real(name, causality=O, variability=C, description=desc))


class DescentCosim(Fmi2Slave):
    """Autorotative descent, axial or in a horizontal wind (atmosphere + rotor + body FMUs under an
    adaptive master)."""

    author = "autorotation project"
    description = ("Autorotative descent of a sounding-rocket stage, axial or in a horizontal wind: atmosphere.fmu, "
                   "rotor.fmu and body.fmu co-simulated inside by an adaptive master "
                   "(step doubling, PI step control, located events)")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=400.0,
                                                    step_size=0.1)
        # parameters (start values: the paper's GA design and flare scenario)
        self.nb = 4
        self.radius = 1.9213
        self.chord = 0.0926
        self.theta = math.radians(-2.8123)
        self.flare_height = 20.0
        self.flare_theta = 0.0
        self.h0 = 3000.0
        self.t_deploy = 3.09
        self.rtol = DEFAULT_RTOL
        # outputs
        self.h = self.h0
        self.v = 0.0
        self.a_v = -9.81  # free fall at release (exact value after initialisation)
        self.omega = 0.0
        self.thrust = 0.0
        self.torque = 0.0
        self.CdR = 0.0
        self.lambda_axial = 0.0
        self.touchdown_speed = 0.0
        self.touchdown_time = 0.0
        self.touched_down = False
        self.pitch = self.theta
        self.deployed = False
        self.n_steps_accepted = 0
        self.n_steps_rejected = 0
        self.wind_profile = "none"
        for name, start, _ in WIND_PARAMETERS:
            setattr(self, name, start)
        for name, _ in POSITION_OUTPUTS:
            setattr(self, name, 0.0)
        self._master = None
        self._summary_logged = False

        _register_variables(self)

    # ------------------------------------------------------------------------------------------
    def _fmu_dir(self):
        for d in (self.resources, _HERE):
            if d and os.path.isfile(os.path.join(d, "rotor.fmu")):
                return d
        raise RuntimeError(f"descent.fmu: component FMUs not found in its resources ({self.resources})")

    def exit_initialization_mode(self):
        from autorotation.simulation.descent import Design, Scenario
        from autorotation.fmi.master import CoSimulation, StepControl

        try:
            design = Design(nb=int(self.nb), radius_m=float(self.radius),
                            chord_m=float(self.chord), theta_rad=float(self.theta))
            design.geometry()  # validates
            flare = float(self.flare_height) if self.flare_height > 0 else None
            wind = wind_scenario(str(self.wind_profile), self.wind_speed, float(self.wind_direction),
                                 self.wind_h_ref, self.wind_alpha, self.wind_z0)
            scenario = Scenario(h0_m=float(self.h0), t_deploy_s=float(self.t_deploy),
                                flare_height_m=flare, flare_theta_rad=float(self.flare_theta),
                                wind=wind, vx0_m_s=float(self.vx0), vy0_m_s=float(self.vy0))
            control = StepControl(rtol=float(self.rtol)).validate()
            self._master = CoSimulation(design, scenario, fmu_dir=self._fmu_dir())
            # internal steps as CoSimulation.run(internal_step="auto")
            self._master.setup(internal_step=control.h_max)
            self._master.configure(control)
        except Exception as e:  # log (and stderr), then fail safely (fmi2Fatal), see fmu_support
            msg = f"descent.fmu: invalid setup: {_parameter_names(str(e))}"
            _stderr(msg)
            self._flag_parameter_error()
            fail_initialisation(self, msg)
        self._publish()

    def _flag_parameter_error(self):
        """Tell the shim that the failure to come is a bad parameter: it then returns fmi2Error
        instead of pythonfmu's fmi2Fatal.  (No shim: nothing to tell, the status stays fmi2Fatal.)"""
        try:
            _shim(self.resources).descent_flag_parameter_error()
        except AttributeError:
            pass

    def _tell_touchdown(self, t):
        """Tell the shim that this do_step ended at the touchdown, t s: it returns fmi2Discard for
        the step and then answers fmi2Terminated = true and fmi2LastSuccessfulTime = t, so that the
        importer records the last point at the touchdown instant (module docstring).  (No shim:
        the step returns fmi2OK and the next one fmi2Discard, as before.)"""
        import ctypes

        try:
            f = _shim(self.resources).descent_touched_down
        except AttributeError:
            return
        f.argtypes = [ctypes.c_double]
        f(float(t))

    def _publish(self):
        m = self._master
        out = m.outputs()
        for name in OUTPUTS[:8]:
            setattr(self, name, float(out.get(name, 0.0)))
        self.omega = float(out.get("omega", 0.0))
        self.touched_down = bool(m.landed)
        self.pitch = float(out["theta"])
        self.deployed = bool(out["deployed"])
        if m.landed:
            self.touchdown_time, self.touchdown_speed = map(float, m.touchdown)
            self.h = 0.0 if abs(self.h) < 1e-3 else self.h
        self.n_steps_accepted = int(m.n_accepted)
        self.n_steps_rejected = int(m.n_rejected)
        self.x, self.y = float(out.get("x", 0.0)), float(out.get("y", 0.0))
        if m.landed:
            self.landing_x, self.landing_y = self.x, self.y
            self.drift = math.hypot(self.x, self.y)

    def _log_summary(self):
        if self._summary_logged or self._master is None:
            return
        self._summary_logged = True
        m = self._master
        if m.landed:
            msg = (f"descent.fmu: touchdown at t = {m.touchdown[0]:.3f} s with "
                   f"v = {m.touchdown[1]:.4f} m/s ({m.n_accepted} accepted / {m.n_rejected} "
                   f"rejected internal steps)")
            if m.link is not None and m.link.horizontal:
                msg += f", landing point ({self.landing_x:.1f}, {self.landing_y:.1f}) m east/north"
        else:
            msg = (f"descent.fmu: no touchdown by t = {m.t:.3f} s, h = {m.cache['h']:.3f} m, "
                   f"v = {m.cache['v']:.4f} m/s")
        self.log(msg, Fmi2Status.ok)
        _stderr(msg)

    # --- FMU state: the registered variables plus the whole internal master --------------------
    def _get_fmu_state(self):
        state = super()._get_fmu_state()
        if self._master is not None:
            state["_master_state"] = _SavedMaster(self._master, self._master.save_state())
        state["_summary_logged"] = self._summary_logged
        return state

    def _set_fmu_state(self, state):
        state = dict(state)
        saved = state.pop("_master_state", None)
        super()._set_fmu_state(state)
        if saved is not None and self._master is not None:
            if isinstance(saved, dict):  # de-serialized: nested FMU states made for this restore
                saved = _SavedMaster(self._master, self._master.deserialize_saved_state(saved))
            self._master.restore_state(saved.state)

    @staticmethod
    def _fmu_state_to_bytes(state):
        import json

        state = dict(state)
        saved = state.pop("_master_state", None)
        if saved is not None:
            state["_master_state"] = saved.master.serialize_saved_state(saved.state)
        return json.dumps(state).encode("utf-8")

    def do_step(self, current_time, step_size):
        m = self._master
        if m.landed:  # the step after the touchdown: end the simulation (module docstring)
            self.log(f"descent.fmu: landed at t = {m.touchdown[0]:.3f} s, no step beyond "
                     "(fmi2Discard, fmi2Terminated)", Fmi2Status.discard)
            return False
        try:
            m.advance_to(current_time + step_size)
        except Exception as e:  # report the component's message, then fail the step
            msg = f"descent.fmu: {e}"
            self.log(msg, Fmi2Status.error)
            _stderr(msg)
            return False
        self._publish()
        if m.landed:
            self._log_summary()
            self._tell_touchdown(m.touchdown[0])
        return True

    def terminate(self):
        self._log_summary()
        if self._master is not None:
            self._master.close()
            self._master = None
