//! Stage 4: Rust text. One module per mechanism: a parameter struct, the model struct and the
//! `iqv_runtime` trait impls, every function a straight line of named temporaries.
//!
//! Items are built with `quote`, checked by parsing them with `syn`, and printed with
//! `prettyplease`, so the output is always valid Rust and byte-for-byte deterministic.

mod body;
pub mod checks;
mod common_factor;
mod factor;
mod floating;
mod fma;
mod forward;
mod inline;
mod ir;
mod kinematics;
mod lower;
mod pairs;
mod partial_sums;
#[cfg(test)]
mod pass_tests;
mod reciprocal;
pub mod regressor;
pub mod scalar;
mod scaling;
mod split;
mod squares;
pub mod stats;
pub mod step_cost;
mod sum_reuse;
mod term_reuse;

use crate::decompose::Kernels;
use crate::diag::Diagnostic;
use crate::dynamics::Quantities;
use crate::expr::{Graph, Id};
use crate::model::select::Selection;
use crate::model::{names, Model, Placement};
use crate::prepare::Prepared;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
pub use scalar::Scalar;
pub use stats::OpStats;

/// How the module is emitted.
#[derive(Clone, Debug)]
pub struct EmitOptions {
    /// Path of the model file as shown in the header (relative, `/`-separated).
    pub source: String,
    /// The command that regenerates the file, quoted in the header.
    pub regenerate: String,
    /// Whether parameters were baked into constants.
    pub baked: bool,
    /// Which trait impls, frames and tasks to emit (`None`: everything).
    pub selection: Option<Selection>,
    /// Told the name of each function before it is emitted (the CLI's progress lines).
    pub progress: Option<crate::Progress>,
    /// The floating-point type of the module.
    pub scalar: Scalar,
}

/// The emitted module and its per-function operation counts.
#[derive(Clone, Debug)]
pub struct Emitted {
    pub code: String,
    pub stats: Vec<(String, OpStats)>,
    /// Warnings about the emitted code itself (E0124), unlocated.
    pub warnings: Vec<Diagnostic>,
    /// The number of base parameters `B` when the regressor was emitted (for `step:adaptive`).
    pub base_parameters: Option<usize>,
}

pub use crate::model::names::camel;

enum Out {
    /// Symmetric matrix: the lower triangle is computed, both halves are written.
    SymMatrix,
    Matrix,
    Vector,
    Scalar,
}

struct FnSpec {
    name: &'static str,
    doc: &'static str,
    /// Argument names besides `&self`, in order (subset of q, qd, qdd).
    args: &'static [&'static str],
    out: Out,
    values: Vec<Id>,
}

fn flat(m: &[Vec<Id>]) -> Vec<Id> {
    m.iter().flatten().copied().collect()
}

fn lower_triangle(m: &[Vec<Id>]) -> Vec<Id> {
    let mut v = Vec::new();
    for (i, row) in m.iter().enumerate() {
        v.extend_from_slice(&row[..=i]);
    }
    v
}

