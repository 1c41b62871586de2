"""The sweep spec: a TOML file naming the FMUs, the scenario, the factors and the metrics of a
design-of-experiments study, read and checked before anything runs.

::

    [fmus]                       # paths relative to the spec file's folder
    tyre = "../target/fmu/RingTire.fmu"
    car = "../target/fmu/QuarterCar.fmu"     # RingTire + QuarterCar at the wheel centre; without
                                             # it RingTire alone, its wheel centre held (fixed axle)

    [scenario]
    duration = 0.5               # s
    step = 1e-4                  # s, the communication step
    master = "jacobi"            # or "gauss-seidel"
    time_budget = 60.0           # s of wall clock per run (optional): then stopped, status timeout

    [road]                       # the fields of ringtire.cosim.Road
    kind = "bump"
    bump_height = 0.01

    [tyre]                       # fixed parameters of the tyre FMU (and [car] of the car's)
    Omega = 100.0

    [factors]
    design = "grid"              # every combination of the lists; or "lhs" / "sobol" over ranges
    "tyre.load" = [2000.0, 2500.0, 3000.0]
    "road.bump_height" = [0.005, 0.01]
    # design = "sobol"; samples = 64; seed = 1; "tyre.load" = [2000.0, 3000.0] (a range)

    [metrics]
    peak = ["hubFz", "bodyAcc"]  # max |x| of the named outputs
    rms = ["bodyAcc"]
    wk_rms = ["bodyAcc"]         # ISO 2631-1 Wk-weighted RMS (ringtire.metrics)
    wheel_load_coefficient = true
    lift_off_time = true

A factor or fixed value is ``tyre.<parameter>`` / ``car.<parameter>`` (a parameter of that FMU's
model description, inside its declared [min, max]), ``road.<field>`` (``ringtire.cosim.Road``) or
``scenario.duration``. Every error is a :class:`SpecError` naming the file, the line and the
reason.
"""

from __future__ import annotations

import itertools
import math
import re
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from .. import cosim

#: The outputs a metric can name: the columns of a co-simulation history.
OUTPUTS = tuple(c for c in cosim.COLUMNS if c != "time")
CAR_OUTPUTS = ("bodyZ", "bodyAcc")
#: Metrics over named outputs, and metrics of the run as a whole (true/false).
OUTPUT_METRICS = ("peak", "rms", "wk_rms")
RUN_METRICS = ("wheel_load_coefficient", "lift_off_time")
MASTERS = ("jacobi", "gauss-seidel")
DESIGNS = ("grid", "lhs", "sobol")
TABLES = ("fmus", "scenario", "road", "tyre", "car", "factors", "metrics")
ROAD_FIELDS = {f.name: f.type for f in fields(cosim.Road)}


class SpecError(ValueError):
    """A sweep spec that cannot run: the message names the file, the line and the reason."""


@dataclass(frozen=True)
class Factor:
    """One factor: a target (``tyre.load``), its levels (grid) or its range [low, high]."""

    name: str
    levels: Tuple[Any, ...] = ()
    low: float = math.nan
    high: float = math.nan


@dataclass(frozen=True)
class Run:
    """One run of the sweep: its index, its factor values and the scenario they make."""

    index: int
    factors: Mapping[str, Any]
    scenario: cosim.Scenario


@dataclass(frozen=True)
class Spec:
    path: Path
    tyre_fmu: Path
    car_fmu: Optional[Path]
    scenario: cosim.Scenario
    step: float
    master: str
    design: str
    factors: Tuple[Factor, ...]
    samples: int
    seed: int
    metrics: Mapping[str, Any]
    #: Wall-clock seconds a run may take before it is stopped (status timeout); inf: no limit.
    time_budget: float = math.inf

    def runs(self) -> List[Run]:
        """The runs of the design, in a fixed order (the same spec gives the same runs)."""
        if self.design == "grid":
            points = [dict(zip((f.name for f in self.factors), combo))
                      for combo in itertools.product(*(f.levels for f in self.factors))]
        else:
            unit = _unit_samples(self.design, len(self.factors), self.samples, self.seed)
            points = [{f.name: f.low + u[k] * (f.high - f.low) for k, f in enumerate(self.factors)} for u in unit]
        return [Run(i, p, _apply(self.scenario, p)) for i, p in enumerate(points)]


def _unit_samples(design: str, dims: int, n: int, seed: int):
    from scipy.stats import qmc  # only the sampled designs need scipy

    if design == "lhs":
        return qmc.LatinHypercube(d=dims, seed=seed).random(n)
    return qmc.Sobol(d=dims, scramble=True, seed=seed).random(n)


def _apply(base: cosim.Scenario, values: Mapping[str, Any]) -> cosim.Scenario:
    tyre, car = dict(base.tyre), dict(base.car)
    road, scenario = {}, {}
    for name, value in values.items():
        room, key = name.split(".", 1)
        {"tyre": tyre, "car": car, "road": road, "scenario": scenario}[room][key] = value
    return cosim.Scenario(road=cosim.Road(**{**base.road.__dict__, **road}),
                          duration=float(scenario.get("duration", base.duration)), tyre=tyre, car=car)


