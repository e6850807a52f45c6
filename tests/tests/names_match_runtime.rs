//! The compiler's name rules (`iqv_compiler::model::names`) list, by hand, what the generated
//! code imports from the runtime's `codegen` facade and which methods a generated model type
//! has. The compiler may not depend on the runtime, so this test reads the runtime's source and
//! fails when the runtime grows a name the lists do not know (a model struct or a task method
//! of that name would then shadow or clash with it in the generated code).

use iqv_compiler::model::names::{MODEL_METHODS, SHADOWED};
use iqv_tests::workspace_root;

fn runtime_source(file: &str) -> String {
    std::fs::read_to_string(workspace_root().join("runtime/src").join(file))
        .unwrap_or_else(|e| panic!("read runtime/src/{file}: {e}"))
}

/// The names `pub use a::b::{X, Y};` and `pub use a::b::Z;` items export, then those of
/// `pub fn name(` items.
fn exported_names(src: &str) -> Vec<String> {
    let mut names = Vec::new();
    for item in src.split("pub use ").skip(1) {
        let item = &item[..item.find(';').expect("a `pub use` ends with `;`")];
        let list = match (item.find('{'), item.rfind('}')) {
            (Some(a), Some(b)) => &item[a + 1..b],
            _ => item.rsplit("::").next().unwrap_or(item),
        };
        names.extend(
            list.split(',')
                .map(str::trim)
                .filter(|n| !n.is_empty())
                .map(String::from),
        );
    }
    for item in src.split("\npub fn ").skip(1) {
        let ident: String = item
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        names.push(ident);
    }
    names
}

/// The method names declared in `pub trait <name>`'s body (required and provided).
fn trait_methods(src: &str, name: &str) -> Vec<String> {
    let start = src
        .find(&format!("pub trait {name}"))
        .unwrap_or_else(|| panic!("trait {name} not found"));
    let open = start + src[start..].find('{').expect("a trait body");
    let mut depth = 0usize;
    let mut end = open;
    for (i, c) in src[open..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    end = open + i;
                    break;
                }
            }
            _ => {}
        }
    }
    src[open..end]
        .split("fn ")
        .skip(1)
        .filter_map(|rest| {
            let ident: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            (!ident.is_empty()).then_some(ident)
        })
        .collect()
}

#[test]
fn every_facade_export_is_a_shadowed_name() {
    let exported = exported_names(&runtime_source("codegen.rs"));
    assert!(exported.len() > 20, "parsed only {exported:?}");
    let missing: Vec<&String> = exported
        .iter()
        .filter(|n| !SHADOWED.contains(&n.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "runtime/src/codegen.rs exports {missing:?}, which model/names.rs SHADOWED does not list"
    );
}

/// Single-precision code imports `codegen_f32` instead of `codegen`: a name only one of them
/// has would compile in one scalar and not the other, or escape `SHADOWED`.
#[test]
fn both_facades_export_the_same_names() {
    let mut f64_names = exported_names(&runtime_source("codegen.rs"));
    let mut f32_names = exported_names(&runtime_source("codegen_f32.rs"));
    f64_names.sort();
    f32_names.sort();
    assert!(f32_names.len() > 20, "parsed only {f32_names:?}");
    assert_eq!(
        f64_names, f32_names,
        "codegen.rs and codegen_f32.rs export different names"
    );
}

#[test]
fn every_trait_method_of_a_generated_model_is_known() {
    // The traits implemented by the model type itself. `Mechanism` has only associated
    // constants (upper case, never a user name); `TaskMap` is implemented by the task structs,
    // which carry no user-named methods.
    let traits = [
        ("model.rs", "Dynamics"),
        ("model.rs", "MassMatrixDot"),
        ("model.rs", "CoriolisMatrix"),
        ("factor.rs", "Factorizations"),
        ("kinematics.rs", "FrameKinematics"),
        ("constrained.rs", "Constraints"),
        ("constrained.rs", "ReducedMap"),
        ("constrained.rs", "ReducedDynamics"),
        ("regressor.rs", "StandardRegressor"),
        ("regressor.rs", "BaseRegressor"),
    ];
    let mut missing = Vec::new();
    for (file, name) in traits {
        let methods = trait_methods(&runtime_source(file), name);
        assert!(!methods.is_empty(), "no methods parsed for {name}");
        missing.extend(
            methods
                .into_iter()
                .filter(|m| !MODEL_METHODS.contains(&m.as_str()))
                .map(|m| format!("{name}::{m}")),
        );
    }
    assert!(
        missing.is_empty(),
        "the runtime traits have methods {missing:?}, which model/names.rs MODEL_METHODS does not list"
    );
}

#[test]
fn the_parsers_of_this_test_find_what_they_should() {
    // The helpers above decide the verdicts, so they get a check of their own.
    let src = "pub use a::{X, Y,\n  Z};\npub use b::W;\npub fn k_2(x: f64) {}\npub trait T<const N: usize>: U {\n    fn f(&self) {}\n    fn g_into(&self, x: &mut [f64]) { if true { } }\n}\npub trait V { fn h(); }";
    assert_eq!(exported_names(src), ["X", "Y", "Z", "W", "k_2"]);
    assert_eq!(trait_methods(src, "T"), ["f", "g_into"]);
    assert_eq!(trait_methods(src, "V"), ["h"]);
}
