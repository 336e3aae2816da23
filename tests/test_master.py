"""The co-simulation master (autorotation.fmi.master) over fmus/{atmosphere,rotor,body}.fmu.
(fmus/descent.fmu, once this master inside a pythonfmu FMU, is native C since issue 30:
tests/test_descent_fmu.py.)

Accuracy is checked against the fast path at tight tolerance (simulate_descent, rtol 1e-8); the
mechanics (rollback, rejection, errors) at the default or a coarse tolerance.  The FMUs run in this
process; ``autorotation`` is imported first (the working-tree core).
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import autorotation  # noqa: F401  (before any FMU)
from autorotation.cli import main as cli_main
from autorotation.simulation.descent import Design, Scenario, simulate_descent
from autorotation.fmi.master import (DEFAULT_RTOL, TABLE_COLUMNS, CoSimulation, CosimError,
                                 StepControl, default_fmu_dir, simulate_cosim)

FMUS = Path(__file__).resolve().parents[1] / "fmus"
NEEDED = [FMUS / f"{c}.fmu" for c in ("atmosphere", "rotor", "body")]
pytestmark = pytest.mark.skipif(not all(p.is_file() for p in NEEDED),
                                reason="component FMUs not built (build_tools/build_fmus.py)")

GA = Design()
NO_FLARE = Scenario()
FLARE = Scenario(flare_height_m=20.0, flare_theta_rad=0.0)
SCENARIOS = {"no_flare": NO_FLARE, "flare": FLARE}


@pytest.fixture(scope="module")
def reference():
    return {k: simulate_descent(GA, sc, rtol=1e-8).summary for k, sc in SCENARIOS.items()}


@pytest.fixture(scope="module")
def adaptive():
    return {k: simulate_cosim(GA, sc) for k, sc in SCENARIOS.items()}


def rel(a, b):
    return abs(a / b - 1.0)


# --- acceptance -------------------------------------------------------------------------------
@pytest.mark.parametrize("case", list(SCENARIOS))
def test_default_tolerance_matches_the_fast_path_within_half_a_percent(adaptive, reference, case):
    s, ref = adaptive[case].summary, reference[case]
    assert s["landed"]
    assert rel(s["touchdown_speed_m_s"], ref["touchdown_speed_m_s"]) < 0.005
    assert rel(s["touchdown_time_s"], ref["touchdown_time_s"]) < 0.005
    # and the rest of the summary is the fast path's too
    for k in ("deploy_height_m", "deploy_speed_m_s", "omega_touchdown_rad_s", "total_mass_kg"):
        assert rel(s[k], ref[k]) < 0.005, k


def test_off_standard_day_and_mass_factor_pass_through_the_fmus():
    """Scenario.temperature_offset_K / mass_factor reach atmosphere.fmu (temperature_offset) and
    body.fmu (mass_factor): the co-simulation follows simulate_descent, which they move by far more
    than the master's tolerance."""
    sc = Scenario(atmosphere="isa", temperature_offset_K=15.0, mass_factor=1.05)
    s = simulate_cosim(GA, sc).summary
    ref = simulate_descent(GA, sc, rtol=1e-8).summary
    nominal = simulate_descent(GA, Scenario(atmosphere="isa"), rtol=1e-8).summary
    for k in ("touchdown_speed_m_s", "touchdown_time_s", "total_mass_kg"):
        assert rel(s[k], ref[k]) < 0.005, k
    assert rel(ref["touchdown_time_s"], nominal["touchdown_time_s"]) > 0.02
    assert s["total_mass_kg"] == pytest.approx(1.05 * nominal["total_mass_kg"], rel=1e-12)


@pytest.mark.parametrize("case", list(SCENARIOS))
def test_far_fewer_communication_steps_than_fixed_001(adaptive, case):
    # (wall time is measured by build_tools/benchmark_cosim.py, not asserted here)
    s = adaptive[case].summary
    n_fixed = math.ceil(s["touchdown_time_s"] / 0.01)
    assert 10 * s["n_steps_accepted"] <= n_fixed
    assert 10 * (s["n_fmu_steps"] / 3) <= n_fixed  # even counting every trial step


