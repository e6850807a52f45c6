//! Issue 14, "errors that say where and keep what was done", written as the user hit it.

use std::error::Error;

use iqv_models::{slider_crank::SliderCrank, ur5};
use iqv_runtime::constrained::SingularConfiguration;
use iqv_runtime::control::fung::{FungController, FungGains};
use iqv_runtime::control::joint::{Gains, GvcWeighting, JointController, Law};
use iqv_runtime::control::{ControlError, Index};
use iqv_runtime::factor::NotPositiveDefinite;
use iqv_runtime::kinematics::UnknownFrame;
use iqv_runtime::nalgebra::{SVector, Vector1, Vector2};
use iqv_runtime::sim::dae::{simulate_constrained, DaeOptions};
use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options, SimError};
use iqv_runtime::smc::{InvalidGain, RecordError};
use iqv_runtime::trajectory::{Quintic, SetPoint, TrajectoryError};

/// Every public error type goes into `Box<dyn Error>` with `?`.
#[test]
fn every_error_type_converts_with_question_mark() {
    fn fails<E: Error + 'static>(e: E) -> Result<(), Box<dyn Error>> {
        Err(e)?;
        Ok(())
    }
    let errors: Vec<Box<dyn Error>> = vec![
        fails(ControlError::Singular {
            quantity: "J M⁻¹ Jᵀ",
            index: Index::Pivot(1),
            value: 3.2e-19,
        })
        .unwrap_err(),
        fails(TrajectoryError::NonFinite).unwrap_err(),
        fails(NotPositiveDefinite {
            joint: 3,
            value: -1.0,
        })
        .unwrap_err(),
        fails(SingularConfiguration {
            det: 0.0,
            scale: 1.0,
        })
        .unwrap_err(),
        fails(UnknownFrame(9)).unwrap_err(),
        fails(SimError::InvalidStep { dt: 0.0 }).unwrap_err(),
        fails(InvalidGain("k")).unwrap_err(),
        fails(RecordError::Full).unwrap_err(),
    ];
    for e in &errors {
        assert!(!e.to_string().is_empty());
    }
    // A trajectory constructor with `?` in a `Box<dyn Error>` function.
    let quintic = || -> Result<Quintic<1>, Box<dyn Error>> {
        Ok(Quintic::new(SVector::zeros(), SVector::repeat(1.0), -1.0)?)
    };
    assert!(quintic().is_err());
    // The pivot inside a controller error is its source.
    let e = ControlError::from(NotPositiveDefinite {
        joint: 2,
        value: -0.5,
    });
    assert!(e.source().unwrap().to_string().contains("joint 2"));
}

/// Every public error type of the runtime implements `core::error::Error` (checked at compile
/// time: a type without the impl does not build).
#[test]
fn every_public_error_type_implements_core_error() {
    fn is_error<E: core::error::Error + Send + Sync + 'static>() {}
    is_error::<ControlError>();
    is_error::<NotPositiveDefinite>();
    is_error::<SingularConfiguration>();
    is_error::<UnknownFrame>();
    is_error::<TrajectoryError>();
    is_error::<SimError>();
    is_error::<iqv_runtime::sim::SimFailure>();
    is_error::<InvalidGain>();
    is_error::<RecordError>();
    is_error::<iqv_runtime::identify::IdentifyError>();
    is_error::<iqv_runtime::excitation::ExcitationError>();
    is_error::<iqv_runtime::physical::NonPhysicalParameters>();
    // And the Display of a located error names the matrix, the pivot and its value.
    let e = ControlError::Singular {
        quantity: "J M⁻¹ Jᵀ",
        index: Index::Pivot(1),
        value: 3.2e-19,
    };
    assert_eq!(e.to_string(), "singular J M⁻¹ Jᵀ: pivot 1 is 3.2e-19");
}

/// Fung & Chang's controller on the slider-crank: at the dead point (rod perpendicular to the
/// guide, φ = π/2) the reduced map does not exist, and the error says so with `det Φ_p`; a NaN
/// applied force names its coordinate.
#[test]
fn the_fung_controller_names_the_dead_point_and_the_bad_force() {
    let m = SliderCrank::default();
    let gains = FungGains {
        slope: Vector1::new(5.0),
        alpha: 1.0,
        k: 1.0,
        lambda_d: Vector1::new(-15.0),
    };
    let ctl = FungController::<2, 1, 1, _, _>::new(&m, SetPoint::new(Vector1::new(5.76)), gains);
    let dead = Vector2::new(std::f64::consts::FRAC_PI_2, 0.3);
    let z = Vector2::zeros();
    let e = ctl.step(0.0, &dead, &z, &z).map(|_| ()).unwrap_err();
    assert!(
        matches!(
            e,
            ControlError::Singular {
                quantity: "Φ_p at a dead point; det Φ_p",
                index: Index::Scalar,
                value
            } if value.abs() < 1e-12
        ),
        "{e:?}"
    );
    let text = e.to_string();
    println!("{text}");
    assert!(
        text.starts_with("singular Φ_p at a dead point; det Φ_p = "),
        "{text}"
    );
    // Off the dead point the step works; a NaN applied force is reported at its coordinate.
    let q = Vector2::new(-0.3, 4.712);
    assert!(ctl.step(0.0, &q, &z, &z).is_ok());
    let e = ctl
        .step(0.0, &q, &z, &Vector2::new(0.0, f64::NAN))
        .map(|_| ())
        .unwrap_err();
    assert!(
        matches!(e, ControlError::NonFiniteValue { quantity: "applied forces Q_A", index: Index::Joint(1), value } if value.is_nan()),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "non-finite applied forces Q_A at joint 1 (NaN)"
    );
}

