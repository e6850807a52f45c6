//! The cost of the observer-based (Šabanović–Uzunović) fixed-rate steps (`iqv_runtime::smc::step`):
//! the `step:smc_configuration`, `step:smc_operational@<task>`, `step:smc_constraint@<task>`,
//! `step:smc_force@<task>` and `step:smc_hybrid@<task>` rows.
//!
//! A step is its emitted kernels (exact) plus the task's own arithmetic, mirrored here term by
//! term per option ([`smc_numeric`], pinned to the runtime by `tests/opcount/tests/step_cost_smc.rs`
//! for every option on several shapes). The row is the worst case over the options
//! ([`smc_worst`]), the componentwise maximum of their counts, an upper bound that every option
//! meets in some category:
//! * the filtered-difference observer is the worst discretization in every category (two `M×M`
//!   products, one division per coordinate) and the step is counted when `h` changed (the
//!   decay `e^{−lh}` is recomputed: one `exp` per coordinate; at a fixed rate only once);
//! * among the convergence laws the power law costs the most additions, multiplications,
//!   calls (`pow`, `sgn`) and the square root (`‖σ‖`); the unit-vector law the divisions and,
//!   with the relay, the negations (no observer term: `f = −ρΨ(σ)`);
//! * limits are clamps (comparisons, free).
//!
//! The posture of the operational step compensates the nominal `C q̇ + G` (its default): the
//! kernel is `joint_space_terms` (else `mass_matrix`, cheaper, and one product fewer).
//!
//! The shapes a model's YAML does not name are taken at their worst, each pinned to grow with
//! its parameter: the constraint `φ = S(x ⊖ x₀)` with `P = M` rows of `S` (every `P ≤ M`
//! costs less), the force task with `R = M` contact directions (every `R ≤ M` costs less:
//! each term is a product of dimensions, none shrinks as `R` grows) and the hybrid task at
//! each category's maximum over the splits `MX + MF = M`, `MX, MF ≥ 1` ([`smc_hybrid_worst`]).

use super::matmul;
use crate::emit::stats::OpStats;

/// The convergence term Ψ of the law (20).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SmcConvergence {
    Relay,
    UnitVector,
    LinearPlusSign,
    Power,
    Linear,
}

/// The observer's discretization.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SmcDiscretization {
    ExplicitStep,
    ZeroOrderHold,
    FilteredDifference,
}

/// One combination of the options of a task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SmcOptions {
    pub convergence: SmcConvergence,
    pub discretization: SmcDiscretization,
    /// Actuator limits (clamps: no arithmetic).
    pub limits: bool,
}

impl SmcOptions {
    /// Every combination.
    pub fn all() -> Vec<SmcOptions> {
        use SmcConvergence::*;
        use SmcDiscretization::*;
        let mut out = Vec::new();
        for convergence in [Relay, UnitVector, LinearPlusSign, Power, Linear] {
            for discretization in [ExplicitStep, ZeroOrderHold, FilteredDifference] {
                for limits in [false, true] {
                    out.push(SmcOptions {
                        convergence,
                        discretization,
                        limits,
                    });
                }
            }
        }
        out
    }
}

/// The task kinds with a step and a row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SmcTask {
    /// `smc::step::configuration` (N joints).
    Configuration,
    /// `smc::step::operational` on an `M`-coordinate task map, with the posture's bias
    /// compensation on; `x ⊖ x_d` as `a − b` (an orientation block's `so3` difference is
    /// `orientation.rs`'s, added by [`smc_rows`]).
    Operational { m: usize },
    /// `smc::step::constraint` holding `φ = S(x ⊖ x₀)` (`smc::AffineTaskConstraint`, `S` a
    /// `P×M` selection) on an `M`-coordinate task map, the posture as the operational step's.
    Constraint { m: usize, p: usize },
    /// `smc::step::force` on an `M`-coordinate task map with `R` contact directions (`Φ_x`,
    /// `λ`, `λ_ref`, `f₀` the caller's: no kernels; no `x ⊖ x_d`, so no orientation term).
    Force { m: usize, r: usize },
    /// `smc::step::hybrid` on an `M`-coordinate task map, `MX` motion and `MF` force rows
    /// (`MX + MF = M`), the same options in both blocks.
    Hybrid { m: usize, mx: usize, mf: usize },
}

