//! The dynamic regressor (issue 12): `τ = Y(q, q̇, q̈) π` in the standard parameters and the
//! Slotine–Li base regressor `Y_b(q, q̇, q̇_r, q̈_r) π_b = M q̈_r + C(q, q̇) q̇_r + G + F(q̇)`.
//!
//! Everything lives on a graph of its own (the regressor is not one of the [`super::Quantities`]
//! that the checks and parameter time rewrite). The inertias are fresh symbols: every link's ten
//! **standard parameters** `π_l = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]`,
//! about the origin of the link frame in which the model file gives the link's `com` and
//! `inertia` (DH frame `i` for standard and modified DH, the URDF link frame = joint frame for
//! `origin`/URDF placements; Pinocchio's `toDynamicParameters` for URDF models), are
//! `Sym::Param(pi_start + k)`. They are moved once into the joint's motion frame
//! (`crba::inertia_through` with the joint's `after` pose, linear in `π_l`), the customised
//! Newton–Euler runs on those bodies, and each column of `Y` is the exact derivative
//! `∂τ/∂π_k` (τ is linear in `π`). Friction adds `q̇_i` and `sign(q̇_i)` columns.
//!
//! **Base parameters**: the same bodies are grouped (`grouping::group`, Gautier–Khalil, exact:
//! each moved part leaves the Lagrangian unchanged) and every grouped value that is not
//! structurally zero becomes a fresh symbol `β`; its expression in `π` (linear, coefficients
//! from the geometry) is the map `π → π_b`. A `β` that reaches no column of `Y_b` is dropped, so
//! `b` counts what the dynamics can see; the tests check it against the rank of `Y_b` stacked
//! at random states.
//!
//! **Slotine–Li form**: the Christoffel `C(q, q̇) q̇_r` is the symmetric bilinear form `Γ(q̇, q̇_r)`
//! whose quadratic form is `C(q, v) v = h(v)` (Newton–Euler without gravity and acceleration),
//! so by polarization `Γ(v, w) = h((v + w)/2) − h((v − w)/2)`. Hence
//! `Y_b π_b = NE(q, (q̇ + q̇_r)/2, q̈_r, g) − NE(q, (q̇ − q̇_r)/2, 0, 0) + F(q̇)`: two recursions,
//! exact, and `q̇_r = q̇, q̈_r = q̈` gives `τ`. In the generated code `q̇_r` is `Sym::Input(i)` and
//! `q̈_r` is `Sym::Qdd(i)` (the function has no `q̈` of its own).
//!
//! **Floating bases**: `τ` has the six base rows `[force; moment]` (base frame) first, and `π`
//! begins with the root body's ten standard parameters (about the base frame origin, in the
//! base frame). Grouping moves the invariant parts of the root's children into the root, which
//! moves nothing further. `Y_b π_b = M v̇_r + C(q, v) v_r + G` with the *recursive* `C`
//! (`super::slotine_li`: the one generated as `CoriolisMatrix`, `Ṁ − 2C` skew), not the
//! polarization, whose symmetric `C` is not skew-compatible for the base's quasi-velocities.
//! Fixed bases keep the polarization form: there both are the same Christoffel `C` (tested on
//! random trees), and their generated code and snapshots stay as they are.

use super::algebra::{self, Sym3};
use super::bodies::{bodies, expr3, Body, Inputs};
use super::crba::inertia_through;
use super::grouping::{self, INERTIAL_NAMES};
use super::root::{self, Root};
use super::slotine_li::{self, RootReference};
use super::{energy, newton_euler};
use crate::expr::{Differentiator, Func, Graph, Id, Sym};
use crate::model::Model;

/// Names of the ten standard parameters of a link, in `π`'s order.
pub const STANDARD_NAMES: [&str; 10] = [
    "m", "mcx", "mcy", "mcz", "ixx", "ixy", "iyy", "ixz", "iyz", "izz",
];

