"""The descent in six degrees of freedom: the stage and its quasi-steadily flapping rotor as one
rigid body (issue 27, the model's foundation), the equations written once against ``xp``.

State (14): the centre of mass's position (x east, y north, h up; m), its earth velocity
(v_x, v_y, v_h; m/s), the attitude quaternion body to earth (q0..q3), the body rates (p, q, r;
rad/s) and the rotor speed omega (rad/s); the mean induced velocity v_i (m/s) is an algebraic
variable (the ``paper`` inflow's fixed point in oblique flow, :mod:`autorotation.physics.oblique`).
With ``flap="dynamic"`` six more: the flap harmonics beta_0, beta_1c, beta_1s (rad) and their rates
(rad/s), the multiblade flap dynamics of :func:`autorotation.physics.flapping.flap_accelerations`
(its eq. 3), whose equilibrium is the quasi-steady solution the default ``quasi-steady`` option
solves at each evaluation (:func:`with_flap_states` puts the flap there).

One evaluation (:meth:`SixDofModel.core`):

1. the air velocity relative to the hub in body axes, w = C^T (wind(hub) - v_e) - omega_b x r_hub;
2. the flapping (beta_0, beta_1c, beta_1s): quasi-steady from the in-plane w, the axial w_z - v_i
   and the hub rates (:func:`autorotation.physics.flapping.quasi_steady_flapping`, hinge offset,
   spring, precone, delta_3 of :class:`~autorotation.physics.flapping.HubFlap`), or the flap
   states with their accelerations from the same residual;
3. the inflow: ``paper`` v_i from the weight, at the tip-path plane's axial speed V_c' = w . n_tpp
   and in-plane speed V_h'^2 = |w|^2 - V_c'^2 through Glauert's equivalent descent speed
   (:func:`autorotation.physics.oblique.equivalent_descent_speed`'s expression), residual v_i - curve;
4. the blade elements of :func:`autorotation.physics.rotor.blade_element_loads` (today's BET, the
   polar, the blade tip loss) at ``Scenario.n_psi`` azimuths in the hub frame, with the flap angle
   and rate and the body rates in U_P, the in-plane wind in U_T (the oblique rotor's kinematics,
   :mod:`autorotation.physics.oblique`); each element's normal force dT along the flapped blade's
   normal (z - beta e_r), its in-plane force dQ / x along the rotation and its radial drag dR (the
   profile drag along the resultant velocity with the radial flow U_R = w_x cos psi + w_y sin psi,
   ``blade_element_loads(..., U_R=)``) along the flapped blade (e_r + beta z): the hub force is
   their azimuth mean, so the thrust follows the tip-path plane and H and Y are the oblique rotor's
   (the radial drag's moment about the hinge, through the hinge offset, is neglected);
5. the hub moment on the rotor about the hub from the flap equation (the first harmonics of the
   blades' aerodynamic flap moments, which flapping balances against the spring, the hinge offset's
   centrifugal moment and the blades' gyroscopic moment; flapping.py eqs. 1-2):
   (N_b/2)(K_beta + e S_b Omega^2)(beta_1s, -beta_1c) + N_b (I_b + e S_b) Omega (q, -p).
   With the gyrostat's -omega_b x h (rigid_body.py) the blades' gyroscopic part cancels for a
   central hinge: an articulated rotor transmits no moment, the rigid control mass and the blades'
   chordwise inertia (I_rotor - N_b I_b) still do;
6. the stage's loads (:mod:`autorotation.physics.stage_aero`) with the wind at the stage's mid-length
   (the winds at the hub and mid-stage: the scenario's steady profile plus, with ``disturbances``,
   gusts and turbulence at time t, :func:`wind_at`; docs/gusts.md);
7. the rigid body (:func:`autorotation.physics.rigid_body.gyrostat_rates`).

The atmosphere (rho, mu, g) is taken at the stage base's height, as in today's descent (the rotor
3 m higher would see a density 3e-4 lower); the wind at the hub for the rotor, at mid-stage for the
stage.  At zero wind, attitude and rates every rate equals :meth:`DescentModel.rates` (the test).
"""
from __future__ import annotations

