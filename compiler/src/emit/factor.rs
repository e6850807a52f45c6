//! The `Factorizations` impl: the kernels of `decompose` as straight-line functions.

use super::scalar::Scalar;
use super::stats::OpStats;
use super::{body, doc_attr, lower_discard};
use crate::decompose::{Arg, Kernel, Kernels, Output, Slot};
use crate::expr::Id;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

fn read(slot: &Slot) -> TokenStream {
    let arg = format_ident!("{}", slot.arg);
    let base = match slot.field {
        Some(f) => {
            let f = format_ident!("{}", f);
            quote!(#arg.#f)
        }
        None => quote!(#arg),
    };
    let i = Literal::usize_unsuffixed(slot.i);
    match slot.j {
        Some(j) => {
            let j = Literal::usize_unsuffixed(j);
            quote!(#base[(#i, #j)])
        }
        None => quote!(#base[#i]),
    }
}

/// `impl Factorizations<N> for Ty { ... }` and the operation counts of its functions.
pub fn emit(
    kernels: &Kernels,
    n: usize,
    ty: &TokenStream,
    scalar: Scalar,
) -> (TokenStream, Vec<(String, OpStats)>) {
    let nlit = Literal::usize_unsuffixed(n);
    let s = scalar.ty();
    let sarg = scalar.trait_arg();
    let mat = quote!(SMatrix<#s, #nlit, #nlit>);
    let ldlt = quote!(Ldlt<#nlit #sarg>);
    let mut fns = Vec::new();
    let mut stats = Vec::new();
    for k in &kernels.kernels {
        let mut roots: Vec<_> = match &k.output {
            Output::Matrix(v) => v.clone(),
            Output::Ldlt { l, d } => l.iter().chain(d).copied().collect(),
        };
        // Constant pivots are decided here: a valid one needs no test; the first invalid one
        // makes the function fail always (only a closed chain gets here: a joint tree with a
        // constant zero pivot is rejected by `checks::constants`).
        let g = &kernels.graph;
        let failing = k
            .pivots
            .iter()
            .position(|p| g.as_const(p.1).is_some_and(|v| scalar.constant_pivot(v).0));
        if let Some(f) = failing {
            fns.push(always_failing(
                kernels, k, f, &mat, &ldlt, scalar, &mut stats,
            ));
            continue;
        }
        let tested: Vec<(usize, Id)> = k
            .pivots
            .iter()
            .copied()
            .filter(|p| g.as_const(p.1).is_none())
            .collect();
        roots.extend(tested.iter().map(|p| p.1));
        let b = body::emit(
            &kernels.graph,
            &roots,
            &|_| unreachable!("internal compiler error: parameter in a factorization kernel"),
            &|slot| {
                let s = &kernels.slots[slot as usize];
                (read(s), s.arg)
            },
            scalar,
        );
        stats.push((k.name.trim_end_matches("_into").to_string(), b.stats));
        let refs = &b.outputs;
        let mut writes = Vec::new();
        match &k.output {
            Output::Matrix(v) => {
                for (idx, _) in v.iter().enumerate() {
                    let (i, j) = (
                        Literal::usize_unsuffixed(idx / n),
                        Literal::usize_unsuffixed(idx % n),
                    );
                    let r = &refs[idx];
                    writes.push(quote!(out[(#i, #j)] = #r;));
                }
            }
            Output::Ldlt { l, d } => {
                for idx in 0..l.len() {
                    let (i, j) = (
                        Literal::usize_unsuffixed(idx / n),
                        Literal::usize_unsuffixed(idx % n),
                    );
                    let r = &refs[idx];
                    writes.push(quote!(out.l[(#i, #j)] = #r;));
                }
                for idx in 0..d.len() {
                    let i = Literal::usize_unsuffixed(idx);
                    let r = &refs[l.len() + idx];
                    writes.push(quote!(out.d[#i] = #r;));
                }
            }
        }
        let pivot_refs = &refs[refs.len() - tested.len()..];
        let checks: Vec<TokenStream> = tested
            .iter()
            .zip(pivot_refs)
            .map(|((joint, _), r)| {
                let joint = Literal::usize_unsuffixed(*joint);
                let value = scalar.wide(quote!(v));
                // Only non-constant pivots are tested, so `v` is never an untyped literal.
                let fails = scalar.pivot_fails(quote!(v));
                quote! {
                    let v = #r;
                    if #fails {
                        return Err(NotPositiveDefinite { joint: #joint, value: #value });
                    }
                }
            })
            .collect();
        let args = arg_list(k, &mat, &ldlt);
        let names: Vec<&str> = k.args.iter().map(|a| a.0).collect();
        let discard = lower_discard(&names, &b.uses);
        let out_ty = match k.output {
            Output::Matrix(_) => mat.clone(),
            Output::Ldlt { .. } => ldlt.clone(),
        };
        let fname = format_ident!("{}", k.name);
        let doc = doc_attr(k.doc);
        let stmts = &b.stmts;
        let item = if k.pivots.is_empty() {
            quote! {
                #doc
                fn #fname(&self, #(#args,)* out: &mut #out_ty) {
                    #discard
                    #(#stmts)*
                    #(#writes)*
                }
            }
        } else {
            quote! {
                #doc
                fn #fname(&self, #(#args,)* out: &mut #out_ty) -> Result<(), NotPositiveDefinite> {
                    #discard
                    #(#stmts)*
                    #(#checks)*
                    #(#writes)*
                    Ok(())
                }
            }
        };
        fns.push(item);
    }
    (
        quote! {
            impl Factorizations<#nlit #sarg> for #ty {
                #(#fns)*
            }
        },
        stats,
    )
}

fn arg_list(k: &Kernel, mat: &TokenStream, ldlt: &TokenStream) -> Vec<TokenStream> {
    k.args
        .iter()
        .map(|(name, arg)| {
            let id = format_ident!("{}", name);
            match arg {
                Arg::Mat(_) => quote!(#id: &#mat),
                Arg::Ldlt(_) => quote!(#id: &#ldlt),
            }
        })
        .collect()
}

/// A kernel whose pivot `failing` is a constant that fails the test: the pivots before it are
/// tested as usual, then the function returns that pivot's error (nothing is written).
fn always_failing(
    kernels: &Kernels,
    k: &Kernel,
    failing: usize,
    mat: &TokenStream,
    ldlt: &TokenStream,
    scalar: Scalar,
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let g = &kernels.graph;
    let before: Vec<(usize, Id)> = k.pivots[..failing]
        .iter()
        .copied()
        .filter(|p| g.as_const(p.1).is_none())
        .collect();
    let roots: Vec<Id> = before.iter().map(|p| p.1).collect();
    let b = body::emit(
        g,
        &roots,
        &|_| unreachable!("internal compiler error: parameter in a factorization kernel"),
        &|slot| {
            let s = &kernels.slots[slot as usize];
            (read(s), s.arg)
        },
        scalar,
    );
    stats.push((k.name.trim_end_matches("_into").to_string(), b.stats));
    let value = scalar.wide(quote!(v));
    let checks = before.iter().zip(&b.outputs).map(|((joint, _), r)| {
        let joint = Literal::usize_unsuffixed(*joint);
        let fails = scalar.pivot_fails(quote!(v));
        quote! {
            let v = #r;
            if #fails {
                return Err(NotPositiveDefinite { joint: #joint, value: #value });
            }
        }
    });
    let (joint, pivot) = k.pivots[failing];
    let joint = Literal::usize_unsuffixed(joint);
    let pivot = g.as_const(pivot).unwrap_or(0.0);
    // The error's field is `f64` whatever the scalar: the value this scalar stores, exactly.
    let value = Scalar::F64.float(scalar.constant_pivot(pivot).1);
    let mut names: Vec<&str> = k.args.iter().map(|a| a.0).collect();
    names.push("out");
    let discard = lower_discard(&names, &b.uses);
    let args = arg_list(k, mat, ldlt);
    let out_ty = match k.output {
        Output::Matrix(_) => mat.clone(),
        Output::Ldlt { .. } => ldlt.clone(),
    };
    let fname = format_ident!("{}", k.name);
    let doc = doc_attr(&format!(
        "{}\n\nAlways fails: the pivot of joint {} is the constant {} (see warning E0042).",
        k.doc, k.pivots[failing].0, pivot
    ));
    let stmts = &b.stmts;
    quote! {
        #doc
        fn #fname(&self, #(#args,)* out: &mut #out_ty) -> Result<(), NotPositiveDefinite> {
            #discard
            #(#stmts)*
            #(#checks)*
            Err(NotPositiveDefinite { joint: #joint, value: #value })
        }
    }
}
