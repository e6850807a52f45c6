//! Multi-panel line figures on top of `plotters` (SVG backend only, naive font layout).
//!
//! Robustness rules: non-finite points (NaN, ±∞) are skipped and break the line there, so does
//! a non-positive value on a natural-log axis; a series with no drawable point keeps its legend
//! entry, marked "(no data)"; a panel with nothing to draw gets a unit range and a "no data"
//! note. Nothing here panics on data; layout mistakes (more panels than grid cells, a figure
//! too small for its grid) are [`PlotError`]s.

use crate::draw::draw_panel;
use crate::layout::Layout;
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

pub(crate) fn draw_err(e: impl std::fmt::Display) -> PlotError {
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

pub(crate) const FONT: &str = "sans-serif";
// plotters' SVG text comes out at size / 1.24 px.
pub(crate) const TITLE_SIZE: u32 = 18;
pub(crate) const DESC_SIZE: u32 = 16;
pub(crate) const TICK_SIZE: u32 = 14;
pub(crate) const LEGEND_SIZE: u32 = 15;
pub(crate) const SUPTITLE_SIZE: u32 = 23;
/// Pixel sizes of the chart furniture, used by the layout and the legend placement.
pub(crate) const X_LABEL_AREA: u32 = 46;
pub(crate) const Y_LABEL_AREA: u32 = 74;
pub(crate) const MARGIN: u32 = 10;
pub(crate) const LEGEND_MARGIN: u32 = 6;
pub(crate) const LEGEND_SAMPLE: u32 = 26;
pub(crate) const X_TICKS: usize = 7;
pub(crate) const Y_TICKS: usize = 6;

/// How a line is stroked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LineStyle {
    #[default]
    Solid,
    Dashed,
    /// Short dots: a third style for a line that lies on two others.
    Dotted,
}

impl LineStyle {
    /// `(dash, gap)` in px, `None` for a solid line.
    pub fn dash(self) -> Option<(u32, u32)> {
        match self {
            LineStyle::Solid => None,
            LineStyle::Dashed => Some((6, 4)),
            LineStyle::Dotted => Some((2, 3)),
        }
    }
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

    /// Drawn dotted.
    #[must_use]
    pub fn dotted(mut self) -> Self {
        self.style = LineStyle::Dotted;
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
    /// x intervals `[x0, x1]` shaded over the full height (e.g. contact phases). Each is
    /// drawn at least 1 px wide, consecutive ones in alternating tints with a mark at the
    /// start, so that touching intervals stay countable.
    pub shaded: Vec<(f64, f64)>,
    /// Draw both axes at the same px per unit (for geometry: paths, circles).
    pub equal_aspect: bool,
    /// The y axis shows at least `[lo, hi]` (e.g. the paper's range).
    pub y_show: Option<(f64, f64)>,
    /// The y range is fitted to the points with `x ≥` this only (e.g. past a t = 0 spike);
    /// the lines are clipped at the axes and a note names what went off scale.
    pub y_fit_after: Option<f64>,
    /// Caption lines drawn under the title, off the data.
    pub notes: Vec<String>,
    /// Draw every series in its own style even where two lines lie on each other (by default
    /// the later one is restyled dashed or dotted and a note says "B (dashed) lies on A").
    pub keep_styles: bool,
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

    /// Equal px per unit on both axes (the wider range sets the scale, the other axis grows).
    #[must_use]
    pub fn equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// The y axis shows at least `[lo, hi]` (e.g. the range of the paper's figure).
    #[must_use]
    pub fn show_y(mut self, lo: f64, hi: f64) -> Self {
        self.y_show = Some((lo.min(hi), lo.max(hi)));
        self
    }

    /// Fit the y range to the points with `x ≥ x_min` (plus [`Panel::show_y`]); what lies
    /// outside is clipped and noted under the title.
    #[must_use]
    pub fn y_fit_after(mut self, x_min: f64) -> Self {
        self.y_fit_after = Some(x_min);
        self
    }

    /// Keep every series' style even where lines coincide (see [`Panel::keep_styles`]).
    #[must_use]
    pub fn keep_styles(mut self) -> Self {
        self.keep_styles = true;
        self
    }

    /// A caption line under the title.
    #[must_use]
    pub fn note(mut self, text: impl Into<String>) -> Self {
        self.notes.push(text.into());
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
    pub(crate) fn segments(&self, k: usize) -> Vec<Vec<(f64, f64)>> {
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
        self.render().map(|(svg, _)| svg)
    }

    /// The geometry of the drawn figure (see [`Layout`]), from the same pass that draws it.
    ///
    /// # Errors
    /// As [`Figure::to_svg_string`].
    pub fn layout(&self) -> Result<Layout, PlotError> {
        self.render().map(|(_, layout)| layout)
    }

    /// The SVG document and its [`Layout`].
    ///
    /// # Errors
    /// As [`Figure::to_svg_string`].
    pub fn render(&self) -> Result<(String, Layout), PlotError> {
        self.check()?;
        let mut svg = String::new();
        let mut layout = Layout {
            size: self.size,
            panels: Vec::with_capacity(self.panels.len()),
        };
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
                layout.panels.push(draw_panel(panel, cell)?);
            }
            root.present().map_err(draw_err)?;
        }
        Ok((svg, layout))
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
