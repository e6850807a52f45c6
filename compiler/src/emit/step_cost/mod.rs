//! The worst-case operation count of one fixed-rate controller step (the runtime's
//! `control::step`, issue 15), printed by `iqv stats` as the `step:<law>` rows.
//!
//! A step is the emitted kernels it calls (exact: their [`OpStats`]) plus its numeric part, a
//! closed form in N per law ([`numeric`]). The compiler may not depend on the runtime, so the
//! closed form mirrors the runtime's code term by term; `tests/opcount/tests/step_cost.rs` runs
//! that code on an operation-counting scalar and pins the two equal for N = 1..7.
//!
//! The worst case is the success path with friction compensation and saturation switching,
//! every `s_i/φ_i` below −1 (one more negation each). The runtime's matrix products are
//! nalgebra's generic ones: `A x` for an `N×N` matrix costs `N(N−1)` additions and `3N² − N`
//! multiplications (its `gemv` scales every column update by `α = 1` and `β = 1`), a matrix
//! product N of those; diagonal matrices are multiplied as dense ones.

mod adaptive;
mod fung;
mod orientation;
mod smc;
mod task;

pub use adaptive::{adaptive_numeric, adaptive_rows, AdaptiveSwitching, ADAPTIVE_KERNELS};
pub use fung::{fung_numeric, fung_rows, ChainShape, FungActuation, FUNG_KERNELS};
pub use orientation::{
    orientation_branches, orientation_difference, orientation_worst, ExpBranch, LogBranch,
};
pub use smc::{
    smc_hybrid_worst, smc_numeric, smc_rows, smc_worst, SmcConvergence, SmcDiscretization,
    SmcOptions, SmcTask,
};
pub use task::{task_numeric, task_numeric_oriented, task_rows, TaskShape};

use super::stats::OpStats;

/// A law of the fixed-rate step, in its default elimination order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepLaw {
    /// Slotine–Li.
    Classical,
    /// GVC, `K_v = L k_D Lᵀ`, from the base.
    GvcR1,
    /// GVC, `K_v = L N k_D Lᵀ`, from the base.
    GvcR2,
    /// NQV (`Φ_Q = D^½ W`, from the tip).
    Nqv,
    /// NGVC (upper Cholesky, from the base).
    Ngvc,
}

impl StepLaw {
    /// Every law, in the order `iqv stats` prints them.
    pub const ALL: [StepLaw; 5] = [
        StepLaw::Classical,
        StepLaw::GvcR1,
        StepLaw::GvcR2,
        StepLaw::Nqv,
        StepLaw::Ngvc,
    ];

    /// The row name after `step:`.
    pub fn name(self) -> &'static str {
        match self {
            StepLaw::Classical => "classical",
            StepLaw::GvcR1 => "gvc_r1",
            StepLaw::GvcR2 => "gvc_r2",
            StepLaw::Nqv => "nqv",
            StepLaw::Ngvc => "ngvc",
        }
    }

    /// The emitted functions one step calls (their `iqv stats` names).
    pub fn kernels(self) -> &'static [&'static str] {
        match self {
            StepLaw::Classical => &["joint_space_terms", "friction"],
            StepLaw::GvcR1 | StepLaw::GvcR2 => &["joint_space_terms", "friction", "ldlt_from_base"],
            StepLaw::Nqv => &["joint_space_terms", "friction", "ldlt_from_tip"],
            StepLaw::Ngvc => &["joint_space_terms", "friction", "cholesky_upper"],
        }
    }
}

/// `k` vector operations of one `op` each (additions or multiplications of N entries).
fn vector(n: usize, k: usize) -> usize {
    k * n
}

/// nalgebra's `N×N` matrix times vector: `(additions, multiplications)`.
fn matvec(n: usize) -> (usize, usize) {
    (n * n.saturating_sub(1), 3 * n * n - n)
}

