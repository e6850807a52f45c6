//! Snapshot review of the generator's output: the emitted module of a small fixture (run-time
//! and baked parameters) and the operation counts of every bundled model. A compiler change
//! shows up here as a diff to read with `cargo insta review`.

use iqv_compiler::{emit::stats, generate, generate_str, GenerateOptions};
use std::fmt::Write;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

#[test]
fn emitted_module_of_the_tiny_fixture() {
    let src = include_str!("fixtures/ok/tiny.yaml");
    let opts = GenerateOptions {
        regenerate: Some("cargo insta review".into()),
        ..GenerateOptions::default()
    };
    let g = generate_str("fixtures/ok/tiny.yaml", src, &opts).unwrap();
    insta::assert_snapshot!("tiny_runtime_parameters", g.code);
    let baked = generate_str(
        "fixtures/ok/tiny.yaml",
        src,
        &GenerateOptions {
            bake_parameters: true,
            ..opts
        },
    )
    .unwrap();
    insta::assert_snapshot!("tiny_baked_parameters", baked.code);
}

/// Mimic joints (issue 13): two coordinates, the right finger's joint `−q_left + 0.002` in the
/// bodies and reduced out of every joint-level quantity.
#[test]
fn emitted_module_of_the_mimic_fixture() {
    let src = include_str!("fixtures/ok/tiny_mimic.yaml");
    let opts = GenerateOptions {
        regenerate: Some("cargo insta review".into()),
        ..GenerateOptions::default()
    };
    let g = generate_str("fixtures/ok/tiny_mimic.yaml", src, &opts).unwrap();
    assert_eq!(g.dof, 2);
    assert!(g
        .code
        .contains(r#"JOINT_NAMES: [&'static str; 2] = ["wrist", "left"]"#));
    insta::assert_snapshot!("tiny_mimic_runtime_parameters", g.code);
}

#[test]
fn generation_is_deterministic() {
    let src = std::fs::read_to_string(root().join("models/puma560.yaml")).unwrap();
    let a = generate_str("models/puma560.yaml", &src, &GenerateOptions::default()).unwrap();
    let b = generate_str("models/puma560.yaml", &src, &GenerateOptions::default()).unwrap();
    assert_eq!(a.code, b.code);
    assert!(
        !a.code.contains(env!("CARGO_MANIFEST_DIR")),
        "absolute path leaked into the output"
    );
    for banned in [
        "unwrap", "panic!", "expect(", "Vec<", "vec!", "Box", "unsafe",
    ] {
        assert!(
            !a.code.contains(banned),
            "generated code contains `{banned}`"
        );
    }
}

#[test]
fn operation_counts_of_bundled_models() {
    let mut table = String::new();
    for path in iqv_compiler::regenerate::model_files(root()).unwrap() {
        let g = generate(&path, &GenerateOptions::default()).unwrap();
        writeln!(table, "{} ({} DOF)", g.module, g.dof).unwrap();
        writeln!(table, "  {:<22}{}", "function", stats::HEADER).unwrap();
        for (f, s) in &g.stats {
            writeln!(table, "  {f:<22}{s}").unwrap();
        }
    }
    insta::assert_snapshot!("bundled_model_op_counts", table);
}

/// The issue 10 targets (add + mul + 2·fma, what `iqv stats` sums): PUMA 560 `τ` with baked
/// parameters ≤ 340 (347 before constant scaling), `C` with run-time parameters ≤ 1200 (1213
/// before shared factor pairs).
#[test]
fn puma560_operation_count_targets() {
    let path = root().join("models/puma560.yaml");
    let count = |bake: bool, f: &str| {
        let opts = GenerateOptions {
            bake_parameters: bake,
            ..Default::default()
        };
        let g = generate(&path, &opts).unwrap();
        let (_, s) = g.stats.iter().find(|(n, _)| n == f).unwrap();
        s.arithmetic()
    };
    let tau = count(true, "inverse_dynamics");
    let c = count(false, "coriolis_matrix");
    assert!(tau <= 340, "baked inverse_dynamics: {tau}");
    assert!(c <= 1200, "run-time coriolis_matrix: {c}");
}

#[test]
fn operation_counts_grow_polynomially() {
    // M is O(n²) by CRBA, τ O(n) by Newton–Euler, C O(n³) by Christoffel symbols. Check the
    // growth exponent between 6 and 12 joints stays at or below those orders (+ slack).
    let count = |n: usize, f: &str| {
        let g = generate_str(
            "c.yaml",
            &iqv_compiler::synthetic::chain_yaml(n),
            &GenerateOptions::default(),
        )
        .unwrap();
        g.stats.iter().find(|s| s.0 == f).unwrap().1.arithmetic() as f64
    };
    for (f, order) in [
        ("mass_matrix", 2.0),
        ("inverse_dynamics", 1.0),
        ("coriolis_matrix", 3.0),
    ] {
        let exponent = (count(12, f) / count(6, f)).ln() / 2f64.ln();
        assert!(exponent <= order + 0.35, "{f}: grows like n^{exponent:.2}");
    }
}