import math

import numpy as np

from ..physics import inflow as _inflow
from ..physics.backend import NUMPY
from ..physics.flapping import (HINGE_OFFSET_MAX_FRACTION, HubFlap, blade_flap_properties, blade_mass_distribution, flap_accelerations,
                                flapped_blade_loads, hub_moment, lock_number, quasi_steady_flapping, tpp_normal)
from ..physics.oblique import azimuth_groups
from ..physics.rigid_body import (cross, heights, mass_properties, mat_t_vec, quat_to_matrix,
                                  tilt_rad)
from ..physics.six_dof_body import body_rates, wind_up
from ..physics.stage_aero import SLENDER_BODY_CN_ALPHA
from ..physics.body import cylinder_normal_cd
from .model import DescentModel
from .scenario import Design, Scenario

STATE_NAMES = ("x", "y", "h", "v_x", "v_y", "v_h", "q0", "q1", "q2", "q3", "p", "q", "r", "omega")
FLAP_STATE_NAMES = ("beta_0", "beta_1c", "beta_1s", "beta_0_dot", "beta_1c_dot", "beta_1s_dot")
FLAP_OPTIONS = ("quasi-steady", "dynamic")
MODEL_PARAMETERS = ("rotor_height_m", "ballast_kg", "stage_cg_above_base_m", "stage_transverse_kg_m2",
                    "stage_axial_kg_m2", "flap_spring_N_m_rad", "stage_cn_alpha")   # with_parameters
LIFT_SLOPE_RE = 5e5   # Reynolds number at which the flapping's lift slope is read from the polar


def polar_lift_slope(polar, reynolds=LIFT_SLOPE_RE, alpha_deg=2.0):
    """a = dCl/dalpha (1/rad) of the polar by a central difference over +-alpha_deg at Re."""
    a = math.radians(alpha_deg)
    cl, _ = polar.coefficients(np.array([-a, a]), np.array([reynolds, reynolds]), check=False)
    return float((cl[1] - cl[0]) / (2.0 * a))


