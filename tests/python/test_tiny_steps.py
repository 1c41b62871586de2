"""Communication steps far below maxStep, down to the smallest positive double (issue 11).

OMSimulator's floating-point clock (t += h, then a last step to the stop time) ends runs with a
step of 5.7e-15 to 9.4e-14 s.  Both FMUs must take any h > 0 calmly: a tiny step with no input
change changes nothing (the time stepping is exact as h -> 0), and an input set at a
communication point acts there (FMI timing: a wheel-centre jump is the impulse of the sidewall
dampers, a force change has none), whatever the length of the step that follows; the input
extrapolation does not count a vanishing step as an interval of its own.

The scenario of the issue: default parameters, 400 steps of 1e-4 s (baseFz = 100 N from step
100), optionally an input change, one tiny step, then 200 steps of 1e-4 s; compared with the run
without the tiny step (the same input change made before the next regular step instead).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]

from ringtire import cosim as rc  # noqa: E402

H = 1e-4  # s: the default maxStep, one internal step per regular communication step
TINY = [1e-12, 5.7e-15, 1e-16, 5e-324]
LOAD = 2452.5  # N: RingTire's default load = (ms + mu) g of the default quarter car
# Round-off floors of the comparisons below, relative to LOAD (RingTire's hubFz) and to the
# peaks of the quarter car's outputs: measured at most 1.0e-14 and 2e-15 where the time shift
# vanishes (5e-324 s) or is itself at round-off level (1e-16 s).
FLOOR_TYRE = 3e-14
FLOOR_CAR = 1e-14


def time_shift(y: np.ndarray, dt: float, scale) -> np.ndarray:
    """The change of the outputs y (rows every H) when shifted in time by dt, relative to
    ``scale``: the largest rate of change times dt (per column for a 2-d y)."""
    return np.max(np.abs(np.diff(y, axis=0)), axis=0) / H * dt / scale


def _slave(path: Path, name: str, params: Optional[Dict[str, float]] = None) -> "rc._Slave":
    s = rc._Slave(rc.load_fmu(path), name)
    s.initialize(params or {})
    return s


def _warnings(s: "rc._Slave") -> List[str]:
    """Log messages of status Warning or worse (the FMUs log nothing else here)."""
    return [m for m in s.messages if not m.startswith("[status 0]")]


def _scenario(path: Path, inputs: Dict[str, float], change: Dict[str, float], tiny: Optional[float],
              outputs: List[str]) -> np.ndarray:
    """The issue's scenario on one FMU; returns the outputs of the 200 steps after the change."""
    s = _slave(path, "fmu")
    try:
        slave = s.slave
        vin = s.vrs(list(inputs))
        vchange = s.vrs(list(change))
        vout = s.vrs(outputs)
        t = 0.0
        for k in range(400):
            if k == 100:
                slave.setReal(vin, list(inputs.values()))
            slave.doStep(t, H)  # fmpy raises on fmi2Error and worse
            t = (k + 1) * H
        slave.setReal(vchange, list(change.values()))
        if tiny is not None:
            slave.doStep(t, tiny)
            t += tiny
            assert all(math.isfinite(x) for x in slave.getReal(vout))
        rows = []
        for k in range(200):
            slave.doStep(t, H)
            t += H
            rows.append(slave.getReal(vout))
        assert _warnings(s) == [], _warnings(s)
        return np.array(rows)
    finally:
        s.close()


@pytest.mark.parametrize("tiny", TINY)
def test_a_tiny_step_changes_nothing_in_ringtire(tiny):
    base = {"baseFz": 100.0}
    plain = _scenario(rc.RINGTIRE_FMU, base, {}, None, ["hubFz"])
    run = _scenario(rc.RINGTIRE_FMU, base, {}, tiny, ["hubFz"])
    change = np.max(np.abs(run - plain)) / LOAD
    shift = float(time_shift(plain, tiny, LOAD)[0])
    print(f"tiny step {tiny:g} s: hubFz changed by {change:.2e} of the load (time shift {shift:.2e})")
    # What remains is the time shift by `tiny` of the response (2.4e-11 of the load for 1e-12 s;
    # measured 1.008 times it) and round-off (measured 6e-15 .. 7e-15 for 1e-16 s and 5e-324 s).
    assert change <= 2 * shift + FLOOR_TYRE


