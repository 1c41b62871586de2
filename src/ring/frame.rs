//! Node angles and the local bases, in the vehicle frame (x forward, z up).
//!
//! Node 0 is the base (contact) node at the bottom of the ring, theta = 0; theta grows in the
//! direction the material flows when Omega > 0. For a tire rolling forward (+x) the material at
//! the base flows backwards, so u_theta(0) = -x, and the ring turns clockwise seen with x to the
//! right and z up.

/// Unit radial vector u_R(theta) as (x, z).
#[inline]
pub fn e_r(theta: f64) -> [f64; 2] {
    [-theta.sin(), -theta.cos()]
}

/// Unit tangential vector u_theta(theta) = d u_R / d theta, as (x, z).
#[inline]
pub fn e_theta(theta: f64) -> [f64; 2] {
    [-theta.cos(), theta.sin()]
}

/// Angle of node i on a ring of `nodes` nodes, rad.
#[inline]
pub fn node_angle(i: usize, nodes: usize) -> f64 {
    2.0 * std::f64::consts::PI * i as f64 / nodes as f64
}

/// Position (x, z) of a point of the neutral fibre displaced by (u, w), m.
#[inline]
pub fn position(theta: f64, radius: f64, u: f64, w: f64) -> [f64; 2] {
    let (er, et) = (e_r(theta), e_theta(theta));
    [(radius + u) * er[0] + w * et[0], (radius + u) * er[1] + w * et[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_is_at_the_bottom_and_material_flows_backwards() {
        assert_eq!(e_r(0.0), [-0.0, -1.0]);
        assert_eq!(e_theta(0.0), [-1.0, 0.0]);
        // u_theta is the derivative of u_R.
        let (t, d) = (0.7, 1e-6);
        let (a, b) = (e_r(t + d), e_r(t - d));
        let et = e_theta(t);
        // Central difference: truncation d^2 / 6 = 2e-13, round-off about eps / d = 2e-10
        // (measured 2.2e-11 and 1.4e-11).
        assert!(((a[0] - b[0]) / (2.0 * d) - et[0]).abs() < 2e-10);
        assert!(((a[1] - b[1]) / (2.0 * d) - et[1]).abs() < 2e-10);
    }
}
