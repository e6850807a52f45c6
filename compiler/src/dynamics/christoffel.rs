//! `Ṁ` and the Coriolis matrix in skew form from the memoised `∂M/∂q_k`.
//!
//! The Christoffel matrix `C_ij = Σ_k ½(∂_k M_ij + ∂_j M_ik − ∂_i M_jk) q̇_k` is computed as
//! `C = ½(Ṁ + S)` with `S_ij = Σ_k (∂_j M_ik − ∂_i M_jk) q̇_k`: `Ṁ` is symmetric and `S`
//! antisymmetric, so only the upper triangle of either is formed, and `C_ji = ½(Ṁ_ij − S_ij)`
//! reuses both sums: with the `Ṁ` it is built on, `Ṁ − 2C = −S` is skew term by term. The
//! emitted `Ṁ` is either those partial sums or one forward-mode rate pass (`rates`; equal in
//! exact arithmetic). For a joint tree the recursive `C` (`coriolis`) and `Ṁ = C + Cᵀ` from it
//! are candidates too. Every candidate is built and the one the emitter writes with the fewest
//! operations is kept (counted exactly: the prepare rewrite, then the emitter's passes; the
//! node-count proxy used before misjudged four_bar_joints and would have taken xArm7's
//! `C + Cᵀ` at 7175 against 5017). Where `Ṁ` and `C` come from different forms (Panda, xArm7),
//! `Ṁ − 2C` is skew in exact arithmetic but no longer term by term (to rounding).

use super::bodies::{Body, Inputs};
use super::coriolis;
use super::mimic::Reduction;
use super::partials::q_sym;
use super::rates::Rates;
use super::root::{Root, BASE_NQ};
use crate::expr::{Differentiator, Graph, Id};

/// `a + k·b` as one addition of two already-built values (not re-adding their terms).
fn add_whole(g: &mut Graph, a: Id, b: Id, k: f64) -> Id {
    g.sum_terms_whole(0.0, [(a, 1.0), (b, k)])
}

/// Operations of `roots` as the emitter would write them (parameter-only work moved to
/// parameter time first, as the pipeline does), to choose between equal forms.
fn cost(g: &Graph, roots: &[Id]) -> usize {
    // On a scratch copy: the trial's prepare rewrite interns nodes, and the real graph must not
    // depend on which candidates were tried (a selection without `C` emits the same bodies).
    let mut scratch = g.clone();
    let (roots, _) = crate::prepare::rewrite(&mut scratch, roots);
    crate::emit::arithmetic(&scratch, &roots)
}

/// `Ṁ` and the Christoffel `C(q, q̇)` from `M`, each in whichever of two forms costs less for
/// this mechanism (the skew form and the rate pass pay from about four coordinates on).
pub(super) fn christoffel(
    g: &mut Graph,
    mass_matrix: &[Vec<Id>],
    inp: &Inputs,
    dm: &mut Differentiator,
) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    build(g, mass_matrix, None, inp, dm)
}

/// A joint tree for the recursive `C`: its bodies, their order, the joint velocities and, with
/// mimic joints, the reduction to the coordinates (`AᵀCA`).
pub(super) struct Tree<'a> {
    pub(super) bs: &'a [Body],
    pub(super) order: &'a [usize],
    pub(super) joint_qd: &'a [Id],
    pub(super) reduction: Option<&'a Reduction>,
}

/// [`christoffel`] for a joint tree, where the recursive `C` ([`super::coriolis`]) and
/// `Ṁ = C + Cᵀ` from it are candidates too. `mass_matrix` and `inp` are in the coordinates
/// (with mimic joints, `M_r`: its partials give the reduced forms directly).
pub(super) fn christoffel_tree(
    g: &mut Graph,
    mass_matrix: &[Vec<Id>],
    tree: &Tree<'_>,
    inp: &Inputs,
    dm: &mut Differentiator,
) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    build(g, mass_matrix, Some(tree), inp, dm)
}

fn build(
    g: &mut Graph,
    mass_matrix: &[Vec<Id>],
    tree: Option<&Tree<'_>>,
    inp: &Inputs,
    dm: &mut Differentiator,
) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    let n = mass_matrix.len();
    // ∂M/∂q_k, shared between Ṁ, S and the Christoffel symbols.
    let mut dmdq = vec![vec![vec![g.zero(); n]; n]; n]; // [k][i][j]
    for (k, dk) in dmdq.iter_mut().enumerate() {
        for i in 0..n {
            for j in 0..=i {
                let d = dm.diff(g, mass_matrix[i][j], q_sym(k));
                dk[i][j] = d;
                dk[j][i] = d;
            }
        }
    }
    let sums = partial_sums(g, &dmdq, &inp.qd);
    let mut rates = Rates::new(&inp.qd);
    let rated: Vec<Vec<Id>> = mass_matrix
        .iter()
        .map(|row| row.iter().map(|&m| rates.rate(g, dm, m)).collect())
        .collect();
    let mut mass_matrix_dot = cheaper(g, sums, rated);
    let skew = skew_form(g, &dmdq, &inp.qd);
    let classic = christoffel_sums(g, &dmdq, &inp.qd);
    let mut c = cheaper(g, skew, classic);
    if let Some(t) = tree {
        let rec = coriolis::coriolis(g, t.bs, t.order, t.joint_qd);
        let rec = match t.reduction {
            Some(r) => r.matrix(g, &rec, false),
            None => rec,
        };
        let sym: Vec<Vec<Id>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| add_whole(g, rec[i][j], rec[j][i], 1.0))
                    .collect()
            })
            .collect();
        mass_matrix_dot = cheaper(g, mass_matrix_dot, sym);
        c = cheaper(g, c, rec);
    }
    (mass_matrix_dot, c)
}

