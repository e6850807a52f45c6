//! Spatial (6D) vectors of a body in its motion frame: inertia products and transforms.

use super::algebra::{self, Sym3, V3};
use super::bodies::Body;
use crate::expr::{Graph, Id};

/// A spatial vector `[angular; linear]`.
pub(super) type Spatial = (V3, V3);

/// `I·v` for a body's spatial inertia: `[Ī ω + h × v; m v − h × ω]`.
pub(super) fn inertia_mul(g: &mut Graph, m: Id, h: V3, ibar: &Sym3, v: Spatial) -> Spatial {
    let (w, lin) = v;
    let iw = algebra::sym_mul_v(g, ibar, w);
    let hv = algebra::cross(g, h, lin);
    let n = algebra::add(g, iw, hv);
    let mv = algebra::scale(g, lin, m);
    let hw = algebra::cross(g, h, w);
    (n, algebra::sub(g, mv, hw))
}

/// Motion transform parent → body: `[E ω; E (v − r × ω)]` (the reference RNEA only).
#[cfg(test)]
pub(super) fn xform_motion(g: &mut Graph, b: &Body, v: Spatial) -> Spatial {
    let w = algebra::mul_v(g, &b.e, v.0);
    let rw = algebra::cross(g, b.r, v.0);
    let d = algebra::sub(g, v.1, rw);
    (w, algebra::mul_v(g, &b.e, d))
}

/// Force transform body → parent (`Xᵀ f`): `[Eᵀ n + r × Eᵀ f; Eᵀ f]`.
pub(super) fn xform_force_up(g: &mut Graph, b: &Body, f: Spatial) -> Spatial {
    let fl = b.up(g, f.1);
    let nl = b.up(g, f.0);
    let rf = algebra::cross(g, b.r, fl);
    (algebra::add(g, nl, rf), fl)
}

/// [`xform_force_up`] from the whole `e` (the reference RNEA only).
#[cfg(test)]
pub(super) fn xform_force_up_whole(g: &mut Graph, b: &Body, f: Spatial) -> Spatial {
    let fl = algebra::mul_tv(g, &b.e, f.1);
    let nl = algebra::mul_tv(g, &b.e, f.0);
    let rf = algebra::cross(g, b.r, fl);
    (algebra::add(g, nl, rf), fl)
}

/// Motion subspace times a scalar.
pub(super) fn s_times(g: &mut Graph, b: &Body, x: Id) -> Spatial {
    let z = algebra::zero3(g);
    let ux = algebra::scale(g, b.u, x);
    if b.revolute {
        (ux, z)
    } else {
        (z, ux)
    }
}

/// `Sᵀ f`.
pub(super) fn s_dot(g: &mut Graph, b: &Body, f: Spatial) -> Id {
    algebra::dot(g, &b.u, if b.revolute { &f.0 } else { &f.1 })
}
