//! `ringtire frf-map`: the colour map of the frequency response over frequency and speed.

use crate::args::{DampingArgs, FreqArgs, ModelArgs, SpeedArgs};
use crate::output::{JsonArg, PlotDir, db, print_json};
use crate::stability;
use ringtire_plot::FrfMapFigure;

/// Colour map of |H_zz| in dB over frequency and rotation speed (Fig. 15).
///
/// One frequency response per speed (with the FMU's default damping unless told otherwise), on
/// the available cores; writes frf-map.png, frf-map.svg and frf-map.csv in --out. --json: the
/// files and the peak of each speed.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub freq: FreqArgs,
    #[command(flatten)]
    pub damping: DampingArgs,
    #[command(flatten)]
    pub speed: SpeedArgs,
    #[command(flatten)]
    pub out: PlotDir,
    #[command(flatten)]
    pub json: JsonArg,
}

pub fn run(args: Args) -> Result<(), String> {
    let speeds = args.speed.speeds()?;
    sweep::<FrfMapFigure>(
        &args.model,
        &args.freq,
        &args.damping,
        &speeds,
        &args.out,
        args.json.json,
        ("frf-map", "speeds"),
    )
}

/// What `frf-map` and `frf --plot` share: the frequency responses over `speeds`, drawn as the
/// figure `F` into `name`.{png,svg,csv} (`names = (name, key)`), the static stability of each
/// speed, and with `json` a summary whose `key` lists per speed the z-z peak and the stability.
pub fn sweep<F: ringtire_plot::Figure + From<FrfMapFigure>>(
    model: &ModelArgs,
    freq: &FreqArgs,
    damping: &DampingArgs,
    speeds: &[f64],
    dest: &PlotDir,
    json: bool,
    (name, key): (&str, &str),
) -> Result<(), String> {
    let freqs = freq.frequencies()?;
    let p = model.checked_params()?;
    let damping = damping.damping()?;
    let bar = dest.progress(speeds.len(), name);
    let map = FrfMapFigure::compute(&p, model.scheme, &model.newton(), speeds, &freqs, &damping, &|| bar.inc(1))
        .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let checks = stability::sweep(&p, model.scheme, &model.newton(), speeds)?;
    let warnings = stability::static_warnings(&checks, "");
    let rows: Vec<_> = map
        .speeds
        .iter()
        .zip(&map.map)
        .zip(&checks)
        .map(|((omega, row), check)| {
            let peak = row.iter().max_by(|a, b| a.zz().norm().total_cmp(&b.zz().norm()));
            serde_json::json!({
                "omega_rad_s": omega,
                "zz_peak_hz": peak.map(|p| p.frequency_hz),
                "zz_peak_db": peak.map(|p| db(p.zz().norm())),
                "statically_stable": check.is_stable(),
                "contact_stiffness": check.stiffness(),
            })
        })
        .collect();
    let files = dest.write(&F::from(map), name, json)?;
    if json {
        print_json(&serde_json::json!({ "files": files, key: rows, "warnings": warnings }))?;
    }
    stability::print(&warnings);
    Ok(())
}