fn specs(qs: &Quantities, floating: bool) -> Vec<FnSpec> {
    vec![
        FnSpec {
            name: "mass_matrix_into",
            doc: "Joint-space inertia matrix `M(q)` (composite-rigid-body algorithm).",
            args: &["q"],
            out: Out::SymMatrix,
            values: lower_triangle(&qs.mass_matrix),
        },
        FnSpec {
            name: "mass_matrix_dot_into",
            doc: "`Ṁ(q, q̇) = Σ_k ∂M/∂q_k q̇_k`.",
            args: &["q", "qd"],
            out: Out::SymMatrix,
            values: lower_triangle(&qs.mass_matrix_dot),
        },
        FnSpec {
            name: "coriolis_matrix_into",
            doc: floating::coriolis_doc(floating),
            args: &["q", "qd"],
            out: Out::Matrix,
            values: flat(&qs.coriolis_matrix),
        },
        FnSpec {
            name: "coriolis_vector_into",
            doc: "`C(q, q̇) q̇` (recursive Newton–Euler without gravity).",
            args: &["q", "qd"],
            out: Out::Vector,
            values: qs.coriolis_vector.clone(),
        },
        FnSpec {
            name: "gravity_into",
            doc: "Gravity torques `G(q)`.",
            args: &["q"],
            out: Out::Vector,
            values: qs.gravity.clone(),
        },
        FnSpec {
            name: "friction_into",
            doc: "Joint friction `F(q̇)` (viscous and Coulomb).",
            args: &["qd"],
            out: Out::Vector,
            values: qs.friction.clone(),
        },
        FnSpec {
            name: "inverse_dynamics_into",
            doc: "Inverse dynamics `τ = M q̈ + C q̇ + G + F` (recursive Newton–Euler).",
            args: &["q", "qd", "qdd"],
            out: Out::Vector,
            values: qs.inverse_dynamics.clone(),
        },
        FnSpec {
            name: "kinetic_energy",
            doc: "Kinetic energy `½ q̇ᵀ M q̇`, from the link velocities.",
            args: &["q", "qd"],
            out: Out::Scalar,
            values: vec![qs.kinetic_energy],
        },
        FnSpec {
            name: "potential_energy",
            doc: "Potential energy of gravity (zero with every centre of mass at the base origin).",
            args: &["q"],
            out: Out::Scalar,
            values: vec![qs.potential_energy],
        },
    ]
}

