//! Analysis of the sensitivity study (`sensitivity`): for each of C1, C6, C11, C20, C21, how many
//! plausible parameter sets make it hold, and which parameters it hinges on (Spearman rank
//! correlation of each sampled parameter with the claim's metric). Also the REPRODUCTION.md section
//! and the numbers the claims' reason lines cite ([`CITED`], checked against a full run by the
//! `reproduce` binary).

use crate::sensitivity::{
    at_range_end, check, climb, corner, metric, study, Arm, Sample, Study, Values, NAMES, RULES,
};
use crate::verdict::Verdict;
use std::fmt::Write as _;

/// Kept samples per arm in the full study (`reproduce`), and the seed of the first arm.
pub const COUNT: usize = 300;
pub const SEED: u64 = 16;

/// The heading of the REPRODUCTION.md section (the freshness test stops there).
pub const HEADING: &str = "## Sensitivity to the lost parameter tables (C1, C6, C11, C20, C21)";

/// A parameter counts as one the claim hinges on from this |ρ| on.
const HINGE_RHO: f64 = 0.3;

/// The coordinate search after the random study: over this many parameters (largest |ρ|
/// first), for at most this many passes.
pub const SEARCH: (usize, usize) = (8, 4);

/// The corner start moves the parameters with at least this |ρ| (smaller ones are noise).
const CORNER_RHO: f64 = 0.1;

/// The study of all three arms with `count` samples each.
pub fn run(count: usize) -> Result<Vec<Study>, String> {
    Arm::ALL
        .iter()
        .zip(SEED..)
        .map(|(&arm, seed)| study(arm, count, seed))
        .collect()
}

/// One claim's result over the samples of its arm.
#[derive(Debug, Clone)]
pub struct Summary {
    pub id: &'static str,
    pub arm: Arm,
    pub holds: usize,
    pub partly: usize,
    pub of: usize,
    pub nominal: Verdict,
    pub nominal_metric: f64,
    /// The metric's smallest and largest value over the samples.
    pub metric_range: (f64, f64),
    /// Sampled parameters by decreasing |ρ| (Spearman, parameter against metric), |ρ| ≥ 0.3.
    pub hinges: Vec<(&'static str, f64)>,
    /// The coordinate search's end point (verdict, metric), started from the sample with the
    /// metric most in the claim's favour, if a search was run.
    pub searched: Option<(Verdict, f64, Values)>,
}

/// Average ranks (ties share their mean rank).
fn ranks(x: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..x.len()).collect();
    idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && x[idx[j + 1]] == x[idx[i]] {
            j += 1;
        }
        let mean = 0.5 * (i + j) as f64;
        for &k in &idx[i..=j] {
            r[k] = mean;
        }
        i = j + 1;
    }
    r
}

/// Spearman's rank correlation; NaN when either side is constant.
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let (rx, ry) = (ranks(x), ranks(y));
    let n = rx.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx == 0.0 || syy == 0.0 {
        f64::NAN
    } else {
        sxy / (sxx * syy).sqrt()
    }
}

/// Every claim of a study, summarized; with `search` = (parameters, passes), each also gets a
/// coordinate search ([`climb`]) from its most favourable sample.
pub fn summarize(s: &Study, search: Option<(usize, usize)>) -> Vec<Summary> {
    let fixed = s.arm.fixed();
    s.arm
        .claims()
        .iter()
        .enumerate()
        .map(|(c, &id)| {
            let count = |v: Verdict| {
                s.samples
                    .iter()
                    .filter(|x| x.outcome.verdicts[c] == v)
                    .count()
            };
            let y: Vec<f64> = s.samples.iter().map(|x| x.outcome.metrics[c]).collect();
            let mut rho: Vec<(usize, f64)> = (0..NAMES.len())
                .filter(|&i| !fixed[i])
                .map(|i| {
                    let x: Vec<f64> = s.samples.iter().map(|x| x.values[i]).collect();
                    (i, spearman(&x, &y))
                })
                .filter(|(_, r)| r.is_finite())
                .collect();
            rho.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            let range = y
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            let dir = metric(id).2;
            let searched = search.map(|(k, passes)| {
                let order: Vec<usize> = rho.iter().take(k).map(|r| r.0).collect();
                let start: &Sample = s
                    .samples
                    .iter()
                    .max_by(|a, b| {
                        (dir * a.outcome.metrics[c]).total_cmp(&(dir * b.outcome.metrics[c]))
                    })
                    .unwrap_or(&s.nominal);
                // A second search from the corner the (not negligible) correlations point to.
                let moves: Vec<(usize, f64)> = rho
                    .iter()
                    .filter(|r| r.1.abs() >= CORNER_RHO)
                    .map(|&(i, r)| (i, dir * r))
                    .collect();
                let v = corner(s.arm, &start.values, &moves);
                let mut end = climb(s.arm, c, start, &order, passes);
                if let Ok(outcome) = s.arm.evaluate(&v) {
                    let other = climb(s.arm, c, &Sample { values: v, outcome }, &order, passes);
                    if dir * (other.outcome.metrics[c] - end.outcome.metrics[c]) > 0.0 {
                        end = other;
                    }
                }
                (end.outcome.verdicts[c], end.outcome.metrics[c], end.values)
            });
            Summary {
                id,
                arm: s.arm,
                holds: count(Verdict::Holds),
                partly: count(Verdict::HoldsPartly),
                of: s.samples.len(),
                nominal: s.nominal.outcome.verdicts[c],
                nominal_metric: s.nominal.outcome.metrics[c],
                metric_range: range,
                hinges: rho
                    .iter()
                    .filter(|r| r.1.abs() >= HINGE_RHO)
                    .map(|&(i, r)| (NAMES[i], r))
                    .collect(),
                searched,
            }
        })
        .collect()
}

