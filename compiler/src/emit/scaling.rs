//! Constant scaling: a temporary may be stored as `t / s` for a constant `s`, its readers
//! multiplying `s` into their own coefficients. That saves a multiplication where the
//! definition's coefficient becomes ±1 and the reader already multiplies by a constant
//! (`t = 3·a; u = 2·t` becomes `u = 6·a`, `t = 2·a·b + 2·c` becomes `t = a·b + c`; a reader
//! `x + 2·t` becomes one fused `mul_add`). The scales are chosen by local search from two
//! starts (no scaling, and every definition's coefficient deferred to its readers); the pass
//! keeps whichever costs less, and never more than the list it was given.

use super::ir::{Ir, Rhs, Val};

/// How a temporary's scale may be chosen.
#[derive(Copy, Clone, PartialEq)]
enum Kind {
    /// Defined by a sum or product, read only by sums and products' numerators.
    Free,
    /// Output, or defined or read otherwise: stored as is.
    Pinned,
}

struct Graph {
    kind: Vec<Kind>,
    def: Vec<Option<usize>>,
    /// Statements reading each temporary (distinct, ascending).
    users: Vec<Vec<usize>>,
}

pub fn run(ir: &mut Ir) {
    let n = ir.next as usize;
    let mut kind = vec![Kind::Pinned; n];
    let mut def = vec![None; n];
    let mut users: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, s) in ir.stmts.iter().enumerate() {
        def[s.dst as usize] = Some(i);
        if matches!(s.rhs, Rhs::Sum { .. } | Rhs::Prod { .. }) {
            kind[s.dst as usize] = Kind::Free;
        }
    }
    for (i, s) in ir.stmts.iter().enumerate() {
        let (plain, pinning): (Vec<Val>, Vec<Val>) = match &s.rhs {
            Rhs::Sum { .. } => (s.rhs.operands(), Vec::new()),
            Rhs::Prod { num, den, .. } => (num.clone(), den.clone()),
            other => (Vec::new(), other.operands()),
        };
        for v in plain {
            if let Val::Tmp(t) = v {
                let u = &mut users[t as usize];
                if u.last() != Some(&i) {
                    u.push(i);
                }
            }
        }
        for v in pinning {
            if let Val::Tmp(t) = v {
                kind[t as usize] = Kind::Pinned;
            }
        }
    }
    for o in &ir.outputs {
        if let Val::Tmp(t) = o {
            kind[*t as usize] = Kind::Pinned;
        }
    }
    let gr = Graph { kind, def, users };
    // A coefficient that is not a normal number as given (a subnormal constant of an extreme
    // model) stays exact: no scaling at all then, since every candidate would still carry it.
    let Some(base) = total(ir, &vec![1.0; n]) else {
        return;
    };
    let mut best: Option<(usize, Vec<f64>)> = None;
    for lazy in [false, true] {
        let mut s = vec![1.0; n];
        if lazy {
            defer(ir, &gr, &mut s);
        }
        improve(ir, &gr, &mut s);
        // Only scales whose every coefficient is a normal number are applied.
        if let Some(c) = total(ir, &s) {
            if c < base && best.as_ref().is_none_or(|b| c < b.0) {
                best = Some((c, s));
            }
        }
    }
    if let Some((_, s)) = best {
        apply(ir, &s);
        alias(ir);
    }
}

/// The coefficients of statement `i` with operand and result scales `s`, or `None` when one
/// would not be a normal number (extreme models: keep the exact form).
fn coefficients(ir: &Ir, s: &[f64], i: usize, own: f64) -> Option<(f64, Vec<f64>)> {
    let st = &ir.stmts[i];
    let sc = |v: &Val| match v {
        Val::Tmp(t) => s[*t as usize],
        _ => 1.0,
    };
    let ok = |k: f64| (k.is_normal() || k == 0.0).then_some(k);
    match &st.rhs {
        Rhs::Sum { c, terms } => {
            let ks = terms
                .iter()
                .map(|t| {
                    let p: f64 = t.fs.iter().map(sc).product();
                    ok(t.k * p / own).filter(|k| *k != 0.0)
                })
                .collect::<Option<Vec<f64>>>()?;
            Some((ok(c / own)?, ks))
        }
        Rhs::Prod { k, num, den } => {
            let p: f64 = num.iter().map(sc).product();
            let q: f64 = den.iter().map(sc).product();
            let k = ok(k * p / q / own).filter(|k| *k != 0.0)?;
            Some((k, Vec::new()))
        }
        _ => Some((0.0, Vec::new())),
    }
}

