//! Herman's operational-space claims (IQV note §7, C13–C21) on the reconstructed heavy Yasukawa
//! arm, and generic operational-space behaviour: convergence on square tasks from random
//! starts, bounded torques through a singularity with damping, an error without it.

use iqv_runtime::control::joint::{GvcWeighting, Law};
use iqv_runtime::control::operational::{Direct, TaskController, TaskGains};
use iqv_runtime::control::{ControlError, Index};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options, TorqueUpdate};
use iqv_runtime::trajectory::SetPoint;
use iqv_runtime::TaskMap;
use iqv_tests::claims_op::ln_slope;
use iqv_tests::herman_op::{self, max_torque, OpRun, HORIZON};
use iqv_tests::rng::Rng;
use std::sync::OnceLock;

fn gvc() -> &'static [OpRun; 3] {
    static R: OnceLock<[OpRun; 3]> = OnceLock::new();
    R.get_or_init(|| herman_op::gvc_case().unwrap())
}

fn ngvc() -> &'static [OpRun; 2] {
    static R: OnceLock<[OpRun; 2]> = OnceLock::new();
    R.get_or_init(|| herman_op::ngvc_case().unwrap())
}

#[test]
fn c13_gvc_converges_in_about_two_seconds_and_classical_does_not() {
    let [r1, r2, cl] = gvc();
    let t2 = r2.convergence(1e-2);
    println!(
        "C13: t(‖e‖<1e-2) R1 {:?}, R2 {t2:?}, CL {:?}",
        r1.convergence(1e-2),
        cl.convergence(1e-2)
    );
    let t2 = t2.expect("inertia-weighted GVC converges");
    assert!(t2 < 2.6, "{t2}");
    assert!(cl.convergence(1e-2).is_none(), "CL needs more than 3 s");
    // The reconstruction finding: the unweighted R1 law behaves like CL here (note §4.6): its
    // position error is within −20 %…+25 % of CL's at every sample after the motion's first second.
    let (lo, hi) = iqv_tests::verdict::ratio_range(
        r1.log.t(),
        r1.column("ep_norm"),
        cl.column("ep_norm"),
        1.0,
        f64::INFINITY,
    );
    assert!(lo >= 0.8 && hi <= 1.25, "‖e_p‖ R1 / CL ×{lo}…×{hi}");
}

#[test]
fn c15_c16_gvc_reduces_energy_and_position_error_faster() {
    let [_, r2, cl] = gvc();
    // C15 speaks of a period ("after 1 s K_GVC decays faster"): the ln K slopes fitted over
    // [1, 3] s (from 1 s to the end of Fig. 6(e)), and K_GVC below K_CL at every sample from
    // 2 s to the end.
    let (s2, sc) = (
        ln_slope(r2, "T", 1.0, HORIZON),
        ln_slope(cl, "T", 1.0, HORIZON),
    );
    let lower_from = r2
        .log
        .t()
        .iter()
        .zip(r2.column("T").iter().zip(cl.column("T")))
        .rposition(|(_, (g, c))| g >= c)
        .map_or(Some(0.0), |i| r2.log.t().get(i + 1).copied());
    let (eg, ec) = (r2.last("ep_norm"), cl.last("ep_norm"));
    println!(
        "C15: d ln K/dt on [1, 3] s GVC {s2:.2} vs CL {sc:.2} 1/s; K_GVC < K_CL from {lower_from:?} s; C16: ‖e_p‖(3 s) {eg:e} vs {ec:e}"
    );
    // "Faster" as Fig. 6(e)'s ln K axis shows it: over the 2 s window the fitted lines part by
    // more than one unit of ln K (a factor e), i.e. the slopes differ by > 1/(2 s).
    assert!(s2 < sc - 1.0 / 2.0, "slopes GVC {s2} vs CL {sc}");
    assert!(
        lower_from.is_some_and(|t| t <= 2.0),
        "K_GVC not below K_CL throughout [2, 3] s: from {lower_from:?}"
    );
    // C16: "‖e_p‖_GVC < ‖e_p‖_CL" at the end of the run by two orders (the verdict's ≥ 10×).
    assert!(eg < 1e-2 * ec);
}

