//! The controllers in single precision (issue 15, I5): each law, generic over the scalar, gives
//! on an `f32` model the torque it gives on the `f64` model, to the rounding of `f32`.
//!
//! The `f32` models here are hand-written: [`Single`] wraps a generated `f64` model and rounds
//! each of its results to `f32` (inputs are widened exactly). The laws' own arithmetic then runs
//! in `f32`, which is what these tests measure; the generated `f32` models are tested elsewhere.

use iqv_models::planar2::Planar2;
use iqv_models::puma560::Puma560;
use iqv_models::slider_crank::SliderCrank;
use iqv_runtime::constrained::solve_dependent;
use iqv_runtime::control::fung::{self, Actuation, FungController, FungGains};
use iqv_runtime::control::gains::{
    boundary_layer, disturbance_bound, joint_gains, task_gains, Design,
};
use iqv_runtime::control::joint::{Form, GvcWeighting, JointController, Law, Ordering, Switching};
use iqv_runtime::control::operational::{
    Direct, Inverse, PoseQuintic, Rounded, TaskController, TaskFromJoints,
};
use iqv_runtime::control::{ControlError, Controller, Index};
use iqv_runtime::nalgebra::{SMatrix, SVector, Vector1, Vector2};
use iqv_runtime::trajectory::{Quintic, SetPoint, Trajectory};
use iqv_runtime::{CoriolisMatrix, Dynamics, Factorizations, Ldlt, MassMatrixDot, Real, TaskMap};
use iqv_tests::rng::Rng;

mod f32_single;
use f32_single::{on_grid, round_ldlt, Single, SingleMap};

const LAWS: [Law; 5] = [
    Law::Classical,
    Law::Gvc(GvcWeighting::R1),
    Law::Gvc(GvcWeighting::R2),
    Law::Nqv,
    Law::Ngvc,
];

/// `‖a − b‖∞ / ‖b‖∞` (with `‖b‖∞` at least 1e-3 of `scale`, so a torque near zero is compared
/// with the torques of the state around it).
fn relative<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>, scale: f64) -> f64 {
    (a - b).amax() / b.amax().max(1e-3 * scale)
}

/// Every law and form, with gains from a design and a boundary layer, on `M` in `f32` and
/// `f64`: the same torque to `tol` relative, over random states along a random trajectory.
fn joint_laws_agree<const N: usize, M>(model: &str, tol: f64)
where
    M: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N> + Default,
{
    let (m64, m32) = (M::default(), Single(M::default()));
    let mut rng = Rng::new(0xf32 + model.len() as u64);
    let design = Design::new(30.0, 0.8);
    let mut worst = 0.0_f64;
    for law in LAWS {
        for form in [Form::Torque, Form::QuasiVelocity] {
            for _ in 0..20 {
                let start: SVector<f64, N> = rng.svector(-1.5, 1.5);
                let traj = Quintic::new(start, rng.svector(-1.5, 1.5), 1.0).unwrap();
                let q_ref = start.map(f32::of).map(Real::wide);
                let d = disturbance_bound(&m64, &q_ref, 0.2, &SVector::repeat(3.0)).unwrap();
                let mut c64 =
                    JointController::from_design(&m64, traj, law, &q_ref, &design, Some((&d, 0.5)))
                        .unwrap();
                let (q_ref32, d32) = (q_ref.map(f32::of), d.map(f32::of));
                let mut c32 = JointController::from_design(
                    &m32,
                    traj,
                    law,
                    &q_ref32,
                    &design,
                    Some((&d32, 0.5)),
                )
                .unwrap();
                c64.form = form;
                c32.form = form;
                // The states are f32 values, so both controllers see the same inputs.
                let (q, qd, _) = rng.state::<N>();
                let (q, qd) = (
                    q.map(f32::of).map(Real::wide),
                    qd.map(f32::of).map(Real::wide),
                );
                let t = rng.uniform(0.0, 1.2);
                let a = c32.torque(t, &q, &qd).unwrap();
                let b = c64.torque(t, &q, &qd).unwrap();
                let scale = m64.gravity(&q).amax().max(1.0);
                let err = relative(&a, &b, scale);
                worst = worst.max(err);
                assert!(err < tol, "{model} {law:?} {form:?}: {a} vs {b} ({err:e})");
                // The f32 step itself, without the f64 boundary, is the same computation.
                let direct = c32.step(t, &q.map(f32::of), &qd.map(f32::of)).unwrap();
                assert_eq!(direct.map(Real::wide), a);
                // The diagnostics are the f32 quantities, widened.
                assert_eq!(c32.last().tau, direct);
                let mut lyapunov = f64::NAN;
                c32.diagnostics(&mut |name, v| {
                    if name == "lyapunov" {
                        lyapunov = v;
                    }
                });
                assert_eq!(lyapunov, c32.last().lyapunov.wide());
            }
        }
    }
    eprintln!("{model}: worst relative torque difference f32 vs f64 {worst:e}");
    // Not zero: the laws' arithmetic really ran in f32.
    assert!(worst > 0.0);
}

