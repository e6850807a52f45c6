//! Kinetic and potential energy of a joint tree from the body velocities and placements.

use super::algebra::{self, Sym3, V3};
use super::bodies::Body;
use super::root::Root;
use crate::expr::{Graph, Id};

/// `T = ½ Σ (m v·v + 2 v·(ω × h) + ωᵀ Ī ω)` with the classical velocity `v` of each body
/// origin and `ω`, both in body coordinates (`v_j = E(v_p + ω_p × r) [+ q̇ u]`): no spatial
/// inertia products, and `ωᵀĪω` from the six products `ω_a ω_b`.
pub(super) fn kinetic(g: &mut Graph, bs: &[Body], order: &[usize], qd: &[Id]) -> Id {
    kinetic_root(g, bs, order, qd, None)
}

/// [`kinetic`] with a floating `root`: its twist `(ω_b, v_b)` seeds the children's velocities
/// and it adds its own term.
pub(super) fn kinetic_root(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    qd: &[Id],
    root: Option<&Root>,
) -> Id {
    let n = bs.len();
    let z3 = algebra::zero3(g);
    let mut vel: Vec<(V3, V3)> = vec![(z3, z3); n];
    let mut terms = Vec::new();
    let seed = match root {
        Some(r) => {
            body_terms(g, &mut terms, r.mass, &r.h, &r.ibar, r.w, r.v);
            (r.w, r.v)
        }
        None => (z3, z3),
    };
    for &j in order {
        let b = &bs[j];
        let (wp, vp) = b.parent.map_or(seed, |p| vel[p]);
        let wr = algebra::cross(g, wp, b.r);
        let lin = algebra::add(g, vp, wr);
        let mut v = b.down(g, lin);
        let mut w = b.down(g, wp);
        let qu = algebra::scale(g, b.u, qd[j]);
        if b.revolute {
            w = algebra::add(g, w, qu);
        } else {
            v = algebra::add(g, v, qu);
        }
        vel[j] = (w, v);
        body_terms(g, &mut terms, b.mass, &b.h, &b.ibar, w, v);
    }
    g.sum_terms(0.0, terms)
}

/// One body's `½ m v·v + v·(ω × h) + ½ ωᵀĪω` as terms.
fn body_terms(
    g: &mut Graph,
    terms: &mut Vec<(Id, f64)>,
    mass: Id,
    h: &V3,
    ibar: &Sym3,
    w: V3,
    v: V3,
) {
    let vv = algebra::dot(g, &v, &v);
    terms.push((g.mul(mass, vv), 0.5));
    let wh = algebra::cross(g, w, *h);
    terms.push((algebra::dot(g, &v, &wh), 1.0));
    // ½ωᵀĪω = ½Σ Ī_aa ω_a² + Σ_{a<b} Ī_ab ω_a ω_b
    for (k, (a, c)) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
        .into_iter()
        .enumerate()
    {
        let ww = g.mul(w[a], w[c]);
        terms.push((g.mul(ibar[k], ww), if a == c { 0.5 } else { 1.0 }));
    }
}

/// `V = −Σ (mᵢ gᵀ oᵢ + g_iᵀ hᵢ)`, with `gᵀoᵢ` accumulated along the tree in local coordinates.
pub(super) fn potential(g: &mut Graph, bs: &[Body], order: &[usize], gravity: V3) -> Id {
    potential_root(g, bs, order, gravity, None)
}

/// [`potential`] with a floating `root`: the root's `gᵀp_b` and `R_bᵀ g` seed the children's,
/// and it adds its own term.
pub(super) fn potential_root(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    gravity: V3,
    root: Option<&Root>,
) -> Id {
    let n = bs.len();
    let mut g_local: Vec<V3> = vec![gravity; n];
    let mut height: Vec<Id> = vec![g.zero(); n];
    let mut pe_terms = Vec::new();
    let seed = match root {
        Some(r) => {
            let gb = r.to_base(g, gravity);
            let hb = algebra::dot(g, &gravity, &r.pos);
            pe_terms.push((g.mul(r.mass, hb), -1.0));
            pe_terms.push((algebra::dot(g, &gb, &r.h), -1.0));
            Some((gb, hb))
        }
        None => None,
    };
    for &i in order {
        let b = &bs[i];
        let (gp, hp) = match (b.parent, seed) {
            (Some(p), _) => (g_local[p], height[p]),
            (None, Some(s)) => s,
            (None, None) => (gravity, g.zero()),
        };
        let gr = algebra::dot(g, &gp, &b.r);
        height[i] = g.add(hp, gr);
        g_local[i] = b.down(g, gp);
        pe_terms.push((g.mul(b.mass, height[i]), -1.0));
        pe_terms.push((algebra::dot(g, &g_local[i], &b.h), -1.0));
    }
    g.sum_terms(0.0, pe_terms)
}
