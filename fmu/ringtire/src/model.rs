//! RingTire as an FMI 2.0 Co-Simulation model: parameters from the store, the stationary state
//! and matrices at initialisation, the integrator in `do_step`.

use std::sync::Arc;

use fmi2_cs::codec::{restore_running, save_running};
use fmi2_cs::{Context, Model, ModelDescription, ModelError, Status, Store};
use ringtire::contact::{Control, Footprint, OnRoad, RoadCurve};
use ringtire::dynamics::{
    Contact, Extrapolation, FootprintRing, InputPath, InputSamples, Integrator, LinearRing, Method, Rayleigh,
    RingInputs, RingOutputs, Signals,
};
use ringtire::{NewtonOptions, NewtonRecord, Ring, RingParams, Scheme};
use ringtire_road::spec::RoadParams;

use crate::road;
use crate::variables::{DESCRIPTION, boolean as b, integer as i, real as r};

/// The linearised system the integrator advances: the ring with a point contact (contact = 1,
/// 2) or with the footprint on the road (contact = 3).
enum System {
    Point(Arc<LinearRing>),
    Footprint(Arc<FootprintRing>),
}

/// The integrator of either system.
#[derive(Clone)]
enum Running {
    Point(Integrator<LinearRing>),
    Footprint(Integrator<FootprintRing>),
}

/// `$e` with `$it` bound to the integrator, whichever system it advances.
macro_rules! each {
    ($running:expr, $it:ident => $e:expr) => {
        match $running {
            Running::Point($it) => $e,
            Running::Footprint($it) => $e,
        }
    };
}

impl Running {
    /// The ring's outputs and the wheel-centre outputs.
    fn outputs(&self, p: &Prepared) -> Outputs {
        match self {
            Running::Point(it) => {
                let o = it.outputs_lean();
                let st = it.state();
                // The base node's ring fibre is R + u below the stationary wheel centre.
                let loaded_radius = st.inputs.hub_z + p.free_radius + o.base_u;
                Outputs {
                    ring: o,
                    loaded_radius,
                    deflection: p.free_radius - loaded_radius,
                    contact_length: 0.0,
                    distance: p.road_speed * (st.time - p.start_time),
                }
            }
            Running::Footprint(it) => {
                let o = it.outputs_lean();
                let (st, sys) = (it.state(), it.system());
                let loaded_radius = sys.loaded_radius(st.time, &st.inputs);
                Outputs {
                    ring: o.ring,
                    loaded_radius,
                    deflection: p.free_radius - loaded_radius,
                    contact_length: sys.contact_length(st.time, &st.u),
                    distance: p.road_speed * (st.time - p.start_time),
                }
            }
        }
    }
}

/// What the FMU outputs.
struct Outputs {
    ring: RingOutputs,
    loaded_radius: f64,
    deflection: f64,
    contact_length: f64,
    distance: f64,
}

/// Everything derived from the parameters: the stationary state, the linearised system and
/// the calculated parameters. Immutable and shared between snapshots.
struct Prepared {
    sys: System,
    method: Method,
    max_step: f64,
    newton_iterations: usize,
    newton_residual: f64,
    /// Longitudinal and vertical static stiffness (N/m): at the base node (contact = 1, 2); the
    /// base node's longitudinal and the footprint's vertical (contact = 3).
    contact_stiffness: [f64; 2],
    /// The stationary base-node displacements (m) and vertical hub force (N).
    static_base: [f64; 2],
    static_hub_fz: f64,
    /// The free radius the deflection is measured from: R, or R + e/2 (the tread's outer
    /// surface) with the footprint, m.
    free_radius: f64,
    /// The road's speed under the wheel centre, m/s, and the time it is at s = 0, s.
    road_speed: f64,
    start_time: f64,
    /// road = 8: where the master's road heights are wanted and how far the road reaches.
    fed: Option<FedSetup>,
    /// road = 7: the road file as sampled at initialisation, carried in the FMU state (a
    /// restored state runs on the road it was saved on, without reading the file again).
    file_road: Option<Arc<RoadCurve>>,
}

/// The road fed by the master (road = 8): the geometry of the look-ahead.
#[derive(Clone, Copy, Debug)]
struct FedSetup {
    /// x of the query point ahead of the wheel centre, m.
    query_x: f64,
    /// The x range the road can touch the ring over (the candidate zone), m.
    reach: (f64, f64),
    /// The longest communication step that keeps the footprint on road already fed, s.
    max_step: f64,
}

/// How far ahead of the contact zone the master's road heights are wanted: at least 5 cm, and
/// the road travelled in this many seconds (the longest communication step of road = 8).
const FED_MAX_STEP: f64 = 0.01;
const FED_AHEAD: f64 = 0.05;
/// The road a step reads beyond its contact zone's ends, m: the contact's nearest-point search
/// (at most 4 tread layers plus the deflection, about 25 mm) and the ring's vibration, with room.
/// The query point lies this much farther ahead, so that the road built from the samples serves
/// about FED_AHEAD / (v h) steps before it is built again.
const FED_SEARCH: f64 = 0.05;
/// Most samples of the fed road kept (from behind the contact zone to the query point).
/// 16384: the road the buffer spans (FED_SEARCH behind the contact zone, 0.29 m long for the
/// default tyre, to the query point: 0.56 m at 60 km/h) every 34 um, a communication step of
/// 2 us at 60 km/h.
const MAX_FED_SAMPLES: usize = 16_384;

