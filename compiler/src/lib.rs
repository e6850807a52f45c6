//! `iqv-compiler`: YAML mechanism descriptions in, unrolled Rust dynamics out.
//!
//! The pipeline runs in one direction, each stage a function of the previous one's output:
//! [`parse`] → [`model`] → [`dynamics`] (on the [`expr`] DAG) → [`prepare`] → [`emit`]. [`Config`] drives it
//! from `build.rs`; the `iqv` binary drives it from the command line.

mod config;
pub mod decompose;
pub mod diag;
pub mod dynamics;
pub mod emit;
pub mod expr;
mod forward_algorithm;
pub mod input;
pub mod model;
pub mod module_index;
pub mod output;
pub mod parse;
pub mod prepare;
pub mod regenerate;
pub mod synthetic;
#[cfg(feature = "cli")]
pub mod urdf;

pub use config::Config;
pub use diag::{Diagnostic, Error, Report, Severity};
pub use emit::{OpStats, Scalar};
pub use forward_algorithm::ForwardAlgorithm;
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
    /// The quantities to generate, replacing the model's `generate:` list (names as in
    /// [`model::select`]); `None` keeps the model's (default: everything).
    pub only: Option<Vec<String>>,
    /// Quantities left out of the model's (or [`GenerateOptions::only`]'s) selection.
    pub skip: Vec<String>,
    /// Told each stage as it starts (the CLI prints progress for long generations); `None`
    /// for silence, which is what a build script wants.
    pub progress: Option<Progress>,
    /// The floating-point type of the generated code (default `f64`). With `f32` the module
    /// implements the traits for `f32` (`ForwardDynamics` too) and has the regressor with its
    /// parameter maps in `f64` (a floating base's: E0106).
    pub scalar: Scalar,
    /// The forward-dynamics algorithm: by count ([`ForwardAlgorithm::Auto`], the default) or
    /// forced (E0129 where the model has no such forward dynamics).
    pub forward_algorithm: ForwardAlgorithm,
}

/// A callback told the name of each generation stage as it starts ("deriving", "checking",
/// "emitting", then each function emitted, "formatting").
#[derive(Clone)]
pub struct Progress(pub std::sync::Arc<dyn Fn(&str) + Send + Sync>);

impl Progress {
    /// Reports the start of `stage`.
    pub fn stage(&self, stage: &str) {
        (self.0)(stage)
    }
}

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Progress(..)")
    }
}

/// The result of compiling one model.
#[derive(Clone, Debug)]
pub struct Generated {
    /// Module name (the model's `name`); the file is `<module>.rs`.
    pub module: String,
    pub dof: usize,
    /// A free-floating base: `dof` is `n_v` and `q` has `n_v + 1` entries.
    pub floating: bool,
    pub code: String,
    /// Operation counts per generated function.
    pub stats: Vec<(String, OpStats)>,
    /// Warnings (no errors: those fail the call).
    pub warnings: Report,
    /// Nodes in the expression graph after derivation and preparation (a measure of symbolic
    /// work).
    pub graph_nodes: usize,
    /// The model's tasks, for the operational step's cost (`emit::step_cost::task_rows`).
    pub tasks: Vec<emit::step_cost::TaskShape>,
    /// A closed chain's dimensions, for the Fung–Chang step's cost (`emit::step_cost::fung_rows`).
    pub chain: Option<emit::step_cost::ChainShape>,
    /// The number of base parameters when the regressor was generated (`step:adaptive`).
    pub base_parameters: Option<usize>,
}

/// Compiles model text.
pub fn generate_str(
    file_name: &str,
    source: &str,
    opts: &GenerateOptions,
) -> Result<Generated, Error> {
    input::generate_str_with(file_name, source, opts, &Limits::default())
}

