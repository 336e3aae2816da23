"""The descent in six degrees of freedom through the component FMUs (issue 27, item 8): body.fmu's
``dof = 6`` (generated from physics/six_dof_body.py, the in-process 6-DOF's own steps 6-7) under our
master (``Scenario(dof=6)``, fmi/coupling6.py), against the translation-only co-simulation and the
in-process 6-DOF, and the FMI error for a bad ``dof``.  Cheap: one 150 m descent per mode at the
coupling step 0.05 s, the in-process 6-DOF at rtol 1e-5 to its 15 deg tilt limit."""
from __future__ import annotations

import math

import pytest

from autorotation.fmi.master import simulate_cosim
from autorotation.physics.wind import WindProfile
from autorotation.simulation.scenario import Design, Scenario
from conftest import ERROR

H = 0.05   # the coupling step (s)
pytestmark = pytest.mark.filterwarnings("ignore::autorotation.simulation.flags.StalledDescentWarning")
STILL = Scenario(h0_m=150.0)
WIND = WindProfile(kind="constant", speed_ref_m_s=8.0)


@pytest.fixture(scope="module")
def still_air():
    return {dof: simulate_cosim(Design(), Scenario(h0_m=STILL.h0_m, dof=dof), fixed_step=H).summary
            for dof in (3, 6)}


def test_six_dof_cosim_in_still_air_lands_as_the_translation_only_one(still_air):
    """Upright in still air the 6-DOF body has no moment and no body rate: its rates are the
    translation's (the same gyrostat with F_b = (0, 0, T + D), C = 1), and rotor.fmu's flapped loads
    are the disk's (no radial flow; the in-plane loads of each azimuth pair psi, psi + pi cancel
    exactly), so it lands where and when the dof = 3 body does; the differences are round-off: the
    base's height h_cg - C_33 z_cg and the azimuth mean of the thrust (measured: equal to the last
    bit from 150 m, 6e-16 relative in 202 s from the SSP's 2500 m): 1e-12 relative."""
    three, six = still_air[3], still_air[6]
    assert six["touchdown_time_s"] == pytest.approx(three["touchdown_time_s"], rel=1e-12)
    assert six["touchdown_speed_m_s"] == pytest.approx(three["touchdown_speed_m_s"], rel=1e-12)
    assert six["max_tilt_deg"] == 0.0 and six["attitude_diverged"] is False
    assert "max_tilt_deg" not in three   # the translation-only master reports no attitude


def test_six_dof_cosim_in_wind_tilts_like_the_in_process_six_dof():
    """In a steady 8 m/s wind the deployed stage tilts away (the in-process 6-DOF reaches its 15 deg
    limit 1.09 s after the deployment): the co-simulation reaches it at the same time to within one
    coupling step H.  Derivation: the master tests the tilt at the communication points, so it
    stops up to H after the crossing; the Gauss-Seidel coupling's lag (inputs held over the step, a
    first-order error) shifts the crossing by O(H) (measured 0.013 s at H = 0.05 s, 0.003 s at
    0.01 s); rotor.fmu's flapped loads hold the blades rigid while V_c > 0.2 omega R, as the
    in-process spin-up does (all of this 1.1 s).  The co-simulation's stowed fall is translation-only
    (the attitude held upright): the in-process reference with ``StowedPhase("upright")``."""
    from autorotation.simulation.six_dof_descent import simulate_six_dof_descent
    from autorotation.simulation.six_dof_stowed import StowedPhase

    sc = Scenario(h0_m=STILL.h0_m, dof=6, wind=WIND)
    ref = simulate_six_dof_descent(Design(), sc, rtol=1e-5, stowed=StowedPhase("upright")).summary
    cosim = simulate_cosim(Design(), sc, fixed_step=H).summary
    assert ref["attitude_diverged"] and cosim["attitude_diverged"]
    assert cosim["touchdown_time_s"] is None and ref["touchdown_time_s"] is None
    t_ref = ref["attitude_diverged_time_s"]
    assert 0.0 <= cosim["attitude_diverged_time_s"] - t_ref <= H
    # one step past the limit at most: the tilt grows at |q| = 32 deg/s there (in-process)
    assert 15.0 <= cosim["max_tilt_deg"] < 15.0 + abs(ref["attitude_diverged_q_deg_s"]) * H


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("dof", [4, 0])
def test_a_bad_dof_is_fmi_error_naming_it(native, fmi, dof):
    s = native("body", fmi, logging_on=False, dof=dof)
    s.fmu.enterInitializationMode()
    assert s.status_of(s.fmu.exitInitializationMode) == ERROR
    assert s.errors() and f"parameter dof must be 3 or 6, got {dof}" in s.errors()[0], s.messages
    s.set(dof=6)   # fixed, the instance initialises and steps in 6-DOF
    s.fmu.exitInitializationMode()
    s.step(0.1)
    assert not s.get("attitude_free") and math.isfinite(s.get("h"))   # stowed: translation only


