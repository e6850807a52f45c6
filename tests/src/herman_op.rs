//! Herman 2011, operational-space experiments (IQV note §6.2) on the reconstructed heavy
//! Yasukawa arm (`models/yasukawa_heavy.yaml`: the chapter's override lists, viscous friction
//! F = diag{2, 2, 2}), with the 5-D task `x = [p_x, p_y, p_z, o_φ, o_ϑ]`.
//!
//! Reconstruction choices (\[R\] in the note, each a parameter here): the desired motion is
//! `x_d = FK(θ_d(t))` with the §6.1 joint quintic of duration `t_f`; the arm starts at
//! `θ_i + 0.2 rad`; ρ and δ are the damping of the left pseudo-inverse (hypothesis H1); gravity
//! is modelled (and compensated exactly, so it changes torques, not errors).
//!
//! | case | laws | k_D | Λ | k_P | ρ / δ | t_f |
//! |---|---|---|---|---|---|---|
//! | Fig. 5–6 | GVC (55) R1 and R2, CL (50) | 20 | 20 | 20 | ρ = 1 | 2 s |
//! | Fig. 7–8 | NGVC (59), CL (50) | 4 | 20 | 5 | δ = 0.25 | 1 s |

use crate::herman::trajectory;
use iqv_models::yasukawa_heavy::{YasukawaHeavy, YasukawaHeavyTool};
use iqv_runtime::control::joint::{GvcWeighting, Law};
use iqv_runtime::control::operational::{TaskController, TaskFromJoints, TaskGains};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::sim::{
    convergence_time, simulate_rk4_with, Log, Plant, Rk4Options, SimError, TorqueUpdate,
};
use iqv_runtime::trajectory::Quintic;
use std::fmt::Write;

/// Horizon of the operational-space runs.
pub const HORIZON: f64 = 3.0;

/// One run.
#[derive(Debug)]
pub struct OpRun {
    pub label: &'static str,
    pub law: Law,
    pub log: Log,
}

impl OpRun {
    pub fn column(&self, name: &str) -> &[f64] {
        self.log.column(name).unwrap_or(&[])
    }

    /// ‖e_x‖ over all five coordinates, per row.
    pub fn err_norm(&self) -> Vec<f64> {
        let (p, o) = (self.column("ep_norm"), self.column("eo_norm"));
        p.iter()
            .zip(o)
            .map(|(a, b)| (a * a + b * b).sqrt())
            .collect()
    }

    /// Time after which ‖e_x‖ stays below `threshold`.
    pub fn convergence(&self, threshold: f64) -> Option<f64> {
        convergence_time(self.log.t(), &self.err_norm(), threshold)
    }

    /// Time after which a column's |value| stays below `threshold`.
    pub fn column_convergence(&self, name: &str, threshold: f64) -> Option<f64> {
        let v: Vec<f64> = self.column(name).iter().map(|x| x.abs()).collect();
        convergence_time(self.log.t(), &v, threshold)
    }

    /// Value of a column at time ≥ `t` (first such row).
    pub fn at(&self, name: &str, t: f64) -> f64 {
        let i = self.log.t().partition_point(|x| *x < t);
        self.column(name).get(i).copied().unwrap_or(f64::NAN)
    }

    /// Largest |value| of a column over `[t0, t1]`.
    pub fn max_abs_between(&self, name: &str, t0: f64, t1: f64) -> f64 {
        self.log
            .t()
            .iter()
            .zip(self.column(name))
            .filter(|(t, _)| **t >= t0 && **t <= t1)
            .fold(0.0, |m, (_, v)| m.max(v.abs()))
    }

    pub fn last(&self, name: &str) -> f64 {
        self.column(name).last().copied().unwrap_or(f64::NAN)
    }
}

/// Simulates one operational-space law.
#[allow(clippy::too_many_arguments)]
pub fn run(
    label: &'static str,
    law: Law,
    kd: f64,
    lambda: f64,
    kp: f64,
    damping: f64,
    t_f: f64,
) -> Result<OpRun, SimError> {
    run_on(
        &YasukawaHeavy::default(),
        label,
        law,
        kd,
        lambda,
        kp,
        damping,
        t_f,
    )
}

