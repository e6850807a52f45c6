//! Runs all four paper reports and writes `REPRODUCTION.md` at the workspace root:
//! `cargo run --release -p iqv-tests --bin reproduce` (the reports and their CSV/SVG files go to
//! `target/{herman,herman_op,fung,sabanovic}/`). The sensitivity study of the claims that rest on
//! the lost parameter tables (`sensitivity_report`, ≈ 1 min) adds the file's last section.

use iqv_tests::sensitivity_report as sensitivity;

fn main() -> Result<(), iqv_tests::reports::Error> {
    let root = iqv_tests::workspace_root();
    let reports = iqv_tests::reports::all(Some(&root.join("target")))?;
    let path = root.join("REPRODUCTION.md");
    let (studies, summaries) = sensitivity::full()?;
    let md = iqv_tests::reports::reproduction_md(&reports);
    let section = sensitivity::section(&studies, &summaries);
    std::fs::write(&path, iqv_tests::reports::with_sensitivity(&md, &section))?;
    for r in &reports {
        eprintln!("{}: target/{}/report.txt", r.title, r.name);
    }
    eprintln!("wrote {}", path.display());
    // The claims' reason lines cite the study: refuse to leave them stale.
    sensitivity::check_cited(&summaries)?;
    Ok(())
}
