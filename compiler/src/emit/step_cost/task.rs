//! The operational step's cost (`TaskController::step_at`): the `step:task_<law>@<task>` rows.
//!
//! A position-like task (`a ⊖ b = a − b`) costs [`task_numeric`]; a pose task's orientation
//! block adds the worst case of its `so3` difference (`orientation.rs`: each category's maximum
//! over the branches), so its row, [`task_numeric_oriented`], bounds every step the controller
//! can take, in every category.

use super::orientation::orientation_worst;
use super::{matmul, StepLaw};
use crate::emit::stats::OpStats;

/// nalgebra's `cholesky()` of a `k×k` matrix then its `inverse()` (the identity solved in
/// place): `(add, mul, div, neg, sqrt)`, pinned (through the
/// operational step) by `tests/opcount` for k = 1..7.
fn cholesky_inverse(k: usize) -> (usize, usize, usize, usize, usize) {
    let tri = k * k.saturating_sub(1) / 2;
    let tetra = (k * k - 1) * k / 6;
    (
        tetra + k * k * (k + 8),
        3 * tetra + 2 * k * k * (k - 1),
        tri + 2 * k * k,
        tri + k * k,
        k,
    )
}

/// The operational step's own arithmetic (`control::operational::TaskController::step_at`,
/// default `Inverse::ByShape`, friction compensation on) for `law`, `n` joints and a task of
/// `m` coordinates without orientation rows (`a ⊖ b = a − b`); an orientation block's `so3`
/// difference is [`task_numeric_oriented`]'s.
pub fn task_numeric(law: StepLaw, n: usize, m: usize) -> OpStats {
    let mut add = 0;
    let mut mul = 0;
    let mut neg = 0;
    let mut sqrt = 0;
    let mm = |r: usize, k: usize, c: usize, times: usize, add: &mut usize, mul: &mut usize| {
        let (a, p) = matmul(r, k, c);
        *add += times * a;
        *mul += times * p;
    };
    // e = x_d − x.
    add += m;
    // The damped pseudo-inverse and its derivative: left (K = N) for m ≥ n, else right.
    let k = if m >= n { n } else { m };
    if m >= n {
        // JᵀJ + ρI, (·)⁻¹Jᵀ, d/dt(JᵀJ) = J̇ᵀJ + JᵀJ̇, −A⁻¹ȦA⁻¹Jᵀ + A⁻¹J̇ᵀ.
        mm(n, m, n, 3, &mut add, &mut mul);
        mm(n, n, m, 3, &mut add, &mut mul);
        mm(n, n, n, 2, &mut add, &mut mul);
        add += 2 * n * n + n * m;
        neg += n * m;
    } else {
        // JJᵀ + ρI, Jᵀ(·)⁻¹, d/dt(JJᵀ) = J̇Jᵀ + JJ̇ᵀ, J̇ᵀB⁻¹ − JᵀB⁻¹ḂB⁻¹.
        mm(m, n, m, 3, &mut add, &mut mul);
        mm(n, m, m, 5, &mut add, &mut mul);
        add += 2 * m * m + n * m;
    }
    mul += k * k;
    let (ca, cm, cd, cn, cs) = cholesky_inverse(k);
    add += ca;
    mul += cm;
    neg += cn;
    sqrt += cs;
    // v = ẋ_d + Λe, q̇_r = J⁺v, q̈_r = J̇⁺v + J⁺(ẍ_d + Λ(ẋ_d − Jq̇)), s = q̇_r − q̇.
    mul += 2 * m;
    add += 3 * m + 2 * n;
    mm(n, m, 1, 3, &mut add, &mut mul);
    mm(m, n, 1, 1, &mut add, &mut mul);
    // The factor B of K_v = BᵀWB and the feedback.
    match law {
        StepLaw::Classical => mm(n, n, 1, 1, &mut add, &mut mul),
        _ => mm(n, n, 1, 3, &mut add, &mut mul),
    }
    match law {
        StepLaw::GvcR2 => mm(n, n, n, 1, &mut add, &mut mul),
        StepLaw::Nqv => {
            sqrt += n;
            mm(n, n, n, 1, &mut add, &mut mul);
        }
        StepLaw::Ngvc => mul += n,
        _ => {}
    }
    // M q̈_r + C q̇_r + G + F, Jᵀ(k_P ∘ e), τ, the quasi-velocities Bq̇ and the energy split.
    mm(n, n, 1, 3, &mut add, &mut mul);
    mm(n, m, 1, 1, &mut add, &mut mul);
    add += 5 * n;
    mul += m;
    mul += match law {
        StepLaw::Classical | StepLaw::GvcR1 | StepLaw::GvcR2 => 3 * n,
        _ => 2 * n,
    };
    OpStats {
        add,
        mul,
        div: cd,
        neg,
        sqrt,
        ..OpStats::default()
    }
}

