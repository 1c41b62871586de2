"""The footprint contact in the FMU (contact = 3): the stationary state on the road, the
fixed-axle cleat test against the command line's `ringtire cleat` (the library), the same road
as built-in parameters and as a file, and FMU states over a cleat."""

from __future__ import annotations

import csv
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ringtire_fmu import ringtire_json, run_inputs

R = 0.285  # m, the free radius of the default tyre
LOAD = 2452.5  # N
CLEAT = {"road": 2, "roadHeight": 0.01, "roadFeatureLength": 0.02, "roadStart": 0.3}
FORCES = ["hubFx", "hubFz", "hubMy", "contactForce"]


def footprint(extra=None):
    params = {"contact": 3}
    params.update(extra or {})
    return params


def test_the_tyre_at_rest_on_the_road_carries_the_load(fmus):
    """At rest: hubFz = load to 1e-10 relative; the loaded radius, the deflection, the contact
    length and the vertical stiffness are the library's (`ringtire footprint`): the first three
    to 1e-12, the stiffness to 1e-9 (a secant over +-2 % of the deflection between two Newton
    solves: their residuals, 1e-13 of the load, amplified 25 times and by the road's sampling,
    level here over another range of s than the command line's flat road)."""
    inst = fmus.initialized(footprint())
    names = ["hubFz", "contactForce", "loadedRadius", "deflection", "contactLength", "verticalStiffness"]
    at_start = dict(zip(names, inst.get_reals(names)))
    _, rows = run_inputs(inst, 1e-3, 100, {}, names)
    cli = ringtire_json("footprint")
    for k, row in enumerate(rows):
        assert abs(row[0] - LOAD) < 1e-10 * LOAD, (k, row[0])
        assert abs(row[1] - LOAD) < 1e-10 * LOAD, (k, row[1])
    for name, key in [
        ("loadedRadius", "loaded_radius_m"),
        ("deflection", "deflection_m"),
        ("contactLength", "contact_length_m"),
        ("verticalStiffness", "vertical_stiffness_n_per_m"),
    ]:
        tol = 1e-9 if name == "verticalStiffness" else 1e-12
        assert abs(at_start[name] - cli[key]) <= tol * abs(cli[key]), (name, at_start[name], cli[key])
    # A contact patch of about 61 mm and a deflection of about 4.6 mm (docs/validation.md).
    assert 0.055 < at_start["contactLength"] < 0.065 and 0.004 < at_start["deflection"] < 0.005


def cleat_runs(cli_path, tmp_path, speeds):
    """`ringtire cleat --speeds ... --csv`: {speed: (time, hubFx, hubFz)}."""
    out = tmp_path / "cleat.csv"
    subprocess.run(
        [str(cli_path), "cleat", "--speeds", ",".join(str(v) for v in speeds), "--csv", str(out), "--quiet"],
        check=True,
        capture_output=True,
        timeout=600,
    )
    rows = {}
    with open(out) as f:
        for r in csv.DictReader(f):
            rows.setdefault(float(r["speed_kmh"]), []).append(
                (float(r["time_s"]), float(r["hubFx_N"]), float(r["hubFz_N"]))
            )
    return {v: np.array(x) for v, x in rows.items()}


def fmu_cleat_run(fmus, speed_kmh, steps, extra=None, h=1e-4):
    params = footprint({"Omega": speed_kmh / 3.6 / R, **CLEAT, **(extra or {})})
    inst = fmus.initialized(params)
    _, rows = run_inputs(inst, h, steps, {}, FORCES)
    return rows


def test_the_fixed_axle_cleat_test_is_the_librarys(fmus, cli_path, tmp_path):
    """SAE J2730 style: 10 x 20 mm cleat at 20, 40, 60 km/h, the axle fixed at the loaded radius,
    dt = 1e-4 s. The FMU's hub forces equal `ringtire cleat`'s (the library's FootprintRing run)
    to 1e-9 of their peaks (the same arithmetic: the differences are round-off)."""
    speeds = [20, 40, 60]
    cli = cleat_runs(cli_path, tmp_path, speeds)
    for v in speeds:
        ref = cli[float(v)]
        rows = fmu_cleat_run(fmus, v, len(ref) - 1)
        for k, name in [(1, "hubFx"), (2, "hubFz")]:
            got = rows[:, FORCES.index(name)]
            scale = np.max(np.abs(ref[:, k]))
            err = np.max(np.abs(got - ref[:, k])) / scale
            print(f"{v} km/h {name}: peak {scale:.1f} N, max difference {err:.2e} of it")
            assert err < 1e-9, (v, name, err)
        # The cleat is felt: Fz rises by more than 2 kN over the load, Fx changes sign.
        fz, fx = rows[:, 1], rows[:, 0]
        assert fz.max() - LOAD > 2000.0 and fx.min() < -200.0 < 200.0 < fx.max()


