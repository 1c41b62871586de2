//! `ringtire campbell`: the Campbell diagram.

use crate::args::{ModelArgs, SpeedArgs, base_parser};
use crate::output::{JsonArg, PlotDir, print_json};
use crate::stability::{self, Stability};
use ringtire::{Base, RingParams};
use ringtire_plot::CampbellFigure;

/// Campbell diagram: eigenfrequencies against the rotation speed (Figs. 11-12).
///
/// Two sweeps, the undeformed (load 0) and the loaded tire, on the available cores; writes
/// campbell.png, campbell.svg and campbell.csv in --out. --json: the files, the points of both
/// sweeps and the static stability at each speed.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub speed: SpeedArgs,
    /// Number of modes per speed (lowest frequencies first).
    #[arg(long, default_value_t = 20)]
    pub count: usize,
    /// Base node free (as loaded) or fixed (its radial and tangential displacement kept at zero).
    #[arg(long, default_value = "free", value_parser = base_parser())]
    pub base: Base,
    #[command(flatten)]
    pub out: PlotDir,
    #[command(flatten)]
    pub json: JsonArg,
}

pub fn run(args: Args) -> Result<(), String> {
    let Args { model, speed, count, base, out: dest, json } = args;
    if count == 0 || count > 200 {
        return Err(format!("--count = {count} must be in [1, 200]"));
    }
    let speeds = speed.speeds()?;
    let p = model.checked_params()?;
    let bar = dest.progress(2 * speeds.len(), "Campbell");
    let fig = CampbellFigure::compute(&p, model.scheme, &model.newton(), &speeds, count, base, &|| bar.inc(1))
        .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    // The stationary state of each panel (load 0 and the load) at each speed.
    let mut stable = Vec::new();
    let mut warnings = Vec::new();
    for panel in &fig.panels {
        let params = RingParams { F: panel.load, ..p };
        let checks = stability::sweep(&params, model.scheme, &model.newton(), &speeds)?;
        let what = if panel.load == 0.0 {
            " of the undeformed ring (load 0)".to_string()
        } else {
            format!(" of the loaded ring (load {} N)", panel.load)
        };
        warnings.extend(stability::static_warnings(&checks, &what));
        stable.push(checks.iter().map(Stability::json).collect::<Vec<_>>());
    }
    let files = dest.write(&fig, "campbell", json.json)?;
    if json.json {
        print_json(&serde_json::json!({
            "files": files,
            "undeformed": fig.panels[0].points,
            "loaded": fig.panels[1].points,
            "stability": { "undeformed": stable[0], "loaded": stable[1] },
            "warnings": warnings,
        }))?;
    }
    stability::print(&warnings);
    Ok(())
}