/// The road fed by the master, remembered as it passes under the footprint: (s, z) samples in
/// m, s increasing, from behind the contact zone to the last query point.
#[derive(Clone, Debug, Default)]
struct FedRoad {
    samples: std::collections::VecDeque<(f64, f64)>,
    /// The curve through the samples as last built, and the s up to which it is final (the
    /// third sample from the end: the last interval stays straight until the next sample, the
    /// one before bends with the last sample's height, which a repeated s may replace). Not
    /// part of the FMU state: a curve built again from the same samples is the same up to there.
    built: Option<(Arc<RoadCurve>, f64)>,
}

impl FedRoad {
    /// The road at the start: level at the stationary height up to the contact zone's front.
    fn level(setup: &FedSetup) -> Self {
        let (rear, front) = setup.reach;
        Self { samples: [(rear - 1.0, 0.0), (front, 0.0)].into_iter().collect(), built: None }
    }

    /// Records the height `z` at `s` (a repeated s replaces its height) and forgets the samples
    /// behind `keep_from` but the last one behind it; a sample the buffer cannot hold is refused
    /// before anything changes.
    fn record(&mut self, s: f64, z: f64, keep_from: f64) -> Result<(), ModelError> {
        let last = self.samples.back().map_or(f64::NEG_INFINITY, |l| l.0);
        if last > s {
            return Err(ModelError::error(format!(
                "road = 8: the road position of the query point went back from {last} m to {s} m"
            )));
        }
        let behind = self.samples.iter().skip(1).take_while(|x| x.0 < keep_from).count();
        let kept = self.samples.len() - behind.min(self.samples.len().saturating_sub(2));
        if last < s && kept + 1 > MAX_FED_SAMPLES {
            return Err(ModelError::error(format!(
                "road = 8: look-ahead buffer overflow: {} road samples between s = {} m and {s} m, at most \
                 {MAX_FED_SAMPLES} (a communication step this short at this road speed feeds the road more densely \
                 than the buffer holds: a longer step)",
                kept + 1,
                self.samples[self.samples.len() - kept].0
            )));
        }
        match self.samples.back_mut() {
            Some(l) if l.0 == s => l.1 = z,
            _ => self.samples.push_back((s, z)),
        }
        while self.samples.len() > 2 && self.samples[1].0 < keep_from {
            self.samples.pop_front();
        }
        Ok(())
    }

    /// The road through the samples, final up to `needed` (m of s): the curve last built if it
    /// is, else built again.
    fn curve_to(&mut self, needed: f64) -> Result<Arc<RoadCurve>, ModelError> {
        match &self.built {
            Some((c, end)) if *end >= needed => Ok(c.clone()),
            _ => {
                let c = Arc::new(self.curve()?);
                let n = self.samples.len();
                let end = if n >= 3 { self.samples[n - 3].0 } else { f64::NEG_INFINITY };
                self.built = Some((c.clone(), end));
                Ok(c)
            }
        }
    }

    /// The curve last built, or one built now (not kept).
    fn current(&self) -> Result<Arc<RoadCurve>, ModelError> {
        match &self.built {
            Some((c, _)) => Ok(c.clone()),
            None => Ok(Arc::new(self.curve()?)),
        }
    }

    /// The road through the samples: their monotone cubic, as a polyline
    /// ([`ringtire_road::sampled`]: the chords' slope error would tilt the contact normal).
    fn curve(&self) -> Result<RoadCurve, ModelError> {
        let (s, z): (Vec<f64>, Vec<f64>) = self.samples.iter().copied().unzip();
        let (mut ps, mut pz) = (Vec::new(), Vec::new());
        ringtire_road::sampled::monotone_cubic_polyline(
            &s,
            &z,
            ringtire_road::sampled::CHORD_TOLERANCE,
            &mut ps,
            &mut pz,
        );
        RoadCurve::tabulated(ps, pz).map_err(|e| ModelError::error(format!("road = 8: the fed road: {e}")))
    }
}

/// The settings read from the store.
struct Settings {
    params: RingParams,
    scheme: Scheme,
    nonlinear: bool,
    rayleigh: Rayleigh,
    method: Method,
    max_step: f64,
    contact: ContactKind,
}

/// The base condition of `contact`.
enum ContactKind {
    /// 1: the prescribed base force.
    Force,
    /// 2: the spring under the base node.
    Spring(Contact),
    /// 3: the footprint on the road.
    Footprint(Footprint),
}

