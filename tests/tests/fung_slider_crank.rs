//! Fung & Chang's slider-crank claims (mechanisms.md §7) with the generated model.

use iqv_runtime::control::fung::{Actuation, Switching};
use iqv_tests::fung::{slider_crank, FungRun, THETA_D};
use std::sync::OnceLock;

fn nominal() -> &'static FungRun {
    static R: OnceLock<FungRun> = OnceLock::new();
    R.get_or_init(|| slider_crank(Actuation::AllCoordinates, Switching::Sign, 1.0).unwrap())
}

#[test]
fn crank_reaches_the_set_point_in_about_0_8_s() {
    let r = nominal();
    let t2 = r.band_time(THETA_D, 0.02).expect("enters the 2 % band");
    let end = *r.theta.last().unwrap();
    println!(
        "θ: {:.3} → {end:.4} rad; 2 % band from {t2:.3} s; max |Φ| {:.1e}",
        r.theta[0], r.max_drift
    );
    assert!((0.6..1.0).contains(&t2), "{t2}");
    assert!((end - THETA_D).abs() < 1e-3);
    assert!(r.max_drift < 1e-8, "constraint drift {}", r.max_drift);
}

#[test]
fn slider_moves_from_0_343_to_0_443_m() {
    let r = nominal();
    let (x0, x1) = (r.x_b[0], *r.x_b.last().unwrap());
    println!("x_B: {x0:.4} → {x1:.4} m");
    assert!((x0 - 0.343).abs() < 1e-3 && (x1 - 0.443).abs() < 1e-3);
}

/// Largest |x − target| over the last `window` seconds.
fn tail_deviation(r: &FungRun, v: &[f64], target: f64, window: f64) -> f64 {
    let t_end = *r.t.last().unwrap();
    r.t.iter()
        .zip(v)
        .filter(|(t, _)| **t >= t_end - window)
        .fold(0.0f64, |a, (_, x)| a.max((x - target).abs()))
}

#[test]
fn multiplier_and_constraint_forces_reach_the_references() {
    let r = nominal();
    // The plant's λ (the simulated mechanism's KKT solve), not the controller's prediction.
    let lam = r.tail_mean(&r.lambda_plant, 0.5);
    let dev = tail_deviation(r, &r.lambda_plant, -15.0, 0.5);
    let ctl = r.tail_mean(&r.lambda, 0.5);
    let f1: Vec<f64> = r.f.iter().map(|f| f[0]).collect();
    let f2: Vec<f64> = r.f.iter().map(|f| f[1]).collect();
    let (m1, m2) = (r.tail_mean(&f1, 0.5), r.tail_mean(&f2, 0.5));
    println!(
        "plant λ → {lam:.4} (max |λ − λ_d| on the last 0.5 s {dev:.2e}; λ(0) {:.3}); controller's λ → {ctl:.4} (λ(0) {:.3}); f1 → {m1:.3} N, f2 → {m2:.3} N",
        r.lambda_plant[0], r.lambda[0]
    );
    // In sliding with the exact model the notes (mechanisms.md §1) give λ = λ_d exactly; Fig.
    // 6(a) shows λ settled on 15. Over the whole last 0.5 s (a period, not one instant) the
    // plant's λ stays within 1 % of λ_d (the verdict's threshold, below the figure's resolution).
    assert!(dev < 0.15, "plant λ leaves the 1 % band: {dev}");
    // f1, f2 (Figs. 6b–c, printed to 0.01 N) from the plant's λ: within 0.02 N.
    assert!(
        (m1 - 4.51).abs() < 0.02 && (m2 + 1.30).abs() < 0.02,
        "{m1} {m2}"
    );
}

#[test]
fn crank_only_actuation_cannot_regulate_the_multiplier() {
    let r = slider_crank(Actuation::Independent, Switching::Sign, 1.0).unwrap();
    let lam = r.tail_mean(&r.lambda_plant, 0.5);
    let t2 = r.band_time(THETA_D, 0.02).expect("same motion");
    println!("crank only: 2 % band from {t2:.3} s, plant λ → {lam:.3} (λ_d = −15)");
    assert!(
        (lam + 15.0).abs() > 5.0,
        "λ regulated without the inputs to do it? {lam}"
    );
    assert!((t2 - nominal().band_time(THETA_D, 0.02).unwrap()).abs() < 0.05);
}

#[test]
fn boundary_layer_costs_an_order_epsilon_error() {
    // With the exact model the sgn law does not chatter here (s1 decays without crossing 0);
    // the boundary layer then only costs accuracy: the note finds e ≈ −0.004 rad for ε = 0.01.
    let r = slider_crank(
        Actuation::AllCoordinates,
        Switching::Saturation { width: 0.01 },
        1.0,
    )
    .unwrap();
    let e = (r.theta.last().unwrap() - THETA_D).abs();
    let (t_sat, t_sgn) = (
        r.band_time(THETA_D, 0.02).unwrap(),
        nominal().band_time(THETA_D, 0.02).unwrap(),
    );
    println!(
        "sat(ε = 0.01): final |e| {e:.2e} rad, 2 % band from {t_sat:.3} s (sgn: {t_sgn:.3} s)"
    );
    assert!((1e-3..1e-2).contains(&e), "{e}");
    assert!(t_sat > t_sgn);
}

#[test]
fn fung_figures_render() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fung_figures");
    std::fs::create_dir_all(&dir).unwrap();
    let qr = iqv_tests::fung::quick_return().unwrap();
    let tg = iqv_tests::fung::toggle().unwrap();
    let qrm = iqv_models::quick_return::QuickReturn::default();
    let tgm = iqv_models::toggle::Toggle::default();
    let xc = qr.q.iter().map(|q| qrm.x_c(q)).collect();
    let xb = [0, 1].map(|i| tg[i].q.iter().map(|q| tgm.x_b(q)).collect::<Vec<f64>>());
    let paths = iqv_tests::plot_fung::figures(&dir, nominal(), &qr, xc, &tg, xb).unwrap();
    for (p, title) in paths.iter().zip([
        "(d) sliding surface s1",
        "(c) constraint force f2 (joint 2)",
        "(b) ram position x_C",
        "(d) f3 (on θ)",
        "(c) angle θ5",
        "(e) torque difference",
        "(d) f3 (on θ1)",
    ]) {
        let svg = std::fs::read_to_string(p).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains(title),
            "{}",
            p.display()
        );
        assert!(!svg.contains("no data"), "{}: an empty panel", p.display());
    }
}
