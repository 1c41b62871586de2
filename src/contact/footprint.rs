//! Distributed unilateral contact between the ring and the road (the footprint).
//!
//! The road touches the tread's outer surface, a distance `offset` = e/2 outside the neutral
//! fibre, through a tread layer of stiffness kc per unit length of ring (N/m^2) and damping cc
//! (N s/m^2). At a contact point P of the neutral fibre with signed distance d to the road
//! curve (positive in the air), the penetration is delta = offset - d and the force per unit
//! length of ring is
//!   lambda = kc delta / (1 - (delta / offset)^2) + cc delta' min(1, delta / DAMPING_RAMP),
//!   f = lambda n
//! while delta > 0 and lambda > 0, else 0. The layer's stiffness is kc at first touch and grows
//! without bound as the layer is pressed through (it bottoms out: the neutral fibre stays out of
//! the road, where the road's normal would jump between faces; beyond 0.99 of the layer the law
//! continues along its tangent). The damping builds up over the first 0.1 mm, so that the force
//! is continuous at first touch.
//! with n the road's outward normal at the point of the road nearest to P (at a cleat's corner,
//! the corner-to-ring direction), and delta' = -n . V_P the rate of penetration (V_P the point's
//! velocity relative to the road). Frictionless: no tangential force (a brush law would add a
//! tangential component to `PointForce`).
//!
//! Contact points: `points` per element (between nodes l and r = l + 1), at the mid-points
//! xi = (k + 1/2) / points of the element, on the reference circle R u_R(theta_l + xi h) moved
//! by the Cartesian displacement interpolated linearly between the nodes,
//! d(xi) = (1 - xi) d_l + xi d_r, d_i = u_i u_R(theta_i) + w_i u_theta(theta_i). Each point
//! carries the arc R h / points; its force goes to the nodes with the weights 1 - xi and xi
//! (virtual work of the interpolation), so that the nodal forces sum to the points' forces
//! exactly and a cleat narrower than the node spacing is felt as it passes between them.
#![allow(non_snake_case)]

use crate::contact::road::{ClosestPoint, RoadCurve};
use crate::error::Result;
use crate::ring::{frame, spec};
use crate::sparse::DOF;

/// The penetration over which the contact damping builds up, m (0.1 mm: a fifth of the load
/// case's static penetration): lambda = kc delta + cc delta' min(1, delta / DAMPING_RAMP).
pub const DAMPING_RAMP: f64 = 1e-4;

/// The footprint contact's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Normal stiffness of the tread layer per unit length of ring kc, N/m^2.
    pub stiffness: f64,
    /// Normal damping per unit length of ring cc, N s/m^2.
    pub damping: f64,
    /// Contact points per element.
    pub points: usize,
}

impl Default for Footprint {
    fn default() -> Self {
        Self {
            stiffness: spec::K_FOOTPRINT.default,
            damping: spec::C_FOOTPRINT.default,
            points: spec::CONTACT_POINTS.default as usize,
        }
    }
}

impl Footprint {
    pub fn validate(&self) -> Result<()> {
        spec::K_FOOTPRINT.check(self.stiffness)?;
        spec::C_FOOTPRINT.check(self.damping)?;
        spec::CONTACT_POINTS.check(self.points as f64)?;
        Ok(())
    }
}

/// Where the ring is on the road: the road coordinate under the wheel centre, the wheel
/// centre's height above the road's datum (z = 0), and the wheel centre's velocity relative to
/// the road, (forward, up), m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Road coordinate s under the wheel centre, m.
    pub s: f64,
    /// Height of the wheel centre above the road's datum, m.
    pub height: f64,
    /// Velocity of the wheel centre relative to the road (x, z), m/s: (v, 0) when rolling at
    /// road speed v over a fixed axle.
    pub velocity: [f64; 2],
}

