//! Customised Newton–Euler (Khalil & Kleinfinger; Khalil & Dombre, *Modeling, Identification and
//! Control of Robots*, ch. 9, as SYMORO generates it) for `τ`, `C q̇` and `G`.
//!
//! Unlike the spatial algorithm it carries no link linear velocities: the forward pass computes
//! `ω`, `ω̇` and the classical acceleration `V̇` of each body origin, and the first moments enter
//! through `U = ω̇̂ + ω̂ω̂`, which is shared between the body's own force `U h` and its children's
//! origin accelerations `U r`. Only the entries of `U` that some product needs are ever emitted,
//! and structural zeros (DH twists, unit axes, zero velocities of `G`) fold away.
//!
//! The recursion is linear in `m`, `h` and `Ī` and never divides, so it holds for any inertial
//! parameters (grouped base parameters may give `m = 0` with `h ≠ 0`, or an `Ī` that is not a
//! physical inertia).

use super::algebra::{self, V3};
use super::bodies::Body;
use super::root::Root;
use crate::expr::{Graph, Id};

/// Angular velocity, angular acceleration and origin acceleration of one body, in its frame.
#[derive(Clone, Copy)]
struct Motion {
    w: V3,
    wd: V3,
    vd: V3,
}

/// `U x` with `U = ω̇̂ + ω̂ω̂ = ω̇̂ + ωωᵀ − |ω|²·1`, entry by entry, so that products of `ω`
/// components (and the entries of `U`) are shared nodes across every `x` it is applied to.
fn u_times(g: &mut Graph, m: &Motion, x: V3) -> V3 {
    let (w, wd) = (m.w, m.wd);
    let sq = |g: &mut Graph, a: usize, b: usize| g.mul(w[a], w[b]);
    let mut out = [g.zero(); 3];
    for (i, o) in out.iter_mut().enumerate() {
        let mut terms = Vec::with_capacity(3);
        for (j, &xj) in x.iter().enumerate() {
            if g.is_zero(xj) {
                continue;
            }
            let entry = if i == j {
                // −(ω_a² + ω_b²) over the two other axes
                let (a, b) = ((i + 1) % 3, (i + 2) % 3);
                let (pa, pb) = (sq(g, a, a), sq(g, b, b));
                g.sum_terms(0.0, [(pa, -1.0), (pb, -1.0)])
            } else {
                // ω_i ω_j + (ω̇̂)_ij, with (ω̇̂)_ij = −ε_ijk ω̇_k
                let k = 3 - i - j;
                let sign = if (i + 1) % 3 == j { -1.0 } else { 1.0 };
                let p = sq(g, i, j);
                g.sum_terms(0.0, [(p, 1.0), (wd[k], sign)])
            };
            terms.push((g.mul(entry, xj), 1.0));
        }
        *o = g.sum_terms(0.0, terms);
    }
    out
}

/// Joint forces of the customised Newton–Euler recursion at joint rates `qd`, accelerations
/// `qdd` and (if given) gravity, entered as the base acceleration `V̇₀ = −g`.
pub(super) fn newton_euler(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    qd: &[Id],
    qdd: &[Id],
    gravity: Option<V3>,
) -> Vec<Id> {
    newton_euler_root(g, bs, order, qd, qdd, gravity, None)
}

