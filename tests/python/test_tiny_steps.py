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
import sys
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

import ringtire_cosim as rc  # noqa: E402

H = 1e-4  # s: the default maxStep, one internal step per regular communication step
TINY = [1e-12, 5.7e-15, 1e-16, 5e-324]
LOAD = 2452.5  # N: RingTire's default load = (ms + mu) g of the default quarter car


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
    print(f"tiny step {tiny:g} s: hubFz changed by {change:.2e} of the load")
    # A time shift by `tiny` of a response below 400 Hz and a few hundred N: < 1e-10 of the
    # load; round-off adds ~1e-14.
    assert change < 1e-9


@pytest.mark.parametrize("tiny", TINY)
def test_a_hub_jump_before_a_tiny_step_acts_as_before_a_regular_step(tiny):
    base = {"baseFz": 100.0}
    jump = {"hubZ": 1e-6}
    regular = _scenario(rc.RINGTIRE_FMU, base, jump, None, ["hubFz"])
    run = _scenario(rc.RINGTIRE_FMU, base, jump, tiny, ["hubFz"])
    change = np.max(np.abs(run - regular)) / LOAD
    print(f"1 um hubZ jump, then a {tiny:g} s step: hubFz differs by {change:.2e} of the load from the jump "
          "followed by a regular step")
    # The jump acts where it is set (the sidewall springs' force pi R (kR + ktheta) * 1 um =
    # 4.2 N = 1.7e-3 of the load, and the dampers' impulse) in both runs, and the extrapolation
    # of the next steps is the same: what remains is the time shift by `tiny` (< 1e-10 of the
    # load) and round-off.
    assert change < 1e-9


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
    print(f"quarter car, tiny step {tiny:g} s, input change {force_change} N: "
          + ", ".join(f"{n} {r:.1e}" for n, r in zip(outputs, rel)) + " of their peaks")
    if force_change == 0.0:
        assert np.all(rel < 1e-9)
    else:
        # A force has no impulse: the change lands half a step earlier, nothing more (measured
        # in tests/dynamics.rs: exactly the half-step estimate, 1e-5..5e-5 of the peaks).
        assert np.all(rel < 1e-3)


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
    print(f"stop {stop} s: final step {steps[-1]:.3e} s changes hubFz by {last:.1e} of the load; "
          f"accumulated vs exact clock, before and 200 steps after it: {drift:.1e}")
    # The final step: the input changes by 100 N * 2 pi f * (final step) < 1e-8 N.
    assert last < 1e-9
    # Before it the clocks differ by round-off; after it by a time shift of the final step.
    assert drift < 1e-9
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
    print(f"coupled, accumulated vs exact clock over {n} steps: {drift:.1e} of the peaks")
    # The clocks differ by round-off (the accumulated one lags k h by up to 1e-14 s).
    assert drift < 1e-9
    # The final 5.7e-15 s step: no output of either FMU moves by more than the time shift.
    change = np.abs(rows[n + 1, :4] - rows[n, :4]) / peaks
    print(f"final step {steps[-1]:.2e} s: outputs change by {np.max(change):.1e} of their peaks")
    assert np.all(change < 1e-9)
