//! Products of squares: `a·a·b·b` (three multiplications) is `(a·b)²` (two), and in general a
//! product whose factors all occur an even number of times is the square of the product of
//! half of them, which saves `n/2 − 1` of its `n − 1` multiplications. The DAG keeps
//! `a²b²` as one product (`|ω|²` terms such as `q̇₀²c₁²`), so the square root is emitted here;
//! it reads an emitted product with those factors when there is one.

use super::ir::{Ir, Rhs, Stmt, Term, Val};
use std::collections::HashMap;

pub fn run(ir: &mut Ir) {
    // Unit products emitted so far, by sorted factors.
    let mut products: HashMap<Vec<Val>, u32> = HashMap::new();
    let mut stmts = Vec::with_capacity(ir.stmts.len());
    for mut s in std::mem::take(&mut ir.stmts) {
        match &mut s.rhs {
            Rhs::Prod { k, num, den } if den.is_empty() => {
                if let Some(r) = root(num) {
                    let t = half(r, &mut products, &mut stmts, &mut ir.next);
                    *num = vec![t, t];
                } else if *k == 1.0 {
                    let mut key = num.clone();
                    key.sort();
                    products.entry(key).or_insert(s.dst);
                }
            }
            Rhs::Sum { terms, .. } => {
                for Term { fs, .. } in terms.iter_mut() {
                    if let Some(r) = root(fs) {
                        let t = half(r, &mut products, &mut stmts, &mut ir.next);
                        *fs = vec![t, t];
                    }
                }
            }
            _ => {}
        }
        stmts.push(s);
    }
    ir.stmts = stmts;
}

/// Half of the factors (sorted) when every factor occurs an even number of times and there are
/// at least four.
fn root(fs: &[Val]) -> Option<Vec<Val>> {
    if fs.len() < 4 || fs.len() % 2 != 0 {
        return None;
    }
    let mut sorted = fs.to_vec();
    sorted.sort();
    let pairs: Vec<Val> = sorted.chunks(2).map(|p| p[0]).collect();
    sorted.chunks(2).all(|p| p[0] == p[1]).then_some(pairs)
}

/// The temporary holding `Π r`: an emitted one, or a new statement.
fn half(
    r: Vec<Val>,
    products: &mut HashMap<Vec<Val>, u32>,
    stmts: &mut Vec<Stmt>,
    next: &mut u32,
) -> Val {
    if let Some(&t) = products.get(&r) {
        return Val::Tmp(t);
    }
    let t = *next;
    *next += 1;
    stmts.push(Stmt {
        dst: t,
        rhs: Rhs::Prod {
            k: 1.0,
            num: r.clone(),
            den: Vec::new(),
        },
    });
    products.insert(r, t);
    Val::Tmp(t)
}
