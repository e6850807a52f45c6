//! Herman 2011, joint-space experiments (IQV note §6.1), on the bundled reconstructed models.
//!
//! Set-up: quintic from θ_i = (π/3, π, −π/2) to θ_f = (−2π/3, 0, π/2) in t_f = 1 s, start
//! θ(0) = θ_i + 0.2 rad, θ̇(0) = 0, horizon 2 s; continuous-time closed loop (controller
//! evaluated at every RK4 stage, dt = 0.5 ms, as in the note's §8 check); plant = controller
//! model (no mismatch), F = 0.
//!
//! | run | robot | law | k_D | Λ | k_P |
//! |---|---|---|---|---|---|
//! | Fig. 3 GVC | Yasukawa | GVC (30), R1 | 10 | 15 | 150 |
//! | Fig. 3 CL | Yasukawa | classical (28) | 10 | 30 | – |
//! | C4 CL | Yasukawa | classical | 10 | 15 | – |
//! | Fig. 4 NQV | DDArm | NQV (42) | 10 | 15 | 150 |
//! | Fig. 4 CL (also Fig. 2's CL) | DDArm | classical | 10 | 15 | – |
//! | Fig. 2 GVC [R: gains not in the notes] | DDArm | GVC (30), R1 | 10 | 15 | 150 |
//!
//! The CL runs with a larger k_D (p. 275) are in [`crate::herman_kd`].

use iqv_runtime::control::joint::{Gains, GvcWeighting, JointController, Law};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::sim::{
    convergence_time, simulate_rk4_with, tracking_error_norm, Log, Plant, Rk4Options, SimError,
    TorqueUpdate,
};
use iqv_runtime::trajectory::Quintic;
use iqv_runtime::{CoriolisMatrix, Factorizations, ForwardDynamics, MassMatrixDot};
use std::f64::consts::PI;
use std::fmt::Write;

/// Horizon of the joint-space runs.
pub const HORIZON: f64 = 2.0;
/// Integration step.
pub const DT: f64 = 5e-4;
/// Logging period.
pub const LOG_EVERY: f64 = 2e-3;

/// The §6.1 desired motion.
pub fn trajectory() -> Quintic<3> {
    Quintic::new(
        SVector::from([PI / 3.0, PI, -PI / 2.0]),
        SVector::from([-2.0 * PI / 3.0, 0.0, PI / 2.0]),
        1.0,
    )
    .expect("valid quintic")
}

/// One closed-loop run and its summary numbers.
#[derive(Debug)]
pub struct Run {
    pub label: &'static str,
    pub law: Law,
    pub log: Log,
    /// `‖θ_d − θ‖` at every log row.
    pub err_norm: Vec<f64>,
}

impl Run {
    /// Time after which `‖e‖` stays below `threshold` (the note's t_conv uses 1e-3).
    pub fn convergence(&self, threshold: f64) -> Option<f64> {
        convergence_time(self.log.t(), &self.err_norm, threshold)
    }

    /// Time after which `|e_i|` stays below `threshold`.
    pub fn joint_convergence(&self, i: usize, threshold: f64) -> Option<f64> {
        let e: Vec<f64> = self
            .column(&format!("e{}", i + 1))
            .iter()
            .map(|x| x.abs())
            .collect();
        convergence_time(self.log.t(), &e, threshold)
    }

    /// A logged column (empty if absent).
    pub fn column(&self, name: &str) -> &[f64] {
        self.log.column(name).unwrap_or(&[])
    }

    /// Value of a column at the last row.
    pub fn last(&self, name: &str) -> f64 {
        self.column(name).last().copied().unwrap_or(f64::NAN)
    }

    /// Largest |value| of a column.
    pub fn max_abs(&self, name: &str) -> f64 {
        self.column(name).iter().fold(0.0, |a, b| a.max(b.abs()))
    }

    /// Value of a column at the first row (t = 0).
    pub fn first(&self, name: &str) -> f64 {
        self.column(name).first().copied().unwrap_or(f64::NAN)
    }

