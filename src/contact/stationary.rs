//! The stationary state of the ring on the road (footprint contact), by semi-smooth Newton.
//!
//! The ring's stationary equations (61) without the point load, plus the contact forces of the
//! footprint ([`crate::contact::footprint`]): r(q) + f_c(q, H) = 0, with H the height of the
//! wheel centre above the road's datum. Under load control H is an unknown too and the total
//! vertical contact force equals the load, F_z(q, H) = F; under deflection control H is given.
//! Each Newton iteration takes the contact's active set and normals at the current iterate
//! (the Jacobian is exact for that set: semi-smooth Newton); a state is converged when the
//! residual and the increment are small and the active set did not change in the last
//! iteration. The free ring (pressure and rotation, no load) comes first, by the ring's own
//! continuation; then the load (or the wheel-centre height) is ramped with the same
//! step-doubling and -quartering continuation.
#![allow(non_snake_case)]

use std::sync::Arc;

use crate::contact::footprint::{self, Footprint, Geometry, Placement, PointForce};
use crate::contact::road::RoadCurve;
use crate::error::{Error, NewtonError, Result};
use crate::ring::matrices::Matrices;
use crate::ring::stationary::{NewtonOptions, StationaryState};
use crate::ring::{Ring, RingParams, spec};
use crate::sparse::{CscMat, DOF, SparseLu};

/// What holds the wheel centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// The vertical load, N: the wheel centre's height follows.
    Load(f64),
    /// The wheel centre's height above the road surface under it (the loaded radius), m.
    LoadedRadius(f64),
    /// The wheel centre's height above the road's datum z = 0, m: a fixed axle over an uneven
    /// road (on a flat road at z = 0, the loaded radius).
    AxleHeight(f64),
}

/// The ring on a road: the contact and where the wheel centre is along the road.
#[derive(Clone, Debug)]
pub struct OnRoad {
    pub footprint: Footprint,
    pub road: Arc<RoadCurve>,
    /// The road coordinate s under the wheel centre, m.
    pub s: f64,
}

impl OnRoad {
    /// A flat road.
    pub fn flat(footprint: Footprint) -> Self {
        Self { footprint, road: Arc::new(RoadCurve::flat()), s: 0.0 }
    }
}

/// A converged stationary state on the road.
#[derive(Clone, Debug)]
pub struct RoadState {
    /// The ring without the point load (the contact carries the load).
    pub ring: Ring,
    pub on_road: OnRoad,
    pub geometry: Geometry,
    /// Nodal (u, w, alpha), m, m, rad.
    pub q: Vec<f64>,
    /// Height of the wheel centre above the road's datum, m.
    pub height: f64,
    /// The free (unloaded, inflated, rotating) ring's outer radius at the base: R + u + e/2, m.
    pub free_radius: f64,
    /// The active contact points.
    pub contacts: Vec<PointForce>,
    /// Total contact force on the ring (x, z), N.
    pub contact_force: [f64; 2],
    /// Force of the sidewalls on the wheel centre (87) (x, z), N.
    pub hub_force: [f64; 2],
    /// Vertical stiffness dF_z / d(deflection) at this state, N/m: the central difference over
    /// +-2% of the deflection at fixed wheel-centre height.
    pub vertical_stiffness: f64,
    /// Newton iterations and continuation steps of the road part (after the free ring).
    pub iterations: usize,
    pub continuation_steps: usize,
    /// Final residual max-norm, N/m, and relative to the ring's force scale.
    pub residual: f64,
    pub residual_relative: f64,
    /// -d(residual)/dq with the contact: the stiffness K of the linearised ring on the road.
    stiffness: CscMat<f64>,
}

/// One evaluation of the equations at (q, H).
struct Eval {
    r: Vec<f64>,
    jac: CscMat<f64>,
    /// dr/dH.
    r_h: Vec<f64>,
    fz: f64,
    /// dF_z/dq and dF_z/dH.
    fz_q: Vec<f64>,
    fz_h: f64,
    contacts: Vec<PointForce>,
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| if x.abs() > m || x.is_nan() { x.abs() } else { m })
}

