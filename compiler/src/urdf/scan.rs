//! A streaming pass over URDF text before urdf-rs parses it.
//!
//! urdf-rs builds its element tree with a recursive parser: 30 000 nested unknown elements
//! overflowed the stack and aborted the process. This pass reads the text with quick-xml's
//! streaming reader (no recursion, no tree), refuses nesting deeper than [`MAX_URDF_DEPTH`] and
//! reports malformed XML with its line and column, so urdf-rs only sees well-formed, shallow
//! documents.

use super::ImportError;
use quick_xml::events::Event;
use quick_xml::Reader;

/// Deepest element nesting accepted. Real URDFs nest about six deep
/// (`robot/link/visual/geometry/mesh`, `gazebo/plugin/...`); 64 leaves room for extensions while
/// keeping urdf-rs's recursion far from the end of even a small thread stack.
pub const MAX_URDF_DEPTH: usize = 64;

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (
        before.matches('\n').count() + 1,
        before[line_start..].chars().count() + 1,
    )
}

/// Checks that `text` is well-formed XML nested at most [`MAX_URDF_DEPTH`] deep.
pub fn check(text: &str) -> Result<(), ImportError> {
    let mut reader = Reader::from_str(text);
    let mut depth = 0usize;
    loop {
        let start = reader.buffer_position() as usize;
        match reader.read_event() {
            Ok(Event::Start(_)) => {
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    let (line, column) = line_col(text, start);
                    return Err(ImportError::TooDeep {
                        line,
                        column,
                        limit: MAX_URDF_DEPTH,
                    });
                }
            }
            Ok(Event::End(_)) => depth = depth.saturating_sub(1),
            Ok(Event::Eof) => return Ok(()),
            Ok(_) => {}
            Err(e) => {
                let (line, column) = line_col(text, reader.error_position() as usize);
                return Err(ImportError::Xml {
                    line,
                    column,
                    message: e.to_string(),
                });
            }
        }
    }
}
