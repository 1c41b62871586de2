"""Co-simulation of RingTire.fmu with QuarterCar.fmu (a quarter car on the rolling tyre).

Two masters of ``python/ringtire/cosim.py`` -- fmpy ``FMU2Slave`` instances stepped in Python
(Jacobi and Gauss-Seidel, values only or with input derivatives) and libcosim (``libcosimpy``,
its fixed-step Jacobi algorithm) -- are checked against each other and against the monolithic
reference ``ringtire coupled`` (the same ring and quarter car integrated as one system with the
same trapezoidal rule, the road interpolated linearly), which differs from a co-simulation only
by the coupling error.

Both FMUs take an input as its value at the communication point and continue it over the step
by their default quadratic extrapolation (``inputExtrapolation`` = 3) or by the derivatives a
master sets: the coupling error is then third order in the communication step (and 50x smaller
at 1e-4 s than with held inputs, ``inputExtrapolation`` = 1, which is first order), and the
paper's undamped ring coupled to the quarter car stays stable
(``test_the_undamped_ring_is_stable_in_cosimulation``).  The other runs keep the FMUs' default
light Rayleigh damping of the ring (alphaM = 10 1/s, betaK = 2e-5 s).

Runtime: about 15 s on 2 cores (an fmpy step of both FMUs costs ~20 us, a libcosim step ~100 us;
the monolithic reference ~12 us).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import List, Tuple

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

REPO = Path(__file__).resolve().parents[2]

from ringtire import cosim as rc  # noqa: E402

H = 1e-4  # s: the FMUs' default maxStep, one internal step per communication step
LOAD = 2452.5  # N: (ms + mu) g of the default quarter car = RingTire's default load
OMEGA = 100.0  # rad/s: road speed Omega R = 28.5 m/s
# The FMUs' defaults, spelled out: light damping of the ring (module docstring).
TYRE = {"Omega": OMEGA, "alphaM": 10.0, "betaK": 2e-5}

FLAT = rc.Scenario(road=rc.Road("flat"), duration=1.0, tyre=TYRE)
# The 10 mm, 0.2 m (1 - cos) bump 1 m down the road: hit at 35.1 ms, left at 42.1 ms; the peaks
# of hubFz and bodyAcc come at 39 and 41 ms.  3 s of free response follow for the body mode.
BUMP = rc.Scenario(road=rc.Road("bump", bump_height=0.01, bump_length=0.2, bump_start=1.0),
                   duration=3.0, tyre=TYRE)
BUMP_SHORT = BUMP.with_(duration=0.5)  # for the step-size study (the peaks are all in it)
# A 40 mm bump throws the wheel off the road (twice: 40 ms, then a 11 ms bounce).
LIFT_OFF = BUMP.with_(road=rc.Road("bump", bump_height=0.04, bump_length=0.2, bump_start=1.0),
                      duration=1.0)


@pytest.fixture(scope="module", autouse=True)
def artefacts():
    """Both FMUs and the CLI must exist: fail (never skip) with the command that builds them."""
    try:
        rc.require_fmu(rc.RINGTIRE_FMU)
        rc.require_fmu(rc.QUARTERCAR_FMU)
        rc.require_cli()
    except rc.MissingArtefactError as exc:
        pytest.fail(str(exc), pytrace=False)


class Runs:
    """Memoised runs, shared by the tests of this module."""

    def __init__(self) -> None:
        self._cache = {}

    def _get(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    def road(self, sc: rc.Scenario, h: float) -> np.ndarray:
        return self._get(("road", sc, h), lambda: rc.road_samples(sc, h)[1])

    def monolithic(self, sc: rc.Scenario, h: float) -> Tuple[rc.History, dict]:
        return self._get(("mono", sc, h), lambda: rc.monolithic(sc, h))

    def master(self, sc: rc.Scenario, h: float, master: str) -> rc.History:
        """`master`: libcosim, or an fmpy scheme (jacobi, gauss-seidel) with the suffix
        ``+derivatives`` (input derivatives set) or ``-nofeed`` (tyre.hubFz read after its step,
        as libcosim does)."""
        def make():
            road = self.road(sc, h)
            if master == "libcosim":
                return rc.run_libcosim(sc, h, road=road)
            scheme = master.split("+")[0].removesuffix("-nofeed")
            return rc.run_fmpy(sc, h, scheme=scheme, road=road, derivatives=master.endswith("+derivatives"),
                               feedthrough=not master.endswith("-nofeed"))

        return self._get((master, sc, h), make)


@pytest.fixture(scope="module")
def runs() -> Runs:
    return Runs()


MASTERS = ["jacobi", "gauss-seidel", "libcosim"]  # the first two: the fmpy master
DERIVATIVE_MASTERS = ["jacobi+derivatives", "gauss-seidel+derivatives"]


def held(sc: rc.Scenario) -> rc.Scenario:
    """The scenario with both FMUs holding their inputs over a step (inputExtrapolation = 1)."""
    return sc.with_(tyre={**sc.tyre, "inputExtrapolation": 1}, car={**sc.car, "inputExtrapolation": 1})


def airborne_intervals(hist: rc.History) -> List[Tuple[float, float]]:
    """(first, last) time of each run of consecutive samples with zero contact force."""
    mask = np.concatenate([[False], hist.airborne(), [False]]).astype(int)
    d = np.diff(mask)
    starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0] - 1
    return [(float(hist.time[a]), float(hist.time[b])) for a, b in zip(starts, ends)]


# ------------------------------------------------------------------------------------------------
# The road signal and the masters' timing


def test_the_road_comes_from_one_source(runs):
    """``ringtire road`` gives the road samples of ``ringtire coupled`` bit for bit, starting at
    the stationary level, and the bump sits where Omega R puts it."""
    for sc in (BUMP_SHORT, BUMP_SHORT.with_(road=rc.Road("random", road_class="B", seed=1))):
        t, z = rc.road_samples(sc, H)
        mono, _ = runs.monolithic(sc, H)
        assert np.array_equal(t, mono.time) and np.array_equal(z, mono.roadZ), sc.road
        assert z[0] == 0.0
    z = runs.road(BUMP_SHORT, H)
    t = H * np.arange(len(z))
    v = OMEGA * 0.285
    on = t[z > 0]
    # The first sample inside the bump is at most one step after its start, the last at most
    # one step before its end (measured +0.012 ms and -0.005 ms).
    assert 0.0 < on[0] - 1.0 / v <= H and -H <= on[-1] - 1.2 / v < 0.0, (on[0], on[-1])
    # The sample nearest the crest is 0.1 mm (of road) from it: measured 2.5e-6 below the
    # 10 mm height; bound 1e-5.
    assert z.max() == pytest.approx(0.01, rel=1e-5)


def test_libcosim_applies_an_override_to_the_next_step():
    """When a libcosim override takes effect, found by experiment.

    The road is a different random height every step (0.2 mm), so a one-step shift shows at
    once.  libcosim, given road[k] through the override manipulator after k ``step()`` calls
    (before the first one too, which also initialises the execution), matches the fmpy Jacobi
    master without feedthrough (libcosim's exchange) that sets road[k + shift] before
    doStep(t_k, h) to round-off for shift = 0 only, not for -1 or +1.  So an override set
    between steps is put on the FMU right before its next doStep(t_k, h): the input value at
    t_k under FMI timing.  Measured deviations (max over hubFz, hubZ, relative to the peak):
    1.9e-12 for shift 0 (bound 1e-11), 0.60 and 0.57 for -1 and +1 (threshold 1e-2).
    """
    n = 300
    sc = BUMP.with_(duration=n * H)
    rng = np.random.default_rng(7)
    road = np.concatenate([[0.0], 2e-4 * rng.uniform(-1.0, 1.0, n + 1)])  # samples 0 .. n + 1
    lc = rc.run_libcosim(sc, H, road=road[: n + 1])
    deviation = {}
    for shift in (-1, 0, 1):
        shifted = np.concatenate([[0.0], road[1 + shift : n + 1 + shift]])
        fm = rc.run_fmpy(sc, H, road=shifted, feedthrough=False)
        deviation[shift] = max(rc.relative_deviation(lc, fm, "hubFz", LOAD),
                               rc.relative_deviation(lc, fm, "hubZ"))
    print(f"\nlibcosim vs fmpy Jacobi (no feedthrough) with road[k + shift] before step k: {deviation}")
    assert deviation[0] < 1e-11, deviation
    assert deviation[-1] > 1e-2 and deviation[1] > 1e-2, deviation


# ------------------------------------------------------------------------------------------------
# At rest


@pytest.mark.parametrize("master", MASTERS)
def test_the_coupled_system_stays_at_static_equilibrium_at_rest(runs, master):
    """Flat road, no input, 1 s: the tyre's stationary wheel force equals the car's (ms + mu) g
    to round-off (the staggered scheme balances exactly), so nothing moves.  Measured: exactly
    0 for every state in all three masters (and in the monolithic reference).

    Bounds: the forces within 1e-14 of the load (2.5e-11 N), a few times the round-off of the
    stationary solve (1.3e-15 relative at 1500 N, test_instances.py), which another platform's
    sin/cos of the node angles may change; such an imbalance dF would move the wheel and the
    body by at most 2 dF / verticalStiffness = 7e-17 m and accelerate the wheel by dF / mu =
    6e-13 m/s^2 (the body, behind the suspension, far less): bounds 1e-15 m and 1e-13 m/s^2."""
    hist = runs.master(FLAT, H, master)
    assert hist.time[-1] == pytest.approx(1.0, abs=1e-12)  # t = k h (a missing step: 1e-4 s)
    assert np.max(np.abs(hist.hubZ)) <= 1e-15
    assert np.max(np.abs(hist.bodyZ)) <= 1e-15
    assert np.max(np.abs(hist.bodyAcc)) <= 1e-13
    assert np.max(np.abs(hist.hubFz - LOAD)) <= 1e-14 * LOAD
    assert np.max(np.abs(hist.contactForce - LOAD)) <= 1e-14 * LOAD


# ------------------------------------------------------------------------------------------------
# The 10 mm bump


def test_fmpy_and_libcosim_agree_on_the_bump(runs):
    """Same exchange (Jacobi, tyre.hubFz read after the step), same road samples at the same
    steps: the two masters agree to 1e-12 of the peaks over 3 s.  Measured 2.4e-13 (hubFz; the
    others 0.8e-13 .. 1.0e-13): round-off, since libcosim passes the FMUs t and h computed from
    integer nanoseconds, so h differs from 1e-4 in the last bits from step to step."""
    fm = runs.master(BUMP, H, "jacobi-nofeed")
    lc = runs.master(BUMP, H, "libcosim")
    dev = {name: rc.relative_deviation(lc, fm, name, LOAD if name in ("hubFz", "contactForce") else 0.0)
           for name in ("hubFz", "bodyAcc", "hubZ", "bodyZ", "contactForce")}
    print(f"\nlibcosim vs fmpy, max deviation / peak: {dev}")
    for name, d in dev.items():
        assert d <= 1e-12, (name, d)


@pytest.mark.parametrize("master", MASTERS + DERIVATIVE_MASTERS)
def test_bump_agrees_with_the_monolithic_reference(runs, master):
    """The whole histories of hubFz and bodyAcc within 0.1 % of their peaks of the monolithic
    system at 1e-4 s communication steps, and the peaks within 0.05 %.  Measured (reference
    peaks 5780.05 N, 1.8954 m/s2; deviations of hubFz / bodyAcc): values only, Jacobi 0.043 % /
    0.020 %, Gauss-Seidel 0.046 % / 0.022 %, libcosim 0.044 % / 0.025 %; with derivatives
    0.0083 % / 0.0045 % (Jacobi) and 0.0042 % / 0.0055 % (Gauss-Seidel); peaks within 0.011 %
    (bodyAcc, Gauss-Seidel).  The bounds are 2.2x (histories) and 4.5x (peaks) the worst.
    Before the FMUs followed FMI timing (issue 12) the Jacobi error was 2.6 % of the peak over
    the history and 0.75 % on it; holding the inputs gives 2.4 % / 3.5 % (see the next test), so
    0.1 % catches a lost extrapolation, a road set one step early or late or a wrong sign."""
    hist = runs.master(BUMP_SHORT, H, master)
    mono, summary = runs.monolithic(BUMP_SHORT, H)
    # History.summary computes the peaks as `ringtire coupled --json` does, from the same
    # doubles (measured: equal bit for bit).
    ref = mono.summary(LOAD)
    for key in ("peak_dynamic_hub_fz_n", "peak_body_acc_m_per_s2", "min_contact_force_n"):
        assert ref[key] == summary[key], key
    err = rc.peak_errors(hist, mono, LOAD)
    dev = {"hubFz": rc.relative_deviation(hist, mono, "hubFz", LOAD), "bodyAcc": rc.relative_deviation(hist, mono, "bodyAcc")}
    print(f"\n{master}: errors vs monolithic at h = {H}: peaks hubFz {err['hubFz']:+.4%}, bodyAcc "
          f"{err['bodyAcc']:+.4%}; histories {dev['hubFz']:.4%}, {dev['bodyAcc']:.4%} of the peaks")
    for key in ("hubFz", "bodyAcc"):
        assert abs(err[key]) <= 5e-4, (key, err)
        assert dev[key] <= 1e-3, (key, dev)


@pytest.mark.parametrize("master", ["jacobi", "gauss-seidel", "jacobi+derivatives", "gauss-seidel+derivatives", "held jacobi"])
def test_the_order_of_the_coupling_error(runs, master):
    """Halving the communication step (1e-4 -> 5e-5 s): the deviation from the monolithic run
    at the same step (so the integrator's own error cancels) falls by 1/8 with the quadratic
    extrapolation or with input derivatives (third order: both follow the inputs to O(h^3)),
    by 1/2 with held inputs (first order: the sample-and-hold delay h / 2).  Measured ratios
    (hubFz, bodyAcc): Jacobi 0.130, 0.126; Gauss-Seidel 0.130, 0.126; with derivatives 0.124,
    0.128 and 0.125, 0.127; held (Jacobi) 0.566, 0.487.  Asserted: 1/8 +- 0.02 (four times the
    worst deviation, 0.005) and 1/2 +- 0.15 (2.3 times the worst, 0.066)."""
    held_inputs = master.startswith("held ")
    sc = held(BUMP_SHORT) if held_inputs else BUMP_SHORT
    name = master.removeprefix("held ")
    dev = {}
    for h in (H, H / 2):
        mono, _ = runs.monolithic(sc, h)
        hist = runs.master(sc, h, name)
        dev[h] = (rc.relative_deviation(hist, mono, "hubFz", LOAD), rc.relative_deviation(hist, mono, "bodyAcc"))
    ratios = [b / a for a, b in zip(dev[H], dev[H / 2])]
    print(f"\n{master}: deviations at h = 1e-4: {dev[H][0]:.4%}, {dev[H][1]:.4%}; at 5e-5: "
          f"{dev[H / 2][0]:.4%}, {dev[H / 2][1]:.4%}; ratios {ratios[0]:.3f}, {ratios[1]:.3f}")
    lo, hi = (0.35, 0.65) if held_inputs else (0.105, 0.145)
    for r in ratios:
        assert lo <= r <= hi, ratios


# ------------------------------------------------------------------------------------------------
# Modes


T_FREE = 0.05  # s: the bump is left at 42.1 ms; from here on the response is free


def test_the_mode_estimator_recovers_the_monolithic_eigenvalues(runs):
    """Validates the estimator: the matrix-pencil fit of the *monolithic* free response
    (bodyZ over 3 s every 5 ms; hubZ over 0.4 s every 0.5 ms) reproduces the eigenvalues of
    the linearised coupled system from ``ringtire coupled --json`` (body 1.3734 Hz, zeta 0.261;
    wheel hop 17.655 Hz, zeta 0.113).  Measured (worst: the wheel hop): -1.0e-5 (frequency)
    and -2.0e-5 (damping ratio); the body mode -5.7e-8 and -1.1e-7.  Asserted 4e-5 and 1e-4.
    So what the next test measures is the co-simulation."""
    mono, summary = runs.monolithic(BUMP, H)
    for est, ref in zip(rc.body_and_wheel_hop_modes(mono, T_FREE), summary["modes"]):
        assert est.frequency_hz == pytest.approx(ref["frequency_hz"], rel=4e-5), (est, ref)
        assert est.damping_ratio == pytest.approx(ref["damping_ratio"], rel=1e-4), (est, ref)


@pytest.mark.parametrize("master", MASTERS)
def test_coupled_modes_from_the_cosimulation_match_the_eigenvalues(runs, master):
    """Body and wheel-hop modes estimated from the co-simulated free response after the bump
    match the monolithic system's eigenvalues: frequency |lambda| / 2 pi within 4e-5, damping
    ratio within 1.5e-4 (the estimator itself recovers the monolithic eigenvalues within 1.0e-5
    and 2.0e-5, previous test).  Measured at h = 1e-4: body 1.37343 Hz, 0.2611 in every master
    (-5.7e-8, -1.1e-7); wheel hop 17.6546 Hz vs 17.6547 Hz (worst -1.1e-5, libcosim), damping
    0.1126 vs 0.1126 (worst -3.7e-5, Jacobi).
    Before issue 12 (the FMUs saw their inputs one step late) the wheel hop came out at
    -0.02 % and its damping ratio at 0.1021 (-9.3 %) with Jacobi."""
    hist = runs.master(BUMP, H, master)
    _, summary = runs.monolithic(BUMP, H)
    for label, est, ref in zip(("body", "wheel hop"), rc.body_and_wheel_hop_modes(hist, T_FREE),
                               summary["modes"]):
        print(f"\n{master} {label}: {est.frequency_hz:.5f} Hz (eigenvalue {ref['frequency_hz']:.5f},"
              f" {est.frequency_hz / ref['frequency_hz'] - 1:+.4%}), damping ratio "
              f"{est.damping_ratio:.4f} (eigenvalue {ref['damping_ratio']:.4f}, "
              f"{est.damping_ratio / ref['damping_ratio'] - 1:+.2%})", end="")
        assert est.frequency_hz == pytest.approx(ref["frequency_hz"], rel=4e-5), label
        assert est.damping_ratio == pytest.approx(ref["damping_ratio"], rel=1.5e-4), label


def test_the_wheel_hop_damping_is_that_of_the_coupled_system(runs):
    """The coupling adds no damping of its own: the wheel-hop damping ratio of the Jacobi
    co-simulation (values only) is that of the eigenvalue within 1e-4 (measured -3.7e-5 at
    1e-4 s, -7e-6 at 5e-5 s).  With held inputs it is +7.4 % at 1e-4 s (-0.3 % at 5e-5 s)."""
    _, summary = runs.monolithic(BUMP_SHORT, H)
    zeta = summary["modes"][1]["damping_ratio"]
    for h in (H, H / 2):
        hist = runs.master(BUMP_SHORT, h, "jacobi")
        hop = rc.estimate_mode(hist.time, hist.hubZ, (5.0, 60.0), T_FREE, T_FREE + 0.4, 5e-4)
        print(f"\nh = {h:g}: wheel-hop damping ratio {hop.damping_ratio:.6f} vs eigenvalue {zeta:.6f} "
              f"({hop.damping_ratio / zeta - 1:+.2e})")
        assert abs(hop.damping_ratio / zeta - 1) <= 1e-4


def envelope(hist: rc.History, a: float, b: float) -> float:
    m = (hist.time >= a) & (hist.time < b)
    return float(np.max(np.abs(hist.hubFz[m] - LOAD)))


@pytest.mark.parametrize("master", MASTERS)
def test_the_undamped_ring_is_stable_in_cosimulation(runs, master):
    """The paper's undamped ring (alphaM = betaK = 0) on the quarter car: the co-simulation at
    1e-4 s decays like the monolithic system (peak dynamic hubFz 0.4-0.5 s over 0.1-0.2 s: 0.422
    monolithic; measured 0.408 Jacobi, 0.415 Gauss-Seidel, 0.407 libcosim, so within 0.015;
    bound 0.05) and stays within 1 % of its peak of it over the whole run (measured 0.43 %,
    0.23 %, 0.45 %).  With held inputs
    the Jacobi run grows instead (x2.3 over the same windows; before issue 12 the FMUs saw their
    inputs one step late and the Jacobi run stopped at 0.9 s with a node beyond R/2)."""
    undamped = BUMP_SHORT.with_(tyre={**TYRE, "alphaM": 0.0, "betaK": 0.0})
    cosim = runs.master(undamped, H, master)
    mono, _ = runs.monolithic(undamped, H)
    ratio, ref = envelope(cosim, 0.4, 0.5) / envelope(cosim, 0.1, 0.2), envelope(mono, 0.4, 0.5) / envelope(mono, 0.1, 0.2)
    dev = rc.relative_deviation(cosim, mono, "hubFz", LOAD)
    print(f"\nundamped {master}: envelope 0.1-0.2 s -> 0.4-0.5 s x{ratio:.3f} (monolithic x{ref:.3f}); "
          f"deviation {dev:.3%} of the peak")
    assert ratio < 1.0 and abs(ratio - ref) <= 0.05
    assert dev <= 0.01
    if master == "jacobi":
        held_run = runs.master(held(undamped), H, "jacobi")
        growth = envelope(held_run, 0.4, 0.5) / envelope(held_run, 0.1, 0.2)
        print(f"held inputs: x{growth:.2f}")
        assert growth > 1.5


# ------------------------------------------------------------------------------------------------
# Lift-off


@pytest.mark.parametrize("master", MASTERS)
def test_the_wheel_lifts_off_a_40_mm_bump_and_lands_again(runs, master):
    """40 mm bump: the wheel is thrown off the road right after the bump and bounces once more.

    * contactForce is never negative, and it is *exactly* zero while airborne, over contiguous
      intervals of samples (as many as in the monolithic run: 2; no chatter in and out of
      contact), each longer than 5 ms;
    * the first lift-off starts and ends within 2 steps of the monolithic one (measured: 42.4
      vs 42.5 ms, 82.0 ms both; before issue 12 it ended 0.4 ms late);
    * the total airborne time (zero-force samples times h, as ``ringtire coupled``) is within
      2 samples of the monolithic 50.5 ms (measured 50.6 ms, one sample, in every master;
      +6.1 % before issue 12);
    * the run goes on after touchdown: finite states, back in contact for the last 0.5 s,
      contact force within 0.5 % of the load and the wheel centre within 0.03 mm of its
      equilibrium at the end (1 s; measured -0.16 % and 0.008 mm).
    """
    hist = runs.master(LIFT_OFF, H, master)
    mono, summary = runs.monolithic(LIFT_OFF, H)
    assert np.isfinite(hist.array()).all()
    assert hist.time[-1] == pytest.approx(LIFT_OFF.duration, abs=1e-12)
    assert np.min(hist.contactForce) == 0.0  # reached, never below
    intervals, ref_intervals = airborne_intervals(hist), airborne_intervals(mono)
    print(f"\n{master}: airborne {hist.airborne_time() * 1e3:.1f} ms in {intervals}; monolithic "
          f"{summary['airborne_time_s'] * 1e3:.1f} ms in {ref_intervals}")
    assert len(ref_intervals) == 2
    assert len(intervals) == len(ref_intervals)
    for a, b in intervals:
        assert b - a >= 5e-3
        inside = (hist.time >= a) & (hist.time <= b)
        assert np.all(hist.contactForce[inside] == 0.0)
    (a, b), (ra, rb) = intervals[0], ref_intervals[0]
    assert abs(a - ra) <= 2 * H
    assert abs(b - rb) <= 2 * H
    assert hist.airborne_time() == pytest.approx(summary["airborne_time_s"], abs=2 * H)
    tail = hist.time >= LIFT_OFF.duration - 0.5
    assert np.all(hist.contactForce[tail] > 0.0)
    assert hist.contactForce[-1] == pytest.approx(LOAD, rel=5e-3)
    assert abs(hist.hubZ[-1]) <= 3e-5


def test_lift_off_is_the_same_in_both_masters_and_converges(runs):
    """The unilateral contact does not break the agreement of the masters with the same
    exchange (libcosim and fmpy Jacobi without feedthrough; measured 5.8e-13 of the peaks,
    hubFz, the others 0.9e-13 .. 3.1e-13: round-off as on the bump; bound 3e-12), and
    the airborne-time error falls with the step: Jacobi +0.2 % (one sample) at 1e-4 s, 0 at
    5e-5 s (monolithic 50.5 / 50.6 ms; +6.1 % and +3.3 % before issue 12)."""
    fm = runs.master(LIFT_OFF, H, "jacobi-nofeed")
    lc = runs.master(LIFT_OFF, H, "libcosim")
    for name in ("hubFz", "contactForce", "hubZ", "bodyAcc"):
        assert rc.relative_deviation(lc, fm, name, LOAD if name in ("hubFz", "contactForce") else 0.0) <= 3e-12
    assert np.array_equal(lc.airborne(), fm.airborne())
    err = {}
    for h in (H, H / 2):
        _, summary = runs.monolithic(LIFT_OFF, h)
        err[h] = runs.master(LIFT_OFF, h, "jacobi").airborne_time() / summary["airborne_time_s"] - 1
    print(f"\nairborne-time error (Jacobi): {err}")
    assert abs(err[H / 2]) < abs(err[H]) and abs(err[H]) <= 0.01


# ------------------------------------------------------------------------------------------------
# The QuarterCar FMU


def test_validate_quarter_car_fmu_reports_no_problems():
    problems = validate_fmu(str(rc.QUARTERCAR_FMU))
    assert problems == [], "fmpy.validate_fmu found problems:\n" + "\n".join(problems)


def test_quarter_car_declares_the_coupling_interface():
    md = read_model_description(str(rc.QUARTERCAR_FMU))
    assert md.fmiVersion == "2.0" and md.coSimulation.modelIdentifier == "QuarterCar"
    by_name = {v.name: v for v in md.modelVariables}
    assert [n for n, v in by_name.items() if v.causality == "input"] == ["hubFz"]
    assert [n for n, v in by_name.items() if v.causality == "output"] == [
        "hubZ", "bodyZ", "bodyAcc", "suspensionTravel",
    ]
    assert float(by_name["hubFz"].start) == LOAD
    for unknown in md.outputs:  # no direct feedthrough: no algebraic loop with RingTire
        assert unknown.dependencies == [], unknown.variable.name


def test_quarter_car_is_built_on_the_same_fmi_layer_as_ringtire():
    """QuarterCar uses the repository's FMI 2.0 layer (``fmi2/``, crate ``fmi2-cs``), not a
    copy of it: both model descriptions name the same generation tool (the layer), and the
    QuarterCar crate's sources hold only the model, its variable table and documentation
    prose -- no C ABI (no ``extern "C"``, ``#[no_mangle]`` or ``fmi2Instantiate``), which lives
    in the layer and is exported by the one-line ``export_fmi2!`` of the cdylib crate."""
    tools = {}
    for fmu in (rc.RINGTIRE_FMU, rc.QUARTERCAR_FMU):
        tools[fmu.stem] = read_model_description(str(fmu)).generationTool
    assert tools["RingTire"] == tools["QuarterCar"], tools
    assert re.search(r"\(fmi2-cs\)$", tools["QuarterCar"]), tools

    layer = REPO / "fmi2" / "src"
    assert any("fmi2Instantiate" in p.read_text() for p in layer.glob("*.rs")), \
        "the FMI layer itself must define fmi2Instantiate (else this test checks nothing)"
    model_dir = REPO / "fmu" / "quarter-car" / "src"
    sources = sorted(model_dir.glob("**/*.rs"))
    assert sources, model_dir
    for path in sources:
        text = path.read_text()
        for needle in ('extern "C"', "no_mangle", "fmi2Instantiate"):
            assert needle not in text, f"{path.relative_to(REPO)} contains {needle!r}"
    manifest = (REPO / "fmu" / "quarter-car" / "Cargo.toml").read_text()
    assert re.search(r'^fmi2-cs\s*=\s*\{\s*path\s*=\s*"\.\./\.\./fmi2"', manifest, re.M), manifest
    cdylib = (REPO / "fmu" / "quarter-car-cdylib" / "src" / "lib.rs").read_text()
    code = [line for line in cdylib.splitlines() if line.strip() and not line.strip().startswith("//")]
    assert code == ["fmi2_cs::export_fmi2!(quarter_car_fmu::QuarterCarModel);"], code


# ------------------------------------------------------------------------------------------------
# Errors of the module


def test_the_module_reports_missing_artefacts_and_fmu_errors(tmp_path):
    with pytest.raises(rc.MissingArtefactError, match="cargo run -p fmu-build --release"):
        rc.run_fmpy(FLAT, H, ringtire_fmu=tmp_path / "RingTire.fmu")
    with pytest.raises(ValueError, match="kContact"):  # checked against the declared range
        rc.run_libcosim(FLAT.with_(tyre={"kContact": -1.0}), H)
    # A value inside the declared range that the FMU rejects: the FMU's message is passed on.
    with pytest.raises(rc.CosimError, match=r"kContact.*outside the allowed range"):
        rc.run_fmpy(FLAT.with_(duration=0.01, tyre={"kContact": 0.0}), H)
    with pytest.raises(RuntimeError, match="ringtire coupled"):
        rc.monolithic(FLAT.with_(duration=0.01, tyre={"kContact": 0.0}), H)
    with pytest.raises(ValueError, match="does not divide"):
        rc.run_fmpy(FLAT.with_(duration=0.01), 3e-4)
