//! Issue 14, "gains from the model": the classical, GVC, NQV and NGVC laws with the gains of
//! `control::gains` (no hand tuning: the design follows from the sample time alone) track a
//! quintic move on the PUMA 560, UR5, Panda and a UR10-like arm, on a plant 20 % heavier than
//! the controller's model in every mass and inertia, at a 1 ms zero-order-hold sample time.
//!
//! The UR10-like arm is the UR5 model (`models/ur5.yaml`: every length, mass, centre of mass
//! and inertia cylinder is a parameter) with the UR10's published DH lengths and masses, UR's
//! centres of mass for the UR10 and inertia cylinders of the UR10's link lengths: the wrist's
//! inertia is then ~10⁴ times below the shoulder's, the case that made equal gains diverge.
//! The UR10 imported from its URDF (`tests/models/ur10.yaml`, as the user of the report did;
//! diag M from 8.7 to 5.3e-4) runs the same tests.
//!
//! `cargo test -p iqv-tests --test usability_gains -- --nocapture` prints the table of
//! tracking errors.

use iqv_models::{panda, puma560, ur5};
use iqv_runtime::control::gains::{disturbance_bound, task_gains, Design};
use iqv_runtime::control::joint::{GvcWeighting, JointController, Law};
use iqv_runtime::control::operational::{TaskController, TaskFromJoints};
use iqv_runtime::factor::Factorizations;
use iqv_runtime::forward::ForwardDynamics;
use iqv_runtime::kinematics::TaskMap;
use iqv_runtime::model::{CoriolisMatrix, MassMatrixDot};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options};
use iqv_runtime::trajectory::{Quintic, Trajectory};
use iqv_tests::arms::ur10_like;
use iqv_tests::imported::ur10::{Ur10, Ur10Params};

const DT: f64 = 1e-3;
const MOVE: f64 = 1.5;
const HORIZON: f64 = 2.0;
/// Errors are measured after the initial error of `Q0_OFFSET` has decayed.
const SETTLE: f64 = 0.3;
const Q0_OFFSET: f64 = 0.02;
const MASS_ERROR: f64 = 1.2;

macro_rules! scale {
    ($p:ident, $k:expr, $($f:ident),*) => { $( $p.$f *= $k; )* };
}

const LAWS: [(&str, Law); 4] = [
    ("CL", Law::Classical),
    ("GVC", Law::Gvc(GvcWeighting::R1)),
    ("NQV", Law::Nqv),
    ("NGVC", Law::Ngvc),
];

/// Max and RMS joint tracking error [rad] after `SETTLE`, and the max torque.
struct Outcome {
    max: f64,
    rms: f64,
}

fn track<const N: usize, M>(
    model: &M,
    plant_model: &M,
    start: [f64; N],
    goal: [f64; N],
    law: Law,
) -> Outcome
where
    M: ForwardDynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N>,
{
    let (start, goal) = (SVector::from(start), SVector::from(goal));
    let traj = Quintic::new(start, goal, MOVE).unwrap();
    let design = Design::for_sample_time(DT);
    // Peak acceleration of the quintic per joint: (10/√3) |Δq| / T².
    let a_max = (goal - start).abs() * (10.0 / 3f64.sqrt() / (MOVE * MOVE));
    let d = disturbance_bound(model, &start, MASS_ERROR - 1.0, &a_max).unwrap();
    let mut ctl =
        JointController::from_design(model, traj, law, &start, &design, Some((&d, 0.5))).unwrap();
    let plant = Plant::new(plant_model);
    let q0 = start + SVector::repeat(Q0_OFFSET);
    let opts = Rk4Options {
        log_every: 0.01,
        ..Rk4Options::new(DT)
    };
    let log = match simulate_rk4_with(&plant, &mut ctl, q0, SVector::zeros(), HORIZON, &opts) {
        Ok(log) => log,
        Err(f) => panic!("{law:?} on {}: {f} after {} rows", M::NAME, f.log.len()),
    };
    let (mut max, mut sum, mut n) = (0.0_f64, 0.0, 0.0);
    for i in 0..log.len() {
        let t = log.t()[i];
        if t < SETTLE {
            continue;
        }
        let e = traj.sample(t).q - log.q::<N>(i).unwrap();
        max = max.max(e.amax());
        sum += e.norm_squared() / N as f64;
        n += 1.0;
    }
    Outcome {
        max,
        rms: (sum / n).sqrt(),
    }
}

