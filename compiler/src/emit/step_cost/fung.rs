//! The Fung–Chang step's cost (`control::fung::step_at`): the `step:fung` row of a closed-chain
//! model, its kernels plus [`fung_numeric`], a closed form in the chain's dimensions (`N`
//! coordinates, `K` constraint rows, `D` independent coordinates) pinned by
//! `tests/opcount/tests/step_cost_fung.rs` for every actuation and switching.
//!
//! The worst switching is saturation with `s1ᵀLᵀY1/ε` below −1 (a division and two negations;
//! inside the layer or above +1 one negation less; `sgn` instead one call and neither). The
//! actuations are not ordered (regulating λ costs `K` divisions and `Φ_Qᵀλ_c`, a declared
//! actuation a `D×D` inverse): the row is the model's own ([`ChainShape::all_actuated`], what
//! `FungController::new` takes).

use super::matmul;
use crate::emit::stats::OpStats;

/// A closed-chain model, as the Fung–Chang step's cost needs it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChainShape {
    /// Coordinates `N`.
    pub n: usize,
    /// Constraint rows `K` (explicit constraints and loop closures).
    pub k: usize,
    /// Independent coordinates `D`.
    pub d: usize,
    /// Every coordinate is actuated (the YAML's default): the law regulates λ.
    pub all_actuated: bool,
}

/// The step's actuation (the runtime's `control::fung::Actuation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FungActuation {
    /// `U` on every coordinate, λ regulated.
    AllCoordinates,
    /// Only the independent coordinates.
    Independent,
    /// The `D` declared coordinates: `U = B (LᵀB)⁻¹ LᵀU0`.
    Declared,
}

impl ChainShape {
    /// The actuation `FungController::new` takes for this model.
    pub fn actuation(&self) -> FungActuation {
        if self.all_actuated {
            FungActuation::AllCoordinates
        } else {
            FungActuation::Declared
        }
    }
}

fn ops(add: usize, mul: usize, div: usize, neg: usize, sqrt: usize, other: usize) -> OpStats {
    OpStats {
        add,
        mul,
        div,
        neg,
        sqrt,
        other_calls: other,
        ..OpStats::default()
    }
}

fn product(r: usize, k: usize, c: usize) -> OpStats {
    let (add, mul) = matmul(r, k, c);
    ops(add, mul, 0, 0, 0, 0)
}

/// nalgebra's `cholesky()` of an `n×n` matrix.
fn cholesky(n: usize) -> OpStats {
    let tri = n * n.saturating_sub(1) / 2;
    let tetra = (n * n).saturating_sub(1) * n / 6;
    ops(tetra, 3 * tetra, tri, tri, n, 0)
}

/// nalgebra's `Cholesky::solve` of `c` right-hand sides (forward and back substitution).
fn cholesky_solve(n: usize, c: usize) -> OpStats {
    ops(
        c * n * (n + 8),
        2 * c * n * n.saturating_sub(1),
        2 * c * n,
        c * n,
        0,
        0,
    )
}

/// nalgebra's `dot` of `d`-vectors: closed forms for 2–4, else eight accumulators summed.
fn dot(d: usize) -> OpStats {
    let add = if (2..=4).contains(&d) { d - 1 } else { 8 + d };
    ops(add, d, 0, 0, 0, 0)
}

/// nalgebra's `try_inverse` of a `d×d` matrix: cofactor forms up to 4, Gauss–Jordan with
/// partial pivoting (an `abs` per candidate pivot) beyond.
fn inverse(d: usize) -> OpStats {
    match d {
        0 => OpStats::default(),
        1 => ops(0, 0, 1, 0, 0, 0),
        2 => ops(1, 2, 4, 2, 0, 0),
        3 => ops(11, 21, 9, 1, 0, 0),
        4 => ops(83, 212, 1, 8, 0, 0),
        _ => ops(
            d * (d - 1) * (8 * d - 1) / 6,
            4 * d * d * (d - 1),
            2 * d * d,
            (5 * d * d - 3 * d) / 2,
            0,
            d * (d + 1) / 2,
        ),
    }
}

