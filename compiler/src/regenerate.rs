//! Keeping the checked-in `generated/` crate in step with `models/`: every model in `f64`
//! (`generated/src/<name>.rs`), and [`F32_MODELS`] in `f32` too (`generated/src/f32/`, the
//! crate's feature `f32`), checked in because a `--locked` `no_std` build cannot run the
//! compiler.

use crate::input::{self, Limits};
use crate::output::check_unique_generated;
use crate::{display_path, write_if_changed, Error, GenerateOptions, Scalar};
use std::path::{Path, PathBuf};

/// The command that regenerates `generated/`, quoted in headers and staleness messages.
pub const COMMAND: &str = "cargo run -p iqv-compiler -- regenerate";

/// The models also generated in single precision: the serial arms and the slider-crank (the
/// cases of the accuracy study, issue 15), with the groups they have in `f64` (the regressor
/// too: its parameter maps stay `f64`).
pub const F32_MODELS: &[&str] = &[
    "ddarm",
    "panda",
    "planar2",
    "planar2_contact",
    "puma560",
    "slider_crank",
    "ur5",
    "yasukawa",
    "yasukawa_heavy",
];

/// The directory of the `f32` modules under `generated/src`, and the module declaring them.
const F32_DIR: &str = "f32";

/// What a regeneration found or did.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Generated files whose content differs from what the models give (written unless checking).
    pub stale: Vec<PathBuf>,
    /// Generated files with no model behind them.
    pub orphans: Vec<PathBuf>,
    /// Modules missing from `generated/src/lib.rs`.
    pub undeclared: Vec<String>,
    /// Every generated file, in model order.
    pub files: Vec<PathBuf>,
}

impl Outcome {
    /// Whether `generated/` matches `models/` exactly.
    pub fn is_fresh(&self) -> bool {
        self.stale.is_empty() && self.orphans.is_empty() && self.undeclared.is_empty()
    }
}

/// The bundled model files, sorted.
pub fn model_files(root: &Path) -> Result<Vec<PathBuf>, Error> {
    let dir = root.join("models");
    let rd = std::fs::read_dir(&dir).map_err(|source| Error::Io {
        path: dir.clone(),
        source,
    })?;
    let mut files: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    Ok(files)
}

/// Regenerates (or with `check`, only compares) `generated/src/*.rs` under `root`.
pub fn run(root: &Path, check: bool) -> Result<Outcome, Error> {
    run_with_progress(root, check, None)
}

/// [`run`], telling `progress` each model (`models/x.yaml`) as its generation starts and then
/// each of its generation stages (`models/x.yaml: deriving`, ...).
pub fn run_with_progress(
    root: &Path,
    check: bool,
    progress: Option<&crate::Progress>,
) -> Result<Outcome, Error> {
    let mut out = Outcome::default();
    let src = root.join("generated").join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap_or_default();
    let mut modules = Vec::new();
    let mut generated = Vec::new();
    let mut generated_f32 = Vec::new();
    for model in model_files(root)? {
        // Headers and diagnostics name the model relative to the root: `models/x.yaml`.
        let rel = display_path(model.strip_prefix(root).unwrap_or(&model));
        let source = input::read_source_as(&model, &rel, &Limits::default())?;
        let per_model = progress.map(|p| {
            let (p, rel) = (p.clone(), rel.clone());
            crate::Progress(std::sync::Arc::new(move |stage: &str| {
                p.stage(&format!("{rel}: {stage}"));
            }))
        });
        let opts = GenerateOptions {
            bake_parameters: false,
            regenerate: Some(COMMAND.to_string()),
            progress: per_model.clone(),
            ..GenerateOptions::default()
        };
        let g = input::generate_str_with(&rel, &source, &opts, &Limits::default())?;
        if F32_MODELS.contains(&g.module.as_str()) {
            let per_model = progress.map(|p| {
                let (p, rel) = (p.clone(), rel.clone());
                crate::Progress(std::sync::Arc::new(move |stage: &str| {
                    p.stage(&format!("{rel} (f32): {stage}"));
                }))
            });
            let opts = GenerateOptions {
                scalar: Scalar::F32,
                progress: per_model,
                ..opts
            };
            let g32 = input::generate_str_with(&rel, &source, &opts, &Limits::default())?;
            generated_f32.push(g32);
        }
        generated.push((rel, source, g));
    }
    // Two models named alike would both be `generated/src/<name>.rs`: refuse before writing.
    check_unique_generated(&generated)?;
    for (_, _, g) in generated {
        update(
            &mut out,
            check,
            src.join(format!("{}.rs", g.module)),
            g.code.as_bytes(),
        )?;
        if !lib.contains(&format!("pub mod {};", g.module)) {
            out.undeclared.push(g.module.clone());
        }
        modules.push(g.module);
    }
    let dir32 = src.join(F32_DIR);
    let mut modules32 = Vec::new();
    for g in &generated_f32 {
        update(
            &mut out,
            check,
            dir32.join(format!("{}.rs", g.module)),
            g.code.as_bytes(),
        )?;
        modules32.push(g.module.clone());
    }
    if !generated_f32.is_empty() {
        update(
            &mut out,
            check,
            dir32.join("mod.rs"),
            f32_index(&generated_f32).as_bytes(),
        )?;
        if !lib.contains(&format!("pub mod {F32_DIR};")) {
            out.undeclared.push(F32_DIR.to_string());
        }
    }
    if let Ok(rd) = std::fs::read_dir(&src) {
        let mut orphans: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().is_some_and(|x| x == "rs")
                    && p.file_stem().is_some_and(|s| {
                        s != "lib" && !modules.iter().any(|m| m == &*s.to_string_lossy())
                    })
            })
            .collect();
        orphans.sort();
        out.orphans = orphans;
    }
    if let Ok(rd) = std::fs::read_dir(&dir32) {
        let mut orphans: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().is_some_and(|x| x == "rs")
                    && p.file_stem().is_some_and(|s| {
                        s != "mod" && !modules32.iter().any(|m| m == &*s.to_string_lossy())
                    })
            })
            .collect();
        orphans.sort();
        out.orphans.extend(orphans);
    }
    Ok(out)
}

/// Compares `path` with `code`, and writes it unless checking: a stale file is listed.
fn update(out: &mut Outcome, check: bool, path: PathBuf, code: &[u8]) -> Result<(), Error> {
    let same = std::fs::read(&path).is_ok_and(|old| old == code);
    if !same {
        out.stale.push(path.clone());
        if !check {
            write_if_changed(&path, code)?;
        }
    }
    out.files.push(path);
    Ok(())
}

/// `generated/src/f32/mod.rs`: one declaration per `f32` module (written, not hand-kept, so
/// it always lists exactly [`F32_MODELS`]).
fn f32_index(generated: &[crate::Generated]) -> String {
    let mut text = format!(
        "// @generated by iqv-compiler {}. Do not edit.\n// Regenerate with `{COMMAND}`.\n\n\
         //! The bundled serial models and the slider-crank in single precision (`f32`), for\n\
         //! FPUs without `f64`: each implements the runtime's traits for `f32`\n\
         //! (`Dynamics<N, f32>`, `ForwardDynamics<N, f32>`, ...).\n",
        env!("CARGO_PKG_VERSION")
    );
    for g in generated {
        text.push_str(&format!(
            "\n#[rustfmt::skip]\n#[allow(clippy::all, clippy::pedantic)]\npub mod {};\n",
            g.module
        ));
    }
    text
}
