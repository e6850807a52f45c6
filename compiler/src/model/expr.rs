//! Model expressions after name resolution: parameters are indices, functions are known.
//!
//! The tree's depth is bounded by the parser's nesting limit ([`MAX_DEPTH`]): operator chains
//! (`a + b − c …`, `a · b / c …`) are one flat [`Expr::Chain`], so the recursive passes here
//! recurse only into nesting, never along a chain, and a megabyte-long sum is fine.
//!
//! Lowering to the DAG folds constants the way IEEE evaluation of the written expression does:
//! a sub-expression whose operands are all constants becomes the `f64` value of that operation
//! on them, and a fold that is not a finite number is refused ([`E_FOLD`], [`E_DERIVE_FOLD`]).
//!
//! [`MAX_DEPTH`]: crate::parse::syntax::MAX_DEPTH

use crate::diag::{Diagnostic, Error, Report};
use crate::expr::{Func, Graph, Id, Sym};
use crate::parse::syntax::{Ast, AstKind, BinOp, Span};

/// A constant fold in a model expression is not a finite number.
pub const E_FOLD: &str = "E0014";
/// A constant fold during derivation (or baking) is not a finite number.
pub const E_DERIVE_FOLD: &str = "E0015";
/// A divisor that is identically zero.
const E_DIV_ZERO: &str = "E0013";
/// At most this many of the known parameters are listed in an unknown-name hint.
pub const KNOWN_HINT_LIMIT: usize = 8;

/// A resolved expression over the model's parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Num(f64),
    Param(usize),
    /// A context variable (task coordinates: `x`, `r11`, a joint name, ...), by index into the
    /// names given to [`resolve_with`].
    Var(usize),
    Neg(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    /// `first op₁ x₁ op₂ x₂ …`, evaluated left to right (a flat `+`/`-` or `*`/`/` chain).
    Chain(Box<Expr>, Vec<(BinOp, Expr)>),
    Call(Func, Box<Expr>),
    Atan2(Box<Expr>, Box<Expr>),
}

/// A name-resolution or evaluation problem inside one expression string.
#[derive(Clone, Debug)]
pub struct ExprError {
    pub span: Span,
    pub code: &'static str,
    pub message: String,
    pub label: String,
    pub help: Option<String>,
}

/// `a op b` in `f64`, as the generated code computes it.
fn apply(op: BinOp, a: f64, b: f64) -> f64 {
    match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => a / b,
        BinOp::Pow => a.powf(b),
    }
}

impl Expr {
    /// A constant.
    pub fn num(v: f64) -> Expr {
        Expr::Num(v)
    }

    /// Value with the given parameter values.
    pub fn eval(&self, p: &[f64]) -> f64 {
        self.eval_at(p, &[])
    }

    /// Value with the given parameter values and context variables `vars` (a variable
    /// without a value is NaN: context variables have no value before kinematics exist).
    /// NaN propagates as in `f64`.
    pub fn eval_at(&self, p: &[f64], vars: &[f64]) -> f64 {
        match self {
            Expr::Num(v) => *v,
            Expr::Param(i) => p[*i],
            Expr::Var(i) => vars.get(*i).copied().unwrap_or(f64::NAN),
            Expr::Neg(a) => -a.eval_at(p, vars),
            Expr::Bin(op, a, b) => apply(*op, a.eval_at(p, vars), b.eval_at(p, vars)),
            Expr::Chain(first, rest) => rest.iter().fold(first.eval_at(p, vars), |acc, (op, x)| {
                apply(*op, acc, x.eval_at(p, vars))
            }),
            Expr::Call(f, a) => f.apply(a.eval_at(p, vars)),
            Expr::Atan2(y, x) => y.eval_at(p, vars).atan2(x.eval_at(p, vars)),
        }
    }

    /// Whether the expression refers to a context variable.
    pub fn uses_vars(&self) -> bool {
        match self {
            Expr::Var(_) => true,
            Expr::Num(_) | Expr::Param(_) => false,
            Expr::Neg(a) | Expr::Call(_, a) => a.uses_vars(),
            Expr::Bin(_, a, b) | Expr::Atan2(a, b) => a.uses_vars() || b.uses_vars(),
            Expr::Chain(first, rest) => {
                first.uses_vars() || rest.iter().any(|(_, x)| x.uses_vars())
            }
        }
    }

    /// The expression as a DAG node; `params[i]` is the node standing for parameter `i`.
    /// A fold that is not finite is left in `g.fold_fault()` for the caller.
    pub fn to_dag(&self, g: &mut Graph, params: &[Id]) -> Id {
        self.to_dag_with(g, params, &[])
    }

