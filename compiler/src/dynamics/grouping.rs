//! Base inertial parameters: the Gautier–Khalil grouping as a parameter-time transform of the
//! bodies, generalised to trees and arbitrary constant axes.
//!
//! Tip to base, each body's spatial inertia `(m, h, Ī)` (mass, first moment and rotational
//! inertia about its motion-frame origin; its own plus what its children moved into it) is split
//! into a part the joint's motion leaves invariant, which moves to the parent, and the rest:
//!
//! - **revolute** about `u`: `I_sym = (m, (h·u) u, a (1 − u uᵀ))` is invariant under rotation
//!   about `u` through the origin, so `X_J(q)ᵀ I_sym X_J(q) = I_sym` and, through the whole joint,
//!   `Xᵀ I_sym X = X_fᵀ I_sym X_f` with the joint's *fixed* transform `X_f` (parameter-only). Also
//!   `I_sym S = 0` for `S = [u; 0]`. So `I_sym` carries kinetic and potential energy that depend on
//!   the parent's motion only: added to the parent (through `X_f`) it leaves the Lagrangian, hence
//!   `M`, `C`, `G`, `τ`, `T` and `V`, unchanged. The body keeps `(0, h − (h·u) u, Ī − a (1 − u uᵀ))`.
//!   For a coordinate axis `u = ±e_k`, `a` is the moment about the next-but-one axis
//!   (`u = z`: `a = YY`), which it cancels: Khalil's `XXR = XX − YY` and `MZ`, `M`, `YY` moved.
//!   For another constant axis, `a = wᵀ Ī w` with a fixed unit `w ⊥ u` (cancels that moment in a
//!   rotated basis); for an axis that depends on parameters, `a = 0`.
//! - **prismatic** along `u`: the motion is a translation, and a pure rotational inertia
//!   `(0, 0, Ī)` is the same about every point, so `Xᵀ (0, 0, Ī) X = (0, 0, E_fᵀ Ī E_f)` with the
//!   fixed rotation, and `(0, 0, Ī) S = 0` for `S = [0; u]`. The body keeps `(m, h, 0)`.
//! - a body whose parent is the **fixed base**: the moved part adds nothing to `M`, `C`, `G`, `τ`
//!   or `T` (the base does not move), but it has the constant potential energy `−gᵀ h₀` (`h₀` its
//!   first moment about the base origin), kept in `Grounded` so `V` stays the absolute one.
//!
//! The result is Khalil's grouped parameters. For a revolute joint `j` about `z` with parent `p`
//! (`X_f`: rotation `E_f`, origin `r_f`), where `XX_j, …, M_j` are the body's standard values in its
//! motion frame *plus* what its own children moved in:
//! `XXR_j = XX_j − YY_j`, `XY_j`, `XZ_j`, `YZ_j`, `ZZR_j = ZZ_j`, `MX_j`, `MY_j` stay, and
//! `(M_p, MS_p, Ī_p) += (M_j, M_j r_f + E_fᵀ [0, 0, MZ_j], E_fᵀ diag(YY_j, YY_j, 0) E_f
//! + M_j (|r_f|² 1 − r_f r_fᵀ) + 2 (r_f·y) 1 − r_f yᵀ − y r_fᵀ)` with `y = E_fᵀ [0, 0, MZ_j]`
//! (`crba::inertia_through`); for modified-DH frames these are Khalil's closed forms
//! (`XX_p += YY_j + 2 d_j MZ_j + d_j² M_j`, …). [`BaseParameter::combines`] lists, per grouped
//! value, the standard values it combines, and [`BaseParameter::value`] its expression.
//!
//! Further structural losses (Khalil's rules for the first revolute joint, axes parallel to
//! gravity) need no rule: the first body's `XXR, XY, XZ, YZ` (and `MX, MY` for a vertical axis)
//! meet only structural zeros and never reach an output. [`base_parameters`] counts what does.

use super::algebra::{self, Sym3, V3};
use super::bodies::{bodies, expr3, Body, Inputs};
use super::crba::inertia_through;
use super::root::Root;
use crate::expr::{Graph, Id, Node, Sym};
use crate::model::Model;

