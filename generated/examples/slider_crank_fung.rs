//! A closed-chain mechanism under Fung & Chang's force/motion law: the bundled slider-crank
//! (coordinates `Q = [φ, θ]`, one loop-closure constraint, θ independent) drives its crank to a
//! set-point while regulating the constraint multiplier λ to a desired value, on a plant whose
//! slider is 20 % heavier than the controller's model.
//!
//! The constrained plant is simulated as a DAE (`sim::simulate_constrained`, Baumgarte drift
//! control); the controller's input is held over each 0.2 ms step.
//!
//! Run with `cargo run --example slider_crank_fung -p iqv-models`.

use iqv_models::slider_crank::{SliderCrank, SliderCrankParams};
use iqv_runtime::constrained::{solve_dependent, Baumgarte};
use iqv_runtime::control::fung::{FungController, FungGains};
use iqv_runtime::nalgebra::{SVector, Vector1, Vector2};
use iqv_runtime::sim::dae::{simulate_constrained, DaeOptions};
use iqv_runtime::trajectory::SetPoint;

const THETA_D: f64 = 5.76;
const LAMBDA_D: f64 = -15.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = SliderCrank::default();
    let plant = SliderCrank::new(SliderCrankParams {
        mb: 1.2 * SliderCrankParams::DEFAULT.mb,
        ..SliderCrankParams::DEFAULT
    });
    // Λ = 5 1/s on the crank error, switching magnitude α = 1, force-error gain K = 1.
    let gains = FungGains {
        slope: Vector1::new(5.0),
        alpha: 1.0,
        k: 1.0,
        lambda_d: Vector1::new(LAMBDA_D),
    };
    // The model declares both coordinates actuated, so λ can be regulated.
    let controller =
        FungController::<2, 1, 1, _, _>::new(&model, SetPoint::new(Vector1::new(THETA_D)), gains);

    // θ(0) = 4.712 rad; φ(0) from the loop closure Φ(Q) = 0 (Newton, from a guess).
    let q0 = solve_dependent::<2, 1, _>(&model, &Vector2::new(-0.3, 4.712), 1e-14, 50)?;
    let opts = DaeOptions {
        dt: 2e-4,
        log_every: 2e-3,
        baumgarte: Baumgarte {
            alpha: 20.0,
            beta: 20.0,
        },
        ..DaeOptions::default()
    };
    let mut law = |t: f64, q: &SVector<f64, 2>, qd: &SVector<f64, 2>| {
        controller.step(t, q, qd, &SVector::zeros()).map(|s| s.u)
    };
    let log = simulate_constrained::<2, 1, _>(&plant, &mut law, q0, SVector::zeros(), 2.0, &opts)?;

    let n = log.t.len();
    let theta = log.q[n - 1][1];
    // Mean multiplier over the last half second.
    let tail: Vec<f64> = (0..n)
        .filter(|&i| log.t[i] >= 1.5)
        .map(|i| log.lambda[i][0])
        .collect();
    let lambda = tail.iter().sum::<f64>() / tail.len() as f64;
    let settle = (0..n)
        .rposition(|i| (log.q[i][1] - THETA_D).abs() > 0.02 * (4.712 - THETA_D).abs())
        .map_or(0.0, |i| log.t[(i + 1).min(n - 1)]);
    println!("slider-crank, Fung–Chang force/motion law, slider 20 % heavier in the plant:");
    println!(
        "  crank θ: 4.712 → {theta:.4} rad (θ_d = {THETA_D}), in the 2 % band from {settle:.2} s"
    );
    println!("  multiplier λ over the last 0.5 s: {lambda:.3} (λ_d = {LAMBDA_D})");
    println!(
        "  largest constraint drift |Φ|: {:.1e}",
        log.max_position_drift
    );
    if (theta - THETA_D).abs() > 1e-2 || (lambda - LAMBDA_D).abs() > 1.0 {
        return Err("the set-point or the multiplier was not reached".into());
    }
    Ok(())
}