#[test]
fn c17_gvc_demands_a_large_early_torque_on_joint_3() {
    let [_, r2, cl] = gvc();
    let early = (
        r2.max_abs_between("tau3", 0.0, 0.2),
        cl.max_abs_between("tau3", 0.0, 0.2),
    );
    let later = (
        r2.max_abs_between("tau3", 0.3, HORIZON),
        cl.max_abs_between("tau3", 0.3, HORIZON),
    );
    println!(
        "C17: max|τ3| before 0.2 s GVC {:.0} vs CL {:.0}; after 0.3 s {:.0} vs {:.0} (×{:.2})",
        early.0,
        early.1,
        later.0,
        later.1,
        later.0 / later.1
    );
    // "Large" before 0.2 s against "smaller" CL: Fig. 6(h)'s axis reaches ≈ 600 N·m for GVC;
    // a curve that needs its own axis is ≥ 3× the other.
    assert!(early.0 > 3.0 * early.1);
    // "Comparable after ≈ 0.3 s": drawn on one axis, the maxima within a factor 2 (the
    // verdict's threshold; a factor 3 would also admit the early peaks' disparity).
    let ratio = later.0 / later.1;
    assert!((0.5..=2.0).contains(&ratio), "after 0.3 s: ×{ratio}");
}

#[test]
fn c18_c19_c21_ngvc_converges_with_comparable_torques() {
    let [ng, cl] = ngvc();
    let t = ng.convergence(1e-2).expect("NGVC converges");
    let ratio = max_torque(ng) / max_torque(cl);
    let (kn, kc) = (ng.at("T", 2.0), cl.at("T", 2.0));
    println!(
        "C18: NGVC {t:.2} s, CL {:?}; C19: max|τ| ratio {ratio:.2}; C21: K(2 s) {kn:e} vs {kc:e}",
        cl.convergence(1e-2)
    );
    assert!(t < 1.6);
    assert!(cl.convergence(1e-2).is_none());
    assert!(ratio < 1.5, "NGVC torques not much larger than CL's");
    assert!(kn < 1e-2 * kc, "after ≈ 1 s K decays faster with NGVC");
}

fn setpoint_run(
    damping: f64,
    q_goal: SVector<f64, 3>,
    q0: SVector<f64, 3>,
    law: Law,
) -> (f64, f64) {
    let m = iqv_models::yasukawa::Yasukawa::default();
    let map = m.position();
    let goal = SetPoint::new(map.value(&q_goal));
    let gains = TaskGains {
        kd: SVector::repeat(10.0),
        slope: SVector::repeat(10.0),
        kp: SVector::repeat(50.0),
        damping,
    };
    let mut c = TaskController::new(&m, map, Direct(goal), law, gains);
    let plant = Plant::new(&m);
    let opts = Rk4Options {
        log_every: 1e-2,
        torque: TorqueUpdate::ZeroOrderHold,
        ..Rk4Options::new(1e-3)
    };
    let log = simulate_rk4_with(&plant, &mut c, q0, SVector::zeros(), 4.0, &opts).unwrap();
    let e = log.column("ep_norm").unwrap();
    let tau_max = (1..=3)
        .flat_map(|i| log.column(&format!("tau{i}")).unwrap().iter().copied())
        .fold(0.0f64, |a, b| a.max(b.abs()));
    (*e.last().unwrap(), tau_max)
}

#[test]
fn square_task_errors_converge_from_random_starts() {
    let mut rng = Rng::new(77);
    for law in [Law::Classical, Law::Gvc(GvcWeighting::R1), Law::Ngvc] {
        for _ in 0..4 {
            // A goal away from the singular configurations (bent elbow, wrist off the base axis).
            let q_goal = SVector::from([
                rng.uniform(-2.0, 2.0),
                rng.uniform(0.3, 1.2),
                rng.uniform(-2.0, -0.6),
            ]);
            let q0 = q_goal + rng.svector::<3>(-0.25, 0.25);
            let (e, _) = setpoint_run(1e-6, q_goal, q0, law);
            assert!(
                e < 1e-4,
                "{law:?}: ‖e_p‖(4 s) = {e:e} from {q0} to {q_goal}"
            );
        }
    }
}

