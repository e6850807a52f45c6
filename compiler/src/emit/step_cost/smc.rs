//! The cost of the observer-based (Šabanović–Uzunović) fixed-rate steps (`iqv_runtime::smc::step`):
//! the `step:smc_configuration` and `step:smc_operational@<task>` rows.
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
    }
    x.stats()
}

/// The worst case over [`SmcOptions::all`]: the componentwise maximum (module docs).
pub fn smc_worst(task: SmcTask, n: usize) -> OpStats {
    let mut w = OpStats::default();
    for o in SmcOptions::all() {
        let s = smc_numeric(task, n, o);
        w.add = w.add.max(s.add);
        w.mul = w.mul.max(s.mul);
        w.div = w.div.max(s.div);
        w.neg = w.neg.max(s.neg);
        w.sqrt = w.sqrt.max(s.sqrt);
        w.other_calls = w.other_calls.max(s.other_calls);
    }
    w
}

/// The `step:smc_configuration` row (needs `mass_matrix`) and a `step:smc_operational@<task>`
/// row per task map (needs `joint_space_terms`, `<task>_value`, `<task>_jacobian`; a pose
/// task's orientation error adds [`super::orientation_worst`], its `so3` difference at each
/// category's maximum over the branches). Force and hybrid tasks need contact directions a
/// model's YAML does not name: no rows.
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
        assert_eq!(
            names(smc_rows(&stats, 2, &tasks)),
            ["step:smc_configuration"]
        );
        stats.push(("joint_space_terms".to_string(), one));
        let r = smc_rows(&stats, 2, &tasks);
        assert_eq!(
            names(r.clone()),
            ["step:smc_configuration", "step:smc_operational@tip"]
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
    }
}
