//! Runs Herman's joint-space experiments and prints the report:
//! `cargo run --release -p iqv-tests --bin herman [-- OUT_DIR]` (CSV logs, the report and the
//! SVG figures `fig2_ddarm_gvc.svg`, `fig3_yasukawa.svg`, `fig4_ddarm.svg`, `fig_cl_kd.svg` go to
//! OUT_DIR, default `target/herman`).

use std::path::PathBuf;

fn main() -> Result<(), iqv_tests::reports::Error> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/herman".into()),
    );
    let report = iqv_tests::reports::herman(Some(&out))?;
    print!("{}", report.text);
    eprintln!("report, logs and figures in {}", out.display());
    Ok(())
}
