//! Statically unstable stationary states: at Omega = 2000 rad/s (the paper's load case otherwise,
//! N = 128) the contact-point stiffness is negative and a mode grows; the commands say so on
//! standard error and in their JSON, and still exit 0. At the default 100 rad/s they are silent.

use std::process::{Command, Output};

use ringtire::{NewtonOptions, Ring, RingParams, Scheme};

fn ringtire(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ringtire")).args(args).output().expect("run ringtire")
}

/// Runs a command that must succeed; returns stdout and the lines of stderr.
fn run(args: &[&str]) -> (Vec<u8>, Vec<String>) {
    let t = std::time::Instant::now();
    let out = ringtire(args);
    eprintln!("ringtire {} took {:.3} s", args.join(" "), t.elapsed().as_secs_f64());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "ringtire {args:?} failed: {err}");
    (out.stdout, err.lines().map(str::to_string).collect())
}

fn json(stdout: &[u8]) -> serde_json::Value {
    serde_json::from_slice(stdout).expect("JSON on stdout")
}

/// A fresh output directory per test.
fn out_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("ringtire-cli-stability-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

const UNSTABLE: &str = "ringtire: warning: the stationary state is statically unstable: contact-point stiffness ";

/// The library's contact-point stiffness [longitudinal, vertical] at `omega`.
fn library_stiffness(omega: f64) -> [f64; 2] {
    let ring = Ring::new(RingParams { Omega: omega, ..RingParams::paper_load_case() }, Scheme::Staggered).unwrap();
    let st = ring.stationary(&NewtonOptions::default()).unwrap();
    ring.linearise(&st).contact_stiffness().unwrap()
}

/// Equal to within the JSON round trip (serde_json's parser may be one ulp off).
fn close(a: &[f64], b: [f64; 2]) -> bool {
    a.len() == 2 && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-14 * y.abs())
}

