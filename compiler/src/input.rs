//! Reading model files: bounded in size, decoded as UTF-8 with a located diagnostic, parsed
//! under the [`Limits`].
//!
//! Every entry point that starts from a path (`load_model`, `generate`, [`crate::Config`], the
//! CLI) reads through [`read_source`], so `iqv check /dev/zero` stops at the size limit instead
//! of growing without bound, and a file that is not UTF-8 gets a diagnostic at its first bad
//! byte (which `load_model_str(&str)` cannot give: a `&str` is UTF-8 by construction).

use crate::diag::{Diagnostic, Location, Report};
use crate::{generate_model, model, parse, Error, GenerateOptions, Generated};
use std::io::Read;
use std::path::Path;

/// Largest input file read, in bytes (1 MiB). The bundled models are under 7 KB and a generated
/// 64-link chain about 25 KB. A file at the limit still costs seconds: a flat 8 MB list of
/// numbers took 68 s and 1.5 GB to be refused (debug build), most of it in YAML loading and
/// position indexing, so the limit is not much above what a real model needs.
pub const MAX_INPUT_BYTES: u64 = 1 << 20;

/// Largest YAML document after alias expansion, counted as one unit per node plus the bytes of
/// every scalar (2 Mi units). Without aliases a document's expanded size is at most about its
/// length in bytes, so a file under [`MAX_INPUT_BYTES`] that does not multiply itself through
/// aliases stays below it; 31 KB of aliases used to expand to 40 M scalars (46 s, 2.2 GB).
pub const MAX_YAML_EXPANSION: u64 = 2 << 20;

/// Input limits. [`Limits::default`] uses [`MAX_INPUT_BYTES`] and [`MAX_YAML_EXPANSION`]; raise
/// them with [`crate::Config::max_input_bytes`] / [`crate::Config::max_yaml_expansion`] or the
/// CLI's `--max-input-bytes` / `--max-yaml-expansion` for a machine-generated model that needs
/// more.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest model file in bytes.
    pub max_input_bytes: u64,
    /// Largest expanded YAML size (nodes plus scalar bytes, aliases expanded).
    pub max_yaml_expansion: u64,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            max_input_bytes: MAX_INPUT_BYTES,
            max_yaml_expansion: MAX_YAML_EXPANSION,
        }
    }
}

/// Reads a model file, at most `limits.max_input_bytes` of it, and decodes it as UTF-8.
pub fn read_source(path: &Path, limits: &Limits) -> Result<String, Error> {
    read_source_as(path, &crate::display_path(path), limits)
}

/// [`read_source`], naming the file `file_name` in diagnostics (e.g. relative to a root).
pub fn read_source_as(path: &Path, file_name: &str, limits: &Limits) -> Result<String, Error> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    // One byte past the limit tells "exactly at the limit" from "over it" without reading more.
    file.take(limits.max_input_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    decode(file_name, bytes, limits)
}

/// Checks the size of model bytes and decodes them as UTF-8; both failures are diagnostics.
pub fn decode(file_name: &str, bytes: Vec<u8>, limits: &Limits) -> Result<String, Error> {
    if bytes.len() as u64 > limits.max_input_bytes {
        return Err(too_large(file_name, limits));
    }
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let bad_len = e.utf8_error().error_len().unwrap_or(1);
        let bad: Vec<String> = e.as_bytes()[valid..valid + bad_len]
            .iter()
            .map(|b| format!("0x{b:02X}"))
            .collect();
        // Render the lossy text: the valid prefix is unchanged, so byte offsets up to the first
        // bad byte are the same in both; the bad byte itself becomes one U+FFFD.
        let shown = String::from_utf8_lossy(e.as_bytes()).into_owned();
        let line_start = shown[..valid].rfind('\n').map_or(0, |i| i + 1);
        let location = Location {
            line: shown[..valid].matches('\n').count() + 1,
            column: shown[line_start..valid].chars().count() + 1,
            start: valid,
            end: valid + char::REPLACEMENT_CHARACTER.len_utf8(),
        };
        let d = Diagnostic::error(
            "E0005",
            format!(
                "the file is not valid UTF-8: {} at byte offset {valid}",
                bad.join(" ")
            ),
        )
        .located(Some(location))
        .label("invalid UTF-8")
        .help("model files are UTF-8 text; re-save the file as UTF-8 (e.g. `iconv -t UTF-8`)");
        Error::Model(vec![Report {
            file: file_name.to_string(),
            source: shown,
            diagnostics: vec![d],
        }])
    })
}

