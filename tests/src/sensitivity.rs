//! Sensitivity of the claims that rest on Herman's lost Tables 1–2 (C1, C6, C11, C20, C21; issue
//! 16): random physically plausible parameter sets for the three reconstructed arms, each rerun
//! through the claim's own experiment and verdict (`claims_herman::c1` …, `claims_op::c20` …).
//! The analysis, the REPRODUCTION.md section and the cited numbers are in `sensitivity_report`.
//!
//! Sampling (the stated ranges; `RULES` prints them): every parameter not fixed by the model's
//! `fixed` list is drawn around its nominal value from the model file:
//! lengths ×[0.75, 4/3] and masses ×[0.5, 2] (log-uniform); principal-axis entries of each COM
//! inertia tensor ×[0.25, 4] (log-uniform); products of inertia uniform in ±0.1·√(J_aa J_bb) of
//! the drawn diagonal; the COM of links 2, 3 along the link at 0.15–0.85 of its length and off the
//! link within ±0.05 m; link 1's COM within ±0.05 m of the joint-1 axis. A draw is kept only if
//! [`check`] accepts it (positive definite tensors whose principal moments satisfy the triangle
//! inequality, no principal moment of links 2, 3 above m_k l_k²/4, the COM on the link).

use crate::claims_herman::{c1, c11, c6};
use crate::claims_op::{c20, c21};
use crate::herman::{ddarm_gvc_on, ddarm_on, yasukawa_gvc, Run};
use crate::herman_op::{ngvc_case_on, OpRun, HORIZON};
use crate::rng::Rng;
use crate::verdict::{Claim, Verdict};
use iqv_models::ddarm::{Ddarm, DdarmParams};
use iqv_models::yasukawa::{Yasukawa, YasukawaParams};
use iqv_models::yasukawa_heavy::{YasukawaHeavy, YasukawaHeavyParams};
use iqv_runtime::sim::SimError;
use nalgebra::Matrix3;

/// Number of parameters the three arms share (their friction, where present, is not sampled).
pub const N: usize = 33;
/// One parameter set, in the order of [`NAMES`].
pub type Values = [f64; N];

/// Calls `$cb!(args; field, …)` with the shared parameter fields, so the list is written once.
macro_rules! with_fields {
    ($cb:ident!($($args:tt)*)) => {
        $cb! {$($args)*;
            l1, l2, l3, m1, m2, m3,
            jxx1, jyy1, jzz1, jxy1, jxz1, jyz1,
            jxx2, jyy2, jzz2, jxy2, jxz2, jyz2,
            jxx3, jyy3, jzz3, jxy3, jxz3, jyz3,
            cx1, cy1, cz1, cx2, cy2, cz2, cx3, cy3, cz3}
    };
}

macro_rules! names {
    (; $($f:ident),*) => {
        [$(stringify!($f)),*]
    };
}

/// The shared parameter names, in the order of [`Values`].
pub const NAMES: [&str; N] = with_fields!(names!());

/// A generated arm's parameter struct, read and written as [`Values`].
pub trait ArmParams: Sized {
    fn values(&self) -> Values;
    /// `self` with the shared parameters replaced (the others, e.g. friction, kept).
    fn with_values(&self, v: &Values) -> Self;
}

macro_rules! impl_arm {
    ($ty:ty; $($f:ident),*) => {
        impl ArmParams for $ty {
            fn values(&self) -> Values {
                [$(self.$f),*]
            }
            fn with_values(&self, v: &Values) -> Self {
                let mut p = self.clone();
                let mut it = v.iter().copied();
                $(p.$f = it.next().unwrap_or(f64::NAN);)*
                p
            }
        }
    };
}

with_fields!(impl_arm!(DdarmParams));
with_fields!(impl_arm!(YasukawaParams));
with_fields!(impl_arm!(YasukawaHeavyParams));

/// Index of a parameter in [`Values`].
pub fn index(name: &str) -> Option<usize> {
    NAMES.iter().position(|n| *n == name)
}

const L: usize = 0;
const M: usize = 3;
const J: usize = 6;
const C: usize = 24;

/// Link `k`'s (0-based) COM inertia tensor.
pub fn tensor(v: &Values, k: usize) -> Matrix3<f64> {
    let j = &v[J + 6 * k..J + 6 * k + 6];
    Matrix3::new(j[0], j[3], j[4], j[3], j[1], j[5], j[4], j[5], j[2])
}

