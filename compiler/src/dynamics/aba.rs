//! The articulated-body algorithm (Featherstone, RBDA §7.3, Table 7.1) for `q̈` of a fixed-base
//! joint tree, on the symbolic DAG in the bodies' motion frames.
//!
//! Pass 1 (base first): spatial velocities `v`, the velocity-product accelerations
//! `c = v ×ₘ S q̇` and the rigid-body bias forces `pᴬ = v ×* I v`. Pass 2 (tips first): `U = Iᴬ S`,
//! `D = Sᵀ U`, `u = τ − F − Sᵀ pᴬ`, then the articulated inertia `Iᵃ = Iᴬ − U Uᵀ/D` and bias
//! `pᵃ = pᴬ + Iᵃ c + U u/D` added to the parent's by the force transform. Pass 3 (base first):
//! `a' = X a_parent + c`, `q̈ = (u − Uᵀ a')/D`, `a = a' + S q̈`, from `a₀ = (0, −g)`. Every
//! division is by one of the `D`, which the emitter's reciprocal pass turns into one reciprocal
//! per body; the `D` are returned as the pivots (`> 0`), in elimination order (tips first). They
//! are the Schur complements of `M` over the subtrees, so they equal the `LᵀDL` pivots.
//!
//! A 6×6 articulated inertia is stored whole (symmetric entries share one node); the smart
//! constructors fold the structural zeros of the rigid tips and of coordinate axes.

use super::algebra::{self, Sym3, M3, V3};
use super::bodies::Body;
use super::forward::ltdl_solve;
use super::root::{spatial_slot, Root, BASE_NV};
use super::spatial::{inertia_mul, s_dot, s_times, xform_force_up, Spatial};
use crate::expr::{Graph, Id};

type Mat6 = [[Id; 6]; 6];

/// `q̈` and the pivots `(joint, D_joint)` in elimination order. `forcing[i]` is `τ_i − F_i`.
pub(super) fn aba(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    qd: &[Id],
    forcing: &[Id],
    gravity: V3,
) -> (Vec<Id>, Vec<(usize, Id)>) {
    aba_root(g, bs, order, qd, forcing, gravity, None)
}

