"""The compiled fast path of the descent: ``native/c/ar_descent*.c`` over the generated kernel, through ctypes.

:func:`run` integrates one descent in C (method ``"auto"`` by default, below; dense output, the
deploy / flare / touchdown events located by Brent's method on the dense output to 4 eps as
``solve_ivp`` does, the output table of ``DescentModel.outputs`` sampled like ``simulate_descent``);
:func:`batch` runs arrays of designs on worker threads and returns their summaries.  The rates are
the generated equations of motion (:mod:`autorotation.physics.equations` through
:mod:`.eom_expressions`; ``ar_descent_model.c`` gathers their inputs in ``DescentModel.rates``'
order) after the rotor's solve, with the momentum inflow warm-started from the previous root
(secant, same termination tolerance as the bracketed solve, which stays the fallback).

Integrators (:data:`METHODS`, ``ar_integrators.c``): ``"rk45"``, scipy's Dormand-Prince 5(4) to the bit
(tableau, step control, initial step, dense output); ``"ros34pw2"``, the L-stable Rosenbrock-W method
of Rang & Angermann (2005), order 3(2), with a forward-difference Jacobian of the same rates and a
cubic Hermite dense output; ``"auto"`` (default), RK45 switched to ROS34PW2 where the RK45 steps are
set by stability and back (Hairer's stiffness estimate h |f(y_1) - f(Y_6)| / |y_1 - Y_6|).  Why: the
spin dynamics d omega/dt = Q / I_rotor are stiff on the final glide (the (v, omega) Jacobian's fast
eigenvalue reaches -8 s^-1 at omega ~ 80 rad/s, paper inflow), which caps RK45 at ~0.42 s steps there
(~260 of its ~330 steps at any rtol 1e-3..1e-6), while during the spin-up and the stall exit the
steps are set by accuracy, and there the bilinear polar table (kinks in the rates wherever an
element crosses a 0.5 deg alpha row or a Re column) makes a high-order explicit pair the cheaper
one: ROS34PW2 alone needs 3-4x more steps than RK45 there (Rodas4, order 4(3), 6 stages, did no
better).  "auto" takes RK45's steps where they are short for accuracy and ROS34PW2's on the glide,
at rtol / 100 there (``ar_integrators.c``, AR_STIFF_TOL: at the same rtol its 10-15x longer steps let
the error grow along the slowly unstable stalled glide of designs near the stall boundary, and the
GA study then finds numerical stall exits), so that rtol keeps RK45's accuracy (tests/test_fast_path.py)
and only the cost falls: at rtol 1e-5, 1,924 rate evaluations against RK45's 2,404 on the paper
scenario, 1,345 against 1,204 with the momentum inflow (whose glide is less stiff), 1,678 against
2,549 per random design in a batch; at rtol 1e-4 (the GA's) 893 against 2,459.  Below rtol 1e-6
"auto" costs 10-35 % more than RK45 (ROS34PW2 at rtol / 100 is no match for RK45 there), at
rtol 1e-12 it never leaves RK45.

The table's rows (one rotor evaluation each, the larger part of a descent's cost at the default
output_dt) lie on a uniform grid from each segment's start (``simulate_descent.output_times``), so
each is known once the integration has passed it: with ``default_threads()`` >= 2 a worker thread
evaluates them alongside the integration, and the rows left at the touchdown are shared between it
and the calling thread, in chunks of 256 rows whose momentum warm starts begin afresh, so the table
is the same bits whatever the thread count and timing.

:func:`available` says whether the compiled path can be used here: without a C compiler (or if the
build fails) it warns **once** with the reason and returns False, and the callers in
:mod:`autorotation.simulation.descent` take the numpy path.
"""
from __future__ import annotations

import ctypes
import math
import os
import threading
import warnings

import numpy as np

from ..physics.rotor import MAX_BLADES, MAX_SECTIONS  # the C kernel's bounds = the core's
from ..physics.oblique import check_inflow_gradient
from . import library
from .library import INFLOW, ATMOSPHERE, ArRotor, NativeUnavailable
from ..physics.equations import HORIZONTAL_CHANNELS, OUTPUT_CHANNELS
from ..physics.rotor import check_blade_tip_loss