#[test]
fn joint_laws_in_f32_match_f64_on_planar2() {
    joint_laws_agree::<2, Planar2>("planar2", 1e-4);
}

#[test]
fn joint_laws_in_f32_match_f64_on_puma560() {
    joint_laws_agree::<6, Puma560>("puma560", 1e-4);
}

/// The gain design in `f32` is the `f64` design rounded (to a few ulps: the model's `M` is
/// rounded before the factorization), for every law and both orderings.
#[test]
fn gains_in_f32_match_f64() {
    let (m64, m32) = (Puma560::default(), Single(Puma560::default()));
    let q = SVector::from([0.1f32, -0.6, 0.5, 0.2, 0.4, -0.3]);
    let design = Design::for_sample_time(1e-3);
    let close = |a: &SVector<f32, 6>, b: &SVector<f64, 6>| {
        let a = a.map(Real::wide);
        (a - b).amax() <= 1e-4 * b.amax()
    };
    for law in LAWS {
        for ordering in [Ordering::FromBase, Ordering::FromTip] {
            let g32 = joint_gains(&m32, law, ordering, &q, &design).unwrap();
            let g64 = joint_gains(&m64, law, ordering, &q.map(Real::wide), &design).unwrap();
            assert!(close(&g32.kd, &g64.kd), "{law:?} {ordering:?} kd");
            assert!(close(&g32.kp, &g64.kp), "{law:?} {ordering:?} kp");
            assert_eq!(
                g32.slope.map(Real::wide),
                g64.slope.map(|x| f64::from(f32::of(x)))
            );
            // The f64 gains rounded are the same gains, to rounding.
            let cast = g64.cast::<f32>();
            assert!(close(&cast.kd, &g64.kd) && close(&cast.kp, &g64.kp));
        }
        let d = SVector::repeat(2.0f32);
        let s32 = boundary_layer(&m32, law, &q, &design, &d, 0.5).unwrap();
        let s64 = boundary_layer(
            &m64,
            law,
            &q.map(Real::wide),
            &design,
            &d.map(Real::wide),
            0.5,
        )
        .unwrap();
        match (s32, s64) {
            (
                Switching::Saturation { gain: g, width: w },
                Switching::Saturation {
                    gain: g64,
                    width: w64,
                },
            ) => {
                assert!(close(&g, &g64) && close(&w, &w64), "{law:?}");
                assert_eq!(
                    s64.cast::<f32>(),
                    Switching::Saturation {
                        gain: g64.map(f32::of),
                        width: w64.map(f32::of)
                    }
                );
            }
            other => panic!("{other:?}"),
        }
    }
}

/// Failures in `f32` are the same errors, with the exact `f32` value widened into the error.
#[test]
fn f32_errors_name_the_quantity_and_keep_the_value() {
    let m32 = Single(Planar2::default());
    let q = SVector::from([0.2f32, 0.4]);
    let design = Design::new(30.0, 1.0);
    let mut c = JointController::from_design(
        &m32,
        iqv_runtime::trajectory::SetPoint::new(SVector::from([0.5, 0.0])),
        Law::Ngvc,
        &q,
        &design,
        None,
    )
    .unwrap();
    // 1e39 is finite in f64 and infinite in f32: the boundary's rounding is checked.
    let e = c
        .torque(0.0, &SVector::from([0.0, 1e39]), &SVector::zeros())
        .unwrap_err();
    assert_eq!(
        e,
        ControlError::NonFiniteValue {
            quantity: "q",
            index: Index::Joint(1),
            value: f64::INFINITY
        }
    );
    let e = c
        .step(0.0, &q, &SVector::from([f32::NAN, 0.0]))
        .unwrap_err();
    assert!(matches!(
        e,
        ControlError::NonFiniteValue { quantity: "qd", index: Index::Joint(0), value } if value.is_nan()
    ));
    // An indefinite "inertia" (negative masses) is reported at its pivot.
    let bad = Single(
        Planar2::default().with_params(iqv_models::planar2::Planar2Params {
            m1: -1.0,
            m2: -1.0,
            ..Default::default()
        }),
    );
    let e = joint_gains(&bad, Law::Classical, Ordering::FromBase, &q, &design).unwrap_err();
    assert!(
        matches!(e, ControlError::NotPositiveDefinite(p) if p.joint == 0 && p.value < 0.0),
        "{e:?}"
    );
}

