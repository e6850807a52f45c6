//! Issue 11, generation and names: every model `check_str` accepts generates, and its output
//! has unique item names that are identifiers in every edition and no untyped literal bound
//! where a method is called on it; every model it rejects gets located diagnostics.
//! (A separate test compiles accepted models with rustc.)

use iqv_compiler::model::names::{self, KEYWORDS};
use iqv_compiler::{check_str, generate_str, Error, GenerateOptions};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::collections::BTreeMap;

/// Names drawn into models: keywords of every edition, leading underscores, CamelCase
/// collisions, unicode, crate and facade names, generated item names, suffix collisions.
fn awkward() -> Vec<String> {
    let mut v: Vec<String> = KEYWORDS.iter().map(|s| s.to_string()).collect();
    v.extend(
        [
            "_",
            "__",
            "_1",
            "_a",
            "a_",
            "a_1",
            "a1",
            "a__1",
            "a_1_",
            "A",
            "aB",
            "é",
            "ä_b",
            "1a",
            "a-b",
            "a b",
            "",
            "new",
            "params",
            "mass_matrix_into",
            "constraint",
            "gravity",
            "clone",
            "default",
            "result",
            "option",
            "s_vector",
            "s_matrix",
            "ldlt",
            "dynamics",
            "core",
            "std",
            "iqv_runtime",
            "self_",
            "x",
            "x_rate",
            "y",
            "tip",
            "arm",
            "m1",
            "theta",
            "theta_dot",
            "union",
            "raw",
            "safe",
            "pi",
            "arm_params",
            "tip_rate",
        ]
        .map(String::from),
    );
    v
}

/// A YAML double-quoted scalar.
fn yq(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out + "\""
}

fn tree_model(model: &str, param: &str, tasks: &[String], doc: &str) -> String {
    let (model, doc, param) = (yq(model), yq(doc), yq(param));
    let mut s = format!(
        "name: {model}\ndoc: {doc}\nparameters: {{ {param}: 1.0 }}\njoints:\n  - {{ name: q1, type: revolute, dh: {{ a: 1 }} }}\nlinks:\n  - {{ name: l1, joint: q1, mass: 1.0, com: [-0.5, 0, 0], inertia: {{ xx: 0.1, yy: 0.1, zz: 0.1 }} }}\n"
    );
    if !tasks.is_empty() {
        s.push_str("tasks:\n");
        for t in tasks {
            s.push_str(&format!(
                "  {}: {{ link: l1, coordinates: [x, y] }}\n",
                yq(t)
            ));
        }
    }
    s
}

fn mechanism_model(model: &str, coords: [&str; 2], outputs: &[String]) -> String {
    let [a, b] = coords;
    let (model, qa, qb) = (yq(model), yq(a), yq(b));
    let mut s = format!(
        "name: {model}\ncoordinates: [{qa}, {qb}]\nindependent: [{qa}]\nconstraints:\n  - \"{b} - 0.5*sin({a})\"\nbodies:\n  - {{ name: c, pose: {{ x: 0, y: 0, angle: {qa} }}, mass: 1.0, inertia: 0.1 }}\n  - {{ name: d, pose: {{ x: {qb}, y: 0, angle: 0 }}, mass: 1.0 }}\nforces:\n  - {{ name: f, body: d, force: [\"-{b}_dot\", 0] }}\n"
    );
    if !outputs.is_empty() {
        s.push_str("outputs:\n");
        for o in outputs {
            s.push_str(&format!("  {}: {qa}\n", yq(o)));
        }
    }
    s
}

/// Every diagnostic of a rejection has a code, a location and (for name errors) a hint.
fn assert_located(src: &str, err: &Error) {
    for r in err.reports() {
        for d in &r.diagnostics {
            assert_ne!(d.code, "E0049", "internal compiler error for\n{src}\n{err}");
            if d.code == "E0001" || d.code == "E0002" {
                continue; // YAML-level (the drawn name broke the file), other stages' concern
            }
            assert!(
                d.location.is_some(),
                "unlocated {}: {}\n{src}",
                d.code,
                d.message
            );
            if matches!(d.code, "E0041" | "E0080" | "E0062" | "E0082") {
                assert!(d.help.is_some(), "no hint for {}\n{src}", d.message);
            }
        }
    }
}