#[test]
fn damping_keeps_a_singular_task_bounded_and_zero_damping_is_an_error() {
    let m = iqv_models::yasukawa::Yasukawa::default();
    // Stretched arm (q3 = 0) pointing straight up (q2 = π/2): the position Jacobian is singular.
    let singular = SVector::from([0.3, std::f64::consts::FRAC_PI_2, 0.0]);
    let goal = SetPoint::new(m.position().value(&singular) + SVector::from([0.0, 0.0, -0.05]));
    let g = |damping| TaskGains {
        kd: SVector::repeat(10.0),
        slope: SVector::repeat(10.0),
        kp: SVector::repeat(50.0),
        damping,
    };
    let mut undamped = TaskController::new(&m, m.position(), Direct(goal), Law::Ngvc, g(0.0));
    let r = undamped.step(0.0, &singular, &SVector::zeros());
    assert!(
        matches!(r, Err(ControlError::Singular { quantity, index: Index::Pivot(_), .. }) if quantity.starts_with('J')),
        "{r:?}"
    );
    let mut damped = TaskController::new(&m, m.position(), Direct(goal), Law::Ngvc, g(0.05));
    let tau = damped.step(0.0, &singular, &SVector::zeros()).unwrap();
    assert!(
        tau.iter().all(|x| x.is_finite()) && tau.amax() < 1e4,
        "{tau}"
    );
    // And a closed loop started at the singularity stays bounded.
    let (_, tau_max) = setpoint_run(0.05, singular, singular, Law::Ngvc);
    assert!(tau_max < 1e4, "{tau_max}");
}

#[test]
fn redundant_task_uses_the_right_pseudo_inverse() {
    // Panda, 6-D flange task on 7 joints: track a set-point near the start.
    let m = iqv_models::panda::Panda::default();
    let q_goal = SVector::from([0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5]);
    let goal = SetPoint::new(m.flange().value(&q_goal));
    let gains = TaskGains {
        kd: SVector::repeat(2.0),
        slope: SVector::repeat(8.0),
        kp: SVector::repeat(20.0),
        damping: 1e-4,
    };
    let mut c = TaskController::new(&m, m.flange(), Direct(goal), Law::Ngvc, gains);
    let plant = Plant::new(&m);
    let q0 = q_goal + SVector::repeat(0.05);
    let opts = Rk4Options {
        log_every: 1e-2,
        torque: TorqueUpdate::ZeroOrderHold,
        ..Rk4Options::new(5e-4)
    };
    let log = simulate_rk4_with(&plant, &mut c, q0, SVector::zeros(), 3.0, &opts).unwrap();
    let ep = *log.column("ep_norm").unwrap().last().unwrap();
    let eo = *log.column("eo_norm").unwrap().last().unwrap();
    println!("panda flange: ‖e_p‖ {ep:e} m, ‖e_o‖ {eo:e} rad after 3 s");
    assert!(ep < 1e-3 && eo < 1e-3);
}

#[test]
fn operational_space_figures_render() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("herman_op_figures");
    std::fs::create_dir_all(&dir).unwrap();
    let paths = iqv_tests::plot_op::figures(&dir, gvc(), ngvc()).unwrap();
    assert_eq!(paths.len(), 3, "Figs. 6, 7 and 8");
    for (p, titles) in paths.iter().zip([
        [
            "(a) GVC R2: position errors",
            "(f) ln‖e_p‖",
            "(i) CL: joint torques",
        ],
        [
            "(a) NGVC: position errors",
            "(b) NGVC: orientation errors",
            "(f) CL: joint torques",
        ],
        [
            "(b) NGVC: other entries of Φ",
            "(c) NGVC: K1..K3",
            "(d) ln K",
        ],
    ]) {
        let svg = std::fs::read_to_string(p).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        for t in titles {
            assert!(svg.contains(t), "{}: no panel `{t}`", p.display());
        }
        assert!(!svg.contains("no data"), "{}: an empty panel", p.display());
    }
}