fn settings(v: &Store) -> Result<Settings, ModelError> {
    let nodes = v.integer(i::NODES);
    let params = RingParams {
        E: v.real(r::E),
        rho: v.real(r::RHO),
        R: v.real(r::R),
        e: v.real(r::THICKNESS),
        b: v.real(r::WIDTH),
        nu: v.real(r::NU),
        kR: v.real(r::K_R),
        ktheta: v.real(r::K_THETA),
        p: v.real(r::PRESSURE),
        F: v.real(r::LOAD),
        Omega: v.real(r::OMEGA),
        nodes: usize::try_from(nodes).unwrap_or(0),
    };
    let scheme = match v.integer(i::SCHEME) {
        1 => Scheme::Staggered,
        2 => Scheme::Collocated,
        s => return Err(ModelError::error(format!("parameter `scheme` = {s} is outside the allowed range {{1, 2}}"))),
    };
    let method = match v.integer(i::INTEGRATOR) {
        1 => Method::Newmark { beta: v.real(r::NEWMARK_BETA), gamma: v.real(r::NEWMARK_GAMMA) },
        2 => Method::GeneralizedAlpha { rho_inf: v.real(r::RHO_INF) },
        s => {
            return Err(ModelError::error(format!(
                "parameter `integrator` = {s} is outside the allowed range {{1, 2}}"
            )));
        }
    };
    let contact = match v.integer(i::CONTACT) {
        1 => ContactKind::Force,
        2 => ContactKind::Spring(Contact { stiffness: v.real(r::K_CONTACT), damping: v.real(r::C_CONTACT) }),
        3 => ContactKind::Footprint(Footprint {
            stiffness: v.real(r::K_FOOTPRINT),
            damping: v.real(r::C_FOOTPRINT),
            points: usize::try_from(v.integer(i::CONTACT_POINTS)).unwrap_or(0),
        }),
        s => {
            return Err(ModelError::error(format!(
                "parameter `contact` = {s} is outside the allowed range {{1, 2, 3}}"
            )));
        }
    };
    Ok(Settings {
        contact,
        params,
        scheme,
        nonlinear: v.boolean(b::NONLINEAR),
        rayleigh: Rayleigh { alpha_m: v.real(r::ALPHA_M), beta_k: v.real(r::BETA_K) },
        method,
        max_step: v.real(r::MAX_STEP),
    })
}

/// The input value references in the order of the ring's signals ([`Signals::NAMES`]).
const INPUT_VRS: [u32; 5] = [r::BASE_FX, r::BASE_FZ, r::HUB_X, r::HUB_Z, r::ROAD_Z];

fn inputs(v: &Store) -> RingInputs {
    RingInputs::from_fn(|k| v.real(INPUT_VRS[k]))
}

/// The input derivatives of `order` set for the next step.
fn given(v: &Store, order: usize) -> [Option<f64>; 5] {
    INPUT_VRS.map(|vr| v.real_derivative(vr, order))
}

fn extrapolation(v: &Store) -> Result<Extrapolation, ModelError> {
    Extrapolation::from_parameter(v.integer(i::INPUT_EXTRAPOLATION)).map_err(error)
}

/// Writes the outputs into the store.
fn publish(out: &Outputs, v: &mut Store) {
    let o = &out.ring;
    v.set_real(r::HUB_FX, o.hub_fx);
    v.set_real(r::HUB_FZ, o.hub_fz);
    v.set_real(r::HUB_MY, o.hub_my);
    v.set_real(r::BASE_U, o.base_u);
    v.set_real(r::BASE_W, o.base_w);
    v.set_real(r::CONTACT_FORCE, o.contact_force);
    v.set_real(r::LOADED_RADIUS, out.loaded_radius);
    v.set_real(r::DEFLECTION, out.deflection);
    v.set_real(r::CONTACT_LENGTH, out.contact_length);
    v.set_real(r::DISTANCE, out.distance);
}

fn error(e: ringtire::Error) -> ModelError {
    ModelError::error(e.to_string())
}

/// The road parameters' values.
fn road_params(v: &Store) -> RoadParams {
    RoadParams {
        road: v.integer(i::ROAD),
        height: v.real(r::ROAD_HEIGHT),
        feature_length: v.real(r::ROAD_FEATURE_LENGTH),
        start: v.real(r::ROAD_START),
        edge_radius: v.real(r::ROAD_EDGE_RADIUS),
        fade: v.real(r::ROAD_FADE),
        class: v.integer(i::ROAD_CLASS),
        seed: v.integer(i::ROAD_SEED),
        length: v.real(r::ROAD_LENGTH),
        step: v.real(r::ROAD_STEP),
    }
}

fn log_newton(ctx: &mut Context<'_>, log: &[NewtonRecord]) {
    if ctx.is_enabled("logInit") {
        for rec in log {
            ctx.log(
                "logInit",
                Status::Ok,
                &format!(
                    "Newton: load fraction {:.4}, iteration {}, residual {:.3e} (relative {:.3e}), increment {:.3e}",
                    rec.lambda, rec.iteration, rec.residual, rec.residual_relative, rec.increment
                ),
            );
        }
    }
}

