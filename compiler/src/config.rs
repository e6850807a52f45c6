//! The `build.rs` entry point, modelled on `prost_build::Config`.

use crate::input::{self, Limits};
use crate::module_index::{self, Entry};
use crate::output::check_unique_generated;
use crate::{
    display_path, write_if_changed, Error, ForwardAlgorithm, GenerateOptions, Generated, Scalar,
};
use std::path::{Path, PathBuf};

/// Compiles model files into `$OUT_DIR` (or a chosen directory) from a build script.
///
/// ```no_run
/// // build.rs
/// fn main() -> Result<(), iqv_compiler::Error> {
///     iqv_compiler::Config::new().compile(&["models/arm.yaml"])?;
///     Ok(())
/// }
/// ```
/// and in `lib.rs`: `iqv_runtime::include_mechanism!(pub arm);`.
///
/// The module is named after the model's `name:`, not its file. `compile` prints the modules
/// it wrote (plain lines of the build script's output) and records them in an index in the
/// output directory that `include_mechanism!` checks, so that asking for a module no model is
/// named after fails with the names that were written. [`Config::require_modules`] makes the
/// build script itself fail on such a mismatch.
#[derive(Clone, Debug, Default)]
pub struct Config {
    out_dir: Option<PathBuf>,
    bake_parameters: bool,
    cargo_directives: Option<bool>,
    limits: Limits,
    only: Option<Vec<String>>,
    skip: Vec<String>,
    required: Vec<String>,
    scalar: Scalar,
    forward_algorithm: ForwardAlgorithm,
}

impl Config {
    /// Default configuration: write to `$OUT_DIR`, parameters as run-time fields.
    pub fn new() -> Config {
        Config::default()
    }

    /// Writes the generated modules here instead of `$OUT_DIR`.
    pub fn out_dir(&mut self, dir: impl Into<PathBuf>) -> &mut Config {
        self.out_dir = Some(dir.into());
        self
    }

    /// Bakes parameter defaults into the generated code as constants.
    pub fn bake_parameters(&mut self, bake: bool) -> &mut Config {
        self.bake_parameters = bake;
        self
    }

    /// The floating-point type of the generated code (default [`Scalar::F64`]). With
    /// [`Scalar::F32`] the modules implement `Dynamics<N, f32>` and the other traits for `f32`,
    /// through `iqv_runtime::codegen_f32`; every constant is rounded once to the nearest `f32`.
    /// The regressor's parameter maps stay `f64` (a floating base's regressor: E0106).
    pub fn scalar(&mut self, scalar: Scalar) -> &mut Config {
        self.scalar = scalar;
        self
    }

    /// The forward-dynamics algorithm of every model: by exact operation count
    /// ([`ForwardAlgorithm::Auto`], the default) or forced to `LᵀDL` or the articulated-body
    /// algorithm (E0129 for ABA on mimic joints, and for any forcing on a closed chain).
    pub fn forward_algorithm(&mut self, alg: ForwardAlgorithm) -> &mut Config {
        self.forward_algorithm = alg;
        self
    }

    /// Whether to print `cargo:rerun-if-changed` and `cargo:warning` lines (default: only
    /// when running under cargo, i.e. when `OUT_DIR` is set).
    pub fn cargo_directives(&mut self, on: bool) -> &mut Config {
        self.cargo_directives = Some(on);
        self
    }

    /// Generates only these quantities in every model, replacing the models' `generate:`
    /// lists: `dynamics`, `mass_matrix_dot`, `coriolis_matrix`, `factorizations`, `frames`,
    /// `tasks`, `constraints`, `frame:<link>`, `task:<name>` (see the model format reference).
    /// An unknown name is an error (E0101) naming the closest known one.
    pub fn quantities<S: AsRef<str>>(&mut self, names: &[S]) -> &mut Config {
        self.only = Some(names.iter().map(|n| n.as_ref().to_string()).collect());
        self
    }

    /// Leaves these quantities out of every model (same names as [`Config::quantities`]).
    pub fn skip<S: AsRef<str>>(&mut self, names: &[S]) -> &mut Config {
        self.skip = names.iter().map(|n| n.as_ref().to_string()).collect();
        self
    }

    /// Makes [`Config::compile`] fail unless these modules are among those it writes (the
    /// names `include_mechanism!` will be given), naming the closest written one.
    pub fn require_modules<S: AsRef<str>>(&mut self, names: &[S]) -> &mut Config {
        self.required = names.iter().map(|n| n.as_ref().to_string()).collect();
        self
    }