def cleat_table(path: Path) -> Path:
    """The 10 x 20 mm cleat at s = 0.3 m as a two-column table (its corners as vertices, each
    wall two vertices at one s)."""
    path.write_text(
        "# s m, z m: a 10 mm x 20 mm cleat\n"
        "-2 0\n0.3 0\n0.3 0.01\n0.32 0.01\n0.32 0\n2 0\n"
    )
    return path


def test_the_cleat_as_a_file_is_the_built_in_cleat(fmus, unzip_dir, tmp_path):
    """The same road from the parameters, from a table at an absolute path and from a table
    relative to the FMU's resources folder: the same hub forces to 1e-9 relative."""
    steps = 2500  # 0.25 s at 20 km/h: over the cleat and 0.08 s after
    built_in = fmu_cleat_run(fmus, 20, steps)
    table = cleat_table(tmp_path / "cleat.csv")
    from_file = fmu_cleat_run(fmus, 20, steps, {"road": 7, "roadFile": str(table)})
    resources = Path(unzip_dir) / "resources"
    resources.mkdir(exist_ok=True)
    shutil.copy(table, resources / "test-cleat.csv")
    try:
        relative = fmu_cleat_run(fmus, 20, steps, {"road": 7, "roadFile": "test-cleat.csv"})
    finally:
        (resources / "test-cleat.csv").unlink()
    for rows in (from_file, relative):
        for j, name in enumerate(FORCES):
            scale = np.max(np.abs(built_in[:, j]))
            err = np.max(np.abs(rows[:, j] - built_in[:, j])) / scale
            assert err < 1e-9, (name, err)
    assert built_in[:, 1].max() - LOAD > 2000.0


def test_fmu_state_over_a_cleat_reproduces_the_run_bit_for_bit(fmus):
    """A state taken with the cleat entering the footprint: get/set and serialise/deserialise
    (into a fresh instance) continue bit for bit."""
    params = footprint({"Omega": 20 / 3.6 / R, **CLEAT})
    inst = fmus.initialized(params)
    h, n0, n1 = 1e-4, 300, 600  # the cleat reaches the front of the patch at about 0.048 s
    run_inputs(inst, h, n0, {}, FORCES)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    first = run_inputs(inst, h, n1, {}, FORCES, t0=n0 * h)[1]
    assert np.ptp(first[:, 1]) > 1000.0  # the cleat passes within the comparison
    inst.slave.setFMUstate(state)
    second = run_inputs(inst, h, n1, {}, FORCES, t0=n0 * h)[1]
    assert np.array_equal(first, second)
    other = fmus.new("restored")
    other.slave.setupExperiment(startTime=0.0)
    other.set(params)
    other.slave.enterInitializationMode()
    other.slave.exitInitializationMode()
    restored = other.slave.deSerializeFMUstate(blob)
    other.slave.setFMUstate(restored)
    third = run_inputs(other, h, n1, {}, FORCES, t0=n0 * h)[1]
    assert np.array_equal(first, third)
    inst.slave.freeFMUstate(state)
    other.slave.freeFMUstate(restored)


