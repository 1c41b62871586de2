//! `ringtire footprint` and `ringtire cleat`: physical facts of their JSON and CSV outputs (the
//! flat road carries the load, the cleat hits and the tyre rings, the enveloping test is
//! symmetric), the files they write, and one-line errors naming the parameter, its value and
//! its range.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn ringtire(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ringtire")).args(args).output().expect("run ringtire")
}

fn stdout(out: &Output) -> String {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone()).unwrap()
}

fn json(args: &[&str]) -> Value {
    let out = ringtire(args);
    assert!(out.status.success(), "ringtire {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// Runs a bad command: non-zero exit, exactly one line on stderr, nothing on stdout.
fn one_line_error(args: &[&str]) -> String {
    let out = ringtire(args);
    assert!(!out.status.success(), "ringtire {args:?} should fail");
    assert!(out.stdout.is_empty(), "nothing on stdout: {}", String::from_utf8_lossy(&out.stdout));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected, got: {err}");
    err
}

/// A fresh directory per test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ringtire-footprint-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} in {v}"))
}

/// The columns of a CSV table by header name.
fn columns(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    let mut cols = vec![Vec::new(); header.len()];
    for line in lines {
        for (c, field) in cols.iter_mut().zip(line.split(',')) {
            c.push(field.parse::<f64>().unwrap_or_else(|_| panic!("a number: `{field}` in `{line}`")));
        }
    }
    (header, cols)
}

fn column<'a>(table: &'a (Vec<String>, Vec<Vec<f64>>), name: &str) -> &'a [f64] {
    let k = table.0.iter().position(|h| h == name).unwrap_or_else(|| panic!("column {name} in {:?}", table.0));
    &table.1[k]
}

#[test]
fn on_a_flat_road_the_contact_carries_the_load() {
    let v = json(&["footprint", "--json", "--nodes", "64"]);
    let load = 2452.5;
    let (fz, fx) = (v["contact_force_n"][1].as_f64().unwrap(), v["contact_force_n"][0].as_f64().unwrap());
    // The Newton tolerance on the load is 1e-12 relative (measured 7e-15).
    assert!((fz - load).abs() <= 1e-9 * load, "contact force {fz} N vs the load {load} N");
    assert!(fx.abs() <= 1e-9 * load, "no longitudinal force on a flat road: {fx}");
    // The sidewalls pass the load to the wheel centre.
    let hub = v["hub_force_n"][1].as_f64().unwrap();
    assert!((hub - load).abs() <= 1e-9 * load, "hub force {hub} N");
    // Loaded radius = free radius - deflection (the definition, to round-off).
    let (rl, rf, d) = (num(&v, "loaded_radius_m"), num(&v, "free_radius_m"), num(&v, "deflection_m"));
    assert!((rl - (rf - d)).abs() <= 1e-15, "{rl} vs {rf} - {d}");
    assert!(d > 0.0 && d < 0.05 * rf, "deflection {d} m");
    assert_eq!(
        num(&v, "wheel_centre_height_m"),
        rl,
        "on a flat road at z = 0 the wheel centre is at the loaded radius"
    );
    // The patch: shorter than the chord of the free ring at that deflection, 2 sqrt(2 R d)
    // (the bending-stiff ring flattens over part of it, and part of the deflection is the tread
    // layer's compression); measured 0.58 of it.
    let (a, chord) = (num(&v, "contact_length_m"), 2.0 * (2.0 * rf * d).sqrt());
    assert!(a > 0.3 * chord && a < chord, "contact length {a} m, chord {chord} m");
    // The pressure: positive inside the patch, zero at its ends, symmetric about x = 0 (the
    // stationary state of the undamped rotating ring is, on a frictionless road), and its integral times the
    // width is the load (trapezoids over the contact points against their sum: within 3 %,
    // measured -1.1 %).
    let p: Vec<(f64, f64)> = v["pressure"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| (q["x_m"].as_f64().unwrap(), q["pressure_pa"].as_f64().unwrap()))
        .collect();
    assert_eq!((p[0].1, p[p.len() - 1].1), (0.0, 0.0));
    assert!(p[1..p.len() - 1].iter().all(|q| q.1 > 0.0), "{p:?}");
    let n = p.len();
    for k in 0..n {
        assert!(
            (p[k].0 + p[n - 1 - k].0).abs() < 1e-9
                && (p[k].1 - p[n - 1 - k].1).abs() < 1e-6 * num(&v, "peak_pressure_pa")
        );
    }
    let integral: f64 = p.windows(2).map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0)).sum::<f64>() * 0.085;
    assert!((integral - load).abs() < 0.03 * load, "pressure integral {integral} N");
    // Holding the wheel centre at that loaded radius gives back the load (the two controls
    // agree to the Newton tolerance).
    let held = json(&["footprint", "--json", "--nodes", "64", "--loaded-radius", &rl.to_string()]);
    assert_eq!(held["control"], "loaded_radius");
    let f = held["contact_force_n"][1].as_f64().unwrap();
    assert!((f - load).abs() <= 1e-6 * load, "{f} N at the loaded radius {rl} m");
    // The text output says the same.
    let text = stdout(&ringtire(&["footprint", "--nodes", "64"]));
    for key in
        ["loaded radius", "deflection", "contact length", "vertical stiffness", "contact force", "hub force", "Newton"]
    {
        assert!(text.contains(key), "{key} in\n{text}");
    }
    assert!(text.contains(&format!("{:.4} mm", rl * 1e3)), "{text}");
}