/// [`aba`] with a floating root (`Some((root, τ_base))`, `τ_base` the base rows `[force;
/// moment]` of `τ − F`): the joints on the root add their articulated inertias and biases to
/// the root's, whose 6×6 system `Iᴬ ã = f − pᴬ` is solved by an unrolled `LDLᵀ` (six more
/// pivots, eliminated last); `ã` is the root's acceleration less gravity's, `(0, R_bᵀ g)`.
/// Then `v̇ = [v̇_b, ω̇_b, q̈]` and the pivots carry their index in `v` (joints `6 + i`).
pub(super) fn aba_root(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    qd: &[Id],
    forcing: &[Id],
    gravity: V3,
    root: Option<(&Root, [Id; 6])>,
) -> (Vec<Id>, Vec<(usize, Id)>) {
    let n = bs.len();
    let z3 = algebra::zero3(g);
    // The root's spatial velocity `[ω_b; v_b]` (base frame), its inertia and bias force.
    let root_v: Spatial = root.map_or((z3, z3), |(r, _)| (r.w, r.v));
    let (mut ia_root, mut pa_root) = match root {
        Some((r, _)) => {
            let m = rigid_parts(g, r.mass, r.h, &r.ibar);
            let iv = inertia_mul(g, r.mass, r.h, &r.ibar, root_v);
            (m, cross_force(g, root_v, iv))
        }
        None => ([[z3[0]; 6]; 6], (z3, z3)),
    };
    // Pass 1: velocities, velocity products, rigid inertias and bias forces.
    let mut v: Vec<Spatial> = vec![(z3, z3); n];
    let mut c: Vec<Spatial> = vec![(z3, z3); n];
    let mut ia: Vec<Mat6> = Vec::with_capacity(n);
    let mut pa: Vec<Spatial> = vec![(z3, z3); n];
    for b in bs {
        ia.push(rigid(g, b));
    }
    for &i in order {
        let b = &bs[i];
        let vp = match b.parent {
            Some(p) => motion_down(g, b, v[p]),
            None if root.is_some() => motion_down(g, b, root_v),
            None => (z3, z3),
        };
        let sq = s_times(g, b, qd[i]);
        v[i] = (algebra::add(g, vp.0, sq.0), algebra::add(g, vp.1, sq.1));
        // v ×ₘ S q̇ with v_parent in place of v: the joint's own part crosses to zero.
        c[i] = cross_motion(g, vp, sq);
        let iv = inertia_mul(g, b.mass, b.h, &b.ibar, v[i]);
        pa[i] = cross_force(g, v[i], iv);
    }
    // Pass 2: articulated inertias and biases, tips first.
    let mut uu: Vec<[Id; 6]> = vec![[z3[0]; 6]; n];
    let mut d = vec![z3[0]; n];
    let mut small_u = vec![z3[0]; n];
    let mut pivots = Vec::with_capacity(n);
    for &i in order.iter().rev() {
        let b = &bs[i];
        let one = g.one();
        let s = s_times(g, b, one);
        let s6 = join(s);
        let u6 = mul6(g, &ia[i], &s6);
        let di = algebra::dot(g, &s6, &u6);
        let sp = s_dot(g, b, pa[i]);
        let ui = g.sum_terms_whole(0.0, [(forcing[i], 1.0), (sp, -1.0)]);
        pivots.push((i + if root.is_some() { BASE_NV } else { 0 }, di));
        if b.parent.is_some() || root.is_some() {
            // U/D, shared by Iᵃ's rank-one update and pᵃ.
            let ud: Vec<Id> = u6.iter().map(|&x| g.div(x, di)).collect();
            let mut art = ia[i];
            for r in 0..6 {
                for k in r..6 {
                    let prod = g.mul(u6[r], ud[k]);
                    let e = g.sum_terms_whole(0.0, [(art[r][k], 1.0), (prod, -1.0)]);
                    art[r][k] = e;
                    art[k][r] = e;
                }
            }
            let ic = mul6(g, &art, &join(c[i]));
            let udu: Vec<Id> = ud.iter().map(|&x| g.mul(x, ui)).collect();
            let p6 = join(pa[i]);
            let bias: [Id; 6] = std::array::from_fn(|k| {
                g.sum_terms_whole(0.0, [(p6[k], 1.0), (ic[k], 1.0), (udu[k], 1.0)])
            });
            let up = inertia_up(g, b, &art);
            let (ip, pp) = match b.parent {
                Some(p) => (&mut ia[p], &mut pa[p]),
                None => (&mut ia_root, &mut pa_root),
            };
            for r in 0..6 {
                for k in r..6 {
                    let e = g.add(ip[r][k], up[r][k]);
                    ip[r][k] = e;
                    ip[k][r] = e;
                }
            }
            let f = xform_force_up(g, b, split(bias));
            *pp = (algebra::add(g, pp.0, f.0), algebra::add(g, pp.1, f.1));
        }
        uu[i] = u6;
        d[i] = di;
        small_u[i] = ui;
    }
    // The root: `Iᴬ ã = f − pᴬ` in `v` order (`[linear; angular]`), dense `LDLᵀ`.
    let mut base_out = Vec::new();
    let base: Spatial = match root {
        Some((r, tau_base)) => {
            let p6 = join(pa_root);
            let at = |i: usize| {
                let (ang, k) = spatial_slot(i);
                k + if ang { 0 } else { 3 }
            };
            let m6: Vec<Vec<Id>> = (0..BASE_NV)
                .map(|i| (0..BASE_NV).map(|j| ia_root[at(i)][at(j)]).collect())
                .collect();
            let rhs: Vec<Id> = (0..BASE_NV)
                .map(|i| g.sum_terms_whole(0.0, [(tau_base[i], 1.0), (p6[at(i)], -1.0)]))
                .collect();
            let chain: Vec<Option<usize>> = (0..BASE_NV).map(|k| k.checked_sub(1)).collect();
            let chain_order: Vec<usize> = (0..BASE_NV).collect();
            let (x, root_pivots) = ltdl_solve(g, &chain, &chain_order, &m6, rhs);
            pivots.extend(root_pivots);
            let gb = r.to_base(g, gravity);
            base_out = (0..BASE_NV)
                .map(|i| if i < 3 { g.add(x[i], gb[i]) } else { x[i] })
                .collect();
            ([x[3], x[4], x[5]], [x[0], x[1], x[2]])
        }
        None => (
            z3,
            [g.neg(gravity[0]), g.neg(gravity[1]), g.neg(gravity[2])],
        ),
    };
    let mut a: Vec<Spatial> = vec![(z3, z3); n];
    let mut qdd = vec![z3[0]; n];
    for &i in order {
        let b = &bs[i];
        let ap = motion_down(g, b, b.parent.map_or(base, |p| a[p]));
        let ap = (algebra::add(g, ap.0, c[i].0), algebra::add(g, ap.1, c[i].1));
        let ua = algebra::dot(g, &uu[i], &join(ap));
        let num = g.sum_terms_whole(0.0, [(small_u[i], 1.0), (ua, -1.0)]);
        qdd[i] = g.div(num, d[i]);
        let sa = s_times(g, b, qdd[i]);
        a[i] = (algebra::add(g, ap.0, sa.0), algebra::add(g, ap.1, sa.1));
    }
    base_out.extend(qdd);
    (base_out, pivots)
}

fn join(s: Spatial) -> [Id; 6] {
    [s.0[0], s.0[1], s.0[2], s.1[0], s.1[1], s.1[2]]
}

fn split(s: [Id; 6]) -> Spatial {
    ([s[0], s[1], s[2]], [s[3], s[4], s[5]])
}

fn mul6(g: &mut Graph, m: &Mat6, x: &[Id; 6]) -> [Id; 6] {
    std::array::from_fn(|r| algebra::dot(g, &m[r], x))
}