/// The operational-space laws on the PUMA's flange pose (position and orientation, so the
/// orientation error runs through `so3` in `f32`), both pseudo-inverses, with the reference
/// from the joints (in `f32` through the `f32` map) and a task-space move ([`Rounded`]).
#[test]
fn task_laws_in_f32_match_f64_on_puma560() {
    let (m64, m32) = (Puma560::default(), Single(Puma560::default()));
    let (map64, map32) = (m64.flange(), SingleMap(m64.flange()));
    let q_ref = on_grid(SVector::from([0.1, -0.6, 0.5, 0.2, 0.4, -0.3]));
    let design = Design::new(30.0, 0.8);
    let mut rng = Rng::new(0x7a5c);
    let mut worst = 0.0_f64;
    for law in LAWS {
        let g64 = task_gains(&m64, &map64, law, &q_ref, &design, 1e-4).unwrap();
        let g32 = task_gains(&m32, &map32, law, &q_ref.map(f32::of), &design, 1e-4).unwrap();
        assert_eq!(g32.damping, 1e-4f32);
        let joints = Quintic::new(q_ref, q_ref + SVector::repeat(0.3), 1.0).unwrap();
        let goal = map64.value(&(q_ref + SVector::repeat(0.2)));
        let pose = PoseQuintic::new(&map64, map64.value(&q_ref), goal, 1.0).unwrap();
        for inverse in [Inverse::Left, Inverse::Right] {
            for _ in 0..10 {
                let q = on_grid(q_ref + rng.svector(-0.2, 0.2));
                let qd = on_grid(rng.svector(-1.0, 1.0));
                let t = rng.uniform(0.0, 1.2);
                let mut a64 = TaskController::new(
                    &m64,
                    map64,
                    TaskFromJoints::<6, _, _> { joints, map: map64 },
                    law,
                    g64,
                );
                let mut a32 = TaskController::new(
                    &m32,
                    map32,
                    TaskFromJoints::<6, _, _> { joints, map: map32 },
                    law,
                    g32,
                );
                let mut b64 = TaskController::new(&m64, map64, pose, law, g64);
                let mut b32 = TaskController::new(&m32, map32, Rounded(pose), law, g32);
                (a64.inverse, a32.inverse, b64.inverse, b32.inverse) =
                    (inverse, inverse, inverse, inverse);
                let scale = m64.gravity(&q).amax().max(1.0);
                for (x, y) in [
                    (a32.torque(t, &q, &qd), a64.torque(t, &q, &qd)),
                    (b32.torque(t, &q, &qd), b64.torque(t, &q, &qd)),
                ] {
                    let (x, y) = (x.unwrap(), y.unwrap());
                    let err = relative(&x, &y, scale);
                    worst = worst.max(err);
                    assert!(err < 1e-4, "{law:?} {inverse:?}: {x} vs {y} ({err:e})");
                }
                assert_eq!(
                    b32.last().tau.map(Real::wide),
                    b32.torque(t, &q, &qd).unwrap()
                );
            }
        }
    }
    eprintln!("puma560 flange: worst relative torque difference f32 vs f64 {worst:e}");
    assert!(worst > 0.0);
    // A task-space move used directly, rounded for the f32 controller.
    let line = Rounded(Direct(SetPoint::new(map64.value(&q_ref))));
    let g32 = task_gains(&m32, &map32, Law::Ngvc, &q_ref.map(f32::of), &design, 1e-4).unwrap();
    let mut c = TaskController::new(&m32, map32, line, Law::Ngvc, g32);
    let tau = c.torque(0.0, &q_ref, &SVector::zeros()).unwrap();
    let g = m64.gravity(&q_ref);
    // At rest on the reference: the torque is gravity (the errors are rounding only).
    assert!((tau - g).amax() < 1e-4 * g.amax(), "{tau} vs {g}");
}

