//! Any simulation log as a figure: channels chosen by name patterns, grouped into panels, with
//! units on the axes and phases shaded (what `iqv plot` draws).

use crate::figure::{Figure, Panel, Series};
use crate::table::{Channel, LogError, Table};

/// Which channels go where. The default draws every channel except the x axis and the phases,
/// one panel per family (the name without its trailing joint number: `q1..q6` → `q`).
#[derive(Clone, Debug, Default)]
pub struct LogPlot {
    /// Patterns (`*` any text, `?` one character) choosing the channels; empty: all.
    pub channels: Vec<String>,
    /// Explicit panels, each a list of patterns; empty: one panel per family of the chosen
    /// channels.
    pub panels: Vec<Vec<String>>,
    /// The x channel (default `t`, else the first column).
    pub x: Option<String>,
    /// Patterns of extra channels to shade where non-zero (besides those with unit `phase`).
    pub shade: Vec<String>,
    pub title: Option<String>,
    /// Panels per row (default 1 for up to three panels, else 2).
    pub columns: Option<usize>,
    /// Figure size in px (default 560 × 300 per cell).
    pub size: Option<(u32, u32)>,
    /// Draw every sample; by default a long channel is thinned to the first, lowest, highest
    /// and last sample of each of [`BUCKETS`] stretches, which looks the same at figure width
    /// and keeps the SVG small.
    pub full_resolution: bool,
}

/// Stretches a long channel is thinned to (see [`LogPlot::full_resolution`]).
pub const BUCKETS: usize = 2000;

/// A near channel name for a pattern that matched nothing, quoted: the family glob `q*` when
/// the pattern is a family name (`tau` for `tau1..tau6`), a name equal up to case, or the
/// closest name within a third of the pattern's length in edits (a swap of two neighbours is one).
#[must_use]
pub fn suggest(pattern: &str, names: &[String]) -> Option<String> {
    let members: Vec<&str> = names
        .iter()
        .filter(|n| family(n) == pattern && n.as_str() != pattern)
        .map(String::as_str)
        .collect();
    if !members.is_empty() {
        return Some(format!("`{pattern}*` ({})", members.join(", ")));
    }
    let lower = pattern.to_lowercase();
    if let Some(n) = names.iter().find(|n| n.to_lowercase() == lower) {
        return Some(format!("`{n}`"));
    }
    let limit = (pattern.chars().count() / 3).max(1);
    names
        .iter()
        .map(|n| (strsim::damerau_levenshtein(pattern, n), n))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, n)| format!("`{n}`"))
}

/// The points of `(x, y)` to draw: all of them up to `2 * buckets`, else per stretch of
/// samples the first, lowest, highest and last of each run of finite values, in sample order,
/// with a NaN between runs so that gaps stay gaps.
#[must_use]
pub fn thin(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    let all = || x.iter().copied().zip(y.iter().copied());
    if buckets == 0 || n <= 2 * buckets {
        return all().collect();
    }
    let size = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(4 * buckets + 8);
    let mut start = 0;
    while start < n {
        let end = (start + size).min(n);
        let mut i = start;
        while i < end {
            if !(x[i].is_finite() && y[i].is_finite()) {
                if out.last().is_some_and(|p: &(f64, f64)| !p.1.is_nan()) {
                    out.push((x[i], f64::NAN));
                }
                i += 1;
                continue;
            }
            let run = i;
            let (mut lo, mut hi) = (i, i);
            while i < end && x[i].is_finite() && y[i].is_finite() {
                if y[i] < y[lo] {
                    lo = i;
                }
                if y[i] > y[hi] {
                    hi = i;
                }
                i += 1;
            }
            let mut picks = [run, lo, hi, i - 1];
            picks.sort_unstable();
            let mut prev = None;
            for k in picks {
                if prev != Some(k) {
                    out.push((x[k], y[k]));
                    prev = Some(k);
                }
            }
        }
        start = end;
    }
    out
}