class SixDofModel:
    """One design in one scenario in six degrees of freedom (module docstring).

    ``hub``: the flapping parameters (default: a central hinge, no spring); ``stage_inertia_kg_m2``:
    (transverse, axial) of the stage about its own centre (default: a uniform solid cylinder);
    ``lift_slope``: the flapping's a (default: the polar's at Re = 5e5); ``stage_cn_alpha``: the
    stage's windward-end normal-force slope (default Barrowman's 2 per radian; 0 turns it off);
    ``flap``: ``quasi-steady`` (14 states) or ``dynamic`` (20: FLAP_STATE_NAMES appended; module
    docstring); ``disturbances``: gusts, turbulence (``velocity(t, h)``, physics/gust.py, turbulence.py)
    added to the steady wind at the hub and mid-stage (:func:`disturbed`)."""

    def __init__(self, design: Design, scenario: Scenario = Scenario(), hub: HubFlap = HubFlap(),
                 stage_inertia_kg_m2=None, lift_slope=None, stage_cn_alpha=SLENDER_BODY_CN_ALPHA,
                 flap="quasi-steady", disturbances=()):
        if flap not in FLAP_OPTIONS:
            raise ValueError(f"flap must be one of {FLAP_OPTIONS}, got {flap!r}")
        self.flap, self.state_names = flap, STATE_NAMES + (FLAP_STATE_NAMES if flap == "dynamic" else ())
        self.n_states = len(self.state_names)
        sc = scenario.validate()
        if sc.inflow != "paper" or sc.tip_loss or sc.ground_effect or sc.dynamic_inflow \
                or sc.inflow_gradient not in (None, "none"):
            raise ValueError("the six-degree-of-freedom model supports the paper inflow only (no "
                             "tip_loss, ground_effect, dynamic_inflow or inflow gradient yet)")
        self.design, self.scenario, self.hub = design, sc, hub
        geom = design.geometry()
        self.axial = DescentModel(geom, sc)
        self.rotor = self.axial.rotor
        st = sc.stage
        self.stage = st
        self._mass_args = (float(sc.stage_mass_kg(self.axial.masses["recovery_mass_kg"])),
                           st.length_m, st.diameter_m, float(self.axial.masses["recovery_mass_kg"]),
                           float(self.rotor.inertia))
        self.stage_inertia_kg_m2, self.ballast_kg, self.stage_cg_above_base_m = stage_inertia_kg_m2, 0.0, 0.5 * st.length_m
        self.mass = mass_properties(*self._mass_args, sc.rotor_height_m, sc.mass_factor, stage_inertia_kg_m2)
        if abs(self.mass.mass_kg - float(self.axial.mass_kg)) > 1e-9 * self.mass.mass_kg:
            raise AssertionError("mass properties disagree with the descent's mass")
        if hub.hinge_offset_m >= HINGE_OFFSET_MAX_FRACTION * geom.radius_m:
            raise ValueError(f"hinge_offset_m must be < R/2, got {hub.hinge_offset_m!r}")
        m_per_l, r_start = blade_mass_distribution(self.axial.masses, sc.mass_model, design.nb,
                                                   design.radius_m, design.root_cutout_m)
        self.I_b, self.S_b, _ = blade_flap_properties(m_per_l, r_start, design.radius_m,
                                                      hub.hinge_offset_m)
        self.lift_slope = polar_lift_slope(self.rotor.polar) if lift_slope is None else float(lift_slope)
        self.x_sec = np.asarray(geom.x_m, dtype=float).ravel()
        self.dx = float(geom.dx_m)
        self.tip_w = None if self.rotor.tip_weights is None else np.asarray(self.rotor.tip_weights).ravel()
        self.crossflow_cd = float(cylinder_normal_cd(st.length_m / st.diameter_m))
        self.drag_area_m2 = float(st.drag_area_m2)
        self.disk_area_m2 = float(geom.disk_area_m2)
        self.n_psi = int(sc.n_psi)
        self.r_hub = (0.0, 0.0, self.mass.hub_above_cg_m)
        if not (math.isfinite(stage_cn_alpha) and 0.0 <= stage_cn_alpha <= 10.0):
            raise ValueError(f"stage_cn_alpha must lie in [0, 10] per rad, got {stage_cn_alpha!r}")
        self.stage_cn_alpha = float(stage_cn_alpha)
        self.disturbances = checked_disturbances(disturbances)

    # ---------------------------------------------------------------------------------------
    def lock_number(self, rho):
        return lock_number(rho, self.lift_slope, self.design.chord_m, self.design.radius_m, self.I_b)

    def core(self, s, v_i, rho, mu, g, wind_hub, wind_body, xp=NUMPY, polar_fn=None, x_sec=None,
             tip_w=None, inflow_only=False, flap=None, calls=None):
        """(xdot (n_states list), inflow residual, outputs dict) at state ``s`` (n_states xp scalars), induced
        velocity v_i, atmosphere (rho, mu, g) and the wind (u, v) or (u, v, w) at the hub and at the
        stage (m/s east, north, up; w, a gust's vertical component, defaults to 0).  ``polar_fn``/``x_sec``/``tip_w``: the casadi polar and sections (None: numpy's);
        ``inflow_only``: stop after the inflow residual (steps 1-3), (None, residual, None);
        ``flap``: override the model's flap option (``quasi-steady`` or ``rigid`` on a 14-state);
        ``calls``: optional replacements, with the same arguments and results, for the C generator
        (casadi Functions called, so each is written once in C): ``quasi_steady_flapping``,
        ``flap_accelerations`` and ``azimuth_sums`` ((beta, beta_dot, w, v_i, w_b, Omega, rho, mu) ->
        the six azimuth sums of :func:`~autorotation.physics.flapping.flapped_blade_loads`;
        default: the Python loop here)."""
        calls = {} if calls is None else calls
        flap = self.flap if flap is None else flap
        polar_fn = self.rotor._polar_fn if polar_fn is None else polar_fn
        x = self.x_sec if x_sec is None else x_sec
        tip_w = self.tip_w if tip_w is None and x_sec is None else tip_w
        hub, d = self.hub, self.design
        ve, quat, wb, Om = [s[3], s[4], s[5]], [s[6], s[7], s[8], s[9]], [s[10], s[11], s[12]], s[13]
        C = quat_to_matrix(*quat)
        wxr = cross(wb, list(self.r_hub))
        air_hub = mat_t_vec(C, [wind_hub[0] - ve[0], wind_hub[1] - ve[1], wind_up(wind_hub) - ve[2]])
        w = [air_hub[i] - wxr[i] for i in range(3)]
        # 2. flapping (hub frame): quasi-steady, or the multiblade states and their accelerations
        fargs = (w[2] - v_i, w[0], w[1], Om, wb[0], wb[1], d.theta_rad, rho, self.lift_slope, d.chord_m,
                 x, self.dx, hub, self.I_b, self.S_b, xp)
        if flap == "dynamic":
            (b0, b1c, b1s), bd = (s[14], s[15], s[16]), (s[17], s[18], s[19])
        else:   # "rigid": the blades held in the hub plane (the spin-up of six_dof_descent.py)
            qs = calls.get("quasi_steady_flapping", quasi_steady_flapping)
            (b0, b1c, b1s), bd = (0.0,) * 3 if flap == "rigid" else qs(*fargs), (0.0,) * 3
        n = tpp_normal(b1c, b1s, xp)
        # 3. paper inflow at the tip-path plane (Glauert's equivalent descent speed, oblique.py)
        Vc = w[0] * n[0] + w[1] * n[1] + w[2] * n[2]
        Vh2 = xp.maximum(w[0] * w[0] + w[1] * w[1] + w[2] * w[2] - Vc * Vc, 0.0)
        U = Vc - v_i
        sgn = xp.where(U >= 0.0, 1.0, -1.0)
        V_eq = Vc + sgn * Vh2 / xp.maximum(xp.sqrt(Vh2 + U * U) + xp.abs(U), 1e-300)
        vh = _inflow.hover_induced_velocity(self.mass.mass_kg * g, rho, self.disk_area_m2, xp)
        residual = v_i - _inflow.induced_velocity(V_eq, vh, xp)
        if inflow_only:
            return None, residual, None
        # 4. blade elements over azimuth, hub frame: the azimuth mean of flapped_blade_loads
        b, n_psi = (b0, b1c, b1s), self.n_psi
        if "azimuth_sums" not in calls:
            F = [0.0, 0.0, 0.0]
            Q = M_bx = M_by = 0.0
            for group in azimuth_groups(n_psi):
                loads = [flapped_blade_loads(c, sn, b, bd, w, v_i, wb, Om, rho, mu, d.theta_rad, d.nb, d.chord_m,
                                             x, self.dx, hub, polar_fn, xp, tip_w)
                         for c, sn in group]
                tot = [sum(v[i] for v in loads) for i in (0, 1, 4, 5)]   # in-plane: the group first
                F[0], F[1], M_bx, M_by = (F[0] + tot[0] / n_psi, F[1] + tot[1] / n_psi, M_bx + tot[2] / n_psi,
                                          M_by + tot[3] / n_psi)
                for v in loads:   # thrust and torque azimuth by azimuth
                    F[2], Q = F[2] + v[2] / n_psi, Q + v[3] / n_psi
        else:
            sums = calls["azimuth_sums"](b, bd, w, v_i, wb, Om, rho, mu)
            F, Q, M_bx, M_by = [v / n_psi for v in sums[:3]], sums[3] / n_psi, sums[4] / n_psi, sums[5] / n_psi
        # 5. hub moment on the rotor from the flap equation
        M_hub = [*hub_moment(b1c, b1s, Om, d.nb, hub, self.S_b, self.I_b, wb[0], wb[1]), 0.0]
        # 6.-7. the stage and the rigid body (physics/six_dof_body.py, also body.fmu's dof = 6)
        xdot, dOm, F_s = body_rates(self.mass, self.r_hub, self.stage.length_m, self.stage.diameter_m,
                                    self.drag_area_m2, self.crossflow_cd, self.stage_cn_alpha, ve, quat, wb, Om, F,
                                    M_hub, Q, wind_body, rho, g, xp)
        xdot = [*xdot, dOm]
        if flap == "dynamic":
            acc = calls.get("flap_accelerations", flap_accelerations)
            xdot += [bd[0], bd[1], bd[2], *acc((b0, b1c, b1s), bd, *fargs)]
        out = dict(beta_0=b0, beta_1c=b1c, beta_1s=b1s, thrust=F[2], H_x=F[0], H_y=F[1], torque=Q,
                   hub_moment_x=M_hub[0], hub_moment_y=M_hub[1], bet_moment_x=M_bx, bet_moment_y=M_by,
                   stage_force_x=F_s[0], stage_force_y=F_s[1], stage_drag=F_s[2], V_c_tpp=Vc,
                   v_i=v_i, tilt=tilt_rad(*quat, xp=xp), U_P=U)
        return xdot, residual, out

    # --- numpy evaluation ------------------------------------------------------------------
    def base_height(self, s):
        """Height of the stage's base (m) from the centre of mass's state."""
        return heights(s, self.mass.cg_above_base_m, self.mass.hub_above_cg_m, self.stage.length_m)[0]

    def environment(self, s, t=None):
        """(rho, mu, g, wind at the hub, wind at mid-stage) at the numpy state ``s``, time ``t`` (s)."""
        hb = float(self.base_height(s))
        rho, mu, g = self.axial.atmosphere.rho_mu_g(max(hb, 0.0), check=False,
                                                    temperature_offset_K=self.axial.temperature_offset_K)
        if self.axial.wind is None and not self.disturbances:
            return float(rho), float(mu), float(g), (0.0, 0.0), (0.0, 0.0)
        _, z_hub, z_mid = heights(s, self.mass.cg_above_base_m, self.mass.hub_above_cg_m, self.stage.length_m)
        wh, wm = wind_at(self.axial.wind, self.disturbances, t, (z_hub, z_mid))
        return float(rho), float(mu), float(g), tuple(float(v) for v in wh), tuple(float(v) for v in wm)

    def solve_inflow(self, s, env, v_i0=None, tol=1e-13, max_iter=60, flap=None):
        """The paper inflow's fixed point v_i (m/s): one direct step from the axial value, then the
        secant method on the residual (the curve depends on v_i only through U_P in the equivalent
        speed and the flapping: a contraction; exact in one step without wind)."""
        rho, mu, g, wh, wm = env
        v0 = float(self.axial.rotor.induced_velocity(-float(s[5]), 0.0, 0.0, rho, mu,
                                                     self.mass.mass_kg * g)) if v_i0 is None else v_i0
        r0 = float(self._inflow_only(s, v0, env, flap)[1])
        v1 = v0 - r0
        for _ in range(max_iter):
            if abs(v1 - v0) <= tol * max(1.0, abs(v1)):
                return v1
            r1 = float(self._inflow_only(s, v1, env, flap)[1])
            if r1 == r0:
                return v1
            v0, v1, r0 = v1, v1 - r1 * (v1 - v0) / (r1 - r0), r1
        return v1

    def _inflow_only(self, s, v_i, env, flap=None):
        rho, mu, g, wh, wm = env
        return self.core(s, v_i, rho, mu, g, wh, wm, inflow_only=True, flap=flap)

    def rates(self, t, s):
        """d state/dt (numpy array (n_states,)) for scipy's solve_ivp."""
        s = np.asarray(s, dtype=float)
        env = self.environment(s, t)
        v_i = self.solve_inflow(s, env)
        xdot, _, _ = self.core(list(s), v_i, *env)
        return np.array([float(v) for v in xdot])

    def outputs(self, s, quasi_steady_flap=False, t=None, flap=None):
        """The outputs dict (floats) at the numpy state ``s`` (core's, plus h_base) at time ``t`` (with
        disturbances); ``quasi_steady_flap`` / ``flap``: the flap option used (``core``'s ``flap``)."""
        s = np.asarray(s, dtype=float)
        env = self.environment(s, t)
        flap, s = ("quasi-steady", s[:14]) if quasi_steady_flap else (flap or self.flap, s)
        v_i = self.solve_inflow(s, env, flap=flap)
        _, res, out = self.core(list(s), v_i, *env, flap=flap)
        out = {k: float(v) for k, v in out.items()}
        out.update(h_base=float(self.base_height(s)), inflow_residual=float(res), rho=env[0],
                   lock_number=float(self.lock_number(env[0])))
        return out