fn table<const N: usize, M>(name: &str, model: &M, plant: &M, start: [f64; N], goal: [f64; N])
where
    M: ForwardDynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N>,
{
    let mm = model.mass_matrix(&SVector::from(start));
    let diag = mm.diagonal();
    println!(
        "{name}: diag M(q_ref) from {:.3e} to {:.3e}",
        diag.max(),
        diag.min()
    );
    for (label, law) in LAWS {
        let o = track(model, plant, start, goal, law);
        println!("| {name} | {label} | {:.2e} | {:.2e} |", o.max, o.rms);
        // Below 0.6° on moves of about a radian with a 20 % mass error (the IQV laws reach
        // about 1 mrad; the classical law's diagonal gain is the conservative 1/(M⁻¹)_ii).
        assert!(o.max < 1e-2, "{name} {label}: max error {:.3e} rad", o.max);
        assert!(o.rms < 3e-3, "{name} {label}: RMS error {:.3e} rad", o.rms);
    }
}

#[test]
fn puma560_tracks_with_model_gains() {
    let model = puma560::Puma560::default();
    let mut p = puma560::Puma560Params::DEFAULT;
    scale!(p, MASS_ERROR, m2, m3, m4, m5, m6);
    scale!(p, MASS_ERROR, i1xx, i1yy, i1zz, i2xx, i2yy, i2zz, i3xx, i3yy, i3zz);
    scale!(p, MASS_ERROR, i4xx, i4yy, i4zz, i5xx, i5yy, i5zz, i6xx, i6yy, i6zz);
    let plant = puma560::Puma560::new(p);
    table(
        "PUMA 560",
        &model,
        &plant,
        [0.0, -0.6, 0.5, 0.0, 0.4, 0.0],
        [0.8, 0.2, -0.3, 0.8, -0.4, 0.8],
    );
}

#[test]
fn ur5_and_ur10_like_track_with_model_gains() {
    let start = [0.0, -1.2, 1.0, -1.2, -1.5, 0.0];
    let goal = [0.8, -0.5, 0.3, -0.4, -0.7, 0.8];
    for (name, base) in [("UR5", ur5::Ur5Params::DEFAULT), ("UR10-like", ur10_like())] {
        let model = ur5::Ur5::new(base.clone());
        let mut p = base.clone();
        scale!(p, MASS_ERROR, m1, m2, m3, m4, m5, m6);
        let plant = ur5::Ur5::new(p);
        table(name, &model, &plant, start, goal);
    }
}

/// The plant of the imported UR10: every mass and every moment of inertia 20 % larger (the
/// URDF's centres of mass are about the link frames, so the first moments scale with the mass).
fn ur10_plant_params() -> Ur10Params {
    let mut p = Ur10Params::DEFAULT;
    scale!(
        p,
        MASS_ERROR,
        m_shoulder_link,
        m_upper_arm_link,
        m_forearm_link
    );
    scale!(
        p,
        MASS_ERROR,
        m_wrist_1_link,
        m_wrist_2_link,
        m_wrist_3_link
    );
    scale!(
        p,
        MASS_ERROR,
        ixx_shoulder_link,
        iyy_shoulder_link,
        izz_shoulder_link
    );
    scale!(
        p,
        MASS_ERROR,
        ixx_upper_arm_link,
        iyy_upper_arm_link,
        izz_upper_arm_link
    );
    scale!(
        p,
        MASS_ERROR,
        ixx_forearm_link,
        iyy_forearm_link,
        izz_forearm_link
    );
    scale!(
        p,
        MASS_ERROR,
        ixx_wrist_1_link,
        iyy_wrist_1_link,
        izz_wrist_1_link
    );
    scale!(
        p,
        MASS_ERROR,
        ixx_wrist_2_link,
        iyy_wrist_2_link,
        izz_wrist_2_link
    );
    scale!(
        p,
        MASS_ERROR,
        ixx_wrist_3_link,
        iyy_wrist_3_link,
        izz_wrist_3_link
    );
    p
}

/// Issue 14's user case as reported: a UR10 imported from its URDF (`tests/models/ur10.yaml`,
/// unedited but for the flange task), the same gains design as every other arm, a 20 %
/// heavier plant, 1 ms.
#[test]
fn ur10_imported_from_urdf_tracks_with_model_gains() {
    let model = Ur10::default();
    let plant = Ur10::new(ur10_plant_params());
    table(
        "UR10 (URDF)",
        &model,
        &plant,
        [0.0, -1.2, 1.0, -1.2, -1.5, 0.0],
        [0.8, -0.5, 0.3, -0.4, -0.7, 0.8],
    );
}

