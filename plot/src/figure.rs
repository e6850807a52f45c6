//! Multi-panel line figures on top of `plotters` (SVG backend only, naive font layout).
//!
//! Robustness rules: non-finite points (NaN, ±∞) are skipped and break the line there, so does
//! a non-positive value on a natural-log axis; a series with no drawable point keeps its legend
//! entry, marked "(no data)"; a panel with nothing to draw gets a unit range and a "no data"
//! note. Nothing here panics on data; layout mistakes (more panels than grid cells, a figure
//! too small for its grid) are [`PlotError`]s.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// What can go wrong while drawing or writing a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// More panels than the grid has cells.
    #[error("{panels} panels do not fit a {rows}×{cols} grid")]
    TooManyPanels {
        panels: usize,
        rows: usize,
        cols: usize,
    },
    /// The grid is empty or the cells are too small to hold a chart.
    #[error(
        "a {width}×{height} px figure is too small for a {rows}×{cols} grid \
         (each cell needs at least {MIN_CELL_WIDTH}×{MIN_CELL_HEIGHT} px)"
    )]
    TooSmall {
        width: u32,
        height: u32,
        rows: usize,
        cols: usize,
    },
    /// `plotters` reported an error.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// Writing the SVG file failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

fn draw_err(e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Smallest grid cell the layout is made for.
pub const MIN_CELL_WIDTH: u32 = 200;
/// Smallest grid cell the layout is made for.
pub const MIN_CELL_HEIGHT: u32 = 150;

/// Series colours (the "tab10" palette), picked in order unless a series names one.
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

const FONT: &str = "sans-serif";
// plotters' SVG text comes out at size / 1.24 px.
const TITLE_SIZE: u32 = 18;
const DESC_SIZE: u32 = 16;
const TICK_SIZE: u32 = 14;
const LEGEND_SIZE: u32 = 15;
const SUPTITLE_SIZE: u32 = 23;
/// Pixel sizes of the chart furniture, used by the layout and the legend placement.
const X_LABEL_AREA: u32 = 46;
const Y_LABEL_AREA: u32 = 74;
const MARGIN: u32 = 10;
const LEGEND_MARGIN: u32 = 6;
const LEGEND_SAMPLE: u32 = 26;
const X_TICKS: usize = 7;
const Y_TICKS: usize = 6;

/// How a line is stroked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LineStyle {
    #[default]
    Solid,
    Dashed,
}

/// One named line of a panel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    pub name: String,
    /// `(x, y)` points in order; non-finite ones are skipped when drawing.
    pub points: Vec<(f64, f64)>,
    pub style: LineStyle,
    /// Index into [`PALETTE`] (modulo its length); `None` takes the series' position.
    pub colour: Option<usize>,
}

impl Series {
    /// Points `(x[i], y[i])`; the longer slice is cut to the shorter.
    pub fn new(name: impl Into<String>, x: &[f64], y: &[f64]) -> Self {
        Series {
            name: name.into(),
            points: x.iter().copied().zip(y.iter().copied()).collect(),
            ..Series::default()
        }
    }

    /// Points `(x, f(x))`.
    pub fn from_fn(name: impl Into<String>, x: &[f64], f: impl FnMut(f64) -> f64) -> Self {
        let y: Vec<f64> = x.iter().copied().map(f).collect();
        Series::new(name, x, &y)
    }

    /// Drawn dashed.
    #[must_use]
    pub fn dashed(mut self) -> Self {
        self.style = LineStyle::Dashed;
        self
    }

    /// Drawn in `PALETTE[i % PALETTE.len()]`.
    #[must_use]
    pub fn colour(mut self, i: usize) -> Self {
        self.colour = Some(i);
        self
    }
}

/// One subplot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    /// For a log panel, "ln " is put in front of it.
    pub y_label: String,
    pub series: Vec<Series>,
    /// Plot `ln y` of the positive values.
    pub log_y: bool,
    /// x intervals `[x0, x1]` shaded over the full height (e.g. contact phases).
    pub shaded: Vec<(f64, f64)>,
}