def test_a_road_file_state_carries_its_road(fmus, tmp_path):
    """A state on a road file (road = 7) carries the road as sampled at initialisation: restored
    into an instance initialised after the file changed to a flat road, and with the file gone,
    the run continues over the cleat bit for bit (no file is read after initialisation)."""
    table = cleat_table(tmp_path / "cleat.csv")
    params = footprint({"Omega": 20 / 3.6 / R, "road": 7, "roadFile": str(table)})
    h, n0, n1 = 1e-4, 300, 600
    a = fmus.initialized(params, name="a")
    run_inputs(a, h, n0, {}, FORCES)
    blob = a.slave.serializeFMUstate(a.slave.getFMUstate())
    first = run_inputs(a, h, n1, {}, FORCES, t0=n0 * h)[1]
    assert np.ptp(first[:, 1]) > 1000.0  # the cleat passes within the comparison
    table.write_text("-2 0\n2 0\n")
    b = fmus.initialized(params, name="b")
    flat = run_inputs(b, h, n1, {}, FORCES)[1]
    assert np.ptp(flat[:, 1]) < 1e-6 * LOAD  # b was initialised on the flat road
    table.unlink()
    b.slave.setFMUstate(b.slave.deSerializeFMUstate(blob))
    assert np.array_equal(first, run_inputs(b, h, n1, {}, FORCES, t0=n0 * h)[1])


def test_a_start_time_moves_the_road_with_it(fmus):
    """The wheel centre is at s = 0 at the start time, whatever it is: a run from t = 5 s equals
    the run from 0 (the road's origin in time is the start)."""
    params = footprint({"Omega": 20 / 3.6 / R, **CLEAT})
    a = fmus.initialized(params, name="a")
    ra = run_inputs(a, 1e-4, 1200, {}, FORCES)[1]
    b = fmus.new("b")
    b.initialize(params, start_time=5.0)
    rb = run_inputs(b, 1e-4, 1200, {}, FORCES, t0=5.0)[1]
    assert np.ptp(ra[:, 1]) > 1000.0
    assert np.max(np.abs(ra - rb)) < 1e-9 * np.max(np.abs(ra)), np.max(np.abs(ra - rb))


BUMP = {"road": 3, "roadHeight": 0.01, "roadFeatureLength": 0.2, "roadStart": 0.3, "roadStep": 2e-3}


def bump_vertices():
    """The vertices of the built-in bump (RoadShape::curve: s = start + k roadStep)."""
    h, length, start, step = (BUMP[k] for k in ("roadHeight", "roadFeatureLength", "roadStart", "roadStep"))
    k = np.arange(int(round(length / step)) + 1)
    s = start + k * step
    return s, 0.5 * h * (1.0 - np.cos(2.0 * np.pi * (s - start) / length))


def test_the_bump_as_csv_and_as_opencrg_is_the_built_in_bump(fmus, tmp_path):
    """A 10 mm x 0.2 m (1 - cos) bump from the parameters, as a two-column table and as an
    OpenCRG file written by pyopencrg (KDBI, float64, two long sections 0.2 m apart, the band
    of the tyre's width averaged): the same hub forces to 1e-9 relative at 40 km/h."""
    import pyopencrg as crg

    s, z = bump_vertices()
    table = tmp_path / "bump.csv"
    with open(table, "w") as f:
        f.write("# s m, z m\n")
        for a, b in zip(s, z):
            f.write(f"{float(a)!r}, {float(b)!r}\n")
    road = crg.CrgRoad(
        np.repeat(z[:, None], 2, axis=1), u_inc=BUMP["roadStep"], v=np.array([-0.1, 0.1]), u_start=BUMP["roadStart"]
    )
    opencrg = tmp_path / "bump.crg"
    road.save(str(opencrg), fmt="KDBI")
    steps = 1600  # 0.144 s at 40 km/h: over the bump (0.3 to 0.5 m) and after
    base = {"Omega": 40 / 3.6 / R, "roadStep": BUMP["roadStep"]}
    built_in = fmu_cleat_run(fmus, 40, steps, {**BUMP, **base})
    for path in (table, opencrg):
        rows = fmu_cleat_run(fmus, 40, steps, {**base, "road": 7, "roadFile": str(path)})
        for j, name in enumerate(FORCES):
            scale = np.max(np.abs(built_in[:, j]))
            err = np.max(np.abs(rows[:, j] - built_in[:, j])) / scale
            assert err < 1e-9, (path.name, name, err)
    assert built_in[:, 1].max() - LOAD > 500.0


EDGE = 0.002  # m: the fed cleat's rounded corners


def cleat_height(s):
    """The height of the 10 x 20 mm cleat with corners rounded by EDGE (Cleat::height_at)."""
    start, length, h = CLEAT["roadStart"], CLEAT["roadFeatureLength"], CLEAT["roadHeight"]
    if s < start or s > start + length:
        return 0.0
    a, b = start + EDGE, start + length - EDGE
    if s < a:
        return h - EDGE + np.sqrt(max(EDGE**2 - (a - s) ** 2, 0.0))
    if s > b:
        return h - EDGE + np.sqrt(max(EDGE**2 - (s - b) ** 2, 0.0))
    return h


