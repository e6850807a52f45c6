//! Model expressions after name resolution: parameters are indices, functions are known.

use crate::expr::{Func, Graph, Id};
use crate::parse::syntax::{Ast, AstKind, BinOp, Span};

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
    pub fn eval_at(&self, p: &[f64], vars: &[f64]) -> f64 {
        match self {
            Expr::Num(v) => *v,
            Expr::Param(i) => p[*i],
            Expr::Var(i) => vars.get(*i).copied().unwrap_or(f64::NAN),
            Expr::Neg(a) => -a.eval_at(p, vars),
            Expr::Bin(op, a, b) => {
                let (a, b) = (a.eval_at(p, vars), b.eval_at(p, vars));
                match op {
                    BinOp::Add => a + b,
                    BinOp::Sub => a - b,
                    BinOp::Mul => a * b,
                    BinOp::Div => a / b,
                    BinOp::Pow => a.powf(b),
                }
            }
            Expr::Call(f, a) => f.apply(a.eval_at(p, vars)),
            Expr::Atan2(y, x) => y.eval_at(p, vars).atan2(x.eval_at(p, vars)),
        }
    }

    /// The expression as a DAG node; `params[i]` is the node standing for parameter `i`.
    pub fn to_dag(&self, g: &mut Graph, params: &[Id]) -> Id {
        self.to_dag_with(g, params, &[])
    }

    /// As [`Expr::to_dag`], with `vars[i]` standing for context variable `i`.
    pub fn to_dag_with(&self, g: &mut Graph, params: &[Id], vars: &[Id]) -> Id {
        self.dag(g, params, vars)
    }

    fn dag(&self, g: &mut Graph, params: &[Id], vars: &[Id]) -> Id {
        match self {
            Expr::Num(v) => g.num(*v),
            Expr::Param(i) => params[*i],
            Expr::Var(i) => *vars
                .get(*i)
                .unwrap_or_else(|| panic!("internal compiler error: context variable {i} unbound")),
            Expr::Neg(a) => {
                let a = a.dag(g, params, vars);
                g.neg(a)
            }
            Expr::Bin(op, a, b) => {
                let a = a.dag(g, params, vars);
                let b = b.dag(g, params, vars);
                match op {
                    BinOp::Add => g.add(a, b),
                    BinOp::Sub => g.sub(a, b),
                    BinOp::Mul => g.mul(a, b),
                    BinOp::Div => g.div(a, b),
                    BinOp::Pow => g.pow(a, b),
                }
            }
            Expr::Call(f, a) => {
                let a = a.dag(g, params, vars);
                g.call(*f, a)
            }
            Expr::Atan2(y, x) => {
                let y = y.dag(g, params, vars);
                let x = x.dag(g, params, vars);
                g.atan2(y, x)
            }
        }
    }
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
pub fn resolve_with(
    ast: &Ast,
    names: &[String],
    defaults: &[f64],
    vars: &[String],
) -> Result<Expr, ExprError> {
    let resolve =
        |a: &Ast, names: &[String], defaults: &[f64]| resolve_with(a, names, defaults, vars);
    let e = match &ast.kind {
        AstKind::Num(v) => Expr::Num(*v),
        AstKind::Name(n) if n == "pi" => Expr::Num(std::f64::consts::PI),
        AstKind::Name(n) if vars.contains(n) => {
            Expr::Var(vars.iter().position(|v| v == n).expect("checked"))
        }
        AstKind::Name(n) => match names.iter().position(|p| p == n) {
            Some(i) => Expr::Param(i),
            None => {
                let help = did_you_mean(
                    n,
                    names.iter().chain(vars).map(String::as_str).chain(["pi"]),
                )
                .map(|c| format!("did you mean `{c}`?"))
                .or_else(|| {
                    Some(if names.is_empty() {
                        "declare it under `parameters:`".to_string()
                    } else {
                        format!(
                            "declare it under `parameters:` (known: {})",
                            names.join(", ")
                        )
                    })
                });
                return Err(ExprError {
                    span: ast.span,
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
                    help,
                });
            }
        },
        AstKind::Neg(a) => Expr::Neg(Box::new(resolve(a, names, defaults)?)),
        AstKind::Bin(op, a, b) => {
            let (ra, rb) = (resolve(a, names, defaults)?, resolve(b, names, defaults)?);
            if *op == BinOp::Div && rb.eval(defaults) == 0.0 {
                return Err(ExprError {
                    span: b.span,
                    code: "E0013",
                    message: "division by zero at the default parameter values".into(),
                    label: "this is 0".into(),
                    help: Some("give the parameter a non-zero default value".into()),
                });
            }
            Expr::Bin(*op, Box::new(ra), Box::new(rb))
        }
        AstKind::Call(f, args) => {
            let arity = if f == "atan2" { 2 } else { 1 };
            let known = FUNCTIONS.iter().find(|(n, _)| n == f).map(|x| x.1);
            if known.is_none() && f != "atan2" {
                return Err(ExprError {
                    span: ast.span,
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
                    span: ast.span,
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
            let mut rs = Vec::with_capacity(args.len());
            for a in args {
                rs.push(resolve(a, names, defaults)?);
            }
            let mut rs = rs.into_iter();
            let first = Box::new(rs.next().expect("arity checked"));
            match known {
                Some(func) => Expr::Call(func, first),
                None => Expr::Atan2(first, Box::new(rs.next().expect("arity checked"))),
            }
        }
    };
    Ok(e)
}