/// The parts of the inertia moved into the fixed base: their first moment about the base
/// origin, in base coordinates (parameter-only).
pub(super) struct Grounded {
    h: V3,
}

impl Grounded {
    /// `v` plus the (constant) potential energy of the grounded parts, `−gᵀ h₀`.
    pub(super) fn potential(&self, g: &mut Graph, v: Id, gravity: V3) -> Id {
        let gh = algebra::dot(g, &gravity, &self.h);
        g.sub(v, gh)
    }
}

/// The part of a body's inertia that its joint's motion leaves invariant.
struct Moved {
    mass: Id,
    h: V3,
    ibar: Sym3,
}

/// Groups the bodies' inertias into base parameters (when `enabled`), tip to base.
pub(super) fn group(
    g: &mut Graph,
    bs: Vec<Body>,
    order: &[usize],
    enabled: bool,
) -> (Vec<Body>, Grounded) {
    group_root(g, bs, order, enabled, None)
}

/// [`group`] with a floating `root`: what the children of the root leave invariant moves into
/// the root body (which moves nothing further: six degrees of freedom leave nothing
/// invariant), so nothing is grounded.
pub(super) fn group_root(
    g: &mut Graph,
    mut bs: Vec<Body>,
    order: &[usize],
    enabled: bool,
    mut root: Option<&mut Root>,
) -> (Vec<Body>, Grounded) {
    let mut grounded = algebra::zero3(g);
    if !enabled {
        return (bs, Grounded { h: grounded });
    }
    for &j in order.iter().rev() {
        let moved = split(g, &mut bs[j]);
        let b = &bs[j];
        let (h_up, i_up) =
            inertia_through(g, &b.e_fixed, b.r_fixed, moved.mass, moved.h, &moved.ibar);
        match b.parent {
            Some(p) => {
                let q = &mut bs[p];
                q.mass = g.add(q.mass, moved.mass);
                q.h = algebra::add(g, q.h, h_up);
                for k in 0..6 {
                    q.ibar[k] = g.add(q.ibar[k], i_up[k]);
                }
            }
            None => match root.as_deref_mut() {
                Some(r) => {
                    r.mass = g.add(r.mass, moved.mass);
                    r.h = algebra::add(g, r.h, h_up);
                    for k in 0..6 {
                        r.ibar[k] = g.add(r.ibar[k], i_up[k]);
                    }
                }
                None => grounded = algebra::add(g, grounded, h_up),
            },
        }
    }
    (bs, Grounded { h: grounded })
}

/// `Some((k, ±1))` when the axis is the constant `±e_k`.
fn coordinate_axis(g: &Graph, u: &V3) -> Option<(usize, f64)> {
    let c: Vec<f64> = u.iter().map(|&x| g.as_const(x)).collect::<Option<_>>()?;
    let k = (0..3).find(|&k| c[k].abs() == 1.0)?;
    (0..3).all(|i| i == k || c[i] == 0.0).then_some((k, c[k]))
}

/// Index of `(i, j)` in a [`Sym3`].
fn sym_index(i: usize, j: usize) -> usize {
    match (i.min(j), i.max(j)) {
        (a, b) if a == b => a,
        (0, 1) => 3,
        (0, 2) => 4,
        _ => 5,
    }
}