@pytest.mark.parametrize("tiny", TINY)
def test_a_hub_jump_before_a_tiny_step_acts_as_before_a_regular_step(tiny):
    base = {"baseFz": 100.0}
    jump = {"hubZ": 1e-6}
    regular = _scenario(rc.RINGTIRE_FMU, base, jump, None, ["hubFz"])
    run = _scenario(rc.RINGTIRE_FMU, base, jump, tiny, ["hubFz"])
    change = np.max(np.abs(run - regular)) / LOAD
    shift = float(time_shift(regular, tiny, LOAD)[0])
    print(f"1 um hubZ jump, then a {tiny:g} s step: hubFz differs by {change:.2e} of the load from the jump "
          f"followed by a regular step (time shift {shift:.2e})")
    # The jump acts where it is set (the sidewall springs' force pi R (kR + ktheta) * 1 um =
    # 4.2 N = 1.7e-3 of the load, and the dampers' impulse) in both runs, and the extrapolation
    # of the next steps is the same: what remains is the time shift by `tiny` (9e-11 of the load
    # for 1e-12 s; measured 0.75 times it) and round-off (measured 1.0e-14 for 5e-324 s).
    assert change <= 2 * shift + FLOOR_TYRE


@pytest.mark.parametrize("tiny", TINY)
@pytest.mark.parametrize("force_change", [0.0, 10.0])
def test_a_tiny_step_leaves_the_quarter_car_as_it_was(tiny, force_change):
    outputs = ["hubZ", "bodyZ", "bodyAcc", "suspensionTravel"]
    base = {"hubFz": LOAD + 100.0}
    change = {"hubFz": LOAD + 100.0 + force_change}
    plain = _scenario(rc.QUARTERCAR_FMU, base, change, None, outputs)
    run = _scenario(rc.QUARTERCAR_FMU, base, change, tiny, outputs)
    peak = np.max(np.abs(plain), axis=0)
    rel = np.max(np.abs(run - plain), axis=0) / peak
    shift = time_shift(plain, tiny, peak)
    print(f"quarter car, tiny step {tiny:g} s, input change {force_change} N: "
          + ", ".join(f"{n} {r:.1e}" for n, r in zip(outputs, rel)) + " of their peaks; time shift "
          + ", ".join(f"{r:.1e}" for r in shift))
    # With or without the force change (FMI timing: the new value acts from the communication
    # point in both runs, and the extrapolation does not count the tiny step): the time shift
    # by `tiny` (up to 5.6e-11 of the peak for 1e-12 s; measured 0.96 .. 1.00 times it) and
    # round-off (measured 0 for 5e-324 s, 2e-15 beyond the shift for 1e-16 s).
    assert np.all(rel <= 2 * shift + FLOOR_CAR), (rel, shift)


# ------------------------------------------------------------------------------------------------
# The OMSimulator clock: t += h in floating point, then a final step to the stop time.


def _clock(stop: float, h: float = H) -> List[float]:
    """The communication steps of a master that accumulates its time: t += h while t < stop,
    the last step min(h, stop - t)."""
    steps, t = [], 0.0
    while t < stop:
        steps.append(min(h, stop - t))
        t += steps[-1]
    return steps


@pytest.mark.parametrize("stop", [0.2, 1.0])
def test_the_omsimulator_clock_on_ringtire(stop):
    """A 150 Hz base force with the accumulated clock to `stop`, then 200 more steps (a master
    that goes on after a stop at an event): the same outputs as with the exact clock t_k = k h."""
    steps = _clock(stop)
    n = len(steps) - 1
    assert steps[-1] < 1e-13 and all(s == H for s in steps[:-1]), steps[-3:]
    f = 150.0

    def run(clock: List[float]) -> np.ndarray:
        s = _slave(rc.RINGTIRE_FMU, "tyre")
        try:
            vin, vout = s.vrs(["baseFz"]), s.vrs(["hubFz", "baseU", "energy"])
            t, rows = 0.0, []
            for h in clock:
                # FMI timing, values only: the value at t (the default quadratic extrapolation
                # continues it over the step).
                s.slave.setReal(vin, [100.0 * math.sin(2 * math.pi * f * t)])
                s.slave.doStep(t, h)
                t += h
                rows.append(s.slave.getReal(vout))
            assert _warnings(s) == [], _warnings(s)
            return np.array(rows)
        finally:
            s.close()

    accumulated = run(steps + [H] * 200)
    exact = run([H] * (n + 200))  # t_k = k h, no tiny step
    last = abs(accumulated[n, 0] - accumulated[n - 1, 0]) / LOAD
    drift = np.max(np.abs(np.delete(accumulated[:, 0], n) - exact[:, 0])) / LOAD
    shift = float(time_shift(exact[:, :1], steps[-1], LOAD)[0])
    print(f"stop {stop} s: final step {steps[-1]:.3e} s changes hubFz by {last:.1e} of the load; "
          f"accumulated vs exact clock, before and 200 steps after it: {drift:.1e} (time shift {shift:.1e})")
    # The final step moves hubFz by its rate times the step, at most `shift` (measured 0.58 of
    # it for either stop: 3.5e-13 and 5.7e-12 of the load).
    assert last <= 2 * shift + FLOOR_TYRE
    # Before it the clocks differ by round-off; after it by a time shift of the final step
    # (measured as `last`).
    assert drift <= 2 * shift + FLOOR_TYRE
    assert np.all(np.isfinite(accumulated))


