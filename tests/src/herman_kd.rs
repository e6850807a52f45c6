//! Herman 2011, p. 275: "to obtain comparable results as for the IQV controller we have to
//! assume for the CL controller the matrix k_D with bigger gain coefficients". This measures how
//! much bigger: the classical law (28) with its own Λ, k_D = κ·I swept geometrically from the
//! chapter's 10 and then bisected, until CL's tracking settles (‖e‖ < 1e-3 for good) no later
//! than the IQV run's. Same set-up as [`crate::herman`] (plant = model, continuous-time loop).

use crate::herman::{run, Run};
use iqv_runtime::control::joint::Law;
use iqv_runtime::sim::SimError;
use iqv_runtime::{CoriolisMatrix, Factorizations, ForwardDynamics, MassMatrixDot};

/// The settling threshold of the comparison (the note's t_conv).
pub const THRESHOLD: f64 = 1e-3;
/// The geometric part of the sweep (the chapter's k_D = 10 first).
pub const KD_GRID: [f64; 6] = [10.0, 20.0, 40.0, 80.0, 160.0, 320.0];
/// Bisection steps between the last grid value that does not match and the first that does.
pub const BISECTIONS: usize = 4;

/// One CL run of the sweep.
#[derive(Debug, Clone, Copy)]
pub struct Point {
    pub kd: f64,
    /// t(‖e‖ < [`THRESHOLD`]) (None: not within the horizon).
    pub t_conv: Option<f64>,
    /// ‖e‖ at the horizon.
    pub err_end: f64,
    /// Total kinetic energy at the horizon.
    pub k_end: f64,
    /// Largest |τ| over the run and the joints.
    pub max_tau: f64,
}

impl Point {
    fn of(kd: f64, r: &Run) -> Self {
        Point {
            kd,
            t_conv: r.convergence(THRESHOLD),
            err_end: r.err_norm.last().copied().unwrap_or(f64::NAN),
            k_end: r.last("T"),
            max_tau: crate::herman::max_torque(r),
        }
    }

    /// Whether this run settles no later than `reference`.
    pub fn matches(&self, reference: &Point) -> bool {
        match (self.t_conv, reference.t_conv) {
            (Some(a), Some(b)) => a <= b,
            (Some(_), None) => true,
            _ => false,
        }
    }
}

/// The sweep against one IQV run.
#[derive(Debug)]
pub struct Sweep {
    pub robot: &'static str,
    /// The IQV run it is compared with (its `kd` is the IQV law's k_D).
    pub reference_label: &'static str,
    pub reference: Point,
    /// CL's Λ (fixed during the sweep).
    pub lambda: f64,
    /// Every CL run, in the order run.
    pub points: Vec<Point>,
    /// The smallest k_D found that matches (within the last bisection interval).
    pub matched: Option<Point>,
}

impl Sweep {
    /// The sweep's point at the chapter's k_D = 10.
    pub fn chapter(&self) -> Option<&Point> {
        self.points.iter().find(|p| p.kd == KD_GRID[0])
    }
}

/// Sweeps CL's k_D on `model` with slope `lambda` against `reference` (run with k_D = `ref_kd`).
pub fn sweep<M: ForwardDynamics<3> + CoriolisMatrix<3> + MassMatrixDot<3> + Factorizations<3>>(
    model: &M,
    robot: &'static str,
    reference: &Run,
    ref_kd: f64,
    lambda: f64,
) -> Result<Sweep, SimError> {
    let target = Point::of(ref_kd, reference);
    let mut points = Vec::new();
    let cl = |kd: f64, points: &mut Vec<Point>| -> Result<Point, SimError> {
        let p = Point::of(kd, &run(model, "CL", Law::Classical, kd, lambda, 0.0)?);
        points.push(p);
        Ok(p)
    };
    let mut below = None;
    let mut above = None;
    for kd in KD_GRID {
        let p = cl(kd, &mut points)?;
        if p.matches(&target) {
            above = Some(p);
            break;
        }
        below = Some(kd);
    }
    if let (Some(mut lo), Some(mut hi)) = (below, above) {
        for _ in 0..BISECTIONS {
            let p = cl((lo + hi.kd) / 2.0, &mut points)?;
            if p.matches(&target) {
                hi = p;
            } else {
                lo = p.kd;
            }
        }
        above = Some(hi);
    }
    Ok(Sweep {
        robot,
        reference_label: reference.label,
        reference: target,
        lambda,
        points,
        matched: above,
    })
}

/// Yasukawa: CL with its Fig. 3 slope Λ = 30 against GVC (`gvc` = the Fig. 3 GVC run).
pub fn yasukawa(gvc: &Run) -> Result<Sweep, SimError> {
    let m = iqv_models::yasukawa::Yasukawa::default();
    sweep(&m, "yasukawa", gvc, 10.0, 30.0)
}

/// DDArm: CL with Λ = 15 (Fig. 4's CL set) against GVC (`gvc` = the Fig. 2 GVC run).
pub fn ddarm(gvc: &Run) -> Result<Sweep, SimError> {
    let m = iqv_models::ddarm::Ddarm::default();
    sweep(&m, "ddarm", gvc, 10.0, 15.0)
}

/// DDArm: CL with Λ = 15 against NQV (`nqv` = the Fig. 4 NQV run; same k_D = 10 and Λ).
pub fn ddarm_nqv(nqv: &Run) -> Result<Sweep, SimError> {
    let m = iqv_models::ddarm::Ddarm::default();
    sweep(&m, "ddarm", nqv, 10.0, 15.0)
}

/// The matched CL run itself (for the figures), re-simulated at the matched k_D.
pub fn matched_run<
    M: ForwardDynamics<3> + CoriolisMatrix<3> + MassMatrixDot<3> + Factorizations<3>,
>(
    model: &M,
    sweep: &Sweep,
    label: &'static str,
) -> Result<Option<Run>, SimError> {
    sweep
        .matched
        .map(|p| run(model, label, Law::Classical, p.kd, sweep.lambda, 0.0))
        .transpose()
}

fn t(x: Option<f64>) -> String {
    crate::verdict::time(x, crate::herman::HORIZON)
}

/// The report lines of one sweep.
pub fn report(s: &Sweep) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let r = &s.reference;
    let _ = writeln!(
        out,
        "{} CL k_D sweep (Λ = {}) against {} (k_D = {}): {} t(‖e‖<1e-3) {}, ‖e‖(2 s) {:.2e}, max|τ| {:.0} N·m",
        s.robot, s.lambda, s.reference_label, r.kd, s.reference_label, t(r.t_conv), r.err_end, r.max_tau
    );
    let mut pts = s.points.clone();
    pts.sort_by(|a, b| a.kd.total_cmp(&b.kd));
    for p in &pts {
        let _ = writeln!(
            out,
            "  k_D {:>6.1}: t(‖e‖<1e-3) {:>7}, ‖e‖(2 s) {:.2e}, K(2 s) {:.2e} J, max|τ| {:.0} N·m{}",
            p.kd,
            t(p.t_conv),
            p.err_end,
            p.k_end,
            p.max_tau,
            if p.matches(r) { "  (matches)" } else { "" }
        );
    }
    let _ = match s.matched {
        Some(p) => writeln!(
            out,
            "  → CL matches {} from k_D ≈ {:.1} (×{:.1} the chapter's 10)",
            s.reference_label,
            p.kd,
            p.kd / KD_GRID[0]
        ),
        None => writeln!(
            out,
            "  → no k_D up to {} matches {}",
            KD_GRID[KD_GRID.len() - 1],
            s.reference_label
        ),
    };
    out
}
