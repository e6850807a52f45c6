//! The Christoffel `C(q, q̇)` of a joint tree by a recursion over the tree (Echeandia & Wensing
//! 2021, the algorithm behind Pinocchio's `computeCoriolisMatrix`), in the bodies' motion frames
//! instead of the world frame.
//!
//! With `S_j` the joint's motion subspace, `Ṡ_j = v_j × S_j` its (world) rate, `I^c_d` the
//! composite inertia of the subtree of `d` and `B^c_d` the sum over it of the bodies'
//! `B(I, v) = ½(v×* I − I v× + (I v)×̄)`, for every ancestor `a ⪯ d`
//! `C_ad = S_aᵀ (I^c_d Ṡ_d + B^c_d S_d)` and `C_da = (I^c_d S_d)ᵀ Ṡ_a + S_aᵀ (B^c_dᵀ S_d)`;
//! Γ is symmetric in its last two indices and `C + Cᵀ = Ṁ`, so this is exactly the Christoffel
//! matrix. `B^c` is never formed: `B^c_d S_d = ½(İ^c_d S_d + S_d ×* h_d)` with `h_d` the
//! subtree's momentum and `İ^c_d S_d = v_d ×* F_d − I^c_d Ṡ_d + Ĩ_d S_d`, where `F_d = I^c_d S_d`
//! and `Ĩ_d` is the rate of the composite inertia's local coordinates (it moves with the
//! descendants' joints only), by its own upward recursion: inertia-shaped and massless, so it
//! moves like an inertia (`crba::inertia_through`). A forward-mode rate pass over the composite
//! inertias gave the same values at more operations (PUMA baked C 906 against 865). So per body three force
//! vectors, `F`, `2(I^c Ṡ + B^c S)` and `2 B^cᵀ S`, travel up to each ancestor by the force transform, and
//! each pair costs one component (a coordinate axis) or one dot product plus `Ṡ_aᵀ F`.
//! `h_d = I^c_d v_d + Σ_{c ≻ d} q̇_c F_c` (the second sum by the same upward sweep).

use super::algebra::{self, V3};
use super::algebra::{Sym3, M3};
use super::bodies::Body;
use super::crba::{composites, inertia_through};
use super::root::{spatial_slot, Root, BASE_NV};
use super::spatial::{inertia_mul, s_dot, s_times, xform_force_up, Spatial};
use crate::expr::{Graph, Id};

/// Motion cross product `a × b` = `[ω_a × ω_b; ω_a × v_b + v_a × ω_b]`.
pub(super) fn motion_cross(g: &mut Graph, a: Spatial, b: Spatial) -> Spatial {
    let ang = algebra::cross(g, a.0, b.0);
    let l1 = algebra::cross(g, a.0, b.1);
    let l2 = algebra::cross(g, a.1, b.0);
    (ang, algebra::add(g, l1, l2))
}

/// Force cross product `v ×* f` = `[ω × n + v × f; ω × f]`.
pub(super) fn force_cross(g: &mut Graph, v: Spatial, f: Spatial) -> Spatial {
    let a1 = algebra::cross(g, v.0, f.0);
    let a2 = algebra::cross(g, v.1, f.1);
    (algebra::add(g, a1, a2), algebra::cross(g, v.0, f.1))
}

fn dot6(g: &mut Graph, a: Spatial, b: Spatial) -> Id {
    let terms: Vec<(Id, f64)> =
        a.0.iter()
            .chain(&a.1)
            .zip(b.0.iter().chain(&b.1))
            .map(|(&x, &y)| (g.mul(x, y), 1.0))
            .collect();
    g.sum_terms(0.0, terms)
}

pub(super) fn add6(g: &mut Graph, a: Spatial, b: Spatial) -> Spatial {
    (algebra::add(g, a.0, b.0), algebra::add(g, a.1, b.1))
}

/// `a + k·b` entry by entry, each an addition of the two values as built (not re-adding the
/// terms of either).
fn add6_whole(g: &mut Graph, a: Spatial, b: Spatial, k: f64) -> Spatial {
    let mut one = |x: V3, y: V3| -> V3 {
        [0, 1, 2].map(|i| g.sum_terms_whole(0.0, [(x[i], 1.0), (y[i], k)]))
    };
    (one(a.0, b.0), one(a.1, b.1))
}

/// `[xx, yy, zz, xy, xz, yz]` as (row, column).
const SYM: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// `u×` as a matrix.
fn skew(g: &mut Graph, u: V3) -> M3 {
    let z = g.zero();
    let n = |g: &mut Graph, x: Id| g.neg(x);
    let (m0, m1, m2) = (n(g, u[0]), n(g, u[1]), n(g, u[2]));
    [[z, m2, u[1]], [u[2], z, m0], [m1, u[0], z]]
}

