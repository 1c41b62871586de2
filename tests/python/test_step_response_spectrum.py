"""Step response of the hub force: its spectrum shows the ring's vertical modes.

A step of F = 100 N in baseFz (0 at t = 0 and F from t = h on, which the master hands the FMU
as the value 0 at t = 0 with the secant F / h: a linear ramp over the first communication step,
an effective step at t = h / 2) is applied to the lightly
damped tyre (alphaM = 10 1/s, betaK = 2e-5 s) for T = 1 s with communication and internal steps
of 1e-4 s (10^4 steps, ~0.15 s of run time).

Resolution: the FFT of N = T/h = 10^4 samples has bins of df = 1/T = 1 Hz.  The damped
response decays with rate zeta*omega >= alphaM/2 = 5 1/s for every mode, and the dominant
241 Hz mode (zeta ~ 1.9 %) decays with a time constant of ~36 ms, so the record holds the
complete transient and leakage is small; a one-sided (half-Hann) taper that is 1 at t = 0
and 0 at t = T removes the remaining discontinuity at the end of the record without
suppressing the start of the transient, where most of its energy is.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ringtire_fmu import DAMPING, ALPHA_M, BETA_K, local_maxima, ringtire_frf, run_inputs

STEP_FORCE = 100.0  # N
H = 1e-4  # s, communication step = maxStep (default)
DURATION = 1.0  # s
N_STEPS = int(round(DURATION / H))
F_MAX = 500.0  # Hz, upper end of the peak search ("below ~500 Hz")
N_PEAKS = 3


def newmark_frequency(f: float, dt: float) -> float:
    """Frequency at which the trapezoidal rule (Newmark beta = 1/4, gamma = 1/2) with step dt
    makes an undamped mode of frequency f oscillate: tan(pi f_d dt) = pi f dt.

    The period error is ~(2 pi f dt)^2 / 12 (documented: 0.5 % at 400 Hz for dt = 1e-4 s),
    i.e. 0.46 Hz at 241 Hz and 1.5 Hz at 361 Hz: as large as a bin, so the integrator's own
    mode frequencies are the ones the FFT peaks must match.
    """
    return math.atan(math.pi * f * dt) / (math.pi * dt)


@pytest.fixture(scope="module")
def step_run(module_fmus):
    inst = module_fmus.initialized(DAMPING, name="step")
    static = dict(
        zip(
            ["staticBaseU", "verticalStiffness"],
            inst.get_reals(["staticBaseU", "verticalStiffness"]),
        )
    )
    t, y = run_inputs(
        inst, H, N_STEPS, {"baseFz": lambda t: STEP_FORCE if t > 0.0 else 0.0}, ["hubFz", "baseU", "energy"]
    )
    return t, y, static


@pytest.fixture(scope="module")
def spectrum(step_run):
    t, y, _ = step_run
    hub_fz = y[1:, 0]  # the N = 10^4 samples t = h .. T: bins of exactly 1/T = 1 Hz
    x = hub_fz - hub_fz[-1]  # dynamic part about the final (static) value
    n = len(x)
    taper = np.cos(0.5 * np.pi * np.arange(n) / n) ** 2  # half-Hann: 1 at t = 0, 0 at t = T
    magnitude = np.abs(np.fft.rfft(x * taper)) * H  # ~ continuous Fourier transform, N s
    freqs = np.fft.rfftfreq(n, H)
    return freqs, magnitude, np.abs(np.fft.rfft(x)) * H


def largest_peaks(freqs, magnitude, count, f_max):
    idx = local_maxima(magnitude)
    idx = idx[freqs[idx] < f_max]
    return idx[np.argsort(magnitude[idx])[::-1][:count]]


def test_step_response_settles_at_the_static_solution(step_run, load):
    t, y, static = step_run
    hub_fz, base_u, energy = y[-1]
    # Statics: all of the extra base force reaches the hub; the base moves up (baseU is
    # positive outwards = down) by F / verticalStiffness; the stored energy is F^2 / (2 k).
    # After 1 s every mode has decayed by at least exp(-5) ~ 0.7 % of its (small) initial
    # amplitude and the slow ones are not excited in these outputs: measured deviations are
    # 1.4e-11 (hubFz), 3.6e-9 (baseU) and 7.2e-9 (energy, twice baseU's) relative; bounds
    # 5e-11, 1.5e-8 and 3e-8, which check verticalStiffness to 1.5e-8.
    assert hub_fz - load == pytest.approx(STEP_FORCE, rel=5e-11)
    k_z = static["verticalStiffness"]
    assert base_u - static["staticBaseU"] == pytest.approx(-STEP_FORCE / k_z, rel=1.5e-8)
    assert energy == pytest.approx(STEP_FORCE**2 / (2 * k_z), rel=3e-8)
    # The transient overshoots (an underdamped response): peak > 1.5 F above the load
    # (measured 1.85 F).
    assert np.max(y[:, 0]) - load > 1.5 * STEP_FORCE


def test_longitudinal_step_settles_at_longitudinal_stiffness(module_fmus, load):
    inst = module_fmus.initialized(DAMPING, name="step-x")
    k_x, w0 = inst.get_reals(["longitudinalStiffness", "staticBaseW"])
    _, y = run_inputs(
        inst, H, N_STEPS, {"baseFx": lambda _t: STEP_FORCE}, ["hubFx", "baseW", "hubFz"]
    )
    hub_fx, base_w, hub_fz = y[-1]
    # baseW is positive backwards: a forward force moves the base by -F / k_x.  The
    # longitudinal response still rings at ~2.5e-7 m peak-to-peak (1e-3 of the static value)
    # after 1 s; measured deviation 7.1e-5 relative, bound 3e-4.  hubFx carries the force
    # (measured 4.0e-9 relative; bound 2e-8); the vertical hub force is decoupled statically
    # (measured 7.9e-7 N off the load; bound 4e-6 N).
    assert base_w - w0 == pytest.approx(-STEP_FORCE / k_x, rel=3e-4)
    assert hub_fx == pytest.approx(STEP_FORCE, rel=2e-8)
    assert abs(hub_fz - load) < 4e-6


def test_hub_force_spectrum_peaks_at_ring_modes(spectrum, modes):
    freqs, magnitude, _ = spectrum
    df = freqs[1] - freqs[0]
    assert df == pytest.approx(1.0 / DURATION, rel=1e-12)  # measured exactly 1 Hz
    mode_f = np.array([m["frequency_hz"] for m in modes])
    assert mode_f.max() > F_MAX, "ringtire modes --count 20 must cover the search band"
    discrete_f = np.array([newmark_frequency(f, H) for f in mode_f])

    peaks = largest_peaks(freqs, magnitude, N_PEAKS, F_MAX)
    assert len(peaks) == N_PEAKS, f"expected {N_PEAKS} spectral peaks below {F_MAX} Hz"
    report = []
    for i in peaks:
        f_peak = freqs[i]
        j = int(np.argmin(np.abs(discrete_f - f_peak)))
        report.append(
            f"peak {f_peak:.1f} Hz (|X| = {magnitude[i]:.3g}): mode {mode_f[j]:.2f} Hz "
            f"(n = {modes[j]['wave_number']}), as integrated {discrete_f[j]:.2f} Hz"
        )
        # Tolerance: one bin (the peak of a sampled spectrum is within half a bin of the
        # true maximum) plus 1 Hz for the shift of the maximum of the damped, 1/f-weighted
        # step spectrum and for neighbouring modes (zeta*f ~ 4.5 Hz half-width at 241 Hz;
        # the shift of |H| maxima by damping is f zeta^2 < 0.2 Hz).  The comparison is with the
        # mode frequency as integrated by the trapezoidal rule (see newmark_frequency).
        # Measured 0.41, 0.64 and 0.31 Hz off (240, 327 and 360 Hz) against the 2 Hz bound,
        # which comes from the spectrum's resolution (above), not from an error estimate.
        assert abs(f_peak - discrete_f[j]) <= df + 1.0, "\n".join(report)
    print("\n".join(report))


def test_dominant_spectral_peak_is_the_frf_resonance(spectrum, cli_path):
    freqs, magnitude, magnitude_untapered = spectrum
    df = freqs[1] - freqs[0]
    frf = ringtire_frf(0.0, F_MAX, 0.1, alpha_m=ALPHA_M, beta_k=BETA_K)
    f_frf = np.array([p["frequency_hz"] for p in frf])
    h_frf = np.array([p["zz_abs"] * np.exp(1j * math.radians(p["zz_phase_deg"])) for p in frf])
    frf_peaks = local_maxima(np.abs(h_frf))
    f_res = f_frf[frf_peaks[np.argmax(np.abs(h_frf)[frf_peaks])]]

    dominant = largest_peaks(freqs, magnitude, 1, F_MAX)[0]
    f_dom = freqs[dominant]
    # The dominant FFT peak is the largest resonance of `ringtire frf` (same damping): within
    # a bin plus 1 Hz (see above) of the FRF's maximum, once the FRF frequency is mapped to
    # the trapezoidal rule's frequency.  Measured 0.34 Hz (240 Hz against 240.34 Hz).
    assert abs(f_dom - newmark_frequency(f_res, H)) <= df + 1.0, (
        f"dominant spectral peak {f_dom} Hz, FRF maximum {f_res} Hz"
    )

    # Quantitative check of the whole spectrum: the FMU's hub force for a base-force step of
    # F is F * h_step(t); its transient about the final value F has the Fourier transform
    # F (H(f) - 1) / (i 2 pi f).  Below 150 Hz the trapezoidal rule's frequency warping is
    # < 0.2 % and leakage of the fully decayed record is negligible (the untapered FFT is the
    # exact transform of the record): measured agreement 1e-5 .. 2.8e-3; bound 1 %.
    band = (freqs >= 5.0) & (freqs <= 150.0)
    predicted = STEP_FORCE * np.abs(np.interp(freqs[band], f_frf, h_frf.real)
                                    + 1j * np.interp(freqs[band], f_frf, h_frf.imag) - 1.0)
    predicted /= 2 * np.pi * freqs[band]
    ratio = magnitude_untapered[band] / predicted
    assert np.all(np.abs(ratio - 1.0) <= 0.01), (
        f"step spectrum vs FRF: ratio from {ratio.min():.5f} to {ratio.max():.5f}"
    )
    # And the resonance height: the trapezoidal rule (gamma = 1/2) adds no numerical
    # damping, so the peak of the sampled spectrum matches the FRF-predicted peak within the
    # half-bin sampling loss (< 1 % for a 9 Hz wide resonance) plus leakage; here the
    # integrated resonance (240.34 Hz) is 0.34 bin from the 240 Hz bin: measured -0.14 %,
    # bound 0.5 %.
    near = np.abs(f_frf - f_res) <= 5.0
    predicted_peak = np.max(STEP_FORCE * np.abs(h_frf[near] - 1.0) / (2 * np.pi * f_frf[near]))
    assert magnitude_untapered[dominant] == pytest.approx(predicted_peak, rel=0.005)
    print(
        f"dominant peak {f_dom:.1f} Hz vs FRF maximum {f_res:.1f} Hz "
        f"(as integrated {newmark_frequency(f_res, H):.2f} Hz); peak |X| "
        f"{magnitude_untapered[dominant]:.4f} vs FRF {predicted_peak:.4f} N s; "
        f"5-150 Hz ratio {ratio.min():.5f}..{ratio.max():.5f}"
    )