impl Panel {
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Panel::default()
        }
    }

    /// Adds one series.
    #[must_use]
    pub fn series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Adds several series.
    #[must_use]
    pub fn with_series(mut self, s: impl IntoIterator<Item = Series>) -> Self {
        self.series.extend(s);
        self
    }

    /// Shades the x intervals `[x0, x1]` (non-finite or empty ones are skipped).
    #[must_use]
    pub fn shade(mut self, intervals: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.shaded.extend(intervals);
        self
    }

    /// Natural-log y axis.
    #[must_use]
    pub fn log_y(mut self) -> Self {
        self.log_y = true;
        self
    }

    /// The axis label as drawn.
    pub fn y_desc(&self) -> String {
        if self.log_y {
            format!("ln {}", self.y_label)
        } else {
            self.y_label.clone()
        }
    }

    /// The drawable pieces of series `k`: maximal runs of finite (and, on a log axis,
    /// positive, then mapped to `ln y`) points.
    fn segments(&self, k: usize) -> Vec<Vec<(f64, f64)>> {
        let mut out = Vec::new();
        let mut cur = Vec::new();
        for &(x, y) in &self.series[k].points {
            let y = if self.log_y {
                if y > 0.0 {
                    y.ln()
                } else {
                    f64::NAN
                }
            } else {
                y
            };
            if x.is_finite() && y.is_finite() {
                cur.push((x, y));
            } else if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
        }
        if !cur.is_empty() {
            out.push(cur);
        }
        out
    }
}

/// A grid of panels, filled row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub title: Option<String>,
    pub rows: usize,
    pub cols: usize,
    /// Width and height in px.
    pub size: (u32, u32),
    pub panels: Vec<Panel>,
}

impl Figure {
    /// An empty `rows × cols` grid of 400 × 300 px cells.
    pub fn new(rows: usize, cols: usize) -> Self {
        let cell = |n: usize, px: u32| u32::try_from(n).unwrap_or(u32::MAX).saturating_mul(px);
        Figure {
            title: None,
            rows,
            cols,
            size: (cell(cols, 400), cell(rows, 300)),
            panels: Vec::new(),
        }
    }

    /// A title over the whole figure.
    #[must_use]
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Size in px.
    #[must_use]
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width, height);
        self
    }

    /// Adds a panel in the next free cell.
    #[must_use]
    pub fn panel(mut self, p: Panel) -> Self {
        self.panels.push(p);
        self
    }

    fn check(&self) -> Result<(), PlotError> {
        let (width, height) = self.size;
        let too_small = PlotError::TooSmall {
            width,
            height,
            rows: self.rows,
            cols: self.cols,
        };
        if self.rows == 0 || self.cols == 0 {
            return Err(too_small);
        }
        let suptitle = if self.title.is_some() { 40 } else { 0 };
        let fits = |n: usize, px: u32, min: u32| {
            u32::try_from(n)
                .ok()
                .and_then(|n| n.checked_mul(min))
                .is_some_and(|need| px >= need)
        };
        if !fits(self.cols, width, MIN_CELL_WIDTH)
            || !fits(self.rows, height.saturating_sub(suptitle), MIN_CELL_HEIGHT)
        {
            return Err(too_small);
        }
        if self.panels.len() > self.rows * self.cols {
            return Err(PlotError::TooManyPanels {
                panels: self.panels.len(),
                rows: self.rows,
                cols: self.cols,
            });
        }
        Ok(())
    }

    /// The figure as an SVG document.
    ///
    /// # Errors
    /// A layout problem ([`PlotError::TooManyPanels`], [`PlotError::TooSmall`]) or a drawing
    /// error from `plotters`.
    pub fn to_svg_string(&self) -> Result<String, PlotError> {
        self.check()?;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, self.size).into_drawing_area();
            root.fill(&WHITE).map_err(draw_err)?;
            let body = match &self.title {
                Some(t) => root
                    .titled(t, (FONT, SUPTITLE_SIZE).into_font().color(&BLACK))
                    .map_err(draw_err)?,
                None => root.clone(),
            };
            let cells = body.split_evenly((self.rows, self.cols));
            for (panel, cell) in self.panels.iter().zip(&cells) {
                draw_panel(panel, cell)?;
            }
            root.present().map_err(draw_err)?;
        }
        Ok(svg)
    }

    /// Writes [`Figure::to_svg_string`] to `path` (see [`write_atomically`]).
    ///
    /// # Errors
    /// As [`Figure::to_svg_string`], or [`PlotError::Io`].
    pub fn write_svg(&self, path: impl AsRef<Path>) -> Result<(), PlotError> {
        let svg = self.to_svg_string()?;
        write_atomically(path.as_ref(), svg.as_bytes())
    }
}

