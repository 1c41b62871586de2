"""OpenCRG road files: RingTire's reader against pyopencrg, an independent implementation.

The Rust side is ``ringtire_road::crg::read(path, width, offset)`` (road/src/crg.rs): the road
height along the reference line averaged over the tyre width across the road, at the grid's
rows. It is run through the small binary ``road-profile`` (road/src/bin/road-profile.rs),
built here with ``cargo build -p ringtire-road --release --bin road-profile`` (cargo's JSON
messages name the executable, so ``CARGO_TARGET_DIR`` is honoured).

The reference: pyopencrg (pinned in requirements.txt) reads the same file and evaluates the
surface height ``road.uv_to_z(u, v)`` (grid + reference line elevation + banking v) at the grid's
rows u and, across the road, at the long sections inside the band and at the two band ends; the
trapezoid rule over these v divided by the width is the exact mean of the piecewise-linear grid.
Both must agree to 1e-9 m on:

(a) files pyopencrg writes, in its four formats (KRBI, KDBI, LRFI, LDFI): a cleat, a sine, a
    sloped and banked reference line, unevenly and evenly spaced long sections, a missing value
    outside the band;
(b) the hand-written files of road/tests/data (the Rust tests' closed-form cases);
(c) the LDFI file RingTire's writer (``crg::write_ldfi``) makes of (a), read by pyopencrg.

Run with ``cd <repo> && .venv/bin/python -m pytest tests/python/test_opencrg.py -q``.
"""

from __future__ import annotations

import json
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import pyopencrg as crg

REPO_ROOT = Path(__file__).resolve().parents[2]
DATA = REPO_ROOT / "road" / "tests" / "data"
BUILD = ["cargo", "build", "-p", "ringtire-road", "--release", "--bin", "road-profile"]

# Heights are compared to 1e-9 m: both sides read the same decimal or binary values into float64
# and integrate the same piecewise-linear function (measured differences: at most 1.3e-15 m, the
# rounding of the 2 m reference line elevation).
TOL = 1e-9


@pytest.fixture(scope="module")
def road_profile() -> Path:
    """The road-profile binary, built (or found up to date) by cargo."""
    proc = subprocess.run(
        BUILD + ["--message-format=json-render-diagnostics"],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=3600,
    )
    if proc.returncode != 0:
        pytest.fail(
            f"`{' '.join(BUILD)}` failed with exit code {proc.returncode}:\n{proc.stderr}",
            pytrace=False,
        )
    for line in proc.stdout.splitlines():
        msg = json.loads(line)
        if (
            msg.get("reason") == "compiler-artifact"
            and msg.get("target", {}).get("name") == "road-profile"
            and msg.get("executable")
        ):
            return Path(msg["executable"])
    pytest.fail(f"`{' '.join(BUILD)}` did not report the road-profile executable", pytrace=False)


