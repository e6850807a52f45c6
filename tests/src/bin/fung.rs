//! Fung & Chang's experiments: `cargo run --release -p iqv-tests --bin fung [-- OUT_DIR]` prints
//! the report and writes it with the SVG figures (Figs. 5–11) to OUT_DIR (default `target/fung`).

use std::path::PathBuf;

fn main() -> Result<(), iqv_tests::reports::Error> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/fung".into()),
    );
    let report = iqv_tests::reports::fung(Some(&out))?;
    print!("{}", report.text);
    eprintln!("report, logs and figures in {}", out.display());
    Ok(())
}
