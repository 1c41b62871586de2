"""Per-run metrics of a simulated time series (tyre + quarter-car design-of-experiments sweeps).

Every function takes plain 1-D numpy arrays (SI units) and returns a ``float``, except
:func:`wk_magnitude`, which is vectorised over its frequency argument.  Bad input raises a
``ValueError`` that names the parameter, the offending value and the allowed range.

* :func:`peak`, :func:`rms` -- max |x| and root mean square of a series.
* :func:`wheel_load_coefficient` -- std(Fz) / static Fz, the dynamic wheel-load coefficient.
* :func:`lift_off_time` -- total time with the wheel load at or below a threshold (contact lost).
* :func:`wk_weighted_rms` -- ISO 2631-1:1997 Wk frequency-weighted r.m.s. acceleration (time domain).
* :func:`wk_magnitude` -- |Wk(j 2 pi f)| of the analog weighting, evaluated directly.

The Wk parameters (band limiting f1 = 0.4 Hz, f2 = 100 Hz, Q1 = Q2 = 1/sqrt(2); a-v transition
f3 = f4 = 12.5 Hz, Q4 = 0.63; upward step f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91; gain
K = 1) are those of ISO 2631-1:1997 Annex A, Table A.1, as repeated in ISO 8041 (checked against
the ISO 8041 parameter table reproduced in the Larson Davis HVM200 reference manual, Table 3.1).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

__all__ = [
    "peak",
    "rms",
    "wheel_load_coefficient",
    "lift_off_time",
    "wk_weighted_rms",
    "wk_magnitude",
]

ArrayLike = npt.ArrayLike

# ISO 2631-1:1997 Table A.1, weighting Wk (vertical whole-body vibration, seated/standing).
WK_F1 = 0.4  # Hz, band-limiting high-pass corner
WK_Q1 = 1.0 / math.sqrt(2.0)
WK_F2 = 100.0  # Hz, band-limiting low-pass corner
WK_Q2 = 1.0 / math.sqrt(2.0)
WK_F3 = 12.5  # Hz, acceleration-velocity transition, numerator corner
WK_F4 = 12.5  # Hz, acceleration-velocity transition, denominator corner
WK_Q4 = 0.63
WK_F5 = 2.37  # Hz, upward step, numerator corner
WK_Q5 = 0.91
WK_F6 = 3.35  # Hz, upward step, denominator corner
WK_Q6 = 0.91

# Relative tolerance on the spread of the time steps for a series to count as uniformly sampled.
UNIFORM_STEP_RTOL = 1e-6

_TWO_PI = 2.0 * math.pi


# --------------------------------------------------------------------------- input validation
def _series(name: str, x: ArrayLike, min_len: int = 2) -> np.ndarray:
    """``x`` as a finite 1-D float array of at least ``min_len`` samples, else ValueError."""
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a 1-D array of real numbers, got {x!r}") from exc
    if a.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got an array of shape {a.shape}")
    if a.size < min_len:
        raise ValueError(f"{name} must hold at least {min_len} samples, got {a.size}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{name} must be finite everywhere, got {name}[{i}] = {a[i]} ({bad.size} non-finite samples)"
        )
    return a


def _scalar(name: str, value: float, low: float, low_inclusive: bool) -> float:
    """``value`` as a finite float above ``low`` (or equal to it if ``low_inclusive``), else ValueError."""
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real number, got {value!r}") from exc
    ok = math.isfinite(v) and (v >= low if low_inclusive else v > low)
    if not ok:
        bracket = "[" if low_inclusive else "("
        raise ValueError(f"{name} must be finite and in {bracket}{low}, inf), got {name} = {value!r}")
    return v


def _time_and_signal(t: ArrayLike, x: ArrayLike, x_name: str, uniform: bool) -> tuple[np.ndarray, np.ndarray]:
    """Validate a time vector (s) and a signal of the same length; returns both as float arrays."""
    tt = _series("t", t)
    xx = _series(x_name, x)
    if tt.size != xx.size:
        raise ValueError(f"{x_name} must have as many samples as t ({tt.size}), got {xx.size}")
    dt = np.diff(tt)
    if np.any(dt <= 0.0):
        i = int(np.flatnonzero(dt <= 0.0)[0])
        raise ValueError(
            f"t must be strictly increasing, got t[{i}] = {tt[i]} followed by t[{i + 1}] = {tt[i + 1]}"
        )
    if uniform:
        h = (tt[-1] - tt[0]) / (tt.size - 1)
        dev = np.abs(dt - h)
        i = int(np.argmax(dev))
        if dev[i] > UNIFORM_STEP_RTOL * h:
            raise ValueError(
                f"t must be uniformly sampled (every step within a relative {UNIFORM_STEP_RTOL:g} of the mean "
                f"step {h:.6g} s), got t[{i + 1}] - t[{i}] = {dt[i]:.6g} s"
            )
    return tt, xx


# --------------------------------------------------------------------------- simple metrics
def peak(x: ArrayLike) -> float:
    """Peak magnitude max |x| of a series, in the unit of ``x`` (e.g. N, m/s^2).

    ``x`` must be a finite 1-D array of at least one sample.
    """
    a = _series("x", x, min_len=1)
    return float(np.max(np.abs(a)))


def rms(x: ArrayLike) -> float:
    """Root mean square sqrt(mean(x^2)) of the samples of ``x``, in the unit of ``x``.

    This is the r.m.s. over the samples (each weighted equally), i.e. the time r.m.s. of a
    uniformly sampled signal.  ``x`` must be a finite 1-D array of at least one sample.
    """
    a = _series("x", x, min_len=1)
    return float(math.sqrt(np.mean(a * a)))


def wheel_load_coefficient(fz: ArrayLike, static_fz: float) -> float:
    """Dynamic wheel-load coefficient std(Fz) / Fz_static (dimensionless).

    Args:
        fz: wheel load series (N), positive when the tyre presses on the road; at least 2 samples.
            The standard deviation is the population one (ddof = 0) over the samples, so a
            uniformly sampled series is assumed (each sample represents the same time).
        static_fz: static wheel load (N), finite and > 0.
    """
    a = _series("fz", fz)
    f0 = _scalar("static_fz", static_fz, 0.0, low_inclusive=False)
    return float(np.std(a) / f0)


def lift_off_time(t: ArrayLike, fz: ArrayLike, threshold: float = 0.0) -> float:
    """Total time (s) during which the wheel load is at or below ``threshold`` (contact lost).

    The load between two samples is taken as the straight line joining them (the same
    piecewise-linear reconstruction the trapezoid rule integrates), and the returned time is the
    exact measure of the set where that line is <= ``threshold``: an interval with both ends at
    or below the threshold counts fully, one with both ends above counts zero, and one that
    crosses counts the part on the low side of the linearly interpolated crossing instant.  It
    is therefore not the cruder "number of samples with fz <= threshold times the step".

    Args:
        t: sample times (s), finite and strictly increasing (uniform spacing is *not* required,
            the interpolation is exact per interval); at least 2 samples.
        fz: wheel load (N) at ``t``, positive when the tyre presses on the road; same length.
        threshold: load (N) at or below which the wheel counts as lifted off; finite.

    Returns:
        The lift-off time in s, between 0 and t[-1] - t[0].
    """
    tt, ff = _time_and_signal(t, fz, "fz", uniform=False)
    try:
        thr = float(threshold)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"threshold must be a real number, got {threshold!r}") from exc
    if not math.isfinite(thr):
        raise ValueError(f"threshold must be finite, in (-inf, inf), got threshold = {threshold!r}")
    g = ff - thr
    g0, g1 = g[:-1], g[1:]
    below = np.maximum(-g0, 0.0) + np.maximum(-g1, 0.0)
    span = np.abs(g0) + np.abs(g1)
    # Mixed signs: fraction on the low side of the crossing = |low end| / (|g0| + |g1|); both ends
    # <= 0: below == span, fraction 1 (0/0 for both ends exactly on the threshold counts as 1);
    # both ends > 0: below == 0, fraction 0.
    frac = np.divide(below, span, out=np.ones_like(span), where=span > 0.0)
    return float(np.sum(frac * np.diff(tt)))


# --------------------------------------------------------------------------- Wk weighting
def _wk_sections() -> list[tuple[tuple[float, float, float], tuple[float, float, float], float]]:
    """The four analog biquads of Wk as ((b0, b1, b2), (a0, a1, a2), w_warp).

    H(s) = (b0 + b1 s + b2 s^2) / (a0 + a1 s + a2 s^2); w_warp (rad/s) is the section's
    characteristic (pole) frequency, at which its bilinear transform is pre-warped.
    """
    w1, w2, w3, w4, w5, w6 = (_TWO_PI * f for f in (WK_F1, WK_F2, WK_F3, WK_F4, WK_F5, WK_F6))
    step_gain = (w5 / w6) ** 2
    return [
        # high-pass s^2 / (s^2 + s w1/Q1 + w1^2)
        ((0.0, 0.0, 1.0), (w1 * w1, w1 / WK_Q1, 1.0), w1),
        # low-pass 1 / (1 + s/(Q2 w2) + s^2/w2^2)
        ((1.0, 0.0, 0.0), (1.0, 1.0 / (WK_Q2 * w2), 1.0 / (w2 * w2)), w2),
        # a-v transition (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
        ((1.0, 1.0 / w3, 0.0), (1.0, 1.0 / (WK_Q4 * w4), 1.0 / (w4 * w4)), w4),
        # upward step (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) * (w5/w6)^2
        (
            (step_gain, step_gain / (WK_Q5 * w5), step_gain / (w5 * w5)),
            (1.0, 1.0 / (WK_Q6 * w6), 1.0 / (w6 * w6)),
            w6,
        ),
    ]


def wk_magnitude(f: ArrayLike) -> float | np.ndarray:
    """|Wk(j 2 pi f)|, the ISO 2631-1 Wk weighting factor (dimensionless) at frequency ``f`` (Hz).

    Evaluated directly from the analog transfer functions of ISO 2631-1:1997 Annex A with complex
    arithmetic: the product of the band-limiting high-pass (0.4 Hz) and low-pass (100 Hz)
    Butterworth sections, the acceleration-velocity transition and the upward step (see the
    module docstring for the constants).  About 0.48 at 1 Hz, 1.05 at 6.3 Hz, 0.5 at 25 Hz.

    Args:
        f: frequency (Hz), a finite scalar or array with every value >= 0.

    Returns:
        A float for a scalar ``f``, else an array of the shape of ``f``.
    """
    fa = np.asarray(f, dtype=float)
    bad = ~np.isfinite(fa) | (fa < 0.0)
    if np.any(bad):
        v = fa[bad].flat[0] if fa.ndim else fa
        raise ValueError(f"f must be finite and in [0, inf) Hz, got f = {float(v)!r}")
    s = 1j * _TWO_PI * fa
    h = np.ones_like(s)
    for (b0, b1, b2), (a0, a1, a2), _ in _wk_sections():
        h = h * (b0 + s * (b1 + s * b2)) / (a0 + s * (a1 + s * a2))
    mag = np.abs(h)
    return float(mag) if mag.ndim == 0 else mag


def _bilinear(
    b: tuple[float, float, float], a: tuple[float, float, float], w_warp: float, h: float
) -> tuple[tuple[float, float, float], tuple[float, float]]:
    """Digital biquad of an analog one by the bilinear transform pre-warped at ``w_warp`` (rad/s).

    s = k (1 - 1/z) / (1 + 1/z) with k = w_warp / tan(w_warp h / 2), so the digital response at
    w_warp equals the analog one there.  Returns ((B0, B1, B2), (A1, A2)) with A0 = 1.
    """
    k = w_warp / math.tan(0.5 * w_warp * h)
    k2 = k * k
    n0, n1, n2 = b[0] + b[1] * k + b[2] * k2, 2.0 * (b[0] - b[2] * k2), b[0] - b[1] * k + b[2] * k2
    d0, d1, d2 = a[0] + a[1] * k + a[2] * k2, 2.0 * (a[0] - a[2] * k2), a[0] - a[1] * k + a[2] * k2
    return (n0 / d0, n1 / d0, n2 / d0), (d1 / d0, d2 / d0)


def _biquad_df2t(bz: tuple[float, float, float], az: tuple[float, float], x: list[float]) -> list[float]:
    """Filter ``x`` through one digital biquad in direct form II transposed, starting at rest."""
    b0, b1, b2 = bz
    a1, a2 = az
    s1 = s2 = 0.0
    y = [0.0] * len(x)
    for n, xn in enumerate(x):
        yn = b0 * xn + s1
        s1 = b1 * xn - a1 * yn + s2
        s2 = b2 * xn - a2 * yn
        y[n] = yn
    return y


def _wk_filter(acc: np.ndarray, h: float) -> np.ndarray:
    """``acc`` sampled with step ``h`` (s) through the digital Wk cascade, initial state zero."""
    y = acc.tolist()  # python floats: a plain loop over them is several times faster than over numpy scalars
    for b, a, w_warp in _wk_sections():
        bz, az = _bilinear(b, a, w_warp, h)
        y = _biquad_df2t(bz, az, y)
    return np.asarray(y)


def wk_weighted_rms(t: ArrayLike, acc: ArrayLike, settle: float = 0.0) -> float:
    """ISO 2631-1:1997 Wk frequency-weighted r.m.s. acceleration a_w (m/s^2) of a vertical acceleration.

    ``acc`` is filtered in the time domain by the Wk weighting including its band limiting
    (0.4-100 Hz): each of the four analog sections (see :func:`wk_magnitude`) is turned into a
    digital biquad by the bilinear transform pre-warped at that section's pole frequency
    (0.4, 100, 12.5 and 3.35 Hz), so each corner lands exactly where the analog one is; elsewhere
    the frequency warping is of relative order (pi f / fs)^2 / 3, about 1e-4 at 50 Hz for
    fs = 10 kHz.  The sections are applied one after the other with a direct-form-II-transposed
    loop, starting from rest (zero state).  a_w is then the r.m.s. over the retained samples,
    i.e. sqrt(mean(a_w(t)^2)).

    The start-up transient of the filters (the 0.4 Hz high-pass rings down as exp(-1.78 t), so it
    takes about 4-5 s to fall below 1e-3) is *included* unless the caller trims it: ``settle``
    excludes the samples with t - t[0] < settle from the r.m.s. (the filters still run over them).

    Args:
        t: sample times (s), finite, strictly increasing and uniformly spaced (relative spread of
            the steps <= 1e-6), with a step below 1 / (2 f2) = 5 ms so the 100 Hz band limit is
            below the Nyquist frequency (accuracy near 100 Hz wants fs >= ~1 kHz); at least 2 samples.
        acc: acceleration (m/s^2) at ``t``; same length.
        settle: leading time (s) excluded from the r.m.s., finite, in [0, t[-1] - t[0]].

    Returns:
        a_w in m/s^2.
    """
    tt, aa = _time_and_signal(t, acc, "acc", uniform=True)
    h = (tt[-1] - tt[0]) / (tt.size - 1)
    h_max = 1.0 / (2.0 * WK_F2)
    if h >= h_max:
        raise ValueError(
            f"t must be sampled with a step below {h_max} s (the {WK_F2} Hz band limit under the Nyquist "
            f"frequency), got a step of {h:.6g} s"
        )
    duration = tt[-1] - tt[0]
    st = _scalar("settle", settle, 0.0, low_inclusive=True)
    if st > duration:
        raise ValueError(f"settle must be in [0, {duration:.6g}] s (the record length), got settle = {settle!r}")
    i0 = int(math.ceil(st / h - 1e-9))  # first sample with t - t[0] >= settle (to within 1e-9 step)
    y = _wk_filter(aa, h)
    return rms(y[i0:])