def test_the_omsimulator_clock_on_ringtire_coupled_to_quartercar():
    """Jacobi coupling over the 10 mm bump with the accumulated clock ending with a 5.7e-15 s
    step (the defect of issue 11: hubFz = -1.1e11 N), exchanged as run_fmpy does (FMI timing:
    the tyre gets road and hubZ at t_k, the car the tyre's hubFz read after that): the same
    histories as with the exact clock, and the final step changes nothing of either FMU."""
    stop = 0.2
    steps = _clock(stop)
    n = len(steps) - 1
    scenario = rc.Scenario(road=rc.Road("bump", bump_height=0.01, bump_length=0.2, bump_start=1.0),
                           duration=stop, tyre={"alphaM": 10.0, "betaK": 2e-5})
    road = rc.road_samples(scenario, H)[1]
    assert len(road) == n + 1
    reference = rc.run_fmpy(scenario, H, road=road)  # t_k = k h, no final step
    tyre = _slave(rc.RINGTIRE_FMU, "tyre", scenario.tyre_parameters())
    car = _slave(rc.QUARTERCAR_FMU, "car", scenario.car_parameters())
    try:
        t_out, c_out = tyre.vrs(["hubFz", "contactForce"]), car.vrs(["hubZ", "bodyZ", "bodyAcc"])
        t_in, c_in = tyre.vrs(["roadZ", "hubZ"]), car.vrs(["hubFz"])
        zu, zs, acc = car.slave.getReal(c_out)
        rows, t = [], 0.0
        for k, h in enumerate(steps + [None]):
            tyre.slave.setReal(t_in, [road[min(k, n)], zu])
            fz, cf = tyre.slave.getReal(t_out)
            rows.append((fz, zu, zs, acc, cf))
            if h is None:
                break
            car.slave.setReal(c_in, [fz])
            tyre.slave.doStep(t, h)
            car.slave.doStep(t, h)
            t += h
            zu, zs, acc = car.slave.getReal(c_out)
        assert _warnings(tyre) == [] and _warnings(car) == []
    finally:
        tyre.close()
        car.close()
    rows = np.array(rows)  # at t_0 .. t_n (accumulated) and at the stop time after the final step
    assert np.all(np.isfinite(rows))
    ref = np.column_stack([reference.hubFz, reference.hubZ, reference.bodyZ, reference.bodyAcc])
    peaks = np.max(np.abs(ref - [LOAD, 0.0, 0.0, 0.0]), axis=0)
    drift = np.max(np.abs(rows[: n + 1, :4] - ref) / peaks)
    lag = float(np.max(np.abs(np.cumsum(steps[:-1]) - H * np.arange(1, n + 1))))
    lag_shift = float(np.max(time_shift(ref, lag, peaks)))
    print(f"coupled, accumulated vs exact clock over {n} steps: {drift:.1e} of the peaks (the clock lags "
          f"by up to {lag:.1e} s: time shift {lag_shift:.1e})")
    # The clocks differ by round-off: the accumulated one lags k h by up to 5.7e-15 s, which
    # shifts the fastest output (hubFz) by 3.5e-12 of its peak; measured 7.6e-13.
    assert drift <= lag_shift + FLOOR_CAR
    # The final 5.7e-15 s step: no output of either FMU moves by more than its time shift
    # (measured 0.74 .. 1.0 times the shift at the largest rate of the last 20 steps).
    change = np.abs(rows[n + 1, :4] - rows[n, :4]) / peaks
    shift = time_shift(ref[-20:], steps[-1], peaks)
    print(f"final step {steps[-1]:.2e} s: outputs change by {np.max(change):.1e} of their peaks "
          f"(time shift {np.max(shift):.1e})")
    assert np.all(change <= 2 * shift + FLOOR_CAR), (change, shift)