def model_parameters(model: SixDofModel) -> dict:
    """The values of :data:`MODEL_PARAMETERS` of ``model`` (SI units; the stage's inertia about
    its own centre, the uniform cylinder's unless given)."""
    mp = model.mass
    if model.stage_inertia_kg_m2 is None:
        m_s, L, D = mp.mass_kg - model.ballast_kg - model._mass_args[3], model.stage.length_m, model.stage.diameter_m
        It, Ia = m_s * (3.0 * (D / 2) ** 2 + L * L) / 12.0, m_s * (D / 2) ** 2 / 2.0
    else:
        It, Ia = model.stage_inertia_kg_m2
    return dict(rotor_height_m=mp.cg_above_base_m + mp.hub_above_cg_m, ballast_kg=model.ballast_kg,
                stage_cg_above_base_m=model.stage_cg_above_base_m,
                stage_transverse_kg_m2=It, stage_axial_kg_m2=Ia,
                flap_spring_N_m_rad=model.hub.flap_spring_N_m_rad, stage_cn_alpha=model.stage_cn_alpha)


def with_parameters(model: SixDofModel, **values) -> SixDofModel:
    """A copy of ``model`` with some of :data:`MODEL_PARAMETERS` changed (the rest as there):
    the hub ``rotor_height_m`` above the base (the rotor and control mass move with it), a
    ``ballast_kg`` point mass at the stage's base (added to the total mass), the stage's own
    centre of mass ``stage_cg_above_base_m`` (its mass unchanged, e.g. a heavy motor casing and
    nozzle at the base) and inertia (``stage_transverse_kg_m2``, ``stage_axial_kg_m2``, about
    that centre), the flap
    spring ``flap_spring_N_m_rad`` and ``stage_cn_alpha``; the mass properties are recomputed
    (:func:`~autorotation.physics.rigid_body.mass_properties`).  The values may be casadi
    symbols (the copy is then for :class:`~autorotation.control.stability.CasadiSixDof` only:
    the stability map builds its Functions once with these as inputs)."""
    import copy
    from types import SimpleNamespace

    bad = set(values) - set(MODEL_PARAMETERS)
    if bad:
        raise ValueError(f"unknown model parameters {sorted(bad)}; known: {MODEL_PARAMETERS}")
    v = {**model_parameters(model), **values}
    m = copy.copy(model)
    m.mass = mass_properties(*model._mass_args, v["rotor_height_m"], model.scenario.mass_factor,
                             (v["stage_transverse_kg_m2"], v["stage_axial_kg_m2"]), v["ballast_kg"], 0.0,
                             v["stage_cg_above_base_m"])
    m.stage_inertia_kg_m2 = (v["stage_transverse_kg_m2"], v["stage_axial_kg_m2"])
    m.ballast_kg, m.stage_cg_above_base_m = v["ballast_kg"], v["stage_cg_above_base_m"]
    m.r_hub = (0.0, 0.0, m.mass.hub_above_cg_m)
    h = model.hub
    m.hub = SimpleNamespace(hinge_offset_m=h.hinge_offset_m, flap_spring_N_m_rad=v["flap_spring_N_m_rad"],
                            precone_rad=h.precone_rad, delta3_rad=h.delta3_rad, tan_delta3=h.tan_delta3)
    m.stage_cn_alpha = v["stage_cn_alpha"]
    return m


