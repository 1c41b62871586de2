//! Every figure renders on a machine without system fonts (the embedded DejaVu Sans draws the
//! text), decodes to its stated size, is deterministic, and its CSV holds the library's numbers.

use ringtire::analysis::{campbell, grid};
use ringtire::{Base, Damping, NewtonOptions, Ring, RingParams, Scheme};
use ringtire_plot::{
    CampbellFigure, Figure, FrfFigure, FrfMapFigure, ModeShapesFigure, ShapeFigure, png_bytes, rgb_pixels, svg_string,
    write_figure,
};

/// A small mesh keeps the solves quick; the pictures do not depend on it.
fn params() -> RingParams {
    RingParams { nodes: 32, ..RingParams::paper_load_case() }
}

fn decode(png: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::io::Cursor::new(png)).read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// PNG: decodes to `size()`, deterministic, with dark (text) pixels in the title band; SVG: a
/// document of the same size with text.
fn check_renders<F: Figure>(fig: &F, title_word: &str) {
    let png = png_bytes(fig).unwrap();
    assert_eq!(png, png_bytes(fig).unwrap(), "PNG output is deterministic");
    let (w, h, pixels) = decode(&png);
    assert_eq!((w, h), fig.size());
    assert_eq!(pixels, rgb_pixels(fig).unwrap());
    // The title is drawn (the font works): dark pixels in the top 45 rows, none in the very first.
    let dark = |y: usize| (0..w as usize).filter(|&x| pixels[3 * (y * w as usize + x)] < 100).count();
    let title: usize = (0..45).map(dark).sum();
    assert!(title > 200, "title pixels: {title}");
    assert_eq!(dark(0), 0);
    let svg = svg_string(fig).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains(&format!("width=\"{w}\"")), "{}", &svg[..100]);
    assert!(svg.contains(title_word), "the SVG title contains {title_word}");
    assert!(svg.contains("font-family=\"sans-serif\""));
}

fn rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect()
}

fn f(s: &str) -> f64 {
    s.parse().unwrap()
}

#[test]
fn shape_figure_renders_and_its_csv_is_the_stationary_state() {
    let p = params();
    let fig = ShapeFigure::compute(&p, Scheme::Staggered, &NewtonOptions::default(), 10.0).unwrap();
    check_renders(&fig, "Stationary shape");
    let ring = Ring::new(p, Scheme::Staggered).unwrap();
    let nl = ring.stationary(&NewtonOptions::default()).unwrap();
    let lin = ring.stationary(&NewtonOptions { linear: true, ..Default::default() }).unwrap();
    let r = rows(&fig.csv());
    assert_eq!(r.len(), 32);
    for (i, row) in r.iter().enumerate() {
        for c in 0..3 {
            assert_eq!(f(&row[2 + c]), lin.q[3 * i + c]);
            assert_eq!(f(&row[5 + c]), nl.q[3 * i + c]);
        }
        // Undeformed at radius R; the plotted nonlinear shape is R + 10 u away... along e_r, plus
        // 10 w along e_theta.
        assert!((f(&row[9]).hypot(f(&row[10])) - p.R).abs() < 1e-12);
        let (x, z) = (f(&row[13]), f(&row[14]));
        let (u, w) = (10.0 * nl.q[3 * i], 10.0 * nl.q[3 * i + 1]);
        assert!((x.hypot(z) - (p.R + u).hypot(w)).abs() < 1e-12);
    }
    // Base node: moves up (u < 0 is inwards at the bottom), ten times as much in the picture.
    assert!(nl.q[0] < 0.0);
    assert!((f(&r[0][14]) - (-(p.R + 10.0 * nl.q[0]))).abs() < 1e-12);
}

#[test]
fn mode_figure_renders_both_bases_and_its_csv_has_the_modes() {
    let p = params();
    let fig = ModeShapesFigure::compute(
        &p,
        Scheme::Staggered,
        &NewtonOptions::default(),
        8,
        &[Base::Free, Base::Fixed],
        0.03,
    )
    .unwrap();
    check_renders(&fig, "Mode shapes");
    // 4 columns of 300 px; two groups of two rows.
    assert_eq!(fig.size().0, 1200);
    let ring = Ring::new(p, Scheme::Staggered).unwrap();
    let m = ring.linearise(&ring.stationary(&NewtonOptions::default()).unwrap());
    let r = rows(&fig.csv());
    assert_eq!(r.len(), 2 * 8 * 32);
    for (g, base) in [(0, Base::Free), (1, Base::Fixed)] {
        let modes = m.modes(8, base).unwrap();
        for (k, mode) in modes.iter().enumerate() {
            let row = &r[(g * 8 + k) * 32];
            assert_eq!(row[0], if g == 0 { "free" } else { "fixed" });
            assert_eq!(f(&row[2]), mode.frequency_hz);
            assert_eq!(row[3], mode.wave_number.to_string());
        }
    }
}

