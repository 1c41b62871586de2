//! `ringtire shape`: the picture of the stationary shape.

use crate::args::ModelArgs;
use crate::output::{JsonArg, PlotDir, print_json};
use crate::stability::{self, Stability};
use ringtire::{NewtonOptions, Ring};
use ringtire_plot::ShapeFigure;

/// Picture of the stationary shape: undeformed, linear and nonlinear (Figs. 6-7).
///
/// Writes shape.png, shape.svg and shape.csv in --out; the displacements are magnified by
/// --exaggeration in the picture (the CSV has the true ones). --json: the files, the base node's
/// linear and nonlinear displacement and the static stability.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Factor on the displacements in the picture (stated on it).
    #[arg(long, value_name = "FACTOR", default_value_t = 10.0, allow_negative_numbers = true)]
    pub exaggeration: f64,
    #[command(flatten)]
    pub out: PlotDir,
    #[command(flatten)]
    pub json: JsonArg,
}

pub fn run(args: Args) -> Result<(), String> {
    let Args { model, exaggeration, out: dest, json } = args;
    if !(exaggeration.is_finite() && exaggeration > 0.0) {
        return Err(format!("--exaggeration = {exaggeration} must be > 0"));
    }
    let p = model.checked_params()?;
    let fig = ShapeFigure::compute(&p, model.scheme, &model.newton(), exaggeration).map_err(|e| e.to_string())?;
    // The stability of the (nonlinear) state drawn; the figure keeps only its displacement.
    let ring = Ring::new(p, model.scheme).map_err(|e| e.to_string())?;
    let st = ring.stationary(&NewtonOptions { linear: false, ..model.newton() }).map_err(|e| e.to_string())?;
    let check = Stability::of(&ring.linearise(&st));
    let warnings = stability::static_warnings(std::slice::from_ref(&check), "");
    let files = dest.write(&fig, "shape", json.json)?;
    if json.json {
        print_json(&serde_json::json!({
            "files": files,
            "exaggeration": exaggeration,
            "linear_base_u_m": fig.linear[0],
            "nonlinear_base_u_m": fig.nonlinear[0],
            "statically_stable": check.is_stable(),
            "contact_stiffness": check.stiffness(),
            "warnings": warnings,
        }))?;
    }
    stability::print(&warnings);
    Ok(())
}