/// One base parameter: a grouped inertial value of one body (in its joint's motion frame), or a
/// friction coefficient.
#[derive(Clone, Debug)]
pub struct BaseParam {
    /// E.g. `q2:XX` (joint `q2`'s body, [`INERTIAL_NAMES`]) or `q2:fv`.
    pub name: String,
    /// Its expression in the standard symbols `Sym::Param(pi_start + k)` and the model's
    /// parameters (linear in the former).
    pub value: Id,
    /// `(k, ∂β/∂π_k)` for every standard parameter it combines (coefficients parameter-only).
    pub combines: Vec<(usize, Id)>,
}

/// The model's own fields behind one standard block (for building a model back from `π`).
#[derive(Clone, Debug)]
pub struct LinkFields {
    pub name: String,
    /// Index of the block's first standard parameter.
    pub start: usize,
    /// `[m, c_x, c_y, c_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]` (link frame, about the COM) as
    /// expressions of the model's parameters; for a friction block, `[f_v, f_c]` of one joint.
    pub fields: Vec<Id>,
    pub friction: bool,
}

/// Everything the regressor impls emit, on [`Regressors::graph`].
#[derive(Debug)]
pub struct Regressors {
    pub graph: Graph,
    pub dof: usize,
    /// `Sym::Param(pi_start + k)` is `π_k`.
    pub pi_start: u32,
    pub standard_names: Vec<String>,
    /// `π` as expressions of the model's parameters.
    pub standard_values: Vec<Id>,
    /// `Y` (n × p) over `q`, `q̇`, `q̈` and the model's parameters.
    pub standard: Vec<Vec<Id>>,
    pub base: Vec<BaseParam>,
    /// `Y_b` (n × b) over `q`, `q̇`, `q̇_r = Sym::Input(i)`, `q̈_r = Sym::Qdd(i)`.
    pub base_regressor: Vec<Vec<Id>>,
    /// The base regressor of `C(q, q̇) q̇ + G(q)` (n × b; friction columns zero).
    pub coriolis_gravity: Vec<Vec<Id>>,
    /// `φ(q, q̇)` with `φ π_b = T + V` up to a parameter-only constant (the potential energy of
    /// the parts grouped into the fixed base).
    pub energy: Vec<Id>,
    pub links: Vec<LinkFields>,
    /// Whether the model-file values of every link obey the triangle inequality (if not, the
    /// model was accepted under `checks: { triangle_inequality: warn }` and so is a `π` that
    /// violates it).
    pub triangle: bool,
}

/// Whether any joint has a friction coefficient that is not the constant 0.
fn has_friction(model: &Model, g: &mut Graph, params: &[Id]) -> bool {
    model.joints.iter().any(|j| {
        let v = j.viscous.to_dag(g, params);
        let c = j.coulomb.to_dag(g, params);
        !g.is_zero(v) || !g.is_zero(c)
    })
}

/// Bodies whose link inertias are the standard symbols, moved into the motion frames (the
/// root's, if any, are the first ten: see [`symbolic_root`]).
fn symbolic_bodies(model: &Model, g: &mut Graph, inp: &Inputs, pi_start: u32) -> Vec<Body> {
    let (mut bs, afters) = bodies(model, g, inp);
    let mut k = pi_start + if model.floating.is_some() { 10 } else { 0 };
    for (j, b) in bs.iter_mut().enumerate() {
        if model.joints[j].link.is_none() {
            continue;
        }
        let s: Vec<Id> = (0..10).map(|c| g.sym(Sym::Param(k + c))).collect();
        k += 10;
        let h = [s[1], s[2], s[3]];
        // [xx, yy, zz, xy, xz, yz] from π's [xx, xy, yy, xz, yz, zz]
        let ibar: Sym3 = [s[4], s[6], s[9], s[5], s[7], s[8]];
        let (ra, pa) = &afters[j];
        let (h_m, i_m) = inertia_through(g, &algebra::transpose(ra), *pa, s[0], h, &ibar);
        b.mass = s[0];
        b.h = h_m;
        b.ibar = i_m;
    }
    bs
}

/// The floating root with its inertia the standard symbols `π_0..10` (base frame, about its
/// origin: the root link's own frame).
fn symbolic_root(model: &Model, g: &mut Graph, inp: &Inputs, pi_start: u32) -> Option<Root> {
    let mut r = root::root(model, g, &inp.params)?;
    let s: Vec<Id> = (0..10).map(|c| g.sym(Sym::Param(pi_start + c))).collect();
    r.mass = s[0];
    r.h = [s[1], s[2], s[3]];
    r.ibar = [s[4], s[6], s[9], s[5], s[7], s[8]];
    Some(r)
}

