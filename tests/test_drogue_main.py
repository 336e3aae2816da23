"""The parachute batch's drogue + main (simulation/parachute_descent.py, two canopies): the speed
under each canopy is its own terminal speed sqrt(2 m g / (rho C_D S)) (Knacke ch. 4-5), splitting
one canopy's descent at a "main" height of the same canopy changes nothing, a main at or above the
deployment height is the single canopy, and the drogue's faster descent drifts less in a wind."""
from __future__ import annotations

import numpy as np
import pytest

from autorotation.physics.atmosphere import get_atmosphere
from autorotation.simulation.parachute_descent import simulate_parachute_batch

MASS_KG = 40.0          # stage + canopies under them (kg)
DROGUE_CDS_M2 = 1.5     # drogue C_D S (m^2): ~20 m/s near 300 m
MAIN_CDS_M2 = 20.0      # main C_D S (m^2): ~5.5 m/s at the ground
MAIN_HEIGHT_M = 300.0   # main opens here (m)
WIND_M_S = 5.0          # constant wind from the west (m/s)


def _wind(h, idx):
    """A constant 5 m/s wind (from the west) for every sample but 2, still air for sample 2."""
    return np.where(idx == 2, 0.0, WIND_M_S) + 0.0 * h, np.zeros_like(h)


@pytest.fixture(scope="module")
def runs():
    """The main alone from deployment in the wind, and one batch: [0] drogue = main, split at 1500 m;
    [1] drogue + main in the wind; [2] drogue + main in still air; [3] a drogue whose main opens at
    5000 m, above the deployment (2953 m): the main from deployment."""
    one = simulate_parachute_batch(MAIN_CDS_M2, MASS_KG, lambda h, idx: (np.full_like(h, WIND_M_S), np.zeros_like(h)))
    two = simulate_parachute_batch([MAIN_CDS_M2, DROGUE_CDS_M2, DROGUE_CDS_M2, DROGUE_CDS_M2], MASS_KG, _wind,
                                   main_drag_area_m2=MAIN_CDS_M2,
                                   main_deploy_height_m=[1500.0, MAIN_HEIGHT_M, MAIN_HEIGHT_M, 5000.0])
    return one, two


def test_each_canopy_descends_at_its_terminal_speed(runs):
    _, two = runs
    rho, _, g = get_atmosphere("thesis").rho_mu_g(np.array([MAIN_HEIGHT_M, 0.0]))
    v_drogue, v_main = np.sqrt(2 * MASS_KG * g / (rho * np.array([DROGUE_CDS_M2, MAIN_CDS_M2])))
    # just before the main opens: the drogue's terminal speed in the air at 300 m, within 0.5 %
    # (the speed lags the terminal speed falling into denser air; measured 0.12 %)
    assert two["main_deploy_speed_m_s"][1] == pytest.approx(v_drogue, rel=5e-3)
    assert two["main_deploy_speed_m_s"][2] == pytest.approx(v_drogue, rel=5e-3)
    # at touchdown: the main's ground-level terminal speed, within 0.1 % (measured 0.01 %)
    assert two["touchdown_speed_m_s"][2] == pytest.approx(v_main, rel=1e-3)
    assert v_drogue > 3 * v_main


def test_splitting_one_canopy_or_opening_the_main_high_is_the_single_canopy(runs):
    one, two = runs
    # the same canopy on both sides of 1500 m: only the phase boundary differs (rtol 1e-7; measured 2e-9)
    assert two["main_deploy_time_s"][0] > 100.0   # it did split the descent
    assert two["landing_x_m"][0] == pytest.approx(one["landing_x_m"][0], rel=1e-6)
    assert two["touchdown_time_s"][0] == pytest.approx(one["touchdown_time_s"][0], rel=1e-6)
    # the main's height above the deployment: the main opens at deployment, the drogue never flies
    assert two["main_deploy_time_s"][3] == pytest.approx(3.09)
    for k in ("landing_x_m", "touchdown_time_s", "touchdown_speed_m_s"):
        assert two[k][3] == pytest.approx(one[k][0], rel=1e-6)


def test_drogue_then_main_drifts_less_and_lands_sooner(runs):
    one, two = runs
    # a constant wind: the canopies move with the air, drift = w (time in the air after the first seconds)
    assert two["drift_m"][1] < 0.5 * one["drift_m"][0]
    assert two["touchdown_time_s"][1] < 0.5 * one["touchdown_time_s"][0]
    assert two["drift_m"][1] == pytest.approx(WIND_M_S * (two["touchdown_time_s"][1] - 3.09), rel=0.02)
    # still air and no horizontal start: no horizontal motion, by construction (canopy_acceleration)
    assert two["drift_m"][2] == 0.0 and two["touchdown_horizontal_speed_m_s"][2] == 0.0
    assert two["touchdown_horizontal_speed_m_s"][1] == pytest.approx(WIND_M_S, rel=1e-4)


def test_main_needs_its_height():
    with pytest.raises(ValueError, match="go together"):
        simulate_parachute_batch(1.0, MASS_KG, lambda h, idx: (0 * h, 0 * h), main_drag_area_m2=20.0)
