//! The cost of an orientation block's task error: `runtime::so3::difference(a, b) =
//! log(exp(a) exp(b)ᵀ)`, which `TaskMap::difference` computes on a pose task's three
//! `orientation` rows (after `a − b` on all `M` rows, counted by `task_numeric`).
//!
//! `so3` branches, so the count depends on the state:
//! * each `exp` (of the desired `a`, of the current `b`): below `SMALL_ANGLE` the series of
//!   `sin θ/θ` and `(1 − cos θ)/θ²` (two subtractions, two divisions), else Rodrigues'
//!   coefficients (one `sin_cos`, one subtraction, two divisions);
//! * the `log` of `R = exp(a) exp(b)ᵀ` (angle `θ` between the two orientations): below
//!   `SMALL_ANGLE` the series `1 + θ²/6`; below `2π/3` the skew part `θ/s`; from `2π/3` on the
//!   symmetric part's column (nine sums, nine scalings, nine subtractions of `cos θ I`, a norm,
//!   a normalization, a dot product with the skew part and `axis · θ`), whose sign flips (three
//!   negations) when the dot product is negative.
//!
//! The worst case, [`orientation_worst`], is each category's maximum over the branches: both
//! `exp`s by Rodrigues and the `log` near π with the flip, plus one addition (a series `exp`
//! does one more and saves a `sin_cos`), so it bounds every branch and is one addition above
//! the costliest. It is what `iqv stats` reports; the
//! branch costs are [`orientation_difference`], pinned branch by branch by
//! `tests/opcount/tests/step_cost_orientation.rs`. (The `log` of a matrix that is not a rotation
//! returns NaN earlier; `exp(a) exp(b)ᵀ` always is one.)

use super::matmul;
use crate::emit::stats::OpStats;

/// The branch an `exp` takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExpBranch {
    /// `|φ| < SMALL_ANGLE`: the Taylor coefficients.
    Series,
    /// Rodrigues' coefficients from `sin_cos`.
    Rodrigues,
}

/// The branch the `log` takes, by the angle `θ` of the rotation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogBranch {
    /// `θ < SMALL_ANGLE`.
    Series,
    /// `SMALL_ANGLE ≤ θ < 2π/3`: the axis from the skew part.
    Skew,
    /// `θ ≥ 2π/3`: the axis from the symmetric part, negated when `flip`.
    NearPi { flip: bool },
}

/// `exp(φ)`: `|φ|²` (three products, three additions from zero), the branch's coefficients,
/// `I + a φ̂ + b φ̂²` (`φ̂` by three negations, `φ̂²` a 3×3 product, two scalings of nine, two
/// sums of nine), and `|φ|`.
fn exp(branch: ExpBranch) -> OpStats {
    let (pa, pm) = matmul(3, 3, 3);
    let (add, sin_cos) = match branch {
        ExpBranch::Series => (2, 0),
        ExpBranch::Rodrigues => (1, 1),
    };
    OpStats {
        add: 3 + pa + 2 * 9 + add,
        mul: 3 + pm + 2 * 9,
        div: 2,
        neg: 3,
        sqrt: 1,
        sin_cos,
        ..OpStats::default()
    }
}

/// `log R`: the skew part `(R − Rᵀ)/2` (three subtractions, three halvings) and its norm
/// (three products, three additions, a root), `c = (tr R − 1)/2` (three additions from zero,
/// one subtraction, one halving), `θ = atan2(s, c)`, the `−½` of the test, then the branch.
fn log(branch: LogBranch) -> OpStats {
    let mut s = OpStats {
        add: 3 + 3 + 3 + 1,
        mul: 3 + 3 + 1,
        neg: 1,
        sqrt: 1,
        other_calls: 1,
        ..OpStats::default()
    };
    match branch {
        LogBranch::Series => {
            // (1 + θ·θ/6) v.
            s.add += 1;
            s.mul += 1 + 3;
            s.div += 1;
        }
        LogBranch::Skew => {
            // (θ/s) v.
            s.mul += 3;
            s.div += 1;
        }
        LogBranch::NearPi { flip } => {
            // (R + Rᵀ)/2 − c I, the column's norm and normalization, its dot product with v
            // (two additions), θ · axis.
            s.add += 9 + 9 + 3 + 2;
            s.mul += 9 + 9 + 3 + 3 + 3;
            s.div += 3;
            s.sqrt += 1;
            if flip {
                s.neg += 3;
            }
        }
    }
    s
}

/// `so3::difference(a, b)` with `exp(a)`, `exp(b)` and the `log` taking the given branches:
/// the two exponentials, `exp(a) exp(b)ᵀ` (a 3×3 product) and the logarithm.
pub fn orientation_difference(a: ExpBranch, b: ExpBranch, l: LogBranch) -> OpStats {
    let (pa, pm) = matmul(3, 3, 3);
    let mut s = exp(a);
    s += exp(b);
    s += OpStats {
        add: pa,
        mul: pm,
        ..OpStats::default()
    };
    s += log(l);
    s
}

/// The branch combinations a step can take: every pair of `exp` branches with every `log`
/// branch, but for two small angles with a `log` near π (`θ ≤ |a| + |b|`).
pub fn orientation_branches() -> Vec<(ExpBranch, ExpBranch, LogBranch)> {
    let exps = [ExpBranch::Series, ExpBranch::Rodrigues];
    let logs = [
        LogBranch::Series,
        LogBranch::Skew,
        LogBranch::NearPi { flip: false },
        LogBranch::NearPi { flip: true },
    ];
    let mut out = Vec::new();
    for a in exps {
        for b in exps {
            for l in logs {
                let both_small = a == ExpBranch::Series && b == ExpBranch::Series;
                if !(both_small && matches!(l, LogBranch::NearPi { .. })) {
                    out.push((a, b, l));
                }
            }
        }
    }
    out
}

/// The worst case of [`orientation_difference`]: the largest count of each category over
/// [`orientation_branches`], a bound on every branch (see the module docs).
pub fn orientation_worst() -> OpStats {
    orientation_branches()
        .into_iter()
        .map(|(a, b, l)| orientation_difference(a, b, l))
        .fold(OpStats::default(), |m, s| OpStats {
            add: m.add.max(s.add),
            mul: m.mul.max(s.mul),
            div: m.div.max(s.div),
            fma: m.fma.max(s.fma),
            neg: m.neg.max(s.neg),
            sqrt: m.sqrt.max(s.sqrt),
            sin_cos: m.sin_cos.max(s.sin_cos),
            sin_cos_single: m.sin_cos_single.max(s.sin_cos_single),
            other_calls: m.other_calls.max(s.other_calls),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The worst case by hand (the runtime pins every branch).
    #[test]
    fn the_worst_case_by_hand() {
        let w = orientation_worst();
        assert_eq!(
            (w.add, w.mul, w.div, w.neg, w.sqrt, w.sin_cos, w.other_calls),
            (132, 292, 7, 10, 4, 2, 1)
        );
        assert_eq!((w.fma, w.sin_cos_single), (0, 0));
    }
}
