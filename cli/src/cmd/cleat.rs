//! `ringtire cleat`: the fixed-axle cleat test (SAE J2730 style) by time integration, or the
//! quasi-static enveloping test (SAE J2705 style) as a sequence of stationary states.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use super::footprint::{write_picture, write_text};
use crate::args::{CleatArgs, FootprintArgs, ModelArgs, RayleighArgs};
use crate::output::{JsonArg, human, is_stdout, out, print_json};
use ringtire::contact::{Control, Footprint, OnRoad, RoadCurve, RoadState};
use ringtire::dynamics::{FootprintRing, Integrator, Method, Rayleigh, RingInputs};
use ringtire::{NewtonOptions, Ring, RingParams, Scheme, spec};
use ringtire_plot::{CleatCurve, CleatFigure};
use ringtire_vehicle::{Cleat, RoadShape};

/// The rotation speed of the quasi-static (enveloping) test, rad/s.
pub const QUASI_STATIC_OMEGA: f64 = 0.01;

/// The road's sampling step for the cleat's rounded corners (each has at least 32 chords), m.
const ROAD_STEP: f64 = 1e-4;

/// Fixed-axle cleat test: the forces on the wheel centre as the tyre rolls over a cleat (SAE
/// J2730 style), or the quasi-static enveloping test (--quasi-static, SAE J2705 style).
///
/// For each speed of --speeds (km/h; the ring's Omega = v / R, --Omega is not used) the ring
/// stands on a flat road under --load, the axle is then held at that loaded radius and the road
/// moves under it at v: the cleat's front face is --cleat-start ahead of the wheel centre
/// (default 0.3 m, ahead of the contact patch), and the run goes on until the cleat's rear face
/// is half a contact length behind the wheel centre, then --duration-after more. Prints, per
/// speed, the peak vertical force and its increment over the load and the range of the
/// longitudinal force; --json: the same as JSON. --csv writes the time histories (time,
/// speed, road position, hub forces, base-node displacement, contact forces; units in the
/// header); --out draws the forces against the road position. --quasi-static: stationary states
/// (Omega = 0.01 rad/s) at road positions every --position-step across the cleat, the wheel
/// centre at the flat road's loaded radius above the road's level.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub footprint: FootprintArgs,
    #[command(flatten)]
    pub damping: RayleighArgs,
    #[command(flatten)]
    pub cleat: CleatArgs,
    /// Road speeds, km/h, comma-separated (each a run; the ring's Omega = v / R).
    #[arg(
        long,
        value_name = "km/h,...",
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "20,40,60"
    )]
    pub speeds: Vec<f64>,
    /// Time simulated after the cleat's rear face is half a contact length behind the wheel
    /// centre (the free vibration), s.
    #[arg(
        long,
        value_name = "s",
        default_value_t = 0.15,
        allow_negative_numbers = true,
        conflicts_with = "quasi_static"
    )]
    pub duration_after: f64,
    /// Time step, s.
    #[arg(long, value_name = "s", visible_alias = "time-step", default_value = "1e-4", allow_negative_numbers = true)]
    pub dt: f64,
    /// The enveloping test instead of the time integration: stationary states over the cleat
    /// (Omega = 0.01 rad/s), the axle at the flat road's loaded radius.
    #[arg(long, conflicts_with_all = ["speeds", "duration_after", "dt"])]
    pub quasi_static: bool,
    /// Spacing of the road positions of --quasi-static, m (symmetric about the cleat's centre).
    #[arg(long, value_name = "m", default_value = "2e-3", requires = "quasi_static", allow_negative_numbers = true)]
    pub position_step: f64,
    /// Write the histories (or the quasi-static table) to this CSV file (its directory created
    /// if missing); "-": to standard output, instead of the summary.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Draw the forces against the road position: FILE.png or FILE.svg writes that picture; any
    /// other path is a directory (created if missing) for cleat.png, cleat.svg and cleat.csv.
    #[arg(long, value_name = "FILE|DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar (it is also hidden when standard error is not a terminal).
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub json: JsonArg,
}

