//! Opt-in snapping of URDF angles to multiples of π/2 (`iqv import-urdf --snap-angles TOL`).
//!
//! Many URDFs write a quarter turn as `1.5708` or `1.57079632679`. The compiler folds `sin`/`cos`
//! of a multiple of π/2 to exact 0 and ±1 (to 1e-12 relative), which is where the structural
//! zeros of a joint frame come from; `cos(1.5708) = −3.7e-6` is no zero, so every product through
//! that frame is kept and the generated code grows (the xArm7's C matrix cost twelve times its M).
//! Snapping rewrites such an angle to the exact multiple, which changes the model by at most the
//! tolerance, so it is never done by default, and every change is listed.
//!
//! It works on the URDF *text*: the `rpy` of every joint `<origin>` and of every link's
//! `<inertial><origin>` (visual and collision origins are not imported, so they are left) is
//! rewritten in place and nothing else changes. The importer then parses the rewritten text as
//! usual, and the same text can be written out for another tool (the Pinocchio side-by-side loads
//! it), so both describe the same model.

use std::f64::consts::FRAC_PI_2;
use std::fmt;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use super::{scan, ImportError};

/// Largest tolerance accepted: a bigger rewrite is a different robot, not a rounding fix.
pub const MAX_SNAP_TOLERANCE: f64 = 0.01;

/// One rewritten angle.
#[derive(Clone, Debug, PartialEq)]
pub struct SnappedAngle {
    /// `joint `name`` or `link `name` inertial`.
    pub place: String,
    /// `roll`, `pitch` or `yaw`.
    pub component: &'static str,
    /// The value in the URDF.
    pub from: f64,
    /// The multiple of π/2 it became.
    pub to: f64,
}

impl fmt::Display for SnappedAngle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} origin {} {:?} → {} (change {:+.3e} rad)",
            self.place,
            self.component,
            self.from,
            quarter_turns(self.to),
            self.to - self.from
        )
    }
}

/// `kπ/2` for prose: `0`, `π/2`, `-π`, `3π/2`, …
fn quarter_turns(x: f64) -> String {
    let k = (x / FRAC_PI_2).round() as i64;
    let (num, den) = if k % 2 == 0 { (k / 2, "") } else { (k, "/2") };
    match num {
        0 => "0".to_string(),
        1 => format!("π{den}"),
        -1 => format!("-π{den}"),
        n => format!("{n}π{den}"),
    }
}

/// The URDF text with its angles snapped, and what changed (in document order).
#[derive(Clone, Debug, PartialEq)]
pub struct SnappedUrdf {
    pub text: String,
    pub snapped: Vec<SnappedAngle>,
}

/// The multiple of π/2 within `tol` of `x`, when that differs from `x`.
pub fn snap_angle(x: f64, tol: f64) -> Option<f64> {
    if !x.is_finite() || x.abs() > 1e6 {
        return None;
    }
    let k = (x / FRAC_PI_2).round();
    // ±π/2 and ±π are exact f64 products; other multiples are within an ulp of kπ/2, which the
    // compiler's trig folding (1e-12 relative) recognises.
    let target = if k == 0.0 { 0.0 } else { k * FRAC_PI_2 };
    ((x - target).abs() <= tol && x != target).then_some(target)
}

/// Checks a `--snap-angles` tolerance: finite, positive, at most [`MAX_SNAP_TOLERANCE`].
pub fn check_tolerance(tol: f64) -> Result<(), ImportError> {
    if tol > 0.0 && tol <= MAX_SNAP_TOLERANCE {
        Ok(())
    } else {
        Err(ImportError::SnapTolerance(tol))
    }
}

/// What an `<origin>` belongs to, from the enclosing elements.
fn place(stack: &[(Vec<u8>, Option<String>)]) -> Option<String> {
    let n = stack.len();
    let name = |i: usize| stack[i].1.clone().unwrap_or_default();
    let tag = |i: usize| stack[i].0.as_slice();
    if n >= 2 && tag(n - 1) == b"joint" && tag(n - 2) == b"robot" {
        return Some(format!("joint `{}`", name(n - 1)));
    }
    if n >= 3 && tag(n - 1) == b"inertial" && tag(n - 2) == b"link" && tag(n - 3) == b"robot" {
        return Some(format!("link `{}` inertial", name(n - 2)));
    }
    None
}