def test_result_table_has_the_fast_path_columns(adaptive):
    fast = simulate_descent(GA, NO_FLARE, rtol=1e-4)
    res = adaptive["no_flare"]
    assert list(res.table) == list(fast.table) == list(TABLE_COLUMNS)
    t = res.table["t"]
    assert np.all(np.diff(t) > 0)
    assert all(len(a) == len(t) for a in res.table.values())
    assert all(np.all(np.isfinite(a)) for a in res.table.values())
    assert set(fast.summary) - {"n_rhs_evaluations", "inertia_kg_m2", "integrator"} <= set(res.summary)


# --- events -----------------------------------------------------------------------------------
def test_deployment_is_hit_exactly(adaptive):
    tb = adaptive["no_flare"].table
    i = int(np.argmax(tb["deployed"] > 0))
    assert tb["t"][i] == pytest.approx(3.09, abs=1e-12)
    assert np.all(tb["omega"][: i + 1] == 0.0)


def test_flare_start_located_within_1_cm_and_theta_switched_after(adaptive):
    res = adaptive["flare"]
    tb, s = res.table, res.summary
    i = int(np.flatnonzero(tb["t"] == s["flare_start_time_s"])[0])
    assert abs(tb["h"][i] - 20.0) <= 0.01
    assert np.all(tb["theta"][: i + 1] == pytest.approx(GA.theta_rad))
    assert np.all(tb["theta"][i + 1:] == 0.0)
    assert np.all(tb["h"][:i] > 20.0)


@pytest.mark.parametrize("case", list(SCENARIOS))
def test_touchdown_located_within_1_mm(adaptive, case):
    tb, s = adaptive[case].table, adaptive[case].summary
    assert abs(tb["h"][-1]) <= 1e-3
    assert np.all(tb["h"][:-1] > 0)
    assert tb["t"][-1] == s["touchdown_time_s"]
    assert tb["v"][-1] == s["touchdown_speed_m_s"]


# --- fixed vs adaptive ------------------------------------------------------------------------
def test_fixed_step_mode_agrees_with_adaptive_with_more_steps(adaptive, reference):
    fixed = simulate_cosim(GA, NO_FLARE, fixed_step=0.1)
    f, a = fixed.summary, adaptive["no_flare"].summary
    assert f["n_steps_rejected"] == 0 and f["mode"] == "fixed"
    assert f["n_steps_accepted"] == f["n_fmu_steps"] > 2 * a["n_steps_accepted"]
    assert rel(f["touchdown_speed_m_s"], a["touchdown_speed_m_s"]) < 1e-3
    assert rel(f["touchdown_time_s"], reference["no_flare"]["touchdown_time_s"]) < 5e-3
    t = fixed.table["t"]
    assert 3.09 in t  # the deployment step is cut onto t_deploy
    assert np.allclose(np.diff(t[1:-1])[t[1:-2] >= 3.09], 0.1)
    assert fixed.table["h"][-1] == 0.0  # touchdown interpolated


def test_tighter_tolerance_is_more_accurate(reference):
    ref = reference["no_flare"]["touchdown_time_s"]
    errs = [rel(simulate_cosim(GA, NO_FLARE, rtol=r).summary["touchdown_time_s"], ref)
            for r in (1e-2, 1e-4)]
    assert errs[1] < errs[0]


def test_predictor_corrector_coupling_is_second_order_and_accurate(reference):
    ref = reference["no_flare"]["touchdown_time_s"]
    e = {(c, H): rel(simulate_cosim(GA, NO_FLARE, fixed_step=H, coupling=c).summary
                     ["touchdown_time_s"], ref) for c in ("gs", "pc") for H in (0.2, 0.1)}
    assert 1.7 < e[("gs", 0.2)] / e[("gs", 0.1)] < 2.3  # first order
    assert e[("pc", 0.2)] < e[("gs", 0.2)] / 5 and e[("pc", 0.1)] < e[("gs", 0.1)] / 10
    a = simulate_cosim(GA, FLARE, coupling="pc").summary
    ref_f = reference["flare"]
    assert rel(a["touchdown_speed_m_s"], ref_f["touchdown_speed_m_s"]) < 0.005
    assert rel(a["touchdown_time_s"], ref_f["touchdown_time_s"]) < 0.005
    with pytest.raises(ValueError, match="coupling"):
        CoSimulation(GA, NO_FLARE, coupling="jacobi")