/// Splits off the invariant part of `b`'s inertia, leaving the rest in `b`.
fn split(g: &mut Graph, b: &mut Body) -> Moved {
    let z = g.zero();
    if !b.revolute {
        let ibar = std::mem::replace(&mut b.ibar, [z; 6]);
        return Moved {
            mass: z,
            h: [z; 3],
            ibar,
        };
    }
    let mass = std::mem::replace(&mut b.mass, z);
    if let Some((k, _)) = coordinate_axis(g, &b.u) {
        // u = ±e_k: move M, MZ_k and a = I_cc (c the next-but-one axis) on both axes ⊥ u.
        let (i1, c) = ((k + 1) % 3, (k + 2) % 3);
        let mut h = [z; 3];
        h[k] = std::mem::replace(&mut b.h[k], z);
        let a = std::mem::replace(&mut b.ibar[c], z);
        let mut ibar = [z; 6];
        ibar[i1] = a;
        ibar[c] = a;
        b.ibar[i1] = g.sub(b.ibar[i1], a);
        return Moved { mass, h, ibar };
    }
    let u = b.u;
    let s = algebra::dot(g, &u, &b.h);
    let h = algebra::scale(g, u, s);
    b.h = algebra::sub(g, b.h, h);
    let a = match perpendicular(g, &u) {
        Some(w) => {
            let iw = algebra::sym_mul_v(g, &b.ibar, w);
            algebra::dot(g, &w, &iw)
        }
        None => z,
    };
    // a (1 − u uᵀ)
    let mut ibar = [z; 6];
    for i in 0..3 {
        for j in i..3 {
            let uu = g.mul(u[i], u[j]);
            let d = if i == j {
                g.sum_terms(1.0, [(uu, -1.0)])
            } else {
                g.neg(uu)
            };
            let k = sym_index(i, j);
            ibar[k] = g.mul(a, d);
            b.ibar[k] = g.sub(b.ibar[k], ibar[k]);
        }
    }
    Moved { mass, h, ibar }
}

/// A constant unit vector `⊥ u` for a constant axis `u`: `u × e_{k+1}` normalised, `k` the
/// largest component of `u` (so the cross product is far from zero).
fn perpendicular(g: &mut Graph, u: &V3) -> Option<V3> {
    let c: Vec<f64> = u.iter().map(|&x| g.as_const(x)).collect::<Option<_>>()?;
    let k = (0..3).max_by(|&a, &b| c[a].abs().total_cmp(&c[b].abs()))?;
    let mut e = [0.0; 3];
    e[(k + 1) % 3] = 1.0;
    let w = [
        c[1] * e[2] - c[2] * e[1],
        c[2] * e[0] - c[0] * e[2],
        c[0] * e[1] - c[1] * e[0],
    ];
    let n = w.iter().map(|x| x * x).sum::<f64>().sqrt();
    (n > 1e-6).then(|| w.map(|x| g.num(x / n)))
}

/// Names of the ten inertial values of a body (in its motion frame), in the order
/// [`BaseParameter::component`] and the regressor symbols use.
pub const INERTIAL_NAMES: [&str; 10] = ["M", "MX", "MY", "MZ", "XX", "YY", "ZZ", "XY", "XZ", "YZ"];

pub(super) fn inertial_values(b: &Body) -> [Id; 10] {
    let (h, i) = (b.h, b.ibar);
    [b.mass, h[0], h[1], h[2], i[0], i[1], i[2], i[3], i[4], i[5]]
}

pub(super) fn set_inertial_values(b: &mut Body, v: [Id; 10]) {
    b.mass = v[0];
    b.h = [v[1], v[2], v[3]];
    b.ibar = [v[4], v[5], v[6], v[7], v[8], v[9]];
}

/// One base parameter: a grouped inertial value of one body.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BaseParameter {
    /// The joint whose body holds it.
    pub joint: usize,
    /// Index into [`INERTIAL_NAMES`].
    pub component: usize,
    /// The standard inertial values `(joint, component)` it combines (with coefficients that
    /// depend on the geometry only).
    pub combines: Vec<(usize, usize)>,
    /// Its expression in the standard values' symbols (in [`torque_in_inertial_symbols`]'s graph).
    pub value: Id,
}

/// A joint tree's torques over fresh symbols for the inertial values: see
/// [`torque_in_inertial_symbols`].
#[derive(Clone, Debug)]
pub struct InertialTorque {
    pub tau: Vec<Id>,
    /// `Sym::Param(standard + 10 j + c)` is the standard value `c` (of [`INERTIAL_NAMES`]) of the
    /// body of joint `j`, in its motion frame.
    pub standard: u32,
    /// `Sym::Param(grouped + 10 j + c)` is its grouped value, when the torques are over those.
    pub grouped: u32,
    /// Each grouped value that is not structurally zero, with the standard values it combines.
    pub values: Vec<BaseParameter>,
}

