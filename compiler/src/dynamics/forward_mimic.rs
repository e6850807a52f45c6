//! Forward dynamics of a model with mimic joints, `v̇ = M_r⁻¹(τ_r − C_r v − G_r − F_r)` over the
//! reduced coordinates (fixed or floating base).
//!
//! `M_r = AᵀMA` couples a master's subtree with its follower's, so the joint tree's branch
//! sparsity does not hold for it. `LᵀDL` (`forward::ltdl_solve`) runs instead on the
//! elimination tree of `M_r`'s structural pattern (the entries that are not the constant zero)
//! in the tree's topological order of the coordinates (a floating base's six first): by
//! construction every fill-in entry of `L` lies between a coordinate and one of its ancestors
//! in that tree, and the zeros it leaves are never touched. Two bias candidates, counted
//! exactly as for a joint tree: the reduced Newton–Euler pass with gravity and `q̈ = 0`, or the
//! sum of the `C_r v`, `G_r` and `F_r` nodes already built. The articulated-body algorithm does
//! not apply (it eliminates joint by joint, a follower has no coordinate of its own).

use super::forward::{
    coriolis_plus_gravity, inverse_mass_matrix, ltdl_solve, tau_minus, Algorithm, ForwardQuantities,
};
use super::root::BASE_NV;
use crate::expr::{Graph, Id};
use crate::model::Model;
use std::collections::BTreeSet;

/// The candidates, by name.
const NE: &str = "ltdl on M_r's elimination tree, b by reduced Newton-Euler";
const CG: &str = "ltdl on M_r's elimination tree, b = C q̇ + G + F";

/// The reduced terms (over the coordinates, a floating base's six first).
pub(super) struct MimicTerms<'a> {
    pub mass_matrix: &'a [Vec<Id>],
    pub coriolis_vector: &'a [Id],
    pub gravity_torque: &'a [Id],
    pub friction: &'a [Id],
    /// Builds the reduced `ID(q, v, 0)` with gravity, without friction (`Aᵀ` of the joint-level
    /// Newton–Euler pass), on the graph it is given.
    pub newton_euler: &'a dyn Fn(&mut Graph) -> Vec<Id>,
}

/// The coordinates in the tree's topological order: a coordinate at its own joint's place in
/// `model.order`, after a floating base's six.
pub(super) fn coordinate_order(model: &Model) -> Vec<usize> {
    let base = if model.floating.is_some() { BASE_NV } else { 0 };
    let coords = model.coordinate_joints();
    let joints = model
        .order
        .iter()
        .filter_map(|j| coords.iter().position(|c| c == j))
        .map(|c| c + base);
    (0..base).chain(joints).collect()
}

/// The elimination tree of the structural pattern of the symmetric `m` when eliminating in the
/// reverse of `order` (as `ltdl_solve` does): the parent of `k` is the coordinate eliminated
/// soonest after it among those `L`'s row `k` reaches, its own entries and those its children
/// pass up (the fill). Every parent comes before its child in `order`.
pub(super) fn elimination_tree(g: &Graph, m: &[Vec<Id>], order: &[usize]) -> Vec<Option<usize>> {
    let n = order.len();
    let mut pos = vec![0; n];
    for (p, &k) in order.iter().enumerate() {
        pos[k] = p;
    }
    // reach[k]: the coordinates before `k` in `order` that row `k` of `L` touches.
    let mut reach: Vec<BTreeSet<usize>> = (0..n)
        .map(|k| {
            (0..n)
                .filter(|&i| pos[i] < pos[k] && !g.is_zero(m[k][i]))
                .collect()
        })
        .collect();
    let mut parents = vec![None; n];
    for &k in order.iter().rev() {
        let parent = reach[k].iter().copied().max_by_key(|&i| pos[i]);
        if let Some(p) = parent {
            let up: Vec<usize> = reach[k].iter().copied().filter(|&i| i != p).collect();
            reach[p].extend(up);
        }
        parents[k] = parent;
    }
    parents
}

/// Both candidates counted on scratch copies, the cheaper (NE on a tie) built on `g`, and
/// `M_r⁻¹` from the same factors.
pub(super) fn forward_dynamics_mimic(
    g: &mut Graph,
    t: &MimicTerms<'_>,
    order: &[usize],
) -> ForwardQuantities {
    let parents = elimination_tree(g, t.mass_matrix, order);
    let mut costs = Vec::new();
    for form in [NE, CG] {
        let mut scratch = g.clone();
        let (qdd, pivots) = build(&mut scratch, t, &parents, order, form);
        let mut roots = qdd;
        roots.extend(pivots.iter().map(|p| p.1));
        let roots = crate::prepare::rewrite(&mut scratch, &roots).0;
        costs.push((form, crate::emit::arithmetic(&scratch, &roots)));
    }
    let chosen = costs.iter().min_by_key(|c| c.1).map_or(NE, |c| c.0);
    let (qdd, pivots) = build(g, t, &parents, order, chosen);
    let (inverse_mass_matrix, inverse_pivots) =
        inverse_mass_matrix(g, &parents, order, t.mass_matrix);
    ForwardQuantities {
        qdd,
        pivots,
        chosen,
        algorithm: Algorithm::Ltdl,
        costs,
        other: None,
        inverse_mass_matrix,
        inverse_pivots,
    }
}

/// `τ − b − F` with `b` by `form`, then `LᵀDL` on `parents`.
fn build(
    g: &mut Graph,
    t: &MimicTerms<'_>,
    parents: &[Option<usize>],
    order: &[usize],
    form: &str,
) -> (Vec<Id>, Vec<(usize, Id)>) {
    let n = parents.len();
    let rigid = if form == NE {
        (t.newton_euler)(g)
    } else {
        coriolis_plus_gravity(g, &t.coriolis_vector[..n], &t.gravity_torque[..n])
    };
    let b = tau_minus(g, &[&rigid, &t.friction[..n]]);
    ltdl_solve(g, parents, order, t.mass_matrix, b)
}
