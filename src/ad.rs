//! Forward-mode automatic differentiation with a fixed number of directions.
//!
//! The residual of each discretisation scheme is written once, generic over [`Real`], and
//! evaluated either with `f64` (the residual) or with [`Dual<K>`] seeded on the `K` local
//! unknowns of a stencil (the exact local Jacobian, without finite differences).

use std::ops::{Add, Mul, Neg, Sub};

/// The arithmetic a residual needs: `f64` and [`Dual`] implement it.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    /// The value, without derivatives.
    fn value(self) -> f64;
}

impl Real for f64 {
    #[inline]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline]
    fn value(self) -> f64 {
        self
    }
}

/// A number with its derivatives along `K` directions: `v + sum_k d[k] eps_k`, `eps_j eps_k = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const K: usize> {
    pub v: f64,
    pub d: [f64; K],
}

impl<const K: usize> Dual<K> {
    /// A constant (all derivatives zero).
    #[inline]
    pub fn constant(v: f64) -> Self {
        Self { v, d: [0.0; K] }
    }

    /// The independent variable number `k` with value `v`.
    #[inline]
    pub fn variable(v: f64, k: usize) -> Self {
        let mut d = [0.0; K];
        d[k] = 1.0;
        Self { v, d }
    }

    /// Seeds `values[k]` as variable `k`.
    pub fn seed(values: [f64; K]) -> [Self; K] {
        let mut out = [Self::constant(0.0); K];
        for (k, (o, &v)) in out.iter_mut().zip(values.iter()).enumerate() {
            *o = Self::variable(v, k);
        }
        out
    }

    #[inline]
    fn chain(self, f: f64, df: f64) -> Self {
        let mut d = self.d;
        for x in d.iter_mut() {
            *x *= df;
        }
        Self { v: f, d }
    }

    /// A linear operation (`+`, `-`) of two duals: `op` on the values and on each derivative.
    #[inline]
    fn linear(self, o: Self, op: impl Fn(f64, f64) -> f64) -> Self {
        let mut d = self.d;
        for (x, y) in d.iter_mut().zip(o.d.iter()) {
            *x = op(*x, *y);
        }
        Self { v: op(self.v, o.v), d }
    }
}

/// The values and the derivatives of the `R` outputs of a function evaluated on `K` seeded
/// duals: the function and its Jacobian `jac[row][col]`.
pub fn value_and_jacobian<const R: usize, const K: usize>(out: [Dual<K>; R]) -> ([f64; R], [[f64; K]; R]) {
    let mut r = [0.0; R];
    let mut j = [[0.0; K]; R];
    for (row, o) in out.iter().enumerate() {
        r[row] = o.v;
        j[row] = o.d;
    }
    (r, j)
}

impl<const K: usize> Add for Dual<K> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        self.linear(o, |x, y| x + y)
    }
}

impl<const K: usize> Sub for Dual<K> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        self.linear(o, |x, y| x - y)
    }
}

impl<const K: usize> Mul for Dual<K> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut d = [0.0; K];
        for ((x, a), b) in d.iter_mut().zip(self.d.iter()).zip(o.d.iter()) {
            *x = a * o.v + self.v * b;
        }
        Self { v: self.v * o.v, d }
    }
}

impl<const K: usize> Neg for Dual<K> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.chain(-self.v, -1.0)
    }
}

impl<const K: usize> Add<f64> for Dual<K> {
    type Output = Self;
    #[inline]
    fn add(self, c: f64) -> Self {
        Self { v: self.v + c, d: self.d }
    }
}

impl<const K: usize> Sub<f64> for Dual<K> {
    type Output = Self;
    #[inline]
    fn sub(self, c: f64) -> Self {
        Self { v: self.v - c, d: self.d }
    }
}

impl<const K: usize> Mul<f64> for Dual<K> {
    type Output = Self;
    #[inline]
    fn mul(self, c: f64) -> Self {
        self.chain(self.v * c, c)
    }
}

impl<const K: usize> Real for Dual<K> {
    #[inline]
    fn sin(self) -> Self {
        self.chain(self.v.sin(), self.v.cos())
    }
    #[inline]
    fn cos(self) -> Self {
        self.chain(self.v.cos(), -self.v.sin())
    }
    #[inline]
    fn value(self) -> f64 {
        self.v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x, y) = sin(x*y) - 3 cos(x) + x*y*y, with hand-written partial derivatives.
    fn f<T: Real>(x: T, y: T) -> T {
        (x * y).sin() - x.cos() * 3.0 + x * y * y
    }

    #[test]
    fn derivatives_match_closed_form() {
        let (x, y) = (0.7, -1.3);
        let [dx, dy] = Dual::<2>::seed([x, y]);
        let r = f(dx, dy);
        assert_eq!(r.v, f(x, y));
        let fx = y * (x * y).cos() + 3.0 * x.sin() + y * y;
        let fy = x * (x * y).cos() + 2.0 * x * y;
        assert!((r.d[0] - fx).abs() < 1e-15);
        assert!((r.d[1] - fy).abs() < 1e-15);
    }
}
