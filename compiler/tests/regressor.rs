//! Issue 12, compiler side: the `regressor` selection group (opt-in, E0102 for closed chains),
//! the base-parameter count against `grouping::base_parameters`, baked against run-time
//! regressors, and the emitted items. The numeric checks against the oracle are in
//! `tests/tests/regressor.rs`.

use iqv_compiler::dynamics::grouping::base_parameters;
use iqv_compiler::dynamics::regressor::derive;
use iqv_compiler::expr::Sym;
use iqv_compiler::{generate_str, GenerateOptions};
use std::path::PathBuf;

fn model_text(name: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(format!("{name}.yaml"));
    std::fs::read_to_string(p).unwrap()
}

fn only(names: &[&str]) -> GenerateOptions {
    GenerateOptions {
        only: Some(names.iter().map(|s| s.to_string()).collect()),
        ..GenerateOptions::default()
    }
}

#[test]
fn regressor_is_off_by_default_and_on_when_asked() {
    let ur5 = model_text("ur5");
    let plain = generate_str("ur5.yaml", &ur5, &GenerateOptions::default()).unwrap();
    assert!(!plain.code.contains("StandardRegressor"));
    let with = generate_str("ur5.yaml", &ur5, &only(&["all", "regressor"])).unwrap();
    assert!(with.code.contains("impl StandardRegressor<6, 60> for Ur5"));
    assert!(with.code.contains("impl BaseRegressor<6, 36> for Ur5"));
    // `all` is the default selection: the rest of the module is unchanged.
    assert!(with.code.starts_with(&plain.code[..plain.code.len() - 2]));
    let names: Vec<&str> = with.stats.iter().map(|(n, _)| n.as_str()).collect();
    for f in [
        "standard_parameters",
        "base_parameters",
        "standard_regressor",
        "base_regressor",
        "coriolis_gravity_regressor",
        "energy_regressor",
    ] {
        assert!(names.contains(&f), "{names:?}");
    }
    // The regressor alone.
    let alone = generate_str("ur5.yaml", &ur5, &only(&["regressor"])).unwrap();
    assert!(alone.code.contains("impl BaseRegressor") && !alone.code.contains("impl Dynamics"));
}

#[test]
fn closed_chains_have_no_regressor() {
    let four_bar = model_text("four_bar");
    let e = generate_str("four_bar.yaml", &four_bar, &only(&["regressor"])).unwrap_err();
    assert!(e.to_string().contains("E0102"), "{e}");
    let text = format!("{four_bar}\ngenerate: [all, regressor]\n");
    let e = generate_str("four_bar.yaml", &text, &GenerateOptions::default()).unwrap_err();
    let d = &e.reports()[0].diagnostics[0];
    assert_eq!(d.code, "E0102");
    assert_eq!(d.path, "generate[1]");
    let tree_with_loop = model_text("four_bar_joints");
    let e = generate_str("f.yaml", &tree_with_loop, &only(&["regressor"])).unwrap_err();
    assert!(e.to_string().contains("E0102"), "{e}");
}

#[test]
fn base_parameter_count_agrees_with_the_grouping() {
    for name in ["puma560", "ur5", "panda", "planar2", "ddarm", "yasukawa"] {
        let (model, _) = iqv_compiler::load_model_str("m.yaml", &model_text(name)).unwrap();
        let r = derive(&model, false).unwrap();
        assert_eq!(r.base.len(), base_parameters(&model).len(), "{name}");
        // Every base parameter combines at least one standard parameter, each once.
        for b in &r.base {
            assert!(!b.combines.is_empty(), "{name}: {}", b.name);
            let mut ks: Vec<usize> = b.combines.iter().map(|c| c.0).collect();
            ks.dedup();
            assert_eq!(ks.len(), b.combines.len());
        }
    }
}

#[test]
fn baked_regressor_equals_the_run_time_one_at_the_defaults() {
    let (model, _) = iqv_compiler::load_model_str("m.yaml", &model_text("puma560")).unwrap();
    let run = derive(&model, false).unwrap();
    let baked = derive(&model, true).unwrap();
    assert_eq!(run.base.len(), baked.base.len());
    let defaults: Vec<f64> = model.params.iter().map(|p| p.default).collect();
    let env = |s: Sym| match s {
        Sym::Param(i) => defaults.get(i as usize).copied().unwrap_or(0.0),
        Sym::Q(i) => 0.3 + 0.1 * f64::from(i),
        Sym::Qd(i) => -0.7 + 0.2 * f64::from(i),
        Sym::Qdd(i) => 1.1 - 0.3 * f64::from(i),
        Sym::Input(i) => 0.5 - 0.15 * f64::from(i),
        Sym::Prepared(_) => unreachable!(),
    };
    for (a, b) in [
        (&run.standard, &baked.standard),
        (&run.base_regressor, &baked.base_regressor),
    ] {
        let a: Vec<f64> = a.iter().flat_map(|r| run.graph.eval(r, &env)).collect();
        let b: Vec<f64> = b.iter().flat_map(|r| baked.graph.eval(r, &env)).collect();
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
}

#[test]
fn generated_docs_list_each_base_parameter_with_its_combination() {
    let g = generate_str(
        "puma560.yaml",
        &model_text("puma560"),
        &only(&["regressor"]),
    )
    .unwrap();
    assert!(
        g.code.contains("π_b[0] = q1:ZZ = link1.iyy + "),
        "{}",
        &g.code[..2000]
    );
    assert!(g.code.contains("π_b[35] = q6:YZ = link6.iyz"));
    assert!(g.code.contains("q6:XX = link6.ixx − link6.iyy"));
}
