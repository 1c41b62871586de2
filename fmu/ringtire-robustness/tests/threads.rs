//! Concurrency: eight RingTire instances stepped in eight threads at once give outputs
//! bit-for-bit identical to the same instances stepped one after another, twenty times over.
//! Any shared mutable state in the FMU (a global cache, a static scratch buffer, a shared
//! logger) would show up as a difference or a data race here.

use std::thread;

use ringtire_fmu::variables::{integer as i, real as r};
use ringtire_robustness::{Instance, RINGTIRE, drive, initialised};

const INSTANCES: usize = 8;
const STEPS: usize = 1500;
const H: f64 = 1e-4;

/// Instance `k`: its own load, damping, base condition and integrator, so that the eight
/// differ in every cached quantity (stationary state, factorisations, contact mode).
fn instance(k: usize) -> Instance {
    let reals = [(r::LOAD, 2000.0 + 150.0 * k as f64), (r::ALPHA_M, 5.0 + k as f64), (r::OMEGA, 20.0 * k as f64)];
    let integers =
        [(i::CONTACT, 1 + (k % 2) as i32), (i::INTEGRATOR, 1 + (k / 4) as i32), (i::NODES, 64 + 16 * k as i32)];
    initialised(&format!("thread{k}"), &reals, &integers).unwrap_or_else(|(s, log)| panic!("instance {k}: {s:?} {log}"))
}

/// Instance `k` from initialisation through the run, with an FMU-state round trip halfway.
fn run(k: usize) -> Vec<[u64; 6]> {
    let mut inst = instance(k);
    let mut out = drive(&mut inst, k, 0.0, H, STEPS / 2);
    let state = {
        let mut s = std::ptr::null_mut();
        assert_eq!(inst.get_fmu_state(Some(&mut s)), ringtire_robustness::Status::Ok);
        s
    };
    let (s, bytes) = inst.serialize(&state);
    assert!(s <= ringtire_robustness::Status::Warning, "serialise: {s:?}");
    let mut restored = std::ptr::null_mut();
    let s = inst.deserialize(&bytes, &mut restored);
    assert!(s <= ringtire_robustness::Status::Warning, "deserialise: {s:?}");
    assert_eq!(inst.set_fmu_state(&restored), ringtire_robustness::Status::Ok);
    out.extend(drive(&mut inst, k, (STEPS / 2) as f64 * H, H, STEPS / 2));
    out
}

#[test]
fn eight_instances_in_eight_threads_match_the_sequential_run_bit_for_bit() {
    let sequential: Vec<Vec<[u64; 6]>> = (0..INSTANCES).map(run).collect();
    // The eight runs differ from each other (otherwise the comparison proves little).
    for k in 1..INSTANCES {
        assert_ne!(sequential[k], sequential[0], "instance {k} repeats instance 0");
    }
    for repetition in 0..20 {
        let parallel: Vec<Vec<[u64; 6]>> = thread::scope(|s| {
            let handles: Vec<_> = (0..INSTANCES).map(|k| s.spawn(move || run(k))).collect();
            handles.into_iter().map(|h| h.join().expect("a thread panicked")).collect()
        });
        for k in 0..INSTANCES {
            if let Some(step) = (0..STEPS).find(|&n| parallel[k][n] != sequential[k][n]) {
                panic!("repetition {repetition}: instance {k} differs from the sequential run at step {step}");
            }
        }
    }
}

/// Instances created, initialised (a Newton solve and a factorisation each), stepped and freed
/// concurrently while others step: none of that touches shared state either.
#[test]
fn instantiating_and_freeing_while_other_threads_step() {
    let reference = run(3);
    thread::scope(|s| {
        let steppers: Vec<_> = (0..2).map(|_| s.spawn(|| run(3))).collect();
        let churn: Vec<_> = (0..4)
            .map(|t| {
                s.spawn(move || {
                    for n in 0..40 {
                        let name = format!("churn{t}-{n}");
                        if n % 2 == 0 {
                            let inst = RINGTIRE.instantiate(&name, n % 4 == 0).expect("instantiate");
                            assert_eq!(inst.reset(), ringtire_robustness::Status::Ok);
                        } else {
                            let reals = [(r::LOAD, 1000.0 + 10.0 * n as f64)];
                            let mut inst = initialised(&name, &reals, &[(i::NODES, 32)])
                                .unwrap_or_else(|(s, log)| panic!("{name}: {s:?} {log}"));
                            let out = drive(&mut inst, t, 0.0, H, 20);
                            assert!(out.iter().flatten().all(|b| f64::from_bits(*b).is_finite()), "{name}");
                        }
                    }
                })
            })
            .collect();
        for h in churn {
            h.join().expect("a churn thread panicked");
        }
        for h in steppers {
            assert!(h.join().expect("a stepping thread panicked") == reference, "a concurrent run differs");
        }
    });
}
