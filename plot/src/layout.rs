//! The geometry of a drawn figure, for tests that check what a reader sees rather than which
//! strings the SVG holds: every panel's plotting rectangle and data-to-pixel maps, the legend
//! box, each series' drawn pixels and dash pattern, the shaded bands, and the notes.
//! [`Figure::layout`](crate::Figure::layout) returns it from the same pass that draws the SVG.
//!
//! [`Layout::problems`] lists the defects a reader would notice: a legend over a series'
//! extremum, two series drawn on top of each other in the same style, an equal-aspect panel
//! with unequal scales, an axis label with no unit, several units, or no quantity.

use crate::figure::LineStyle;
use std::collections::HashSet;

/// An axis-aligned rectangle in figure pixels (y grows downwards).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    /// Whether `(x, y)` lies inside or on the border.
    pub fn contains(&self, (x, y): (f64, f64)) -> bool {
        (self.x0..=self.x1).contains(&x) && (self.y0..=self.y1).contains(&y)
    }

    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }
}

/// The linear map of one axis: data `[lo, hi]` onto pixels `[px_lo, px_hi]` (for the y axis
/// `px_lo` is the bottom edge, so it is the larger pixel coordinate).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisMap {
    pub lo: f64,
    pub hi: f64,
    pub px_lo: f64,
    pub px_hi: f64,
}

impl AxisMap {
    /// The pixel coordinate of data value `v`.
    pub fn px(&self, v: f64) -> f64 {
        self.px_lo + (v - self.lo) / (self.hi - self.lo) * (self.px_hi - self.px_lo)
    }

    /// Pixels per data unit (positive).
    pub fn px_per_unit(&self) -> f64 {
        ((self.px_hi - self.px_lo) / (self.hi - self.lo)).abs()
    }

    /// Whether the axis shows all of `[lo, hi]`.
    pub fn shows(&self, lo: f64, hi: f64) -> bool {
        self.lo <= lo && hi <= self.hi
    }
}

/// One drawn series.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SeriesLayout {
    pub name: String,
    pub style: LineStyle,
    /// Index into [`crate::PALETTE`].
    pub colour: usize,
    /// The drawn polylines in data coordinates (after clipping to the axes; `ln y` on a log
    /// panel).
    pub data: Vec<Vec<(f64, f64)>>,
    /// The same polylines in figure pixels.
    pub px: Vec<Vec<(f64, f64)>>,
}

impl SeriesLayout {
    /// The drawn points of largest and smallest y, in pixels (`None` without data).
    pub fn extrema_px(&self) -> Option<[(f64, f64); 2]> {
        let mut it = self.px.iter().flatten().copied();
        let first = it.next()?;
        // Pixel y grows downwards: the data maximum has the smallest pixel y.
        Some(it.fold([first, first], |[top, bottom], p| {
            [
                if p.1 < top.1 { p } else { top },
                if p.1 > bottom.1 { p } else { bottom },
            ]
        }))
    }

    /// `[min, max]` of the drawn y values (data units), `None` without data.
    pub fn y_range(&self) -> Option<(f64, f64)> {
        let mut it = self.data.iter().flatten().map(|p| p.1);
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), y| (lo.min(y), hi.max(y))))
    }

    /// The set of `cell`-px grid cells the drawn lines pass through.
    fn cells(&self, cell: f64) -> HashSet<(i64, i64)> {
        cells(&self.px, cell)
    }
}

/// One drawn panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PanelLayout {
    pub title: String,
    pub x_label: String,
    /// The y label as drawn (with "ln " on a log panel).
    pub y_label: String,
    /// The plotting rectangle (inside the axes).
    pub area: Rect,
    pub x: AxisMap,
    pub y: AxisMap,
    /// The legend box, if the panel has one.
    pub legend: Option<Rect>,
    pub series: Vec<SeriesLayout>,
    /// The shaded x intervals as drawn, in pixels, one per interval.
    pub bands: Vec<Rect>,
    /// The notes under the title (caption lines, off-scale notes).
    pub notes: Vec<String>,
    /// Whether the panel was asked for equal scales on both axes.
    pub equal_aspect: bool,
}

/// Cells of this many px for the coincidence test: two lines within about this distance of
/// each other read as one.
const COINCIDE_CELL: f64 = 2.0;
/// Share of the shorter line's cells that must be shared for two lines to coincide.
const COINCIDE_SHARE: f64 = 0.9;

impl PanelLayout {
    /// Pairs `(i, j)`, `i < j`, of series whose drawn lines lie on each other (see
    /// [`coinciding`]).
    pub fn coinciding_pairs(&self) -> Vec<(usize, usize)> {
        let px: Vec<Vec<Vec<(f64, f64)>>> = self.series.iter().map(|s| s.px.clone()).collect();
        coinciding(&px)
    }