    /// Least-squares slope of `ln` of a column against `t` over `[t0, t1]` (1/s): the decay
    /// rate a reader takes from a log-scale plot such as Fig. 2(i).
    pub fn ln_slope(&self, name: &str, t0: f64, t1: f64) -> f64 {
        let pts: Vec<(f64, f64)> = self
            .log
            .t()
            .iter()
            .zip(self.column(name))
            .filter(|(t, y)| **t >= t0 && **t <= t1 && **y > 0.0)
            .map(|(t, y)| (*t, y.ln()))
            .collect();
        let n = pts.len() as f64;
        let (mt, my) = pts
            .iter()
            .fold((0.0, 0.0), |(a, b), (t, y)| (a + t / n, b + y / n));
        let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), (t, y)| {
            (a + (t - mt) * (y - my), b + (t - mt) * (t - mt))
        });
        num / den
    }

    /// Time integral of a column (trapezoidal).
    pub fn integral(&self, name: &str) -> f64 {
        let (t, y) = (self.log.t(), self.column(name));
        (1..y.len().min(t.len()))
            .map(|i| 0.5 * (y[i] + y[i - 1]) * (t[i] - t[i - 1]))
            .sum()
    }
}

fn gains(kd: f64, lambda: f64, kp: f64) -> Gains<3> {
    Gains {
        kd: SVector::repeat(kd),
        slope: SVector::repeat(lambda),
        kp: SVector::repeat(kp),
    }
}

/// Simulates one law on `model` with the §6.1 set-up.
pub fn run<M: ForwardDynamics<3> + CoriolisMatrix<3> + MassMatrixDot<3> + Factorizations<3>>(
    model: &M,
    label: &'static str,
    law: Law,
    kd: f64,
    lambda: f64,
    kp: f64,
) -> Result<Run, SimError> {
    let traj = trajectory();
    let mut ctl = JointController::new(model, traj, law, gains(kd, lambda, kp));
    let plant = Plant::new(model);
    let q0 = trajectory().start() + SVector::repeat(0.2);
    let opts = Rk4Options {
        log_every: LOG_EVERY,
        torque: TorqueUpdate::PerStage,
        ..Rk4Options::new(DT)
    };
    let log = simulate_rk4_with(&plant, &mut ctl, q0, SVector::zeros(), HORIZON, &opts)?;
    let err_norm = tracking_error_norm(&log, &traj);
    Ok(Run {
        label,
        law,
        log,
        err_norm,
    })
}

/// The Yasukawa experiment (Fig. 3): GVC, CL with Λ = 30, CL with GVC's Λ = 15.
pub fn yasukawa() -> Result<[Run; 3], SimError> {
    yasukawa_on(&iqv_models::yasukawa::Yasukawa::default())
}

/// The Fig. 3 runs on a Yasukawa arm with any parameters (the sensitivity study).
pub fn yasukawa_on(m: &iqv_models::yasukawa::Yasukawa) -> Result<[Run; 3], SimError> {
    Ok([
        yasukawa_gvc(m)?,
        run(m, "CL", Law::Classical, 10.0, 30.0, 0.0)?,
        run(m, "CL (Λ=15)", Law::Classical, 10.0, 15.0, 0.0)?,
    ])
}

/// The Fig. 3 GVC run on a Yasukawa arm with any parameters (the sensitivity study's C6).
pub fn yasukawa_gvc(m: &iqv_models::yasukawa::Yasukawa) -> Result<Run, SimError> {
    run(m, "GVC", Law::Gvc(GvcWeighting::R1), 10.0, 15.0, 150.0)
}

/// The DDArm experiment (Fig. 4): NQV against CL with the same k_D and Λ.
pub fn ddarm() -> Result<[Run; 2], SimError> {
    ddarm_on(&iqv_models::ddarm::Ddarm::default())
}

/// The Fig. 4 runs on a DDArm with any parameters (the sensitivity study's C11).
pub fn ddarm_on(m: &iqv_models::ddarm::Ddarm) -> Result<[Run; 2], SimError> {
    Ok([
        run(m, "NQV", Law::Nqv, 10.0, 15.0, 150.0)?,
        run(m, "CL", Law::Classical, 10.0, 15.0, 0.0)?,
    ])
}

/// The DDArm under GVC (Fig. 2, C1 and C2; the note has no gains for it, §6.1's GVC set is
/// used, and Fig. 4's CL run, k_D = 10 and Λ = 15, is its CL).
pub fn ddarm_gvc() -> Result<Run, SimError> {
    ddarm_gvc_on(&iqv_models::ddarm::Ddarm::default())
}