fn param_index(p: &Sym, start: u32, n: usize) -> Option<(usize, usize)> {
    match *p {
        Sym::Param(k) if k >= start && ((k - start) as usize) < 10 * n => {
            let k = (k - start) as usize;
            Some((k / 10, k % 10))
        }
        _ => None,
    }
}

/// The symbols of `start`'s block that `roots` reach, sorted.
fn reached(g: &Graph, roots: &[Id], start: u32, n: usize) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = g
        .reachable(roots)
        .into_iter()
        .filter_map(|id| match g.node(id) {
            Node::Sym(s) => param_index(s, start, n),
            _ => None,
        })
        .collect();
    out.sort_unstable();
    out
}

/// The joint torques `τ(q, q̇, q̈)` of a joint tree with general inertias: every link's ten
/// standard inertial values (in its joint's motion frame) are fresh symbols, the model's own
/// parameters stay `Sym::Param(i)`. With `grouped`, the bodies are grouped into base parameters
/// and each grouped value that is not structurally zero becomes a fresh symbol in turn, so `τ`
/// is over those. `τ` is linear in the fresh symbols: its derivatives are the columns of the
/// inertial regressor (standard or grouped).
pub fn torque_in_inertial_symbols(model: &Model, g: &mut Graph, grouped: bool) -> InertialTorque {
    let n = model.dof();
    let idx = |i: usize| u32::try_from(i).expect("internal compiler error: too many joints");
    let inp = Inputs {
        params: (0..model.params.len())
            .map(|i| g.sym(Sym::Param(idx(i))))
            .collect(),
        q: (0..n).map(|i| g.sym(Sym::Q(idx(i)))).collect(),
        qd: (0..n).map(|i| g.sym(Sym::Qd(idx(i)))).collect(),
        qdd: (0..n).map(|i| g.sym(Sym::Qdd(idx(i)))).collect(),
    };
    let standard = idx(model.params.len());
    let grouped_start = standard + idx(10 * n);
    let (mut bs, _) = bodies(model, g, &inp);
    for (j, b) in bs.iter_mut().enumerate() {
        if model.joints[j].link.is_some() {
            let v = std::array::from_fn(|c| g.sym(Sym::Param(standard + idx(10 * j + c))));
            set_inertial_values(b, v);
        }
    }
    let (mut bs, _) = group(g, bs, &model.order, grouped);
    let mut values = Vec::new();
    if grouped {
        for (j, b) in bs.iter_mut().enumerate() {
            let mut v = inertial_values(b);
            for (c, x) in v.iter_mut().enumerate() {
                if !g.is_zero(*x) {
                    let combines = reached(g, &[*x], standard, n);
                    values.push(BaseParameter {
                        joint: j,
                        component: c,
                        combines,
                        value: *x,
                    });
                    *x = g.sym(Sym::Param(grouped_start + idx(10 * j + c)));
                }
            }
            set_inertial_values(b, v);
        }
    }
    let gravity = expr3(g, &model.gravity, &inp.params);
    let tau =
        super::newton_euler::newton_euler(g, &bs, &model.order, &inp.qd, &inp.qdd, Some(gravity));
    InertialTorque {
        tau,
        standard,
        grouped: grouped_start,
        values,
    }
}

/// The base parameters of a joint tree: the grouped inertial values (of general inertias) that
/// are not structurally zero and reach `τ` (hence `M`, `C` and `G`). Their number is `b`.
pub fn base_parameters(model: &Model) -> Vec<BaseParameter> {
    let mut g = Graph::new();
    let t = torque_in_inertial_symbols(model, &mut g, true);
    let used = reached(&g, &t.tau, t.grouped, model.dof());
    t.values
        .into_iter()
        .filter(|p| used.binary_search(&(p.joint, p.component)).is_ok())
        .collect()
}
