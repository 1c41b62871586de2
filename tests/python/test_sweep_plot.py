"""ringtire-sweep plot (python/ringtire/sweep/plot.py) on a results folder written by the engine's
own writer: the plotted series are the means and ranges of the table's ok runs, and the pictures
are a PNG and an SVG of the requested size and labels."""

from __future__ import annotations

import struct

import pytest

from ringtire.sweep import engine, plot


def results(tmp_path):
    out = tmp_path / "results"
    out.mkdir()
    rows = []
    for run, (omega, cls, seed) in enumerate((o, c, s) for o in (50.0, 100.0) for c in ("A", "B") for s in (1, 2)):
        rows.append({"run": run, "factor.tyre.Omega": omega, "factor.road.road_class": cls, "factor.road.seed": seed,
                     "peak.hubFz": 10.0 * omega + (1000.0 if cls == "B" else 0.0) + seed, "status": "ok",
                     "message": "", "restored": False, "wall_s": 0.1, "worker": "w:1"})
    rows.append({**rows[0], "run": 8, "peak.hubFz": float("nan"), "status": "error", "message": "refused"})
    engine.write_part(out, rows[:4])
    engine.write_part(out, rows[4:])
    return out


def test_the_series_are_the_means_and_ranges_of_the_ok_runs(tmp_path):
    data = plot.series(results(tmp_path), "peak.hubFz", "tyre.Omega", by="road.road_class")
    assert data == {"A": ([50.0, 100.0], [501.5, 1001.5], [501.0, 1001.0], [502.0, 1002.0]),
                    "B": ([50.0, 100.0], [1501.5, 2001.5], [1501.0, 2001.0], [1502.0, 2002.0])}
    alone = plot.series(tmp_path / "results", "peak.hubFz", "tyre.Omega")
    assert alone == {None: ([50.0, 100.0], [1001.5, 1501.5], [501.0, 1001.0], [1502.0, 2002.0])}


def test_the_pictures_are_a_png_and_an_svg_with_the_labels(tmp_path):
    out = results(tmp_path)
    png, svg = tmp_path / "peak.png", tmp_path / "peak.svg"
    plot.plot(out, "peak.hubFz", "tyre.Omega", png, by="road.road_class")
    head = png.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", head[16:24]) == (840, 540)  # 7 x 4.5 in at 120 dpi
    plot.plot(out, "peak.hubFz", "tyre.Omega", svg, by="road.road_class")
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text
    # matplotlib writes text as glyph paths; the labels are in its comments/ids of the text objects
    assert "road.road_class = A" in text and "tyre.Omega" in text


def test_unknown_metrics_factors_and_formats_are_refused(tmp_path):
    out = results(tmp_path)
    with pytest.raises(ValueError, match="metric 'peak.hubFx' is not in the table"):
        plot.series(out, "peak.hubFx", "tyre.Omega")
    with pytest.raises(ValueError, match="factor 'tyre.load' is not in the table"):
        plot.series(out, "peak.hubFz", "tyre.load")
    with pytest.raises(ValueError, match="suffix must be .png or .svg"):
        plot.plot(out, "peak.hubFz", "tyre.Omega", tmp_path / "peak.jpg")