def test_the_six_dof_cosim_refuses_what_it_does_not_do():
    """Adaptive steps and the predictor-corrector coupling do not carry the 6-DOF channels yet."""
    sc = Scenario(h0_m=STILL.h0_m, dof=6)
    with pytest.raises(ValueError, match="fixed step"):
        simulate_cosim(Design(), sc)
    with pytest.raises(ValueError, match="Gauss-Seidel"):
        simulate_cosim(Design(), sc, fixed_step=H, coupling="pc")


def test_descent6_ssp_is_up_to_date_and_wires_the_six_dof_body():
    """fmus/descent6.ssp is build_ssp.py --six-dof's output from fmus/ (byte for byte), binds
    body.dof = 6 and carries every 6-DOF channel (CONNECTIONS6), beside an unchanged descent.ssp."""
    import sys
    import zipfile
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "build_tools"))
    import build_ssp

    ssp = root / "fmus" / "descent6.ssp"
    assert ssp.is_file(), "run build_tools/build_ssp.py --six-dof"
    stale = "fmus/descent6.ssp is stale: build_tools/build_ssp.py --six-dof"
    with zipfile.ZipFile(ssp) as z:   # its SSD and FMUs as build_ssp would write them (no re-zip: cheap)
        assert z.read("SystemStructure.ssd") == build_ssp.build_ssd(root / "fmus", six_dof=True), stale
        for c in build_ssp.COMPONENTS:
            assert z.read(f"resources/{c}.fmu") == (root / "fmus" / f"{c}.fmu").read_bytes(), stale
        ssd = z.read("SystemStructure.ssd").decode()
    assert '<ssv:Parameter name="dof">\n                    <ssv:Integer value="6" />' in ssd
    for a, ao, b, bi in build_ssp.CONNECTIONS6:
        assert f'startElement="{a}" startConnector="{ao}" endElement="{b}" endConnector="{bi}"' in ssd
    assert ('body', 'hub_air_up', 'rotor', 'V_c') in build_ssp.CONNECTIONS6
    assert ('body', 'v', 'rotor', 'V_c') in build_ssp.CONNECTIONS   # descent.ssp's wiring kept


def test_rotor_flapped_loads_are_the_in_process_six_dofs(native):
    """rotor.fmu with flapped_loads: thrust, torque and H of the flapped blades (generated from
    flapping.flapped_blade_loads, quasi-steady flap; rigid blades while V_c > 0.2 omega R) are
    SixDofModel.core's step 4 at the same hub-frame air velocity, rates, omega and v_i, to round-off
    (1e-12 relative, 1e-12 N absolute: the generated C's and numpy's operation order), and differ
    from the rigid disk's once the blades flap (the feature is there)."""
    from autorotation.simulation.six_dof import SixDofModel
    from autorotation.simulation.six_dof_descent import SPIN_UP_INFLOW_RATIO

    omega = 90.0
    fmu, disk = (native("rotor", 2, flapped_loads=f, t_deploy=0.0, omega0=omega).init() for f in (True, False))
    m = SixDofModel(Design(), Scenario())
    z = m.r_hub[2]   # core subtracts omega_b x r_hub from the hub's air: add it to the wind
    names = ("thrust", "torque", "H_x", "H_y")
    for V_c, V_h_x, p, q in ((10.0, 3.0, 0.0, 0.0), (12.0, -5.0, 0.05, -0.1), (40.0, 4.0, 0.0, 0.0)):
        for r in (fmu, disk):
            r.set(V_c=V_c, V_h_x=V_h_x, rho=1.0, mu=1.7e-5, weight=215.0, p=p, q=q)
        got = dict(zip(names + ("v_i",), fmu.get(*names, "v_i")))
        s = [0.0, 0.0, 100.0, -V_h_x, 0.0, -V_c, 1.0, 0.0, 0.0, 0.0, p, q, 0.0, omega]
        rigid = V_c > SPIN_UP_INFLOW_RATIO * omega * Design().radius_m
        _, _, ref = m.core(s, got["v_i"], 1.0, 1.7e-5, 9.80665, (q * z, -p * z), (q * z, -p * z),
                           flap="rigid" if rigid else "quasi-steady")
        for k in names:
            assert got[k] == pytest.approx(float(ref[k]), rel=1e-12, abs=1e-12), (k, V_c)
        if not rigid:
            assert abs(got["thrust"] - disk.get("thrust")) > 1e-6 * got["thrust"]