    /// As [`Expr::to_dag`], with `vars[i]` standing for context variable `i`.
    pub fn to_dag_with(&self, g: &mut Graph, params: &[Id], vars: &[Id]) -> Id {
        self.dag(g, params, vars)
    }

    fn dag(&self, g: &mut Graph, params: &[Id], vars: &[Id]) -> Id {
        let kids: Vec<Id> = match self {
            Expr::Num(v) => return g.num(*v),
            Expr::Param(i) => return params[*i],
            Expr::Var(i) => {
                return *vars.get(*i).unwrap_or_else(|| {
                    panic!("internal compiler error: context variable {i} unbound")
                })
            }
            Expr::Neg(a) | Expr::Call(_, a) => vec![a.dag(g, params, vars)],
            Expr::Bin(_, a, b) | Expr::Atan2(a, b) => {
                vec![a.dag(g, params, vars), b.dag(g, params, vars)]
            }
            Expr::Chain(first, rest) => std::iter::once(&**first)
                .chain(rest.iter().map(|(_, x)| x))
                .map(|x| x.dag(g, params, vars))
                .collect(),
        };
        combine(self, &kids, g)
    }
}

/// The node for `e` whose operands are already the nodes `kids` (in order). When every operand
/// is a constant, the node is the IEEE value of the operation on them (so a constant written in
/// the model folds to exactly what `f64` evaluation of it gives); a non-finite value is recorded
/// as the graph's fold fault.
fn combine(e: &Expr, kids: &[Id], g: &mut Graph) -> Id {
    let consts: Option<Vec<f64>> = kids.iter().map(|&k| g.as_const(k)).collect();
    if let Some(c) = consts {
        let v = match e {
            Expr::Neg(_) => -c[0],
            Expr::Call(f, _) => f.apply(c[0]),
            Expr::Bin(op, ..) => apply(*op, c[0], c[1]),
            Expr::Atan2(..) => c[0].atan2(c[1]),
            Expr::Chain(_, rest) => rest
                .iter()
                .zip(&c[1..])
                .fold(c[0], |acc, ((op, _), x)| apply(*op, acc, *x)),
            Expr::Num(_) | Expr::Param(_) | Expr::Var(_) => unreachable!("leaves have no operands"),
        };
        if v.is_finite() {
            return g.num(v);
        }
        // Build the node symbolically below: the graph records why it is not finite.
    }
    match e {
        Expr::Neg(_) => g.neg(kids[0]),
        Expr::Call(f, _) => g.call(*f, kids[0]),
        Expr::Atan2(..) => g.atan2(kids[0], kids[1]),
        Expr::Bin(op, ..) => match op {
            BinOp::Add => g.add(kids[0], kids[1]),
            BinOp::Sub => g.sub(kids[0], kids[1]),
            BinOp::Mul => g.mul(kids[0], kids[1]),
            BinOp::Div => g.div(kids[0], kids[1]),
            BinOp::Pow => g.pow(kids[0], kids[1]),
        },
        Expr::Chain(_, rest) if matches!(rest[0].0, BinOp::Add | BinOp::Sub) => {
            let signs = std::iter::once(1.0).chain(rest.iter().map(|(op, _)| {
                if *op == BinOp::Sub {
                    -1.0
                } else {
                    1.0
                }
            }));
            g.sum_terms(0.0, kids.iter().copied().zip(signs).collect::<Vec<_>>())
        }
        Expr::Chain(_, rest) => {
            let exps =
                std::iter::once(1).chain(
                    rest.iter()
                        .map(|(op, _)| if *op == BinOp::Div { -1 } else { 1 }),
                );
            g.product(1.0, kids.iter().copied().zip(exps).collect::<Vec<_>>())
        }
        Expr::Num(_) | Expr::Param(_) | Expr::Var(_) => unreachable!("leaves have no operands"),
    }
}

/// A derivation-time fold fault of `g` as an error for the model file `file` (the
/// [`crate::generate_model`] hook: faults inside one model expression were reported, located,
/// by the model stage already).
pub fn fold_fault_error(g: &Graph, file: &str) -> Result<(), Error> {
    let Some(f) = g.fold_fault() else {
        return Ok(());
    };
    let d = Diagnostic::error(
        E_DERIVE_FOLD,
        format!("deriving the dynamics leaves the range of f64: {}", f.what),
    )
    .label("not a finite number")
    .help(
        "the model's constants (masses, lengths, inertias, and parameter values when baked) \
         multiply to more than f64 holds (about 1.8e308); express them in other units",
    );
    Err(Error::Model(vec![Report {
        file: file.to_string(),
        source: String::new(),
        diagnostics: vec![d],
    }]))
}

