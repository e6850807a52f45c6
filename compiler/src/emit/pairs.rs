//! Shared factor pairs: two operands multiplied together in several products that are not a
//! product of their own (`d·c·a`, `e·c·a`, `f·c·a·b` in terms or products) get one temporary
//! `p = c·a`, each product reading it: one multiplication for `p`, one saved per reader.
//! Greedy, the pair read most often first.

use super::ir::{Ir, Rhs, Stmt, Val};
use std::collections::HashMap;

/// The factor lists of statement `s` that multiply (a term's factors, a product's numerator).
fn lists(s: &mut Stmt) -> Vec<&mut Vec<Val>> {
    match &mut s.rhs {
        Rhs::Sum { terms, .. } => terms.iter_mut().map(|t| &mut t.fs).collect(),
        Rhs::Prod { num, .. } => vec![num],
        _ => Vec::new(),
    }
}

fn pairs_of(fs: &[Val]) -> Vec<(Val, Val)> {
    let mut out = Vec::new();
    for i in 0..fs.len() {
        for j in i + 1..fs.len() {
            let p = if fs[i] <= fs[j] {
                (fs[i], fs[j])
            } else {
                (fs[j], fs[i])
            };
            if !out.contains(&p) {
                out.push(p);
            }
        }
    }
    out
}

pub fn run(ir: &mut Ir) {
    // Bounded: every round removes at least one multiplication.
    for _ in 0..ir.stmts.len() {
        let mut count: HashMap<(Val, Val), usize> = HashMap::new();
        for s in &mut ir.stmts {
            for fs in lists(s) {
                if fs.len() >= 2 {
                    for p in pairs_of(fs) {
                        *count.entry(p).or_default() += 1;
                    }
                }
            }
        }
        // Every reader saves one multiplication (a product `a·b` itself becomes a copy of the
        // pair, removed below), the pair costs one.
        let mut best: Option<((Val, Val), usize)> = None;
        for (p, n) in &count {
            if *n < 2 {
                continue;
            }
            let better = match best {
                None => true,
                Some((q, m)) => *n > m || (*n == m && *p < q),
            };
            if better {
                best = Some((*p, *n));
            }
        }
        let Some(((a, b), _)) = best else { break };
        let t = ir.fresh();
        let mut first = None;
        let mut readers = 0;
        for (i, s) in ir.stmts.iter_mut().enumerate() {
            for fs in lists(s) {
                if fs.len() >= 2 && take(fs, a, b) {
                    fs.push(Val::Tmp(t));
                    readers += 1;
                    first.get_or_insert(i);
                }
            }
        }
        debug_assert!(readers >= 2);
        let at = first.expect("a pair read at least twice");
        ir.stmts.insert(
            at,
            Stmt {
                dst: t,
                rhs: Rhs::Prod {
                    k: 1.0,
                    num: vec![a, b],
                    den: Vec::new(),
                },
            },
        );
    }
    super::scaling::alias(ir);
}

/// Removes one `a` and one `b` from `fs` if both are there.
fn take(fs: &mut Vec<Val>, a: Val, b: Val) -> bool {
    let Some(i) = fs.iter().position(|f| *f == a) else {
        return false;
    };
    let j = fs.iter().enumerate().position(|(j, f)| j != i && *f == b);
    let Some(j) = j else { return false };
    let (hi, lo) = if i > j { (i, j) } else { (j, i) };
    fs.remove(hi);
    fs.remove(lo);
    true
}
