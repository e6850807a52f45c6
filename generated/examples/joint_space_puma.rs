//! Joint-space IQV control of the bundled PUMA 560 with a 20 % model error.
//!
//! The controller uses the bundled parameters; the simulated robot is 20 % heavier in every
//! link mass and inertia. The gains follow from the sample time alone
//! (`Design::for_sample_time`: a critically damped 50 rad/s loop at 1 ms), scaled per joint by
//! the inertia at the start configuration, so the wrist (10⁴ times lighter than the shoulder)
//! gets gains of its own size. A boundary layer against the expected disturbance (20 % of the
//! gravity and inertial torques) absorbs the mismatch.
//!
//! Run with `cargo run --example joint_space_puma -p iqv-models`.

use iqv_models::puma560::{Puma560, Puma560Params};
use iqv_runtime::control::gains::{disturbance_bound, Design};
use iqv_runtime::control::joint::{GvcWeighting, JointController, Law};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options};
use iqv_runtime::trajectory::{Quintic, Trajectory};

const DT: f64 = 1e-3;
const MOVE: f64 = 1.5;
const HORIZON: f64 = 2.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The controller's model: the bundled parameters.
    let model = Puma560::default();
    // The "real" robot: every link mass and inertia 20 % above the model's.
    let mut p = Puma560Params::DEFAULT;
    for x in [
        &mut p.m2,
        &mut p.m3,
        &mut p.m4,
        &mut p.m5,
        &mut p.m6,
        &mut p.i1xx,
        &mut p.i1yy,
        &mut p.i1zz,
        &mut p.i2xx,
        &mut p.i2yy,
        &mut p.i2zz,
        &mut p.i3xx,
        &mut p.i3yy,
        &mut p.i3zz,
        &mut p.i4xx,
        &mut p.i4yy,
        &mut p.i4zz,
        &mut p.i5xx,
        &mut p.i5yy,
        &mut p.i5zz,
        &mut p.i6xx,
        &mut p.i6yy,
        &mut p.i6zz,
    ] {
        *x *= 1.2;
    }
    let robot = Puma560::new(p);

    // A 1.5 s quintic move of about a radian on every joint.
    let start = SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]);
    let goal = SVector::from([0.8, 0.2, -0.3, 0.8, -0.4, 0.8]);
    let reference = Quintic::new(start, goal, MOVE)?;

    // Gains: bandwidth and damping from the sample time; the switching term from a bound on
    // the torque the model does not explain (20 % of |G| + |M| a_max at the start).
    let design = Design::for_sample_time(DT);
    let a_max = (goal - start).abs() * (10.0 / 3f64.sqrt() / (MOVE * MOVE));
    let d = disturbance_bound(&model, &start, 0.2, &a_max)?;
    let law = Law::Gvc(GvcWeighting::R1);
    let mut controller =
        JointController::from_design(&model, reference, law, &start, &design, Some((&d, 0.5)))?;

    // 1 ms zero-order hold on the heavier plant, starting 0.02 rad off the reference.
    let plant = Plant::new(&robot);
    let opts = Rk4Options {
        log_every: 0.01,
        ..Rk4Options::new(DT)
    };
    let q0 = start + SVector::repeat(0.02);
    let log = simulate_rk4_with(
        &plant,
        &mut controller,
        q0,
        SVector::zeros(),
        HORIZON,
        &opts,
    )?;

    // Tracking error after the initial offset has decayed (t ≥ 0.3 s).
    let (mut max, mut sum, mut n) = (0.0_f64, 0.0, 0);
    for i in 0..log.len() {
        let t = log.t()[i];
        if t >= 0.3 {
            let e = reference.sample(t).q - log.q::<6>(i).ok_or("short log row")?;
            max = max.max(e.amax());
            sum += e.norm_squared() / 6.0;
            n += 1;
        }
    }
    let rms = (sum / f64::from(n)).sqrt();
    println!(
        "PUMA 560, GVC (R1), 20 % heavier plant, {} ms ZOH, ω = {} rad/s:",
        DT * 1e3,
        design.bandwidth
    );
    println!("  tracking error after 0.3 s: max {max:.2e} rad, RMS {rms:.2e} rad");
    if max > 1e-2 {
        return Err(format!("tracking error {max:.3e} rad is above 1e-2").into());
    }
    Ok(())
}
