//! Issue 14, "wrap-safe orientation", as the user hit it: an operational-space pose task on a UR
//! arm with the tool pointing down (roll = −π) and a goal 0.2 rad further in roll (and 2–3 cm
//! away). Roll–pitch–yaw reads the goal's roll as π − 0.2, so its error is 2π − 0.2 and the
//! arm turned the long way round (84 rad of joint travel in the report). The `orientation`
//! coordinates (`[x, y, z, orientation]`, the bundled `flange` task) compare orientations on
//! SO(3): every law converges the short way.
//!
//! The UR10-like arm is `iqv_tests::arms::ur10_like` (the UR5 model with the UR10's parameters);
//! the plant is 20 % heavier than the controller's model, sampled at 1 ms.
//!
//! `cargo test -p iqv-tests --test wrap_safe_orientation -- --nocapture` prints the table.

use iqv_models::ur5;
use iqv_runtime::control::gains::{task_gains, Design};
use iqv_runtime::control::joint::{GvcWeighting, Law};
use iqv_runtime::control::operational::{Direct, TaskController};
use iqv_runtime::kinematics::{FrameKinematics, TaskMap};
use iqv_runtime::nalgebra::{Matrix3, Rotation3, SVector, Vector3};
use iqv_runtime::sim::{simulate_rk4_with, Log, Plant, Rk4Options};
use iqv_runtime::so3;
use iqv_runtime::trajectory::SetPoint;
use iqv_tests::arms::ur10_like;
use std::f64::consts::{FRAC_PI_2, PI};

const DT: f64 = 1e-3;
const HORIZON: f64 = 4.0;
const MASS_ERROR: f64 = 1.2;
/// The roll step of the goal [rad], across the ±π wrap.
const ROLL_STEP: f64 = -0.2;

macro_rules! scale {
    ($p:ident, $k:expr, $($f:ident),*) => { $( $p.$f *= $k; )* };
}

const LAWS: [(&str, Law); 4] = [
    ("CL", Law::Classical),
    ("GVC", Law::Gvc(GvcWeighting::R1)),
    ("NQV", Law::Nqv),
    ("NGVC", Law::Ngvc),
];

/// A tool-pointing-down configuration: the flange's z axis along −z of the base, so its roll
/// (`atan2(r32, r33)`) is at the wrap; the last wrist joint is set so that roll reads just
/// above −π (the side the user's arm was on).
const Q0: [f64; 6] = [0.3, -1.41, 1.6, -1.77, -FRAC_PI_2, 0.2];

fn flange_rotation(m: &ur5::Ur5, q: &SVector<f64, 6>) -> Matrix3<f64> {
    let (mut r, mut p) = (Matrix3::zeros(), Vector3::zeros());
    m.frame_pose_into(5, q, &mut r, &mut p).unwrap();
    r
}

/// Roll–pitch–yaw of `R = Rz(yaw)·Ry(pitch)·Rx(roll)`, as the generated `flange_rpy` reads it.
fn rpy(r: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        r[(2, 1)].atan2(r[(2, 2)]),
        (-r[(2, 0)]).atan2(r[(0, 0)].hypot(r[(1, 0)])),
        r[(1, 0)].atan2(r[(0, 0)]),
    )
}

/// The goal: the start pose moved by `(2, −1, 3)` cm and turned by `ROLL_STEP` about the
/// roll axis (`R_d = R₀·Rx(ROLL_STEP)`: the roll of `R = Rz Ry Rx(roll)` is the innermost one).
fn goal(m: &ur5::Ur5, q0: &SVector<f64, 6>) -> (Vector3<f64>, Matrix3<f64>) {
    let x0 = m.flange().value(q0);
    let p = x0.fixed_rows::<3>(0) + Vector3::new(0.02, -0.01, 0.03);
    let r =
        flange_rotation(m, q0) * Rotation3::from_axis_angle(&Vector3::x_axis(), ROLL_STEP).matrix();
    (p, r)
}

