//! `REPRODUCTION.md` must be what the four reports conclude today. This runs the same
//! experiments as the reports (`iqv_tests::reports`, without writing CSV/SVG files), so it checks
//! every verdict and every measured number in the file, not a cheaper stand-in.

use iqv_tests::reports::{all, reproduction_md, without_sensitivity, Report, COMMAND};
use iqv_tests::verdict::Verdict;
use iqv_tests::workspace_root;
use std::sync::OnceLock;

/// The four reports, run once for both tests (≈ 1 min at opt-level 1).
fn reports() -> &'static [Report] {
    static R: OnceLock<Result<Vec<Report>, String>> = OnceLock::new();
    match R.get_or_init(|| all(None).map_err(|e| e.to_string())) {
        Ok(r) => r,
        Err(e) => panic!("a report failed: {e}"),
    }
}

#[test]
fn reproduction_md_is_fresh() {
    let want = reproduction_md(reports());
    let path = workspace_root().join("REPRODUCTION.md");
    let file = std::fs::read_to_string(&path).unwrap_or_default();
    // The sensitivity section is left to `tests/tests/sensitivity.rs` (its full study is slow).
    let have = without_sensitivity(&file);
    if have != want {
        let first = have
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(have.lines().count().min(want.lines().count()));
        panic!(
            "{} is stale (first difference at line {}):\n  file: {}\n  now:  {}\nrun `{COMMAND}` and review the diff",
            path.display(),
            first + 1,
            have.lines().nth(first).unwrap_or("<end of file>"),
            want.lines().nth(first).unwrap_or("<end of file>"),
        );
    }
}

/// The verdicts come from the measurements: the claims issue 16 found not to hold must not come
/// out as holding while the reconstructed models are unchanged.
#[test]
fn known_failures_are_not_reported_as_holding() {
    let verdict = |id: &str| {
        reports()
            .iter()
            .flat_map(|r| &r.claims)
            .find(|c| c.id == id)
            .map(|c| c.verdict)
            .unwrap_or_else(|| panic!("claim {id} missing"))
    };
    for id in ["C1", "C6", "C11", "C14", "C21", "C9", "C10", "S4", "scale"] {
        assert_ne!(verdict(id), Verdict::Holds, "{id}");
    }
    for id in ["C3", "C8", "C12", "C13", "C18", "F1", "F4", "S2"] {
        assert_eq!(verdict(id), Verdict::Holds, "{id}");
    }
}

/// Every `tests/tests/FILE.rs::function` pointer in a verdict table names an existing test.
#[test]
fn test_pointers_name_existing_tests() {
    for c in reports().iter().flat_map(|r| &r.claims) {
        let Some((file, func)) = c.test.split_once("::") else {
            continue;
        };
        if !file.starts_with("tests/tests/") {
            continue;
        }
        let src = std::fs::read_to_string(workspace_root().join(file))
            .unwrap_or_else(|e| panic!("{}: {file}: {e}", c.id));
        assert!(
            src.contains(&format!("fn {func}(")),
            "{}: no `fn {func}` in {file}",
            c.id
        );
    }
}