def checked_disturbances(disturbances):
    """The disturbances as a tuple; ValueError if one has no ``velocity(t, h)``."""
    out = tuple(disturbances)
    for d in out:
        if not callable(getattr(d, "velocity", None)):
            raise ValueError(f"a disturbance needs velocity(t, h), got {type(d).__name__}")
    return out


def wind_at(wind, disturbances, t, heights):
    """At each height z (m): the steady profile's (u, v) (None: still air), plus with disturbances
    their (east, north, up) at time t (:func:`disturbed`)."""
    out = []
    for z in heights:
        w = (0.0, 0.0) if wind is None else wind.velocity(np.maximum(z, 0.0))
        out.append(disturbed(w, disturbances, t, z) if disturbances else w)
    return out


def disturbed(w, disturbances, t, z):
    """The steady wind (u, v) plus every disturbance's (east, north, up) at time t (s), height z (m)."""
    if t is None:
        raise ValueError("a model with disturbances needs the time t in environment(s, t)")
    out = [float(w[0]), float(w[1]), 0.0]
    for d in disturbances:
        dv = d.velocity(float(t), max(float(z), 0.0))
        out = [out[i] + float(dv[i]) for i in range(3)]
    return tuple(out)


def with_flap_states(model: SixDofModel, s14):
    """``model``'s state from a 14-state: for ``dynamic`` flapping the quasi-steady harmonics at
    that state (the flap in its equilibrium) with zero rates appended."""
    s14 = np.asarray(s14, dtype=float)[:14]
    if model.flap == "quasi-steady":
        return s14
    out = model.outputs(s14, quasi_steady_flap=True)
    return np.concatenate([s14, [out["beta_0"], out["beta_1c"], out["beta_1s"], 0.0, 0.0, 0.0]])


