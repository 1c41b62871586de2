//! `ringtire frf`: the frequency response, as a table or a picture (--plot).

use std::sync::Arc;

use serde::Serialize;

use crate::args::{DampingArgs, FreqArgs, ModelArgs};
use crate::output::{JsonArg, PlotDir, db, out, print_json};
use crate::stability::{self, Stability};
use ringtire::FrfPoint;
use ringtire::dynamics::{LinearRing, Method, harmonic_response};
use ringtire_plot::FrfFigure;

/// Frequency response: hub force per unit harmonic base force (--plot: magnitude and phase).
///
/// Prints |H| in dB and the phase in degrees of H_zz, H_xx (hub force per unit base force, same
/// direction) and |H_xz| per frequency, with the FMU's default damping unless told otherwise;
/// --json: magnitude, dB and phase of each. With --plot, draws magnitude (dB) and phase of H_zz
/// and H_xx at one or several speeds (Figs. 10, 13, 14) as frf.png, frf.svg and frf.csv in --out
/// (--json: the files and each curve's peak).
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub freq: FreqArgs,
    #[command(flatten)]
    pub damping: DampingArgs,
    /// Draw the response (frf.png, frf.svg, frf.csv in --out) instead of printing the table.
    #[arg(long)]
    pub plot: bool,
    /// Rotation speeds of the curves, rad/s, comma-separated (--plot) [default: --Omega].
    #[arg(long, value_name = "rad/s,...", value_delimiter = ',', requires = "plot", allow_hyphen_values = true)]
    pub speeds: Vec<f64>,
    /// Compute the response by time integration instead (average-acceleration Newmark at this
    /// step, s, driven by the exact cosine from rest; Rayleigh damping only): the steady state
    /// fitted over the last --fit seconds of --duration. The difference to the frequency-domain
    /// response is the integrator's own error.
    #[arg(long, value_name = "s", visible_alias = "dt", conflicts_with = "plot")]
    pub time_step: Option<f64>,
    /// Length of each time-domain run, s (--time-step).
    #[arg(long, value_name = "s", default_value_t = 2.0, requires = "time_step")]
    pub duration: f64,
    /// Fit window at the end of each time-domain run, s (whole periods; --time-step).
    #[arg(long, value_name = "s", default_value_t = 0.2, requires = "time_step")]
    pub fit: f64,
    #[command(flatten)]
    pub out: PlotDir,
    #[command(flatten)]
    pub json: JsonArg,
}

#[derive(Serialize)]
struct FrfOut {
    frequency_hz: f64,
    /// Vertical hub force per unit vertical base force: magnitude, dB re 1, phase in degrees.
    zz_abs: f64,
    zz_db: f64,
    zz_phase_deg: f64,
    /// Horizontal hub force per unit horizontal base force.
    xx_abs: f64,
    xx_db: f64,
    xx_phase_deg: f64,
    /// Horizontal hub force per unit vertical base force.
    xz_abs: f64,
    xz_db: f64,
    xz_phase_deg: f64,
}

pub fn run(args: Args) -> Result<(), String> {
    if args.plot {
        return plot(args);
    }
    let Args { model, freq, damping, time_step, duration, fit, json, .. } = args;
    let freqs = freq.frequencies()?;
    let (ring, st) = model.solve()?;
    let matrices = ring.linearise(&st);
    let warnings = stability::static_warnings(&[Stability::of(&matrices)], "");
    let points = match time_step {
        None => matrices.frf(&freqs, &damping.damping()?).map_err(|e| e.to_string())?,
        Some(dt) => {
            if damping.loss_factor != 0.0 {
                return Err(format!(
                    "--loss-factor = {} is a frequency-domain damping; with --time-step use --alphaM and --betaK",
                    damping.loss_factor
                ));
            }
            let sys = Arc::new(LinearRing::new(matrices, damping.rayleigh.rayleigh()).map_err(|e| e.to_string())?);
            let mut points = Vec::new();
            for &f in &freqs {
                let run = |along_x| {
                    harmonic_response(&sys, Method::default(), dt, f, duration, fit, along_x).map_err(|e| e.to_string())
                };
                let ([xx, zx], [xz, zz]) = (run(true)?, run(false)?);
                points.push(FrfPoint { frequency_hz: f, h: [[xx, xz], [zx, zz]] });
            }
            points
        }
    };
    let out: Vec<FrfOut> = points
        .iter()
        .map(|p| {
            let (zz, xx, xz) = (p.zz(), p.xx(), p.xz());
            FrfOut {
                frequency_hz: p.frequency_hz,
                zz_abs: zz.norm(),
                zz_db: db(zz.norm()),
                zz_phase_deg: zz.arg().to_degrees(),
                xx_abs: xx.norm(),
                xx_db: db(xx.norm()),
                xx_phase_deg: xx.arg().to_degrees(),
                xz_abs: xz.norm(),
                xz_db: db(xz.norm()),
                xz_phase_deg: xz.arg().to_degrees(),
            }
        })
        .collect();
    if json.json {
        print_json(&out)?;
    } else {
        out!(
            "{:>10} {:>12} {:>14} {:>12} {:>14} {:>12}",
            "f [Hz]",
            "|Hzz| [dB]",
            "arg Hzz [deg]",
            "|Hxx| [dB]",
            "arg Hxx [deg]",
            "|Hxz| [dB]"
        );
        for o in &out {
            out!(
                "{:10.3} {:12.3} {:14.2} {:12.3} {:14.2} {:12.3}",
                o.frequency_hz,
                o.zz_db,
                o.zz_phase_deg,
                o.xx_db,
                o.xx_phase_deg,
                o.xz_db
            );
        }
    }
    stability::print(&warnings);
    Ok(())
}

fn plot(args: Args) -> Result<(), String> {
    let speeds = if args.speeds.is_empty() { vec![args.model.checked_params()?.Omega] } else { args.speeds.clone() };
    if let Some(s) = speeds.iter().find(|s| !s.is_finite()) {
        return Err(format!("--speeds: {s} rad/s is not a finite speed"));
    }
    super::frf_map::sweep::<FrfFigure>(
        &args.model,
        &args.freq,
        &args.damping,
        &speeds,
        &args.out,
        args.json.json,
        ("frf", "curves"),
    )
}