fn too_large(file_name: &str, limits: &Limits) -> Error {
    let d = Diagnostic::error(
        "E0008",
        format!(
            "the file is larger than the input limit of {} bytes",
            limits.max_input_bytes
        ),
    )
    .help(
        "models and URDFs are small text files; if this one really is this large, raise the \
         limit with `--max-input-bytes` or `Config::max_input_bytes`",
    );
    Error::Model(vec![Report {
        file: file_name.to_string(),
        source: String::new(),
        diagnostics: vec![d],
    }])
}

/// Parses and validates model text under `limits`.
pub fn load_model_str_with(
    file_name: &str,
    source: &str,
    limits: &Limits,
) -> Result<(model::Model, Report), Error> {
    if source.len() as u64 > limits.max_input_bytes {
        return Err(too_large(file_name, limits));
    }
    let parsed = parse::parse_with(file_name, source, limits).map_err(|r| Error::Model(vec![r]))?;
    model::lower(file_name, source, &parsed).map_err(|r| Error::Model(vec![r]))
}

/// Parses and validates model bytes (as read from a file, not yet known to be UTF-8).
pub fn load_model_bytes(
    file_name: &str,
    bytes: Vec<u8>,
    limits: &Limits,
) -> Result<(model::Model, Report), Error> {
    let source = decode(file_name, bytes, limits)?;
    load_model_str_with(file_name, &source, limits)
}

/// Reads, parses and validates a model file under `limits`.
pub fn load_model_with(path: &Path, limits: &Limits) -> Result<(model::Model, Report), Error> {
    let source = read_source(path, limits)?;
    load_model_str_with(&crate::display_path(path), &source, limits)
}

/// Compiles model text under `limits`.
pub fn generate_str_with(
    file_name: &str,
    source: &str,
    opts: &GenerateOptions,
    limits: &Limits,
) -> Result<Generated, Error> {
    crate::guard(file_name, source, || {
        let (model, warnings) = load_model_str_with(file_name, source, limits)?;
        generate_model(&model, file_name, warnings, opts)
    })
}

/// Everything [`generate_str_with`] checks, without keeping the code: `iqv check` accepts
/// exactly the models `iqv generate` compiles with the same options (`--bake` folds the
/// parameter defaults, which can make a quantity singular or overflow that is fine with
/// run-time parameters). On success the report holds the warnings.
pub fn check_str_with(
    file_name: &str,
    source: &str,
    opts: &GenerateOptions,
    limits: &Limits,
) -> Result<(model::Model, Report), Error> {
    let mut model = None;
    let g = crate::guard(file_name, source, || {
        let (m, warnings) = load_model_str_with(file_name, source, limits)?;
        let g = generate_model(&m, file_name, warnings, opts);
        model = Some(m);
        g
    })?;
    let model = model.expect("internal compiler error: a generated model without a model");
    Ok((model, g.warnings))
}

/// Reads a model file (under `limits`) and checks it as [`check_str_with`] does.
pub fn check_with(
    path: &Path,
    opts: &GenerateOptions,
    limits: &Limits,
) -> Result<(model::Model, Report), Error> {
    let source = read_source(path, limits)?;
    check_str_with(&crate::display_path(path), &source, opts, limits)
}
