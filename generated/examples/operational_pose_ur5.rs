//! An operational-space pose task on the bundled UR5: the flange moves 10 cm and turns by
//! 0.2 rad about each axis along a quintic in task space, on a plant 20 % heavier than the
//! controller's model, at a 1 ms zero-order-hold sample time.
//!
//! The task map is the model's `flange` task (position and roll-pitch-yaw of the wrist_3
//! frame, `models/ur5.yaml`); `task_gains` scales the gains by the inertia seen along each
//! task coordinate at the start configuration.
//!
//! Run with `cargo run --example operational_pose_ur5 -p iqv-models`.

use iqv_models::ur5::{Ur5, Ur5Params};
use iqv_runtime::control::gains::{task_gains, Design};
use iqv_runtime::control::joint::Law;
use iqv_runtime::control::operational::{Direct, TaskController};
use iqv_runtime::kinematics::TaskMap;
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options};
use iqv_runtime::trajectory::{Quintic, Trajectory};

const DT: f64 = 1e-3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = Ur5::default();
    let mut p = Ur5Params::DEFAULT;
    for m in [
        &mut p.m1, &mut p.m2, &mut p.m3, &mut p.m4, &mut p.m5, &mut p.m6,
    ] {
        *m *= 1.2;
    }
    let robot = Ur5::new(p);

    // Start away from singularities and from roll = ±π (where roll-pitch-yaw wraps).
    let q0 = SVector::from([0.0, -1.2, 1.0, -0.5, 0.7, 0.3]);
    let map = model.flange();
    let x0 = map.value(&q0);
    let x1 = x0 + SVector::from([0.1, -0.05, 0.05, 0.2, -0.2, 0.2]);
    let reference = Quintic::new(x0, x1, 1.5)?;

    let law = Law::Ngvc;
    let design = Design::for_sample_time(DT);
    // Pseudo-inverse damping 1e-6: the start is far from singular.
    let gains = task_gains(&model, &map, law, &q0, &design, 1e-6)?;
    let mut controller = TaskController::new(&model, map, Direct(reference), law, gains);

    let plant = Plant::new(&robot);
    let opts = Rk4Options {
        log_every: 0.01,
        ..Rk4Options::new(DT)
    };
    let log = simulate_rk4_with(&plant, &mut controller, q0, SVector::zeros(), 2.0, &opts)?;

    let (mut pos, mut ori) = (0.0_f64, 0.0_f64);
    for i in 0..log.len() {
        let q = log.q::<6>(i).ok_or("short log row")?;
        let e = reference.sample(log.t()[i]).q - map.value(&q);
        pos = pos.max(e.fixed_rows::<3>(0).amax());
        ori = ori.max(e.fixed_rows::<3>(3).amax());
    }
    let end = log.q::<6>(log.len() - 1).ok_or("empty log")?;
    let e_end = x1 - map.value(&end);
    println!("UR5 flange pose, NGVC, 20 % heavier plant, 1 ms ZOH:");
    println!("  max tracking error: position {pos:.2e} m, orientation {ori:.2e} rad");
    println!(
        "  final error: position {:.2e} m, orientation {:.2e} rad",
        e_end.fixed_rows::<3>(0).amax(),
        e_end.fixed_rows::<3>(3).amax()
    );
    if pos > 2e-2 || ori > 5e-2 {
        return Err("tracking error above 2 cm / 0.05 rad".into());
    }
    Ok(())
}
