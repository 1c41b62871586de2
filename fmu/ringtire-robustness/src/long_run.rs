//! The long run: the default experiment (128 nodes, h = 1e-4 s) for many steps through the C
//! ABI. A 150 Hz base force acts for the first 0.1 s, then the inputs are zero for the rest:
//! the Rayleigh damping (alphaM = 10 1/s) takes the vibration down by e^-5 per second, so after
//! 100 s the hub force must be the static one again, to round-off. Any accumulating error (a
//! drifting stationary state, step counting, communication-point tolerance over 10^6 steps)
//! shows up as a difference; heap use is sampled to show that nothing accumulates either.

use fmi2_cs::types::fmi2LastSuccessfulTime;
use ringtire_fmu::variables::real as r;

use crate::{DEFAULT_LOAD, Instance, Status, initialised};

/// What the run measured.
#[derive(Clone, Debug)]
pub struct LongRun {
    /// Steps taken.
    pub steps: usize,
    /// Largest |hubFz - load| / load over the last tenth of the run.
    pub hub_force_drift: f64,
    /// The vibration energy at the end, J.
    pub final_energy: f64,
    /// The largest hub force deviation during the forcing, N (to show that something happened).
    pub forced_peak: f64,
    /// Heap bytes in use (glibc `mallinfo2().uordblks`) after each tenth of the run.
    pub heap_in_use: Vec<usize>,
    /// The time at the end, s.
    pub end_time: f64,
}

/// Bytes of heap in use, as glibc counts them.
#[allow(unsafe_code)]
pub fn heap_in_use() -> usize {
    // SAFETY: mallinfo2 only reads the allocator's counters (glibc >= 2.33); no argument.
    unsafe { libc::mallinfo2() }.uordblks
}

/// Runs `steps` steps of the default experiment (see the module documentation).
pub fn run(steps: usize) -> LongRun {
    const H: f64 = 1e-4;
    let inst: Instance = initialised("long-run", &[], &[]).unwrap_or_else(|(s, log)| panic!("{s:?}: {log}"));
    let mut heap = Vec::with_capacity(16);
    let (mut drift, mut peak, mut energy) = (0.0f64, 0.0f64, f64::NAN);
    let tenth = (steps / 10).max(1);
    let mut t = 0.0;
    for k in 0..steps {
        let f = if k < 1000 { 300.0 * (2.0 * std::f64::consts::PI * 150.0 * (t + H)).sin() } else { 0.0 };
        if k <= 1000 {
            assert_eq!(inst.set_real(&[r::BASE_FZ], &[f]), Status::Ok);
        }
        let s = inst.do_step(t, H);
        assert_eq!(s, Status::Ok, "step {k}: {}", inst.take_log());
        t += H;
        let (s, y) = inst.get_real(&[r::HUB_FZ, r::ENERGY]);
        assert_eq!(s, Status::Ok);
        let dev = (y[0] - DEFAULT_LOAD).abs();
        if k < 2000 {
            peak = peak.max(dev);
        }
        if k >= steps - steps / 10 {
            drift = drift.max(dev / DEFAULT_LOAD);
        }
        energy = y[1];
        if (k + 1) % tenth == 0 {
            heap.push(heap_in_use());
        }
    }
    let (s, end_time) = inst.real_status(fmi2LastSuccessfulTime);
    assert_eq!(s, Status::Ok);
    LongRun { steps, hub_force_drift: drift, final_energy: energy, forced_peak: peak, heap_in_use: heap, end_time }
}
