"""Tests of the NACA 0012 and NACA 0015 polar databases (autorotation.physics.polars,
build_tools/build_polars.py)."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from autorotation.physics.polars import Polar, default_polar

ROOT = Path(__file__).resolve().parents[1]
NPZ = ROOT / "components" / "autorotation" / "physics" / "data" / "naca0012_polar.npz"
RNG = np.random.default_rng(1234)


def _build_module():
    spec = importlib.util.spec_from_file_location("build_polars", ROOT / "build_tools" / "build_polars.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def polar():
    return default_polar()


@pytest.fixture(scope="module")
def build():
    return _build_module()


def test_grid_shape_and_regular(polar):
    assert polar.alpha_deg[0] == -180.0 and polar.alpha_deg[-1] == 180.0
    assert np.allclose(np.diff(polar.alpha_deg), 0.5)
    assert polar.log10_re[0] == 3.0 and polar.log10_re[-1] == pytest.approx(np.log10(2e7), abs=1e-12)
    assert np.diff(polar.log10_re).max() <= 0.1 + 1e-12
    assert np.allclose(np.diff(polar.log10_re), polar.log10_re[1] - polar.log10_re[0], rtol=1e-9)
    assert polar.cl.shape == polar.cd.shape == (polar.alpha_deg.size, polar.log10_re.size)
    assert default_polar() is polar


def test_symmetry_on_grid(polar):
    assert np.array_equal(polar.alpha_deg, -polar.alpha_deg[::-1])
    np.testing.assert_allclose(polar.cl[::-1], -polar.cl, rtol=0, atol=1e-9)
    np.testing.assert_allclose(polar.cd[::-1], polar.cd, rtol=0, atol=1e-9)


def test_symmetry_through_coefficients(polar):
    alpha_rad = RNG.uniform(-np.pi, np.pi, 5000)
    re = 10 ** RNG.uniform(2.5, 7.8, 5000)
    cl_p, cd_p = polar.coefficients(alpha_rad, re)
    cl_m, cd_m = polar.coefficients(-alpha_rad, re)
    np.testing.assert_allclose(cl_m, -cl_p, rtol=0, atol=1e-9)
    np.testing.assert_allclose(cd_m, cd_p, rtol=0, atol=1e-9)


@pytest.mark.parametrize("log10_re", np.linspace(3.0, np.log10(2e7), 23))
def test_continuous_in_alpha_full_circle(polar, log10_re):
    # dalpha = 0.01 deg over the full circle and across the +-180 deg seam.  A bound of 0.01 on
    # |dCl| is a lift slope of 1/deg (~10x the attached-flow slope; the sharpest XFoil stall in the
    # tables drops 0.44 in 0.5 deg = 0.88/deg).  Cd: 0.5/deg (tables: 0.26/deg).
    alpha_deg = np.arange(-180.0, 180.0 + 0.015, 0.01) + 90.0   # covers +-180 via the wrap
    cl, cd = polar.coefficients(np.radians(alpha_deg), 10 ** log10_re)
    assert np.abs(np.diff(cl)).max() < 0.01
    assert np.abs(np.diff(cd)).max() < 0.005


@pytest.mark.parametrize("alpha_deg", np.arange(-180.0, 180.0, 2.5))
def test_continuous_in_reynolds(polar, alpha_deg):
    # dlog10 Re = 0.001: |dCl| < 0.02 is a slope of 20 per decade (the roughest neighbouring table
    # columns, hand-filled XFoil cells at 26 deg near Re 1.6e7, give 14 per decade).
    log10_re = np.arange(2.9, 7.4, 0.001)
    cl, cd = polar.coefficients(np.radians(alpha_deg + 0.13), 10 ** log10_re)
    assert np.abs(np.diff(cl)).max() < 0.02
    assert np.abs(np.diff(cd)).max() < 0.005


def test_periodic(polar):
    np.testing.assert_array_equal(polar.cl[0], polar.cl[-1])
    np.testing.assert_array_equal(polar.cd[0], polar.cd[-1])
    assert np.all(polar.cl[0] == 0.0)
    re = 10 ** np.linspace(3, 7.3, 50)
    _, cd_pi = polar.coefficients(np.pi, re)
    for a in (np.pi, -np.pi, 3 * np.pi):
        cl, cd = polar.coefficients(a, re)
        np.testing.assert_allclose(cl, 0.0, atol=1e-9)
        np.testing.assert_allclose(cd, cd_pi, rtol=0, atol=1e-9)
    eps = 1e-7
    for sign in (1, -1):
        cl_a, cd_a = polar.coefficients(sign * (np.pi - eps), re)
        cl_b, cd_b = polar.coefficients(-sign * (np.pi - eps), re)
        np.testing.assert_allclose(cd_a, cd_b, atol=1e-9)       # Cd even about 180 deg
        np.testing.assert_allclose(cl_a, -cl_b, atol=1e-9)      # Cl odd about 180 deg
        np.testing.assert_allclose(cl_a, 0.0, atol=1e-4)        # and continuous through it
    alpha_rad = RNG.uniform(-np.pi, np.pi, 1000)
    re = 10 ** RNG.uniform(3, 7.3, 1000)
    for k in (-3, 1, 7):
        for c0, c1 in zip(polar.coefficients(alpha_rad, re), polar.coefficients(alpha_rad + 2 * np.pi * k, re)):
            np.testing.assert_allclose(c1, c0, rtol=0, atol=1e-9)


def test_cd_positive(polar):
    assert polar.cd.min() > 0.004
    _, cd = polar.coefficients(RNG.uniform(-10, 10, 20000), 10 ** RNG.uniform(2, 8, 20000))
    assert cd.min() > 0.004


def test_zero_lift_at_zero_alpha(polar):
    i0 = np.flatnonzero(polar.alpha_deg == 0.0)[0]
    assert np.all(polar.cl[i0] == 0.0)
    cl, _ = polar.coefficients(0.0, 10 ** np.linspace(3, 7.3, 200))
    assert np.all(cl == 0.0)


def test_lift_slope_re_1e6(polar):
    cl, _ = polar.coefficients(np.radians([-2.0, 2.0]), 1e6)
    slope_per_deg = (cl[1] - cl[0]) / 4.0
    assert slope_per_deg == pytest.approx(0.108, rel=0.10)


def test_cd0_re_1e6(polar):
    _, cd = polar.coefficients(0.0, 1e6)
    assert cd == pytest.approx(0.00537, rel=0.02)


def test_stall_angle_re_1e6(polar):
    alpha_stall_deg = np.degrees(polar.stall_angle_rad(1e6))
    assert 12.0 <= alpha_stall_deg <= 20.0
    # stored stall angle is the angle of max Cl in 0..30 deg on the grid
    search = (polar.alpha_deg >= 0) & (polar.alpha_deg <= 30)
    expected = polar.alpha_deg[search][np.argmax(polar.cl[search], axis=0)]
    np.testing.assert_array_equal(polar.alpha_stall_deg, expected)
    np.testing.assert_allclose(np.degrees(polar.stall_angle_rad(10 ** polar.log10_re)), expected, atol=1e-9)


def test_beyond_90_deg_model(polar):
    d_deg = np.array([1.0, 2.0, 3.0, 5.0])
    cl_fwd, _ = polar.coefficients(np.radians(5.0), 1e6)
    cl_rev, _ = polar.coefficients(np.radians(180.0 - d_deg), 1e6)
    ratio = cl_rev / (cl_fwd / 5.0 * d_deg)     # reversed-flow slope / forward secant slope
    assert np.all((ratio < -0.7) & (ratio > -0.8))
    _, cd_180 = polar.coefficients(np.pi, 10 ** np.linspace(5, 7.3, 20))
    assert np.all((cd_180 >= 0.02) & (cd_180 <= 0.03))
    cl_90, cd_90 = polar.coefficients(np.radians(90.0), 1e6)
    assert 0.0 < cl_90 < 0.1 and 1.9 < cd_90 < 2.1     # flat plate broadside


def _merged_columns(build, name):
    """The thesis table as the database uses it: [(log10 Re, alpha_deg, values)] sorted by Re.

    Only alpha >= 0 (negative rows are replaced by the mirror image), without the med-band
    Re = 1e4 column (replaced by the low-band one), Cl(0) = 0 (XFoil gives |Cl(0)| < 2e-6).
    """
    columns = []
    for band in build.BANDS:
        alpha_deg, re, values = build.read_table(build.TABLE_DIR / f"{name}_{band}_re.csv")
        rows = alpha_deg >= 0.0
        for c in np.flatnonzero(~((band == "med") & (re == 1e4))):
            v = values[rows, c]
            if name == "cl":
                v = np.where(alpha_deg[rows] == 0.0, 0.0, v)
            ok = np.isfinite(v)                       # where the tables had data
            columns.append((np.log10(re[c]), alpha_deg[rows][ok], v[ok]))
    return sorted(columns, key=lambda col: col[0])


@pytest.mark.parametrize("name", ["cl", "cd"])
def test_reproduces_thesis_tables(polar, build, name):
    """Database = table at the table's own (alpha, Re) nodes, to the resampling error.

    At a data node the PCHIP curves pass through the data; the only error is the bilinear lookup
    between grid nodes.  Along log10 Re, a linear interpolant over a cell of width h misses a curve
    whose slope changes by ds inside the cell by at most h/4 * ds; ds is taken from the TABLE (jump
    of the secant slope at this node and its two neighbour columns), so a wrong database value
    cannot widen its own tolerance.  The off-grid rows (19.29, 29.29, .. deg, Re-independent) add
    the linear-interpolation error along alpha, bounded by the grid's second difference there.
    Plus 1e-5 for rounding, and an absolute cap.
    """
    columns = _merged_columns(build, name)
    grid = getattr(polar, name)
    h_re = polar.log10_re[1] - polar.log10_re[0]
    h_alpha = polar.alpha_deg[1] - polar.alpha_deg[0]
    d2_alpha = np.pad(np.abs(np.diff(grid, 2, axis=0)), ((1, 1), (0, 0)), mode="edge")
    slope_jumps = [np.zeros_like(columns[0][2])]
    for (x_l, a_l, v_l), (x, a, v), (x_r, a_r, v_r) in zip(columns, columns[1:], columns[2:]):
        slope_r = (np.interp(a, a_r, v_r) - v) / (x_r - x)
        slope_l = (v - np.interp(a, a_l, v_l)) / (x - x_l)
        slope_jumps.append(np.abs(slope_r - slope_l))
    slope_jumps.append(np.zeros_like(columns[-1][2]))  # Re = 1e3 and 2e7 are grid nodes
    errors, tolerances = [], []
    for m, (x, a, v) in enumerate(columns):
        near = [np.interp(a, columns[k][1], slope_jumps[k]) for k in range(max(m - 1, 0), min(m + 2, len(columns)))]
        tol_re = h_re / 4.0 * np.max(near, axis=0)
        i = np.minimum(np.floor((a + 180.0) / h_alpha).astype(int), grid.shape[0] - 2)
        j = min(int((x - polar.log10_re[0]) / h_re), grid.shape[1] - 2)
        off_grid = np.abs(a / h_alpha - np.round(a / h_alpha)) > 1e-9
        tol_alpha = np.where(off_grid, np.max([d2_alpha[i, j], d2_alpha[i + 1, j], d2_alpha[i, j + 1],
                                               d2_alpha[i + 1, j + 1]], axis=0), 0.0)
        got = polar.coefficients(np.radians(a), 10 ** x)[0 if name == "cl" else 1]
        errors.append(np.abs(got - v))
        tolerances.append(1e-5 + tol_re + tol_alpha)
    err, tol = np.concatenate(errors), np.concatenate(tolerances)
    assert err.size > 2800
    assert np.all(err <= tol), f"{np.sum(err > tol)} nodes off, worst excess {np.max(err - tol):.3g}"
    cap, p99 = {"cl": (0.06, 0.01), "cd": (0.015, 0.003)}[name]
    assert err.max() < cap
    assert np.percentile(err, 99) < p99
    assert np.median(err) < 1e-4


def test_bilinear_exact_for_plane():
    alpha_deg = np.linspace(-180.0, 180.0, 73)
    log10_re = np.linspace(3.0, np.log10(2e7), 11)
    a, r = np.meshgrid(alpha_deg, log10_re, indexing="ij")
    plane_cl = 0.3 + 0.01 * a - 0.2 * r
    plane_cd = 1.0 + 0.002 * a + 0.05 * r
    p = Polar(alpha_deg, log10_re, plane_cl, plane_cd, np.full(log10_re.size, 15.0))
    alpha_q = RNG.uniform(-179.9, 179.9, 3000)
    log10_re_q = RNG.uniform(3.0, np.log10(2e7), 3000)
    cl, cd = p.coefficients(np.radians(alpha_q), 10 ** log10_re_q)
    np.testing.assert_allclose(cl, 0.3 + 0.01 * alpha_q - 0.2 * log10_re_q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(cd, 1.0 + 0.002 * alpha_q + 0.05 * log10_re_q, rtol=0, atol=1e-12)
    # grid nodes are returned exactly, and Re outside the grid holds the edge value
    cl_nodes, _ = p.coefficients(np.radians(a[:-1]), 10 ** r[:-1])
    np.testing.assert_allclose(cl_nodes, plane_cl[:-1], rtol=0, atol=1e-12)
    cl_lo, _ = p.coefficients(0.1, [1.0, 1e3])
    cl_hi, _ = p.coefficients(0.1, [2e7, 1e12])
    assert cl_lo[0] == pytest.approx(cl_lo[1], abs=1e-12) and cl_hi[0] == pytest.approx(cl_hi[1], abs=1e-12)


def test_broadcasting(polar):
    alpha_rad = np.radians(np.linspace(-30, 30, 7))[:, None]
    re = np.array([1e4, 1e5, 1e6])[None, :]
    cl, cd = polar.coefficients(alpha_rad, re)
    assert cl.shape == cd.shape == (7, 3)
    for k in range(3):
        cl_k, cd_k = polar.coefficients(alpha_rad[:, 0], re[0, k])
        np.testing.assert_array_equal(cl[:, k], cl_k)
        np.testing.assert_array_equal(cd[:, k], cd_k)
    assert np.ndim(polar.coefficients(0.1, 1e6)[0]) == 0


@pytest.mark.parametrize("alpha_rad, re, argument", [
    (np.nan, 1e6, "alpha_rad"), ([0.1, np.inf], 1e6, "alpha_rad"),
    (0.1, np.nan, "reynolds"), (0.1, 0.0, "reynolds"), (0.1, [-1e5, 1e5], "reynolds"),
    (0.1, np.inf, "reynolds"),
])
def test_bad_input(polar, alpha_rad, re, argument):
    with pytest.raises(ValueError, match=argument):
        polar.coefficients(alpha_rad, re)
    if argument == "reynolds":
        with pytest.raises(ValueError, match=argument):
            polar.stall_angle_rad(re)


def test_data_file_not_stale(build, tmp_path):
    out = tmp_path / "naca0012_polar.npz"
    build.main(["--out", str(out)])
    with np.load(NPZ, allow_pickle=False) as on_disk, np.load(out, allow_pickle=False) as fresh:
        assert sorted(on_disk.files) == sorted(fresh.files)
        for key in fresh.files:
            np.testing.assert_array_equal(on_disk[key], fresh[key], err_msg=f"{key} is stale: rerun build_tools/build_polars.py")


# --- the NACA 0015 database (NeuralFoil below the stall; build_polars.py --airfoil naca0015) ---
NPZ_0015 = NPZ.with_name("naca0015_polar.npz")


@pytest.fixture(scope="module")
def polar_0015():
    from autorotation.physics.polars import packaged_polar

    return packaged_polar("naca0015")


def _slope_per_rad(polar, lo_deg, hi_deg, cols):
    k = (polar.alpha_deg >= lo_deg) & (polar.alpha_deg <= hi_deg)
    return np.polyfit(polar.alpha_deg[k], polar.cl[k][:, cols], 1)[0] * 180 / np.pi


def test_naca0015_same_grid_and_symmetric(polar, polar_0015):
    from autorotation.physics.polars import packaged_polar

    assert packaged_polar("naca0012") is polar           # the default stays the thesis's 0012
    assert "NACA 0015" in polar_0015.source[0] and "NeuralFoil" in polar_0015.source[1]
    np.testing.assert_array_equal(polar_0015.alpha_deg, polar.alpha_deg)
    np.testing.assert_array_equal(polar_0015.log10_re, polar.log10_re)
    # symmetric section: Cl odd, Cd even in alpha; Cd > 0; periodic through +-180 deg
    np.testing.assert_allclose(polar_0015.cl[::-1], -polar_0015.cl, rtol=0, atol=1e-12)
    np.testing.assert_allclose(polar_0015.cd[::-1], polar_0015.cd, rtol=0, atol=1e-12)
    assert polar_0015.cd.min() > 0.0
    np.testing.assert_array_equal(polar_0015.cl[0], polar_0015.cl[-1])
    # between the blend and the > 89.29 deg model (whose Cd(180) and reversed-flow lift scale with
    # the section's Cd(0) and Cl(5 deg)), both tables are the same wind-tunnel rows
    far = (np.abs(polar.alpha_deg) >= 40.0) & (np.abs(polar.alpha_deg) <= 79.0)
    np.testing.assert_allclose(polar_0015.cl[far], polar.cl[far], rtol=0, atol=1e-9)
    np.testing.assert_allclose(polar_0015.cd[far], polar.cd[far], rtol=0, atol=1e-9)


def test_naca0015_thickness_effects(polar, polar_0015):
    """What a thicker symmetric section should show against the 0012, where NeuralFoil (XFoil)
    shows it: more drag at zero lift (form drag, ~1 + 2 t/c); at the TN-2474 rotor's chord Re
    (2e5..4e5) a flatter lift curve over 0..4 deg (stronger trailing-edge adverse pressure
    gradient, earlier laminar separation: the low-Re nonlinearity of thick sections; above ~5 deg
    NeuralFoil gives the 0015 *more* lift, so nothing is asserted there); at high Re about the same
    lift slope; a later stall (trailing-edge instead of leading-edge stall)."""
    re = 10 ** polar.log10_re
    i0 = np.flatnonzero(polar.alpha_deg == 0.0)[0]
    assert np.all(polar_0015.cd[i0, re >= 1e4] > polar.cd[i0, re >= 1e4])
    tn = (re >= 2e5) & (re <= 4e5)
    ratio = _slope_per_rad(polar_0015, 0.0, 4.0, tn) / _slope_per_rad(polar, 0.0, 4.0, tn)
    assert np.all(ratio < 0.97) and np.all(ratio > 0.75)
    high = re >= 3e6
    ratio = _slope_per_rad(polar_0015, 0.0, 6.0, high) / _slope_per_rad(polar, 0.0, 6.0, high)
    assert np.all(np.abs(ratio - 1.0) < 0.03)
    mid = (re >= 1e5) & (re <= 1e6)
    assert np.all(polar_0015.alpha_stall_deg[mid] >= polar.alpha_stall_deg[mid])


def test_naca0015_data_file_not_stale(build, tmp_path):
    pytest.importorskip("neuralfoil", reason="the polars extra builds the NACA 0015 table")
    import json

    out = tmp_path / "naca0015_polar.npz"
    build.main(["--airfoil", "naca0015", "--out", str(out)])
    with np.load(NPZ_0015, allow_pickle=False) as on_disk, np.load(out, allow_pickle=False) as fresh:
        assert sorted(on_disk.files) == sorted(fresh.files)
        for key in ("alpha_deg", "log10_re", "cl", "cd", "alpha_stall_deg"):
            np.testing.assert_allclose(fresh[key], on_disk[key], rtol=0, atol=1e-9,
                                       err_msg=f"{key} is stale: rerun build_polars.py --airfoil naca0015")
    committed = json.loads(NPZ_0015.with_suffix(".json").read_text())
    assert committed["command"] == "python build_tools/build_polars.py --airfoil naca0015"
    assert json.loads(out.with_suffix(".json").read_text())["versions"] == committed["versions"]


def test_build_polars_rejects_an_asymmetric_airfoil(build, capsys):
    pytest.importorskip("neuralfoil", reason="the polars extra builds the NeuralFoil tables")
    with pytest.raises(SystemExit):
        build.main(["--airfoil", "naca2412", "--out", "/nonexistent/x.npz"])
    assert "naca2412" in capsys.readouterr().err


def test_packaged_polar_bad_name():
    from autorotation.physics.polars import packaged_polar

    with pytest.raises(ValueError, match="'naca0013'"):
        packaged_polar("naca0013")
