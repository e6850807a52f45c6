//! Drawing one panel: the axis ranges (fitted past a spike, showing a given range, equal
//! scales), the lines clipped at the axes, the shaded bands, the legend placed off the data
//! (with headroom added when no spot is free), and the panel's [`PanelLayout`].

use crate::axis::{axis_range, tick_label};
use crate::figure::{
    draw_err, LineStyle, Panel, PlotError, DESC_SIZE, FONT, LEGEND_MARGIN, LEGEND_SAMPLE,
    LEGEND_SIZE, MARGIN, PALETTE, TICK_SIZE, TITLE_SIZE, X_LABEL_AREA, X_TICKS, Y_LABEL_AREA,
    Y_TICKS,
};
use crate::layout::{clip_y, AxisMap, PanelLayout, Rect, SeriesLayout};
use plotters::coord::Shift;
use plotters::prelude::*;

type Segments = Vec<Vec<(f64, f64)>>;

const NOTE_SIZE: u32 = 14;
/// The legend keeps this far from the plotting area's edges (px).
const INSET: f64 = 5.0;
/// …and this far from any drawn point (px).
const SLACK: f64 = 4.0;
/// Placement rounds: each adds headroom above the data when no spot is free.
const LEGEND_ROUNDS: usize = 4;

/// The lines as pixel points relative to the plotting area, filled in to ≤ 2 px steps.
fn area_points(
    segments: &[Segments],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (aw, ah): (f64, f64),
) -> Vec<(f64, f64)> {
    let to_px = |(x, y): (f64, f64)| ((x - x0) / (x1 - x0) * aw, (y1 - y) / (y1 - y0) * ah);
    let mut pts = Vec::new();
    for seg in segments.iter().flatten() {
        let mut prev: Option<(f64, f64)> = None;
        for &p in seg {
            let q = to_px(p);
            if let Some(a) = prev {
                let n = ((q.0 - a.0).hypot(q.1 - a.1) / 2.0).ceil().min(2000.0) as usize;
                for k in 1..n {
                    let f = k as f64 / n as f64;
                    pts.push((a.0 + f * (q.0 - a.0), a.1 + f * (q.1 - a.1)));
                }
            }
            pts.push(q);
            prev = Some(q);
        }
    }
    pts
}

