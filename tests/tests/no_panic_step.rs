//! The no-panic link check (issue 15, plan I7): `tests/no_panic` calls every fixed-rate step
//! (`iqv_runtime::control::step`: the joint laws, the operational laws' `step_at` on the flange
//! pose, Fung & Chang's on the slider-crank) on the `f32` PUMA 560, Panda and slider-crank, and
//! its panic handler calls a symbol nobody defines, so its release link (panic = abort, fat
//! LTO, one codegen unit, `--gc-sections`) succeeds only if no panic path survives in the
//! steps. The symbols are read again with `nm`, and a negative control (one reachable bounds
//! check) must fail to link.
//! Its own workspace, built with its own target dir, as `no_std_build.rs` does the consumer.

use iqv_tests::workspace_root;
use std::path::PathBuf;
use std::process::{Command, Output};

fn build(features: &[&str]) -> Output {
    let root = workspace_root();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.args([
        "build",
        "--release",
        "--locked",
        "--quiet",
        "--manifest-path",
    ])
    .arg(root.join("tests/no_panic/Cargo.toml"))
    .arg("--target-dir")
    .arg(root.join("target/no_panic"));
    if !features.is_empty() {
        cmd.arg("--features").arg(features.join(","));
    }
    cmd.output().expect("run cargo")
}

fn binary() -> PathBuf {
    workspace_root().join("target/no_panic/release/iqv-no-panic")
}

#[test]
fn the_steps_link_without_a_panic_path() {
    let out = build(&[]);
    assert!(
        out.status.success(),
        "a fixed-rate step reaches a panic (or the crate does not build):\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let nm = Command::new("nm")
        .arg("--demangle")
        .arg(binary())
        .output()
        .expect("run nm");
    assert!(
        nm.status.success(),
        "{}",
        String::from_utf8_lossy(&nm.stderr)
    );
    let symbols = String::from_utf8_lossy(&nm.stdout);
    // The steps are there (not optimised away) ...
    for f in [
        "control::step::terms",
        "control::step::gvc",
        "control::step::normalized",
    ] {
        assert!(symbols.contains(f), "{f} is not in the binary:\n{symbols}");
    }
    // ... and the panic machinery is not.
    for bad in [
        "panic_bounds_check",
        "rust_begin_unwind",
        "core::panicking",
        "iqv_step_reaches_a_panic",
    ] {
        assert!(!symbols.contains(bad), "{bad} is in the binary");
    }
}

#[test]
fn a_reachable_panic_fails_the_link() {
    let out = build(&["reachable-panic"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "the negative control linked");
    assert!(err.contains("iqv_step_reaches_a_panic"), "{err}");
}
