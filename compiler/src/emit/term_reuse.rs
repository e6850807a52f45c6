//! Term reuse, sub-product reuse inside sums: lowering reuses an emitted product for a later
//! product (`k·X`, `L_jk·a_ik`), but a sum's term `k·Π fs` is not a node of its own, so a term
//! equal to an emitted product `t = k'·Π fs'` (or to it times one more factor) multiplied again.
//! Such a term reads `t`: `s = x + 4e-5·a` after `t = 4e-5·a` becomes `s = x + t`.

use super::ir::{exact_ratio, Ir, Rhs, Term, Val};
use std::collections::HashMap;

/// Rewrites each sum term that an earlier product makes cheaper.
pub fn run(ir: &mut Ir) {
    // Products emitted so far: sorted factors → (temporary, coefficient); the first one wins.
    let mut products: HashMap<Vec<Val>, (u32, f64)> = HashMap::new();
    for s in &mut ir.stmts {
        match &mut s.rhs {
            Rhs::Prod { k, num, den } if den.is_empty() && !num.is_empty() => {
                let mut key = num.clone();
                key.sort();
                products.entry(key).or_insert((s.dst, *k));
            }
            Rhs::Sum { terms, .. } => {
                for t in terms.iter_mut() {
                    if let Some(b) = cheaper(t, &products) {
                        *t = b;
                    }
                }
            }
            _ => {}
        }
    }
}

/// The cheapest rewrite of `t` as an emitted product, alone or times one of `t`'s factors,
/// when it saves a multiplication.
fn cheaper(t: &Term, products: &HashMap<Vec<Val>, (u32, f64)>) -> Option<Term> {
    if t.muls() == 0 {
        return None;
    }
    let mut sorted = t.fs.clone();
    sorted.sort();
    let mut best: Option<Term> = None;
    let mut consider = |cand: Term| {
        if cand.muls() < best.as_ref().map_or(t.muls(), Term::muls) {
            best = Some(cand);
        }
    };
    if let Some(r) = products
        .get(&sorted)
        .and_then(|&(d, k)| exact_ratio(t.k, k).map(|r| (d, r)))
    {
        consider(Term::new(r.1, Val::Tmp(r.0)));
    }
    if sorted.len() >= 2 {
        for i in 0..sorted.len() {
            if i > 0 && sorted[i] == sorted[i - 1] {
                continue;
            }
            let mut rest = sorted.clone();
            let x = rest.remove(i);
            if let Some((d, k)) = products
                .get(&rest)
                .and_then(|&(d, k)| exact_ratio(t.k, k).map(|r| (d, r)))
            {
                consider(Term {
                    k,
                    fs: vec![Val::Tmp(d), x],
                });
            }
        }
    }
    best
}