/// Where a `(lw, lh)` px box inside an `(aw, ah)` px plotting area covers the fewest of
/// `pts`: the usual corners first (upper right preferred), then a grid. Returns the top-left
/// corner relative to the area and the number of points covered.
fn legend_spot(
    pts: &[(f64, f64)],
    (aw, ah): (f64, f64),
    (lw, lh): (f64, f64),
) -> (f64, f64, usize) {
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
    let mut candidates = vec![
        (right, top),
        (left, top),
        (right, bottom),
        (left, bottom),
        (centre, top),
        (centre, bottom),
        (right, middle),
        (left, middle),
    ];
    const GRID: usize = 8;
    for i in 0..=GRID {
        for j in 0..=GRID {
            candidates.push((
                left + (right - left) * i as f64 / GRID as f64,
                top + (bottom - top) * j as f64 / GRID as f64,
            ));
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
    let mut best = (right, top, usize::MAX);
    for (x, y) in candidates {
        let c = covered(x, y);
        if c < best.2 {
            best = (x, y, c);
        }
        if c == 0 {
            break;
        }
    }
    best
}

/// Widens one of the ranges so both axes get the same px per unit.
fn equalize(x: &mut (f64, f64), y: &mut (f64, f64), (aw, ah): (f64, f64)) {
    let (sx, sy) = (aw / (x.1 - x.0), ah / (y.1 - y.0));
    let widen = |r: &mut (f64, f64), px: f64, scale: f64| {
        let (mid, half) = (0.5 * (r.0 + r.1), 0.5 * px / scale);
        *r = (mid - half, mid + half);
    };
    if !(sx.is_finite() && sy.is_finite() && sx > 0.0 && sy > 0.0) {
        return;
    }
    if sx > sy {
        widen(x, aw, sy);
    } else {
        widen(y, ah, sx);
    }
}

/// A short number for a note.
fn short(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

/// The note for the points outside `[y0, y1]`: where along x and how far, per series.
fn off_scale_note(panel: &Panel, raw: &[Segments], (y0, y1): (f64, f64)) -> Option<String> {
    let mut x_max = f64::NEG_INFINITY;
    let mut entries = Vec::new();
    for (s, segs) in panel.series.iter().zip(raw) {
        let out: Vec<(f64, f64)> = segs
            .iter()
            .flatten()
            .copied()
            .filter(|p| p.1 < y0 || p.1 > y1)
            .collect();
        if out.is_empty() {
            continue;
        }
        x_max = out.iter().fold(x_max, |m, p| m.max(p.0));
        let far = out.iter().fold(0.0f64, |m, p| {
            if (p.1 - 0.5 * (y0 + y1)).abs() > (m - 0.5 * (y0 + y1)).abs() {
                p.1
            } else {
                m
            }
        });
        let far = if panel.log_y { far.exp() } else { far };
        entries.push(format!("{} {}", s.name, short(far)));
    }
    if entries.is_empty() {
        return None;
    }
    if entries.len() > 3 {
        entries.truncate(3);
        entries.push("…".into());
    }
    let quantity = panel.x_label.split('[').next().unwrap_or("x").trim();
    let quantity = if quantity.is_empty() { "x" } else { quantity };
    Some(format!(
        "off scale for {quantity} ≤ {}: {}",
        short(x_max),
        entries.join(", ")
    ))
}

/// Share of shared pixel cells from which two lines are drawn apart.
const RESTYLE_SHARE: f64 = 0.75;

/// The style each series is drawn in: a series whose drawn line lies on an earlier one in
/// the same style (the layout's test: [`crate::layout::coinciding`] on the pixels) gets the
/// first of dashed, dotted, solid that none of the lines it lies on uses, and a note says so
/// (unless [`Panel::keep_styles`]).
fn distinguish(panel: &Panel, px: &[Segments]) -> (Vec<LineStyle>, Vec<String>) {
    let mut styles: Vec<LineStyle> = panel.series.iter().map(|s| s.style).collect();
    let mut notes = Vec::new();
    if panel.keep_styles {
        return (styles, notes);
    }
    // Looser than the layout's 90 %, so that a pair it finds is restyled whatever the
    // alignment of its pixel grid; "mostly" below 95 %.
    let pairs: Vec<(usize, usize, f64)> = crate::layout::overlaps(px)
        .into_iter()
        .filter(|&(_, _, f)| f >= RESTYLE_SHARE)
        .collect();
    for j in 1..px.len() {
        let on: Vec<usize> = pairs
            .iter()
            .filter(|&&(_, b, _)| b == j)
            .map(|&(a, _, _)| a)
            .collect();
        let mostly = if pairs
            .iter()
            .filter(|&&(_, b, _)| b == j)
            .all(|&(_, _, f)| f >= 0.95)
        {
            ""
        } else {
            "mostly "
        };
        if on.is_empty() || !on.iter().any(|&i| styles[i] == styles[j]) {
            continue;
        }
        let free = [LineStyle::Dashed, LineStyle::Dotted, LineStyle::Solid]
            .into_iter()
            .find(|st| on.iter().all(|&i| styles[i] != *st));
        if let Some(st) = free {
            styles[j] = st;
        }
        let names: Vec<&str> = on.iter().map(|&i| panel.series[i].name.as_str()).collect();
        let how = match styles[j] {
            LineStyle::Solid => "solid",
            LineStyle::Dashed => "dashed",
            LineStyle::Dotted => "dotted",
        };
        notes.push(format!(
            "{} ({how}) lies {mostly}on {}",
            panel.series[j].name,
            names.join(", ")
        ));
    }
    (styles, notes)
}

/// The legend spot for `drawn` lines, adding headroom above the data (and re-equalizing an
/// equal-aspect panel) while no spot is free. Returns the clipped lines and the spot.
#[allow(clippy::too_many_arguments)]
fn place_legend(
    panel: &Panel,
    clip: &dyn Fn((f64, f64)) -> Vec<Segments>,
    xr: &mut (f64, f64),
    yr: &mut (f64, f64),
    (aw, ah): (f64, f64),
    legend_size: Option<(f64, f64)>,
) -> (Vec<Segments>, Option<(f64, f64, usize)>) {
    let mut drawn = clip(*yr);
    let Some((lw, lh)) = legend_size else {
        return (drawn, None);
    };
    let mut spot = None;
    for round in 0..LEGEND_ROUNDS {
        let pts = area_points(&drawn, *xr, *yr, (aw, ah));
        let s = legend_spot(&pts, (aw, ah), (lw, lh));
        spot = Some(s);
        let need = lh + 2.0 * INSET + SLACK;
        if s.2 == 0 || round + 1 == LEGEND_ROUNDS || need >= 0.8 * ah {
            break;
        }
        // No free spot: raise the top so a band above the data holds the legend.
        let top = drawn
            .iter()
            .flatten()
            .flatten()
            .fold(f64::NEG_INFINITY, |m, p| m.max(p.1));
        if !top.is_finite() {
            break;
        }
        let top = top.max(yr.0);
        yr.1 = (top * ah - need * yr.0) / (ah - need);
        if panel.equal_aspect {
            equalize(xr, yr, (aw, ah));
        }
        drawn = clip(*yr);
    }
    (drawn, spot)
}

fn chart_builder<'a, 'b, DB: DrawingBackend>(
    inner: &'a DrawingArea<DB, Shift>,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(inner);
    b.x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    b
}

/// The size of the plotting area a chart on `inner` gets.
fn probe<DB: DrawingBackend>(inner: &DrawingArea<DB, Shift>) -> Result<(f64, f64), PlotError> {
    let probe = chart_builder(inner)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(draw_err)?;
    let (w, h) = probe.plotting_area().dim_in_pixel();
    Ok((f64::from(w.max(1)), f64::from(h.max(1))))
}

/// Draws `panel` into `area` and returns what was drawn where.
pub(crate) fn draw_panel(
    panel: &Panel,
    area: &DrawingArea<SVGBackend<'_>, Shift>,
) -> Result<PanelLayout, PlotError> {
    let raw: Vec<Segments> = (0..panel.series.len()).map(|k| panel.segments(k)).collect();
    let has_data = raw.iter().flatten().flatten().next().is_some();
    // The x range covers every finite x, drawable or not, so panels over the same time span
    // line up even when a log panel drops its t = 0 point.
    let mut xr = axis_range(
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0)),
        0.0,
    );
    let fitted = |p: &&(f64, f64)| panel.y_fit_after.is_none_or(|x| p.0 >= x);
    let shown: Vec<f64> = panel
        .y_show
        .into_iter()
        .flat_map(|(a, b)| [a, b])
        .filter_map(|v| match panel.log_y {
            true if v > 0.0 => Some(v.ln()),
            true => None,
            false => Some(v),
        })
        .collect();
    let mut yr = axis_range(
        raw.iter()
            .flatten()
            .flatten()
            .filter(fitted)
            .map(|p| p.1)
            .chain(shown.iter().copied()),
        0.05,
    );
    let clips = panel.y_fit_after.is_some();
    let clip = |yr: (f64, f64)| -> Vec<Segments> {
        raw.iter()
            .map(|segs| {
                if clips {
                    segs.iter().flat_map(|s| clip_y(s, yr.0, yr.1)).collect()
                } else {
                    segs.clone()
                }
            })
            .collect()
    };
    let off_scale = clips && off_scale_note(panel, &raw, yr).is_some();

    // Title and caption lines, then the chart below them.
    let inner = area.margin(MARGIN, MARGIN, MARGIN, 2 * MARGIN);
    let mut inner = inner
        .titled(&panel.title, (FONT, TITLE_SIZE))
        .map_err(draw_err)?;
    let note_font = (FONT, NOTE_SIZE).into_font().color(&RGBColor(90, 90, 90));
    let mut notes = panel.notes.clone();
    for n in &panel.notes {
        inner = inner.titled(n, note_font.clone()).map_err(draw_err)?;
    }
    // Lines kept for the notes that depend on the final ranges (off-scale lines, crowded
    // bands), written once those are known.
    let (_, line_h) = inner
        .estimate_text_size("Ag", &note_font)
        .map_err(draw_err)?;
    let line_h = i32::try_from(line_h).unwrap_or(0);
    let line_h = line_h + 2 * (line_h / 2).min(5);
    let mut late_areas = Vec::new();
    let crowded = band_spans(panel, xr, f64::from(inner.dim_in_pixel().0)).1 > 0;
    for _ in 0..usize::from(off_scale) + usize::from(crowded) {
        let (top, rest) = inner.split_vertically(line_h);
        inner = rest;
        late_areas.push(top);
    }
    let (mut aw, mut ah) = probe(&inner)?;
    if panel.equal_aspect {
        equalize(&mut xr, &mut yr, (aw, ah));
    }

    // The legend's box, as plotters will draw it: text, line sample and margins.
    let labels: Vec<String> = panel
        .series
        .iter()
        .zip(&raw)
        .filter(|(s, _)| !s.name.is_empty())
        .map(|(s, segs)| {
            if segs.is_empty() {
                format!("{} (no data)", s.name)
            } else {
                s.name.clone()
            }
        })
        .collect();
    let legend_font: TextStyle = (FONT, LEGEND_SIZE).into_font().into();
    let legend_size = if labels.is_empty() {
        None
    } else {
        let mut text = MultiLineText::<(i32, i32), &str>::new((0, 0), &legend_font);
        for l in &labels {
            text.push_line(l.as_str());
        }
        let (w, h) = text.estimate_dimension().map_err(draw_err)?;
        Some((
            f64::from(w + LEGEND_SAMPLE as i32 + 2 * LEGEND_MARGIN as i32),
            f64::from(h + 2 * LEGEND_MARGIN as i32),
        ))
    };
    let (mut drawn, mut spot) = place_legend(panel, &clip, &mut xr, &mut yr, (aw, ah), legend_size);
    // Lines that lie on each other get different styles, and a note each; the notes take
    // room, so the legend is placed again in the shorter area.
    let rel_px = |drawn: &[Segments],
                  xr: (f64, f64),
                  yr: (f64, f64),
                  (aw, ah): (f64, f64)|
     -> Vec<Segments> {
        drawn
            .iter()
            .map(|segs| {
                segs.iter()
                    .map(|seg| {
                        seg.iter()
                            .map(|&(x, y)| {
                                (
                                    (x - xr.0) / (xr.1 - xr.0) * aw,
                                    (yr.1 - y) / (yr.1 - yr.0) * ah,
                                )
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect()
    };
    let (styles, same) = distinguish(panel, &rel_px(&drawn, xr, yr, (aw, ah)));
    if !same.is_empty() {
        for n in &same {
            let (top, rest) = inner.split_vertically(line_h);
            inner = rest;
            top.titled(n, note_font.clone()).map_err(draw_err)?;
        }
        (aw, ah) = probe(&inner)?;
        if panel.equal_aspect {
            equalize(&mut xr, &mut yr, (aw, ah));
        }
        (drawn, spot) = place_legend(panel, &clip, &mut xr, &mut yr, (aw, ah), legend_size);
    }
    notes.extend(same);
    let (x0, x1) = xr;
    let (y0, y1) = yr;
    let (bands, close) = band_spans(panel, xr, aw);
    let late = [
        off_scale.then(|| off_scale_note(panel, &raw, yr)).flatten(),
        (close > 0).then(|| {
            format!(
                "{} shaded intervals, {close} of them < 2 px wide or < 3 px apart (starts marked)",
                bands.len()
            )
        }),
    ];
    for (note, top) in late.into_iter().flatten().zip(&late_areas) {
        top.titled(&note, note_font.clone()).map_err(draw_err)?;
        notes.push(note);
    }
    let mut chart = chart_builder(&inner)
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
    let spec = chart.as_coord_spec().clone();
    let to_px = |p: (f64, f64)| {
        let (u, v) = spec.translate(&p);
        (f64::from(u), f64::from(v))
    };
    let (xa, ya) = (to_px((x0, y0)), to_px((x1, y1)));
    let mut layout = PanelLayout {
        title: panel.title.clone(),
        x_label: panel.x_label.clone(),
        y_label: panel.y_desc(),
        area: Rect {
            x0: xa.0,
            y0: ya.1,
            x1: ya.0,
            y1: xa.1,
        },
        x: AxisMap {
            lo: x0,
            hi: x1,
            px_lo: xa.0,
            px_hi: ya.0,
        },
        y: AxisMap {
            lo: y0,
            hi: y1,
            px_lo: xa.1,
            px_hi: ya.1,
        },
        notes,
        equal_aspect: panel.equal_aspect,
        ..PanelLayout::default()
    };

    draw_bands(&mut chart, &bands, &mut layout)?;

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

    let mut label_iter = labels.iter();
    for (k, (series, segs)) in panel.series.iter().zip(&drawn).enumerate() {
        let line = styles[k];
        let colour = series.colour.unwrap_or(k) % PALETTE.len();
        let style = PALETTE[colour].stroke_width(match line {
            LineStyle::Solid => 1,
            _ => 2,
        });
        let label = if series.name.is_empty() {
            None
        } else {
            label_iter.next()
        };
        let mut labelled = false;
        for seg in segs {
            let anno = if seg.len() == 1 {
                // A lone point (its neighbours are missing) would be an invisible line.
                chart.draw_series(std::iter::once(Circle::new(seg[0], 2, style.filled())))
            } else {
                match line.dash() {
                    None => chart.draw_series(LineSeries::new(seg.iter().copied(), style)),
                    Some((on, off)) => chart.draw_series(DashedLineSeries::new(
                        seg.iter().copied(),
                        on,
                        off,
                        style,
                    )),
                }
            }
            .map_err(draw_err)?;
            if !labelled {
                labelled = true;
                if let Some(l) = label {
                    anno.label(l).legend(legend_mark(line, style));
                }
            }
        }
        if let (false, Some(l)) = (labelled, label) {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(draw_err)?
                .label(l)
                .legend(legend_mark(line, style));
        }
        layout.series.push(SeriesLayout {
            name: series.name.clone(),
            style: line,
            colour,
            px: segs
                .iter()
                .map(|s| s.iter().map(|&p| to_px(p)).collect())
                .collect(),
            data: segs.clone(),
        });
    }

    if let (Some((lw, lh)), Some((lx, ly, _))) = (legend_size, spot) {
        let (lx, ly) = (lx.round(), ly.round());
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::Coordinate(lx as i32, ly as i32))
            .margin(LEGEND_MARGIN)
            .legend_area_size(LEGEND_SAMPLE)
            .label_font(legend_font.clone())
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(draw_err)?;
        let (bx, by) = (layout.area.x0, layout.area.y0);
        layout.legend = Some(Rect {
            x0: bx + lx,
            y0: by + ly,
            x1: bx + lx + lw,
            y1: by + ly + lh,
        });
    }
    Ok(layout)
}

/// The shaded intervals inside `xr`, each widened to at least 1 px of an `aw` px wide area,
/// and how many are < 2 px wide or < 3 px after the previous one (too close to count by eye).
fn band_spans(panel: &Panel, (x0, x1): (f64, f64), aw: f64) -> (Vec<(f64, f64)>, usize) {
    let px = (x1 - x0) / aw.max(1.0);
    let mut close = 0usize;
    let mut prev_end = f64::NEG_INFINITY;
    let mut out = Vec::new();
    for &(a, b) in &panel.shaded {
        if !(a.is_finite() && b.is_finite() && a.max(x0) <= b.min(x1)) {
            continue;
        }
        let a = a.max(x0);
        let b = b.min(x1).max(a + px);
        if a - prev_end < 3.0 * px || b - a < 2.0 * px {
            close += 1;
        }
        prev_end = b;
        out.push((a, b));
    }
    (out, close)
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The shaded intervals, consecutive ones in alternating tints with a darker edge at the
/// start, so that touching intervals stay apart.
fn draw_bands<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    bands: &[(f64, f64)],
    layout: &mut PanelLayout,
) -> Result<(), PlotError> {
    let (y0, y1) = (layout.y.lo, layout.y.hi);
    let tints = [RGBColor(255, 200, 120), RGBColor(240, 150, 80)];
    let edge = RGBColor(200, 110, 30);
    for (i, &(a, b)) in bands.iter().enumerate() {
        chart
            .draw_series([
                Rectangle::new([(a, y0), (b, y1)], tints[i % 2].mix(0.35).filled()),
                Rectangle::new([(a, y0), (a, y1)], edge.mix(0.6).stroke_width(1)),
            ])
            .map_err(draw_err)?;
        layout.bands.push(Rect {
            x0: layout.x.px(a),
            y0: layout.area.y0,
            x1: layout.x.px(b),
            y1: layout.area.y1,
        });
    }
    Ok(())
}

/// The legend's line sample for a series.
fn legend_mark<DB: DrawingBackend>(
    line: LineStyle,
    style: ShapeStyle,
) -> impl Fn((i32, i32)) -> DynElement<'static, DB, (i32, i32)> {
    move |(x, y)| match line.dash() {
        None => PathElement::new(vec![(x, y), (x + 20, y)], style).into_dyn(),
        Some((on, off)) => {
            plotters::element::DashedPathElement::new(vec![(x, y), (x + 20, y)], on, off, style)
                .into_dyn()
        }
    }
}
