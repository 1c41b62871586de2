//! The `ringtire` command line: JSON outputs checked against the library, one-line errors.

use std::process::{Command, Output};

use ringtire::{NewtonOptions, Ring, RingParams, Scheme};

fn ringtire(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ringtire")).args(args).output().expect("run ringtire")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = ringtire(args);
    assert!(out.status.success(), "ringtire {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// Runs a bad command: non-zero exit, exactly one line on stderr, nothing on stdout.
fn one_line_error(args: &[&str]) -> String {
    let out = ringtire(args);
    assert!(!out.status.success(), "ringtire {args:?} should fail");
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected, got: {err}");
    err
}

#[test]
fn static_json_matches_the_library() {
    let v = json(&["static", "--json"]);
    let ring = Ring::new(RingParams::paper_load_case(), Scheme::Staggered).unwrap();
    let st = ring.stationary(&NewtonOptions::default()).unwrap();
    assert_eq!(v["base_u_m"].as_f64().unwrap(), st.q[0]);
    assert_eq!(v["newton_iterations"].as_u64().unwrap() as usize, st.iterations);
    let (fz, load) = (v["hub_fz_n"].as_f64().unwrap(), v["load_n"].as_f64().unwrap());
    assert_eq!(load, 2452.5);
    assert!((fz - load).abs() < 1e-10 * load);
    assert!(v["residual"].as_f64().unwrap() >= 0.0);
    assert!(v["hub_fx_n"].as_f64().unwrap().abs() < 1e-9);
    assert!(v["base_w_m"].is_number());
}

#[test]
fn modes_json_reproduces_the_papers_eighth_mode() {
    let v = json(&["modes", "--json", "--count", "10", "--pressure", "0", "--omega", "0", "--load", "0"]);
    let modes = v.as_array().unwrap();
    assert_eq!(modes.len(), 10);
    let f8 = modes[7]["frequency_hz"].as_f64().unwrap();
    assert!((346.0..=350.0).contains(&f8), "{f8}");
    assert_eq!(modes[7]["wave_number"].as_u64(), Some(4));
    let freqs: Vec<f64> = modes.iter().map(|m| m["frequency_hz"].as_f64().unwrap()).collect();
    assert!(freqs.windows(2).all(|w| w[0] <= w[1]), "sorted: {freqs:?}");
}

#[test]
fn fixed_base_and_collocated_options_change_the_answer() {
    let free = json(&["modes", "--json", "--count", "3"]);
    let fixed = json(&["modes", "--json", "--count", "3", "--base", "fixed"]);
    let coll = json(&["modes", "--json", "--count", "3", "--scheme", "collocated"]);
    let f = |v: &serde_json::Value| v[0]["frequency_hz"].as_f64().unwrap();
    assert!(f(&fixed) > f(&free));
    assert!(f(&coll) != f(&free));
    let lin = json(&["static", "--json", "--linear"]);
    assert_eq!(lin["linear"].as_bool(), Some(true));
    assert_eq!(lin["newton_iterations"].as_u64(), Some(1));
}

#[test]
fn frf_json_is_one_at_zero_hertz() {
    let v = json(&["frf", "--json", "--f-max", "10", "--df", "5", "--loss-factor", "0.05"]);
    let pts = v.as_array().unwrap();
    assert_eq!(pts.len(), 3);
    assert_eq!(pts[0]["frequency_hz"].as_f64(), Some(0.0));
    assert!((pts[0]["zz_abs"].as_f64().unwrap() - 1.0).abs() < 1e-10);
    assert!(pts[0]["zz_db"].as_f64().unwrap().abs() < 1e-9);
    assert_eq!(pts[2]["frequency_hz"].as_f64(), Some(10.0));
}

#[test]
fn bad_input_gives_one_line_and_a_non_zero_exit() {
    let e = one_line_error(&["static", "--pressure", "-1"]);
    assert!(e.contains("pressure") && e.contains("-1") && e.contains("[0, 1e7]"), "{e}");
    let e = one_line_error(&["modes", "--nodes", "3"]);
    assert!(e.contains("nodes") && e.contains("[8, 65536]"), "{e}");
    let e = one_line_error(&["frf", "--df", "0"]);
    assert!(e.contains("--df"), "{e}");
    let e = one_line_error(&["static", "--no-such-flag"]);
    assert!(e.contains("--no-such-flag"), "{e}");
    let e = one_line_error(&["static", "--scheme", "spectral"]);
    assert!(e.contains("spectral"), "{e}");
    let e = one_line_error(&["static", "--load", "1e7"]);
    assert!(e.contains("load fraction"), "{e}");
    let e = one_line_error(&["static", "--thickness", "nan"]);
    assert!(e.contains("thickness"), "{e}");
}
