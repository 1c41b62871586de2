"""The sweep spec (python/ringtire/sweep/spec.py): a valid spec gives the runs of its design (a
full grid in product order; Latin hypercube and Sobol' samples that stratify every factor's
range), and a bad spec is refused before anything runs with the file, the line and the reason,
checked against the FMUs' own model descriptions (names and declared ranges)."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from ringtire import cosim
from ringtire.sweep import SpecError, load
from ringtire_fmu import FMU_PATH

CAR_FMU = FMU_PATH.with_name("QuarterCar.fmu")


@pytest.fixture(autouse=True)
def _fmus():
    for path in (FMU_PATH, CAR_FMU):
        if not path.is_file():
            pytest.fail(f"{path} is missing: build the FMUs with ./scripts/build-fmu", pytrace=False)


def spec(tmp_path: Path, body: str, car: bool = True) -> Path:
    fmus = f'[fmus]\ntyre = "{FMU_PATH}"\n' + (f'car = "{CAR_FMU}"\n' if car else "")
    path = tmp_path / "sweep.toml"
    path.write_text(fmus + body)
    return path


GRID = """
[scenario]
duration = 0.2
step = 1e-4
master = "gauss-seidel"

[road]
kind = "bump"
bump_length = 0.3

[tyre]
Omega = 80.0

[factors]
design = "grid"
"tyre.load" = [2000.0, 2500.0, 3000.0]
"road.bump_height" = [0.005, 0.01]

[metrics]
peak = ["hubFz", "bodyAcc"]
wk_rms = ["bodyAcc"]
wheel_load_coefficient = true
"""


def test_a_grid_runs_every_combination_in_product_order(tmp_path):
    s = load(spec(tmp_path, GRID))
    runs = s.runs()
    levels = list(itertools.product([2000.0, 2500.0, 3000.0], [0.005, 0.01]))
    assert [(r.factors["tyre.load"], r.factors["road.bump_height"]) for r in runs] == levels
    assert [r.index for r in runs] == list(range(6))
    for r, (load_n, height) in zip(runs, levels):
        sc = r.scenario
        assert sc.tyre == {"Omega": 80.0, "load": load_n} and sc.duration == 0.2
        assert sc.road == cosim.Road(kind="bump", bump_length=0.3, bump_height=height)
        assert sc.tyre_parameters()["load"] == load_n  # the factor, not the car's static force
    assert (s.step, s.master, s.car_fmu) == (1e-4, "gauss-seidel", CAR_FMU)
    assert s.metrics == {"peak": ("hubFz", "bodyAcc"), "wk_rms": ("bodyAcc",), "wheel_load_coefficient": True}


def sampled(design: str, n: int, seed: int) -> str:
    return f"""
[factors]
design = "{design}"
samples = {n}
seed = {seed}
"tyre.load" = [2000.0, 3000.0]
"car.ks" = [15000.0, 30000.0]

