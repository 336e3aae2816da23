"""The summary's flags of a descent that ran but means little, in one place for the Python API and the
command line: ``stalled_descent`` and ``rotor_reversed`` (booleans, with their reasons), the Python
warnings they raise (:class:`DescentWarning`), and the rows over which the rotor drag coefficient
``cdr_max`` is taken.

Criteria (:func:`flag_fields`)
------------------------------
* ``stalled_descent``: the blades are still fully stalled (stalled span fraction >= 0.999,
  :data:`~.equilibrium.STALLED`) at the last deployed row before the flare start (before touchdown
  without a flare): the rotor never autorotated, and the touchdown speed is the stalled rotor's.
* ``rotor_reversed``: the rotor spins backwards, omega < -:data:`REVERSED_OMEGA_RAD_S` (1 rad/s, about
  10 rpm backwards, a blade tip speed of 1.9 m/s on the paper's rotor: small against the airflow
  through the disk) at some time after deployment.  A rotor deployed at rest (omega = 0) in a slow
  airflow can dip a few thousandths of a rad/s below zero before its torque turns positive:
  ``descent --t-deploy 0`` reaches -0.0066 rad/s at 0.7 s and lands at +79.2 rad/s; that is the
  rotor at rest, not a reversal.  With theta > 0 a reversed rotor runs at -50 to -65 rad/s.
* ``cdr_max`` / ``cdr_final`` (:func:`cdr_rows`): eq. 21, CdR = T / (1/2 rho U_P^2 A), over the
  deployed rows before the flare where the rotor autorotates in the windmill-brake state: the
  airflow through the disk is upward (U_P > 0) and slower than the blades' tip speed
  (|lambda_axial| = |U_P| / (|omega| R) <= 1).  A rotor just deployed at low speed, before it spins
  up, fails the second test; there U_P crosses zero while the blades already make some thrust
  (in a wind the oblique rotor's thrust comes from the in-plane airflow too), and T / U_P^2
  grows without bound: that was the 3.8 (``--wind 8 --t-deploy 0``) to 9.4 (``--h0 1500``) and 39.77
  of ``cdr_max`` in a wind, samples of that spike, not the rotor's drag coefficient (1.42).
"""
from __future__ import annotations

import contextlib
import warnings

import numpy as np

from .equilibrium import STALLED

REVERSED_OMEGA_RAD_S = 1.0   # rad/s: omega below -this after deployment is a reversed rotor (docstring)
MAX_AUTOROTATION_LAMBDA = 1.0  # |U_P| / (|omega| R) above this: the rotor has not spun up (cdr_rows)

__all__ = ["DescentWarning", "StalledDescentWarning", "RotorReversedWarning", "REVERSED_OMEGA_RAD_S",
           "flag_fields", "cdr_rows", "flag_messages", "warn_flags", "quiet"]


class DescentWarning(UserWarning):
    """A descent that ran but whose result means little (the summary's flags)."""


class StalledDescentWarning(DescentWarning):
    """summary["stalled_descent"]: the blades were still fully stalled at the end of the descent."""


class RotorReversedWarning(DescentWarning):
    """summary["rotor_reversed"]: the rotor spun backwards after deployment."""


def _pre_flare(table, flare_t):
    dep = np.asarray(table["deployed"]) > 0
    return dep & (np.asarray(table["t"]) < (flare_t if flare_t is not None else np.inf))


def cdr_rows(table: dict, flare_t) -> np.ndarray:
    """The rows (bool mask) over which cdr_max and cdr_final are taken (module docstring)."""
    up, lam = np.asarray(table["U_P"], float), np.asarray(table["lambda_axial"], float)
    return _pre_flare(table, flare_t) & (up > 0.0) & (np.abs(lam) <= MAX_AUTOROTATION_LAMBDA)


def flag_fields(table: dict, flare_t) -> dict:
    """stalled_descent, rotor_reversed (bool), their reasons (a sentence or None), min_omega_rad_s
    (after deployment) and stalled_fraction_end (at the last deployed row before the flare)."""
    dep = np.asarray(table["deployed"]) > 0
    pre = _pre_flare(table, flare_t)
    sf_end = float(np.asarray(table["stalled_fraction"], float)[pre][-1]) if pre.any() else None
    omega = np.asarray(table["omega"], float)
    w_min = float(np.min(omega[dep])) if dep.any() else None
    stalled = sf_end is not None and sf_end >= STALLED
    reversed_ = w_min is not None and w_min < -REVERSED_OMEGA_RAD_S
    t = np.asarray(table["t"], float)
    return dict(
        stalled_descent=bool(stalled), rotor_reversed=bool(reversed_),
        stalled_descent_reason=(f"stalled_fraction {sf_end:.3f} >= {STALLED} at t = {t[pre][-1]:.2f} s, the last "
                                f"deployed row before the {'flare' if flare_t is not None else 'touchdown'}")
        if stalled else None,
        rotor_reversed_reason=(f"omega reached {w_min:.2f} rad/s < -{REVERSED_OMEGA_RAD_S:g} rad/s at "
                               f"t = {t[dep][np.argmin(omega[dep])]:.2f} s") if reversed_ else None,
        min_omega_rad_s=w_min, stalled_fraction_end=sf_end)


STALL_ADVICE = ("The paper's design sits on the stall boundary (theta* ~ -2.77 deg in our model): more pitch, "
                "more solidity or a more viscous atmosphere (isa: theta* ~ -2.845 deg) tip it over")


def flag_messages(summary: dict) -> list:
    """[(Warning class, message)] of the summary's flags, the reversal first (it explains a stall)."""
    out = []
    if summary.get("rotor_reversed"):
        out.append((RotorReversedWarning,
                    "rotor_reversed: the rotor spins backwards (" + summary["rotor_reversed_reason"] + "): with "
                    "this pitch the airflow drives it the wrong way; stalled_fraction counts |alpha| near 180 deg "
                    "as stalled"))
    elif summary.get("stalled_descent"):
        out.append((StalledDescentWarning,
                    "stalled_descent: the blades were still fully stalled at the end of the descent ("
                    + summary["stalled_descent_reason"] + "); the rotor never autorotated properly and the stage "
                    + (f"lands at {summary['touchdown_speed_m_s']:.2f} m/s. " if summary.get("touchdown_speed_m_s")
                       is not None else "did not land (the descent stopped before the ground). ") + STALL_ADVICE))
    return out


def warn_flags(summary: dict, stacklevel: int = 3):
    """warnings.warn each flag of the summary (:func:`flag_messages`) as its :class:`DescentWarning`."""
    for cls, msg in flag_messages(summary):
        warnings.warn(msg, cls, stacklevel=stacklevel)


@contextlib.contextmanager
def quiet():
    """A context in which the :class:`DescentWarning` s are not shown (the library's own loops over many
    descents, a Monte Carlo or a sweep, and the CLI, which prints them itself, read the summary's flags)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DescentWarning)
        yield