/// The contact at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointForce {
    /// Index of the point: element * points + k.
    pub index: usize,
    /// Position of the point relative to the wheel centre (x, z), m.
    pub position: [f64; 2],
    /// Penetration delta = offset - distance, m (> 0 in contact).
    pub penetration: f64,
    /// Force per unit length of ring lambda >= 0 along `normal`, N/m.
    pub force: f64,
    /// The road's outward normal at the nearest point (x, z).
    pub normal: [f64; 2],
    /// d(force vector)/d(position) of the stiffness part, 2x2 row-major: -kc n n' plus, at a
    /// corner, lambda (I - n n') / distance (the normal turns with the point). The Jacobian of
    /// the force on the ring: K takes it with the opposite sign.
    pub dforce_dposition: [[f64; 2]; 2],
    /// d(force vector)/d(velocity): -cc n n' while in contact.
    pub dforce_dvelocity: [[f64; 2]; 2],
}

/// The geometry of the contact points on a ring of `nodes` nodes: the reference points, the
/// weights and the nodes' bases (computed once).
#[derive(Clone, Debug)]
pub struct Geometry {
    pub nodes: usize,
    pub points: usize,
    /// R, m; the tread surface's distance outside the neutral fibre, m.
    pub R: f64,
    pub offset: f64,
    /// R h / points: the arc of ring each point carries, m.
    pub arc: f64,
    /// u_R and u_theta of each node (x, z).
    er: Vec<[f64; 2]>,
    et: Vec<[f64; 2]>,
    /// R u_R(theta) of each point (x, z).
    reference: Vec<[f64; 2]>,
    /// The lowest and highest reference x of each element's points.
    reference_x: Vec<[f64; 2]>,
}

impl Geometry {
    pub fn new(nodes: usize, points: usize, R: f64, offset: f64) -> Self {
        let h = 2.0 * std::f64::consts::PI / nodes as f64;
        let er = (0..nodes).map(|i| frame::e_r(frame::node_angle(i, nodes))).collect();
        let et = (0..nodes).map(|i| frame::e_theta(frame::node_angle(i, nodes))).collect();
        let reference = (0..nodes * points)
            .map(|p| {
                let (l, k) = (p / points, p % points);
                let e = frame::e_r(h * (l as f64 + Self::xi_of(k, points)));
                [R * e[0], R * e[1]]
            })
            .collect::<Vec<[f64; 2]>>();
        let reference_x = reference
            .chunks_exact(points.max(1))
            .map(|e| e.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |r, x| [r[0].min(x[0]), r[1].max(x[0])]))
            .collect();
        Self { nodes, points, R, offset, arc: R * h / points as f64, er, et, reference, reference_x }
    }

    fn xi_of(k: usize, points: usize) -> f64 {
        (k as f64 + 0.5) / points as f64
    }

    /// xi of point k of an element.
    pub fn xi(&self, k: usize) -> f64 {
        Self::xi_of(k, self.points)
    }

    /// The Cartesian displacement (x, z) of node i for the unknowns q (u, w, alpha per node).
    #[inline]
    pub fn node_vector(&self, q: &[f64], i: usize) -> [f64; 2] {
        let (u, w) = (q[DOF * i], q[DOF * i + 1]);
        let (er, et) = (self.er[i], self.et[i]);
        [u * er[0] + w * et[0], u * er[1] + w * et[1]]
    }

    /// The nodal force components (radial, tangential) of a force vector (x, z) at node i.
    #[inline]
    pub fn to_node(&self, f: [f64; 2], i: usize) -> [f64; 2] {
        let (er, et) = (self.er[i], self.et[i]);
        [f[0] * er[0] + f[1] * er[1], f[0] * et[0] + f[1] * et[1]]
    }

    /// u_R and u_theta of node i as the columns of the map (u, w) -> (x, z).
    #[inline]
    pub fn basis(&self, i: usize) -> [[f64; 2]; 2] {
        let (er, et) = (self.er[i], self.et[i]);
        [[er[0], et[0]], [er[1], et[1]]]
    }

    /// The lowest reference height (z of R u_R) over element l: at its end nearer the base.
    #[inline]
    pub fn reference_z_min(&self, l: usize) -> f64 {
        let (a, b) = self.element_nodes(l);
        (self.R * self.er[a][1]).min(self.R * self.er[b][1])
    }

    /// Bounds (lowest, highest) of the road's height within `reach` (m) horizontally of element l's points, whose
    /// nodes are displaced by (x, z) `dl` and `dr`, for the road placed at `placement` (the
    /// points' displacements lie between their nodes').
    #[inline]
    pub fn road_near(
        &self,
        road: &RoadCurve,
        placement: &Placement,
        l: usize,
        dl: [f64; 2],
        dr: [f64; 2],
        reach: f64,
    ) -> (f64, f64) {
        let [first, last] = self.reference_x[l];
        let lo = first + dl[0].min(dr[0]) - reach;
        let hi = last + dl[0].max(dr[0]) + reach;
        road.height_bounds(placement.s + lo, placement.s + hi)
    }

    /// The two nodes of element l.
    #[inline]
    pub fn element_nodes(&self, l: usize) -> (usize, usize) {
        (l, (l + 1) % self.nodes)
    }

    /// Position (x, z) of point p relative to the wheel centre for the nodal Cartesian
    /// displacements of its element's nodes.
    #[inline]
    pub fn position(&self, p: usize, dl: [f64; 2], dr: [f64; 2]) -> [f64; 2] {
        let xi = self.xi(p % self.points);
        let x0 = self.reference[p];
        [x0[0] + (1.0 - xi) * dl[0] + xi * dr[0], x0[1] + (1.0 - xi) * dl[1] + xi * dr[1]]
    }

    /// The points' elements whose reference position lies within `depth` (m) of the lowest
    /// point of the ring (|theta| small): the candidates for contact on a road whose surface
    /// stays below the wheel centre by more than R - depth. Sorted, as element indices.
    pub fn lower_elements(&self, depth: f64) -> Vec<usize> {
        (0..self.nodes)
            .filter(|&l| {
                let h = 2.0 * std::f64::consts::PI / self.nodes as f64;
                // The element's lowest point relative to the bottom of the circle.
                let (a, b) = (h * l as f64, h * (l + 1) as f64);
                let lowest = if a <= 0.0 || b >= 2.0 * std::f64::consts::PI { 1.0 } else { a.cos().max(b.cos()) };
                self.R * (1.0 - lowest) <= depth
            })
            .collect()
    }
}

