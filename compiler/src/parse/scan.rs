//! A pass over the YAML events before serde sees the text: the findings serde reports badly or
//! too late.
//!
//! * **Alias expansion** (E0009). serde_yaml replays an alias's events every time it is used,
//!   so 32 KB of nested aliases became 1.5 GB and 41 s. Here each anchor's expanded size is
//!   computed once, from its events and the sizes of the aliases inside it, so the pass is linear
//!   in the text; the document is refused as soon as its total passes the limit.
//! * **Nesting deeper than [`MAX_YAML_DEPTH`]** (E0009), refused before libyaml's scanner, which
//!   is quadratic in the depth, reads it all.
//! * **More than one document** (E0006), located at the second document's start.
//! * **An unclosed `[` or `{`** (E0007), located at the bracket. serde_yaml reports a syntax
//!   error only when deserialization reaches it, so an earlier type error used to win.
//! * Any other syntax error is returned as a [`Finding::Syntax`] for the caller to fall back on
//!   when serde's own error is not a syntax error.
//!
//! The pass keeps its own stack of open collections: no recursion, whatever the nesting depth.

use super::Locator;
use crate::diag::{Diagnostic, Location};
use crate::input::Limits;
use yaml_rust2::parser::{Event, Parser};
use yaml_rust2::scanner::Marker;

/// What the pass found.
#[derive(Debug)]
pub enum Finding {
    /// A diagnostic to report instead of anything serde would say.
    Error(Box<Diagnostic>),
    /// A YAML syntax error (E0001) to report if serde's own error is not one.
    Syntax(Box<Diagnostic>),
}

/// Deepest YAML nesting accepted: serde_yaml's own recursion limit. It checks only after
/// libyaml has read the whole text, and libyaml's scanner is quadratic in the flow depth
/// (100 000 nested `[` took minutes), so the pass refuses deeper nesting first, in linear time.
pub const MAX_YAML_DEPTH: usize = 128;

struct Open {
    /// Anchor id of the collection (0: none).
    anchor: usize,
    /// Expanded size so far: this node plus its children.
    size: u64,
    /// Where a flow collection's bracket is (`None` for block collections).
    bracket: Option<(Marker, char)>,
}

/// Scans `source`; `Ok(())` when serde can take it from here.
pub fn scan(source: &str, locator: &Locator, limits: &Limits) -> Result<(), Finding> {
    let mut parser = Parser::new_from_str(source);
    // Expanded size of every anchor seen so far, by anchor id.
    let mut anchors: Vec<u64> = Vec::new();
    let mut stack: Vec<Open> = Vec::new();
    // Expanded size of everything seen so far, open collections included.
    let mut total: u64 = 0;
    let mut documents = 0usize;
    let mut chars = Cursor::new(source);
    let at = |m: &Marker, len: usize| locator.at_line_col(source, m.line(), m.col() + 1, len);
    loop {
        let (event, mark) = match parser.next_token() {
            Ok(x) => x,
            Err(e) => return Err(syntax_finding(source, locator, &stack, &e)),
        };
        // The expanded size of a node that is complete with this event, and its anchor.
        let done: Option<(u64, usize)> = match event {
            Event::StreamEnd => return Ok(()),
            Event::DocumentStart => {
                documents += 1;
                if documents == 2 {
                    return Err(Finding::Error(Box::new(second_document(at(&mark, 3)))));
                }
                None
            }
            Event::Scalar(ref text, _, anchor, _) => Some((1 + text.len() as u64, anchor)),
            Event::Alias(id) => Some((anchors.get(id).copied().unwrap_or(0), 0)),
            Event::SequenceStart(anchor, _) | Event::MappingStart(anchor, _) => {
                if stack.len() >= MAX_YAML_DEPTH {
                    return Err(Finding::Error(Box::new(too_deep(at(&mark, 1)))));
                }
                total = total.saturating_add(1);
                let bracket = chars
                    .at(mark.line(), mark.col())
                    .filter(|c| matches!(c, '[' | '{'))
                    .map(|c| (mark, c));
                stack.push(Open {
                    anchor,
                    size: 1,
                    bracket,
                });
                None
            }
            Event::SequenceEnd | Event::MappingEnd => stack.pop().map(|o| (o.size, o.anchor)),
            Event::Nothing | Event::StreamStart | Event::DocumentEnd => None,
        };
        let Some((size, anchor)) = done else {
            continue;
        };
        if anchor > 0 {
            if anchors.len() <= anchor {
                anchors.resize(anchor + 1, 0);
            }
            anchors[anchor] = size;
        }
        if let Some(parent) = stack.last_mut() {
            parent.size = parent.size.saturating_add(size);
        }
        if !matches!(event, Event::SequenceEnd | Event::MappingEnd) {
            // A collection's own unit was counted at its start, its children as they came.
            total = total.saturating_add(size);
        }
        if total > limits.max_yaml_expansion {
            return Err(Finding::Error(Box::new(too_expanded(at(&mark, 1), limits))));
        }
    }
}

