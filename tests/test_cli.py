"""The command line (issue 12, items 4-7): one-line errors naming the flags as typed (exit 2),
output paths checked before any simulation, scenarios that mean nothing refused or warned about,
surprising physics flagged, help texts, --version, ``python -m autorotation``."""
from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from autorotation import __version__
from autorotation.cli import DESCRIPTION, build_parser, main

ROOT = Path(__file__).resolve().parents[1]


def run(capsys, *argv):
    """(exit code, stdout, stderr lines) of ``autorotation argv``."""
    try:
        code = main(list(argv))
    except SystemExit as e:
        code = e.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err.splitlines()


def one_line_error(code, err, *needles):
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith("autorotation: error:"), err
    for n in needles:
        assert n in err[0], (n, err[0])


# --- item 4: errors name the flags; paths are checked first ------------------------------------
@pytest.mark.parametrize("argv, needle", [
    (["--radius", "-1"], "--radius must be > 0 m, got -1.0"),
    (["--chord", "0"], "--chord must be > 0 m"),
    (["--sections", "0"], "--sections must be an integer in [1, 1000], got 0"),
    (["--sections", "100000"], "--sections must be an integer in [1, 1000], got 100000"),
    (["--nb", "100"], "--nb must be an integer in [1, 64], got 100"),
    (["--chord", "3"], "--chord must be shorter than the blade span"),
    (["--root-cutout", "3"], "--root-cutout must lie in [0, R)"),
    (["--h0", "0"], "--h0 must lie in (0, 200000] m"),
    (["--t-deploy", "-1"], "--t-deploy must be >= 0 s"),
    (["--theta-deg", "40"], "--theta-deg must lie in [-30, 30] deg"),
    (["--flare-height", "20", "--flare-theta-deg", "40"], "--flare-theta-deg must lie in"),
    (["--rtol", "5"], "--rtol must lie in"),
    (["--temperature-offset", "150"], "--temperature-offset must lie in [-100, 100] K, got 150.0"),
    (["--mass-factor", "0"], "--mass-factor must lie in [0.1, 10], got 0.0"),
])
def test_invalid_values_name_the_flag(capsys, argv, needle):
    code, out, err = run(capsys, "descent", *argv)
    one_line_error(code, err, needle)
    assert "radius_m" not in err[0] and "h0_m" not in err[0] and "n_sections" not in err[0]


@pytest.mark.parametrize("flag, path, needle", [
    ("--csv", "/nonexistent/dir/x.csv", "directory /nonexistent/dir does not exist"),
    ("--plot", "/nonexistent/x.png", "directory /nonexistent does not exist"),
    ("--plot", "descent.xyz", "unknown image type '.xyz'"),
])
def test_unwritable_outputs_are_refused_before_the_simulation(capsys, monkeypatch, flag, path,
                                                              needle):
    import autorotation.simulation.descent as descent

    def must_not_run(*a, **k):
        raise AssertionError("simulated before checking the output path")

    monkeypatch.setattr(descent, "simulate_descent", must_not_run)
    code, out, err = run(capsys, "descent", flag, path)
    one_line_error(code, err, f"{flag} {path}", needle)


def test_cosim_checks_its_output_paths_and_fixed_step_too(capsys):
    code, out, err = run(capsys, "cosim", "--csv", "/nonexistent/dir/x.csv")
    one_line_error(code, err, "--csv /nonexistent/dir/x.csv")
    code, out, err = run(capsys, "cosim", "--fixed-step", "0")
    one_line_error(code, err, "--fixed-step must be > 0 s")
    code, out, err = run(capsys, "cosim", "--fixed-step", "20")
    one_line_error(code, err, "--fixed-step must lie in [1e-4, 10] s")


# --- item 5: scenarios that mean nothing ---------------------------------------------------------
def test_flare_pitch_without_flare_height_is_refused(capsys):
    code, out, err = run(capsys, "descent", "--flare-theta-deg", "90")
    one_line_error(code, err, "--flare-theta-deg 90 has no effect without --flare-height")


