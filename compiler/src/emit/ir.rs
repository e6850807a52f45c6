//! The statement list a function body is emitted from: `let tK = op(operands)` in definition
//! order, where operands are temporaries or DAG leaves. Lowering ([`super::lower`]) builds it
//! from the DAG, the passes rewrite it, and [`super::body`] prints it (counting the operations of
//! exactly what it prints).

use crate::expr::{Func, Sym};

/// An operand: a temporary or a leaf of the DAG.
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Val {
    Tmp(u32),
    Sym(Sym),
    /// A constant, by its bits (`-0.0` never occurs: the DAG normalises it).
    Const(u64),
}

/// `k · Π fs` (a term of a sum; `fs` may be empty only transiently inside a pass).
#[derive(Clone, PartialEq, Debug)]
pub struct Term {
    pub k: f64,
    pub fs: Vec<Val>,
}

impl Term {
    /// `±v`, `k·v`.
    pub fn new(k: f64, v: Val) -> Term {
        Term { k, fs: vec![v] }
    }

    /// Multiplications this term costs on its own.
    pub fn muls(&self) -> usize {
        self.fs.len().saturating_sub(1) + usize::from(self.k.abs() != 1.0)
    }

    /// `±v` with nothing to multiply.
    pub fn is_plain(&self) -> bool {
        self.muls() == 0
    }
}

/// The right-hand side of a statement.
#[derive(Clone, PartialEq, Debug)]
pub enum Rhs {
    /// `c + Σ terms`.
    Sum {
        c: f64,
        terms: Vec<Term>,
    },
    /// `k · Π num / Π den`.
    Prod {
        k: f64,
        num: Vec<Val>,
        den: Vec<Val>,
    },
    /// `f(a)` (`Recip` prints as `1.0 / a`).
    Call(Func, Val),
    /// `(sin a, cos a)`: defines the statement's `dst` (sine) and `cos`.
    SinCos {
        arg: Val,
        cos: u32,
    },
    Atan2(Val, Val),
    Pow(Val, Val),
}

impl Rhs {
    /// The operands read, in order.
    pub fn operands(&self) -> Vec<Val> {
        match self {
            Rhs::Sum { terms, .. } => terms.iter().flat_map(|t| t.fs.iter().copied()).collect(),
            Rhs::Prod { num, den, .. } => num.iter().chain(den).copied().collect(),
            Rhs::Call(_, a) | Rhs::SinCos { arg: a, .. } => vec![*a],
            Rhs::Atan2(a, b) | Rhs::Pow(a, b) => vec![*a, *b],
        }
    }
}

/// `let dst = rhs;`
#[derive(Clone, PartialEq, Debug)]
pub struct Stmt {
    pub dst: u32,
    pub rhs: Rhs,
}

/// A function body: statements in definition order and the values returned.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Ir {
    pub stmts: Vec<Stmt>,
    pub outputs: Vec<Val>,
    /// The next unused temporary.
    pub next: u32,
}

/// How sums are counted and printed.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub struct Style {
    /// Fuse a multiplication into the addition it feeds (`mul_add`).
    pub fma: bool,
}

impl Ir {
    /// A fresh temporary.
    pub fn fresh(&mut self) -> u32 {
        self.next += 1;
        self.next - 1
    }

    /// How many times each temporary is read (outputs included), indexed by temporary.
    pub fn uses(&self) -> Vec<usize> {
        let mut n = vec![0; self.next as usize];
        let reads = self
            .stmts
            .iter()
            .flat_map(|s| s.rhs.operands())
            .chain(self.outputs.iter().copied());
        for v in reads {
            if let Val::Tmp(t) = v {
                n[t as usize] += 1;
            }
        }
        n
    }

    #[cfg(test)]
    /// Evaluates the statements with plain `f64` arithmetic (terms and factors in order), for
    /// checking passes against the DAG.
    pub fn eval(&self, env: &dyn Fn(Sym) -> f64) -> Vec<f64> {
        let mut t = vec![f64::NAN; self.next as usize];
        let val = |t: &[f64], v: Val| match v {
            Val::Tmp(i) => t[i as usize],
            Val::Sym(s) => env(s),
            Val::Const(c) => f64::from_bits(c),
        };
        for s in &self.stmts {
            let v = match &s.rhs {
                Rhs::Sum { c, terms } => terms.iter().fold(*c, |acc, term| {
                    acc + term.fs.iter().fold(term.k, |p, f| p * val(&t, *f))
                }),
                Rhs::Prod { k, num, den } => {
                    let n = num.iter().fold(*k, |p, f| p * val(&t, *f));
                    if den.is_empty() {
                        n
                    } else {
                        n / den.iter().fold(1.0, |p, f| p * val(&t, *f))
                    }
                }
                Rhs::Call(f, a) => f.apply(val(&t, *a)),
                Rhs::SinCos { arg, cos } => {
                    let a = val(&t, *arg);
                    t[*cos as usize] = Func::Cos.apply(a);
                    Func::Sin.apply(a)
                }
                Rhs::Atan2(y, x) => val(&t, *y).atan2(val(&t, *x)),
                Rhs::Pow(a, b) => val(&t, *a).powf(val(&t, *b)),
            };
            t[s.dst as usize] = v;
        }
        self.outputs.iter().map(|o| val(&t, *o)).collect()
    }
}

/// `a / b` when it is a normal number that gives `a` back exactly (`r·b == a`): the scale a
/// pass may put between two coefficients. Extreme models (`1e150` lengths, `1e-300` offsets)
/// would otherwise give `inf`, `0` or subnormal scales that change the value.
pub fn exact_ratio(a: f64, b: f64) -> Option<f64> {
    let r = a / b;
    (r.is_normal() && r * b == a).then_some(r)
}
