//! `ringtire coupled`: the tyre on a road under a quarter car, as one system.

use std::path::PathBuf;
use std::sync::Arc;

use serde::Serialize;

use crate::args::{CarArgs, ContactArgs, FootprintArgs, ModelArgs, RayleighArgs, RoadArgs, RunArgs};
use crate::output::{JsonArg, is_stdout, out, print_json, write_time_csv};
use crate::stability::{self, Stability};
use ringtire::NewtonOptions;
use ringtire::contact::{Control, OnRoad};
use ringtire::dynamics::{FootprintRing, LinearRing, Method};
use ringtire_vehicle::road::{RoadShape, TabulatedRoad, crg};
use ringtire_vehicle::{CoupledOutputs, RingQuarterCar};

/// The tyre on a road under a quarter car, integrated as one system (the monolithic reference
/// for co-simulation).
///
/// Prints the road speed, the peaks of the run (dynamic hub force, body acceleration, minimum
/// contact force, airborne time) and the two lowest coupled modes (body, wheel hop); --json: the
/// same as JSON. --csv writes the time histories (time, roadZ, hubFz, hubZ, bodyZ, bodyAcc,
/// contactForce; SI units, the FMUs' names). --footprint-road FILE: the footprint contact
/// (RingTire's contact = 3) on the road of FILE (a two-column table, or OpenCRG averaged over
/// --width) instead of the base-node contact on --road (the modes are then not computed).
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub damping: RayleighArgs,
    #[command(flatten)]
    pub contact: ContactArgs,
    #[command(flatten)]
    pub footprint: FootprintArgs,
    /// The footprint contact on the road of this file (a two-column table s, z in m, or OpenCRG
    /// .crg), the wheel centre at s = 0 at the start, rolling at Omega R; --road is then flat.
    #[arg(long, value_name = "FILE", conflicts_with = "road")]
    pub footprint_road: Option<PathBuf>,
    #[command(flatten)]
    pub car: CarArgs,
    #[command(flatten)]
    pub road: RoadArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// Write the time histories to this CSV file (its directory created if missing); "-": to
    /// standard output, instead of the summary.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    #[command(flatten)]
    pub json: JsonArg,
}

#[derive(Serialize)]
struct CoupledMode {
    /// |lambda| / (2 pi), Hz.
    frequency_hz: f64,
    /// Im(lambda) / (2 pi), Hz.
    damped_frequency_hz: f64,
    damping_ratio: f64,
}

#[derive(Serialize)]
struct CoupledOut {
    road_speed_m_per_s: f64,
    peak_dynamic_hub_fz_n: f64,
    peak_body_acc_m_per_s2: f64,
    peak_hub_z_m: f64,
    min_contact_force_n: f64,
    airborne_time_s: f64,
    /// The body and wheel-hop modes (lowest first).
    modes: Vec<CoupledMode>,
    /// The stationary state of the ring: both contact-point stiffnesses > 0.
    statically_stable: bool,
    /// Contact-point stiffness of the ring [longitudinal, vertical], N/m (before the road contact).
    contact_stiffness: Option<[f64; 2]>,
    warnings: Vec<String>,
}