/// The character at a marker's line and column. Markers arrive in source order, so the cursor
/// moves forward along a line instead of counting characters from its start each time (which
/// was quadratic on one long line of many collections).
struct Cursor<'a> {
    source: &'a str,
    line_starts: Vec<usize>,
    /// (1-based line, 0-based column in characters, byte offset) of the last lookup.
    last: (usize, usize, usize),
}

impl<'a> Cursor<'a> {
    fn new(source: &'a str) -> Cursor<'a> {
        let mut line_starts = vec![0];
        line_starts.extend(source.match_indices('\n').map(|(i, _)| i + 1));
        Cursor {
            source,
            line_starts,
            last: (0, 0, 0),
        }
    }

    fn at(&mut self, line: usize, col: usize) -> Option<char> {
        let (l, c, b) = self.last;
        let (mut c, mut b) = if l == line && c <= col {
            (c, b)
        } else {
            (0, *self.line_starts.get(line.checked_sub(1)?)?)
        };
        while c < col {
            b += self.source[b..].chars().next()?.len_utf8();
            c += 1;
        }
        self.last = (line, c, b);
        self.source[b..].chars().next()
    }
}

/// Whether a line after the bracket's, up to the error's, is indented no deeper than the
/// bracket's line: the flow collection ran into the block structure that follows it, which is
/// what an unclosed bracket looks like (a flow collection that wraps legitimately is indented).
fn dedented(source: &str, bracket: &Marker, error: &Marker) -> bool {
    let indent = |l: &str| l.len() - l.trim_start_matches(' ').len();
    let mut lines = source.lines().skip(bracket.line().saturating_sub(1));
    let Some(first) = lines.next() else {
        return false;
    };
    let base = indent(first);
    lines
        .take(error.line().saturating_sub(bracket.line()))
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .any(|l| indent(l) <= base)
}

fn second_document(location: Location) -> Diagnostic {
    Diagnostic::error("E0006", "the file holds more than one YAML document")
        .located(Some(location))
        .label("a second document starts here")
        .help("a model file is one document: remove this `---` line and what follows, or put each model in its own file")
}

fn too_deep(location: Location) -> Diagnostic {
    Diagnostic::error(
        "E0009",
        format!("the YAML nests more than {MAX_YAML_DEPTH} collections deep"),
    )
    .located(Some(location))
    .label("the nesting passes the limit here")
    .help("a model nests a few levels deep; check for runaway `[` or `{`")
}

fn too_expanded(location: Location, limits: &Limits) -> Diagnostic {
    Diagnostic::error(
        "E0009",
        format!(
            "the YAML expands to more than {} nodes and scalar bytes through aliases",
            limits.max_yaml_expansion
        ),
    )
    .located(Some(location))
    .label("the expansion passes the limit here")
    .help(
        "write the repeated parts out or use fewer nested aliases; if the model really is this \
         large, raise the limit with `--max-yaml-expansion` or `Config::max_yaml_expansion`",
    )
}

fn syntax_finding(
    source: &str,
    locator: &Locator,
    stack: &[Open],
    e: &yaml_rust2::ScanError,
) -> Finding {
    let m = e.marker();
    let at_error = locator.at_line_col(source, m.line(), m.col() + 1, 1);
    let at_end = source[at_error.start.min(source.len())..].trim().is_empty();
    if e.info().contains("recursion limit") {
        // yaml-rust2's scanner stops at 256 open flow collections, possibly before the parser
        // has emitted the 128 starts that the depth check counts.
        return Finding::Error(Box::new(too_deep(at_error)));
    }
    let open = stack.iter().rev().find_map(|o| o.bracket);
    match open {
        Some((mark, bracket))
            if e.info().contains("flow") || at_end || dedented(source, &mark, m) =>
        {
            let (kind, close) = if bracket == '[' {
                ("sequence", ']')
            } else {
                ("mapping", '}')
            };
            let d = Diagnostic::error("E0007", format!("unclosed `{bracket}`"))
                .located(Some(locator.at_line_col(
                    source,
                    mark.line(),
                    mark.col() + 1,
                    1,
                )))
                .label(format!("this flow {kind} is not closed"))
                .help(format!(
                    "close it with `{close}`; the parser gave up at line {}, column {}{}",
                    at_error.line,
                    at_error.column,
                    if at_end { " (the end of the file)" } else { "" }
                ));
            Finding::Error(Box::new(d))
        }
        _ => Finding::Syntax(Box::new(
            Diagnostic::error("E0001", e.info().to_string())
                .located(Some(at_error))
                .label("YAML syntax error"),
        )),
    }
}