/// The step's own arithmetic (`control::fung::step_at`) for `actuation`, with saturation
/// switching below −1 (the worst switching, see the module docs).
pub fn fung_numeric(shape: ChainShape, actuation: FungActuation) -> OpStats {
    let ChainShape { n, k, d, .. } = shape;
    let mut s = OpStats::default();
    // e, ė, s1 = ė + Λe, q̇_r = q̇_d − Λe, q̈_r = q̈_d − Λė.
    s += ops(5 * d, 3 * d, 0, 0, 0, 0);
    // N1 = M L̇ + C L; Y1 = (M L) q̈_r + N1 q̇_r + G.
    for _ in 0..3 {
        s += product(n, n, d);
    }
    s += product(n, d, 1);
    s += product(n, d, 1);
    s += ops(n * d + 2 * n, 0, 0, 0, 0, 0);
    // s1 · (Lᵀ Y1); ϕ = −α sat(·/ε) (ε rounded once, free).
    s += product(d, n, 1);
    s += dot(d);
    s += ops(0, 1, 1, 3, 0, 0);
    // U_motion = Y1 ϕ − L s1 − Q_A.
    s += product(n, d, 1);
    s += ops(2 * n, n, 0, 0, 0, 0);
    match actuation {
        FungActuation::AllCoordinates => {}
        // Lᵀ U_motion on the independent coordinates.
        FungActuation::Independent => s += product(d, n, 1),
        // (LᵀB)⁻¹ (Lᵀ U_motion).
        FungActuation::Declared => {
            s += product(d, n, 1);
            s += inverse(d);
            s += product(d, d, 1);
        }
    }
    // λ0 through the Schur complement: chol(M), rhs = U0 + Q_A − C q̇ − G − F, M⁻¹Φ_Qᵀ,
    // Φ_Q M⁻¹ Φ_Qᵀ and its Cholesky factor, Φ_Q M⁻¹ rhs + bias, the solve.
    s += cholesky(n);
    s += product(n, n, 1);
    s += ops(4 * n, 0, 0, 0, 0, 0);
    s += cholesky_solve(n, k);
    s += product(k, n, k);
    s += cholesky(k);
    s += cholesky_solve(n, 1);
    s += product(k, n, 1);
    s += ops(k, 0, 0, 0, 0, 0);
    s += cholesky_solve(k, 1);
    if actuation == FungActuation::AllCoordinates {
        // λ = λ_d + λ0/(1 + K), λ_c = λ_d − (λ − λ_d) K, U = U0 + Φ_Qᵀ λ_c.
        s += ops(1 + 3 * k + n, k, k, 0, 0, 0);
        s += product(n, k, 1);
    }
    s
}

/// The emitted functions one step calls (their `iqv stats` names).
pub const FUNG_KERNELS: [&str; 6] = [
    "joint_space_terms",
    "reduced_map",
    "reduced_map_dot",
    "constraint_jacobian",
    "constraint_bias",
    "friction",
];

/// The `step:fung` row of a closed-chain model whose kernels were all generated: kernels plus
/// [`fung_numeric`] in the model's actuation. None for an open chain.
pub fn fung_rows(stats: &[(String, OpStats)], chain: Option<ChainShape>) -> Vec<(String, OpStats)> {
    let Some(shape) = chain else {
        return Vec::new();
    };
    let find = |name: &str| stats.iter().find(|s| s.0 == name).map(|s| s.1);
    FUNG_KERNELS
        .iter()
        .map(|k| find(k))
        .try_fold(fung_numeric(shape, shape.actuation()), |mut acc, k| {
            acc += k?;
            Some(acc)
        })
        .map(|total| vec![("step:fung".to_string(), total)])
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The slider-crank's shape by hand (the runtime pins many more).
    #[test]
    fn the_slider_crank_by_hand() {
        let shape = ChainShape {
            n: 2,
            k: 1,
            d: 1,
            all_actuated: true,
        };
        let s = fung_numeric(shape, shape.actuation());
        assert_eq!((s.add, s.mul, s.div, s.neg, s.sqrt), (100, 90, 13, 9, 3));
        let s = fung_numeric(shape, FungActuation::Independent);
        assert_eq!((s.add, s.mul, s.div, s.neg, s.sqrt), (95, 90, 12, 9, 3));
    }

    #[test]
    fn rows_need_every_kernel_and_a_chain() {
        let one = OpStats {
            add: 1,
            ..OpStats::default()
        };
        let mut stats: Vec<(String, OpStats)> = FUNG_KERNELS[1..]
            .iter()
            .map(|s| (s.to_string(), one))
            .collect();
        let shape = ChainShape {
            n: 2,
            k: 1,
            d: 1,
            all_actuated: false,
        };
        assert!(fung_rows(&stats, Some(shape)).is_empty());
        stats.push(("joint_space_terms".to_string(), one));
        assert!(fung_rows(&stats, None).is_empty());
        let r = fung_rows(&stats, Some(shape));
        assert_eq!(r[0].0, "step:fung");
        assert_eq!(
            r[0].1.add,
            fung_numeric(shape, FungActuation::Declared).add + 6
        );
    }
}