def test_release_too_low_for_the_rotor_to_deploy_is_refused(capsys):
    code, out, err = run(capsys, "descent", "--h0", "1")
    one_line_error(code, err, "--h0 1", "before the rotor deploys", "--t-deploy 3.09")


def test_deployment_below_the_flare_height_is_warned_about(capsys):
    code, out, err = run(capsys, "descent", "--h0", "50", "--flare-height", "20", "--json")
    assert code == 0
    s = json.loads(out)
    assert s["deploy_height_m"] < 20.0
    warnings = [ln for ln in err if ln.startswith("autorotation: warning:")]
    assert any("below --flare-height 20 m" in w for w in warnings)
    assert any("did not slow the descent" in w for w in warnings)


def test_the_paper_scenario_prints_no_warning(capsys):
    code, out, err = run(capsys, "descent", "--json")
    assert code == 0 and err == []
    s = json.loads(out)
    assert s["stalled_descent"] is False and s["rotor_reversed"] is False


# --- item 6: surprising physics said where it happens -------------------------------------------
def test_dispersion_flags_reach_the_descent_and_the_cosimulation(capsys):
    """--temperature-offset / --mass-factor set the Scenario of both commands: the heavier stage on
    a cold day lands at another time, heavier, and the FMU co-simulation follows the descent (a cold
    day: +15 K with +5 % mass lies next to the stall boundary, where the master's coupling error
    alone moves the stall exit by ~2 %)."""
    _, out, _ = run(capsys, "descent", "--json")
    nominal = json.loads(out)
    _, out, _ = run(capsys, "descent", "--mass-factor", "1.05", "--temperature-offset", "-15", "--json")
    hot = json.loads(out)
    assert hot["total_mass_kg"] == pytest.approx(1.05 * nominal["total_mass_kg"], rel=1e-12)
    assert hot["touchdown_time_s"] != pytest.approx(nominal["touchdown_time_s"], rel=1e-3)
    code, out, _ = run(capsys, "cosim", "--mass-factor", "1.05", "--temperature-offset", "-15", "--json")
    assert code == 0
    cos = json.loads(out)
    assert cos["touchdown_speed_m_s"] == pytest.approx(hot["touchdown_speed_m_s"], rel=0.005)


def test_stalled_descent_is_flagged(capsys):
    # docs/cli.md's example: the ISA density tips the design over the stall boundary
    code, out, err = run(capsys, "descent", "--inflow", "momentum", "--atmosphere", "isa",
                         "--json")
    assert code == 0
    s = json.loads(out)
    assert s["stalled_descent"] is True and s["touchdown_speed_m_s"] > 15.0
    assert any(ln.startswith("autorotation: warning: stalled_descent") for ln in err)


def test_transient_touchdown_is_warned_about(capsys):
    """Issue 18: this design leaves the stall ~7 s before the ground from 3000 m and lands in the
    transition (6.77 m/s, omega 26.8 rad/s); from 6000 m it lands in equilibrium (7.27 m/s)."""
    ga = ("--nb", "4", "--radius", "2.926155891965321", "--chord", "0.14925864915408146",
          "--theta-deg", "-2.7916217527957907")
    code, out, err = run(capsys, "descent", *ga, "--json")
    s = json.loads(out)
    assert code == 0 and s["terminal_equilibrium"] is False and s["time_since_stall_exit_s"] < 10
    assert any(ln.startswith("autorotation: warning: transient_touchdown") for ln in err), err
    code, out, err = run(capsys, "descent", *ga, "--h0", "6000", "--json")
    assert json.loads(out)["terminal_equilibrium"] is True
    assert not any("transient_touchdown" in ln for ln in err)