/// One recorded step.
struct Row {
    t: f64,
    fx: f64,
    fz: f64,
    base_u: f64,
    base_w: f64,
    contact: [f64; 2],
    active: usize,
    penetration: f64,
}

/// The stationary state on the flat road ahead of the cleat, for one speed.
#[derive(Serialize, Clone, Copy)]
struct Static {
    loaded_radius_m: f64,
    free_radius_m: f64,
    deflection_m: f64,
    contact_length_m: f64,
    vertical_stiffness_n_per_m: f64,
    hub_fz_n: f64,
}

impl Static {
    fn of(st: &RoadState) -> Self {
        Static {
            loaded_radius_m: st.loaded_radius(),
            free_radius_m: st.free_radius,
            deflection_m: st.deflection(),
            contact_length_m: st.contact_length(),
            vertical_stiffness_n_per_m: st.vertical_stiffness,
            hub_fz_n: st.hub_force[1],
        }
    }
}

#[derive(Serialize)]
struct RunOut {
    speed_kmh: f64,
    speed_m_per_s: f64,
    omega_rad_s: f64,
    #[serde(rename = "static")]
    stationary: Static,
    duration_s: f64,
    steps: usize,
    peak_fz_n: f64,
    /// Peak vertical force less the static hub force, N.
    peak_fz_increment_n: f64,
    /// Road position of the wheel centre past the cleat's centre at the peak, m.
    peak_fz_x_m: f64,
    min_fz_n: f64,
    fx_min_n: f64,
    fx_max_n: f64,
    fx_range_n: f64,
    max_penetration_m: f64,
}

#[derive(Serialize)]
struct CleatOut {
    cleat_height_m: f64,
    cleat_length_m: f64,
    edge_radius_m: f64,
    cleat_start_m: f64,
    cleat_centre_m: f64,
    load_n: f64,
    dt_s: f64,
    runs: Vec<RunOut>,
    files: Vec<String>,
}

#[derive(Serialize)]
struct QsPoint {
    s_m: f64,
    /// s less the cleat's centre, m.
    x_m: f64,
    hub_fx_n: f64,
    hub_fz_n: f64,
    contact_fx_n: f64,
    contact_fz_n: f64,
    base_u_m: f64,
    base_w_m: f64,
    contact_length_m: f64,
    active_points: usize,
    newton_iterations: usize,
}

#[derive(Serialize)]
struct QuasiStaticOut {
    cleat_height_m: f64,
    cleat_length_m: f64,
    edge_radius_m: f64,
    cleat_centre_m: f64,
    load_n: f64,
    omega_rad_s: f64,
    /// The flat road's state under the load: its loaded radius holds the axle.
    #[serde(rename = "static")]
    stationary: Static,
    position_step_m: f64,
    peak_fz_n: f64,
    peak_fz_increment_n: f64,
    peak_fz_x_m: f64,
    fx_min_n: f64,
    fx_max_n: f64,
    fx_range_n: f64,
    points: Vec<QsPoint>,
    files: Vec<String>,
}

/// What the runs share.
struct Setup {
    params: RingParams,
    scheme: Scheme,
    newton: NewtonOptions,
    footprint: Footprint,
    cleat: Cleat,
    road: Arc<RoadCurve>,
}

impl Setup {
    /// The ring at `omega` on the road with the cleat, the wheel centre at `s`, under `control`.
    fn state(&self, omega: f64, s: f64, control: Control, road: &Arc<RoadCurve>) -> Result<RoadState, String> {
        let ring = Ring::new(RingParams { Omega: omega, ..self.params }, self.scheme).map_err(|e| e.to_string())?;
        let on_road = OnRoad { footprint: self.footprint, road: road.clone(), s };
        ring.stationary_on_road(&on_road, control, &self.newton).map_err(|e| e.to_string())
    }
}

