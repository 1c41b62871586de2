//! `ringtire footprint`: the stationary state of the ring on the road with the footprint contact.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use clap::builder::PossibleValuesParser;
use serde::Serialize;

use super::modes::ModeOut;

use crate::args::{CleatArgs, FootprintArgs, ModelArgs};
use crate::output::{JsonArg, human, is_stdout, out, out_raw, print_json};
use ringtire::contact::{Control, OnRoad, RoadState};
use ringtire::{Base, Ring};
use ringtire_plot::FootprintFigure;
use ringtire_vehicle::road::MAX_POSITION;
use ringtire_vehicle::{RandomRoad, RoadShape, TabulatedRoad};

const ROAD_HEADING: &str = "Road";

/// Stationary state on the road with the footprint contact: loaded radius, deflection, contact
/// length, vertical stiffness, contact pressure.
///
/// The ring (inflated, rotating at --Omega) stands on the road through the tread layer
/// (--kFootprint, --cFootprint, --contactPoints) and carries --load, or its wheel centre is held
/// at --loaded-radius above the road under it. Prints the loaded radius, the deflection (free
/// radius minus loaded radius), the contact length, the vertical stiffness, the contact and hub
/// forces and the Newton iterations; --json: the same with the pressure distribution. --csv
/// writes the pressure distribution (x_m, pressure_Pa); --out draws the deformed ring, a
/// close-up of the patch and the pressure (FILE.png or FILE.svg: that picture; another path: a
/// directory for footprint.png, footprint.svg and footprint.csv).
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub footprint: FootprintArgs,
    /// Hold the wheel centre this high above the road surface under it (the loaded radius), m,
    /// instead of carrying --load.
    #[arg(long, value_name = "m", conflicts_with = "load", allow_negative_numbers = true)]
    pub loaded_radius: Option<f64>,
    #[command(flatten)]
    pub road: RoadShapeArgs,
    /// Road coordinate s of the wheel centre, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.0, allow_negative_numbers = true)]
    pub position: f64,
    /// Also print the lowest modes of the ring standing on the road (its stiffness with the
    /// contact's), lowest frequencies first.
    #[arg(long, value_name = "COUNT", default_value_t = 0)]
    pub modes: usize,
    /// Write the pressure distribution (x_m, pressure_Pa) to this CSV file (its directory
    /// created if missing); "-": to standard output, instead of the summary.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Draw the state: FILE.png or FILE.svg writes that picture; any other path is a directory
    /// (created if missing) for footprint.png, footprint.svg and footprint.csv.
    #[arg(long, value_name = "FILE|DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub json: JsonArg,
}

