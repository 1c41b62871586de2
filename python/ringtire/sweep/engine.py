"""Runs a sweep spec's runs on Dask and keeps what finishes.

The runs go to the workers in chunks (tasks of several runs, so that the scheduler's overhead per
run stays small); each worker process loads (extracts) an FMU once and keeps it
(:func:`ringtire.cosim.load_fmu`). The client writes every chunk that completes as one Parquet
file ``part-<first run>.parquet`` in the output folder (written to a temporary name, then
renamed), so an interrupted sweep keeps what it finished and ``resume=True`` runs only the runs
no part holds; ``sweep.json`` records the SHA-256 of the spec file and the FMUs, and results of
another spec or FMU are never added to. On a terminal the progress (runs done, failed, rate,
time left) is one line redrawn in place, else a line per chunk. A worker that dies takes its chunk with it; the scheduler gives the chunk to
another worker, and the client, which writes each chunk once when its result arrives, writes no
row twice. A run that fails (an FMU error, a load the tyre cannot carry) is a row with status
``error`` and the message, and a run past the spec's ``time_budget`` is stopped between two
steps with status ``timeout``; neither stops the sweep.

With ``series=True`` (``--series``) the runs' time series go to the Parquet dataset ``series/``
beside the rows (off by default: about 0.5 MB per second of simulated time at 1e-4 s).

Each worker keeps its FMU instances between runs (:class:`ringtire.cosim.SlavePool`): a run whose
tyre parameters an earlier run of the worker had restores that run's FMU state after
initialisation (fmi2SetFMUstate: no Newton solve of the stationary state; column ``restored``),
any other resets the instance (fmi2Reset) and initialises it. ``reuse=False`` (``--no-reuse``)
creates and frees the instances of every run instead.
"""

from __future__ import annotations

import math
import os
import socket
import sys
import time
from pathlib import Path
from typing import Callable, Dict, Iterable, List, Optional, Sequence

from .. import cosim, metrics
from .spec import OUTPUT_METRICS, Run, Spec

#: Columns every row has besides its factors and metrics.
STATUS_COLUMNS = ("run", "status", "message", "restored", "wall_s", "worker", "worker_rss_mb")


def metric_columns(spec: Spec) -> List[str]:
    """The metric columns of a spec's table, in a fixed order."""
    cols = [f"{m}.{out}" for m in OUTPUT_METRICS for out in spec.metrics.get(m, ())]
    return cols + [m for m in ("wheel_load_coefficient", "lift_off_time") if spec.metrics.get(m)]


def run_one(spec: Spec, run: Run, series: Optional[list] = None,
            pool: Optional[cosim.SlavePool] = None) -> Dict[str, object]:
    """Runs one co-simulation and returns its row: the run's index, its factors, its metrics
    (NaN if it failed), status, message, whether the tyre's state after initialisation was
    restored from an earlier run of this worker (`pool`), wall time (s), worker (host:pid) and
    the worker's resident memory after the run (MiB).
    With `series` (a list), appends the run's history to it (a columns dict with the run's
    index), if it ran."""
    start = time.perf_counter()
    row: Dict[str, object] = {"run": run.index, **{f"factor.{k}": v for k, v in run.factors.items()}}
    values = {c: math.nan for c in metric_columns(spec)}
    status, message = "ok", ""
    try:
        deadline = time.monotonic() + spec.time_budget if math.isfinite(spec.time_budget) else None
        if pool is not None:
            pool.last.clear()
        if spec.car_fmu is None:  # RingTire alone: the wheel centre held (a fixed-axle test)
            h = cosim.run_fixed_axle(run.scenario, spec.step, ringtire_fmu=spec.tyre_fmu, deadline=deadline, pool=pool)
        else:
            h = cosim.run_fmpy(run.scenario, spec.step, scheme=spec.master, ringtire_fmu=spec.tyre_fmu,
                               quartercar_fmu=spec.car_fmu, deadline=deadline, pool=pool)
        values.update(_metrics(spec, run, h))
        if series is not None:
            series.append({"run": [run.index] * len(h.time), **{c: getattr(h, c) for c in cosim.COLUMNS}})
    except cosim.RunTimeout as exc:
        status, message = "timeout", str(exc)
    except Exception as exc:  # one failing run never stops the sweep
        status, message = "error", f"{type(exc).__name__}: {exc}"
    row.update(values)
    restored = bool(pool is not None and pool.last.get("tyre", False))
    row.update(status=status, message=message, restored=restored, wall_s=time.perf_counter() - start,
               worker=f"{socket.gethostname()}:{os.getpid()}", worker_rss_mb=_rss_mb())
    return row