def fed_run(fmus, speed_kmh, h, t_end, height):
    """The road fed through roadZ by the master (road = 8): at each communication point the
    height at distance + roadQueryX."""
    params = footprint({"Omega": speed_kmh / 3.6 / R, "road": 8, "maxStep": h})
    inst = fmus.initialized(params)
    x_query = inst.get("roadQueryX")
    slave = inst.slave
    vr = {n: inst.vr[n] for n in ("roadZ", "distance", *FORCES)}
    n = int(round(t_end / h))
    out = np.empty((n + 1, len(FORCES)))
    for k in range(n + 1):
        s = slave.getReal([vr["distance"]])[0] + x_query
        slave.setReal([vr["roadZ"]], [height(s)])
        out[k] = slave.getReal([vr[f] for f in FORCES])
        if k < n:
            slave.doStep(k * h, h)
    return x_query, out


def test_the_road_fed_by_the_master_approaches_the_built_in_road(fmus):
    """road = 8 at 20 km/h over the 10 x 20 mm cleat with 2 mm corner radii: the master answers
    one height query per step at roadQueryX ahead, so the FMU knows the road every v h (0.56 mm
    at h = 1e-4 s) and joins the samples by their monotone cubic, against the built-in cleat
    (roadStep 1e-5 m: 314 chords per corner; the default 32 turn the normal in steps of 0.05 rad,
    which alone differ from a finer corner by 8e-4 of the load) at the same step. Where a face
    rises between two samples the FMU cannot know, so the difference falls with h: measured
    4.0e-3, 1.03e-3 and 3.2e-4 of the load at h = 1e-4, 5e-5 and 2.5e-5 s (a factor 3.9, then
    3.2 per halving). Asserted: below 1e-3 of the load at 2.5e-5 s, below 1e-2 at 1e-4 s, and a
    factor of at least 2.5 per halving of h (printed with -s). The issue's 1e-3 at h = 1e-4 s is
    not met for this cleat at 20 km/h (a smooth road meets it: the next test)."""
    t_end = 0.1
    errors = {}
    for h in (1e-4, 5e-5, 2.5e-5):
        n = int(round(t_end / h))
        ref = fmu_cleat_run(fmus, 20, n, {"roadEdgeRadius": EDGE, "maxStep": h, "roadStep": 1e-5}, h=h)
        x_query, fed = fed_run(fmus, 20, h, t_end, cleat_height)
        errors[h] = np.max(np.abs(fed[:, 1] - ref[:, 1])) / LOAD
        print(f"h = {h:g} s: roadQueryX = {x_query:.4f} m, max |hubFz - built-in| = {errors[h]:.3e} of the load")
        assert ref[:, 1].max() - LOAD > 2000.0
    assert errors[2.5e-5] < 1e-3 and errors[1e-4] < 1e-2, errors
    assert errors[5e-5] * 2.5 < errors[1e-4] and errors[2.5e-5] * 2.5 < errors[5e-5], errors


FED_BUMP = {"road": 3, "roadHeight": 0.01, "roadFeatureLength": 0.1, "roadStart": 0.3}


def bump_height(s):
    """The (1 - cos) bump of FED_BUMP."""
    start, length, h = (FED_BUMP[k] for k in ("roadStart", "roadFeatureLength", "roadHeight"))
    return 0.5 * h * (1.0 - np.cos(2.0 * np.pi * (s - start) / length)) if start <= s <= start + length else 0.0