/// What a claim's reason line cites from the full study ([`COUNT`] samples, [`SEED`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cited {
    pub id: &'static str,
    pub holds: usize,
    pub partly: usize,
    pub of: usize,
    /// The (up to) two parameters with the largest |ρ|.
    pub hinges: [&'static str; 2],
    /// Where the coordinate search ends.
    pub searched: Option<Verdict>,
}

/// The full study's numbers as the claims cite them; `reproduce` fails when they are stale.
pub const CITED: [Cited; 5] = [
    Cited {
        id: "C1",
        holds: 0,
        partly: 0,
        of: 300,
        hinges: ["cx3", ""],
        searched: Some(Verdict::DoesNotHold),
    },
    Cited {
        id: "C11",
        holds: 0,
        partly: 0,
        of: 300,
        hinges: ["cx3", "m3"],
        searched: Some(Verdict::Holds),
    },
    Cited {
        id: "C6",
        holds: 0,
        partly: 0,
        of: 300,
        hinges: ["cx3", "cx2"],
        searched: Some(Verdict::DoesNotHold),
    },
    Cited {
        id: "C20",
        holds: 0,
        partly: 37,
        of: 300,
        hinges: ["cx3", "l3"],
        searched: Some(Verdict::HoldsPartly),
    },
    Cited {
        id: "C21",
        holds: 0,
        partly: 300,
        of: 300,
        hinges: ["cz3", "cy3"],
        searched: Some(Verdict::HoldsPartly),
    },
];

impl Summary {
    /// This summary in the form of [`CITED`].
    pub fn cited(&self) -> Cited {
        let h = |i: usize| self.hinges.get(i).map_or("", |x| x.0);
        Cited {
            id: self.id,
            holds: self.holds,
            partly: self.partly,
            of: self.of,
            hinges: [h(0), h(1)],
            searched: self.searched.map(|x| x.0),
        }
    }
}

/// The reason-line text for claim `id`.
pub fn cited(id: &str) -> String {
    let Some(c) = CITED.iter().find(|c| c.id == id) else {
        return "not in the sensitivity study".to_string();
    };
    let hinges = match c.hinges {
        ["", _] => "no single parameter (all |ρ| < 0.3)".to_string(),
        [a, ""] => a.to_string(),
        [a, b] => format!("{a}, then {b}"),
    };
    let search = c.searched.map_or(String::new(), |v| {
        format!(
            "; a coordinate search from the most favourable set ends at \"{}\"",
            v.label()
        )
    });
    format!(
        "sensitivity study (REPRODUCTION.md, \"Sensitivity to the lost parameter tables\"): holds in {} and partly in {} of {} plausible parameter sets{search}; its metric hinges most on {hinges}",
        c.holds, c.partly, c.of
    )
}

/// `Err` listing the claims whose [`CITED`] entry differs from the full study's summaries.
pub fn check_cited(summaries: &[Summary]) -> Result<(), String> {
    let mut stale = String::new();
    for s in summaries {
        let now = s.cited();
        if CITED.iter().find(|c| c.id == s.id) != Some(&now) {
            let _ = writeln!(stale, "    {now:?},");
        }
    }
    if stale.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "sensitivity_report::CITED is stale; the study now gives:\n{stale}"
        ))
    }
}