/// The C1 run on a DDArm with any parameters (the sensitivity study).
pub fn ddarm_gvc_on(m: &iqv_models::ddarm::Ddarm) -> Result<Run, SimError> {
    run(m, "GVC", Law::Gvc(GvcWeighting::R1), 10.0, 15.0, 150.0)
}

fn fmt_time(t: Option<f64>) -> String {
    t.map_or("> 2 s".to_string(), |t| format!("{t:.3} s"))
}

/// Index (0-based) of the largest of three columns `prefix1..3` at each row, and the share of
/// rows where each is largest.
pub fn dominance(run: &Run, prefix: &str) -> [f64; 3] {
    let cols: Vec<&[f64]> = (1..=3)
        .map(|i| run.column(&format!("{prefix}{i}")))
        .collect();
    let n = cols[0].len().max(1);
    let mut count = [0usize; 3];
    for r in 0..cols[0].len() {
        let best = (0..3)
            .max_by(|&a, &b| cols[a][r].total_cmp(&cols[b][r]))
            .unwrap_or(0);
        count[best] += 1;
    }
    count.map(|c| c as f64 / n as f64)
}

/// Largest torque difference between two runs, over time and joints.
pub fn max_torque_difference(a: &Run, b: &Run) -> f64 {
    (1..=3)
        .map(|i| {
            let (x, y) = (a.column(&format!("tau{i}")), b.column(&format!("tau{i}")));
            x.iter()
                .zip(y)
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
        })
        .fold(0.0, f64::max)
}

/// Largest |τ| over time and joints.
pub fn max_torque(run: &Run) -> f64 {
    (1..=3)
        .map(|i| run.max_abs(&format!("tau{i}")))
        .fold(0.0, f64::max)
}