fn name_attr(e: &BytesStart<'_>) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == b"name")
        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
}

/// Snaps the `rpy` angles of joint and inertial origins within `tol` of a multiple of π/2.
/// The rest of the text is kept byte for byte (an angle that is not snapped keeps its spelling).
pub fn snap_urdf(text: &str, tol: f64) -> Result<SnappedUrdf, ImportError> {
    check_tolerance(tol)?;
    scan::check(text)?;
    let mut reader = Reader::from_str(text);
    // Enclosing elements: tag and `name` attribute.
    let mut stack: Vec<(Vec<u8>, Option<String>)> = Vec::new();
    // Byte ranges of `rpy` values to replace, with the replacement.
    let mut edits: Vec<(usize, usize, String)> = Vec::new();
    let mut snapped = Vec::new();
    loop {
        let start = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let (line, column) = scan::line_col(text, start);
            ImportError::Xml {
                line,
                column,
                message: e.to_string(),
            }
        })?;
        let (e, empty) = match event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                stack.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let tag = e.local_name().as_ref().to_vec();
        if tag == b"origin" {
            if let Some(place) = place(&stack) {
                for a in e.attributes().flatten() {
                    if a.key.as_ref() == b"rpy" {
                        if let Some(edit) = snap_value(text, &a.value, &place, tol, &mut snapped) {
                            edits.push(edit);
                        }
                    }
                }
            }
        }
        if !empty {
            stack.push((tag, name_attr(&e)));
        }
    }
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for (from, to, new) in edits {
        out.push_str(&text[at..from]);
        out.push_str(&new);
        at = to;
    }
    out.push_str(&text[at..]);
    Ok(SnappedUrdf { text: out, snapped })
}

/// The edit for one `rpy` value (a slice of `text`): its byte range and the new spelling, when an
/// angle in it snaps. Tokens are read as urdf-rs reads them (whitespace-separated; a token that
/// is not a number is skipped), and only the snapped tokens are respelled.
fn snap_value(
    text: &str,
    raw: &[u8],
    place: &str,
    tol: f64,
    snapped: &mut Vec<SnappedAngle>,
) -> Option<(usize, usize, String)> {
    let from = (raw.as_ptr() as usize).checked_sub(text.as_ptr() as usize)?;
    let to = from + raw.len();
    let value = text.get(from..to)?;
    if value.contains('&') {
        // An escaped spelling (`&#32;`): left as written.
        return None;
    }
    let numbers: Vec<(&str, f64)> = value
        .split_whitespace()
        .filter_map(|t| t.parse::<f64>().ok().map(|x| (t, x)))
        .collect();
    if numbers.len() != 3 {
        return None;
    }
    let mut out = String::new();
    let mut at = 0;
    for ((token, x), component) in numbers.into_iter().zip(["roll", "pitch", "yaw"]) {
        let Some(target) = snap_angle(x, tol) else {
            continue;
        };
        let start = token.as_ptr() as usize - value.as_ptr() as usize;
        out.push_str(&value[at..start]);
        out.push_str(&format!("{target:?}"));
        at = start + token.len();
        snapped.push(SnappedAngle {
            place: place.to_string(),
            component,
            from: x,
            to: target,
        });
    }
    if at == 0 {
        return None;
    }
    out.push_str(&value[at..]);
    Some((from, to, out))
}

/// The lines for the model's `doc:` (none when nothing was snapped).
pub fn doc_lines(tol: f64, snapped: &[SnappedAngle]) -> Vec<String> {
    if snapped.is_empty() {
        return Vec::new();
    }
    let mut lines = vec![format!(
        "Angles within {tol:e} rad of a multiple of π/2 were snapped to it \
         (`--snap-angles`), so this model differs from the URDF by up to that much:"
    )];
    lines.extend(snapped.iter().map(|s| format!("- {s}")));
    lines
}