impl Prepared {
    /// The stationary state and its linearisation, the wheel centre at the stationary place at
    /// time `t0` (s).
    /// The prepared state for the parameters of `v` from the start time `t0`; with the footprint
    /// on a road file (road = 7), on `file_road` if given (a restored FMU state's) instead of
    /// the file's.
    fn new(v: &Store, ctx: &mut Context<'_>, t0: f64, file_road: Option<RoadCurve>) -> Result<Self, ModelError> {
        let s = settings(v)?;
        s.method.validate().map_err(|_| {
            ModelError::error(match s.method {
                Method::Newmark { beta, gamma } => format!(
                    "parameters `newmarkBeta` = {beta} and `newmarkGamma` = {gamma} are outside the allowed range \
                     2 newmarkBeta >= newmarkGamma >= 0.5, newmarkBeta <= 1 (unconditionally stable Newmark)"
                ),
                Method::GeneralizedAlpha { rho_inf } => {
                    format!("parameter `rhoInf` = {rho_inf} is outside the allowed range [0, 1]")
                }
            })
        })?;
        if !(s.max_step.is_finite() && s.max_step > 0.0) {
            return Err(ModelError::error(format!(
                "parameter `maxStep` = {} s is outside the allowed range (0, 1] s",
                s.max_step
            )));
        }
        let ring = Ring::new(s.params, s.scheme).map_err(error)?;
        let opts = NewtonOptions { linear: !s.nonlinear, ..Default::default() };
        let omega = s.params.Omega;
        let footprint = match s.contact {
            ContactKind::Footprint(f) => f,
            ContactKind::Force | ContactKind::Spring(_) => {
                if file_road.is_some() {
                    return Err(ModelError::error(
                        "model state payload: a road file's profile, but the state's parameter `contact` is not 3 (the \
                         footprint, the only contact on a road)",
                    ));
                }
                let state = ring.stationary(&opts).map_err(error)?;
                log_newton(ctx, &state.log);
                let matrices = ring.linearise(&state);
                let contact_stiffness = matrices.contact_stiffness().map_err(error)?;
                let mut linear = LinearRing::new(matrices, s.rayleigh).map_err(error)?;
                if let ContactKind::Spring(c) = s.contact {
                    linear = linear.with_contact(c).map_err(error)?;
                }
                let q = &state.q;
                let static_hub_fz = ring.hub_force(q)[1];
                ctx.log(
                    "logInit",
                    Status::Ok,
                    &format!(
                        "stationary state: {} Newton iterations in {} continuation steps, base u = {:.6e} m, hub force z = {:.6} N",
                        state.iterations, state.continuation_steps, q[0], static_hub_fz
                    ),
                );
                return Ok(Prepared {
                    sys: System::Point(Arc::new(linear)),
                    method: s.method,
                    max_step: s.max_step,
                    newton_iterations: state.iterations,
                    newton_residual: state.residual_relative,
                    contact_stiffness,
                    static_base: [q[0], q[1]],
                    static_hub_fz,
                    free_radius: s.params.R,
                    road_speed: omega * s.params.R,
                    start_time: t0,
                    fed: None,
                    file_road: None,
                });
            }
        };
        if !s.nonlinear {
            return Err(ModelError::error(
                "parameter `nonlinear` = false is not allowed with contact = 3: the stationary state on the road is \
                 geometrically nonlinear",
            ));
        }
        if !matches!(s.method, Method::Newmark { .. }) {
            return Err(ModelError::error(
                "parameter `integrator` = 2 is not allowed with contact = 3: the footprint contact is integrated with \
                 Newmark's method (integrator = 1)",
            ));
        }
        footprint.validate().map_err(error)?;
        let rolling = v.real(r::ROLLING_RADIUS);
        ringtire::spec::ROLLING_RADIUS.check(rolling).map_err(|e| ModelError::error(e.to_string()))?;
        let road_speed = omega * if rolling > 0.0 { rolling } else { s.params.R };
        let road_params = road_params(v);
        let fed = road_params.road == RoadParams::FED;
        if fed && road_speed <= 0.0 {
            return Err(ModelError::error(format!(
                "road = 8 feeds the road ahead of the tyre: the road speed Omega rollingRadius = {road_speed} m/s is \
                 outside the allowed range (0, inf) m/s"
            )));
        }
        let from_file = road_params.road == RoadParams::FILE;
        let curve = match file_road {
            Some(c) if from_file => {
                let line =
                    format!("road: the road file as the restored FMU state carries it, {} vertices", c.s().len());
                (c, line)
            }
            Some(_) => {
                return Err(ModelError::error(format!(
                    "model state payload: a road file's profile, but the state's parameter `road` = {} does not read a                      file (road = 7)",
                    road_params.road
                )));
            }
            None => road::curve(&road_params, v, ctx, s.params.R, s.params.b)?,
        };
        ctx.log("logInit", Status::Ok, &curve.1);
        let road = Arc::new(curve.0);
        let file_road = from_file.then(|| road.clone());
        let on_road = OnRoad { footprint, road, s: 0.0 };
        let state = ring.stationary_on_road(&on_road, Control::Load(s.params.F), &opts).map_err(error)?;
        let matrices_stiffness = state.linearise().contact_stiffness().map_err(error)?;
        let q = &state.q;
        let static_hub_fz = state.hub_force[1];
        ctx.log(
            "logInit",
            Status::Ok,
            &format!(
                "stationary state on the road: {} Newton iterations, loaded radius {:.6e} m, deflection {:.6e} m, \
                 contact length {:.6e} m, hub force z = {:.6} N, vertical stiffness {:.6e} N/m",
                state.iterations,
                state.loaded_radius(),
                state.deflection(),
                state.contact_length(),
                static_hub_fz,
                state.vertical_stiffness
            ),
        );
        let (iterations, residual, kz, free_radius) =
            (state.iterations, state.residual_relative, state.vertical_stiffness, state.free_radius);
        let static_base = [q[0], q[1]];
        let sys = if fed {
            FootprintRing::covering(state, s.rayleigh, Some(road_speed), road_params.height)
        } else {
            FootprintRing::new(state, s.rayleigh, Some(road_speed))
        }
        .map_err(error)?
        .with_start_time(t0);
        let fed = fed.then(|| {
            let reach = sys.reach_x();
            let ahead = FED_AHEAD.max(road_speed * FED_MAX_STEP);
            FedSetup { query_x: reach.1 + ahead + FED_SEARCH, reach, max_step: ahead / road_speed }
        });
        Ok(Prepared {
            sys: System::Footprint(Arc::new(sys)),
            method: s.method,
            max_step: s.max_step,
            newton_iterations: iterations,
            newton_residual: residual,
            contact_stiffness: [matrices_stiffness[0], kz],
            static_base,
            static_hub_fz,
            free_radius,
            road_speed,
            start_time: t0,
            fed,
            file_road,
        })
    }

