//! The symbolic engine: a hash-consed expression DAG.
//!
//! Every expression lives in one [`Graph`] arena and is named by an [`Id`]. Nodes are interned,
//! so structurally equal expressions share one node and common subexpressions are found for free.
//! Children are always created before their parents, so ascending `Id` order is a topological
//! order (as in egg's `RecExpr`); differentiation, evaluation and emission all rely on that.
//!
//! Smart constructors keep nodes canonical without ever expanding a product of sums:
//! - sums are `c + Σ kᵢ·tᵢ` with numeric coefficients, flattened, like terms merged, sorted;
//! - products are `c · Π bᵢ^eᵢ` with integer exponents, flattened, like bases merged, sorted;
//! - constants fold, including `sin`/`cos` at exact multiples of π/2 (so DH twists of ±π/2 give
//!   structural zeros rather than `6.1e-17`);
//! - `k·X·sin²a + k·X·cos²a` collapses to `k·X` inside a sum.
//!
//! Folding is IEEE arithmetic or nothing: a fold whose value is not a finite `f64` (an
//! overflowing product of constants, `ln 0`, a division by the constant 0, ...) is recorded as
//! the graph's [`FoldFault`] and must be reported by the caller (see [`Graph::fold_fault`]);
//! the graph never silently replaces such a value by another one.

mod diff;
mod eval;
mod print;

pub use diff::Differentiator;

use std::collections::{BTreeMap, HashMap};

/// A node of a [`Graph`]. Ascending order is a topological order.
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Id(u32);

impl Id {
    /// Position of the node in its arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A finite `f64` compared by bits, with `-0.0` normalised to `0.0`.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug)]
pub struct Num(u64);

impl Num {
    fn new(v: f64) -> Num {
        debug_assert!(
            v.is_finite(),
            "internal compiler error: non-finite constant {v}"
        );
        Num(if v == 0.0 { 0 } else { v.to_bits() })
    }

    /// The constant 1.
    pub fn one() -> Num {
        Num::new(1.0)
    }

    /// The value.
    pub fn get(self) -> f64 {
        f64::from_bits(self.0)
    }
}

/// A free symbol: a model parameter, a joint-space input or a prepared parameter-time value.
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Sym {
    /// Model parameter by index.
    Param(u32),
    /// Joint position `q[i]`.
    Q(u32),
    /// Joint velocity `q̇[i]`.
    Qd(u32),
    /// Joint acceleration `q̈[i]`.
    Qdd(u32),
    /// An input slot of a numeric kernel (e.g. an entry of `M` fed to a factorization).
    Input(u32),
    /// A value computed from the parameters alone, once per parameter change (see
    /// `crate::prepare`): to call-time code an opaque input, constant in `q`, `q̇`, `q̈`.
    Prepared(u32),
}

/// Elementary functions of one argument.
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Sqrt,
    Abs,
    Exp,
    Ln,
    Tanh,
    Asin,
    Acos,
    /// `sign(x)`, with `sign(0) = 0`.
    Sign,
    /// `1/x`, kept opaque so a pivot's reciprocal is computed once and multiplied.
    Recip,
}

impl Func {
    /// Name used in model expressions and in generated code.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Sqrt => "sqrt",
            Func::Abs => "abs",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Tanh => "tanh",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Sign => "sign",
            Func::Recip => "recip",
        }
    }

    /// Numeric value as `f64` computes it (NaN in, NaN out), except that `sin`/`cos` are exact
    /// at finite multiples of π/2.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => exact_trig(x, false).unwrap_or_else(|| x.sin()),
            Func::Cos => exact_trig(x, true).unwrap_or_else(|| x.cos()),
            Func::Tan => x.tan(),
            Func::Sqrt => x.sqrt(),
            Func::Abs => x.abs(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Tanh => x.tanh(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Recip => 1.0 / x,
            Func::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    // ±0 → 0; NaN stays NaN, so a bad input is not turned into "no force".
                    x * 0.0
                }
            }
        }
    }
}