/// Item names of the generated file: unique per scope, identifiers in every edition.
fn assert_items(code: &str, src: &str) {
    let file: syn::File = syn::parse_str(code).unwrap_or_else(|e| panic!("{e}\n{src}"));
    let mut types = Vec::new();
    let mut methods: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let check = |id: &syn::Ident| {
        let s = id.to_string();
        assert!(
            !KEYWORDS.contains(&s.as_str()),
            "keyword `{s}` used as a name\n{src}"
        );
    };
    for item in &file.items {
        match item {
            syn::Item::Struct(st) => {
                check(&st.ident);
                types.push(st.ident.to_string());
                let mut fields = Vec::new();
                for f in &st.fields {
                    if let Some(id) = &f.ident {
                        check(id);
                        fields.push(id.to_string());
                    }
                }
                let n = fields.len();
                fields.sort();
                fields.dedup();
                assert_eq!(n, fields.len(), "duplicate field\n{src}");
            }
            syn::Item::Impl(imp) if imp.trait_.is_none() => {
                let syn::Type::Path(p) = &*imp.self_ty else {
                    continue;
                };
                let ty = p.path.segments.last().unwrap().ident.to_string();
                for it in &imp.items {
                    if let syn::ImplItem::Fn(f) = it {
                        check(&f.sig.ident);
                        methods
                            .entry(ty.clone())
                            .or_default()
                            .push(f.sig.ident.to_string());
                    }
                }
            }
            _ => {}
        }
    }
    let n = types.len();
    let mut sorted = types.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(n, sorted.len(), "duplicate struct in {types:?}\n{src}");
    for t in &types {
        assert!(
            !names::SHADOWED.contains(&t.as_str()),
            "struct `{t}` shadows\n{src}"
        );
    }
    for (ty, ms) in methods {
        let mut sorted = ms.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(
            ms.len(),
            sorted.len(),
            "duplicate method of {ty}: {ms:?}\n{src}"
        );
    }
}

/// No `let` binds an untyped float literal (rustc E0689 when a method is called on it).
fn assert_no_untyped_literal_lets(code: &str, src: &str) {
    for line in code.lines().map(str::trim) {
        let Some(rest) = line.strip_prefix("let ") else {
            continue;
        };
        let Some((lhs, rhs)) = rest.split_once(" = ") else {
            continue;
        };
        if lhs.contains(':') {
            continue;
        }
        let literal = |t: &str| {
            let t = t.trim().trim_start_matches('-');
            t.parse::<f64>().is_ok() && !t.is_empty()
        };
        let rhs = rhs.trim_end_matches(';');
        // A call of a facade function (`mul_add(0.25, t0, 1.0)`) has a typed result.
        if rhs.split_once('(').is_some_and(|(f, _)| {
            !f.is_empty() && f.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        }) {
            continue;
        }
        let parts: Vec<&str> = rhs
            .trim_start_matches('(')
            .trim_end_matches(')')
            .split(", ")
            .collect();
        assert!(
            !parts.iter().any(|p| literal(p)),
            "untyped literal: `{line}`\n{src}"
        );
    }
}

fn runner(cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]),
    )
}

/// Accepted ⇒ generates with unique items; rejected ⇒ located diagnostics with hints.
fn accepted_generates(src: &str) -> bool {
    match check_str("m.yaml", src) {
        Ok(_) => {
            let g = generate_str("m.yaml", src, &GenerateOptions::default())
                .unwrap_or_else(|e| panic!("check accepted, generate failed:\n{e}\n{src}"));
            assert_items(&g.code, src);
            assert_no_untyped_literal_lets(&g.code, src);
            true
        }
        Err(e) => {
            assert_located(src, &e);
            false
        }
    }
}

