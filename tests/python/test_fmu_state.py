"""FMU state: get/set and serialize/deserialize reproduce a run bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ringtire_fmu import DAMPING, expect_fmi_error, run_inputs

H = 1e-3
OUTPUTS = ["hubFz", "hubFx", "baseU", "baseW", "energy"]


def forcing(t: float) -> float:
    # Both inputs moving (force and hub displacement) so that every part of the state is used:
    # ring displacement/velocity/acceleration, the previous input values (interpolation
    # start) and the hub velocity (betaK damping of the moving sidewall ends).
    return 100.0 * math.sin(2.0 * math.pi * 60.0 * t) + 30.0


def hub_motion(t: float) -> float:
    return 2e-4 * math.sin(2.0 * math.pi * 35.0 * t)


INPUTS = {"baseFz": forcing, "hubZ": hub_motion, "baseFx": lambda t: 20.0 * math.cos(300.0 * t)}


def advance(inst, t0, n, h=H):
    return run_inputs(inst, h, n, INPUTS, OUTPUTS, t0=t0)[1]


@pytest.fixture
def mid_run(fmus):
    """An instance 20 steps (0.02 s) into a forced run, with its state saved there."""
    inst = fmus.initialized(DAMPING, name="state")
    advance(inst, 0.0, 20)
    state = inst.slave.getFMUstate()
    yield inst, state
    if not inst.freed:
        inst.slave.freeFMUstate(state)


def test_get_and_set_state_reproduce_the_run_bit_for_bit(mid_run):
    inst, state = mid_run
    t0 = 20 * H
    at_save = inst.get_reals(OUTPUTS)
    first = advance(inst, t0, 30)
    assert np.ptp(first[:, 0]) > 50.0  # the run really moves (not a trivial comparison)
    inst.slave.setFMUstate(state)
    # Outputs are those of the saved communication point again, and the time is restored:
    # the next doStep must start from t0 (not from where the first continuation ended).
    assert inst.get_reals(OUTPUTS) == at_save
    second = advance(inst, t0, 30)
    assert np.array_equal(first, second), (
        f"max difference {np.max(np.abs(first - second))}"
    )
    # A state can be set more than once.
    inst.slave.setFMUstate(state)
    assert np.array_equal(advance(inst, t0, 30), first)


def test_values_only_runs_resume_with_their_extrapolation_history(fmus):
    """Without derivatives the FMU extrapolates each input from its values at the previous
    communication points (quadratic: the last two): a copied or serialized FMU state carries
    them, so that a values-only run resumes bit for bit, in the same or another instance."""
    def run(inst, t0, n):
        return run_inputs(inst, H, n, INPUTS, OUTPUTS, t0=t0, secants=False)[1]

    inst = fmus.initialized(DAMPING, name="values")
    run(inst, 0.0, 20)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    first = run(inst, 20 * H, 30)
    assert np.ptp(first[:, 0]) > 50.0
    inst.slave.setFMUstate(state)
    assert np.array_equal(run(inst, 20 * H, 30), first)
    other = fmus.initialized(DAMPING, name="values-other")
    restored = other.slave.deSerializeFMUstate(blob)
    other.slave.setFMUstate(restored)
    assert np.array_equal(run(other, 20 * H, 30), first)
    other.slave.freeFMUstate(restored)
    inst.slave.freeFMUstate(state)


def test_serialized_state_reproduces_the_run_bit_for_bit(mid_run, fmus):
    inst, state = mid_run
    t0 = 20 * H
    first = advance(inst, t0, 30)
    blob = inst.slave.serializeFMUstate(state)
    assert isinstance(blob, bytes) and len(blob) > 0
    # Serializing is deterministic and a deserialized state serializes to the same bytes.
    assert inst.slave.serializeFMUstate(state) == blob
    restored = inst.slave.deSerializeFMUstate(blob)
    assert inst.slave.serializeFMUstate(restored) == blob
    inst.slave.setFMUstate(restored)
    assert np.array_equal(advance(inst, t0, 30), first)
    inst.slave.freeFMUstate(restored)

    # Into another, freshly initialised instance of the same FMU (e.g. a restart from file).
    other = fmus.initialized(DAMPING, name="other")
    other.slave.setFMUstate(other.slave.deSerializeFMUstate(blob))
    assert np.array_equal(advance(other, t0, 30), first)


def corrupt_flip_middle(blob: bytes) -> bytes:
    b = bytearray(blob)
    b[len(b) // 2] ^= 0x10
    return bytes(b)


def corrupt_flip_last(blob: bytes) -> bytes:
    b = bytearray(blob)
    b[-1] ^= 0x01
    return bytes(b)


def corrupt_magic(blob: bytes) -> bytes:
    return b"X" + blob[1:]


CORRUPTIONS = {
    "one bit flipped in the payload": (corrupt_flip_middle, "corrupt"),
    "last byte changed": (corrupt_flip_last, "corrupt"),
    "wrong magic": (corrupt_magic, "magic"),
    "truncated by 8 bytes": (lambda b: b[:-8], "truncated"),
    "one byte appended": (lambda b: b + b"\0", None),
    "empty": (lambda b: b"", "truncated"),
}


@pytest.mark.parametrize("corruption", list(CORRUPTIONS), ids=list(CORRUPTIONS))
def test_corrupted_serialized_state_is_rejected(mid_run, corruption, load):
    inst, state = mid_run
    make, keyword = CORRUPTIONS[corruption]
    blob = inst.slave.serializeFMUstate(state)
    inst.log.clear()
    expect_fmi_error(lambda: inst.slave.deSerializeFMUstate(make(blob)))
    errors = inst.log.error_text()
    assert "fmi2DeSerializeFMUstate" in errors, inst.log.text()
    if keyword is not None:
        assert keyword in errors.lower(), errors
    # Recovery: reset, then a normal run.
    inst.slave.reset()
    inst.initialize(DAMPING)
    # At rest again: the load to the round-off of the stationary solve (measured exactly the
    # load; bound 1e-14 relative, see test_instances.py).
    assert inst.get("hubFz") == pytest.approx(load, rel=1e-14)
    y = advance(inst, 0.0, 5)
    assert np.all(np.isfinite(y)) and np.ptp(y[:, 0]) > 1.0


def test_set_state_leaves_the_error_state(mid_run):
    """After fmi2Error, fmi2SetFMUstate is allowed and brings back a usable instance."""
    inst, state = mid_run
    t0 = 20 * H
    first = advance(inst, t0, 10)
    expect_fmi_error(lambda: inst.slave.doStep(t0 + 10 * H, -H))
    expect_fmi_error(lambda: inst.slave.doStep(t0 + 10 * H, H))  # in the error state
    inst.slave.setFMUstate(state)
    assert np.array_equal(advance(inst, t0, 10), first)


def test_state_saved_right_after_initialisation(fmus, load):
    inst = fmus.initialized(DAMPING, name="t0")
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    first = advance(inst, 0.0, 10)
    inst.slave.setFMUstate(inst.slave.deSerializeFMUstate(blob))
    assert inst.get("hubFz") == load
    assert np.array_equal(advance(inst, 0.0, 10), first)


def advance_like_simulate_fmu(inst, t0, n, h=H):
    """Like ``advance`` but with the step sizes a typical master computes, h_k = t_{k+1} - t_k
    (fmpy's simulate_fmu does this): they jitter around h by round-off (~1e-16 relative)."""
    times = t0 + h * np.arange(n + 1)
    in_vrs = [inst.vr[name] for name in INPUTS]
    out_vrs = [inst.vr[name] for name in OUTPUTS]
    y = np.empty((n, len(OUTPUTS)))
    for k in range(n):
        inst.slave.setReal(in_vrs, [f(times[k + 1]) for f in INPUTS.values()])
        inst.slave.doStep(times[k], times[k + 1] - times[k])
        y[k] = inst.slave.getReal(out_vrs)
    return y




def test_serialized_state_bit_for_bit_with_round_off_step_jitter(mid_run):
    inst, state = mid_run
    t0 = 20 * H
    blob = inst.slave.serializeFMUstate(state)
    first = advance_like_simulate_fmu(inst, t0, 10)
    inst.slave.setFMUstate(inst.slave.deSerializeFMUstate(blob))
    second = advance_like_simulate_fmu(inst, t0, 10)
    assert np.array_equal(first, second), f"max difference {np.max(np.abs(first - second))}"


def test_a_state_of_another_model_is_refused_by_name(mid_run, tmp_path):
    """A real serialized state of QuarterCar.fmu (same layer, same format) fed to RingTire."""
    from pathlib import Path

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    qc = Path(__file__).resolve().parents[2] / "target" / "fmu" / "QuarterCar.fmu"
    assert qc.is_file(), f"{qc} not found: run `cargo run -p fmu-build --release`"
    md = read_model_description(str(qc))
    other = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(qc), unzipdir=str(tmp_path / "qc")),
                      modelIdentifier="QuarterCar", instanceName="qc")
    other.instantiate()
    other.setupExperiment(startTime=0.0)
    other.enterInitializationMode()
    other.exitInitializationMode()
    other.doStep(0.0, 1e-4)
    blob = other.serializeFMUstate(other.getFMUstate())
    other.terminate()
    other.freeInstance()

    inst, state = mid_run
    inst.log.clear()
    expect_fmi_error(lambda: inst.slave.deSerializeFMUstate(blob))
    errors = inst.log.error_text()
    assert "wrong model" in errors and "QuarterCar" in errors, errors
    # The instance's own state still restores.
    inst.slave.setFMUstate(state)
    y = advance(inst, 20 * H, 5)
    assert np.all(np.isfinite(y))