    fn publish_calculated(&self, v: &mut Store) {
        v.set_real(r::STATIC_BASE_U, self.static_base[0]);
        v.set_real(r::STATIC_BASE_W, self.static_base[1]);
        v.set_real(r::STATIC_HUB_FZ, self.static_hub_fz);
        v.set_real(r::LONGITUDINAL_STIFFNESS, self.contact_stiffness[0]);
        v.set_real(r::VERTICAL_STIFFNESS, self.contact_stiffness[1]);
        v.set_real(r::NEWTON_RESIDUAL, self.newton_residual);
        v.set_integer(i::NEWTON_ITERATIONS, i32::try_from(self.newton_iterations).unwrap_or(i32::MAX));
        v.set_real(r::ROAD_QUERY_X, self.fed.map_or(0.0, |f| f.query_x));
    }

    /// Gives the footprint the fed road (road = 8; nothing otherwise).
    fn feed(&self, road: Arc<RoadCurve>) -> Result<(), ModelError> {
        if let (Some(_), System::Footprint(sys)) = (&self.fed, &self.sys) {
            sys.set_road(road).map_err(error)?;
        }
        Ok(())
    }

    /// A fresh integrator at `time` with the inputs of the store.
    fn start(&self, v: &Store, time: f64) -> Result<Running, ModelError> {
        let inputs = inputs(v);
        Ok(match &self.sys {
            System::Point(sys) => {
                Running::Point(Integrator::new(sys.clone(), self.method, self.max_step, inputs, time).map_err(error)?)
            }
            System::Footprint(sys) => Running::Footprint(
                Integrator::new(sys.clone(), self.method, self.max_step, inputs, time).map_err(error)?,
            ),
        })
    }
}

/// The RingTire FMU model.
#[derive(Clone, Default)]
pub struct RingTire {
    /// The stationary state for the parameters at `revision` of the store and the start time
    /// (computed lazily in Initialization Mode, kept afterwards).
    prepared: Option<(u64, u64, Arc<Prepared>)>,
    /// The integrator, after fmi2ExitInitializationMode.
    integrator: Option<Running>,
    /// Whether the vibration amplitude warning has been given (reset when it falls back).
    warned_amplitude: bool,
    /// The inputs at the previous communication points (for the extrapolation).
    samples: InputSamples<RingInputs>,
    /// road = 8: the road fed so far.
    fed: FedRoad,
}

impl RingTire {
    /// The prepared state for the current parameters and the start time `t0`, recomputed when
    /// a parameter changed.
    fn prepare(&mut self, v: &Store, ctx: &mut Context<'_>, t0: f64) -> Result<Arc<Prepared>, ModelError> {
        let revision = v.parameter_revision();
        if let Some((rev, t, p)) = &self.prepared
            && *rev == revision
            && *t == t0.to_bits()
        {
            return Ok(p.clone());
        }
        let p = Arc::new(Prepared::new(v, ctx, t0, None)?);
        self.prepared = Some((revision, t0.to_bits(), p.clone()));
        Ok(p)
    }