def axial_state(h_m, v_m_s, omega_rad_s, model: SixDofModel | None = None):
    """The state of an upright stage descending at v (m/s, > 0 down) with its base at h, rotor
    speed omega, no rates (for the centre of mass the base height plus the CG height); 14 states,
    or with a dynamic-flap ``model`` 20, the flap at its quasi-steady equilibrium."""
    z = 0.0 if model is None else model.mass.cg_above_base_m
    s = np.array([0.0, 0.0, h_m + z, 0.0, 0.0, -v_m_s, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, omega_rad_s])
    return s if model is None else with_flap_states(model, s)


def simulate_six_dof(model: SixDofModel, s0, t_end_s, rtol=1e-8, atol=1e-9, t_eval=None):
    """Integrate the state from ``s0`` (scipy DOP853) to ``t_end_s`` or the touchdown (the
    stage's base at h = 0, a terminal event).  ``s0``: the model's state vector (14, or 20 with
    dynamic flapping) or a :class:`~autorotation.simulation.separation.SeparationState` (position,
    velocity, attitude, body rates, rotor speed: a separation, e.g. a RocketPy flight's).  Returns (solution, summary): touchdown_time_s (None
    if not reached), touchdown_speed_m_s (descent speed, > 0 down), touchdown_horizontal_speed_m_s,
    landing_x_m, landing_y_m, max_tilt_deg and touchdown_tilt_deg.  The rotor is deployed
    throughout (no free-fall phase yet)."""
    from scipy.integrate import solve_ivp

    from .separation import SeparationState
    if isinstance(s0, SeparationState):
        s0 = with_flap_states(model, s0.state14())
    if len(s0) != model.n_states:
        raise ValueError(f"s0 has {len(s0)} states, the model {model.n_states} ({model.flap} flapping)")

    def touchdown(t, s):
        return float(model.base_height(s))
    touchdown.terminal, touchdown.direction = True, -1
    sol = solve_ivp(model.rates, (0.0, float(t_end_s)), np.asarray(s0, dtype=float), method="DOP853",
                    rtol=rtol, atol=atol, events=touchdown, t_eval=t_eval, dense_output=True)
    tilt = lambda s: math.degrees(float(tilt_rad(s[6], s[7], s[8], s[9])))
    ts = np.linspace(0.0, sol.t[-1], 401)
    max_tilt = max(tilt(sol.sol(t)) for t in ts)
    end = sol.y[:, -1] if not sol.t_events[0].size else sol.y_events[0][0]
    hit = bool(sol.t_events[0].size)
    return sol, dict(touchdown_time_s=float(sol.t_events[0][0]) if hit else None,
                     touchdown_speed_m_s=float(-end[5]), touchdown_horizontal_speed_m_s=float(np.hypot(end[3], end[4])),
                     landing_x_m=float(end[0]), landing_y_m=float(end[1]), max_tilt_deg=max_tilt,
                     touchdown_tilt_deg=tilt(end))
