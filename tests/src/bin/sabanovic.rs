//! Šabanović & Uzunović's observer-based sliding-mode experiments, reconstructed: the planar
//! contact experiment (laws (i) and (ii)), the force and hybrid tasks, and the bilateral and
//! motion-reproduction demos. `cargo run --release -p iqv-tests --bin sabanovic [-- OUT_DIR]`
//! prints the report and writes it with the SVG figures to OUT_DIR (default `target/sabanovic`).

use std::path::PathBuf;

fn main() -> Result<(), iqv_tests::reports::Error> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/sabanovic".into()),
    );
    let report = iqv_tests::reports::sabanovic(Some(&out))?;
    print!("{}", report.text);
    eprintln!("report, logs and figures in {}", out.display());
    Ok(())
}