/// What statement `i` costs (additions and multiplications, as `emit::arithmetic` counts).
fn cost(ir: &Ir, s: &[f64], i: usize) -> Option<usize> {
    let st = &ir.stmts[i];
    let own = s[st.dst as usize];
    let (c, ks) = coefficients(ir, s, i, own)?;
    Some(match &st.rhs {
        Rhs::Sum { terms, .. } => {
            let muls: usize = terms
                .iter()
                .zip(&ks)
                .map(|(t, k)| t.fs.len().saturating_sub(1) + usize::from(k.abs() != 1.0))
                .sum();
            (terms.len() + usize::from(c != 0.0)).saturating_sub(1) + muls
        }
        Rhs::Prod { num, den, .. } => {
            (num.len() + usize::from(c.abs() != 1.0)).saturating_sub(1) + den.len()
        }
        _ => 0,
    })
}

/// The cost of every statement with scales `s`, or `None` if one has a coefficient that is
/// not a normal number.
fn total(ir: &Ir, s: &[f64]) -> Option<usize> {
    (0..ir.stmts.len()).map(|i| cost(ir, s, i)).sum()
}

/// The statements whose cost depends on the scale of `t`.
fn touched(gr: &Graph, t: usize) -> impl Iterator<Item = usize> + '_ {
    gr.def[t].into_iter().chain(gr.users[t].iter().copied())
}

/// Scales worth trying for `t`: the magnitudes of its definition's coefficients.
fn candidates(ir: &Ir, s: &[f64], i: usize) -> Vec<f64> {
    let mut out = vec![1.0];
    if let Some((c, ks)) = coefficients(ir, s, i, 1.0) {
        let all = if ks.is_empty() { vec![c] } else { ks };
        for k in all {
            let k = k.abs();
            if k.is_normal() && !out.contains(&k) {
                out.push(k);
            }
        }
    }
    out
}

/// Every definition's coefficient deferred to its readers, in definition order.
fn defer(ir: &Ir, gr: &Graph, s: &mut [f64]) {
    for i in 0..ir.stmts.len() {
        let t = ir.stmts[i].dst as usize;
        if gr.kind[t] != Kind::Free {
            continue;
        }
        let mut best = (cost(ir, s, i).unwrap_or(usize::MAX), s[t]);
        for k in candidates(ir, s, i) {
            s[t] = k;
            if let Some(c) = cost(ir, s, i) {
                if c < best.0 {
                    best = (c, k);
                }
            }
        }
        s[t] = best.1;
    }
}

/// Single-temporary moves that lower the cost, until none does.
fn improve(ir: &Ir, gr: &Graph, s: &mut [f64]) {
    let local = |s: &[f64], t: usize| -> usize {
        touched(gr, t)
            .map(|i| cost(ir, s, i).unwrap_or(usize::MAX / 4))
            .sum()
    };
    for _round in 0..8 {
        let mut changed = false;
        for i in 0..ir.stmts.len() {
            let t = ir.stmts[i].dst as usize;
            if gr.kind[t] != Kind::Free {
                continue;
            }
            let keep = s[t];
            let mut best = (local(s, t), keep);
            let mut cands = candidates(ir, s, i);
            cands.push(keep);
            for k in cands {
                s[t] = k;
                let c = local(s, t);
                if c < best.0 {
                    best = (c, k);
                }
            }
            s[t] = best.1;
            changed |= best.1 != keep;
        }
        if !changed {
            break;
        }
    }
}

fn apply(ir: &mut Ir, s: &[f64]) {
    for i in 0..ir.stmts.len() {
        let own = s[ir.stmts[i].dst as usize];
        let (c2, ks) = coefficients(ir, s, i, own).expect("checked by the cost");
        match &mut ir.stmts[i].rhs {
            Rhs::Sum { c, terms } => {
                *c = c2;
                for (t, k) in terms.iter_mut().zip(ks) {
                    t.k = k;
                }
            }
            Rhs::Prod { k, .. } => *k = c2,
            _ => {}
        }
    }
}

