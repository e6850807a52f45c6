//! Positions of YAML nodes by path (`joints[1].dh.a` → line 12, column 15).
//!
//! serde gives typed values but no spans, so the same text is also read event by event with
//! yaml-rust2's marked parser and every node's start position is recorded under its path.

use crate::diag::Location;
use std::collections::HashMap;
use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::{Marker, TScalarStyle};

/// Where a node starts, and whether it is a quoted scalar (its text starts one column later).
#[derive(Copy, Clone, Debug)]
struct Entry {
    line: usize,
    col: usize,
    quoted: bool,
    /// Characters of a scalar's text (0 for collections: underline to the end of the line).
    len: usize,
}

/// Path → position for one document.
#[derive(Debug, Default)]
pub struct Locator {
    entries: HashMap<String, Entry>,
    line_starts: Vec<usize>,
    source_len: usize,
}

enum Frame {
    Map { path: String, key: Option<String> },
    Seq { path: String, index: usize },
}

struct Recv {
    stack: Vec<Frame>,
    entries: HashMap<String, Entry>,
}

fn join(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_string()
    } else {
        format!("{parent}.{key}")
    }
}

impl Recv {
    /// Path of the value that starts now, or `None` if a mapping key starts now.
    fn value_path(&mut self) -> Option<String> {
        match self.stack.last_mut() {
            None => Some(String::new()),
            Some(Frame::Map { key: None, .. }) => None,
            Some(Frame::Map { path, key }) => Some(join(path, key.as_deref().unwrap_or(""))),
            Some(Frame::Seq { path, index }) => Some(format!("{path}[{index}]")),
        }
    }

    fn finish_value(&mut self) {
        match self.stack.last_mut() {
            Some(Frame::Map { key, .. }) => *key = None,
            Some(Frame::Seq { index, .. }) => *index += 1,
            None => {}
        }
    }

    fn record(&mut self, path: String, mark: Marker, quoted: bool, len: usize) {
        self.entries.entry(path).or_insert(Entry {
            line: mark.line(),
            col: mark.col() + 1, // yaml-rust2 columns are 0-based
            quoted,
            len,
        });
    }
}

impl MarkedEventReceiver for Recv {
    fn on_event(&mut self, ev: Event, mark: Marker) {
        match ev {
            Event::Scalar(value, style, ..) => match self.value_path() {
                None => {
                    if let Some(Frame::Map { path, key }) = self.stack.last_mut() {
                        let p = join(path, &value);
                        *key = Some(value);
                        // The key's own position, used for "unknown field"-style findings.
                        self.entries.entry(format!("{p}#key")).or_insert(Entry {
                            line: mark.line(),
                            col: mark.col() + 1,
                            quoted: false,
                            len: 0,
                        });
                    }
                }
                Some(p) => {
                    let quoted = matches!(
                        style,
                        TScalarStyle::SingleQuoted | TScalarStyle::DoubleQuoted
                    );
                    let len = value.chars().count();
                    self.record(p, mark, quoted, len);
                    self.finish_value();
                }
            },
            Event::Alias(_) => {
                if let Some(p) = self.value_path() {
                    self.record(p, mark, false, 1);
                    self.finish_value();
                }
            }
            Event::MappingStart(..) => {
                let path = self.value_path().unwrap_or_default();
                self.record(path.clone(), mark, false, 0);
                self.stack.push(Frame::Map { path, key: None });
            }
            Event::SequenceStart(..) => {
                let path = self.value_path().unwrap_or_default();
                self.record(path.clone(), mark, false, 0);
                self.stack.push(Frame::Seq { path, index: 0 });
            }
            Event::MappingEnd | Event::SequenceEnd => {
                self.stack.pop();
                self.finish_value();
            }
            _ => {}
        }
    }
}

/// Bytes from an opening `[`/`{` to its matching bracket (1 if it is not a flow collection or
/// does not close on this line).
fn flow_extent(line: &str) -> usize {
    if !line.starts_with(['[', '{']) {
        return 1;
    }
    let mut depth = 0usize;
    let mut quote: Option<char> = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
    }
    1
}