    /// The (series, extremum) pairs whose extremum point lies in the legend box.
    pub fn legend_covers(&self) -> Vec<(usize, (f64, f64))> {
        let Some(legend) = self.legend else {
            return Vec::new();
        };
        self.series
            .iter()
            .enumerate()
            .filter_map(|(k, s)| s.extrema_px().map(|e| (k, e)))
            .flat_map(|(k, e)| e.into_iter().map(move |p| (k, p)))
            .filter(|&(_, p)| legend.contains(p))
            .collect()
    }

    /// The number of drawn points (lines filled in to ≤ 2 px steps) inside the legend box.
    pub fn legend_overlap(&self) -> usize {
        let Some(legend) = self.legend else {
            return 0;
        };
        self.series
            .iter()
            .map(|s| {
                s.cells(1.0)
                    .into_iter()
                    .filter(|&(x, y)| legend.contains((x as f64 + 0.5, y as f64 + 0.5)))
                    .count()
            })
            .sum()
    }

    /// The defects of this panel a reader would notice (empty when there are none).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        let name = &self.title;
        for (k, p) in self.legend_covers() {
            out.push(format!(
                "{name}: the legend covers an extremum of {:?} at ({:.0}, {:.0}) px",
                self.series[k].name, p.0, p.1
            ));
        }
        for (i, j) in self.coinciding_pairs() {
            let (a, b) = (&self.series[i], &self.series[j]);
            if a.style == b.style {
                out.push(format!(
                    "{name}: {:?} and {:?} coincide and are both drawn {:?}",
                    a.name, b.name, a.style
                ));
            }
        }
        if self.equal_aspect {
            let (sx, sy) = (self.x.px_per_unit(), self.y.px_per_unit());
            if (sx - sy).abs() > 0.01 * sx.max(sy) {
                out.push(format!(
                    "{name}: equal-aspect panel drawn at {sx:.2} px/unit in x, {sy:.2} in y"
                ));
            }
        }
        for (axis, label) in [("x", &self.x_label), ("y", &self.y_label)] {
            if let Err(e) = axis_unit(label) {
                out.push(format!("{name}: {axis} label {label:?}: {e}"));
            }
        }
        out
    }
}

/// Pairs `(i, j)`, `i < j`, of pixel polylines that lie on each other: at least 90 % of the
/// shorter one's 2 px cells are next to a cell of the other.
pub fn coinciding(px: &[Vec<Vec<(f64, f64)>>]) -> Vec<(usize, usize)> {
    overlaps(px)
        .into_iter()
        .filter(|&(_, _, f)| f >= COINCIDE_SHARE)
        .map(|(i, j, _)| (i, j))
        .collect()
}

/// For each pair `(i, j)`, `i < j`, of pixel polylines with data, the share of the shorter
/// one's 2 px cells that are next to a cell of the other.
pub fn overlaps(px: &[Vec<Vec<(f64, f64)>>]) -> Vec<(usize, usize, f64)> {
    let cells: Vec<_> = px.iter().map(|s| cells(s, COINCIDE_CELL)).collect();
    let mut out = Vec::new();
    for i in 0..cells.len() {
        for j in i + 1..cells.len() {
            let (a, b) = if cells[i].len() <= cells[j].len() {
                (&cells[i], &cells[j])
            } else {
                (&cells[j], &cells[i])
            };
            if a.is_empty() {
                continue;
            }
            let near = |&(x, y): &(i64, i64)| {
                (-1..=1).any(|dx| (-1..=1).any(|dy| b.contains(&(x + dx, y + dy))))
            };
            let shared = a.iter().filter(|c| near(c)).count();
            out.push((i, j, shared as f64 / a.len() as f64));
        }
    }
    out
}

/// The set of `cell`-px grid cells the polylines pass through.
fn cells(px: &[Vec<(f64, f64)>], cell: f64) -> HashSet<(i64, i64)> {
    let mut out = HashSet::new();
    // Clamped so that a neighbour key (±1) cannot overflow, whatever the data.
    let k = |v: f64| (v / cell).floor().clamp(-1e15, 1e15) as i64;
    let key = |(x, y): (f64, f64)| (k(x), k(y));
    for seg in px {
        for w in seg.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = ((b.0 - a.0).hypot(b.1 - a.1) / (0.5 * cell))
                .ceil()
                .clamp(1.0, 10_000.0) as usize;
            for k in 0..=n {
                let f = k as f64 / n as f64;
                out.insert(key((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1))));
            }
        }
        if let [p] = seg.as_slice() {
            out.insert(key(*p));
        }
    }
    out
}