def test_a_smooth_road_fed_by_the_master_is_the_built_in_road_within_1e_3_of_the_load(fmus):
    """road = 8 at 20 km/h over a (1 - cos) bump 10 mm high and 0.1 m long (the hub force rises
    by 5.2 kN), against the built-in bump sampled every 5 um, both at the same step. The fed
    samples are joined by their monotone cubic: measured 3.4e-4, 1.8e-4, 1.6e-4 and 9.4e-5 of the
    load at h = 2e-4, 1e-4, 9.5e-5 and 5e-5 s. Joined by straight lines they gave 6.3e-3, 5.0e-3,
    5.7e-4 and 2.1e-4 (the chords' slopes tilt the contact normals; see road/src/sampled.rs).
    Asserted: below 1e-3 of the load at every step."""
    t_end = 0.1
    for h in (2e-4, 1e-4, 9.5e-5, 5e-5):
        n = int(round(t_end / h))
        params = footprint({"Omega": 20 / 3.6 / R, **FED_BUMP, "maxStep": h, "roadStep": 5e-6})
        _, ref = run_inputs(fmus.initialized(params), h, n, {}, FORCES)
        _, fed = fed_run(fmus, 20, h, t_end, bump_height)
        error = np.max(np.abs(fed[:, 1] - ref[:, 1])) / LOAD
        print(f"h = {h:g} s: max |hubFz - built-in| = {error:.3e} of the load, peak {ref[:, 1].max() - LOAD:.0f} N")
        assert ref[:, 1].max() - LOAD > 5000.0
        assert error < 1e-3, (h, error)


def test_a_fed_road_state_reproduces_the_run_bit_for_bit(fmus):
    """The look-ahead buffer is part of the FMU state: serialised mid-cleat and restored into
    a fresh instance, the run continues bit for bit."""
    params = footprint({"Omega": 20 / 3.6 / R, "road": 8})
    h = 1e-4
    start, length, height = CLEAT["roadStart"], CLEAT["roadFeatureLength"], CLEAT["roadHeight"]

    def steps(inst, k0, k1):
        x_query = inst.get("roadQueryX")
        vr_d, vr_z = inst.vr["distance"], inst.vr["roadZ"]
        rows = []
        for k in range(k0, k1):
            s = inst.slave.getReal([vr_d])[0] + x_query
            inst.slave.setReal([vr_z], [height if start <= s <= start + length else 0.0])
            rows.append(inst.get_reals(FORCES))
            inst.slave.doStep(k * h, h)
        return np.array(rows)

    a = fmus.initialized(params, name="a")
    steps(a, 0, 400)
    blob = a.slave.serializeFMUstate(a.slave.getFMUstate())
    first = steps(a, 400, 900)
    assert np.ptp(first[:, 1]) > 1000.0
    b = fmus.initialized(params, name="b")
    b.slave.setFMUstate(b.slave.deSerializeFMUstate(blob))
    assert np.array_equal(first, steps(b, 400, 900))


@pytest.mark.parametrize("master", ["jacobi", "gauss-seidel", "libcosim"])
def test_the_footprint_under_a_quarter_car_stays_still_at_rest(master):
    """RingTire (contact = 3, a flat road) + QuarterCar (staticHubFz = load), coupled at the
    wheel centre by the fmpy master (Jacobi and Gauss-Seidel) and by libcosim, 1 s at h = 1e-4
    s: |hubZ| and |bodyZ| below 1e-9 m (the issue's bound); the stationary state balances the
    load to round-off, so the measured motion is far below it."""
    from ringtire import cosim as rc

    sc = rc.Scenario(road=rc.Road("flat"), duration=1.0, tyre={"contact": 3})
    road = np.zeros(sc.steps(1e-4) + 1)
    if master == "libcosim":
        hist = rc.run_libcosim(sc, 1e-4, road=road)
    else:
        hist = rc.run_fmpy(sc, 1e-4, scheme=master, road=road)
    print(f"{master}: max |hubZ| {np.max(np.abs(hist.hubZ)):.2e} m, max |bodyZ| {np.max(np.abs(hist.bodyZ)):.2e} m, "
          f"max |hubFz - load| {np.max(np.abs(hist.hubFz - LOAD)):.2e} N")
    assert hist.time[-1] == pytest.approx(1.0, abs=1e-12)
    assert np.max(np.abs(hist.hubZ)) < 1e-9
    assert np.max(np.abs(hist.bodyZ)) < 1e-9
    assert np.max(np.abs(hist.hubFz - LOAD)) < 1e-10 * LOAD