impl Locator {
    /// Indexes `source`. A document that does not parse gives an empty locator (serde reports
    /// the syntax error with its own position).
    pub fn new(source: &str) -> Locator {
        let mut recv = Recv {
            stack: Vec::new(),
            entries: HashMap::new(),
        };
        let mut parser = Parser::new_from_str(source);
        if parser.load(&mut recv, false).is_err() {
            recv.entries.clear();
        }
        let mut line_starts = vec![0];
        line_starts.extend(source.match_indices('\n').map(|(i, _)| i + 1));
        Locator {
            entries: recv.entries,
            line_starts,
            source_len: source.len(),
        }
    }

    /// Byte offset of a 1-based line and column (columns counted in characters).
    fn offset(&self, source: &str, line: usize, col: usize) -> usize {
        let start = self
            .line_starts
            .get(line.saturating_sub(1))
            .copied()
            .unwrap_or(self.source_len);
        let rest = &source[start..];
        rest.char_indices()
            .nth(col.saturating_sub(1))
            .map_or(self.source_len, |(i, _)| start + i)
    }

    /// Location of a 1-based line and column, covering `len` bytes (at least one character).
    pub fn at_line_col(&self, source: &str, line: usize, col: usize, len: usize) -> Location {
        let start = self.offset(source, line, col);
        let next = source[start..].chars().next().map_or(0, char::len_utf8);
        Location {
            line,
            column: col,
            start,
            end: (start + len.max(next)).min(self.source_len),
        }
    }

    /// Location of the node at `path`, or of its nearest recorded ancestor.
    pub fn node(&self, source: &str, path: &str) -> Option<Location> {
        let mut p = path.to_string();
        loop {
            if let Some(e) = self.entries.get(&p) {
                let col = e.col + usize::from(e.quoted);
                let start = self.offset(source, e.line, col);
                let rest = &source[start..];
                let line_len = rest.find('\n').unwrap_or(rest.len());
                // A scalar's own text; a flow collection up to its closing bracket on this line.
                let bytes = if e.len > 0 {
                    rest.chars().take(e.len).map(char::len_utf8).sum()
                } else {
                    flow_extent(&rest[..line_len])
                };
                return Some(self.at_line_col(source, e.line, col, bytes.min(line_len).max(1)));
            }
            // Strip the last path segment: `a.b[2]` → `a.b` → `a`.
            let cut = p.rfind(['.', '['])?;
            p.truncate(cut);
        }
    }

    /// Location of the characters `start..end` of the expression string at `path`.
    pub fn in_scalar(
        &self,
        source: &str,
        path: &str,
        start: usize,
        end: usize,
    ) -> Option<Location> {
        let e = self.entries.get(path)?;
        let col = e.col + usize::from(e.quoted) + start;
        Some(self.at_line_col(source, e.line, col, end.saturating_sub(start)))
    }

    /// Location of the mapping key that ends `path` (`links[0].mas` → the `mas` key).
    pub fn key(&self, source: &str, path: &str) -> Option<Location> {
        let e = self.entries.get(&format!("{path}#key"))?;
        let len = path.rsplit('.').next().map_or(1, str::len);
        Some(self.at_line_col(source, e.line, e.col, len))
    }
}

#[cfg(test)]
mod tests {
    use super::Locator;

    #[test]
    fn positions_of_plain_and_quoted_scalars() {
        let src = "a:\n  b: [1, \"x + y\", 'z']\n  c: { d: hello }\n";
        let l = Locator::new(src);
        let at = |p: &str| {
            l.node(src, p)
                .map(|x| (x.line, x.column, &src[x.start..x.end]))
        };
        assert_eq!(at("a.b[0]"), Some((2, 7, "1")));
        assert_eq!(at("a.b[1]"), Some((2, 11, "x + y")));
        assert_eq!(at("a.b[2]"), Some((2, 20, "z")));
        assert_eq!(at("a.c.d"), Some((3, 11, "hello")));
        assert_eq!(l.in_scalar(src, "a.b[1]", 4, 5).map(|x| x.column), Some(15));
        // Unknown leaf: nearest ancestor.
        assert_eq!(at("a.c.zz").map(|x| x.0), Some(3));
    }
}