COLUMNS = list(OUTPUT_CHANNELS)  # the table's columns: physics.equations' output channels, in order
HORIZONTAL_COLUMNS = HORIZONTAL_CHANNELS  # in the table with horizontal motion only
BATCH_COLUMNS = ("touchdown_time_s touchdown_speed_m_s omega_touchdown_rad_s deploy_height_m "
                 "deploy_speed_m_s max_decel_m_s2 total_mass_kg status n_rhs landed "
                 "landing_x_m landing_y_m touchdown_vx_m_s touchdown_vy_m_s").split()
GRADIENTS = {"none": 0, "drees": 1}  # AR_GRADIENT_* of ar_oblique.h
WIND_KINDS = {None: 0, "constant": 1, "power_law": 2, "logarithmic": 3, "table": 4}  # AR_WIND_* of ar_descent.h
T_MAX_S = 1e5  # as simulate_descent: the ground must be reached within 1e5 s of deployment
METHODS = {"rk45": 0, "ros34pw2": 1, "auto": 2}  # the integrators of ar_integrators.c (AR_METHOD_*)
DEFAULT_METHOD = "auto"
MASS_MODELS = {"thesis": 0, "structural": 1}  # Scenario.mass_model -> ArScenario.mass_model (AR_MASS_*)
SCHEDULE_KINDS = {"time": 1, "height": 2}  # ArScenario.schedule_kind (AR_SCHEDULE_*): the abscissa of a pitch schedule

_D, _I, _L = ctypes.c_double, ctypes.c_int, ctypes.c_long
_P = ctypes.POINTER(ctypes.c_double)


class ArScenario(ctypes.Structure):
    """Mirror of ``ArScenario`` in ar_descent.h."""

    _fields_ = [("h0", _D), ("v0", _D), ("t_deploy", _D), ("flare", _I), ("h_flare", _D),
                ("theta_flare", _D), ("atmosphere", _I), ("stage_mass", _D), ("drag_area", _D),
                ("rtol", _D), ("atol", _D), ("output_dt", _D), ("t_max", _D), ("table_threads", _I),
                ("temperature_offset", _D), ("mass_factor", _D),
                ("tip_loss", _I), ("induced_power_factor", _D), ("ground_effect", _I), ("rotor_height", _D),
                ("dynamic_inflow", _I), ("method", _I), ("mass_model", _I), ("structure", _D * 6),
                ("blade_tip_loss", _D),
                ("horizontal", _I), ("wind_kind", _I), ("wind_ref", _D), ("wind_h_ref", _D), ("wind_alpha", _D),
                ("wind_h_top", _D), ("wind_z0", _D), ("wind_direction", _D), ("wind_n", _I), ("wind_table", _P),
                ("crossflow_area", _D), ("vx0", _D), ("vy0", _D), ("n_psi", _I), ("gradient", _I),
                ("schedule_kind", _I), ("schedule_n", _I), ("schedule", _P), ("max_steps", _L)]



class ArDescentResult(ctypes.Structure):
    """Mirror of ``ArDescentResult`` in ar_descent.h."""

    _fields_ = [("status", _I), ("message", ctypes.c_char * 256), ("landed", _I), ("flared", _I),
                ("flare_time", _D), ("n_rhs", _L), ("n_steps", _L), ("n_rejected", _L), ("n_warm", _L),
                ("n_cold", _L), ("n_steps_stiff", _L), ("deploy_time", _D), ("deploy_height", _D), ("deploy_speed", _D),
                ("touchdown_time", _D), ("touchdown_speed", _D), ("omega_touchdown", _D),
                ("max_decel_steps", _D), ("total_mass", _D), ("n_rows", _I), ("table", _P),
                ("blade_mass", _D), ("recovery_mass", _D), ("inertia", _D),
                ("landing_x", _D), ("landing_y", _D), ("touchdown_vx", _D), ("touchdown_vy", _D)]


