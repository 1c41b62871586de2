"""Co-simulation of the RingTire tyre with the QuarterCar suspension (FMI 2.0 Co-Simulation).

The two FMUs of this repository are coupled through the wheel centre::

    road ──roadZ──> RingTire ──hubFz──> QuarterCar
                       ^                    │
                       └───────hubZ─────────┘

RingTire runs in road mode (Integer parameter ``contact`` = 2: a contact spring/damper between the
base node and the road, which cannot pull), QuarterCar is a sprung and an unsprung mass on a
suspension spring and damper.  This module provides

* paths of the artefacts (located relative to this file) and clear errors when one is missing
  (:class:`MissingArtefactError`, with the command that builds it);
* :func:`load_fmu`: the model description, value references and an extracted copy of an FMU;
* the road signal from the ``ringtire road`` command line (:func:`road_samples`): the *one* source
  of road heights, also used by the monolithic reference (:func:`monolithic`, ``ringtire coupled``,
  the same ring and quarter car integrated as one system with the same trapezoidal rule);
* two co-simulation masters that return the same :class:`History` (time, roadZ, hubFz, hubZ,
  bodyZ, bodyAcc, contactForce at the communication points t_k = k h):

  - :func:`run_fmpy`: fmpy ``FMU2Slave`` instances stepped by this module, Jacobi or Gauss-Seidel;
  - :func:`run_libcosim`: libcosim (``libcosimpy``) with its fixed-step (Jacobi) algorithm;

* :func:`matrix_pencil` / :func:`estimate_mode`: modal parameters from a free response.

INPUT TIMING.  Both FMUs follow FMI 2.0: the value of an input set before ``fmi2DoStep(t, h)``
is the input at t, and over the step each FMU continues it by the derivatives set with
``fmi2SetRealInputDerivatives`` (both FMUs have ``canInterpolateInputs``) or, without them, by its
``inputExtrapolation`` parameter (default: held).  A known signal s(t) such as the road is set to
s(t_k) before ``doStep(t_k, h)``, with its secant (s(t_k+1) - s(t_k)) / h as derivative if the
master wants the FMU to follow it linearly.  RingTire's hub force depends on hubZ at once (the
sidewall springs; declared in ModelStructure), so the masters here set the tyre's hubZ first and
read its hubFz after that.  The coupling signals of a Jacobi master are known at t_k only, which
makes the co-simulation first order in h; Gauss-Seidel (car first) gives the tyre the car's
wheel over the whole step (as the derivative) and roughly halves the error.

The monolithic reference integrates both with the road interpolated linearly between its
samples, so with communication step h <= maxStep (1e-4 s, one internal step per communication
step) the difference between the co-simulation and ``ringtire coupled --dt h`` is the coupling
error (and, without derivatives, the held road).

Run the examples with ``./scripts/cosim``; the tests are ``tests/python/test_cosim.py``.
"""

from __future__ import annotations

import atexit
import csv
import json
import math
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
RINGTIRE_FMU = ROOT / "target" / "fmu" / "RingTire.fmu"
QUARTERCAR_FMU = ROOT / "target" / "fmu" / "QuarterCar.fmu"
CLI = ROOT / "target" / "release" / "ringtire"

FMU_BUILD = "cd {root} && cargo run -p fmu-build --release"
CLI_BUILD = "cd {root} && cargo build --release -p ringtire-cli"

#: Columns of a :class:`History` (and of the CSV files): those of ``ringtire coupled --csv``.
COLUMNS = ("time", "roadZ", "hubFz", "hubZ", "bodyZ", "bodyAcc", "contactForce")

#: RingTire's road mode (Integer parameter ``contact``).
CONTACT_ROAD = 2
#: RingTire's footprint contact on its own road.
CONTACT_FOOTPRINT = 3

#: The FMU parameters the monolithic reference understands: ``ringtire coupled`` takes each as
#: the flag ``--<name>`` (``scheme`` and ``nonlinear`` are translated below).
TYRE_FLAGS = frozenset({
    "E", "rho", "R", "thickness", "width", "nu", "kR", "kTheta", "pressure", "Omega", "load", "nodes",
    "alphaM", "betaK", "kContact", "cContact", "kFootprint", "cFootprint", "contactPoints",
})
#: FMU parameters of the co-simulation interface only (how an input is continued between
#: communication points): the monolithic reference has no communication steps.
INTERFACE_ONLY = frozenset({"inputExtrapolation"})
CAR_FLAGS = {"ms": "--ms", "mu": "--mu", "ks": "--ks", "cs": "--cs", "g": "--gravity"}
#: Defaults of the quarter car (its model description's start values), for the static load.
CAR_DEFAULTS = {"ms": 210.0, "mu": 40.0, "g": 9.81}


class MissingArtefactError(FileNotFoundError):
    """An FMU or the command-line tool has not been built (the message says how to build it)."""


class CosimError(RuntimeError):
    """A co-simulation failed (an FMU call returned an error, or libcosim failed a step)."""


class RunTimeout(CosimError):
    """A co-simulation passed its wall-clock deadline and was stopped between two steps."""


def require_fmu(path: Path) -> Path:
    path = Path(path)
    if not path.is_file():
        raise MissingArtefactError(
            f"FMU not found: {path}; build it with `{FMU_BUILD.format(root=ROOT)}`"
        )
    return path


def require_cli() -> Path:
    if not CLI.is_file():
        raise MissingArtefactError(
            f"ringtire command-line tool not found: {CLI}; build it with `{CLI_BUILD.format(root=ROOT)}`"
        )
    return CLI


# ------------------------------------------------------------------------------------------------
# Scenarios


