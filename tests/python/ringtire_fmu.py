"""Shared helpers for the RingTire FMU acceptance suite (paths, loading, logging, loops).

Everything is located relative to this file: the repository root is two levels up
(``tests/python/ringtire_fmu.py`` -> ``<root>``).  Missing artefacts make the tests *fail*
with a message telling how to build them; they are never skipped.
"""

from __future__ import annotations

import json
import math
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import pytest
from fmpy import free, calloc
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Error,
)

REPO_ROOT = Path(__file__).resolve().parents[2]
FMU_PATH = REPO_ROOT / "target" / "fmu" / "RingTire.fmu"
CLI_PATH = REPO_ROOT / "target" / "release" / "ringtire"

FMU_BUILD_HINT = "build it with `cd {root} && cargo run -p fmu-build --release`"
CLI_BUILD_HINT = "build it with `cd {root} && cargo build --release -p ringtire-cli`"

# Light Rayleigh damping recommended by the FMU documentation for time-domain work
# (about 1.5 % of critical at 150 Hz; strong damping of the grid-scale modes).
ALPHA_M = 10.0  # 1/s
BETA_K = 2e-5  # s
DAMPING = {"alphaM": ALPHA_M, "betaK": BETA_K}

STATUS_LABELS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


def require_fmu() -> Path:
    if not FMU_PATH.is_file():
        pytest.fail(
            f"RingTire FMU not found at {FMU_PATH}; " + FMU_BUILD_HINT.format(root=REPO_ROOT),
            pytrace=False,
        )
    return FMU_PATH


def require_cli() -> Path:
    if not CLI_PATH.is_file():
        pytest.fail(
            f"ringtire command-line tool not found at {CLI_PATH}; "
            + CLI_BUILD_HINT.format(root=REPO_ROOT),
            pytrace=False,
        )
    return CLI_PATH


def ringtire_json(*args: str) -> list:
    """Runs ``ringtire <args> --json`` and returns the parsed JSON."""
    cli = require_cli()
    proc = subprocess.run(
        [str(cli), *args, "--json"], capture_output=True, text=True, timeout=120
    )
    if proc.returncode != 0:
        pytest.fail(
            f"`ringtire {' '.join(args)} --json` failed with exit code {proc.returncode}:\n"
            f"{proc.stderr}",
            pytrace=False,
        )
    return json.loads(proc.stdout)


def ringtire_modes(count: int = 20) -> List[dict]:
    return ringtire_json("modes", "--count", str(count))


def ringtire_frf(
    f_min: float, f_max: float, df: float, alpha_m: float = 0.0, beta_k: float = 0.0
) -> List[dict]:
    return ringtire_json(
        "frf",
        "--f-min", repr(float(f_min)),
        "--f-max", repr(float(f_max)),
        "--df", repr(float(df)),
        "--alpha-m", repr(float(alpha_m)),
        "--beta-k", repr(float(beta_k)),
    )


# --------------------------------------------------------------------------------------------
# Logging


@dataclass
class LogRecord:
    instance: str
    status: int
    category: str
    message: str

    def __str__(self) -> str:
        label = STATUS_LABELS[self.status] if 0 <= self.status < len(STATUS_LABELS) else self.status
        return f"[{label}] [{self.category}] {self.instance}: {self.message}"


