//! `iqv-compiler`: YAML mechanism descriptions in, unrolled Rust dynamics out.
//!
//! The pipeline runs in one direction, each stage a function of the previous one's output:
//! [`parse`] → [`model`] → [`dynamics`] (on the [`expr`] DAG) → [`emit`]. [`Config`] drives it
//! from `build.rs`; the `iqv` binary drives it from the command line.

mod config;
pub mod decompose;
pub mod diag;
pub mod dynamics;
pub mod emit;
pub mod expr;
pub mod input;
pub mod model;
pub mod output;
pub mod parse;
pub mod regenerate;
pub mod synthetic;
#[cfg(feature = "cli")]
pub mod urdf;

pub use config::Config;
pub use diag::{Diagnostic, Error, Report, Severity};
pub use emit::OpStats;
pub use input::Limits;
pub use output::write_if_changed;

use std::path::Path;

/// Parses and validates model text. On success the report holds the warnings (possibly none).
/// Under the default [`Limits`]; see [`input::load_model_str_with`].
pub fn load_model_str(file_name: &str, source: &str) -> Result<(model::Model, Report), Error> {
    input::load_model_str_with(file_name, source, &Limits::default())
}

/// Reads, parses and validates a model file (size-limited, UTF-8 checked: see [`input`]).
pub fn load_model(path: &Path) -> Result<(model::Model, Report), Error> {
    input::load_model_with(path, &Limits::default())
}

/// A path as shown in diagnostics and headers: as given, with `/` separators.
pub fn display_path(path: &Path) -> String {
    path.to_string_lossy().replace('\\', "/")
}

/// Options of one generation run.
#[derive(Clone, Debug, Default)]
pub struct GenerateOptions {
    /// Bake parameter defaults into the code as constants (smaller, faster, not tunable).
    pub bake_parameters: bool,
    /// The regenerate command quoted in the header (default: "the iqv compiler").
    pub regenerate: Option<String>,
}

/// The result of compiling one model.
#[derive(Clone, Debug)]
pub struct Generated {
    /// Module name (the model's `name`); the file is `<module>.rs`.
    pub module: String,
    pub dof: usize,
    pub code: String,
    /// Operation counts per generated function.
    pub stats: Vec<(String, OpStats)>,
    /// Warnings (no errors: those fail the call).
    pub warnings: Report,
    /// Nodes in the expression graph after derivation (a measure of symbolic work).
    pub graph_nodes: usize,
}

/// Compiles model text.
pub fn generate_str(
    file_name: &str,
    source: &str,
    opts: &GenerateOptions,
) -> Result<Generated, Error> {
    let (model, warnings) = load_model_str(file_name, source)?;
    Ok(generate_model(&model, file_name, warnings, opts))
}

/// Compiles a validated model.
pub fn generate_model(
    model: &model::Model,
    file_name: &str,
    warnings: Report,
    opts: &GenerateOptions,
) -> Generated {
    let mut g = expr::Graph::new();
    let qs = dynamics::derive(
        model,
        &mut g,
        &dynamics::Options {
            bake_parameters: opts.bake_parameters,
        },
    );
    let (m_zero, md_zero) = decompose::patterns(&g, &qs);
    let kernels = decompose::kernels(&m_zero, &md_zero);
    let emitted = emit::emit(
        model,
        &g,
        &qs,
        &kernels,
        &emit::EmitOptions {
            source: file_name.to_string(),
            regenerate: opts
                .regenerate
                .clone()
                .unwrap_or_else(|| "iqv generate".to_string()),
            baked: opts.bake_parameters,
        },
    );
    Generated {
        module: model.name.clone(),
        dof: model.dof(),
        code: emitted.code,
        stats: emitted.stats,
        warnings,
        graph_nodes: g.len(),
    }
}

/// Reads and compiles a model file.
pub fn generate(path: &Path, opts: &GenerateOptions) -> Result<Generated, Error> {
    let source = input::read_source(path, &Limits::default())?;
    generate_str(&display_path(path), &source, opts)
}
