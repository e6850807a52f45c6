//! Verdicts on the papers' claims: each report decides them from its own measured numbers (a
//! threshold taken from the paper's statement) and prints them as a Markdown table.

use std::fmt::Write as _;

/// How a claim fared in this reproduction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Holds,
    HoldsPartly,
    DoesNotHold,
    /// The claim cannot be checked with what the project has (the reason says why).
    NotReproducible,
}

impl Verdict {
    /// The table cell.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::HoldsPartly => "holds partly",
            Verdict::DoesNotHold => "does not hold",
            Verdict::NotReproducible => "not reproducible",
        }
    }

    /// `Holds` if `full`, else `HoldsPartly` if `part`, else `DoesNotHold`.
    pub fn grade(full: bool, part: bool) -> Self {
        if full {
            Verdict::Holds
        } else if part {
            Verdict::HoldsPartly
        } else {
            Verdict::DoesNotHold
        }
    }
}

/// One row of a verdict table.
#[derive(Debug, Clone)]
pub struct Claim {
    /// The claim's id in the reference notes (C1…C22, F…, S…).
    pub id: &'static str,
    /// What the paper says.
    pub paper: &'static str,
    /// What this run measured (numbers with fixed formatting, so the table is deterministic).
    pub measured: String,
    pub verdict: Verdict,
    /// Why it does not (fully) hold, as far as it is known; the threshold used when it holds.
    pub reason: String,
    /// The test that checks it (`file::function`), or where the number comes from.
    pub test: &'static str,
}

impl Claim {
    /// A claim whose verdict comes from `verdict`; `why_not` is kept only when it does not hold
    /// fully, `rule` (the threshold) always.
    pub fn new(
        id: &'static str,
        paper: &'static str,
        measured: String,
        verdict: Verdict,
        rule: &str,
        why_not: &str,
        test: &'static str,
    ) -> Self {
        let reason = if verdict == Verdict::Holds || why_not.is_empty() {
            rule.to_string()
        } else {
            format!("{rule}; {why_not}")
        };
        Claim {
            id,
            paper,
            measured,
            verdict,
            reason,
            test,
        }
    }
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The Markdown verdict table, headed by `title`, with a count of each verdict.
pub fn table(title: &str, claims: &[Claim]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "### {title}\n");
    let _ = writeln!(
        s,
        "| claim | paper | measured | verdict | threshold / reason | test |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for c in claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | **{}** | {} | {} |",
            c.id,
            cell(c.paper),
            cell(&c.measured),
            c.verdict.label(),
            cell(&c.reason),
            cell(c.test)
        );
    }
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        s,
        "\n{} claims: {} hold, {} hold partly, {} do not hold, {} not reproducible.",
        claims.len(),
        count(Verdict::Holds),
        count(Verdict::HoldsPartly),
        count(Verdict::DoesNotHold),
        count(Verdict::NotReproducible)
    );
    s
}

/// `t` with two decimals, or `> horizon` when it never converged.
pub fn time(t: Option<f64>, horizon: f64) -> String {
    t.map_or(format!("> {horizon} s"), |v| format!("{v:.2} s"))
}

/// The smallest and largest ratio `a/b` over the samples with `t0 ≤ t ≤ t1` (two runs logged on
/// the same grid `t`): a claim "A is worse than B" checked at every sample, not at one instant.
pub fn ratio_range(t: &[f64], a: &[f64], b: &[f64], t0: f64, t1: f64) -> (f64, f64) {
    t.iter()
        .zip(a.iter().zip(b))
        .filter(|(t, _)| **t >= t0 && **t <= t1)
        .map(|(_, (a, b))| a / b)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r), hi.max(r))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_escapes_pipes_and_counts_verdicts() {
        let c = |v| Claim::new("C0", "a | b", "1".into(), v, "rule", "why", "t::f");
        let s = table("T", &[c(Verdict::Holds), c(Verdict::DoesNotHold)]);
        assert!(s.contains("a \\| b"));
        assert!(s.contains("| **holds** | rule |"));
        assert!(s.contains("| **does not hold** | rule; why |"));
        assert!(s.contains("2 claims: 1 hold, 0 hold partly, 1 do not hold"));
    }
}
