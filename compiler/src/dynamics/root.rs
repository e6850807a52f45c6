//! The free-floating root body of a floating base (plan 1.3): one rigid body whose six velocity
//! coordinates are its own twist in its own frame (Pinocchio's free flyer), not six virtual
//! joints, whose coupling terms would be those of Euler rates and bring their singularities.
//!
//! `q = [p_b (world) | quat x, y, z, w | joints]`, `v = [v_b | ω_b (base frame) | q̇]`; rows
//! `0..6` of every joint-space vector are the base's: `[force; moment about the base origin]`
//! in the base frame. Joints with `parent == None` hang on the root. The quaternion is assumed
//! unit (`R` in the `1 − 2(y² + z²)` form, as Pinocchio): nothing is normalised.

use super::algebra::{self, Sym3, M3, V3};
use super::bodies::link_inertia;
use crate::expr::{Graph, Id, Sym};
use crate::model::Model;

/// Rows (and columns) of the base in `v`, `τ` and `M`.
pub(super) const BASE_NV: usize = 6;
/// Entries of the base in `q` (position and unit quaternion).
pub(super) const BASE_NQ: usize = 7;

/// The root body: inertia about its origin (in its frame, grouped children's invariant parts
/// included), its pose and its twist and twist rate in its own frame.
#[derive(Clone)]
pub(super) struct Root {
    pub(super) mass: Id,
    pub(super) h: V3,
    pub(super) ibar: Sym3,
    /// `R_b`, base → world.
    pub(super) rot: M3,
    /// `p_b`, in world coordinates.
    pub(super) pos: V3,
    /// Linear velocity of the origin and angular velocity, base frame.
    pub(super) v: V3,
    pub(super) w: V3,
    /// Their rates (`v̇_b`, `ω̇_b`: the derivatives of the base-frame components).
    pub(super) vd: V3,
    pub(super) wd: V3,
}

impl Root {
    /// The same body and pose with the twist rate zero (`C v`), and also the twist (`G`).
    pub(super) fn without(&self, g: &mut Graph, velocity: bool) -> Root {
        let z = algebra::zero3(g);
        Root {
            vd: z,
            wd: z,
            v: if velocity { z } else { self.v },
            w: if velocity { z } else { self.w },
            ..self.clone()
        }
    }

    /// `R_bᵀ x`: a world vector in base coordinates.
    pub(super) fn to_base(&self, g: &mut Graph, x: V3) -> V3 {
        algebra::mul_tv(g, &self.rot, x)
    }

    /// The classical acceleration of the base origin in base coordinates, gravity entered as
    /// `−g` (Khalil–Kleinfinger's base acceleration): `v̇_b + ω_b × v_b − R_bᵀ g`.
    pub(super) fn origin_acceleration(&self, g: &mut Graph, gravity: Option<V3>) -> V3 {
        let wv = algebra::cross(g, self.w, self.v);
        let a = algebra::add(g, self.vd, wv);
        match gravity {
            Some(gv) => {
                let gb = self.to_base(g, gv);
                algebra::sub(g, a, gb)
            }
            None => a,
        }
    }
}

/// `R(quat)` of a unit quaternion `(x, y, z, w)`, in the `1 − 2(y² + z²)` form.
pub(super) fn quaternion_rotation(g: &mut Graph, quat: [Id; 4]) -> M3 {
    let [x, y, z, w] = quat;
    let p = |g: &mut Graph, a: Id, b: Id| g.mul(a, b);
    let (xx, yy, zz) = (p(g, x, x), p(g, y, y), p(g, z, z));
    let (xy, xz, yz) = (p(g, x, y), p(g, x, z), p(g, y, z));
    let (xw, yw, zw) = (p(g, x, w), p(g, y, w), p(g, z, w));
    let diag = |g: &mut Graph, a: Id, b: Id| g.sum_terms(1.0, [(a, -2.0), (b, -2.0)]);
    let off = |g: &mut Graph, a: Id, b: Id, s: f64| g.sum_terms(0.0, [(a, 2.0), (b, 2.0 * s)]);
    [
        [diag(g, yy, zz), off(g, xy, zw, -1.0), off(g, xz, yw, 1.0)],
        [off(g, xy, zw, 1.0), diag(g, xx, zz), off(g, yz, xw, -1.0)],
        [off(g, xz, yw, -1.0), off(g, yz, xw, 1.0), diag(g, xx, yy)],
    ]
}

/// The generalized-velocity index of base component `i` (0..6, `[linear; angular]`) as a
/// spatial `[angular; linear]` slot: `(angular?, axis)`.
pub(super) fn spatial_slot(i: usize) -> (bool, usize) {
    if i < 3 {
        (false, i)
    } else {
        (true, i - 3)
    }
}

/// The root of a floating model (`None` for a fixed base): `Sym::Q(0..7)`, `Sym::Qd(0..6)`,
/// `Sym::Qdd(0..6)`, its link's inertia in its own frame.
pub(super) fn root(model: &Model, g: &mut Graph, params: &[Id]) -> Option<Root> {
    let link = model.floating.as_ref()?;
    let sym = |g: &mut Graph, s: fn(u32) -> Sym, k: u32| g.sym(s(k));
    let ident = algebra::identity(g);
    let zero = algebra::zero3(g);
    let (mass, h, ibar) = link_inertia(g, link, &ident, zero, params);
    let pos = [0, 1, 2].map(|k| sym(g, Sym::Q, k));
    let quat = [3, 4, 5, 6].map(|k| sym(g, Sym::Q, k));
    let rot = quaternion_rotation(g, quat);
    Some(Root {
        mass,
        h,
        ibar,
        rot,
        pos,
        v: [0, 1, 2].map(|k| sym(g, Sym::Qd, k)),
        w: [3, 4, 5].map(|k| sym(g, Sym::Qd, k)),
        vd: [0, 1, 2].map(|k| sym(g, Sym::Qdd, k)),
        wd: [3, 4, 5].map(|k| sym(g, Sym::Qdd, k)),
    })
}