@dataclass(frozen=True)
class Road:
    """A road of the ``ringtire road`` / ``ringtire coupled`` command line.

    ``kind`` is ``flat``, ``bump`` (a 1 - cos bump of ``bump_height`` over ``bump_length``,
    starting ``bump_start`` metres down the road) or ``random`` (ISO 8608 class ``road_class``,
    realisation ``seed``, faded in over ``fade`` metres).  Lengths are in metres along the road,
    sampled at x = Omega R t.
    """

    kind: str = "bump"
    bump_height: float = 0.01
    bump_length: float = 0.2
    bump_start: float = 1.0
    road_class: str = "B"
    seed: int = 1
    fade: float = 2.0

    def cli_args(self) -> List[str]:
        args = ["--road", self.kind]
        if self.kind == "bump":
            args += [f"--bump-height={float(self.bump_height)!r}",
                     f"--bump-length={float(self.bump_length)!r}",
                     f"--bump-start={float(self.bump_start)!r}"]
        elif self.kind == "random":
            args += [f"--road-class={self.road_class}", f"--seed={int(self.seed)}",
                     f"--fade={float(self.fade)!r}"]
        elif self.kind != "flat":
            raise ValueError(f"unknown road kind {self.kind!r} (flat, bump or random)")
        return args


@dataclass(frozen=True)
class Scenario:
    """A co-simulation scenario: the road, the simulated time and the parameters of both FMUs.

    ``tyre`` and ``car`` map FMU parameter names to values (FMU defaults for the rest; RingTire's
    ``contact`` is the road mode, 2, unless ``tyre`` sets it: 3, the footprint on the tyre's own
    road, with ``road`` flat here).  When the car's ``ms``, ``mu`` or ``g`` are
    given and the tyre's ``load`` is not, the tyre's load is set to the car's static wheel force
    (ms + mu) g, so that the coupled system starts in equilibrium.
    """

    road: Road = field(default_factory=Road)
    duration: float = 0.5
    tyre: Mapping[str, float] = field(default_factory=dict)
    car: Mapping[str, float] = field(default_factory=dict)

    def __hash__(self) -> int:  # the parameter mappings are compared by value
        return hash((self.road, self.duration, tuple(sorted(self.tyre.items())),
                     tuple(sorted(self.car.items()))))

    def with_(self, **changes) -> "Scenario":
        return replace(self, **changes)

    def tyre_parameters(self) -> Dict[str, float]:
        params = dict(self.tyre)
        # The road mode, unless the scenario asks for the footprint (contact = 3, whose road is
        # the tyre's own road parameters: the master's roadZ is then unused, zero).
        params.setdefault("contact", CONTACT_ROAD)
        if "load" not in params and any(k in self.car for k in CAR_DEFAULTS):
            c = {**CAR_DEFAULTS, **self.car}
            params["load"] = (c["ms"] + c["mu"]) * c["g"]
        return params

    def car_parameters(self) -> Dict[str, float]:
        return dict(self.car)

    @property
    def load(self) -> float:
        """The static wheel force (N): the tyre's load."""
        c = {**CAR_DEFAULTS, **self.car}
        return float(self.tyre_parameters().get("load", (c["ms"] + c["mu"]) * c["g"]))

    def steps(self, step: float) -> int:
        """Number of communication steps of ``step`` in ``duration`` (must divide it)."""
        n = int(round(self.duration / step))
        if n < 1 or abs(n * step - self.duration) > 1e-9 * self.duration:
            raise ValueError(f"step {step} s does not divide the duration {self.duration} s")
        return n

    def cli_model_args(self) -> List[str]:
        """Flags of ``ringtire coupled`` for the tyre and car parameters of this scenario."""
        args: List[str] = []
        params = self.tyre_parameters()
        if int(params["contact"]) == CONTACT_FOOTPRINT:
            # The footprint on a road file: `ringtire coupled --footprint-road FILE`.
            if int(params.get("road", 1)) != 7 or not Path(str(params.get("roadFile", ""))).is_absolute():
                raise ValueError("the monolithic reference of the footprint (contact = 3) takes road = 7 "
                                 "with an absolute roadFile")
            args += ["--footprint-road", str(params["roadFile"])]
        for name, value in params.items():
            if name in ("contact", "road", "roadFile") or name in INTERFACE_ONLY:
                continue
            if name == "scheme":
                args += ["--scheme", {1: "staggered", 2: "collocated"}[int(value)]]
            elif name == "nonlinear":
                if not value:
                    args.append("--linear")
            elif name in TYRE_FLAGS:
                v = str(int(value)) if name in ("nodes", "contactPoints") else repr(float(value))
                args.append(f"--{name}={v}")
            else:
                raise ValueError(f"tyre parameter {name!r} has no counterpart in `ringtire coupled`")
        for name, value in self.car.items():
            if name in INTERFACE_ONLY:
                continue
            if name not in CAR_FLAGS:
                raise ValueError(f"car parameter {name!r} has no counterpart in `ringtire coupled`")
            args.append(f"{CAR_FLAGS[name]}={float(value)!r}")
        return args

    def cli_road_args(self) -> List[str]:
        """Flags of ``ringtire road``: the road and the road speed (Omega, R)."""
        args = self.road.cli_args()
        for name in ("Omega", "R"):
            if name in self.tyre:
                args.append(f"--{name}={float(self.tyre[name])!r}")
        return args


# ------------------------------------------------------------------------------------------------
# Time histories


