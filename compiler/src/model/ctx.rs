//! The lowering context: the source, the diagnostics so far, the parameter names and their
//! defaults, and the expression readers every part of the lowering shares.

use super::expr::{self, Expr};
use crate::diag::Diagnostic;
use crate::parse::ast::RawExpr;
use crate::parse::syntax;
use crate::parse::Locator;

/// Whether an expression refers to a context variable.
fn uses_vars(e: &Expr) -> bool {
    e.uses_vars()
}

pub(super) struct Ctx<'a> {
    pub(super) source: &'a str,
    pub(super) locator: &'a Locator,
    pub(super) diags: Vec<Diagnostic>,
    pub(super) names: Vec<String>,
    pub(super) defaults: Vec<f64>,
}

impl Ctx<'_> {
    pub(super) fn report(&mut self, d: Diagnostic) {
        let loc = self.locator.node(self.source, &d.path);
        let d = if d.location.is_none() {
            d.located(loc)
        } else {
            d
        };
        self.diags.push(d);
    }

    pub(super) fn expr(&mut self, raw: &RawExpr, path: &str) -> Option<Expr> {
        self.expr_with(raw, path, &[])
    }

    /// An expression that may also use the context variables `vars` (checked for finiteness
    /// only when it uses none).
    pub(super) fn expr_with(&mut self, raw: &RawExpr, path: &str, vars: &[String]) -> Option<Expr> {
        let ast = match syntax::parse(&raw.0) {
            Ok(a) => a,
            Err(e) => {
                let loc = self
                    .locator
                    .in_scalar(self.source, path, e.span.start, e.span.end);
                self.report(
                    Diagnostic::error("E0010", format!("cannot parse expression: {}", e.message))
                        .at(path)
                        .located(loc)
                        .label("here"),
                );
                return None;
            }
        };
        match expr::resolve_with(&ast, &self.names, &self.defaults, vars) {
            Ok(e) => {
                let v = e.eval(&self.defaults);
                if !v.is_finite() && !uses_vars(&e) {
                    let loc = self.locator.in_scalar(self.source, path, 0, raw.0.len());
                    self.report(
                        Diagnostic::error(
                            "E0013",
                            format!(
                                "expression `{}` evaluates to {v} at the default parameter values",
                                raw.0
                            ),
                        )
                        .at(path)
                        .located(loc)
                        .label("not a finite number"),
                    );
                    return None;
                }
                Some(e)
            }
            Err(e) => {
                let loc = self
                    .locator
                    .in_scalar(self.source, path, e.span.start, e.span.end);
                let mut d = Diagnostic::error(e.code, e.message)
                    .at(path)
                    .located(loc)
                    .label(e.label);
                if let Some(h) = e.help {
                    d = d.help(h);
                }
                self.report(d);
                None
            }
        }
    }

    pub(super) fn vec3(&mut self, raw: &[RawExpr], path: &str) -> Option<[Expr; 3]> {
        if raw.len() != 3 {
            self.report(
                Diagnostic::error(
                    "E0040",
                    format!("expected 3 components, found {}", raw.len()),
                )
                .at(path)
                .label("wrong dimension"),
            );
            return None;
        }
        let x = self.expr(&raw[0], &format!("{path}[0]"));
        let y = self.expr(&raw[1], &format!("{path}[1]"));
        let z = self.expr(&raw[2], &format!("{path}[2]"));
        Some([x?, y?, z?])
    }

    /// A planar 2-vector (`what` names it in the message); absent = zero. `vars` as in
    /// [`Ctx::expr_with`].
    pub(super) fn opt_vec2(
        &mut self,
        raw: Option<&Vec<RawExpr>>,
        path: &str,
        what: &str,
        vars: &[String],
    ) -> Option<[Expr; 2]> {
        match raw {
            None => Some([Expr::num(0.0), Expr::num(0.0)]),
            Some(v) if v.len() == 2 => {
                let a = self.expr_with(&v[0], &format!("{path}[0]"), vars);
                let b = self.expr_with(&v[1], &format!("{path}[1]"), vars);
                a.zip(b).map(|(a, b)| [a, b])
            }
            Some(v) => {
                self.report(
                    Diagnostic::error(
                        "E0040",
                        format!("a planar {what} has 2 components, found {}", v.len()),
                    )
                    .at(path)
                    .label("wrong dimension"),
                );
                None
            }
        }
    }

    pub(super) fn opt_vec3(&mut self, raw: Option<&Vec<RawExpr>>, path: &str) -> Option<[Expr; 3]> {
        match raw {
            Some(r) => self.vec3(r, path),
            None => Some(zero3()),
        }
    }

    /// As [`Ctx::opt_vec3`], over the context variables `vars`.
    pub(super) fn opt_vec3_with(
        &mut self,
        raw: Option<&Vec<RawExpr>>,
        path: &str,
        vars: &[String],
    ) -> Option<[Expr; 3]> {
        match raw {
            None => Some(zero3()),
            Some(v) if v.len() == 3 => {
                let c: Vec<Option<Expr>> = (0..3)
                    .map(|i| self.expr_with(&v[i], &format!("{path}[{i}]"), vars))
                    .collect();
                let [x, y, z]: [Option<Expr>; 3] = c.try_into().ok()?;
                Some([x?, y?, z?])
            }
            Some(v) => {
                self.report(
                    Diagnostic::error("E0040", format!("expected 3 components, found {}", v.len()))
                        .at(path)
                        .label("wrong dimension"),
                );
                None
            }
        }
    }

    /// A point of a loop closure or force: (x, y) in the plane (z = 0) or (x, y, z); absent =
    /// the frame origin.
    pub(super) fn point(&mut self, raw: Option<&Vec<RawExpr>>, path: &str) -> Option<[Expr; 3]> {
        match raw {
            Some(v) if v.len() == 2 => {
                let [x, y] = self.opt_vec2(Some(v), path, "point", &[])?;
                Some([x, y, Expr::num(0.0)])
            }
            Some(v) if v.len() != 3 => {
                self.report(
                    Diagnostic::error(
                        "E0040",
                        format!("a point has 2 (x, y) or 3 components, found {}", v.len()),
                    )
                    .at(path)
                    .label("wrong dimension"),
                );
                None
            }
            _ => self.opt_vec3(raw, path),
        }
    }

    /// The base axes of a loop closure at `path` (default x, y and, unless `planar`, z). A
    /// z row between two points of the base plane is identically zero, so it is refused.
    pub(super) fn loop_axes(
        &mut self,
        raw: Option<&Vec<String>>,
        path: &str,
        planar: bool,
    ) -> Vec<usize> {
        let all = ["x".to_string(), "y".to_string(), "z".to_string()];
        let names = raw.map_or(&all[..if planar { 2 } else { 3 }], Vec::as_slice);
        let mut axes = Vec::new();
        for (ai, axis) in names.iter().enumerate() {
            match axis.as_str() {
                "x" => axes.push(0),
                "y" => axes.push(1),
                "z" if !planar => axes.push(2),
                "z" => self.report(
                    Diagnostic::error(
                        "E0074",
                        "a loop closure between planar bodies has no z axis",
                    )
                    .at(format!("{path}.axes[{ai}]"))
                    .label("both points stay in the base x–y plane")
                    .help("planar loop closures coincide along `x` and/or `y`"),
                ),
                _ => self.report(
                    Diagnostic::error("E0074", format!("unknown axis `{axis}`"))
                        .at(format!("{path}.axes[{ai}]"))
                        .label("not an axis")
                        .help(if planar {
                            "planar loop closures coincide along `x` and/or `y`"
                        } else {
                            "loop closures coincide along `x`, `y` and/or `z`"
                        }),
                ),
            }
        }
        axes
    }
}

pub(super) fn zero3() -> [Expr; 3] {
    [Expr::num(0.0), Expr::num(0.0), Expr::num(0.0)]
}
