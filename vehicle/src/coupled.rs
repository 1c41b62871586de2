//! The monolithic reference for co-simulation: the linearised ring (with its road contact) and
//! the quarter car integrated as one system, the wheel-centre coupling exact at every step.
//!
//! Unknowns: the ring's nodal (u, w, alpha), then zs (body) and zu (wheel centre). The ring rows
//! are multiplied by R dtheta (forces per node instead of per unit length), which makes the
//! sidewall coupling symmetric: the spring ends moved by zu load the ring with g_z zu and the
//! ring loads the wheel centre with g_z . u, g_z the hub-force row of (87).

use std::sync::{Arc, Mutex};

use faer::c64;
use faer::sparse::linalg::lu::SymbolicLu;

use ringtire::arnoldi::largest_eigenpairs;
use ringtire::dynamics::{
    CLOSED, Contact, EndOfStep, FootprintRing, Integrator, IntegratorState, LinearRing, LinearSystem, Method, OPEN,
    RingInputs, Signals, Solve,
};
use ringtire::sparse::{CscMat, Pattern, SparseLu, symbolic_lu};
use ringtire::{Error, Result};

use crate::quarter_car::QuarterCarParams;
use ringtire_road::RoadProfile;

/// The signals that drive the coupled system: the ring's inputs less the wheel-centre motion,
/// which the quarter car now gives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CoupledInputs {
    /// Dynamic contact force on the ring's base node, N.
    pub base_fx: f64,
    pub base_fz: f64,
    /// Road height under the contact point relative to its stationary level, m.
    pub road_z: f64,
}

impl Signals for CoupledInputs {
    const NAMES: &'static [&'static str] = &["baseFx", "baseFz", "roadZ"];

    fn get(&self, k: usize) -> f64 {
        match k {
            0 => self.base_fx,
            1 => self.base_fz,
            2 => self.road_z,
            _ => panic!("the coupled system has {} inputs, not {}", Self::NAMES.len(), k + 1),
        }
    }

    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        CoupledInputs { base_fx: f(0), base_fz: f(1), road_z: f(2) }
    }
}

/// Outputs of the coupled system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoupledOutputs {
    /// Total vertical force of the ring on the wheel centre, N.
    pub hub_fz: f64,
    /// Wheel-centre and body displacement from static equilibrium (up), m.
    pub hub_z: f64,
    pub body_z: f64,
    /// Body acceleration, m/s^2.
    pub body_acc: f64,
    /// Road contact force (>= 0), N.
    pub contact_force: f64,
}

/// Ring (with road contact: the spring under the base node, or the footprint on its road) plus
/// quarter car.
pub struct RingQuarterCar {
    ring: Arc<LinearRing>,
    /// The footprint contact and its road (then `ring` is its ring, without a base contact):
    /// solved at the end of every step on the ring's rows of this system.
    footprint: Option<Arc<FootprintRing>>,
    qc: QuarterCarParams,
    /// R dtheta.
    rh: f64,
    n_ring: usize,
    mass: Vec<f64>,
    c: CscMat<f64>,
    k: CscMat<f64>,
    symbolic: Arc<SymbolicLu<usize>>,
    /// Force on the wheel centre at rest that the quarter car's weight does not balance (zero
    /// when load = (ms + mu) g), N.
    imbalance: f64,
}

impl RingQuarterCar {
    /// Couples a ring standing on a road (it must have a road contact) with a quarter car.
    pub fn new(ring: Arc<LinearRing>, qc: QuarterCarParams) -> Result<Self> {
        if ring.contact.is_none() {
            return Err(Error::Invalid("the coupled reference needs a ring with a road contact".into()));
        }
        Self::build(ring, None, qc)
    }

    /// Couples the ring rolling on its road through the footprint contact with a quarter car:
    /// the monolithic reference of RingTire (contact = 3) under QuarterCar. The road comes with
    /// the footprint (its road speed and start time too); the inputs' roadZ is not used.
    pub fn on_footprint(footprint: Arc<FootprintRing>, qc: QuarterCarParams) -> Result<Self> {
        Self::build(Arc::new(footprint.ring.clone()), Some(footprint), qc)
    }