const FUNCTIONS: [(&str, Func); 11] = [
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("sqrt", Func::Sqrt),
    ("abs", Func::Abs),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("tanh", Func::Tanh),
    ("asin", Func::Asin),
    ("acos", Func::Acos),
    // sign(0) = 0: Coulomb friction as written (tanh(v / v_s) is the smooth alternative).
    ("sign", Func::Sign),
];

/// Names an expression may use besides its parameters.
pub fn function_names() -> impl Iterator<Item = &'static str> {
    FUNCTIONS.iter().map(|f| f.0).chain(["atan2"])
}

/// The closest candidate to `name`, if it is close enough to be a plausible typo.
pub fn did_you_mean<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .map(|c| (strsim::levenshtein(name, c), c))
        .filter(|(d, c)| *d <= (name.len().max(c.len()) / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Resolves names in `ast` against the parameter list; `defaults` are the parameter values used
/// to reject divisions by a parameter that is zero by default.
pub fn resolve(ast: &Ast, names: &[String], defaults: &[f64]) -> Result<Expr, ExprError> {
    resolve_with(ast, names, defaults, &[])
}

/// As [`resolve`], with context variables `vars` (they take precedence over parameters; the
/// model stage rejects a parameter that shadows one).
///
/// Besides names, it checks what the expression folds to, on a scratch DAG where parameters
/// and variables are symbols (as in generated code with run-time parameters):
/// - a divisor that is identically zero (`θ − θ`, `l − l`) or zero at the default parameter
///   values is `E0013`; a divisor that depends on a joint or task variable and is not
///   identically zero (`r / cos(θ)`, `r / sin(θ + 1)`) is accepted, whatever value it has at
///   one configuration: it vanishes only at some configurations, a singularity like any other;
/// - a fold that is not a finite `f64` (`1e200 * m * 1e200`, `ln(0)`) is `E0014`, located at
///   the smallest sub-expression whose fold failed.
pub fn resolve_with(
    ast: &Ast,
    names: &[String],
    defaults: &[f64],
    vars: &[String],
) -> Result<Expr, ExprError> {
    let mut r = Resolver {
        names,
        defaults,
        vars,
        g: Graph::new(),
    };
    r.node(ast).map(|(e, _)| e)
}

struct Resolver<'a> {
    names: &'a [String],
    defaults: &'a [f64],
    vars: &'a [String],
    /// Scratch DAG of the expression, for the fold checks: parameter `i` is `Sym::Param(i)`,
    /// variable `j` is `Sym::Input(j)` (interned when used, so a model with many parameters
    /// does not pay for all of them in every expression).
    g: Graph,
}

impl Resolver<'_> {
    /// The resolved node and its scratch-DAG node.
    fn node(&mut self, ast: &Ast) -> Result<(Expr, Id), ExprError> {
        let (e, kids) = match &ast.kind {
            AstKind::Num(v) => (Expr::Num(*v), Vec::new()),
            AstKind::Name(n) if n == "pi" => (Expr::Num(std::f64::consts::PI), Vec::new()),
            AstKind::Name(n) => match self.vars.iter().position(|v| v == n) {
                Some(i) => return Ok((Expr::Var(i), self.g.sym(Sym::Input(i as u32)))),
                None => match self.names.iter().position(|p| p == n) {
                    Some(i) => return Ok((Expr::Param(i), self.g.sym(Sym::Param(i as u32)))),
                    None => return Err(self.unknown(n, ast.span)),
                },
            },
            AstKind::Neg(a) => {
                let (a, ia) = self.node(a)?;
                (Expr::Neg(Box::new(a)), vec![ia])
            }
            AstKind::Bin(op, a, b) => {
                let (ea, ia) = self.node(a)?;
                let (eb, ib) = self.node(b)?;
                if *op == BinOp::Div {
                    self.divisor(&eb, ib, b.span)?;
                }
                (Expr::Bin(*op, Box::new(ea), Box::new(eb)), vec![ia, ib])
            }
            AstKind::Chain(first, rest) => {
                let (ef, i0) = self.node(first)?;
                let mut kids = Vec::with_capacity(rest.len() + 1);
                kids.push(i0);
                let mut items = Vec::with_capacity(rest.len());
                for (op, x) in rest {
                    let (ex, ix) = self.node(x)?;
                    if *op == BinOp::Div {
                        self.divisor(&ex, ix, x.span)?;
                    }
                    kids.push(ix);
                    items.push((*op, ex));
                }
                (Expr::Chain(Box::new(ef), items), kids)
            }
            AstKind::Call(f, args) => self.call(f, args, ast.span)?,
        };
        let id = if kids.is_empty() {
            // `Num` or `pi`: finite by the lexer.
            e.dag(&mut self.g, &[], &[])
        } else {
            combine(&e, &kids, &mut self.g)
        };
        if let Some(f) = self.g.take_fold_fault() {
            return Err(ExprError {
                span: ast.span,
                code: E_FOLD,
                message: format!("constant folding leaves the range of f64: {}", f.what),
                label: "not a finite number".into(),
                help: Some(
                    "f64 holds magnitudes up to about 1.8e308 and `ln`, `sqrt`, `asin`, `acos` \
                     need an argument in their domain: change the constants or their units"
                        .into(),
                ),
            });
        }
        Ok((e, id))
    }

    /// Rejects a divisor that is zero for every value of its variables or at the defaults.
    fn divisor(&self, e: &Expr, id: Id, span: Span) -> Result<(), ExprError> {
        let message = if self.g.is_zero(id) {
            "division by an expression that is identically zero"
        } else if e.eval(self.defaults) == 0.0 {
            "division by zero at the default parameter values"
        } else {
            return Ok(());
        };
        Err(ExprError {
            span,
            code: E_DIV_ZERO,
            message: message.into(),
            label: "this is 0".into(),
            help: Some(if self.g.is_zero(id) {
                "it is 0 whatever the parameters and variables are: remove the division".into()
            } else {
                "give the parameter a non-zero default value".into()
            }),
        })
    }

    fn call(&mut self, f: &str, args: &[Ast], span: Span) -> Result<(Expr, Vec<Id>), ExprError> {
        let arity = if f == "atan2" { 2 } else { 1 };
        let known = FUNCTIONS.iter().find(|(n, _)| *n == f).map(|x| x.1);
        if known.is_none() && f != "atan2" {
            return Err(ExprError {
                span,
                code: "E0012",
                message: format!("unknown function `{f}`"),
                label: "not a function".into(),
                help: Some(match did_you_mean(f, function_names()) {
                    Some(c) => format!("did you mean `{c}`?"),
                    None => format!(
                        "the functions are {}",
                        function_names().collect::<Vec<_>>().join(", ")
                    ),
                }),
            });
        }
        if args.len() != arity {
            return Err(ExprError {
                span,
                code: "E0012",
                message: format!(
                    "`{f}` takes {arity} argument{}, found {}",
                    if arity == 1 { "" } else { "s" },
                    args.len()
                ),
                label: "wrong number of arguments".into(),
                help: None,
            });
        }
        let mut es = Vec::with_capacity(arity);
        let mut ids = Vec::with_capacity(arity);
        for a in args {
            let (e, id) = self.node(a)?;
            es.push(e);
            ids.push(id);
        }
        let mut es = es.into_iter();
        let first = Box::new(es.next().expect("arity checked"));
        let e = match known {
            Some(func) => Expr::Call(func, first),
            None => Expr::Atan2(first, Box::new(es.next().expect("arity checked"))),
        };
        Ok((e, ids))
    }

    fn unknown(&self, n: &str, span: Span) -> ExprError {
        let (names, vars) = (self.names, self.vars);
        let help = did_you_mean(
            n,
            names.iter().chain(vars).map(String::as_str).chain(["pi"]),
        )
        .map(|c| format!("did you mean `{c}`?"))
        .unwrap_or_else(|| {
            if names.is_empty() {
                "declare it under `parameters:`".to_string()
            } else {
                format!(
                    "declare it under `parameters:` (known: {})",
                    known_hint(n, names)
                )
            }
        });
        ExprError {
            span,
            code: "E0011",
            message: if vars.is_empty() {
                format!("unknown parameter `{n}`")
            } else {
                format!("unknown name `{n}`: not a parameter, joint or task variable")
            },
            label: if vars.is_empty() {
                "not a parameter"
            } else {
                "unknown name"
            }
            .into(),
            help: Some(help),
        }
    }
}

/// The known parameters for a hint: all of them when there are at most [`KNOWN_HINT_LIMIT`],
/// else the closest ones to `name` by edit distance (ties in declaration order) and a count of
/// the rest.
fn known_hint(name: &str, names: &[String]) -> String {
    if names.len() <= KNOWN_HINT_LIMIT {
        return names.join(", ");
    }
    let mut ranked: Vec<(usize, usize)> = names
        .iter()
        .enumerate()
        .map(|(i, c)| (strsim::levenshtein(name, c), i))
        .collect();
    ranked.sort_unstable();
    let shown: Vec<&str> = ranked[..KNOWN_HINT_LIMIT]
        .iter()
        .map(|&(_, i)| names[i].as_str())
        .collect();
    format!(
        "{} and {} more",
        shown.join(", "),
        names.len() - KNOWN_HINT_LIMIT
    )
}
