//! Spatial recursive Newton–Euler (Featherstone) on symbolic values: the reference that the
//! customised recursions are tested against (it measured more operations for `τ`, `C q̇`, `G`
//! and the kinetic energy, so no generated function uses it).

use super::algebra::{self, V3};
use super::bodies::Body;
use super::root::Root;
use super::spatial::{inertia_mul, s_dot, s_times, xform_force_up_whole, xform_motion, Spatial};
use crate::expr::{Graph, Id};

/// Recursive Newton–Euler; returns the joint forces and the body velocities.
pub(super) fn rnea(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    qd: &[Id],
    qdd: &[Id],
    gravity: Option<V3>,
) -> (Vec<Id>, Vec<Spatial>) {
    rnea_root(g, bs, order, qd, qdd, gravity, None)
}

/// [`rnea`] with a free-flyer `root` (`S = I₆` in its frame, at the root's twist and twist
/// rate): the root's spatial force, reordered to `[force; moment]`, is the six rows in front.
pub(super) fn rnea_root(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    qd: &[Id],
    qdd: &[Id],
    gravity: Option<V3>,
    root: Option<&Root>,
) -> (Vec<Id>, Vec<Spatial>) {
    let n = bs.len();
    let z3 = algebra::zero3(g);
    let base_acc = match gravity {
        // A fictitious base acceleration −g accounts for gravity (Featherstone).
        Some(gv) => (z3, [g.neg(gv[0]), g.neg(gv[1]), g.neg(gv[2])]),
        None => (z3, z3),
    };
    // The root: its spatial velocity and acceleration (the world's −g moved into its frame).
    let (base_vel, base_acc, mut froot) = match root {
        None => ((z3, z3), base_acc, None),
        Some(r) => {
            let gl = algebra::mul_tv(g, &r.rot, base_acc.1);
            let a = (r.wd, algebra::add(g, r.vd, gl));
            let v = (r.w, r.v);
            let ia = inertia_mul(g, r.mass, r.h, &r.ibar, a);
            let iv = inertia_mul(g, r.mass, r.h, &r.ibar, v);
            let t1 = algebra::cross(g, v.0, iv.0);
            let t2 = algebra::cross(g, v.1, iv.1);
            let t3 = algebra::cross(g, v.0, iv.1);
            let fa = algebra::add(g, t1, t2);
            let f0 = algebra::add(g, ia.0, fa);
            let f1 = algebra::add(g, ia.1, t3);
            (v, a, Some((f0, f1)))
        }
    };
    let mut v: Vec<Spatial> = vec![(z3, z3); n];
    let mut a: Vec<Spatial> = vec![(z3, z3); n];
    let mut f: Vec<Spatial> = vec![(z3, z3); n];
    for &i in order {
        let b = &bs[i];
        let (vp, ap) = match b.parent {
            Some(p) => (v[p], a[p]),
            None => (base_vel, base_acc),
        };
        let vj = s_times(g, b, qd[i]);
        let xv = xform_motion(g, b, vp);
        let vi = (algebra::add(g, xv.0, vj.0), algebra::add(g, xv.1, vj.1));
        let xa = xform_motion(g, b, ap);
        let aj = s_times(g, b, qdd[i]);
        // v ×m vj = [ω × ωj; ω × vj + v × ωj]
        let c_ang = algebra::cross(g, vi.0, vj.0);
        let c1 = algebra::cross(g, vi.0, vj.1);
        let c2 = algebra::cross(g, vi.1, vj.0);
        let c_lin = algebra::add(g, c1, c2);
        let ang = algebra::add(g, xa.0, aj.0);
        let lin = algebra::add(g, xa.1, aj.1);
        let ai = (algebra::add(g, ang, c_ang), algebra::add(g, lin, c_lin));
        let ia = inertia_mul(g, b.mass, b.h, &b.ibar, ai);
        let iv = inertia_mul(g, b.mass, b.h, &b.ibar, vi);
        // v ×* (I v) = [ω × n + v × f; ω × f]
        let t1 = algebra::cross(g, vi.0, iv.0);
        let t2 = algebra::cross(g, vi.1, iv.1);
        let t3 = algebra::cross(g, vi.0, iv.1);
        let fa = algebra::add(g, t1, t2);
        let fi0 = algebra::add(g, ia.0, fa);
        let fi1 = algebra::add(g, ia.1, t3);
        v[i] = vi;
        a[i] = ai;
        f[i] = (fi0, fi1);
    }
    let mut tau = vec![g.zero(); n];
    for &i in order.iter().rev() {
        let b = &bs[i];
        tau[i] = s_dot(g, b, f[i]);
        if b.parent.is_none() && froot.is_none() {
            continue;
        }
        let up = xform_force_up_whole(g, b, f[i]);
        let target = match b.parent {
            Some(p) => Some(&mut f[p]),
            None => froot.as_mut(),
        };
        if let Some(t) = target {
            *t = (algebra::add(g, t.0, up.0), algebra::add(g, t.1, up.1));
        }
    }
    match froot {
        Some((n, f)) => (f.into_iter().chain(n).chain(tau).collect(), v),
        None => (tau, v),
    }
}