/// The road under the footprint: a shape, or a table read from a file.
#[derive(clap::Args, Debug, Clone)]
pub struct RoadShapeArgs {
    /// The road: flat, cleat, bump (1 - cos), step, sine or random (ISO 8608); --road-file reads
    /// a table instead.
    #[arg(
        long,
        help_heading = ROAD_HEADING,
        default_value = "flat",
        value_parser = PossibleValuesParser::new(["flat", "cleat", "bump", "step", "sine", "random"]),
        conflicts_with = "road_file"
    )]
    pub road: String,
    /// A road file: a table of two columns s, z (m), separated by a comma, spaces or a tab (`#`
    /// comments and blank lines allowed), or OpenCRG (.crg: the height along the reference line
    /// averaged over the tyre's --width); level beyond its ends.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "FILE")]
    pub road_file: Option<PathBuf>,
    #[command(flatten)]
    pub cleat: CleatArgs,
    /// Bump height, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.01, allow_negative_numbers = true)]
    pub bump_height: f64,
    /// Bump length, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.2, allow_negative_numbers = true)]
    pub bump_length: f64,
    /// Road coordinate of the bump's start, m [default: the bump centred under the wheel].
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", allow_negative_numbers = true)]
    pub bump_start: Option<f64>,
    /// Step height, m (negative: a step down).
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.01, allow_negative_numbers = true)]
    pub step_height: f64,
    /// Road coordinate of the step, m [default: under the wheel centre].
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", allow_negative_numbers = true)]
    pub step_position: Option<f64>,
    /// Sine amplitude, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.005, allow_negative_numbers = true)]
    pub sine_amplitude: f64,
    /// Sine wavelength, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.5, allow_negative_numbers = true)]
    pub sine_wavelength: f64,
    /// Road coordinate where the sine starts (at zero phase), m [default: one wavelength behind
    /// the wheel centre].
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", allow_negative_numbers = true)]
    pub sine_start: Option<f64>,
    /// Length over which the sine is faded in (smoothstep), m; 0: it starts at zero phase.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.0, allow_negative_numbers = true)]
    pub sine_fade: f64,
    /// ISO 8608 roughness class of the random road (starting at s = 0), A (smoothest) to H.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "CLASS", default_value = "B", value_parser = PossibleValuesParser::new(["A", "B", "C", "D", "E", "F", "G", "H"]))]
    pub road_class: String,
    /// Seed of the random road.
    #[arg(long, help_heading = ROAD_HEADING, default_value_t = 1)]
    pub seed: u64,
    /// Fade-in length of the random road, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 2.0, allow_negative_numbers = true)]
    pub fade: f64,
    /// Sampling step of the curved roads (bump, sine, random road; each rounded corner of the
    /// cleat has at least 32 chords), m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value = "5e-4", allow_negative_numbers = true)]
    pub road_step: f64,
}

impl RoadShapeArgs {
    /// The road for a wheel centre at `s` on a ring of radius `radius` and width `width` (m): the
    /// features whose position is not given are placed under the wheel.
    pub fn shape(&self, s: f64, radius: f64, width: f64) -> Result<RoadShape, String> {
        if let Some(path) = &self.road_file {
            let crg = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("crg"));
            let table =
                if crg { ringtire_vehicle::road::crg::read(path, width, 0.0) } else { TabulatedRoad::read(path) };
            return table.map(RoadShape::Tabulated).map_err(|e| e.to_string());
        }
        let shape = match self.road.as_str() {
            "flat" => RoadShape::Flat,
            "cleat" => RoadShape::Cleat(self.cleat.cleat(s - 0.5 * self.cleat.cleat_length, radius)?),
            "bump" => RoadShape::Bump {
                height: self.bump_height,
                length: self.bump_length,
                start: self.bump_start.unwrap_or(s - 0.5 * self.bump_length),
            },
            "step" => RoadShape::Step { height: self.step_height, position: self.step_position.unwrap_or(s) },
            "sine" => RoadShape::Sine {
                amplitude: self.sine_amplitude,
                wavelength: self.sine_wavelength,
                start: self.sine_start.unwrap_or(s - self.sine_wavelength),
                fade: self.sine_fade,
            },
            _ => {
                let class = self.road_class.chars().next().unwrap_or('B');
                RoadShape::Random {
                    road: RandomRoad::new(class, self.seed, self.fade).map_err(|e| e.to_string())?,
                    start: 0.0,
                }
            }
        };
        shape.validate().map_err(|e| e.to_string())?;
        Ok(shape)
    }
}

#[derive(Serialize)]
struct PressurePoint {
    x_m: f64,
    pressure_pa: f64,
}

#[derive(Serialize)]
struct FootprintOut {
    road: String,
    position_m: f64,
    /// "load" or "loaded_radius": what held the wheel centre.
    control: &'static str,
    /// The load carried (with --loaded-radius: the vertical contact force found).
    load_n: f64,
    loaded_radius_m: f64,
    free_radius_m: f64,
    deflection_m: f64,
    /// Height of the wheel centre above the road's datum (z = 0), m.
    wheel_centre_height_m: f64,
    contact_length_m: f64,
    vertical_stiffness_n_per_m: f64,
    /// Total contact force on the ring [x, z], N.
    contact_force_n: [f64; 2],
    /// Force of the sidewalls on the wheel centre [x, z], N.
    hub_force_n: [f64; 2],
    peak_pressure_pa: f64,
    active_points: usize,
    newton_iterations: usize,
    continuation_steps: usize,
    residual: f64,
    residual_relative: f64,
    nodes: usize,
    contact_points_per_element: usize,
    k_footprint_n_per_m2: f64,
    c_footprint_ns_per_m2: f64,
    omega_rad_s: f64,
    pressure: Vec<PressurePoint>,
    modes: Vec<ModeOut>,
    files: Vec<String>,
}

