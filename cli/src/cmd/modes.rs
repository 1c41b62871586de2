//! `ringtire modes`: eigenfrequencies about the stationary state, or their shapes (--plot).

use serde::Serialize;

use crate::args::{ModelArgs, base_parser};
use crate::output::{JsonArg, PlotDir, out, print_json};
use crate::stability::{self, Stability};
use ringtire::Base;
use ringtire_plot::ModeShapesFigure;

/// Eigenfrequencies and wave numbers about the stationary state (--plot: mode shapes).
///
/// Prints the lowest modes (frequency, wave number n, growth rate Re(lambda)); --json: the same
/// as JSON. With --plot, draws the mode shapes for a free and a fixed base (Figs. 8-9) as
/// modes.png, modes.svg and modes.csv in --out (--json: the files, the modes and the warnings).
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Number of modes, lowest frequencies first [default: 20; with --plot 8 per base].
    #[arg(long)]
    pub count: Option<usize>,
    /// Base node free (as loaded) or fixed (its radial and tangential displacement kept at
    /// zero); --plot draws both.
    #[arg(long, default_value = "free", value_parser = base_parser())]
    pub base: Base,
    /// Draw the mode shapes (modes.png, modes.svg, modes.csv in --out) instead of printing the
    /// table.
    #[arg(long)]
    pub plot: bool,
    /// Largest displacement of each drawn mode, m (--plot).
    #[arg(long, value_name = "m", default_value_t = 0.03, requires = "plot", allow_negative_numbers = true)]
    pub amplitude: f64,
    #[command(flatten)]
    pub out: PlotDir,
    #[command(flatten)]
    pub json: JsonArg,
}

/// One mode as `--json` writes it (shared with `ringtire footprint --modes`).
#[derive(Serialize)]
pub(crate) struct ModeOut {
    pub(crate) index: usize,
    pub(crate) frequency_hz: f64,
    pub(crate) wave_number: usize,
    pub(crate) growth_rate_per_s: f64,
    /// The growth rate is positive (beyond the eigensolver's noise): a vibration in it grows.
    pub(crate) growing: bool,
}

impl ModeOut {
    pub(crate) fn new(index: usize, m: &ringtire::Mode) -> Self {
        ModeOut {
            index,
            frequency_hz: m.frequency_hz,
            wave_number: m.wave_number,
            growth_rate_per_s: m.growth_rate,
            growing: stability::grows(m),
        }
    }
}

pub fn run(args: Args) -> Result<(), String> {
    if args.plot {
        return plot(args);
    }
    let Args { model, count, base, json, .. } = args;
    let count = count.unwrap_or(20);
    if count == 0 || count > 2000 {
        return Err(format!("--count = {count} must be in [1, 2000]"));
    }
    let (ring, st) = model.solve()?;
    let matrices = ring.linearise(&st);
    let modes = matrices.modes(count, base).map_err(|e| e.to_string())?;
    let mut warnings = stability::static_warnings(&[Stability::of(&matrices)], "");
    warnings.extend(stability::growth_warning(&modes, ring.params().Omega, ""));
    let out: Vec<ModeOut> = modes.iter().enumerate().map(|(k, m)| ModeOut::new(k + 1, m)).collect();
    if json.json {
        print_json(&out)?;
    } else {
        out!("{:>4} {:>12} {:>5} {:>16}", "#", "f [Hz]", "n", "Re(lambda) [1/s]");
        for m in &out {
            out!("{:4} {:12.4} {:5} {:16.3e}", m.index, m.frequency_hz, m.wave_number, m.growth_rate_per_s);
        }
    }
    stability::print(&warnings);
    Ok(())
}

fn plot(args: Args) -> Result<(), String> {
    let Args { model, count, amplitude, out: dest, json, .. } = args;
    let count = count.unwrap_or(8);
    if count == 0 || count > 64 {
        return Err(format!("--count = {count} must be in [1, 64] with --plot"));
    }
    if !(amplitude.is_finite() && amplitude > 0.0) {
        return Err(format!("--amplitude = {amplitude} m must be > 0"));
    }
    let p = model.checked_params()?;
    let fig =
        ModeShapesFigure::compute(&p, model.scheme, &model.newton(), count, &[Base::Free, Base::Fixed], amplitude)
            .map_err(|e| e.to_string())?;
    // The figure keeps the stationary displacement only: solve again for the matrices.
    let (ring, st) = model.solve()?;
    let check = Stability::of(&ring.linearise(&st));
    let mut warnings = stability::static_warnings(std::slice::from_ref(&check), "");
    for g in &fig.groups {
        let what = if g.base == Base::Free { "free-base " } else { "fixed-base " };
        warnings.extend(stability::growth_warning(&g.modes, p.Omega, what));
    }
    let files = dest.write(&fig, "modes", json.json)?;
    if json.json {
        let groups: Vec<_> = fig
            .groups
            .iter()
            .map(|g| {
                serde_json::json!({
                    "base": g.base,
                    "modes": g.modes.iter().enumerate().map(|(k, m)| ModeOut::new(k + 1, m)).collect::<Vec<_>>(),
                })
            })
            .collect();
        print_json(&serde_json::json!({
            "files": files,
            "groups": groups,
            "statically_stable": check.is_stable(),
            "contact_stiffness": check.stiffness(),
            "warnings": warnings,
        }))?;
    }
    stability::print(&warnings);
    Ok(())
}