/// Whether `name` matches the glob `pattern` (`*`, `?`; no escapes).
#[must_use]
pub fn glob(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    let (mut i, mut j) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || p[i] == n[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some((i, j));
            i += 1;
        } else if let Some((si, sj)) = star {
            i = si + 1;
            j = sj + 1;
            star = Some((si, sj + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

/// The name without its trailing digits (and a `_` before them): `tau3` → `tau`, `e_1` → `e`.
#[must_use]
pub fn family(name: &str) -> &str {
    let stem = name.trim_end_matches(|c: char| c.is_ascii_digit());
    let stem = if stem.len() < name.len() {
        stem.strip_suffix('_').unwrap_or(stem)
    } else {
        stem
    };
    if stem.is_empty() {
        name
    } else {
        stem
    }
}

/// Maximal runs of non-zero finite values, each from its first sample to the next sample
/// after it (the phase holds until then), or to its last sample at the end of the log.
#[must_use]
pub fn phase_intervals(x: &[f64], on: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, (&xi, &v)) in x.iter().zip(on).enumerate() {
        let active = v.is_finite() && v != 0.0;
        match (active, start) {
            (true, None) => start = Some(xi),
            (false, Some(s)) => {
                out.push((s, xi));
                start = None;
            }
            _ => {}
        }
        if i + 1 == x.len().min(on.len()) {
            if let Some(s) = start {
                out.push((s, xi));
            }
        }
    }
    out
}

fn label(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(u) => format!("{name} [{u}]"),
        None => name.to_string(),
    }
}

/// Indices of the channels (among `candidates`) matching any of `patterns`, in log order;
/// a pattern that matches nothing is an error listing what the log has.
fn select(
    table: &Table,
    candidates: &[usize],
    patterns: &[String],
) -> Result<Vec<usize>, LogError> {
    for p in patterns {
        if !candidates.iter().any(|&k| glob(p, &table.channels[k].name)) {
            let available: Vec<String> = candidates
                .iter()
                .map(|&k| table.channels[k].name.clone())
                .collect();
            return Err(LogError::UnknownChannel {
                pattern: p.clone(),
                suggestion: suggest(p, &available),
                available,
            });
        }
    }
    Ok(candidates
        .iter()
        .copied()
        .filter(|&k| patterns.iter().any(|p| glob(p, &table.channels[k].name)))
        .collect())
}

impl LogPlot {
    /// The figure of `table`.
    ///
    /// # Errors
    /// As [`LogPlot::figure_and_notes`].
    pub fn figure(&self, table: &Table) -> Result<Figure, LogError> {
        self.figure_and_notes(table).map(|(fig, _)| fig)
    }

    /// The figure of `table`, and a note for every drawn channel with non-finite values
    /// (drawn as gaps), naming the first line that has one.
    ///
    /// # Errors
    /// An unknown x channel or a pattern that matches no channel ([`LogError::UnknownChannel`],
    /// listing the log's channels, with a suggestion when one is near), a non-finite x value
    /// ([`LogError::NonFiniteX`]), a channel chosen by pattern that has no finite value
    /// ([`LogError::NoFiniteValue`]), or nothing left to draw.
    pub fn figure_and_notes(&self, table: &Table) -> Result<(Figure, Vec<String>), LogError> {
        let names = table.names();
        let xi = match &self.x {
            Some(x) => table
                .channels
                .iter()
                .position(|c| &c.name == x)
                .ok_or_else(|| LogError::UnknownChannel {
                    pattern: x.clone(),
                    suggestion: suggest(x, &names),
                    available: names.clone(),
                })?,
            None => table
                .channels
                .iter()
                .position(|c| c.name == "t")
                .unwrap_or(0),
        };
        let x = &table.channels[xi];
        if let Some(row) = x.values.iter().position(|v| !v.is_finite()) {
            return Err(LogError::NonFiniteX {
                file: table.file().to_string(),
                line: table.line(row),
                channel: x.name.clone(),
                value: x.values[row],
            });
        }
        let others: Vec<usize> = (0..table.channels.len()).filter(|&k| k != xi).collect();
        let mut shaded_by = select(table, &others, &self.shade)?;
        shaded_by.extend(others.iter().filter(|&&k| table.channels[k].is_phase()));
        shaded_by.sort_unstable();
        shaded_by.dedup();
        // Phases are shaded, not drawn, unless a pattern asks for them by name.
        let lines: Vec<usize> = others
            .iter()
            .copied()
            .filter(|k| !table.channels[*k].is_phase())
            .collect();
        let pick = |patterns: &[String]| -> Result<Vec<usize>, LogError> {
            if patterns.is_empty() {
                return Ok(lines.clone());
            }
            select(table, &others, patterns)
        };
        let groups: Vec<(String, Vec<usize>)> = if self.panels.is_empty() {
            let chosen = pick(&self.channels)?;
            let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
            for k in chosen {
                let f = family(&table.channels[k].name).to_string();
                match groups.iter_mut().find(|g| g.0 == f) {
                    Some(g) => g.1.push(k),
                    None => groups.push((f, vec![k])),
                }
            }
            groups
        } else {
            self.panels
                .iter()
                .map(|ps| Ok((ps.join(", "), pick(ps)?)))
                .collect::<Result<_, LogError>>()?
        };
        if groups.iter().all(|g| g.1.is_empty()) {
            return Err(LogError::NothingToPlot { available: names });
        }
        let chosen = !self.channels.is_empty() || !self.panels.is_empty();
        let mut notes = Vec::new();
        for &k in groups.iter().flat_map(|g| &g.1) {
            let c = &table.channels[k];
            let bad = c.values.iter().filter(|v| !v.is_finite()).count();
            if bad == c.values.len() && chosen {
                return Err(LogError::NoFiniteValue {
                    file: table.file().to_string(),
                    channel: c.name.clone(),
                    rows: bad,
                });
            }
            if let Some(row) = c.values.iter().position(|v| !v.is_finite()) {
                notes.push(format!(
                    "{}:{}: channel `{}` is `{:?}` here ({bad} of {} values are not finite); \
                     drawn as gaps",
                    table.file(),
                    table.line(row),
                    c.name,
                    c.values[row],
                    c.values.len()
                ));
            }
        }
        let shaded: Vec<(f64, f64)> = shaded_by
            .iter()
            .flat_map(|&k| phase_intervals(&x.values, &table.channels[k].values))
            .collect();
        let x_label = label(&x.name, x.unit.as_deref());
        let panels: Vec<Panel> = groups
            .iter()
            .map(|(title, ks)| {
                let buckets = if self.full_resolution { 0 } else { BUCKETS };
                panel(table, x, &x_label, title, ks, &shaded, buckets)
            })
            .collect();
        let n = panels.len();
        let cols = self
            .columns
            .unwrap_or(if n <= 3 { 1 } else { 2 })
            .clamp(1, n.max(1));
        let rows = n.div_ceil(cols);
        let title_px = if self.title.is_some() { 40 } else { 0 };
        let px = |k: usize, cell: u32| u32::try_from(k).unwrap_or(u32::MAX).saturating_mul(cell);
        let size = self
            .size
            .unwrap_or((px(cols, 560), px(rows, 300).saturating_add(title_px)));
        let mut fig = Figure::new(rows, cols).size(size.0, size.1);
        if let Some(t) = &self.title {
            fig = fig.title(t);
        }
        for p in panels {
            fig = fig.panel(p);
        }
        Ok((fig, notes))
    }
}

/// One panel: the y label carries the unit when every series shares it, else each legend
/// entry carries its own.
fn panel(
    table: &Table,
    x: &Channel,
    x_label: &str,
    title: &str,
    ks: &[usize],
    shaded: &[(f64, f64)],
    buckets: usize,
) -> Panel {
    let chans: Vec<&Channel> = ks.iter().map(|&k| &table.channels[k]).collect();
    let unit = chans.first().and_then(|c| c.unit.clone());
    let shared = chans.iter().all(|c| c.unit == unit);
    let y_label = if shared {
        label(title, unit.as_deref())
    } else {
        title.to_string()
    };
    Panel::new(title, x_label, y_label)
        .with_series(chans.iter().map(|c| {
            let name = if shared {
                c.name.clone()
            } else {
                label(&c.name, c.unit.as_deref())
            };
            Series {
                name,
                points: thin(&x.values, &c.values, buckets),
                ..Series::default()
            }
        }))
        .shade(shaded.iter().copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log() -> Table {
        Table::parse_csv(
            "log.csv",
            "t,q1 [rad],q2 [m],qd1,qd2,tau1,tau2,T,V,contact [phase],e_norm\n\
             0,0,0,0,0,0,0,0,0,0,0\n\
             0.1,1,2,3,4,5,6,7,8,1,9\n\
             0.2,1,2,3,4,5,6,7,8,1,9\n\
             0.3,1,2,3,4,5,6,7,8,0,9\n",
        )
        .unwrap()
    }

    #[test]
    fn globs() {
        assert!(glob("q*", "q1") && glob("q*", "qd2") && glob("q?", "q1"));
        assert!(!glob("q?", "qd1") && !glob("tau", "tau1") && glob("*", ""));
        assert!(glob("*_norm", "e_norm") && glob("a*b*c", "aXbYbc") && !glob("a*b", "ac"));
    }

    #[test]
    fn families_and_phases() {
        assert_eq!(family("tau12"), "tau");
        assert_eq!(family("e_1"), "e");
        assert_eq!(family("T"), "T");
        assert_eq!(family("42"), "42");
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(
            phase_intervals(&x, &[0.0, 1.0, 1.0, 0.0, 1.0]),
            [(1.0, 3.0), (4.0, 4.0)]
        );
        assert!(phase_intervals(&x, &[f64::NAN; 5]).is_empty());
    }

    #[test]
    fn default_panels_are_families_with_units() {
        let fig = LogPlot::default().figure(&log()).unwrap();
        let titles: Vec<&str> = fig.panels.iter().map(|p| p.title.as_str()).collect();
        assert_eq!(titles, ["q", "qd", "tau", "T", "V", "e_norm"]);
        let q = &fig.panels[0];
        // Mixed units: each series names its own.
        assert_eq!(q.y_label, "q");
        assert_eq!(q.series[0].name, "q1 [rad]");
        assert_eq!(fig.panels[3].y_label, "T [J]");
        assert_eq!(q.x_label, "t [s]");
        assert_eq!(q.shaded, [(0.1, 0.3)]);
        assert_eq!((fig.rows, fig.cols), (3, 2));
    }

    #[test]
    fn explicit_selection_and_errors() {
        let p = LogPlot {
            panels: vec![vec!["q?".into()], vec!["tau*".into(), "T".into()]],
            ..LogPlot::default()
        };
        let fig = p.figure(&log()).unwrap();
        assert_eq!(fig.panels.len(), 2);
        assert_eq!(fig.panels[1].title, "tau*, T");
        assert_eq!(fig.panels[1].series.len(), 3);
        let e = LogPlot {
            channels: vec!["w*".into()],
            ..LogPlot::default()
        }
        .figure(&log())
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("no channel matches `w*`; the log has: q1, q2, qd1"),
            "{e}"
        );
        let only = Table::parse_csv("l.csv", "t,on [phase]\n0,1\n").unwrap();
        let e = LogPlot::default().figure(&only).unwrap_err();
        assert!(matches!(e, LogError::NothingToPlot { .. }), "{e}");
    }

    #[test]
    fn unknown_channels_get_a_suggestion() {
        let names: Vec<String> = ["t", "q1", "q2", "tau1", "tau2", "e_norm"]
            .map(String::from)
            .to_vec();
        assert_eq!(
            suggest("tau", &names).as_deref(),
            Some("`tau*` (tau1, tau2)")
        );
        assert_eq!(suggest("E_NORM", &names).as_deref(), Some("`e_norm`"));
        assert_eq!(suggest("tua1", &names).as_deref(), Some("`tau1`"));
        assert_eq!(suggest("energy", &names), None);
        let e = LogPlot {
            channels: vec!["tua1".into()],
            ..LogPlot::default()
        }
        .figure(&log())
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("no channel matches `tua1` (did you mean `tau1`?); the log has: "),
            "{e}"
        );
    }

    #[test]
    fn non_finite_values_are_errors_or_notes() {
        let t = Table::parse_csv("l.csv", "t,a,b\n0,1,NaN\n\nNaN,2,NaN\n").unwrap();
        let e = LogPlot::default().figure(&t).unwrap_err();
        assert_eq!(
            e.to_string(),
            "l.csv:4: the x channel `t` is `NaN` here; the x axis needs a finite value in \
             every row"
        );
        let t = Table::parse_csv("l.csv", "t,a,b\n0,1,NaN\n1,inf,NaN\n").unwrap();
        let (fig, notes) = LogPlot::default().figure_and_notes(&t).unwrap();
        assert_eq!(fig.panels.len(), 2);
        assert_eq!(
            notes,
            [
                "l.csv:3: channel `a` is `inf` here (1 of 2 values are not finite); drawn as gaps",
                "l.csv:2: channel `b` is `NaN` here (2 of 2 values are not finite); drawn as gaps"
            ]
        );
        let e = LogPlot {
            channels: vec!["b".into()],
            ..LogPlot::default()
        }
        .figure(&t)
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "l.csv: channel `b` has no finite value (all 2 cells are NaN, inf or empty); leave \
             it out of the selection"
        );
    }

    #[test]
    fn thinning_keeps_extremes_and_gaps() {
        let x: Vec<f64> = (0..100).map(f64::from).collect();
        let mut y: Vec<f64> = x.iter().map(|v| (v * 0.7).sin()).collect();
        y[37] = 5.0;
        y[38] = f64::NAN;
        y[64] = -5.0;
        assert_eq!(thin(&x, &y, 50).len(), 100);
        let p = thin(&x, &y, 10);
        assert!(p.len() <= 4 * 10 + 10, "{}", p.len());
        assert!(p.contains(&(37.0, 5.0)) && p.contains(&(64.0, -5.0)));
        assert!(p.contains(&(0.0, 0.0)) && p.contains(&(99.0, y[99])));
        // The gap stays: one NaN point between 37 and 39.
        let gap = p.iter().position(|q| q.1.is_nan()).unwrap();
        assert_eq!((p[gap - 1].0, p[gap].0, p[gap + 1].0), (37.0, 38.0, 39.0));
        assert!(p.windows(2).all(|w| w[0].0 < w[1].0), "in sample order");
    }
}
