//! The `StandardRegressor` and `BaseRegressor` impls and the inherent regressor items of a
//! model (issue 12), from [`crate::dynamics::regressor::Regressors`] on their own graph.

use super::body::{self, Body};
use super::{doc_attr, lower_discard, OpStats, Scalar};
use crate::dynamics::regressor::Regressors;
use crate::expr::{Graph, Id, Sym};
use crate::model::{Expr, Model};
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use std::cell::Cell;

/// What the parameter closure of one body read.
#[derive(Default)]
struct Reads {
    params: Cell<bool>,
    pi: Cell<bool>,
}

fn lit(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// A body over `roots`: model parameters as `p.<name>`, `π_k` as `pi[k]`, `q̇_r` as `qd_r[i]`.
/// `scalar` is that of the body: a call-time function is in the module's scalar; a parameter
/// map is always `f64` ([`Prec::param_time`]), reading an `f32` module's parameters widened.
fn emit_body(model: &Model, r: &Regressors, roots: &[Id], reads: &Reads, prec: Prec) -> Body {
    let start = r.pi_start as usize;
    let wide = prec.module == Scalar::F32 && prec.body == Scalar::F64;
    let mut b = body::emit(
        &r.graph,
        roots,
        &|i| {
            if i < start {
                reads.params.set(true);
                let f = format_ident!("{}", model.params[i].name);
                if wide {
                    quote!(f64::from(p.#f))
                } else {
                    quote!(p.#f)
                }
            } else {
                reads.pi.set(true);
                let k = lit(i - start);
                quote!(pi[#k])
            }
        },
        &|k| {
            let k = lit(k as usize);
            (quote!(qd_r[#k]), "qd_r")
        },
        prec.body,
    );
    // An `f64` body in an `f32` module calls the `f64` math (`mul_add`, `sqrt`, ...): a
    // block-level import shadows the module's `codegen_f32` glob.
    let s = &b.stats;
    if wide && s.fma + s.sin_cos + s.sin_cos_single + s.sqrt + s.other_calls > 0 {
        b.stmts.insert(
            0,
            quote!(
                use ::iqv_runtime::codegen::*;
            ),
        );
    }
    b
}

/// The scalars of a module and of one of its bodies.
#[derive(Copy, Clone)]
struct Prec {
    module: Scalar,
    body: Scalar,
}

impl Prec {
    /// A call-time function (`Y`, `Y_b`, `φ`): the module's scalar.
    fn call_time(module: Scalar) -> Prec {
        Prec {
            module,
            body: module,
        }
    }

    /// A parameter map (`π`, `π → π_b`, the fields behind `π`): `f64` in every module, since
    /// identification and physical consistency are offline `f64` work; an `f32` module rounds
    /// `π` and `π_b` once, at the end.
    fn param_time(module: Scalar) -> Prec {
        Prec {
            module,
            body: Scalar::F64,
        }
    }
}

fn bind_params(reads: &Reads) -> TokenStream {
    if reads.params.get() {
        quote!(let p = &self.params;)
    } else {
        quote!()
    }
}

/// A call-time matrix function: zero the output, then write its non-zero entries.
#[allow(clippy::too_many_arguments)]
fn matrix_fn(
    vis: TokenStream,
    model: &Model,
    r: &Regressors,
    name: &str,
    doc: &str,
    args: &[&str],
    m: &[Vec<Id>],
    out_ty: TokenStream,
    (vec_ty, q_ty): (&TokenStream, &TokenStream),
    scalar: Scalar,
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let mut roots = Vec::new();
    let mut at = Vec::new();
    for (i, row) in m.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            if !r.graph.is_zero(x) {
                roots.push(x);
                at.push((lit(i), lit(j)));
            }
        }
    }
    let reads = Reads::default();
    let b = emit_body(model, r, &roots, &reads, Prec::call_time(scalar));
    stats.push((name.to_string(), b.stats));
    let discard = lower_discard(args, &b.uses);
    let bind = bind_params(&reads);
    let arg_list = args.iter().map(|&a| {
        let ty = if a == "q" { q_ty } else { vec_ty };
        let a = format_ident!("{}", a);
        quote!(#a: &#ty)
    });
    let writes = at
        .iter()
        .zip(&b.outputs)
        .map(|((i, j), v)| quote!(out[(#i, #j)] = #v;));
    let stmts = &b.stmts;
    let fname = format_ident!("{}_into", name);
    let doc = doc_attr(doc);
    quote! {
        #doc
        #vis fn #fname(&self, #(#arg_list,)* out: &mut #out_ty) {
            #discard
            #bind
            #(#stmts)*
            *out = SMatrix::zeros();
            #(#writes)*
        }
    }
}

/// A coefficient as text: the number, or the expression over the model's parameters.
fn coefficient(model: &Model, g: &Graph, c: Id) -> String {
    match g.as_const(c) {
        Some(v) => format!("{v}"),
        None => {
            let t = g.render(c, &|s| match s {
                Sym::Param(i) => model
                    .params
                    .get(i as usize)
                    .map_or_else(|| format!("π{i}"), |p| p.name.clone()),
                other => format!("{other:?}"),
            });
            if t.starts_with('(') {
                t
            } else {
                format!("({t})")
            }
        }
    }
}

/// Readable lines `π_b[k] = name = c·π_a + …` (the doc comments and `iqv base-params`).
pub fn base_parameter_lines(model: &Model, r: &Regressors) -> Vec<String> {
    r.base
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let mut text = String::new();
            for (t, &(i, c)) in b.combines.iter().enumerate() {
                let name = &r.standard_names[i];
                let (neg, term) = match r.graph.as_const(c) {
                    Some(v) if v.abs() == 1.0 => (v < 0.0, name.clone()),
                    Some(v) => (v < 0.0, format!("{}·{name}", v.abs())),
                    None => (false, format!("{}·{name}", coefficient(model, &r.graph, c))),
                };
                text.push_str(match (t, neg) {
                    (0, false) => "",
                    (0, true) => "−",
                    (_, false) => " + ",
                    (_, true) => " − ",
                });
                text.push_str(&term);
            }
            format!("π_b[{k}] = {} = {text}", b.name)
        })
        .collect()
}

/// `with_standard_parameters`: every link's fields from its block of `π`, assigned to the
/// parameters that are bare fields, then every field recomputed and compared.
fn from_standard(
    model: &Model,
    r: &Regressors,
    params_ty: &Ident,
    p_count: &Literal,
    scalar: Scalar,
    stats: &mut Vec<(String, OpStats)>,
) -> (TokenStream, TokenStream) {
    // An `f32` module's fields are recomputed from parameters rounded to `f32`.
    let (narrow, check) = match scalar {
        Scalar::F64 => (quote!(), quote!(reproduces)),
        Scalar::F32 => (quote!(as f32), quote!(reproduces_f32)),
    };
    let n = model.joints.len();
    let mut roots = Vec::new();
    let mut steps = Vec::new();
    let mut checks = Vec::new();
    let mut field_exprs: Vec<&Expr> = Vec::new();
    let tri = r.triangle;
    // Whether any field is a bare parameter (else `p` is not assigned: no `mut`).
    let mut assigns = false;
    for (li, l) in r.links.iter().enumerate() {
        let name = &l.name;
        let want = format_ident!("want{}", li);
        let base = roots.len();
        roots.extend(l.fields.iter().copied());
        // The link behind a block: the floating root's or a joint's (friction: the joint).
        let joint = model.joints.iter().find(|j| {
            j.link.as_ref().is_some_and(|x| &x.name == name) || (l.friction && &j.name == name)
        });
        let root = model
            .floating
            .as_ref()
            .filter(|x| !l.friction && &x.name == name);
        let link = root.or_else(|| joint.and_then(|j| j.link.as_ref()));
        if l.friction {
            let Some(joint) = joint else { continue };
            let (a, c) = (lit(l.start), lit(l.start + n));
            steps.push(quote! {
                let #want = [pi[#a], pi[#c]];
                if !(#want[0] >= 0.0 && #want[1] >= 0.0) {
                    return Err(NonPhysicalParameters { link: #name, kind: NonPhysicalKind::NegativeFriction });
                }
            });
            field_exprs.extend([&joint.viscous, &joint.coulomb]);
        } else {
            let idx = (l.start..l.start + 10).map(lit);
            steps.push(quote! {
                let #want = link_from_standard(#name, &[#(pi[#idx]),*], #tri)?;
            });
            let link = link.expect("a link block has a link");
            field_exprs.push(&link.mass);
            field_exprs.extend(link.com.iter());
            field_exprs.extend(link.inertia.iter());
        }
        let groups: &[(usize, usize)] = if l.friction {
            &[(0, 1), (1, 2)]
        } else {
            &[(0, 1), (1, 4), (4, 10)]
        };
        for &(a, b) in groups {
            let (ha, hb) = (lit(base + a), lit(base + b));
            let (wa, wb) = (lit(a), lit(b));
            checks.push(quote! {
                if !#check(&have[#ha..#hb], &#want[#wa..#wb]) {
                    return Err(NonPhysicalParameters { link: #name, kind: NonPhysicalKind::NotRepresentable });
                }
            });
        }
        for (k, e) in field_exprs[base..].iter().enumerate() {
            if let Expr::Param(i) = e {
                let f = format_ident!("{}", model.params[*i].name);
                let kk = lit(k);
                steps.push(quote!(p.#f = #want[#kk] #narrow;));
                assigns = true;
            }
        }
    }
    let reads = Reads::default();
    let b = emit_body(model, r, &roots, &reads, Prec::param_time(scalar));
    stats.push(("standard_fields".to_string(), b.stats));
    let count = lit(roots.len());
    let discard = if reads.params.get() {
        quote!()
    } else {
        quote!(let _ = p;)
    };
    let (stmts, outs) = (&b.stmts, &b.outputs);
    let bind_p = if assigns {
        quote!(let mut p = self.params.clone();)
    } else {
        quote!(let p = self.params.clone();)
    };
    let fields_fn = quote! {
        /// The model-file fields behind the standard parameters (mass, centre of mass, inertia
        /// about it per link; viscous, Coulomb per joint) at the parameters `p`.
        fn standard_fields(p: &#params_ty) -> [f64; #count] {
            #discard
            #(#stmts)*
            [#(#outs),*]
        }
    };
    let method = quote! {
        /// The model with the link inertias (and friction) of the standard parameters `pi`,
        /// every other parameter as in `self`. Fails, naming the link, when a block of `pi` is
        /// not a rigid body (negative mass, `m = 0` with `m c ≠ 0`, inertia about the centre
        /// of mass not positive semi-definite or violating the triangle inequality — unless
        /// the model file's own values violate it), a friction coefficient is negative, or the
        /// model file fixes a field (a constant, a shared or compound expression, a baked
        /// parameter) that `pi` would change.
        pub fn with_standard_parameters(
            &self,
            pi: &SVector<f64, #p_count>,
        ) -> Result<Self, NonPhysicalParameters> {
            #bind_p
            #(#steps)*
            let have = standard_fields(&p);
            #(#checks)*
            Ok(Self::new(p))
        }

        /// [`Self::with_standard_parameters`] from the model file's values.
        pub fn from_standard_parameters(
            pi: &SVector<f64, #p_count>,
        ) -> Result<Self, NonPhysicalParameters> {
            Self::default().with_standard_parameters(pi)
        }
    };
    (fields_fn, method)
}

/// The regressor items of `model` (everything after the type and its `Mechanism` impl).
pub fn emit(
    model: &Model,
    r: &Regressors,
    ty: &Ident,
    params_ty: &Ident,
    scalar: Scalar,
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let n = r.dof;
    let nlit = lit(n);
    let (p, b) = (r.standard_values.len(), r.base.len());
    let (plit, blit) = (lit(p), lit(b));
    let s = scalar.ty();
    let sarg = scalar.trait_arg();
    let vec_ty = quote!(SVector<#s, #nlit>);
    // A floating base: `q` has the quaternion (`n_q = n_v + 1`) and the traits say so.
    let floating = model.floating.is_some();
    let nqlit = lit(if floating { n + 1 } else { n });
    let q_ty = quote!(SVector<#s, #nqlit>);
    let tys = (&vec_ty, &q_ty);
    let (std_tr, base_tr) = if floating {
        (
            quote!(#nlit, #plit, #s, #nqlit),
            quote!(#nlit, #blit, #s, #nqlit),
        )
    } else {
        (quote!(#nlit, #plit #sarg), quote!(#nlit, #blit #sarg))
    };

    // π(p), in `f64` (a parameter map; `f32` rounds it once).
    let reads = Reads::default();
    let sp = emit_body(
        model,
        r,
        &r.standard_values,
        &reads,
        Prec::param_time(scalar),
    );
    stats.push(("standard_parameters".to_string(), sp.stats));
    let sp_bind = bind_params(&reads);
    let sp_reads = reads.params.get();
    let (sp_stmts, sp_outs) = (&sp.stmts, &sp.outputs);

    // π → π_b
    let values: Vec<Id> = r.base.iter().map(|x| x.value).collect();
    let reads = Reads::default();
    let bp = emit_body(model, r, &values, &reads, Prec::param_time(scalar));
    stats.push(("base_parameters".to_string(), bp.stats));
    let bp_bind = bind_params(&reads);
    let bp_discard = if reads.pi.get() {
        quote!()
    } else {
        quote!(let _ = pi;)
    };
    let (bp_stmts, bp_outs) = (&bp.stmts, &bp.outputs);

    let std_fn = matrix_fn(
        quote!(),
        model,
        r,
        "standard_regressor",
        "`Y(q, q̇, q̈)` with `Y π = τ` (friction included): column `k` is `∂τ/∂π_k`.",
        &["q", "qd", "qdd"],
        &r.standard,
        quote!(SMatrix<#s, #nlit, #plit>),
        tys,
        scalar,
        stats,
    );
    let base_doc_text = if floating {
        "`Y_b(q, v, v_r, v̇_r)` with `Y_b π_b = M v̇_r + C(q, v) v_r + G + F(v)`, `C` the \
         recursive Coriolis matrix of `CoriolisMatrix` (`Ṁ − 2C` skew; here `qd` is `v`, \
         `qdd` is `v̇_r`). One spatial recursion carrying `v`, `v_r` and `J v̇_r + J̇ v_r`: \
         for the base's quasi-velocities the polarization of `C(q, v) v` would give the \
         symmetric part of `C`, which is not skew-compatible."
    } else {
        "`Y_b(q, q̇, q̇_r, q̈_r)` with `Y_b π_b = M q̈_r + C(q, q̇) q̇_r + G + F(q̇)`, `C` the \
         Christoffel form (here `qdd` is `q̈_r`). By polarization of `C(q, v) v`: two \
         Newton–Euler recursions at `(q̇ ± q̇_r)/2`."
    };
    let base_fn = matrix_fn(
        quote!(),
        model,
        r,
        "base_regressor",
        base_doc_text,
        &["q", "qd", "qd_r", "qdd"],
        &r.base_regressor,
        quote!(SMatrix<#s, #nlit, #blit>),
        tys,
        scalar,
        stats,
    );
    let cg_fn = matrix_fn(
        quote!(pub),
        model,
        r,
        "coriolis_gravity_regressor",
        "The base regressor of `C(q, q̇) q̇ + G(q)` alone (friction columns zero).",
        &["q", "qd"],
        &r.coriolis_gravity,
        quote!(SMatrix<#s, #nlit, #blit>),
        tys,
        scalar,
        stats,
    );

    let reads = Reads::default();
    let eb = emit_body(model, r, &r.energy, &reads, Prec::call_time(scalar));
    stats.push(("energy_regressor".to_string(), eb.stats));
    let e_bind = bind_params(&reads);
    let e_discard = lower_discard(&["q", "qd"], &eb.uses);
    let (e_stmts, e_outs) = (&eb.stmts, &eb.outputs);

    let energy_doc = doc_attr(if floating {
        "`φ(q, v)` with `φ · π_b = T + V` (exact on a floating base: nothing is grouped into a \
         fixed ground), for energy-based identification."
    } else {
        "`φ(q, q̇)` with `φ · π_b = T + V` up to a parameter-only constant (the potential\n\
         energy of the parts grouped into the fixed base), for energy-based identification."
    });
    let (fields_fn, from_fn) = from_standard(model, r, params_ty, &plit, scalar, stats);
    let std_names = &r.standard_names;
    let base_names: Vec<&str> = r.base.iter().map(|x| x.name.as_str()).collect();
    let lines = base_parameter_lines(model, r);
    let base_doc = doc_attr(&format!(
        "The {b} base parameters (the minimal identifiable set, Gautier–Khalil grouping, exact: \
         each grouped part leaves the Lagrangian unchanged), each a grouped inertial value of \
         one joint's body in that joint's motion frame (`XX` … `M` as in SYMORO, an `R` \
         value when grouped){}, as combinations of the standard parameters:\n\n{}",
        if floating {
            "; `base:` values are the floating root's, about the base frame origin in the base frame"
        } else {
            ""
        },
        lines
            .iter()
            .map(|l| format!("- `{l}`"))
            .collect::<Vec<_>>()
            .join("\n")
    ));
    let std_doc = doc_attr(&format!(
        "The {p} standard parameters: {}per link `[m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, \
         I_yz, I_zz]`, first moments and inertia about the origin of the frame in which the \
         model file gives the link's `com` and `inertia`, in that frame{}.",
        if floating {
            "the floating root body's first (about the base frame origin, in the base frame), then "
        } else {
            ""
        },
        if p > 10 * r.links.iter().filter(|l| !l.friction).count() {
            ", then the viscous and the Coulomb coefficient of every joint"
        } else {
            ""
        }
    ));
    // `π` and `π_b` of the current parameters: computed in `f64`; an `f32` module rounds them
    // once, from `f64` work on its (`f32`) parameters widened.
    let (wide_fn, sp_fn, bp_fn) = match scalar {
        Scalar::F64 => (
            quote!(),
            quote! {
                fn standard_parameters(&self) -> SVector<f64, #plit> {
                    #sp_bind
                    #(#sp_stmts)*
                    SVector::from([#(#sp_outs),*])
                }
            },
            quote! {
                fn base_parameters(&self) -> SVector<f64, #blit> {
                    self.base_parameters_of(&self.standard_parameters())
                }
            },
        ),
        Scalar::F32 => {
            let discard = if sp_reads {
                quote!()
            } else {
                quote!(let _ = p;)
            };
            (
                quote! {
                    /// The standard parameters `π` at the parameters `p`, in `f64` (the `f32`
                    /// trait methods round them once).
                    fn standard_parameters_f64(p: &#params_ty) -> SVector<f64, #plit> {
                        #discard
                        #(#sp_stmts)*
                        SVector::from([#(#sp_outs),*])
                    }
                },
                quote! {
                    fn standard_parameters(&self) -> SVector<f32, #plit> {
                        standard_parameters_f64(&self.params).map(|x| x as f32)
                    }
                },
                quote! {
                    fn base_parameters(&self) -> SVector<f32, #blit> {
                        self.base_parameters_of(&standard_parameters_f64(&self.params))
                            .map(|x| x as f32)
                    }
                },
            )
        }
    };
    let maps_doc = match scalar {
        Scalar::F64 => quote!(),
        Scalar::F32 => doc_attr(
            "\nIn `f64` in this `f32` module too, as [`Self::with_standard_parameters`]: the \
             parameter maps are offline work (identification, physical consistency); \
             `BaseRegressor::base_parameters` hands `π_b` to adaptive control rounded once.",
        ),
    };
    quote! {
        #fields_fn

        #wide_fn

        impl #ty {
            #std_doc
            pub const STANDARD_PARAMETER_NAMES: [&'static str; #plit] = [#(#std_names),*];

            #base_doc
            pub const BASE_PARAMETER_NAMES: [&'static str; #blit] = [#(#base_names),*];

            /// `π_b` of the standard parameters `pi` (the map of [`Self::BASE_PARAMETER_NAMES`]).
            #maps_doc
            pub fn base_parameters_of(&self, pi: &SVector<f64, #plit>) -> SVector<f64, #blit> {
                #bp_discard
                #bp_bind
                #(#bp_stmts)*
                SVector::from([#(#bp_outs),*])
            }

            #from_fn

            #cg_fn

            #energy_doc
            pub fn energy_regressor(&self, q: &#q_ty, qd: &#vec_ty) -> SVector<#s, #blit> {
                #e_discard
                #e_bind
                #(#e_stmts)*
                SVector::from([#(#e_outs),*])
            }
        }

        impl StandardRegressor<#std_tr> for #ty {
            #sp_fn

            #std_fn
        }

        impl BaseRegressor<#base_tr> for #ty {
            #bp_fn

            #base_fn
        }
    }
}
