//! Single-precision generation (`--scalar f32`, issue 15): the emitted module of the tiny
//! fixture, constants rounded once, the range check (E0048), the regressor refusal (E0106), and
//! the same operation counts as `f64` for every bundled model.

use iqv_compiler::input::check_str_with;
use iqv_compiler::{generate, generate_str, Error, GenerateOptions, Limits, Scalar, Severity};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn f32_opts(bake: bool) -> GenerateOptions {
    GenerateOptions {
        bake_parameters: bake,
        regenerate: Some("cargo insta review".into()),
        scalar: Scalar::F32,
        ..GenerateOptions::default()
    }
}

/// The codes of the errors (not the warnings).
fn codes(e: &Error) -> Vec<&str> {
    e.reports()
        .iter()
        .flat_map(|r| {
            r.diagnostics
                .iter()
                .filter(|d| d.is_error())
                .map(|d| d.code)
        })
        .collect()
}

#[test]
fn emitted_f32_module_of_the_tiny_fixture() {
    let src = include_str!("fixtures/ok/tiny.yaml");
    let g = generate_str("fixtures/ok/tiny.yaml", src, &f32_opts(false)).unwrap();
    insta::assert_snapshot!("tiny_f32_runtime_parameters", g.code);
    let baked = generate_str("fixtures/ok/tiny.yaml", src, &f32_opts(true)).unwrap();
    insta::assert_snapshot!("tiny_f32_baked", baked.code);
    for code in [&g.code, &baked.code] {
        assert!(code.contains("use ::iqv_runtime::codegen_f32::*;"));
        assert!(code.contains("impl Dynamics<2, f32> for Tiny"));
        // `f64` only in the error values (`value: f64::from(v)`) and the docs.
        for f64_use in ["<f64", ": f64,", "(f64", "-> f64", "[f64"] {
            assert!(!code.contains(f64_use), "`{f64_use}` in the f32 module");
        }
        assert!(code.contains("impl ForwardDynamics<2, f32> for Tiny"));
    }
}

/// A model whose constants show the rounding: `0.1`, the f64 midpoint `1 + 2⁻²⁴` of two f32
/// (ties to even: `1.0`; its f64 decimal `1.0000000596046448` parsed as f32 would give
/// `1.0000001`), `1/3` and a value just above the midpoint (`1.0000001`).
const LITERALS: &str = "\
name: literals
parameters:
  a: 0.1
  b: 1.0000000596046448
  c: 1.0000000596046450
joints:
  - { name: j, type: revolute, origin: { xyz: [0, 0, 0] }, axis: [0, 0, 1] }
links:
  - { name: l, joint: j, mass: 2, com: [0.1, 0, 0], inertia: { xx: 0.01, yy: 0.01, zz: 0.01 } }
friction: { viscous: [0.3333333333333333], coulomb: [1.0000000596046448] }
";

#[test]
fn f32_constants_are_rounded_once_from_the_f64_value() {
    let g = generate_str("literals.yaml", LITERALS, &f32_opts(false)).unwrap();
    let code = &g.code;
    assert!(code.contains("a: 0.1,"), "{code}");
    // Rounded from the f64 midpoint (ties to even), not parsed again from its decimal.
    assert!(code.contains("b: 1.0,"), "{code}");
    assert!(code.contains("c: 1.0000001,"), "{code}");
    assert!(code.contains("0.33333334 * qd[0]"), "{code}");
    assert!(!code.contains("0.3333333333333333"), "{code}");
    assert!(!code.contains("1.0000000596046448"), "{code}");
    // The f64 module keeps the f64 values.
    let g64 = generate_str("literals.yaml", LITERALS, &GenerateOptions::default()).unwrap();
    assert!(g64.code.contains("b: 1.0000000596046448,"));
    assert!(g64.code.contains("0.3333333333333333 * qd[0]"));
}

#[test]
fn a_constant_beyond_f32_range_is_an_error() {
    let src = LITERALS.replace("c: 1.0000000596046450", "c: 1e39");
    let e = generate_str("literals.yaml", &src, &f32_opts(false)).unwrap_err();
    assert_eq!(codes(&e), ["E0048"], "{e}");
    let text = e.to_string();
    assert!(
        text.contains("parameter `c`") && text.contains("1e39"),
        "{text}"
    );
    // Located at the parameter (line 5).
    assert!(text.contains("literals.yaml:5:"), "{text}");
    // Fine in f64.
    generate_str("literals.yaml", &src, &GenerateOptions::default()).unwrap();
    // In a baked constant of the dynamics too (`M = I_zz + m·0.1²`).
    let src = LITERALS.replace("mass: 2", "mass: 1e41");
    let e = check_str_with("literals.yaml", &src, &f32_opts(true), &Limits::default()).unwrap_err();
    assert!(codes(&e).contains(&"E0048"), "{e}");
    assert!(e.to_string().contains("the dynamics"), "{e}");
}