/// Fung & Chang's law on the slider-crank in `f32`: the same input and multiplier as in `f64`
/// for each actuation (the declared one is an error in both: the crank declares both
/// coordinates), with `sgn` and a boundary layer.
#[test]
fn fung_law_in_f32_matches_f64_on_the_slider_crank() {
    let (m64, m32) = (SliderCrank::default(), Single(SliderCrank::default()));
    let gains = FungGains {
        slope: Vector1::new(5.0),
        alpha: 1.0,
        k: 1.0,
        lambda_d: Vector1::new(-15.0),
    };
    let target = SetPoint::new(Vector1::new(5.76));
    let mut worst = 0.0_f64;
    for actuation in [
        Actuation::AllCoordinates,
        Actuation::Independent,
        Actuation::Declared,
    ] {
        for switching in [
            fung::Switching::Sign,
            fung::Switching::Saturation { width: 0.01 },
        ] {
            let mut c64 = FungController::<2, 1, 1, _, _>::new(&m64, target, gains);
            let mut c32 =
                FungController::<2, 1, 1, _, _, f32>::new(&m32, target, gains.cast::<f32>());
            assert_eq!(c32.actuation, Actuation::AllCoordinates);
            (c64.actuation, c32.actuation) = (actuation, actuation);
            (c64.switching, c32.switching) = (switching, switching);
            for k in 0..10 {
                let theta = 4.0 + 0.1 * f64::from(k);
                let q = solve_dependent::<2, 1, _>(&m64, &Vector2::new(-0.3, theta), 1e-14, 50)
                    .unwrap();
                let (q, qd) = (
                    on_grid(q),
                    on_grid(Vector2::new(0.4, -1.0 + 0.2 * f64::from(k))),
                );
                let t = 0.01 * f64::from(k);
                let a = c32.step(t, &q.map(f32::of), &qd.map(f32::of), &SVector::zeros());
                let b = c64.step(t, &q, &qd, &SVector::zeros());
                match (a, b) {
                    (Ok(a), Ok(b)) => {
                        let err = relative(&a.u.map(Real::wide), &b.u, 1.0).max(relative(
                            &a.lambda.map(Real::wide),
                            &b.lambda,
                            1.0,
                        ));
                        worst = worst.max(err);
                        assert!(err < 1e-4, "{actuation:?} {switching:?}: {a:?} vs {b:?}");
                        // e = θ − θ_d, both rounded to f32 first (the reference is cast).
                        assert_eq!(a.e[0], f32::of(q[1]) - f32::of(5.76));
                    }
                    (Err(a), Err(b)) => {
                        assert_eq!(actuation, Actuation::Declared);
                        assert_eq!(a, b);
                    }
                    other => panic!("{actuation:?} {switching:?}: {other:?}"),
                }
            }
        }
    }
    eprintln!("slider-crank: worst relative difference f32 vs f64 {worst:e}");
    assert!(worst > 0.0);
}

/// The configuration-space observer task of `smc` (the equivalent-control observer and the
/// sliding law) in `f32` on the Yasukawa arm: fed the same sequence of samples as in `f64`,
/// every law, discretization and a torque limit give the same torques, sample after sample
/// (the observer's state carries the rounding along).
#[test]
fn configuration_task_in_f32_matches_f64_on_yasukawa() {
    use iqv_models::yasukawa::Yasukawa;
    use iqv_runtime::smc::{
        ConfigurationController, ConfigurationTask, Convergence, Discretization, Limits, Observer,
        SlidingLaw,
    };
    fn task<S: Real>(
        convergence: Convergence<3, S>,
        kind: Discretization,
        limit: Option<f64>,
    ) -> ConfigurationTask<3, S> {
        let mut law = SlidingLaw::new(convergence).unwrap();
        if let Some(max) = limit {
            law = law.with_limits(Limits::symmetric(SVector::repeat(S::of(max))).unwrap());
        }
        let observer = Observer::new(SVector::repeat(S::of(200.0)), kind).unwrap();
        ConfigurationTask::new(SVector::repeat(S::of(10.0)), law, observer).unwrap()
    }
    let (m64, m32) = (Yasukawa::default(), Single(Yasukawa::default()));
    let laws: [Convergence<3>; 5] = [
        Convergence::Linear { rho: 25.0 },
        Convergence::LinearPlusSign {
            rho: 25.0,
            rho1: 0.5,
        },
        Convergence::Power {
            rho: 25.0,
            eta: 0.5,
        },
        Convergence::Relay {
            gain: SVector::repeat(40.0),
        },
        Convergence::UnitVector {
            gain: SVector::repeat(40.0),
        },
    ];
    let cast = |c: &Convergence<3>| -> Convergence<3, f32> {
        match *c {
            Convergence::Linear { rho } => Convergence::Linear { rho: f32::of(rho) },
            Convergence::LinearPlusSign { rho, rho1 } => Convergence::LinearPlusSign {
                rho: f32::of(rho),
                rho1: f32::of(rho1),
            },
            Convergence::Power { rho, eta } => Convergence::Power {
                rho: f32::of(rho),
                eta: f32::of(eta),
            },
            Convergence::Relay { gain } => Convergence::Relay {
                gain: gain.map(f32::of),
            },
            Convergence::UnitVector { gain } => Convergence::UnitVector {
                gain: gain.map(f32::of),
            },
        }
    };
    let goal = SetPoint::new(SVector::from([0.3, 0.2, 0.9]));
    let mut worst = 0.0_f64;
    for law in &laws {
        for kind in [
            Discretization::ExplicitStep,
            Discretization::ZeroOrderHold,
            Discretization::FilteredDifference,
        ] {
            for limit in [None, Some(30.0)] {
                let mut c64 = ConfigurationController::new(&m64, goal, task(*law, kind, limit));
                let mut c32 =
                    ConfigurationController::new(&m32, goal, task(cast(law), kind, limit));
                let mut rng = Rng::new(0x5c);
                for k in 0..50 {
                    let t = 1e-3 * f64::from(k);
                    // A path near the start (continuous enough for the observer).
                    let q = on_grid(
                        SVector::from([0.0, 0.3, 0.8]) * (1.0 - t) + rng.svector(-1e-3, 1e-3),
                    );
                    let qd = on_grid(SVector::from([0.5, -0.2, 0.1]) + rng.svector(-1e-2, 1e-2));
                    let a = c32.torque(t, &q, &qd).unwrap();
                    let b = c64.torque(t, &q, &qd).unwrap();
                    let scale = m64.gravity(&q).amax().max(1.0);
                    let err = relative(&a, &b, scale);
                    worst = worst.max(err);
                    assert!(
                        err < 1e-4,
                        "{law:?} {kind:?} {limit:?} sample {k}: {a} vs {b}"
                    );
                    assert_eq!(c32.task.last().torque.map(Real::wide), a);
                }
            }
        }
    }
    eprintln!("yasukawa configuration task: worst relative difference f32 vs f64 {worst:e}");
    assert!(worst > 0.0);
}

