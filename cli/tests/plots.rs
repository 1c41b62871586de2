//! The picture subcommands (`shape`, `modes --plot`, `frf --plot`, `campbell`, `frf-map`) on the
//! paper's parameters with their defaults: the files exist, the PNG decodes to its stated size,
//! the CSV equals the ring core, the Campbell diagram shows the rotational splitting; bad
//! arguments give one line on stderr and a non-zero exit.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use ringtire::analysis::split_estimate_hz;
use ringtire::{Base, Damping, NewtonOptions, Ring, RingParams, Scheme, spec};

fn ringtire(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ringtire")).args(args).output().expect("run ringtire")
}

/// A fresh output directory per test.
fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ringtire-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `ringtire <args> --out DIR`, checks the three files of `name` and returns the CSV records
/// (header dropped) and the header.
fn run_plot(args: &[&str], dir: &Path, name: &str, size: (u32, u32)) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--out", dir.to_str().unwrap()]);
    let t = std::time::Instant::now();
    let out = ringtire(&all);
    eprintln!("ringtire {} took {:.2} s", args.join(" "), t.elapsed().as_secs_f64());
    assert!(out.status.success(), "ringtire {all:?}: {}", String::from_utf8_lossy(&out.stderr));
    // stderr is not a terminal here: no progress bar.
    assert!(out.stderr.is_empty(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    for ext in ["png", "svg", "csv"] {
        let path = dir.join(format!("{name}.{ext}"));
        assert!(
            std::fs::metadata(&path).map(|m| m.len() > 1000).unwrap_or(false),
            "{} missing or tiny",
            path.display()
        );
        assert!(stdout.contains(&format!("wrote {}", path.display())), "{stdout}");
    }
    let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
    let reader = png::Decoder::new(std::io::Cursor::new(png)).read_info().expect("a PNG");
    assert_eq!((reader.info().width, reader.info().height), size, "{name}.png size");
    let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains(&format!("width=\"{}\"", size.0)));
    let csv = std::fs::read_to_string(dir.join(format!("{name}.csv"))).unwrap();
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    let records = lines
        .map(|l| {
            l.split(',')
                .map(|v| match v {
                    "free" => 0.0,
                    "fixed" => 1.0,
                    v => v.parse().unwrap_or_else(|_| panic!("{name}.csv: `{v}` is not a number")),
                })
                .collect()
        })
        .collect();
    (header, records)
}

fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("column {name} missing from {header:?}"))
}

fn paper() -> RingParams {
    RingParams::paper_load_case()
}

/// The frequency responses' default damping: the FMU's Rayleigh damping (alphaM = 10 1/s,
/// betaK = 2e-5 s), no loss factor.
fn fmu_damping() -> Damping {
    assert_eq!((spec::ALPHA_M.default, spec::BETA_K.default), (10.0, 2e-5));
    Damping { loss_factor: 0.0, alpha_m: spec::ALPHA_M.default, beta_k: spec::BETA_K.default }
}