#[test]
fn awkward_names_are_rejected_or_generate_unique_items() {
    // A third of the draws from plain names (so whole models get accepted and generated), a
    // third from identifiers that clash with generated items or each other, a third awkward.
    let plain = [
        "arm",
        "tip",
        "base_frame",
        "m1",
        "l_2",
        "b_c",
        "union",
        "gen_",
    ]
    .map(String::from);
    let clashing = [
        "a_1",
        "a1",
        "a__1",
        "new",
        "params",
        "x",
        "x_rate",
        "tip_rate",
        "mass_matrix_into",
        "constraint",
        "result",
        "option",
        "s_vector",
        "ldlt",
        "default",
        "iqv_runtime",
        "core",
        "self_",
        "arm_params",
    ]
    .map(String::from);
    let name = prop_oneof![
        proptest::sample::select(plain.to_vec()),
        proptest::sample::select(clashing.to_vec()),
        proptest::sample::select(awkward())
    ];
    let tasks = proptest::collection::vec(name.clone(), 0..4);
    let doc = proptest::sample::select(vec![
        "plain".to_string(),
        "bare\rcarriage return".to_string(),
        "crlf\r\nline".to_string(),
        "nul \u{0} and escape \u{1b}[0m".to_string(),
        "quote \" and */ and \\".to_string(),
    ]);
    let accepted = std::cell::Cell::new(0);
    runner(160)
        .run(
            &(name.clone(), name.clone(), tasks.clone(), doc, tasks),
            |(model, param, tasks, doc, outputs)| {
                if accepted_generates(&tree_model(&model, &param, &tasks, &doc)) {
                    accepted.set(accepted.get() + 1);
                }
                let coords = [param.as_str(), "theta"];
                if coords[0] != coords[1] {
                    accepted_generates(&mechanism_model(&model, coords, &outputs));
                }
                Ok(())
            },
        )
        .unwrap();
    // The pool has usable names: some draws must be accepted (or the test checks nothing).
    assert!(accepted.get() > 5, "only {} accepted", accepted.get());
}

#[test]
fn the_issue_cases_are_rejected_with_a_hint() {
    let t = |tasks: &[&str]| {
        tree_model(
            "arm",
            "m",
            &tasks.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
            "d",
        )
    };
    let cases = [
        (t(&["a_1", "a1"]), "E0080"),
        (t(&["params"]), "E0080"),
        (t(&["new"]), "E0080"),
        (t(&["__"]), "E0041"),
        (tree_model("arm", "gen", &[], "d"), "E0041"),
        (tree_model("gen", "m", &[], "d"), "E0041"),
        (tree_model("iqv_runtime", "m", &[], "d"), "E0041"),
        (tree_model("_1", "m", &[], "d"), "E0041"),
        (tree_model("__", "m", &[], "d"), "E0041"),
        (
            mechanism_model("crank", ["a", "b"], &["new".into()]),
            "E0080",
        ),
        (
            mechanism_model("crank", ["a", "b"], &["x".into(), "x_rate".into()]),
            "E0080",
        ),
        (mechanism_model("crank", ["a", "a_dot"], &[]), "E0082"),
    ];
    for (src, code) in cases {
        let e = check_str("m.yaml", &src).expect_err(&src);
        assert_located(&src, &e);
        let d = e.reports()[0].diagnostics.iter().find(|d| d.code == code);
        let d = d.unwrap_or_else(|| panic!("no {code}:\n{e}"));
        // The hint's name is itself accepted in that role.
        let hint = d.help.as_deref().unwrap();
        let suggested = hint.rsplit('`').nth(1).unwrap();
        assert!(names::snake_problem(suggested).is_none(), "{hint}");
    }
    // A bare carriage return in the doc is a line break, not broken output.
    let src = tree_model("arm", "m", &[], "a\rb");
    assert!(accepted_generates(&src));
}

/// Degenerate values: massless joints, zero masses, constant pivots, constraints that fold.
fn degenerate_tree(links: &[(bool, &str, &str)], bake: bool) -> (String, GenerateOptions) {
    let mut s = String::from("name: deg\nparameters: { m: 1.0, z: 0.0 }\njoints:\n");
    for i in 0..links.len() {
        s.push_str(&format!(
            "  - {{ name: q{i}, type: {}, dh: {{ a: 0.5 }} }}\n",
            if i % 2 == 0 { "revolute" } else { "prismatic" }
        ));
    }
    s.push_str("links:\n");
    for (i, (present, mass, inertia)) in links.iter().enumerate() {
        if *present {
            s.push_str(&format!(
                "  - {{ name: l{i}, joint: q{i}, mass: {mass}, com: [-0.25, 0, 0], inertia: {{ xx: {inertia}, yy: {inertia}, zz: {inertia} }} }}\n"
            ));
        }
    }
    (
        s,
        GenerateOptions {
            bake_parameters: bake,
            ..Default::default()
        },
    )
}

