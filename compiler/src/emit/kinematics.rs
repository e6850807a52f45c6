//! `FrameKinematics` and `TaskMap` impls: link-frame and named-frame poses, geometric Jacobians
//! and task maps.

use super::scalar::Scalar;
use super::stats::OpStats;
use super::{bind, body, camel, checks, doc_attr, lower_discard};
use crate::dynamics::Quantities;
use crate::expr::{Graph, Id};
use crate::model::Model;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// One straight-line body: statements (the binding of `owner`'s parameters and prepared values
/// and unused-argument discards included) and the expressions of `roots`.
fn straight(
    model: &Model,
    g: &Graph,
    roots: &[Id],
    args: &[&str],
    owner: TokenStream,
    scalar: Scalar,
) -> (TokenStream, Vec<TokenStream>, OpStats) {
    let b = body::emit(
        g,
        roots,
        &|i| {
            let f = format_ident!("{}", model.params[i].name);
            quote!(p.#f)
        },
        &|_| unreachable!("internal compiler error: kernel input in a kinematics function"),
        scalar,
    );
    let discard = lower_discard(args, &b.uses);
    let bind = bind(&owner, &b);
    let stmts = &b.stmts;
    (quote!(#discard #bind #(#stmts)*), b.outputs, b.stats)
}

fn lit(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// `target[i] = outs[i];` for each output.
fn vector_writes(target: &TokenStream, outs: &[TokenStream]) -> Vec<TokenStream> {
    outs.iter()
        .enumerate()
        .map(|(i, o)| {
            let i = lit(i);
            quote!(#target[#i] = #o;)
        })
        .collect()
}

/// `target[(r, c)] = outs[k];` for row-major outputs of a matrix with `cols` columns.
fn matrix_writes(target: &TokenStream, outs: &[TokenStream], cols: usize) -> Vec<TokenStream> {
    outs.iter()
        .enumerate()
        .map(|(k, o)| {
            let (r, c) = (lit(k / cols), lit(k % cols));
            quote!(#target[(#r, #c)] = #o;)
        })
        .collect()
}

/// The writes of an orientation task's value: `outs` are the plain coordinates, then the 9
/// rotation entries (row-major), whose rotation vector goes to rows `k..k+3`.
fn orientation_writes(outs: &[TokenStream], k: usize) -> Vec<TokenStream> {
    let (plain, r) = outs.split_at(outs.len() - 9);
    let mut w: Vec<TokenStream> = plain
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let i = lit(if i < k { i } else { i + 3 });
            quote!(out[#i] = #o;)
        })
        .collect();
    let (k0, k1, k2) = (lit(k), lit(k + 1), lit(k + 2));
    let rows = r.chunks(3).map(|row| quote!([#(#row),*]));
    w.push(quote! {
        let phi = rotation_vector([#(#rows),*]);
        out[#k0] = phi[0];
        out[#k1] = phi[1];
        out[#k2] = phi[2];
    });
    w
}

/// `impl FrameKinematics<N>` for the model.
pub fn frames(
    model: &Model,
    g: &Graph,
    qs: &Quantities,
    ty: &TokenStream,
    scalar: Scalar,
) -> TokenStream {
    let n = qs.dof;
    let (s, sarg) = (scalar.ty(), scalar.trait_arg());
    let nlit = lit(n);
    // A floating base: `q` has `n_v + 1` entries, poses and Jacobian rows are in the world.
    let floating = model.floating.is_some();
    let nqlit = lit(n + usize::from(floating));
    let tr = if floating {
        quote!(#nlit, #s, #nqlit)
    } else {
        quote!(#nlit #sarg)
    };
    let names: Vec<&str> = qs.frames.iter().map(|f| f.name.as_str()).collect();
    let mut pose_arms = Vec::new();
    let mut jac_arms = Vec::new();
    for (k, f) in qs.frames.iter().enumerate() {
        let klit = lit(k);
        let mut roots: Vec<Id> = f.rotation.iter().flatten().copied().collect();
        roots.extend(f.position);
        let (stmts, outs, _) = straight(model, g, &roots, &["q"], quote!(self), scalar);
        let mut writes = matrix_writes(&quote!(rotation), &outs[..9], 3);
        writes.extend(vector_writes(&quote!(position), &outs[9..]));
        pose_arms.push(quote!(#klit => { #stmts #(#writes)* Ok(()) }));
        let roots: Vec<Id> = f.jacobian.iter().flatten().copied().collect();
        let (stmts, outs, _) = straight(model, g, &roots, &["q"], quote!(self), scalar);
        let writes = matrix_writes(&quote!(out), &outs, n);
        jac_arms.push(quote!(#klit => { #stmts #(#writes)* Ok(()) }));
    }
    let axes = super::floating::frame_axes(floating);
    let pose_doc = format!(
        " Rotation (columns = frame axes in {axes} coordinates) and origin of a link frame."
    );
    let jac_doc = [
        " Geometric Jacobian of a link frame (rows: linear velocity of the origin, then"
            .to_string(),
        format!(" angular velocity, {axes} coordinates)."),
    ];
    quote! {
        impl FrameKinematics<#tr> for #ty {
            const FRAMES: &'static [&'static str] = &[#(#names),*];

            #[doc = #pose_doc]
            fn frame_pose_into(
                &self,
                frame: usize,
                q: &SVector<#s, #nqlit>,
                rotation: &mut SMatrix<#s, 3, 3>,
                position: &mut SVector<#s, 3>,
            ) -> Result<(), UnknownFrame> {
                match frame {
                    #(#pose_arms)*
                    _ => Err(UnknownFrame(frame)),
                }
            }

            #(#[doc = #jac_doc])*
            fn frame_jacobian_into(
                &self,
                frame: usize,
                q: &SVector<#s, #nqlit>,
                out: &mut SMatrix<#s, 6, #nlit>,
            ) -> Result<(), UnknownFrame> {
                match frame {
                    #(#jac_arms)*
                    _ => Err(UnknownFrame(frame)),
                }
            }
        }
    }
}

/// A struct and `impl TaskMap<N, M>` per task, and accessor methods on the model.
pub fn tasks(
    model: &Model,
    g: &Graph,
    qs: &Quantities,
    ty: &TokenStream,
    scalar: Scalar,
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let n = qs.dof;
    let nlit = lit(n);
    let (s, sarg) = (scalar.ty(), scalar.trait_arg());
    // A floating base: `q` has `n_v + 1` entries, the Jacobians `n_v` columns (`J_v`).
    let floating = model.floating.is_some();
    let nqlit = lit(n + usize::from(floating));
    let mut items = Vec::new();
    let mut accessors = Vec::new();
    for (t, tq) in model.tasks.iter().zip(&qs.tasks) {
        let m = tq.jacobian.len();
        let mlit = lit(m);
        let tr = if floating {
            quote!(#nlit, #mlit, #s, #nqlit)
        } else {
            quote!(#nlit, #mlit #sarg)
        };
        let task_ty = format_ident!("{}{}", camel(&model.name), camel(&t.name));
        let name = &t.name;
        let coords: Vec<&str> = t.coordinate_text.iter().map(String::as_str).collect();
        let link = &qs.frames[t.frame].name;
        let on = if t.frame < model.joints.len() {
            "link"
        } else {
            "frame"
        };
        let doc = doc_attr(&format!(
            "Task `{name}` on {on} `{link}`: `x = [{}]`.",
            coords.join(", ")
        ));
        let params = quote!(self.model);

        let mut val_roots = tq.value.clone();
        if let Some((_, r)) = &tq.orientation {
            val_roots.extend(r.iter().flatten());
        }
        let (s_val, o_val, st_val) = straight(model, g, &val_roots, &["q"], params.clone(), scalar);
        let jac: Vec<Id> = tq.jacobian.iter().flatten().copied().collect();
        let (s_jac, o_jac, st_jac) = straight(model, g, &jac, &["q"], params.clone(), scalar);
        let jd: Vec<Id> = tq.jacobian_dot.iter().flatten().copied().collect();
        let (s_jd, o_jd, st_jd) = straight(model, g, &jd, &["q", "qd"], params.clone(), scalar);
        let (s_jdq, o_jdq, st_jdq) =
            straight(model, g, &tq.jacobian_dot_qd, &["q", "qd"], params, scalar);
        stats.push((format!("{name}_value"), st_val));
        stats.push((format!("{name}_jacobian"), st_jac));
        stats.push((format!("{name}_jacobian_dot"), st_jd));
        stats.push((format!("{name}_jacobian_dot_qd"), st_jdq));

        let out = quote!(out);
        let w_val = match tq.orientation {
            None => vector_writes(&out, &o_val),
            Some((k, _)) => orientation_writes(&o_val, k),
        };
        let orientation = match tq.orientation {
            None => quote!(),
            Some((k, _)) => {
                let k = lit(k);
                quote!(const ORIENTATION: Option<usize> = Some(#k);)
            }
        };
        let (w_jac, w_jd, w_jdq) = (
            matrix_writes(&out, &o_jac, n),
            matrix_writes(&out, &o_jd, n),
            vector_writes(&out, &o_jdq),
        );
        let accessor = format_ident!("{}", t.name);
        let accessor_doc = doc_attr(&format!("The task map `{name}`."));
        accessors.push(quote! {
            #accessor_doc
            pub fn #accessor(&self) -> #task_ty<'_> {
                #task_ty { model: self }
            }
        });
        items.push(quote! {
            #doc
            #[derive(Clone, Copy, Debug)]
            pub struct #task_ty<'a> {
                pub model: &'a #ty,
            }

            impl TaskMap<#tr> for #task_ty<'_> {
                const NAME: &'static str = #name;
                const COORDINATES: [&'static str; #mlit] = [#(#coords),*];
                #orientation

                fn value_into(&self, q: &SVector<#s, #nqlit>, out: &mut SVector<#s, #mlit>) {
                    #s_val
                    #(#w_val)*
                }

                fn jacobian_into(&self, q: &SVector<#s, #nqlit>, out: &mut SMatrix<#s, #mlit, #nlit>) {
                    #s_jac
                    #(#w_jac)*
                }

                fn jacobian_dot_into(
                    &self,
                    q: &SVector<#s, #nqlit>,
                    qd: &SVector<#s, #nlit>,
                    out: &mut SMatrix<#s, #mlit, #nlit>,
                ) {
                    #s_jd
                    #(#w_jd)*
                }

                fn jacobian_dot_qd_into(
                    &self,
                    q: &SVector<#s, #nqlit>,
                    qd: &SVector<#s, #nlit>,
                    out: &mut SVector<#s, #mlit>,
                ) {
                    #s_jdq
                    #(#w_jdq)*
                }
            }
        });
    }
    if items.is_empty() {
        return quote!();
    }
    quote! {
        impl #ty {
            #(#accessors)*
        }
        #(#items)*
    }
}

/// `impl Constraints<N, K>` of a closed-chain mechanism.
pub fn constraints(
    model: &Model,
    g: &Graph,
    qs: &Quantities,
    ty: &TokenStream,
    scalar: Scalar,
    stats: &mut Vec<(String, OpStats)>,
) -> TokenStream {
    let Some(cq) = &qs.constraints else {
        return quote!();
    };
    let (s, sarg) = (scalar.ty(), scalar.trait_arg());
    let n = qs.dof;
    let k = cq.phi.len();
    let (nlit, klit) = (lit(n), lit(k));
    let params = quote!(self);
    let (s_phi, o_phi, st_phi) = straight(model, g, &cq.phi, &["q"], params.clone(), scalar);
    let jac: Vec<Id> = cq.jacobian.iter().flatten().copied().collect();
    let (s_jac, o_jac, st_jac) = straight(model, g, &jac, &["q"], params.clone(), scalar);
    let (s_b, o_b, st_b) = straight(model, g, &cq.bias, &["q", "qd"], params, scalar);
    stats.push(("constraint".to_string(), st_phi));
    stats.push(("constraint_jacobian".to_string(), st_jac));
    stats.push(("constraint_bias".to_string(), st_b));
    let out = quote!(out);
    let mat_w = matrix_writes(&out, &o_jac, n);
    let (w_phi, w_b) = (vector_writes(&out, &o_phi), vector_writes(&out, &o_b));
    let independent = cq.independent.iter().map(|&i| lit(i));
    let n_stages = lit(cq.closed_form.len());
    let mut stage_arms = Vec::new();
    for (k, st) in cq.closed_form.iter().enumerate() {
        let roots = [st.candidates[0], st.candidates[1], st.ratio, st.scale];
        let (body, outs, _) = straight(model, g, &roots, &["q"], quote!(self), scalar);
        let (c0, c1, ratio, scale) = (&outs[0], &outs[1], &outs[2], &outs[3]);
        let (klit, coord) = (lit(k), lit(st.coordinate));
        // A linear stage has ratio 0 and its two candidates equal.
        let angle = !g.is_zero(st.ratio) || st.candidates[0] != st.candidates[1];
        // Constant ratio and scale are tested at generation time (`checks::constants` rejects
        // a stage that can never succeed).
        let test = match (g.as_const(st.ratio), g.as_const(st.scale)) {
            (Some(r), Some(s)) if checks::stage_ok(r, s) => quote!(),
            _ => quote! {
                let (ratio, scale): (#s, #s) = (#ratio, #scale);
                if !(ratio.abs() <= 1.0 && scale != 0.0 && scale.is_finite()) {
                    return None;
                }
            },
        };
        stage_arms.push(quote! {
            #klit => {
                #body
                #test
                Some((#coord, [#c0, #c1], #angle))
            }
        });
    }
    let actuated = cq.actuated.iter().map(|&i| lit(i));
    let (s_qa, o_qa, st_qa) = straight(model, g, &cq.applied, &["q", "qd"], quote!(self), scalar);
    stats.push(("applied_forces".to_string(), st_qa));
    let w_qa = vector_writes(&out, &o_qa);
    let d = cq.independent.len();
    let dlit = lit(d);
    let lmap: Vec<Id> = cq.reduced_map.iter().flatten().copied().collect();
    let mut roots = lmap.clone();
    roots.extend([cq.det, cq.det_scale]);
    let (s_l, o_l, st_l) = straight(model, g, &roots, &["q"], quote!(self), scalar);
    let ldot: Vec<Id> = cq.reduced_map_dot.iter().flatten().copied().collect();
    let mut roots = ldot.clone();
    roots.extend([cq.det, cq.det_scale]);
    let (s_ld, o_ld, st_ld) = straight(model, g, &roots, &["q", "qd"], quote!(self), scalar);
    stats.push(("reduced_map".to_string(), st_l));
    // Counted for the Fung–Chang step's cost (`step:fung`), which calls it.
    stats.push(("reduced_map_dot".to_string(), st_ld));
    // The last two outputs are `det Φ_p` and its scale, for the check.
    let writes = |outs: &[TokenStream]| matrix_writes(&out, &outs[..outs.len() - 2], d);
    // A constant det and scale are tested at generation time (`checks::constants` rejects a
    // map that is singular everywhere).
    let folded = matches!(
        (g.as_const(cq.det), g.as_const(cq.det_scale)),
        (Some(d), Some(s)) if checks::det_ok(d, s, scalar)
    );
    let check = |outs: &[TokenStream]| -> TokenStream {
        let (det, scale) = (&outs[outs.len() - 2], &outs[outs.len() - 1]);
        if folded {
            return quote!();
        }
        // A constant det or scale would be an untyped literal: type the pair then.
        let ty = if g.as_const(cq.det).is_some() || g.as_const(cq.det_scale).is_some() {
            quote!(: (#s, #s))
        } else {
            quote!()
        };
        let tol = Scalar::F64.float(scalar.det_tol());
        let error = match scalar {
            Scalar::F64 => quote!(SingularConfiguration { det, scale }),
            Scalar::F32 => quote!(SingularConfiguration {
                det: f64::from(det),
                scale: f64::from(scale),
            }),
        };
        quote! {
            let (det, scale) #ty = (#det, #scale);
            if !(det.abs() > #tol * scale) {
                return Err(#error);
            }
        }
    };
    let (w_l, c_l, w_ld, c_ld) = (writes(&o_l), check(&o_l), writes(&o_ld), check(&o_ld));
    // The reduced model in one body: A = LᵀML, N1 = ML̇ + CL and LᵀG share L, M and C.
    let mut roots: Vec<Id> = cq.reduced_inertia.iter().flatten().copied().collect();
    roots.extend(cq.n1.iter().flatten());
    roots.extend(&cq.reduced_gravity);
    roots.extend([cq.det, cq.det_scale]);
    let (s_rd, o_rd, st_rd) = straight(model, g, &roots, &["q", "qd"], quote!(self), scalar);
    stats.push(("reduced_dynamics".to_string(), st_rd));
    let c_rd = check(&o_rd);
    let (nd, dd) = (n * d, d * d);
    let mut w_rd = matrix_writes(&quote!(a), &o_rd[..dd], d);
    w_rd.extend(matrix_writes(&quote!(n1), &o_rd[dd..dd + nd], d));
    w_rd.extend(vector_writes(&quote!(lg), &o_rd[dd + nd..dd + nd + d]));
    let mut output_fns = Vec::new();
    let mut output_names = Vec::new();
    for (name, y, rate) in &cq.outputs {
        let (s_y, o_y, _) = straight(model, g, &[*y], &["q"], quote!(self), scalar);
        let (s_r, o_r, _) = straight(model, g, &[*rate], &["q", "qd"], quote!(self), scalar);
        let (f, fr) = (format_ident!("{}", name), format_ident!("{}_rate", name));
        let (y0, r0) = (&o_y[0], &o_r[0]);
        let (doc, doc_r) = (
            doc_attr(&format!("Output `{name}`.")),
            doc_attr(&format!("Rate of output `{name}`.")),
        );
        output_names.push(name.clone());
        output_fns.push(quote! {
            #doc
            pub fn #f(&self, q: &SVector<#s, #nlit>) -> #s {
                #s_y
                #y0
            }
            #doc_r
            pub fn #fr(&self, q: &SVector<#s, #nlit>, qd: &SVector<#s, #nlit>) -> #s {
                #s_r
                #r0
            }
        });
    }
    let outputs_impl = quote! {
        impl #ty {
            /// Names of the output quantities (each has a method and a `_rate` method).
            pub const OUTPUTS: &'static [&'static str] = &[#(#output_names),*];
            #(#output_fns)*
        }
    };
    quote! {
        #outputs_impl

        impl ReducedMap<#nlit, #dlit #sarg> for #ty {
            /// `L(q) = [−Φ_p⁻¹Φ_q ; I]`.
            fn reduced_map_into(
                &self,
                q: &SVector<#s, #nlit>,
                out: &mut SMatrix<#s, #nlit, #dlit>,
            ) -> Result<(), SingularConfiguration> {
                #s_l
                #c_l
                #(#w_l)*
                Ok(())
            }

            /// `L̇(Q, Q̇)`.
            fn reduced_map_dot_into(
                &self,
                q: &SVector<#s, #nlit>,
                qd: &SVector<#s, #nlit>,
                out: &mut SMatrix<#s, #nlit, #dlit>,
            ) -> Result<(), SingularConfiguration> {
                #s_ld
                #c_ld
                #(#w_ld)*
                Ok(())
            }
        }

        impl ReducedDynamics<#nlit, #dlit #sarg> for #ty {
            /// `A = LᵀML`, `N1 = ML̇ + CL` and `LᵀG`.
            fn reduced_dynamics_into(
                &self,
                q: &SVector<#s, #nlit>,
                qd: &SVector<#s, #nlit>,
                a: &mut SMatrix<#s, #dlit, #dlit>,
                n1: &mut SMatrix<#s, #nlit, #dlit>,
                lg: &mut SVector<#s, #dlit>,
            ) -> Result<(), SingularConfiguration> {
                #s_rd
                #c_rd
                #(#w_rd)*
                Ok(())
            }
        }

        impl Constraints<#nlit, #klit #sarg> for #ty {
            const INDEPENDENT: &'static [usize] = &[#(#independent),*];
            const ACTUATED: &'static [usize] = &[#(#actuated),*];
            const CLOSED_FORM_STAGES: usize = #n_stages;

            /// Candidates of closed-form stage `stage` (see the trait).
            fn closed_form_candidates(
                &self,
                stage: usize,
                q: &SVector<#s, #nlit>,
            ) -> Option<(usize, [#s; 2], bool)> {
                let _ = q;
                match stage {
                    #(#stage_arms)*
                    _ => None,
                }
            }

            /// Generalized applied forces `Q_A(Q, Q̇)`.
            fn applied_forces_into(
                &self,
                q: &SVector<#s, #nlit>,
                qd: &SVector<#s, #nlit>,
                out: &mut SVector<#s, #nlit>,
            ) {
                #s_qa
                #(#w_qa)*
            }

            /// `Φ(Q)`.
            fn constraint_into(&self, q: &SVector<#s, #nlit>, out: &mut SVector<#s, #klit>) {
                #s_phi
                #(#w_phi)*
            }

            /// `Φ_Q = ∂Φ/∂Q`.
            fn constraint_jacobian_into(&self, q: &SVector<#s, #nlit>, out: &mut SMatrix<#s, #klit, #nlit>) {
                #s_jac
                #(#mat_w)*
            }

            /// `Φ̇_Q Q̇`.
            fn constraint_bias_into(
                &self,
                q: &SVector<#s, #nlit>,
                qd: &SVector<#s, #nlit>,
                out: &mut SVector<#s, #klit>,
            ) {
                #s_b
                #(#w_b)*
            }
        }
    }
}
