//! The quarter car under the time integrator: a tiny step changes nothing it should not, a force
//! jump is an acceleration jump, and the sub-step limit holds at its boundary.

use std::sync::Arc;

use ringtire::dynamics::{Integrator, MAX_SUBSTEPS, Method};
use ringtire_vehicle::{QuarterCar, QuarterCarInputs, QuarterCarParams};

#[path = "../../tests/support/tiny_steps.rs"]
mod tiny_steps;
use tiny_steps::{TINY_STEPS, half_step_of_the_response, max_difference, tiny_step_run};

/// The quarter car through the tiny-step scenario of the ring's tests (its input is the tyre's
/// force on the wheel centre): a tiny step changes none of its outputs beyond round-off, and a 10 N change of
/// the input within it (a force, not a motion: no impulse) moves the outputs by what its
/// earlier arrival explains (measured: 1.00 times the half-step estimate).
#[test]
fn tiny_steps_leave_the_quarter_car_as_it_was() {
    let qc = Arc::new(QuarterCar::new(QuarterCarParams::default()).unwrap());
    let fz = qc.params.static_hub_force();
    let base = QuarterCarInputs { hub_fz: fz + 100.0 };
    let change = QuarterCarInputs { hub_fz: fz + 110.0 };
    type Output = fn(&Integrator<QuarterCar>) -> f64;
    let outputs: [(&str, Output); 3] = [
        ("hubZ", |it| it.outputs().hub_z),
        ("bodyZ", |it| it.outputs().body_z),
        ("bodyAcc", |it| it.outputs().body_acc),
    ];
    for (name, out) in outputs {
        let plain = tiny_step_run(&qc, Method::default(), base, base, None, out);
        let changed = tiny_step_run(&qc, Method::default(), base, change, None, out);
        let peak = plain.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for h in TINY_STEPS {
            let d0 = max_difference(&tiny_step_run(&qc, Method::default(), base, base, Some(h), out), &plain);
            let d1 = max_difference(&tiny_step_run(&qc, Method::default(), base, change, Some(h), out), &changed);
            println!(
                "quarter car {name}, tiny step {h:e} s: changed by {:.2e} of its peak, with the input change {:.2e}",
                d0 / peak,
                d1 / peak
            );
            // Measured: d0 0 to 3.4e-11 of the peak (bound 1.5e-10); d1 1.000 to 1.005 times the
            // half-step estimate (bound 1.2) and 3.4e-6 to 4.7e-5 of the peak (bound 2e-4).
            assert!(d0 < 1.5e-10 * peak, "{name}, {h:e}: {d0:e}");
            assert!(d1 < 1.2 * half_step_of_the_response(&changed, &plain), "{name}, {h:e} with the change: {d1:e}");
            assert!(d1 < 2e-4 * peak, "{name}, {h:e} with the input change: {d1:e}");
        }
    }
}

/// The quarter car driven by a force: a jump of hubFz by dF changes the wheel's acceleration by
/// dF / mu and nothing else.
#[test]
fn a_force_jump_on_the_quarter_car_is_an_acceleration_jump() {
    let p = QuarterCarParams::default();
    let sys = Arc::new(QuarterCar::new(p).unwrap());
    let rest = QuarterCarInputs { hub_fz: p.static_hub_force() };
    let mut it = Integrator::new(sys, Method::default(), 1e-4, rest, 0.0).unwrap();
    for k in 0..100 {
        it.advance(1e-4, &QuarterCarInputs { hub_fz: rest.hub_fz + 50.0 * (k as f64 * 0.1).sin() }).unwrap();
    }
    let before = it.state().clone();
    let df = 10.0;
    it.set_inputs(&QuarterCarInputs { hub_fz: before.inputs.hub_fz + df }).unwrap();
    let st = it.state();
    assert_eq!((st.u.clone(), st.v.clone(), st.a[0]), (before.u.clone(), before.v.clone(), before.a[0]));
    // One division and one addition (measured exact): a few ulp.
    assert!((st.a[1] - before.a[1] - df / p.mu).abs() <= 1e-15 * (df / p.mu));
}

/// The sub-step limit at its boundary: a request of exactly MAX_SUBSTEPS internal steps runs,
/// one more is refused with the reason, and the refused request leaves the state as it was.
#[test]
fn the_sub_step_limit_holds_at_its_boundary() {
    let p = QuarterCarParams::default();
    let sys = Arc::new(QuarterCar::new(p).unwrap());
    let max_step = 1e-6;
    let rest = QuarterCarInputs { hub_fz: p.static_hub_force() + 10.0 };
    let mut it = Integrator::new(sys, Method::default(), max_step, rest, 0.0).unwrap();
    it.advance(MAX_SUBSTEPS * max_step, &rest).unwrap();
    // The time is kept to the ulp (measured exactly 1).
    assert!((it.time() - 1.0).abs() <= 2.0 * f64::EPSILON);
    let before = it.state().clone();
    let e = it.advance((MAX_SUBSTEPS + 1.0) * max_step, &rest).unwrap_err().to_string();
    assert!(e.contains("1.000001e6 sub-steps") && e.contains("more than the 1e6 allowed"), "{e}");
    assert_eq!(it.state(), &before);
}