/// The operational-space observer task of `smc` with a null-space posture in `f32` on the
/// Yasukawa tool position: the same torques as in `f64` over a sequence of samples (the
/// projection's LDLᵀ inverses and the posture's bias terms in `f32`).
#[test]
fn operational_task_in_f32_matches_f64_on_yasukawa() {
    use iqv_models::yasukawa::Yasukawa;
    use iqv_runtime::smc::{
        Convergence, Discretization, Observer, OperationalController, OperationalTask, Posture,
        SlidingLaw,
    };
    fn task<S: Real>() -> OperationalTask<3, 3, S> {
        OperationalTask::new(
            SVector::repeat(S::of(10.0)),
            SlidingLaw::new(Convergence::Linear { rho: S::of(25.0) }).unwrap(),
            Observer::new(SVector::repeat(S::of(200.0)), Discretization::ZeroOrderHold).unwrap(),
        )
        .unwrap()
    }
    let (m64, m32) = (Yasukawa::default(), Single(Yasukawa::default()));
    let (map64, map32) = (m64.position(), SingleMap(m64.position()));
    let q0 = on_grid(SVector::from([0.0, 0.3, 0.8]));
    let goal = map64.value(&q0) + SVector::from([0.05, 0.0, 0.0]);
    let gains = (SVector::repeat(25.0), SVector::repeat(10.0));
    let p64 = Posture::new(SetPoint::new(q0), gains.0, gains.1).unwrap();
    let p32 = Posture::new(
        SetPoint::new(q0),
        gains.0.map(f32::of),
        gains.1.map(f32::of),
    )
    .unwrap();
    let line = Direct(SetPoint::new(goal));
    let mut c64 = OperationalController::new(&m64, map64, line, p64, task());
    let mut c32 = OperationalController::new(&m32, map32, Rounded(line), p32, task());
    let mut rng = Rng::new(0x0b5);
    let mut worst = 0.0_f64;
    for k in 0..50 {
        let t = 1e-3 * f64::from(k);
        let q = on_grid(q0 + rng.svector(-1e-3, 1e-3));
        let qd = on_grid(rng.svector(-1e-2, 1e-2));
        let a = c32.torque(t, &q, &qd).unwrap();
        let b = c64.torque(t, &q, &qd).unwrap();
        let err = relative(&a, &b, m64.gravity(&q).amax().max(1.0));
        worst = worst.max(err);
        assert!(err < 1e-4, "sample {k}: {a} vs {b} ({err:e})");
    }
    eprintln!("yasukawa operational task: worst relative difference f32 vs f64 {worst:e}");
    assert!(worst > 0.0);
    assert!(c32.task.null_space_leak() < 1e-4);
}