[metrics]
rms = ["hubFz"]
"""


@pytest.mark.parametrize("design", ["lhs", "sobol"])
def test_sampled_designs_stratify_each_range_and_repeat_with_their_seed(design, tmp_path):
    """n = 16 points: each factor's range, cut into 16 equal intervals, holds exactly one point per
    interval (a Latin hypercube by construction; the first 2^m points of a scrambled Sobol'
    sequence by its net property), the same seed gives the same points, another seed others."""
    n = 16
    runs = load(spec(tmp_path, sampled(design, n, 7))).runs()
    assert len(runs) == n
    for name, (lo, hi) in {"tyre.load": (2000.0, 3000.0), "car.ks": (15000.0, 30000.0)}.items():
        x = np.array([r.factors[name] for r in runs])
        assert np.all((x >= lo) & (x < hi))
        cells = np.floor((x - lo) / (hi - lo) * n).astype(int)
        assert sorted(cells) == list(range(n)), (name, sorted(cells))
    assert all(r.scenario.tyre["load"] == r.factors["tyre.load"] and r.scenario.car["ks"] == r.factors["car.ks"]
               for r in runs)
    again = load(spec(tmp_path, sampled(design, n, 7))).runs()
    assert [r.factors for r in again] == [r.factors for r in runs]
    other = load(spec(tmp_path, sampled(design, n, 8))).runs()
    assert [r.factors for r in other] != [r.factors for r in runs]


def refused(tmp_path: Path, body: str, line: int, *needles: str, car: bool = True) -> None:
    path = spec(tmp_path, body, car)
    with pytest.raises(SpecError) as err:
        load(path)
    message = str(err.value)
    assert message.startswith(f"{path}:{line}: "), message
    for needle in needles:
        assert needle in message, message


def test_an_unknown_parameter_is_refused_with_its_line(tmp_path):
    body = GRID.replace('"tyre.load" = [', '"tyre.lood" = [')
    line = spec(tmp_path, body).read_text().splitlines().index('"tyre.lood" = [2000.0, 2500.0, 3000.0]') + 1
    refused(tmp_path, body, line, "RingTire.fmu has no parameter 'lood'", "load")


def test_a_value_outside_the_fmus_declared_range_is_refused(tmp_path):
    body = GRID.replace("[2000.0, 2500.0, 3000.0]", "[2000.0, -5.0]")
    line = spec(tmp_path, body).read_text().splitlines().index('"tyre.load" = [2000.0, -5.0]') + 1
    refused(tmp_path, body, line, "load = -5.0 is outside [0.0, 100000000.0]")
    body = GRID.replace("Omega = 80.0", "Omega = 80.0\nnodes = 2")  # an Integer below its min
    line = spec(tmp_path, body).read_text().splitlines().index("nodes = 2") + 1
    refused(tmp_path, body, line, "nodes = 2 is outside")


def test_unknown_metrics_masters_designs_and_outputs_are_refused(tmp_path):
    lines = spec(tmp_path, GRID).read_text().splitlines()
    refused(tmp_path, GRID.replace("wheel_load_coefficient = true", "crest_factor = true"),
            lines.index("wheel_load_coefficient = true") + 1, "unknown metric 'crest_factor'", "wk_rms")
    refused(tmp_path, GRID.replace('master = "gauss-seidel"', 'master = "newton"'),
            lines.index('master = "gauss-seidel"') + 1, "master = 'newton' is unknown", "jacobi")
    refused(tmp_path, GRID.replace('design = "grid"', 'design = "halton"'),
            lines.index('design = "grid"') + 1, "design = 'halton' is unknown")
    refused(tmp_path, GRID.replace('peak = ["hubFz", "bodyAcc"]', 'peak = ["hubFy"]'),
            lines.index('peak = ["hubFz", "bodyAcc"]') + 1, "must list outputs among", "hubFz")
    refused(tmp_path, GRID.replace('"road.bump_height"', '"road.bump_heigth"'),
            lines.index('"road.bump_height" = [0.005, 0.01]') + 1, "road.bump_heigth is unknown", "bump_height")


def test_car_outputs_and_parameters_need_the_car_fmu(tmp_path):
    body = GRID.replace("[tyre]", "[tyre]")
    lines = spec(tmp_path, body, car=False).read_text().splitlines()
    refused(tmp_path, body, lines.index('peak = ["hubFz", "bodyAcc"]') + 1, "bodyAcc are the car's", car=False)
    body = sampled("lhs", 8, 1)
    lines = spec(tmp_path, body, car=False).read_text().splitlines()
    refused(tmp_path, body, lines.index('"car.ks" = [15000.0, 30000.0]') + 1, "the spec names no car FMU", car=False)


def test_a_sampled_design_needs_ranges_and_a_sample_count(tmp_path):
    body = sampled("sobol", 16, 1).replace("[2000.0, 3000.0]", "[3000.0, 2000.0]")
    lines = spec(tmp_path, body).read_text().splitlines()
    refused(tmp_path, body, lines.index('"tyre.load" = [3000.0, 2000.0]') + 1, "a range [low, high], low < high")
    body = sampled("lhs", 16, 1).replace("samples = 16\n", "")
    lines = spec(tmp_path, body).read_text().splitlines()
    refused(tmp_path, body, lines.index('design = "lhs"') + 1, "needs samples = N")


def test_a_missing_fmu_or_bad_toml_is_refused_before_anything_runs(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text('[fmus]\ntyre = "nowhere/RingTire.fmu"\n' + GRID)
    with pytest.raises(SpecError) as err:
        load(path)
    assert str(err.value).startswith(f"{path}:2: FMU not found: {tmp_path / 'nowhere' / 'RingTire.fmu'}")
    assert "cargo run -p fmu-build --release" in str(err.value)
    path.write_text("[factors\n")
    with pytest.raises(SpecError, match="not valid TOML"):
        load(path)
    with pytest.raises(SpecError, match="cannot read the sweep spec"):
        load(tmp_path / "absent.toml")


def test_the_example_spec_reads_as_its_comment_says():
    path = Path(__file__).resolve().parents[2] / "examples" / "sweep_speed_mass_road.toml"
    s = load(path)
    runs = s.runs()
    assert len(runs) == 4 * 5 * 3 * 5 and (s.tyre_fmu, s.car_fmu) == (FMU_PATH, CAR_FMU)
    r = runs[-1]
    assert r.scenario.road == cosim.Road(kind="random", fade=2.0, road_class="C", seed=5)
    assert r.scenario.load == pytest.approx((550.0 + 40.0) * 9.81)  # the car's static wheel force
