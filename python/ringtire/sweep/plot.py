"""``ringtire-sweep plot``: a metric of a sweep's table against one factor, one line per level of a
second factor if given (PNG or SVG, by the file's suffix; matplotlib's Agg backend, no display).

Where other factors vary too, each point is the mean over the runs at that x (and level), with
the range of those runs as a band. Only runs with status ``ok`` count."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from . import engine
from .engine import read_results

Series = Dict[object, Tuple[List[float], List[float], List[float], List[float]]]


def series(out: Path, metric: str, x: str, by: Optional[str] = None) -> Series:
    """Per level of `by` (one level, None, without it): x, mean, min and max of `metric`."""
    table = read_results(out)
    if table is None:
        raise ValueError(f"{out} holds no results (part-*.parquet)")
    names = table.column_names
    factors = sorted(c[len("factor."):] for c in names if c.startswith("factor."))
    metrics = [c for c in names if not c.startswith("factor.") and c not in
               engine.STATUS_COLUMNS]
    if metric not in metrics:
        raise ValueError(f"metric {metric!r} is not in the table (its metrics: {', '.join(metrics)})")
    for name in (x, by):
        if name is not None and name not in factors:
            raise ValueError(f"factor {name!r} is not in the table (its factors: {', '.join(factors)})")
    rows = [r for r in table.to_pylist() if r["status"] == "ok"]
    if not rows:
        raise ValueError(f"{out} holds no run with status ok")
    groups: Dict[object, Dict[float, List[float]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        groups[r[f"factor.{by}"] if by else None][float(r[f"factor.{x}"])].append(float(r[metric]))
    out_series: Series = {}
    for level in sorted(groups, key=lambda v: (str(type(v)), v)):
        xs = sorted(groups[level])
        ys = [groups[level][v] for v in xs]
        out_series[level] = (xs, [sum(y) / len(y) for y in ys], [min(y) for y in ys], [max(y) for y in ys])
    return out_series


def plot(out: Path, metric: str, x: str, to: Path, by: Optional[str] = None) -> Series:
    """Draws `metric` against factor `x` (lines per level of factor `by`) into `to` (.png or
    .svg); returns the plotted series."""
    to = Path(to)
    if to.suffix.lower() not in (".png", ".svg"):
        raise ValueError(f"picture {to}: the suffix must be .png or .svg, not {to.suffix!r}")
    data = series(out, metric, x, by)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    for level, (xs, mean, lo, hi) in data.items():
        label = f"{by} = {level}" if by else None
        line, = ax.plot(xs, mean, marker="o", label=label)
        if any(a != b for a, b in zip(lo, hi)):
            ax.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
    ax.set_xlabel(x)
    ax.set_ylabel(metric)
    ax.set_title(f"{metric} against {x}" + (f" by {by}" if by else ""))
    ax.grid(True, alpha=0.3)
    if by:
        ax.legend()
    fig.tight_layout()
    to.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(to, metadata={"Software": None} if to.suffix.lower() == ".png" else {"Date": None})
    plt.close(fig)
    return data