/// `Ṁ` and `C` of a floating tree: `C` by the recursion only (the Christoffel sums and the skew
/// form assume `v = q̇`, which the base twist is not: they would miss the Boltzmann–Hamel
/// terms), `Ṁ` by one rate pass over the joint coordinates (`M` does not depend on the base
/// pose; `coord_qd` their rates, the mimic joints' not among them) or as `C + Cᵀ`, whichever
/// costs less. With mimic joints `C` is the recursion's reduced `LᵀCL`.
pub(super) fn christoffel_floating(
    g: &mut Graph,
    mass_matrix: &[Vec<Id>],
    tree: &Tree<'_>,
    coord_qd: &[Id],
    root: &Root,
    dm: &mut Differentiator,
) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    let n = mass_matrix.len();
    let mut v = vec![g.zero(); BASE_NQ];
    v.extend_from_slice(coord_qd);
    let mut rates = Rates::new(&v);
    let rated: Vec<Vec<Id>> = mass_matrix
        .iter()
        .map(|row| row.iter().map(|&m| rates.rate(g, dm, m)).collect())
        .collect();
    let rec = coriolis::coriolis_root(g, tree.bs, tree.order, tree.joint_qd, Some(root));
    let rec = match tree.reduction {
        Some(r) => r.matrix(g, &rec, false),
        None => rec,
    };
    let sym: Vec<Vec<Id>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| add_whole(g, rec[i][j], rec[j][i], 1.0))
                .collect()
        })
        .collect();
    (cheaper(g, rated, sym), rec)
}

/// The cheaper of two matrices (the first on a tie).
fn cheaper(g: &mut Graph, a: Vec<Vec<Id>>, b: Vec<Vec<Id>>) -> Vec<Vec<Id>> {
    let flat = |m: &[Vec<Id>]| m.iter().flatten().copied().collect::<Vec<Id>>();
    if cost(g, &flat(&b)) < cost(g, &flat(&a)) {
        b
    } else {
        a
    }
}

/// `Ṁ_ij = Σ_k ∂_k M_ij q̇_k`.
pub(super) fn partial_sums(g: &mut Graph, dmdq: &[Vec<Vec<Id>>], qd: &[Id]) -> Vec<Vec<Id>> {
    let n = qd.len();
    let mut out = vec![vec![g.zero(); n]; n];
    for i in 0..n {
        for j in i..n {
            let terms: Vec<(Id, f64)> =
                (0..n).map(|k| (g.mul(dmdq[k][i][j], qd[k]), 1.0)).collect();
            out[i][j] = g.sum_terms(0.0, terms);
            out[j][i] = out[i][j];
        }
    }
    out
}

/// `C = ½(Ṁ + S)` over the upper triangle, `C_ji = ½(Ṁ_ij − S_ij)`: one `½` per entry (a
/// constant factor inside the sums would be a multiplication per term).
pub(super) fn skew_form(g: &mut Graph, dmdq: &[Vec<Vec<Id>>], qd: &[Id]) -> Vec<Vec<Id>> {
    let n = qd.len();
    let md = partial_sums(g, dmdq, qd);
    let mut c = vec![vec![g.zero(); n]; n];
    for i in 0..n {
        c[i][i] = g.scale(md[i][i], 0.5);
        for j in i + 1..n {
            // S_ij = Σ_k (∂_j M_ik − ∂_i M_jk)·q̇_k
            let terms: Vec<(Id, f64)> = (0..n)
                .map(|k| {
                    let d = g.sub(dmdq[j][i][k], dmdq[i][j][k]);
                    (g.mul(d, qd[k]), 1.0)
                })
                .collect();
            let s = g.sum_terms(0.0, terms);
            let upper = add_whole(g, md[i][j], s, 1.0);
            let lower = add_whole(g, md[i][j], s, -1.0);
            c[i][j] = g.scale(upper, 0.5);
            c[j][i] = g.scale(lower, 0.5);
        }
    }
    c
}

/// `C_ij = Σ_k ½(∂_k M_ij + ∂_j M_ik − ∂_i M_jk) q̇_k`, every entry on its own.
pub(super) fn christoffel_sums(g: &mut Graph, dmdq: &[Vec<Vec<Id>>], qd: &[Id]) -> Vec<Vec<Id>> {
    let n = qd.len();
    let mut c = vec![vec![g.zero(); n]; n];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let mut terms = Vec::new();
            for k in 0..n {
                let gamma = g.sum_terms(
                    0.0,
                    [
                        (dmdq[k][i][j], 0.5),
                        (dmdq[j][i][k], 0.5),
                        (dmdq[i][j][k], -0.5),
                    ],
                );
                terms.push((g.mul(gamma, qd[k]), 1.0));
            }
            *x = g.sum_terms(0.0, terms);
        }
    }
    c
}