/// Runs `f`, turning a panic into an internal-compiler-error diagnostic (E0049) on `file_name`:
/// a user never sees a bare panic, and the message asks for a bug report.
pub(crate) fn guard(
    file_name: &str,
    source: &str,
    f: impl FnOnce() -> Result<Generated, Error>,
) -> Result<Generated, Error> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("unknown panic");
        let what = what.trim_start_matches("internal compiler error: ");
        Err(Error::Model(vec![Report {
            file: file_name.to_string(),
            source: source.to_string(),
            diagnostics: vec![Diagnostic::error(
                "E0049",
                format!("internal compiler error: {what}"),
            )
            .label("while compiling this model")
            .help(concat!(
                "this is a bug in iqv-compiler ",
                env!("CARGO_PKG_VERSION"),
                ", not in the model: please report it with the model file attached"
            ))],
        }]))
    })
}

/// The last stage [`generate_model`] tells its [`Progress`]: the model is generated.
pub const DONE: &str = "done";

/// Compiles a validated model. `warnings` is the report of [`load_model_str`] (its source
/// locates the diagnostics of generation). Fails where the generation-time checks find a
/// constant that is invalid (a singular mass matrix, constraints that never determine the
/// dependent coordinates, a non-finite constant) or a function too large to compile.
pub fn generate_model(
    model: &model::Model,
    file_name: &str,
    mut warnings: Report,
    opts: &GenerateOptions,
) -> Result<Generated, Error> {
    let tell = |stage: &str| {
        if let Some(p) = &opts.progress {
            p.stage(stage);
        }
    };
    let selection =
        model::select::resolve(model, opts.only.as_deref(), &opts.skip).map_err(|found| {
            let mut r = warnings.clone();
            r.diagnostics.extend(found);
            Error::Model(vec![r])
        })?;
    if opts.scalar == Scalar::F32 && selection.regressor && model.floating.is_some() {
        let mut r = warnings.clone();
        r.diagnostics
            .push(f32_regressor(model, opts, &warnings.source));
        return Err(Error::Model(vec![r]));
    }
    if let Some(d) =
        forward_algorithm::refusal(model, opts.forward_algorithm, selection.forward_dynamics)
    {
        let mut r = warnings.clone();
        r.diagnostics.push(d);
        return Err(Error::Model(vec![r]));
    }
    tell("deriving");
    let mut g = expr::Graph::new();
    let mut qs = dynamics::derive(
        model,
        &mut g,
        &dynamics::Options {
            bake_parameters: opts.bake_parameters,
            skip_christoffel: !selection.needs_christoffel(),
            // `M⁻¹` comes from the forward dynamics' factors.
            forward_dynamics: selection.dynamics
                && (selection.forward_dynamics || selection.inverse_mass_matrix),
            forward_algorithm: opts.forward_algorithm.forced(),
            ..Default::default()
        },
    );
    // The factorization kernels (`n³` nodes) only when they are emitted, so neither built nor
    // checked otherwise.
    let kernels = if selection.factorizations {
        tell("factorization kernels");
        let (m_zero, md_zero) = decompose::patterns(&g, &qs);
        decompose::kernels(&m_zero, &md_zero)
    } else {
        decompose::Kernels {
            graph: expr::Graph::new(),
            slots: Vec::new(),
            kernels: Vec::new(),
        }
    };
    tell("checking");
    let mut found = emit::checks::constants(model, &g, &qs, opts.scalar);
    // A singular M or Φ_p explains any division by zero that follows from it: report only it.
    if !found.iter().any(Diagnostic::is_error) {
        let kernels = (!found.iter().any(|d| d.code == "E0042")).then_some(&kernels);
        found.extend(emit::checks::non_finite(model, &g, &qs, kernels));
        if opts.scalar == Scalar::F32 {
            found.extend(emit::checks::f32_range(model, &g, &qs, kernels));
        }
    }
    let fail = |mut warnings: Report, found: Vec<Diagnostic>| {
        let locator = parse::Locator::new(&warnings.source);
        for d in found {
            let loc = locator.node(&warnings.source, &d.path);
            warnings.diagnostics.push(d.located(loc));
        }
        warnings
    };
    warnings = fail(warnings, found);
    if warnings.has_errors() {
        return Err(Error::Model(vec![warnings]));
    }
    // A fold fault that no located check above explains (E0015, e.g. baked values whose
    // products overflow).
    model::expr::fold_fault_error(&g, file_name)?;
    // Parameter time: parameter-only work leaves the call-time functions (a no-op when baked).
    let prepared = prepare::prepare(&mut g, &mut qs);
    let emitted = emit::emit(
        model,
        &g,
        &qs,
        &kernels,
        &prepared,
        &emit::EmitOptions {
            source: file_name.to_string(),
            regenerate: opts
                .regenerate
                .clone()
                .unwrap_or_else(|| "iqv generate".to_string()),
            baked: opts.bake_parameters,
            selection: Some(selection),
            progress: opts.progress.clone(),
            scalar: opts.scalar,
        },
    )
    .map_err(|found| Error::Model(vec![fail(warnings.clone(), found)]))?;
    warnings.diagnostics.extend(emitted.warnings);
    tell(DONE);
    Ok(Generated {
        module: model.name.clone(),
        // Velocity coordinates (`n_v`: a floating base's six first).
        dof: qs.dof,
        floating: model.floating.is_some(),
        code: emitted.code,
        stats: emitted.stats,
        warnings,
        graph_nodes: g.len(),
        tasks: model
            .tasks
            .iter()
            .map(|t| emit::step_cost::TaskShape {
                name: t.name.clone(),
                dimension: t.dimension(),
                orientation: t.orientation.is_some(),
            })
            .collect(),
        base_parameters: emitted.base_parameters,
        chain: qs
            .constraints
            .as_ref()
            .map(|cq| emit::step_cost::ChainShape {
                n: qs.dof,
                k: cq.phi.len(),
                d: cq.independent.len(),
                all_actuated: (0..qs.dof).all(|i| cq.actuated.contains(&i)),
            }),
    })
}

