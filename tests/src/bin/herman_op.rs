//! Herman's operational-space experiments: `cargo run --release -p iqv-tests --bin herman_op
//! [-- OUT_DIR]` prints the report and writes it, the CSV logs and the SVG figures (`fig5_desired_op`,
//! `fig6_yasukawa_op`, `fig7_yasukawa_op`, `fig7_ngvc`, `fig8_ngvc`) to OUT_DIR (default
//! `target/herman_op`).

use std::path::PathBuf;

fn main() -> Result<(), iqv_tests::reports::Error> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/herman_op".into()),
    );
    let report = iqv_tests::reports::herman_op(Some(&out))?;
    print!("{}", report.text);
    eprintln!("report, logs and figures in {}", out.display());
    Ok(())
}