    fn build(ring: Arc<LinearRing>, footprint: Option<Arc<FootprintRing>>, qc: QuarterCarParams) -> Result<Self> {
        qc.validate()?;
        let n = ring.dim();
        let (zs, zu) = (n, n + 1);
        let rh = ring.r_dtheta();
        let bk = ring.rayleigh.beta_k;
        let (hub_z, g_z, s_zz) = (&ring.hub_unit()[1], &ring.hub_force_rows()[1], ring.s_hub_zz());
        let rp = &ring.matrices.K.pattern;
        let mut entries: Vec<(usize, usize)> = Vec::with_capacity(rp.nnz() + 4 * n + 4);
        for j in 0..n {
            for p in rp.col_ptr()[j]..rp.col_ptr()[j + 1] {
                entries.push((rp.row_idx()[p], j));
            }
        }
        for i in 0..n {
            if hub_z[i] != 0.0 || g_z[i] != 0.0 {
                entries.push((i, zu));
                entries.push((zu, i));
            }
        }
        entries.extend([(zs, zs), (zs, zu), (zu, zs), (zu, zu)]);
        let pattern = Arc::new(Pattern::from_entries(n + 2, &entries));
        let mut c = CscMat::zeros(pattern.clone());
        let mut k = CscMat::zeros(pattern.clone());
        for j in 0..n {
            for p in rp.col_ptr()[j]..rp.col_ptr()[j + 1] {
                let i = rp.row_idx()[p];
                c.add(i, j, rh * ring.damped_gyroscopic().values[p]);
                k.add(i, j, rh * ring.matrices.K.values[p]);
            }
        }
        for i in 0..n {
            if hub_z[i] != 0.0 || g_z[i] != 0.0 {
                // Spring ends moved by zu (ring rows) and the ring's force on the wheel centre.
                k.add(i, zu, -rh * hub_z[i]);
                c.add(i, zu, -bk * rh * hub_z[i]);
                k.add(zu, i, -g_z[i]);
                c.add(zu, i, -bk * g_z[i]);
            }
        }
        let (ks, cs) = (qc.ks, qc.cs);
        for (m, s, extra) in [(&mut k, ks, s_zz), (&mut c, cs, bk * s_zz)] {
            m.add(zs, zs, s);
            m.add(zs, zu, -s);
            m.add(zu, zs, -s);
            m.add(zu, zu, s + extra);
        }
        let mut mass: Vec<f64> = ring.mass().iter().map(|m| rh * m).collect();
        mass.extend([qc.ms, qc.mu]);
        let symbolic = symbolic_lu(&pattern)?;
        let imbalance = ring.hub_static()[1] - qc.static_hub_force();
        Ok(Self { ring, footprint, qc, rh, n_ring: n, mass, c, k, symbolic, imbalance })
    }

    pub fn ring(&self) -> &Arc<LinearRing> {
        &self.ring
    }

    pub fn quarter_car(&self) -> &QuarterCarParams {
        &self.qc
    }

    /// Contact spring and damper (nodal) in configuration `mode`.
    fn contact_terms(&self, mode: u8) -> (f64, f64) {
        Contact::terms(self.ring.contact, mode)
    }

    /// The base-node contact (none with the footprint: its force terms vanish).
    fn contact(&self) -> Contact {
        self.ring.contact.unwrap_or(Contact { stiffness: 0.0, damping: 0.0 })
    }

