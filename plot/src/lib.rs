//! `ringtire-plot`: the pictures of the ring tire model, as in the paper's Figs. 6-15, drawn
//! with `plotters` as PNG and SVG, each with the CSV of the numbers behind it.
//!
//! Every figure is a plain data struct filled from the library's results (the stationary state,
//! the modes, the frequency responses, the speed sweeps of [`ringtire::analysis`]); this crate
//! computes nothing of the model itself. A [`Figure`] draws itself on any `plotters` backend and
//! writes its CSV; [`png_bytes`], [`svg_string`] and [`write_figure`] render it.
//!
//! Text is drawn with DejaVu Sans, embedded in the binary (no system font is needed): see
//! [`register_fonts`].
//!
//! | figure | paper | picture |
//! |---|---|---|
//! | [`ShapeFigure`] | Figs. 6-7 | undeformed, linear and nonlinear stationary shapes, equal axes, magnified displacements |
//! | [`ModeShapesFigure`] | Figs. 8-9 | mode shapes for a free and a fixed base, one panel per mode |
//! | [`FrfFigure`] | Figs. 10, 13, 14 | magnitude (dB) and phase of the wheel-centre force per unit base force, several speeds |
//! | [`CampbellFigure`] | Figs. 11-12 | eigenfrequencies against the rotation speed, with the road speed |
//! | [`FrfMapFigure`] | Fig. 15 | the vertical wheel-centre response in dB over frequency and speed |
//! | [`FootprintFigure`] | | the ring on the road (footprint contact): the deformed ring, a close-up of the patch, the contact pressure |
//! | [`CleatFigure`] | | the cleat test: forces on the fixed axle and the base node's displacement against the road position |

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

mod campbell;
mod cleat;
mod compute;
mod footprint;
mod frf;
mod map;
mod modes;
mod shape;
mod util;

pub use campbell::{CampbellFigure, CampbellPanel};
pub use cleat::{CleatCurve, CleatFigure};
pub use footprint::FootprintFigure;
pub use frf::{FrfCurve, FrfFigure};
pub use map::FrfMapFigure;
pub use modes::{ModeGroup, ModeShapesFigure};
pub use shape::ShapeFigure;
pub use util::{damping_label, fmt_num, params_label};

/// The font family every figure uses; [`register_fonts`] maps it to the embedded DejaVu Sans.
pub const FONT: &str = "sans-serif";

/// The result of drawing on a backend.
pub type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A picture with the numbers behind it.
pub trait Figure {
    /// Width and height in pixels (PNG) and user units (SVG).
    fn size(&self) -> (u32, u32);
    /// Draws the whole picture on `root` (of [`Figure::size`]).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
    /// The data of the picture as CSV: a header line, then one record per line, numbers in
    /// Rust's shortest round-trip form (so they read back bit for bit).
    fn csv(&self) -> String;
}

/// A rendering or output error (one line).
#[derive(Debug, Clone, PartialEq)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlotError {}

fn one_line(e: impl std::fmt::Display) -> String {
    e.to_string().split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Registers the embedded DejaVu Sans as [`FONT`] (idempotent; the renderers call it).
pub fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold, FontStyle::Italic, FontStyle::Oblique] {
            let bytes = match style {
                FontStyle::Bold => dejavu::sans::bold(),
                FontStyle::Italic | FontStyle::Oblique => dejavu::sans::oblique(),
                FontStyle::Normal => dejavu::sans::regular(),
            };
            plotters::style::register_font(FONT, style, bytes)
                .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid font"));
        }
    });
}

/// The raw RGB pixels of the figure, row by row (width x height x 3 bytes).
pub fn rgb_pixels<F: Figure>(figure: &F) -> Result<Vec<u8>, PlotError> {
    register_fonts();
    let (w, h) = figure.size();
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        figure.draw(&root).map_err(|e| PlotError(format!("drawing the PNG: {}", one_line(e))))?;
        root.present().map_err(|e| PlotError(format!("drawing the PNG: {}", one_line(e))))?;
    }
    Ok(buf)
}

/// The figure as a PNG file in memory (8-bit RGB; deterministic for the same figure).
pub fn png_bytes<F: Figure>(figure: &F) -> Result<Vec<u8>, PlotError> {
    let pixels = rgb_pixels(figure)?;
    let (w, h) = figure.size();
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        let mut writer = enc.write_header().map_err(|e| PlotError(format!("encoding the PNG: {}", one_line(e))))?;
        writer.write_image_data(&pixels).map_err(|e| PlotError(format!("encoding the PNG: {}", one_line(e))))?;
        writer.finish().map_err(|e| PlotError(format!("encoding the PNG: {}", one_line(e))))?;
    }
    Ok(out)
}

/// The figure as an SVG document.
pub fn svg_string<F: Figure>(figure: &F) -> Result<String, PlotError> {
    register_fonts();
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, figure.size()).into_drawing_area();
        figure.draw(&root).map_err(|e| PlotError(format!("drawing the SVG: {}", one_line(e))))?;
        root.present().map_err(|e| PlotError(format!("drawing the SVG: {}", one_line(e))))?;
    }
    Ok(text)
}

/// The files [`write_figure`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Written {
    pub png: PathBuf,
    pub svg: PathBuf,
    pub csv: PathBuf,
}

/// Writes `<dir>/<name>.png`, `<dir>/<name>.svg` and `<dir>/<name>.csv`, creating `dir` if
/// needed. Everything is rendered before the first file is written.
pub fn write_figure<F: Figure>(figure: &F, dir: &Path, name: &str) -> Result<Written, PlotError> {
    let png = png_bytes(figure)?;
    let svg = svg_string(figure)?;
    let csv = figure.csv();
    std::fs::create_dir_all(dir)
        .map_err(|e| PlotError(format!("cannot create the output directory {}: {}", dir.display(), one_line(e))))?;
    let written = Written {
        png: dir.join(format!("{name}.png")),
        svg: dir.join(format!("{name}.svg")),
        csv: dir.join(format!("{name}.csv")),
    };
    for (path, bytes) in
        [(&written.png, png.as_slice()), (&written.svg, svg.as_bytes()), (&written.csv, csv.as_bytes())]
    {
        std::fs::write(path, bytes)
            .map_err(|e| PlotError(format!("cannot write {}: {}", path.display(), one_line(e))))?;
    }
    Ok(written)
}
