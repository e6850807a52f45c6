//! Herman's joint-space claims (IQV note §7) on the reconstructed Yasukawa and DDArm models,
//! and the Lyapunov functions of every law along closed-loop runs. The numbers are printed;
//! `cargo run --release -p iqv-tests --bin herman` writes the full report and the logs.

use iqv_runtime::control::joint::{GvcWeighting, Law};
use iqv_tests::herman::{self, max_torque, max_torque_difference, Run};
use iqv_tests::verdict::ratio_range;
use std::sync::OnceLock;

fn yasukawa() -> &'static [Run; 3] {
    static RUNS: OnceLock<[Run; 3]> = OnceLock::new();
    RUNS.get_or_init(|| herman::yasukawa().expect("simulation runs"))
}

fn ddarm() -> &'static [Run; 2] {
    static RUNS: OnceLock<[Run; 2]> = OnceLock::new();
    RUNS.get_or_init(|| herman::ddarm().expect("simulation runs"))
}

#[test]
fn c3_gvc_converges_faster_than_classical() {
    let [gvc, cl, _] = yasukawa();
    let (tg, tc) = (gvc.convergence(1e-3), cl.convergence(1e-3));
    println!("C3: t_conv GVC {tg:?}, CL {tc:?}");
    let tg = tg.expect("GVC converges within 2 s");
    assert!(tc.is_none_or(|tc| tc > tg + 0.5), "GVC {tg} vs CL {tc:?}");
    // "ln‖e‖_GVC distinctly below ln‖e‖_CL": more than two orders of magnitude at 2 s.
    let (eg, ec) = (gvc.err_norm.last().unwrap(), cl.err_norm.last().unwrap());
    assert!(eg * 100.0 < *ec, "‖e‖(2 s): GVC {eg:e}, CL {ec:e}");
}

#[test]
fn c4_classical_with_the_gvc_lambda_is_worse() {
    let [_, cl30, cl15] = yasukawa();
    let (a, b) = (
        cl15.convergence(1e-2).unwrap(),
        cl30.convergence(1e-2).unwrap(),
    );
    // The paper (p. 269) says "worse" of the whole run; compared on the settling phase after
    // t_f = 1 s, every sample, not at one instant.
    let t = cl30.log.t();
    assert_eq!(t, cl15.log.t(), "same log grid");
    let (lo, hi) = ratio_range(t, &cl15.err_norm, &cl30.err_norm, 1.0, herman::HORIZON);
    println!("C4: t(‖e‖<1e-2) Λ=15 {a:.3} s vs Λ=30 {b:.3} s; ‖e‖ ratio Λ15/Λ30 on [1, 2] s {lo:.4}…{hi:.4}");
    // What holds: Λ = 15 is worse at every sample, by at least 1 % (far above the RK4 error
    // of two runs on one grid, ~1e-8 relative), and settles later. What does not: a difference
    // a reader of the figure would see (≥ 20 %, the verdict's threshold); the C4 row says
    // "holds partly" (×1.03 at 2 s).
    assert!(
        lo > 1.01,
        "Λ = 15 not worse throughout [1, 2] s: ratio ≥ {lo}"
    );
    assert!(a > b, "Λ = 15 settles first: {a} vs {b}");
}

#[test]
fn c5_gvc_torques_are_close_to_classical() {
    let [gvc, cl, _] = yasukawa();
    let diff = max_torque_difference(gvc, cl);
    let peak = max_torque(cl);
    println!("C5: max|τ_GVC − τ_CL| = {diff:.1} Nm of max|τ| = {peak:.1} Nm");
    assert!(diff < 0.2 * peak);
    assert!((max_torque(gvc) - peak).abs() < 0.05 * peak, "peaks differ");
}

#[test]
fn c8_kinetic_energy_decays_faster_with_gvc() {
    let [gvc, cl, _] = yasukawa();
    let (kg, kc) = (gvc.last("T"), cl.last("T"));
    println!("C8: K(2 s) GVC {kg:e} J, CL {kc:e} J");
    assert!(kg.ln() < kc.ln() - 5.0);
}

#[test]
fn c9_nqv_errors_vanish_and_classical_e3_is_slower() {
    let [nqv, cl] = ddarm();
    let t = nqv.convergence(1e-3).expect("NQV converges");
    let nj: Vec<f64> = (0..3)
        .map(|i| {
            nqv.joint_convergence(i, 1e-3)
                .expect("every NQV joint converges")
        })
        .collect();
    let cj: Vec<Option<f64>> = (0..3).map(|i| cl.joint_convergence(i, 1e-3)).collect();
    println!("C9: NQV t_conv {t:.3} s, per joint {nj:.3?}; CL per joint {cj:.3?}");
    // The paper: all NQV errors → 0 "after ≈ 1.6 s". Read as 1.6 ± 0.5 s (the width of the
    // figure's settling region), the claim has two sides. The upper holds; the lower does not
    // (NQV settles in ≈ 0.47 s), so the C9 row says "holds partly" and only the upper side
    // and the NQV-vs-CL order of e3 are asserted here.
    assert!(t < 1.6 + 0.5, "NQV settles after {t} s");
    // CL's e3 slower than NQV's, by more than the 0.5 s tolerance above.
    assert!(cj[2].is_none_or(|c3| c3 > nj[2] + 0.5), "CL e3 {:?}", cj[2]);
}

#[test]
fn c10_nqv_demands_a_large_initial_torque_on_joint_3() {
    let [nqv, cl] = ddarm();
    let (a, b) = (nqv.first("tau3").abs(), cl.first("tau3").abs());
    println!("C10: |τ3(0)| NQV {a:.1} Nm vs CL {b:.1} Nm");
    assert!(a > 2.0 * b);
}

#[test]
fn c12_kinetic_energy_decays_faster_with_nqv() {
    let [nqv, cl] = ddarm();
    let (kn, kc) = (nqv.last("T"), cl.last("T"));
    println!("C12: K(2 s) NQV {kn:e} J, CL {kc:e} J");
    assert!(kn.ln() < kc.ln() - 10.0);
}

#[test]
fn lyapunov_functions_do_not_increase() {
    let m = iqv_models::yasukawa::Yasukawa::default();
    for law in [
        Law::Classical,
        Law::Gvc(GvcWeighting::R1),
        Law::Gvc(GvcWeighting::R2),
        Law::Nqv,
        Law::Ngvc,
    ] {
        let run = herman::run(&m, "law", law, 10.0, 15.0, 150.0).unwrap();
        let v = run.column("lyapunov");
        assert!(v.len() > 900, "{law:?}: lyapunov not logged");
        let v0 = v[0];
        let worst = v.windows(2).map(|w| w[1] - w[0]).fold(f64::MIN, f64::max);
        println!(
            "{law:?}: V(0) = {v0:.3}, V(2 s) = {:.3e}, largest increase {worst:.2e}",
            v[v.len() - 1]
        );
        assert!(worst <= 1e-9 * v0, "{law:?}: V increased by {worst:e}");
        assert!(v[v.len() - 1] < 1e-3 * v0, "{law:?}: V did not decay");
    }
}
