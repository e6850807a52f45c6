//! Runs all four paper reports and writes `REPRODUCTION.md` at the workspace root:
//! `cargo run --release -p iqv-tests --bin reproduce` (the reports and their CSV/SVG files go to
//! `target/{herman,herman_op,fung,sabanovic}/`).

fn main() -> Result<(), iqv_tests::reports::Error> {
    let root = iqv_tests::workspace_root();
    let reports = iqv_tests::reports::all(Some(&root.join("target")))?;
    let path = root.join("REPRODUCTION.md");
    std::fs::write(&path, iqv_tests::reports::reproduction_md(&reports))?;
    for r in &reports {
        eprintln!("{}: target/{}/report.txt", r.title, r.name);
    }
    eprintln!("wrote {}", path.display());
    Ok(())
}
