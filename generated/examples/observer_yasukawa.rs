//! An observer-based sliding-mode task (Šabanović & Uzunović): joint-space tracking on the
//! bundled Yasukawa-like 3-DOF arm when the controller knows only the nominal inertia `A_n(q)`.
//!
//! The plant carries a 2 kg payload and 30 % larger inertias on links 2 and 3 plus viscous
//! friction the controller does not model. Gravity, Coriolis, friction and the mismatch are
//! all lumped into the equivalent control `u_eq`, which a first-order observer of bandwidth
//! `l` estimates from the applied torque and the sliding variable `σ`; the law pushes `σ` to
//! zero at rate `ρ`.
//!
//! Run with `cargo run --example observer_yasukawa -p iqv-models`.

use iqv_models::yasukawa::{Yasukawa, YasukawaParams};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options};
use iqv_runtime::smc::{
    ConfigurationController, ConfigurationTask, Convergence, Discretization, Observer, SlidingLaw,
};
use iqv_runtime::trajectory::Quintic;

/// Sample time of the controller; the observer bandwidth is chosen with `l·dt = 0.1`.
const DT: f64 = 5e-4;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let nominal = Yasukawa::default();
    let d = YasukawaParams::DEFAULT;
    let heavy = Yasukawa::new(YasukawaParams {
        m3: d.m3 + 2.0,
        jyy2: 1.3 * d.jyy2,
        jzz2: 1.3 * d.jzz2,
        jyy3: 1.3 * d.jyy3,
        jzz3: 1.3 * d.jzz3,
        ..d
    });
    let plant = Plant::new(&heavy).with_extra_viscous(SVector::from([2.0, 2.0, 1.0]));

    let q0 = SVector::from([0.0, 0.3, 0.8]);
    // The reference starts 0.1 rad away from the initial state on every joint.
    let reference = Quintic::new(
        q0 + SVector::repeat(0.1),
        SVector::from([0.9, -0.2, 1.4]),
        1.5,
    )?;

    // σ = ė + c e with c = 10 1/s; the observer at l = 200 rad/s; the law's rate ρ = 25 1/s.
    let observer = Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?;
    let law = SlidingLaw::new(Convergence::Linear { rho: 25.0 })?;
    let task = ConfigurationTask::new(SVector::repeat(10.0), law, observer)?;
    let mut controller = ConfigurationController::new(&nominal, reference, task);

    let opts = Rk4Options {
        log_every: 0.01,
        ..Rk4Options::new(DT)
    };
    let log = simulate_rk4_with(&plant, &mut controller, q0, SVector::zeros(), 2.0, &opts)?;

    let t = log.t();
    let col = |name: &str| log.column(name).ok_or(format!("no log column {name}"));
    let (s1, s2, s3, e) = (
        col("sigma1")?,
        col("sigma2")?,
        col("sigma3")?,
        col("e_norm")?,
    );
    let band = (0..t.len())
        .filter(|&i| t[i] >= 0.3)
        .map(|i| s1[i].abs().max(s2[i].abs()).max(s3[i].abs()))
        .fold(0.0, f64::max);
    let e_end = e[e.len() - 1];
    println!("Yasukawa arm, observer-based configuration task, payload + friction unmodelled:");
    println!("  |σ| after 0.3 s ≤ {band:.2e} rad/s (σ(0) ≈ 1.1 rad/s)");
    println!("  joint error at 2 s: ‖q − q_ref‖ = {e_end:.2e} rad");
    if band > 2e-2 || e_end > 1e-3 {
        return Err("σ or the joint error did not converge".into());
    }
    Ok(())
}
