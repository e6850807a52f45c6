//! Stage 4c: parameter time. With run-time parameters, the work that depends only on parameters
//! (the inertias moved to the motion frames, `m·c` products, the constant parts of sums) is
//! taken out of every call-time function and computed once, when the parameters are set.
//!
//! The pass rewrites the roots of [`Quantities`] so that parameter-only work is grouped:
//! - in a product `c·Π bᵢ^eᵢ` the parameter-only factors and the coefficient become one factor;
//! - in a sum `c + Σ kᵢtᵢ` the parameter-only terms and the constant become one term;
//! - a mixed term `k·(P·X)` of a sum with `|k| ≠ 1` becomes `(|k|·P)·X`, the sign staying in the
//!   sum (where it is a subtraction, free);
//! - terms of a sum with the same call-time part are collected: `P₁·X + k·X + P₂·X` becomes
//!   `(P₁ + k + P₂)·X` (like terms with symbolic coefficients, which the canonical form keeps
//!   apart);
//! - every parameter-only non-leaf node that call-time code reads becomes an atom
//!   [`Sym::Prepared`]`(k)`, defined by `defs[k]`.
//!
//! Bare parameters and constants stay leaves. Atoms are what keep the grouping: the smart
//! constructors flatten products into products and sums into sums, so `0.5·m2·c2z` would be
//! merged back into `0.5·m2·c2z·x`; a symbol is never flattened. Nodes that do not depend on a
//! parameter are kept as they are, so with baked parameters the pass changes nothing.

use crate::dynamics::Quantities;
use crate::expr::{Graph, Id, Node, Sym};
use std::collections::{BTreeMap, HashMap};

/// The parameter-time values: `defs[k]` is the parameter-only node behind `Sym::Prepared(k)`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Prepared {
    pub defs: Vec<Id>,
}

/// Rewrites every root of `qs` (see the module docs) and returns the prepared definitions. A
/// fold fault while rebuilding (an overflow only a regrouping of constants could create) keeps
/// the quantities as they were, with nothing prepared.
pub fn prepare(g: &mut Graph, qs: &mut Quantities) -> Prepared {
    let mut roots = Vec::new();
    for_each_root(qs, &mut |id| roots.push(*id));
    let had_fault = g.fold_fault().is_some();
    let (new, prepared) = rewrite(g, &roots);
    if !had_fault && g.take_fold_fault().is_some() {
        return Prepared::default();
    }
    let mut it = new.into_iter();
    for_each_root(qs, &mut |id| {
        *id = it.next().expect("one new root per root")
    });
    prepared
}

/// Calls `f` on every root of `qs`, in a fixed order. The destructuring is exhaustive so that a
/// new field of [`Quantities`] cannot be forgotten here.
pub fn for_each_root(qs: &mut Quantities, f: &mut dyn FnMut(&mut Id)) {
    let Quantities {
        dof: _,
        mass_matrix,
        mass_matrix_dot,
        coriolis_matrix,
        coriolis_vector,
        gravity,
        friction,
        inverse_dynamics,
        kinetic_energy,
        potential_energy,
        frames,
        tasks,
        constraints,
        forward_dynamics,
    } = qs;
    for m in [mass_matrix, mass_matrix_dot, coriolis_matrix] {
        m.iter_mut().flatten().for_each(&mut *f);
    }
    for v in [coriolis_vector, gravity, friction, inverse_dynamics] {
        v.iter_mut().for_each(&mut *f);
    }
    f(kinetic_energy);
    f(potential_energy);
    for fr in frames {
        fr.rotation.iter_mut().flatten().for_each(&mut *f);
        fr.position.iter_mut().for_each(&mut *f);
        fr.jacobian.iter_mut().flatten().for_each(&mut *f);
    }
    for t in tasks {
        t.value.iter_mut().for_each(&mut *f);
        if let Some((_, r)) = &mut t.orientation {
            r.iter_mut().flatten().for_each(&mut *f);
        }
        t.jacobian.iter_mut().flatten().for_each(&mut *f);
        t.jacobian_dot.iter_mut().flatten().for_each(&mut *f);
        t.jacobian_dot_qd.iter_mut().for_each(&mut *f);
    }
    if let Some(c) = constraints {
        c.phi.iter_mut().for_each(&mut *f);
        c.jacobian.iter_mut().flatten().for_each(&mut *f);
        c.bias.iter_mut().for_each(&mut *f);
        c.reduced_map.iter_mut().flatten().for_each(&mut *f);
        c.reduced_map_dot.iter_mut().flatten().for_each(&mut *f);
        f(&mut c.det);
        f(&mut c.det_scale);
        for (_, y, rate) in &mut c.outputs {
            f(y);
            f(rate);
        }
        c.applied.iter_mut().for_each(&mut *f);
        for st in &mut c.closed_form {
            st.candidates.iter_mut().for_each(&mut *f);
            f(&mut st.ratio);
            f(&mut st.scale);
        }
        c.reduced_inertia.iter_mut().flatten().for_each(&mut *f);
        c.n1.iter_mut().flatten().for_each(&mut *f);
        c.reduced_gravity.iter_mut().for_each(&mut *f);
    }
    if let Some(fd) = forward_dynamics {
        fd.qdd.iter_mut().for_each(&mut *f);
        fd.pivots.iter_mut().for_each(|p| f(&mut p.1));
        fd.inverse_mass_matrix
            .iter_mut()
            .flatten()
            .for_each(&mut *f);
        fd.inverse_pivots.iter_mut().for_each(|p| f(&mut p.1));
    }
}