/// The Christoffel `C(q, q̇)` of the tree `bs` (bodies in joint order, `order` parents first).
pub(super) fn coriolis(g: &mut Graph, bs: &[Body], order: &[usize], qd: &[Id]) -> Vec<Vec<Id>> {
    coriolis_root(g, bs, order, qd, None)
}

/// Component `i` (`[linear; angular]`) of a spatial `[angular; linear]` vector.
fn slot(f: Spatial, i: usize) -> Id {
    match spatial_slot(i) {
        (true, a) => f.0[a],
        (false, a) => f.1[a],
    }
}

/// [`coriolis`] with a floating `root`: one body with the six unit columns `S = I₆` in its
/// frame, twist `v_r = (ω_b, v_b)` and `Ṡ = v_r × S` (Pinocchio's `ov[i] × J` of the free
/// flyer), the first six rows and columns. Without a root this is the fixed-base recursion exactly.
pub(super) fn coriolis_root(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    qd: &[Id],
    root: Option<&Root>,
) -> Vec<Vec<Id>> {
    let n = bs.len();
    let z3 = algebra::zero3(g);
    let one = g.one();
    let v_root: Option<Spatial> = root.map(|r| (r.w, r.v));
    // Forward: body velocities v_j and Ṡ_j = (X_j v_parent) × S_j.
    let mut v: Vec<Spatial> = vec![(z3, z3); n];
    let mut sdot: Vec<Spatial> = vec![(z3, z3); n];
    let s: Vec<Spatial> = bs.iter().map(|b| s_times(g, b, one)).collect();
    for &j in order {
        let b = &bs[j];
        let vp = match (b.parent, v_root) {
            (Some(p), _) => v[p],
            (None, Some(vr)) => vr,
            (None, None) => {
                v[j] = s_times(g, b, qd[j]);
                continue;
            }
        };
        let w = algebra::mul_v(g, &b.e, vp.0);
        let rw = algebra::cross(g, b.r, vp.0);
        let d = algebra::sub(g, vp.1, rw);
        let pre = (w, algebra::mul_v(g, &b.e, d));
        sdot[j] = motion_cross(g, pre, s[j]);
        let sj = s_times(g, b, qd[j]);
        v[j] = add6(g, pre, sj);
    }
    // Composite inertias (the CRBA's, so the nodes are shared with M).
    let (mc, hc, ic, rc) = composites(g, bs, order, root);
    let f: Vec<Spatial> = (0..n)
        .map(|j| inertia_mul(g, mc[j], hc[j], &ic[j], s[j]))
        .collect();
    // Σ_{c ≻ d} q̇_c F_c in frame d: the subtree's momentum relative to v_d.
    let mut rel: Vec<Spatial> = vec![(z3, z3); n];
    let mut rel_root: Spatial = (z3, z3);
    for &j in order.iter().rev() {
        if bs[j].parent.is_none() && root.is_none() {
            continue;
        }
        let fq = (
            algebra::scale(g, f[j].0, qd[j]),
            algebra::scale(g, f[j].1, qd[j]),
        );
        let here = add6(g, rel[j], fq);
        let up = xform_force_up(g, &bs[j], here);
        let target = match bs[j].parent {
            Some(p) => &mut rel[p],
            None => &mut rel_root,
        };
        *target = add6(g, *target, up);
    }
    // The rate of the composite inertias' local coordinates, `Ĩ_d = Σ_c X_cᵀ (Ĩ_c + q̇_c D_c) X_c`
    // with `D_c = S_c ×* I^c_c − I^c_c S_c ×` (inertia-shaped, no mass): a rotation about `u`
    // gives `(u × h, u× Ī − Ī u×)`, a translation along `u` gives `(m u, 2(h·u) 1 − u hᵀ − h uᵀ)`.
    let zero = g.zero();
    let mut rh: Vec<V3> = vec![z3; n];
    let mut ri: Vec<Sym3> = vec![[zero; 6]; n];
    let (mut rh_root, mut ri_root): (V3, Sym3) = (z3, [zero; 6]);
    for &j in order.iter().rev() {
        let b = &bs[j];
        if b.parent.is_none() && root.is_none() {
            continue;
        }
        let (dh, di) = if b.revolute {
            let uh = algebra::cross(g, b.u, hc[j]);
            let k = skew(g, b.u);
            let a = algebra::mul_m(g, &k, &algebra::sym_to_m3(&ic[j]));
            let di = SYM.map(|(r, c)| g.add(a[r][c], a[c][r]));
            (uh, di)
        } else {
            let mu = algebra::scale(g, b.u, mc[j]);
            let hu = algebra::dot(g, &hc[j], &b.u);
            let di = SYM.map(|(r, c)| {
                let uh = g.mul(b.u[r], hc[j][c]);
                let hu2 = g.mul(hc[j][r], b.u[c]);
                let d = if r == c { hu } else { zero };
                g.sum_terms(0.0, [(d, 2.0), (uh, -1.0), (hu2, -1.0)])
            });
            (mu, di)
        };
        let dh = algebra::scale(g, dh, qd[j]);
        let hsum = algebra::add(g, rh[j], dh);
        let isum: Sym3 = [0, 1, 2, 3, 4, 5].map(|k| {
            let x = g.mul(di[k], qd[j]);
            g.add(ri[j][k], x)
        });
        let (h_up, i_up) = inertia_through(g, &b.e, b.r, zero, hsum, &isum);
        let (th, ti) = match b.parent {
            Some(p) => (&mut rh[p], &mut ri[p]),
            None => (&mut rh_root, &mut ri_root),
        };
        *th = algebra::add(g, *th, h_up);
        for k in 0..6 {
            ti[k] = g.add(ti[k], i_up[k]);
        }
    }
    let mut y = Vec::with_capacity(n);
    let mut zz = Vec::with_capacity(n);
    for j in 0..n {
        let q = force_cross(g, v[j], f[j]);
        let loc = inertia_mul(g, zero, rh[j], &ri[j], s[j]);
        let fdot = add6(g, q, loc);
        let p = inertia_mul(g, mc[j], hc[j], &ic[j], sdot[j]);
        let iv = inertia_mul(g, mc[j], hc[j], &ic[j], v[j]);
        let h = add6(g, iv, rel[j]);
        let t = force_cross(g, s[j], h);
        let pt = add6(g, p, t);
        y.push(add6_whole(g, fdot, pt, 1.0));
        zz.push(add6_whole(g, fdot, pt, -1.0));
    }
    // The root's `Ṡ = v_root × S` (its columns move with it: `S × S ≠ 0` for six columns, so
    // unlike a one-column joint's this is not `X v_parent × S = 0`).
    let sdot_root: Option<Vec<Spatial>> = v_root.map(|vr| {
        (0..BASE_NV)
            .map(|k| {
                let e = unit(g, k);
                motion_cross(g, vr, e)
            })
            .collect()
    });
    let off = if root.is_some() { BASE_NV } else { 0 };
    let mut c = vec![vec![g.zero(); n + off]; n + off];
    for d in 0..n {
        let cdd = s_dot(g, &bs[d], y[d]);
        c[off + d][off + d] = g.scale(cdd, 0.5);
        let (mut ff, mut fy, mut fz) = (f[d], y[d], zz[d]);
        let mut j = d;
        while let Some(a) = bs[j].parent {
            ff = xform_force_up(g, &bs[j], ff);
            fy = xform_force_up(g, &bs[j], fy);
            fz = xform_force_up(g, &bs[j], fz);
            j = a;
            let up = s_dot(g, &bs[a], fy);
            c[off + a][off + d] = g.scale(up, 0.5);
            let low = s_dot(g, &bs[a], fz);
            let sf = dot6(g, sdot[a], ff);
            c[off + d][off + a] = g.sum_terms(0.0, [(low, 0.5), (sf, 1.0)]);
        }
        if let Some(sr) = &sdot_root {
            ff = xform_force_up(g, &bs[j], ff);
            fy = xform_force_up(g, &bs[j], fy);
            fz = xform_force_up(g, &bs[j], fz);
            for (k, &sk) in sr.iter().enumerate() {
                c[k][off + d] = g.scale(slot(fy, k), 0.5);
                let sf = dot6(g, sk, ff);
                c[off + d][k] = g.sum_terms(0.0, [(slot(fz, k), 0.5), (sf, 1.0)]);
            }
        }
    }
    if let (Some((m, h, ib)), Some(vr), Some(sr)) = (rc, v_root, &sdot_root) {
        let iv = inertia_mul(g, m, h, &ib, vr);
        let hr = add6(g, iv, rel_root);
        for (k, &sk) in sr.iter().enumerate() {
            let e = unit(g, k);
            let fk = inertia_mul(g, m, h, &ib, e);
            let q = force_cross(g, vr, fk);
            let loc = inertia_mul(g, zero, rh_root, &ri_root, e);
            let fdot = add6(g, q, loc);
            let p = inertia_mul(g, m, h, &ib, sk);
            let t = force_cross(g, e, hr);
            let pt = add6(g, p, t);
            let yk = add6_whole(g, fdot, pt, 1.0);
            for (i, row) in c.iter_mut().enumerate().take(BASE_NV) {
                row[k] = g.scale(slot(yk, i), 0.5);
            }
        }
    }
    c
}

/// The spatial unit vector of base component `k` (`[linear; angular]` order).
fn unit(g: &mut Graph, k: usize) -> Spatial {
    let (mut a, mut l) = (algebra::zero3(g), algebra::zero3(g));
    let one = g.one();
    match spatial_slot(k) {
        (true, i) => a[i] = one,
        (false, i) => l[i] = one,
    }
    (a, l)
}