    fn prepared(&self) -> Result<&Arc<Prepared>, ModelError> {
        self.prepared.as_ref().map(|p| &p.2).ok_or_else(|| ModelError::error("model not initialised"))
    }

    /// Publishes the outputs after giving the system this model's fed road (road = 8: after a
    /// restored FMU state the shared system may hold another's).
    fn publish_outputs(&self, v: &mut Store) -> Result<(), ModelError> {
        if self.integrator.is_some() && self.prepared()?.fed.is_some() {
            self.prepared()?.feed(self.fed.current()?)?;
        }
        self.publish_fed_outputs(v)
    }

    /// Publishes the outputs, the system's road being already this model's.
    fn publish_fed_outputs(&self, v: &mut Store) -> Result<(), ModelError> {
        if let Some(it) = &self.integrator {
            publish(&it.outputs(self.prepared()?), v);
        }
        Ok(())
    }

    /// The path the next step will follow from the current time, for a step as long as the
    /// last one (maxStep at the start): the derivatives set for it, or the extrapolation.
    fn path_now(&self, v: &Store) -> Result<InputPath<RingInputs>, ModelError> {
        let Some(running) = &self.integrator else { return Ok(InputPath::hold(inputs(v))) };
        let (t, max_step) = each!(running, it => (it.time(), it.max_step()));
        let h = self.samples.since_last(t).unwrap_or(max_step);
        Ok(self.samples.path(t, &inputs(v), &given(v, 1), &given(v, 2), h, extrapolation(v)?))
    }
}

/// Version of the model's FMU-state payload. 3: the integrator's acceleration excludes the
/// input-rate (damper) forces, which act as impulses, and its rates are the mean over maxStep.
/// 4: inputs at the start of the step (FMI timing); the input samples follow the integrator
/// state. 5: the ring's five inputs (baseFx, baseFz, hubX, hubZ, roadZ) instead of a slot for
/// every system's six (a state of version 4 is refused by name). 6: the start time (the road's
/// origin in time) before the integrator state, the fed road's samples (road = 8) after it.
/// 7: the road file's profile (road = 7) after the start time.
const PAYLOAD_VERSION: u32 = 7;

/// The vibration amplitude (as a fraction of R) above which a warning is logged.
const AMPLITUDE_WARNING: f64 = 0.05;

impl Model for RingTire {
    const STATE_VERSION: u32 = PAYLOAD_VERSION;
    /// The vibration energy costs a product with K, as much as a third of a step at N = 128
    /// (callgrind): computed only when read.
    const DEFERRED_OUTPUTS: &'static [u32] = &[r::ENERGY];

    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn new() -> Self {
        RingTire::default()
    }

    fn exit_initialization_mode(&mut self, v: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        let p = self.prepare(v, ctx, ctx.time())?;
        self.integrator = Some(p.start(v, ctx.time())?);
        self.fed = p.fed.as_ref().map(FedRoad::level).unwrap_or_default();
        p.publish_calculated(v);
        self.publish_outputs(v)?;
        let [kx, kz] = p.contact_stiffness;
        if !(kx > 0.0 && kz > 0.0) {
            ctx.log(
                "logStatusWarning",
                Status::Warning,
                &format!(
                    "the stationary state is statically unstable: contact-point stiffness {kz:.4e} N/m vertical, \
                     {kx:.4e} N/m longitudinal (not both > 0) at Omega = {} rad/s; a vibration about it grows \
                     until the FMU refuses the step",
                    v.real(r::OMEGA)
                ),
            );
        }
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        if self.integrator.is_none() {
            // Initialization Mode: the stationary state for the current parameters, at rest.
            let p = self.prepare(v, ctx, ctx.time())?;
            let it = p.start(v, ctx.time())?;
            p.publish_calculated(v);
            publish(&it.outputs(&p), v);
            return Ok(());
        }
        // The inputs set now are the inputs at this communication point: the hub force depends
        // on the wheel-centre position at once (the sidewall springs' far ends), the contact
        // force on the road or base force.
        // The damper forces in the outputs take the rates of the path the next step will follow.
        let path = self.path_now(v)?;
        if let Some(running) = self.integrator.as_mut() {
            each!(running, it => {
                it.set_inputs(&inputs(v)).map_err(error)?;
                it.set_rates(&path.rate(0.0)).map_err(error)?;
            });
        }
        self.publish_outputs(v)
    }

