//! The packaged `target/fmu/RingTire.fmu`, imported with the `fmi` crate (not linked): a full
//! life cycle with FMU-state rewinding and (de)serialisation.
//!
//! Build the FMU first: `cargo run -p fmu-build --release`.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use ringtire_fmu::variables::{integer as i, real as r};

fn import() -> Fmi2Import {
    let path = fmu_build::target_dir().join("fmu").join("RingTire.fmu");
    assert!(path.is_file(), "{} not found: run `cargo run -p fmu-build --release` first", path.display());
    let import: Fmi2Import = fmi::import::from_path(&path).expect("FMU unpacks");
    let guid = &fmi::traits::FmiImport::model_description(&import).guid;
    assert_eq!(
        guid,
        &ringtire_fmu::DESCRIPTION.guid(),
        "{} is stale (another GUID): run `cargo run -p fmu-build --release`",
        path.display()
    );
    import
}

const OUTPUTS: [u32; 5] = [r::HUB_FX, r::HUB_FZ, r::BASE_U, r::BASE_W, r::ENERGY];
const H: f64 = 1e-4;

/// Steps k0..k1 with a 150 Hz base force and records the outputs.
fn run<I: CoSimulation + Common>(inst: &mut I, k0: usize, k1: usize) -> Vec<[f64; 5]> {
    (k0..k1)
        .map(|k| {
            let t = k as f64 * H;
            let f = 200.0 * (2.0 * std::f64::consts::PI * 150.0 * (t + H)).sin();
            inst.set_real(&[r::BASE_FZ], &[f]).unwrap();
            inst.do_step(t, H, true).unwrap();
            let mut y = [0.0; 5];
            inst.get_real(&OUTPUTS, &mut y).unwrap();
            y
        })
        .collect()
}

#[test]
fn life_cycle_with_state_rewind_serialisation_and_reset() {
    let import = import();
    let mut inst = import.instantiate_cs("ringtire-test", false, false).expect("instantiate");
    Common::setup_experiment(&mut inst, None, 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    inst.set_real(&[r::ALPHA_M, r::BETA_K], &[20.0, 1e-5]).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    let mut iters = [0];
    inst.get_integer(&[i::NEWTON_ITERATIONS], &mut iters).unwrap();
    assert!(iters[0] > 0);
    let mut at_rest = [0.0; 5];
    inst.get_real(&OUTPUTS, &mut at_rest).unwrap();
    assert_eq!(at_rest[1], 2452.5, "hubFz at rest equals the load");

    let first = run(&mut inst, 0, 500);
    let state = inst.get_fmu_state().expect("get state");
    let bytes = inst.serialize_fmu_state(&state).expect("serialise");
    assert!(!bytes.is_empty());
    let tail = run(&mut inst, 500, 1000);
    // The motion is real: the force reaches the wheel centre.
    let peak = tail.iter().map(|y| (y[1] - 2452.5).abs()).fold(0.0, f64::max);
    assert!(peak > 10.0, "dynamic hub force {peak}");
    assert!(first.iter().chain(&tail).all(|y| y.iter().all(|v| v.is_finite())));

    // Rewind with the snapshot: the same 500 steps reproduce the outputs bit for bit.
    Result::<_, _>::from(inst.set_fmu_state(&state)).expect("set state");
    assert_eq!(run(&mut inst, 500, 1000), tail, "rewound run differs");
    // The same through the serialised bytes.
    let restored = inst.deserialize_fmu_state(&bytes).expect("deserialise");
    Result::<_, _>::from(inst.set_fmu_state(&restored)).expect("set deserialised state");
    assert_eq!(run(&mut inst, 500, 1000), tail, "deserialised run differs");
    // A corrupted buffer is refused.
    let mut corrupt = bytes.clone();
    let mid = corrupt.len() / 2;
    corrupt[mid] ^= 0xff;
    assert!(inst.deserialize_fmu_state(&corrupt).is_err());

    // Reset: back to Instantiated with start values; a second run starts from rest.
    Common::reset(&mut inst).unwrap();
    Common::setup_experiment(&mut inst, None, 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    let mut y = [0.0; 5];
    inst.get_real(&OUTPUTS, &mut y).unwrap();
    assert_eq!(y, at_rest);
    let mut alpha = [1.0];
    inst.get_real(&[r::ALPHA_M], &mut alpha).unwrap();
    assert_eq!(alpha[0], 10.0, "start value after reset");
    inst.do_step(0.0, H, true).unwrap();
    Common::terminate(&mut inst).unwrap();
    // Dropping the instance frees it (fmi2FreeInstance).
}

/// The packaged QuarterCar: at rest it stays at static equilibrium; an extra constant force on
/// the wheel centre (no road under this model alone) accelerates the whole quarter car at
/// dF / (ms + mu) once the suspension transient has died out.
#[test]
fn quarter_car_rests_and_accelerates_as_a_whole() {
    use quarter_car_fmu::variables::real as q;
    let path = fmu_build::target_dir().join("fmu").join("QuarterCar.fmu");
    assert!(path.is_file(), "{} not found: run `cargo run -p fmu-build --release` first", path.display());
    let import: Fmi2Import = fmi::import::from_path(&path).expect("FMU unpacks");
    assert_eq!(
        fmi::traits::FmiImport::model_description(&import).guid,
        quarter_car_fmu::DESCRIPTION.guid(),
        "stale FMU"
    );
    let mut inst = import.instantiate_cs("quarter-car-test", false, false).expect("instantiate");
    Common::setup_experiment(&mut inst, None, 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    let mut y = [0.0; 3];
    for k in 0..1000 {
        inst.do_step(k as f64 * 1e-3, 1e-3, true).unwrap();
    }
    inst.get_real(&[q::HUB_Z, q::BODY_Z, q::BODY_ACC], &mut y).unwrap();
    assert_eq!(y, [0.0; 3], "static equilibrium");
    let df = 250.0;
    for k in 1000..6000 {
        inst.set_real(&[q::HUB_FZ], &[2452.5 + df]).unwrap();
        inst.do_step(k as f64 * 1e-3, 1e-3, true).unwrap();
    }
    inst.get_real(&[q::HUB_Z, q::BODY_Z, q::BODY_ACC], &mut y).unwrap();
    // The free-free pair's only vibration, the relative mode sqrt(ks (1/ms + 1/mu)) = 3.5 Hz at
    // zeta = cs / (2 sqrt(ks ms mu / (ms + mu))) = 0.68, has decayed long before 5 s.
    assert!((y[2] - df / 250.0).abs() < 1e-6, "body acceleration {}", y[2]);
}
