"""The rotor FMU's blade flapping as casadi Functions of :mod:`autorotation.physics.flapping` itself
(written into the kernel's ``ar_generated.c`` by :func:`autorotation.native.codegen.write_kernel`).

Nothing of the flapping is restated here: the Functions call ``quasi_steady_flapping``,
``hub_moment``, ``tpp_tilt``, ``blade_flap_properties`` and ``blade_mass_distribution`` on casadi
MX symbols, and ``physics.rigid_body`` for the attitude, as :meth:`SixDofModel.core` does in its
steps 1, 2 and 5.  The FMU's blade sections (any n_sections <= MAX_SECTIONS, a parameter) are a
vector of MAX_SECTIONS mid-points and widths, the unused ones of width 0 (their lift, and so their
flap moment, is exactly 0).

``ar_flap_blade_<mass model>``  (m_rot kg all blades, N_b, R m, r_root m, e m) -> (I_b kg m^2,
                                S_b kg m), the blade's flap inertia and first moment about the hinge
``ar_flap``                     (air velocity relative to the hub, earth axes (3, m/s: east, north,
                                up), attitude (phi, theta_b, psi_b rad, Z-Y-X), body rates (p, q, r
                                rad/s), v_i m/s, Omega rad/s, theta rad, rho kg/m^3, lift slope 1/rad,
                                chord m, N_b, x (MAX_SECTIONS, m), dx (MAX_SECTIONS, m), hub (e m,
                                K_beta N m/rad, beta_p rad, tan delta_3), I_b, S_b) ->
                                (beta_0, beta_1c, beta_1s rad, M_x, M_y N m body axes, tilt rad)
``ar_flap_azimuth``             (c = cos psi, sn = sin psi, beta (3 rad), the same air, attitude,
                                rates, v_i, Omega, theta, rho, mu Pa s, chord, N_b, x, dx, hub,
                                tip weights (MAX_SECTIONS, 0 for the unused), polar (polar.bin's
                                layout)) -> (hub force x, y, z N, torque N m, BET moment x, y N m) of
                                :func:`~autorotation.physics.flapping.flapped_blade_loads` at psi
                                (quasi-steady: the flap rates 0), whose azimuth mean rotor.fmu's
                                ``flapped_loads`` takes, as :meth:`SixDofModel.core`'s step 4

The hub frame is the body frame (shaft along z_b): the earth-axes air velocity a becomes
w = C^T a (C body to earth of the quaternion of the Euler angles) and the flapping sees
U = w_z - v_i, the in-plane (w_x, w_y) and the hub rates (p, q); r does not enter the quasi-steady
flap equation (flapping.py eq. 1).
"""
from __future__ import annotations

from ..physics.backend import CASADI
from ..physics.flapping import (blade_flap_properties, blade_mass_distribution, flapped_blade_loads, hub_moment,
                                quasi_steady_flapping, tpp_tilt)
from ..physics.rigid_body import mat_t_vec, quat_from_euler, quat_to_matrix
from ..physics.rotor import MAX_SECTIONS
from ..physics.structure import MASS_MODELS

FLAP_OUTPUTS = ("beta_0", "beta_1c", "beta_1s", "hub_moment_x", "hub_moment_y", "tpp_tilt")


def _hub_frame(ca, air, att, hub_in):
    """The air velocity relative to the hub in hub axes, w = C^T a (C of the Z-Y-X attitude), and the
    hub parameters as a HubFlap-like namespace."""
    from types import SimpleNamespace

    h = ca.vertsplit(hub_in)
    hub = SimpleNamespace(hinge_offset_m=h[0], flap_spring_N_m_rad=h[1], precone_rad=h[2], tan_delta3=h[3])
    C = quat_to_matrix(*quat_from_euler(*ca.vertsplit(att), xp=ca))
    return mat_t_vec(C, ca.vertsplit(air)), hub


def azimuth_function(builder):
    """``ar_flap_azimuth`` (module docstring) on ``builder``'s polar (a KernelBuilder)."""
    import casadi as ca

    sym = ca.MX.sym
    c, sn, beta, air, att, rates = sym("c"), sym("sn"), sym("beta", 3), sym("air", 3), sym("attitude", 3), sym("rates", 3)
    scal = [sym(k) for k in ("v_i", "omega", "theta", "rho", "mu", "chord", "nb")]
    v_i, omega, theta, rho, mu, chord, n_b = scal
    x, dx, hub_in, tw = sym("x", MAX_SECTIONS), sym("dx", MAX_SECTIONS), sym("hub", 4), sym("tw", MAX_SECTIONS)
    data = sym("polar", builder.polar_size)
    w, hub = _hub_frame(ca, air, att, hub_in)
    loads = flapped_blade_loads(c, sn, ca.vertsplit(beta), (0.0, 0.0, 0.0), w, v_i, ca.vertsplit(rates), omega, rho,
                                mu, theta, n_b, chord, x, dx, hub, builder.polar_fn(data), CASADI, tw)
    ins = [c, sn, beta, air, att, rates, *scal, x, dx, hub_in, tw, data]
    return ca.Function("ar_flap_azimuth", ins, [ca.vertcat(*loads)], [str(v.name()) for v in ins], ["loads"],
                       {"cse": True})


def functions(builder=None):
    """The casadi Functions of the module docstring, in a fixed order (``ar_flap_azimuth`` with a
    KernelBuilder ``builder``)."""
    import casadi as ca

    sym = ca.MX.sym
    fns = []
    m_rot, nb, R, r_root, e = (sym(k) for k in ("m_rot", "nb", "radius", "root_cutout", "hinge_offset"))
    for model in MASS_MODELS:
        m_per_l, r_start = blade_mass_distribution({"blade_mass_kg": m_rot}, model, nb, R, r_root)
        I_b, S_b, _ = blade_flap_properties(m_per_l, r_start, R, e)
        fns.append(ca.Function(f"ar_flap_blade_{model}", [m_rot, nb, R, r_root, e], [I_b, S_b],
                               ["m_rot", "nb", "radius", "root_cutout", "hinge_offset"], ["I_b", "S_b"]))
    air, att, rates = sym("air", 3), sym("attitude", 3), sym("rates", 3)
    scal = [sym(k) for k in ("v_i", "omega", "theta", "rho", "lift_slope", "chord", "nb")]
    v_i, omega, theta, rho, a, chord, n_b = scal
    x, dx, hub_in, I_b, S_b = sym("x", MAX_SECTIONS), sym("dx", MAX_SECTIONS), sym("hub", 4), sym("I_b"), sym("S_b")
    w, hub = _hub_frame(ca, air, att, hub_in)
    p, q, _ = ca.vertsplit(rates)
    b0, b1c, b1s = quasi_steady_flapping(w[2] - v_i, w[0], w[1], omega, p, q, theta, rho, a, chord, x, dx, hub,
                                         I_b, S_b, CASADI)
    M = hub_moment(b1c, b1s, omega, n_b, hub, S_b, I_b, p, q)
    out = ca.vertcat(b0, b1c, b1s, M[0], M[1], tpp_tilt(b1c, b1s, CASADI))
    ins = [air, att, rates, *scal, x, dx, hub_in, I_b, S_b]
    fns.append(ca.Function("ar_flap", ins, [out], [str(v.name()) for v in ins], ["flap"], {"cse": True}))
    return fns + ([azimuth_function(builder)] if builder is not None else [])
