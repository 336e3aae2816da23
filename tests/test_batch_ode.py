"""The vectorised integrators of simulation.batch_ode: ROS34PW2 (integrate_rosenbrock) is of order 3
on fixed steps, with the Jacobian and without it (a W-method), and on a stiff linear system with a
known solution meets its tolerance in steps set by accuracy, where Dormand-Prince 5(4) is held by
its stability."""
from __future__ import annotations

import math

import numpy as np
import pytest

from autorotation.simulation.batch_ode import integrate_independent, integrate_rosenbrock

OMEGA = 5.0   # rad per unit s of the forcing


def forced(lam):
    """make_fun of y' = lam (y - cos(w s)) - w sin(w s), z' = y for the systems' lam (one per system):
    y = cos(w s) + (y0 - 1) e^(lam s), z = sin(w s) / w + (y0 - 1) (e^(lam s) - 1) / lam (z0 = 0)."""
    def make_fun(idx):
        L = lam[idx]

        def fun(s, y):
            return np.column_stack([L * (y[:, 0] - np.cos(OMEGA * s)) - OMEGA * np.sin(OMEGA * s), y[:, 0]])
        return fun
    return make_fun


def exact(lam, y0=2.0):
    e = np.exp(lam)
    return np.column_stack([math.cos(OMEGA) + (y0 - 1.0) * e, math.sin(OMEGA) / OMEGA + (y0 - 1.0) * (e - 1.0) / lam])


def steps_counter(n):
    count = np.zeros(n, dtype=int)

    def on_accept(idx, s, y, f):
        count[idx] += 1
    return count, on_accept


@pytest.mark.parametrize("columns", [(0,), ()], ids=["jacobian", "no-jacobian"])
def test_rosenbrock_is_third_order_on_fixed_steps(columns):
    """N equal steps (next_stop at k/N, a tolerance that never rejects): the error falls 8x per
    halving, with the exact Jacobian column and with none at all (a W-method keeps its order)."""
    lam = np.array([-2.0, -0.5])
    y0 = np.column_stack([np.full(2, 2.0), np.zeros(2)])
    errs = []
    for n_steps in (10, 20, 40):
        count, on_accept = steps_counter(2)
        y = integrate_rosenbrock(forced(lam)(np.arange(2)), forced(lam), y0, rtol=1.0, atol=1.0, h0=1.0,
                                 columns=columns, next_stop=lambda idx, s: (np.floor(s * n_steps + 1e-9) + 1) / n_steps,
                                 on_accept=on_accept)
        assert np.all(count == n_steps)
        errs.append(np.abs(y - exact(lam)).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 2.7) & (orders < 3.3)), orders


def test_rosenbrock_on_a_stiff_linear_system():
    """lam = -1e4, -10, -1: both states within 10 rtol of the exact solution; the stiff system's steps
    grow with the tolerance as an order-3(2) method's (x 1000^(1/3) = 10 from rtol 1e-6 to 1e-9),
    and Dormand-Prince 5(4) needs > 10x as many for it (its stability bound, h |lam| < 3.3)."""
    lam = np.array([-1e4, -10.0, -1.0])
    y0 = np.column_stack([np.full(3, 2.0), np.zeros(3)])
    counts = {}
    for rtol in (1e-6, 1e-9):
        count, on_accept = steps_counter(3)
        y = integrate_rosenbrock(forced(lam)(np.arange(3)), forced(lam), y0, rtol=rtol, atol=rtol, columns=(0,),
                                 on_accept=on_accept)
        assert np.abs(y - exact(lam)).max() < 10 * rtol
        counts[rtol] = count
    assert 7.0 < counts[1e-9][0] / counts[1e-6][0] < 14.0
    dp_count, on_accept = steps_counter(3)
    y = integrate_independent(forced(lam)(np.arange(3)), forced(lam), y0, rtol=1e-6, atol=1e-6, on_accept=on_accept)
    assert np.abs(y - exact(lam)).max() < 10e-6
    assert dp_count[0] > 10 * counts[1e-6][0]


@pytest.mark.parametrize("p", [1, 2, 3, 4])
def test_small_inverses_match_lapack(p):
    """The stacked p x p inverses of the Rosenbrock's linear systems (adjugate for p <= 3)."""
    from autorotation.simulation.batch_ode import _inverse

    a = np.random.default_rng(p).normal(size=(50, p, p)) + 3.0 * np.eye(p)
    np.testing.assert_allclose(_inverse(a), np.linalg.inv(a), rtol=1e-12, atol=1e-12)
