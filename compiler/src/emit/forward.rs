//! The `ForwardDynamics` impl: the generated `LᵀDL` or articulated-body body of
//! `dynamics::forward`, or an empty impl (the runtime's numeric default) where it is not built.

use super::stats::OpStats;
use super::{bind, body, checks, doc_attr, lower_discard};
use crate::dynamics::forward::{Algorithm, ForwardQuantities};
use crate::dynamics::Quantities;
use crate::expr::{Graph, Id};
use crate::model::Model;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// `impl ForwardDynamics<N> for Ty`, with the generated override when `qs` has one.
pub(super) fn emit(
    model: &Model,
    g: &Graph,
    qs: &Quantities,
    ty: &TokenStream,
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let n = qs.dof;
    let nlit = Literal::usize_unsuffixed(n);
    let Some(fd) = &qs.forward_dynamics else {
        return quote!(impl ForwardDynamics<#nlit> for #ty {});
    };
    let vec_ty = quote!(SVector<f64, #nlit>);
    // Constant pivots are decided here: a valid one needs no test, the first invalid one makes
    // the function fail always (after the tests of the pivots eliminated before it).
    let failing = fd
        .pivots
        .iter()
        .position(|p| g.as_const(p.1).is_some_and(|v| !checks::pivot_ok(v)));
    let considered = &fd.pivots[..failing.unwrap_or(fd.pivots.len())];
    let tested: Vec<(usize, Id)> = considered
        .iter()
        .copied()
        .filter(|p| g.as_const(p.1).is_none())
        .collect();
    let mut roots: Vec<Id> = match failing {
        Some(_) => Vec::new(),
        None => fd.qdd.clone(),
    };
    let n_out = roots.len();
    roots.extend(tested.iter().map(|p| p.1));
    let b = body::emit(
        g,
        &roots,
        &|i| {
            let f = format_ident!("{}", model.params[i].name);
            quote!(p.#f)
        },
        &|k| {
            let k = Literal::usize_unsuffixed(k as usize);
            (quote!(tau[#k]), "tau")
        },
        // `ForwardDynamics` extends `Dynamics<N>`, so it exists in `f64` only.
        super::Scalar::F64,
    );
    // The row names the algorithm.
    stats.push((format!("forward_dynamics/{}", fd.algorithm.name()), b.stats));
    // The algorithm not chosen, measured on a scratch graph and not emitted.
    if let Some((alg, s)) = fd.other {
        stats.push((format!("  ({} unused)", alg.name()), s));
    }
    let checks = tested
        .iter()
        .zip(&b.outputs[n_out..])
        .map(|((joint, _), r)| {
            let joint = Literal::usize_unsuffixed(*joint);
            // Only non-constant pivots are tested, so `v` is never an untyped literal.
            quote! {
                let v = #r;
                if !(v > 0.0 && v.is_finite()) {
                    return Err(NotPositiveDefinite { joint: #joint, value: v });
                }
            }
        });
    let bind_params = bind(&quote!(self), &b);
    let stmts = &b.stmts;
    let mut text = doc(fd);
    let (discard, tail) = match failing {
        Some(f) => {
            let (joint, pivot) = fd.pivots[f];
            let value = g.as_const(pivot).unwrap_or(0.0);
            text.push_str(&format!(
                "\n\nAlways fails: the pivot of joint {joint} is the constant {value}."
            ));
            let (jl, vl) = (
                Literal::usize_unsuffixed(joint),
                super::Scalar::F64.float(value),
            );
            (
                lower_discard(&["q", "qd", "tau", "out"], &b.uses),
                quote!(Err(NotPositiveDefinite { joint: #jl, value: #vl })),
            )
        }
        None => {
            let writes = b.outputs[..n_out].iter().enumerate().map(|(i, o)| {
                let i = Literal::usize_unsuffixed(i);
                quote!(out[#i] = #o;)
            });
            (
                lower_discard(&["q", "qd", "tau"], &b.uses),
                quote!(#(#writes)* Ok(())),
            )
        }
    };
    let doc = doc_attr(&text);
    quote! {
        impl ForwardDynamics<#nlit> for #ty {
            #doc
            fn forward_dynamics_into(
                &self,
                q: &#vec_ty,
                qd: &#vec_ty,
                tau: &#vec_ty,
                out: &mut #vec_ty,
            ) -> Result<(), NotPositiveDefinite> {
                #discard
                #bind_params
                #(#stmts)*
                #(#checks)*
                #tail
            }
        }
    }
}

fn doc(fd: &ForwardQuantities) -> String {
    let costs: Vec<String> = fd
        .costs
        .iter()
        .map(|(name, c)| format!("{name}: {c}"))
        .collect();
    let how = match fd.algorithm {
        Algorithm::Ltdl => format!(
            "by `M = LᵀDL` from the tips (Featherstone's LTDL: the tree's branch sparsity, no \
             fill-in) and two sparse triangular solves, bias form `{}`",
            fd.chosen
        ),
        Algorithm::Aba => "by the articulated-body algorithm (Featherstone's ABA, one reciprocal \
             per articulated inertia `D` about a joint axis)"
            .to_string(),
    };
    format!(
        "Forward dynamics `q̈ = M⁻¹(τ − C q̇ − G − F)` {how}, every pivot tested before anything \
         is written. The cheapest candidate by operation count (add+mul+div: {}).",
        costs.join(", ")
    )
}