/// The projection of `smc` (23)/(25) in `f32`, from an inverted `A_n` and from its `L N Lᵀ`
/// factor (no inverse), against `f64` for the PUMA's flange position (3 rows, so the null
/// space is 3-D): the task inertia and the null-space projector to `f32` rounding, and `Φ Γ`
/// as small as `f32` allows.
#[test]
fn task_projection_in_f32_matches_f64_on_puma560() {
    use iqv_runtime::smc::factored::project_with_factor;
    use iqv_runtime::smc::project;
    let m64 = Puma560::default();
    let map = m64.flange();
    let mut rng = Rng::new(0x9a0);
    fn close<const R: usize, const C: usize>(
        a: &SMatrix<f32, R, C>,
        b: &SMatrix<f64, R, C>,
    ) -> f64 {
        (a.map(Real::wide) - b).amax() / b.amax()
    }
    let mut worst = 0.0_f64;
    for _ in 0..20 {
        let q = on_grid(SVector::from([0.1, -0.6, 0.5, 0.2, 0.4, -0.3]) + rng.svector(-0.3, 0.3));
        let a = m64.mass_matrix(&q);
        let j: SMatrix<f64, 3, 6> = map.jacobian(&q).fixed_rows::<3>(0).into_owned();
        let p64 = project(&a, &j).unwrap();
        let p32 = project(&a.map(f32::of), &j.map(f32::of)).unwrap();
        let mut f = Ldlt::default();
        m64.ldlt_from_base_into(&a, &mut f).unwrap();
        let t32 = project_with_factor(&round_ldlt(&f), &j.map(f32::of)).unwrap();
        for err in [
            close(&p32.inertia, &p64.inertia),
            close(&p32.null_space, &p64.null_space),
            close(&t32.inertia, &p64.inertia),
            close(&t32.null_space, &p64.null_space),
        ] {
            worst = worst.max(err);
            assert!(err < 1e-4, "{err:e}");
        }
        assert!((j.map(f32::of) * p32.null_space).amax() < 1e-5);
    }
    eprintln!("puma560 projection: worst relative difference f32 vs f64 {worst:e}");
    assert!(worst > 0.0);
}

/// The precision boundary in a closed loop: an `f32` controller on the `f64` plant (the study's
/// setup) tracks a PUMA move as the `f64` controller does, for each law: the trajectories agree
/// to far below the tracking error itself.
#[test]
fn an_f32_controller_closes_the_loop_on_the_f64_plant() {
    use iqv_runtime::sim::{simulate_rk4, Plant};
    let (m64, m32) = (Puma560::default(), Single(Puma560::default()));
    let start = on_grid(SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]));
    let goal = SVector::from([0.8, 0.2, -0.3, 0.8, -0.4, 0.8]);
    let traj = Quintic::new(start, goal, 1.0).unwrap();
    let design = Design::for_sample_time(1e-3);
    let plant = Plant::new(&m64);
    for law in [Law::Gvc(GvcWeighting::R1), Law::Ngvc, Law::Classical] {
        let mut c64 = JointController::from_design(&m64, traj, law, &start, &design, None).unwrap();
        let mut c32 =
            JointController::from_design(&m32, traj, law, &start.map(f32::of), &design, None)
                .unwrap();
        let z = SVector::zeros();
        let a = simulate_rk4(&plant, &mut c64, start, z, 1.2, 1e-3, 0.01).unwrap();
        let b = simulate_rk4(&plant, &mut c32, start, z, 1.2, 1e-3, 0.01).unwrap();
        assert_eq!(a.len(), b.len());
        assert!(
            (a.t()[a.len() - 1] - 1.2).abs() < 1e-9,
            "the run ends at t = 1.2 s"
        );
        let (mut tracking, mut apart) = (0.0_f64, 0.0_f64);
        for i in 0..a.len() {
            let (qa, qb) = (a.q::<6>(i).unwrap(), b.q::<6>(i).unwrap());
            tracking = tracking.max((traj.sample(a.t()[i]).q - qa).amax());
            apart = apart.max((qa - qb).amax());
        }
        eprintln!("{law:?}: tracking error {tracking:e} rad, f32 vs f64 paths {apart:e} rad");
        assert!(apart > 0.0 && apart < 1e-2 * tracking.max(1e-4), "{law:?}");
    }
}