class LogCapture:
    """An fmi2CallbackFunctions struct whose logger records every message.

    The FMU escapes '%' as '%%' (the message is a printf format for C loggers); the capture
    undoes that so assertions see the plain text.  The ctypes callback objects are kept as
    attributes so that they are not garbage collected while the FMU holds the pointers.
    """

    def __init__(self) -> None:
        self.records: List[LogRecord] = []
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self._alloc = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._free = fmi2CallbackFreeMemoryTYPE(free)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = self._alloc
        self.callbacks.freeMemory = self._free
        # stepFinished and componentEnvironment stay NULL (no asynchronous doStep).

    def _log(self, env, instance_name, status, category, message) -> None:
        def dec(b: Optional[bytes]) -> str:
            return "" if b is None else b.decode("utf-8", errors="replace")

        self.records.append(
            LogRecord(dec(instance_name), int(status), dec(category), dec(message).replace("%%", "%"))
        )

    def clear(self) -> None:
        self.records.clear()

    def errors(self) -> List[LogRecord]:
        return [r for r in self.records if r.status >= fmi2Error]

    def text(self) -> str:
        return "\n".join(str(r) for r in self.records)

    def error_text(self) -> str:
        return "\n".join(str(r) for r in self.errors())


# --------------------------------------------------------------------------------------------
# FMU instances


@dataclass
class Instance:
    """An instantiated FMU2Slave with its log capture and the model's value references."""

    slave: FMU2Slave
    log: LogCapture
    vr: Dict[str, int]
    types: Dict[str, str]
    freed: bool = False

    def set(self, values: Mapping[str, float]) -> None:
        """Sets variables by name, dispatching on their declared type."""
        for name, value in values.items():
            kind = self.types[name]
            if kind == "Real":
                self.slave.setReal([self.vr[name]], [float(value)])
            elif kind == "Integer":
                self.slave.setInteger([self.vr[name]], [int(value)])
            elif kind == "Boolean":
                self.slave.setBoolean([self.vr[name]], [bool(value)])
            elif kind == "String":
                self.slave.setString([self.vr[name]], [str(value)])
            else:  # pragma: no cover - every type of the model is above
                raise TypeError(f"unsupported type {kind} of {name}")

    def get(self, name: str):
        kind = self.types[name]
        if kind == "Real":
            return self.slave.getReal([self.vr[name]])[0]
        if kind == "Integer":
            return self.slave.getInteger([self.vr[name]])[0]
        if kind == "Boolean":
            return bool(self.slave.getBoolean([self.vr[name]])[0])
        raise TypeError(f"unsupported type {kind} of {name}")

    def get_reals(self, names: Sequence[str]) -> List[float]:
        return self.slave.getReal([self.vr[n] for n in names])

    def initialize(self, params: Optional[Mapping[str, float]] = None, start_time: float = 0.0) -> None:
        """setupExperiment (no stop time), parameters, enter/exit initialisation mode."""
        self.slave.setupExperiment(startTime=start_time)
        if params:
            self.set(params)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def free(self) -> None:
        if not self.freed:
            self.freed = True
            # FMU2Slave.freeInstance also dlclose()s its handle of the library; every
            # FMU2Slave object dlopen()ed it once, so the reference count stays balanced.
            self.slave.freeInstance()


class FmuFactory:
    """Creates log-capturing instances of the unzipped FMU and frees them at teardown."""

    def __init__(self, unzip_dir: str, model_description) -> None:
        self.unzip_dir = unzip_dir
        self.md = model_description
        self.vr = {v.name: v.valueReference for v in model_description.modelVariables}
        self.types = {v.name: v.type for v in model_description.modelVariables}
        self.start = {
            v.name: v.start for v in model_description.modelVariables if v.start is not None
        }
        self.instances: List[Instance] = []

    def slave(self, instance_name: str = "ringtire", guid: Optional[str] = None) -> FMU2Slave:
        """A loaded but not instantiated FMU2Slave (guid defaults to the model description's)."""
        return FMU2Slave(
            guid=self.md.guid if guid is None else guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )

    def new(self, instance_name: str = "ringtire", logging_on: bool = False) -> Instance:
        log = LogCapture()
        slave = self.slave(instance_name)
        slave.instantiate(callbacks=log.callbacks, loggingOn=logging_on)
        inst = Instance(slave=slave, log=log, vr=self.vr, types=self.types)
        self.instances.append(inst)
        return inst

    def initialized(self, params: Optional[Mapping[str, float]] = None, name: str = "ringtire") -> Instance:
        inst = self.new(name)
        inst.initialize(params)
        return inst

    def close(self) -> None:
        for inst in reversed(self.instances):
            try:
                inst.free()
            except Exception:  # pragma: no cover - teardown must go on
                pass
        self.instances.clear()