#[test]
fn a_constant_that_underflows_in_f32_is_a_warning() {
    let src = LITERALS.replace("viscous: [0.3333333333333333]", "viscous: [1e-46]");
    let (_, r) = check_str_with("literals.yaml", &src, &f32_opts(false), &Limits::default())
        .expect("a warning, not an error");
    let w: Vec<_> = r.diagnostics.iter().filter(|d| d.code == "E0048").collect();
    assert_eq!(w.len(), 1, "{}", r.render());
    assert_eq!(w[0].severity, Severity::Warning);
    assert!(
        w[0].message.contains("the friction") && w[0].message.contains("which is 0"),
        "{}",
        w[0].message
    );
    // A subnormal result is named as such.
    let src = LITERALS.replace("viscous: [0.3333333333333333]", "viscous: [1e-40]");
    let (_, r) =
        check_str_with("literals.yaml", &src, &f32_opts(false), &Limits::default()).unwrap();
    assert!(r.render().contains("subnormal"), "{}", r.render());
    // No such warning in f64.
    let (_, r) = check_str_with(
        "literals.yaml",
        &src,
        &GenerateOptions::default(),
        &Limits::default(),
    )
    .unwrap();
    assert!(r.diagnostics.iter().all(|d| d.code != "E0048"));
}

/// The regressor in `f32`: the call-time functions in `f32`, the parameter maps in `f64` with
/// `π` and `π_b` rounded once, the physical check at the `f32` tolerance. A floating base's
/// regressor stays refused in `f32` (E0106).
#[test]
fn the_regressor_in_f32() {
    let path = root().join("models/puma560.yaml");
    let code = generate(&path, &f32_opts(false)).unwrap().code;
    for want in [
        "impl StandardRegressor<6, 60, f32> for Puma560",
        "impl BaseRegressor<6, 36, f32> for Puma560",
        "out: &mut SMatrix<f32, 6, 36>",
        "fn standard_parameters_f64(p: &Puma560Params) -> SVector<f64, 60>",
        "standard_parameters_f64(&self.params).map(|x| x as f32)",
        "pub fn base_parameters_of(&self, pi: &SVector<f64, 60>) -> SVector<f64, 36>",
        "f64::from(p.a2)",
        "reproduces_f32(",
        "p.m6 = want5[0] as f32;",
        "qd: &SVector<f32, 6>,\n    ) -> SVector<f32, 36> {",
    ] {
        assert!(code.contains(want), "missing `{want}`");
    }
    // An `f64` body calling math imports the `f64` facade in its own block.
    assert!(code.contains("use ::iqv_runtime::codegen::*;"));
    // Baked, the maps have no parameters to widen.
    let baked = generate(&path, &f32_opts(true)).unwrap().code;
    assert!(baked.contains("impl BaseRegressor<6, 36, f32> for Puma560"));
    assert!(!baked.contains("f64::from(p."));
    // A floating base with the regressor in f32: refused.
    let opts = GenerateOptions {
        only: Some(vec!["regressor".into()]),
        ..f32_opts(false)
    };
    let e = generate(&root().join("models/solo12.yaml"), &opts).unwrap_err();
    let c = codes(&e);
    assert!(c == ["E0106"], "{e}");
}

/// The passes decide on the f64 values, so both scalars emit the same operations. `f32` has no
/// `ForwardDynamics` (compared with it skipped in both); the regressor counts alike too.
#[test]
fn f32_and_f64_have_the_same_operation_counts() {
    for path in iqv_compiler::regenerate::model_files(root()).unwrap() {
        let skip = vec!["forward_dynamics".to_string()];
        let opts = |scalar| GenerateOptions {
            skip: skip.clone(),
            scalar,
            ..GenerateOptions::default()
        };
        let a = generate(&path, &opts(Scalar::F64)).unwrap();
        let b = generate(&path, &opts(Scalar::F32)).unwrap();
        assert_eq!(a.stats, b.stats, "{}", path.display());
        // No constant of a bundled model is out of f32's normal range.
        assert!(
            b.warnings.diagnostics.iter().all(|d| d.code != "E0048"),
            "{}",
            b.warnings.render()
        );
    }
}

/// `Config::scalar` from a build script: the written modules are the `f32` ones, the
/// regressor included.
#[test]
fn config_scalar_writes_f32_modules() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("config_scalar_f32");
    let _ = std::fs::remove_dir_all(&out);
    let written = iqv_compiler::Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .scalar(Scalar::F32)
        .compile(&[root().join("models/planar2.yaml")])
        .unwrap();
    assert_eq!(written[0].module, "planar2");
    let code = std::fs::read_to_string(out.join("planar2.rs")).unwrap();
    assert!(code.contains("impl Dynamics<2, f32> for Planar2"), "{code}");
    let _ = std::fs::remove_dir_all(&out);
    iqv_compiler::Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .scalar(Scalar::F32)
        .compile(&[
            root().join("models/planar2.yaml"),
            root().join("models/panda.yaml"),
        ])
        .unwrap();
    let code = std::fs::read_to_string(out.join("panda.rs")).unwrap();
    assert!(code.contains("f32> for Panda"), "no f32 regressor impl");
    let _ = std::fs::remove_dir_all(&out);
}