/// Slotine–Li adaptive control in `f32` on the PUMA's base regressor (36 parameters): fed the
/// same samples as in `f64`, with a box projection, a boundary layer and the truth for the
/// diagnostics, the torques and the estimate stay the `f64` ones to `f32` rounding while the
/// estimate moves (the update carries the rounding along, sample after sample).
#[test]
fn adaptive_law_in_f32_matches_f64_on_puma560() {
    use iqv_runtime::control::adaptive::{AdaptiveController, AdaptiveGains, Bounds};
    use iqv_runtime::BaseRegressor;
    let (m64, m32) = (Puma560::default(), Single(Puma560::default()));
    let start = on_grid(SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]));
    let traj = Quintic::new(start, start + SVector::repeat(0.5), 1.0).unwrap();
    let gains = AdaptiveGains::<6, 36> {
        slope: SVector::repeat(8.0),
        kd: SVector::from([40.0, 60.0, 15.0, 0.3, 0.3, 0.05]),
        gamma: SVector::repeat(0.5),
    };
    let pi = m64.base_parameters();
    // The estimate starts 30 % off; the truth is the model's own parameters.
    let pi0 = on_grid(pi * 1.3);
    let bounds = Bounds::around(&pi0, &pi0.map(|p| 0.5 * p.abs() + 0.5));
    let switching = Switching::Saturation {
        gain: SVector::repeat(0.5),
        width: SVector::repeat(0.05),
    };
    let mut c64 = AdaptiveController::new(&m64, traj, gains);
    let mut c32 = AdaptiveController::new(&m32, traj, gains.cast::<f32>());
    (c64.bounds, c32.bounds) = (Some(bounds), Some(bounds.cast()));
    (c64.switching, c32.switching) = (switching, switching.cast());
    (c64.truth, c32.truth) = (Some(pi), Some(pi.map(f32::of)));
    c64.reset(pi0);
    c32.reset(pi0.map(f32::of));
    let mut rng = Rng::new(0xada);
    let (mut worst, mut worst_pi) = (0.0_f64, 0.0_f64);
    for k in 0..200 {
        let t = 1e-3 * f64::from(k);
        let r = traj.sample(t);
        let q = on_grid(r.q + rng.svector(-1e-2, 1e-2));
        let qd = on_grid(r.qd + rng.svector(-1e-1, 1e-1));
        let a = c32.torque(t, &q, &qd).unwrap();
        let b = c64.torque(t, &q, &qd).unwrap();
        let err = relative(&a, &b, m64.gravity(&q).amax().max(1.0));
        let e_pi = relative(&c32.estimate().map(Real::wide), c64.estimate(), 1.0);
        (worst, worst_pi) = (worst.max(err), worst_pi.max(e_pi));
        assert!(err < 1e-4, "sample {k}: {a} vs {b} ({err:e})");
        assert!(e_pi < 1e-5, "sample {k}: estimate {e_pi:e}");
        assert_eq!(c32.last().tau.map(Real::wide), a);
        let (l32, l64) = (c32.last().lyapunov.wide(), c64.last().lyapunov);
        assert!((l32 - l64).abs() <= 1e-3 * l64.abs(), "{l32} vs {l64}");
    }
    // The estimate moved away from its start (the adaptation ran), in both scalars alike.
    assert!((c64.estimate() - pi0).amax() > 1e-6);
    eprintln!("puma560 adaptive: worst relative torque {worst:e}, estimate {worst_pi:e}");
    assert!(worst > 0.0);
}

/// The bilateral master–slave task of `smc` (33)–(35) in `f32`: fed the same samples as in
/// `f64` (σ_b from the measured forces and from the contact models, with position and force
/// scaling), the same torques sample after sample.
#[test]
fn bilateral_task_in_f32_matches_f64() {
    use iqv_runtime::smc::{
        BilateralManifold, BilateralTask, Convergence, Discretization, Motion, Observer,
        SlidingLaw, SpringDamper,
    };
    fn task<S: Real>(m: BilateralManifold<S>) -> BilateralTask<S> {
        BilateralTask::from_parts(
            m,
            Vector2::new(S::of(0.5), S::of(0.8)),
            SlidingLaw::new(Convergence::Linear { rho: S::of(25.0) }).unwrap(),
            Observer::new(Vector2::repeat(S::of(200.0)), Discretization::ZeroOrderHold).unwrap(),
        )
        .unwrap()
    }
    let manifold = BilateralManifold::new(
        20.0,
        0.05,
        SpringDamper::new(5.0, 300.0).unwrap(),
        SpringDamper::new(20.0, 2000.0).unwrap(),
    )
    .unwrap();
    let mut worst = 0.0_f64;
    for m in [manifold, manifold.with_scaling(0.5, 2.0).unwrap()] {
        let (mut t64, mut t32) = (task(m), task(m.cast::<f32>()));
        let mut rng = Rng::new(0xb11);
        for k in 0..100 {
            let dt = if k == 0 { 0.0 } else { 1e-3 };
            let q = on_grid(Vector2::new(0.01, 0.012) + rng.svector(-1e-3, 1e-3));
            let qd = on_grid(rng.svector::<2>(-0.1, 0.1));
            let (f_h, f_e) = (
                f32::of(rng.uniform(0.5, 1.5)),
                f32::of(rng.uniform(-1.5, 0.0)),
            );
            let (a, b) = if k % 2 == 0 {
                (
                    t32.step_measured(dt, &q.map(f32::of), &qd.map(f32::of), f_h, f_e)
                        .unwrap()
                        .map(Real::wide),
                    t64.step_measured(dt, &q, &qd, f_h.wide(), f_e.wide())
                        .unwrap(),
                )
            } else {
                let (op, env) = (Motion::new(0.011, 0.01), Motion::new(0.0125, 0.0));
                let op32 = Motion::new(f32::of(op.x), f32::of(op.xd));
                let env32 = Motion::new(f32::of(env.x), f32::of(env.xd));
                let (op, env) = (
                    Motion::new(op32.x.wide(), op32.xd.wide()),
                    Motion::new(env32.x.wide(), env32.xd.wide()),
                );
                (
                    t32.step_model(dt, &q.map(f32::of), &qd.map(f32::of), &op32, &env32)
                        .unwrap()
                        .map(Real::wide),
                    t64.step_model(dt, &q, &qd, &op, &env).unwrap(),
                )
            };
            let err = relative(&a, &b, 1.0);
            worst = worst.max(err);
            assert!(err < 1e-4, "sample {k}: {a} vs {b} ({err:e})");
            assert_eq!(t32.last().torque.map(Real::wide), a);
        }
    }
    eprintln!("bilateral task: worst relative difference f32 vs f64 {worst:e}");
    assert!(worst > 0.0);
}