/// A progress bar over `total` items on standard error, or a hidden one.
fn progress(quiet: bool, total: usize, what: &str) -> ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let style = ProgressStyle::with_template(&format!(
        "{{msg}} [{{bar:40}}] {{pos}}/{{len}} {what}, {{elapsed}} (eta {{eta}})"
    ))
    .map(|s| s.progress_chars("=> "))
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    ProgressBar::new(total as u64).with_style(style)
}

/// `f` of each item of `items` on the available cores (at most one thread per item), in order.
fn parallel<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> Result<R, String> + Sync) -> Result<Vec<R>, String> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(items.len()).max(1);
    let next = AtomicUsize::new(0);
    let mut results: Vec<Option<Result<R, String>>> = (0..items.len()).map(|_| None).collect();
    let chunks: Vec<Vec<(usize, Result<R, String>)>> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= items.len() {
                            break;
                        }
                        let r = f(&items[k]);
                        let failed = r.is_err();
                        done.push((k, r));
                        if failed {
                            // The others stop at their next item.
                            next.store(items.len(), Ordering::Relaxed);
                            break;
                        }
                    }
                    done
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().unwrap_or_default()).collect()
    });
    for (k, r) in chunks.into_iter().flatten() {
        results[k] = Some(r);
    }
    // The first error in the items' order, else every result.
    let mut out = Vec::with_capacity(items.len());
    for r in results {
        match r {
            Some(Ok(v)) => out.push(v),
            Some(Err(e)) => return Err(e),
            None => {}
        }
    }
    if out.len() == items.len() { Ok(out) } else { Err("a run stopped without a result".into()) }
}