def _rss_mb() -> float:
    """The worker process's resident memory after the run, MiB."""
    import psutil

    return psutil.Process().memory_info().rss / 2**20


def _metrics(spec: Spec, run: Run, h: cosim.History) -> Dict[str, float]:
    out: Dict[str, float] = {}
    for out_name in spec.metrics.get("peak", ()):
        out[f"peak.{out_name}"] = metrics.peak(getattr(h, out_name))
    for out_name in spec.metrics.get("rms", ()):
        out[f"rms.{out_name}"] = metrics.rms(getattr(h, out_name))
    for out_name in spec.metrics.get("wk_rms", ()):
        out[f"wk_rms.{out_name}"] = metrics.wk_weighted_rms(h.time, getattr(h, out_name))
    if spec.metrics.get("wheel_load_coefficient"):
        out["wheel_load_coefficient"] = metrics.wheel_load_coefficient(h.hubFz, run.scenario.load)
    if spec.metrics.get("lift_off_time"):
        out["lift_off_time"] = metrics.lift_off_time(h.time, h.contactForce)
    return out


_POOL: Optional[cosim.SlavePool] = None


def worker_pool() -> cosim.SlavePool:
    """This process's instances and saved states (kept across the chunks it runs)."""
    global _POOL
    if _POOL is None:
        _POOL = cosim.SlavePool()
    return _POOL


def run_chunk(spec: Spec, indices: Sequence[int], series: bool = False, reuse: bool = True):
    """The rows of the runs `indices` (a task of the sweep, on a worker), and with `series` their
    histories (else None). With `reuse`, the worker's instances are reused and runs with the
    tyre parameters of an earlier run restore its state after initialisation."""
    runs = spec.runs()
    histories: Optional[list] = [] if series else None
    pool = worker_pool() if reuse else None
    return [run_one(spec, runs[i], histories, pool) for i in indices], histories


# ------------------------------------------------------------------------------------------------
# Results


def part_path(out: Path, first: int) -> Path:
    return Path(out) / f"part-{first:06d}.parquet"