/// `sin`/`cos` at a finite multiple of π/2 (to 1e-12 relative), exactly; `None` otherwise
/// (so NaN and ±∞ give NaN like `f64::sin`).
fn exact_trig(x: f64, cos: bool) -> Option<f64> {
    if !x.is_finite() {
        return None;
    }
    let quarter = x / std::f64::consts::FRAC_PI_2;
    let k = quarter.round();
    if (quarter - k).abs() > 1e-12 * k.abs().max(1.0) || k.abs() > 1e9 {
        return None;
    }
    let k = (k as i64 + if cos { 1 } else { 0 }).rem_euclid(4);
    Some([0.0, 1.0, 0.0, -1.0][k as usize])
}

/// One expression node. Build nodes through [`Graph`]'s constructors, which keep them canonical.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    Const(Num),
    Sym(Sym),
    /// `c + Σ kᵢ·tᵢ`: at least one term, or two when `c = 0` or `k₀ ≠ 1`. Terms are sorted, never
    /// constants, never products with a coefficient other than 1, and never sums unless a sum
    /// was added whole ([`Graph::sum_terms_whole`]: an addition of already-built sums).
    Add(Num, Box<[(Id, Num)]>),
    /// `c · Π bᵢ^eᵢ`: sorted bases that are never constants or products; exponents non-zero.
    Mul(Num, Box<[(Id, i32)]>),
    Call(Func, Id),
    /// `atan2(y, x)`.
    Atan2(Id, Id),
    /// `x^y` for a real exponent that is not a small integer constant.
    Pow(Id, Id),
}

impl Node {
    /// The children of this node, in order.
    pub fn children(&self) -> Vec<Id> {
        match self {
            Node::Const(_) | Node::Sym(_) => Vec::new(),
            Node::Add(_, ts) => ts.iter().map(|t| t.0).collect(),
            Node::Mul(_, fs) => fs.iter().map(|f| f.0).collect(),
            Node::Call(_, a) => vec![*a],
            Node::Atan2(a, b) | Node::Pow(a, b) => vec![*a, *b],
        }
    }
}

/// A fold whose value was not a finite `f64`: what overflowed (or was undefined).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FoldFault {
    /// E.g. "the product of the constants 1e200 and 1e200 overflows f64".
    pub what: String,
}

/// The arena of interned expression nodes.
#[derive(Clone, Debug)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
    fault: Option<FoldFault>,
}

impl Default for Graph {
    fn default() -> Self {
        Self::new()
    }
}

/// Coefficients smaller than this, relative to the magnitudes that cancelled, are rounding noise.
const CANCEL_EPS: f64 = 1e-14;

impl Graph {
    /// An empty graph.
    pub fn new() -> Graph {
        Graph {
            nodes: Vec::new(),
            index: HashMap::new(),
            fault: None,
        }
    }

    /// The first fold since the graph was made (or since [`Graph::take_fold_fault`]) whose value
    /// is not a finite `f64`. While a fault is set, the nodes built since then do not have the
    /// value their operations define: the caller must refuse them, not emit them.
    pub fn fold_fault(&self) -> Option<&FoldFault> {
        self.fault.as_ref()
    }

    /// Returns and clears the recorded fault.
    pub fn take_fold_fault(&mut self) -> Option<FoldFault> {
        self.fault.take()
    }

    fn fault(&mut self, what: impl FnOnce() -> String) {
        if self.fault.is_none() {
            self.fault = Some(FoldFault { what: what() });
        }
    }