    /// The `count` lowest eigenvalues lambda (Im > 0, rad/s) with the contact closed, by
    /// shift-invert Arnoldi: the wheel-hop and body modes are the lowest.
    pub fn eigenvalues(&self, count: usize) -> Result<Vec<c64>> {
        let n = self.mass.len();
        let omega_ref = 2.0 * std::f64::consts::PI * 10.0;
        let mut kc = self.k.clone();
        let (kcon, _) = self.contact_terms(CLOSED);
        kc.add(0, 0, kcon);
        let mut cc = self.c.clone();
        cc.add(0, 0, self.contact_terms(CLOSED).1);
        let mut lu = SparseLu::with_symbolic(self.symbolic.clone(), &kc)?;
        let mass = &self.mass;
        let apply = |x: &[f64], y: &mut [f64]| -> Result<()> {
            let (x1, x2) = x.split_at(n);
            let (y1, y2) = y.split_at_mut(n);
            for ((yi, xi), m) in y1.iter_mut().zip(x2).zip(mass) {
                *yi = -omega_ref * omega_ref * m * xi;
            }
            cc.mul_add_vec(-omega_ref, x1, y1);
            lu.solve_in_place(y1)?;
            y2.copy_from_slice(x1);
            Ok(())
        };
        let pairs = largest_eigenpairs(2 * n, 2 * count + 4, 1e-12, apply)?;
        let mut lambdas: Vec<c64> =
            pairs.iter().map(|(mu, _)| c64::new(omega_ref, 0.0) / *mu).filter(|l| l.im > 0.0).collect();
        lambdas.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        lambdas.truncate(count);
        Ok(lambdas)
    }
}

impl LinearSystem for RingQuarterCar {
    type Inputs = CoupledInputs;
    type Outputs = CoupledOutputs;

    fn dim(&self) -> usize {
        self.mass.len()
    }

    fn mass(&self) -> &[f64] {
        &self.mass
    }

    fn damping_mul_add(&self, mode: u8, s: f64, x: &[f64], y: &mut [f64]) {
        self.c.mul_add_vec(s, x, y);
        y[0] += s * self.contact_terms(mode).1 * x[0];
    }

    fn stiffness_mul_add(&self, mode: u8, s: f64, x: &[f64], y: &mut [f64]) {
        self.k.mul_add_vec(s, x, y);
        y[0] += s * self.contact_terms(mode).0 * x[0];
    }

    fn forcing_add(&self, mode: u8, s: f64, inputs: &CoupledInputs, y: &mut [f64]) {
        let ring = &self.ring;
        let [along, up] = ring.base_unit();
        let road =
            if self.footprint.is_some() { 0.0 } else { self.contact().input_force(mode, ring.load(), inputs.road_z) };
        let f_up = inputs.base_fz + road;
        for k in 0..2 {
            y[k] += s * self.rh * (f_up * up[k] + inputs.base_fx * along[k]);
        }
        y[self.n_ring + 1] += s * self.imbalance;
    }

    /// The contact damper's far end moved with the road (the wheel centre is an unknown here).
    fn velocity_impulse(&self, mode: u8, delta: &CoupledInputs, dv: &mut [f64]) -> bool {
        if self.footprint.is_some() {
            return false;
        }
        let p = self.contact().input_impulse(mode, delta.road_z);
        if p == 0.0 {
            return false;
        }
        // An upward impulse at the base node (radially inward: base_unit[1] per N s).
        let up = self.ring.base_unit()[1];
        dv.fill(0.0);
        for k in 0..2 {
            dv[k] = self.rh * p * up[k] / self.mass[k];
        }
        true
    }

    fn factorise(&self, mode: u8, a: f64, b: f64, c: f64) -> Result<Arc<dyn Solve>> {
        let mut keff = CscMat::linear_combination(&[(b, &self.c), (c, &self.k)]);
        for (i, m) in self.mass.iter().enumerate() {
            keff.add(i, i, a * m);
        }
        let (kc, cc) = self.contact_terms(mode);
        keff.add(0, 0, c * kc + b * cc);
        Ok(Arc::new(Mutex::new(SparseLu::with_symbolic(self.symbolic.clone(), &keff)?)))
    }

    fn initial_mode(&self, inputs: &CoupledInputs) -> u8 {
        if self.footprint.is_some() {
            return OPEN;
        }
        self.contact().initial_mode(self.ring.load(), inputs.road_z)
    }