    /// Raises (or lowers) the size limit of a model file, default
    /// [`crate::input::MAX_INPUT_BYTES`].
    pub fn max_input_bytes(&mut self, bytes: u64) -> &mut Config {
        self.limits.max_input_bytes = bytes;
        self
    }

    /// Raises (or lowers) the limit on a model's YAML size after alias expansion, default
    /// [`crate::input::MAX_YAML_EXPANSION`].
    pub fn max_yaml_expansion(&mut self, units: u64) -> &mut Config {
        self.limits.max_yaml_expansion = units;
        self
    }

    /// Compiles every model. Either all files are written (each only if its bytes changed) or,
    /// if any model has an error, none is and the error lists the diagnostics of all of them.
    /// Two models with the same `name` (one output file) are an error too (E0090).
    pub fn compile(&self, models: &[impl AsRef<Path>]) -> Result<Vec<Generated>, Error> {
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR").map(PathBuf::from).ok_or_else(|| {
                Error::Usage(
                    "OUT_DIR is not set: call Config::compile from a build script or set Config::out_dir"
                        .into(),
                )
            })?,
        };
        let directives = self
            .cargo_directives
            .unwrap_or_else(|| std::env::var_os("OUT_DIR").is_some());
        let opts = GenerateOptions {
            bake_parameters: self.bake_parameters,
            regenerate: Some("cargo build (build.rs runs iqv_compiler::Config)".into()),
            only: self.only.clone(),
            skip: self.skip.clone(),
            progress: None,
            scalar: self.scalar,
            forward_algorithm: self.forward_algorithm,
        };
        let mut done = Vec::new();
        let mut failed = Vec::new();
        for path in models {
            let path = path.as_ref();
            if directives {
                println!("cargo:rerun-if-changed={}", path.display());
            }
            let file = display_path(path);
            let source = match input::read_source(path, &self.limits) {
                Ok(s) => s,
                Err(Error::Model(reports)) => {
                    failed.extend(reports);
                    continue;
                }
                Err(e) => return Err(e),
            };
            match input::generate_str_with(&file, &source, &opts, &self.limits) {
                Ok(g) => done.push((file, source, g)),
                Err(Error::Model(reports)) => failed.extend(reports),
                Err(e) => return Err(e),
            }
        }
        if !failed.is_empty() {
            return Err(Error::Model(failed));
        }
        check_unique_generated(&done)?;
        let written: Vec<Entry> = done
            .iter()
            .map(|(file, _, g)| Entry {
                module: g.module.clone(),
                file: file.clone(),
            })
            .collect();
        self.check_required(&written)?;
        for (_, _, g) in &done {
            if directives {
                for line in g.warnings.short().lines() {
                    println!("cargo:warning={line}");
                }
            }
            let path = out_dir.join(format!("{}.rs", g.module));
            write_if_changed(&path, g.code.as_bytes())?;
        }
        module_index::update(&out_dir, &written)?;
        if directives {
            // Not warnings (they would show on every build): the build script's output, for
            // `cargo build -vv` and target/*/build/*/output.
            for e in &written {
                println!(
                    "iqv: wrote module `{m}` ({}) from {}: include it with \
                     `iqv_runtime::include_mechanism!({m})`",
                    out_dir.join(format!("{}.rs", e.module)).display(),
                    e.file,
                    m = e.module
                );
            }
        }
        Ok(done.into_iter().map(|(_, _, g)| g).collect())
    }

    /// [`Config::require_modules`] against the modules of this call.
    fn check_required(&self, written: &[Entry]) -> Result<(), Error> {
        let missing: Vec<&String> = self
            .required
            .iter()
            .filter(|r| !written.iter().any(|w| &w.module == *r))
            .collect();
        let Some(first) = missing.first() else {
            return Ok(());
        };
        let closest = written
            .iter()
            .map(|w| (strsim::damerau_levenshtein(first, &w.module), w))
            .min_by_key(|(d, _)| *d)
            .map(|(_, w)| format!(" (did you mean `{}`, from {}?)", w.module, w.file))
            .unwrap_or_default();
        Err(Error::Usage(format!(
            "error: Config::require_modules: no model is named `{first}`{closest}; the models \
             compiled are {}. A module is named after its model's `name:`, not its file",
            if written.is_empty() {
                "none".to_string()
            } else {
                module_index::listing(written)
            }
        )))
    }
}