class _Kernel(library.NativeKernel):
    """A :class:`~.library.NativeKernel` with the descent entry points declared."""

    def __init__(self, folder):
        super().__init__(folder)
        lib = self.lib
        lib.ar_api_descent.argtypes = [ctypes.c_void_p, ctypes.POINTER(ArRotor), _D,
                                       ctypes.POINTER(ArScenario), ctypes.POINTER(ArDescentResult)]
        lib.ar_api_descent_free.argtypes = [ctypes.POINTER(ArDescentResult)]
        lib.ar_api_descent_stowed.argtypes = [ctypes.c_void_p, ctypes.POINTER(ArRotor), ctypes.POINTER(ArScenario),
                                              ctypes.POINTER(ArDescentResult)]
        lib.ar_api_descent_batch.argtypes = [ctypes.c_void_p, _I, _P, _P, _P, _P, _D, _I, _I,
                                             ctypes.POINTER(ArScenario), _I, _P]
        lib.ar_api_descent_batch_scenarios.argtypes = [ctypes.c_void_p, _I, _P, _P, _P, _P, _D, _I, _I,
                                                       ctypes.POINTER(ArScenario), _I, _P]
        lib.ar_api_rotor_performance_warm.argtypes = ([ctypes.c_void_p, ctypes.POINTER(ArRotor), _I]
                                                      + [_P] * 8 + [ctypes.POINTER(_L)])
        lib.ar_api_rotor_performance_one.argtypes = [ctypes.c_void_p, ctypes.POINTER(ArRotor)] + [_D] * 6 + [_P]
        self._one = (_D * 8)()
        if (lib.ar_api_sizeof_scenario() != ctypes.sizeof(ArScenario)
                or lib.ar_api_sizeof_descent_result() != ctypes.sizeof(ArDescentResult)):
            raise NativeUnavailable("ArScenario/ArDescentResult layout mismatch (ar_descent.h vs descent.py)")

    def rotor_performance_one(self, rotor, V_c, omega, theta, rho, mu, weight):
        """Rotor.performance's scalar outputs at one point, as a tuple in the order of
        ``library.PERFORMANCE_KEYS`` (one ctypes call, no arrays: the scalar hot path)."""
        out = self._one
        if self.lib.ar_api_rotor_performance_one(self._ctx, rotor, V_c, omega, theta, rho, mu, weight, out):
            raise ValueError("rotor evaluation failed at this point")
        return tuple(out)

    def rotor_performance_warm(self, rotor, V_c, omega, theta, rho, mu, weight, height=None):
        """Rotor.performance along a sequence of points, the momentum root warm-started from the
        previous point's; returns (dict of arrays, (n_warm, n_cold))."""
        _, flat = self._flat(V_c, omega, theta, rho, mu, weight, np.nan if height is None else height)
        out = np.empty((flat[0].size, 8))
        counts = (_L * 2)()
        self.lib.ar_api_rotor_performance_warm(self._ctx, ctypes.byref(rotor), flat[0].size,
                                               *(a.ctypes.data_as(_P) for a in flat), out.ctypes.data_as(_P),
                                               counts)
        return {k: out[:, i] for i, k in enumerate(library.PERFORMANCE_KEYS)}, (counts[0], counts[1])


_local = threading.local()   # one context (tables + work area) per Python thread
_state = {"error": None, "warned": False}
_lock = threading.Lock()


def kernel() -> _Kernel:
    """This thread's compiled kernel (built on first use, cached); NativeUnavailable if it cannot be."""
    k = getattr(_local, "kernel", None)
    if k is None:
        if _state["error"] is not None:
            raise NativeUnavailable(_state["error"])
        try:
            with _lock:
                folder = library.build()
            k = _local.kernel = _Kernel(folder)
        except (NativeUnavailable, OSError) as e:
            _state["error"] = str(e)
            raise NativeUnavailable(str(e)) from e
    return k


def available() -> bool:
    """True if the compiled path works here; otherwise warns once (the reason) and returns False."""
    try:
        kernel()
        return True
    except NativeUnavailable as e:
        if not _state["warned"]:
            _state["warned"] = True
            warnings.warn(f"autorotation: compiled fast path unavailable ({e}); using the numpy path",
                          RuntimeWarning, stacklevel=3)
        return False


def supports(nb, n_sections) -> bool:
    """The C kernel's documented bounds, the core's (RotorGeometry refuses designs beyond them, so
    no valid design leaves the compiled path for its size)."""
    return int(n_sections) <= MAX_SECTIONS and float(np.max(nb)) <= MAX_BLADES