def write_part(out: Path, rows: List[Dict[str, object]]) -> Path:
    """Writes a completed chunk's rows as one Parquet file (temporary name, then rename)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = part_path(out, min(int(r["run"]) for r in rows))
    tmp = path.with_suffix(".tmp")
    pq.write_table(pa.Table.from_pylist(rows), tmp)
    os.replace(tmp, path)
    return path


def write_series(out: Path, first: int, histories: list) -> Optional[Path]:
    """The histories of a chunk's runs as one file of the Parquet dataset ``series/`` (long
    format: a row per run and time; read with ``pyarrow.dataset.dataset(out / "series")``)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    if not histories:
        return None
    folder = Path(out) / "series"
    folder.mkdir(exist_ok=True)
    table = pa.concat_tables([pa.table({k: pa.array(v) for k, v in h.items()}) for h in histories])
    path = folder / f"part-{first:06d}.parquet"
    tmp = path.with_suffix(".tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)
    return path


def read_results(out: Path):
    """The sweep's table so far (pyarrow), one row per run, sorted by run; a run two parts hold
    (not written by this engine) counts once."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    parts = sorted(Path(out).glob("part-*.parquet"))
    if not parts:
        return None
    table = pa.concat_tables([pq.read_table(p) for p in parts], promote_options="default")
    runs = table.column("run").to_pylist()
    first = {}
    for k, r in enumerate(runs):
        first.setdefault(r, k)
    order = sorted(first.values(), key=lambda k: runs[k])
    return table.take(order)


def done_runs(out: Path) -> set:
    table = read_results(out)
    return set() if table is None else set(table.column("run").to_pylist())


# ------------------------------------------------------------------------------------------------
# The sweep


def fingerprint(spec: Spec) -> Dict[str, str]:
    """SHA-256 of the spec file and of the FMUs it names: what the results in a folder came from."""
    import hashlib

    files = {"spec": spec.path, "tyre_fmu": spec.tyre_fmu}
    if spec.car_fmu is not None:
        files["car_fmu"] = spec.car_fmu
    return {k: hashlib.sha256(Path(p).read_bytes()).hexdigest() for k, p in files.items()}


def check_origin(spec: Spec, out: Path) -> None:
    """Records where the results in `out` come from (``sweep.json``), or refuses to add to
    results of another spec or FMU."""
    import json

    mine = fingerprint(spec)
    record = Path(out) / "sweep.json"
    if record.is_file():
        theirs = json.loads(record.read_text()).get("sha256", {})
        changed = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
        if changed:
            raise FileExistsError(f"{out} holds results of another {' and '.join(changed)} than {spec.path} names now "
                                  f"(sha256 in {record}): run into another folder")
    else:
        record.write_text(json.dumps({"spec": str(spec.path), "sha256": mine}, indent=2) + "\n")


def _progress_line(line: str) -> None:
    """The default report: on a terminal one line redrawn in place (a progress bar's line), else
    a line per report (a log)."""
    if sys.stderr.isatty() and line.startswith("runs "):
        print(f"\r{line}\x1b[K", end="", file=sys.stderr, flush=True)
    else:
        print(line, file=sys.stderr, flush=True)


def chunks_of(indices: Sequence[int], size: int) -> List[List[int]]:
    return [list(indices[k:k + size]) for k in range(0, len(indices), size)]


def sweep(spec: Spec, out: Path, scheduler: Optional[str] = None, resume: bool = False, chunk: int = 0,
          workers: int = 0, report: Optional[Callable[[str], None]] = None, series: bool = False,
          reuse: bool = True) -> Dict[str, object]:
    """Runs the spec's runs (those no part in `out` holds, with `resume`) on the Dask scheduler at
    `scheduler`, or on a LocalCluster of `workers` processes (default: the machine's cores), one
    thread each; with `series`, the runs' histories too (``series/``, written before the rows of
    their chunk). Returns a summary: runs planned, run now, failed, wall time."""
    from dask.distributed import Client, LocalCluster, as_completed

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs = spec.runs()
    done = done_runs(out)
    if done and not resume:
        raise FileExistsError(f"{out} already holds results of {len(done)} runs: resume them (--resume) or "
                              f"choose another folder")
    check_origin(spec, out)
    todo = [r.index for r in runs if r.index not in done]
    say = report or _progress_line
    start = time.perf_counter()
    cluster = None
    if scheduler:
        client = Client(scheduler, timeout="30s")
    else:
        n = workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0")
        client = Client(cluster)
    ran = failed = 0
    try:
        nworkers = max(1, len(client.scheduler_info()["workers"]))
        size = chunk or max(1, min(16, math.ceil(len(todo) / (4 * nworkers))))
        futures = [client.submit(run_chunk, spec, c, series, reuse,
                                 key=f"ringtire-sweep-{spec.path.stem}-{c[0]}-{c[-1]}-{time.time_ns()}")
                   for c in chunks_of(todo, size)]
        for future in as_completed(futures):
            rows, histories = future.result()
            if histories:
                write_series(out, min(int(r["run"]) for r in rows), histories)
            write_part(out, rows)
            future.release()  # written: the scheduler may forget it (a lost worker's result is not recomputed)
            ran += len(rows)
            failed += sum(1 for r in rows if r["status"] != "ok")
            elapsed = time.perf_counter() - start
            rate = ran / elapsed if elapsed > 0 else 0.0
            left = (len(todo) - ran) / rate if rate > 0 else math.inf
            say(f"runs {len(done) + ran}/{len(runs)}, failed {failed}, {rate * 60:.1f} runs/min, "
                f"{left:.0f} s left")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    wall = time.perf_counter() - start
    summary = {"planned": len(runs), "ran": ran, "failed": failed, "already_done": len(done), "wall_s": wall}
    if report is None and sys.stderr.isatty():
        print(file=sys.stderr)  # end the redrawn progress line
    say(f"sweep {spec.path.name}: {ran} runs in {wall:.1f} s ({failed} failed; {len(done)} done before), "
        f"results in {out}")
    return summary


def table_values(table, columns: Optional[Iterable[str]] = None) -> Dict[str, list]:
    """The table's columns as lists (for comparisons), without where and how fast a run ran (wall
    time, worker, whether its worker had the state to restore)."""
    names = [c for c in (columns or table.column_names) if c not in ("wall_s", "worker", "worker_rss_mb", "restored")]
    return {c: table.column(c).to_pylist() for c in names}
