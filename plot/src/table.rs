//! A simulation log read back from CSV: named numeric channels, with units where the header
//! carries them.
//!
//! The format is what `iqv_runtime::sim::Log::write_csv` and `DaeLog::write_csv` write: a header
//! row of channel names (quoted where they hold a comma or a quote), then one row per sample.
//! Cells are numbers in any form `str::parse::<f64>` reads (`0.1`, `1e-7`, `NaN`, `inf`),
//! `true`/`false` (1/0), or empty (missing: NaN).
//!
//! **Units** come from the header: a name ending in a bracketed unit, `q1 [rad]`, is the
//! channel `q1` in `rad` (the runtime's channel names are free text, so a controller's
//! diagnostic or a user channel can carry its unit this way). Without one, the runtime's fixed
//! columns get theirs: `t` in s, the energies `T` and `V` in J. Joint positions, velocities and
//! torques stay without a unit unless the header says it, because the log does not know
//! whether a joint is revolute or prismatic.
//!
//! **Phases**: a channel whose unit is `phase` (`contact [phase]`) is an on/off signal; a plot
//! shades the samples where it is non-zero instead of drawing it as a line.

use std::path::{Path, PathBuf};

/// The unit that marks an on/off channel drawn as shaded intervals.
pub const PHASE_UNIT: &str = "phase";

/// One column of a log.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// The header without its unit.
    pub name: String,
    pub unit: Option<String>,
    pub values: Vec<f64>,
}

impl Channel {
    /// Whether this is an on/off channel (unit [`PHASE_UNIT`]).
    #[must_use]
    pub fn is_phase(&self) -> bool {
        self.unit.as_deref() == Some(PHASE_UNIT)
    }
}

/// A log: channels of equal length, in header order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub channels: Vec<Channel>,
    /// The file name used in messages (empty for a table built in memory).
    pub source: String,
    /// The 1-based line each row starts on (empty for a table built in memory).
    pub lines: Vec<usize>,
}

/// What can be wrong with a log or a channel selection; each message names the file and,
/// for a cell, its line and column (both 1-based).
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("cannot read {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: the log is empty (no header row)")]
    NoHeader { file: String },
    #[error("{file}: the log has a header ({channels} channels) but no data rows")]
    NoRows { file: String, channels: usize },
    #[error("{file}:{line}: a row has {found} cells, the header has {expected}")]
    Ragged {
        file: String,
        line: usize,
        found: usize,
        expected: usize,
    },
    #[error(
        "{file}:{line}:{column}: cell `{cell}` in channel `{channel}` is not a number \
         (numbers, NaN, inf, true/false or an empty cell)"
    )]
    NotNumeric {
        file: String,
        line: usize,
        column: usize,
        channel: String,
        cell: String,
    },
    #[error("{file}:{line}: a quoted cell is not closed")]
    OpenQuote { file: String, line: usize },
    #[error(
        "no channel matches `{pattern}`{}; the log has: {}",
        suggestion.as_ref().map(|s| format!(" (did you mean {s}?)")).unwrap_or_default(),
        available.join(", ")
    )]
    UnknownChannel {
        pattern: String,
        /// A near name (or `q*` for a family `q1..qN`), already quoted for the message.
        suggestion: Option<String>,
        available: Vec<String>,
    },
    #[error("nothing to plot: every channel is the x axis or a phase ({})", available.join(", "))]
    NothingToPlot { available: Vec<String> },
    #[error(
        "{file}:{line}: the x channel `{channel}` is `{value:?}` here; the x axis needs a \
         finite value in every row"
    )]
    NonFiniteX {
        file: String,
        line: usize,
        channel: String,
        value: f64,
    },
    #[error(
        "{file}: channel `{channel}` has no finite value (all {rows} cells are NaN, inf or \
         empty); leave it out of the selection"
    )]
    NoFiniteValue {
        file: String,
        channel: String,
        rows: usize,
    },
}