# --------------------------------------------------------------------------------------------
# Simulation loop with standard (FMI 2.0) input timing


def run_inputs(
    inst: Instance,
    h: float,
    n_steps: int,
    inputs: Mapping[str, Callable[[float], float]],
    outputs: Sequence[str] = ("hubFz",),
    t0: float = 0.0,
    secants: bool = True,
) -> Tuple[np.ndarray, np.ndarray]:
    """Steps ``n_steps`` communication steps of ``h`` from ``t0``.

    INPUT TIMING (FMI 2.0): the value set before ``doStep(t, h)`` is the input at t.  With
    ``secants`` the master also sets the derivative (s(t + h) - s(t)) / h, the secant to the next
    communication point, with ``fmi2SetRealInputDerivatives``: the FMU then follows s linearly
    between communication points, exactly as the library integrator driven by s does
    (``Integrator::advance``); without, it continues s by its ``inputExtrapolation``.
    ``n_steps`` doStep calls cost ~10 us each in fmpy plus ~4 us per internal step.

    Times are computed as t0 + k h (no accumulation of round-off) and every step is passed the
    same h.  Returns the times (n_steps + 1 points, including t0) and an array
    (n_steps + 1, len(outputs)) of the outputs at those communication points, read after the
    inputs at that point were set (the last point: after the last step, with s(t_n) set).
    """
    slave = inst.slave
    in_vrs = [inst.vr[n] for n in inputs]
    funcs = list(inputs.values())
    out_vrs = [inst.vr[n] for n in outputs]
    times = t0 + h * np.arange(n_steps + 1)
    result = np.empty((n_steps + 1, len(out_vrs)))
    for k in range(n_steps + 1):
        if in_vrs:
            now = [f(times[k]) for f in funcs]
            slave.setReal(in_vrs, now)
        result[k] = slave.getReal(out_vrs)
        if k == n_steps:
            break
        if in_vrs and secants:
            slope = [(f(times[k + 1]) - x) / h for f, x in zip(funcs, now)]
            slave.setRealInputDerivatives(in_vrs, [1] * len(in_vrs), slope)
        # The same h every step (not times[k+1] - times[k], which jitters by round-off): the
        # FMU caches its factorisation per internal step size, so a constant h keeps every
        # internal step bit-identical and runs reproducible.
        slave.doStep(times[k], h)
    return times, result


def expect_fmi_error(call: Callable[[], object]) -> FMICallException:
    """Runs ``call`` and asserts that it raises FMICallException with status fmi2Error."""
    with pytest.raises(FMICallException) as excinfo:
        call()
    assert excinfo.value.status == fmi2Error, (
        f"expected fmi2Error (3), got status {excinfo.value.status}: {excinfo.value}"
    )
    return excinfo.value


def fit_sine(t: np.ndarray, y: np.ndarray, f: float) -> Tuple[float, float, float]:
    """Least-squares fit y ~ c + a cos(wt) + b sin(wt).

    Returns (amplitude, phase_deg, rms_residual) with y - c ~ A sin(wt + phase): the phase is
    that of the response relative to a sin(wt) excitation (negative = lag).
    """
    w = 2.0 * math.pi * f
    basis = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    c, a, b = coef
    amplitude = math.hypot(a, b)
    phase = math.degrees(math.atan2(a, b))  # A sin(wt + p) = A sin p cos wt + A cos p sin wt
    residual = float(np.sqrt(np.mean((y - basis @ coef) ** 2)))
    return amplitude, phase, residual


def local_maxima(y: np.ndarray) -> np.ndarray:
    """Indices of strict interior local maxima of y."""
    return np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] > y[2:]))[0] + 1
