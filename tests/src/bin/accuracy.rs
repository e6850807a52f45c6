//! Runs the accuracy study of the `f32` code (issue 15) and writes `ACCURACY.md` at the
//! workspace root: `cargo run --profile test -p iqv-tests --bin accuracy` (the tests' build).

fn main() -> Result<(), String> {
    let study = iqv_tests::accuracy_report::run()?;
    let path = iqv_tests::workspace_root().join("ACCURACY.md");
    std::fs::write(&path, iqv_tests::accuracy_report::markdown(&study))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}