#[test]
fn frf_figure_renders_and_its_csv_is_the_frequency_response() {
    let p = params();
    let freqs = grid(0.0, 400.0, 81).unwrap();
    let d = Damping { loss_factor: 0.02, ..Default::default() };
    let fig = FrfFigure::compute(&p, Scheme::Staggered, &NewtonOptions::default(), &[0.0, 100.0], &freqs, &d, &|| {})
        .unwrap();
    check_renders(&fig, "Wheel-centre force");
    let r = rows(&fig.csv());
    assert_eq!(r.len(), 2 * 81);
    let ring = Ring::new(RingParams { Omega: 100.0, ..p }, Scheme::Staggered).unwrap();
    let h = ring.linearise(&ring.stationary(&NewtonOptions::default()).unwrap()).frf(&freqs, &d).unwrap();
    for (row, pt) in r[81..].iter().zip(&h) {
        assert_eq!(f(&row[0]), 100.0);
        assert_eq!(f(&row[2]), pt.frequency_hz);
        assert_eq!((f(&row[3]), f(&row[4])), (pt.zz().re, pt.zz().im));
        assert_eq!((f(&row[7]), f(&row[8])), (pt.xx().re, pt.xx().im));
    }
    // H(0) = 1: 0 dB, phase 0.
    assert!(f(&r[0][5]).abs() < 1e-9 && f(&r[0][6]).abs() < 1e-6);
}

#[test]
fn campbell_and_map_figures_render_and_write_their_files() {
    let p = params();
    let speeds = grid(0.0, 100.0, 5).unwrap();
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let tick = || {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    let fig = CampbellFigure::compute(&p, Scheme::Staggered, &NewtonOptions::default(), &speeds, 10, Base::Free, &tick)
        .unwrap();
    assert_eq!(calls.load(std::sync::atomic::Ordering::Relaxed), 10, "one call per speed and sweep");
    check_renders(&fig, "Campbell");
    assert_eq!(fig.panels.len(), 2);
    assert_eq!(fig.panels[0].load, 0.0);
    let unloaded = campbell(
        &RingParams { F: 0.0, ..p },
        Scheme::Staggered,
        &NewtonOptions::default(),
        &speeds,
        10,
        Base::Free,
        &|| {},
    )
    .unwrap();
    assert_eq!(fig.panels[0].points, unloaded);
    let r = rows(&fig.csv());
    assert_eq!(r.len(), 2 * 5 * 10);
    assert_eq!(f(&r[0][0]), 0.0);
    assert_eq!(f(&r[50][0]), p.F);

    let freqs = grid(0.0, 400.0, 41).unwrap();
    let d = Damping { loss_factor: 0.02, ..Default::default() };
    let map =
        FrfMapFigure::compute(&p, Scheme::Staggered, &NewtonOptions::default(), &speeds, &freqs, &d, &|| {}).unwrap();
    check_renders(&map, "|H_zz|");
    let (lo, hi) = map.colour_range();
    assert!(hi > lo && hi - lo <= 60.0);
    let dir = std::env::temp_dir().join(format!("ringtire-plot-test-{}", std::process::id()));
    let w = write_figure(&map, &dir, "frf-map").unwrap();
    assert_eq!(w.png, dir.join("frf-map.png"));
    let csv = std::fs::read_to_string(&w.csv).unwrap();
    assert_eq!(csv.lines().count(), 1 + 5 * 41);
    assert!(std::fs::metadata(&w.svg).unwrap().len() > 1000);
    let _ = std::fs::remove_dir_all(&dir);
    // An output directory that cannot be created: a one-line error, no panic.
    let file = std::env::temp_dir().join(format!("ringtire-plot-file-{}", std::process::id()));
    std::fs::write(&file, "not a directory").unwrap();
    let e = write_figure(&map, &file.join("sub"), "x").unwrap_err();
    assert!(e.0.contains("cannot create the output directory") && !e.0.contains('\n'), "{e}");
    let _ = std::fs::remove_file(&file);
}