def test_the_shipped_sample_roads(fmus, unzip_dir):
    """resources/ holds the two sample roads; roadFile names them relative to it. The class B
    road is the built-in ISO 8608 road (class B, seed 1, faded in over 2 m) sampled every 20 mm,
    so the hub forces over 1 m of it at 40 km/h agree to 1e-9 relative (LDFI's 14 significant
    digits); the cleat road's first cleat (10 x 20 mm at 2 m, its faces 1 mm ramps below the
    same top corners) gives the built-in sharp cleat's hub force within 1e-3 of its peak
    increment (the ring touches the top corners, which are the same, and the faces only near
    them, where the ramps stand 1 mm off at most; measured 0.84 N of 5359 N)."""
    resources = Path(unzip_dir) / "resources"
    assert sorted(p.name for p in resources.iterdir() if p.suffix == ".crg") == [
        "cleat-road.crg", "iso8608-class-b.crg",
    ]
    omega = 40 / 3.6 / R
    steps = 900  # 0.09 s: 1 m
    random_params = {"Omega": omega, "road": 6, "roadClass": 2, "roadSeed": 1, "roadFade": 2.0,
                     "roadStart": 0.0, "roadStep": 0.02}
    built_in = fmu_cleat_run(fmus, 40, steps, random_params)
    shipped = fmu_cleat_run(fmus, 40, steps, {"Omega": omega, "road": 7, "roadFile": "iso8608-class-b.crg"})
    scale = np.max(np.abs(built_in[:, 1]))
    assert np.max(np.abs(shipped - built_in)) < 1e-9 * scale, np.max(np.abs(shipped - built_in))
    # The cleat at 2 m: the runs from 1.7 m before it (the cleat road read from 0).
    steps = 2200  # 0.2 s at 40 km/h: 2.2 m
    cleat_road = fmu_cleat_run(fmus, 40, steps, {"Omega": omega, "road": 7, "roadFile": "cleat-road.crg"})
    sharp = fmu_cleat_run(fmus, 40, steps, {"Omega": omega, "roadStart": 2.0})
    rise = sharp[:, 1].max() - LOAD
    assert rise > 2000.0
    err = np.max(np.abs(cleat_road[:, 1] - sharp[:, 1]))
    print(f"cleat road against the sharp cleat: {err:.2f} N of a {rise:.0f} N peak increment")
    assert err < 1e-3 * rise, (err, rise)


@pytest.mark.parametrize(
    "road_name, h", [("cleat-road.crg", 1e-4), ("cleat-road.crg", 5e-5), ("iso8608-class-b.crg", 1e-4)]
)
def test_cosimulation_over_the_shipped_roads_agrees_with_the_monolithic_reference(road_name, h, unzip_dir):
    """RingTire (footprint, a shipped road read by the FMU) under QuarterCar at 40 km/h for 0.8 s
    (both cleats of the cleat road; 8.9 m of the class B road), Jacobi (fmpy), against the
    monolithic reference (`ringtire coupled --footprint-road`, the same system integrated as one
    at the same step): the peak hubFz and the peak |bodyAcc| within 1 % (the issue's bound;
    measured on the cleat road 2.0e-5 and 6.2e-6 at h = 1e-4 s, 2.5e-6 and 1.2e-6 at 5e-5 s:
    printed with -s)."""
    from ringtire import cosim as rc

    road_file = str(Path(unzip_dir) / "resources" / road_name)
    tyre = {"contact": 3, "Omega": 40 / 3.6 / R, "road": 7, "roadFile": road_file}
    sc = rc.Scenario(road=rc.Road("flat"), duration=0.8, tyre=tyre)
    cosim = rc.run_fmpy(sc, h, road=np.zeros(sc.steps(h) + 1))
    mono, _ = rc.monolithic(sc, h)
    fz = (cosim.hubFz.max(), mono.hubFz.max())
    acc = (np.max(np.abs(cosim.bodyAcc)), np.max(np.abs(mono.bodyAcc)))
    print(f"{road_name}, h = {h:g} s: peak hubFz {fz[0]:.2f} N (monolithic {fz[1]:.2f} N, {abs(fz[0] / fz[1] - 1):.2e}); "
          f"peak |bodyAcc| {acc[0]:.4f} m/s2 (monolithic {acc[1]:.4f}, {abs(acc[0] / acc[1] - 1):.2e})")
    assert fz[1] - LOAD > (2000.0 if road_name.startswith("cleat") else 100.0)  # the road is felt
    assert abs(fz[0] / fz[1] - 1) < 0.01
    assert abs(acc[0] / acc[1] - 1) < 0.01
