//! What the FMU models built on `ringtire::dynamics` (RingTire, QuarterCar) share: the rows of
//! their variable tables built from the physics' parameter tables ([`parameter`]), their own
//! part of an FMU state, the integrator's state and the inputs' recent samples, written and read
//! through the FMI layer's codec ([`fmi2_cs::codec`]). The physics exposes that state as plain
//! data ([`IntegratorState`], [`InputSamples::past`]) and knows no bytes; the layer frames,
//! versions and checksums what is written here.
//!
//! Layout (the codec's encodings: little-endian, floats by their bit patterns):
//!
//! | field | encoding |
//! | --- | --- |
//! | time | f64 |
//! | inputs, then their rates | one f64 per signal each ([`Signals::NAMES`]) |
//! | configuration (e.g. contact closed) | u8 |
//! | canonical step sizes, u, v, a | each a list: u64 count + f64 each |
//! | input samples | u8 count (at most 3), each a time and one f64 per signal |
//! | first derivatives given with the most recent sample | one f64 per signal (NaN: none) |

use fmi2_cs::{Causality, ModelError, ScalarVariable, StateReader, StateWriter, Variability};
use ringtire::ParamSpec;
use ringtire::dynamics::{InputSamples, Integrator, IntegratorState, LinearSystem, Signals};

/// A fixed Real parameter of declared type `ty` (which carries the unit), in [min, max].
pub const fn fixed(name: &'static str, vr: u32, ty: &'static str, start: f64, min: f64, max: f64) -> ScalarVariable {
    ScalarVariable::real(name, vr, Causality::Parameter, Variability::Fixed)
        .declared_type(ty)
        .start(start)
        .min(min)
        .max(max)
}

/// A fixed Real parameter from a physics table (`ringtire::spec`, `ringtire_vehicle::quarter_car::spec`):
/// name, description, start value and range from `spec`; value reference and declared type
/// (which carries the unit) the FMU's. An open lower bound (`spec.min_exclusive`) is declared as
/// `min` (FMI 2 has no exclusive bound); the description says "must be > ...".
pub const fn parameter(spec: &ParamSpec, vr: u32, ty: &'static str) -> ScalarVariable {
    fixed(spec.name, vr, ty, spec.default, spec.min, spec.max).description(spec.description)
}

/// A fixed Integer parameter from a physics table.
pub const fn integer_parameter(spec: &ParamSpec, vr: u32) -> ScalarVariable {
    ScalarVariable::integer(spec.name, vr, Causality::Parameter, Variability::Fixed)
        .start_integer(spec.default as i32)
        .min_integer(spec.min as i32)
        .max_integer(spec.max as i32)
        .description(spec.description)
}

/// The integrator of a model that exists after `fmi2ExitInitializationMode`, or an error saying
/// that `what` is available only then.
pub fn running<'a, S: LinearSystem>(
    it: &'a Option<Integrator<S>>,
    what: &str,
) -> Result<&'a Integrator<S>, ModelError> {
    it.as_ref().ok_or_else(|| ModelError::error(format!("{what} are available after fmi2ExitInitializationMode")))
}

fn signals<I: Signals>(w: &mut StateWriter<'_>, x: &I) {
    for k in 0..I::NAMES.len() {
        w.f64(x.get(k));
    }
}

fn read_signals<I: Signals>(r: &mut StateReader<'_>, what: &str) -> Result<I, ModelError> {
    let values = (0..I::NAMES.len()).map(|_| r.f64(what)).collect::<Result<Vec<f64>, _>>()?;
    Ok(I::from_fn(|k| values[k]))
}

fn error(e: ringtire::Error) -> ModelError {
    ModelError::error(format!("model state payload: {e}"))
}

/// Writes the integrator's state and the input samples.
pub fn save<S: LinearSystem>(w: &mut StateWriter<'_>, it: &Integrator<S>, samples: &InputSamples<S::Inputs>) {
    let st = it.state();
    w.f64(st.time);
    signals(w, &st.inputs);
    signals(w, &st.rates);
    w.u8(st.mode);
    for list in [&st.steps, &st.u, &st.v, &st.a] {
        w.f64s(list);
    }
    w.u8(samples.past().len() as u8);
    for (t, x) in samples.past() {
        w.f64(*t);
        signals(w, x);
    }
    for &d in samples.past_derivatives() {
        w.f64(d);
    }
}

