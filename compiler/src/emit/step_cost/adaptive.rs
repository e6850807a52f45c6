//! The adaptive law's step cost (`control::adaptive::step_at`, Slotine–Li on the base
//! regressor): the `step:adaptive` row of a model whose regressor was generated, the
//! `base_regressor` kernel plus [`adaptive_numeric`], a closed form in `N` joints and `B` base
//! parameters pinned by `tests/opcount/tests/step_cost_adaptive.rs`.
//!
//! The worst case is a step with a pending rate (every step but the first: `B` products and
//! additions more) and saturation switching with every `s_i/φ_i` below −1 (two negations each,
//! one inside the layer or above +1). The projection onto the bounds costs no arithmetic
//! (`max`/`min` are comparisons, free in `iqv stats` as in the counting scalar).

use super::matmul;
use crate::emit::stats::OpStats;

/// The adaptive step's switching term (the runtime's `control::joint::Switching`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdaptiveSwitching {
    /// No switching term (the zero vector is still added).
    None,
    /// `K sgn s`: one `sgn` call and a product per joint.
    Sign,
    /// `K sat(s/φ)` below −1: a division, two negations and a product per joint (the worst).
    Saturation,
}

/// The step's own arithmetic (`control::adaptive::step_at`) with a pending rate, for `n` joints,
/// `b` base parameters and `switching`.
pub fn adaptive_numeric(n: usize, b: usize, switching: AdaptiveSwitching) -> OpStats {
    let (ya, ym) = matmul(n, b, 1);
    let (ta, tm) = matmul(b, n, 1);
    // e, ė, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė, s = q̇_r − q̇; π̂ + h · rate; Y π̂ + k_D s + τ_switch;
    // Γ ∘ (Yᵀ s).
    let mut s = OpStats {
        add: 5 * n + b + ya + 2 * n + ta,
        mul: 2 * n + b + ym + n + tm + b,
        ..OpStats::default()
    };
    match switching {
        AdaptiveSwitching::None => {}
        AdaptiveSwitching::Sign => {
            s.mul += n;
            s.other_calls += n;
        }
        AdaptiveSwitching::Saturation => {
            s.mul += n;
            s.div += n;
            s.neg += 2 * n;
        }
    }
    s
}

/// The emitted functions one step calls (their `iqv stats` names).
pub const ADAPTIVE_KERNELS: [&str; 1] = ["base_regressor"];

/// The `step:adaptive` row (worst case, see the module docs) of a model with `n` joints whose
/// base regressor of `base_parameters` columns was generated.
pub fn adaptive_rows(
    stats: &[(String, OpStats)],
    n: usize,
    base_parameters: Option<usize>,
) -> Vec<(String, OpStats)> {
    let Some(b) = base_parameters else {
        return Vec::new();
    };
    let find = |name: &str| stats.iter().find(|s| s.0 == name).map(|s| s.1);
    ADAPTIVE_KERNELS
        .iter()
        .map(|k| find(k))
        .try_fold(
            adaptive_numeric(n, b, AdaptiveSwitching::Saturation),
            |mut acc, k| {
                acc += k?;
                Some(acc)
            },
        )
        .map(|total| vec![("step:adaptive".to_string(), total)])
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One joint, one parameter by hand: 5 + 1 + 0 + 2 + 0 additions; 2 + 1 + 2 + 1 + 2 + 1
    /// products, and the saturation's.
    #[test]
    fn one_joint_by_hand() {
        let s = adaptive_numeric(1, 1, AdaptiveSwitching::None);
        assert_eq!((s.add, s.mul, s.div, s.neg), (8, 9, 0, 0));
        let s = adaptive_numeric(1, 1, AdaptiveSwitching::Saturation);
        assert_eq!((s.add, s.mul, s.div, s.neg), (8, 10, 1, 2));
    }

    #[test]
    fn rows_need_the_regressor() {
        let one = OpStats {
            add: 1,
            ..OpStats::default()
        };
        let stats = vec![("base_regressor".to_string(), one)];
        assert!(adaptive_rows(&stats, 6, None).is_empty());
        assert!(adaptive_rows(&[], 6, Some(36)).is_empty());
        let r = adaptive_rows(&stats, 6, Some(36));
        assert_eq!(r[0].0, "step:adaptive");
        assert_eq!(
            r[0].1.add,
            adaptive_numeric(6, 36, AdaptiveSwitching::Saturation).add + 1
        );
    }
}