/// A running count.
#[derive(Default)]
struct Ops {
    add: usize,
    mul: usize,
    div: usize,
    neg: usize,
    sqrt: usize,
    other: usize,
}

impl Ops {
    fn mm(&mut self, r: usize, k: usize, c: usize) {
        let (a, m) = matmul(r, k, c);
        self.add += a;
        self.mul += m;
    }

    /// nalgebra's `‖v‖` of `m` entries (its dot product is unrolled by eight, with special
    /// cases for two to four entries).
    fn norm(&mut self, m: usize) {
        self.add += if (2..=4).contains(&m) { m } else { m + 9 };
        self.mul += m;
        self.sqrt += 1;
    }

    /// The runtime's `LDLᵀ` inverse of a `k×k` symmetric matrix (`smc::projector`).
    fn ldlt_inverse(&mut self, k: usize) {
        for j in 0..k {
            // d_j, the relative pivot test tol·|m_jj|, the column of L.
            self.add += j;
            self.mul += 2 * j + 1;
            self.other += 1;
            let below = k - 1 - j;
            self.add += below * j;
            self.mul += below * 2 * j;
            self.div += below;
        }
        // L⁻¹ by forward substitution, then L⁻ᵀ D⁻¹ L⁻¹ (lower triangle, mirrored).
        let fwd = (k * k - 1) * k / 6;
        let inv = k * (k + 1) * (k + 2) / 6;
        self.add += fwd + inv;
        self.mul += fwd + inv;
        self.div += inv;
    }

    /// `Observer::advance` on `m` coordinates with an `m×m` `Γ⁻¹`, `h` changed since the last
    /// sample (the decay recomputed), after the first sample.
    fn observer(&mut self, m: usize, d: SmcDiscretization) {
        // drive = l ∘ (Γ⁻¹σ); decay = e^{−lh}; held = u + drive.
        self.mm(m, m, 1);
        self.mul += 2 * m;
        self.neg += m;
        self.other += m;
        self.add += m;
        match d {
            SmcDiscretization::ExplicitStep => {
                // The stability test l·h ≥ 2, ξ += l ∘ (held − ξ) h, û = ξ − drive.
                self.mul += 3 * m;
                self.add += 3 * m;
            }
            SmcDiscretization::ZeroOrderHold => {
                // ξ = decay ∘ ξ + (1 − decay) ∘ held, û = ξ − drive.
                self.mul += 2 * m;
                self.add += 3 * m;
            }
            SmcDiscretization::FilteredDifference => {
                // u_prev − Γ⁻¹(σ − σ_prev)/h, decay ∘ û_prev + (1 − decay) ∘ (·), ξ = û + drive.
                self.mm(m, m, 1);
                self.div += m;
                self.mul += 2 * m;
                self.add += 5 * m;
            }
        }
    }

    /// `SlidingLaw::force` on `m` coordinates with an `m×m` task inertia.
    fn law(&mut self, m: usize, c: SmcConvergence) {
        // sgn σ, always.
        self.other += m;
        match c {
            SmcConvergence::Relay => {
                self.mul += m;
                self.neg += m;
            }
            SmcConvergence::UnitVector => {
                // Counted with σ ≠ 0 (the division happens).
                self.norm(m);
                self.mul += m;
                self.div += m;
                self.neg += m;
            }
            SmcConvergence::LinearPlusSign => {
                self.mul += 2 * m;
                self.add += m;
            }
            SmcConvergence::Power => {
                self.norm(m);
                self.other += 1;
                self.mul += 1 + m;
            }
            SmcConvergence::Linear => self.mul += m,
        }
        if !matches!(c, SmcConvergence::Relay | SmcConvergence::UnitVector) {
            // f̂_eq − M ρΨ(σ).
            self.mm(m, m, 1);
            self.add += m;
        }
    }