# --- rejection and rollback -------------------------------------------------------------------
def test_huge_first_step_is_rejected_and_rolled_back(adaptive):
    res = simulate_cosim(GA, NO_FLARE, control=StepControl(rtol=DEFAULT_RTOL, h_init=4.0))
    s, a = res.summary, adaptive["no_flare"].summary
    assert s["n_steps_rejected"] >= 1
    # the rejected trials left no trace: the free fall and the landing agree with the default run
    # to the tolerance (other step sequence); bit-for-bit replay: test_fmu_state_rollback_...
    assert s["deploy_speed_m_s"] == pytest.approx(a["deploy_speed_m_s"], rel=1e-4)
    assert s["deploy_height_m"] == pytest.approx(a["deploy_height_m"], rel=1e-6)
    assert rel(s["touchdown_speed_m_s"], a["touchdown_speed_m_s"]) < 1e-3
    assert np.all(np.diff(res.table["t"]) > 0)


def test_tiny_tolerance_rejects_steps():
    """At rtol 1e-8 the first 1 s step and the steps onto the deployment (t = 3.09 s) are rejected:
    6 rejections by t = 3.1 s, none more to t = 8 s, which the run went to once at ~100x the cost
    (the spin-up in steps this tolerance keeps tiny)."""
    m = CoSimulation(GA, NO_FLARE)
    try:
        m.setup(internal_step=4.0)
        m.configure(StepControl(rtol=1e-8, h_init=1.0))
        m.advance_to(3.2)
        assert m.n_rejected >= 3 and m.t == 3.2
    finally:
        m.close()


def test_fmu_state_rollback_replays_bit_for_bit():
    with CoSimulation(GA, FLARE) as m:
        m.setup(internal_step=4.0)
        m.configure()
        m.advance_to(60.0)
        snap = m._snapshot()
        m._coupled_step(m.t, 0.7)
        first = dict(m.cache)
        m._coupled_step(m.t + 0.7, 0.7)
        m._restore(snap)
        assert m.cache["h"] == snap.cache["h"]
        m._coupled_step(m.t, 0.7)
        assert m.cache == first
        m._free(snap)


# --- errors -----------------------------------------------------------------------------------
def test_nan_input_mid_run_is_reported_with_fmu_name_time_and_log():
    def inject(component, t, inputs):
        if component == "rotor" and t >= 50.0:
            inputs["V_c"] = float("nan")

    with pytest.raises(CosimError) as ei:
        simulate_cosim(GA, NO_FLARE, input_hook=inject)
    e = ei.value
    assert e.fmu == "rotor" and e.function == "fmi2DoStep" and e.status == 2  # discard
    assert 50.0 <= e.time < 55.0
    assert "V_c" in e.log
    msg = str(e)
    assert msg.startswith("rotor.fmu returned fmi2Discard from fmi2DoStep at t = 5")
    assert "V_c" in msg


def test_out_of_range_height_reported_by_the_atmosphere_in_fixed_mode():
    def inject(component, t, inputs):
        if component == "atmosphere" and t >= 100.0:
            inputs["h"] = -500.0

    with pytest.raises(CosimError, match=r"atmosphere\.fmu returned fmi2Discard .* t = 100") as ei:
        simulate_cosim(GA, NO_FLARE, fixed_step=0.5, input_hook=inject)
    assert "-500" in ei.value.log and "h" in ei.value.log


def test_missing_fmu_directory_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="atmosphere.fmu not found"):
        simulate_cosim(GA, NO_FLARE, fmu_dir=tmp_path)


def test_invalid_settings_are_value_errors():
    with pytest.raises(ValueError, match="rtol"):
        simulate_cosim(GA, NO_FLARE, rtol=2.0)
    with pytest.raises(ValueError, match="fixed step"):
        simulate_cosim(GA, NO_FLARE, fixed_step=0.0)


def test_default_fmu_dir_is_the_repository_fmus():
    assert default_fmu_dir().resolve() == FMUS.resolve()


