//! Road height under the contact point as a function of time, for the co-simulation scenarios:
//! a flat road, a (1 - cos) bump, and a random road of an ISO 8608 roughness class.
//!
//! The road is described along its length x (m) and sampled at x = v t, v the road speed
//! (Omega R for the rolling ring).

use ringtire::{Error, Result};

/// A road profile along its length.
#[derive(Clone, Debug, PartialEq)]
pub enum RoadProfile {
    Flat,
    /// z = height (1 - cos(2 pi (x - start) / length)) / 2 for start <= x <= start + length.
    Bump {
        height: f64,
        length: f64,
        start: f64,
    },
    /// Harmonic superposition with the ISO 8608 displacement PSD G(n) = G(n0) (n / n0)^-2,
    /// n0 = 0.1 cycles/m, over 0.011-2.83 cycles/m, faded in over the first `fade` metres so
    /// that the road starts at its stationary level.
    Random(RandomRoad),
}

/// An ISO 8608 random road realisation.
#[derive(Clone, Debug, PartialEq)]
pub struct RandomRoad {
    pub class: char,
    pub seed: u64,
    /// Fade-in length, m.
    pub fade: f64,
    /// (amplitude m, spatial frequency cycles/m, phase rad) of each harmonic.
    harmonics: Vec<(f64, f64, f64)>,
}

/// ISO 8608 geometric-mean displacement PSD at n0 = 0.1 cycles/m for classes A-H, m^3.
pub fn iso8608_gd_n0(class: char) -> Option<f64> {
    let k = "ABCDEFGH".find(class.to_ascii_uppercase())?;
    Some(16e-6 * 4f64.powi(k as i32))
}

