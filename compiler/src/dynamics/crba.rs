//! Composite-rigid-body algorithm for `M(q)`.

use super::algebra::{self, Sym3, M3, V3};
use super::bodies::Body;
use super::root::{Root, BASE_NV};
use super::spatial::{inertia_mul, s_dot, s_times, xform_force_up};
use crate::expr::{Graph, Id};

/// Composite inertia `Xᵀ I X` moved from a body to its parent's frame.
pub(super) fn inertia_up(g: &mut Graph, b: &Body, m: Id, h: V3, ibar: &Sym3) -> (V3, Sym3) {
    let y = b.up(g, h);
    let rot = b.sym_up(g, ibar);
    shift(g, b.r, m, y, rot)
}

/// `Xᵀ I X` for the transform of rotation `e` (parent → child) and child origin `r` (parent
/// coordinates): the first moment and rotational inertia about the parent's origin.
pub(super) fn inertia_through(
    g: &mut Graph,
    e: &M3,
    r: V3,
    m: Id,
    h: V3,
    ibar: &Sym3,
) -> (V3, Sym3) {
    let y = algebra::mul_tv(g, e, h);
    let et = algebra::transpose(e);
    let rot = algebra::rotate_sym(g, &et, ibar);
    shift(g, r, m, y, rot)
}

/// The first moment and rotational inertia about the parent's origin of a body of mass `m`
/// whose first moment `y` and inertia `rot` (about its own origin `r`) are in parent axes.
fn shift(g: &mut Graph, r: V3, m: Id, y: V3, rot: Sym3) -> (V3, Sym3) {
    let mr = algebra::scale(g, r, m);
    let h_up = algebra::add(g, mr, y);
    let rr = algebra::dot(g, &r, &r);
    let ry = algebra::dot(g, &r, &y);
    let mut out = rot;
    for (k, (i, j)) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
        .into_iter()
        .enumerate()
    {
        // m(|r|² δ − r rᵀ) + 2(r·y) δ − r yᵀ − y rᵀ
        let rirj = g.mul(r[i], r[j]);
        let riyj = g.mul(r[i], y[j]);
        let yirj = g.mul(y[i], r[j]);
        let mut terms = vec![(rot[k], 1.0), (riyj, -1.0), (yirj, -1.0)];
        let mrr = if i == j { g.sub(rr, rirj) } else { g.neg(rirj) };
        terms.push((g.mul(m, mrr), 1.0));
        if i == j {
            terms.push((ry, 2.0));
        }
        out[k] = g.sum_terms(0.0, terms);
    }
    (h_up, out)
}

/// Composite-rigid-body algorithm: the lower triangle of `M`, mirrored.
pub(super) fn crba(g: &mut Graph, bs: &[Body], order: &[usize]) -> Vec<Vec<Id>> {
    crba_root(g, bs, order, None)
}

/// Each body's composite inertia (itself and everything it carries: mass, first moment and
/// rotational inertia in its joint's motion frame, `inertia_up` from the tips) and the root's
/// with everything hung on it. Shared by the CRBA and the recursive `C`, so their nodes are one.
#[allow(clippy::type_complexity)]
pub(super) fn composites(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    root: Option<&Root>,
) -> (Vec<Id>, Vec<V3>, Vec<Sym3>, Option<(Id, V3, Sym3)>) {
    let mut mc: Vec<Id> = bs.iter().map(|b| b.mass).collect();
    let mut hc: Vec<V3> = bs.iter().map(|b| b.h).collect();
    let mut ic: Vec<Sym3> = bs.iter().map(|b| b.ibar).collect();
    let mut rc = root.map(|r| (r.mass, r.h, r.ibar));
    for &i in order.iter().rev() {
        if bs[i].parent.is_none() && rc.is_none() {
            continue;
        }
        let (h_up, i_up) = inertia_up(g, &bs[i], mc[i], hc[i], &ic[i]);
        let mi = mc[i];
        let (m, h, ib) = match (bs[i].parent, rc.as_mut()) {
            (Some(p), _) => (&mut mc[p], &mut hc[p], &mut ic[p]),
            (None, Some((m, h, ib))) => (m, h, ib),
            (None, None) => continue,
        };
        *m = g.add(*m, mi);
        *h = algebra::add(g, *h, h_up);
        for k in 0..6 {
            ib[k] = g.add(ib[k], i_up[k]);
        }
    }
    (mc, hc, ic, rc)
}

/// [`crba`] on a floating `root`: the composites continue into the root, whose block is the
/// whole robot's spatial inertia `[[m 1, −ĥ], [ĥ, Ī]]` (rows and columns `[v_b; ω_b]`), and a
/// joint's base column is its `F = I^c S` carried into the root frame, reordered from
/// `[angular; linear]` to `[linear; angular]`. Without a root this is [`crba`] exactly.
pub(super) fn crba_root(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    root: Option<&Root>,
) -> Vec<Vec<Id>> {
    let n = bs.len();
    let (mc, hc, ic, rc) = composites(g, bs, order, root);
    let off = if root.is_some() { BASE_NV } else { 0 };
    let z = g.zero();
    let mut m = vec![vec![z; n + off]; n + off];
    let one = g.one();
    for i in 0..n {
        let b = &bs[i];
        let s = s_times(g, b, one);
        let mut f = inertia_mul(g, mc[i], hc[i], &ic[i], s);
        m[off + i][off + i] = s_dot(g, b, f);
        let mut j = i;
        while let Some(p) = bs[j].parent {
            f = xform_force_up(g, &bs[j], f);
            j = p;
            let mij = s_dot(g, &bs[j], f);
            m[off + i][off + j] = mij;
            m[off + j][off + i] = mij;
        }
        if off > 0 {
            f = xform_force_up(g, &bs[j], f);
            for (k, x) in f.1.into_iter().chain(f.0).enumerate() {
                m[off + i][k] = x;
                m[k][off + i] = x;
            }
        }
    }
    if let Some((mass, h, ibar)) = rc {
        // [[m 1, −ĥ], [ĥ, Ī]]
        let hat = |g: &mut Graph, a: usize, b: usize| -> Id {
            // (ĥ)_ab = −ε_abk h_k
            if a == b {
                return g.zero();
            }
            let k = 3 - a - b;
            if (a + 1) % 3 == b {
                g.neg(h[k])
            } else {
                h[k]
            }
        };
        for a in 0..3 {
            for b in 0..3 {
                m[a][b] = if a == b { mass } else { z };
                let hab = hat(g, a, b);
                m[3 + a][b] = hab;
                m[b][3 + a] = hab;
                m[3 + a][3 + b] = ibar[sym_index(a, b)];
            }
        }
    }
    m
}

/// Index of `(i, j)` in a [`Sym3`].
pub(super) fn sym_index(i: usize, j: usize) -> usize {
    match (i.min(j), i.max(j)) {
        (a, b) if a == b => a,
        (0, 1) => 3,
        (0, 2) => 4,
        _ => 5,
    }
}