/// The step's own arithmetic for `law` with `n` joints, worst case (see the module docs).
pub fn numeric(law: StepLaw, n: usize) -> OpStats {
    // Shared terms: e, ė, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė, s = q̇_r − q̇ (5 subtractions or
    // additions, 2 products), M q̈_r + C q̇_r + G + F (2 products, 3 additions), the switching
    // term sat(s/φ) ∘ K (a division, a product, two negations at most) and τ + τ_switch.
    let mut add = vector(n, 5 + 3 + 1);
    let mut mul = vector(n, 2 + 1);
    let div = n;
    let neg = 2 * n;
    let mut products = 2;
    let mut sqrt = 0;
    match law {
        StepLaw::Classical => {
            // + k_D s (a product, an addition).
            products += 1;
            add += n;
        }
        StepLaw::GvcR1 | StepLaw::GvcR2 => {
            // k_P e; ξ = Lᵀs; (L W) ξ, a matrix product and a product; two additions.
            mul += n;
            products += 2 + n;
            add += 2 * n;
            if law == StepLaw::GvcR2 {
                // W = N k_D (a matrix product).
                products += n;
            }
        }
        StepLaw::Nqv | StepLaw::Ngvc => {
            // k_P e; ζ = Φs, k_D ζ, Φᵀ(k_D ζ); two additions.
            mul += n;
            products += 3;
            add += 2 * n;
            if law == StepLaw::Nqv {
                // Φ_Q = D^½ W: N square roots and a matrix product.
                sqrt += n;
                products += n;
            } else {
                // The pivots Φ_kk².
                mul += n;
            }
        }
    }
    let (mv_add, mv_mul) = matvec(n);
    OpStats {
        add: add + products * mv_add,
        mul: mul + products * mv_mul,
        div,
        neg,
        sqrt,
        ..OpStats::default()
    }
}

/// nalgebra's `(r×k)(k×c)` product: `c` of its `gemv`s, `(additions, multiplications)`.
fn matmul(r: usize, k: usize, c: usize) -> (usize, usize) {
    (r * c * k.saturating_sub(1), c * (3 * r * k - r))
}

/// The `step:<law>` rows for a model with `n` joints and the function counts `stats`: each law
/// whose kernels were all generated, as kernels plus [`numeric`].
pub fn rows(stats: &[(String, OpStats)], n: usize) -> Vec<(String, OpStats)> {
    let find = |name: &str| stats.iter().find(|s| s.0 == name).map(|s| s.1);
    StepLaw::ALL
        .iter()
        .filter_map(|&law| {
            let mut total = numeric(law, n);
            for k in law.kernels() {
                total += find(k)?;
            }
            Some((format!("step:{}", law.name()), total))
        })
        .collect()
}

/// An estimate, not a measurement: the cycles a Cortex-M4F (FPv4-SP, single precision, no
/// `std`) needs for `s`, as `(low, high)`. Per operation: add, mul, neg 1 cycle; a `mul_add`
/// 2 (no fused form without `std`); div 14; sqrt 50–100 (libm's integer code, not `VSQRT`);
/// `sin_cos` 120–200; other calls 10–100. Register spills (the kernels keep far more than 32
/// values live) bring the sum to 1.5–2.5× that bound. In `f64` the M4F emulates every
/// operation (≈ 40–70 cycles each): expect 30–50× these numbers.
pub fn cortex_m4f_cycles(s: &OpStats) -> (usize, usize) {
    let cheap = s.add + s.mul + s.neg + 2 * s.fma + 14 * s.div;
    let trig = s.sin_cos + s.sin_cos_single;
    let low = cheap + 50 * s.sqrt + 120 * trig + 10 * s.other_calls;
    let high = cheap + 100 * s.sqrt + 200 * trig + 100 * s.other_calls;
    (low * 3 / 2, high * 5 / 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed form by hand for N = 1 and 2 (the runtime pins N = 1..7).
    #[test]
    fn small_cases_by_hand() {
        let c1 = numeric(StepLaw::Classical, 1);
        assert_eq!((c1.add, c1.mul, c1.div, c1.neg), (10, 9, 1, 2));
        let g2 = numeric(StepLaw::GvcR1, 2);
        assert_eq!((g2.add, g2.mul), (34, 68));
        let q2 = numeric(StepLaw::Nqv, 2);
        assert_eq!((q2.add, q2.mul, q2.sqrt), (36, 78, 2));
    }

    #[test]
    fn rows_need_every_kernel() {
        let one = OpStats {
            add: 1,
            ..OpStats::default()
        };
        let stats: Vec<(String, OpStats)> = ["joint_space_terms", "friction", "cholesky_upper"]
            .iter()
            .map(|s| (s.to_string(), one))
            .collect();
        let r = rows(&stats, 2);
        let names: Vec<&str> = r.iter().map(|x| x.0.as_str()).collect();
        assert_eq!(names, ["step:classical", "step:ngvc"]);
        assert_eq!(r[1].1.add, numeric(StepLaw::Ngvc, 2).add + 3);
    }

    #[test]
    fn the_estimate_brackets_the_operation_count() {
        let s = numeric(StepLaw::Ngvc, 6);
        let (lo, hi) = cortex_m4f_cycles(&s);
        assert!(lo >= s.arithmetic() && lo < hi);
    }
}