@dataclass
class History:
    """Time histories at the communication points t_k = k h, k = 0 .. n (SI units).

    ``roadZ`` is the road height at t_k (the value set on the tyre at t_k),
    ``hubFz`` the tyre's force on the wheel centre (= load at rest), ``hubZ`` and ``bodyZ`` the
    displacements from static equilibrium (up), ``bodyAcc`` the body acceleration and
    ``contactForce`` the road contact force (>= 0, zero while airborne).
    """

    time: np.ndarray
    roadZ: np.ndarray
    hubFz: np.ndarray
    hubZ: np.ndarray
    bodyZ: np.ndarray
    bodyAcc: np.ndarray
    contactForce: np.ndarray
    label: str = ""

    @classmethod
    def from_array(cls, data: np.ndarray, label: str = "") -> "History":
        data = np.asarray(data, dtype=float)
        return cls(*(data[:, i].copy() for i in range(len(COLUMNS))), label=label)

    def array(self) -> np.ndarray:
        return np.column_stack([getattr(self, c) for c in COLUMNS])

    @property
    def step(self) -> float:
        return float(self.time[1] - self.time[0])

    def to_csv(self, path: Path) -> Path:
        """Writes the columns :data:`COLUMNS` with full precision (``repr``) to ``path``."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(COLUMNS)
            for row in self.array():
                w.writerow([repr(float(x)) for x in row])
        return path

    @classmethod
    def from_csv(cls, path: Path, label: str = "") -> "History":
        with Path(path).open() as f:
            header = f.readline().strip().split(",")
        if tuple(header) != COLUMNS:
            raise ValueError(f"{path}: columns {header}, expected {list(COLUMNS)}")
        return cls.from_array(np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2), label)

    def airborne(self) -> np.ndarray:
        """Mask of the samples with zero contact force."""
        return self.contactForce == 0.0

    def airborne_time(self) -> float:
        """Samples with zero contact force times the step (the definition of ``ringtire coupled``)."""
        return float(np.count_nonzero(self.airborne()) * self.step)

    def summary(self, load: float) -> Dict[str, float]:
        """Peaks with the key names of ``ringtire coupled --json``."""
        return {
            "peak_dynamic_hub_fz_n": float(np.max(np.abs(self.hubFz - load))),
            "peak_body_acc_m_per_s2": float(np.max(np.abs(self.bodyAcc))),
            "peak_hub_z_m": float(np.max(np.abs(self.hubZ))),
            "min_contact_force_n": float(np.min(self.contactForce)),
            "airborne_time_s": self.airborne_time(),
        }


def relative_deviation(a: History, b: History, name: str, offset: float = 0.0) -> float:
    """max_k |a_k - b_k| / max_k |b_k - offset|: the deviation of a time history relative to
    the peak of the other (``offset`` = load for hubFz)."""
    x, y = getattr(a, name), getattr(b, name)
    if x.shape != y.shape or not np.allclose(a.time, b.time, rtol=0, atol=1e-12):
        raise ValueError(f"histories {a.label!r} and {b.label!r} are not on the same time grid")
    return float(np.max(np.abs(x - y)) / np.max(np.abs(y - offset)))


# ------------------------------------------------------------------------------------------------
# The command line: road samples and the monolithic reference


def _run_cli(args: Sequence[str], timeout: float = 600.0) -> str:
    cli = require_cli()
    proc = subprocess.run([str(cli), *args], capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError(
            f"`ringtire {' '.join(args)}` failed with exit code {proc.returncode}:\n{proc.stderr.strip()}"
        )
    return proc.stdout


def _run_args(scenario: Scenario, step: float) -> List[str]:
    scenario.steps(step)  # checks that the step divides the duration
    return [f"--duration={float(scenario.duration)!r}", f"--dt={float(step)!r}"]


def road_samples(scenario: Scenario, step: float) -> Tuple[np.ndarray, np.ndarray]:
    """The road height under the contact point at t_k = k ``step``, k = 0 .. n, from
    ``ringtire road`` (the same road function as the monolithic reference).  Returns (t, z)."""
    out = _run_cli(["road", *scenario.cli_road_args(), *_run_args(scenario, step), "--csv", "-"])
    lines = out.strip().splitlines()
    if lines[0].strip() != "time,roadZ":
        raise RuntimeError(f"unexpected header of `ringtire road`: {lines[0]!r}")
    data = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    n = scenario.steps(step)
    if data.shape != (n + 1, 2):
        raise RuntimeError(f"`ringtire road` gave {data.shape[0]} samples, expected {n + 1}")
    return data[:, 0], data[:, 1]


def monolithic(scenario: Scenario, step: float) -> Tuple[History, dict]:
    """The monolithic reference: ``ringtire coupled`` with the scenario's road and parameters
    at time step ``step``.  Returns its time histories and its ``--json`` summary (peaks and
    the two lowest coupled modes, body then wheel hop)."""
    with tempfile.TemporaryDirectory(prefix="ringtire-coupled-") as tmp:
        path = Path(tmp) / "coupled.csv"
        footprint = int(scenario.tyre_parameters()["contact"]) == CONTACT_FOOTPRINT
        road = [] if footprint else scenario.road.cli_args()  # the footprint's road is its file
        out = _run_cli(["coupled", *road, *scenario.cli_model_args(),
                        *_run_args(scenario, step), "--csv", str(path), "--json"])
        history = History.from_csv(path, label=f"monolithic h={step:g}")
    return history, json.loads(out)


# ------------------------------------------------------------------------------------------------
# FMUs


@dataclass
class FmuModel:
    """A loaded FMU: its model description, value references and variable types by name, and
    the directory it is extracted to (shared by all instances created by this module)."""

    path: Path
    model_description: object
    unzip_dir: str
    vr: Dict[str, int]
    types: Dict[str, str]
    variables: Dict[str, object]
    stamp: int = 0  # modification time of the FMU file when it was loaded (ns)

    @property
    def model_identifier(self) -> str:
        return self.model_description.coSimulation.modelIdentifier

    def check_parameters(self, params: Mapping[str, float]) -> None:
        """Checks names, causality, type and the declared [min, max] of parameter values.

        The FMUs reject bad values themselves (fmi2Error with a log message), but libcosim
        aborts the whole process when an FMU rejects an initial value (see
        :func:`run_libcosim`), so both masters check them here first.
        """
        unknown = [n for n in params if n not in self.vr]
        if unknown:
            raise KeyError(f"{self.path.name} has no variable(s) {unknown}")
        for name, value in params.items():
            var = self.variables[name]
            if var.causality != "parameter":
                raise ValueError(f"{self.path.stem}.{name} is not a parameter ({var.causality})")
            if var.type == "Real":
                x = float(value)
                lo = float(var.min) if var.min is not None else -math.inf
                hi = float(var.max) if var.max is not None else math.inf
                if not (math.isfinite(x) and lo <= x <= hi):
                    raise ValueError(f"{self.path.stem}.{name} = {value} is outside [{lo}, {hi}]")
            elif var.type == "Integer":
                if int(value) != value:
                    raise ValueError(f"{self.path.stem}.{name} = {value} is not an integer")
                lo = int(var.min) if var.min is not None else -(2**31)
                hi = int(var.max) if var.max is not None else 2**31 - 1
                if not lo <= int(value) <= hi:
                    raise ValueError(f"{self.path.stem}.{name} = {value} is outside [{lo}, {hi}]")


_LOADED: Dict[Path, FmuModel] = {}
_TMP_DIRS: List[str] = []


@atexit.register
def _remove_extracted() -> None:
    for d in _TMP_DIRS:
        shutil.rmtree(d, ignore_errors=True)


def load_fmu(path: Path) -> FmuModel:
    """Reads and extracts an FMU once per process (cached by path and modification time)."""
    from fmpy import extract, read_model_description

    path = require_fmu(path).resolve()
    cached = _LOADED.get(path)
    stamp = path.stat().st_mtime_ns
    if cached is not None and cached.stamp == stamp:
        return cached
    md = read_model_description(str(path))
    if md.coSimulation is None:
        raise ValueError(f"{path} is not a Co-Simulation FMU")
    unzip_dir = extract(str(path), unzipdir=tempfile.mkdtemp(prefix=f"{path.stem}-"))
    _TMP_DIRS.append(unzip_dir)
    model = FmuModel(
        path=path,
        model_description=md,
        unzip_dir=unzip_dir,
        vr={v.name: v.valueReference for v in md.modelVariables},
        types={v.name: v.type for v in md.modelVariables},
        variables={v.name: v for v in md.modelVariables},
        stamp=stamp,
    )
    _LOADED[path] = model
    return model


class _Slave:
    """An fmpy FMU2Slave with a log capture: errors are raised as :class:`CosimError` carrying
    the FMU's log messages."""

    def __init__(self, model: FmuModel, instance_name: str) -> None:
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            FMU2Slave,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        self.model = model
        self.name = instance_name
        self.messages: List[str] = []
        # Keep the ctypes callbacks alive as long as the instance.
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self._alloc = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._free = fmi2CallbackFreeMemoryTYPE(free)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = self._logger
        self._callbacks.allocateMemory = self._alloc
        self._callbacks.freeMemory = self._free
        self.slave = FMU2Slave(
            guid=model.model_description.guid,
            unzipDirectory=model.unzip_dir,
            modelIdentifier=model.model_identifier,
            instanceName=instance_name,
        )
        self._instantiated = False
        self._initialized = False

    def _log(self, env, instance_name, status, category, message) -> None:
        text = (message or b"").decode("utf-8", errors="replace").replace("%%", "%")
        self.messages.append(f"[status {int(status)}] {text}")

    def error(self, exc: Exception, what: str) -> CosimError:
        log = "\n".join(self.messages[-10:])
        return CosimError(f"{self.name} ({self.model.path.name}): {what} failed: {exc}" +
                          (f"\nFMU log:\n{log}" if log else ""))

    def initialize(self, params: Mapping[str, float]) -> None:
        self.model.check_parameters(params)
        try:
            if not self._instantiated:  # (else reset by a SlavePool: back to Instantiated)
                self.slave.instantiate(callbacks=self._callbacks)
                self._instantiated = True
            self.slave.setupExperiment(startTime=0.0)
            for name, value in params.items():
                vr, kind = [self.model.vr[name]], self.model.types[name]
                if kind == "Real":
                    self.slave.setReal(vr, [float(value)])
                elif kind == "Integer":
                    self.slave.setInteger(vr, [int(value)])
                elif kind == "Boolean":
                    self.slave.setBoolean(vr, [bool(value)])
                elif kind == "String":
                    self.slave.setString(vr, [str(value)])
                else:
                    raise TypeError(f"unsupported type {kind} of {name}")
            self.slave.enterInitializationMode()
            self._initialized = True
            self.slave.exitInitializationMode()
        except Exception as exc:  # FMICallException or TypeError
            raise self.error(exc, "initialisation") from exc

    def vrs(self, names: Sequence[str]) -> List[int]:
        return [self.model.vr[n] for n in names]

    def close(self) -> None:
        """Terminates (when initialised) and frees the instance; errors of fmi2Terminate after
        a failed call are ignored (the original error is being raised)."""
        if self._instantiated:
            self._instantiated = False
            if self._initialized:
                self._initialized = False
                try:
                    self.slave.terminate()
                except Exception:
                    pass
            self.slave.freeInstance()