def rust_profile(exe: Path, path: Path, width: float, offset: float, ldfi: Path | None = None):
    """(s, z) of ``crg::read(path, width, offset)``, m."""
    cmd = [str(exe), str(path), repr(width), repr(offset)]
    if ldfi is not None:
        cmd += ["--ldfi", str(ldfi)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if proc.returncode != 0:
        pytest.fail(f"`{' '.join(cmd)}` failed ({proc.returncode}):\n{proc.stderr}", pytrace=False)
    points = np.loadtxt(proc.stdout.splitlines(), ndmin=2)
    return points[:, 0], points[:, 1]


def read_road(path: Path):
    """pyopencrg's road of the file; it must read it without a warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return crg.read(str(path))


def reference_profile(path: Path, width: float, offset: float):
    """pyopencrg's heights at the rows, averaged over the band by trapezoids over v."""
    road = read_road(path)
    a, b = offset - 0.5 * width, offset + 0.5 * width
    inner = road.v[(road.v > a) & (road.v < b)]
    knots = np.concatenate(([a], inner, [b]))
    z = road.uv_to_z(road.u[:, None], knots[None, :])
    assert np.all(np.isfinite(z)), f"{path.name}: pyopencrg has missing heights in the band [{a}, {b}] m"
    return road.u, np.trapezoid(z, knots, axis=1) / width


def assert_same(path: Path, exe: Path, width: float, offset: float, ldfi: Path | None = None):
    s, z = rust_profile(exe, path, width, offset, ldfi)
    u, zref = reference_profile(path, width, offset)
    assert s.shape == u.shape, f"{path.name}: {s.size} rows vs pyopencrg's {u.size}"
    np.testing.assert_allclose(s, u, rtol=0, atol=TOL, err_msg=f"{path.name}: s")
    np.testing.assert_allclose(z, zref, rtol=0, atol=TOL, err_msg=f"{path.name}: width {width}, offset {offset}")
    return s, z


def sample_road(even_v: bool):
    """A road for pyopencrg to write: a cleat, a sine, a sloped and banked reference line."""
    u_inc = 0.05
    nu = 61
    u = 1.0 + u_inc * np.arange(nu)
    v = np.linspace(-0.6, 0.6, 9) if even_v else np.array([-0.6, -0.45, -0.1, 0.0, 0.2, 0.5, 0.6])
    cleat = np.where((u >= 2.0) & (u <= 2.1), 0.015, 0.0)
    z = cleat[:, None] + 0.003 * np.sin(7.0 * u)[:, None] * (1.0 + v[None, :]) + 1e-3 * v[None, :] ** 2
    z[-1, 0] = np.nan  # missing, at v = -0.6 m: outside the bands below
    slope = 0.01 * np.cos(u[1:])
    banking = 0.02 * (u - 2.0)
    return crg.CrgRoad(z, u_inc=u_inc, v=v, u_start=1.0, slope=slope, banking=banking, z_start=2.0)


BANDS = [(0.2, 0.0), (0.6, 0.1), (0.3, 0.42), (0.9, 0.14)]


@pytest.mark.parametrize("fmt", ["KRBI", "KDBI", "LRFI", "LDFI"])
@pytest.mark.parametrize("even_v", [False, True], ids=["uneven-v", "even-v"])
def test_files_written_by_pyopencrg(road_profile, tmp_path, fmt, even_v):
    path = tmp_path / f"sample_{fmt}.crg"
    sample_road(even_v).save(str(path), fmt=fmt)
    for width, offset in BANDS:
        assert_same(path, road_profile, width, offset)


@pytest.mark.parametrize(
    "name, bands",
    [
        ("tilted_plane.crg", [(0.8, 0.3), (2.0, 0.0), (0.1, -0.95), (0.35, 0.6)]),
        ("cleat.crg", [(0.6, 0.0), (0.6, 0.5), (0.2, 0.25)]),
        ("sloped_banked.crg", [(0.5, 0.0), (0.5, 0.7), (3.0, 0.0), (1.0, -1.0)]),
    ],
)
def test_hand_written_files(road_profile, name, bands):
    for width, offset in bands:
        assert_same(DATA / name, road_profile, width, offset)


def test_closed_form_of_the_tilted_plane(road_profile):
    """Both against the plane z = 0.002 u + 0.01 v: its height at the band centre."""
    s, z = assert_same(DATA / "tilted_plane.crg", road_profile, 0.8, 0.3)
    np.testing.assert_allclose(z, 0.002 * s + 0.003, rtol=0, atol=1e-15)


@pytest.mark.parametrize("fmt", ["KDBI", "LDFI"])
def test_the_ldfi_writer_is_read_back_by_pyopencrg(road_profile, tmp_path, fmt):
    source = tmp_path / f"source_{fmt}.crg"
    sample_road(even_v=False).save(str(source), fmt=fmt)
    written = tmp_path / "written_by_ringtire.crg"
    for width, offset in BANDS:
        s, z = rust_profile(road_profile, source, width, offset, ldfi=written)
        u, zref = reference_profile(written, width, offset)
        np.testing.assert_allclose(u, s, rtol=0, atol=TOL)
        np.testing.assert_allclose(zref, z, rtol=0, atol=TOL)
        # And RingTire reads its own file back the same.
        s2, z2 = rust_profile(road_profile, written, width, offset)
        np.testing.assert_allclose(s2, s, rtol=0, atol=1e-12)
        np.testing.assert_allclose(z2, z, rtol=0, atol=1e-12)


def test_a_missing_value_in_the_band_is_an_error_naming_it(road_profile):
    proc = subprocess.run(
        [str(road_profile), str(DATA / "cleat.crg"), "1.0", "0.0"], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 1, proc.stdout
    assert "line 31, column 1: row 7 (u = 3 m), long section 1 (v = -1 m): the height is missing" in proc.stderr