/// The Jacobian `∂roots_i/∂syms_k`.
fn jacobian(g: &mut Graph, d: &mut Differentiator, roots: &[Id], syms: &[Sym]) -> Vec<Vec<Id>> {
    roots
        .iter()
        .map(|&r| syms.iter().map(|&s| d.diff(g, r, s)).collect())
        .collect()
}

/// Derives the regressors of a joint tree on a fixed or floating base (`None` for a
/// closed-chain mechanism and for mimic joints, which it does not reduce).
pub fn derive(model: &Model, bake_parameters: bool) -> Option<Regressors> {
    if model.mechanism.is_some() || model.joints.is_empty() || model.has_mimic() {
        return None;
    }
    let n = model.joints.len();
    // A floating base's pose and twist come first: joint `j` is `q[7 + j]`, `v[6 + j]`.
    let (oq, off) = match model.floating {
        Some(_) => (root::BASE_NQ, root::BASE_NV),
        None => (0, 0),
    };
    let nv = n + off;
    let mut g = Graph::new();
    let idx = |i: usize| u32::try_from(i).expect("internal compiler error: too many joints");
    let params: Vec<Id> = model
        .params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if bake_parameters {
                g.num(p.default)
            } else {
                g.sym(Sym::Param(idx(i)))
            }
        })
        .collect();
    let inp = Inputs {
        q: (0..n).map(|i| g.sym(Sym::Q(idx(oq + i)))).collect(),
        qd: (0..n).map(|i| g.sym(Sym::Qd(idx(off + i)))).collect(),
        qdd: (0..n).map(|i| g.sym(Sym::Qdd(idx(off + i)))).collect(),
        params,
    };
    let pi_start = idx(model.params.len());
    let friction = has_friction(model, &mut g, &inp.params);

    // π, its names and the model fields behind it.
    let (mut standard_names, mut standard_values, mut links) = (Vec::new(), Vec::new(), Vec::new());
    let mut triangle = true;
    let links_in_order = model
        .floating
        .iter()
        .chain(model.joints.iter().filter_map(|j| j.link.as_ref()));
    for l in links_in_order {
        let m = l.mass.to_dag(&mut g, &inp.params);
        let c = expr3(&mut g, &l.com, &inp.params);
        let ic: Vec<Id> = l
            .inertia
            .iter()
            .map(|e| e.to_dag(&mut g, &inp.params))
            .collect();
        let h = algebra::scale(&mut g, c, m);
        let cc = algebra::dot(&mut g, &c, &c);
        // Ī = I_c + m (|c|² 1 − c cᵀ), [xx, yy, zz, xy, xz, yz]
        let mut ibar = [g.zero(); 6];
        for (k, (a, b)) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
            .into_iter()
            .enumerate()
        {
            let ab = g.mul(c[a], c[b]);
            let shift = if a == b { g.sub(cc, ab) } else { g.neg(ab) };
            let shift = g.mul(m, shift);
            ibar[k] = g.add(ic[k], shift);
        }
        links.push(LinkFields {
            name: l.name.clone(),
            start: standard_values.len(),
            fields: [
                m, c[0], c[1], c[2], ic[0], ic[1], ic[2], ic[3], ic[4], ic[5],
            ]
            .to_vec(),
            friction: false,
        });
        standard_values.extend([
            m, h[0], h[1], h[2], ibar[0], ibar[3], ibar[1], ibar[4], ibar[5], ibar[2],
        ]);
        standard_names.extend(STANDARD_NAMES.iter().map(|s| format!("{}.{s}", l.name)));
        let v: Vec<f64> = l.inertia.iter().map(|e| e.eval(&defaults(model))).collect();
        triangle &= obeys_triangle(&v);
    }
    let n_inertial = standard_values.len();
    if friction {
        let mut fcs = Vec::new();
        for (i, j) in model.joints.iter().enumerate() {
            let fv = j.viscous.to_dag(&mut g, &inp.params);
            let fc = j.coulomb.to_dag(&mut g, &inp.params);
            // `start` is f_v's index; f_c's is `start + n`.
            links.push(LinkFields {
                name: j.name.clone(),
                start: n_inertial + i,
                fields: vec![fv, fc],
                friction: true,
            });
            standard_values.push(fv);
            standard_names.push(format!("{}.fv", j.name));
            fcs.push(fc);
        }
        standard_values.extend(fcs);
        standard_names.extend(model.joints.iter().map(|j| format!("{}.fc", j.name)));
    }
    let pi_syms: Vec<Sym> = (0..n_inertial)
        .map(|k| Sym::Param(pi_start + idx(k)))
        .collect();
    let gravity = expr3(&mut g, &model.gravity, &inp.params);
    let mut d = Differentiator::new();

    // Standard regressor.
    let bs = symbolic_bodies(model, &mut g, &inp, pi_start);
    let rt = symbolic_root(model, &mut g, &inp, pi_start);
    let tau = newton_euler::newton_euler_root(
        &mut g,
        &bs,
        &model.order,
        &inp.qd,
        &inp.qdd,
        Some(gravity),
        rt.as_ref(),
    );
    let mut standard = jacobian(&mut g, &mut d, &tau, &pi_syms);
    let fric_cols = |g: &mut Graph, i: usize| -> [Vec<Id>; 2] {
        let z = g.zero();
        let mut v = vec![z; nv];
        let mut c = vec![z; nv];
        v[off + i] = inp.qd[i];
        c[off + i] = g.call(Func::Sign, inp.qd[i]);
        [v, c]
    };
    let friction_cols: Vec<[Vec<Id>; 2]> = if friction {
        (0..n).map(|i| fric_cols(&mut g, i)).collect()
    } else {
        Vec::new()
    };
    let append_friction = |rows: &mut Vec<Vec<Id>>, zero: Option<Id>| {
        for kind in 0..2 {
            for cols in &friction_cols {
                for (i, r) in rows.iter_mut().enumerate() {
                    r.push(zero.unwrap_or(cols[kind][i]));
                }
            }
        }
    };
    append_friction(&mut standard, None);

    // Grouped bodies over fresh β symbols.
    // Grouped bodies over fresh β symbols (the root's, if any, as body `n`).
    let bs = symbolic_bodies(model, &mut g, &inp, pi_start);
    let mut rt = symbolic_root(model, &mut g, &inp, pi_start);
    let (mut bs, _) = grouping::group_root(&mut g, bs, &model.order, true, rt.as_mut());
    let beta_start = pi_start + idx(n_inertial);
    let mut candidates = Vec::new();
    let mut values: Vec<[Id; 10]> = bs.iter().map(grouping::inertial_values).collect();
    if let Some(r) = &rt {
        let (h, i) = (r.h, r.ibar);
        values.push([r.mass, h[0], h[1], h[2], i[0], i[1], i[2], i[3], i[4], i[5]]);
    }
    for (j, v) in values.iter_mut().enumerate() {
        for (c, x) in v.iter_mut().enumerate() {
            if !g.is_zero(*x) {
                let s = Sym::Param(beta_start + idx(10 * j + c));
                candidates.push((j, c, *x, s));
                *x = g.sym(s);
            }
        }
    }
    for (b, v) in bs.iter_mut().zip(&values) {
        grouping::set_inertial_values(b, *v);
    }
    if let (Some(r), Some(v)) = (rt.as_mut(), values.get(n)) {
        r.mass = v[0];
        r.h = [v[1], v[2], v[3]];
        r.ibar = [v[4], v[5], v[6], v[7], v[8], v[9]];
    }
    let qd_r: Vec<Id> = (0..nv).map(|i| g.sym(Sym::Input(idx(i)))).collect();
    let zeros = vec![g.zero(); n];
    let sl = match &rt {
        Some(r) => {
            // M v̇_r + C(q, v) v_r + G with the recursive C (module doc).
            let reference = RootReference {
                root: r,
                w: ([qd_r[3], qd_r[4], qd_r[5]], [qd_r[0], qd_r[1], qd_r[2]]),
                a: (r.wd, r.vd),
            };
            slotine_li::reference_torques(
                &mut g,
                &bs,
                &model.order,
                (&inp.qd, &qd_r[off..], &inp.qdd),
                Some(gravity),
                Some(&reference),
            )
        }
        None => {
            let half =
                |g: &mut Graph, a: Id, b: Id, k: f64| g.sum_terms(0.0, [(a, 0.5), (b, 0.5 * k)]);
            let plus: Vec<Id> = (0..n)
                .map(|i| half(&mut g, inp.qd[i], qd_r[i], 1.0))
                .collect();
            let minus: Vec<Id> = (0..n)
                .map(|i| half(&mut g, inp.qd[i], qd_r[i], -1.0))
                .collect();
            let y1 = newton_euler::newton_euler(
                &mut g,
                &bs,
                &model.order,
                &plus,
                &inp.qdd,
                Some(gravity),
            );
            let y2 = newton_euler::newton_euler(&mut g, &bs, &model.order, &minus, &zeros, None);
            y1.iter().zip(&y2).map(|(&a, &b)| g.sub(a, b)).collect()
        }
    };
    let moving = rt.as_ref().map(|r| r.without(&mut g, false));
    let cg = newton_euler::newton_euler_root(
        &mut g,
        &bs,
        &model.order,
        &inp.qd,
        &zeros,
        Some(gravity),
        moving.as_ref(),
    );
    let t = energy::kinetic_root(&mut g, &bs, &model.order, &inp.qd, rt.as_ref());
    let v = energy::potential_root(&mut g, &bs, &model.order, gravity, rt.as_ref());
    let h = g.add(t, v);
    let mut base = Vec::new();
    let mut beta_syms = Vec::new();
    for (j, c, value, s) in candidates {
        let col: Vec<Id> = sl.iter().map(|&r| d.diff(&mut g, r, s)).collect();
        if col.iter().all(|&x| g.is_zero(x)) {
            continue;
        }
        let combines = pi_syms
            .iter()
            .enumerate()
            .filter_map(|(k, &p)| {
                let coef = d.diff(&mut g, value, p);
                (!g.is_zero(coef)).then_some((k, coef))
            })
            .collect();
        let body = model.joints.get(j).map_or("base", |jt| jt.name.as_str());
        base.push(BaseParam {
            name: format!("{body}:{}", INERTIAL_NAMES[c]),
            value,
            combines,
        });
        beta_syms.push(s);
    }
    let mut base_regressor = jacobian(&mut g, &mut d, &sl, &beta_syms);
    let mut coriolis_gravity = jacobian(&mut g, &mut d, &cg, &beta_syms);
    let mut energy: Vec<Id> = beta_syms.iter().map(|&s| d.diff(&mut g, h, s)).collect();
    append_friction(&mut base_regressor, None);
    let z = g.zero();
    append_friction(&mut coriolis_gravity, Some(z));
    if friction {
        energy.extend(std::iter::repeat_n(z, 2 * n));
        let one = g.one();
        for kind in ["fv", "fc"] {
            for (i, j) in model.joints.iter().enumerate() {
                let k = n_inertial + if kind == "fv" { i } else { n + i };
                base.push(BaseParam {
                    name: format!("{}:{kind}", j.name),
                    value: g.sym(Sym::Param(pi_start + idx(k))),
                    combines: vec![(k, one)],
                });
            }
        }
    }
    Some(Regressors {
        graph: g,
        dof: nv,
        pi_start,
        standard_names,
        standard_values,
        standard,
        base,
        base_regressor,
        coriolis_gravity,
        energy,
        links,
        triangle,
    })
}

fn defaults(model: &Model) -> Vec<f64> {
    model.params.iter().map(|p| p.default).collect()
}

/// The triangle inequality of a tensor `[xx, yy, zz, xy, xz, yz]` (principal moments), with the
/// model checks' tolerance.
fn obeys_triangle(v: &[f64]) -> bool {
    let t = [[v[0], v[3], v[4]], [v[3], v[1], v[5]], [v[4], v[5], v[2]]];
    let e = crate::model::inertia::symmetric_eigenvalues(t);
    e[0] + e[1] >= e[2] * (1.0 - 1e-9)
}