/// [`run`] on a heavy arm with any parameters (the sensitivity study).
#[allow(clippy::too_many_arguments)]
pub fn run_on(
    model: &YasukawaHeavy,
    label: &'static str,
    law: Law,
    kd: f64,
    lambda: f64,
    kp: f64,
    damping: f64,
    t_f: f64,
) -> Result<OpRun, SimError> {
    let joints = Quintic::new(*trajectory().start(), *trajectory().goal(), t_f).expect("t_f > 0");
    let map = YasukawaHeavyTool { model };
    let reference = TaskFromJoints::<3, _, _> { joints, map };
    let gains = TaskGains {
        kd: SVector::repeat(kd),
        slope: SVector::repeat(lambda),
        kp: SVector::repeat(kp),
        damping,
    };
    let mut ctl = TaskController::new(model, map, reference, law, gains);
    let plant = Plant::new(model);
    let q0 = trajectory().start() + SVector::repeat(0.2);
    let opts = Rk4Options {
        log_every: 2e-3,
        torque: TorqueUpdate::PerStage,
        ..Rk4Options::new(5e-4)
    };
    let log = simulate_rk4_with(&plant, &mut ctl, q0, SVector::zeros(), HORIZON, &opts)?;
    Ok(OpRun { label, law, log })
}

/// The desired task `x_d(t) = FK(θ_d(t))` of a run with joint quintic duration `t_f` (Fig. 5:
/// `[p_dx, p_dy, p_dz, o_dφ, o_dϑ]`), sampled at `times`; one row per time.
pub fn desired(t_f: f64, times: &[f64]) -> Vec<[f64; 5]> {
    let model = YasukawaHeavy::default();
    let joints = Quintic::new(*trajectory().start(), *trajectory().goal(), t_f).expect("t_f > 0");
    let map = YasukawaHeavyTool { model: &model };
    let reference = TaskFromJoints::<3, _, _> { joints, map };
    times
        .iter()
        .map(|&t| {
            let x = reference.sample_task::<5>(t).q;
            [x[0], x[1], x[2], x[3], x[4]]
        })
        .collect()
}

/// `t_f` of the Fig. 5–6 case.
pub const TF_GVC: f64 = 2.0;
/// `t_f` of the Fig. 7–8 case.
pub const TF_NGVC: f64 = 1.0;

/// The Fig. 5–6 case: GVC (R1 and R2) against CL.
pub fn gvc_case() -> Result<[OpRun; 3], SimError> {
    Ok([
        run(
            "GVC R1",
            Law::Gvc(GvcWeighting::R1),
            20.0,
            20.0,
            20.0,
            1.0,
            TF_GVC,
        )?,
        run(
            "GVC R2",
            Law::Gvc(GvcWeighting::R2),
            20.0,
            20.0,
            20.0,
            1.0,
            TF_GVC,
        )?,
        run("CL", Law::Classical, 20.0, 20.0, 20.0, 1.0, TF_GVC)?,
    ])
}

/// The Fig. 7–8 case: NGVC against CL.
pub fn ngvc_case() -> Result<[OpRun; 2], SimError> {
    ngvc_case_on(&YasukawaHeavy::default())
}

/// The Fig. 7–8 case on a heavy arm with any parameters (the sensitivity study's C20, C21).
pub fn ngvc_case_on(m: &YasukawaHeavy) -> Result<[OpRun; 2], SimError> {
    Ok([
        run_on(m, "NGVC", Law::Ngvc, 4.0, 20.0, 5.0, 0.25, TF_NGVC)?,
        run_on(m, "CL", Law::Classical, 4.0, 20.0, 5.0, 0.25, TF_NGVC)?,
    ])
}

fn t(x: Option<f64>) -> String {
    x.map_or(format!("> {HORIZON} s"), |v| format!("{v:.2} s"))
}

/// Largest |τ| over the run and the joints.
pub fn max_torque(r: &OpRun) -> f64 {
    (1..=3)
        .map(|i| r.max_abs_between(&format!("tau{i}"), 0.0, HORIZON))
        .fold(0.0, f64::max)
}