#[test]
fn shape_writes_the_stationary_states() {
    let dir = out_dir("shape");
    let (h, r) = run_plot(&["shape"], &dir, "shape", (1100, 1000));
    let ring = Ring::new(paper(), Scheme::Staggered).unwrap();
    let nl = ring.stationary(&NewtonOptions::default()).unwrap();
    let lin = ring.stationary(&NewtonOptions { linear: true, ..Default::default() }).unwrap();
    assert_eq!(r.len(), 128);
    let (ul, un, ex) = (col(&h, "u_linear_m"), col(&h, "u_nonlinear_m"), col(&h, "exaggeration"));
    for (i, row) in r.iter().enumerate() {
        for c in 0..3 {
            assert_eq!(row[ul + c], lin.q[3 * i + c], "node {i}");
            assert_eq!(row[un + c], nl.q[3 * i + c], "node {i}");
        }
        assert_eq!(row[ex], 10.0, "default exaggeration");
    }
    // The plotted base node: z = -(R + 10 u).
    assert!((r[0][col(&h, "z_nonlinear_plot_m")] + (paper().R + 10.0 * nl.q[0])).abs() < 1e-12);
    // The exaggeration is stated on the picture.
    let svg = std::fs::read_to_string(dir.join("shape.svg")).unwrap();
    assert!(svg.contains("displacements magnified ×10"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn modes_plot_draws_free_and_fixed_bases_with_the_library_frequencies() {
    let dir = out_dir("modes");
    // 4 columns of 300 px; per base a 40 px header and two rows of 300 px; 108 px of titles.
    let (h, r) = run_plot(&["modes", "--plot"], &dir, "modes", (1200, 108 + 2 * (40 + 600) + 10));
    let ring = Ring::new(paper(), Scheme::Staggered).unwrap();
    let m = ring.linearise(&ring.stationary(&NewtonOptions::default()).unwrap());
    assert_eq!(r.len(), 2 * 8 * 128);
    let (b, k, fq, n) = (col(&h, "base"), col(&h, "mode"), col(&h, "frequency_hz"), col(&h, "wave_number"));
    for (g, base) in [(0.0, Base::Free), (1.0, Base::Fixed)] {
        for (j, mode) in m.modes(8, base).unwrap().iter().enumerate() {
            let row = r.iter().find(|row| row[b] == g && row[k] == (j + 1) as f64).unwrap();
            assert_eq!(row[fq], mode.frequency_hz);
            assert_eq!(row[n], mode.wave_number as f64);
        }
    }
    // The panel captions carry frequency and wave number: the measured loaded n = 0 mode.
    let svg = std::fs::read_to_string(dir.join("modes.svg")).unwrap();
    assert!(svg.contains("mode 1: 88.24 Hz, n = 0"), "caption of mode 1");
    // Without --plot the table stays.
    let table = ringtire(&["modes", "--count", "3"]);
    assert!(String::from_utf8(table.stdout).unwrap().lines().count() == 4);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn frf_plot_equals_the_matrices_frf_at_each_speed() {
    let dir = out_dir("frf");
    let (h, r) = run_plot(&["frf", "--plot", "--speeds", "0,50,100"], &dir, "frf", (1400, 1000));
    assert_eq!(r.len(), 3 * 401);
    let (o, fq, zr, zi, xr, xi) = (
        col(&h, "omega_rad_s"),
        col(&h, "frequency_hz"),
        col(&h, "zz_re"),
        col(&h, "zz_im"),
        col(&h, "xx_re"),
        col(&h, "xx_im"),
    );
    let freqs: Vec<f64> = (0..=400).map(f64::from).collect();
    for (k, omega) in [0.0, 50.0, 100.0].into_iter().enumerate() {
        let ring = Ring::new(RingParams { Omega: omega, ..paper() }, Scheme::Staggered).unwrap();
        let pts = ring.linearise(&ring.stationary(&NewtonOptions::default()).unwrap()).frf(&freqs, &fmu_damping());
        for (row, p) in r[401 * k..401 * (k + 1)].iter().zip(pts.unwrap()) {
            assert_eq!((row[o], row[fq]), (omega, p.frequency_hz));
            assert_eq!((row[zr], row[zi]), (p.zz().re, p.zz().im));
            assert_eq!((row[xr], row[xi]), (p.xx().re, p.xx().im));
        }
    }
    // The default speed is --omega; the vertical response peaks at the n = 1 mode, 240-242 Hz.
    let dir1 = out_dir("frf1");
    let (h1, r1) = run_plot(&["frf", "--plot", "--loss-factor", "0.02"], &dir1, "frf", (1400, 1000));
    assert!(r1.iter().all(|row| row[col(&h1, "omega_rad_s")] == 100.0));
    let db = col(&h1, "zz_db");
    let peak = r1.iter().max_by(|a, b| a[db].total_cmp(&b[db])).unwrap();
    assert!((240.0..=242.0).contains(&peak[col(&h1, "frequency_hz")]), "peak at {}", peak[1]);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir1);
}

#[test]
fn campbell_points_are_the_modes_and_show_the_rotational_splitting() {
    let dir = out_dir("campbell");
    let (h, r) = run_plot(&["campbell"], &dir, "campbell", (2 * 720 + 170, 900));
    let (load, o, fq, n, b) =
        (col(&h, "load_n"), col(&h, "omega_rad_s"), col(&h, "frequency_hz"), col(&h, "wave_number"), col(&h, "branch"));
    assert_eq!(r.len(), 2 * 41 * 20, "two sweeps of 41 speeds x 20 modes");
    // The points equal `modes` at the same speed, unloaded and loaded.
    for (f_load, omega) in [(0.0, 35.0), (2452.5, 100.0)] {
        let ring = Ring::new(RingParams { F: f_load, Omega: omega, ..paper() }, Scheme::Staggered).unwrap();
        let modes = ring.linearise(&ring.stationary(&NewtonOptions::default()).unwrap()).modes(20, Base::Free).unwrap();
        let at: Vec<&Vec<f64>> = r.iter().filter(|row| row[load] == f_load && row[o] == omega).collect();
        assert_eq!(at.len(), 20);
        for (row, m) in at.iter().zip(&modes) {
            assert_eq!(row[fq], m.frequency_hz);
            assert_eq!(row[n], m.wave_number as f64);
        }
    }
    // The undeformed sweep: f(n, rank, Omega).
    let f = |wave: usize, rank: usize, omega: f64| {
        r.iter()
            .find(|row| row[load] == 0.0 && row[o] == omega && row[n] == wave as f64 && row[b] == rank as f64)
            .map(|row| row[fq])
            .unwrap_or_else(|| panic!("no n = {wave} rank {rank} at {omega} rad/s"))
    };
    // Each n >= 2 pair splits linearly at low speed by about 2 n (n^2 - 1) / (n^2 + 1) Omega / (2 pi).
    for wave in 2..=4 {
        for omega in [5.0, 10.0] {
            let split = f(wave, 1, omega) - f(wave, 0, omega);
            let est = split_estimate_hz(wave, omega);
            eprintln!("n = {wave}, Omega = {omega} rad/s: split {split:.4} Hz, estimate {est:.4} Hz");
            assert!((split - est).abs() < 0.10 * est, "n = {wave}, Omega = {omega}: {split} Hz vs {est} Hz");
        }
        // Linear: the split at 10 rad/s is twice the split at 5 rad/s (within 2 %).
        let ratio = (f(wave, 1, 10.0) - f(wave, 0, 10.0)) / (f(wave, 1, 5.0) - f(wave, 0, 5.0));
        assert!((ratio - 2.0).abs() < 0.04, "n = {wave}: ratio {ratio}");
    }
    // n = 0 and n = 1 stay flat: < 1 % change over 0-50 rad/s.
    for (wave, rank) in [(0, 0), (1, 0), (1, 1)] {
        let f0 = f(wave, rank, 0.0);
        for k in 1..=10 {
            let fk = f(wave, rank, 5.0 * k as f64);
            assert!((fk - f0).abs() < 0.01 * f0, "n = {wave}: {f0} Hz -> {fk} Hz");
        }
        eprintln!("n = {wave} rank {rank}: {f0:.4} Hz at 0, {:.4} Hz at 50 rad/s", f(wave, rank, 50.0));
    }
    // --json: the same points.
    let json_dir = dir.join("json");
    let out = ringtire(&[
        "campbell",
        "--json",
        "--speed-count",
        "2",
        "--speed-max",
        "10",
        "--count",
        "4",
        "--nodes",
        "32",
        "--out",
        json_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["undeformed"].as_array().unwrap().len(), 8);
    assert_eq!(v["loaded"][7]["omega"].as_f64(), Some(10.0));
    assert!(v["files"]["png"].as_str().unwrap().ends_with("campbell.png"));
    assert!(json_dir.join("campbell.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn frf_map_covers_the_grid_and_equals_the_frf_at_each_speed() {
    let dir = out_dir("frf-map");
    let t = std::time::Instant::now();
    let (h, r) = run_plot(&["frf-map"], &dir, "frf-map", (1400, 900));
    eprintln!("frf-map at N = 128, 401 frequencies x 41 speeds: {:.2} s", t.elapsed().as_secs_f64());
    assert_eq!(r.len(), 41 * 401);
    let (o, fq, zr, zi, zdb) =
        (col(&h, "omega_rad_s"), col(&h, "frequency_hz"), col(&h, "zz_re"), col(&h, "zz_im"), col(&h, "zz_db"));
    let freqs: Vec<f64> = (0..=400).map(f64::from).collect();
    let d = fmu_damping();
    for k in [0usize, 13, 40] {
        let omega = 5.0 * k as f64;
        let ring = Ring::new(RingParams { Omega: omega, ..paper() }, Scheme::Staggered).unwrap();
        let pts = ring.linearise(&ring.stationary(&NewtonOptions::default()).unwrap()).frf(&freqs, &d).unwrap();
        for (row, p) in r[401 * k..401 * (k + 1)].iter().zip(&pts) {
            assert_eq!((row[o], row[fq]), (omega, p.frequency_hz));
            assert_eq!((row[zr], row[zi]), (p.zz().re, p.zz().im));
        }
    }
    // Damped: every value finite, 0 dB at 0 Hz.
    assert!(r.iter().all(|row| row[zdb].is_finite()));
    assert!(r[0][zdb].abs() < 1e-9);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs a bad command: non-zero exit, exactly one line on stderr, nothing on stdout.
fn one_line_error(args: &[&str]) -> String {
    let out = ringtire(args);
    assert!(!out.status.success(), "ringtire {args:?} should fail");
    assert!(out.stdout.is_empty(), "stdout: {}", String::from_utf8_lossy(&out.stdout));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected, got: {err}");
    assert!(err.starts_with("ringtire: error: "), "{err}");
    err
}

#[test]
fn bad_plot_arguments_give_one_line_and_a_non_zero_exit() {
    let e = one_line_error(&["campbell", "--speed-min", "-10"]);
    assert!(e.contains("--speed-min") && e.contains("-10"), "{e}");
    let e = one_line_error(&["frf-map", "--speed-min", "50", "--speed-max", "10"]);
    assert!(e.contains("--speed-max") && e.contains("--speed-min"), "{e}");
    let e = one_line_error(&["campbell", "--speed-count", "1"]);
    assert!(e.contains("--speed-count"), "{e}");
    let e = one_line_error(&["campbell", "--speeds", "50,10"]);
    assert!(e.contains("--speeds") && e.contains("increasing"), "{e}");
    let e = one_line_error(&["frf-map", "--speeds", "0,50", "--speed-max", "100"]);
    assert!(e.contains("--speeds") && e.contains("--speed-max"), "a list or a grid: {e}");
    let e = one_line_error(&["frf-map", "--df", "0"]);
    assert!(e.contains("--df"), "{e}");
    let e = one_line_error(&["frf", "--plot", "--df", "0"]);
    assert!(e.contains("--df"), "{e}");
    let e = one_line_error(&["shape", "--exaggeration", "0"]);
    assert!(e.contains("--exaggeration"), "{e}");
    let e = one_line_error(&["modes", "--plot", "--count", "0"]);
    assert!(e.contains("--count"), "{e}");
    let e = one_line_error(&["frf", "--speeds", "0,50"]);
    assert!(e.contains("--plot"), "--speeds needs --plot: {e}");
    let e = one_line_error(&["frf-map", "--loss-factor", "-1"]);
    assert!(e.contains("loss factor"), "{e}");
    let e = one_line_error(&["campbell", "--pressure", "-1"]);
    assert!(e.contains("pressure"), "{e}");
    // An output directory that cannot be created (under a regular file: fails even for root).
    let file = std::env::temp_dir().join(format!("ringtire-cli-not-a-dir-{}", std::process::id()));
    std::fs::write(&file, "x").unwrap();
    let bad = file.join("out");
    for cmd in [&["shape"][..], &["modes", "--plot", "--count", "1"], &["frf", "--plot", "--f-max", "10"]] {
        let mut args = cmd.to_vec();
        args.extend(["--nodes", "32", "--out", bad.to_str().unwrap()]);
        let e = one_line_error(&args);
        assert!(e.contains("cannot create the output directory"), "{e}");
    }
    let _ = std::fs::remove_file(&file);
}