/// Motion reproduction (36)–(37) in `f32`: a recording made in `f32` from the same states
/// interpolates as the `f64` one, and the replay task gives the same forces sample after
/// sample; the free functions agree to rounding.
#[test]
fn reproduction_in_f32_matches_f64() {
    use iqv_runtime::smc::reproduction::{nominal_gain, sliding_pole};
    use iqv_runtime::smc::{
        Convergence, Discretization, Observer, Recorder, ReplayTask, Sample, SlidingLaw,
    };
    fn replay<S: Real>(k_rep: S) -> ReplayTask<S> {
        ReplayTask::new(
            S::of(1.0),
            S::of(0.01),
            k_rep,
            SlidingLaw::new(Convergence::Linear { rho: S::of(50.0) }).unwrap(),
            Observer::new(Vector1::new(S::of(400.0)), Discretization::ZeroOrderHold).unwrap(),
        )
        .unwrap()
    }
    let (c_bx, dt, n) = (20.0, 1e-3, 200);
    let x = |t: f64| f32::of(0.05 * (3.0 * t).sin());
    let v = |t: f64| f32::of(0.15 * (3.0 * t).cos());
    let f = |t: f64| f32::of(2.0 + (5.0 * t).sin());
    let mut buf64 = vec![Sample::default(); n];
    let mut buf32 = vec![Sample::<f32>::default(); n];
    let mut r64 = Recorder::new(&mut buf64, c_bx).unwrap();
    let mut r32 = Recorder::over(&mut buf32, f32::of(c_bx)).unwrap();
    for i in 0..n {
        let t = i as f64 * dt;
        r64.push(t, x(t).wide(), v(t).wide(), f(t).wide()).unwrap();
        r32.push(t, x(t), v(t), f(t)).unwrap();
    }
    let (rec64, rec32) = (r64.recording().unwrap(), r32.recording().unwrap());
    assert_eq!(rec32.span(), rec64.span());
    let k_rep = nominal_gain(0.8, 1.0, 0.01, 20.0);
    let k_rep32 = nominal_gain(0.8f32, 1.0, 0.01, 20.0);
    assert!((k_rep32.wide() - k_rep).abs() < 1e-6 * k_rep);
    let pole = sliding_pole(c_bx, 1.0, 0.01, 20.0, 2000.0);
    let pole32 = sliding_pole(20.0f32, 1.0, 0.01, 20.0, 2000.0);
    assert!((pole32.wide() - pole).abs() < 1e-6 * pole);
    let (mut t64, mut t32) = (replay(k_rep), replay(f32::of(k_rep)));
    let mut rng = Rng::new(0x4e9);
    let mut worst = 0.0_f64;
    for k in 0..150 {
        let t = k as f64 * dt + 0.5 * dt;
        let (s64, f64_rec) = rec64.at(t);
        let (s32, f32_rec) = rec32.at(t);
        assert!((s32.wide() - s64).abs() <= 1e-6 * s64.abs().max(1.0));
        assert!((f32_rec.wide() - f64_rec).abs() <= 1e-6 * f64_rec.abs().max(1.0));
        let step = if k == 0 { 0.0 } else { dt };
        let (xs, vs, fe) = (
            f32::of(x(t).wide() + rng.uniform(-1e-3, 1e-3)),
            f32::of(v(t).wide() + rng.uniform(-1e-2, 1e-2)),
            f32::of(f(t).wide() + rng.uniform(-0.1, 0.1)),
        );
        let a = t32.step(step, t, &rec32, xs, vs, fe).unwrap().wide();
        let b = t64
            .step(step, t, &rec64, xs.wide(), vs.wide(), fe.wide())
            .unwrap();
        let err = (a - b).abs() / b.abs().max(1.0);
        worst = worst.max(err);
        assert!(err < 1e-4, "sample {k}: {a} vs {b} ({err:e})");
    }
    eprintln!("reproduction: worst relative difference f32 vs f64 {worst:e}");
    assert!(worst > 0.0);
}