/// E0106: the regressor group of a floating-base model in single precision (the fixed-base
/// regressor is emitted in `f32`; the floating one is not built and checked in `f32` yet).
/// Located at the model's `generate:` when the group comes from there.
fn f32_regressor(model: &model::Model, opts: &GenerateOptions, source: &str) -> Diagnostic {
    let from_model = opts.only.is_none() && model.generate.is_some();
    let d = Diagnostic::error(
        "E0106",
        "the regressor of a floating-base model cannot be generated in `f32` yet (only fixed-base regressors are)",
    )
    .help(if from_model {
        "leave it out of this `f32` module (`--skip regressor`, `Config::skip(&[\"regressor\"])`), or generate in `f64`"
    } else {
        "leave `regressor` out of `--only`/`Config::quantities` for this `f32` module, or generate in `f64`"
    });
    if from_model {
        let loc = parse::Locator::new(source).node(source, "generate");
        d.at("generate").label("selects the regressor").located(loc)
    } else {
        d
    }
}

/// Everything [`generate_str`] checks (with run-time parameters), without keeping the code:
/// `iqv check` accepts exactly the models `iqv generate` compiles; see
/// [`input::check_str_with`] for other options. On success the report holds the warnings.
pub fn check_str(file_name: &str, source: &str) -> Result<(model::Model, Report), Error> {
    input::check_str_with(
        file_name,
        source,
        &GenerateOptions::default(),
        &Limits::default(),
    )
}

/// Reads a model file and checks it as [`check_str`] does.
pub fn check(path: &Path) -> Result<(model::Model, Report), Error> {
    input::check_with(path, &GenerateOptions::default(), &Limits::default())
}

/// Reads and compiles a model file.
pub fn generate(path: &Path, opts: &GenerateOptions) -> Result<Generated, Error> {
    let source = input::read_source(path, &Limits::default())?;
    generate_str(&display_path(path), &source, opts)
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_in_generation_is_an_internal_compiler_error() {
        let e = guard("m.yaml", "name: m\n", || panic!("boom {}", 1)).unwrap_err();
        let d = &e.reports()[0].diagnostics[0];
        assert_eq!(d.code, "E0049");
        assert_eq!(d.message, "internal compiler error: boom 1");
        assert!(d.help.as_deref().unwrap().contains("please report it"));
        let text = e.to_string();
        assert!(
            text.contains("internal compiler error") && text.contains("m.yaml"),
            "{text}"
        );
    }
}