/// [`newton_euler`] on a floating `root` (its twist and twist rate as given): the root's own
/// force and moment, plus those its children pass up, are the six base rows in front of the
/// joints'. Without a root this is the fixed-base recursion exactly.
pub(super) fn newton_euler_root(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    qd: &[Id],
    qdd: &[Id],
    gravity: Option<V3>,
    root: Option<&Root>,
) -> Vec<Id> {
    let n = bs.len();
    let z3 = algebra::zero3(g);
    let base = match root {
        None => Motion {
            w: z3,
            wd: z3,
            vd: match gravity {
                Some(gv) => [g.neg(gv[0]), g.neg(gv[1]), g.neg(gv[2])],
                None => z3,
            },
        },
        Some(r) => Motion {
            w: r.w,
            wd: r.wd,
            vd: r.origin_acceleration(g, gravity),
        },
    };
    let mut mo = vec![base; n];
    // Forward: motion of each body, then its own force F and moment N about its origin.
    let mut f = vec![(z3, z3); n];
    for &j in order {
        let b = &bs[j];
        let p = match b.parent {
            Some(p) => mo[p],
            None => base,
        };
        let wi = b.down(g, p.w);
        let wd_in = b.down(g, p.wd);
        let qdu = algebra::scale(g, b.u, qd[j]);
        let qddu = algebra::scale(g, b.u, qdd[j]);
        let coupling = algebra::cross(g, wi, qdu);
        let ur = u_times(g, &p, b.r);
        let vsp = algebra::add(g, p.vd, ur);
        let mut vd = b.down(g, vsp);
        let (w, wd) = if b.revolute {
            let w = algebra::add(g, wi, qdu);
            let wd = algebra::add(g, wd_in, qddu);
            (w, algebra::add(g, wd, coupling))
        } else {
            // Origin acceleration of a sliding body: q̈ u + 2 ω_in × q̇ u.
            for k in 0..3 {
                vd[k] = g.sum_terms(0.0, [(vd[k], 1.0), (qddu[k], 1.0), (coupling[k], 2.0)]);
            }
            (wi, wd_in)
        };
        let m = Motion { w, wd, vd };
        mo[j] = m;
        // F = m V̇ + U h;  N = Ī ω̇ + ω × (Ī ω) + h × V̇
        let mv = algebra::scale(g, vd, b.mass);
        let uh = u_times(g, &m, b.h);
        let force = algebra::add(g, mv, uh);
        let iwd = algebra::sym_mul_v(g, &b.ibar, wd);
        let iw = algebra::sym_mul_v(g, &b.ibar, w);
        let gyro = algebra::cross(g, w, iw);
        let hv = algebra::cross(g, b.h, vd);
        let moment = algebra::add(g, iwd, gyro);
        f[j] = (force, algebra::add(g, moment, hv));
    }
    // The root's own force and moment, as a body's.
    let mut froot = root.map(|r| {
        let mv = algebra::scale(g, base.vd, r.mass);
        let uh = u_times(g, &base, r.h);
        let force = algebra::add(g, mv, uh);
        let iwd = algebra::sym_mul_v(g, &r.ibar, base.wd);
        let iw = algebra::sym_mul_v(g, &r.ibar, base.w);
        let gyro = algebra::cross(g, base.w, iw);
        let hv = algebra::cross(g, r.h, base.vd);
        let moment = algebra::add(g, iwd, gyro);
        (force, algebra::add(g, moment, hv))
    });
    // Backward: f_j = F_j + Σ E_cᵀ f_c, n_j = N_j + Σ (E_cᵀ n_c + r_c × E_cᵀ f_c).
    let mut tau = vec![g.zero(); n];
    for &j in order.iter().rev() {
        let b = &bs[j];
        let (force, moment) = f[j];
        tau[j] = algebra::dot(g, &b.u, if b.revolute { &moment } else { &force });
        let target = match b.parent {
            Some(p) => Some(&mut f[p]),
            None => froot.as_mut(),
        };
        if let Some(t) = target {
            let fu = b.up(g, force);
            let nu = b.up(g, moment);
            let rf = algebra::cross(g, b.r, fu);
            let nu = algebra::add(g, nu, rf);
            *t = (algebra::add(g, t.0, fu), algebra::add(g, t.1, nu));
        }
    }
    match froot {
        Some((force, moment)) => force.into_iter().chain(moment).chain(tau).collect(),
        None => tau,
    }
}

/// Gravity torques from composite first moments: with `ĝ_j = −g` in body `j`'s frame and
/// `H_j = h_j + Σ_c (E_cᵀ H_c + M_c r_c)` the first moment of the subtree about `O_j` (`M_j` its
/// mass), `G_j = uᵀ (H_j × ĝ_j)` for a revolute and `uᵀ (M_j ĝ_j)` for a prismatic joint. This is
/// the Newton–Euler recursion at `q̇ = q̈ = 0` with the body forces `m V̇`, `h × V̇` summed before
/// they are moved, so each link costs one rotation of `ĝ` and one of `H`.
pub(super) fn gravity_torques(g: &mut Graph, bs: &[Body], order: &[usize], gravity: V3) -> Vec<Id> {
    gravity_torques_root(g, bs, order, gravity, None)
}

/// [`gravity_torques`] on a floating `root`: `ĝ = R_bᵀ(−g)` at the root, whose rows are
/// `[M ĝ; H × ĝ]` of the whole robot (`H` its first moment about the base origin).
pub(super) fn gravity_torques_root(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    gravity: V3,
    root: Option<&Root>,
) -> Vec<Id> {
    let n = bs.len();
    let down = [g.neg(gravity[0]), g.neg(gravity[1]), g.neg(gravity[2])];
    let down = match root {
        Some(r) => r.to_base(g, down),
        None => down,
    };
    let mut gl = vec![down; n];
    for &j in order {
        let gp = bs[j].parent.map_or(down, |p| gl[p]);
        gl[j] = bs[j].down(g, gp);
    }
    let mut mass: Vec<Id> = bs.iter().map(|b| b.mass).collect();
    let mut first: Vec<V3> = bs.iter().map(|b| b.h).collect();
    let mut total = root.map(|r| (r.mass, r.h));
    let mut tau = vec![g.zero(); n];
    for &j in order.iter().rev() {
        let b = &bs[j];
        tau[j] = if b.revolute {
            let t = algebra::cross(g, first[j], gl[j]);
            algebra::dot(g, &b.u, &t)
        } else {
            let f = algebra::scale(g, gl[j], mass[j]);
            algebra::dot(g, &b.u, &f)
        };
        if b.parent.is_none() && total.is_none() {
            continue;
        }
        let up = b.up(g, first[j]);
        let mj = mass[j];
        let mr = algebra::scale(g, b.r, mj);
        let moved = algebra::add(g, up, mr);
        let (m, h) = match (b.parent, total.as_mut()) {
            (Some(p), _) => (&mut mass[p], &mut first[p]),
            (None, Some((m, h))) => (m, h),
            (None, None) => continue,
        };
        *h = algebra::add(g, *h, moved);
        *m = g.add(*m, mj);
    }
    match total {
        Some((m, h)) => {
            let force = algebra::scale(g, down, m);
            let moment = algebra::cross(g, h, down);
            force.into_iter().chain(moment).chain(tau).collect()
        }
        None => tau,
    }
}
