//! Stage 1: model text → [`ast::ModelFile`] plus a [`Locator`] for positions.

pub mod ast;
pub mod locate;
pub mod scan;
pub mod syntax;

use crate::diag::{Diagnostic, Report};
use crate::input::Limits;
pub use locate::Locator;

/// A parsed (not yet validated) model file.
#[derive(Debug)]
pub struct Parsed {
    pub file: ast::ModelFile,
    pub locator: Locator,
}

/// Parses model text under the default [`Limits`]. On failure the report holds the YAML or
/// type error with its position.
pub fn parse(file_name: &str, source: &str) -> Result<Parsed, Report> {
    parse_with(file_name, source, &Limits::default())
}

/// Parses model text under `limits`: the event pass of [`scan`] first (alias expansion, several
/// documents, unclosed brackets), then serde.
pub fn parse_with(file_name: &str, source: &str, limits: &Limits) -> Result<Parsed, Report> {
    let report = |d| Report {
        file: file_name.to_string(),
        source: source.to_string(),
        diagnostics: vec![d],
    };
    let locator = Locator::new(source);
    let syntax = match scan::scan(source, &locator, limits) {
        Ok(()) => None,
        Err(scan::Finding::Error(d)) => return Err(report(*d)),
        Err(scan::Finding::Syntax(d)) => Some(*d),
    };
    match serde_yaml::from_str::<ast::ModelFile>(source) {
        // The scan's parser and serde's differ at the edges; serde has the last word on success.
        Ok(file) => Ok(Parsed { file, locator }),
        Err(e) => {
            let d = serde_diagnostic(&e, source, &locator);
            // serde reports a syntax error only once deserialization reaches it, so a type error
            // before it would win: the syntax error is the real problem.
            Err(report(match syntax {
                Some(s) if d.code != "E0001" => s,
                _ => d,
            }))
        }
    }
}

/// Turns a serde_yaml error into a diagnostic: syntax errors (E0001), unknown fields (E0003),
/// missing fields (E0004) and every other type or value error (E0002).
fn serde_diagnostic(e: &serde_yaml::Error, source: &str, locator: &Locator) -> Diagnostic {
    let full = e.to_string();
    // serde_yaml appends " at line L column C"; the location is reported separately.
    let text = match full.find(" at line ") {
        Some(i) => &full[..i],
        None => &full[..],
    };
    // Data errors are prefixed with the YAML path ("joints[0].type: unknown variant ...").
    let (path, message) = match text.split_once(": ") {
        Some((p, m)) if !p.contains(' ') && !p.is_empty() => (p.to_string(), m.to_string()),
        _ => (String::new(), text.to_string()),
    };
    let (code, label) = if message.contains("more than one document") {
        ("E0006", "a second document")
    } else if message.starts_with("unknown field") {
        ("E0003", "unknown field")
    } else if message.starts_with("missing field") {
        ("E0004", "missing field")
    } else if message.starts_with("duplicate field") {
        ("E0020", "duplicate key")
    } else if e.location().is_some() && path.is_empty() && !message.contains("invalid") {
        ("E0001", "YAML syntax error")
    } else {
        ("E0002", "invalid value")
    };
    let location = e
        .location()
        .map(|l| locator.at_line_col(source, l.line(), l.column(), 1));
    let mut d = Diagnostic::error(code, message.clone())
        .at(path)
        .located(location)
        .label(label);
    if code == "E0003" {
        d = d.help("remove the field or fix its spelling; the expected fields are listed above");
    } else if message.contains("invalid length") {
        d = d.help(
            "check the number of entries (vectors have 3, inertia has up to 6 named components)",
        );
    }
    d
}