    fn mode_for(&self, mode: u8, u: &[f64], v: &[f64], inputs: &CoupledInputs, rates: &CoupledInputs) -> u8 {
        if self.footprint.is_some() {
            return mode;
        }
        self.contact().mode_for(self.ring.load(), u, v, inputs.road_z, rates.road_z)
    }

    /// The footprint's contact forces on the ring rows (times R dtheta) at the step's end.
    fn end_of_step(&self, step: &EndOfStep<'_, CoupledInputs>, factor: &dyn Solve, a: &mut [f64]) -> Result<()> {
        match &self.footprint {
            Some(f) => f.end_of_step_in(step, factor, a, self.rh),
            None => Ok(()),
        }
    }

    /// The ring's deformation (without its rigid translation by the wheel centre zu) must stay
    /// within R/2, as for the ring alone.
    /// (`u_max` bounds the whole state, hence the ring's part.)
    fn check_state(&self, u: &[f64], u_max: f64, inputs: &CoupledInputs) -> Result<()> {
        let n = self.n_ring;
        let CoupledInputs { base_fx, base_fz, road_z } = *inputs;
        self.ring.check_state(&u[..n], u_max, &RingInputs { base_fx, base_fz, hub_x: 0.0, hub_z: u[n + 1], road_z })
    }

    fn outputs(&self, st: &IntegratorState<CoupledInputs>) -> CoupledOutputs {
        let ring = &self.ring;
        let n = self.n_ring;
        let (u, v) = (&st.u[..n], &st.v[..n]);
        let (zu, vzu) = (st.u[n + 1], st.v[n + 1]);
        let bk = ring.rayleigh.beta_k;
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let g_z = &ring.hub_force_rows()[1];
        let hub_fz = ring.hub_static()[1] + dot(g_z, u) + bk * dot(g_z, v) - ring.s_hub_zz() * (zu + bk * vzu);
        let contact_force = if let Some(f) = &self.footprint {
            f.contact_force(st.time, u, v)[1]
        } else if st.mode == CLOSED {
            self.contact().force(ring.load(), &st.u, &st.v, st.inputs.road_z, st.rates.road_z).max(0.0)
        } else {
            0.0
        };
        CoupledOutputs { hub_fz, hub_z: zu, body_z: st.u[n], body_acc: st.a[n], contact_force }
    }
}

/// Time histories of a run of the coupled system on a road.
#[derive(Clone, Debug)]
pub struct CoupledRun {
    pub time: Vec<f64>,
    pub road_z: Vec<f64>,
    pub outputs: Vec<CoupledOutputs>,
}

impl RingQuarterCar {
    /// Runs from static equilibrium over `road` at `speed` (m/s) for `duration` s with steps of
    /// `dt` (the road height of each step's end is reached linearly, as in the FMUs).
    pub fn run_on_road(
        self: &Arc<Self>,
        road: &RoadProfile,
        speed: f64,
        duration: f64,
        dt: f64,
        method: Method,
    ) -> Result<CoupledRun> {
        road.validate()?;
        if !(dt > 0.0 && duration > 0.0 && (duration / dt) < 1e8) {
            return Err(Error::Invalid(format!(
                "duration {duration} s and step {dt} s must be > 0 (at most 1e8 steps)"
            )));
        }
        let mut it = Integrator::new(self.clone(), method, dt, CoupledInputs::default(), 0.0)?;
        let steps = (duration / dt).round() as usize;
        let mut run = CoupledRun {
            time: Vec::with_capacity(steps + 1),
            road_z: Vec::with_capacity(steps + 1),
            outputs: Vec::with_capacity(steps + 1),
        };
        run.time.push(0.0);
        run.road_z.push(0.0);
        run.outputs.push(it.outputs());
        for k in 1..=steps {
            let t = k as f64 * dt;
            let z = road.height_at(speed * t);
            it.advance(dt, &CoupledInputs { road_z: z, ..CoupledInputs::default() })?;
            run.time.push(t);
            run.road_z.push(z);
            run.outputs.push(it.outputs());
        }
        Ok(run)
    }
}