impl Footprint {
    /// The contact at point p (reference geometry `g`) at `position` (relative to the wheel
    /// centre) moving at `velocity` (relative to the wheel centre), on `road` placed as
    /// `placement`; `None` without contact.
    pub fn point_force(
        &self,
        g: &Geometry,
        road: &RoadCurve,
        placement: &Placement,
        p: usize,
        position: [f64; 2],
        velocity: [f64; 2],
    ) -> Option<PointForce> {
        let (s, z) = (placement.s + position[0], placement.height + position[1]);
        let c = road.closest(s, z, g.offset)?;
        self.force_at(g, &c, placement, p, position, velocity)
    }

    /// The contact at point p whose nearest road point is `c`; `None` without contact.
    fn force_at(
        &self,
        g: &Geometry,
        c: &ClosestPoint,
        placement: &Placement,
        p: usize,
        position: [f64; 2],
        velocity: [f64; 2],
    ) -> Option<PointForce> {
        let penetration = g.offset - c.distance;
        if penetration.is_nan() || penetration <= 0.0 {
            return None;
        }
        let n = c.normal;
        let v = [placement.velocity[0] + velocity[0], placement.velocity[1] + velocity[1]];
        let rate = -(n[0] * v[0] + n[1] * v[1]);
        // The damping force builds up over the first DAMPING_RAMP of penetration: a point that
        // touches while approaching would otherwise feel a force jump at first touch, and no
        // step can be consistent with a jump.
        let ramp = (penetration / DAMPING_RAMP).min(1.0);
        // The tread layer bottoms out: kc delta / (1 - (delta / t)^2), slope kc at first touch,
        // growing without bound as the layer is pressed through (beyond 0.99 t: its tangent).
        let (elastic, stiffness) = {
            let t = g.offset;
            let r = (penetration / t).min(0.99);
            let d = 1.0 - r * r;
            let k_r = self.stiffness * (1.0 + r * r) / (d * d);
            let at = self.stiffness * r * t / d;
            (at + k_r * (penetration - r * t), k_r)
        };
        let force = elastic + self.damping * rate * ramp;
        if force.is_nan() || force <= 0.0 {
            return None;
        }
        let dlambda = stiffness + if penetration < DAMPING_RAMP { self.damping * rate / DAMPING_RAMP } else { 0.0 };
        let nn = [[n[0] * n[0], n[0] * n[1]], [n[1] * n[0], n[1] * n[1]]];
        // The normal's turn at a corner, force / distance, bounded where the neutral fibre nears
        // the corner (the exact term grows without bound there; the bound only slows Newton).
        let reach = if c.at_vertex && c.distance > 0.0 { 1.0 / c.distance.max(0.25 * g.offset) } else { 0.0 };
        let turn = force * reach;
        // The rate -n . V changes too as the normal turns: d(rate)/dP = -(I - n n') V / distance,
        // with V's part along the surface.
        let vn = n[0] * v[0] + n[1] * v[1];
        let v_along = [v[0] - vn * n[0], v[1] - vn * n[1]];
        let drate = [-reach * v_along[0], -reach * v_along[1]];
        let dforce_dposition = std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                -dlambda * nn[a][b]
                    + turn * (f64::from(u8::from(a == b)) - nn[a][b])
                    + self.damping * ramp * n[a] * drate[b]
            })
        });
        let dforce_dvelocity = std::array::from_fn(|a| std::array::from_fn(|b| -self.damping * ramp * nn[a][b]));
        Some(PointForce { index: p, position, penetration, force, normal: n, dforce_dposition, dforce_dvelocity })
    }

    /// Every contact point of the elements `elements` for the unknowns `q` (u, w, alpha per
    /// node; the total displacement) and their rates `q_dot` (or at rest), appended to `out`.
    #[allow(clippy::too_many_arguments)]
    pub fn contacts(
        &self,
        g: &Geometry,
        road: &RoadCurve,
        placement: &Placement,
        q: &[f64],
        q_dot: Option<&[f64]>,
        elements: &[usize],
        out: &mut Vec<PointForce>,
    ) {
        let velocity = |i: usize| q_dot.map_or([0.0; 2], |v| g.node_vector(v, i));
        self.contacts_with(g, road, placement, &|i| g.node_vector(q, i), &velocity, elements, out);
    }

    /// The same with the nodes' Cartesian displacements and velocities (x, z) given by
    /// functions of the node index.
    #[allow(clippy::too_many_arguments)]
    pub fn contacts_with(
        &self,
        g: &Geometry,
        road: &RoadCurve,
        placement: &Placement,
        displacement: &dyn Fn(usize) -> [f64; 2],
        velocity: &dyn Fn(usize) -> [f64; 2],
        elements: &[usize],
        out: &mut Vec<PointForce>,
    ) {
        for &l in elements {
            let (a, b) = g.element_nodes(l);
            let (dl, dr) = (displacement(a), displacement(b));
            // Every point of the element lies above the lower of its ends' reference heights plus
            // the lower of their vertical displacements: skip it if that is out of the reach of
            // the road near it.
            let lowest = g.reference_z_min(l) + dl[1].min(dr[1]);
            let (_, top) = g.road_near(road, placement, l, dl, dr, g.offset);
            if placement.height + lowest - top > g.offset {
                continue;
            }
            let (vl, vr) = (velocity(a), velocity(b));
            for k in 0..g.points {
                let p = l * g.points + k;
                let xi = g.xi(k);
                let position = g.position(p, dl, dr);
                let v = [(1.0 - xi) * vl[0] + xi * vr[0], (1.0 - xi) * vl[1] + xi * vr[1]];
                if let Some(f) = self.point_force(g, road, placement, p, position, v) {
                    out.push(f);
                }
            }
        }
    }
}