/// `Σₖ ‖q_{k+1} − q_k‖₁` over the log (sampled every step).
fn joint_travel(log: &Log) -> f64 {
    (1..log.len())
        .map(|i| {
            (log.q::<6>(i).unwrap() - log.q::<6>(i - 1).unwrap())
                .abs()
                .sum()
        })
        .sum()
}

fn options() -> Rk4Options<'static, 6> {
    Rk4Options {
        log_every: DT,
        ..Rk4Options::new(DT)
    }
}

fn arms() -> [(&'static str, ur5::Ur5Params); 2] {
    [("UR5", ur5::Ur5Params::DEFAULT), ("UR10-like", ur10_like())]
}

fn plant_params(base: &ur5::Ur5Params, mass: f64) -> ur5::Ur5Params {
    let mut p = base.clone();
    scale!(p, mass, m1, m2, m3, m4, m5, m6);
    p
}

#[test]
fn the_start_pose_is_at_the_roll_wrap() {
    for (name, base) in arms() {
        let m = ur5::Ur5::new(base);
        let q0 = SVector::from(Q0);
        let r0 = flange_rotation(&m, &q0);
        assert!(r0[(2, 2)] < -0.999, "{name}: tool z {:?}", r0.column(2));
        let a = rpy(&r0);
        assert!(
            a[0] < -PI + 0.05,
            "{name}: roll {} is not just above −π",
            a[0]
        );
        // The generated rpy task reads the same angles.
        let x = m.flange_rpy().value(&q0);
        assert!(
            (x.fixed_rows::<3>(3) - a).norm() < 1e-12,
            "{name}: {x:?} vs {a:?}"
        );
        // The orientation task reads log R₀ (|φ| near π: the rotation is about a horizontal axis).
        let phi = m.flange().value(&q0).fixed_rows::<3>(3).into_owned();
        assert!((so3::exp(&phi) - r0).abs().max() < 1e-12);
        assert!(phi.norm() > 3.0, "{name}: |φ| = {}", phi.norm());
    }
}

/// The wrap-safe default: every law reaches the goal the short way.
#[test]
fn orientation_task_turns_the_short_way() {
    let design = Design::for_sample_time(DT);
    let q0 = SVector::from(Q0);
    let mut failures: Vec<String> = Vec::new();
    for ((name, base), (plant_name, mass)) in arms()
        .into_iter()
        .flat_map(|a| [(a.clone(), ("exact", 1.0)), (a, ("+20 %", MASS_ERROR))])
    {
        let model = ur5::Ur5::new(base.clone());
        let plant_model = ur5::Ur5::new(plant_params(&base, mass));
        let plant = Plant::new(&plant_model);
        let map = model.flange();
        assert_eq!(<ur5::Ur5Flange<'_> as TaskMap<6, 6>>::ORIENTATION, Some(3));
        let (p_d, r_d) = goal(&model, &q0);
        let mut x_d = SVector::<f64, 6>::zeros();
        x_d.fixed_rows_mut::<3>(0).copy_from(&p_d);
        x_d.fixed_rows_mut::<3>(3).copy_from(&so3::log(&r_d));
        let e0 = map.difference(&x_d, &map.value(&q0));
        // The initial error is the 0.2 rad (and 3.7 cm) it is, not 2π − 0.2.
        let e0o = e0.fixed_rows::<3>(3).norm();
        assert!(
            (e0o - ROLL_STEP.abs()).abs() < 1e-12,
            "{name}: |e_o(0)| = {e0o}"
        );
        for (label, law) in LAWS {
            let gains = task_gains(&model, &map, law, &q0, &design, 1e-6).unwrap();
            let mut ctl = TaskController::new(&model, map, Direct(SetPoint::new(x_d)), law, gains);
            let log =
                simulate_rk4_with(&plant, &mut ctl, q0, SVector::zeros(), HORIZON, &options())
                    .unwrap_or_else(|f| panic!("{name} {label}: {f}"));
            let travel = joint_travel(&log);
            let q_end = log.q::<6>(log.len() - 1).unwrap();
            let e = map.difference(&x_d, &map.value(&q_end));
            let (ep, eo) = (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm());
            // Also against the rotation itself, not through the task's own map.
            let eo_direct = so3::log(&(r_d * flange_rotation(&model, &q_end).transpose())).norm();
            println!(
                "| {name} | {plant_name} | {label} | {travel:.3} rad | {ep:.1e} m | {eo:.1e} rad |"
            );
            assert!((eo - eo_direct).abs() < 1e-12);
            // With a 20 % heavier plant the classical law's conservative diagonal gain leaves a
            // steady gravity offset (no integral action): centimetre/degree class, not a wrap.
            let (ep_max, eo_max) = match (law, mass == 1.0) {
                (Law::Classical, false) => (1e-2, 3e-2),
                _ => (1e-3, 1e-3),
            };
            if !(travel < 1.0 && eo < eo_max && ep < ep_max) {
                failures.push(format!(
                    "{name} {plant_name} {label}: travel {travel}, e_o {eo}, e_p {ep}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The same goal as roll–pitch–yaw (`flange_rpy`): the goal's roll reads π − 0.2 against a
/// start of −π + δ, so the error is 2π − 0.2 and the controller turns the long way.
#[test]
fn roll_pitch_yaw_turns_the_long_way() {
    let design = Design::for_sample_time(DT);
    let q0 = SVector::from(Q0);
    let (name, base) = ("UR5", ur5::Ur5Params::DEFAULT);
    let model = ur5::Ur5::new(base.clone());
    let plant_model = ur5::Ur5::new(plant_params(&base, MASS_ERROR));
    let plant = Plant::new(&plant_model);
    let map = model.flange_rpy();
    assert_eq!(<ur5::Ur5FlangeRpy<'_> as TaskMap<6, 6>>::ORIENTATION, None);
    let (p_d, r_d) = goal(&model, &q0);
    let mut x_d = SVector::<f64, 6>::zeros();
    x_d.fixed_rows_mut::<3>(0).copy_from(&p_d);
    x_d.fixed_rows_mut::<3>(3).copy_from(&rpy(&r_d));
    let e0 = map.difference(&x_d, &map.value(&q0));
    assert!(
        (e0[3] - (2.0 * PI + ROLL_STEP)).abs() < 0.05,
        "the rpy roll error is 2π − 0.2, got {}",
        e0[3]
    );
    let law = Law::Gvc(GvcWeighting::R1);
    let gains = task_gains(&model, &map, law, &q0, &design, 1e-6).unwrap();
    let mut ctl = TaskController::new(&model, map, Direct(SetPoint::new(x_d)), law, gains);
    // Run it as far as it goes: a long rotation may also meet pitch = ±π/2 and fail.
    let (log, failure) =
        match simulate_rk4_with(&plant, &mut ctl, q0, SVector::zeros(), HORIZON, &options()) {
            Ok(log) => (log, None),
            Err(f) => {
                let why = f.to_string();
                (*f.log, Some(why))
            }
        };
    // The farthest the flange turned from its start while the run lasted (finite rows).
    let r0 = flange_rotation(&model, &q0);
    let rows = (0..log.len()).take_while(|&i| log.q::<6>(i).unwrap().iter().all(|x| x.is_finite()));
    let turned = rows
        .map(|i| {
            so3::log(&(flange_rotation(&model, &log.q::<6>(i).unwrap()) * r0.transpose())).norm()
        })
        .fold(0.0_f64, f64::max);
    let travel = joint_travel(&log);
    println!(
        "| {name} rpy | GVC | travel {travel:.3e} rad | turned up to {turned:.3} rad | {failure:?} |"
    );
    // The long way: it turns far beyond the 0.2 rad the goal needs, and either spins the
    // wrist through more than 5 rad or diverges on the way.
    assert!(turned > 1.0, "rpy turned only {turned} rad");
    assert!(failure.is_some() || travel > 5.0, "rpy travel {travel} rad");
}
