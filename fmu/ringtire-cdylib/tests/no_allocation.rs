//! A master's step loop through the C ABI (fmi2SetReal, fmi2DoStep, fmi2GetReal) allocates
//! nothing on the heap once the instance runs: real-time and hardware-in-the-loop hosts call
//! the FMU where an allocation may block. The first steps (the factorisation of the effective
//! matrix for the step size, the input samples' history) may allocate; the counted steps then
//! run with the wheel centre moving (the sidewall dampers' impulse path), with one and with ten
//! internal steps per call, and with the outputs read every call, on the point-force model and
//! on the footprint contact. Counted by `allocation_counter::measure` (the allocations of the
//! calling thread).

use fmi2_importer::{Fmu, Logger, Status};
use ringtire_fmu::variables::{integer as i, real as r};

/// Allocations in 200 calls after 20, at `substeps` internal steps per call, with the integer
/// parameters `integers` set at initialisation.
fn allocations(fmu: &Fmu, integers: &[(u32, i32)], substeps: u32) -> u64 {
    let inst = fmu.instantiate("no-allocation", false).expect("instantiate");
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    for &(vr, value) in integers {
        assert_eq!(inst.set_integer(&[vr], &[value]), Status::Ok);
    }
    assert_eq!(inst.exit_initialization_mode(), Status::Ok, "{}", inst.take_log());
    let h = 1e-4 * f64::from(substeps);
    let inputs = [r::BASE_FZ, r::HUB_Z];
    let outputs = [r::HUB_FX, r::HUB_FZ, r::HUB_MY];
    let mut values = [0.0; 3];
    let mut t = 0.0;
    let mut step = |t: &mut f64| {
        let w = 2.0 * std::f64::consts::PI * 40.0 * *t;
        let set = inst.set_real(&inputs, &[300.0 * w.sin(), 1e-4 * w.cos()]);
        let done = inst.do_step(*t, h);
        let got = inst.get_real_raw(Some(&outputs), Some(&mut values), outputs.len());
        *t += h;
        (set, done, got)
    };
    for _ in 0..20 {
        assert_eq!(step(&mut t), (Status::Ok, Status::Ok, Status::Ok), "{}", inst.take_log());
    }
    let mut statuses = Vec::with_capacity(200);
    let info = allocation_counter::measure(|| {
        for _ in 0..200 {
            statuses.push(step(&mut t));
        }
    });
    assert!(statuses.iter().all(|s| *s == (Status::Ok, Status::Ok, Status::Ok)), "{}", inst.take_log());
    assert!(values.iter().all(|v| v.is_finite() && *v != 0.0), "outputs {values:?}");
    info.count_total
}

#[test]
fn a_running_instance_steps_without_allocating() {
    let fmu = Fmu::new(fmi2_importer::linked!(ringtire_cdylib), ringtire_fmu::DESCRIPTION.guid(), Logger::Printf);
    for substeps in [1u32, 10] {
        let count = allocations(&fmu, &[(i::NODES, 128)], substeps);
        assert_eq!(count, 0, "{substeps} internal steps per call: {count} allocations in 200 calls");
    }
}

/// The same with the footprint contact on the default (flat) road.
#[test]
fn a_running_instance_on_the_footprint_steps_without_allocating() {
    let fmu = Fmu::new(fmi2_importer::linked!(ringtire_cdylib), ringtire_fmu::DESCRIPTION.guid(), Logger::Printf);
    for substeps in [1u32, 10] {
        let count = allocations(&fmu, &[(i::NODES, 128), (i::CONTACT, 3)], substeps);
        assert_eq!(count, 0, "footprint, {substeps} internal steps per call: {count} allocations in 200 calls");
    }
}