pub fn run(args: Args) -> Result<(), String> {
    let Args { model, footprint, loaded_radius, road, position, modes: mode_count, csv, out: picture, json } = args;
    if model.linear {
        return Err("--linear: the stationary state on the road is always geometrically nonlinear".into());
    }
    let to_stdout = csv.as_deref().is_some_and(is_stdout);
    if json.json && to_stdout {
        return Err("--json and --csv - would both write to standard output: give --csv a file".into());
    }
    if mode_count > 2000 {
        return Err(format!("--modes = {mode_count} is outside the allowed range [0, 2000]"));
    }
    if !(position.is_finite() && position.abs() <= MAX_POSITION) {
        return Err(format!("--position = {position} m is outside the allowed range [-1e6, 1e6] m"));
    }
    let p = model.checked_params()?;
    let fp = footprint.footprint()?;
    let shape = road.shape(position, p.R, p.b)?;
    let curve = shape.curve(position - 1.5 * p.R, position + 1.5 * p.R, road.road_step).map_err(|e| e.to_string())?;
    let ring = Ring::new(p, model.scheme).map_err(|e| e.to_string())?;
    let control = loaded_radius.map_or(Control::Load(p.F), Control::LoadedRadius);
    let on_road = OnRoad { footprint: fp, road: Arc::new(curve), s: position };
    let st = ring.stationary_on_road(&on_road, control, &model.newton()).map_err(|e| e.to_string())?;
    let modes = if mode_count > 0 {
        st.linearise().modes(mode_count, Base::Free).map_err(|e| e.to_string())?
    } else {
        Vec::new()
    };
    let pressure = st.pressure();
    if let Some(path) = &csv {
        let mut text = String::from("x_m,pressure_Pa\n");
        for &(x, q) in &pressure {
            text.push_str(&format!("{x:e},{q:e}\n"));
        }
        write_text(path, &text)?;
    }
    let road_label = shape.to_string();
    let notes = notes(&st, control);
    let mut files = Vec::new();
    if let Some(dest) = &picture {
        let fig = FootprintFigure::from_state(&st, &road_label, notes.clone());
        files = write_picture(&fig, dest, "footprint")?;
    }
    let summary = FootprintOut {
        road: road_label,
        position_m: position,
        control: if loaded_radius.is_some() { "loaded_radius" } else { "load" },
        load_n: st.contact_force[1],
        loaded_radius_m: st.loaded_radius(),
        free_radius_m: st.free_radius,
        deflection_m: st.deflection(),
        wheel_centre_height_m: st.height,
        contact_length_m: st.contact_length(),
        vertical_stiffness_n_per_m: st.vertical_stiffness,
        contact_force_n: st.contact_force,
        hub_force_n: st.hub_force,
        peak_pressure_pa: pressure.iter().map(|q| q.1).fold(0.0, f64::max),
        active_points: st.contacts.len(),
        newton_iterations: st.iterations,
        continuation_steps: st.continuation_steps,
        residual: st.residual,
        residual_relative: st.residual_relative,
        nodes: p.nodes,
        contact_points_per_element: fp.points,
        k_footprint_n_per_m2: fp.stiffness,
        c_footprint_ns_per_m2: fp.damping,
        omega_rad_s: p.Omega,
        pressure: pressure.iter().map(|&(x_m, pressure_pa)| PressurePoint { x_m, pressure_pa }).collect(),
        modes: modes.iter().enumerate().map(|(k, m)| ModeOut::new(k + 1, m)).collect(),
        files,
    };
    if json.json {
        return print_json(&summary);
    }
    if to_stdout {
        return Ok(());
    }
    out!("road                {}; wheel centre at s = {} m", summary.road, human(position, 12));
    for line in &notes {
        out!("{line}");
    }
    out!(
        "contact force       x {:+.6e} N, z {:+.6e} N ({} of {} contact points active)",
        summary.contact_force_n[0],
        summary.contact_force_n[1],
        summary.active_points,
        p.nodes * fp.points
    );
    out!("hub force           x {:+.6e} N, z {:+.6e} N", summary.hub_force_n[0], summary.hub_force_n[1]);
    out!(
        "Newton              {} iterations in {} continuation steps, residual {:.3e} N/m ({:.3e} relative)",
        summary.newton_iterations,
        summary.continuation_steps,
        summary.residual,
        summary.residual_relative
    );
    if !summary.modes.is_empty() {
        out!("{:>4} {:>12} {:>5} {:>16}", "#", "f [Hz]", "n", "Re(lambda) [1/s]");
        for m in &summary.modes {
            out!("{:>4} {:>12.4} {:>5} {:>16.3e}", m.index, m.frequency_hz, m.wave_number, m.growth_rate_per_s);
        }
    }
    if let Some(path) = &csv {
        out!("wrote {}", path.display());
    }
    for f in &summary.files {
        out!("wrote {f}");
    }
    Ok(())
}