#[test]
fn constant_checks_fold_or_are_diagnosed() {
    let link = (
        any::<bool>(),
        proptest::sample::select(vec!["0", "1", "m", "z"]),
        proptest::sample::select(vec!["0", "0.1", "m"]),
    );
    let outcomes = std::cell::Cell::new([0usize; 2]);
    runner(96)
        .run(
            &(proptest::collection::vec(link, 1..4), any::<bool>()),
            |(links, bake)| {
                let links: Vec<(bool, &str, &str)> =
                    links.iter().map(|(p, m, i)| (*p, *m, *i)).collect();
                let (src, opts) = degenerate_tree(&links, bake);
                match generate_str("deg.yaml", &src, &opts) {
                    Ok(g) => {
                        outcomes.set([outcomes.get()[0] + 1, outcomes.get()[1]]);
                        assert_no_untyped_literal_lets(&g.code, &src);
                        syn::parse_str::<syn::File>(&g.code).unwrap();
                    }
                    Err(e) => {
                        outcomes.set([outcomes.get()[0], outcomes.get()[1] + 1]);
                        assert_located(&src, &e);
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    let [ok, rejected] = outcomes.get();
    assert!(
        ok > 0 && rejected > 0,
        "{ok} generated, {rejected} rejected"
    );

    let constraint = proptest::sample::select(vec![
        "b - a",
        "b",
        "a - 1",
        "cos(b) - 2",
        "cos(b) - 0.5",
        "b*0",
        "sin(b) + cos(b)",
        "1 + 0*b",
    ]);
    runner(48)
        .run(&(constraint, any::<bool>(), any::<bool>()), |(c, massless, bake)| {
            let src = format!(
                "name: mech\ncoordinates: [a, b]\nindependent: [a]\nconstraints: [\"{c}\"]\nbodies:\n  - {{ name: c, pose: {{ x: 0, y: 0, angle: a }}, mass: 1.0, inertia: 0.1 }}\n{}",
                if massless { "" } else { "  - { name: d, pose: { x: b, y: 0, angle: b }, mass: 1.0, inertia: 0.1 }\n" }
            );
            let opts = GenerateOptions { bake_parameters: bake, ..Default::default() };
            match generate_str("mech.yaml", &src, &opts) {
                Ok(g) => {
                    assert_no_untyped_literal_lets(&g.code, &src);
                    syn::parse_str::<syn::File>(&g.code).unwrap();
                    // check and generate agree
                    check_str("mech.yaml", &src).unwrap();
                }
                Err(e) => assert_located(&src, &e),
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn the_issue_degenerate_cases_are_diagnosed_or_fold() {
    // A joint without a link at the tip: M singular for every q (E0042 at the joint).
    let (src, opts) = degenerate_tree(&[(true, "1", "0.1"), (false, "", "")], false);
    let e = generate_str("deg.yaml", &src, &opts).unwrap_err();
    let d = &e.reports()[0].diagnostics[0];
    assert_eq!((d.code, d.path.as_str()), ("E0042", "joints[1]"));
    // Zero mass everywhere (baked: the pivots are the constant 0).
    let (src, opts) = degenerate_tree(&[(true, "0", "0")], true);
    let e = generate_str("deg.yaml", &src, &opts).unwrap_err();
    assert_eq!(e.reports()[0].diagnostics[0].code, "E0042");
    // A massless floating robot: one E0042 for the base (not one per direction), then the joints.
    let hopper = include_str!("fixtures/floating/hopper2.yaml");
    let massless = hopper
        .replace("mass: 2.0", "mass: 0.0")
        .replace("mass: 0.5", "mass: 0.0")
        .replace("mass: 0.3", "mass: 0.0")
        .replace(
            "inertia: { xx: 0.02, yy: 0.02, zz: 0.03 }",
            "inertia: { xx: 0.0, yy: 0.0, zz: 0.0 }",
        )
        .replace(
            "inertia: { xx: 0.002, yy: 0.002, zz: 0.0005 }",
            "inertia: { xx: 0.0, yy: 0.0, zz: 0.0 }",
        )
        .replace(
            "inertia: { xx: 0.001, yy: 0.001, zz: 0.0002 }",
            "inertia: { xx: 0.0, yy: 0.0, zz: 0.0 }",
        );
    assert!(
        !massless.contains("0.02"),
        "the fixture changed: {massless}"
    );
    let e = generate_str("hopper2.yaml", &massless, &GenerateOptions::default()).unwrap_err();
    let paths: Vec<(&str, &str)> = e.reports()[0]
        .diagnostics
        .iter()
        .map(|d| (d.code, d.path.as_str()))
        .collect();
    assert_eq!(
        paths,
        [
            ("E0042", "base"),
            ("E0042", "joints[0]"),
            ("E0042", "joints[1]")
        ],
        "{e}"
    );
    // A closed chain with no constraints: det Φ_p folds to 1, no run-time test is emitted.
    let src = "name: free\ncoordinates: [th]\nindependent: [th]\nbodies:\n  - { name: c, pose: { x: 0, y: 0, angle: th }, mass: 1, inertia: 0.1 }\n";
    let g = generate_str("free.yaml", src, &GenerateOptions::default()).unwrap();
    assert!(!g.code.contains("let (det, scale)"), "{}", g.code);
    // A mechanism coordinate that moves no mass: a warning, and the factorizations of M fail.
    let src = "name: idle\ncoordinates: [a, b]\nindependent: [a]\nconstraints: [\"b - a\"]\nbodies:\n  - { name: c, pose: { x: 0, y: 0, angle: a }, mass: 1, inertia: 0.1 }\n";
    let g = generate_str("idle.yaml", src, &GenerateOptions::default()).unwrap();
    assert_eq!(g.warnings.diagnostics[0].code, "E0042");
    assert!(g.code.contains("Always fails"), "{}", g.code);
}

#[test]
fn parameter_and_size_limits() {
    use iqv_compiler::emit::checks::{MAX_EXPRESSION_TERMS, MAX_FUNCTION_STATEMENTS};
    use iqv_compiler::model::MAX_PARAMETERS;
    // At the limit, all summed into one mass: generates, and no expression is longer than
    // MAX_EXPRESSION_TERMS terms (the sum is split into `let`s).
    let n = MAX_PARAMETERS;
    let params: Vec<String> = (0..n).map(|i| format!("p{i}: 1.0")).collect();
    let sum: Vec<String> = (0..n).map(|i| format!("p{i}")).collect();
    let src = format!(
        "name: many\nparameters: {{ {} }}\njoints:\n  - {{ name: q1, type: revolute, dh: {{ a: 1 }} }}\nlinks:\n  - {{ name: l1, joint: q1, mass: \"{}\", com: [-0.5, 0, 0] }}\n",
        params.join(", "),
        sum.join(" + ")
    );
    let g = generate_str("many.yaml", &src, &GenerateOptions::default()).unwrap();
    let longest = g
        .code
        .split(';')
        .map(|s| s.matches(" + ").count())
        .max()
        .unwrap();
    assert!(longest < MAX_EXPRESSION_TERMS, "{longest}");
    // One more: E0046 with the number and the limit.
    let src = src.replacen("parameters: { ", "parameters: { extra: 1.0, ", 1);
    let e = check_str("many.yaml", &src).unwrap_err();
    let d = &e.reports()[0].diagnostics[0];
    assert_eq!(d.code, "E0046");
    assert!(d.message.contains(&format!("{}", n + 1)) && d.message.contains(&format!("{n}")));
    assert!(d.location.is_some());
    // The statement limit names the function, the count and the limit.
    assert!(iqv_compiler::emit::checks::too_long("f", MAX_FUNCTION_STATEMENTS).is_none());
    let d = iqv_compiler::emit::checks::too_long("mass_matrix_into", MAX_FUNCTION_STATEMENTS + 1)
        .unwrap();
    assert!(
        d.message.contains("mass_matrix_into") && d.help.is_some(),
        "{}",
        d.message
    );
    // E0124 warns past the debug-info depth, naming the largest function and the others.
    use iqv_compiler::emit::checks::{debug_info_depth, DEBUG_INFO_LETS};
    let at = |n: usize| (String::from("f"), n);
    assert!(debug_info_depth(&[at(DEBUG_INFO_LETS), ("g".into(), 10)]).is_none());
    let counts = [
        at(DEBUG_INFO_LETS + 1),
        ("ldlt_from_base_dot_into".into(), 10_123),
        ("g".into(), 10),
    ];
    let d = debug_info_depth(&counts).unwrap();
    assert_eq!(d.code, "E0124");
    assert!(!d.is_error());
    assert!(
        d.message.contains("`ldlt_from_base_dot_into` has 10123")
            && d.message.contains("and 1 other function")
            && d.help
                .as_deref()
                .is_some_and(|h| h.contains("debug = false")),
        "{}",
        d.message
    );
}