pub fn run(args: Args) -> Result<(), String> {
    let Args {
        model,
        footprint,
        damping,
        cleat,
        speeds,
        duration_after,
        dt,
        quasi_static,
        position_step,
        csv,
        out: picture,
        quiet,
        json,
    } = args;
    if model.linear {
        return Err("--linear: the stationary state on the road is always geometrically nonlinear".into());
    }
    let to_stdout = csv.as_deref().is_some_and(is_stdout);
    if json.json && to_stdout {
        return Err("--json and --csv - would both write to standard output: give --csv a file".into());
    }
    let params = model.checked_params()?;
    let fp = footprint.footprint()?;
    let cleat = cleat.cleat(0.3, params.R)?;
    if !quasi_static && cleat.start <= 0.0 {
        return Err(format!(
            "--cleat-start = {} m is outside the allowed range (0, 1e6] m: the wheel centre starts at s = 0 and rolls \
             towards +s, the cleat must be ahead of it",
            cleat.start
        ));
    }
    // Level beyond its ends: the cleat and a margin are all the road needs.
    let road = RoadShape::Cleat(cleat)
        .curve(cleat.start.min(0.0) - 2.0 * params.R, cleat.start + cleat.length + 2.0 * params.R, ROAD_STEP)
        .map_err(|e| e.to_string())?;
    let setup =
        Setup { params, scheme: model.scheme, newton: model.newton(), footprint: fp, cleat, road: Arc::new(road) };
    if quasi_static {
        return run_quasi_static(&setup, position_step, csv.as_ref(), picture.as_ref(), quiet, json.json);
    }
    let rayleigh = damping.rayleigh();
    rayleigh.validate().map_err(|e| e.to_string())?;
    if speeds.is_empty() || speeds.len() > 100 {
        return Err(format!("--speeds: {} speeds given; 1 to 100 expected", speeds.len()));
    }
    for &v in &speeds {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!(
                "--speeds: {v} km/h is outside the allowed range (0, inf) km/h (the road must reach the cleat)"
            ));
        }
        spec::OMEGA
            .check(v / 3.6 / params.R)
            .map_err(|e| format!("--speeds: {v} km/h gives Omega = v / R = {} rad/s: {e}", v / 3.6 / params.R))?;
    }
    if !(duration_after.is_finite() && (0.0..=100.0).contains(&duration_after)) {
        return Err(format!("--duration-after = {duration_after} s is outside the allowed range [0, 100] s"));
    }
    if !(dt.is_finite() && dt > 0.0 && dt <= 1e-2) {
        return Err(format!("--dt = {dt} s is outside the allowed range (0, 0.01] s"));
    }
    // The stationary states first (fast): every error before the long runs.
    let states: Vec<RoadState> = parallel(&speeds, |&v| {
        let st = setup
            .state(v / 3.6 / params.R, 0.0, Control::Load(params.F), &setup.road)
            .map_err(|e| format!("at {v} km/h: {e}"))?;
        if let Some(f) = st.contacts.iter().find(|f| f.position[0] >= cleat.start - 1e-12) {
            return Err(format!(
                "--cleat-start = {} m is outside the allowed range: the cleat touches the standing tyre (at x = {} m); \
                 it must start ahead of the contact patch (front end at {:.4} m)",
                cleat.start,
                human(f.position[0], 6),
                st.pressure().last().map_or(0.0, |q| q.0)
            ));
        }
        Ok(st)
    })?;
    let plans: Vec<(f64, RoadState, usize)> = speeds
        .iter()
        .zip(states)
        .map(|(&v, st)| {
            let travel = cleat.start + cleat.length + 0.5 * st.contact_length();
            let duration = travel / (v / 3.6) + duration_after;
            let steps = (duration / dt).ceil();
            if steps > 1e8 {
                return Err(format!(
                    "at {v} km/h: {steps:e} steps of {dt} s (at most 1e8): a longer --dt or a higher speed"
                ));
            }
            Ok((v, st, steps as usize))
        })
        .collect::<Result<_, String>>()?;
    let total: usize = plans.iter().map(|p| p.2).sum();
    let bar = progress(quiet, total, "steps");
    bar.set_message("cleat");
    let runs = parallel(&plans, |(v, st, steps)| {
        integrate(st.clone(), rayleigh, v / 3.6, dt, *steps, &bar).map_err(|e| format!("at {v} km/h: {e}"))
    });
    bar.finish_and_clear();
    let runs = runs?;
    let load = params.F;
    let centre = cleat.centre();
    if let Some(path) = &csv {
        let mut text = String::from(
            "time_s,speed_kmh,s_m,x_m,hubFx_N,hubFz_N,dFz_N,baseU_m,baseW_m,contactFx_N,contactFz_N,activePoints,maxPenetration_m\n",
        );
        for ((v, st, _), rows) in plans.iter().zip(&runs) {
            let fz0 = st.hub_force[1];
            for r in rows {
                let s = v / 3.6 * r.t;
                text.push_str(&format!(
                    "{},{v},{s:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{:e}\n",
                    time(r.t),
                    s - centre,
                    r.fx,
                    r.fz,
                    r.fz - fz0,
                    r.base_u,
                    r.base_w,
                    r.contact[0],
                    r.contact[1],
                    r.active,
                    r.penetration
                ));
            }
        }
        write_text(path, &text)?;
    }
    let summaries: Vec<RunOut> = plans
        .iter()
        .zip(&runs)
        .map(|((v, st, steps), rows)| {
            let speed = v / 3.6;
            let peak = rows.iter().max_by(|a, b| a.fz.total_cmp(&b.fz)).expect("at least one step");
            let fx_min = rows.iter().map(|r| r.fx).fold(f64::INFINITY, f64::min);
            let fx_max = rows.iter().map(|r| r.fx).fold(f64::NEG_INFINITY, f64::max);
            RunOut {
                speed_kmh: *v,
                speed_m_per_s: speed,
                omega_rad_s: speed / params.R,
                stationary: Static::of(st),
                duration_s: *steps as f64 * dt,
                steps: *steps,
                peak_fz_n: peak.fz,
                peak_fz_increment_n: peak.fz - st.hub_force[1],
                peak_fz_x_m: speed * peak.t - centre,
                min_fz_n: rows.iter().map(|r| r.fz).fold(f64::INFINITY, f64::min),
                fx_min_n: fx_min,
                fx_max_n: fx_max,
                fx_range_n: fx_max - fx_min,
                max_penetration_m: rows.iter().map(|r| r.penetration).fold(0.0, f64::max),
            }
        })
        .collect();
    let mut files = Vec::new();
    if let Some(dest) = &picture {
        let curves = plans
            .iter()
            .zip(&runs)
            .map(|((v, _, _), rows)| CleatCurve {
                label: format!("{} km/h", human(*v, 6)),
                quasi_static: false,
                x: rows.iter().map(|r| v / 3.6 * r.t - centre).collect(),
                t: rows.iter().map(|r| r.t).collect(),
                fx: rows.iter().map(|r| r.fx).collect(),
                fz: rows.iter().map(|r| r.fz).collect(),
                base_u: rows.iter().map(|r| r.base_u).collect(),
            })
            .collect();
        let fig = CleatFigure {
            params,
            description: format!(
                "{}; load {} N, axle at the loaded radius; dt = {} s",
                RoadShape::Cleat(cleat),
                human(load, 12),
                human(dt, 12)
            ),
            load,
            x_range: plans.iter().map(|(_, st, _)| reach(st, &cleat)).reduce(f64::max).map(|r| (-r - 0.02, r + 0.15)),
            curves,
        };
        files = write_picture(&fig, dest, "cleat")?;
    }
    let summary = CleatOut {
        cleat_height_m: cleat.height,
        cleat_length_m: cleat.length,
        edge_radius_m: cleat.edge_radius,
        cleat_start_m: cleat.start,
        cleat_centre_m: centre,
        load_n: load,
        dt_s: dt,
        runs: summaries,
        files,
    };
    if json.json {
        return print_json(&summary);
    }
    if to_stdout {
        return Ok(());
    }
    out!("cleat test, fixed axle: {}; load {} N; dt {} s", RoadShape::Cleat(cleat), human(load, 12), human(dt, 12));
    out!(
        "{:>8} {:>9} {:>10} {:>9} {:>8} {:>10} {:>10} {:>9} {:>10} {:>10} {:>10}",
        "km/h",
        "Omega",
        "loaded r",
        "patch",
        "time",
        "Fz peak",
        "dFz peak",
        "at x",
        "Fx min",
        "Fx max",
        "Fx range"
    );
    out!(
        "{:>8} {:>9} {:>10} {:>9} {:>8} {:>10} {:>10} {:>9} {:>10} {:>10} {:>10}",
        "",
        "rad/s",
        "mm",
        "mm",
        "s",
        "N",
        "N",
        "mm",
        "N",
        "N",
        "N"
    );
    for r in &summary.runs {
        out!(
            "{:>8} {:>9.3} {:>10.3} {:>9.2} {:>8.4} {:>10.1} {:>10.1} {:>9.1} {:>10.1} {:>10.1} {:>10.1}",
            human(r.speed_kmh, 6),
            r.omega_rad_s,
            r.stationary.loaded_radius_m * 1e3,
            r.stationary.contact_length_m * 1e3,
            r.duration_s,
            r.peak_fz_n,
            r.peak_fz_increment_n,
            r.peak_fz_x_m * 1e3,
            r.fx_min_n,
            r.fx_max_n,
            r.fx_range_n
        );
    }
    if let Some(path) = &csv {
        out!("wrote {}", path.display());
    }
    for f in &summary.files {
        out!("wrote {f}");
    }
    Ok(())
}