def _method(method) -> int:
    method = DEFAULT_METHOD if method is None else method
    if method not in METHODS:
        raise ValueError(f"method must be one of {tuple(METHODS)}, got {method!r}")
    return METHODS[method]


def scenario_struct(sc, rtol, output_dt, method=None, design=None, recovery_mass_kg=None) -> ArScenario:
    """The C scenario of a validated :class:`~autorotation.simulation.descent.Scenario`; method: the
    integrator (:data:`METHODS`, default :data:`DEFAULT_METHOD`).  With ``Scenario.total_mass_kg`` the
    stage mass is the total less the rotor's recovery mass (``recovery_mass_kg``, else that of
    ``design``: :meth:`Scenario.stage_mass_kg`)."""
    flare = sc.flare_height_m is not None
    stage_mass = sc.stage.mass_kg
    if sc.total_mass_kg is not None:
        if recovery_mass_kg is None:
            if design is None:
                raise ValueError("a scenario with total_mass_kg needs the design's recovery mass")
            recovery_mass_kg = sc.recovery_mass_kg(design.nb, design.radius_m, design.chord_m,
                                               design.root_cutout_m)
        stage_mass = float(sc.stage_mass_kg(recovery_mass_kg))
    st = ArScenario(h0=sc.h0_m, v0=sc.v0_m_s, t_deploy=sc.t_deploy_s, flare=int(flare),
                      h_flare=float(sc.flare_height_m) if flare else 0.0, theta_flare=sc.flare_theta_rad,
                      atmosphere=ATMOSPHERE[sc.atmosphere], stage_mass=stage_mass,
                      drag_area=sc.stage.drag_area_m2, rtol=rtol, atol=rtol, output_dt=output_dt,
                      t_max=T_MAX_S, table_threads=default_threads(),
                      temperature_offset=sc.temperature_offset_K, mass_factor=sc.mass_factor,
                      tip_loss=int(sc.tip_loss),
                      induced_power_factor=sc.induced_power_factor, ground_effect=int(sc.ground_effect),
                      rotor_height=sc.rotor_height_m, dynamic_inflow=int(sc.dynamic_inflow),
                      method=_method(method), mass_model=MASS_MODELS[sc.mass_model],
                      structure=(_D * 6)(*sc.structure.mass_parameters()),
                      blade_tip_loss=blade_tip_factor(sc, design))
    _set_wind(st, sc)
    return st


def blade_tip_factor(sc, design=None) -> float:
    """ArScenario.blade_tip_loss: the scenario's blade tip-loss factor B for the design (1: off;
    ``"wheatley"`` needs the design's chord and radius: a single descent, not a batch)."""
    if sc.blade_tip_loss is None or sc.blade_tip_loss is False:
        return 1.0
    if isinstance(sc.blade_tip_loss, str) and design is None:
        raise ValueError(f"blade_tip_loss={sc.blade_tip_loss!r} depends on the design: give the batch "
                         f"a factor B instead")
    return float(check_blade_tip_loss(sc.blade_tip_loss, None if design is None else design.chord_m,
                                      None if design is None else design.radius_m))


def _set_wind(st: ArScenario, sc) -> None:
    """The horizontal fields of the C scenario (Scenario.wind, vx0_m_s, vy0_m_s); a table profile's
    rows are kept alive on the structure (``st._wind_rows``)."""
    st.horizontal = int(sc.horizontal)
    st.crossflow_area = sc.stage.crossflow_area_m2
    st.vx0, st.vy0 = sc.vx0_m_s, sc.vy0_m_s
    st.n_psi, st.gradient = sc.n_psi, GRADIENTS[check_inflow_gradient(sc.inflow_gradient)]
    w = sc.wind if sc.horizontal else None
    st.wind_kind = WIND_KINDS[None if w is None else w.kind]
    if w is None:
        return
    st.wind_ref, st.wind_h_ref, st.wind_alpha = w.speed_ref_m_s, w.h_ref_m, w.alpha
    st.wind_h_top = math.inf if w.h_top_m is None else w.h_top_m
    st.wind_z0, st.wind_direction = w.z0_m, w.direction_from_deg
    if w.kind == "table":
        rows = np.ascontiguousarray(np.asarray(w.table, dtype=float).ravel())
        st._wind_rows = rows
        st.wind_n, st.wind_table = rows.size // 3, rows.ctypes.data_as(_P)