/// The geometry of a whole figure.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Layout {
    /// Width and height in px.
    pub size: (u32, u32),
    /// In the figure's panel order.
    pub panels: Vec<PanelLayout>,
}

impl Layout {
    /// Every panel's [`PanelLayout::problems`].
    pub fn problems(&self) -> Vec<String> {
        self.panels.iter().flat_map(PanelLayout::problems).collect()
    }

    /// The panel whose title starts with `prefix` (e.g. `"(h)"`).
    pub fn panel(&self, prefix: &str) -> Option<&PanelLayout> {
        self.panels.iter().find(|p| p.title.starts_with(prefix))
    }
}

/// The one unit of an axis label `quantity [unit]`: exactly one bracketed unit, after a
/// quantity. `[1]` or `[-]` mark a dimensionless quantity.
///
/// # Errors
/// A sentence saying what is missing or extra.
pub fn axis_unit(label: &str) -> Result<&str, String> {
    let opens = label.matches('[').count();
    if opens == 0 {
        return Err("no unit in brackets".into());
    }
    if opens > 1 || label.contains(',') && label.contains("], [") {
        return Err("more than one unit on one axis".into());
    }
    let (quantity, rest) = label.split_once('[').unwrap_or((label, ""));
    let (unit, tail) = rest.split_once(']').ok_or("unclosed bracket")?;
    if quantity.trim().is_empty() {
        return Err("a unit with no quantity".into());
    }
    if unit.trim().is_empty() {
        return Err("an empty unit".into());
    }
    if !tail.trim().is_empty() {
        return Err(format!("text after the unit: {tail:?}"));
    }
    Ok(unit)
}

/// The polyline clipped to `lo ≤ y ≤ hi`: the pieces inside, with the crossing points
/// interpolated, so a line that leaves the axes ends at its edge.
pub(crate) fn clip_y(seg: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| (lo..=hi).contains(&p.1);
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    if let [p] = seg {
        if inside(*p) {
            out.push(vec![*p]);
        }
        return out;
    }
    for w in seg.windows(2) {
        let (a, b) = (w[0], w[1]);
        // The part of a→b inside the band, as parameters t0 ≤ t1 in [0, 1].
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let dy = b.1 - a.1;
        if dy == 0.0 {
            if !inside(a) {
                t0 = 1.0;
                t1 = 0.0;
            }
        } else {
            let (ta, tb) = ((lo - a.1) / dy, (hi - a.1) / dy);
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
        }
        if t0 > t1 {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            continue;
        }
        let at = |t: f64| (a.0 + t * (b.0 - a.0), (a.1 + t * dy).clamp(lo, hi));
        let start = at(t0);
        if cur.last() != Some(&start) {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            cur.push(start);
        }
        cur.push(at(t1));
        if t1 < 1.0 {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_checked() {
        assert_eq!(axis_unit("τ [N·m]"), Ok("N·m"));
        assert_eq!(axis_unit("ln ‖e‖ [rad]"), Ok("rad"));
        assert!(axis_unit("[rad]").is_err());
        assert!(axis_unit("[m], [N/100]").is_err());
        assert!(axis_unit("y [m], λ [N]").is_err());
        assert!(axis_unit("λ").is_err());
        assert!(axis_unit("x []").is_err());
    }

    #[test]
    fn clipping_cuts_at_the_edges() {
        let seg = [(0.0, 0.0), (1.0, 10.0), (2.0, 0.0), (3.0, 0.5)];
        let parts = clip_y(&seg, -1.0, 5.0);
        assert_eq!(parts.len(), 2, "{parts:?}");
        assert_eq!(parts[0], vec![(0.0, 0.0), (0.5, 5.0)]);
        assert_eq!(parts[1], vec![(1.5, 5.0), (2.0, 0.0), (3.0, 0.5)]);
        assert!(clip_y(&[(0.0, 9.0), (1.0, 8.0)], 0.0, 1.0).is_empty());
        assert_eq!(clip_y(&[(0.0, 0.5)], 0.0, 1.0), vec![vec![(0.0, 0.5)]]);
    }

    #[test]
    fn coinciding_lines_are_found() {
        let line = |dy: f64| SeriesLayout {
            px: vec![(0..100).map(|i| (f64::from(i), 50.0 + dy)).collect()],
            ..SeriesLayout::default()
        };
        let p = PanelLayout {
            series: vec![line(0.0), line(0.5), line(20.0)],
            ..PanelLayout::default()
        };
        assert_eq!(p.coinciding_pairs(), vec![(0, 1)]);
        assert_eq!(p.problems().len(), 3, "{:?}", p.problems());
    }
}