/// The total length along x of the stretches of a penetration profile (x m, penetration m;
/// ordered along x) with positive penetration, each end where the penetration interpolated
/// linearly between two consecutive points crosses zero.
pub fn patch_length(p: &[(f64, f64)]) -> f64 {
    let mut length = 0.0;
    let mut start: Option<f64> = None;
    for w in p.windows(2) {
        let ((x0, g0), (x1, g1)) = (w[0], w[1]);
        let cross = |a: f64, b: f64| x0 + (x1 - x0) * a / (a - b);
        if g0 <= 0.0 && g1 > 0.0 {
            start = Some(cross(g0, g1));
        } else if g0 > 0.0 && g1 <= 0.0 {
            let end = cross(g0, g1);
            length += end - start.unwrap_or(p[0].0);
            start = None;
        }
    }
    if let Some(s) = start {
        length += p[p.len() - 1].0 - s;
    }
    length
}

impl RoadState {
    /// The loaded radius: the wheel centre's height above the road surface under it, m.
    pub fn loaded_radius(&self) -> f64 {
        self.height - self.on_road.road.height(self.on_road.s)
    }

    /// Free radius minus loaded radius, m.
    pub fn deflection(&self) -> f64 {
        self.free_radius - self.loaded_radius()
    }

    /// The penetration of every contact point of the lower half of the ring, ordered along x
    /// (from the rear, x < 0, to the front): (x, penetration m, force per unit length N/m);
    /// negative penetrations are gaps (the distance to the road minus the tread offset).
    pub fn profile(&self) -> Vec<(f64, f64, f64)> {
        let g = &self.geometry;
        let placement = self.placement();
        let mut out = Vec::new();
        for l in g.lower_elements(self.ring.params().R) {
            let (a, b) = g.element_nodes(l);
            let (dl, dr) = (g.node_vector(&self.q, a), g.node_vector(&self.q, b));
            for k in 0..g.points {
                let p = l * g.points + k;
                let x = g.position(p, dl, dr);
                let (s, z) = (placement.s + x[0], placement.height + x[1]);
                let radius = 4.0 * g.offset + self.deflection().abs();
                let gap = self.on_road.road.closest(s, z, radius).map_or(-radius, |c| g.offset - c.distance);
                let force = self.contacts.iter().find(|f| f.index == p).map_or(0.0, |f| f.force);
                out.push((x[0], gap, force));
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }

    /// The contact patches' total length along x, m: the stretches of the profile with positive
    /// penetration, with each end where the penetration interpolated linearly between two
    /// consecutive points crosses zero (not a count of points or nodes).
    pub fn contact_length(&self) -> f64 {
        let p: Vec<(f64, f64)> = self.profile().into_iter().map(|(x, gap, _)| (x, gap)).collect();
        patch_length(&p)
    }

    /// The contact pressure along x: (x m, pressure Pa = lambda / width) at the contact points,
    /// with zeros at the interpolated patch ends.
    pub fn pressure(&self) -> Vec<(f64, f64)> {
        let b = self.ring.params().b;
        let p = self.profile();
        let mut out = Vec::new();
        for (k, &(x, gap, force)) in p.iter().enumerate() {
            if k > 0 {
                let (x0, g0, _) = p[k - 1];
                if (g0 > 0.0) != (gap > 0.0) {
                    out.push((x0 + (x - x0) * g0 / (g0 - gap), 0.0));
                }
            }
            if gap > 0.0 {
                out.push((x, force / b));
            }
        }
        out
    }

    /// Where the wheel centre is on the road.
    pub fn placement(&self) -> Placement {
        Placement { s: self.on_road.s, height: self.height, velocity: [0.0; 2] }
    }

    /// The state as a [`StationaryState`] of [`RoadState::ring`] (for the shape and the
    /// outputs that take one).
    pub fn stationary(&self) -> StationaryState {
        StationaryState {
            q: self.q.clone(),
            linear: false,
            iterations: self.iterations,
            continuation_steps: self.continuation_steps,
            residual: self.residual,
            residual_relative: self.residual_relative,
            force_scale: self.residual / self.residual_relative.max(f64::MIN_POSITIVE),
            log: Vec::new(),
        }
    }

    /// M, C and K of the ring standing (or rolling) on the road: K includes the stiffness of
    /// the active contact points (their normal springs and the turning of the normal at a
    /// corner); C is the gyroscopic matrix (the contact damping acts in the time domain).
    pub fn linearise(&self) -> Matrices {
        Matrices {
            ring: self.ring.clone(),
            q_stationary: self.q.clone(),
            M: self.ring.mass_matrix(),
            C: self.ring.gyroscopic_matrix(),
            K: self.stiffness.clone(),
        }
    }

    /// The contact's damping matrix at this state (d(nodal force)/d(velocity), negated): add
    /// it to C for damped modes or a frequency response with the tread layer's damping.
    pub fn contact_damping(&self) -> CscMat<f64> {
        let mut c = self.ring.layout().zeros();
        for f in &self.contacts {
            add_blocks(&self.ring, &self.geometry, f, &f.dforce_dvelocity, -1.0, &mut c);
        }
        c
    }
}

/// jac += s times the four blocks of a contact point's derivative `d` (2x2, force vector by
/// position or velocity).
fn add_blocks(ring: &Ring, g: &Geometry, f: &PointForce, d: &[[f64; 2]; 2], s: f64, jac: &mut CscMat<f64>) {
    footprint::for_each_block(g, f, d, |a, b, blk| {
        let pos = ring.layout().block(a, b);
        for i in 0..2 {
            for j in 0..2 {
                jac.values[pos[DOF * i + j]] += s * blk[i][j];
            }
        }
    });
}

impl Ring {
    /// The stationary state on the road under `control`, from the undeformed ring. The ring's
    /// own load `F` is not applied (the contact carries the load); its pressure and rotation
    /// are.
    pub fn stationary_on_road(&self, on_road: &OnRoad, control: Control, opts: &NewtonOptions) -> Result<RoadState> {
        opts.validate()?;
        on_road.footprint.validate()?;
        if !on_road.s.is_finite() {
            return Err(Error::Invalid(format!("road position s = {} m is not finite", on_road.s)));
        }
        let ring = self.with_params(RingParams { F: 0.0, ..*self.params() })?;
        let p = *ring.params();
        let free = ring.stationary(opts)?;
        let offset = 0.5 * p.e;
        let free_radius = p.R + free.q[0] + offset;
        let geometry = Geometry::new(p.nodes, on_road.footprint.points, p.R, offset);
        let surface = on_road.road.height(on_road.s);
        let (road_top, _) = on_road.road.height_range();
        // Load control: the load's range; both: the road must stay below the wheel centre.
        let target_height = match control {
            Control::Load(f) => {
                spec::LOAD.check(f)?;
                None
            }
            Control::LoadedRadius(rl) => {
                if !(rl.is_finite() && rl > 0.0 && rl <= free_radius + p.R) {
                    return Err(Error::Invalid(format!(
                        "loaded radius = {rl} m is outside the allowed range (0, {:.6}] m (the free radius {free_radius:.6} m plus R)",
                        free_radius + p.R
                    )));
                }
                Some(surface + rl)
            }
            Control::AxleHeight(h) => {
                let hi = free_radius + p.R + surface.max(0.0);
                if !(h.is_finite() && h > surface && h <= hi) {
                    return Err(Error::Invalid(format!(
                        "axle height = {h} m is outside the allowed range ({surface}, {hi:.6}] m (above the road surface under \
                         the wheel centre, at most the free radius plus R above it)"
                    )));
                }
                Some(h)
            }
        };
        let solver = Solver { ring: &ring, on_road, geometry: &geometry, opts, scale: ring.force_scale() };
        // Continuation from touching (H = surface + free radius) to the target.
        let touch = surface + free_radius;
        if road_top >= touch - offset {
            return Err(Error::Invalid(format!(
                "road height {road_top} m is outside the allowed range: below the wheel centre's height at first contact, \
                 {:.6} m (the road's highest point must stay below the free ring)",
                touch - offset
            )));
        }
        let mut q = free.q.clone();
        let mut height = touch;
        let (mut mu, mut step, mut steps, mut iterations) = (0.0, opts.initial_step.max(opts.min_step), 0, 0);
        let mut last: Option<(Eval, f64)> = None;
        while mu < 1.0 {
            let target = (mu + step).min(1.0);
            let mut x = q.clone();
            let mut hx = height;
            let goal = match (control, target_height) {
                (Control::Load(f), _) => Goal::Load(target * f),
                (_, Some(h)) => {
                    hx = touch + target * (h - touch);
                    Goal::Height
                }
                _ => unreachable!("a loaded radius has a target height"),
            };
            match solver.newton(&mut x, &mut hx, goal) {
                Ok((its, eval, res)) => {
                    iterations += its;
                    steps += 1;
                    (q, height, mu) = (x, hx, target);
                    last = Some((eval, res));
                    if its <= 8 {
                        step = (2.0 * step).min(1.0);
                    }
                }
                Err((reason, res)) => {
                    step *= 0.25;
                    if step < opts.min_step {
                        let what = match control {
                            Control::Load(f) => format!("load = {f} N"),
                            Control::LoadedRadius(r) => format!("loaded radius = {r} m"),
                            Control::AxleHeight(h) => format!("axle height = {h} m"),
                        };
                        return Err(NewtonError {
                            load_fraction_reached: mu,
                            load_fraction_attempted: target,
                            last_residual: res,
                            last_residual_relative: res / solver.scale,
                            reason: format!("the footprint cannot carry {what}: {reason}"),
                        }
                        .into());
                    }
                }
            }
        }
        let (eval, res) = last.expect("at least one continuation step");
        // Vertical stiffness: the central difference of the contact force over +-2% of the
        // deflection at fixed wheel-centre heights (warm-started Newton). The tangent of the
        // semi-smooth problem jumps each time a contact point enters (by about kc R h / points),
        // so a secant over several point spacings is the meaningful slope.
        let dh = 0.02 * (free_radius - (height - surface)).max(1e-6 * p.R);
        let mut force_at = |h: f64| -> Result<f64> {
            let (mut x, mut hx) = (q.clone(), h);
            match solver.newton(&mut x, &mut hx, Goal::Height) {
                Ok((its, e, _)) => {
                    iterations += its;
                    Ok(e.fz)
                }
                Err((reason, _)) => Err(Error::Invalid(format!("vertical stiffness: {reason}"))),
            }
        };
        let vertical_stiffness = (force_at(height - dh)? - force_at(height + dh)?) / (2.0 * dh);
        let mut stiffness = eval.jac.clone();
        stiffness.values.iter_mut().for_each(|v| *v = -*v);
        let contact_force = footprint::total_force(&geometry, &eval.contacts);
        let hub_force = ring.hub_force(&q);
        let residual_relative = res / solver.scale;
        Ok(RoadState {
            ring,
            on_road: on_road.clone(),
            geometry,
            q,
            height,
            free_radius,
            contacts: eval.contacts,
            contact_force,
            hub_force,
            vertical_stiffness,
            iterations,
            continuation_steps: steps,
            residual: res,
            residual_relative,
            stiffness,
        })
    }
}

#[derive(Clone, Copy)]
enum Goal {
    Load(f64),
    Height,
}

struct Solver<'a> {
    ring: &'a Ring,
    on_road: &'a OnRoad,
    geometry: &'a Geometry,
    opts: &'a NewtonOptions,
    scale: f64,
}

impl Solver<'_> {
    fn eval(&self, q: &[f64], height: f64) -> Eval {
        let (g, ring) = (self.geometry, self.ring);
        let (mut r, mut jac) = ring.residual_and_jacobian(q, 1.0);
        let placement = Placement { s: self.on_road.s, height, velocity: [0.0; 2] };
        let all: Vec<usize> = (0..g.nodes).collect();
        let mut contacts = Vec::new();
        self.on_road.footprint.contacts(g, &self.on_road.road, &placement, q, None, &all, &mut contacts);
        footprint::add_nodal_forces(g, &contacts, &mut r);
        let mut r_h = vec![0.0; r.len()];
        let mut fz_q = vec![0.0; r.len()];
        let (mut fz, mut fz_h) = (0.0, 0.0);
        let w = 1.0 / g.points as f64;
        for f in &contacts {
            add_blocks(ring, g, f, &f.dforce_dposition, 1.0, &mut jac);
            let d = &f.dforce_dposition;
            // The road's datum moving with H: d(position on the road)/dH = (0, 1).
            let dh = [d[0][1] * w, d[1][1] * w];
            let (l, k) = (f.index / g.points, f.index % g.points);
            let (a, b) = g.element_nodes(l);
            let xi = g.xi(k);
            fz += f.force * f.normal[1] * g.arc;
            fz_h += d[1][1] * g.arc;
            for (node, weight) in [(a, 1.0 - xi), (b, xi)] {
                let c = g.to_node(dh, node);
                r_h[DOF * node] += weight * c[0];
                r_h[DOF * node + 1] += weight * c[1];
                // dF_z/d(u, w) of the node: row z of d times its basis, times the weight.
                let e = g.basis(node);
                fz_q[DOF * node] += g.arc * weight * (d[1][0] * e[0][0] + d[1][1] * e[1][0]);
                fz_q[DOF * node + 1] += g.arc * weight * (d[1][0] * e[0][1] + d[1][1] * e[1][1]);
            }
        }
        Eval { r, jac, r_h, fz, fz_q, fz_h, contacts }
    }