/// The fixed-axle run from the stationary state `st` at road speed `speed` (m/s).
fn integrate(
    st: RoadState,
    rayleigh: Rayleigh,
    speed: f64,
    dt: f64,
    steps: usize,
    bar: &ProgressBar,
) -> Result<Vec<Row>, String> {
    let sys = Arc::new(FootprintRing::new(st, rayleigh, Some(speed)).map_err(|e| e.to_string())?);
    let mut it = Integrator::new(sys, Method::default(), dt, RingInputs::default(), 0.0).map_err(|e| e.to_string())?;
    let record = |it: &Integrator<FootprintRing>, t: f64| {
        let o = it.outputs();
        Row {
            t,
            fx: o.ring.hub_fx,
            fz: o.ring.hub_fz,
            base_u: o.ring.base_u,
            base_w: o.ring.base_w,
            contact: o.contact_force,
            active: o.active_points,
            penetration: o.max_penetration,
        }
    };
    let mut rows = Vec::with_capacity(steps + 1);
    rows.push(record(&it, 0.0));
    let mut pending = 0u64;
    for k in 1..=steps {
        it.advance(dt, &RingInputs::default()).map_err(|e| e.to_string())?;
        rows.push(record(&it, k as f64 * dt));
        pending += 1;
        if pending == 100 {
            bar.inc(pending);
            pending = 0;
        }
    }
    bar.inc(pending);
    Ok(rows)
}

