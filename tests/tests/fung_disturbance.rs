//! Fung & Chang's cases with applied forces the controller is not told exactly, the force
//! gain K, the periodic quick-return and λ(0) (issue 16), judged on the plant.

use iqv_tests::fung_report::{run, text, Extra};
use std::sync::OnceLock;

fn extra() -> &'static Extra {
    static R: OnceLock<Extra> = OnceLock::new();
    R.get_or_init(|| run().unwrap())
}

#[test]
fn prints() {
    let t0 = std::time::Instant::now();
    let e = extra();
    println!(
        "{}\n({:.2} s)",
        text(e).unwrap(),
        t0.elapsed().as_secs_f64()
    );
}