#[test]
fn a_stiffer_tread_layer_shortens_the_patch_and_modes_are_listed() {
    let soft = json(&["footprint", "--json", "--nodes", "64", "--k-footprint", "2e7", "--modes", "4"]);
    let stiff = json(&["footprint", "--json", "--nodes", "64", "--kFootprint", "2e8"]);
    assert!(num(&stiff, "contact_length_m") < num(&soft, "contact_length_m"));
    assert!(num(&stiff, "vertical_stiffness_n_per_m") > num(&soft, "vertical_stiffness_n_per_m"));
    assert!(num(&stiff, "peak_pressure_pa") > num(&soft, "peak_pressure_pa"));
    let modes = soft["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 4);
    let f: Vec<f64> = modes.iter().map(|m| m["frequency_hz"].as_f64().unwrap()).collect();
    assert!(f[0] > 0.0 && f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
    // --contact-points is the spec's contactPoints.
    let v = json(&["footprint", "--json", "--nodes", "64", "--contact-points", "8"]);
    assert_eq!(v["contact_points_per_element"].as_u64(), Some(8));
    let help = stdout(&ringtire(&["footprint", "--help"]));
    for flag in ["--kFootprint <N/m2>", "[alias: --k-footprint]", "--cFootprint <N.s/m2>", "--contactPoints <COUNT>"] {
        assert!(help.contains(flag), "{flag} in\n{help}");
    }
}

#[test]
fn footprint_writes_the_pressure_table_and_the_pictures() {
    let dir = temp_dir("files");
    let csv = dir.join("a/pressure.csv");
    let svg = dir.join("b/footprint.svg");
    let v = json(&[
        "footprint",
        "--json",
        "--nodes",
        "64",
        "--road",
        "cleat",
        "--edge-radius",
        "0.004",
        "--csv",
        csv.to_str().unwrap(),
        "--out",
        svg.to_str().unwrap(),
    ]);
    let table = columns(&std::fs::read_to_string(&csv).unwrap());
    assert_eq!(table.0, ["x_m", "pressure_Pa"]);
    let pressure = v["pressure"].as_array().unwrap();
    assert_eq!(column(&table, "x_m").len(), pressure.len());
    for (x, q) in column(&table, "pressure_Pa").iter().zip(pressure) {
        assert_eq!(*x, q["pressure_pa"].as_f64().unwrap());
    }
    // On a centred cleat the load is carried all the same, on the cleat's top and rounded
    // corners alone: the patch is about the cleat's 20 mm (measured 23.9 mm, the tread wrapping
    // the corners), far shorter than the flat road's 60 mm.
    assert!((v["contact_force_n"][1].as_f64().unwrap() - 2452.5).abs() < 1e-9 * 2452.5);
    let a = num(&v, "contact_length_m");
    assert!(a > 0.02 && a < 0.03, "{a}");
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    assert_eq!(v["files"][0].as_str(), Some(svg.to_str().unwrap()));
    // A directory: the three files; a .png: a PNG.
    let out = stdout(&ringtire(&["footprint", "--nodes", "64", "--out", dir.join("pics").to_str().unwrap()]));
    for ext in ["png", "svg", "csv"] {
        let f = dir.join(format!("pics/footprint.{ext}"));
        assert!(f.exists() && out.contains(&format!("wrote {}", f.display())), "{out}");
    }
    let png = dir.join("c.png");
    stdout(&ringtire(&["footprint", "--nodes", "64", "--out", png.to_str().unwrap()]));
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    // --csv -: the table alone on standard output.
    let piped = stdout(&ringtire(&["footprint", "--nodes", "64", "--csv", "-"]));
    assert!(piped.starts_with("x_m,pressure_Pa\n") && !piped.contains("loaded radius"), "{piped}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_road_file_is_the_same_road_as_the_shape() {
    let dir = temp_dir("road-file");
    let file = dir.join("cleat.csv");
    // The sharp 10 x 20 mm cleat centred under the wheel, as `--road cleat` makes it.
    std::fs::write(&file, "# s, z (m)\n-1, 0\n-0.01, 0\n-0.01\t0.01\n0.01 0.01\n0.01, 0\n1, 0\n").unwrap();
    let a = json(&["footprint", "--json", "--nodes", "64", "--road-file", file.to_str().unwrap()]);
    let b = json(&["footprint", "--json", "--nodes", "64", "--road", "cleat"]);
    for key in ["loaded_radius_m", "deflection_m", "contact_length_m", "vertical_stiffness_n_per_m"] {
        let (x, y) = (num(&a, key), num(&b, key));
        assert!((x - y).abs() <= 1e-9 * y.abs(), "{key}: {x} vs {y}");
    }
    assert!(a["road"].as_str().unwrap().contains("cleat.csv"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_cleat_hits_the_axle_and_the_tyre_rings_after_it() {
    let dir = temp_dir("cleat");
    let csv = dir.join("cleat.csv");
    let args = ["cleat", "--json", "--nodes", "64", "--speeds", "30", "--duration-after", "0.02", "--quiet"];
    let v = json(&[&args[..], &["--csv", csv.to_str().unwrap()]].concat());
    let run = &v["runs"][0];
    let load = num(&v, "load_n");
    assert_eq!(load, 2452.5);
    // A 10 mm cleat at 30 km/h: the vertical force rises well above the load (measured +3.4 kN).
    assert!(num(run, "peak_fz_n") > 1.2 * load, "{run}");
    assert!(num(run, "peak_fz_increment_n") > 0.2 * load);
    // The longitudinal force pushes the axle back as the tyre climbs and forward as it comes
    // down: both signs, each beyond 5 % of the load.
    assert!(num(run, "fx_min_n") < -0.05 * load && num(run, "fx_max_n") > 0.05 * load, "{run}");
    assert!((num(run, "omega_rad_s") - 30.0 / 3.6 / 0.285).abs() < 1e-12);
    // The table: units in the header, one row per step from t = 0, the static state first.
    let text = std::fs::read_to_string(&csv).unwrap();
    let table = columns(&text);
    assert_eq!(
        table.0,
        [
            "time_s",
            "speed_kmh",
            "s_m",
            "x_m",
            "hubFx_N",
            "hubFz_N",
            "dFz_N",
            "baseU_m",
            "baseW_m",
            "contactFx_N",
            "contactFz_N",
            "activePoints",
            "maxPenetration_m"
        ]
    );
    let (t, fz, fx) = (column(&table, "time_s"), column(&table, "hubFz_N"), column(&table, "hubFx_N"));
    assert_eq!(t.len(), run["steps"].as_u64().unwrap() as usize + 1);
    assert_eq!((t[0], t[1], t[2]), (0.0, 1e-4, 2e-4));
    assert!((fz[0] - load).abs() < 1e-9 * load && fx[0].abs() < 1e-9 * load, "static at t = 0: {} {}", fz[0], fx[0]);
    assert_eq!(fz.iter().copied().fold(f64::MIN, f64::max), num(run, "peak_fz_n"));
    assert!(fx.iter().any(|&f| f > 0.05 * load) && fx.iter().any(|&f| f < -0.05 * load));
    // The road moves at v under the wheel: s = v t; the peak is on the cleat (|x| < 0.1 m).
    let s = column(&table, "s_m");
    assert!((s[100] - 30.0 / 3.6 * 1e-2).abs() < 1e-12);
    assert!(num(run, "peak_fz_x_m").abs() < 0.1, "{run}");
    // Before the cleat nothing happens: the force stays at the load until the cleat is within
    // a patch length of the wheel centre.
    let x = column(&table, "x_m");
    let quiet = fz.iter().zip(x).filter(|(_, x)| **x < -0.2).map(|(f, _)| (f - load).abs()).fold(0.0, f64::max);
    assert!(quiet < 1e-6 * load, "{quiet} N before the cleat");
    // The summary names the speed and the peak; --out a .svg draws the forces.
    let svg = dir.join("pictures/cleat.svg");
    let text = stdout(&ringtire(&[
        "cleat",
        "--nodes",
        "64",
        "--speeds",
        "30",
        "--duration-after",
        "0.02",
        "--quiet",
        "--out",
        svg.to_str().unwrap(),
    ]));
    assert!(text.contains("dFz peak") && text.contains("Fx range") && text.contains("      30 "), "{text}");
    assert!(text.contains(&format!("wrote {}", svg.display())), "{text}");
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_enveloping_test_is_symmetric_about_the_cleat() {
    let dir = temp_dir("enveloping");
    let csv = dir.join("enveloping.csv");
    let v = json(&[
        "cleat",
        "--quasi-static",
        "--json",
        "--nodes",
        "64",
        "--quiet",
        "--csv",
        csv.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    let pts = v["points"].as_array().unwrap();
    let n = pts.len();
    assert!(n >= 21 && n % 2 == 1, "{n} positions");
    let fz: Vec<f64> = pts.iter().map(|p| p["hub_fz_n"].as_f64().unwrap()).collect();
    let fx: Vec<f64> = pts.iter().map(|p| p["hub_fx_n"].as_f64().unwrap()).collect();
    let x: Vec<f64> = pts.iter().map(|p| p["x_m"].as_f64().unwrap()).collect();
    let load = num(&v["static"], "hub_fz_n");
    let rise = num(&v, "peak_fz_increment_n");
    assert!(rise > 0.2 * load, "the cleat lifts the force: +{rise} N");
    // (Equal but for the JSON round trip: serde_json's parser may be one ulp off.)
    assert!((num(&v, "peak_fz_n") - load - rise).abs() < 1e-9 * rise);
    // The positions are symmetric about the cleat's centre, and so are the forces: Fz even, Fx
    // odd, within 1 % of the peak increment (measured 1e-14: only Omega = 0.01 rad/s breaks
    // the symmetry).
    for k in 0..n {
        assert!((x[k] + x[n - 1 - k]).abs() < 1e-15, "{} vs {}", x[k], x[n - 1 - k]);
        assert!((fz[k] - fz[n - 1 - k]).abs() <= 0.01 * rise, "x = {}: {} vs {}", x[k], fz[k], fz[n - 1 - k]);
        assert!((fx[k] + fx[n - 1 - k]).abs() <= 0.01 * rise, "x = {}: {} vs {}", x[k], fx[k], fx[n - 1 - k]);
    }
    // Far from the cleat the axle carries the flat road's load (the axle is at its loaded
    // radius); ahead of the cleat the force pushes the axle back.
    assert!((fz[0] - load).abs() < 1e-6 * load && (fz[n - 1] - load).abs() < 1e-6 * load, "{} {}", fz[0], fz[n - 1]);
    assert!(num(&v, "fx_min_n") < -0.05 * load && num(&v, "fx_max_n") > 0.05 * load);
    let ahead = fx.iter().zip(&x).filter(|(_, x)| **x < 0.0).map(|(f, _)| *f).fold(f64::INFINITY, f64::min);
    assert_eq!(ahead, num(&v, "fx_min_n"));
    // The table has the JSON's numbers; the picture's three files are in the directory.
    let table = columns(&std::fs::read_to_string(&csv).unwrap());
    // (To the JSON round trip, whose parser may be one ulp off.)
    let same =
        |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p - q).abs() <= 1e-14 * q.abs());
    assert!(same(column(&table, "hubFz_N"), &fz) && same(column(&table, "x_m"), &x));
    let files: Vec<&str> = v["files"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
    assert_eq!(files.len(), 3);
    for ext in ["png", "svg", "csv"] {
        assert!(dir.join(format!("cleat.{ext}")).exists(), "cleat.{ext} in {files:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_inputs_name_the_parameter_its_value_and_range() {
    let e = one_line_error(&["footprint", "--nodes", "64", "--k-footprint", "-1"]);
    assert!(e.contains("kFootprint") && e.contains("-1") && e.contains("(0, 1e12]"), "{e}");
    let e = one_line_error(&["footprint", "--contactPoints", "0"]);
    assert!(e.contains("contactPoints") && e.contains("= 0") && e.contains("[1, 64]"), "{e}");
    let e = one_line_error(&["cleat", "--nodes", "64", "--cleat-height", "0.3"]);
    assert!(e.contains("--cleat-height = 0.3 m is outside the allowed range (0, 0.285) m"), "{e}");
    let e = one_line_error(&["cleat", "--nodes", "64", "--cleat-length", "-0.02"]);
    assert!(e.contains("cleat length = -0.02 m is outside the allowed range (0, 1000] m"), "{e}");
    let e = one_line_error(&["cleat", "--nodes", "64", "--edge-radius", "0.02"]);
    assert!(e.contains("cleat edge radius = 0.02 m is outside the allowed range [0, 0.01] m"), "{e}");
    let e = one_line_error(&["cleat", "--nodes", "64", "--speeds", "20,-5"]);
    assert!(e.contains("--speeds: -5 km/h is outside the allowed range"), "{e}");
    let e = one_line_error(&["cleat", "--nodes", "64", "--cleat-start", "0.01"]);
    assert!(e.contains("--cleat-start = 0.01 m") && e.contains("contact patch"), "{e}");
    let e = one_line_error(&["cleat", "--nodes", "64", "--cleat-start", "-0.5"]);
    assert!(e.contains("--cleat-start = -0.5 m is outside the allowed range (0, 1e6] m"), "{e}");
    let e = one_line_error(&["cleat", "--nodes", "64", "--dt", "0"]);
    assert!(e.contains("--dt = 0 s is outside the allowed range (0, 0.01] s"), "{e}");
    let e = one_line_error(&["footprint", "--loaded-radius", "-0.1"]);
    assert!(e.contains("loaded radius = -0.1 m is outside the allowed range"), "{e}");
    let e = one_line_error(&["footprint", "--json", "--csv", "-"]);
    assert!(e.contains("standard output"), "{e}");
    let e = one_line_error(&["cleat", "--quasi-static", "--speeds", "20"]);
    assert!(e.contains("--speeds") && e.contains("--quasi-static"), "{e}");
    let e = one_line_error(&["footprint", "--load", "3000", "--loaded-radius", "0.28"]);
    assert!(e.contains("--loaded-radius") && e.contains("--load"), "{e}");
    // A malformed road file: the file, the line and what was expected.
    let dir = temp_dir("bad-road");
    let file = dir.join("road.txt");
    std::fs::write(&file, "# s z\n0 0\n0.1;0.01\n").unwrap();
    let e = one_line_error(&["footprint", "--nodes", "64", "--road-file", file.to_str().unwrap()]);
    assert!(e.contains(&format!("road file `{}`, line 3: expected two numbers", file.display())), "{e}");
    let e = one_line_error(&["footprint", "--road-file", dir.join("missing.csv").to_str().unwrap()]);
    assert!(e.contains("cannot read the road file") && e.contains("missing.csv"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `ringtire coupled --footprint-road`: the footprint under the quarter car on a road file. On a
/// level table the coupled system stays at rest (the stationary state carries (ms + mu) g =
/// load to round-off: wheel and body within 1e-12 m); over a 10 mm step up the wheel rises by
/// about 10 mm once the body settles (the static wheel travel follows the road); --road with
/// --footprint-road is refused in one line.
#[test]
fn coupled_on_a_footprint_road() {
    let dir = temp_dir("coupled");
    let level = dir.join("level.csv");
    std::fs::write(&level, "# s z\n-2 0\n40 0\n").unwrap();
    let csv = dir.join("level_run.csv");
    let args =
        ["coupled", "--footprint-road", level.to_str().unwrap(), "--duration", "0.2", "--csv", csv.to_str().unwrap()];
    stdout(&ringtire(&args));
    let (header, cols) = columns(&std::fs::read_to_string(&csv).unwrap());
    let col = |name: &str| &cols[header.iter().position(|h| h == name).unwrap()];
    let hub = col("hubZ").iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let body = col("bodyZ").iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(hub < 1e-12 && body < 1e-12, "hub {hub} body {body}");
    // A 10 mm step up at 1 m, 2 s at 5 m/s (Omega = 5 / R): the wheel ends about 10 mm up.
    let step = dir.join("step.csv");
    std::fs::write(&step, "-2 0\n1 0\n1.002 0.01\n40 0.01\n").unwrap();
    let csv = dir.join("step_run.csv");
    let omega = format!("{}", 5.0 / 0.285);
    let args = [
        "coupled",
        "--footprint-road",
        step.to_str().unwrap(),
        "--Omega",
        &omega,
        "--duration",
        "2.0",
        "--csv",
        csv.to_str().unwrap(),
    ];
    stdout(&ringtire(&args));
    let (header, cols) = columns(&std::fs::read_to_string(&csv).unwrap());
    let hub_z = &cols[header.iter().position(|h| h == "hubZ").unwrap()];
    let last = *hub_z.last().unwrap();
    assert!((last - 0.01).abs() < 5e-4, "wheel at {last} m after the step");
    let err = one_line_error(&["coupled", "--footprint-road", level.to_str().unwrap(), "--road", "bump"]);
    assert!(err.contains("--footprint-road") && err.contains("--road"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `RINGTIRE_SIMD=scalar` runs the scalar fallback kernels (those of processors without AVX2 and
/// FMA): a whole cleat run gives the same forces to round-off, amplified by a stable integration
/// (measured 5e-15-4e-14 relative at 30 km/h; bound 1e-9), and, where this processor has AVX2
/// and FMA, not the same bits (the variable took effect). (At 40 km/h this coarse ring, 64
/// nodes, stops with the contact not settling, on both kernels alike.)
#[test]
fn the_scalar_fallback_kernels_give_the_same_cleat_run() {
    let args = ["cleat", "--json", "--nodes", "64", "--speeds", "30", "--duration-after", "0.02", "--quiet"];
    let run = |scalar: bool| -> Value {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_ringtire"));
        cmd.args(args).env_remove("RINGTIRE_SIMD");
        if scalar {
            cmd.env("RINGTIRE_SIMD", "scalar");
        }
        let out = cmd.output().expect("run ringtire");
        assert!(out.status.success(), "ringtire {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice::<Value>(&out.stdout).expect("JSON on stdout")["runs"][0].clone()
    };
    let (wide, scalar) = (run(false), run(true));
    let keys = ["peak_fz_n", "peak_fz_increment_n", "fx_min_n", "fx_max_n"];
    let mut differ = false;
    for key in keys {
        let (a, b) = (num(&wide, key), num(&scalar, key));
        let rel = (a - b).abs() / a.abs();
        eprintln!("{key}: {a} vs {b}, relative {rel:e}");
        assert!(rel < 1e-9, "{key}: {a} (default kernels) vs {b} (scalar)");
        differ |= a != b;
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        assert!(differ, "RINGTIRE_SIMD=scalar changed no bit: the fallback did not run");
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = differ;
}
