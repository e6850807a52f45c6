//! Keeping the checked-in `generated/` crate in step with `models/`.

use crate::input::{self, Limits};
use crate::output::check_unique_generated;
use crate::{display_path, write_if_changed, Error, GenerateOptions};
use std::path::{Path, PathBuf};

/// The command that regenerates `generated/`, quoted in headers and staleness messages.
pub const COMMAND: &str = "cargo run -p iqv-compiler -- regenerate";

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
        let g = input::generate_str_with(
            &rel,
            &source,
            &GenerateOptions {
                bake_parameters: false,
                regenerate: Some(COMMAND.to_string()),
                progress: per_model,
                ..GenerateOptions::default()
            },
            &Limits::default(),
        )?;
        generated.push((rel, source, g));
    }
    // Two models named alike would both be `generated/src/<name>.rs`: refuse before writing.
    check_unique_generated(&generated)?;
    for (_, _, g) in generated {
        let path = src.join(format!("{}.rs", g.module));
        let same = std::fs::read(&path).is_ok_and(|old| old == g.code.as_bytes());
        if !same {
            out.stale.push(path.clone());
            if !check {
                write_if_changed(&path, g.code.as_bytes())?;
            }
        }
        if !lib.contains(&format!("pub mod {};", g.module)) {
            out.undeclared.push(g.module.clone());
        }
        modules.push(g.module);
        out.files.push(path);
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
    Ok(out)
}