def test_positive_pitch_reversed_rotor_is_flagged(capsys):
    code, out, err = run(capsys, "descent", "--theta-deg", "3", "--json")
    assert code == 0
    s = json.loads(out)
    assert s["rotor_reversed"] is True and s["omega_touchdown_rad_s"] < 0
    assert any("rotor_reversed" in ln for ln in err)
    assert not any("warning: stalled_descent" in ln for ln in err)  # the reversal explains it


def test_flare_run_says_cdr_final_is_the_pre_flare_value(capsys):
    code, out, err = run(capsys, "descent", "--flare-height", "20")
    assert code == 0
    assert any(ln.startswith("autorotation: note: cdr_final is the value before the flare")
               for ln in err)
    assert "cdr_final" in out


# --- item 7: help, version, usage ----------------------------------------------------------------
def test_help_lines_show_defaults_and_describe_every_option():
    parser = build_parser()
    subs = parser._subcommands
    for cmd in ("descent", "cosim"):
        acts = {a.dest: a for a in subs[cmd]._actions}
        for dest in ("nb", "radius", "chord", "theta_deg", "h0", "t_deploy", "rtol", "inflow",
                     "atmosphere"):
            assert "default" in (acts[dest].help or ""), (cmd, dest)
        for a in subs[cmd]._actions:
            assert a.help, (cmd, a.dest)
    acts = {a.dest: a for a in subs["optimal-flare"]._actions}
    for dest in ("atmosphere", "theta_min_deg", "theta_max_deg"):
        assert acts[dest].help and "default" in acts[dest].help, dest
    assert "``" not in DESCRIPTION and "``" not in parser.format_help()
    cosim_help = subs["cosim"].format_help()
    assert "master" in cosim_help and "Gauss-Seidel" in cosim_help and "--plot" in cosim_help


def test_version_and_unknown_flag_usage(capsys):
    code, out, err = run(capsys, "--version")
    assert code == 0 and out.strip() == f"autorotation {__version__}"
    code, out, err = run(capsys, "descent", "--no-such-flag")
    assert code == 2
    assert err[0].startswith("usage: autorotation descent")
    assert err[-1] == "autorotation descent: error: unrecognized arguments: --no-such-flag"