    fn do_step(&mut self, v: &mut Store, t: f64, h: f64, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        let how = extrapolation(v)?;
        let p = self.prepared()?.clone();
        if let Some(f) = &p.fed {
            // The road height at the query point now; the contact zone reaches s(t + h) + its
            // front by the end of the step, which must not pass the query point.
            if h > f.max_step * (1.0 + 1e-12) {
                return Err(ModelError::error(format!(
                    "communication step h = {h} s is outside the allowed range (0, {}] s for road = 8: the footprint \
                     would reach road not fed yet (roadQueryX = {} m ahead, road speed {} m/s)",
                    f.max_step, f.query_x, p.road_speed
                )));
            }
            let s_now = p.road_speed * (t - p.start_time);
            let keep_from = s_now + f.reach.0 - FED_SEARCH;
            self.fed.record(s_now + f.query_x, v.real(r::ROAD_Z), keep_from)?;
            p.feed(self.fed.curve_to(s_now + p.road_speed * h + f.reach.1 + FED_SEARCH)?)?;
        }
        let running = self.integrator.as_mut().ok_or_else(|| ModelError::error("model not initialised"))?;
        let (value, d1) = (inputs(v), given(v, 1));
        let path = self.samples.path(t, &value, &d1, &given(v, 2), h, how);
        let (factorised, max_step, (amplitude, node), range) = each!(running, it => {
            let before = it.factorisations();
            it.advance_along(h, &path).map_err(error)?;
            let st = it.state();
            let ring = it.system().ring();
            let range = AMPLITUDE_WARNING * ring.matrices.ring.params().R;
            // The largest deformation, or a bound of it when that is below half the range (where
            // the warning is only re-armed), which costs a tenth as much.
            let bound = ring.deformation_bound(&st.u, &st.inputs);
            (
                it.factorisations() != before,
                it.max_step(),
                if bound <= 0.5 * range { (bound, 0) } else { ring.deformation(&st.u, &st.inputs, false) },
                range,
            )
        });
        self.samples.record(t, &value, &d1);
        if factorised && ctx.is_enabled("logStep") {
            let steps = (h / max_step).ceil();
            ctx.log(
                "logStep",
                Status::Ok,
                &format!(
                    "new step size {:.6e} s ({steps} sub-steps of the {h:.6e} s communication step): effective matrix factorised",
                    h / steps
                ),
            );
        }
        // The dynamics are linearised about the stationary state: say so once when the
        // vibration leaves the small-amplitude range.
        if amplitude > range && !self.warned_amplitude {
            self.warned_amplitude = true;
            ctx.log(
                "logStatusWarning",
                Status::Warning,
                &format!(
                    "vibration amplitude {amplitude:.3e} m at node {node} exceeds {AMPLITUDE_WARNING} R = {range:.3e} m: \
                     the linearised dynamics lose accuracy"
                ),
            );
        } else if amplitude <= 0.5 * range {
            self.warned_amplitude = false;
        }
        // The step fed the road before it advanced.
        self.publish_fed_outputs(v)
    }

    /// First derivatives of the hub forces (through [`LinearRing::hub_force_rate`]) and of the
    /// base displacements (the base node's velocity).
    fn output_derivative(&self, v: &Store, vr: u32, _order: u32, _ctx: &mut Context<'_>) -> Result<f64, ModelError> {
        let running = self
            .integrator
            .as_ref()
            .ok_or_else(|| ModelError::error("output derivatives are available after fmi2ExitInitializationMode"))?;
        let (st, ring) = each!(running, it => (it.state(), it.system().ring()));
        match vr {
            r::HUB_FX | r::HUB_FZ => {
                // The input rates now: those of the path the next step will follow from here
                // (the hub force depends on the wheel centre at once).
                let path = self.path_now(v)?;
                let (rates, rates2) = (path.rate(0.0), path.d2);
                let rate = ring.hub_force_rate(st, &rates, &rates2);
                Ok(if vr == r::HUB_FX { rate[0] } else { rate[1] })
            }
            r::BASE_U => Ok(st.v[0]),
            r::BASE_W => Ok(st.v[1]),
            _ => Err(ModelError::error(format!(
                "no derivative for output vr {vr}: RingTire gives first derivatives of hubFx, hubFz, baseU and baseW"
            ))),
        }
    }

    fn deferred_outputs(&self, v: &mut Store, _ctx: &mut Context<'_>) -> Result<(), ModelError> {
        if let Some(running) = &self.integrator {
            let energy = each!(running, it => {
                let st = it.state();
                it.system().ring().energy(&st.u, &st.v, &st.inputs)
            });
            v.set_real(r::ENERGY, energy);
        }
        Ok(())
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        let t0 = self.prepared.as_ref().map_or(0.0, |p| p.2.start_time);
        let file_road = self.prepared.as_ref().and_then(|p| p.2.file_road.clone());
        save_running(out, self.integrator.as_ref(), |w, running| {
            w.f64(t0);
            // road = 7: the road file as sampled at initialisation (empty otherwise).
            let (s, z) = file_road.as_deref().map_or((&[][..], &[][..]), |c| (c.s(), c.z()));
            w.f64s(s);
            w.f64s(z);
            each!(running, it => dynamics_fmu::save(w, it, &self.samples));
            let (s, z): (Vec<f64>, Vec<f64>) = self.fed.samples.iter().copied().unzip();
            w.f64s(&s);
            w.f64s(&z);
        });
    }