/// The sampling ranges, for the report.
pub const RULES: &str = "lengths ×[0.75, 4/3] and masses ×[0.5, 2] of nominal (log-uniform); \
diagonal inertia entries ×[0.25, 4] (log-uniform); products of inertia uniform in ±0.1·√(J_aa J_bb); \
COM of links 2, 3 at 0.15–0.85 of the link length along it and within ±0.05 m off it; link 1's COM \
within ±0.05 m of its axis. Kept only if every COM inertia tensor is positive definite with principal \
moments satisfying the triangle inequality, no principal moment of links 2, 3 exceeds m_k l_k²/4 \
(all mass at the link's ends), and each COM lies on its link";

/// Why a parameter set is not physically plausible, or `Ok`.
pub fn check(v: &Values) -> Result<(), String> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!("{} is not finite", NAMES[i]));
    }
    for k in 0..3 {
        let (l, m) = (v[L + k], v[M + k]);
        if l <= 0.0 || m <= 0.0 {
            return Err(format!(
                "link {}: length {l} or mass {m} not positive",
                k + 1
            ));
        }
        let mut e: Vec<f64> = tensor(v, k)
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .collect();
        e.sort_by(f64::total_cmp);
        if e[0] <= 0.0 {
            return Err(format!(
                "link {}: inertia not positive definite ({e:?})",
                k + 1
            ));
        }
        if e[2] > (e[0] + e[1]) * (1.0 + 1e-12) {
            return Err(format!(
                "link {}: principal moments {e:?} violate the triangle inequality",
                k + 1
            ));
        }
        if k > 0 {
            if e[2] > m * l * l / 4.0 {
                return Err(format!(
                    "link {}: principal moment {} above m l²/4 = {}",
                    k + 1,
                    e[2],
                    m * l * l / 4.0
                ));
            }
            let (cx, cy, cz) = (v[C + 3 * k], v[C + 3 * k + 1], v[C + 3 * k + 2]);
            if !(0.0..=l).contains(&cx) || cy.abs() > l / 2.0 || cz.abs() > l / 2.0 {
                return Err(format!(
                    "link {}: COM ({cx}, {cy}, {cz}) off the link",
                    k + 1
                ));
            }
        }
    }
    Ok(())
}

fn log_uniform(rng: &mut Rng, nominal: f64, lo: f64, hi: f64) -> f64 {
    nominal * rng.uniform(lo.ln(), hi.ln()).exp()
}

/// One draw from the ranges around `nominal`; parameters with `fixed[i]` keep their value.
/// Not yet checked.
pub fn draw(rng: &mut Rng, nominal: &Values, fixed: &[bool; N]) -> Values {
    let mut v = *nominal;
    let free = |i: usize| !fixed[i];
    for k in 0..3 {
        for i in [L + k, M + k] {
            if free(i) {
                let (lo, hi) = if i < M { (0.75, 4.0 / 3.0) } else { (0.5, 2.0) };
                v[i] = log_uniform(rng, nominal[i], lo, hi);
            }
        }
        let j = J + 6 * k;
        for i in j..j + 3 {
            if free(i) {
                v[i] = log_uniform(rng, nominal[i], 0.25, 4.0);
            }
        }
        // Products xy, xz, yz pair the diagonals (0, 1), (0, 2), (1, 2).
        for (p, (a, b)) in [(0, 1), (0, 2), (1, 2)].into_iter().enumerate() {
            if free(j + 3 + p) {
                v[j + 3 + p] = rng.uniform(-0.1, 0.1) * (v[j + a] * v[j + b]).sqrt();
            }
        }
    }
    for k in 0..3 {
        for a in 0..3 {
            let i = C + 3 * k + a;
            if !free(i) {
                continue;
            }
            v[i] = if k > 0 && a == 0 {
                rng.uniform(0.15, 0.85) * v[L + k]
            } else {
                rng.uniform(-0.05, 0.05)
            };
        }
    }
    v
}

/// The three reconstructed arms the five claims run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arm {
    /// DDArm (lost Table 1): C1 (GVC run), C11 (NQV run).
    Ddarm,
    /// Light Yasukawa arm (lost Table 2): C6 (GVC run).
    Yasukawa,
    /// Heavy Yasukawa arm (Table 2 with the published NGVC overrides): C20, C21.
    Heavy,
}