class SlavePool:
    """FMU instances kept between the runs of one process (a sweep worker's): one per FMU and
    role, and the FMU state right after initialisation per parameter set, so that a run with
    parameters seen before restores that state (fmi2SetFMUstate: the tyre's stationary state
    without Newton) instead of initialising, and other runs reset the instance (fmi2Reset) and
    initialise it. At most `states` saved states are kept (the oldest is freed first)."""

    def __init__(self, states: int = 32) -> None:
        self.slaves: Dict[Tuple[Path, str], _Slave] = {}
        self.saved: Dict[Tuple[Path, str, tuple], object] = {}
        self.limit = states
        self.restored = 0
        #: Per role (instance name): whether its last start restored a saved state.
        self.last: Dict[str, bool] = {}

    def slave(self, model: FmuModel, name: str) -> _Slave:
        key = (model.path, name)
        s = self.slaves.get(key)
        if s is None or s.model is not model:
            if s is not None:
                self._drop(key)
            s = self.slaves[key] = _Slave(model, name)
        return s

    def _drop(self, key: Tuple[Path, str]) -> None:
        s = self.slaves.pop(key)
        for k in [k for k in self.saved if k[:2] == key]:
            del self.saved[k]
        s.close()

    def start(self, s: _Slave, params: Mapping[str, float]) -> bool:
        """Brings `s` to the state after initialisation with `params`; True if restored."""
        key = (s.model.path, s.name, tuple(sorted((k, repr(v)) for k, v in params.items())))
        s.messages.clear()
        saved = self.saved.get(key)
        self.last[s.name] = saved is not None
        if saved is not None:
            try:
                s.slave.setFMUstate(saved)
                self.restored += 1
                return True
            except Exception as exc:
                raise s.error(exc, "restoring the state after initialisation") from exc
        if s._instantiated:
            try:
                s.slave.reset()
            except Exception as exc:
                raise s.error(exc, "fmi2Reset") from exc
        s.initialize(params)
        if s.model.model_description.coSimulation.canGetAndSetFMUstate:
            if len(self.saved) >= self.limit:
                old = next(iter(self.saved))
                state = self.saved.pop(old)
                self.slaves[old[:2]].slave.freeFMUstate(state)
            self.saved[key] = s.slave.getFMUstate()
        return False

    def close(self) -> None:
        for key in list(self.slaves):
            self._drop(key)