/// The text report of both cases.
pub fn report(gvc: &[OpRun; 3], ngvc: &[OpRun; 2]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Herman 2011, operational-space experiments (reconstructed, IQV note §6.2)"
    );
    let _ = writeln!(s, "heavy Yasukawa arm, 5-D task, x_d = FK(quintic), start +0.2 rad, F = diag(2,2,2), horizon {HORIZON} s\n");
    let _ = writeln!(
        s,
        "{:<6} {:<8} {:>12} {:>12} {:>12} {:>12} {:>10} {:>10}",
        "case", "run", "t(‖e‖<1e-2)", "t(‖e‖<1e-3)", "‖e_p‖(3 s)", "‖e_o‖(3 s)", "K(3 s)", "max|τ|"
    );
    for (case, runs) in [("Fig.6", &gvc[..]), ("Fig.7", &ngvc[..])] {
        for r in runs {
            let _ = writeln!(
                s,
                "{:<6} {:<8} {:>12} {:>12} {:>12.2e} {:>12.2e} {:>10.2e} {:>10.0}",
                case,
                r.label,
                t(r.convergence(1e-2)),
                t(r.convergence(1e-3)),
                r.last("ep_norm"),
                r.last("eo_norm"),
                r.last("T"),
                max_torque(r)
            );
        }
    }
    let (r1, r2, cl) = (&gvc[0], &gvc[1], &gvc[2]);
    let (ng, cl7) = (&ngvc[0], &ngvc[1]);
    let _ = writeln!(s, "\nClaims (IQV note §7):");
    let _ = writeln!(
        s,
        "C13 GVC errors → 0 after ≈ 2 s, CL > 3 s: R1 {}, R2 {}, CL {} (t(‖e‖<1e-2))",
        t(r1.convergence(1e-2)),
        t(r2.convergence(1e-2)),
        t(cl.convergence(1e-2))
    );
    let cross = |a: &OpRun, b: &OpRun| -> Option<f64> {
        // First time after which a's orientation error stays below b's.
        let (ta, ea, eb) = (a.log.t(), a.column("eo_norm"), b.column("eo_norm"));
        let n = ta.len().min(ea.len()).min(eb.len());
        let last_bad = (0..n).rposition(|i| ea[i] >= eb[i])?;
        ta.get(last_bad + 1).copied()
    };
    let _ = writeln!(s, "C14 ‖e_o‖: CL smaller early, GVC better after ≈ 0.9–1 s: R2 below CL from {} on; at 0.3 s R2 {:.3} vs CL {:.3}", t(cross(r2, cl)), r2.at("eo_norm", 0.3), cl.at("eo_norm", 0.3));
    let _ = writeln!(
        s,
        "C15 after 1 s K decays faster with GVC: K(2.5 s) R2 {:.2e} vs CL {:.2e} J",
        r2.at("T", 2.5),
        cl.at("T", 2.5)
    );
    let _ = writeln!(
        s,
        "C16 ‖e_p‖_GVC < ‖e_p‖_CL: at 3 s R1 {:.2e}, R2 {:.2e}, CL {:.2e}",
        r1.last("ep_norm"),
        r2.last("ep_norm"),
        cl.last("ep_norm")
    );
    let _ = writeln!(s, "C17 GVC τ3 large before 0.2 s, comparable after 0.3 s: max|τ3| on [0, 0.2] R2 {:.0} vs CL {:.0} Nm; on [0.3, 3] {:.0} vs {:.0} Nm", r2.max_abs_between("tau3", 0.0, 0.2), cl.max_abs_between("tau3", 0.0, 0.2), r2.max_abs_between("tau3", 0.3, HORIZON), cl.max_abs_between("tau3", 0.3, HORIZON));
    let _ = writeln!(s, "C18 NGVC errors → 0 after ≈ 1.5 s, CL not by 3 s: NGVC {} / CL {} (t(‖e‖<1e-2)); ‖e‖(3 s) CL {:.2e}", t(ng.convergence(1e-2)), t(cl7.convergence(1e-2)), cl7.err_norm().last().unwrap_or(&f64::NAN));
    let _ = writeln!(
        s,
        "C19 NGVC max torques not much larger than CL: {:.0} vs {:.0} Nm (×{:.2})",
        max_torque(ng),
        max_torque(cl7),
        max_torque(ng) / max_torque(cl7)
    );
    let kmax: Vec<f64> = (1..=3)
        .map(|i| ng.max_abs_between(&format!("K{i}"), 0.0, HORIZON))
        .collect();
    let _ = writeln!(s, "C21 NGVC: peak K_k {:.0} / {:.0} / {:.0} J (claim: K3 dominant, K peak ≈ 140 J); K(2 s) NGVC {:.2e} vs CL {:.2e} J", kmax[0], kmax[1], kmax[2], ng.at("T", 2.0), cl7.at("T", 2.0));
    s
}