/// Screening of the elements of [`Footprint::contacts_screened`]: per element, a lower bound of
/// its points' gaps (distance to the road minus the offset, m; at most `margin`), and which to
/// skip.
pub struct Screen<'a> {
    pub margin: f64,
    pub skip: &'a [bool],
    pub clearance: &'a mut [f64],
    /// Whether to write the clearances (else they are left as they are).
    pub record: bool,
}

impl Footprint {
    /// As [`Footprint::contacts_with`], skipping the elements `screen.skip` marks and writing
    /// (if `screen.record`) for the others their clearance: the smallest gap of their
    /// points, capped at `screen.margin` (negative in contact). A point's gap changes by no more
    /// than its displacement, so an element whose clearance exceeds the largest displacement
    /// since it was measured cannot touch.
    #[allow(clippy::too_many_arguments)]
    pub fn contacts_screened(
        &self,
        g: &Geometry,
        road: &RoadCurve,
        placement: &Placement,
        displacement: &dyn Fn(usize) -> [f64; 2],
        velocity: &dyn Fn(usize) -> [f64; 2],
        elements: &[usize],
        screen: &mut Screen<'_>,
        out: &mut Vec<PointForce>,
    ) {
        for (e, &l) in elements.iter().enumerate() {
            if screen.skip[e] {
                continue;
            }
            let (a, b) = g.element_nodes(l);
            let (dl, dr) = (displacement(a), displacement(b));
            let reach = g.offset + screen.margin;
            let (bottom, top) = g.road_near(road, placement, l, dl, dr, reach);
            let above = placement.height + g.reference_z_min(l) + dl[1].min(dr[1]) - top - g.offset;
            if above > screen.margin {
                if screen.record {
                    screen.clearance[e] = screen.margin;
                }
                continue;
            }
            let (vl, vr) = (velocity(a), velocity(b));
            let mut clearance = screen.margin;
            for k in 0..g.points {
                let p = l * g.points + k;
                let xi = g.xi(k);
                let position = g.position(p, dl, dr);
                let (s, z) = (placement.s + position[0], placement.height + position[1]);
                // Above the road near the element by more than the reach: nothing within it.
                if z - top > reach {
                    continue;
                }
                // A level road within the reach: the nearest point is the one below (the search
                // of RoadCurve::closest would find it among farther ones).
                let c = if bottom == top && top - z <= reach {
                    ClosestPoint { distance: z - top, point: [s, top], normal: [0.0, 1.0], at_vertex: false }
                } else {
                    let Some(c) = road.closest(s, z, reach) else { continue };
                    c
                };
                clearance = clearance.min(c.distance - g.offset);
                if c.distance < g.offset {
                    let v = [(1.0 - xi) * vl[0] + xi * vr[0], (1.0 - xi) * vl[1] + xi * vr[1]];
                    if let Some(f) = self.force_at(g, &c, placement, p, position, v) {
                        out.push(f);
                    }
                }
            }
            if screen.record {
                screen.clearance[e] = clearance;
            }
        }
    }
}