# ------------------------------------------------------------------------------------------------
# The fmpy master


def _road_for(scenario: Scenario, step: float, road: Optional[np.ndarray]) -> np.ndarray:
    n = scenario.steps(step)
    if road is None:
        road = road_samples(scenario, step)[1]
    road = np.asarray(road, dtype=float)
    if road.shape != (n + 1,):
        raise ValueError(f"road has {road.shape} samples, expected ({n + 1},)")
    if road[0] != 0.0 and int(scenario.tyre_parameters()["contact"]) != CONTACT_FOOTPRINT:
        # The FMU's roadZ starts at 0 (its start value, the stationary level) and so does the
        # monolithic reference; a road that does not start there would jump in the first step.
        # (With the footprint, roadZ is the height at the query point ahead, road = 8, or unused.)
        raise ValueError(f"the road must start at its stationary level (roadZ(0) = {road[0]} m)")
    return road


def run_fmpy(
    scenario: Scenario,
    step: float = 1e-4,
    scheme: str = "jacobi",
    road: Optional[np.ndarray] = None,
    derivatives: bool = False,
    feedthrough: bool = True,
    ringtire_fmu: Path = RINGTIRE_FMU,
    quartercar_fmu: Path = QUARTERCAR_FMU,
    deadline: Optional[float] = None,
    pool: Optional[SlavePool] = None,
) -> History:
    """Co-simulates the tyre and the quarter car with fmpy ``FMU2Slave`` instances.

    ``step`` is the (constant) communication step; ``road`` the road heights at t_k = k step,
    k = 0 .. n (default: :func:`road_samples`).  Standard FMI timing (INPUT TIMING, module
    docstring): every value set before ``doStep(t_k, h)`` is the input at t_k.  Each step from
    t_k = k step (computed as k * step, never accumulated, and always passed the same
    ``step``) first brings the communication point up to date, in the order of the
    dependencies the FMUs declare (car.hubZ has none, tyre.hubFz depends on tyre.hubZ at once)::

        tyre.roadZ <- road[k]; tyre.hubZ <- car.hubZ(t_k)
        car.hubFz <- tyre.hubFz(t_k)                  (read after the set: feedthrough)
        record t_k

    then ``scheme="jacobi"`` steps both FMUs from t_k; ``scheme="gauss-seidel"`` steps the car
    first and gives the tyre the car's wheel over the step as its derivative,
    tyre.hubZ' <- (car.hubZ(t_k+1) - car.hubZ(t_k)) / h, the secant the tyre then follows
    exactly, before stepping the tyre.

    ``derivatives=True`` also sets the first derivatives the FMUs can interpolate with, before
    the outputs that depend on them are read: the road's secant (road[k+1] - road[k]) / h (the
    road is known ahead) and the coupling signals' derivatives from the partners' output
    derivatives (tyre.hubZ' <- car.hubZ', then car.hubFz' <- tyre.hubFz'); Gauss-Seidel then
    gives the tyre, before its step, the parabola with the car's wheel velocity at both ends
    (hubZ' and hubZ'' = (car.hubZ'(t_k+1) - car.hubZ'(t_k)) / h), which ends at the car's new
    wheel position.  Without it the FMUs continue each input by their ``inputExtrapolation``
    (Gauss-Seidel still gives the tyre the secant to the car's new wheel position).

    ``feedthrough=False`` passes (and records) tyre.hubFz and contactForce as read right after
    the tyre's step, before the new hubZ and road are set, as libcosim's fixed-step algorithm
    does (:func:`run_libcosim`; with ``jacobi`` the two agree to round-off): the car then
    receives the tyre force computed with the wheel position of the previous point.

    ``deadline`` (a ``time.monotonic()`` value): past it, the run stops between two steps (checked
    every 100 steps) with :class:`RunTimeout`. With ``pool`` the instances come from it and stay
    there (:class:`SlavePool`: restored or reset and initialised), else they are created and
    freed here.
    """
    if scheme not in ("jacobi", "gauss-seidel"):
        raise ValueError(f"unknown scheme {scheme!r} (jacobi or gauss-seidel)")
    n = scenario.steps(step)
    road = _road_for(scenario, step, road)
    if pool is None:
        tyre, car = _Slave(load_fmu(ringtire_fmu), "tyre"), _Slave(load_fmu(quartercar_fmu), "car")
    else:
        tyre, car = pool.slave(load_fmu(ringtire_fmu), "tyre"), pool.slave(load_fmu(quartercar_fmu), "car")
    out = np.empty((n + 1, len(COLUMNS)))
    out[:, 0] = step * np.arange(n + 1)
    out[:, 1] = road
    try:
        if pool is None:
            tyre.initialize(scenario.tyre_parameters())
            car.initialize(scenario.car_parameters())
        else:
            pool.start(tyre, scenario.tyre_parameters())
            pool.start(car, scenario.car_parameters())
        t_out = tyre.vrs(["hubFz", "contactForce"])
        c_out = car.vrs(["hubZ", "bodyZ", "bodyAcc"])
        (t_road, t_hub), (c_fz,) = tyre.vrs(["roadZ", "hubZ"]), car.vrs(["hubFz"])
        (c_hub,) = car.vrs(["hubZ"])
        (t_fz,) = tyre.vrs(["hubFz"])
        ts, cs = tyre.slave, car.slave
        k = 0
        try:
            zu, zs, acc = cs.getReal(c_out)
            fz, cf = ts.getReal(t_out)
            for k in range(n + 1):
                if deadline is not None and k % 100 == 0 and time.monotonic() > deadline:
                    raise RunTimeout(f"stopped at t = {k * step:g} s of {n * step:g} s: past its time budget")
                t = out[k, 0]
                ts.setReal([t_road, t_hub], [road[k], zu])
                if derivatives:
                    # Before reading the tyre: its force depends on the wheel's rate too (the
                    # sidewall dampers), so it gets the car's wheel velocity and the road's
                    # secant first (at the last point the secant of the last step).
                    dzu = cs.getRealOutputDerivatives([c_hub], [1])[0]
                    droad = (road[k + 1] - road[k]) / step if k < n else (road[n] - road[n - 1]) / step
                    ts.setRealInputDerivatives([t_road, t_hub], [1, 1], [droad, dzu])
                if feedthrough:
                    fz, cf = ts.getReal(t_out)
                out[k, 2:] = fz, zu, zs, acc, cf
                if k == n:
                    break
                cs.setReal([c_fz], [fz])
                if derivatives:
                    dfz = ts.getRealOutputDerivatives([t_fz], [1])[0]
                    cs.setRealInputDerivatives([c_fz], [1], [dfz])
                if scheme == "jacobi":
                    ts.doStep(t, step)
                    cs.doStep(t, step)
                    zu, zs, acc = cs.getReal(c_out)
                else:
                    cs.doStep(t, step)
                    zu_next, zs, acc = cs.getReal(c_out)
                    if derivatives:
                        # The parabola with the car's wheel velocity at both ends, which ends at
                        # its new position (the trapezoidal rule moves it by h (v_k + v_k+1) / 2).
                        dzu_next = cs.getRealOutputDerivatives([c_hub], [1])[0]
                        ts.setRealInputDerivatives([t_hub, t_hub], [1, 2], [dzu, (dzu_next - dzu) / step])
                    else:
                        ts.setRealInputDerivatives([t_hub], [1], [(zu_next - zu) / step])
                    ts.doStep(t, step)
                    zu = zu_next
                if not feedthrough:
                    fz, cf = ts.getReal(t_out)
        except RunTimeout:
            raise
        except Exception as exc:
            msgs = "\n".join(tyre.messages[-5:] + car.messages[-5:])
            raise CosimError(f"fmpy co-simulation failed in step {k} (t = {k * step:g} s): {exc}"
                             + (f"\nFMU log:\n{msgs}" if msgs else "")) from exc
    finally:
        if pool is None:
            tyre.close()
            car.close()
    label = (f"fmpy {scheme}{' derivatives' if derivatives else ''}"
             f"{'' if feedthrough else ' without feedthrough'} h={step:g}")
    return History.from_array(out, label=label)


