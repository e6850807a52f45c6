//! Closed loops that are not ideal: a plant whose parameters differ from the controller's
//! model, extra friction, a bounded disturbance, and the switching / boundary-layer term.

use iqv_models::yasukawa::{Yasukawa, YasukawaParams};
use iqv_runtime::control::joint::{Gains, GvcWeighting, JointController, Law, Switching};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::sim::{simulate_rk4_with, tracking_error_norm, Plant, Rk4Options, TorqueUpdate};
use iqv_tests::herman::trajectory;

fn gains() -> Gains<3> {
    Gains {
        kd: SVector::repeat(10.0),
        slope: SVector::repeat(15.0),
        kp: SVector::repeat(150.0),
    }
}

/// Largest ‖e‖ over the last 0.5 s of a 3 s run.
fn final_error(
    plant: &Plant<'_, 3, Yasukawa>,
    model: &Yasukawa,
    law: Law,
    switching: Switching<3>,
) -> f64 {
    let mut c = JointController::new(model, trajectory(), law, gains());
    c.switching = switching;
    let opts = Rk4Options {
        log_every: 5e-3,
        torque: TorqueUpdate::ZeroOrderHold,
        ..Rk4Options::new(5e-4)
    };
    let q0 = trajectory().start() + SVector::repeat(0.2);
    let log = simulate_rk4_with(plant, &mut c, q0, SVector::zeros(), 3.0, &opts).unwrap();
    let e = tracking_error_norm(&log, &trajectory());
    let t = log.t();
    e.iter()
        .zip(t)
        .filter(|(_, t)| **t >= 2.5)
        .map(|(e, _)| *e)
        .fold(0.0, f64::max)
}

#[test]
fn every_law_stays_bounded_under_model_mismatch_and_friction() {
    let model = Yasukawa::default();
    // The real arm: 30 % heavier links, a payload-like COM shift, and joint friction the model
    // does not know about.
    let p = YasukawaParams::default();
    let real = Yasukawa::new(YasukawaParams {
        m2: p.m2 * 1.3,
        m3: p.m3 * 1.3,
        cx3: p.cx3 * 1.1,
        ..p
    });
    let plant = Plant::new(&real).with_extra_viscous(SVector::repeat(1.5));
    let classical = final_error(&plant, &model, Law::Classical, Switching::None);
    println!("Classical: max ‖e‖ over 2.5–3 s under mismatch = {classical:.2e} rad");
    // No position term: the unmodelled gravity leaves an offset e ≈ s/Λ, bounded but not small.
    assert!(classical < 0.3, "classical: {classical}");
    for law in [Law::Gvc(GvcWeighting::R1), Law::Nqv, Law::Ngvc] {
        let e = final_error(&plant, &model, law, Switching::None);
        println!("{law:?}: max ‖e‖ over 2.5–3 s under mismatch = {e:.2e} rad");
        assert!(
            e < 0.6 * classical,
            "{law:?}: {e} (the k_P e term should cut the offset)"
        );
    }
}

#[test]
fn switching_term_rejects_a_bounded_disturbance() {
    let model = Yasukawa::default();
    let d = |t: f64| SVector::from([8.0 * (3.0 * t).sin(), -10.0, 6.0 * (5.0 * t).cos()]);
    let plant = Plant::new(&model).with_disturbance(&d);
    let law = Law::Gvc(GvcWeighting::R1);
    let none = final_error(&plant, &model, law, Switching::None);
    let sat = final_error(
        &plant,
        &model,
        law,
        Switching::Saturation {
            gain: SVector::repeat(15.0),
            width: SVector::repeat(0.02),
        },
    );
    let sign = final_error(
        &plant,
        &model,
        law,
        Switching::Sign {
            gain: SVector::repeat(15.0),
        },
    );
    println!("disturbance: max ‖e‖ late: none {none:.2e}, sat {sat:.2e}, sign {sign:.2e}");
    assert!(
        sat < 0.5 * none,
        "the boundary layer should shrink the error"
    );
    assert!(
        sign < 0.5 * none,
        "the switching term should shrink the error"
    );
}