    /// `project_with_inverse` of an `n×n` `A⁻¹` and a `p×n` Jacobian: `A⁻¹Φᵀ`, `Ω = Φ(A⁻¹Φᵀ)`
    /// symmetrized, `M = Ω⁻¹`, `Φ^# = A⁻¹Φᵀ M`, `Γ = I − Φ^#Φ`.
    fn project(&mut self, n: usize, p: usize) {
        self.mm(n, n, p);
        self.mm(p, n, p);
        self.add += p * p;
        self.mul += p * p;
        self.ldlt_inverse(p);
        self.mm(n, p, p);
        self.mm(n, p, n);
        self.add += n * n;
    }

    /// `ProjectedTask::finish` on `p` coordinates: observer, law, `τ = Φᵀ f + Γᵀ τ₀`, the leak
    /// `max |Φ Γ|`.
    fn finish(&mut self, n: usize, p: usize, o: SmcOptions) {
        self.observer(p, o.discretization);
        self.law(p, o.convergence);
        self.mm(n, p, 1);
        self.mm(n, n, 1);
        self.add += n;
        self.mm(p, n, n);
        self.other += p * n;
    }

    fn stats(self) -> OpStats {
        OpStats {
            add: self.add,
            mul: self.mul,
            div: self.div,
            neg: self.neg,
            sqrt: self.sqrt,
            other_calls: self.other,
            ..OpStats::default()
        }
    }
}

/// The step's own arithmetic for `task` on `n` joints with the options `o`.
pub fn smc_numeric(task: SmcTask, n: usize, o: SmcOptions) -> OpStats {
    let mut x = Ops::default();
    match task {
        SmcTask::Configuration => {
            // e = q − q_ref, ė = q̇ − q̇_ref, σ = ė + C e.
            x.add += 3 * n;
            x.mul += n;
            x.observer(n, o.discretization);
            x.law(n, o.convergence);
        }
        SmcTask::Operational { m } => {
            // The posture: C q̇ + G, K_P(q_d − q) + K_D(q̇_d − q̇) + q̈_d, A_n a₀ + bias.
            x.mm(n, n, 1);
            x.mm(n, n, 1);
            x.add += 6 * n;
            x.mul += 2 * n;
            // e = x − x_ref, ė = J q̇ − ẋ_ref, σ = ė + C e.
            x.mm(m, n, 1);
            x.add += 3 * m;
            x.mul += m;
            // A_n⁻¹; A⁻¹Φᵀ, Ω = Φ(A⁻¹Φᵀ) symmetrized, M = Ω⁻¹, Φ^# = A⁻¹Φᵀ M, Γ = I − Φ^#Φ.
            x.ldlt_inverse(n);
            x.mm(n, n, m);
            x.mm(m, n, m);
            x.add += m * m;
            x.mul += m * m;
            x.ldlt_inverse(m);
            x.mm(n, m, m);
            x.mm(n, m, n);
            x.add += n * n;
            x.observer(m, o.discretization);
            x.law(m, o.convergence);
            // τ = Jᵀ f + Γᵀ τ₀, the leak max |J Γ|.
            x.mm(n, m, 1);
            x.mm(n, n, 1);
            x.add += n;
            x.mm(m, n, n);
            x.other += m * n;
        }
        SmcTask::Constraint { m, p } => {
            // The posture, as the operational step's.
            x.mm(n, n, 1);
            x.mm(n, n, 1);
            x.add += 6 * n;
            x.mul += 2 * n;
            // Φ_q = S J, φ = S (x − x₀), ė = Φ_q q̇, σ = ė + C φ.
            x.mm(p, m, n);
            x.add += m;
            x.mm(p, m, 1);
            x.mm(p, n, 1);
            x.add += p;
            x.mul += p;
            x.ldlt_inverse(n);
            x.project(n, p);
            x.finish(n, p, o);
        }
        SmcTask::Force { m, r } => {
            // The task projection on J, the contact one on M_n⁻¹ = Ω and Φ_x.
            x.ldlt_inverse(n);
            x.project(n, m);
            x.project(m, r);
            // Γ_λᵀ f₀, the leak max |Φ_x Ω Γ_λᵀ|, σ = (λ − λ_ref) ⊘ D_e, Φ_x J, τ₀ = Jᵀ Γ_λᵀ f₀.
            x.mm(m, m, 1);
            x.mm(r, m, m);
            x.mm(r, m, m);
            x.other += r * m;
            x.add += r;
            x.div += r;
            x.mm(r, m, n);
            x.mm(n, m, 1);
            // The inner projected step on Φ_x J.
            x.project(n, r);
            x.finish(n, r, o);
        }
        SmcTask::Hybrid { m, mx, mf } => {
            // e = x − x_ref, ė = J q̇ − ẋ_ref, σ = ė + C e, σ_x = S σ, σ_f = S⊥σ + h ∘ λ_f.
            x.add += 3 * m;
            x.mul += m;
            x.mm(m, n, 1);
            x.mm(mx, m, 1);
            x.mm(mf, m, 1);
            x.mul += mf;
            x.add += mf;
            // One A_n⁻¹; each block: its Jacobian S J, projection and finish; τ_x + τ_f.
            x.ldlt_inverse(n);
            for k in [mx, mf] {
                x.mm(k, m, n);
                x.project(n, k);
                x.finish(n, k, o);
            }
            x.add += n;
        }
    }
    x.stats()
}

