//! The `ringtire` command line: JSON outputs checked against the library, one-line errors, the
//! parameters' flags from the physics' table, the output options.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use ringtire::{Damping, NewtonOptions, ParamSpec, Ring, RingParams, Scheme, spec};

fn ringtire(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ringtire")).args(args).output().expect("run ringtire")
}

/// Runs `ringtire` in the directory `dir`.
fn ringtire_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ringtire")).args(args).current_dir(dir).output().expect("run ringtire")
}

fn stdout(out: &Output) -> String {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// A fresh directory per test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ringtire-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The parameters that are not the ring's but have flags from the same table.
const DAMPING_AND_CONTACT: [&ParamSpec; 4] = [&spec::ALPHA_M, &spec::BETA_K, &spec::K_CONTACT, &spec::C_CONTACT];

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

#[test]
fn the_fmu_names_are_the_flags_and_the_old_names_aliases() {
    // Each flag sets its own parameter: a value above the table's maximum is refused by name.
    for s in RingParams::SPECS {
        let above = if s.integer { s.max + 1.0 } else { 2.0 * s.max };
        let flag = format!("--{}", s.name);
        let e = one_line_error(&["static", &flag, &above.to_string()]);
        assert!(e.contains(&format!("parameter `{}` = {above}", s.name)), "{flag}: {e}");
    }
    // The default of each flag is the table's: giving it changes nothing.
    let defaults = stdout(&ringtire(&["static", "--json"]));
    let mut all = vec!["static".to_string(), "--json".to_string()];
    for s in RingParams::SPECS {
        all.extend([format!("--{}", s.name), s.default.to_string()]);
    }
    let all: Vec<&str> = all.iter().map(String::as_str).collect();
    assert_eq!(stdout(&ringtire(&all)), defaults);
    // --kR and its alias --k-r are one flag, and change the answer.
    let kr = stdout(&ringtire(&["static", "--json", "--kR", "4e6"]));
    assert_eq!(kr, stdout(&ringtire(&["static", "--json", "--k-r", "4e6"])));
    assert_ne!(kr, defaults);
    for (name, alias) in [("E", "youngs-modulus"), ("kTheta", "k-theta"), ("Omega", "omega"), ("R", "radius")] {
        let s = RingParams::SPECS.iter().find(|s| s.name == name).unwrap();
        let x = (1.01 * s.default).to_string();
        let a = stdout(&ringtire(&["static", "--json", &format!("--{name}"), &x]));
        assert_eq!(a, stdout(&ringtire(&["static", "--json", &format!("--{alias}"), &x])), "--{name} = --{alias}");
        assert_ne!(a, defaults, "--{name}");
    }
    // The damping and contact flags of `coupled` have the FMU's names too.
    let base = ["coupled", "--json", "--duration", "0.002", "--nodes", "32"];
    let run = |extra: &[&str]| stdout(&ringtire(&[&base[..], extra].concat()));
    assert_eq!(run(&["--alphaM", "20", "--kContact", "3e6"]), run(&["--alpha-m", "20", "--k-contact", "3e6"]));
    assert_eq!(run(&[]), run(&["--alphaM", "10", "--betaK", "2e-5", "--kContact", "2e6", "--cContact", "50"]));
}

#[test]
fn help_shows_each_parameters_unit_range_and_default_from_the_table() {
    for cmd in ["static", "modes", "frf", "shape", "campbell", "frf-map", "coupled"] {
        let help = stdout(&ringtire(&[cmd, "--help"]));
        for s in RingParams::SPECS {
            let value = if s.integer {
                "COUNT"
            } else if s.unit.is_empty() {
                "NUMBER"
            } else {
                s.unit
            };
            assert!(help.contains(&format!("--{} <{value}>", s.name)), "{cmd}: --{} <{value}> in\n{help}", s.name);
            assert!(help.contains(&format!("{}; range {}", s.description, s.allowed())), "{cmd}: {}", s.name);
        }
        assert!(help.contains("--kR <N/m2>") && help.contains("range (0, 1e12] N/m2") && help.contains("4.35e6"));
        assert!(help.contains("[alias: --k-r]"), "{cmd}");
        assert!(help.contains("--load <N>") && help.contains("[default: 2452.5]"), "{cmd}");
    }
    let coupled = stdout(&ringtire(&["coupled", "--help"]));
    for s in DAMPING_AND_CONTACT {
        assert!(coupled.contains(&format!("--{} <{}>", s.name, s.unit)), "{}", s.name);
        assert!(coupled.contains(&format!("range {}", s.allowed())), "{}", s.name);
    }
    let road = stdout(&ringtire(&["road", "--help"]));
    assert!(road.contains("--Omega <rad/s>") && road.contains("--R <m>"), "{road}");
}

#[test]
fn every_subcommand_documents_json_and_its_accepted_values() {
    for cmd in ["static", "modes", "frf", "shape", "campbell", "frf-map", "road", "coupled"] {
        let help = stdout(&ringtire(&[cmd, "-h"]));
        let line =
            help.lines().find(|l| l.trim_start().starts_with("--json")).unwrap_or_else(|| panic!("{cmd}: no --json"));
        assert!(line.contains("JSON"), "{cmd}: {line}");
    }
    // --base: the values the help names are the values accepted.
    let help = stdout(&ringtire(&["modes", "--help"]));
    assert!(help.contains("[possible values: free, fixed]") && !help.contains("held"), "{help}");
    let e = one_line_error(&["modes", "--base", "held"]);
    assert!(e.contains("'held'") && e.contains("free, fixed"), "{e}");
    let e = one_line_error(&["coupled", "--road", "bumpy"]);
    assert!(e.contains("flat, bump, random") && e.contains("'bump'"), "{e}");
    // `coupled`'s help says what it prints: the summary, the CSV only with --csv.
    let help = stdout(&ringtire(&["coupled", "--help"]));
    assert!(help.contains("Prints the road speed, the peaks") && help.contains("--csv writes the time histories"));
    let text = stdout(&ringtire(&["coupled", "--duration", "0.01", "--nodes", "32"]));
    assert!(
        text.contains("road speed") && text.contains("body      mode") && text.contains("wheel hop mode"),
        "{text}"
    );
    assert!(!text.contains("time,"), "no CSV without --csv: {text}");
}

#[test]
fn a_near_miss_suggests_the_flag() {
    for (typo, flag) in [("--kr", "--kR"), ("--ktheta", "--kTheta"), ("--omeg", "--Omega"), ("--alpha_m", "--alphaM")] {
        let cmd = if flag == "--alphaM" { "frf" } else { "static" };
        let e = one_line_error(&[cmd, typo, "1"]);
        assert!(e.contains(&format!("unexpected argument '{typo}'")), "{e}");
        assert!(e.contains(&format!("tip: a similar argument exists: '{flag}'")), "{typo}: {e}");
    }
    let e = one_line_error(&["campbell", "--speed-cont", "3"]);
    assert!(e.contains("'--speed-count'"), "{e}");
}

#[test]
fn frf_has_the_fmus_damping_and_units_in_its_table() {
    let v = json(&["frf", "--json", "--f-min", "200", "--f-max", "260", "--df", "1"]);
    let ring = Ring::new(RingParams::paper_load_case(), Scheme::Staggered).unwrap();
    let m = ring.linearise(&ring.stationary(&NewtonOptions::default()).unwrap());
    let freqs: Vec<f64> = (200..=260).map(f64::from).collect();
    let d = Damping { loss_factor: 0.0, alpha_m: 10.0, beta_k: 2e-5 };
    for (p, lib) in v.as_array().unwrap().iter().zip(m.frf(&freqs, &d).unwrap()) {
        // Equal to within the JSON round trip (serde_json's parser may be one ulp off).
        let (a, b) = (p["zz_abs"].as_f64().unwrap(), lib.zz().norm());
        assert!((a - b).abs() <= 1e-14 * b, "{} Hz: {a} vs {b}", lib.frequency_hz);
    }
    // The n = 1 peak near 240 Hz: 27.7 dB with the FMU's damping (77 dB undamped).
    let peak = v.as_array().unwrap().iter().map(|p| p["zz_db"].as_f64().unwrap()).fold(f64::MIN, f64::max);
    assert!((27.0..28.5).contains(&peak), "{peak} dB");
    let undamped = json(&["frf", "--json", "--f-min", "200", "--f-max", "260", "--alphaM", "0", "--betaK", "0"]);
    let peak0 = undamped.as_array().unwrap().iter().map(|p| p["zz_db"].as_f64().unwrap()).fold(f64::MIN, f64::max);
    assert!(peak0 > 60.0, "{peak0} dB undamped");
    let table = stdout(&ringtire(&["frf", "--f-max", "2"]));
    let header = table.lines().next().unwrap();
    for col in ["f [Hz]", "|Hzz| [dB]", "arg Hzz [deg]", "|Hxx| [dB]", "arg Hxx [deg]", "|Hxz| [dB]"] {
        assert!(header.contains(col), "{header}");
    }
    let modes = stdout(&ringtire(&["modes", "--count", "2"]));
    assert!(modes.lines().next().unwrap().contains("Re(lambda) [1/s]"), "{modes}");
}

#[test]
fn speeds_is_a_list_everywhere() {
    let dir = temp_dir("speeds");
    let out = dir.to_str().unwrap();
    let v = json(&["campbell", "--json", "--speeds", "0,50,100", "--count", "2", "--nodes", "32", "--out", out]);
    let speeds: Vec<f64> = v["loaded"].as_array().unwrap().iter().map(|p| p["omega"].as_f64().unwrap()).collect();
    assert_eq!(speeds, [0.0, 0.0, 50.0, 50.0, 100.0, 100.0]);
    let v = json(&["frf-map", "--json", "--speeds", "0,50", "--f-max", "10", "--nodes", "32", "--out", out]);
    assert_eq!(v["speeds"].as_array().unwrap().len(), 2);
    let v = json(&["frf", "--plot", "--json", "--speeds", "0,50", "--f-max", "10", "--nodes", "32", "--out", out]);
    assert_eq!(v["curves"][1]["omega_rad_s"].as_f64(), Some(50.0));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn csv_creates_missing_directories_and_road_writes_a_file() {
    let dir = temp_dir("csv");
    let coupled = dir.join("a/b/coupled.csv");
    let out = ringtire(&["coupled", "--duration", "0.001", "--nodes", "32", "--csv", coupled.to_str().unwrap()]);
    assert!(stdout(&out).contains(&format!("wrote {}", coupled.display())));
    let csv = std::fs::read_to_string(&coupled).unwrap();
    assert!(csv.starts_with("time,roadZ,hubFz,hubZ,bodyZ,bodyAcc,contactForce\n0e0,"), "{csv}");
    assert_eq!(csv.lines().count(), 12);
    // `road`: a one-line summary, the table in road.csv (or --csv), on standard output with --csv -.
    let text = stdout(&ringtire_in(&dir, &["road", "--duration", "0.01"]));
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(
        text.starts_with("wrote road.csv: 101 samples over 0.01 s every 1e-4 s at 28.5 m/s on a 0.01 m high"),
        "{text}"
    );
    let table = std::fs::read_to_string(dir.join("road.csv")).unwrap();
    // Times at a sensible precision: 3e-4, not 3.0000000000000003e-4.
    assert!(table.starts_with("time,roadZ\n0e0,0e0\n1e-4,0e0\n2e-4,0e0\n3e-4,0e0\n"), "{table}");
    assert!(table.lines().all(|l| l.len() < 40), "{table}");
    let piped = stdout(&ringtire(&["road", "--duration", "0.01", "--csv", "-"]));
    assert_eq!(piped, table);
    let deep = dir.join("c/d/road.csv");
    let v = json(&["road", "--json", "--road", "random", "--csv", deep.to_str().unwrap()]);
    assert_eq!(v["samples"].as_u64(), Some(5001));
    assert!(std::fs::read_to_string(&deep).unwrap().lines().count() == 5002);
    let e = one_line_error(&["road", "--json", "--csv", "-"]);
    assert!(e.contains("standard output"), "{e}");
    // The road samples of `road` are the roadZ column of `coupled`.
    let rc = dir.join("rc.csv");
    let cc = dir.join("cc.csv");
    stdout(&ringtire(&["road", "--road", "random", "--duration", "0.05", "--csv", rc.to_str().unwrap()]));
    let args = ["coupled", "--road", "random", "--duration", "0.05", "--nodes", "32", "--csv", cc.to_str().unwrap()];
    stdout(&ringtire(&args));
    let road: Vec<String> = std::fs::read_to_string(&rc).unwrap().lines().skip(1).map(str::to_string).collect();
    let coupled: Vec<String> = std::fs::read_to_string(&cc)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(2).collect::<Vec<_>>().join(","))
        .collect();
    assert_eq!(road, coupled);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The README's pictures: the command each caption gives redraws the checked-in SVG exactly.
#[test]
fn the_readme_captions_redraw_their_pictures() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let dir = temp_dir("readme");
    for (stem, args) in [("campbell", &["campbell"][..]), ("frf", &["frf", "--plot", "--df", "0.5"][..])] {
        let command = format!("cargo run --release -p ringtire-cli -- {} --out target/plots", args.join(" "));
        // The caption: the paragraph under the picture.
        let caption: Vec<&str> = readme
            .lines()
            .skip_while(|l| !l.contains(&format!("](docs/{stem}.svg)")))
            .skip(1)
            .skip_while(|l| l.trim().is_empty())
            .take_while(|l| !l.trim().is_empty())
            .collect();
        let caption = caption.join(" ");
        assert!(caption.contains(&format!("`{command}`")), "the caption of {stem}.svg gives `{command}`: {caption}");
        let out = ringtire(&[args, &["--out", dir.to_str().unwrap()][..]].concat());
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let drawn = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        let checked_in = std::fs::read_to_string(root.join(format!("docs/{stem}.svg"))).unwrap();
        assert!(drawn == checked_in, "`{command}` does not redraw docs/{stem}.svg");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