/// The text report of both experiments.
pub fn report(yas: &[Run; 3], dd: &[Run; 2], dd_gvc: &Run) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Herman 2011, joint-space experiments (reconstructed models and laws, IQV note §6.1)"
    );
    let _ = writeln!(
        s,
        "t_conv = time after which ‖e‖ stays below the threshold; horizon {HORIZON} s\n"
    );
    let _ = writeln!(
        s,
        "{:<12} {:<10} {:>11} {:>11} {:>11} {:>11} {:>12}",
        "robot", "run", "t(‖e‖<1e-2)", "t(‖e‖<1e-3)", "‖e‖(2 s)", "K(2 s) [J]", "max|τ| [Nm]"
    );
    for (robot, runs) in [("yasukawa", &yas[..]), ("ddarm", &dd[..])] {
        for r in runs {
            let _ = writeln!(
                s,
                "{:<12} {:<10} {:>11} {:>11} {:>11.2e} {:>11.2e} {:>12.1}",
                robot,
                r.label,
                fmt_time(r.convergence(1e-2)),
                fmt_time(r.convergence(1e-3)),
                r.err_norm.last().copied().unwrap_or(f64::NAN),
                r.last("T"),
                max_torque(r),
            );
        }
    }
    let (gvc, cl, cl15) = (&yas[0], &yas[1], &yas[2]);
    let (nqv, ddcl) = (&dd[0], &dd[1]);
    let _ = writeln!(s, "\nClaims (Herman's checklist, IQV note §7):");
    let _ = writeln!(
        s,
        "C3  Yasukawa: t_conv GVC {} < CL {}; ln‖e‖(2 s) GVC {:.2} vs CL {:.2}",
        fmt_time(gvc.convergence(1e-3)),
        fmt_time(cl.convergence(1e-3)),
        gvc.err_norm.last().unwrap_or(&f64::NAN).ln(),
        cl.err_norm.last().unwrap_or(&f64::NAN).ln()
    );
    let _ = writeln!(
        s,
        "C4  CL with Λ=15: t(‖e‖<1e-2) {} vs Λ=30 {}; ‖e‖(2 s) {:.3e} vs {:.3e}",
        fmt_time(cl15.convergence(1e-2)),
        fmt_time(cl.convergence(1e-2)),
        cl15.err_norm.last().unwrap_or(&f64::NAN),
        cl.err_norm.last().unwrap_or(&f64::NAN)
    );
    let _ = writeln!(
        s,
        "C5  max|τ_GVC − τ_CL| = {:.1} Nm against max|τ| = {:.1} Nm ({:.0} %)",
        max_torque_difference(gvc, cl),
        max_torque(cl),
        100.0 * max_torque_difference(gvc, cl) / max_torque(cl)
    );
    let nd = dominance(gvc, "N");
    let _ = writeln!(
        s,
        "C6  Yasukawa GVC: share of time each N_k is largest: N1 {:.0} %, N2 {:.0} %, N3 {:.0} % (claim: N3 mostly; depends on the lost Table 2)",
        100.0 * nd[0],
        100.0 * nd[1],
        100.0 * nd[2]
    );
    let kint: Vec<f64> = (1..=3).map(|i| gvc.integral(&format!("K{i}"))).collect();
    let ktot: f64 = kint.iter().sum();
    let _ = writeln!(
        s,
        "C7  Yasukawa GVC: ∫K_k dt shares {:.0} % / {:.0} % / {:.0} % (claim: K2 largest)",
        100.0 * kint[0] / ktot,
        100.0 * kint[1] / ktot,
        100.0 * kint[2] / ktot
    );
    let _ = writeln!(
        s,
        "C8  Yasukawa: K(2 s) GVC {:.2e} J vs CL {:.2e} J (ln K {:.1} vs {:.1})",
        gvc.last("T"),
        cl.last("T"),
        gvc.last("T").ln(),
        cl.last("T").ln()
    );
    let _ = writeln!(
        s,
        "C9  DDArm: t_conv NQV {} vs CL {}; per joint (|e_i|<1e-3) NQV {} / {} / {}, CL {} / {} / {}",
        fmt_time(nqv.convergence(1e-3)),
        fmt_time(ddcl.convergence(1e-3)),
        fmt_time(nqv.joint_convergence(0, 1e-3)),
        fmt_time(nqv.joint_convergence(1, 1e-3)),
        fmt_time(nqv.joint_convergence(2, 1e-3)),
        fmt_time(ddcl.joint_convergence(0, 1e-3)),
        fmt_time(ddcl.joint_convergence(1, 1e-3)),
        fmt_time(ddcl.joint_convergence(2, 1e-3)),
    );
    let _ = writeln!(
        s,
        "C10 DDArm: τ(0) NQV = ({:.0}, {:.0}, {:.0}) Nm vs CL ({:.0}, {:.0}, {:.0}) Nm",
        nqv.first("tau1"),
        nqv.first("tau2"),
        nqv.first("tau3"),
        ddcl.first("tau1"),
        ddcl.first("tau2"),
        ddcl.first("tau3")
    );
    let dd_share = dominance(nqv, "D");
    let _ = writeln!(
        s,
        "C11 DDArm NQV: share of time each D_k is largest {:.0} % / {:.0} % / {:.0} % (claim: D3; see E7 on numbering)",
        100.0 * dd_share[0],
        100.0 * dd_share[1],
        100.0 * dd_share[2]
    );
    let _ = writeln!(
        s,
        "C12 DDArm: K(2 s) NQV {:.2e} J vs CL {:.2e} J",
        nqv.last("T"),
        ddcl.last("T")
    );
    let _ = writeln!(
        s,
        "C2  DDArm (Fig. 2): K(2 s) GVC {:.2e} J vs CL {:.2e} J; fitted d ln K/dt on [1, 2] s GVC {:.2} vs CL {:.2} 1/s; t(‖e‖<1e-3) GVC {} vs CL {}",
        dd_gvc.last("T"),
        ddcl.last("T"),
        dd_gvc.ln_slope("T", 1.0, HORIZON),
        ddcl.ln_slope("T", 1.0, HORIZON),
        fmt_time(dd_gvc.convergence(1e-3)),
        fmt_time(ddcl.convergence(1e-3)),
    );
    let n3 = dominance(dd_gvc, "N");
    let _ = writeln!(
        s,
        "C1  DDArm GVC: share of time each N_k is largest {:.0} % / {:.0} % / {:.0} % (claim: N3 dominant)",
        100.0 * n3[0],
        100.0 * n3[1],
        100.0 * n3[2]
    );
    s
}