/// The heavy arm's values that Herman publishes (the NGVC override list, [S]) and link 1's
/// dynamically inert entries (chosen only for the triangle inequality): not sampled.
const HEAVY_FIXED: [&str; 16] = [
    "l2", "m1", "m3", "jxx1", "jyy1", "jzz1", "jxy1", "jxz1", "jyz1", "jxx2", "jyy2", "jzz3",
    "cx1", "cx2", "cy1", "cz1",
];

impl Arm {
    pub const ALL: [Arm; 3] = [Arm::Ddarm, Arm::Yasukawa, Arm::Heavy];

    pub fn name(self) -> &'static str {
        match self {
            Arm::Ddarm => "DDArm (Table 1)",
            Arm::Yasukawa => "Yasukawa light (Table 2)",
            Arm::Heavy => "Yasukawa heavy (Table 2 + NGVC overrides)",
        }
    }

    /// The claims judged on this arm.
    pub fn claims(self) -> &'static [&'static str] {
        match self {
            Arm::Ddarm => &["C1", "C11"],
            Arm::Yasukawa => &["C6"],
            Arm::Heavy => &["C20", "C21"],
        }
    }

    /// The model file's values.
    pub fn nominal(self) -> Values {
        match self {
            Arm::Ddarm => DdarmParams::DEFAULT.values(),
            Arm::Yasukawa => YasukawaParams::DEFAULT.values(),
            Arm::Heavy => YasukawaHeavyParams::DEFAULT.values(),
        }
    }

    /// Which parameters are not sampled.
    pub fn fixed(self) -> [bool; N] {
        let mut f = [false; N];
        if self == Arm::Heavy {
            for n in HEAVY_FIXED {
                if let Some(i) = index(n) {
                    f[i] = true;
                }
            }
        }
        f
    }

    /// The claims' verdicts and metrics for one parameter set (runs its experiments).
    pub fn evaluate(self, v: &Values) -> Result<Outcome, SimError> {
        match self {
            Arm::Ddarm => {
                let m = Ddarm::new(DdarmParams::DEFAULT.with_values(v));
                let gvc = ddarm_gvc_on(&m)?;
                let [nqv, _] = ddarm_on(&m)?;
                Ok(Outcome {
                    verdicts: vec![c1(&gvc).verdict, c11(&nqv).verdict],
                    metrics: vec![
                        median_ratio(&gvc, "N"),
                        median_ratio(&nqv, "D").min(median_ratio(&nqv, "K")),
                    ],
                })
            }
            Arm::Yasukawa => {
                let m = Yasukawa::new(YasukawaParams::DEFAULT.with_values(v));
                let gvc = yasukawa_gvc(&m)?;
                Ok(Outcome {
                    verdicts: vec![c6(&gvc).verdict],
                    metrics: vec![median_ratio(&gvc, "N")],
                })
            }
            Arm::Heavy => {
                let m = YasukawaHeavy::new(YasukawaHeavyParams::DEFAULT.with_values(v));
                let [ng, cl] = ngvc_case_on(&m)?;
                Ok(Outcome {
                    verdicts: vec![c20(&ng).verdict, c21(&ng, &cl).verdict],
                    metrics: vec![phi_diag_max(&ng), ng.max_abs_between("T", 0.0, HORIZON)],
                })
            }
        }
    }
}

impl Arm {
    /// Every claim of the reports judged on this arm (not only the study's), for the set `v`:
    /// the arm's runs on `v`, the other arms' runs nominal.
    pub fn all_verdicts(self, v: &Values) -> Result<Vec<(&'static str, Verdict)>, SimError> {
        use crate::herman::{ddarm, ddarm_gvc, yasukawa};
        use crate::herman_op::gvc_case;
        let (claims, ids): (Vec<Claim>, &[&str]) = match self {
            Arm::Ddarm => {
                let m = Ddarm::new(DdarmParams::DEFAULT.with_values(v));
                let c =
                    crate::claims_herman::claims(&yasukawa()?, &ddarm_on(&m)?, &ddarm_gvc_on(&m)?);
                (c, &["C1", "C2", "C9", "C10", "C11", "C12"])
            }
            Arm::Yasukawa => {
                let m = Yasukawa::new(YasukawaParams::DEFAULT.with_values(v));
                let yas = crate::herman::yasukawa_on(&m)?;
                let c = crate::claims_herman::claims(&yas, &ddarm()?, &ddarm_gvc()?);
                (c, &["C3", "C4", "C5", "C6", "C7", "C8"])
            }
            Arm::Heavy => {
                let m = YasukawaHeavy::new(YasukawaHeavyParams::DEFAULT.with_values(v));
                let c = crate::claims_op::claims(&gvc_case()?, &ngvc_case_on(&m)?);
                (c, &["C18", "C19", "C20", "C21"])
            }
        };
        Ok(claims
            .iter()
            .filter(|c| ids.contains(&c.id))
            .map(|c| (c.id, c.verdict))
            .collect())
    }
}