/// Reads what [`save`] wrote into `it`, a fresh integrator of the same system (the time and
/// every other part of the state are restored), and returns the input samples.
pub fn restore<S: LinearSystem>(
    r: &mut StateReader<'_>,
    it: &mut Integrator<S>,
) -> Result<InputSamples<S::Inputs>, ModelError> {
    let dim = it.system().dim();
    let time = r.f64("the time")?;
    let inputs = read_signals(r, "the inputs")?;
    let rates = read_signals(r, "the input rates")?;
    let mode = r.u8("the configuration")?;
    let steps = r.f64s("the step sizes")?;
    let (u, v, a) = (r.f64s_exact("u", dim)?, r.f64s_exact("v", dim)?, r.f64s_exact("a", dim)?);
    it.restore(&IntegratorState { time, u, v, a, inputs, rates, mode, steps }).map_err(error)?;
    let at = r.position();
    let n = usize::from(r.u8("the number of input samples")?);
    if n > InputSamples::<S::Inputs>::KEPT {
        return Err(ModelError::error(format!(
            "model state payload: {n} input samples at offset {at}, at most {} expected",
            InputSamples::<S::Inputs>::KEPT
        )));
    }
    let past = (0..n)
        .map(|_| Ok((r.f64("an input sample's time")?, read_signals(r, "an input sample")?)))
        .collect::<Result<Vec<_>, ModelError>>()?;
    let d1 = (0..S::Inputs::NAMES.len()).map(|_| r.f64("an input derivative")).collect::<Result<Vec<f64>, _>>()?;
    InputSamples::from_parts(past, d1).map_err(error)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use ringtire::dynamics::{Extrapolation, LinearRing, Method, Rayleigh, RingInputs};
    use ringtire::{NewtonOptions, Ring, RingParams, Scheme};

    use super::*;

    fn ring(nodes: usize) -> Arc<LinearRing> {
        let ring = Ring::new(RingParams::paper_load_case().with_nodes(nodes), Scheme::Staggered).unwrap();
        let st = ring.stationary(&NewtonOptions::default()).unwrap();
        Arc::new(LinearRing::new(ring.linearise(&st), Rayleigh { alpha_m: 10.0, beta_k: 2e-5 }).unwrap())
    }

    /// A run of 20 steps of the FMI timing (a moving wheel centre, extrapolated), so that every
    /// part of the state is non-trivial.
    fn run(sys: &Arc<LinearRing>) -> (Integrator<LinearRing>, InputSamples<RingInputs>) {
        let mut it = Integrator::new(sys.clone(), Method::default(), 1e-4, RingInputs::default(), 0.0).unwrap();
        let mut samples = InputSamples::default();
        let mut given = [None; 5];
        for k in 0..20 {
            let t = k as f64 * 1e-4;
            let value =
                RingInputs { base_fz: 100.0 * (0.3 * k as f64).sin(), hub_z: 1e-5 * k as f64, ..Default::default() };
            given[0] = (k % 2 == 0).then_some(3.0);
            let path = samples.path(t, &value, &given, &[None; 5], 1e-4, Extrapolation::Quadratic);
            it.advance_along(1e-4, &path).unwrap();
            samples.record(t, &value, &given);
        }
        (it, samples)
    }

    fn bits(x: &[f64]) -> Vec<u64> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn the_state_round_trips_bit_for_bit_and_every_truncation_is_named() {
        let sys = ring(12);
        let (it, samples) = run(&sys);
        let mut bytes = Vec::new();
        save(&mut StateWriter::new(&mut bytes), &it, &samples);
        let mut back = Integrator::new(sys.clone(), Method::default(), 1e-4, RingInputs::default(), 0.0).unwrap();
        let mut r = StateReader::new(&bytes);
        let back_samples = restore(&mut r, &mut back).unwrap();
        assert_eq!(r.remaining(), 0, "every byte is used");
        assert_eq!(back.state(), it.state());
        assert_eq!(back_samples.past(), samples.past());
        assert_eq!(bits(back_samples.past_derivatives()), bits(samples.past_derivatives()));
        for n in 0..bytes.len() {
            let mut fresh = Integrator::new(sys.clone(), Method::default(), 1e-4, RingInputs::default(), 0.0).unwrap();
            let e = restore(&mut StateReader::new(&bytes[..n]), &mut fresh).unwrap_err();
            assert!(e.message().contains("truncated"), "{n} bytes: {e}");
        }
    }

    #[test]
    fn a_state_of_another_size_or_with_too_many_samples_is_refused() {
        let (it, samples) = run(&ring(12));
        let mut bytes = Vec::new();
        save(&mut StateWriter::new(&mut bytes), &it, &samples);
        let mut other = Integrator::new(ring(16), Method::default(), 1e-4, RingInputs::default(), 0.0).unwrap();
        let e = restore(&mut StateReader::new(&bytes), &mut other).unwrap_err();
        assert!(e.message().contains("36 values of u at offset") && e.message().contains("48 expected"), "{e}");
        // The sample count follows a, the last list (u64 count + 36 values).
        let at = bytes.len() - 8 * 5 - 3 * 8 * 6 - 1;
        assert_eq!(bytes[at], 3);
        bytes[at] = 4;
        let mut fresh = Integrator::new(ring(12), Method::default(), 1e-4, RingInputs::default(), 0.0).unwrap();
        let e = restore(&mut StateReader::new(&bytes), &mut fresh).unwrap_err();
        assert!(e.message().contains("4 input samples at offset") && e.message().contains("at most 3"), "{e}");
    }
}