    /// Newton at one continuation target. Returns (iterations, the last evaluation, residual).
    fn newton(
        &self,
        q: &mut [f64],
        height: &mut f64,
        goal: Goal,
    ) -> std::result::Result<(usize, Eval, f64), (String, f64)> {
        let (opts, g) = (self.opts, self.geometry);
        let R = self.ring.params().R;
        let mut lu: Option<SparseLu<f64>> = None;
        let mut ev = self.eval(q, *height);
        let active = |e: &Eval| e.contacts.iter().map(|f| f.index).collect::<Vec<usize>>();
        let mut set = active(&ev);
        let mut increment = f64::INFINITY;
        let mut changed = true;
        let load_scale = match goal {
            Goal::Load(f) => f.max(1e-9 * self.scale * R),
            Goal::Height => 1.0,
        };
        let mut res = f64::INFINITY;
        // Semi-smooth Newton needs a few more iterations than a smooth one while the active set
        // settles.
        let max_it = 2 * opts.max_iterations;
        for it in 0..=max_it {
            let load_res = match goal {
                Goal::Load(f) => (ev.fz - f) / load_scale * self.scale,
                Goal::Height => 0.0,
            };
            res = max_abs(&ev.r).max(load_res.abs());
            if !res.is_finite() {
                return Err(("the residual is not finite".into(), res));
            }
            let small = res <= opts.tol_residual * self.scale && increment <= opts.tol_increment;
            let floor = increment <= opts.tol_increment && res <= 1e-9 * self.scale;
            // The residual is that of the iterate's own active set: small means consistent (a point
            // at the patch edge may still enter or leave with a vanishing force).
            if small || (floor && !changed) {
                return Ok((it, ev, res));
            }
            if it == max_it {
                break;
            }
            // Load control with nothing touching: lower the wheel centre until the lowest point
            // touches, then Newton takes over.
            if let Goal::Load(f) = goal
                && ev.contacts.is_empty()
                && f > 0.0
            {
                {
                    let lowest = self.lowest_gap(q, *height);
                    *height -= lowest + 1e-3 * g.offset;
                    ev = self.eval(q, *height);
                    set = active(&ev);
                    changed = true;
                    continue;
                }
            }
            let y1 = self.ring.solve_jacobian(&ev.jac, &ev.r, &mut lu).map_err(|e| (e.to_string(), res))?;
            let mut dq = y1;
            let mut dh = 0.0;
            if let Goal::Load(f) = goal {
                // Bordered system: J dq + r_h dH = -r, fz_q . dq + fz_h dH = -(F_z - F).
                let mut y2 = ev.r_h.clone();
                let lu_ref = lu.as_mut().expect("factorised");
                lu_ref.solve_in_place(&mut y2).map_err(|e| (e.to_string(), res))?;
                let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
                let den = ev.fz_h - dot(&ev.fz_q, &y2);
                if den.abs() < 1e-300 {
                    return Err(("the contact force does not depend on the wheel-centre height".into(), res));
                }
                dh = (-(ev.fz - f) - dot(&ev.fz_q, &dq)) / den;
                dq.iter_mut().zip(&y2).for_each(|(d, y)| *d -= y * dh);
            }
            increment = self.ring.scaled_increment(&dq).max((dh / R).abs());
            q.iter_mut().zip(&dq).for_each(|(x, d)| *x += d);
            *height += dh;
            ev = self.eval(q, *height);
            let new_set = active(&ev);
            changed = new_set != set;
            set = new_set;
            if let Err(reason) = self.ring.check_admissible(q, opts) {
                return Err((reason, res));
            }
        }
        Err((format!("no convergence in {max_it} semi-smooth Newton iterations (residual {res:.3e} N/m)"), res))
    }

    /// The smallest gap (distance to the road minus the tread offset) over the ring, m.
    fn lowest_gap(&self, q: &[f64], height: f64) -> f64 {
        let g = self.geometry;
        let placement = Placement { s: self.on_road.s, height, velocity: [0.0; 2] };
        let mut lowest = f64::INFINITY;
        for l in 0..g.nodes {
            let (a, b) = g.element_nodes(l);
            let (dl, dr) = (g.node_vector(q, a), g.node_vector(q, b));
            for k in 0..g.points {
                let x = g.position(l * g.points + k, dl, dr);
                let (s, z) = (placement.s + x[0], placement.height + x[1]);
                // The vertical gap to the surface bounds the distance from above.
                let gap = z - self.on_road.road.height(s) - g.offset;
                lowest = lowest.min(gap);
            }
        }
        lowest
    }
}
