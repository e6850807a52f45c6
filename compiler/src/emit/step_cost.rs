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
/// `m` coordinates without orientation rows (`a ⊖ b = a − b`); an orientation's `so3`
/// difference is not counted here.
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

/// A task of the model, as the operational step's cost needs it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskShape {
    pub name: String,
    /// `M`, the orientation counting three.
    pub dimension: usize,
    /// Orientation rows (`a ⊖ b` on SO(3), whose `log`/`exp` branches are not counted yet).
    pub orientation: bool,
}

/// The `step:task_<law>@<task>` rows (the operational step, `TaskController::step_at`): per
/// task without orientation rows whose map kernels (`<task>_value`, `_jacobian`,
/// `_jacobian_dot`) and the law's kernels were all generated, as kernels plus
/// [`task_numeric`].
pub fn task_rows(
    stats: &[(String, OpStats)],
    n: usize,
    tasks: &[TaskShape],
) -> Vec<(String, OpStats)> {
    let find = |name: &str| stats.iter().find(|s| s.0 == name).map(|s| s.1);
    let mut out = Vec::new();
    for t in tasks.iter().filter(|t| !t.orientation) {
        let map = ["value", "jacobian", "jacobian_dot"].map(|k| format!("{}_{k}", t.name));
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
                .try_fold(task_numeric(law, n, t.dimension), |mut acc, k| {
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
    fn task_rows_need_the_map_kernels_and_skip_orientations() {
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
            "no tip_jacobian_dot"
        );
        stats.push(("tip_jacobian_dot".to_string(), one));
        stats.push(("pose_jacobian_dot".to_string(), one));
        let r = task_rows(&stats, 2, &tasks);
        let names: Vec<&str> = r.iter().map(|x| x.0.as_str()).collect();
        assert_eq!(
            names,
            [
                "step:task_classical@tip",
                "step:task_gvc_r1@tip",
                "step:task_gvc_r2@tip"
            ]
        );
        assert_eq!(r[0].1.add, task_numeric(StepLaw::Classical, 2, 2).add + 6);
    }

    #[test]
    fn the_estimate_brackets_the_operation_count() {
        let s = numeric(StepLaw::Ngvc, 6);
        let (lo, hi) = cortex_m4f_cycles(&s);
        assert!(lo >= s.arithmetic() && lo < hi);
    }
}