def set_schedule(st: ArScenario, schedule, max_steps=None) -> None:
    """A pitch schedule after the flare event on the C scenario: ``schedule`` = (kind, x, theta) with
    kind ``"time"`` (x: the time since the flare start, s) or ``"height"`` (x: m), theta in rad,
    piecewise linear, x strictly increasing, the end values held outside (numpy.interp); it replaces
    the scenario's flare pitch.  max_steps: the integrator's step budget (None: AR_MAX_STEPS, 5e6); a
    descent that uses it up fails with "the step budget was used up".  The rows are kept alive on the
    structure (``st._schedule_rows``)."""
    if schedule is not None:
        kind, x, th = schedule
        if kind not in SCHEDULE_KINDS:
            raise ValueError(f"schedule kind must be one of {tuple(SCHEDULE_KINDS)}, got {kind!r}")
        rows = np.ascontiguousarray(np.column_stack([np.asarray(x, dtype=float), np.asarray(th, dtype=float)]).ravel())
        st._schedule_rows = rows
        st.schedule_kind, st.schedule_n, st.schedule = SCHEDULE_KINDS[kind], rows.size // 2, rows.ctypes.data_as(_P)
    if max_steps is not None:
        st.max_steps = int(max_steps)


def run(design, sc, rtol, output_dt, method=None) -> dict:
    """One descent in C: dict(table=dict of columns, flare_time, inertia, mass, and the counters);
    method: the integrator (:data:`METHODS`, default :data:`DEFAULT_METHOD`).  A scenario with the
    attributes ``pitch_schedule`` and ``max_steps`` (:class:`autorotation.control.replay.ScheduledScenario`,
    the optimal flare's replay) is flown with that pitch schedule and step budget (:func:`set_schedule`)."""
    k = kernel()
    rotor = k.rotor(design.nb, design.radius_m, design.chord_m, design.root_cutout_m, design.n_sections,
                    sc.inflow)
    res = ArDescentResult()
    st = scenario_struct(sc, rtol, output_dt, method, design)
    set_schedule(st, getattr(sc, "pitch_schedule", None), getattr(sc, "max_steps", None))
    k.lib.ar_api_descent(k._ctx, ctypes.byref(rotor), float(design.theta_rad), ctypes.byref(st), ctypes.byref(res))
    try:
        if res.status != 0:
            raise RuntimeError(f"descent integration failed: {res.message.decode()}")
        data = (np.ctypeslib.as_array(res.table, shape=(res.n_rows, len(COLUMNS))).copy() if res.n_rows
                else np.empty((0, len(COLUMNS))))
    finally:
        k.lib.ar_api_descent_free(ctypes.byref(res))
    keep = COLUMNS if sc.horizontal else [c for c in COLUMNS if c not in HORIZONTAL_COLUMNS]
    return dict(table={c: data[:, COLUMNS.index(c)] for c in keep},
                flare_time=res.flare_time if res.flared else None, landed=bool(res.landed),
                inertia=res.inertia, blade_mass=res.blade_mass, recovery_mass=res.recovery_mass,
                mass=res.total_mass, n_rhs=res.n_rhs, n_steps=res.n_steps,
                n_rejected=res.n_rejected, n_warm=res.n_warm, n_cold=res.n_cold,
                n_steps_stiff=res.n_steps_stiff)


