"""Tests of ringtire.metrics: the per-run metrics of a simulated time series.

Run with ``cd <repo> && .venv/bin/python -m pytest tests/python/test_metrics.py -q`` (numpy only, no FMU).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ringtire import metrics

# ISO 2631-1:1997 Table 3, Wk weighting factors x 1000 at the nominal one-third-octave centre
# frequencies 0.1-400 Hz (three significant figures).  Transcribed from public copies of the table
# (the search found the same column in several independent code bases), not from the standard itself.
ISO2631_TABLE3_F = [
    0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0,
    6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0,
    250.0, 315.0, 400.0,
]
ISO2631_TABLE3_WK_X1000 = [
    31.2, 48.6, 79.0, 121, 182, 263, 352, 418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039,
    1054, 1036, 988, 902, 768, 636, 513, 405, 314, 246, 186, 132, 88.7, 54.0, 28.5, 15.2,
    7.90, 3.98, 1.95,
]


def _last_digit_unit(value: float) -> float:
    """One unit in the last of the three significant figures of a table entry."""
    return 10.0 ** (math.floor(math.log10(value)) - 2)


# --------------------------------------------------------------------------- wk_magnitude
@pytest.mark.parametrize(("f", "wk_x1000"), list(zip(ISO2631_TABLE3_F, ISO2631_TABLE3_WK_X1000)))
def test_wk_magnitude_matches_iso2631_table3(f: float, wk_x1000: float) -> None:
    """The table was computed from the Annex A formulas at the nominal frequencies and rounded to
    three significant figures, so the formula must land within the rounding of each entry.  The
    tolerance is one unit of the last printed digit rather than half of one, because a few entries
    (1.25 Hz: 484.55 -> 484, 16 Hz: 768.70 -> 768) are one unit off the nearest rounding; that is
    <= 0.8 % of any entry, while a 1 % change of any corner frequency or Q moves some entry by more."""
    got = 1000.0 * metrics.wk_magnitude(f)
    assert abs(got - wk_x1000) <= _last_digit_unit(wk_x1000), (f, got, wk_x1000)


def test_wk_magnitude_iso8041_design_goal_at_6_31_hz() -> None:
    """ISO 8041-1:2017 Table B.8 gives 1.054 (four significant figures) for Wk at the exact band
    centre 10^(8/10) = 6.31 Hz, the peak of the curve; half a unit of the last digit is the rounding."""
    assert metrics.wk_magnitude(10.0 ** 0.8) == pytest.approx(1.054, abs=0.5e-3)


def test_wk_magnitude_asymptotes() -> None:
    """Far below f1 only the high-pass and the DC gain (f5/f6)^2 of the upward step remain:
    |W| -> (f5/f6)^2 (f/f1)^2.  Far above f2: low-pass (f2/f)^2, a-v transition f4^2/(f3 f), step 1.
    The next-order terms are (f/f1)^2 resp. (f2/f)^2 ... relative, <= 1e-4 at these frequencies."""
    f_lo, f_hi = 1e-3, 1e5
    lo = (metrics.WK_F5 / metrics.WK_F6) ** 2 * (f_lo / metrics.WK_F1) ** 2
    hi = (metrics.WK_F2 / f_hi) ** 2 * metrics.WK_F4**2 / (metrics.WK_F3 * f_hi)
    assert metrics.wk_magnitude(f_lo) == pytest.approx(lo, rel=1e-4)
    assert metrics.wk_magnitude(f_hi) == pytest.approx(hi, rel=1e-4)
    assert metrics.wk_magnitude(0.0) == 0.0


def test_wk_magnitude_vectorised_and_scalar() -> None:
    f = np.array([[0.5, 1.0], [8.0, 16.0]])
    got = metrics.wk_magnitude(f)
    assert isinstance(got, np.ndarray) and got.shape == f.shape
    assert got[1, 0] == pytest.approx(metrics.wk_magnitude(8.0), rel=1e-14)  # SIMD vs scalar rounding
    assert isinstance(metrics.wk_magnitude(8.0), float)


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_wk_magnitude_rejects_bad_frequency(bad: float) -> None:
    with pytest.raises(ValueError, match=r"^f must be finite and in \[0, inf\) Hz, got f = "):
        metrics.wk_magnitude(np.array([1.0, bad]))


# --------------------------------------------------------------------------- wk_weighted_rms
FS = 10_000.0
SETTLE_S = 6.0
WINDOW_S = 4.0


@pytest.mark.parametrize("f", [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0])
def test_wk_weighted_rms_of_sine_matches_direct_weighting(f: float) -> None:
    """a sin(2 pi f t) at 10 kHz: a_w must equal |Wk(f)| a / sqrt(2) from the direct analog formula.

    Error budget (relative):
    * finite window: the retained 4 s hold an integer number of periods of every f tested and the
      samples are equispaced, so the mean of sin^2 over them is exactly 1/2 -- no window error;
    * start-up transient: the slowest mode is the 0.4 Hz Butterworth high-pass, envelope
      exp(-zeta w1 t) = exp(-1.78 t), i.e. 2e-5 of its initial size after the 6 s settle;
    * bilinear transform: each section is pre-warped at its own corner, elsewhere the frequency is
      mapped with a relative error <= (pi f/fs)^2 / 3 = 8e-5 at 50 Hz, which moves |W| by at most
      that times its log-log slope (< 2): < 2e-4.
    So 5e-4 bounds the sum with margin; the observed errors are <= 5e-5."""
    a = 2.5
    t = np.arange(int(round((SETTLE_S + WINDOW_S) * FS))) / FS
    got = metrics.wk_weighted_rms(t, a * np.sin(2.0 * math.pi * f * t), settle=SETTLE_S)
    expected = metrics.wk_magnitude(f) * a / math.sqrt(2.0)
    assert got == pytest.approx(expected, rel=5e-4)


def test_wk_weighted_rms_includes_transient_unless_settled() -> None:
    """With settle = 0 the ring-down of the filters started from rest is part of the r.m.s.: for a
    1 Hz sine over 2 s it shifts a_w by far more than the 5e-4 accuracy of the settled value."""
    t = np.arange(int(2.0 * FS)) / FS
    acc = np.sin(2.0 * math.pi * t)
    expected = metrics.wk_magnitude(1.0) / math.sqrt(2.0)
    assert abs(metrics.wk_weighted_rms(t, acc) / expected - 1.0) > 1e-2


def test_wk_weighted_rms_constant_input_is_rejected_by_band_limit() -> None:
    """A constant acceleration (e.g. gravity) is removed by the 0.4 Hz high-pass: after 10 s the
    residue decays as exp(-1.78 t), so the r.m.s. over the last 2 s is < 1e-6 of the offset."""
    t = np.arange(int(12.0 * FS)) / FS
    assert metrics.wk_weighted_rms(t, np.full(t.size, 9.81), settle=10.0) < 1e-5


def test_wk_weighted_rms_rejects_non_uniform_time() -> None:
    t = np.arange(2000) / FS
    t[1000:] += 0.3 / FS
    with pytest.raises(ValueError, match=r"^t must be uniformly sampled.*got t\[1000\] - t\[999\]"):
        metrics.wk_weighted_rms(t, np.zeros(t.size))


def test_wk_weighted_rms_rejects_too_coarse_step() -> None:
    t = np.arange(100) * 0.01
    with pytest.raises(ValueError, match=r"^t must be sampled with a step below 0.005 s.*got a step of 0.01 s"):
        metrics.wk_weighted_rms(t, np.zeros(t.size))


@pytest.mark.parametrize("settle", [-0.1, 1.5, math.nan])
def test_wk_weighted_rms_rejects_bad_settle(settle: float) -> None:
    t = np.arange(10_000) / FS  # 0.9999 s long
    with pytest.raises(ValueError, match=r"^settle must be (finite and )?in \[0"):
        metrics.wk_weighted_rms(t, np.zeros(t.size), settle=settle)


def test_wk_weighted_rms_rejects_nan_and_short_input() -> None:
    t = np.arange(100) / FS
    acc = np.zeros(t.size)
    acc[7] = math.nan
    with pytest.raises(ValueError, match=r"^acc must be finite everywhere, got acc\[7\] = nan"):
        metrics.wk_weighted_rms(t, acc)
    with pytest.raises(ValueError, match=r"^t must hold at least 2 samples, got 1"):
        metrics.wk_weighted_rms(t[:1], acc[:1])
    with pytest.raises(ValueError, match=r"^acc must have as many samples as t \(100\), got 99"):
        metrics.wk_weighted_rms(t, np.zeros(99))


# --------------------------------------------------------------------------- peak, rms
def test_peak_and_rms() -> None:
    x = np.array([1.0, -3.0, 2.0, 0.0])
    assert metrics.peak(x) == 3.0
    assert metrics.rms(x) == pytest.approx(math.sqrt(14.0 / 4.0), rel=1e-15)
    assert metrics.peak([-2.0]) == 2.0
    with pytest.raises(ValueError, match=r"^x must hold at least 1 samples, got 0"):
        metrics.rms([])
    with pytest.raises(ValueError, match=r"^x must be finite everywhere, got x\[1\] = inf"):
        metrics.peak([0.0, math.inf])
    with pytest.raises(ValueError, match=r"^x must be a 1-D array, got an array of shape \(2, 2\)"):
        metrics.rms(np.ones((2, 2)))


# --------------------------------------------------------------------------- wheel_load_coefficient
def test_wheel_load_coefficient_against_numpy() -> None:
    """Same numbers, same numpy reduction: equal to rounding (1e-12)."""
    rng = np.random.default_rng(20240531)
    static = 4000.0
    fz = static + 600.0 * rng.standard_normal(5000)
    assert metrics.wheel_load_coefficient(fz, static) == pytest.approx(np.std(fz, ddof=0) / static, rel=1e-12)
    # ddof = 0, not 1: the two differ by sqrt(n/(n-1)) which a 3-sample series makes visible.
    short = np.array([1.0, 2.0, 4.0])
    assert metrics.wheel_load_coefficient(short, 2.0) == pytest.approx(np.std(short) / 2.0, rel=1e-14)
    assert metrics.wheel_load_coefficient(short, 2.0) != pytest.approx(np.std(short, ddof=1) / 2.0, rel=1e-3)


@pytest.mark.parametrize("static", [0.0, -100.0, math.nan, math.inf])
def test_wheel_load_coefficient_rejects_bad_static_load(static: float) -> None:
    with pytest.raises(ValueError, match=r"^static_fz must be finite and in \(0.0, inf\), got static_fz = "):
        metrics.wheel_load_coefficient(np.ones(10), static)


def test_wheel_load_coefficient_rejects_bad_series() -> None:
    with pytest.raises(ValueError, match=r"^fz must hold at least 2 samples, got 1"):
        metrics.wheel_load_coefficient([4000.0], 4000.0)
    with pytest.raises(ValueError, match=r"^fz must be finite everywhere, got fz\[2\] = nan"):
        metrics.wheel_load_coefficient([1.0, 2.0, math.nan], 4000.0)


# --------------------------------------------------------------------------- lift_off_time
@pytest.mark.parametrize("threshold", [0.0, 300.0])
@pytest.mark.parametrize("h", [1e-3, 4e-3])
def test_lift_off_time_closed_form(threshold: float, h: float) -> None:
    """fz = F0 + A sin(w t + phi), A > F0 - thr: fz <= thr where sin <= -r, r = (F0 - thr)/A, i.e.
    on 2 arccos(r) of every 2 pi, so 5 whole periods give 5 T arccos(r)/pi.

    The linear interpolation misplaces each crossing by at most (h^2/8) |fz''| / |fz'| =
    (h^2/8) w r / sqrt(1 - r^2) (chord-to-arc gap over slope); 10 crossings, 1.5x margin for the
    next order.  At h = 4 ms that is 3.4e-4 s of 0.64 s, while counting samples would be off by up
    to h per crossing (~1e-2 s), so the test tells the two methods apart."""
    f0, amp, freq, phase = 1000.0, 1500.0, 2.0, 0.3
    w = 2.0 * math.pi * freq
    t = np.arange(int(round(5.0 / freq / h)) + 1) * h  # exactly 5 periods
    fz = f0 + amp * np.sin(w * t + phase)
    r = (f0 - threshold) / amp
    expected = 5.0 / freq * math.acos(r) / math.pi
    bound = 1.5 * 10 * h * h / 8.0 * w * r / math.sqrt(1.0 - r * r)
    got = metrics.lift_off_time(t, fz, threshold=threshold)
    assert abs(got - expected) <= bound, (got, expected, bound)


def test_lift_off_time_piecewise_linear_is_exact_on_non_uniform_time() -> None:
    """The interpolation is exact for piecewise-linear data, whatever the spacing:
    [0, 1] crosses at 0.5 (0.5 s below), [1, 3] from -1 up to 1 crosses at 2 (1 s below),
    [3, 3.5] both above (0), [3.5, 4] both exactly on the threshold (counts, 0.5 s)."""
    t = np.array([0.0, 1.0, 3.0, 3.5, 4.0])
    fz = np.array([1.0, -1.0, 1.0, 0.0, 0.0])
    assert metrics.lift_off_time(t, fz) == pytest.approx(0.5 + 1.0 + 0.5 + 0.0, rel=1e-15)
    t_fine = np.arange(101) * 0.01
    assert metrics.lift_off_time(t_fine, np.full(101, 10.0)) == 0.0
    assert metrics.lift_off_time(t_fine, np.full(101, -10.0)) == pytest.approx(1.0, rel=1e-14)


def test_lift_off_time_rejects_nan() -> None:
    t = np.arange(10) * 1e-3
    fz = np.ones(10)
    fz[4] = math.nan
    with pytest.raises(ValueError, match=r"^fz must be finite everywhere, got fz\[4\] = nan"):
        metrics.lift_off_time(t, fz)
    t_bad = t.copy()
    t_bad[3] = math.nan
    with pytest.raises(ValueError, match=r"^t must be finite everywhere, got t\[3\] = nan"):
        metrics.lift_off_time(t_bad, np.ones(10))
    with pytest.raises(ValueError, match=r"^threshold must be finite, in \(-inf, inf\), got threshold = nan"):
        metrics.lift_off_time(t, np.ones(10), threshold=math.nan)


def test_lift_off_time_rejects_non_increasing_time() -> None:
    t = np.array([0.0, 0.1, 0.2, 0.2, 0.4])
    with pytest.raises(ValueError, match=r"^t must be strictly increasing, got t\[2\] = 0.2 followed by t\[3\] = 0.2"):
        metrics.lift_off_time(t, np.ones(5))
    with pytest.raises(ValueError, match=r"^t must be strictly increasing"):
        metrics.lift_off_time(t[::-1], np.ones(5))


def test_lift_off_time_rejects_too_short_and_mismatched() -> None:
    with pytest.raises(ValueError, match=r"^t must hold at least 2 samples, got 1"):
        metrics.lift_off_time([0.0], [1.0])
    with pytest.raises(ValueError, match=r"^fz must have as many samples as t \(3\), got 2"):
        metrics.lift_off_time([0.0, 1.0, 2.0], [1.0, 1.0])
