//! The time step's loops on the processor's widest SIMD: AVX2 with FMA (x86-64-v3) where the
//! processor has it, detected at run time by pulp (faer's SIMD layer), plain code elsewhere. The
//! FMU's host may run on any x86-64, so nothing is compiled for a newer processor than the
//! target's baseline: the wide code paths are chosen when the process runs.

/// The AVX2 and FMA token where the processor has them, unless the environment variable
/// `RINGTIRE_SIMD` is `scalar` (read once per process): the fallback kernels then run everywhere,
/// to compare with them or to rule the wide ones out on a host. Every other value (or none)
/// leaves the choice to the processor.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn avx2_fma() -> Option<pulp::x86::V3> {
    static SCALAR: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let scalar = *SCALAR.get_or_init(|| std::env::var("RINGTIRE_SIMD").is_ok_and(|v| v.eq_ignore_ascii_case("scalar")));
    if scalar { None } else { pulp::x86::V3::try_new() }
}

/// Runs `f` compiled for AVX2 and FMA where the processor has them (the loops inlined into it
/// then use 256-bit registers), as it is elsewhere. The results are the same either way: the
/// compiler never fuses a multiply and an add by itself, so only explicit FMA kernels (see
/// [`crate::dynamics::block`]) round differently.
#[inline(always)]
pub fn vectorized<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = avx2_fma() {
        return simd.vectorize(f);
    }
    f()
}

/// The largest |x_i| (0 for an empty slice), in four independent lanes so that it vectorises;
/// NaN entries are ignored (a caller that must catch them tests for them itself).
#[inline(always)]
pub fn max_abs(x: &[f64]) -> f64 {
    let (chunks, rest) = x.as_chunks::<4>();
    let mut m = [0.0f64; 4];
    for c in chunks {
        for l in 0..4 {
            m[l] = max(m[l], c[l].abs());
        }
    }
    rest.iter().fold(max(max(m[0], m[1]), max(m[2], m[3])), |m, x| max(m, x.abs()))
}

/// r_k . (u + t v) for each of the K rows r_k, in one pass over the vectors: with AVX2 and FMA
/// in 256-bit lanes (fused multiply-adds, so rounded differently), elsewhere in four independent
/// lanes per row.
pub fn dots_of_sum<const K: usize>(rows: [&[f64]; K], u: &[f64], t: f64, v: &[f64]) -> [f64; K] {
    let n = u.len();
    assert!(v.len() == n && rows.iter().all(|r| r.len() == n), "vector lengths differ");
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = avx2_fma() {
        return simd.vectorize(v3::DotsOfSum { simd, rows, u, t, v });
    }
    let mut acc = [[0.0f64; 4]; K];
    let (uc, ur) = u.as_chunks::<4>();
    let (vc, vr) = v.as_chunks::<4>();
    let rc = rows.map(|r| r.as_chunks::<4>().0);
    for c in 0..uc.len() {
        let w: [f64; 4] = std::array::from_fn(|l| uc[c][l] + t * vc[c][l]);
        for k in 0..K {
            let r = &rc[k][c];
            acc[k] = std::array::from_fn(|l| acc[k][l] + r[l] * w[l]);
        }
    }
    let tail = n - ur.len();
    for (i, (ui, vi)) in ur.iter().zip(vr).enumerate() {
        let w = ui + t * vi;
        for (a, r) in acc.iter_mut().zip(&rows) {
            a[0] += r[tail + i] * w;
        }
    }
    acc.map(|a| (a[0] + a[1]) + (a[2] + a[3]))
}

#[cfg(target_arch = "x86_64")]
mod v3 {
    use pulp::{f64x4, x86::V3};

    /// [`super::dots_of_sum`] (a struct, not a closure: its call is always inlined into the
    /// AVX2 context).
    pub(super) struct DotsOfSum<'a, const K: usize> {
        pub simd: V3,
        pub rows: [&'a [f64]; K],
        pub u: &'a [f64],
        pub t: f64,
        pub v: &'a [f64],
    }

    impl<const K: usize> pulp::NullaryFnOnce for DotsOfSum<'_, K> {
        type Output = [f64; K];

        #[inline(always)]
        fn call(self) -> [f64; K] {
            let Self { simd, rows, u, t, v } = self;
            let cast = |c: &[f64; 4]| -> f64x4 { pulp::bytemuck::cast(*c) };
            let (uc, ur) = u.as_chunks::<4>();
            let (vc, vr) = v.as_chunks::<4>();
            let rc = rows.map(|r| r.as_chunks::<4>().0);
            let m = uc.len();
            assert!(vc.len() == m && rc.iter().all(|r| r.len() == m));
            let tv = simd.splat_f64x4(t);
            let mut acc = [simd.splat_f64x4(0.0); K];
            for c in 0..m {
                let w = simd.mul_add_f64x4(tv, cast(&vc[c]), cast(&uc[c]));
                for k in 0..K {
                    acc[k] = simd.mul_add_f64x4(cast(&rc[k][c]), w, acc[k]);
                }
            }
            let tail = 4 * m;
            let mut out = acc.map(|a| (a.0 + a.1) + (a.2 + a.3));
            for (i, (ui, vi)) in ur.iter().zip(vr).enumerate() {
                let w = t.mul_add(*vi, *ui);
                for (o, r) in out.iter_mut().zip(&rows) {
                    *o = r[tail + i].mul_add(w, *o);
                }
            }
            out
        }
    }
}

/// b if b > a, else a: one instruction (MAXPD) where `f64::max` takes three for its NaN rule
/// (a NaN b is ignored; a NaN a is kept only until a number follows).
#[inline(always)]
pub fn max(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_abs_finds_the_largest_magnitude_anywhere_and_ignores_nan() {
        for len in 0..11 {
            for at in 0..len {
                let mut x: Vec<f64> =
                    (0..len).map(|i| 0.1 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
                x[at] = -7.5;
                assert_eq!(vectorized(|| max_abs(&x)), 7.5, "len {len}, at {at}");
                assert_eq!(max_abs(&x), 7.5);
                x[(at + 1) % len] = f64::NAN;
                if len > 1 {
                    assert_eq!(max_abs(&x), 7.5, "a NaN is ignored");
                }
                x[at] = f64::NEG_INFINITY;
                assert_eq!(max_abs(&x), f64::INFINITY);
            }
        }
        assert_eq!(max_abs(&[]), 0.0);
    }

    #[test]
    fn dots_of_sum_are_the_dot_products_of_the_sum() {
        for n in [0usize, 1, 3, 4, 7, 384, 385] {
            let u: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let v: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
            let r: Vec<Vec<f64>> =
                (0..3).map(|k| (0..n).map(|i| ((i * 7 + k * 3) % 11) as f64 - 5.0).collect()).collect();
            let got = vectorized(|| dots_of_sum([&r[0], &r[1], &r[2]], &u, 0.25, &v));
            for k in 0..3 {
                let want: f64 = (0..n).map(|i| r[k][i] * (u[i] + 0.25 * v[i])).sum();
                // Sums of up to 385 terms of size <= 6.25: a few hundred ulp of 1e3 at most
                // (measured <= 1.2e-13).
                assert!((got[k] - want).abs() < 1e-12, "n {n}, row {k}: {} vs {want}", got[k]);
            }
        }
    }
}
