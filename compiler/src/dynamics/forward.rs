//! Forward dynamics `q̈ = M⁻¹(τ − b)` of a joint tree as one straight-line body.
//!
//! Featherstone's `LTDL` factorization (RBDA §6.5): `M = LᵀDL`, eliminating from the tips
//! (every joint after its descendants), so that `L` has the branch sparsity of the tree (entry
//! `L_ki` only for `i` an ancestor of `k`): no fill-in, and the structural zeros of `M` between
//! branches are never touched. Then `Lᵀy = b`, `z = D⁻¹y`, `Lq̈ = z`, each a sweep along the
//! ancestor chains. It runs on the dynamics graph over `M`'s own nodes, so the body shares all of
//! `M` and the bias `b = C q̇ + G + F` (the `ID(q, q̇, 0)` of the plan) with nothing recomputed;
//! the torque `τ` is `Sym::Input(i)`. The `n` pivots `D_k` are returned for the emitter to test
//! (`> 0`) before anything is written.
//!
//! Three candidates: `LᵀDL` with the bias by one Newton–Euler pass with gravity and `q̈ = 0`, or
//! as the sum of the `C q̇` and composite-moment `G` nodes already built, and the articulated-body
//! algorithm (`dynamics::aba`, which needs no `M`). Each is built on a scratch copy of the graph
//! and counted exactly by the emitter (after the prepare rewrite), as the Coriolis-matrix choice
//! is; the cheapest is built on the real graph.

use super::aba::{aba, aba_root};
use super::algebra::V3;
use super::bodies::{Body, Inputs};
use super::newton_euler;
use super::root::{Root, BASE_NV};
use crate::emit::OpStats;
use crate::expr::{Graph, Id, Sym};

/// The two algorithms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algorithm {
    /// `M = LᵀDL` from the tips and two sparse triangular solves.
    Ltdl,
    /// The articulated-body algorithm.
    Aba,
}

impl Algorithm {
    /// The short name (`iqv stats` rows: `forward_dynamics/ltdl`, `forward_dynamics/aba`).
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Ltdl => "ltdl",
            Algorithm::Aba => "aba",
        }
    }
}

/// The generated forward dynamics and how it was built.
#[derive(Clone, Debug)]
pub struct ForwardQuantities {
    /// `q̈`, in joint order.
    pub qdd: Vec<Id>,
    /// `(joint, D_joint)` in elimination order (tips first): each must be positive.
    pub pivots: Vec<(usize, Id)>,
    /// The chosen candidate, its algorithm and the count of every candidate built,
    /// `(name, add+mul+div)`.
    pub chosen: &'static str,
    pub algorithm: Algorithm,
    pub costs: Vec<(&'static str, usize)>,
    /// The cheapest candidate of the algorithm not chosen and its counts, if it was built.
    pub other: Option<(Algorithm, OpStats)>,
    /// `M⁻¹` (full, symmetric entries share one node) from the `LᵀDL` factors, and their pivots.
    pub inverse_mass_matrix: Vec<Vec<Id>>,
    pub inverse_pivots: Vec<(usize, Id)>,
}

/// The candidates, by name.
const NE: &str = "ltdl, b by Newton-Euler";
const CG: &str = "ltdl, b = C q̇ + G + F";
const ABA: &str = "aba";
const CANDIDATES: [(&str, Algorithm); 3] = [
    (NE, Algorithm::Ltdl),
    (CG, Algorithm::Ltdl),
    (ABA, Algorithm::Aba),
];

/// Everything the candidates are built from.
pub(super) struct Terms<'a> {
    pub bs: &'a [Body],
    pub order: &'a [usize],
    pub inp: &'a Inputs,
    pub gravity: V3,
    pub mass_matrix: &'a [Vec<Id>],
    pub coriolis_vector: &'a [Id],
    pub gravity_torque: &'a [Id],
    pub friction: &'a [Id],
}