/// The metric each claim's analysis ranks (one per claim, in `Arm::claims` order), the value
/// from which on it favours the claim, and its direction (+1: larger favours the claim).
pub fn metric(id: &str) -> (&'static str, &'static str, f64) {
    match id {
        "C1" | "C6" => (
            "median_t N3 / max(N1, N2)",
            "≥ 1 ⇔ N3 largest half of the time",
            1.0,
        ),
        "C11" => (
            "min of median_t D3 / max(D1, D2) and K3 / max(K1, K2)",
            "≥ 1 ⇔ D3 and K3 each largest half of the time",
            1.0,
        ),
        "C20" => ("max_t,k Φ_kk", "paper ≤ 4, threshold 5", -1.0),
        _ => ("peak K [J]", "paper ≈ 140 J, threshold 280 J", -1.0),
    }
}

/// The values coordinate search tries for parameter `i` of `v`: five points across its sampling
/// range (around `nominal`, or the drawn diagonal for a product, or the length for a COM).
fn candidates(i: usize, v: &Values, nominal: &Values) -> [f64; 5] {
    let t = [0.0, 0.25, 0.5, 0.75, 1.0];
    let geo = |lo: f64, hi: f64| t.map(|x| nominal[i] * (lo.ln() + x * (hi.ln() - lo.ln())).exp());
    let lin = |lo: f64, hi: f64| t.map(|x| lo + x * (hi - lo));
    if i < M {
        geo(0.75, 4.0 / 3.0)
    } else if i < J {
        geo(0.5, 2.0)
    } else if i < C {
        let (k, e) = ((i - J) / 6, (i - J) % 6);
        let d = |a: usize| v[J + 6 * k + a];
        match e {
            0..=2 => geo(0.25, 4.0),
            3 => lin(-0.1, 0.1).map(|x| x * (d(0) * d(1)).sqrt()),
            4 => lin(-0.1, 0.1).map(|x| x * (d(0) * d(2)).sqrt()),
            _ => lin(-0.1, 0.1).map(|x| x * (d(1) * d(2)).sqrt()),
        }
    } else {
        let (k, a) = ((i - C) / 3, (i - C) % 3);
        if k > 0 && a == 0 {
            lin(0.15, 0.85).map(|x| x * v[L + k])
        } else {
            lin(-0.05, 0.05)
        }
    }
}

/// Whether parameter `i` of `v` sits at an end of its sampling range (to 0.1 %).
pub fn at_range_end(arm: Arm, v: &Values, i: usize) -> bool {
    let c = candidates(i, v, &arm.nominal());
    let near = |x: f64| (v[i] - x).abs() <= 1e-3 * x.abs().max(1e-9);
    !arm.fixed()[i] && (near(c[0]) || near(c[4]))
}

/// `start` with each parameter of `moves` (index, +1 up / −1 down), in order, pushed to the end of
/// its range in that direction, skipping a move that would make the set implausible: the corner
/// the rank correlations point to.
pub fn corner(arm: Arm, start: &Values, moves: &[(usize, f64)]) -> Values {
    let (nominal, fixed) = (arm.nominal(), arm.fixed());
    let mut v = *start;
    for &(i, up) in moves.iter().filter(|m| !fixed[m.0]) {
        let c = candidates(i, &v, &nominal);
        let mut w = v;
        w[i] = if up > 0.0 { c[4] } else { c[0] };
        if check(&w).is_ok() {
            v = w;
        }
    }
    v
}