# ------------------------------------------------------------------------------------------------
# Reading and checking


class _Source:
    """The spec's text, for the line of a key: `[table]` headers and `key =` lines."""

    def __init__(self, path: Path, text: str) -> None:
        self.path, self.lines = path, text.splitlines()

    def line(self, table: Optional[str] = None, key: Optional[str] = None) -> int:
        current = None
        for number, raw in enumerate(self.lines, start=1):
            line = raw.strip()
            header = re.match(r"^\[\s*([^\]]+?)\s*\]\s*(#.*)?$", line)
            if header:
                current = header.group(1).strip('"')
                if key is None and current == table:
                    return number
                continue
            if key is not None and current == table:
                m = re.match(r'^("([^"]*)"|[A-Za-z0-9_.-]+)\s*=', line)
                if m and (m.group(2) if m.group(2) is not None else m.group(1)) == key:
                    return number
        return 0

    def error(self, reason: str, table: Optional[str] = None, key: Optional[str] = None) -> SpecError:
        number = self.line(table, key) if table else 0
        where = f"{self.path}:{number}" if number else f"{self.path}"
        return SpecError(f"{where}: {reason}")


def load(path: Path) -> Spec:
    """Reads and checks the spec at `path`: the FMUs exist and have the named parameters, every
    value lies in its declared range, the metrics and the master are known. Raises SpecError."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SpecError(f"{path}: cannot read the sweep spec ({exc.strerror})") from exc
    src = _Source(path, text)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: not valid TOML: {exc}") from exc
    for table in doc:
        if table not in TABLES:
            raise src.error(f"unknown table [{table}] (allowed: {', '.join(TABLES)})", table)
        if not isinstance(doc[table], dict):
            raise src.error(f"{table} must be a table [{table}]", table)

    fmus = doc.get("fmus", {})
    for key in fmus:
        if key not in ("tyre", "car"):
            raise src.error(f"unknown FMU {key!r} (allowed: tyre, car)", "fmus", key)
    tyre_fmu = _fmu_path(src, fmus, "tyre", cosim.RINGTIRE_FMU)
    car_fmu = _fmu_path(src, fmus, "car", None)
    models = {"tyre": _model(src, tyre_fmu, "tyre")}
    if car_fmu is not None:
        models["car"] = _model(src, car_fmu, "car")

    sc = doc.get("scenario", {})
    allowed = {"duration", "step", "master", "time_budget"}
    for key in sc:
        if key not in allowed:
            raise src.error(f"unknown scenario setting {key!r} (allowed: {', '.join(sorted(allowed))})", "scenario", key)
    duration = _positive(src, sc, "duration", 0.5)
    step = _positive(src, sc, "step", 1e-4)
    if step > duration:
        raise src.error(f"step = {step} s is longer than duration = {duration} s", "scenario", "step")
    time_budget = _positive(src, sc, "time_budget", math.inf) if "time_budget" in sc else math.inf
    master = sc.get("master", "jacobi")
    if master not in MASTERS:
        raise src.error(f"master = {master!r} is unknown (allowed: {', '.join(MASTERS)})", "scenario", "master")

    road = dict(doc.get("road", {}))
    for key, value in road.items():
        _check_target(src, models, "road", key, [value], "road", key)
    for room in ("tyre", "car"):
        for key, value in doc.get(room, {}).items():
            _check_target(src, models, room, key, [value], room, key)

    factors, design, samples, seed = _factors(src, doc.get("factors", {}), models)
    metrics = _metrics(src, doc.get("metrics", {}), car_fmu is not None)
    base = cosim.Scenario(road=cosim.Road(**road), duration=duration, tyre=dict(doc.get("tyre", {})),
                          car=dict(doc.get("car", {})))
    return Spec(path, tyre_fmu, car_fmu, base, step, master, design, factors, samples, seed, metrics, time_budget)


def _fmu_path(src: _Source, fmus: Mapping[str, Any], key: str, default: Optional[Path]) -> Optional[Path]:
    if key not in fmus:
        return default
    value = fmus[key]
    if not isinstance(value, str):
        raise src.error(f"fmus.{key} must be a path (a string), not {value!r}", "fmus", key)
    path = Path(value)
    return path if path.is_absolute() else (src.path.parent / path).resolve()


def _model(src: _Source, path: Path, key: str) -> cosim.FmuModel:
    try:
        return cosim.load_fmu(cosim.require_fmu(path))
    except cosim.MissingArtefactError as exc:
        raise src.error(str(exc), "fmus", key) from exc
    except Exception as exc:  # a broken archive, an unreadable model description
        raise src.error(f"cannot read the FMU {path}: {exc}", "fmus", key) from exc


def _positive(src: _Source, table: Mapping[str, Any], key: str, default: float) -> float:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise src.error(f"{key} = {value!r} must be a finite number > 0 (s)", "scenario", key)
    return float(value)


def _check_target(src: _Source, models: Mapping[str, cosim.FmuModel], room: str, key: str,
                  values: Sequence[Any], table: str, line_key: str) -> None:
    """A value for tyre.X / car.X (an FMU parameter in its range), road.X or scenario.X."""
    if room in ("tyre", "car"):
        if room not in models:
            raise src.error(f"{room}.{key}: the spec names no {room} FMU ([fmus] {room} = ...)", table, line_key)
        model = models[room]
        for value in values:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise src.error(f"{room}.{key} = {value!r} must be a number", table, line_key)
            try:
                model.check_parameters({key: value})
            except (KeyError, ValueError) as exc:
                reason = exc.args[0] if exc.args else str(exc)
                known = sorted(n for n, v in model.variables.items() if v.causality == "parameter")
                if isinstance(exc, KeyError):
                    reason = f"{model.path.name} has no parameter {key!r} (its parameters: {', '.join(known)})"
                raise src.error(f"{room}.{key}: {reason}", table, line_key) from exc
    elif room == "road":
        if key not in ROAD_FIELDS:
            raise src.error(f"road.{key} is unknown (the road's fields: {', '.join(ROAD_FIELDS)})", table, line_key)
        for value in values:
            try:
                cosim.Road(**{key: value}).cli_args()
            except ValueError as exc:
                raise src.error(f"road.{key} = {value!r}: {exc}", table, line_key) from exc
    elif room == "scenario":
        if key != "duration":
            raise src.error(f"scenario.{key} cannot be a factor (only scenario.duration)", table, line_key)
        for value in values:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise src.error(f"scenario.duration = {value!r} must be > 0 s", table, line_key)
    else:
        raise src.error(f"factor {room}.{key}: the target must start with tyre., car., road. or scenario.",
                        table, line_key)


def _factors(src: _Source, table: Mapping[str, Any], models) -> Tuple[Tuple[Factor, ...], str, int, int]:
    design = table.get("design", "grid")
    if design not in DESIGNS:
        raise src.error(f"design = {design!r} is unknown (allowed: {', '.join(DESIGNS)})", "factors", "design")
    samples, seed = table.get("samples", 0), table.get("seed", 0)
    for key, value, low in (("samples", samples, 1), ("seed", seed, 0)):
        if key in table and (isinstance(value, bool) or not isinstance(value, int) or value < low):
            raise src.error(f"{key} = {value!r} must be an integer >= {low}", "factors", key)
    if design != "grid" and samples < 1:
        raise src.error(f"design = {design!r} needs samples = N (the number of runs)", "factors", "design")
    if design == "grid" and "samples" in table:
        raise src.error("samples is for the lhs and sobol designs (a grid runs every combination)", "factors", "samples")
    out = []
    for name, value in table.items():
        if name in ("design", "samples", "seed"):
            continue
        room, _, key = name.partition(".")
        if not key:
            raise src.error(f"factor {name!r}: name it <room>.<name> (tyre., car., road. or scenario.)", "factors", name)
        if not isinstance(value, list) or not value:
            raise src.error(f"factor {name} = {value!r} must be a non-empty list", "factors", name)
        if design == "grid":
            _check_target(src, models, room, key, value, "factors", name)
            out.append(Factor(name, levels=tuple(value)))
        else:
            if (len(value) != 2 or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)
                    or not value[0] < value[1]):
                raise src.error(f"factor {name} = {value!r}: a {design} design takes a range [low, high], low < high",
                                "factors", name)
            _check_target(src, models, room, key, value, "factors", name)
            out.append(Factor(name, low=float(value[0]), high=float(value[1])))
    if not out:
        raise src.error("no factor: name at least one (e.g. \"tyre.load\" = [2000.0, 3000.0])", "factors")
    return tuple(out), design, int(samples), int(seed)


def _metrics(src: _Source, table: Mapping[str, Any], coupled: bool) -> Dict[str, Any]:
    if not table:
        raise src.error("no metric: name at least one in [metrics] (e.g. peak = [\"hubFz\"])", "metrics")
    out: Dict[str, Any] = {}
    for name, value in table.items():
        if name in OUTPUT_METRICS:
            if not isinstance(value, list) or not value or any(v not in OUTPUTS for v in value):
                raise src.error(f"{name} = {value!r} must list outputs among {', '.join(OUTPUTS)}", "metrics", name)
            car_only = [v for v in value if v in CAR_OUTPUTS]
            if car_only and not coupled:
                raise src.error(f"{name}: {', '.join(car_only)} are the car's (the spec names no car FMU)",
                                "metrics", name)
            out[name] = tuple(value)
        elif name in RUN_METRICS:
            if not isinstance(value, bool):
                raise src.error(f"{name} = {value!r} must be true or false", "metrics", name)
            if value:
                out[name] = True
        else:
            raise src.error(f"unknown metric {name!r} (allowed: {', '.join(OUTPUT_METRICS + RUN_METRICS)})",
                            "metrics", name)
    return out
