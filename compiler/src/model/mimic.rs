//! Mimic joints: `mimic: { joint, multiplier, offset }` makes a joint's variable
//! `q = a·q_master + b`, so it is no generalized coordinate. Bodies stay per joint; the
//! dynamics stage feeds them the expression and reduces the joint-level outputs with the
//! constant incidence `A` (`dynamics::mimic`).
//!
//! A chain (a mimic of a mimic) is resolved to the independent joint at its end: the composed
//! map is again `a·q + b`. A cycle, an unknown joint, a multiplier of 0 (the joint would be
//! fixed: model it as a fixed transform) and mimic joints in a closed chain are errors.

use super::ctx::Ctx;
use super::expr::did_you_mean;
use super::{bin, Expr, Model};
use crate::diag::Diagnostic;
use crate::parse::ast;
use crate::parse::syntax::BinOp;

/// The joint follows joint `joint` (an independent joint, chains resolved):
/// `q = multiplier · q_joint + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    pub joint: usize,
    pub multiplier: Expr,
    pub offset: Expr,
}

impl Model {
    /// The joints that are generalized coordinates (all but the mimic joints), in order:
    /// coordinate `k` is joint `coordinate_joints()[k]`.
    pub fn coordinate_joints(&self) -> Vec<usize> {
        (self.joints.iter().enumerate())
            .filter(|(_, j)| j.mimic.is_none())
            .map(|(i, _)| i)
            .collect()
    }

    /// Whether any joint mimics another.
    pub fn has_mimic(&self) -> bool {
        self.joints.iter().any(|j| j.mimic.is_some())
    }
}

fn closed_chain(name: &str, i: usize) -> Diagnostic {
    Diagnostic::error(
        "E0029",
        format!("joint `{name}` mimics another joint in a closed-chain mechanism"),
    )
    .at(format!("joints[{i}].mimic"))
    .label("not supported in a closed chain")
    .help("write the coupling as a constraint (`constraints:`), or open the chain")
}

/// Each joint's [`Mimic`] (`None` for an independent joint), chains resolved; every problem
/// reported. `closed`: the tree is closed by loops or constraints.
pub(super) fn lower_mimics(
    cx: &mut Ctx<'_>,
    f: &ast::ModelFile,
    closed: bool,
) -> Vec<Option<Mimic>> {
    let names: Vec<&str> = f.joints.iter().map(|j| j.name.as_str()).collect();
    // Direct links `(master, a, b)`, before chains are resolved.
    let mut direct: Vec<Option<(usize, Expr, Expr)>> = vec![None; f.joints.len()];
    for (i, j) in f.joints.iter().enumerate() {
        let Some(m) = &j.mimic else { continue };
        let path = format!("joints[{i}].mimic");
        if closed {
            cx.report(closed_chain(&j.name, i));
            continue;
        }
        let master = names.iter().position(|n| *n == m.joint);
        let Some(master) = master else {
            let mut d = Diagnostic::error(
                "E0027",
                format!(
                    "joint `{}` mimics joint `{}`, which does not exist",
                    j.name, m.joint
                ),
            )
            .at(format!("{path}.joint"))
            .label("unknown joint");
            let others = names.iter().copied().filter(|n| *n != j.name);
            if let Some(c) = did_you_mean(&m.joint, others) {
                d = d.help(format!("did you mean `{c}`?"));
            }
            cx.report(d);
            continue;
        };
        let a = match &m.multiplier {
            Some(r) => cx.expr(r, &format!("{path}.multiplier")),
            None => Some(Expr::num(1.0)),
        };
        let b = match &m.offset {
            Some(r) => cx.expr(r, &format!("{path}.offset")),
            None => Some(Expr::num(0.0)),
        };
        let (Some(a), Some(b)) = (a, b) else { continue };
        if a.eval(&cx.defaults) == 0.0 {
            cx.report(
                Diagnostic::error(
                    "E0028",
                    format!("joint `{}` mimics `{}` with multiplier 0", j.name, m.joint),
                )
                .at(format!("{path}.multiplier"))
                .label("zero multiplier")
                .help("a joint that never moves is a fixed transform: fold it into the next joint's placement, or give a nonzero multiplier"),
            );
            continue;
        }
        direct[i] = Some((master, a, b));
    }
    let mut out = vec![None; f.joints.len()];
    for start in 0..f.joints.len() {
        let Some((mut master, a, b)) = direct[start].clone() else {
            continue;
        };
        let (mut a, mut b) = (a, b);
        let mut seen = vec![start];
        // q_start = a·q_master + b; while the master mimics `a'·q + b'`, compose.
        while let Some((next, a2, b2)) = &direct[master] {
            if seen.contains(&master) {
                // Reported once, from the cycle's first joint (a chain that runs into a cycle
                // from outside says nothing more).
                if master != start || seen.iter().any(|&k| k < start) {
                    break;
                }
                let cycle: Vec<&str> = seen.iter().map(|&k| names[k]).collect();
                cx.report(
                    Diagnostic::error(
                        "E0027",
                        format!(
                            "mimic joints form a cycle: {} → {}",
                            cycle.join(" → "),
                            names[master]
                        ),
                    )
                    .at(format!("joints[{start}].mimic.joint"))
                    .label("no independent joint at the end")
                    .help("one joint of the cycle must be a coordinate: remove its `mimic`"),
                );
                break;
            }
            seen.push(master);
            b = bin(BinOp::Add, bin(BinOp::Mul, a.clone(), b2.clone()), b);
            a = bin(BinOp::Mul, a, a2.clone());
            master = *next;
        }
        if direct[master].is_none() {
            out[start] = Some(Mimic {
                joint: master,
                multiplier: a,
                offset: b,
            });
        }
    }
    out
}