def run_fixed_axle(
    scenario: Scenario,
    step: float = 1e-4,
    road: Optional[np.ndarray] = None,
    ringtire_fmu: Path = RINGTIRE_FMU,
    deadline: Optional[float] = None,
    pool: Optional[SlavePool] = None,
) -> History:
    """RingTire alone with its wheel centre held at the stationary height (hubZ = 0: a fixed-axle
    test), fed the road heights at t_k = k step (``road``, default :func:`road_samples`; unused
    with the footprint on the tyre's own road) as :func:`run_fmpy` feeds them. The car's columns
    of the history (bodyZ, bodyAcc) are NaN; hubZ is 0. ``deadline`` and ``pool`` as for
    :func:`run_fmpy`."""
    n = scenario.steps(step)
    road = _road_for(scenario, step, road)
    model = load_fmu(ringtire_fmu)
    tyre = _Slave(model, "tyre") if pool is None else pool.slave(model, "tyre")
    out = np.full((n + 1, len(COLUMNS)), np.nan)
    out[:, 0] = step * np.arange(n + 1)
    out[:, 1] = road
    out[:, 3] = 0.0
    try:
        if pool is None:
            tyre.initialize(scenario.tyre_parameters())
        else:
            pool.start(tyre, scenario.tyre_parameters())
        t_out = tyre.vrs(["hubFz", "contactForce"])
        t_in = tyre.vrs(["roadZ", "hubZ"])
        ts = tyre.slave
        k = 0
        try:
            for k in range(n + 1):
                if deadline is not None and k % 100 == 0 and time.monotonic() > deadline:
                    raise RunTimeout(f"stopped at t = {k * step:g} s of {n * step:g} s: past its time budget")
                ts.setReal(t_in, [road[k], 0.0])
                out[k, 2], out[k, 6] = ts.getReal(t_out)
                if k < n:
                    ts.doStep(out[k, 0], step)
        except RunTimeout:
            raise
        except Exception as exc:
            msgs = "\n".join(tyre.messages[-5:])
            raise CosimError(f"fmpy fixed-axle run failed in step {k} (t = {k * step:g} s): {exc}"
                             + (f"\nFMU log:\n{msgs}" if msgs else "")) from exc
    finally:
        if pool is None:
            tyre.close()
    return History.from_array(out, label=f"fmpy fixed axle h={step:g}")


# ------------------------------------------------------------------------------------------------
# The libcosim master


