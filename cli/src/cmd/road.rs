//! `ringtire road`: the road height under the contact point over time.

use std::path::PathBuf;

use serde::Serialize;

use crate::args::{RoadArgs, RoadSpeedArgs, RunArgs};
use crate::output::{JsonArg, human, is_stdout, out, print_json, write_time_csv};
use ringtire::spec;

/// Road height under the contact point over time (the scenarios' input): a CSV table.
///
/// Writes the table time, roadZ (s, m; the samples `coupled` and the co-simulation scenarios use)
/// to --csv and prints a one-line summary (--json: as JSON); `--csv -` writes the table to
/// standard output instead, and nothing else.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub road: RoadArgs,
    #[command(flatten)]
    pub run: RunArgs,
    #[command(flatten)]
    pub speed: RoadSpeedArgs,
    /// Write the table to this CSV file (its directory created if missing); "-": to standard
    /// output.
    #[arg(long, value_name = "FILE", default_value = "road.csv")]
    pub csv: PathBuf,
    #[command(flatten)]
    pub json: JsonArg,
}

#[derive(Serialize)]
struct RoadOut {
    file: String,
    road: String,
    samples: usize,
    duration_s: f64,
    dt_s: f64,
    road_speed_m_per_s: f64,
    min_height_m: f64,
    max_height_m: f64,
}

pub fn run(args: Args) -> Result<(), String> {
    let Args { road, run, speed, csv, json } = args;
    let steps = run.steps()?;
    let profile = road.profile()?;
    spec::OMEGA.check(speed.omega).map_err(|e| e.to_string())?;
    spec::R.check(speed.radius).map_err(|e| e.to_string())?;
    if json.json && is_stdout(&csv) {
        return Err("--json and --csv - would both write to standard output: give --csv a file".into());
    }
    let v = speed.omega * speed.radius;
    let samples: Vec<[f64; 2]> = (0..=steps)
        .map(|k| {
            let t = k as f64 * run.dt;
            [t, profile.height_at(v * t)]
        })
        .collect();
    write_time_csv(&csv, "time,roadZ", samples.iter().map(|s| s.to_vec()))?;
    if is_stdout(&csv) {
        return Ok(());
    }
    let (lo, hi) = samples.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| (lo.min(s[1]), hi.max(s[1])));
    let summary = RoadOut {
        file: csv.display().to_string(),
        road: road.describe(),
        samples: samples.len(),
        duration_s: run.duration,
        dt_s: run.dt,
        road_speed_m_per_s: v,
        min_height_m: lo,
        max_height_m: hi,
    };
    if json.json {
        print_json(&summary)?;
    } else {
        out!(
            "wrote {}: {} samples over {} s every {} s at {} m/s on {}; height {} to {} m",
            summary.file,
            summary.samples,
            human(summary.duration_s, 12),
            human(summary.dt_s, 12),
            human(summary.road_speed_m_per_s, 12),
            summary.road,
            human(summary.min_height_m, 6),
            human(summary.max_height_m, 6)
        );
    }
    Ok(())
}