    fn restore_state(v: &Store, bytes: &[u8], ctx: &mut Context<'_>) -> Result<Self, ModelError> {
        restore_running(bytes, |r| {
            let mut model = RingTire::default();
            // The matrices are rebuilt from the parameters (deterministic: bit-identical) and the
            // saved start time; the time, with the rest of the state, is the saved one.
            let t0 = r.f64("the start time")?;
            // The road file's profile (road = 7), carried by the state: no file is read.
            let at = r.position();
            let s = r.f64s("the road file's positions")?;
            let z = r.f64s_exact("the road file's heights", s.len())?;
            let file_road = if s.is_empty() {
                None
            } else {
                Some(RoadCurve::tabulated(s, z).map_err(|e| {
                    ModelError::error(format!("model state payload: the road file's profile at offset {at}: {e}"))
                })?)
            };
            let p = Arc::new(Prepared::new(v, ctx, t0, file_road)?);
            model.prepared = Some((v.parameter_revision(), t0.to_bits(), p.clone()));
            let mut running = p.start(v, 0.0)?;
            model.samples = each!(&mut running, it => dynamics_fmu::restore(r, it)?);
            let at = r.position();
            let s = r.f64s("the fed road's positions")?;
            let z = r.f64s_exact("the fed road's heights", s.len())?;
            model.fed = FedRoad { samples: s.into_iter().zip(z).collect(), built: None };
            let count = model.fed.samples.len();
            let expected = if p.fed.is_some() { (2..=MAX_FED_SAMPLES).contains(&count) } else { count == 0 };
            if !expected {
                return Err(ModelError::error(format!(
                    "model state payload: {count} fed road samples at offset {at}, {} expected",
                    if p.fed.is_some() { format!("2 to {MAX_FED_SAMPLES} (road = 8)") } else { "none".into() }
                )));
            }
            model.integrator = Some(running);
            if p.fed.is_some() {
                p.feed(model.fed.curve_to(f64::NEG_INFINITY)?)?;
            }
            Ok(model)
        })
    }
}

/// The ring of a system (the footprint's is the ring without the contact).
trait RingOf {
    fn ring(&self) -> &LinearRing;
}

impl RingOf for LinearRing {
    fn ring(&self) -> &LinearRing {
        self
    }
}

impl RingOf for FootprintRing {
    fn ring(&self) -> &LinearRing {
        &self.ring
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The value references follow the ring's signals, by name.
    #[test]
    fn the_input_references_are_the_rings_signals() {
        for (name, vr) in RingInputs::NAMES.iter().zip(INPUT_VRS) {
            assert_eq!(DESCRIPTION.variable_by_name(name).map(|v| v.value_reference), Some(vr), "{name}");
        }
    }

    /// The fed road's curve, built again only when a step needs road beyond its final part,
    /// is the curve built from all the samples wherever a step reads it: a bump fed every
    /// 0.5 mm, heights and nearest points compared bit for bit.
    #[test]
    fn the_fed_curve_kept_between_builds_is_the_curve_of_all_samples() {
        let setup = FedSetup { query_x: 0.25, reach: (-0.15, 0.15), max_step: 0.01 };
        let mut fed = FedRoad::level(&setup);
        let bump = |s: f64| {
            if (0.3..0.4).contains(&s) { 0.005 * (1.0 - (std::f64::consts::TAU * (s - 0.3) / 0.1).cos()) } else { 0.0 }
        };
        let mut builds = 0;
        let mut last: Option<Arc<RoadCurve>> = None;
        for k in 0..1000 {
            let s_now = k as f64 * 5e-4;
            fed.record(s_now + setup.query_x, bump(s_now + setup.query_x), s_now + setup.reach.0 - FED_SEARCH).unwrap();
            let needed = s_now + 5e-4 + setup.reach.1 + FED_SEARCH;
            let kept = fed.curve_to(needed).unwrap();
            if last.as_ref().is_none_or(|l| !Arc::ptr_eq(l, &kept)) {
                builds += 1;
            }
            last = Some(kept.clone());
            let all = fed.curve().unwrap();
            // From the rear of what is kept to half the search margin ahead of the contact zone
            // (the searches below reach 4 mm and one sample farther).
            let (rear, front) = (s_now + setup.reach.0 - FED_SEARCH, needed - 0.5 * FED_SEARCH);
            for j in 0..200 {
                let s = rear + (front - rear) * j as f64 / 199.0;
                assert_eq!(kept.height(s), all.height(s), "step {k}, s = {s}");
                assert_eq!(kept.closest(s, all.height(s) + 0.004, 0.02), all.closest(s, all.height(s) + 0.004, 0.02));
            }
        }
        // 0.5 m of road: a build at each of the first three steps (while the level start is
        // among the last three samples), then one every 4.85 cm (the search margin less three
        // samples): 13, not the 1000 of a build every step.
        assert!((10..=15).contains(&builds), "{builds} builds");
    }
}