/// Statements left as a plain copy `t = v` (a product or sum whose coefficient is now 1, a
/// product whose factors became one pair) are removed, their readers reading `v`.
pub(super) fn alias(ir: &mut Ir) {
    let mut to: Vec<Option<Val>> = vec![None; ir.next as usize];
    let out: Vec<bool> = {
        let mut o = vec![false; ir.next as usize];
        for v in &ir.outputs {
            if let Val::Tmp(t) = v {
                o[*t as usize] = true;
            }
        }
        o
    };
    let resolve = |to: &[Option<Val>], v: Val| match v {
        Val::Tmp(t) => to[t as usize].unwrap_or(v),
        _ => v,
    };
    for st in &mut ir.stmts {
        match &mut st.rhs {
            Rhs::Sum { terms, .. } => {
                for t in terms.iter_mut() {
                    for f in t.fs.iter_mut() {
                        *f = resolve(&to, *f);
                    }
                }
            }
            Rhs::Prod { num, den, .. } => {
                for f in num.iter_mut().chain(den.iter_mut()) {
                    *f = resolve(&to, *f);
                }
            }
            Rhs::Call(_, a) | Rhs::SinCos { arg: a, .. } => *a = resolve(&to, *a),
            Rhs::Atan2(a, b) | Rhs::Pow(a, b) => {
                *a = resolve(&to, *a);
                *b = resolve(&to, *b);
            }
        }
        let copy = match &st.rhs {
            Rhs::Sum { c, terms } if *c == 0.0 && terms.len() == 1 => {
                let t = &terms[0];
                (t.k == 1.0 && t.fs.len() == 1).then(|| t.fs[0])
            }
            Rhs::Prod { k, num, den } if *k == 1.0 && num.len() == 1 && den.is_empty() => {
                Some(num[0])
            }
            _ => None,
        };
        if let Some(v) = copy {
            if !out[st.dst as usize] {
                to[st.dst as usize] = Some(v);
            }
        }
    }
    ir.stmts.retain(|s| to[s.dst as usize].is_none());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emit::ir::{Stmt, Term};
    use crate::expr::Sym;

    fn q(i: u32) -> Val {
        Val::Sym(Sym::Q(i))
    }

    /// `t0 = 3·q0` (free), `t1 = 2·t0 + q1` and `t2 = k·q2 + q1` (outputs).
    fn fixture(k: f64) -> Ir {
        let sum = |terms: Vec<Term>| Rhs::Sum { c: 0.0, terms };
        Ir {
            stmts: vec![
                Stmt {
                    dst: 0,
                    rhs: Rhs::Prod {
                        k: 3.0,
                        num: vec![q(0)],
                        den: vec![],
                    },
                },
                Stmt {
                    dst: 1,
                    rhs: sum(vec![Term::new(2.0, Val::Tmp(0)), Term::new(1.0, q(1))]),
                },
                Stmt {
                    dst: 2,
                    rhs: sum(vec![Term::new(k, q(2)), Term::new(1.0, q(1))]),
                },
            ],
            outputs: vec![Val::Tmp(1), Val::Tmp(2)],
            next: 3,
        }
    }

    fn env(s: Sym) -> f64 {
        match s {
            Sym::Q(i) => [0.7, -1.3, 2.1][i as usize],
            _ => 0.0,
        }
    }

    #[test]
    fn a_scale_saving_a_multiplication_is_applied() {
        let mut ir = fixture(4.0);
        let before = ir.eval(&env);
        run(&mut ir);
        assert_eq!(
            total(&ir, &[1.0; 3]),
            Some(total(&fixture(4.0), &[1.0; 3]).unwrap() - 1)
        );
        let after = ir.eval(&env);
        for (o, (a, b)) in ir.outputs.iter().zip(before[1..].iter().zip(&after[1..])) {
            assert!((a - b).abs() <= 1e-15 * a.abs(), "{o:?}: {a} vs {b}");
        }
    }

    /// A subnormal coefficient in a statement no scale can fix used to let a cheaper but still
    /// irregular choice through, and `apply` then panicked (`IQV_INVARIANT_CASES=400`, case
    /// 91 of seed 0x11c0de): the list is now left as it is.
    #[test]
    fn a_subnormal_coefficient_leaves_the_list_exact() {
        let mut ir = fixture(5e-324);
        run(&mut ir);
        assert_eq!(ir, fixture(5e-324));
    }
}
