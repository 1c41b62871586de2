//! Figures filled from the library: each constructor calls the ring core (stationary solves,
//! modes, frequency responses, the parallel speed sweeps of `ringtire::analysis`) and keeps the
//! results; nothing is computed here beyond those calls.

use ringtire::analysis::{campbell, frf_map};
use ringtire::{Base, Damping, NewtonOptions, Ring, RingParams, Scheme};

use crate::{
    CampbellFigure, CampbellPanel, FrfCurve, FrfFigure, FrfMapFigure, ModeGroup, ModeShapesFigure, ShapeFigure,
};

impl ShapeFigure {
    /// The linear and the nonlinear stationary states of `params` (Newton settings `newton`,
    /// whose `linear` flag is overridden for each).
    pub fn compute(
        params: &RingParams,
        scheme: Scheme,
        newton: &NewtonOptions,
        exaggeration: f64,
    ) -> ringtire::Result<Self> {
        let ring = Ring::new(*params, scheme)?;
        let linear = ring.stationary(&NewtonOptions { linear: true, ..*newton })?;
        let nonlinear = ring.stationary(&NewtonOptions { linear: false, ..*newton })?;
        Ok(Self { params: *params, linear: linear.q, nonlinear: nonlinear.q, exaggeration })
    }
}

impl ModeShapesFigure {
    /// The `count` lowest modes about the stationary state for each base condition of `bases`.
    pub fn compute(
        params: &RingParams,
        scheme: Scheme,
        newton: &NewtonOptions,
        count: usize,
        bases: &[Base],
        amplitude: f64,
    ) -> ringtire::Result<Self> {
        let ring = Ring::new(*params, scheme)?;
        let st = ring.stationary(newton)?;
        let m = ring.linearise(&st);
        let groups = bases
            .iter()
            .map(|&base| Ok(ModeGroup { base, modes: m.modes(count, base)? }))
            .collect::<ringtire::Result<_>>()?;
        Ok(Self { params: *params, stationary: st.q, groups, amplitude })
    }
}

impl FrfFigure {
    /// The frequency response at each rotation speed of `speeds` (rad/s), in parallel.
    pub fn compute(
        params: &RingParams,
        scheme: Scheme,
        newton: &NewtonOptions,
        speeds: &[f64],
        frequencies_hz: &[f64],
        damping: &Damping,
        progress: &(dyn Fn() + Sync),
    ) -> ringtire::Result<Self> {
        FrfMapFigure::compute(params, scheme, newton, speeds, frequencies_hz, damping, progress).map(Self::from)
    }
}

impl From<FrfMapFigure> for FrfFigure {
    /// The rows of the map as curves, one per speed.
    fn from(map: FrfMapFigure) -> Self {
        let curves = map.speeds.into_iter().zip(map.map).map(|(omega, points)| FrfCurve { omega, points }).collect();
        Self { params: map.params, damping: map.damping, curves }
    }
}

impl CampbellFigure {
    /// Two sweeps of the `count` lowest modes over `speeds` (rad/s): the undeformed ring (load 0,
    /// the same pressure) and the loaded one (`params.F`). `progress` is called once per solved
    /// speed, 2 x `speeds.len()` times in all.
    pub fn compute(
        params: &RingParams,
        scheme: Scheme,
        newton: &NewtonOptions,
        speeds: &[f64],
        count: usize,
        base: Base,
        progress: &(dyn Fn() + Sync),
    ) -> ringtire::Result<Self> {
        let unloaded = RingParams { F: 0.0, ..*params };
        let mut panels = vec![CampbellPanel {
            title: "undeformed: load F = 0 (Fig. 11)".into(),
            load: 0.0,
            points: campbell(&unloaded, scheme, newton, speeds, count, base, progress)?,
        }];
        panels.push(CampbellPanel {
            title: format!("loaded: F = {} N (Fig. 12)", crate::fmt_num(params.F)),
            load: params.F,
            points: campbell(params, scheme, newton, speeds, count, base, progress)?,
        });
        Ok(Self { params: *params, panels })
    }
}

impl FrfMapFigure {
    /// The frequency response at each speed of `speeds` (rad/s, increasing), in parallel.
    pub fn compute(
        params: &RingParams,
        scheme: Scheme,
        newton: &NewtonOptions,
        speeds: &[f64],
        frequencies_hz: &[f64],
        damping: &Damping,
        progress: &(dyn Fn() + Sync),
    ) -> ringtire::Result<Self> {
        let map = frf_map(params, scheme, newton, speeds, frequencies_hz, damping, progress)?;
        Ok(Self { params: *params, damping: *damping, speeds: speeds.to_vec(), map })
    }
}