def run_libcosim(
    scenario: Scenario,
    step: float = 1e-4,
    road: Optional[np.ndarray] = None,
    ringtire_fmu: Path = RINGTIRE_FMU,
    quartercar_fmu: Path = QUARTERCAR_FMU,
) -> History:
    """Co-simulates the tyre and the quarter car with libcosim (``libcosimpy``).

    libcosim's fixed-step algorithm steps all slaves from t_k in parallel and then copies each
    connected output to its input, where it is set before the next step (Jacobi).  The
    connections are tyre.hubFz -> car.hubFz and car.hubZ -> tyre.hubZ; the road is driven
    through an *override* manipulator.

    OVERRIDE TIMING (measured, ``tests/python/test_cosim.py``): a value given to
    ``slave_real_values`` between ``step()`` calls, when the execution is at t_k (k steps
    done; also before the first ``step()``, which initialises the execution), is set on the FMU
    before its ``doStep(t_k, h)``: the input at t_k (standard FMI timing), so road sample k is
    given before the (k+1)-th ``step()``, the samples :func:`run_fmpy` sets.

    libcosim reads each output right after ``doStep`` and sets the connected inputs before the
    next one; it does not read tyre.hubFz again after setting tyre.hubZ, so the car receives
    the tyre force at t_k+1 computed with the wheel position of t_k (the tyre's held input),
    where :func:`run_fmpy` re-reads it (the declared feedthrough).  The recorded hubFz and
    contactForce are those values.

    The histories come from a buffered time-series observer, which also records the initial
    values (step 0, after initialisation).  libcosim counts time in integer nanoseconds, so the
    step must be a whole number of nanoseconds; it passes the FMUs t_k = k h and h computed
    from those (h varies in the last bits from step to step, which changes results at the 1e-13
    level only).
    """
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    from libcosimpy._internal import get_last_error_message

    n = scenario.steps(step)
    road = _road_for(scenario, step, road)
    step_ns = int(round(step * 1e9))
    if step_ns <= 0 or abs(step_ns - step * 1e9) > 1e-6 * step_ns:
        raise ValueError(f"libcosim needs a step that is a whole number of nanoseconds, not {step} s")
    tyre_m, car_m = load_fmu(ringtire_fmu), load_fmu(quartercar_fmu)
    tyre_p, car_p = scenario.tyre_parameters(), scenario.car_parameters()
    tyre_m.check_parameters(tyre_p)
    car_m.check_parameters(car_p)

    def fail(what: str) -> CosimError:
        return CosimError(f"libcosim: {what}: {get_last_error_message()}")

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_ns)
    # libcosim loads the FMU files itself (its own extraction).
    ti = ex.add_local_slave(CosimLocalSlave(str(tyre_m.path), "tyre"))
    ci = ex.add_local_slave(CosimLocalSlave(str(car_m.path), "car"))
    if ti < 0 or ci < 0:
        raise fail("adding the slaves failed")
    for index, model, params in ((ti, tyre_m, tyre_p), (ci, car_m, car_p)):
        for name, value in params.items():
            vr, kind = model.vr[name], model.types[name]
            if kind == "Real":
                ok = ex.real_initial_value(index, vr, float(value))
            elif kind == "Integer":
                ok = ex.integer_initial_value(index, vr, int(value))
            elif kind == "Boolean":
                ok = ex.boolean_initial_value(index, vr, bool(value))
            else:
                raise TypeError(f"unsupported type {kind} of {name}")
            if not ok:
                raise fail(f"setting {model.path.stem}.{name} = {value}")
    for (src, sname, sm), (dst, dname, dm) in (((ti, "hubFz", tyre_m), (ci, "hubFz", car_m)),
                                              ((ci, "hubZ", car_m), (ti, "hubZ", tyre_m))):
        if ex.connect_real_variables(src, sm.vr[sname], dst, dm.vr[dname]) != 0:
            raise fail(f"connecting {sm.path.stem}.{sname} -> {dm.path.stem}.{dname}")
    manipulator = CosimManipulator.create_override()
    observer = CosimObserver.create_time_series(buffer_size=n + 1)
    if not (ex.add_manipulator(manipulator) and ex.add_observer(observer)):
        raise fail("adding the manipulator/observer")
    observed = [(ti, tyre_m.vr["hubFz"]), (ci, car_m.vr["hubZ"]), (ci, car_m.vr["bodyZ"]),
                (ci, car_m.vr["bodyAcc"]), (ti, tyre_m.vr["contactForce"])]
    for index, vr in observed:
        if not observer.start_time_series(index, vr, CosimVariableType.REAL):
            raise fail("starting a time series")

    road_vr = [tyre_m.vr["roadZ"]]
    for k in range(n):
        manipulator.slave_real_values(ti, road_vr, [float(road[k])])
        if not ex.step(1):
            raise fail(f"step {k} (t = {k * step:g} s) failed")

    out = np.empty((n + 1, len(COLUMNS)))
    out[:, 0] = step * np.arange(n + 1)
    out[:, 1] = road
    for col, (index, vr) in enumerate(observed, start=2):
        # libcosimpy trims its sample arrays by counting zero step numbers, which also drops a
        # genuine step-0 sample; so step 0 is read on its own (2 slots: steps 0 and 1) and
        # steps 1 .. n in one call.
        times0, steps0, first = observer.time_series_real_samples(index, vr, 0, 2)
        times, steps, values = observer.time_series_real_samples(index, vr, 1, n)
        if list(steps0) != [0] or list(steps) != list(range(1, n + 1)):
            raise CosimError(f"libcosim time series of slave {index}, vr {vr}: unexpected steps")
        if any(t != k * step_ns for k, t in enumerate(times, start=1)):
            raise CosimError("libcosim time series: unexpected time points")
        out[0, col] = first[0]
        out[1:, col] = values
    return History.from_array(out, label=f"libcosim h={step:g}")


# ------------------------------------------------------------------------------------------------
# Modes from a free response


def matrix_pencil(y: np.ndarray, dt: float, order: int, pencil: Optional[int] = None):
    """Matrix-pencil fit y_k ~ sum_i a_i z_i^k (Hua and Sarkar 1990).

    ``order`` is the number of poles kept (a damped oscillation takes a complex-conjugate
    pair).  Returns (s, a): the continuous poles s_i = log(z_i) / dt (1/s) and the complex
    amplitudes a_i (least squares), sorted by decreasing |a_i|.
    """
    y = np.asarray(y, dtype=float)
    n = len(y)
    L = pencil if pencil is not None else n // 3
    if not order < L < n - order:
        raise ValueError("need order < pencil < len(y) - order")
    hankel = np.lib.stride_tricks.sliding_window_view(y, L + 1)  # (n - L) x (L + 1)
    _, _, vh = np.linalg.svd(hankel, full_matrices=False)
    v = vh[:order].conj().T  # (L + 1) x order: the signal subspace
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    vander = z[np.newaxis, :] ** np.arange(n)[:, np.newaxis]
    a, *_ = np.linalg.lstsq(vander, y.astype(complex), rcond=None)
    s = np.log(z.astype(complex)) / dt
    idx = np.argsort(-np.abs(a))
    return s[idx], a[idx]


