//! `Config::compile` as a build script uses it.

use iqv_compiler::{Config, Error};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(name)
}

#[test]
fn writes_each_module_and_only_when_it_changes() {
    let out = scratch("build_api_write");
    let generated = Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .compile(&[model("models/planar2.yaml"), model("models/yasukawa.yaml")])
        .unwrap();
    assert_eq!(generated.len(), 2);
    let file = out.join("planar2.rs");
    let before = std::fs::metadata(&file).unwrap().modified().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .compile(&[model("models/planar2.yaml")])
        .unwrap();
    assert_eq!(
        std::fs::metadata(&file).unwrap().modified().unwrap(),
        before,
        "rewritten"
    );
    // No temporary files are left behind: the two modules and the module index.
    let mut names: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "iqv_modules.rs",
            "iqv_modules.txt",
            "planar2.rs",
            "yasukawa.rs"
        ]
    );
}

#[test]
fn one_bad_model_writes_nothing_and_reports_all() {
    let out = scratch("build_api_atomic");
    let err = Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .compile(&[
            model("models/planar2.yaml"),
            model("compiler/tests/fixtures/broken/negative_mass.yaml"),
            model("compiler/tests/fixtures/broken/cycle.yaml"),
        ])
        .unwrap_err();
    assert_eq!(err.reports().len(), 2);
    let text = err.to_string();
    assert!(text.contains("E0030") && text.contains("E0022"), "{text}");
    assert!(
        text.ends_with("could not compile the models (2 errors)"),
        "{text}"
    );
    assert_eq!(
        format!("{err:?}"),
        text,
        "Debug (what .unwrap() shows) is the report"
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}

#[test]
fn missing_out_dir_and_missing_file_are_clear_errors() {
    if std::env::var_os("OUT_DIR").is_none() {
        let err = Config::new()
            .compile(&[model("models/planar2.yaml")])
            .unwrap_err();
        assert!(matches!(err, Error::Usage(_)));
        assert!(err.to_string().contains("OUT_DIR"));
    }
    let err = Config::new()
        .out_dir(scratch("build_api_missing"))
        .compile(&["does/not/exist.yaml"])
        .unwrap_err();
    assert!(
        err.to_string().starts_with("does/not/exist.yaml: "),
        "{err}"
    );
}

#[test]
fn baked_parameters_fold_into_constants() {
    let out = scratch("build_api_baked");
    Config::new()
        .out_dir(&out)
        .bake_parameters(true)
        .cargo_directives(false)
        .compile(&[model("models/planar2.yaml")])
        .unwrap();
    let code = std::fs::read_to_string(out.join("planar2.rs")).unwrap();
    assert!(
        !code.contains("let p = &self.params") && !code.contains("prepared"),
        "baked code reads parameters"
    );
    assert!(code.contains("Parameters are baked in as constants"));
}

#[test]
fn two_models_with_one_name_write_nothing() {
    let out = scratch("build_api_twins");
    let src = scratch("build_api_twins_src");
    let planar = std::fs::read_to_string(model("models/planar2.yaml")).unwrap();
    let b = src.join("copy.yaml");
    std::fs::write(&b, planar.replace("m2: 1.0", "m2: 3.0")).unwrap();
    let err = Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .compile(&[
            model("models/puma560.yaml"),
            model("models/planar2.yaml"),
            b.clone(),
        ])
        .unwrap_err();
    let text = err.to_string();
    assert_eq!(err.reports().len(), 1, "{text}");
    let d = &err.reports()[0].diagnostics[0];
    assert_eq!(d.code, "E0090");
    assert!(
        text.contains("models/planar2.yaml") && text.contains("copy.yaml"),
        "{text}"
    );
    assert_eq!(
        d.location.as_ref().map(|l| l.line),
        Some(planar_name_line(&planar))
    );
    // Nothing at all is written, not even the unrelated puma560.
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}

fn planar_name_line(text: &str) -> usize {
    text.lines().position(|l| l.starts_with("name:")).unwrap() + 1
}

#[test]
fn limits_can_be_raised_and_lowered() {
    let out = scratch("build_api_limits");
    let err = Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .max_input_bytes(64)
        .compile(&[model("models/planar2.yaml")])
        .unwrap_err();
    assert_eq!(err.reports()[0].diagnostics[0].code, "E0008");
    let err = Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .max_yaml_expansion(100)
        .compile(&[model("models/planar2.yaml")])
        .unwrap_err();
    assert_eq!(err.reports()[0].diagnostics[0].code, "E0009");
    // Reading goes through the same bounded, UTF-8-checked path as the CLI.
    let err = Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .max_yaml_expansion(u64::MAX)
        .compile(&[model("compiler/tests/fixtures/broken/invalid_utf8.yaml")])
        .unwrap_err();
    assert_eq!(err.reports()[0].diagnostics[0].code, "E0005");
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}

#[test]
fn quantities_and_skip_select_what_every_model_emits() {
    let out = scratch("build_api_select");
    let generated = Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .quantities(&["dynamics", "frames"])
        .skip(&["frames"])
        .compile(&[model("models/planar2.yaml"), model("models/puma560.yaml")])
        .unwrap();
    for g in &generated {
        assert!(g.code.contains("impl Dynamics<"), "{}", g.module);
        for absent in [
            "CoriolisMatrix<",
            "MassMatrixDot<",
            "FrameKinematics<",
            "TaskMap<",
        ] {
            assert!(!g.code.contains(absent), "{}: {absent}", g.module);
        }
    }
    let written = std::fs::read_to_string(out.join("puma560.rs")).unwrap();
    assert_eq!(written, generated[1].code);
    // An unknown name fails every model and writes nothing.
    let out = scratch("build_api_select_bad");
    let e = Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .quantities(&["coriolis"])
        .compile(&[model("models/planar2.yaml")])
        .unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("E0101") && text.contains("did you mean `coriolis_matrix`?"),
        "{text}"
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}

/// The user's mistake: `models/arm.yaml` says `name: arm3`, `lib.rs` asks for `arm`.
fn arm3_model(dir: &Path) -> PathBuf {
    let yaml = std::fs::read_to_string(model("models/planar2.yaml"))
        .unwrap()
        .replace("\nname: planar2\n", "\nname: arm3\n");
    let path = dir.join("arm.yaml");
    std::fs::write(&path, yaml).unwrap();
    path
}

#[test]
fn the_written_modules_are_indexed_for_include_mechanism() {
    let dir = scratch("build_api_index");
    let out = dir.join("out");
    let arm = arm3_model(&dir);
    Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .compile(&[&arm])
        .unwrap();
    // A second call in the same build script adds to the index.
    Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .compile(&[model("models/yasukawa.yaml")])
        .unwrap();
    let txt = std::fs::read_to_string(out.join("iqv_modules.txt")).unwrap();
    let arm_file = iqv_compiler::display_path(&arm);
    assert_eq!(
        txt,
        format!(
            "arm3\t{arm_file}\nyasukawa\t{}\n",
            iqv_compiler::display_path(&model("models/yasukawa.yaml"))
        )
    );
    let rs = std::fs::read_to_string(out.join("iqv_modules.rs")).unwrap();
    assert!(rs.contains("(arm3) => { include!(concat!(env!(\"OUT_DIR\"), \"/arm3.rs\")); };"));
    assert!(rs.contains("(yasukawa) =>"));
    assert!(rs.contains("it wrote `arm3` (from "), "{rs}");
    // The model renamed back: its old entry goes, the other call's stays.
    std::fs::write(
        &arm,
        std::fs::read_to_string(&arm)
            .unwrap()
            .replace("\nname: arm3\n", "\nname: arm\n"),
    )
    .unwrap();
    Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .compile(&[&arm])
        .unwrap();
    let txt = std::fs::read_to_string(out.join("iqv_modules.txt")).unwrap();
    assert!(
        txt.starts_with(&format!("arm\t{arm_file}\nyasukawa\t")),
        "{txt}"
    );
    assert!(!txt.contains("arm3"), "{txt}");
}

#[test]
fn require_modules_names_the_module_that_was_written() {
    let dir = scratch("build_api_require");
    let out = dir.join("out");
    let arm = arm3_model(&dir);
    let e = Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .require_modules(&["arm"])
        .compile(&[&arm])
        .unwrap_err();
    let arm_file = iqv_compiler::display_path(&arm);
    assert_eq!(
        e.to_string(),
        format!(
            "error: Config::require_modules: no model is named `arm` (did you mean `arm3`, from \
             {arm_file}?); the models compiled are `arm3` (from {arm_file}). A module is named \
             after its model's `name:`, not its file"
        )
    );
    assert!(!out.join("arm3.rs").exists(), "written despite the error");
    Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .require_modules(&["arm3"])
        .compile(&[&arm])
        .unwrap();
    assert!(out.join("arm3.rs").exists());
}