/// What a node depends on.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
enum Kind {
    /// A constant or a symbol.
    Leaf,
    /// Depends on parameters only (and constants): computed at parameter time.
    Param,
    /// Depends on a call-time symbol and no parameter: left alone.
    Fixed,
    /// Depends on a call-time symbol and a parameter: rebuilt.
    Mixed,
}

/// Dependence flags of the original nodes (the pass only asks about those).
struct Deps {
    /// Per node index, bit 0: depends on a parameter; bit 1: on a call-time symbol.
    bits: Vec<u8>,
}

impl Deps {
    /// Flags of every node in `order` (the reachable nodes, ascending).
    fn new(g: &Graph, order: &[Id]) -> Deps {
        let mut bits = vec![0u8; g.len()];
        for &id in order {
            bits[id.index()] = match g.node(id) {
                Node::Const(_) => 0,
                Node::Sym(Sym::Param(_)) => 1,
                Node::Sym(_) => 2,
                n => n.children().iter().fold(0, |b, c| b | bits[c.index()]),
            };
        }
        Deps { bits }
    }

    fn kind(&self, g: &Graph, id: Id) -> Kind {
        if matches!(g.node(id), Node::Const(_) | Node::Sym(_)) {
            return Kind::Leaf;
        }
        match self.bits[id.index()] {
            0 | 1 => Kind::Param,
            2 => Kind::Fixed,
            _ => Kind::Mixed,
        }
    }

    /// A parameter-only node or a bare parameter: goes into a parameter-time group.
    fn param_like(&self, id: Id) -> bool {
        self.bits[id.index()] == 1
    }
}

/// Rewrites `roots` (any nodes of `g`) and returns the new roots and the prepared definitions.
pub fn rewrite(g: &mut Graph, roots: &[Id]) -> (Vec<Id>, Prepared) {
    let order = g.reachable(roots);
    let deps = Deps::new(g, &order);
    // Phase 1, parents before children: which mixed nodes are read as themselves. A product
    // term whose coefficient moves into its parameter group is not (only its factors are).
    let mut needed = vec![false; g.len()];
    for &r in roots {
        needed[r.index()] = true;
    }
    for &id in order.iter().rev() {
        if !needed[id.index()] || deps.kind(g, id) != Kind::Mixed {
            continue;
        }
        match g.node(id).clone() {
            Node::Add(_, ts) => {
                for term in plan_sum(g, &deps, &ts) {
                    match term {
                        SumTerm::Param(..) => {}
                        SumTerm::Whole(t, _) => needed[t.index()] = true,
                        SumTerm::Split(_, vf) => vf.iter().for_each(|f| needed[f.0.index()] = true),
                    }
                }
            }
            n => n.children().iter().for_each(|c| needed[c.index()] = true),
        }
    }
    // Phase 2, children before parents: rebuild the needed mixed nodes.
    let mut rw = Rewriter {
        new: HashMap::new(),
        atoms: HashMap::new(),
        defs: Vec::new(),
    };
    for &id in &order {
        if needed[id.index()] && deps.kind(g, id) == Kind::Mixed {
            let n = rw.rebuild(g, &deps, id);
            rw.new.insert(id, n);
        }
    }
    let new = roots.iter().map(|&r| rw.read(g, &deps, r)).collect();
    (new, Prepared { defs: rw.defs })
}

/// How one term (or group of terms) of a mixed sum is rebuilt.
enum SumTerm {
    /// `k·t` with `t` parameter-like: into the sum's parameter group.
    Param(Id, f64),
    /// `k·t` with `t` read as itself.
    Whole(Id, f64),
    /// `(Σ kᵢ·Pᵢ)·X`: the parameter-like factors `Pᵢ` (empty for a numeric `kᵢ`) with their
    /// coefficients, and the call-time factors `X` they share.
    Split(Vec<(f64, Factors)>, Factors),
}

type Factors = Vec<(Id, i32)>;

/// The plan for the terms of a mixed sum, in a fixed order (phase 1 and 2 must agree).
fn plan_sum(g: &Graph, deps: &Deps, ts: &[(Id, crate::expr::Num)]) -> Vec<SumTerm> {
    let mut out = Vec::new();
    // call-time factors → (coefficient, parameter-like factors, the term) with that part
    let mut groups: BTreeMap<Factors, Vec<(f64, Factors, Id)>> = BTreeMap::new();
    for &(t, k) in ts {
        let k = k.get();
        if deps.param_like(t) {
            out.push(SumTerm::Param(t, k));
            continue;
        }
        let (pf, vf): (Factors, Factors) = match g.node(t) {
            Node::Mul(_, fs) => fs.iter().partition(|f| deps.param_like(f.0)),
            _ => (Vec::new(), vec![(t, 1)]),
        };
        groups.entry(vf).or_default().push((k, pf, t));
    }
    for (vf, mut terms) in groups {
        if terms.len() == 1 {
            let (k, pf, t) = terms.pop().expect("one term");
            // `k·(P·X)` with |k| ≠ 1 moves |k| into P; otherwise the term stays whole.
            if k.abs() != 1.0 && !pf.is_empty() {
                out.push(SumTerm::Split(vec![(k, pf)], vf));
            } else {
                out.push(SumTerm::Whole(t, k));
            }
        } else {
            out.push(SumTerm::Split(
                terms.into_iter().map(|(k, pf, _)| (k, pf)).collect(),
                vf,
            ));
        }
    }
    out
}

