//! Writing generated files: each through a fresh temporary file that is renamed into place, and
//! never two models onto one file.

use crate::diag::{Diagnostic, Report};
use crate::parse::Locator;
use crate::{Error, Generated};
use std::io::{Read, Write};
use std::path::Path;

/// Writes `bytes` to `path` unless the file already holds exactly them; returns whether the
/// file changed.
///
/// The bytes go to a temporary file in the same directory, created by `tempfile` with a random
/// name and an exclusive open (`O_CREAT | O_EXCL`, which does not follow a symlink planted at
/// that name), and are then renamed over `path` (a symlink at `path` itself is replaced, not
/// followed). A reader never sees a half-written file, and every failure removes the temporary
/// file. An existing file keeps its permissions; a new one gets the usual `0o666 & !umask`.
pub fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<bool, Error> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    // Only a regular file of the same length can already hold the bytes; this also keeps a
    // symlink to `/dev/zero` or a huge file from being read.
    let old = std::fs::symlink_metadata(path).ok().filter(|m| m.is_file());
    if let Some(meta) = &old {
        if meta.len() == bytes.len() as u64 && holds(path, bytes) {
            return Ok(false);
        }
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    // Dropping `tmp` on any error below deletes the temporary file.
    let mut tmp = builder.tempfile_in(dir).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    if let Some(meta) = &old {
        tmp.as_file()
            .set_permissions(meta.permissions())
            .map_err(io)?;
    }
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(true)
}

/// Whether the file at `path` holds exactly `bytes` (read no further than their length + 1).
fn holds(path: &Path, bytes: &[u8]) -> bool {
    let Ok(f) = std::fs::File::open(path) else {
        return false;
    };
    let mut old = Vec::with_capacity(bytes.len());
    f.take(bytes.len() as u64 + 1)
        .read_to_end(&mut old)
        .is_ok_and(|_| old == bytes)
}

/// One model of a run: its file name as shown, its text and the module it generates.
#[derive(Copy, Clone, Debug)]
pub struct Planned<'a> {
    pub file: &'a str,
    pub source: &'a str,
    pub module: &'a str,
}

/// [`check_unique_modules`] of a run's generated models, each with its file name and source.
pub fn check_unique_generated(all: &[(String, String, Generated)]) -> Result<(), Error> {
    let planned: Vec<Planned<'_>> = all
        .iter()
        .map(|(file, source, g)| Planned {
            file,
            source,
            module: &g.module,
        })
        .collect();
    check_unique_modules(&planned)
}

/// Refuses a run in which two models would write the same `<module>.rs` (E0090), before
/// anything is written. Names that differ only in case collide too: they are one file on a
/// case-insensitive file system. Each later model gets a diagnostic at its `name` that names
/// the earlier file.
pub fn check_unique_modules(models: &[Planned<'_>]) -> Result<(), Error> {
    let mut reports = Vec::new();
    for (i, m) in models.iter().enumerate() {
        let key = m.module.to_lowercase();
        let Some(first) = models[..i].iter().find(|o| o.module.to_lowercase() == key) else {
            continue;
        };
        let message = if first.file == m.file {
            format!(
                "`{}` is given twice: both would be written to `{}.rs`",
                m.file, m.module
            )
        } else if first.module == m.module {
            format!(
                "model name `{}` is also the name of `{}`: both would be written to `{}.rs`",
                m.module, first.file, m.module
            )
        } else {
            format!(
                "model name `{}` differs only in case from `{}` in `{}`: the two files collide on \
                 a case-insensitive file system",
                m.module, first.module, first.file
            )
        };
        let locator = Locator::new(m.source);
        let d = Diagnostic::error("E0090", message)
            .at("name")
            .located(locator.node(m.source, "name"))
            .label("a second model with this name")
            .help(if first.file == m.file {
                "list each model file once"
            } else {
                "give one of the models another `name`: the module and file are named after it"
            });
        reports.push(Report {
            file: m.file.to_string(),
            source: m.source.to_string(),
            diagnostics: vec![d],
        });
    }
    if reports.is_empty() {
        Ok(())
    } else {
        Err(Error::Model(reports))
    }
}