/// Builds the candidates (those of `only`, if given) on scratch copies, keeps the cheapest (the
/// first on a tie) and builds it on `g`.
pub(super) fn forward_dynamics(
    g: &mut Graph,
    t: &Terms<'_>,
    only: Option<Algorithm>,
) -> ForwardQuantities {
    let (chosen, algorithm, costs, other) = choose(g, only, |g, form| prepared_roots(g, t, form));
    let (qdd, pivots) = build(g, t, chosen);
    let parents: Vec<Option<usize>> = t.bs.iter().map(|b| b.parent).collect();
    let (inverse_mass_matrix, inverse_pivots) =
        inverse_mass_matrix(g, &parents, t.order, t.mass_matrix);
    ForwardQuantities {
        qdd,
        pivots,
        chosen,
        algorithm,
        costs,
        other,
        inverse_mass_matrix,
        inverse_pivots,
    }
}

/// The candidates (those of `only`'s algorithm, if given) counted exactly on scratch copies of
/// `g` (`roots` builds one and returns its roots after the prepare rewrite): the cheapest (the
/// first on a tie), its algorithm, every count, and the full counts of the other algorithm's
/// cheapest candidate, for `iqv stats`.
#[allow(clippy::type_complexity)]
fn choose(
    g: &Graph,
    only: Option<Algorithm>,
    roots: impl Fn(&mut Graph, &'static str) -> Vec<Id>,
) -> (
    &'static str,
    Algorithm,
    Vec<(&'static str, usize)>,
    Option<(Algorithm, OpStats)>,
) {
    let algorithm_of = |form: &str| {
        CANDIDATES
            .iter()
            .find(|c| c.0 == form)
            .map_or(Algorithm::Ltdl, |c| c.1)
    };
    let mut costs = Vec::new();
    for (form, alg) in CANDIDATES {
        if only.is_some_and(|a| a != alg) {
            continue;
        }
        let mut scratch = g.clone();
        let r = roots(&mut scratch, form);
        costs.push((form, crate::emit::arithmetic(&scratch, &r)));
    }
    let chosen = costs.iter().min_by_key(|c| c.1).map_or(NE, |c| c.0);
    let algorithm = algorithm_of(chosen);
    let other = costs
        .iter()
        .filter(|c| algorithm_of(c.0) != algorithm)
        .min_by_key(|c| c.1)
        .map(|c| {
            let mut scratch = g.clone();
            let r = roots(&mut scratch, c.0);
            (algorithm_of(c.0), crate::emit::stats::of_body(&scratch, &r))
        });
    (chosen, algorithm, costs, other)
}

/// `M⁻¹` column by column, `M x = e_j` by [`ltdl_solve`]: the graph interns the factors once,
/// and the zeros of `e_j` fold (`Lᵀ y = e_j` touches only `j`'s ancestors).
pub(super) fn inverse_mass_matrix(
    g: &mut Graph,
    parents: &[Option<usize>],
    order: &[usize],
    m: &[Vec<Id>],
) -> (Vec<Vec<Id>>, Vec<(usize, Id)>) {
    let n = parents.len();
    let (zero, one) = (g.zero(), g.one());
    let mut inv = vec![vec![zero; n]; n];
    let mut pivots = Vec::new();
    for j in 0..n {
        let e: Vec<Id> = (0..n).map(|i| if i == j { one } else { zero }).collect();
        let (x, p) = ltdl_solve(g, parents, order, m, e);
        pivots = p;
        // The lower triangle from the columns solved so far, mirrored: one node per pair.
        for (i, xi) in x.into_iter().enumerate().skip(j) {
            inv[i][j] = xi;
            inv[j][i] = xi;
        }
    }
    (inv, pivots)
}

/// The terms of a floating base: `n_v = 6 + n` rows, the root's first.
pub(super) struct FloatingTerms<'a> {
    pub bs: &'a [Body],
    pub order: &'a [usize],
    pub inp: &'a Inputs,
    pub gravity: V3,
    /// The root with its twist rate zero (its twist kept): the `ID(q, v, 0)` bias.
    pub moving: &'a Root,
    pub mass_matrix: &'a [Vec<Id>],
    pub coriolis_vector: &'a [Id],
    pub gravity_torque: &'a [Id],
    pub friction: &'a [Id],
}

/// The tree of a floating base over `v`: the six base coordinates as a chain `0 ← 1 ← … ← 5`
/// (so `LᵀDL` treats the root's 6×6 block as dense) and every joint on the root hung on `5`.
/// Each leg then has the six base coordinates as its only ancestors outside itself: no fill-in
/// below the root, and the zeros between legs are never touched. Returns the parents and an
/// order that lists every coordinate after its parent.
pub(super) fn floating_tree(bs: &[Body], order: &[usize]) -> (Vec<Option<usize>>, Vec<usize>) {
    let base = (0..BASE_NV).map(|k| k.checked_sub(1));
    let joints = bs
        .iter()
        .map(|b| Some(b.parent.map_or(BASE_NV - 1, |p| p + BASE_NV)));
    let parents = base.chain(joints).collect();
    let order = (0..BASE_NV)
        .chain(order.iter().map(|&k| k + BASE_NV))
        .collect();
    (parents, order)
}

/// Forward dynamics of a floating base, `v̇ = M⁻¹(τ − C v − G − F)` over `n_v`: `LᵀDL` on
/// [`floating_tree`] with either bias, or the articulated-body algorithm with the root's 6×6
/// articulated inertia (`aba_root`), the cheapest by exact count (those of `only`, if given).
pub(super) fn forward_dynamics_floating(
    g: &mut Graph,
    t: &FloatingTerms<'_>,
    only: Option<Algorithm>,
) -> ForwardQuantities {
    let (parents, order) = floating_tree(t.bs, t.order);
    let (chosen, algorithm, costs, other) = choose(g, only, |g, form| {
        let (qdd, pivots) = build_floating(g, t, &parents, &order, form);
        prepare_roots(g, qdd, &pivots)
    });
    let (qdd, pivots) = build_floating(g, t, &parents, &order, chosen);
    let (inverse_mass_matrix, inverse_pivots) =
        inverse_mass_matrix(g, &parents, &order, t.mass_matrix);
    ForwardQuantities {
        qdd,
        pivots,
        chosen,
        algorithm,
        costs,
        other,
        inverse_mass_matrix,
        inverse_pivots,
    }
}

/// `τ − b − F` with `b` by `form`, then `LᵀDL` on the floating tree.
fn build_floating(
    g: &mut Graph,
    t: &FloatingTerms<'_>,
    parents: &[Option<usize>],
    order: &[usize],
    form: &str,
) -> (Vec<Id>, Vec<(usize, Id)>) {
    let nv = parents.len();
    let forcing = tau_minus(g, &[&t.friction[..nv]]);
    if form == ABA {
        let base: [Id; BASE_NV] = std::array::from_fn(|i| forcing[i]);
        return aba_root(
            g,
            t.bs,
            t.order,
            &t.inp.qd,
            &forcing[BASE_NV..],
            t.gravity,
            Some((t.moving, base)),
        );
    }
    let rigid = if form == NE {
        let zeros = vec![g.zero(); t.bs.len()];
        newton_euler::newton_euler_root(
            g,
            t.bs,
            t.order,
            &t.inp.qd,
            &zeros,
            Some(t.gravity),
            Some(t.moving),
        )
    } else {
        coriolis_plus_gravity(g, &t.coriolis_vector[..nv], &t.gravity_torque[..nv])
    };
    let b: Vec<Id> = (0..nv)
        .map(|i| g.sum_terms_whole(0.0, [(forcing[i], 1.0), (rigid[i], -1.0)]))
        .collect();
    ltdl_solve(g, parents, order, t.mass_matrix, b)
}

/// `q̈` and the pivots rewritten as `prepare` will (the roots to count).
fn prepare_roots(g: &mut Graph, qdd: Vec<Id>, pivots: &[(usize, Id)]) -> Vec<Id> {
    let mut roots = qdd;
    roots.extend(pivots.iter().map(|p| p.1));
    crate::prepare::rewrite(g, &roots).0
}

/// The candidate `form` built on `g` and rewritten as `prepare` will: `q̈`, then the pivots.
fn prepared_roots(g: &mut Graph, t: &Terms<'_>, form: &str) -> Vec<Id> {
    let (qdd, pivots) = build(g, t, form);
    prepare_roots(g, qdd, &pivots)
}

fn build(g: &mut Graph, t: &Terms<'_>, form: &str) -> (Vec<Id>, Vec<(usize, Id)>) {
    let n = t.bs.len();
    if form == ABA {
        let forcing = tau_minus(g, &[&t.friction[..n]]);
        return aba(g, t.bs, t.order, &t.inp.qd, &forcing, t.gravity);
    }
    let rigid = if form == NE {
        let zeros = vec![g.zero(); n];
        newton_euler::newton_euler(g, t.bs, t.order, &t.inp.qd, &zeros, Some(t.gravity))
    } else {
        coriolis_plus_gravity(g, &t.coriolis_vector[..n], &t.gravity_torque[..n])
    };
    let b = tau_minus(g, &[&rigid, &t.friction[..n]]);
    let parents: Vec<Option<usize>> = t.bs.iter().map(|b| b.parent).collect();
    ltdl_solve(g, &parents, t.order, t.mass_matrix, b)
}

/// `τ_i − Σ_k terms_k[i]` per coordinate (`τ` the inputs): the right-hand side the forward
/// dynamics solves for.
pub(super) fn tau_minus(g: &mut Graph, terms: &[&[Id]]) -> Vec<Id> {
    (0..terms[0].len())
        .map(|i| {
            let tau = g.sym(Sym::Input(i as u32));
            let minus = terms.iter().map(|t| (t[i], -1.0));
            g.sum_terms_whole(0.0, std::iter::once((tau, 1.0)).chain(minus))
        })
        .collect()
}

/// `C q̇ + G` per coordinate: the bias without a Newton–Euler pass.
pub(super) fn coriolis_plus_gravity(g: &mut Graph, coriolis: &[Id], gravity: &[Id]) -> Vec<Id> {
    coriolis
        .iter()
        .zip(gravity)
        .map(|(&c, &gr)| g.sum_terms_whole(0.0, [(c, 1.0), (gr, 1.0)]))
        .collect()
}

/// The proper ancestors of `k`, nearest first.
fn ancestors(parents: &[Option<usize>], k: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut i = parents[k];
    while let Some(p) = i {
        out.push(p);
        i = parents[p];
    }
    out
}

/// `M x = b` by `M = LᵀDL` from the tips. `order` lists every joint after its parent. Returns `x`
/// and the pivots `(joint, D)` in elimination order.
pub(super) fn ltdl_solve(
    g: &mut Graph,
    parents: &[Option<usize>],
    order: &[usize],
    m: &[Vec<Id>],
    mut x: Vec<Id>,
) -> (Vec<Id>, Vec<(usize, Id)>) {
    let n = parents.len();
    let anc: Vec<Vec<usize>> = (0..n).map(|k| ancestors(parents, k)).collect();
    // h[k][i] for i = k or an ancestor of k: the working copy of M, then L (below) and D.
    let mut h: Vec<Vec<Id>> = m.to_vec();
    let mut pivots = Vec::with_capacity(n);
    for &k in order.iter().rev() {
        let d = h[k][k];
        pivots.push((k, d));
        for (a, &i) in anc[k].iter().enumerate() {
            let l = g.div(h[k][i], d);
            // H_ij −= L_ki H_kj for j = i and the ancestors of i (the rest of k's chain).
            for &j in &anc[k][a..] {
                let prod = g.mul(l, h[k][j]);
                h[i][j] = g.sum_terms_whole(0.0, [(h[i][j], 1.0), (prod, -1.0)]);
            }
            h[k][i] = l;
        }
    }
    // Lᵀ y = b, tips first: y_k is final once every descendant has been subtracted.
    for &k in order.iter().rev() {
        for &i in &anc[k] {
            let prod = g.mul(h[k][i], x[k]);
            x[i] = g.sum_terms_whole(0.0, [(x[i], 1.0), (prod, -1.0)]);
        }
    }
    for (k, xk) in x.iter_mut().enumerate() {
        *xk = g.div(*xk, h[k][k]);
    }
    // L q̈ = z, base first.
    for &k in order {
        let terms: Vec<(Id, f64)> = anc[k]
            .iter()
            .map(|&i| (g.mul(h[k][i], x[i]), -1.0))
            .collect();
        if !terms.is_empty() {
            x[k] = g.sum_terms_whole(0.0, std::iter::once((x[k], 1.0)).chain(terms));
        }
    }
    (x, pivots)
}

#[cfg(test)]
mod tests {
    use super::ltdl_solve;
    use crate::expr::{Graph, Sym};
    use std::collections::HashMap;

    /// A random symmetric positive definite matrix with the sparsity of `parents` (entries only
    /// between a joint and its ancestors) solved symbolically, then evaluated.
    #[test]
    fn solves_a_tree_structured_system() {
        // Two branches 0 → 2 → 4 → 1 and 2 → 5 → 6, and a second root 3, coordinates not in
        // topological order.
        let parents = [None, Some(4), Some(0), None, Some(2), Some(2), Some(5)];
        let order = [0, 2, 4, 1, 5, 6, 3];
        let n = parents.len();
        let related = |i: usize, j: usize| {
            let up = |mut a: usize, b: usize| loop {
                if a == b {
                    return true;
                }
                match parents[a] {
                    Some(p) => a = p,
                    None => return false,
                }
            };
            up(i, j) || up(j, i)
        };
        // M = Σ over joints of a positive "composite" contribution: diagonally dominant.
        let mut vals = vec![vec![0.0; n]; n];
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) as f64 / (1u64 << 31) as f64) - 0.5
        };
        for i in 0..n {
            for j in 0..i {
                if related(i, j) {
                    let v = rnd();
                    vals[i][j] = v;
                    vals[j][i] = v;
                }
            }
            vals[i][i] = 4.0 + rnd();
        }
        let mut g = Graph::new();
        let mut slot = 0u32;
        let mut env = HashMap::new();
        let mut m = vec![vec![g.zero(); n]; n];
        for i in 0..n {
            for j in 0..=i {
                if related(i, j) {
                    let s = g.sym(Sym::Input(slot));
                    env.insert(Sym::Input(slot), vals[i][j]);
                    slot += 1;
                    m[i][j] = s;
                    m[j][i] = s;
                }
            }
        }
        let bvals: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let b: Vec<_> = bvals
            .iter()
            .map(|&v| {
                let s = g.sym(Sym::Input(slot));
                env.insert(Sym::Input(slot), v);
                slot += 1;
                s
            })
            .collect();
        let (x, pivots) = ltdl_solve(&mut g, &parents, &order, &m, b);
        assert_eq!(pivots.len(), n);
        let xv = g.eval(&x, &|s| env[&s]);
        for i in 0..n {
            let r: f64 = (0..n).map(|j| vals[i][j] * xv[j]).sum::<f64>() - bvals[i];
            assert!(r.abs() < 1e-12, "row {i}: residual {r}");
        }
        for (_, d) in pivots {
            assert!(g.eval1(d, &|s| env[&s]) > 0.0);
        }
    }
}