/// The best set a coordinate search finds for claim `c` (index in `Arm::claims`), starting from
/// `start`: for each parameter in `order` it tries `candidates`, keeps a plausible change that
/// moves the metric toward the claim, and repeats for `passes` passes (or until nothing moves).
pub fn climb(arm: Arm, c: usize, start: &Sample, order: &[usize], passes: usize) -> Sample {
    let dir = metric(arm.claims()[c]).2;
    let nominal = arm.nominal();
    let fixed = arm.fixed();
    let mut best = start.clone();
    for _ in 0..passes {
        let mut moved = false;
        for &i in order.iter().filter(|&&i| !fixed[i]) {
            for x in candidates(i, &best.values, &nominal) {
                let mut v = best.values;
                v[i] = x;
                if x == best.values[i] || check(&v).is_err() {
                    continue;
                }
                let Ok(outcome) = arm.evaluate(&v) else {
                    continue;
                };
                if dir * (outcome.metrics[c] - best.outcome.metrics[c]) > 0.0 {
                    best = Sample { values: v, outcome };
                    moved = true;
                }
            }
        }
        if !moved {
            break;
        }
    }
    best
}

/// What one parameter set gave.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// In `Arm::claims` order.
    pub verdicts: Vec<Verdict>,
    /// In `Arm::claims` order (see [`metric`]).
    pub metrics: Vec<f64>,
}

/// Median over the log rows of `X3 / max(X1, X2)` (rows where both are zero, e.g. K at rest,
/// are skipped): ≥ 1 exactly when X3 is the largest at least half of the time.
pub fn median_ratio(run: &Run, prefix: &str) -> f64 {
    let col = |i: usize| run.column(&format!("{prefix}{i}"));
    let (a, b, c) = (col(1), col(2), col(3));
    let mut r: Vec<f64> = (0..c.len().min(a.len()).min(b.len()))
        .filter(|&i| a[i].max(b[i]) > 0.0)
        .map(|i| c[i] / a[i].max(b[i]))
        .collect();
    if r.is_empty() {
        return f64::NAN;
    }
    r.sort_by(f64::total_cmp);
    let n = r.len();
    if n % 2 == 1 {
        r[n / 2]
    } else {
        0.5 * (r[n / 2 - 1] + r[n / 2])
    }
}

/// Largest diagonal entry of Φ over the run.
pub fn phi_diag_max(ng: &OpRun) -> f64 {
    ["Phi11", "Phi22", "Phi33"]
        .iter()
        .flat_map(|c| ng.column(c).iter().copied())
        .fold(f64::NEG_INFINITY, f64::max)
}

/// One kept sample.
#[derive(Debug, Clone)]
pub struct Sample {
    pub values: Values,
    pub outcome: Outcome,
}

/// The study on one arm.
#[derive(Debug, Clone)]
pub struct Study {
    pub arm: Arm,
    pub seed: u64,
    pub nominal: Sample,
    pub samples: Vec<Sample>,
    /// Draws [`check`] refused.
    pub rejected: usize,
    /// Kept draws whose simulation failed (not in `samples`).
    pub failed: usize,
}

/// Draws at most this many candidates per kept sample before giving up.
const MAX_DRAWS_PER_SAMPLE: usize = 100_000;

/// Runs `count` plausible parameter sets (and the nominal one) on `arm`.
pub fn study(arm: Arm, count: usize, seed: u64) -> Result<Study, String> {
    let nominal = arm.nominal();
    check(&nominal).map_err(|e| format!("{}: nominal set: {e}", arm.name()))?;
    let eval = |v: &Values| arm.evaluate(v).map_err(|e| e.to_string());
    let nominal = Sample {
        values: nominal,
        outcome: eval(&nominal)?,
    };
    let fixed = arm.fixed();
    let mut rng = Rng::new(seed);
    let (mut samples, mut rejected, mut failed) = (Vec::with_capacity(count), 0, 0);
    while samples.len() + failed < count {
        let v = draw(&mut rng, &nominal.values, &fixed);
        if check(&v).is_err() {
            rejected += 1;
            if rejected > MAX_DRAWS_PER_SAMPLE * (samples.len() + failed + 1) {
                return Err(format!("{}: too many rejected draws", arm.name()));
            }
            continue;
        }
        match arm.evaluate(&v) {
            Ok(outcome) => samples.push(Sample { values: v, outcome }),
            Err(_) => failed += 1,
        }
    }
    Ok(Study {
        arm,
        seed,
        nominal,
        samples,
        rejected,
        failed,
    })
}
