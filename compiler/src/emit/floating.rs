//! What a free-floating base adds to a generated module: the base's coordinate names, the
//! struct doc that states the conventions, the `FloatingBase` impl, and the wording of the docs
//! that differ from a fixed base (the Coriolis matrix, the frames' axes).

use crate::model::Model;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// The velocity coordinates of a floating base, in front of the joints' (`JOINT_NAMES`).
pub(super) const BASE_V_NAMES: [&str; 6] = [
    "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
];
/// Its configuration coordinates (`FloatingBase::CONFIGURATION_NAMES`).
pub(super) const BASE_Q_NAMES: [&str; 7] = [
    "base_px", "base_py", "base_pz", "base_qx", "base_qy", "base_qz", "base_qw",
];

/// `(JOINT_NAMES, CONFIGURATION_NAMES)`: the velocity coordinates (the base's six first on a
/// floating base) and the configuration coordinates (the base's seven first; unused when fixed).
pub(super) fn coordinate_names(model: &Model) -> (Vec<&str>, Vec<&str>) {
    let mut joint_names: Vec<&str> = match &model.mechanism {
        Some(m) => m.coordinates.iter().map(String::as_str).collect(),
        None => (model.coordinate_joints().into_iter())
            .map(|j| model.joints[j].name.as_str())
            .collect(),
    };
    let configuration_names: Vec<&str> = BASE_Q_NAMES
        .iter()
        .copied()
        .chain(joint_names.iter().copied())
        .collect();
    if model.floating.is_some() {
        joint_names.splice(0..0, BASE_V_NAMES);
    }
    (joint_names, configuration_names)
}

/// The struct doc's first paragraph of a floating model: the coordinates and conventions.
/// `n` velocity and `nq` configuration coordinates; `None` for a fixed base.
pub(super) fn struct_doc(
    model: &Model,
    [n, nq]: [usize; 2],
    placements: &str,
    [joint_names, configuration_names]: [&[&str]; 2],
) -> Option<String> {
    let root = model.floating.as_ref()?;
    Some(format!(
        "`{}`: a floating base (root link `{}`, Pinocchio's free flyer) and {} joints ({placements}): \
         {n} velocity coordinates `v = [{}]`, {nq} configuration coordinates `q = [{}]`. \
         The base velocity `(v_b, ω_b)` is in the base frame, `p_b` in the world and the \
         quaternion `(x, y, z, w)` is assumed unit (not normalised here); rows 0..6 of `τ`, \
         `G`, `C v` are the wrench on the base in the base frame (force, then moment about \
         the base origin). `C` is the recursive (Echeandia–Wensing) Coriolis matrix in these \
         quasi-velocities, so `Ṁ − 2C` is skew. Frame poses are in the world, their Jacobian \
         rows in world axes over `v`; task Jacobians are `∂x/∂q · G(q)` over `v` \
         (`q̇ = G(q) v`).",
        model.name,
        root.name,
        n - 6,
        joint_names.join(", "),
        configuration_names.join(", "),
    ))
}

/// `impl FloatingBase<NV, NQ>` (nothing for a fixed base).
pub(super) fn impl_floating_base(
    model: &Model,
    ty: &proc_macro2::Ident,
    [nlit, nqlit]: [&Literal; 2],
    configuration_names: &[&str],
) -> TokenStream {
    let Some(root) = &model.floating else {
        return quote!();
    };
    let root = root.name.as_str();
    quote! {
        impl FloatingBase<#nlit, #nqlit> for #ty {
            const CONFIGURATION_NAMES: [&'static str; #nqlit] = [#(#configuration_names),*];
            const ROOT_LINK: &'static str = #root;
        }
    }
}

/// The doc of `coriolis_matrix_into`: the Christoffel form on a fixed base, the recursion's
/// on a floating one (the Christoffel forms assume `v = q̇`).
pub(super) fn coriolis_doc(floating: bool) -> &'static str {
    if floating {
        "Recursive Coriolis matrix `C(q, v)` in the base's quasi-velocities; `Ṁ − 2C` is skew-symmetric."
    } else {
        "Christoffel-form Coriolis matrix `C(q, q̇)`; `Ṁ − 2C` is skew-symmetric."
    }
}

/// The doc of `joint_space_terms_into`, with the same distinction.
pub(super) fn terms_doc(floating: bool) -> &'static str {
    if floating {
        "`M(q)`, the recursive `C(q, v)` and `G(q)` together, sharing their subexpressions."
    } else {
        "`M(q)`, the Christoffel `C(q, q̇)` and `G(q)` together, sharing their subexpressions."
    }
}

/// The axes of the frames' poses and Jacobian rows: the base's on a fixed base, the world's on
/// a floating one.
pub(super) fn frame_axes(floating: bool) -> &'static str {
    if floating {
        "world"
    } else {
        "base"
    }
}