/// Writes `bytes` to `path` through a temporary file in the same directory (random name,
/// exclusive open) that is renamed over `path`: a reader never sees a half-written figure, an
/// old figure stays whole when drawing or writing fails, and a failure removes the temporary
/// file.
///
/// # Errors
/// [`PlotError::Io`] naming `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    use std::io::Write;
    let io = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Dropping `tmp` on any error below deletes the temporary file.
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // tempfile's default is 0o600; a figure is an ordinary file (0o666 & !umask).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// `[lo, hi]` of the finite values, padded; a unit range when there are none, a widened one
/// when they are all equal.
fn axis_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    // Keep a span the tick generator can work with even for (nearly) constant data.
    let min_span = 1e-9 * lo.abs().max(hi.abs()).max(1e-12);
    if !span.is_finite() {
        // Data near ±f64::MAX: no padding (it would overflow).
        return (lo.max(-f64::MAX / 4.0), hi.min(f64::MAX / 4.0));
    }
    if span < min_span {
        let half = 0.5 * lo.abs().max(hi.abs()).max(1.0) * if lo == 0.0 { 1.0 } else { 0.1 };
        let mid = 0.5 * (lo + hi);
        return (mid - half, mid + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// The tick spacing `plotters` picks for `[lo, hi]` with at most `max_ticks` ticks (a port of
/// its `compute_f64_key_points` search over 1, 2, 5 × 10^k, so the labels get the decimals the
/// ticks need).
fn tick_step(lo: f64, hi: f64, max_ticks: usize) -> f64 {
    let span = hi - lo;
    if !(span.is_finite() && span > f64::EPSILON) || max_ticks == 0 {
        return 1.0;
    }
    let max = max_ticks as f64;
    let rem_euclid = |a: f64, b: f64| {
        let r = a - (a / b).floor() * b;
        if (r - b).abs() < f64::EPSILON {
            0.0
        } else {
            r
        }
    };
    let mut scale = 10f64.powf(span.log10().floor());
    if 1.0 + (span / scale).floor() > max {
        scale *= 10.0;
    }
    // Bounded: the scale shrinks tenfold per round and the tick count grows with it.
    for _ in 0..64 {
        let old = scale;
        for nxt in [2.0, 5.0, 10.0] {
            let step = old / nxt;
            let mut left = lo - rem_euclid(lo, step);
            if left < lo {
                left += step;
            }
            let right = hi - rem_euclid(hi, step);
            if (1.0 + (right - left) / step).round() > max {
                return scale;
            }
            scale = step;
        }
    }
    scale
}

/// A tick label: as many decimals as the tick spacing needs, scientific notation for very
/// large or very small magnitudes.
fn tick_label(v: f64, lo: f64, hi: f64, max_ticks: usize) -> String {
    let step = tick_step(lo, hi, max_ticks);
    if v == 0.0 || v.abs() < step * 1e-6 {
        return "0".into();
    }
    if !(1e-2..1e5).contains(&lo.abs().max(hi.abs())) {
        return format!("{v:.1e}");
    }
    // `ceil` with a little slack: 10^-1 computes as 0.0999…, whose log is just below −1.
    let decimals = (-step.log10() - 1e-9).ceil().clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// Where a `legend`-sized box (px) inside a plotting area of `area` px covers the fewest
/// points of the lines: the eight usual spots first (upper right preferred), then a grid.
fn legend_position(
    segments: &[Vec<Vec<(f64, f64)>>],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    area: (u32, u32),
    legend: (i32, i32),
) -> SeriesLabelPosition {
    const INSET: f64 = 5.0;
    const SLACK: f64 = 4.0;
    let (aw, ah) = (f64::from(area.0), f64::from(area.1));
    let (lw, lh) = (f64::from(legend.0), f64::from(legend.1));
    let to_px = |(x, y): (f64, f64)| ((x - x0) / (x1 - x0) * aw, (y1 - y) / (y1 - y0) * ah);
    // The lines as pixel points, filled in so that no step is longer than 4 px.
    let mut pts = Vec::new();
    for seg in segments.iter().flatten() {
        let mut prev: Option<(f64, f64)> = None;
        for &p in seg {
            let q = to_px(p);
            if let Some(a) = prev {
                let n = ((q.0 - a.0).hypot(q.1 - a.1) / 4.0).ceil().min(1000.0) as usize;
                for k in 1..n {
                    let f = k as f64 / n as f64;
                    pts.push((a.0 + f * (q.0 - a.0), a.1 + f * (q.1 - a.1)));
                }
            }
            pts.push(q);
            prev = Some(q);
        }
    }
    let (left, right, centre) = (
        INSET,
        (aw - lw - INSET).max(0.0),
        ((aw - lw) / 2.0).max(0.0),
    );
    let (top, bottom, middle) = (
        INSET,
        (ah - lh - INSET).max(0.0),
        ((ah - lh) / 2.0).max(0.0),
    );
    use SeriesLabelPosition as P;
    let mut candidates = vec![
        (P::UpperRight, right, top),
        (P::UpperLeft, left, top),
        (P::LowerRight, right, bottom),
        (P::LowerLeft, left, bottom),
        (P::UpperMiddle, centre, top),
        (P::LowerMiddle, centre, bottom),
        (P::MiddleRight, right, middle),
        (P::MiddleLeft, left, middle),
    ];
    const GRID: usize = 8;
    for i in 0..=GRID {
        for j in 0..=GRID {
            let x = left + (right - left) * i as f64 / GRID as f64;
            let y = top + (bottom - top) * j as f64 / GRID as f64;
            candidates.push((P::Coordinate(x as i32, y as i32), x, y));
        }
    }
    let covered = |x: f64, y: f64| {
        pts.iter()
            .filter(|&&(u, v)| {
                (x - SLACK..=x + lw + SLACK).contains(&u)
                    && (y - SLACK..=y + lh + SLACK).contains(&v)
            })
            .count()
    };
    let mut best = (usize::MAX, P::UpperRight);
    for (pos, x, y) in candidates {
        let c = covered(x, y);
        if c < best.0 {
            best = (c, pos);
        }
        if c == 0 {
            break;
        }
    }
    best.1
}

fn draw_panel(panel: &Panel, area: &DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), PlotError> {
    let segments: Vec<Vec<Vec<(f64, f64)>>> =
        (0..panel.series.len()).map(|k| panel.segments(k)).collect();
    let all = || segments.iter().flatten().flatten();
    let has_data = all().next().is_some();
    // The x range covers every finite x, drawable or not, so panels over the same time span
    // line up even when a log panel drops its t = 0 point.
    let (x0, x1) = axis_range(
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0)),
        0.0,
    );
    let (y0, y1) = axis_range(all().map(|p| p.1), 0.05);

    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, TITLE_SIZE))
        .margin(MARGIN)
        .margin_right(2 * MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)?;
    let x_fmt = |v: &f64| tick_label(*v, x0, x1, X_TICKS);
    let y_fmt = |v: &f64| tick_label(*v, y0, y1, Y_TICKS);
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(panel.y_desc())
        .axis_desc_style((FONT, DESC_SIZE))
        .label_style((FONT, TICK_SIZE))
        .x_labels(X_TICKS)
        .y_labels(Y_TICKS)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(242, 242, 242))
        .draw()
        .map_err(draw_err)?;

    let bands = panel
        .shaded
        .iter()
        .filter(|(a, b)| a.is_finite() && b.is_finite() && a.max(x0) < b.min(x1))
        .map(|&(a, b)| {
            Rectangle::new(
                [(a.max(x0), y0), (b.min(x1), y1)],
                RGBColor(255, 200, 120).mix(0.3).filled(),
            )
        });
    chart.draw_series(bands).map_err(draw_err)?;

    if !has_data {
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let style = TextStyle::from((FONT, DESC_SIZE).into_font())
            .color(&RGBColor(120, 120, 120))
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ));
        chart
            .draw_series(std::iter::once(Text::new("no data", (cx, cy), style)))
            .map_err(draw_err)?;
    }

    let mut labels = Vec::new();
    for (k, (series, segs)) in panel.series.iter().zip(&segments).enumerate() {
        let colour = PALETTE[series.colour.unwrap_or(k) % PALETTE.len()];
        let style = colour.stroke_width(if series.style == LineStyle::Dashed {
            2
        } else {
            1
        });
        let label = if segs.is_empty() {
            format!("{} (no data)", series.name)
        } else {
            series.name.clone()
        };
        if !series.name.is_empty() {
            labels.push(label.clone());
        }
        let mut labelled = false;
        for seg in segs {
            let anno = if seg.len() == 1 {
                // A lone point (its neighbours are missing) would be an invisible line.
                chart.draw_series(std::iter::once(Circle::new(seg[0], 2, style.filled())))
            } else {
                match series.style {
                    LineStyle::Solid => {
                        chart.draw_series(LineSeries::new(seg.iter().copied(), style))
                    }
                    LineStyle::Dashed => {
                        chart.draw_series(DashedLineSeries::new(seg.iter().copied(), 6, 4, style))
                    }
                }
            }
            .map_err(draw_err)?;
            if !labelled {
                labelled = true;
                if !series.name.is_empty() {
                    anno.label(&label).legend(legend_mark(series.style, style));
                }
            }
        }
        if !labelled && !series.name.is_empty() {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(draw_err)?
                .label(&label)
                .legend(legend_mark(series.style, style));
        }
    }

    if !labels.is_empty() {
        let font: TextStyle = (FONT, LEGEND_SIZE).into_font().into();
        let mut text = MultiLineText::<(i32, i32), &str>::new((0, 0), &font);
        for l in &labels {
            text.push_line(l.as_str());
        }
        // The box plotters will draw: text, the line sample area and the margins.
        let (w, h) = text.estimate_dimension().map_err(draw_err)?;
        let size = (
            w + LEGEND_SAMPLE as i32 + 2 * LEGEND_MARGIN as i32,
            h + 2 * LEGEND_MARGIN as i32,
        );
        let area = chart.plotting_area().dim_in_pixel();
        let pos = legend_position(&segments, (x0, x1), (y0, y1), area, size);
        chart
            .configure_series_labels()
            .position(pos)
            .margin(LEGEND_MARGIN)
            .legend_area_size(LEGEND_SAMPLE)
            .label_font(font.clone())
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// The legend's line sample for a series.
fn legend_mark<DB: DrawingBackend>(
    line: LineStyle,
    style: ShapeStyle,
) -> impl Fn((i32, i32)) -> DynElement<'static, DB, (i32, i32)> {
    move |(x, y)| match line {
        LineStyle::Solid => PathElement::new(vec![(x, y), (x + 20, y)], style).into_dyn(),
        LineStyle::Dashed => {
            plotters::element::DashedPathElement::new(vec![(x, y), (x + 20, y)], 6, 3, style)
                .into_dyn()
        }
    }
}
