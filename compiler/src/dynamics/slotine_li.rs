//! The reference-velocity torques `M(q) a + C(q, v) w + G(q)` of a floating base with the
//! recursive `C` of [`super::coriolis`] (Echeandia–Wensing, the `CoriolisMatrix` generated for
//! floating models, `Ṁ − 2C` skew), by one spatial Newton–Euler-like recursion: the Slotine–Li
//! base regressor of floating bases is its derivative by the base parameters.
//!
//! That `C` is `Σ_i J_iᵀ (I_i J̇_i + B(I_i, v_i) J_i)` with `B(I, v) = ½(v×* I − I v× + (I v)×̄)`
//! and `J̇_i`'s columns `Ṡ_j = v_j × S_j`. So with each body's `w_i = J_i w` (carried like a
//! velocity) and `a_i = J_i a + J̇_i w` (`a_i = X a_p + S_i a_j + v_i × S_i w_j`, the root's
//! `a_0 = a + v_0 × w_0` since `Ṡ_0 = v_0 × S` for its six columns), the body force is
//! `f_i = I_i a_i + B(I_i, v_i) w_i` and the torques are `S_jᵀ` of the forces summed tip to base,
//! as in the RNEA (which is the case `w = v`). Gravity enters as the base acceleration `−g`.
//!
//! Why floating bases need this and fixed bases do not: for `v = q̇` the Christoffel `C(q, v) w`
//! is symmetric bilinear in `(v, w)`, so two Newton–Euler recursions at `(v ± w)/2` give it by
//! polarization (`super::regressor`). The base twist is a quasi-velocity (`v ≠ q̇`), and the
//! skew-compatible `C` is then not symmetric in `(v, w)` (Boltzmann–Hamel terms): polarization
//! would give its symmetric part `½(C(v) w + C(w) v)`, whose `Ṁ − 2C` is not skew.

use super::algebra::{self, Sym3, V3};
use super::bodies::Body;
use super::coriolis::{add6, force_cross, motion_cross};
use super::root::Root;
use super::spatial::{inertia_mul, s_dot, s_times, xform_force_up, Spatial};
use crate::expr::{Graph, Id};

/// The root's part of the reference: `w` and `a` of its six coordinates as spatial
/// `[angular; linear]` vectors in the base frame.
pub(super) struct RootReference<'a> {
    pub(super) root: &'a Root,
    pub(super) w: Spatial,
    pub(super) a: Spatial,
}

/// Motion transform parent → body: `[E ω; E (v − r × ω)]`.
fn down(g: &mut Graph, b: &Body, v: Spatial) -> Spatial {
    let w = b.down(g, v.0);
    let rw = algebra::cross(g, b.r, v.0);
    let d = algebra::sub(g, v.1, rw);
    (w, b.down(g, d))
}

/// `I a + B(I, v) w = I a + ½(v ×* I w − I (v × w) + w ×* I v)`.
fn body_force(
    g: &mut Graph,
    inertia: (Id, V3, &Sym3),
    v: Spatial,
    w: Spatial,
    a: Spatial,
) -> Spatial {
    let (m, h, ibar) = inertia;
    let ia = inertia_mul(g, m, h, ibar, a);
    let iw = inertia_mul(g, m, h, ibar, w);
    let iv = inertia_mul(g, m, h, ibar, v);
    let vxw = motion_cross(g, v, w);
    let ivxw = inertia_mul(g, m, h, ibar, vxw);
    let t1 = force_cross(g, v, iw);
    let t3 = force_cross(g, w, iv);
    let mut one = |x: V3, p: V3, q: V3, r: V3| -> V3 {
        [0, 1, 2].map(|k| g.sum_terms(0.0, [(x[k], 1.0), (p[k], 0.5), (q[k], -0.5), (r[k], 0.5)]))
    };
    (one(ia.0, t1.0, ivxw.0, t3.0), one(ia.1, t1.1, ivxw.1, t3.1))
}

/// `M(q) a + C(q, v) w + G(q)` (gravity if given) of the tree `bs` at joint velocities `qd`,
/// reference velocities `w` and accelerations `a` (joints), on a floating `root` (its twist
/// `v_0 = (ω_b, v_b)` from [`Root`], its reference from [`RootReference`]; the six base rows
/// `[force; moment]` first) or the fixed base.
pub(super) fn reference_torques(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    (qd, w, a): (&[Id], &[Id], &[Id]),
    gravity: Option<V3>,
    root: Option<&RootReference>,
) -> Vec<Id> {
    let n = bs.len();
    let z3 = algebra::zero3(g);
    let zs = (z3, z3);
    let (v0, w0, mut a0) = match root {
        None => (zs, zs, zs),
        Some(r) => {
            let v0 = (r.root.w, r.root.v);
            let c = motion_cross(g, v0, r.w);
            (v0, r.w, add6(g, r.a, c))
        }
    };
    if let Some(gv) = gravity {
        let gb = match root {
            Some(r) => r.root.to_base(g, gv),
            None => gv,
        };
        a0.1 = algebra::sub(g, a0.1, gb);
    }
    let mut motion = vec![(zs, zs, zs); n];
    let mut f = vec![zs; n];
    for &j in order {
        let b = &bs[j];
        let (vp, wp, ap) = b.parent.map_or((v0, w0, a0), |p| motion[p]);
        let vx = down(g, b, vp);
        let wx = down(g, b, wp);
        let ax = down(g, b, ap);
        let sv = s_times(g, b, qd[j]);
        let sw = s_times(g, b, w[j]);
        let sa = s_times(g, b, a[j]);
        let vj = add6(g, vx, sv);
        let wj = add6(g, wx, sw);
        let c = motion_cross(g, vx, sw);
        let aj = add6(g, ax, sa);
        let aj = add6(g, aj, c);
        motion[j] = (vj, wj, aj);
        f[j] = body_force(g, (b.mass, b.h, &b.ibar), vj, wj, aj);
    }
    let mut froot = root.map(|r| {
        let rt = r.root;
        body_force(g, (rt.mass, rt.h, &rt.ibar), v0, w0, a0)
    });
    let mut tau = vec![g.zero(); n];
    for &j in order.iter().rev() {
        let b = &bs[j];
        tau[j] = s_dot(g, b, f[j]);
        let up = xform_force_up(g, b, f[j]);
        let target = match b.parent {
            Some(p) => Some(&mut f[p]),
            None => froot.as_mut(),
        };
        if let Some(t) = target {
            *t = add6(g, *t, up);
        }
    }
    match froot {
        Some((moment, force)) => force.into_iter().chain(moment).chain(tau).collect(),
        None => tau,
    }
}
