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
            2.0,
        )?,
        run(
            "GVC R2",
            Law::Gvc(GvcWeighting::R2),
            20.0,
            20.0,
            20.0,
            1.0,
            2.0,
        )?,
        run("CL", Law::Classical, 20.0, 20.0, 20.0, 1.0, 2.0)?,
    ])
}

/// The Fig. 7–8 case: NGVC against CL.
pub fn ngvc_case() -> Result<[OpRun; 2], SimError> {
    ngvc_case_on(&YasukawaHeavy::default())
}

/// The Fig. 7–8 case on a heavy arm with any parameters (the sensitivity study's C20, C21).
pub fn ngvc_case_on(m: &YasukawaHeavy) -> Result<[OpRun; 2], SimError> {
    Ok([
        run_on(m, "NGVC", Law::Ngvc, 4.0, 20.0, 5.0, 0.25, 1.0)?,
        run_on(m, "CL", Law::Classical, 4.0, 20.0, 5.0, 0.25, 1.0)?,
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