@dataclass(frozen=True)
class Mode:
    frequency_hz: float  # |s| / 2 pi (undamped natural frequency, as `ringtire coupled --json`)
    damped_frequency_hz: float  # Im(s) / 2 pi
    damping_ratio: float  # -Re(s) / |s|


def estimate_mode(
    t: np.ndarray,
    y: np.ndarray,
    band_hz: Tuple[float, float],
    t_start: float,
    t_end: float,
    dt: float,
    order: int = 8,
) -> Mode:
    """The dominant mode of the free response y(t) with a damped frequency in ``band_hz``.

    The window [t_start, t_end] of y is resampled every ``dt`` (the nearest samples of the
    uniform time grid), fitted by :func:`matrix_pencil` with ``order`` poles, and the
    oscillatory pole in the band with the largest amplitude is returned.
    """
    h = float(t[1] - t[0])
    stride = max(1, int(round(dt / h)))
    k0, k1 = int(round(t_start / h)), int(round(t_end / h))
    yy = np.asarray(y)[k0:k1 + 1:stride]
    s, a = matrix_pencil(yy, stride * h, order)
    for si in s:
        f_d = si.imag / (2 * math.pi)
        if band_hz[0] <= f_d <= band_hz[1]:
            w = abs(si)
            return Mode(w / (2 * math.pi), f_d, -si.real / w)
    raise ValueError(f"no pole with a damped frequency in {band_hz} Hz: {s / (2 * math.pi)}")


def body_and_wheel_hop_modes(history: History, t_free: float) -> Tuple[Mode, Mode]:
    """The body mode (from bodyZ, every 5 ms, over the free response from ``t_free`` to the
    end of the history or at most 3 s) and the wheel-hop mode (from hubZ, every 0.5 ms, over
    0.4 s from ``t_free``, where it has decayed to 1 %) of a co-simulated or monolithic
    response: see :func:`estimate_mode`.  The body window should span >= 2 s (3 periods)."""
    t_end = float(history.time[-1])
    if t_end < t_free + 0.4:
        raise ValueError(f"need at least 0.4 s of free response after t = {t_free} s")
    body = estimate_mode(history.time, history.bodyZ, (0.3, 5.0), t_free,
                         min(t_end, t_free + 3.0), 5e-3)
    hop = estimate_mode(history.time, history.hubZ, (5.0, 60.0), t_free, t_free + 0.4, 5e-4)
    return body, hop


# ------------------------------------------------------------------------------------------------
# Reporting


@dataclass
class ScenarioRun:
    """A co-simulation of a scenario with its monolithic reference (see `run_scenario`)."""

    road: np.ndarray
    cosim: History
    reference: History
    summary: dict
    wall_s: float


def run_scenario(scenario: Scenario, step: float, scheme: str = "jacobi",
                 derivatives: bool = False) -> ScenarioRun:
    """Co-simulates `scenario` with the fmpy master at communication step `step` (input
    derivatives set if `derivatives`, see :func:`run_fmpy`) and runs the monolithic reference
    on the same road samples (the examples' common part)."""
    _, road = road_samples(scenario, step)
    t0 = time.perf_counter()
    cosim = run_fmpy(scenario, step, scheme=scheme, road=road, derivatives=derivatives)
    wall = time.perf_counter() - t0
    reference, summary = monolithic(scenario, step)
    return ScenarioRun(road, cosim, reference, summary, wall)


def peak_errors(cosim: History, reference: History, load: float) -> Dict[str, float]:
    """Relative errors of the peaks of |hubFz - load| and |bodyAcc| against the reference."""
    c, r = cosim.summary(load), reference.summary(load)
    return {
        "hubFz": c["peak_dynamic_hub_fz_n"] / r["peak_dynamic_hub_fz_n"] - 1.0,
        "bodyAcc": c["peak_body_acc_m_per_s2"] / r["peak_body_acc_m_per_s2"] - 1.0,
    }


def format_summary(cosim: History, reference: History, load: float) -> str:
    """A short table of the peaks of a co-simulation and of the monolithic reference."""
    c, r = cosim.summary(load), reference.summary(load)
    rows = [
        ("peak |hubFz - load|", "N", "peak_dynamic_hub_fz_n", "{:10.2f}"),
        ("peak |bodyAcc|", "m/s2", "peak_body_acc_m_per_s2", "{:10.4f}"),
        ("peak |hubZ|", "mm", "peak_hub_z_m", "{:10.4f}"),
        ("min contactForce", "N", "min_contact_force_n", "{:10.2f}"),
        ("airborne time", "s", "airborne_time_s", "{:10.4f}"),
    ]
    lines = [f"  {'':24s} {'co-simulation':>14s} {'monolithic':>12s} {'difference':>11s}"]
    for label, unit, key, fmt in rows:
        scale = 1e3 if unit == "mm" else 1.0
        a, b = c[key] * scale, r[key] * scale
        diff = f"{(a / b - 1) * 100:+9.3f} %" if b != 0 else f"{a - b:+11.4g}"
        lines.append(f"  {label + ' (' + unit + ')':24s} {fmt.format(a):>14s} {fmt.format(b):>12s} {diff:>11s}")
    return "\n".join(lines)


__all__ = [
    "ROOT", "RINGTIRE_FMU", "QUARTERCAR_FMU", "CLI", "COLUMNS", "CONTACT_ROAD",
    "MissingArtefactError", "CosimError", "Road", "Scenario", "History", "FmuModel", "Mode",
    "require_fmu", "require_cli", "load_fmu", "road_samples", "monolithic", "run_fmpy",
    "run_libcosim", "matrix_pencil", "estimate_mode", "body_and_wheel_hop_modes",
    "relative_deviation", "peak_errors", "format_summary",
]