/// The worst case over [`SmcOptions::all`]: the componentwise maximum (module docs).
pub fn smc_worst(task: SmcTask, n: usize) -> OpStats {
    let mut w = OpStats::default();
    for o in SmcOptions::all() {
        max_into(&mut w, smc_numeric(task, n, o));
    }
    w
}

/// The hybrid step's worst case on an `m`-coordinate task: each category's maximum of
/// [`smc_worst`] over the splits `MX + MF = m`, `MX, MF ≥ 1` (`None` for `m < 2`).
pub fn smc_hybrid_worst(n: usize, m: usize) -> Option<OpStats> {
    (1..m).fold(None, |w: Option<OpStats>, mx| {
        let mut w = w.unwrap_or_default();
        max_into(&mut w, smc_worst(SmcTask::Hybrid { m, mx, mf: m - mx }, n));
        Some(w)
    })
}

fn max_into(w: &mut OpStats, s: OpStats) {
    w.add = w.add.max(s.add);
    w.mul = w.mul.max(s.mul);
    w.div = w.div.max(s.div);
    w.neg = w.neg.max(s.neg);
    w.sqrt = w.sqrt.max(s.sqrt);
    w.other_calls = w.other_calls.max(s.other_calls);
}

/// The `step:smc_configuration` row (needs `mass_matrix`) and a `step:smc_operational@<task>`
/// row per task map (needs `joint_space_terms`, `<task>_value`, `<task>_jacobian`; a pose
/// task's orientation error adds [`super::orientation_worst`], its `so3` difference at each
/// category's maximum over the branches); then per task map a `step:smc_constraint@<task>`
/// row (`P = M`; the same kernels and orientation term), a `step:smc_force@<task>` row
/// (`R = M`; `mass_matrix`, `<task>_jacobian`; no orientation term) and, for `M ≥ 2`, a
/// `step:smc_hybrid@<task>` row (the worst split; `mass_matrix`, `<task>_value`,
/// `<task>_jacobian`, the orientation term).
pub fn smc_rows(
    stats: &[(String, OpStats)],
    n: usize,
    tasks: &[super::TaskShape],
) -> Vec<(String, OpStats)> {
    let find = |name: &str| stats.iter().find(|s| s.0 == name).map(|s| s.1);
    let mut out = Vec::new();
    if let Some(k) = find("mass_matrix") {
        let mut total = smc_worst(SmcTask::Configuration, n);
        total += k;
        out.push(("step:smc_configuration".to_string(), total));
    }
    for t in tasks {
        let mut numeric = smc_worst(SmcTask::Operational { m: t.dimension }, n);
        if t.orientation {
            numeric += super::orientation_worst();
        }
        let kernels = [
            "joint_space_terms".to_string(),
            format!("{}_value", t.name),
            format!("{}_jacobian", t.name),
        ];
        let total = kernels
            .iter()
            .map(|k| find(k))
            .try_fold(numeric, |mut acc, k| {
                acc += k?;
                Some(acc)
            });
        if let Some(total) = total {
            out.push((format!("step:smc_operational@{}", t.name), total));
        }
    }
    for t in tasks {
        let m = t.dimension;
        let oriented = |mut w: OpStats| {
            if t.orientation {
                w += super::orientation_worst();
            }
            w
        };
        let value = format!("{}_value", t.name);
        let jacobian = format!("{}_jacobian", t.name);
        let rows = [
            (
                "constraint",
                Some(oriented(smc_worst(SmcTask::Constraint { m, p: m }, n))),
                vec!["joint_space_terms", &value, &jacobian],
            ),
            (
                "force",
                Some(smc_worst(SmcTask::Force { m, r: m }, n)),
                vec!["mass_matrix", &jacobian],
            ),
            (
                "hybrid",
                smc_hybrid_worst(n, m).map(oriented),
                vec!["mass_matrix", &value, &jacobian],
            ),
        ];
        for (kind, numeric, kernels) in rows {
            let total = numeric.and_then(|w| {
                kernels.iter().try_fold(w, |mut acc, k| {
                    acc += find(k)?;
                    Some(acc)
                })
            });
            if let Some(total) = total {
                out.push((format!("step:smc_{kind}@{}", t.name), total));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_case_is_met_by_filtered_power_and_unit_vector() {
        let w = smc_worst(SmcTask::Configuration, 3);
        let power = smc_numeric(
            SmcTask::Configuration,
            3,
            SmcOptions {
                convergence: SmcConvergence::Power,
                discretization: SmcDiscretization::FilteredDifference,
                limits: false,
            },
        );
        assert_eq!((w.add, w.mul, w.sqrt), (power.add, power.mul, 1));
        assert_eq!(w.other_calls, power.other_calls);
        // By hand, N = 1, linear law, ZOH: e, ė, σ (3 add, 1 mul); drive (0 add, 2+1 mul),
        // decay (1 mul, neg, exp), held (1 add), ξ and û (2 mul, 3 add); law: 1 mul, sgn,
        // M ρσ (2 mul), 1 add.
        let one = smc_numeric(
            SmcTask::Configuration,
            1,
            SmcOptions {
                convergence: SmcConvergence::Linear,
                discretization: SmcDiscretization::ZeroOrderHold,
                limits: true,
            },
        );
        assert_eq!((one.add, one.mul, one.neg, one.other_calls), (8, 10, 1, 2));
    }

    #[test]
    fn constraint_force_and_hybrid_by_hand_and_their_worst_shapes() {
        let o = SmcOptions {
            convergence: SmcConvergence::Linear,
            discretization: SmcDiscretization::ZeroOrderHold,
            limits: false,
        };
        // N = M = P = 1 (a 1×1×1 product is 2 mul, nalgebra's gemv): the posture (6 add,
        // 2·2 + 2 mul), S J, S(x − x₀), Φ q̇ (3·2 mul; 1 add), σ (1 add, 1 mul); A⁻¹ (1 add,
        // 2 mul, 1 div); the projection (2·2 mul, 1 add 1 mul, Ω⁻¹ 1 add 2 mul 1 div, 2·2 mul,
        // 1 add); the finish: observer (1 + 3 add, 2 + 2 + 2 mul), law (1 add, 1 + 2 mul),
        // τ (1 add, 2·2 mul), leak (2 mul).
        let one = smc_numeric(SmcTask::Constraint { m: 1, p: 1 }, 1, o);
        assert_eq!((one.add, one.mul, one.div), (18, 41, 2));
        // Each grows with its free dimension, so the rows' P = M, R = M bound every shape.
        for n in 1..=7 {
            for m in 1..=n {
                for k in 1..m {
                    for (a, b) in [
                        (
                            SmcTask::Constraint { m, p: k },
                            SmcTask::Constraint { m, p: k + 1 },
                        ),
                        (SmcTask::Force { m, r: k }, SmcTask::Force { m, r: k + 1 }),
                    ] {
                        let (a, b) = (smc_worst(a, n), smc_worst(b, n));
                        assert!(a.add <= b.add && a.mul <= b.mul && a.div <= b.div);
                        assert!(a.neg <= b.neg && a.other_calls <= b.other_calls);
                    }
                }
                // The hybrid row is at least every split's worst, and equal to one in each
                // category.
                let w = smc_hybrid_worst(n, m);
                assert_eq!(w.is_some(), m >= 2);
                if let Some(w) = w {
                    let splits: Vec<_> = (1..m)
                        .map(|mx| smc_worst(SmcTask::Hybrid { m, mx, mf: m - mx }, n))
                        .collect();
                    assert_eq!(w.add, splits.iter().map(|s| s.add).max().unwrap());
                    assert_eq!(w.mul, splits.iter().map(|s| s.mul).max().unwrap());
                    assert_eq!(w.div, splits.iter().map(|s| s.div).max().unwrap());
                }
            }
        }
    }

    #[test]
    fn rows_need_their_kernels() {
        let one = OpStats {
            add: 1,
            ..OpStats::default()
        };
        let shape = |name: &str, dimension, orientation| super::super::TaskShape {
            name: name.to_string(),
            dimension,
            orientation,
        };
        let tasks = [shape("tip", 2, false), shape("pose", 6, true)];
        let mut stats: Vec<(String, OpStats)> = ["mass_matrix", "tip_value", "tip_jacobian"]
            .iter()
            .map(|s| (s.to_string(), one))
            .collect();
        let names = |r: Vec<(String, OpStats)>| r.into_iter().map(|x| x.0).collect::<Vec<_>>();
        // Without joint_space_terms: no operational or constraint rows.
        assert_eq!(
            names(smc_rows(&stats, 2, &tasks)),
            [
                "step:smc_configuration",
                "step:smc_force@tip",
                "step:smc_hybrid@tip"
            ]
        );
        stats.push(("joint_space_terms".to_string(), one));
        let r = smc_rows(&stats, 2, &tasks);
        assert_eq!(
            names(r.clone()),
            [
                "step:smc_configuration",
                "step:smc_operational@tip",
                "step:smc_constraint@tip",
                "step:smc_force@tip",
                "step:smc_hybrid@tip"
            ]
        );
        // The force row: mass_matrix and tip_jacobian only, R = M.
        assert_eq!(
            r[3].1.add,
            smc_worst(SmcTask::Force { m: 2, r: 2 }, 2).add + 2
        );
        assert_eq!(
            r[1].1.add,
            smc_worst(SmcTask::Operational { m: 2 }, 2).add + 3
        );
        // The pose task's row adds the so3 difference's worst case.
        stats.push(("pose_value".to_string(), one));
        stats.push(("pose_jacobian".to_string(), one));
        let r = smc_rows(&stats, 2, &tasks);
        assert_eq!(r[2].0, "step:smc_operational@pose");
        let mut want = smc_worst(SmcTask::Operational { m: 6 }, 2);
        want += super::super::orientation_worst();
        assert_eq!(r[2].1.add, want.add + 3);
        assert_eq!(
            (r[2].1.sin_cos, r[2].1.other_calls),
            (want.sin_cos, want.other_calls)
        );
        // Its constraint and hybrid rows add it too, its force row does not.
        let row = |name: &str| r.iter().find(|x| x.0 == name).unwrap().1;
        let mut want = smc_worst(SmcTask::Constraint { m: 6, p: 6 }, 2);
        want += super::super::orientation_worst();
        assert_eq!(row("step:smc_constraint@pose").sin_cos, want.sin_cos);
        let mut want = smc_hybrid_worst(2, 6).unwrap();
        want += super::super::orientation_worst();
        assert_eq!(row("step:smc_hybrid@pose").add, want.add + 3);
        assert_eq!(row("step:smc_force@pose").sin_cos, 0);
    }
}