/// `#[doc]` attributes for `text`, one per line, with control characters neutralised (see
/// [`names::doc_lines`]): every doc the module carries goes through here.
pub(crate) fn doc_attr(text: &str) -> TokenStream {
    let lines = names::doc_lines(text).into_iter().map(|l| format!(" {l}"));
    quote!(#(#[doc = #lines])*)
}

/// `let p = &<owner>.params;` and `let prepared = &<owner>.prepared;` for what `body` reads:
/// every call-time function binds the parameters and the prepared values once.
pub(crate) fn bind(owner: &TokenStream, body: &body::Body) -> TokenStream {
    let p = if body.uses_params {
        quote!(let p = &#owner.params;)
    } else {
        quote!()
    };
    let k = if body.uses.contains("prepared") {
        quote!(let prepared = &#owner.prepared;)
    } else {
        quote!()
    };
    quote!(#p #k)
}

/// `fn prepare(p: &Params) -> [S; K]`: the parameter-time values, one straight line.
fn prepare_fn(
    model: &Model,
    g: &Graph,
    prepared: &Prepared,
    params_ty: &proc_macro2::Ident,
    scalar: Scalar,
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let k = Literal::usize_unsuffixed(prepared.defs.len());
    let s = scalar.ty();
    let body = body::emit(
        g,
        &prepared.defs,
        &|i| {
            let f = format_ident!("{}", model.params[i].name);
            quote!(p.#f)
        },
        &|_| unreachable!("internal compiler error: kernel input in a prepared value"),
        scalar,
    );
    stats.push(("prepare".to_string(), body.stats));
    let discard = if body.uses_params {
        quote!()
    } else {
        quote!(let _ = p;)
    };
    let stmts = &body.stmts;
    let outs = &body.outputs;
    quote! {
        /// The parameter-only subexpressions of every function, computed once per parameter
        /// change (`new`, `set_params`, `with_params`).
        fn prepare(p: &#params_ty) -> [#s; #k] {
            #discard
            #(#stmts)*
            [#(#outs),*]
        }
    }
}

/// Additions, multiplications and divisions (a fused multiply-add as two) of the body that
/// would be emitted for `roots` before constant scaling, as `iqv stats` counts them (the passes
/// never change with the printing's fma choice): for choosing between equivalent forms of a
/// quantity.
pub fn arithmetic(g: &Graph, roots: &[Id]) -> usize {
    // Without constant scaling, the last pass: it rarely changes which form is cheaper, and
    // where forms tie with it (rssp's `C`), the form cheaper without it is the better base for
    // the quantities built on it (rssp's reduced dynamics 154 against 155).
    let passes = body::Passes {
        scaling: false,
        ..body::Passes::ALL
    };
    let ir = body::optimize(g, roots, passes);
    ir.stmts
        .iter()
        .map(|s| match &s.rhs {
            ir::Rhs::Sum { c, terms } => {
                let muls: usize = terms.iter().map(|t| t.muls()).sum();
                (terms.len() + usize::from(*c != 0.0)).saturating_sub(1) + muls
            }
            ir::Rhs::Prod { k, num, den } => {
                let muls = (num.len() + usize::from(k.abs() != 1.0)).saturating_sub(1);
                muls + if den.is_empty() { 0 } else { den.len() }
            }
            ir::Rhs::Call(crate::expr::Func::Recip, _) => 1,
            _ => 0,
        })
        .sum()
}

/// Emits the module for `model` with its derived `quantities` (roots rewritten by
/// [`crate::prepare`] with the definitions `prepared`). Fails (unlocated diagnostics, E0047)
/// when a function would exceed [`checks::MAX_FUNCTION_STATEMENTS`].
pub fn emit(
    model: &Model,
    g: &Graph,
    qs: &Quantities,
    kernels: &Kernels,
    prepared: &Prepared,
    opts: &EmitOptions,
) -> Result<Emitted, Vec<Diagnostic>> {
    let n = qs.dof;
    let nlit = Literal::usize_unsuffixed(n);
    let ty = format_ident!("{}", camel(&model.name));
    let params_ty = format_ident!("{}Params", camel(&model.name));
    let name = &model.name;

    let scalar = opts.scalar;
    let s = scalar.ty();
    let sarg = scalar.trait_arg();
    let vec_ty = quote!(SVector<#s, #nlit>);
    let mat_ty = quote!(SMatrix<#s, #nlit, #nlit>);
    // A floating base: `q` has `n_q = n_v + 1` entries (the quaternion), everything else `n_v`,
    // and the trait impls name both (`Dynamics<NV, f64, NQ>`, the scalar spelled out).
    let floating = model.floating.is_some();
    let nq = n + usize::from(floating);
    let nqlit = Literal::usize_unsuffixed(nq);
    let q_ty = quote!(SVector<#s, #nqlit>);
    let tr = if floating {
        quote!(#nlit, #s, #nqlit)
    } else {
        quote!(#nlit #sarg)
    };

    let all = Selection::all(model);
    let sel = opts.selection.as_ref().unwrap_or(&all);
    let tell = |what: &str| {
        if let Some(p) = &opts.progress {
            p.stage(what);
        }
    };
    let mut stats = Vec::new();
    let prepare_item = if prepared.defs.is_empty() {
        quote!()
    } else {
        prepare_fn(model, g, prepared, &params_ty, scalar, &mut stats)
    };
    // Per trait: `Dynamics`, `MassMatrixDot`, `CoriolisMatrix`.
    let (mut fns, mut fns_md, mut fns_c) = (Vec::new(), Vec::new(), Vec::new());
    for spec in specs(qs, floating) {
        let (selected, group) = match spec.name {
            "mass_matrix_dot_into" => (sel.mass_matrix_dot, &mut fns_md),
            "coriolis_matrix_into" => (sel.coriolis_matrix, &mut fns_c),
            _ => (sel.dynamics, &mut fns),
        };
        if !selected {
            continue;
        }
        tell(spec.name.trim_end_matches("_into"));
        let body = body::emit(
            g,
            &spec.values,
            &|i| {
                let f = format_ident!("{}", model.params[i].name);
                quote!(p.#f)
            },
            &|_| unreachable!("internal compiler error: kernel input in a dynamics function"),
            scalar,
        );
        stats.push((spec.name.trim_end_matches("_into").to_string(), body.stats));
        let fname = format_ident!("{}", spec.name);
        let doc = doc_attr(spec.doc);
        let args: Vec<TokenStream> = spec
            .args
            .iter()
            .map(|a| {
                let ty = if *a == "q" { &q_ty } else { &vec_ty };
                let a = format_ident!("{}", a);
                quote!(#a: &#ty)
            })
            .collect();
        let unused: Vec<_> = spec
            .args
            .iter()
            .filter(|a| !body.uses.contains(*a))
            .map(|a| format_ident!("{}", a))
            .collect();
        let discard = match unused.as_slice() {
            [] => quote!(),
            [one] => quote!(let _ = #one;),
            many => quote!(let _ = (#(#many),*);),
        };
        let bind_params = bind(&quote!(self), &body);
        let stmts = &body.stmts;
        let outs = &body.outputs;
        let item = match spec.out {
            Out::Scalar => {
                let o = &outs[0];
                quote! {
                    #doc
                    fn #fname(&self, #(#args),*) -> #s {
                        #discard
                        #bind_params
                        #(#stmts)*
                        #o
                    }
                }
            }
            Out::Vector => {
                let idx = (0..n).map(Literal::usize_unsuffixed);
                quote! {
                    #doc
                    fn #fname(&self, #(#args,)* out: &mut #vec_ty) {
                        #discard
                        #bind_params
                        #(#stmts)*
                        #(out[#idx] = #outs;)*
                    }
                }
            }
            Out::Matrix | Out::SymMatrix => {
                let mut writes = Vec::new();
                let mut k = 0;
                for i in 0..n {
                    let cols = if matches!(spec.out, Out::SymMatrix) {
                        i + 1
                    } else {
                        n
                    };
                    for j in 0..cols {
                        let (li, lj) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
                        let v = &outs[k];
                        k += 1;
                        writes.push(quote!(out[(#li, #lj)] = #v;));
                        if matches!(spec.out, Out::SymMatrix) && i != j {
                            writes.push(quote!(out[(#lj, #li)] = #v;));
                        }
                    }
                }
                quote! {
                    #doc
                    fn #fname(&self, #(#args,)* out: &mut #mat_ty) {
                        #discard
                        #bind_params
                        #(#stmts)*
                        #(#writes)*
                    }
                }
            }
        };
        group.push(item);
    }

    // The `ForwardDynamics` impl needs `Dynamics` (its supertrait), in the module's scalar.
    let forward_impl = if sel.dynamics {
        if qs.forward_dynamics.is_some() {
            tell("forward_dynamics");
        }
        let parts = [sel.forward_dynamics, sel.inverse_mass_matrix];
        forward::emit(model, g, qs, &quote!(#ty), scalar, parts, &mut stats)
    } else {
        quote!()
    };
    if sel.coriolis_matrix {
        tell("joint_space_terms");
        let tys = [&q_ty, &vec_ty, &mat_ty];
        fns_c.push(terms_fn(model, g, qs, tys, scalar, &mut stats));
    }
    let (factor_impl, factor_stats) = if sel.factorizations {
        tell("factorizations");
        factor::emit(kernels, n, &quote!(#ty), scalar)
    } else {
        (quote!(), Vec::new())
    };
    stats.extend(factor_stats);
    // The frames and tasks left out of the selection, as views of `model` and `qs`.
    let frames_qs = Quantities {
        frames: keep(&qs.frames, &sel.frames),
        ..qs.clone()
    };
    let frames_impl = if frames_qs.frames.is_empty() {
        quote!()
    } else {
        tell("frames");
        kinematics::frames(model, g, &frames_qs, &quote!(#ty), scalar)
    };
    let constraints_impl = if sel.constraints {
        if qs.constraints.is_some() {
            tell("constraints");
        }
        kinematics::constraints(model, g, qs, &quote!(#ty), scalar, &mut stats)
    } else {
        quote!()
    };
    let tasks_model = Model {
        tasks: keep(&model.tasks, &sel.tasks),
        ..model.clone()
    };
    let tasks_qs = Quantities {
        tasks: keep(&qs.tasks, &sel.tasks),
        ..qs.clone()
    };
    if !tasks_qs.tasks.is_empty() {
        tell("tasks");
    }
    let task_items =
        kinematics::tasks(&tasks_model, g, &tasks_qs, &quote!(#ty), scalar, &mut stats);
    // The regressor on a graph of its own (selection rejects it for closed chains, E0102);
    // in `f32` its call-time functions are `f32`, its parameter maps `f64`.
    let mut base_parameters = None;
    let regressor_items = match sel.regressor {
        true => {
            tell("regressor");
            crate::dynamics::regressor::derive(model, opts.baked)
                .map(|r| {
                    base_parameters = Some(r.base.len());
                    regressor::emit(model, &r, &ty, &params_ty, scalar, &mut stats)
                })
                .unwrap_or_default()
        }
        false => quote!(),
    };
    let dynamics_impl = if sel.dynamics {
        quote!(impl Dynamics<#tr> for #ty { #(#fns)* })
    } else {
        quote!()
    };
    let mass_matrix_dot_impl = if sel.mass_matrix_dot {
        quote!(impl MassMatrixDot<#tr> for #ty { #(#fns_md)* })
    } else {
        quote!()
    };
    let coriolis_impl = if sel.coriolis_matrix {
        quote!(impl CoriolisMatrix<#tr> for #ty { #(#fns_c)* })
    } else {
        quote!()
    };

    let fields: Vec<TokenStream> = model
        .params
        .iter()
        .map(|p| {
            let f = format_ident!("{}", p.name);
            let doc = match scalar {
                Scalar::F64 => doc_attr(&format!("Default: `{:?}`.", p.default)),
                Scalar::F32 => doc_attr(&format!("Default: `{:?}`.", scalar::to_f32(p.default))),
            };
            quote!(#doc pub #f: #s,)
        })
        .collect();
    let defaults: Vec<TokenStream> = model
        .params
        .iter()
        .map(|p| {
            let f = format_ident!("{}", p.name);
            let v = scalar.float(p.default);
            quote!(#f: #v,)
        })
        .collect();
    let (joint_names, configuration_names) = floating::coordinate_names(model);
    let param_names: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();

    let placements: Vec<&str> = model
        .joints
        .iter()
        .map(|j| match j.placement {
            Placement::Dh => "standard DH",
            Placement::ModifiedDh => "modified DH",
            Placement::Origin => "origin/axis",
        })
        .collect();
    let mut struct_doc = String::new();
    if !model.doc.is_empty() {
        struct_doc.push_str(&model.doc);
        struct_doc.push_str("\n\n");
    }
    let placements = dedup(&placements).join(", ");
    let floating_doc = floating::struct_doc(
        model,
        [n, nq],
        &placements,
        [&joint_names, &configuration_names],
    );
    struct_doc.push_str(&floating_doc.unwrap_or_else(|| {
        format!(
            "`{name}`: {n} degrees of freedom, `q = [{}]` ({placements}).",
            joint_names.join(", ")
        )
    }));
    let mimics: Vec<String> = (model.joints.iter())
        .filter_map(|j| {
            let m = j.mimic.as_ref()?;
            Some(format!(
                "`{}` follows `{}`",
                j.name, model.joints[m.joint].name
            ))
        })
        .collect();
    if !mimics.is_empty() {
        struct_doc.push_str(&format!(
            " Mimic joints (no coordinates; `q = a · q_joint + b` from the model file's `mimic:`, \
             chains composed): {}.",
            mimics.join(", ")
        ));
    }
    let n_prepared = prepared.defs.len();
    if opts.baked {
        struct_doc.push_str(
            "\n\nParameters are baked in as constants: `set_params` and `with_params` change what \
             `params()` returns, not the dynamics.",
        );
    } else {
        struct_doc.push_str(&format!(
            "\n\nBuild it with `new(params)` (`Default` is `new` with the values of the model file); \
             `params()` reads the parameters, `set_params` and `with_params` change them. \
             The {n_prepared} parameter-only subexpressions of the functions below are computed \
             there, once per parameter change, not on every call. Parameters are not checked: a \
             NaN or infinite parameter propagates into every output that depends on it."
        ));
    }
    if scalar == Scalar::F32 {
        struct_doc.push_str(
            "\n\nSingle precision: the trait impls are for `f32` (`Dynamics<N, f32>`, \
             `ForwardDynamics<N, f32>`, ...).",
        );
    }
    let struct_doc = doc_attr(&struct_doc);
    let params_doc = doc_attr(&format!(
        "Run-time parameters of [`{ty}`]; `Default` gives the values of `{}`.",
        opts.source
    ));

    let (model_fields, model_new) = if n_prepared == 0 {
        (
            quote!(params: #params_ty,),
            quote! {
                /// A model with the given parameters.
                pub const fn new(params: #params_ty) -> Self {
                    Self { params }
                }
            },
        )
    } else {
        let k = Literal::usize_unsuffixed(n_prepared);
        (
            quote! {
                params: #params_ty,
                /// `prepare(&params)`: read by every function, never written apart from `params`.
                prepared: [#s; #k],
            },
            quote! {
                /// A model with the given parameters; computes the prepared values.
                pub fn new(params: #params_ty) -> Self {
                    let prepared = prepare(&params);
                    Self { params, prepared }
                }
            },
        )
    };
    let facade = scalar.facade();
    let mech = if floating {
        quote!(#nlit, #nqlit)
    } else {
        quote!(#nlit)
    };
    let floating_impl =
        floating::impl_floating_base(model, &ty, [&nlit, &nqlit], &configuration_names);
    let file = quote! {
        #facade

        #params_doc
        #[derive(Clone, Debug, PartialEq)]
        pub struct #params_ty {
            #(#fields)*
        }

        impl #params_ty {
            /// The values written in the model file.
            pub const DEFAULT: #params_ty = #params_ty { #(#defaults)* };
        }

        impl Default for #params_ty {
            fn default() -> Self {
                Self::DEFAULT
            }
        }

        #struct_doc
        #[derive(Clone, Debug, PartialEq)]
        pub struct #ty {
            #model_fields
        }

        impl #ty {
            /// Number of generalized coordinates.
            pub const DOF: usize = #nlit;

            #model_new

            /// The parameters.
            pub const fn params(&self) -> &#params_ty {
                &self.params
            }

            /// Replaces the parameters (and recomputes what depends on them).
            pub fn set_params(&mut self, params: #params_ty) {
                *self = Self::new(params);
            }

            /// The model with other parameters: `model.clone().with_params(p)`.
            pub fn with_params(mut self, params: #params_ty) -> Self {
                self.set_params(params);
                self
            }
        }

        impl Default for #ty {
            /// The model with the values of the model file.
            fn default() -> Self {
                Self::new(#params_ty::DEFAULT)
            }
        }

        #prepare_item

        impl Mechanism<#mech> for #ty {
            const NAME: &'static str = #name;
            const JOINT_NAMES: [&'static str; #nlit] = [#(#joint_names),*];
            const PARAMETER_NAMES: &'static [&'static str] = &[#(#param_names),*];
        }

        #floating_impl

        #dynamics_impl

        #forward_impl

        #mass_matrix_dot_impl

        #coriolis_impl

        #factor_impl

        #frames_impl

        #constraints_impl

        #task_items

        #regressor_items
    };
    tell("formatting");
    let parsed: syn::File = syn::parse2(file.clone()).unwrap_or_else(|e| {
        panic!("internal compiler error: emitted invalid Rust: {e} in:\n{file}")
    });
    let counts = statement_counts(&parsed);
    let too_long: Vec<Diagnostic> = (counts.iter())
        .filter_map(|(f, n)| checks::too_long(f, *n))
        .collect();
    if !too_long.is_empty() {
        return Err(too_long);
    }
    let warnings = checks::debug_info_depth(&counts).into_iter().collect();
    let precision = match scalar {
        Scalar::F64 => "",
        Scalar::F32 => {
            "// Single precision (`f32`): every constant is the nearest `f32` of its `f64` value.\n"
        }
    };
    let header = format!(
        "// @generated by iqv-compiler {} from `{}`. Do not edit.\n{precision}// Regenerate with `{}`.\n\n",
        env!("CARGO_PKG_VERSION"),
        names::one_line(&opts.source),
        names::one_line(&opts.regenerate)
    );
    Ok(Emitted {
        code: header + &prettyplease::unparse(&parsed),
        stats,
        warnings,
        base_parameters,
    })
}

/// The items of `v` whose flag in `keep` is set.
fn keep<T: Clone>(v: &[T], flags: &[bool]) -> Vec<T> {
    v.iter()
        .zip(flags)
        .filter(|(_, k)| **k)
        .map(|(x, _)| x.clone())
        .collect()
}

/// `let` statements of every function of the module (nested blocks included), by name.
fn statement_counts(file: &syn::File) -> Vec<(String, usize)> {
    fn lets(ts: TokenStream) -> usize {
        ts.into_iter()
            .map(|t| match t {
                proc_macro2::TokenTree::Ident(i) if i == "let" => 1,
                proc_macro2::TokenTree::Group(g) => lets(g.stream()),
                _ => 0,
            })
            .sum()
    }
    let mut out = Vec::new();
    for item in &file.items {
        if let syn::Item::Fn(f) = item {
            let b = &f.block;
            out.push((f.sig.ident.to_string(), lets(quote!(#b))));
        }
        if let syn::Item::Impl(imp) = item {
            for it in &imp.items {
                if let syn::ImplItem::Fn(f) = it {
                    let b = &f.block;
                    out.push((f.sig.ident.to_string(), lets(quote!(#b))));
                }
            }
        }
    }
    out
}

fn dedup<'a>(v: &[&'a str]) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for s in v {
        if !out.contains(s) {
            out.push(s);
        }
    }
    out
}

/// `M`, `C(q, q̇)` and `G` in one body: one set of `sin_cos` calls and shared subexpressions for
/// the three quantities a controller step needs.
fn terms_fn(
    model: &Model,
    g: &Graph,
    qs: &Quantities,
    [q_ty, vec_ty, mat_ty]: [&TokenStream; 3],
    scalar: Scalar,
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let n = qs.dof;
    let mut roots = lower_triangle(&qs.mass_matrix);
    let n_m = roots.len();
    roots.extend(flat(&qs.coriolis_matrix));
    roots.extend(qs.gravity.iter().copied());
    let body = body::emit(
        g,
        &roots,
        &|i| {
            let f = format_ident!("{}", model.params[i].name);
            quote!(p.#f)
        },
        &|_| unreachable!("internal compiler error: kernel input in a dynamics function"),
        scalar,
    );
    stats.push(("joint_space_terms".to_string(), body.stats));
    let outs = &body.outputs;
    let mut writes = Vec::new();
    let mut k = 0;
    for i in 0..n {
        for j in 0..=i {
            let (li, lj) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
            let v = &outs[k];
            k += 1;
            writes.push(quote!(m[(#li, #lj)] = #v;));
            if i != j {
                writes.push(quote!(m[(#lj, #li)] = #v;));
            }
        }
    }
    debug_assert_eq!(k, n_m);
    for i in 0..n {
        for j in 0..n {
            let (li, lj) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
            let v = &outs[k];
            k += 1;
            writes.push(quote!(c[(#li, #lj)] = #v;));
        }
    }
    for i in 0..n {
        let li = Literal::usize_unsuffixed(i);
        let v = &outs[k];
        k += 1;
        writes.push(quote!(gravity[#li] = #v;));
    }
    let unused: Vec<_> = ["q", "qd"]
        .iter()
        .filter(|a| !body.uses.contains(*a))
        .map(|a| format_ident!("{}", a))
        .collect();
    let discard = match unused.as_slice() {
        [] => quote!(),
        [one] => quote!(let _ = #one;),
        many => quote!(let _ = (#(#many),*);),
    };
    let bind_params = bind(&quote!(self), &body);
    let stmts = &body.stmts;
    let terms_doc = format!(" {}", floating::terms_doc(model.floating.is_some()));
    quote! {
        #[doc = #terms_doc]
        fn joint_space_terms_into(
            &self,
            q: &#q_ty,
            qd: &#vec_ty,
            m: &mut #mat_ty,
            c: &mut #mat_ty,
            gravity: &mut #vec_ty,
        ) {
            #discard
            #bind_params
            #(#stmts)*
            #(#writes)*
        }
    }
}

/// `let _ = (a, b);` for the arguments a body does not read.
pub(crate) fn lower_discard(
    args: &[&str],
    uses: &std::collections::HashSet<&'static str>,
) -> TokenStream {
    let unused: Vec<_> = args
        .iter()
        .filter(|a| !uses.contains(*a))
        .map(|a| format_ident!("{}", a))
        .collect();
    match unused.as_slice() {
        [] => quote!(),
        [one] => quote!(let _ = #one;),
        many => quote!(let _ = (#(#many),*);),
    }
}