#[test]
fn panda_tracks_with_model_gains() {
    let model = panda::Panda::default();
    let mut p = panda::PandaParams::DEFAULT;
    scale!(p, MASS_ERROR, m1, m2, m3, m4, m5, m6, m7);
    scale!(p, MASS_ERROR, i1xx, i1xy, i1xz, i1yy, i1yz, i1zz, i2xx, i2xy, i2xz, i2yy, i2yz, i2zz);
    scale!(p, MASS_ERROR, i3xx, i3xy, i3xz, i3yy, i3yz, i3zz, i4xx, i4xy, i4xz, i4yy, i4yz, i4zz);
    scale!(p, MASS_ERROR, i5xx, i5xy, i5xz, i5yy, i5yz, i5zz, i6xx, i6xy, i6xz, i6yy, i6yz, i6zz);
    scale!(p, MASS_ERROR, i7xx, i7xy, i7xz, i7yy, i7yz, i7zz);
    let plant = panda::Panda::new(p);
    table(
        "Panda",
        &model,
        &plant,
        [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8],
        [0.8, 0.4, -0.6, -1.2, 0.8, 1.0, 0.0],
    );
}

/// The operational-space laws with `task_gains`: the flange pose (6-D task) of the UR5, the
/// UR10-like arm and the UR10 imported from URDF follows a joint move mapped through the task,
/// on the 20 %-heavier plant at 1 ms.
#[test]
fn operational_laws_track_with_model_gains() {
    let start = SVector::<f64, 6>::from([0.0, -1.2, 1.0, -0.5, 0.7, 0.3]);
    let goal = start + SVector::from([0.4, 0.3, -0.3, 0.3, -0.3, 0.3]);
    for (name, base) in [("UR5", ur5::Ur5Params::DEFAULT), ("UR10-like", ur10_like())] {
        let model = ur5::Ur5::new(base.clone());
        let mut p = base;
        scale!(p, MASS_ERROR, m1, m2, m3, m4, m5, m6);
        let plant_model = ur5::Ur5::new(p);
        flange_track(name, &model, &plant_model, model.flange(), start, goal);
    }
    let model = Ur10::default();
    let plant_model = Ur10::new(ur10_plant_params());
    flange_track(
        "UR10 (URDF)",
        &model,
        &plant_model,
        model.flange(),
        start,
        goal,
    );
}

/// One model's flange runs under CL, GVC and NGVC; asserts centimetre-class errors.
fn flange_track<M, F>(
    name: &str,
    model: &M,
    plant_model: &M,
    map: F,
    start: SVector<f64, 6>,
    goal: SVector<f64, 6>,
) where
    M: ForwardDynamics<6> + CoriolisMatrix<6> + MassMatrixDot<6> + Factorizations<6>,
    F: TaskMap<6, 6> + Copy,
{
    let plant = Plant::new(plant_model);
    let design = Design::for_sample_time(DT);
    for (label, law) in [
        ("CL", Law::Classical),
        ("GVC", Law::Gvc(GvcWeighting::R1)),
        ("NGVC", Law::Ngvc),
    ] {
        let gains = task_gains(model, &map, law, &start, &design, 1e-6).unwrap();
        let joints = Quintic::new(start, goal, MOVE).unwrap();
        let reference = TaskFromJoints::<6, _, _> { joints, map };
        let mut ctl = TaskController::new(model, map, reference, law, gains);
        let opts = Rk4Options {
            log_every: 0.01,
            ..Rk4Options::new(DT)
        };
        let q0 = start + SVector::repeat(Q0_OFFSET);
        let log = simulate_rk4_with(&plant, &mut ctl, q0, SVector::zeros(), HORIZON, &opts)
            .unwrap_or_else(|f| panic!("{name} {label}: {f}"));
        let (mut pos, mut ori) = (0.0_f64, 0.0_f64);
        for i in 0..log.len() {
            let t = log.t()[i];
            if t < SETTLE {
                continue;
            }
            let e = map.difference(
                &map.value(&joints.sample(t).q),
                &map.value(&log.q::<6>(i).unwrap()),
            );
            pos = pos.max(e.fixed_rows::<3>(0).amax());
            ori = ori.max(e.fixed_rows::<3>(3).amax());
        }
        println!("| {name} flange | {label} | {pos:.2e} m | {ori:.2e} rad |");
        // Coarser than the joint-space laws (the task gains are exact only at q_ref and the
        // classical law's diagonal gain is conservative): centimetre-class bounds.
        assert!(
            pos < 2e-2 && ori < 5e-2,
            "{name} {label}: {pos:.3e} m, {ori:.3e} rad"
        );
    }
}