fn fmt_hinges(h: &[(&str, f64)]) -> String {
    if h.is_empty() {
        return "no single parameter (all |ρ| < 0.3)".to_string();
    }
    h.iter()
        .take(4)
        .map(|(n, r)| format!("{n} ({r:+.2})"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn pct(n: usize, of: usize) -> String {
    format!("{n} ({:.0} %)", 100.0 * n as f64 / of.max(1) as f64)
}

/// The full study ([`COUNT`] samples per arm, with the [`SEARCH`]) and its summaries.
pub fn full() -> Result<(Vec<Study>, Vec<Summary>), String> {
    let studies = run(COUNT)?;
    let summaries = studies
        .iter()
        .flat_map(|s| summarize(s, Some(SEARCH)))
        .collect();
    Ok((studies, summaries))
}

/// The REPRODUCTION.md section.
pub fn section(studies: &[Study], summaries: &[Summary]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{HEADING}\n");
    let _ = writeln!(
        s,
        "Generated by the same command (not checked by `reproduction_fresh`, which stops at this heading; \
         `tests/tests/sensitivity.rs` runs a small sample). The claims below depend on Herman's lost \
         Tables 1–2. Each arm's parameters not published in the chapter are redrawn around the model \
         file's values ({RULES}); the heavy arm keeps the NGVC override list [S] and link 1's inert \
         entries. Every kept set reruns the claim's experiment and verdict function unchanged. The \
         metric is continuous so that it can be ranked; ρ is Spearman's rank correlation of a sampled \
         parameter with it (listed when |ρ| ≥ {HINGE_RHO}). To look past random draws, a coordinate \
         search then starts from the most favourable kept set and moves the {} parameters of largest \
         |ρ| one at a time to five points across their ranges, keeping plausible moves that favour \
         the claim ({} passes at most); a second search starts from the corner the correlations point to \
         (every parameter with |ρ| ≥ {CORNER_RHO}, by decreasing |ρ|, pushed to the favourable end of its \
         range unless that makes the set implausible), and the better end is reported.\n",
        SEARCH.0, SEARCH.1
    );
    let _ = writeln!(s, "| arm | seed | kept | rejected draws | failed runs |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for st in studies {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            st.arm.name(),
            st.seed,
            st.samples.len(),
            st.rejected,
            st.failed
        );
    }
    let _ = writeln!(
        s,
        "\n| claim | arm | nominal | holds | holds partly | metric | nominal metric | range over the sets | search ends at | hinges on (ρ) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for sm in summaries {
        let (name, good, _) = metric(sm.id);
        let searched = sm.searched.map_or("not run".to_string(), |(v, m, _)| {
            format!("{:.3} ({})", m, v.label())
        });
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {name} ({good}) | {:.3} | {:.3}…{:.3} | {searched} | {} |",
            sm.id,
            sm.arm.name(),
            sm.nominal.label(),
            pct(sm.holds, sm.of),
            pct(sm.partly, sm.of),
            sm.nominal_metric,
            sm.metric_range.0,
            sm.metric_range.1,
            fmt_hinges(&sm.hinges)
        );
    }
    for sm in summaries {
        let Some((Verdict::Holds, _, v)) = &sm.searched else {
            continue;
        };
        let nominal = sm.arm.nominal();
        let fixed = sm.arm.fixed();
        let changed: Vec<String> = (0..NAMES.len())
            .filter(|&i| !fixed[i] && v[i] != nominal[i])
            .map(|i| {
                let end = if at_range_end(sm.arm, v, i) { "*" } else { "" };
                format!("{}{end} {:.3} ({:.3})", NAMES[i], v[i], nominal[i])
            })
            .collect();
        let _ = writeln!(
            s,
            "\n{} holds on the search's end set, {} (value and, in brackets, the model file's; * at an end of its range): {}.",
            sm.id,
            sm.arm.name(),
            changed.join(", ")
        );
        match sm.arm.all_verdicts(v) {
            Ok(all) => {
                let list: Vec<String> = all
                    .iter()
                    .map(|(id, x)| format!("{id} {}", x.label()))
                    .collect();
                let _ = writeln!(
                    s,
                    "On that set every claim judged on this arm comes out: {}.",
                    list.join(", ")
                );
            }
            Err(e) => {
                let _ = writeln!(s, "Rerunning this arm's other claims on it failed: {e}.");
            }
        }
    }
    s
}

/// Checks every kept sample of `studies` again (for the tests).
pub fn all_valid(studies: &[Study]) -> Result<(), String> {
    for st in studies {
        for x in &st.samples {
            check(&x.values)?;
        }
    }
    Ok(())
}