/// The state's numbers, one per line (printed, and written on the picture).
fn notes(st: &RoadState, control: Control) -> Vec<String> {
    let held = match control {
        Control::Load(f) => format!("load {} N", human(f, 12)),
        Control::LoadedRadius(r) => format!("wheel centre held {} m above the road under it", human(r, 12)),
        Control::AxleHeight(h) => format!("wheel centre held {} m above the road's datum", human(h, 12)),
    };
    let peak = st.pressure().iter().map(|q| q.1).fold(0.0, f64::max);
    vec![
        format!("control             {held}"),
        format!("loaded radius       {:.4} mm (free radius {:.4} mm)", st.loaded_radius() * 1e3, st.free_radius * 1e3),
        format!("deflection          {:.4} mm", st.deflection() * 1e3),
        format!("contact length      {:.3} mm", st.contact_length() * 1e3),
        format!("vertical stiffness  {:.4e} N/m", st.vertical_stiffness),
        format!("peak pressure       {:.2} kPa", peak * 1e-3),
    ]
}

/// Writes `text` to `path` (its directory created if missing) or, for `-`, to standard output.
pub(crate) fn write_text(path: &Path, text: &str) -> Result<(), String> {
    if is_stdout(path) {
        return out_raw(text);
    }
    create_parent(path)?;
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

fn create_parent(path: &Path) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create the directory {} for {}: {e}", dir.display(), path.display()))?;
    }
    Ok(())
}

/// Draws `figure` to `dest`: a `.png` or `.svg` file, or else a directory for NAME.png,
/// NAME.svg and NAME.csv. Returns the files written.
pub(crate) fn write_picture<F: ringtire_plot::Figure>(
    figure: &F,
    dest: &Path,
    name: &str,
) -> Result<Vec<String>, String> {
    let ext = dest.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let bytes = match ext.as_deref() {
        Some("png") => ringtire_plot::png_bytes(figure).map_err(|e| e.to_string())?,
        Some("svg") => ringtire_plot::svg_string(figure).map_err(|e| e.to_string())?.into_bytes(),
        _ => {
            let w = ringtire_plot::write_figure(figure, dest, name).map_err(|e| e.to_string())?;
            return Ok([w.png, w.svg, w.csv].iter().map(|p| p.display().to_string()).collect());
        }
    };
    create_parent(dest)?;
    std::fs::write(dest, bytes).map_err(|e| format!("cannot write {}: {e}", dest.display()))?;
    Ok(vec![dest.display().to_string()])
}
