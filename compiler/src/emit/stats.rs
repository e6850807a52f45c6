//! Operation counts of generated functions (what `iqv stats` prints).

use std::fmt;
use std::ops::AddAssign;

/// Floating-point operations in one generated function.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpStats {
    pub add: usize,
    pub mul: usize,
    pub div: usize,
    /// Fused multiply-adds (`mul_add(a, b, c)`): one operation with hardware FMA, a
    /// multiplication and an addition without; not included in `add` or `mul`.
    pub fma: usize,
    /// Negations that are not folded into a subtraction (cheap, counted separately).
    pub neg: usize,
    /// `sin_cos` pairs.
    pub sin_cos: usize,
    /// Lone `sin` or `cos`.
    pub sin_cos_single: usize,
    pub sqrt: usize,
    /// `tan`, `exp`, `ln`, `abs`, `sign`, `atan2`, `powf`, ...
    pub other_calls: usize,
}

impl OpStats {
    /// Additions, multiplications and divisions together, a fused multiply-add counting as
    /// the two it replaces (what a target without FMA executes).
    pub fn arithmetic(&self) -> usize {
        self.add + self.mul + self.div + 2 * self.fma
    }

    /// Arithmetic instructions on a target with FMA: a fused multiply-add counts once.
    pub fn instructions(&self) -> usize {
        self.add + self.mul + self.div + self.fma
    }
}

impl AddAssign for OpStats {
    fn add_assign(&mut self, o: OpStats) {
        self.add += o.add;
        self.mul += o.mul;
        self.div += o.div;
        self.fma += o.fma;
        self.neg += o.neg;
        self.sin_cos += o.sin_cos;
        self.sin_cos_single += o.sin_cos_single;
        self.sqrt += o.sqrt;
        self.other_calls += o.other_calls;
    }
}

impl fmt::Display for OpStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:>7} {:>7} {:>5} {:>6} {:>5} {:>8} {:>5} {:>5}",
            self.add,
            self.mul,
            self.div,
            self.fma,
            self.neg,
            self.sin_cos + self.sin_cos_single,
            self.sqrt,
            self.other_calls
        )
    }
}

/// Header matching [`OpStats`]'s `Display`.
pub const HEADER: &str = "    add     mul   div    fma   neg  sin/cos  sqrt other";

/// The counts of the body emitted for `roots` (every pass, `f64`), for a candidate that is
/// measured but not emitted (the forward-dynamics algorithm not chosen).
pub fn of_body(g: &crate::expr::Graph, roots: &[crate::expr::Id]) -> OpStats {
    let name = |_: usize| proc_macro2::TokenStream::new();
    let input = |_: u32| (proc_macro2::TokenStream::new(), "tau");
    super::body::emit(g, roots, &name, &input, super::Scalar::F64).stats
}