def _modules_loaded_by(calls, watched):
    """The modules of ``watched`` (a Python expression over a module name ``m``) imported by a fresh
    interpreter that runs ``main(argv)`` for each argv of ``calls``."""
    code = ("import sys, contextlib, io\n"
            "from autorotation.cli import main\n"
            f"for argv in {calls!r}:\n"
            "    with contextlib.redirect_stdout(io.StringIO()):\n"
            "        try:\n"
            "            main(argv)\n"
            "        except SystemExit:\n"
            "            pass\n"
            f"print(sorted(m for m in sys.modules if {watched}))\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip()


def test_version_and_help_import_no_numerics():
    """--version and --help build no sub-command's options, so they import none of numpy, scipy,
    casadi, fmpy or matplotlib (the start-up time is build_tools/benchmark_cli.py's)."""
    assert _modules_loaded_by([["--version"], ["--help"]],
                              "m in ('numpy', 'scipy', 'casadi', 'fmpy', 'matplotlib')") == "[]"


def test_descent_imports_neither_casadi_nor_the_studies():
    assert _modules_loaded_by([["descent", "--h0", "200", "--json"]],
                              "m in ('casadi', 'matplotlib') or m.startswith(('autorotation.studies', "
                              "'autorotation.control'))") == "[]"


def test_headings_and_help_say_what_runs(capsys):
    """item 7: the summary's heading names the integrator that ran, the help does not promise
    solve_ivp, the optimal flare's --flare-height default is its 20 m, --csv names its columns."""
    code, out, err = run(capsys, "descent", "--h0", "200")
    assert code == 0 and out.splitlines()[0] in (
        "descent (compiled C kernel, Dormand-Prince 5(4) / ROS34PW2)", "descent (numpy model, scipy LSODA)")
    subs = build_parser()._subcommands
    assert "solve_ivp" not in subs["descent"].format_help()
    acts = {a.dest: a for a in subs["optimal-flare"]._actions}
    assert "default 20" in acts["flare_height"].help and "no flare" not in acts["flare_height"].help
    acts = {a.dest: a for a in subs["descent"]._actions}
    assert "README" not in acts["csv"].help and "20 columns" in acts["csv"].help


def test_python_dash_m_autorotation():
    proc = subprocess.run([sys.executable, "-m", "autorotation", "--version"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == f"autorotation {__version__}"


def test_cosim_plot_writes_the_figure(capsys, tmp_path):
    png = tmp_path / "c.png"
    code, out, err = run(capsys, "cosim", "--rtol", "1e-2", "--plot", str(png))
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_mass_model_flag_gives_the_margins_in_descent_and_cosim(capsys):
    import json

    design = ("--nb", "5", "--radius", "2.5", "--chord", "0.2", "--theta-deg", "-3.2", "--h0", "500")
    code, out, err = run(capsys, "descent", "--mass-model", "structural", "--blade-section", "skin_core", *design,
                         "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["mass_model"] == "structural" and s["total_mass_kg"] < 54.97  # glass/foam blades are lighter
    assert {"margin_cf", "margin_flap", "structurally_feasible", "blade_mass_kg", "structure_checks"} <= set(s)
    # issue 29: every check in the summary; issue 18's skin_core section (1 mm UD skin on foam) wrinkles
    checks = {k["name"]: k for k in s["structure_checks"]}
    assert checks["face_wrinkling"]["margin"] < 0 and checks["face_wrinkling"]["load_case"] == "deployment"
    assert not s["structurally_feasible"] and any("structurally infeasible" in e and "face_wrinkling" in e
                                                  for e in err), err
    assert checks["root_tension"]["passes"] and checks["root_tension"]["load_case"] == "autorotation"
    # the co-simulation passes the model to rotor.fmu (mass_model, structure_*): the same mass
    code, out2, err = run(capsys, "cosim", "--mass-model", "structural", "--blade-section", "skin_core", *design,
                          "--json")
    assert code == 0, err
    c = json.loads(out2)
    assert c["total_mass_kg"] == pytest.approx(s["total_mass_kg"], rel=1e-13)
    assert c["touchdown_speed_m_s"] == pytest.approx(s["touchdown_speed_m_s"], rel=1e-3)
    assert c["margin_flap"] == pytest.approx(s["margin_flap"], abs=0.05)  # peak sampled on another grid


def test_the_default_d_spar_section_passes_its_checks_and_the_section_flag_needs_the_structural_model(capsys):
    """issue 29: the structural model's default section is the D-spar; at the structural GA optimum
    (docs/results/blade_structure.json) every check passes, each with its load case; --blade-section
    without --mass-model structural is refused (exit 2, one line naming it)."""
    import json

    design = ("--nb", "5", "--radius", "2.9853", "--chord", "0.2191", "--theta-deg", "-2.8320", "--h0", "3000")
    code, out, err = run(capsys, "descent", "--mass-model", "structural", *design, "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["blade_section"] == "d_spar" and s["structurally_feasible"] is True
    assert {k["name"] for k in s["structure_checks"]} >= {"face_wrinkling", "skin_wrinkling", "web_shear",
                                                           "chordwise_cg", "tip_deflection", "flap_frequency",
                                                           "torsion_frequency"}
    assert all(k["margin"] is None or k["margin"] >= 0 for k in s["structure_checks"])
    assert all(k["load_case"] in ("deployment", "autorotation", "section") for k in s["structure_checks"])
    assert not any("structurally infeasible" in e for e in err)
    code, out, err = run(capsys, "descent", "--blade-section", "skin_core", "--h0", "300")
    assert code == 2 and len(err) == 1 and "--blade-section skin_core" in err[0], err


def test_csv_ends_at_the_located_touchdown(capsys, tmp_path):
    """item 6: the CSV's last row is the touchdown itself: its time is the summary's located
    touchdown time and h = 0 there, one row only."""
    import numpy as np

    path = tmp_path / "d.csv"
    code, out, err = run(capsys, "descent", "--h0", "300", "--flare-height", "20", "--json",
                         "--csv", str(path))
    assert code == 0
    s = json.loads(out)
    data = np.genfromtxt(path, delimiter=",", names=True)
    assert data["t"][-1] == pytest.approx(s["touchdown_time_s"], abs=1e-6)
    assert data["h"][-1] == 0.0 and data["h"][-2] > 0.0 and data["t"][-2] < data["t"][-1]


def test_blade_tip_loss_in_a_wind(capsys):
    """--blade-tip-loss with --wind runs the oblique rotor with the tip loss (it was refused before):
    the stage lands downwind, and not where it lands without the tip loss; a bad B still names the flag."""
    base = ["descent", "--h0", "800", "--wind", "8@270", "--json"]
    code, out, _ = run(capsys, *base, "--blade-tip-loss", "wheatley")
    assert code == 0
    tip = json.loads(out)
    code, out, _ = run(capsys, *base)
    none = json.loads(out)
    assert tip["landing_x_m"] > 0 and abs(tip["landing_y_m"]) < 1e-6 * tip["landing_x_m"]
    assert abs(tip["omega_touchdown_rad_s"] - none["omega_touchdown_rad_s"]) > 0.01 * none["omega_touchdown_rad_s"]
    one_line_error(*run(capsys, *base, "--blade-tip-loss", "0.3")[::2], "--blade-tip-loss", "0.3")


# --- issue 30, item 4: no silent wrong answer, no traceback ---------------------------------------
WIND_FILES = {  # name -> content of a wind profile that must be refused, and what the error names
    "empty.csv": ("", "is empty"),
    "header_only.csv": ("height,wind_u,wind_v\n", "has a header but no rows"),
    "below_ground.csv": ("height,wind_u,wind_v\n-100,1,0\n0,2,0\n500,5,0\n", "line 2: height -100 m is below the ground"),
    "ragged.csv": ("height,wind_u,wind_v\n0,1,0\n10,1\n", "line 3: expected three numbers"),
    "bad_direction.csv": ("height,wind_speed,wind_direction\n0,3,270\n100,3,400\n", "line 3: speeds must be >= 0"),
}


@pytest.mark.parametrize("argv, typed, needle", [
    (["descent", "--wind", "8@"], "--wind 8@", "the direction after '@' is empty"),
    (["cosim", "--wind", "8@"], "--wind 8@", "the direction after '@' is empty"),
    (["descent", "--radius", "1e10"], "got 1e10", "--radius must be <= 10 m"),
    (["descent", "--radius", "1e200"], "got 1e200", "the thesis mass model"),
    (["cosim", "--radius", "1e300"], "got 1e300", "--radius must be <= 10 m"),
    (["optimal-flare", "--radius=1e10"], "got 1e10", "--radius must be <= 10 m"),
    (["descent", "--chord", "1.5", "--radius", "5"], "got 1.5", "the section polar's tables end at Re = 2e7"),
    (["descent", "--vx0", "-inf"], "--vx0 -inf", "the horizontal start velocity must be finite"),  # once argparse's
    (["descent", "--vy0", "-1e3"], "--vy0 -1e3", "must be <= 500 m/s"),   # "expected one argument" and its usage
    (["optimal-flare", "--h0", "25"], "--h0 25 m", "before the rotor deploys, so the flare never starts: --h0 "
                                                    "must exceed ~66.8 m (--flare-height 20 m"),
    (["cosim", "--nb", "64", "--chord", "0.1", "--radius", "1.9"], "--nb 64, --chord 0.1, --radius 1.9",
     "the solidity N_b c / (pi R) must be <= 1"),
    (["descent", "--tip-loss"], "'paper'", "'momentum', 'johnson', 'castles_gray-calibrated'"),
    (["cosim", "--tip-loss"], "'paper'", "--tip-loss needs a thrust-consistent --inflow"),
    (["optimal-flare", "--tip-loss"], "'paper'", "'castles_gray-calibrated'"),
    (["descent", "--flare-height", "20", "--flare-theta-deg", "nan"], "got nan", "--flare-theta-deg must be finite"),
    (["descent", "--csv", ""], "--csv ''", "an empty file name"),
    pytest.param(["descent", "--csv", "/dev/full"], "--csv /dev/full", "No space left on device",
                 marks=pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")),
    (["descent", "--wind", "200", "--wind-exponent", "1"], "--wind 200 --wind-exponent 1",
     "6e+04 m/s at --h0 3000 m, above the 200 m/s"),  # once a silent 20 000 km drift
    (["cosim", "--wind", "20", "--wind-exponent", "0.5"], "--wind 20 --wind-exponent 0.5", "346.4 m/s"),
    (["cosim", "--fmu-dir", "/nonexistent/fmus"], "--fmu-dir '/nonexistent/fmus'", "not a directory"),
    (["cosim", "--fmu-dir", str(ROOT / "docs")], f"--fmu-dir {ROOT / 'docs'}", "no atmosphere.fmu, rotor.fmu"),
])
def test_bad_input_is_one_line_naming_what_was_typed(capsys, argv, typed, needle):
    code, out, err = run(capsys, *argv)
    one_line_error(code, err, typed, needle)
    assert "Traceback" not in err[0] and not out


@pytest.mark.parametrize("name", sorted(WIND_FILES))
def test_bad_wind_profile_files_are_one_line(capsys, tmp_path, name):
    content, needle = WIND_FILES[name]
    path = tmp_path / name
    path.write_text(content)
    with warnings.catch_warnings(record=True) as caught:  # no numpy UserWarning either
        warnings.simplefilter("always")
        code, out, err = run(capsys, "descent", "--wind-profile", str(path))
    assert not caught, [str(w.message) for w in caught]
    one_line_error(code, err, f"wind profile {str(path)!r}", needle)
    assert "shape" not in err[0] and "Traceback" not in err[0]


def test_design_envelope_keeps_the_paper_designs_and_the_kernel_bound():
    """The envelope refuses what the model cannot honestly compute, not the designs the docs and
    studies use (the paper's, the GA optima, 64 of the paper's blades)."""
    from autorotation.physics.rotor import MAX_BLADES, check_design_envelope

    for nb, R, c in [(4, 1.9213, 0.0926), (5, 2.596736815312696, 0.14975276937020623),
                     (7, 2.967082225124261, 0.18999782688977937), (MAX_BLADES, 1.9213, 0.0926), (1, 10.0, 1.0)]:
        check_design_envelope(nb, R, c)


def test_the_shipped_example_sounding_is_read_by_the_cli(capsys):
    """docs/examples/sounding.csv (illustrative, docs/wind.md): the CLI reads it, comment lines and
    all, and the stage drifts downwind (the wind blows from 250-285 deg: towards the east)."""
    path = ROOT / "docs" / "examples" / "sounding.csv"
    assert "ILLUSTRATIVE" in path.read_text().splitlines()[0]
    code, out, err = run(capsys, "descent", "--wind-profile", str(path), "--json", "--h0", "500")
    assert code == 0, err
    s = json.loads(out)
    assert s["landing_x_m"] > 100 and s["drift_m"] > 100
    assert str(path.relative_to(ROOT)) in (ROOT / "docs" / "wind.md").read_text()


def test_tip_loss_help_and_error_list_every_thrust_consistent_model(capsys):
    from autorotation.physics.inflow import THRUST_CONSISTENT_MODELS

    help_ = " ".join(build_parser("descent")._subcommands["descent"].format_help().split())
    code, out, err = run(capsys, "descent", "--tip-loss")
    one_line_error(code, err, "--tip-loss")
    for model in THRUST_CONSISTENT_MODELS:
        assert repr(model) in err[0] and model in help_, model
