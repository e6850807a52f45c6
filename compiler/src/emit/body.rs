//! Straight-line function bodies: DAG → statement list ([`super::lower`]) → passes →
//! `let` statements. The operation counts are taken while printing, so `iqv stats` counts
//! exactly the emitted code.

use super::fma::arrange;
use super::ir::{Ir, Rhs, Stmt, Style, Term, Val};
use super::scalar::Scalar;
use super::stats::OpStats;
use super::{
    common_factor, inline, lower, pairs, partial_sums, reciprocal, scaling, split, squares,
    sum_reuse, term_reuse,
};
use crate::expr::{Func, Graph, Id, Sym};
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};

/// The emitted statements of one function and the expressions of its outputs.
#[derive(Debug, Default)]
pub struct Body {
    pub stmts: Vec<TokenStream>,
    pub outputs: Vec<TokenStream>,
    pub stats: OpStats,
    pub uses_params: bool,
    pub uses: HashSet<&'static str>,
}

/// How a kernel input slot (`Sym::Input`) is read, and which argument that uses.
pub type InputFn<'a> = &'a dyn Fn(u32) -> (TokenStream, &'static str);

/// Which passes run on the statement list (all of them in generated code; tests switch them).
#[derive(Copy, Clone, Debug)]
pub struct Passes {
    pub sum_reuse: bool,
    pub partial_sums: bool,
    pub reciprocal: bool,
    pub term_reuse: bool,
    pub squares: bool,
    pub common_factor: bool,
    pub pairs: bool,
    pub scaling: bool,
    pub fma: bool,
}

impl Passes {
    pub const ALL: Passes = Passes {
        sum_reuse: true,
        partial_sums: true,
        reciprocal: true,
        term_reuse: true,
        squares: true,
        common_factor: true,
        pairs: true,
        scaling: true,
        fma: true,
    };
    #[cfg(test)]
    pub const NONE: Passes = Passes {
        sum_reuse: false,
        partial_sums: false,
        reciprocal: false,
        term_reuse: false,
        squares: false,
        common_factor: false,
        pairs: false,
        scaling: false,
        fma: false,
    };
}

/// The optimized statement list for `roots` (before splitting for printing).
pub fn optimize(g: &Graph, roots: &[Id], passes: Passes) -> Ir {
    let mut ir = lower::lower(g, roots);
    if passes.sum_reuse {
        sum_reuse::run(&mut ir);
    }
    if passes.partial_sums {
        partial_sums::run(&mut ir);
        if passes.sum_reuse {
            // Later sums may now contain a partial sum (or a sum it shortened) whole.
            sum_reuse::run(&mut ir);
        }
    }
    if passes.reciprocal {
        reciprocal::run(&mut ir);
    }
    if passes.common_factor || passes.fma {
        inline::run(&mut ir);
    }
    if passes.common_factor {
        common_factor::run(&mut ir);
    }
    if passes.squares {
        squares::run(&mut ir);
    }
    if passes.term_reuse {
        term_reuse::run(&mut ir);
    }
    if passes.pairs {
        pairs::run(&mut ir);
    }
    if passes.scaling {
        scaling::run(&mut ir);
    }
    ir
}

/// Emits the nodes needed for `roots`, literals in `scalar`. `param` names parameter `i`
/// (`p.m1`); `input` reads kernel input slots.
pub fn emit(
    g: &Graph,
    roots: &[Id],
    param: &dyn Fn(usize) -> TokenStream,
    input: InputFn<'_>,
    scalar: Scalar,
) -> Body {
    emit_with(g, roots, param, input, Passes::ALL, scalar)
}

/// [`emit`] with a choice of passes.
pub fn emit_with(
    g: &Graph,
    roots: &[Id],
    param: &dyn Fn(usize) -> TokenStream,
    input: InputFn<'_>,
    passes: Passes,
    scalar: Scalar,
) -> Body {
    let mut ir = optimize(g, roots, passes);
    split::run(&mut ir);
    print(&ir, param, input, Style { fma: passes.fma }, scalar)
}

/// Prints `ir` as `let` statements, counting what is printed.
pub fn print(
    ir: &Ir,
    param: &dyn Fn(usize) -> TokenStream,
    input: InputFn<'_>,
    style: Style,
    scalar: Scalar,
) -> Body {
    let mut p = Printer {
        body: Body::default(),
        names: HashMap::with_capacity(ir.stmts.len()),
        param,
        input,
        scalar,
    };
    // The sine–cosine pairs of leaves (joint angles) are independent of every other statement:
    // one batched call at the first of them (`sin_cos_n`, branch-free and vectorized) costs
    // far less than a library call per angle.
    let batched: Vec<&Stmt> = ir
        .stmts
        .iter()
        .filter(|s| matches!(s.rhs, Rhs::SinCos { arg, .. } if !matches!(arg, Val::Tmp(_))))
        .collect();
    let batch = batched.len() >= 2;
    for s in &ir.stmts {
        if batch && batched.first().is_some_and(|b| std::ptr::eq(*b, s)) {
            let stmt = p.sin_cos_batch(&batched);
            p.body.stmts.push(stmt);
            continue;
        }
        if batch && batched.iter().any(|b| std::ptr::eq(*b, s)) {
            continue;
        }
        let rhs = p.rhs(&s.rhs, style);
        let dst = p.name(s.dst);
        let stmt = if let Rhs::SinCos { cos, .. } = s.rhs {
            let c = p.name(cos);
            quote!(let (#dst, #c) = #rhs;)
        } else {
            quote!(let #dst = #rhs;)
        };
        p.body.stmts.push(stmt);
    }
    p.body.outputs = ir.outputs.iter().map(|o| p.val(*o)).collect();
    p.body
}

struct Printer<'a> {
    body: Body,
    /// Temporaries are renumbered in definition order.
    names: HashMap<u32, Ident>,
    param: &'a dyn Fn(usize) -> TokenStream,
    input: InputFn<'a>,
    scalar: Scalar,
}

impl Printer<'_> {
    /// `let ([s₀, s₁, …], [c₀, c₁, …]) = sin_cos_n([a₀, a₁, …]);` for sine–cosine statements
    /// whose arguments are leaves.
    fn sin_cos_batch(&mut self, stmts: &[&Stmt]) -> TokenStream {
        let (mut args, mut sines, mut cosines) = (Vec::new(), Vec::new(), Vec::new());
        for s in stmts {
            if let Rhs::SinCos { arg, cos } = s.rhs {
                self.body.stats.sin_cos += 1;
                args.push(self.val(arg));
                sines.push(self.name(s.dst));
                cosines.push(self.name(cos));
            }
        }
        quote!(let ([#(#sines),*], [#(#cosines),*]) = sin_cos_n([#(#args),*]);)
    }

    fn name(&mut self, t: u32) -> Ident {
        let n = self.names.len();
        self.names
            .entry(t)
            .or_insert_with(|| format_ident!("t{}", n))
            .clone()
    }

    /// How an operand is read: every leaf (`Sym::*`) is rendered here.
    fn val(&mut self, v: Val) -> TokenStream {
        let (name, i) = match v {
            Val::Tmp(t) => {
                let id = self.names.get(&t).unwrap_or_else(|| {
                    panic!("internal compiler error: temporary {t} read before it is defined")
                });
                return quote!(#id);
            }
            Val::Const(c) => return self.scalar.float(f64::from_bits(c)),
            Val::Sym(Sym::Param(i)) => {
                self.body.uses_params = true;
                return (self.param)(i as usize);
            }
            Val::Sym(Sym::Input(k)) => {
                let (tokens, arg) = (self.input)(k);
                self.body.uses.insert(arg);
                return tokens;
            }
            Val::Sym(Sym::Prepared(k)) => {
                // bound by the caller as `let prepared = &self.prepared;`
                self.body.uses.insert("prepared");
                let k = Literal::usize_unsuffixed(k as usize);
                return quote!(prepared[#k]);
            }
            Val::Sym(Sym::Q(i)) => ("q", i),
            Val::Sym(Sym::Qd(i)) => ("qd", i),
            Val::Sym(Sym::Qdd(i)) => ("qdd", i),
        };
        self.body.uses.insert(name);
        let arr = format_ident!("{}", name);
        let idx = Literal::usize_unsuffixed(i as usize);
        quote!(#arr[#idx])
    }

    fn product(&mut self, fs: &[Val]) -> TokenStream {
        let items: Vec<TokenStream> = fs.iter().map(|f| self.val(*f)).collect();
        join(&items, quote!(*))
    }

    fn rhs(&mut self, rhs: &Rhs, style: Style) -> TokenStream {
        let st = &mut self.body.stats;
        match rhs {
            Rhs::Sum { c, terms } => self.sum(*c, terms, style),
            Rhs::Prod { k, num, den } => {
                let k = *k;
                // A coefficient other than ±1 is a literal carrying the sign (`-0.5 * x`).
                let mut items: Vec<TokenStream> = Vec::new();
                if k.abs() != 1.0 {
                    items.push(self.scalar.float(k));
                }
                st.mul += (num.len() + items.len()).saturating_sub(1);
                items.extend(num.iter().map(|f| self.val(*f)));
                if items.is_empty() {
                    items.push(self.scalar.float(1.0));
                }
                let mut out = join(&items, quote!(*));
                let st = &mut self.body.stats;
                if !den.is_empty() {
                    st.div += 1;
                    st.mul += den.len() - 1;
                    let d: Vec<TokenStream> = den.iter().map(|f| self.val(*f)).collect();
                    let d = join(&d, quote!(*));
                    out = if den.len() == 1 {
                        quote!(#out / #d)
                    } else {
                        quote!(#out / (#d))
                    };
                }
                if k == -1.0 {
                    self.body.stats.neg += 1;
                    out = if items.len() == 1 && den.is_empty() {
                        quote!(-#out)
                    } else {
                        quote!(-(#out))
                    };
                }
                out
            }
            Rhs::Call(f, a) => {
                match f {
                    Func::Sin | Func::Cos => st.sin_cos_single += 1,
                    Func::Sqrt => st.sqrt += 1,
                    Func::Recip => {
                        st.div += 1;
                        let a = self.val(*a);
                        return quote!(1.0 / #a);
                    }
                    _ => st.other_calls += 1,
                }
                let a = self.val(*a);
                let name = format_ident!("{}", f.name());
                quote!(#name(#a))
            }
            Rhs::SinCos { arg, .. } => {
                st.sin_cos += 1;
                let a = self.val(*arg);
                quote!(sin_cos(#a))
            }
            Rhs::Atan2(y, x) => {
                st.other_calls += 1;
                let (y, x) = (self.val(*y), self.val(*x));
                quote!(atan2(#y, #x))
            }
            Rhs::Pow(a, b) => {
                st.other_calls += 1;
                let (a, b) = (self.val(*a), self.val(*b));
                quote!(powf(#a, #b))
            }
        }
    }

    /// `|k| · f₁ · f₂ ⋯` (the sign is the caller's).
    fn term_magnitude(&mut self, t: &Term) -> TokenStream {
        self.body.stats.mul += t.muls();
        let mut items = Vec::with_capacity(t.fs.len() + 1);
        if t.k.abs() != 1.0 {
            items.push(self.scalar.float(t.k.abs()));
        }
        items.extend(t.fs.iter().map(|f| self.val(*f)));
        join(&items, quote!(*))
    }

    /// The accumulator (plain summands and the constant, as `a ± b ± …`, the first positive
    /// summand first), then `mul_add(x, y, acc)` for each fused term.
    fn sum(&mut self, c: f64, terms: &[Term], style: Style) -> TokenStream {
        let (acc, fused, rest) = arrange(terms, c, style);
        let mut signed: Vec<(TokenStream, bool)> = Vec::new();
        for t in acc.iter().chain(&rest) {
            let m = self.term_magnitude(t);
            signed.push((m, t.k < 0.0));
        }
        if c != 0.0 {
            signed.push((self.scalar.float(c.abs()), c < 0.0));
        }
        let mut out = self.signed_sum(signed);
        for t in fused {
            self.body.stats.fma += 1;
            let (x, y) = if t.k.abs() != 1.0 {
                self.body.stats.mul += t.fs.len() - 1;
                (self.scalar.float(t.k), self.product(&t.fs))
            } else {
                self.body.stats.mul += t.fs.len() - 2;
                let first = self.val(t.fs[0]);
                // `mul_add(-a, b, c)` is one fused negative multiply-add (`vfnmadd`); without
                // FMA, `c - a * b`: the negation is folded either way, so it is not counted.
                let first = if t.k < 0.0 { quote!(-#first) } else { first };
                (first, self.product(&t.fs[1..]))
            };
            out = if out.is_empty() {
                // unreachable by `arrange`, kept total: `x * y`
                quote!(#x * #y)
            } else {
                quote!(mul_add(#x, #y, #out))
            };
        }
        out
    }

    /// `t₀ ± t₁ ± …` of signed summands, the first positive summand first.
    fn signed_sum(&mut self, mut terms: Vec<(TokenStream, bool)>) -> TokenStream {
        if let Some(pos) = terms.iter().position(|t| !t.1) {
            let first = terms.remove(pos);
            terms.insert(0, first);
        }
        let st = &mut self.body.stats;
        st.add += terms.len().saturating_sub(1);
        let mut out = TokenStream::new();
        for (i, (t, neg)) in terms.into_iter().enumerate() {
            match (i, neg) {
                (0, false) => out.extend(t),
                (0, true) => {
                    st.neg += 1;
                    out.extend(quote!(-#t));
                }
                (_, false) => out.extend(quote!(+ #t)),
                (_, true) => out.extend(quote!(- #t)),
            }
        }
        out
    }
}

/// `a ⊙ b ⊙ c`.
fn join(items: &[TokenStream], op: TokenStream) -> TokenStream {
    let mut out = TokenStream::new();
    for (i, t) in items.iter().enumerate() {
        if i > 0 {
            out.extend(op.clone());
        }
        out.extend(t.clone());
    }
    out
}
