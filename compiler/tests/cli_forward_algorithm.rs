//! `--forward-algorithm auto|ltdl|aba` (issue 13): forcing each algorithm gives its
//! `forward_dynamics/<alg>` row in `iqv stats` (and the other's `unused` row only by count), the
//! `Config` option forces the same body, and E0129 refuses ABA on mimic joints and any forcing on
//! a closed chain.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn iqv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_iqv"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run iqv")
}

fn text(o: &[u8]) -> String {
    String::from_utf8_lossy(o).into_owned()
}

/// The `forward_dynamics/…` and `(… unused)` rows of `iqv stats` for one model.
fn rows(model: &str, alg: &str) -> Vec<String> {
    let o = iqv(&[
        "stats",
        "--only",
        "dynamics,forward_dynamics",
        "--forward-algorithm",
        alg,
        model,
    ]);
    assert!(o.status.success(), "{alg}: {}", text(&o.stderr));
    text(&o.stdout)
        .lines()
        .filter(|l| l.contains("forward_dynamics/") || l.contains("unused"))
        .map(|l| l.trim_start().split("  ").next().unwrap_or("").to_string())
        .collect()
}

#[test]
fn forcing_each_algorithm_names_it_in_stats() {
    // The PUMA chooses `LᵀDL` by count, solo12 ABA (models/README.md).
    assert_eq!(
        rows("models/puma560.yaml", "auto"),
        ["forward_dynamics/ltdl", "(aba unused)"]
    );
    assert_eq!(
        rows("models/puma560.yaml", "ltdl"),
        ["forward_dynamics/ltdl"]
    );
    assert_eq!(rows("models/puma560.yaml", "aba"), ["forward_dynamics/aba"]);
    assert_eq!(
        rows("models/solo12.yaml", "ltdl"),
        ["forward_dynamics/ltdl"]
    );
    assert_eq!(rows("models/solo12.yaml", "aba"), ["forward_dynamics/aba"]);
}

#[test]
fn an_unknown_algorithm_is_a_usage_error() {
    let o = iqv(&[
        "stats",
        "--forward-algorithm",
        "crba",
        "models/puma560.yaml",
    ]);
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("expected auto, ltdl or aba"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn aba_on_mimic_joints_and_forcing_on_a_closed_chain_are_e0129() {
    for (model, alg, why) in [
        (
            "tests/models/gripper.yaml",
            "aba",
            "not built for mimic joints",
        ),
        ("models/four_bar.yaml", "ltdl", "closed-chain mechanism"),
        ("models/four_bar.yaml", "aba", "closed-chain mechanism"),
    ] {
        let o = iqv(&["check", "--forward-algorithm", alg, model]);
        let err = text(&o.stderr);
        assert!(!o.status.success(), "{model} {alg}");
        assert!(
            err.contains("E0129") && err.contains(why),
            "{model} {alg}: {err}"
        );
    }
    // `LᵀDL` is what a mimic model has: forcing it is accepted, and so is `auto` on a closed chain.
    assert!(iqv(&[
        "check",
        "--forward-algorithm",
        "ltdl",
        "tests/models/gripper.yaml"
    ])
    .status
    .success());
    assert!(iqv(&[
        "check",
        "--forward-algorithm",
        "auto",
        "models/four_bar.yaml"
    ])
    .status
    .success());
}

#[test]
fn the_config_option_forces_the_same_body() {
    use iqv_compiler::{Config, ForwardAlgorithm};
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("forward_algorithm_config");
    let _ = std::fs::remove_dir_all(&out);
    let model = root().join("models/ur5.yaml");
    let code = |alg| {
        let g = Config::new()
            .out_dir(&out)
            .cargo_directives(false)
            .quantities(&["dynamics", "forward_dynamics"])
            .forward_algorithm(alg)
            .compile(&[&model])
            .unwrap_or_else(|e| panic!("{e}"));
        g[0].stats
            .iter()
            .map(|s| s.0.clone())
            .filter(|s| s.starts_with("forward_dynamics/"))
            .collect::<Vec<_>>()
    };
    assert_eq!(code(ForwardAlgorithm::Ltdl), ["forward_dynamics/ltdl"]);
    assert_eq!(code(ForwardAlgorithm::Aba), ["forward_dynamics/aba"]);
}