def stowed(design, sc, rtol) -> dict:
    """The scenario's free fall with the rotor stowed, from the start to t_deploy or the ground, in C
    (``ar_descent_stowed``: the compiled descent's first phase, its integrator at rtol = atol): dict
    of t (s) and the state there (h m, v m/s down, omega rad/s, x, y m, v_x, v_y m/s), landed, n_rhs."""
    k = kernel()
    rotor = k.rotor(design.nb, design.radius_m, design.chord_m, design.root_cutout_m, design.n_sections,
                    sc.inflow)
    res = ArDescentResult()
    st = scenario_struct(sc, rtol, 0.0, None, design)
    k.lib.ar_api_descent_stowed(k._ctx, ctypes.byref(rotor), ctypes.byref(st), ctypes.byref(res))
    try:
        if res.status != 0:
            raise RuntimeError(f"the stowed free fall failed: {res.message.decode()}")
        return dict(t=res.touchdown_time, h=res.deploy_height, v=res.touchdown_speed,
                    omega=res.omega_touchdown, x=res.landing_x, y=res.landing_y, v_x=res.touchdown_vx,
                    v_y=res.touchdown_vy, landed=bool(res.landed), n_rhs=res.n_rhs)
    finally:
        k.lib.ar_api_descent_free(ctypes.byref(res))


def default_threads() -> int:
    """Worker threads of a batch: $AUTOROTATION_THREADS, else min(2, the CPUs this process may use)."""
    env = os.environ.get("AUTOROTATION_THREADS")
    if env:
        return max(1, int(env))
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        n = os.cpu_count() or 1
    return max(1, min(2, n))


def batch(nb, R, c, theta, sc, rtol, root_cutout_m, n_sections, threads=None, method=None) -> dict:
    """N designs (float arrays (N,)) through the C descent on ``threads`` threads; a dict of (N,)
    arrays named as :data:`BATCH_COLUMNS` (status 0 = ok)."""
    if sc.total_mass_kg is not None:   # the stage mass depends on each design's rotor mass
        return batch_scenarios(nb, R, c, theta, [sc] * np.size(R), rtol, root_cutout_m, n_sections, sc.inflow,
                               threads, method)
    k = kernel()
    arr = [np.ascontiguousarray(a, dtype=float) for a in (nb, R, c, theta)]
    n = arr[0].size
    out = np.empty((n, len(BATCH_COLUMNS)))
    k.lib.ar_api_descent_batch(k._ctx, n, *(a.ctypes.data_as(_P) for a in arr), float(root_cutout_m),
                               int(n_sections), INFLOW[sc.inflow],
                               ctypes.byref(scenario_struct(sc, rtol, 0.0, method)),
                               int(threads if threads is not None else default_threads()),
                               out.ctypes.data_as(_P))
    return {col: out[:, i].copy() for i, col in enumerate(BATCH_COLUMNS)}


def batch_scenarios(nb, R, c, theta, scenarios, rtol, root_cutout_m, n_sections, inflow, threads=None,
                    method=None) -> dict:
    """N designs (float arrays (N,)), each with its own validated Scenario (``scenarios``, a sequence
    of N, all with the same inflow model ``inflow``), through the C descent on ``threads`` threads:
    the summaries as :func:`batch` (:data:`BATCH_COLUMNS`)."""
    k = kernel()
    arr = [np.ascontiguousarray(a, dtype=float) for a in (nb, R, c, theta)]
    n = arr[0].size
    if len(scenarios) != n:
        raise ValueError(f"batch_scenarios needs one scenario per design, got {len(scenarios)} for {n}")
    structs = (ArScenario * n)()
    keep = []
    rec = None
    if any(sc.total_mass_kg is not None for sc in scenarios):
        rec = [sc.recovery_mass_kg(arr[0][i], arr[1][i], arr[2][i], root_cutout_m) if sc.total_mass_kg is not None
               else None for i, sc in enumerate(scenarios)]
    for i, sc in enumerate(scenarios):
        st = scenario_struct(sc, rtol, 0.0, method, recovery_mass_kg=None if rec is None else rec[i])
        st.table_threads = 1
        keep.append(getattr(st, "_wind_rows", None))
        structs[i] = st
    out = np.empty((n, len(BATCH_COLUMNS)))
    k.lib.ar_api_descent_batch_scenarios(k._ctx, n, *(a.ctypes.data_as(_P) for a in arr), float(root_cutout_m),
                                         int(n_sections), INFLOW[inflow], structs,
                                         int(threads if threads is not None else default_threads()),
                                         out.ctypes.data_as(_P))
    del keep
    return {col: out[:, i].copy() for i, col in enumerate(BATCH_COLUMNS)}