/// The enveloping test: stationary states at road positions across the cleat.
fn run_quasi_static(
    setup: &Setup,
    step: f64,
    csv: Option<&PathBuf>,
    picture: Option<&PathBuf>,
    quiet: bool,
    json: bool,
) -> Result<(), String> {
    let (params, cleat) = (setup.params, setup.cleat);
    let flat = Arc::new(RoadCurve::flat());
    let st0 = setup.state(QUASI_STATIC_OMEGA, 0.0, Control::Load(params.F), &flat)?;
    let rl = st0.loaded_radius();
    let reference = Static::of(&st0);
    let reach = reach(&st0, &cleat);
    if !(step.is_finite() && step > 0.0 && step <= reach) {
        return Err(format!(
            "--position-step = {step} m is outside the allowed range (0, {}] m (the half width of the positions)",
            human(reach, 6)
        ));
    }
    let half = (reach / step).ceil() as i64;
    if half > 100_000 {
        return Err(format!("--position-step = {step} m gives {} positions (at most 200001)", 2 * half + 1));
    }
    let ks: Vec<i64> = (-half..=half).collect();
    let centre = cleat.centre();
    let bar = progress(quiet, ks.len(), "positions");
    bar.set_message("enveloping");
    let states = parallel(&ks, |&k| {
        let x = k as f64 * step;
        let s = centre + x;
        // The axle at the flat road's loaded radius above the road's level (z = 0).
        let st = setup.state(QUASI_STATIC_OMEGA, s, Control::AxleHeight(rl), &setup.road);
        bar.inc(1);
        st.map(|st| (x, s, st)).map_err(|e| format!("at s = {} m: {e}", human(s, 9)))
    });
    bar.finish_and_clear();
    let states = states?;
    let points: Vec<QsPoint> = states
        .iter()
        .map(|(x, s, st)| QsPoint {
            s_m: *s,
            x_m: *x,
            hub_fx_n: st.hub_force[0],
            hub_fz_n: st.hub_force[1],
            contact_fx_n: st.contact_force[0],
            contact_fz_n: st.contact_force[1],
            base_u_m: st.q[0],
            base_w_m: st.q[1],
            contact_length_m: st.contact_length(),
            active_points: st.contacts.len(),
            newton_iterations: st.iterations,
        })
        .collect();
    if let Some(path) = csv {
        let mut text = String::from(
            "s_m,x_m,hubFx_N,hubFz_N,dFz_N,contactFx_N,contactFz_N,baseU_m,baseW_m,contactLength_m,activePoints,newtonIterations\n",
        );
        for p in &points {
            text.push_str(&format!(
                "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{}\n",
                p.s_m,
                p.x_m,
                p.hub_fx_n,
                p.hub_fz_n,
                p.hub_fz_n - reference.hub_fz_n,
                p.contact_fx_n,
                p.contact_fz_n,
                p.base_u_m,
                p.base_w_m,
                p.contact_length_m,
                p.active_points,
                p.newton_iterations
            ));
        }
        write_text(path, &text)?;
    }
    let peak = points.iter().max_by(|a, b| a.hub_fz_n.total_cmp(&b.hub_fz_n)).expect("at least one position");
    let fx_min = points.iter().map(|p| p.hub_fx_n).fold(f64::INFINITY, f64::min);
    let fx_max = points.iter().map(|p| p.hub_fx_n).fold(f64::NEG_INFINITY, f64::max);
    let (peak_fz, peak_x) = (peak.hub_fz_n, peak.x_m);
    let mut files = Vec::new();
    if let Some(dest) = picture {
        let fig = CleatFigure {
            params: RingParams { Omega: QUASI_STATIC_OMEGA, ..params },
            description: format!(
                "{}; quasi-static (Ω = {} rad/s), axle at the flat road's loaded radius {:.3} mm",
                RoadShape::Cleat(cleat),
                QUASI_STATIC_OMEGA,
                rl * 1e3
            ),
            load: reference.hub_fz_n,
            x_range: None,
            curves: vec![CleatCurve {
                label: "quasi-static".into(),
                quasi_static: true,
                x: points.iter().map(|p| p.x_m).collect(),
                t: Vec::new(),
                fx: points.iter().map(|p| p.hub_fx_n).collect(),
                fz: points.iter().map(|p| p.hub_fz_n).collect(),
                base_u: points.iter().map(|p| p.base_u_m).collect(),
            }],
        };
        files = write_picture(&fig, dest, "cleat")?;
    }
    let summary = QuasiStaticOut {
        cleat_height_m: cleat.height,
        cleat_length_m: cleat.length,
        edge_radius_m: cleat.edge_radius,
        cleat_centre_m: centre,
        load_n: params.F,
        omega_rad_s: QUASI_STATIC_OMEGA,
        stationary: reference,
        position_step_m: step,
        peak_fz_n: peak_fz,
        peak_fz_increment_n: peak_fz - reference.hub_fz_n,
        peak_fz_x_m: peak_x,
        fx_min_n: fx_min,
        fx_max_n: fx_max,
        fx_range_n: fx_max - fx_min,
        points,
        files,
    };
    if json {
        return print_json(&summary);
    }
    if csv.is_some_and(|p| is_stdout(p)) {
        return Ok(());
    }
    out!(
        "enveloping test (quasi-static, Omega = {} rad/s): {}; axle at {:.4} mm (flat road, load {} N)",
        QUASI_STATIC_OMEGA,
        RoadShape::Cleat(cleat),
        rl * 1e3,
        human(params.F, 12)
    );
    out!(
        "{} positions every {} mm over +-{:.1} mm of the cleat's centre",
        summary.points.len(),
        human(step * 1e3, 6),
        half as f64 * step * 1e3
    );
    out!(
        "Fz peak {:.1} N (+{:.1} N over the flat road) at x = {:.1} mm; Fx {:.1} to {:.1} N (range {:.1} N)",
        summary.peak_fz_n,
        summary.peak_fz_increment_n,
        summary.peak_fz_x_m * 1e3,
        summary.fx_min_n,
        summary.fx_max_n,
        summary.fx_range_n
    );
    if let Some(path) = csv {
        out!("wrote {}", path.display());
    }
    for f in &summary.files {
        out!("wrote {f}");
    }
    Ok(())
}

/// How far from the cleat's centre the wheel centre is when the cleat first touches the tread,
/// m, with a margin: where the free ring's height above the road is the cleat's, about
/// sqrt(a^2 + 2 R_free h) from the wheel centre (a the half contact length of `st`, on the flat
/// road), 15 % and 5 mm more, plus half the cleat.
fn reach(st: &RoadState, cleat: &Cleat) -> f64 {
    let a = 0.5 * st.contact_length();
    1.15 * (a * a + 2.0 * st.free_radius * cleat.height).sqrt() + 0.5 * cleat.length + 0.005
}

/// A time at 12 significant digits, as the other tables write it.
fn time(t: f64) -> String {
    let r: f64 = format!("{t:.11e}").parse().unwrap_or(t);
    format!("{r:e}")
}