/// SplitMix64: a small deterministic generator (the same phases on every machine).
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl RandomRoad {
    /// Spatial frequency band of ISO 8608, cycles/m.
    pub const N_MIN: f64 = 0.011;
    pub const N_MAX: f64 = 2.83;
    /// Number of harmonics.
    pub const COUNT: usize = 2000;

    pub fn new(class: char, seed: u64, fade: f64) -> Result<Self> {
        let gd0 = iso8608_gd_n0(class)
            .ok_or_else(|| Error::Invalid(format!("road class `{class}` is not an ISO 8608 class (A-H)")))?;
        if !(fade.is_finite() && fade >= 0.0) {
            return Err(Error::Invalid(format!("road fade-in length {fade} m must be >= 0")));
        }
        let dn = (Self::N_MAX - Self::N_MIN) / Self::COUNT as f64;
        let mut state = seed;
        let harmonics = (0..Self::COUNT)
            .map(|i| {
                let n = Self::N_MIN + (i as f64 + 0.5) * dn;
                let psd = gd0 * (n / 0.1).powi(-2);
                let phase = 2.0 * std::f64::consts::PI * (splitmix64(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
                ((2.0 * psd * dn).sqrt(), n, phase)
            })
            .collect();
        Ok(Self { class: class.to_ascii_uppercase(), seed, fade, harmonics })
    }

    fn height(&self, x: f64) -> f64 {
        // A smoothstep window over [0, fade]: the road starts at its stationary level with zero
        // slope.
        let w = if x <= 0.0 {
            0.0
        } else if x < self.fade {
            let s = x / self.fade;
            s * s * (3.0 - 2.0 * s)
        } else {
            1.0
        };
        if w == 0.0 {
            return 0.0;
        }
        w * self.harmonics.iter().map(|&(a, n, phi)| a * (2.0 * std::f64::consts::PI * n * x + phi).cos()).sum::<f64>()
    }

    /// Root-mean-square height of the realisation (without the fade-in), m.
    pub fn rms(&self) -> f64 {
        (0.5 * self.harmonics.iter().map(|h| h.0 * h.0).sum::<f64>()).sqrt()
    }
}

impl RoadProfile {
    /// The road height at distance x, m.
    pub fn height_at(&self, x: f64) -> f64 {
        match self {
            RoadProfile::Flat => 0.0,
            RoadProfile::Bump { height, length, start } => {
                let s = (x - start) / length;
                if (0.0..=1.0).contains(&s) {
                    0.5 * height * (1.0 - (2.0 * std::f64::consts::PI * s).cos())
                } else {
                    0.0
                }
            }
            RoadProfile::Random(r) => r.height(x),
        }
    }

    pub fn validate(&self) -> Result<()> {
        if let RoadProfile::Bump { height, length, start } = self
            && !(height.is_finite() && height.abs() <= 1.0 && *length > 0.0 && length.is_finite() && start.is_finite())
        {
            return Err(Error::Invalid(format!(
                "bump height {height} m (|h| <= 1), length {length} m (> 0) and start {start} m must be finite"
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso8608_class_b_has_the_standard_spectrum_and_is_reproducible() {
        assert_eq!(iso8608_gd_n0('B'), Some(64e-6));
        assert_eq!(iso8608_gd_n0('a'), Some(16e-6));
        assert_eq!(iso8608_gd_n0('Z'), None);
        let r = RandomRoad::new('B', 7, 5.0).unwrap();
        // The variance is the PSD integrated over the band: G0 n0^2 (1/n_min - 1/n_max).
        let expected = (64e-6 * 0.01 * (1.0 / RandomRoad::N_MIN - 1.0 / RandomRoad::N_MAX)).sqrt();
        // The harmonics' finite band against the integral: measured 6.8e-4.
        assert!((r.rms() - expected).abs() < 1e-3 * expected, "{} vs {expected}", r.rms());
        // Deterministic for a seed, different for another.
        let r2 = RandomRoad::new('B', 7, 5.0).unwrap();
        let r3 = RandomRoad::new('B', 8, 5.0).unwrap();
        assert_eq!(r.height(12.3), r2.height(12.3));
        assert_ne!(r.height(12.3), r3.height(12.3));
        // Faded in from the stationary level.
        assert_eq!(r.height(0.0), 0.0);
        // Measured 1.8e-10 m at 1 mm; bound 1e-9.
        assert!(r.height(1e-3).abs() < 1e-9);
    }

    /// The generated signal has the ISO 8608 spectrum: Welch's estimate (Hann windows of
    /// 100 m, half overlapping, over 2 km sampled every 5 cm) of the one-sided displacement PSD,
    /// averaged over octave bands of 0.05-2.8 cycles/m, against G_d(n) = G0 (n / n0)^-2 averaged
    /// over the same bins (39 segments, 5 to 120 bins per band). Measured ratios 0.988-1.051;
    /// bound 15 % (3x the largest deviation); a road one class off (4x the PSD) fails in every
    /// band.
    #[test]
    fn the_generated_road_has_the_iso8608_spectrum() {
        let g0 = 64e-6;
        let r = RandomRoad::new('B', 3, 0.0).unwrap();
        let (dx, seg, total) = (0.05, 2000usize, 40_000usize);
        let x: Vec<f64> = (0..total).map(|k| r.height(k as f64 * dx)).collect();
        let w: Vec<f64> =
            (0..seg).map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / seg as f64).cos()).collect();
        let w2: f64 = w.iter().map(|v| v * v).sum::<f64>() * dx;
        let length = seg as f64 * dx;
        let bands = [(0.05, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, 0.8), (0.8, 1.6), (1.6, 2.8)];
        for (lo, hi) in bands {
            let bins: Vec<f64> =
                (1..).map(|k| k as f64 / length).skip_while(|n| *n < lo).take_while(|n| *n < hi).collect();
            let (mut measured, mut expected) = (0.0, 0.0);
            for &n in &bins {
                let mut psd = 0.0;
                let mut count = 0;
                for start in (0..=total - seg).step_by(seg / 2) {
                    let (mut re, mut im) = (0.0, 0.0);
                    for k in 0..seg {
                        let phase = 2.0 * std::f64::consts::PI * n * k as f64 * dx;
                        let v = w[k] * x[start + k];
                        re += v * phase.cos();
                        im -= v * phase.sin();
                    }
                    psd += 2.0 * (re * re + im * im) * dx * dx / w2;
                    count += 1;
                }
                measured += psd / count as f64;
                expected += g0 * (n / 0.1).powi(-2);
            }
            let ratio = measured / expected;
            println!("{lo}-{hi} cycles/m ({} bins): Welch / ISO 8608 = {ratio:.3}", bins.len());
            assert!((ratio - 1.0).abs() < 0.15, "band {lo}-{hi}: ratio {ratio}");
        }
    }

    #[test]
    fn the_bump_is_a_raised_cosine() {
        let b = RoadProfile::Bump { height: 0.01, length: 0.2, start: 1.0 };
        assert_eq!(b.height_at(0.99), 0.0);
        // A few ulp (measured 0 and 6.9e-18).
        assert!((b.height_at(1.1) - 0.01).abs() < 2e-17);
        assert!((b.height_at(1.05) - 0.005).abs() < 2e-17);
        assert_eq!(b.height_at(1.21), 0.0);
    }
}