/// Splits `name [unit]` into the name and the unit; falls back to the runtime's known units.
#[must_use]
pub fn split_unit(header: &str) -> (String, Option<String>) {
    let h = header.trim();
    if let Some(open) = h.strip_suffix(']').and_then(|s| s.rfind('[')) {
        let name = h[..open].trim_end();
        let unit = h[open + 1..h.len() - 1].trim();
        if !name.is_empty() && !unit.is_empty() {
            return (name.to_string(), Some(unit.to_string()));
        }
    }
    let known = match h {
        "t" => Some("s"),
        "T" | "V" => Some("J"),
        _ => None,
    };
    (h.to_string(), known.map(str::to_string))
}

/// The cells of one CSV record starting at `lines[*at]`; a quoted cell may span lines.
fn record(file: &str, lines: &[&str], at: &mut usize) -> Result<Vec<(String, bool)>, LogError> {
    let first = *at;
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut in_quotes = false;
    let mut line = lines[*at];
    *at += 1;
    loop {
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match (in_quotes, c) {
                (true, '"') if chars.peek() == Some(&'"') => {
                    chars.next();
                    cell.push('"');
                }
                (true, '"') => in_quotes = false,
                (true, c) => cell.push(c),
                (false, '"') if cell.trim().is_empty() => {
                    cell.clear();
                    in_quotes = true;
                    quoted = true;
                }
                (false, ',') => {
                    cells.push((std::mem::take(&mut cell), std::mem::take(&mut quoted)))
                }
                (false, c) => cell.push(c),
            }
        }
        if !in_quotes {
            break;
        }
        match lines.get(*at) {
            Some(next) => {
                cell.push('\n');
                line = next;
                *at += 1;
            }
            None => {
                return Err(LogError::OpenQuote {
                    file: file.to_string(),
                    line: first + 1,
                })
            }
        }
    }
    cells.push((cell, quoted));
    Ok(cells)
}

fn number(cell: &str) -> Option<f64> {
    match cell.trim() {
        "" => Some(f64::NAN),
        "true" => Some(1.0),
        "false" => Some(0.0),
        s => s.parse().ok(),
    }
}

