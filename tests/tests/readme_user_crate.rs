//! The README's "Use it from `build.rs`" section, run as a user outside this workspace runs it:
//! a scratch crate with the README's dependency lines (their path form, pointed at this
//! checkout), its `build.rs` and its `src/lib.rs`, on a 3-DOF model file `models/arm.yaml`.
//!
//! First the model's `name:` is `arm3` while `lib.rs` says `include_mechanism!(pub arm)`, the
//! mistake a user made: the build must fail naming the module that was written, not with
//! rustc's bare ``couldn't read `…/arm.rs` ``. Then with `name: arm` it must build.
//!
//! The crate has its own target directory (`target/readme_user`), so the first run compiles
//! the dependencies once (a few minutes); it runs `cargo check --offline` against a copy of the
//! workspace's `Cargo.lock`.

use iqv_tests::workspace_root;
use std::path::Path;
use std::process::Command;

/// The fenced block of `section` whose first line is `first`.
fn block(readme: &str, section: &str, first: &str) -> String {
    let start = readme.find(section).expect("README section");
    let rest = &readme[start..];
    let at = rest
        .find(first)
        .unwrap_or_else(|| panic!("no block starting {first:?}"));
    let body = &rest[at..];
    body[..body.find("```").expect("closed block")].to_string()
}

fn check(dir: &Path, target: &Path) -> (bool, String) {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["check", "--offline", "--quiet", "--target-dir"])
        .arg(target)
        .current_dir(dir)
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("RUSTFLAGS")
        .output()
        .expect("run cargo");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_readme_build_rs_example_works_outside_the_workspace() {
    let root = workspace_root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let section = "## Use it from `build.rs`";
    let deps = block(&readme, section, "# Cargo.toml");
    let build_rs = block(&readme, section, "// build.rs");
    let lib_rs = block(&readme, section, "// src/lib.rs");
    // The README's path form assumes a checkout next to the user's crate, at `../iqv`.
    assert!(deps.contains("path = \"../iqv/runtime\""), "{deps}");
    let deps = deps.replace("\"../iqv/", &format!("\"{}/", root.display()));

    let base = root.join("target/readme_user");
    let dir = base.join("arm_user");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"arm-user\"\nversion = \"0.1.0\"\nedition = \"2021\"\n\
             # Its own workspace: it sits under this checkout's target/ but is not a member.\n\
             [workspace]\n\n{deps}"
        ),
    )
    .unwrap();
    std::fs::copy(root.join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    std::fs::write(dir.join("build.rs"), build_rs).unwrap();
    std::fs::write(dir.join("src/lib.rs"), lib_rs).unwrap();
    let yasukawa = std::fs::read_to_string(root.join("models/yasukawa.yaml")).unwrap();
    assert!(yasukawa.contains("\nname: yasukawa\n"));
    let model = |name: &str| yasukawa.replace("\nname: yasukawa\n", &format!("\nname: {name}\n"));

    std::fs::write(dir.join("models/arm.yaml"), model("arm3")).unwrap();
    let (ok, err) = check(&dir, &base.join("target"));
    assert!(!ok, "built although no module `arm` was written:\n{err}");
    assert!(
        err.contains(
            "include_mechanism!(arm): the build script wrote no module `arm` to OUT_DIR; it \
             wrote `arm3` (from models/arm.yaml). A module is named after its model's `name:`: \
             write `include_mechanism!(arm3)`, or change the model's `name:`"
        ),
        "{err}"
    );
    assert!(!err.contains("couldn't read"), "{err}");

    std::fs::write(dir.join("models/arm.yaml"), model("arm")).unwrap();
    let (ok, err) = check(&dir, &base.join("target"));
    assert!(ok, "the README example does not build:\n{err}");
}