/// [`task_numeric`] for a task of `m` coordinates, three of which are an `orientation` block
/// (a `TaskMap` has at most one; where it sits does not change the count): plus the worst
/// case of its `so3` difference, both exponentials by Rodrigues' formula and the logarithm
/// near π with the sign flip ([`orientation_worst`]).
pub fn task_numeric_oriented(law: StepLaw, n: usize, m: usize) -> OpStats {
    let mut s = task_numeric(law, n, m);
    s += orientation_worst();
    s
}

/// A task of the model, as the operational step's cost needs it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskShape {
    pub name: String,
    /// `M`, the orientation counting three.
    pub dimension: usize,
    /// An `orientation` block (three rows where `a ⊖ b` is the `so3` difference).
    pub orientation: bool,
}

/// The `step:task_<law>@<task>` rows (the operational step, `TaskController::step_at`): per
/// task whose map kernels (`<task>_value`, `_jacobian`, `_jacobian_dot`) and the law's kernels
/// were all generated, as kernels plus [`task_numeric`] ([`task_numeric_oriented`] for a task
/// with an orientation block).
pub fn task_rows(
    stats: &[(String, OpStats)],
    n: usize,
    tasks: &[TaskShape],
) -> Vec<(String, OpStats)> {
    let find = |name: &str| stats.iter().find(|s| s.0 == name).map(|s| s.1);
    let mut out = Vec::new();
    for t in tasks {
        let map = ["value", "jacobian", "jacobian_dot"].map(|k| format!("{}_{k}", t.name));
        let numeric = if t.orientation {
            task_numeric_oriented
        } else {
            task_numeric
        };
        for law in StepLaw::ALL {
            // The classical law takes its quasi-velocities from the base LDLᵀ here.
            let factor: &[&str] = match law {
                StepLaw::Classical => &["ldlt_from_base"],
                _ => &[],
            };
            let total = law
                .kernels()
                .iter()
                .chain(factor)
                .map(|k| find(k))
                .chain(map.iter().map(|k| find(k)))
                .try_fold(numeric(law, n, t.dimension), |mut acc, k| {
                    acc += k?;
                    Some(acc)
                });
            if let Some(total) = total {
                out.push((format!("step:task_{}@{}", law.name(), t.name), total));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn task_rows_need_the_map_kernels_and_add_the_orientation() {
        let one = OpStats {
            add: 1,
            ..OpStats::default()
        };
        let mut stats: Vec<(String, OpStats)> = ["joint_space_terms", "friction", "ldlt_from_base"]
            .iter()
            .chain(&["tip_value", "tip_jacobian", "pose_value", "pose_jacobian"])
            .map(|s| (s.to_string(), one))
            .collect();
        let shape = |name: &str, dimension, orientation| TaskShape {
            name: name.to_string(),
            dimension,
            orientation,
        };
        let tasks = [shape("tip", 2, false), shape("pose", 6, true)];
        assert!(
            task_rows(&stats, 2, &tasks).is_empty(),
            "no tip_jacobian_dot, pose_jacobian_dot"
        );
        stats.push(("tip_jacobian_dot".to_string(), one));
        let r = task_rows(&stats, 2, &tasks);
        let names: Vec<&str> = r.iter().map(|x| x.0.as_str()).collect();
        let laws = ["classical", "gvc_r1", "gvc_r2"];
        assert_eq!(names, laws.map(|l| format!("step:task_{l}@tip")));
        stats.push(("pose_jacobian_dot".to_string(), one));
        let r = task_rows(&stats, 2, &tasks);
        let names: Vec<&str> = r.iter().map(|x| x.0.as_str()).collect();
        let want: Vec<String> = ["tip", "pose"]
            .iter()
            .flat_map(|t| laws.map(|l| format!("step:task_{l}@{t}")))
            .collect();
        assert_eq!(names, want);
        assert_eq!(r[0].1.add, task_numeric(StepLaw::Classical, 2, 2).add + 6);
        // The pose rows: the same kernels plus the orientation's worst case.
        let pose = task_numeric_oriented(StepLaw::GvcR1, 2, 6);
        assert_eq!(r[4].1.add, pose.add + 6);
        assert_eq!(r[4].1.sin_cos, 2);
        assert_eq!(r[4].1.other_calls, 1);
        let plain = task_numeric(StepLaw::GvcR1, 2, 6);
        assert_eq!(pose.add, plain.add + orientation_worst().add);
        assert_eq!(pose.mul, plain.mul + orientation_worst().mul);
    }
}