/// The user's run: equal gains on every joint of a UR arm (wrist inertia 10⁴ below the
/// shoulder's) at a 1 ms sample time. It diverges; the error says when, which quantity and
/// which joint, and the log up to the failure comes back.
#[test]
fn a_diverging_run_says_where_and_keeps_the_log() {
    let model = ur5::Ur5::default();
    let start = SVector::<f64, 6>::from([0.0, -1.2, 1.0, -1.2, -1.5, 0.0]);
    let goal = start + SVector::repeat(0.5);
    let traj = Quintic::new(start, goal, 1.0).unwrap();
    let gains = Gains {
        kd: SVector::repeat(100.0),
        slope: SVector::repeat(20.0),
        kp: SVector::repeat(100.0),
    };
    let mut ctl = JointController::new(&model, traj, Law::Gvc(GvcWeighting::R1), gains);
    let plant = Plant::new(&model);
    let opts = Rk4Options {
        log_every: 0.0,
        ..Rk4Options::new(1e-3)
    };
    let failure = simulate_rk4_with(&plant, &mut ctl, start, SVector::zeros(), 1.0, &opts)
        .expect_err("equal gains on a 10⁴ inertia spread diverge at 1 ms");
    let t = failure.time().expect("a run-time failure has a time");
    assert!(t > 0.0 && t < 1.0, "{failure}");
    // Where: a joint index and the quantity.
    let (quantity, index) = match failure.error {
        SimError::NonFinite {
            quantity, index, ..
        } => (quantity, index),
        SimError::Control {
            error:
                ControlError::NonFiniteValue {
                    quantity,
                    index: Index::Joint(index),
                    ..
                },
            ..
        } => (quantity, index),
        SimError::Control {
            error: ControlError::NotPositiveDefinite(p),
            ..
        } => ("pivot", p.joint),
        other => panic!("no location in {other:?}"),
    };
    println!("diverged: {failure}");
    assert!(index < 6, "{quantity} {index}");
    assert!(failure.to_string().contains("joint"), "{failure}");
    // What was done: every step up to the failure is logged.
    let log = &failure.log;
    assert!(log.len() >= 2, "{}", log.len());
    let last = *log.t().last().unwrap();
    assert!(
        last < t && t - last <= 1e-3 + 1e-12,
        "last row {last}, failure {t}"
    );
    assert!(log.q::<6>(0).unwrap() == start);
}

/// The controller names the joint and the torque term that is not finite.
#[test]
fn a_non_finite_torque_names_the_joint_and_term() {
    let model = ur5::Ur5::default();
    let q = SVector::<f64, 6>::from([0.0, -1.2, 1.0, -1.2, -1.5, 0.0]);
    let traj = Quintic::new(q, q, 1.0).unwrap();
    let mut gains = Gains {
        kd: SVector::repeat(1.0),
        slope: SVector::repeat(1.0),
        kp: SVector::repeat(1.0),
    };
    gains.kp[4] = f64::INFINITY;
    let mut ctl = JointController::new(&model, traj, Law::Nqv, gains);
    let qd = SVector::repeat(0.0);
    let q1 = q + SVector::repeat(0.1);
    match ctl.step(0.5, &q1, &qd) {
        Err(ControlError::NonFiniteValue {
            quantity, index, ..
        }) => {
            assert_eq!(index, Index::Joint(4));
            assert!(quantity.contains("feedback"), "{quantity}");
        }
        other => panic!("{other:?}"),
    }
    // A NaN input names the input and its joint.
    let mut bad = q;
    bad[2] = f64::NAN;
    assert!(matches!(
        ctl.step(0.0, &bad, &qd),
        Err(ControlError::NonFiniteValue {
            quantity: "q",
            index: Index::Joint(2),
            ..
        })
    ));
}

/// The constrained simulator logs in seconds and writes CSV like the other one.
#[test]
fn the_constrained_log_has_csv_and_seconds() {
    let m = SliderCrank::default();
    let q = Vector2::new(0.3, 4.712);
    let q = iqv_runtime::constrained::solve_dependent::<2, 1, _>(&m, &q, 1e-13, 20).unwrap();
    let mut passive = |_: f64, _: &Vector2<f64>, _: &Vector2<f64>| Ok(Vector2::zeros());
    let opts = DaeOptions {
        dt: 1e-3,
        log_every: 0.01,
        ..DaeOptions::default()
    };
    let log =
        simulate_constrained::<2, 1, _>(&m, &mut passive, q, Vector2::zeros(), 0.1, &opts).unwrap();
    assert_eq!(log.t.len(), 11, "{:?}", log.t);
    let csv = log.to_csv_string();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,q1,q2,qd1,qd2,u1,u2,lambda1,phi_drift,velocity_drift"
    );
    let row: Vec<f64> = lines
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(row[0], log.t[1]);
    assert_eq!(row[1], log.q[1][0]);
    assert_eq!(csv.lines().count(), 12);
    let dir = std::env::temp_dir().join(format!("iqv_dae_csv_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dae.csv");
    log.write_csv(&path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), csv);
    std::fs::remove_dir_all(&dir).unwrap();
}