impl Table {
    /// Reads a CSV log from `path`.
    ///
    /// # Errors
    /// [`LogError::Io`], or a format error of [`Table::parse_csv`].
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Table, LogError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| LogError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Table::parse_csv(&path.display().to_string(), &text)
    }

    /// Parses CSV text; `file` names it in error messages.
    ///
    /// # Errors
    /// No header, no data rows, a row of the wrong length, a cell that is not a number, an
    /// unclosed quote.
    pub fn parse_csv(file: &str, text: &str) -> Result<Table, LogError> {
        let lines: Vec<&str> = text.lines().collect();
        let mut at = 0;
        while lines.get(at).is_some_and(|l| l.trim().is_empty()) {
            at += 1;
        }
        if at >= lines.len() {
            return Err(LogError::NoHeader { file: file.into() });
        }
        let mut channels: Vec<Channel> = record(file, &lines, &mut at)?
            .into_iter()
            .map(|(h, _)| {
                let (name, unit) = split_unit(&h);
                Channel {
                    name,
                    unit,
                    values: Vec::new(),
                }
            })
            .collect();
        let mut row_lines = Vec::new();
        while at < lines.len() {
            let line = at + 1;
            if lines[at].trim().is_empty() {
                at += 1;
                continue;
            }
            let cells = record(file, &lines, &mut at)?;
            if cells.len() != channels.len() {
                return Err(LogError::Ragged {
                    file: file.into(),
                    line,
                    found: cells.len(),
                    expected: channels.len(),
                });
            }
            for (k, ((cell, _), ch)) in cells.iter().zip(&mut channels).enumerate() {
                let v = number(cell).ok_or_else(|| LogError::NotNumeric {
                    file: file.into(),
                    line,
                    column: k + 1,
                    channel: ch.name.clone(),
                    cell: cell.clone(),
                })?;
                ch.values.push(v);
            }
            row_lines.push(line);
        }
        if channels.first().is_none_or(|c| c.values.is_empty()) {
            return Err(LogError::NoRows {
                file: file.into(),
                channels: channels.len(),
            });
        }
        Ok(Table {
            channels,
            source: file.to_string(),
            lines: row_lines,
        })
    }

    /// The line row `i` starts on (1-based; `i + 2` for a table built in memory, as if it had
    /// been written with one header line).
    #[must_use]
    pub fn line(&self, row: usize) -> usize {
        self.lines.get(row).copied().unwrap_or(row + 2)
    }

    /// The name used in messages: the file, or `log` for a table built in memory.
    #[must_use]
    pub fn file(&self) -> &str {
        if self.source.is_empty() {
            "log"
        } else {
            &self.source
        }
    }

    /// A table from names (headers, optionally with `[unit]`) and columns, e.g. from a
    /// runtime `Log`: `Table::from_columns(log.names(), log.names().iter().map(|n| log.column(n).unwrap()))`.
    pub fn from_columns<'a, S: AsRef<str>>(
        headers: impl IntoIterator<Item = S>,
        columns: impl IntoIterator<Item = &'a [f64]>,
    ) -> Table {
        Table {
            channels: headers
                .into_iter()
                .zip(columns)
                .map(|(h, values)| {
                    let (name, unit) = split_unit(h.as_ref());
                    Channel {
                        name,
                        unit,
                        values: values.to_vec(),
                    }
                })
                .collect(),
            ..Table::default()
        }
    }

    /// The channel called `name` (without its unit).
    #[must_use]
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// The channel names, in order.
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        self.channels.iter().map(|c| c.name.clone()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_from_brackets_or_the_runtime_names() {
        assert_eq!(split_unit("q1 [rad]"), ("q1".into(), Some("rad".into())));
        assert_eq!(split_unit("t"), ("t".into(), Some("s".into())));
        assert_eq!(split_unit("T"), ("T".into(), Some("J".into())));
        assert_eq!(split_unit("tau1"), ("tau1".into(), None));
        assert_eq!(split_unit("[x]"), ("[x]".into(), None));
    }

    #[test]
    fn quoted_headers_and_special_values_parse() {
        let t = Table::parse_csv(
            "log.csv",
            "t,\"a,b [m]\",\"say \"\"hi\"\"\",c [phase]\n0,NaN,inf,true\n0.5,,-1e-7,false\n",
        )
        .unwrap();
        assert_eq!(t.names(), ["t", "a,b", "say \"hi\"", "c"]);
        assert_eq!(t.channels[1].unit.as_deref(), Some("m"));
        assert!(t.channels[3].is_phase());
        assert!(t.channels[1].values.iter().all(|v| v.is_nan()));
        assert_eq!(t.channels[2].values, [f64::INFINITY, -1e-7]);
        assert_eq!(t.channels[3].values, [1.0, 0.0]);
    }

    #[test]
    fn bad_input_says_where() {
        let e = Table::parse_csv("log.csv", "t,q1\n0,1\n0.1,x1\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "log.csv:3:2: cell `x1` in channel `q1` is not a number (numbers, NaN, inf, \
             true/false or an empty cell)"
        );
        let e = Table::parse_csv("log.csv", "t,q1\n0,1,2\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "log.csv:2: a row has 3 cells, the header has 2"
        );
        let e = Table::parse_csv("log.csv", "\n\n").unwrap_err();
        assert_eq!(e.to_string(), "log.csv: the log is empty (no header row)");
        let e = Table::parse_csv("log.csv", "t,q1\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "log.csv: the log has a header (2 channels) but no data rows"
        );
        let e = Table::parse_csv("log.csv", "t,\"q1\n0,1\n").unwrap_err();
        assert_eq!(e.to_string(), "log.csv:1: a quoted cell is not closed");
    }
}