pub fn run(args: Args) -> Result<(), String> {
    let Args { model, damping, contact, footprint, footprint_road, car, road, run, csv, json } = args;
    run.steps()?;
    // With the footprint the road is the file's; the coupled inputs' roadZ stays 0.
    let profile = if footprint_road.is_some() { ringtire_vehicle::RoadProfile::Flat } else { road.profile()? };
    let to_stdout = csv.as_deref().is_some_and(is_stdout);
    if json.json && to_stdout {
        return Err("--json and --csv - would both write to standard output: give --csv a file".into());
    }
    let (ring, st) = model.solve()?;
    let speed = ring.params().Omega * ring.params().R;
    let matrices = ring.linearise(&st);
    let check = Stability::of(&matrices);
    let warnings = stability::static_warnings(std::slice::from_ref(&check), "");
    // Before the run: an unstable state can make it fail (a growing vibration).
    stability::print(&warnings);
    let sys = if let Some(path) = &footprint_road {
        let p = *ring.params();
        let crg_file = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("crg"));
        let table = if crg_file { crg::read(path, p.b, 0.0) } else { TabulatedRoad::read(path) };
        let shape = RoadShape::Tabulated(table.map_err(|e| e.to_string())?);
        let (from, to) = ringtire_vehicle::road::spec::RoadParams {
            length: speed * run.duration + 2.0 * p.R + 1.0,
            ..ringtire_vehicle::road::spec::RoadParams::default()
        }
        .range(&shape, p.R);
        let curve =
            shape.curve(from, to, ringtire_vehicle::road::spec::ROAD_STEP.default).map_err(|e| e.to_string())?;
        let on_road = OnRoad { footprint: footprint.footprint()?, road: Arc::new(curve), s: 0.0 };
        let st = ring
            .stationary_on_road(&on_road, Control::Load(p.F), &NewtonOptions::default())
            .map_err(|e| e.to_string())?;
        let fp = FootprintRing::new(st, damping.rayleigh(), None).map_err(|e| e.to_string())?;
        Arc::new(RingQuarterCar::on_footprint(Arc::new(fp), car.params()).map_err(|e| e.to_string())?)
    } else {
        let linear = LinearRing::new(matrices, damping.rayleigh())
            .and_then(|l| l.with_contact(contact.contact()))
            .map_err(|e| e.to_string())?;
        Arc::new(RingQuarterCar::new(Arc::new(linear), car.params()).map_err(|e| e.to_string())?)
    };
    let res = sys.run_on_road(&profile, speed, run.duration, run.dt, Method::default()).map_err(|e| e.to_string())?;
    if let Some(path) = &csv {
        write_time_csv(
            path,
            "time,roadZ,hubFz,hubZ,bodyZ,bodyAcc,contactForce",
            res.time
                .iter()
                .zip(&res.road_z)
                .zip(&res.outputs)
                .map(|((t, z), o)| vec![*t, *z, o.hub_fz, o.hub_z, o.body_z, o.body_acc, o.contact_force]),
        )?;
    }
    let modes = if footprint_road.is_some() { Vec::new() } else { sys.eigenvalues(2).map_err(|e| e.to_string())? };
    let load = ring.params().F;
    let peak = |f: &dyn Fn(&CoupledOutputs) -> f64| res.outputs.iter().map(f).fold(0.0f64, |m, x| m.max(x.abs()));
    let summary = CoupledOut {
        road_speed_m_per_s: speed,
        peak_dynamic_hub_fz_n: peak(&|o| o.hub_fz - load),
        peak_body_acc_m_per_s2: peak(&|o| o.body_acc),
        peak_hub_z_m: peak(&|o| o.hub_z),
        min_contact_force_n: res.outputs.iter().map(|o| o.contact_force).fold(f64::INFINITY, f64::min),
        airborne_time_s: res.outputs.iter().filter(|o| o.contact_force == 0.0).count() as f64 * run.dt,
        modes: modes
            .iter()
            .map(|l| CoupledMode {
                frequency_hz: l.norm() / (2.0 * std::f64::consts::PI),
                damped_frequency_hz: l.im / (2.0 * std::f64::consts::PI),
                damping_ratio: -l.re / l.norm(),
            })
            .collect(),
        statically_stable: check.is_stable(),
        contact_stiffness: check.stiffness(),
        warnings,
    };
    if json.json {
        print_json(&summary)?;
    } else if !to_stdout {
        out!("road speed             {:.3} m/s", summary.road_speed_m_per_s);
        out!("peak dynamic hub force {:.3} N", summary.peak_dynamic_hub_fz_n);
        out!("peak body acceleration {:.4} m/s2", summary.peak_body_acc_m_per_s2);
        out!("peak wheel travel      {:.4e} m", summary.peak_hub_z_m);
        out!("min contact force      {:.3} N, airborne {:.4} s", summary.min_contact_force_n, summary.airborne_time_s);
        for (m, name) in summary.modes.iter().zip(["body", "wheel hop"]) {
            out!(
                "{name:<9} mode {:.4} Hz (damped {:.4} Hz), damping ratio {:.4}",
                m.frequency_hz,
                m.damped_frequency_hz,
                m.damping_ratio
            );
        }
        if let Some(path) = &csv {
            out!("wrote {}", path.display());
        }
    }
    Ok(())
}