    /// Number of nodes interned so far.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether no node was interned yet.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    /// The id of an already interned node.
    pub fn find(&self, node: &Node) -> Option<Id> {
        self.index.get(node).copied()
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len())
            .expect("internal compiler error: more than 2^32 expression nodes"));
        self.nodes.push(node.clone());
        self.index.insert(node, id);
        id
    }

    /// The numeric value of a constant node.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(c) => Some(c.get()),
            _ => None,
        }
    }

    /// Whether `id` is the constant zero.
    pub fn is_zero(&self, id: Id) -> bool {
        self.as_const(id) == Some(0.0)
    }

    /// A numeric constant. Non-finite values are an internal error.
    pub fn num(&mut self, v: f64) -> Id {
        assert!(
            v.is_finite(),
            "internal compiler error: non-finite constant {v}"
        );
        self.intern(Node::Const(Num::new(v)))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> Id {
        self.num(0.0)
    }

    /// The constant 1.
    pub fn one(&mut self) -> Id {
        self.num(1.0)
    }

    /// A free symbol.
    pub fn sym(&mut self, s: Sym) -> Id {
        self.intern(Node::Sym(s))
    }

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        self.sum_terms(0.0, [(a, 1.0), (b, 1.0)])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        self.sum_terms(0.0, [(a, 1.0), (b, -1.0)])
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        self.scale(a, -1.0)
    }

    /// `Σ items`.
    pub fn sum(&mut self, items: &[Id]) -> Id {
        self.sum_terms(0.0, items.iter().map(|&i| (i, 1.0)))
    }

    /// `k·a`.
    pub fn scale(&mut self, a: Id, k: f64) -> Id {
        self.product(k, [(a, 1)])
    }

    /// `a·b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        self.product(1.0, [(a, 1), (b, 1)])
    }

    /// `Π items`.
    pub fn prod(&mut self, items: &[Id]) -> Id {
        self.product(1.0, items.iter().map(|&i| (i, 1)))
    }

    /// `a / b`.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        self.product(1.0, [(a, 1), (b, -1)])
    }

    /// `a^n` for an integer `n`.
    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        self.product(1.0, [(a, n)])
    }

    /// `a^b` for a real exponent.
    pub fn pow(&mut self, a: Id, b: Id) -> Id {
        if let Some(e) = self.as_const(b) {
            if e == e.round() && e.abs() <= 64.0 {
                return self.powi(a, e as i32);
            }
            if e == 0.5 {
                return self.call(Func::Sqrt, a);
            }
        }
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            let v = x.powf(y);
            if v.is_finite() {
                return self.num(v);
            }
            self.fault(|| format!("{x:?}^{y:?} is {v}"));
        }
        self.intern(Node::Pow(a, b))
    }

    /// `f(a)`, folded when `a` is a constant and the value is finite.
    pub fn call(&mut self, f: Func, a: Id) -> Id {
        if let Some(x) = self.as_const(a) {
            let v = f.apply(x);
            if v.is_finite() {
                return self.num(v);
            }
            self.fault(|| format!("{}({x:?}) is {v}", f.name()));
        }
        match (f, self.node(a).clone()) {
            // Odd and even symmetry keep `sin(-x)` and `sin(x)` on one node.
            (Func::Sin | Func::Tan | Func::Tanh | Func::Sign | Func::Asin, Node::Mul(c, fs))
                if c.get() < 0.0 =>
            {
                let pos = self.product(-c.get(), fs.iter().copied());
                let inner = self.call(f, pos);
                self.neg(inner)
            }
            (Func::Cos | Func::Abs, Node::Mul(c, fs)) if c.get() < 0.0 => {
                let pos = self.product(-c.get(), fs.iter().copied());
                self.call(f, pos)
            }
            (Func::Sqrt, Node::Mul(c, fs)) if fs.len() == 1 && fs[0].1 == 2 && c.get() == 1.0 => {
                // sqrt(x²) = |x|
                self.call(Func::Abs, fs[0].0)
            }
            _ => self.intern(Node::Call(f, a)),
        }
    }

    /// `sin(a)`.
    pub fn sin(&mut self, a: Id) -> Id {
        self.call(Func::Sin, a)
    }

    /// `cos(a)`.
    pub fn cos(&mut self, a: Id) -> Id {
        self.call(Func::Cos, a)
    }

    /// `atan2(y, x)`.
    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        if let (Some(a), Some(b)) = (self.as_const(y), self.as_const(x)) {
            return self.num(a.atan2(b));
        }
        self.intern(Node::Atan2(y, x))
    }

    /// `c + Σ kᵢ·tᵢ`, canonicalised.
    pub fn sum_terms(&mut self, constant: f64, terms: impl IntoIterator<Item = (Id, f64)>) -> Id {
        self.sum_with(constant, terms, true)
    }

    /// `c + Σ kᵢ·tᵢ` like [`Graph::sum_terms`], except that a term that is itself a sum stays one
    /// term instead of contributing its terms: an addition of values that are already built
    /// (and read elsewhere), not a re-addition of everything they sum.
    pub fn sum_terms_whole(
        &mut self,
        constant: f64,
        terms: impl IntoIterator<Item = (Id, f64)>,
    ) -> Id {
        self.sum_with(constant, terms, false)
    }

    fn sum_with(
        &mut self,
        constant: f64,
        terms: impl IntoIterator<Item = (Id, f64)>,
        flatten: bool,
    ) -> Id {
        let (mut c, mut terms) = self.collect_terms(constant, terms, flatten);
        // A loop over batches of disjoint pairs, not recursion per pair: a sum may hold
        // thousands of them. k·X·sin² + k·X·cos² = k·X; `X` may be a constant or a sum, so
        // re-canonicalise (which may expose new pairs).
        loop {
            let pairs = self.pythagorean_pairs(&terms);
            if pairs.is_empty() {
                break;
            }
            let mut rests = Vec::with_capacity(pairs.len());
            for (sin_term, cos_term, rest, k) in pairs {
                terms.remove(&sin_term);
                terms.remove(&cos_term);
                rests.push((rest, k));
            }
            let items: Vec<(Id, f64)> = terms.into_iter().chain(rests).collect();
            (c, terms) = self.collect_terms(c, items, flatten);
        }
        if terms.is_empty() {
            return self.num(c);
        }
        if c == 0.0 && terms.len() == 1 {
            let (&t, &k) = terms.iter().next().expect("one term");
            return self.scale(t, k);
        }
        let node = Node::Add(
            Num::new(c),
            terms.into_iter().map(|(t, k)| (t, Num::new(k))).collect(),
        );
        self.intern(node)
    }

    /// The constant and the merged, non-cancelled terms of `c + Σ kᵢ·tᵢ` (sums flattened if
    /// `flatten`, products split into coefficient and bare product).
    fn collect_terms(
        &mut self,
        constant: f64,
        terms: impl IntoIterator<Item = (Id, f64)>,
        flatten: bool,
    ) -> (f64, BTreeMap<Id, f64>) {
        let mut c = constant;
        let mut c_mag = constant.abs();
        // term -> (coefficient, sum of |contributions|) to detect cancellation to rounding noise
        let mut acc: BTreeMap<Id, (f64, f64)> = BTreeMap::new();
        let push = |acc: &mut BTreeMap<Id, (f64, f64)>, t: Id, k: f64| {
            let e = acc.entry(t).or_insert((0.0, 0.0));
            e.0 += k;
            e.1 += k.abs();
        };
        for (id, k) in terms {
            if k == 0.0 {
                continue;
            }
            match self.node(id).clone() {
                Node::Const(v) => {
                    let before = c;
                    c += k * v.get();
                    c_mag += (k * v.get()).abs();
                    if !c.is_finite() {
                        self.fault(|| {
                            format!(
                                "the sum of the constants {before:?} and {:?} overflows f64",
                                k * v.get()
                            )
                        });
                    }
                }
                Node::Add(c2, ts) if flatten => {
                    let before = c;
                    c += k * c2.get();
                    c_mag += (k * c2.get()).abs();
                    if !c.is_finite() {
                        self.fault(|| {
                            format!(
                                "the sum of the constants {before:?} and {:?} overflows f64",
                                k * c2.get()
                            )
                        });
                    }
                    for (t, k2) in ts.iter() {
                        push(&mut acc, *t, k * k2.get());
                    }
                }
                Node::Mul(c2, fs) if c2.get() != 1.0 => {
                    let bare = self.product(1.0, fs.iter().copied());
                    push(&mut acc, bare, k * c2.get());
                }
                _ => push(&mut acc, id, k),
            }
        }
        if !c.is_finite() {
            // Recorded above; keep the node well-formed (the caller refuses the graph).
            c = 0.0;
        } else if c.abs() <= CANCEL_EPS * c_mag {
            c = 0.0;
        }
        if let Some((_, (k, _))) = acc.iter().find(|(_, (k, _))| !k.is_finite()) {
            let k = *k;
            self.fault(|| format!("a coefficient of a sum overflows f64 ({k})"));
        }
        let terms = acc
            .into_iter()
            .filter(|(_, (k, mag))| k.is_finite() && k.abs() > CANCEL_EPS * mag)
            .map(|(t, (k, _))| (t, k))
            .collect();
        (c, terms)
    }

    /// Disjoint pairs `k·X·sin²a`, `k·X·cos²a` among `terms`, in ascending order of the sine
    /// term: the two terms, `X` and `k`.
    fn pythagorean_pairs(&mut self, terms: &BTreeMap<Id, f64>) -> Vec<(Id, Id, Id, f64)> {
        let mut used = std::collections::BTreeSet::new();
        let mut pairs = Vec::new();
        for (&t, &k) in terms.iter() {
            if used.contains(&t) {
                continue;
            }
            let Some((cos_term, rest)) = self.pythagorean_partner(t) else {
                continue;
            };
            if used.contains(&cos_term) {
                continue;
            }
            if let Some(&k2) = terms.get(&cos_term) {
                if (k - k2).abs() <= 1e-12 * k.abs() {
                    let rest = self.product(1.0, rest);
                    used.insert(t);
                    used.insert(cos_term);
                    pairs.push((t, cos_term, rest, k));
                }
            }
        }
        pairs
    }

    /// For a term `X·sin²a`, the existing node `X·cos²a` and the factors of `X`.
    fn pythagorean_partner(&self, t: Id) -> Option<(Id, Vec<(Id, i32)>)> {
        let Node::Mul(c, fs) = self.node(t).clone() else {
            return None;
        };
        debug_assert_eq!(c.get(), 1.0);
        let (pos, arg) = fs
            .iter()
            .enumerate()
            .find_map(|(i, (b, e))| match self.node(*b) {
                Node::Call(Func::Sin, a) if *e == 2 => Some((i, *a)),
                _ => None,
            })?;
        let cos = *self.index.get(&Node::Call(Func::Cos, arg))?;
        let mut with_cos: Vec<(Id, i32)> = fs.to_vec();
        with_cos[pos] = (cos, 2);
        // `cos` may already be a factor (X contains cos a): then the partner has a higher power.
        let mut merged: BTreeMap<Id, i32> = BTreeMap::new();
        for (b, e) in with_cos {
            *merged.entry(b).or_insert(0) += e;
        }
        let key = Node::Mul(Num::new(1.0), merged.into_iter().collect());
        let cos_term = *self.index.get(&key)?;
        let rest: Vec<(Id, i32)> = fs
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != pos)
            .map(|(_, f)| *f)
            .collect();
        Some((cos_term, rest))
    }

    /// `c · Π bᵢ^eᵢ`, canonicalised.
    pub fn product(&mut self, coeff: f64, factors: impl IntoIterator<Item = (Id, i32)>) -> Id {
        let mut c = coeff;
        let mut acc: BTreeMap<Id, i32> = BTreeMap::new();
        for (id, e) in factors {
            if e == 0 {
                continue;
            }
            let k = match self.node(id).clone() {
                Node::Const(v) if v.get() == 0.0 && e < 0 => {
                    self.fault(|| "a division by the constant 0".to_string());
                    *acc.entry(id).or_insert(0) += e;
                    continue;
                }
                Node::Const(v) => v.get(),
                Node::Mul(c2, fs) => {
                    for (b, e2) in fs.iter() {
                        *acc.entry(*b).or_insert(0) += e * e2;
                    }
                    c2.get()
                }
                _ => {
                    *acc.entry(id).or_insert(0) += e;
                    continue;
                }
            };
            let before = c;
            // `c / k` rather than `c · k⁻¹`, so a folded `a / b` is the IEEE quotient.
            c = match e {
                1 => c * k,
                -1 => c / k,
                e if e > 0 => c * k.powi(e),
                e => c / k.powi(-e),
            };
            if !c.is_finite() {
                self.fault(|| {
                    if e == 1 {
                        format!("the product of the constants {before:?} and {k:?} overflows f64")
                    } else {
                        format!("the constant product {before:?} · {k:?}^{e} is {c}")
                    }
                });
            }
        }
        if c == 0.0 {
            return self.num(0.0);
        }
        if !c.is_finite() {
            // Recorded above; keep the node well-formed (the caller refuses the graph).
            c = 1.0;
        }
        let fs: Vec<(Id, i32)> = acc.into_iter().filter(|(_, e)| *e != 0).collect();
        if fs.is_empty() {
            return self.num(c);
        }
        if c == 1.0 && fs.len() == 1 && fs[0].1 == 1 {
            return fs[0].0;
        }
        self.intern(Node::Mul(Num::new(c), fs.into()))
    }

    /// Every node reachable from `roots`, in ascending (topological) order.
    pub fn reachable(&self, roots: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            stack.extend(self.node(id).children());
        }
        seen.iter()
            .enumerate()
            .filter(|(_, s)| **s)
            .map(|(i, _)| Id(i as u32))
            .collect()
    }

    /// Whether the expression contains the symbol.
    pub fn depends_on(&self, root: Id, s: Sym) -> bool {
        let target = Node::Sym(s);
        match self.index.get(&target) {
            None => false,
            Some(&sid) => sid <= root && self.reachable(&[root]).binary_search(&sid).is_ok(),
        }
    }

    /// Rebuilds `roots` with symbols replaced by `map` (symbols it returns `None` for stay).
    pub fn substitute(&mut self, roots: &[Id], map: &dyn Fn(Sym) -> Option<f64>) -> Vec<Id> {
        let order = self.reachable(roots);
        let mut new: HashMap<Id, Id> = HashMap::with_capacity(order.len());
        for id in order {
            let n = match self.node(id).clone() {
                Node::Const(_) => id,
                Node::Sym(s) => match map(s) {
                    Some(v) => self.num(v),
                    None => id,
                },
                Node::Add(c, ts) => {
                    let ts: Vec<(Id, f64)> = ts.iter().map(|(t, k)| (new[t], k.get())).collect();
                    self.sum_terms(c.get(), ts)
                }
                Node::Mul(c, fs) => {
                    let fs: Vec<(Id, i32)> = fs.iter().map(|(b, e)| (new[b], *e)).collect();
                    self.product(c.get(), fs)
                }
                Node::Call(f, a) => {
                    let a = new[&a];
                    self.call(f, a)
                }
                Node::Atan2(y, x) => {
                    let (y, x) = (new[&y], new[&x]);
                    self.atan2(y, x)
                }
                Node::Pow(a, b) => {
                    let (a, b) = (new[&a], new[&b]);
                    self.pow(a, b)
                }
            };
            new.insert(id, n);
        }
        roots.iter().map(|r| new[r]).collect()
    }
}

#[cfg(test)]
mod tests;