/// Motion transform parent → body: `[E ω; E (v − r × ω)]`.
fn motion_down(g: &mut Graph, b: &Body, m: Spatial) -> Spatial {
    let w = b.down(g, m.0);
    let rw = algebra::cross(g, b.r, m.0);
    let d = algebra::sub(g, m.1, rw);
    (w, b.down(g, d))
}

/// `v ×ₘ m = [ω × m_ω; ω × m_v + v × m_ω]`.
fn cross_motion(g: &mut Graph, v: Spatial, m: Spatial) -> Spatial {
    let a = algebra::cross(g, v.0, m.0);
    let l1 = algebra::cross(g, v.0, m.1);
    let l2 = algebra::cross(g, v.1, m.0);
    (a, algebra::add(g, l1, l2))
}

/// `v ×* f = [ω × n + v × f; ω × f]`.
fn cross_force(g: &mut Graph, v: Spatial, f: Spatial) -> Spatial {
    let n1 = algebra::cross(g, v.0, f.0);
    let n2 = algebra::cross(g, v.1, f.1);
    (algebra::add(g, n1, n2), algebra::cross(g, v.0, f.1))
}

/// `[[Ī, ĥ], [ĥᵀ, m 1]]`, the spatial inertia of [`inertia_mul`].
fn rigid(g: &mut Graph, b: &Body) -> Mat6 {
    rigid_parts(g, b.mass, b.h, &b.ibar)
}

fn rigid_parts(g: &mut Graph, mass: Id, h: V3, ibar: &Sym3) -> Mat6 {
    let z = g.zero();
    let mut out = [[z; 6]; 6];
    let ib = algebra::sym_to_m3(ibar);
    let hx = skew(g, h);
    for r in 0..3 {
        for k in 0..3 {
            out[r][k] = ib[r][k];
            out[r][3 + k] = hx[r][k];
            out[3 + k][r] = hx[r][k];
        }
        out[3 + r][3 + r] = mass;
    }
    out
}

/// `x̂` with `x̂ y = x × y`.
fn skew(g: &mut Graph, x: V3) -> M3 {
    let z = g.zero();
    let n = x.map(|e| g.neg(e));
    [[z, n[2], x[1]], [x[2], z, n[0]], [n[1], x[0], z]]
}

fn sym3(m: &M3) -> Sym3 {
    [m[0][0], m[1][1], m[2][2], m[0][1], m[0][2], m[1][2]]
}

/// `Eᵀ X E` for a general `X` in body coordinates: the same map in parent coordinates.
fn rotate_up(g: &mut Graph, b: &Body, x: &M3) -> M3 {
    // Columns of Eᵀ X, then rows of (Eᵀ X) E.
    let cols: Vec<V3> = (0..3)
        .map(|j| b.up(g, [x[0][j], x[1][j], x[2][j]]))
        .collect();
    let y: M3 = std::array::from_fn(|i| [cols[0][i], cols[1][i], cols[2][i]]);
    std::array::from_fn(|i| b.up(g, y[i]))
}

/// `Xᵀ Iᵃ X`, `X` the motion transform parent → body: rotate the blocks `[[A, B], [Bᵀ, C]]` to
/// parent axes, then shift by `r`: `A − B r̂ − (B r̂)ᵀ − r̂ C r̂`, `B + r̂ C`, `C`.
fn inertia_up(g: &mut Graph, b: &Body, m: &Mat6) -> Mat6 {
    let blk = |r0: usize, c0: usize| -> M3 {
        std::array::from_fn(|i| std::array::from_fn(|j| m[r0 + i][c0 + j]))
    };
    let a = b.sym_up(g, &sym3(&blk(0, 0)));
    let c = b.sym_up(g, &sym3(&blk(3, 3)));
    let bb = rotate_up(g, b, &blk(0, 3));
    let (a, c) = (algebra::sym_to_m3(&a), algebra::sym_to_m3(&c));
    let rx = skew(g, b.r);
    let br = algebra::mul_m(g, &bb, &rx);
    let cr = algebra::mul_m(g, &c, &rx);
    let rcr = algebra::mul_m(g, &rx, &cr);
    let rc = algebra::mul_m(g, &rx, &c);
    let z = g.zero();
    let mut out = [[z; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            if j >= i {
                let e = g.sum_terms_whole(
                    0.0,
                    [
                        (a[i][j], 1.0),
                        (br[i][j], -1.0),
                        (br[j][i], -1.0),
                        (rcr[i][j], -1.0),
                    ],
                );
                out[i][j] = e;
                out[j][i] = e;
                out[3 + i][3 + j] = c[i][j];
                out[3 + j][3 + i] = c[i][j];
            }
            let e = g.add(bb[i][j], rc[i][j]);
            out[i][3 + j] = e;
            out[3 + j][i] = e;
        }
    }
    out
}

#[cfg(test)]
#[path = "aba_tests.rs"]
mod tests;