/// The nodal forces per unit length (the residual's rows) of contact forces: node a of point
/// p's element takes its weight (1 - xi or xi) times lambda n / points, in its own basis; added
/// to `r`.
pub fn add_nodal_forces(g: &Geometry, forces: &[PointForce], r: &mut [f64]) {
    let w = 1.0 / g.points as f64;
    for f in forces {
        let (l, k) = (f.index / g.points, f.index % g.points);
        let (a, b) = g.element_nodes(l);
        let xi = g.xi(k);
        let fv = [f.force * f.normal[0] * w, f.force * f.normal[1] * w];
        for (node, weight) in [(a, 1.0 - xi), (b, xi)] {
            let c = g.to_node(fv, node);
            r[DOF * node] += weight * c[0];
            r[DOF * node + 1] += weight * c[1];
        }
    }
}

/// The total force of the contact points on the ring (x, z), N.
pub fn total_force(g: &Geometry, forces: &[PointForce]) -> [f64; 2] {
    forces.iter().fold([0.0; 2], |t, f| [t[0] + f.force * f.normal[0] * g.arc, t[1] + f.force * f.normal[1] * g.arc])
}

/// For each contact point, the 2x2 blocks of d(nodal force)/d(nodal (u, w)) of its element,
/// `[[a a, a b], [b a, b b]]` with a, b the element's nodes, of the 2x2 matrix `d` (a force
/// vector's derivative with respect to the point's position or velocity), in the nodes' bases,
/// per unit length: weight_a weight_b E_a' d E_b / points. Calls `add(row_node, col_node,
/// block)` for each of the four blocks.
/// The same for the contact points `forces` (in element order) with the matrix `d(f)` of each,
/// summed per element before the change of basis: four blocks per element that has points.
pub fn for_each_element_block(
    g: &Geometry,
    forces: &[PointForce],
    d: impl Fn(&PointForce) -> [[f64; 2]; 2],
    mut add: impl FnMut(usize, usize, [[f64; 2]; 2]),
) {
    let w = 1.0 / g.points as f64;
    let mut rest = forces;
    while let Some(first) = rest.first() {
        let l = first.index / g.points;
        let count = rest.iter().take_while(|f| f.index / g.points == l).count();
        // sum_p w_a w_b d_p for (a a, a b, b a, b b).
        let mut sum = [[[0.0; 2]; 2]; 4];
        for f in &rest[..count] {
            let xi = g.xi(f.index % g.points);
            let dp = d(f);
            for (sk, weight) in sum.iter_mut().zip([(1.0 - xi) * (1.0 - xi), (1.0 - xi) * xi, xi * (1.0 - xi), xi * xi])
            {
                for (row, drow) in sk.iter_mut().zip(&dp) {
                    for (x, dx) in row.iter_mut().zip(drow) {
                        *x += weight * dx;
                    }
                }
            }
        }
        let (a, b) = g.element_nodes(l);
        for (k, (ra, cb)) in [(a, a), (a, b), (b, a), (b, b)].into_iter().enumerate() {
            let (ea, eb, dk) = (g.basis(ra), g.basis(cb), &sum[k]);
            // E_a' d E_b.
            let de: [[f64; 2]; 2] =
                std::array::from_fn(|i| std::array::from_fn(|j| dk[i][0] * eb[0][j] + dk[i][1] * eb[1][j]));
            let blk = std::array::from_fn(|i| std::array::from_fn(|j| w * (ea[0][i] * de[0][j] + ea[1][i] * de[1][j])));
            add(ra, cb, blk);
        }
        rest = &rest[count..];
    }
}

pub fn for_each_block(
    g: &Geometry,
    f: &PointForce,
    d: &[[f64; 2]; 2],
    mut add: impl FnMut(usize, usize, [[f64; 2]; 2]),
) {
    let (l, k) = (f.index / g.points, f.index % g.points);
    let (a, b) = g.element_nodes(l);
    let xi = g.xi(k);
    let w = 1.0 / g.points as f64;
    for (ra, wa) in [(a, 1.0 - xi), (b, xi)] {
        let ea = g.basis(ra);
        for (cb, wb) in [(a, 1.0 - xi), (b, xi)] {
            let eb = g.basis(cb);
            // E_a' d E_b.
            let de: [[f64; 2]; 2] =
                std::array::from_fn(|i| std::array::from_fn(|j| d[i][0] * eb[0][j] + d[i][1] * eb[1][j]));
            let blk = std::array::from_fn(|i| {
                std::array::from_fn(|j| wa * wb * w * (ea[0][i] * de[0][j] + ea[1][i] * de[1][j]))
            });
            add(ra, cb, blk);
        }
    }
}
