//! Quantity selection (`generate:` in the model, `GenerateOptions::only/skip`, `Config`, the
//! CLI's `--only/--skip`): a selection emits exactly the selected trait impls, frames and tasks,
//! with the same function bodies as the full output, and the result compiles; a controller
//! bound on a trait that was not generated does not.

mod invariant;

use invariant::batch::{self, Batch, Unit};
use iqv_compiler::{generate_str, Error, GenerateOptions, Generated};
use std::collections::BTreeMap;

/// A bundled model without its own `generate:` line (puma560 and panda opt in to the regressor).
fn bundled(name: &str) -> String {
    std::fs::read_to_string(batch::workspace_root().join(format!("models/{name}.yaml")))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("generate:"))
        .map(|l| format!("{l}\n"))
        .collect()
}

fn gen(src: &str, only: Option<&[&str]>, skip: &[&str]) -> Result<Generated, Error> {
    let opts = GenerateOptions {
        only: only.map(|o| o.iter().map(|s| s.to_string()).collect()),
        skip: skip.iter().map(|s| s.to_string()).collect(),
        ..GenerateOptions::default()
    };
    generate_str("m.yaml", src, &opts)
}

/// Trait (or inherent `impl` type) → the functions of that impl, each with its printed body.
fn impls(code: &str) -> BTreeMap<String, BTreeMap<String, String>> {
    let file: syn::File = syn::parse_str(code).unwrap();
    let mut out: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for item in file.items {
        if let syn::Item::Impl(imp) = item {
            let self_ty = &imp.self_ty;
            let key = match &imp.trait_ {
                Some((path, _)) => {
                    let last = path.segments.last().unwrap();
                    format!("{} for {}", last.ident, quote::quote!(#self_ty))
                }
                None => quote::quote!(#self_ty).to_string(),
            };
            let fns = out.entry(key).or_default();
            for it in &imp.items {
                match it {
                    syn::ImplItem::Fn(f) => {
                        let b = &f.block;
                        let body = unnumbered(&quote::quote!(#b).to_string());
                        fns.insert(f.sig.ident.to_string(), body);
                    }
                    syn::ImplItem::Const(c) => {
                        let e = &c.expr;
                        fns.insert(c.ident.to_string(), quote::quote!(#e).to_string());
                    }
                    _ => {}
                }
            }
        }
    }
    out
}

/// The body with `prepared [k]` written `prepared [_]`: which parameter-time values exist (and
/// so their numbering) depends on what is selected, the call-time code does not.
fn unnumbered(body: &str) -> String {
    let mut out = String::with_capacity(body.len());
    let mut rest = body;
    while let Some(i) = rest.find("prepared [") {
        let (head, tail) = rest.split_at(i + "prepared [".len());
        out.push_str(head);
        let digits = tail.chars().take_while(char::is_ascii_digit).count();
        out.push_str(if digits > 0 { "_" } else { "" });
        rest = &tail[digits..];
    }
    out.push_str(rest);
    out
}

fn traits(code: &str) -> Vec<String> {
    impls(code)
        .into_keys()
        .filter_map(|k| k.split_once(" for ").map(|(t, _)| t.to_string()))
        .collect()
}

#[test]
fn every_group_listed_is_the_default_output_byte_for_byte() {
    let src = bundled("puma560");
    let full = gen(&src, None, &[]).unwrap();
    let groups: Vec<&str> = iqv_compiler::model::select::GROUPS
        .iter()
        .map(|(g, _)| *g)
        .filter(|g| !iqv_compiler::model::select::OPT_IN.contains(g))
        .collect();
    assert_eq!(gen(&src, Some(&groups), &[]).unwrap().code, full.code);
    let listed = src.replacen(
        "\nlinks:",
        &format!("\ngenerate: [{}]\nlinks:", groups.join(", ")),
        1,
    );
    assert_eq!(gen(&listed, None, &[]).unwrap().code, full.code);
    // Skipping nothing that exists (a closed chain's constraints) changes nothing either.
    assert_eq!(gen(&src, None, &["constraints"]).unwrap().code, full.code);
}

#[test]
fn a_selection_emits_exactly_the_selected_items_with_unchanged_bodies() {
    let src = bundled("puma560");
    let full_gen = gen(&src, None, &[]).unwrap();
    let full = impls(&full_gen.code);
    let g = gen(&src, Some(&["dynamics", "frame:link6"]), &[]).unwrap();
    let sel = impls(&g.code);
    assert_eq!(
        traits(&g.code),
        [
            "Default",
            "Default",
            "Dynamics",
            // Empty (the numeric default): `forward_dynamics` was not selected.
            "ForwardDynamics",
            "FrameKinematics",
            "Mechanism"
        ],
        "{:?}",
        sel.keys()
    );
    let dynamics = &sel["Dynamics for Puma560"];
    assert_eq!(dynamics, &full["Dynamics for Puma560"]);
    assert!(sel["ForwardDynamics for Puma560"].is_empty());
    assert!(full["ForwardDynamics for Puma560"].contains_key("forward_dynamics_into"));
    let fd = gen(&src, Some(&["dynamics", "forward_dynamics"]), &[]).unwrap();
    assert_eq!(
        impls(&fd.code)["ForwardDynamics for Puma560"],
        full["ForwardDynamics for Puma560"]
    );
    // `M⁻¹` is a group of its own: left out with `forward_dynamics` alone; alone, it comes
    // with the numeric-default `ForwardDynamics` and the full output's body.
    let m_inv = |code: &str| {
        impls(code)["Puma560"]
            .get("inverse_mass_matrix_into")
            .cloned()
    };
    assert!(m_inv(&full_gen.code).is_some());
    assert_eq!(m_inv(&fd.code), None);
    let inv = gen(&src, Some(&["dynamics", "inverse_mass_matrix"]), &[]).unwrap();
    assert!(impls(&inv.code)["ForwardDynamics for Puma560"].is_empty());
    assert_eq!(m_inv(&inv.code), m_inv(&full_gen.code));
    assert!(!dynamics.contains_key("coriolis_matrix_into"));
    let frames = &sel["FrameKinematics for Puma560"];
    assert_eq!(frames["FRAMES"], "& [\"link6\"]");
    // Frame 0 of the selection is the full output's frame 5.
    let pose = &frames["frame_pose_into"];
    assert!(pose.contains("0 =>") && !pose.contains("1 =>"), "{pose}");
    // The task accessor and task structs are gone with the tasks.
    assert!(!g.code.contains("TaskMap"), "tasks were not selected");
    let names: Vec<&str> = g.stats.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "prepare",
            "mass_matrix",
            "coriolis_vector",
            "gravity",
            "friction",
            "inverse_dynamics",
            "kinetic_energy",
            "potential_energy"
        ]
    );
    // The same call-time counts as in the full output (the parameter-time `prepare` holds only
    // what the selected functions read).
    let full_stats = gen(&src, None, &[]).unwrap().stats;
    for (n, s) in g.stats.iter().filter(|(n, _)| n != "prepare") {
        assert_eq!(
            Some(s),
            full_stats.iter().find(|f| &f.0 == n).map(|f| &f.1),
            "{n}"
        );
    }
}

#[test]
fn skip_removes_one_trait_and_keeps_the_rest() {
    let src = bundled("panda");
    let full = gen(&src, None, &[]).unwrap();
    let g = gen(
        &src,
        None,
        &["coriolis_matrix", "factorizations", "task:flange"],
    )
    .unwrap();
    let (f, s) = (impls(&full.code), impls(&g.code));
    assert!(f.contains_key("CoriolisMatrix for Panda"));
    assert!(!s.contains_key("CoriolisMatrix for Panda"));
    assert!(!s.contains_key("Factorizations for Panda"));
    assert!(!g.code.contains("PandaFlange"));
    for k in [
        "Dynamics for Panda",
        "MassMatrixDot for Panda",
        "FrameKinematics for Panda",
    ] {
        assert_eq!(s[k], f[k], "{k}");
    }
    // C, the kernels and a task are most of it (5549 of 10555 lines left since `M⁻¹`, which
    // stays, joined the forward dynamics).
    assert!(g.code.lines().count() < full.code.lines().count() * 11 / 20);
}

#[test]
fn the_model_list_and_the_options_combine() {
    let src = bundled("puma560").replacen(
        "\nlinks:",
        "\ngenerate: [dynamics, coriolis_matrix, frames]\nlinks:",
        1,
    );
    let g = gen(&src, None, &["frames"]).unwrap();
    assert_eq!(
        traits(&g.code),
        [
            "CoriolisMatrix",
            "Default",
            "Default",
            "Dynamics",
            "ForwardDynamics",
            "Mechanism"
        ]
    );
    // `only` replaces the model's list.
    let g = gen(&src, Some(&["mass_matrix_dot"]), &[]).unwrap();
    assert_eq!(
        traits(&g.code),
        ["Default", "Default", "MassMatrixDot", "Mechanism"]
    );
    // Nothing but the parameter struct and `Mechanism`: still a valid module.
    let g = gen(&src, Some(&[]), &[]).unwrap();
    assert_eq!(traits(&g.code), ["Default", "Default", "Mechanism"]);
}

#[test]
fn unknown_names_in_the_options_are_diagnosed_with_the_closest_name() {
    let src = bundled("puma560");
    let cases: &[(&[&str], &[&str], &str)] = &[
        (&["dynamcs"], &[], "did you mean `dynamics`?"),
        (&["mass_matrix"], &[], "`mass_matrix` is part of `dynamics`"),
        (&["frame:link7"], &[], "did you mean `frame:link1`?"),
        (&["link6"], &[], "selected as `frame:link6`"),
        (&["flange"], &[], "selected as `task:flange`"),
        (
            &["dynamics"],
            &["task:flang"],
            "did you mean `task:flange`?",
        ),
    ];
    for (only, skip, hint) in cases {
        let e = gen(&src, Some(only), skip).unwrap_err();
        let d = &e.reports()[0].diagnostics;
        assert!(
            d.iter()
                .any(|d| d.code == "E0101" && d.help.as_deref().is_some_and(|h| h.contains(hint))),
            "{only:?} {skip:?}: {e}"
        );
    }
}

#[test]
fn a_mechanism_selects_its_constraints() {
    let src = bundled("slider_crank");
    let full = gen(&src, None, &[]).unwrap();
    let g = gen(&src, Some(&["dynamics", "constraints"]), &[]).unwrap();
    let (f, s) = (impls(&full.code), impls(&g.code));
    for (k, v) in &s {
        if k.starts_with("Constraints") || k.starts_with("Reduced") || k.starts_with("Dynamics") {
            assert_eq!(Some(v), f.get(k), "{k}");
        }
    }
    assert!(
        s.keys().any(|k| k.starts_with("ReducedDynamics")),
        "{:?}",
        s.keys()
    );
    let g = gen(&src, Some(&["dynamics"]), &[]).unwrap();
    assert!(!g.code.contains("Constraints<"));
}

/// Selected subsets compile; a controller bound on `CoriolisMatrix` does not compile against a
/// model generated without it, and fails on that trait bound.
#[test]
fn selections_compile_and_missing_traits_fail_on_the_bound() {
    let puma = bundled("puma560");
    let panda = bundled("panda");
    let mut units = Vec::new();
    for (src, only, skip) in [
        (&puma, Some(&["dynamics", "frame:link6"][..]), &[][..]),
        (&panda, None, &["coriolis_matrix", "frames"][..]),
        (
            &panda,
            Some(&["task:flange", "factorizations"][..]),
            &[][..],
        ),
        (&puma, Some(&[][..]), &[][..]),
    ] {
        let g = gen(src, only, skip).unwrap();
        units.push(Unit {
            module: g.module,
            code: g.code,
        });
    }
    let g = gen(&puma, None, &["coriolis_matrix"]).unwrap();
    units.push(Unit {
        module: g.module,
        code: g.code
            + "\nfn needs_c<M: CoriolisMatrix<6>>(_: &M) {}\n\
               pub fn uses_c() { needs_c(&Puma560::default()); }\n",
    });
    let dir = batch::target_root().join("invariant-batch/select");
    let outcome = Batch::new(dir, "iqv-select-check").check(&units);
    assert!(
        outcome.unattributed.is_empty(),
        "{:?}",
        outcome.unattributed
    );
    let blamed: Vec<usize> = outcome.failures.iter().map(|f| f.unit).collect();
    assert!(
        blamed.iter().all(|u| *u == 4) && blamed.contains(&4),
        "{:#?}",
        outcome.failures
    );
    let errors = outcome.failures.iter().flat_map(|f| &f.errors);
    assert!(
        errors
            .clone()
            .any(|e| e.contains("E0277") && e.contains("CoriolisMatrix")),
        "{:#?}",
        outcome.failures
    );
}

#[test]
fn a_named_frame_is_selected_and_targeted_by_name() {
    let src = "name: arm\n\
               joints:\n  - { name: q1, type: revolute, dh: { a: 1 } }\n\
               links:\n  - { name: l1, joint: q1, mass: 1, com: [-0.5, 0, 0], inertia: { xx: 0.1, yy: 0.1, zz: 0.1 } }\n\
               frames:\n  - { name: tool, link: l1, origin: { xyz: [0.1, 0, 0], rpy: [0, 0, 0.5] } }\n\
               tasks:\n  tip: { link: tool, point: [0.2, 0, 0], coordinates: [x, y] }\n";
    let full = gen(src, None, &[]).unwrap();
    assert!(full
        .code
        .contains(r#"const FRAMES: &'static [&'static str] = &["l1", "tool"];"#));
    assert!(full.code.contains("Task `tip` on frame `tool`"));
    let only = gen(src, Some(&["frame:tool"]), &[]).unwrap();
    assert!(only
        .code
        .contains(r#"const FRAMES: &'static [&'static str] = &["tool"];"#));
    let e = gen(src, Some(&["frame:tol"]), &[]).unwrap_err();
    assert!(e.to_string().contains("did you mean `frame:tool`?"), "{e}");
}
