//! Partial derivatives and rates along the motion, on the memoised differentiator.

use super::algebra::M3;
use super::root::{BASE_NQ, BASE_NV};
use crate::expr::{Differentiator, Graph, Id, Sym};

/// The coordinate `q_k` as a differentiation variable.
pub(super) fn q_sym(k: usize) -> Sym {
    Sym::Q(u32::try_from(k).expect("internal compiler error: too many coordinates"))
}

/// `∂x/∂q`, one entry per coordinate.
pub(super) fn gradient(g: &mut Graph, dm: &mut Differentiator, x: Id, n: usize) -> Vec<Id> {
    (0..n).map(|k| dm.diff(g, x, q_sym(k))).collect()
}

/// `ẋ = Σ_k ∂x/∂q_k q̇_k`, the rate of `x(q)` along the motion.
pub(super) fn rate(g: &mut Graph, dm: &mut Differentiator, x: Id, qd: &[Id]) -> Id {
    let terms: Vec<(Id, f64)> = qd
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            let d = dm.diff(g, x, q_sym(k));
            (g.mul(d, v), 1.0)
        })
        .collect();
    g.sum_terms(0.0, terms)
}

/// `q̇ = G(q) v` of a floating base as expressions, one per configuration entry: `ṗ = R_b v_b`,
/// `d quat/dt = ½ Q(quat) ω_b`, then the joints' `q̇` (plan 1.1, Pinocchio's free flyer).
pub(super) fn configuration_rate(g: &mut Graph, rot: &M3, v: &[Id]) -> Vec<Id> {
    let mut out: Vec<Id> = (0..3)
        .map(|k| {
            let terms: Vec<(Id, f64)> = (0..3).map(|i| (g.mul(rot[k][i], v[i]), 1.0)).collect();
            g.sum_terms(0.0, terms)
        })
        .collect();
    let quat = quaternion_rate_matrix(g);
    for row in &quat {
        let terms: Vec<(Id, f64)> = (0..3).map(|i| (g.mul(row[i], v[3 + i]), 0.5)).collect();
        out.push(g.sum_terms(0.0, terms));
    }
    out.extend_from_slice(&v[BASE_NV..]);
    out
}

/// `Q(quat)` with `d quat/dt = ½ Q ω_b`: rows `x, y, z, w` of `[[w,−z,y],[z,w,−x],[−y,x,w],[−x,−y,−z]]`.
fn quaternion_rate_matrix(g: &mut Graph) -> [[Id; 3]; 4] {
    let [x, y, z, w] = [3, 4, 5, 6].map(|k| g.sym(q_sym(k)));
    let [nx, ny, nz] = [x, y, z].map(|s| g.neg(s));
    [[w, nz, y], [z, w, nx], [ny, x, w], [nx, ny, nz]]
}

/// `J_v = ∂x/∂q · G(q)` of a floating base: the `n_q` partials of `x` mapped onto the `n_v`
/// velocity columns (linear base columns through `R_b`, angular ones through `½ Q(quat)`).
pub(super) fn velocity_gradient(
    g: &mut Graph,
    dm: &mut Differentiator,
    x: Id,
    rot: &M3,
    nv: usize,
) -> Vec<Id> {
    let dq = gradient(g, dm, x, nv + BASE_NQ - BASE_NV);
    let quat = quaternion_rate_matrix(g);
    let mut out = Vec::with_capacity(nv);
    for c in 0..3 {
        let terms: Vec<(Id, f64)> = (0..3).map(|k| (g.mul(dq[k], rot[k][c]), 1.0)).collect();
        out.push(g.sum_terms(0.0, terms));
    }
    for c in 0..3 {
        let terms: Vec<(Id, f64)> = (0..4)
            .map(|m| (g.mul(dq[3 + m], quat[m][c]), 0.5))
            .collect();
        out.push(g.sum_terms(0.0, terms));
    }
    out.extend_from_slice(&dq[BASE_NQ..]);
    out
}