struct Rewriter {
    /// Rebuilt mixed nodes.
    new: HashMap<Id, Id>,
    /// Parameter-only node → its atom.
    atoms: HashMap<Id, Id>,
    defs: Vec<Id>,
}

impl Rewriter {
    /// How call-time code reads `id`: leaves and parameter-free nodes as they are, parameter-only
    /// nodes as atoms, mixed nodes rebuilt.
    fn read(&mut self, g: &mut Graph, deps: &Deps, id: Id) -> Id {
        match deps.kind(g, id) {
            Kind::Leaf | Kind::Fixed => id,
            Kind::Param => self.atom(g, id),
            Kind::Mixed => self.new[&id],
        }
    }

    /// The atom of a parameter-only node (a leaf stays itself).
    fn atom(&mut self, g: &mut Graph, id: Id) -> Id {
        if matches!(g.node(id), Node::Const(_) | Node::Sym(_)) {
            return id;
        }
        if let Some(&a) = self.atoms.get(&id) {
            return a;
        }
        let k = u32::try_from(self.defs.len())
            .expect("internal compiler error: more than 2^32 prepared values");
        self.defs.push(id);
        let a = g.sym(Sym::Prepared(k));
        self.atoms.insert(id, a);
        a
    }

    /// `c·Π` of the parameter-like factors as one factor, the call-time factors read.
    fn product(&mut self, g: &mut Graph, deps: &Deps, c: f64, fs: &[(Id, i32)]) -> Id {
        let (mut pf, mut vf) = (Vec::new(), Vec::new());
        for &(b, e) in fs {
            if deps.param_like(b) {
                pf.push((b, e));
            } else {
                vf.push((self.read(g, deps, b), e));
            }
        }
        if pf.is_empty() {
            return g.product(c, vf);
        }
        let group = g.product(c, pf);
        let group = self.atom(g, group);
        vf.push((group, 1));
        g.product(1.0, vf)
    }

    fn rebuild(&mut self, g: &mut Graph, deps: &Deps, id: Id) -> Id {
        match g.node(id).clone() {
            Node::Mul(c, fs) => self.product(g, deps, c.get(), &fs),
            Node::Add(c, ts) => {
                let (mut pt, mut vt) = (Vec::new(), Vec::new());
                for term in plan_sum(g, deps, &ts) {
                    match term {
                        SumTerm::Param(t, k) => pt.push((t, k)),
                        SumTerm::Whole(t, k) => vt.push((self.read(g, deps, t), k)),
                        SumTerm::Split(parts, vf) => {
                            let parts: Vec<(Id, f64)> = parts
                                .into_iter()
                                .map(|(k, pf)| (g.product(k, pf), 1.0))
                                .collect();
                            let group = g.sum_terms(0.0, parts);
                            let (a, sign) = self.signed_atom(g, group);
                            let mut fs: Factors = vf
                                .iter()
                                .map(|&(b, e)| (self.read(g, deps, b), e))
                                .collect();
                            fs.push((a, 1));
                            vt.push((g.product(1.0, fs), sign));
                        }
                    }
                }
                if !pt.is_empty() || c.get() != 0.0 {
                    let group = g.sum_terms(c.get(), pt);
                    vt.push(self.signed_atom(g, group));
                }
                g.sum_terms(0.0, vt)
            }
            Node::Call(f, a) => {
                let a = self.read(g, deps, a);
                g.call(f, a)
            }
            Node::Atan2(y, x) => {
                let (y, x) = (self.read(g, deps, y), self.read(g, deps, x));
                g.atan2(y, x)
            }
            Node::Pow(a, b) => {
                let (a, b) = (self.read(g, deps, a), self.read(g, deps, b));
                g.pow(a, b)
            }
            Node::Const(_) | Node::Sym(_) => id,
        }
    }

    /// A parameter group as a sum term, the sign outside: `−k·P` is `k·P` with coefficient −1,
    /// so `P` and `−P` share one prepared value.
    fn signed_atom(&mut self, g: &mut Graph, group: Id) -> (Id, f64) {
        if let Node::Mul(c, fs) = g.node(group).clone() {
            if c.get() < 0.0 {
                let pos = g.product(-c.get(), fs.iter().copied());
                return (self.atom(g, pos), -1.0);
            }
        }
        (self.atom(g, group), 1.0)
    }
}

#[cfg(test)]
mod tests;