#[test]
fn static_at_2000_rad_s_warns_and_reports_the_stiffness() {
    let (stdout, err) = run(&["static", "--omega", "2000"]);
    assert_eq!(err.len(), 1, "one warning line: {err:?}");
    let w = &err[0];
    assert!(w.starts_with(UNSTABLE), "{w}");
    assert!(w.contains("N/m vertical") && w.contains("N/m longitudinal") && w.contains("(not both > 0)"), "{w}");
    assert!(w.contains("at Omega = 2000 rad/s") && w.contains("a vibration about it grows"), "{w}");
    // The table still comes, with the stiffness.
    let text = String::from_utf8(stdout).unwrap();
    assert!(text.contains("base u (radial)     +4.2") && text.contains("contact stiffness   -"), "{text}");

    let (stdout, err_json) = run(&["static", "--omega", "2000", "--json"]);
    assert_eq!(err_json, err, "the same warning with --json");
    let v = json(&stdout);
    assert_eq!(v["statically_stable"].as_bool(), Some(false));
    let k: Vec<f64> = v["contact_stiffness"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let [kx, kz] = library_stiffness(2000.0);
    assert!(close(&k, [kx, kz]), "[longitudinal, vertical] as the library: {k:?} vs {:?}", [kx, kz]);
    assert!(kx < 0.0 && kz < 0.0, "{k:?}");
    assert!(w.contains(&format!("{kz:.4e} N/m vertical, {kx:.4e} N/m longitudinal")), "{w}");
    assert_eq!(v["warnings"].as_array().unwrap().len(), 1);
    assert_eq!(Some(v["warnings"][0].as_str().unwrap()), w.strip_prefix("ringtire: warning: "));
    // The figure: the base pushed outward by 42 mm.
    assert!((0.040..0.045).contains(&v["base_u_m"].as_f64().unwrap()), "{}", v["base_u_m"]);
}

#[test]
fn the_default_state_is_stable_and_silent() {
    let (stdout, err) = run(&["static", "--json"]);
    assert!(err.is_empty(), "{err:?}");
    let v = json(&stdout);
    assert_eq!(v["statically_stable"].as_bool(), Some(true));
    assert_eq!(v["warnings"].as_array().map(Vec::len), Some(0));
    let [kx, kz] = library_stiffness(100.0);
    assert!(kx > 0.0 && kz > 0.0);
    let k: Vec<f64> = v["contact_stiffness"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!(close(&k, [kx, kz]), "{k:?}");
    let (_, err) = run(&["static"]);
    assert!(err.is_empty(), "{err:?}");
    // No mode grows: the eigensolver's ~1e-12 1/s on the real parts is not growth.
    let (stdout, err) = run(&["modes", "--json"]);
    assert!(err.is_empty(), "{err:?}");
    let modes = json(&stdout);
    assert!(modes.as_array().unwrap().iter().all(|m| m["growing"].as_bool() == Some(false)), "{modes}");
    let (_, err) = run(&["frf", "--f-max", "10"]);
    assert!(err.is_empty(), "{err:?}");
}

#[test]
fn modes_at_2000_rad_s_warn_about_the_growing_mode() {
    let (stdout, err) = run(&["modes", "--omega", "2000", "--count", "5", "--json"]);
    let modes = json(&stdout);
    let growing: Vec<&serde_json::Value> =
        modes.as_array().unwrap().iter().filter(|m| m["growing"].as_bool() == Some(true)).collect();
    assert_eq!(growing.len(), 1, "{modes}");
    let m = growing[0];
    let (index, f, rate) =
        (m["index"].as_u64().unwrap(), m["frequency_hz"].as_f64().unwrap(), m["growth_rate_per_s"].as_f64().unwrap());
    eprintln!("growing mode {index}: {f:.4} Hz, Re(lambda) = {rate:.4} 1/s");
    assert!((20.0..22.0).contains(&rate) && (29.0..29.2).contains(&f), "{m}");
    assert_eq!(err.len(), 2, "static warning and growth warning: {err:?}");
    assert!(err[0].starts_with(UNSTABLE), "{}", err[0]);
    let g = &err[1];
    assert!(
        g.starts_with(&format!("ringtire: warning: mode {index} ({f:.4} Hz, n = 1, Re(lambda) = {rate:+.4e} 1/s)")),
        "{g}"
    );
    assert!(g.contains("has a positive growth rate at Omega = 2000 rad/s") && g.contains("grows"), "{g}");
    // The table says the same.
    let (_, table_err) = run(&["modes", "--omega", "2000", "--count", "5"]);
    assert_eq!(table_err, err);
}

#[test]
fn a_speed_sweep_warns_once_naming_the_unstable_speeds() {
    let dir = out_dir("frf-map");
    let (stdout, err) = run(&[
        "frf-map",
        "--speed-min",
        "1950",
        "--speed-max",
        "2000",
        "--speed-count",
        "3",
        "--f-max",
        "10",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let v = json(&stdout);
    let rows = v["speeds"].as_array().unwrap();
    let unstable: Vec<f64> = rows
        .iter()
        .filter(|r| r["statically_stable"].as_bool() == Some(false))
        .map(|r| r["omega_rad_s"].as_f64().unwrap())
        .collect();
    assert!(unstable.contains(&2000.0) && !unstable.contains(&1950.0), "{rows:?}");
    for r in rows {
        let k = r["contact_stiffness"].as_array().unwrap();
        let stable = k.iter().all(|x| x.as_f64().unwrap() > 0.0);
        assert_eq!(r["statically_stable"].as_bool(), Some(stable), "{r}");
    }
    assert_eq!(err.len(), 1, "one line for the sweep: {err:?}");
    let names: Vec<String> = unstable.iter().map(|w| w.to_string()).collect();
    let expected = format!(
        "ringtire: warning: the stationary state is statically unstable at {} of 3 speeds, Omega = {} rad/s: \
         contact-point stiffness not both > 0",
        unstable.len(),
        names.join(", ")
    );
    assert!(err[0].starts_with(&expected), "{}\nexpected: {expected}", err[0]);
    assert_eq!(v["warnings"][0].as_str(), err[0].strip_prefix("ringtire: warning: "));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shape_and_frf_at_2000_rad_s_warn_too() {
    let dir = out_dir("shape");
    let (stdout, err) = run(&["shape", "--omega", "2000", "--json", "--out", dir.to_str().unwrap()]);
    assert_eq!(err.len(), 1, "{err:?}");
    assert!(err[0].starts_with(UNSTABLE));
    assert_eq!(json(&stdout)["statically_stable"].as_bool(), Some(false));
    let _ = std::fs::remove_dir_all(&dir);
    let (_, frf_err) = run(&["frf", "--omega", "2000", "--f-max", "10"]);
    assert_eq!(frf_err, err, "the same state, the same warning");
    // The coupled run warns before it integrates (here the growing vibration then stops it).
    let out = ringtire(&["coupled", "--omega", "2000", "--duration", "0.01"]);
    let coupled_err = String::from_utf8(out.stderr).unwrap();
    assert!(coupled_err.starts_with(&err[0]), "{coupled_err}");
}