# --- command line -----------------------------------------------------------------------------
def test_cli_cosim_json_and_csv(tmp_path, capsys):
    csv = tmp_path / "c.csv"
    assert cli_main(["cosim", "--rtol", "1e-2", "--json", "--csv", str(csv)]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["landed"] and s["n_steps_accepted"] > 0 and s["touchdown_speed_m_s"] > 0
    head = csv.read_text().splitlines()[0].split(",")
    assert head == list(TABLE_COLUMNS)


def test_cli_cosim_bad_tolerance_exits_2(capsys):
    with pytest.raises(SystemExit) as ei:
        cli_main(["cosim", "--rtol", "5"])
    assert ei.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("autorotation: error:") and "rtol" in err and len(err.splitlines()) == 1


# --- divergence of fixed steps (issue 12, item 2) ----------------------------------------------
@pytest.mark.parametrize("H, scenario", [(1.0, NO_FLARE), (0.3, NO_FLARE), (0.2, FLARE),
                                         (0.09, FLARE)])
def test_diverging_fixed_step_stops_with_a_clear_error(H, scenario):
    from autorotation.fmi.master import CosimDivergedError

    with _no_warnings():
        with pytest.raises(CosimDivergedError) as ei:
            simulate_cosim(GA, scenario, fixed_step=H)
    e = ei.value
    assert e.step == H and 3.09 < e.time < 230.0
    msg = str(e)
    assert msg.startswith(f"co-simulation diverged at t = ") and "stability limit" in msg
    assert ("energy" in msg) or ("oscillates" in msg)


@pytest.mark.parametrize("H, scenario", [(0.25, NO_FLARE), (0.07, FLARE)])
def test_fixed_steps_inside_the_stability_limit_still_run_and_agree(H, scenario, reference):
    s = simulate_cosim(GA, scenario, fixed_step=H).summary
    ref = reference["flare" if scenario is FLARE else "no_flare"]
    assert rel(s["touchdown_speed_m_s"], ref["touchdown_speed_m_s"]) < 1e-3


def _no_warnings():
    import warnings

    class _Ctx:
        def __enter__(self):
            self.cm = warnings.catch_warnings()
            self.cm.__enter__()
            warnings.simplefilter("error")  # a stray numpy RuntimeWarning fails the test
            return self

        def __exit__(self, *exc):
            return self.cm.__exit__(*exc)

    return _Ctx()


def test_divergence_monitor_on_synthetic_steps():
    from autorotation.fmi.step_control import CosimDivergedError, DivergenceMonitor

    m = DivergenceMonitor(mass_kg=36.6, inertia_kg_m2=10.0)
    # a steady descent at 8.5 m/s loses m g v H per step: accepted
    m.check((100.0, 8.5, 79.0), (99.15, 8.5, 79.0), 9.8, 1.0, 0.1)
    # a decaying period-2 oscillation (a stable coupling): accepted
    v = 8.0
    for k in range(20):
        v_new = 8.0 + (-0.5) ** (k + 1)
        m.check((100.0 - k, v, 79.0), (99.0 - k, v_new, 79.0), 9.8, 1.0 + k, 0.1)
        v = v_new
    # energy from nowhere: refused
    with pytest.raises(CosimDivergedError, match="energy .* grew"):
        m.check((100.0, 5.0, 79.0), (99.9, 8.0, 79.0), 9.8, 2.0, 0.1)
    # an undamped alternation with the energy going down: refused after 6 alternations
    m = DivergenceMonitor(mass_kg=36.6, inertia_kg_m2=10.0)
    with pytest.raises(CosimDivergedError, match="oscillates"):
        for k in range(20):
            v0, v1 = (5.6, 7.2) if k % 2 else (7.2, 5.6)
            m.check((100.0 - k, v0, 80.0 - 0.1 * k), (99.0 - k, v1, 79.9 - 0.1 * k), 9.8, k, 0.1)
    assert k == 6
    with pytest.raises(CosimDivergedError, match="nan"):
        DivergenceMonitor(36.6, 10.0).check((1.0, 1.0, 1.0), (1.0, math.nan, 1.0), 9.8, 1.0, 0.1)


def test_cli_cosim_diverging_fixed_step_exits_1_with_one_line(capsys):
    with _no_warnings():
        assert cli_main(["cosim", "--fixed-step", "1"]) == 1
    cap = capsys.readouterr()
    assert cap.out == ""
    err = cap.err.splitlines()
    assert len(err) == 1 and err[0].startswith("autorotation: error: co-simulation diverged")
    assert "--fixed-step 1 s" in err[0] and "Traceback" not in cap.err
