//! The `ForwardDynamics` impl: the generated `LᵀDL` or articulated-body body of
//! `dynamics::forward`, or an empty impl (the runtime's numeric default) where it is not built.

use super::stats::OpStats;
use super::{bind, body, doc_attr, lower_discard, Scalar};
use crate::dynamics::forward::{Algorithm, ForwardQuantities};
use crate::dynamics::Quantities;
use crate::expr::{Graph, Id};
use crate::model::Model;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// `impl ForwardDynamics<N> for Ty` (`<N, f32>` in single precision, `<N_V, f64, N_Q>` for a
/// floating base), with the generated override when `qs` has one and `[forward, inverse]`'s
/// first is set, and the inherent `inverse_mass_matrix_into` from the same `LᵀDL` factors when
/// the second is.
pub(super) fn emit(
    model: &Model,
    g: &Graph,
    qs: &Quantities,
    ty: &TokenStream,
    scalar: Scalar,
    [forward, inverse]: [bool; 2],
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let n = qs.dof;
    let nlit = Literal::usize_unsuffixed(n);
    let s = scalar.ty();
    let sarg = scalar.trait_arg();
    // A floating base: `q` has the quaternion's extra entry (`n_q = n_v + 1`), and the trait
    // names the scalar (`ForwardDynamics<NV, f64, NQ>`, as `Dynamics`).
    let (trait_ty, q_ty) = match model.floating {
        Some(_) => {
            let nq = Literal::usize_unsuffixed(n + 1);
            (
                quote!(ForwardDynamics<#nlit, #s, #nq>),
                quote!(SVector<#s, #nq>),
            )
        }
        None => (
            quote!(ForwardDynamics<#nlit #sarg>),
            quote!(SVector<#s, #nlit>),
        ),
    };
    let Some(fd) = &qs.forward_dynamics else {
        return quote!(impl #trait_ty for #ty {});
    };
    let vec_ty = quote!(SVector<#s, #nlit>);
    let mat_ty = quote!(SMatrix<#s, #nlit, #nlit>);
    let forward_impl = if forward {
        forward_impl(model, g, fd, [&trait_ty, ty, &q_ty, &vec_ty], scalar, stats)
    } else {
        quote!(impl #trait_ty for #ty {})
    };
    if !inverse {
        return forward_impl;
    }
    // M⁻¹: the lower triangle, mirrored.
    let lower: Vec<Id> = (0..n)
        .flat_map(|i| (0..=i).map(move |j| (i, j)))
        .map(|(i, j)| fd.inverse_mass_matrix[i][j])
        .collect();
    let ci = checked(model, g, &lower, &fd.inverse_pivots, &["q"], scalar);
    stats.push(("inverse_mass_matrix".to_string(), ci.stats));
    let sparsity = if model.has_mimic() {
        "on the elimination tree of `M_r`'s structural pattern"
    } else {
        "from the tips (Featherstone's LTDL, the tree's branch sparsity)"
    };
    let mut itext = format!(
        "`M(q)⁻¹` by `M = LᵀDL` {sparsity}: column `j` solves `M x = e_j`, every pivot tested \
         before anything is written (on fixed-base arms measured 2-3x faster than `M` and \
         nalgebra's `Cholesky::inverse`)."
    );
    if scalar == Scalar::F32 {
        itext.push_str(PIVOT_F32);
    }
    itext.push_str(&ci.always_fails);
    let idoc = doc_attr(&itext);
    let ibody = &ci.body;
    let pairs: Vec<(usize, usize)> = (0..n).flat_map(|i| (0..=i).map(move |j| (i, j))).collect();
    let iwrites = ci.outputs.iter().zip(&pairs).map(|(o, &(i, j))| {
        let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
        if i == j {
            quote!(out[(#il, #il)] = #o;)
        } else {
            quote!(out[(#il, #jl)] = #o; out[(#jl, #il)] = #o;)
        }
    });
    let itail = ci.tail(quote!(#(#iwrites)*));
    quote! {
        #forward_impl
        impl #ty {
            #idoc
            ///
            /// # Errors
            /// [`NotPositiveDefinite`] naming the joint whose pivot is not positive (or not
            /// finite); `out` is then unchanged.
            pub fn inverse_mass_matrix_into(
                &self,
                q: &#q_ty,
                out: &mut #mat_ty,
            ) -> Result<(), NotPositiveDefinite> {
                #ibody
                #itail
            }
        }
    }
}

/// The generated `impl ForwardDynamics` (`types`: the trait, the model, `q`'s and `v`'s type).
fn forward_impl(
    model: &Model,
    g: &Graph,
    fd: &ForwardQuantities,
    [trait_ty, ty, q_ty, vec_ty]: [&TokenStream; 4],
    scalar: Scalar,
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let c = checked(model, g, &fd.qdd, &fd.pivots, &["q", "qd", "tau"], scalar);
    // The row names the algorithm.
    stats.push((format!("forward_dynamics/{}", fd.algorithm.name()), c.stats));
    // The algorithm not chosen, measured on a scratch graph and not emitted.
    if let Some((alg, s)) = fd.other {
        stats.push((format!("  ({} unused)", alg.name()), s));
    }
    let mut text = doc(fd, model.floating.is_some(), model.has_mimic(), scalar);
    text.push_str(&c.always_fails);
    let doc = doc_attr(&text);
    let body = &c.body;
    let writes = c.outputs.iter().enumerate().map(|(i, o)| {
        let i = Literal::usize_unsuffixed(i);
        quote!(out[#i] = #o;)
    });
    let tail = c.tail(quote!(#(#writes)*));
    quote! {
        impl #trait_ty for #ty {
            #doc
            fn forward_dynamics_into(
                &self,
                q: &#q_ty,
                qd: &#vec_ty,
                tau: &#vec_ty,
                out: &mut #vec_ty,
            ) -> Result<(), NotPositiveDefinite> {
                #body
                #tail
            }
        }
    }
}

/// A body whose outputs are written only after its pivots have been tested.
struct Checked {
    stats: OpStats,
    /// Discards, parameter bindings, statements and pivot tests.
    body: TokenStream,
    /// The outputs' expressions (empty when the function always fails).
    outputs: Vec<TokenStream>,
    /// The doc sentence of a function that always fails (else empty), and its error.
    always_fails: String,
    error: Option<TokenStream>,
}

impl Checked {
    /// `writes` then `Ok(())`, or the constant error.
    fn tail(&self, writes: TokenStream) -> TokenStream {
        match &self.error {
            Some(e) => e.clone(),
            None => quote!(#writes Ok(())),
        }
    }
}

/// `outputs` and the tests of `pivots` (elimination order) as one body over the arguments
/// `args` (and `out`). Constant pivots are decided here: a valid one needs no test, the first
/// invalid one makes the function fail always (after the tests of the pivots before it).
fn checked(
    model: &Model,
    g: &Graph,
    outputs: &[Id],
    pivots: &[(usize, Id)],
    args: &[&str],
    scalar: Scalar,
) -> Checked {
    let failing = pivots
        .iter()
        .position(|p| g.as_const(p.1).is_some_and(|v| scalar.constant_pivot(v).0));
    let considered = &pivots[..failing.unwrap_or(pivots.len())];
    let tested: Vec<(usize, Id)> = considered
        .iter()
        .copied()
        .filter(|p| g.as_const(p.1).is_none())
        .collect();
    let mut roots: Vec<Id> = match failing {
        Some(_) => Vec::new(),
        None => outputs.to_vec(),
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
        scalar,
    );
    let value = scalar.wide(quote!(v));
    let fails = scalar.pivot_fails(quote!(v));
    let checks = tested
        .iter()
        .zip(&b.outputs[n_out..])
        .map(|((joint, _), r)| {
            let joint = Literal::usize_unsuffixed(*joint);
            // Only non-constant pivots are tested, so `v` is never an untyped literal.
            quote! {
                let v = #r;
                if #fails {
                    return Err(NotPositiveDefinite { joint: #joint, value: #value });
                }
            }
        });
    let bind_params = bind(&quote!(self), &b);
    let stmts = &b.stmts;
    let (discard, always_fails, error) = match failing {
        Some(f) => {
            let (joint, pivot) = pivots[f];
            // The value this scalar stores (the error's field is `f64` whatever the scalar).
            let value = scalar.constant_pivot(g.as_const(pivot).unwrap_or(0.0)).1;
            let (jl, vl) = (Literal::usize_unsuffixed(joint), Scalar::F64.float(value));
            let mut all = args.to_vec();
            all.push("out");
            (
                lower_discard(&all, &b.uses),
                format!("\n\nAlways fails: the pivot of joint {joint} is the constant {value}."),
                Some(quote!(Err(NotPositiveDefinite { joint: #jl, value: #vl }))),
            )
        }
        None => (lower_discard(args, &b.uses), String::new(), None),
    };
    Checked {
        stats: b.stats,
        body: quote! {
            #discard
            #bind_params
            #(#stmts)*
            #(#checks)*
        },
        outputs: b.outputs[..n_out].to_vec(),
        always_fails,
        error,
    }
}

/// The `f32` pivot test, for the docs ([`Scalar::pivot_fails`]).
const PIVOT_F32: &str = " In `f32` a pivot must also be normal (at least `f32::MIN_POSITIVE`): \
    a subnormal one has lost its digits and its reciprocal overflows.";

fn doc(fd: &ForwardQuantities, floating: bool, mimic: bool, scalar: Scalar) -> String {
    let costs: Vec<String> = fd
        .costs
        .iter()
        .map(|(name, c)| format!("{name}: {c}"))
        .collect();
    let how = match fd.algorithm {
        // `dynamics::forward_mimic`: the tree's sparsity does not hold for `M_r`.
        Algorithm::Ltdl if mimic => format!(
            "by `M_r = LᵀDL` on the elimination tree of `M_r`'s structural pattern (mimic joints \
             couple a master's and its follower's branches; the fill-in stays within that tree) \
             and two sparse triangular solves, bias form `{}`",
            fd.chosen
        ),
        Algorithm::Ltdl => format!(
            "by `M = LᵀDL` from the tips (Featherstone's LTDL: the tree's branch sparsity, no \
             fill-in) and two sparse triangular solves, bias form `{}`",
            fd.chosen
        ),
        Algorithm::Aba => "by the articulated-body algorithm (Featherstone's ABA, one reciprocal \
             per articulated inertia `D` about a joint axis)"
            .to_string(),
    };
    let base = match (floating, fd.algorithm) {
        (false, _) => "",
        (true, Algorithm::Ltdl) if mimic => {
            " The floating base's six coordinates are eliminated last; `v̇ = [v̇_b, ω̇_b, q̈]` in \
             the base frame, and a pivot's `joint` is its index in `v` (0..6 the base's)."
        }
        (true, Algorithm::Ltdl) => {
            " The floating base's six coordinates are eliminated last, as one dense 6×6 block on \
             which every leg hangs (no fill-in below it); `v̇ = [v̇_b, ω̇_b, q̈]` in the base frame, \
             and a pivot's `joint` is its index in `v` (0..6 the base's)."
        }
        (true, Algorithm::Aba) => {
            " The floating root's 6×6 articulated inertia is solved last by an unrolled `LDLᵀ` \
             (six more pivots); `v̇ = [v̇_b, ω̇_b, q̈]` in the base frame, and a pivot's `joint` is \
             its index in `v` (0..6 the base's)."
        }
    };
    let pivot = match scalar {
        Scalar::F32 => PIVOT_F32,
        Scalar::F64 => "",
    };
    format!(
        "Forward dynamics `q̈ = M⁻¹(τ − C q̇ − G − F)` {how}, every pivot tested before anything \
         is written.{pivot}{base} The cheapest candidate by operation count (add+mul+div: {}).",
        costs.join(", ")
    )
}
