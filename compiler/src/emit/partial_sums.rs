//! Shared partial sums: two sums with at least two terms in common, up to one scale `r`
//! (`s₁ = a + 2b + c`, `s₂ = −a − 2b + d`), read one partial sum `p = a + 2b` (`s₂ = d − p`)
//! instead of each adding (and scaling) those terms again — the overlapping case that
//! [`super::sum_reuse`] (which needs every term of the earlier sum) leaves. Greedy, in
//! statement order: each sum takes the earlier sum whose overlap saves the most, again while
//! one saves anything.

use super::ir::{Ir, Rhs, Stmt, Term, Val};
use std::collections::{BTreeMap, HashMap};

/// How many earlier sums holding an operand are looked at (bounds the work on big functions).
const WINDOW: usize = 64;

/// The terms of a sum by operand: coefficient.
type Terms = BTreeMap<Val, f64>;

pub fn run(ir: &mut Ir) {
    let n = ir.stmts.len();
    // Current terms of each processed sum (by statement index), and which sums hold an operand.
    let mut cur: HashMap<usize, Terms> = HashMap::new();
    let mut holders: HashMap<Val, Vec<usize>> = HashMap::new();
    // Partial sums to define just before a statement.
    let mut before: BTreeMap<usize, Vec<Stmt>> = BTreeMap::new();
    for j in 0..n {
        let Some(mut mine) = terms_of(&ir.stmts[j].rhs) else {
            continue;
        };
        while let Some((i, r, shared)) = best_overlap(&mine, &cur, &holders) {
            let p = ir.fresh();
            let held = cur.get_mut(&i).expect("indexed");
            // In the order of the earlier sum's terms, not of `Val` (prepared values are
            // numbered per selection, and a selection must emit the same bodies).
            let Rhs::Sum { terms: earlier, .. } = &ir.stmts[i].rhs else {
                unreachable!("only sums are indexed");
            };
            let terms = earlier
                .iter()
                .filter(|t| shared.contains(&t.fs[0]))
                .map(|t| Term::new(held[&t.fs[0]], t.fs[0]))
                .collect();
            before.entry(i).or_default().push(Stmt {
                dst: p,
                rhs: Rhs::Sum { c: 0.0, terms },
            });
            for (target, k) in [(i, 1.0), (j, r)] {
                let Rhs::Sum { terms, .. } = &mut ir.stmts[target].rhs else {
                    unreachable!("only sums are indexed");
                };
                terms.retain(|t| !shared.contains(&t.fs[0]));
                terms.push(Term::new(k, Val::Tmp(p)));
            }
            for v in &shared {
                held.remove(v);
                mine.remove(v);
            }
            held.insert(Val::Tmp(p), 1.0);
            holders.entry(Val::Tmp(p)).or_default().push(i);
            mine.insert(Val::Tmp(p), r);
        }
        for v in mine.keys() {
            holders.entry(*v).or_default().push(j);
        }
        cur.insert(j, mine);
    }
    if before.is_empty() {
        return;
    }
    let old = std::mem::take(&mut ir.stmts);
    for (i, s) in old.into_iter().enumerate() {
        if let Some(ps) = before.remove(&i) {
            ir.stmts.extend(ps);
        }
        ir.stmts.push(s);
    }
}

/// The terms of a sum of single operands (`c + Σ kᵢ·vᵢ`), or `None`.
fn terms_of(rhs: &Rhs) -> Option<Terms> {
    let Rhs::Sum { terms, .. } = rhs else {
        return None;
    };
    if terms.len() < 2 || terms.iter().any(|t| t.fs.len() != 1) {
        return None;
    }
    let map: Terms = terms.iter().map(|t| (t.fs[0], t.k)).collect();
    (map.len() == terms.len()).then_some(map)
}

/// The earlier sum `i`, scale `r` and shared operands (`mine` has `r·k` where sum `i` has
/// `k`) that save the most operations: the adds among the shared terms and their coefficient
/// multiplications, less one multiplication by `r` unless `|r| = 1`. Not all of sum `i`'s
/// terms (that containment is [`super::sum_reuse`]'s); all of `mine` is allowed (the later
/// sum becomes `r·p`). Ties go to the latest sum.
fn best_overlap(
    mine: &Terms,
    cur: &HashMap<usize, Terms>,
    holders: &HashMap<Val, Vec<usize>>,
) -> Option<(usize, f64, Vec<Val>)> {
    // (sum, scale bits) → (shared terms, coefficient multiplications among them in `mine`).
    let mut count: BTreeMap<(usize, u64), (usize, usize)> = BTreeMap::new();
    for (v, &k) in mine {
        let Some(hs) = holders.get(v) else { continue };
        for &i in hs.iter().rev().take(WINDOW) {
            let held = cur.get(&i).and_then(|t| t.get(v));
            if let Some(r) = held.and_then(|&ki| super::ir::exact_ratio(k, ki)) {
                let e = count.entry((i, r.to_bits())).or_default();
                e.0 += 1;
                e.1 += usize::from(k.abs() != 1.0);
            }
        }
    }
    let ((i, r), _) = count
        .into_iter()
        .filter(|&((i, _), (c, _))| c >= 2 && c < cur[&i].len())
        .map(|((i, r), (c, m))| {
            let r = f64::from_bits(r);
            let gain = (c - 1 + m).saturating_sub(usize::from(r.abs() != 1.0));
            ((i, r), gain)
        })
        .filter(|&(_, gain)| gain > 0)
        .max_by_key(|&((i, _), gain)| (gain, i))?;
    let held = &cur[&i];
    let shared = mine
        .iter()
        .filter(|(v, k)| {
            held.get(v)
                .is_some_and(|ki| super::ir::exact_ratio(**k, *ki) == Some(r))
        })
        .map(|(v, _)| *v)
        .collect();
    Some((i, r, shared))
}