/// The extent of the desired motion of Fig. 5 over `[0, HORIZON]`.
#[derive(Debug, Clone, Copy)]
pub struct DesiredExtent {
    pub t_f: f64,
    /// Largest p_dz \[m\].
    pub pz_max: f64,
    /// Smallest of p_dx, p_dy \[m\].
    pub pxy_min: f64,
    /// Range of o_dφ and o_dϑ together \[rad\].
    pub o_range: (f64, f64),
    /// Whether p_dz is the highest position curve at every sample.
    pub pz_highest: bool,
    /// Last time x_d still moves (|ẋ_d| > 1e-6 by finite differences) \[s\].
    pub moving_until: f64,
}

/// [`DesiredExtent`] of the desired task with joint quintic duration `t_f`, on a 2 ms grid.
pub fn desired_extent(t_f: f64) -> DesiredExtent {
    let times: Vec<f64> = (0..=1500).map(|i| f64::from(i) * 2e-3).collect();
    let x = desired(t_f, &times);
    let fold = |f: &dyn Fn(&[f64; 5]) -> f64, init: f64, m: fn(f64, f64) -> f64| {
        x.iter().fold(init, |a, r| m(a, f(r)))
    };
    let moving_until = x
        .windows(2)
        .zip(&times)
        .filter(|(w, _)| (0..5).any(|k| (w[1][k] - w[0][k]).abs() > 1e-6 * 2e-3))
        .map(|(_, t)| *t)
        .fold(0.0, f64::max);
    DesiredExtent {
        t_f,
        pz_max: fold(&|r| r[2], f64::NEG_INFINITY, f64::max),
        pxy_min: fold(&|r| r[0].min(r[1]), f64::INFINITY, f64::min),
        o_range: (
            fold(&|r| r[3].min(r[4]), f64::INFINITY, f64::min),
            fold(&|r| r[3].max(r[4]), f64::NEG_INFINITY, f64::max),
        ),
        pz_highest: x.iter().all(|r| r[2] >= r[0] && r[2] >= r[1]),
        moving_until,
    }
}

/// Time after which each orientation-error component (e_oφ, e_oϑ: Fig. 7(b, d)) stays below
/// `threshold`.
pub fn orientation_settling(r: &OpRun, threshold: f64) -> [Option<f64>; 2] {
    ["ex4", "ex5"].map(|c| r.column_convergence(c, threshold))
}

/// The report lines of Fig. 5 and Fig. 7(b, d).
pub fn report_more(_gvc: &[OpRun; 3], ngvc: &[OpRun; 2]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\nFig. 5, desired motion x_d = FK(θ_d) [R] over [0, {HORIZON}] s (paper: p_dz highest, up to ≈ 2 m; p_dx, p_dy down to ≈ −1.5 m; o_d within ≈ −2…1.5 rad; moving over the whole 3 s):");
    for tf in [TF_GVC, TF_NGVC] {
        let d = desired_extent(tf);
        let _ = writeln!(
            s,
            "  t_f = {tf} s: max p_dz {:.2} m (highest throughout: {}), min(p_dx, p_dy) {:.2} m, o_d {:.2}…{:.2} rad, moving until {:.2} s",
            d.pz_max, d.pz_highest, d.pxy_min, d.o_range.0, d.o_range.1, d.moving_until
        );
    }
    let d = desired_extent(3.0);
    let _ = writeln!(
        s,
        "  (not run: the note's t_f ≈ 3 s reading moves until {:.2} s, max p_dz {:.2} m, min(p_dx, p_dy) {:.2} m)",
        d.moving_until, d.pz_max, d.pxy_min
    );
    let (ng, cl) = (&ngvc[0], &ngvc[1]);
    let [a, b] = orientation_settling(ng, 1e-3);
    let [c, d] = orientation_settling(cl, 1e-2);
    let _ = writeln!(
        s,
        "Fig. 7(b, d), orientation-error components: NGVC |e_oφ|, |e_oϑ| < 1e-3 from {} / {}; CL < 1e-2 from {} / {}; |e_o| at 3 s NGVC ({:.1e}, {:.1e}), CL ({:.1e}, {:.1e}) rad",
        t(a),
        t(b),
        t(c),
        t(d),
        ng.last("ex4"),
        ng.last("ex5"),
        cl.last("ex4"),
        cl.last("ex5")
    );
    s
}
