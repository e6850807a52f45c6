//! Fung & Chang's experiments: `cargo run --release -p iqv-tests --bin fung [-- OUT_DIR]` prints
//! the report and writes it with the SVG figures (Figs. 5–11) to OUT_DIR (default `target/fung`).

use iqv_runtime::control::fung::{Actuation, Switching};
use iqv_tests::fung;
use std::fmt::Write as _;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/fung".into()),
    );
    std::fs::create_dir_all(&out)?;
    let e = |e: iqv_runtime::control::ControlError| e.to_string();
    let slider = fung::slider_crank(Actuation::AllCoordinates, Switching::Sign, 1.0).map_err(e)?;
    let crank_only = fung::slider_crank(Actuation::Independent, Switching::Sign, 1.0).map_err(e)?;
    let qr = fung::quick_return().map_err(e)?;
    let tg = fung::toggle().map_err(e)?;
    let qrm = iqv_models::quick_return::QuickReturn::default();
    let tgm = iqv_models::toggle::Toggle::default();
    let qr_xc: Vec<f64> = qr.q.iter().map(|q| qrm.x_c(q)).collect();
    let tg_xb = [0, 1].map(|i| tg[i].q.iter().map(|q| tgm.x_b(q)).collect::<Vec<f64>>());

    let mut r = String::new();
    writeln!(r, "Fung & Chang 2011, force/motion SMC (standard sign convention; λ_d = −15 ≙ the chapter's 15)")?;
    let t2 = slider.band_time(fung::THETA_D, 0.02);
    let lam = slider.tail_mean(&slider.lambda, 0.5);
    let f1: Vec<f64> = slider.f.iter().map(|f| f[0]).collect();
    let f2: Vec<f64> = slider.f.iter().map(|f| f[1]).collect();
    writeln!(r, "slider-crank: θ {:.3} → {:.4} rad, 2 % band from {:?} s; x_B {:.4} → {:.4} m; λ → {:.3}; f1 → {:.3} N, f2 → {:.3} N; max |Φ| {:.1e}",
        slider.theta[0], slider.theta.last().unwrap_or(&f64::NAN), t2, slider.x_b[0], slider.x_b.last().unwrap_or(&f64::NAN), lam,
        slider.tail_mean(&f1, 0.5), slider.tail_mean(&f2, 0.5), slider.max_drift)?;
    writeln!(
        r,
        "slider-crank, crank torque only: λ → {:.3} (not regulated)",
        crank_only.tail_mean(&crank_only.lambda, 0.5)
    )?;
    let th = qr.coordinate(2);
    writeln!(
        r,
        "quick-return: θ π → {:.4} rad, 2 % band from {:?} s; x_C {:.3} → {:.3} m; λ → {:?}",
        th.last().unwrap_or(&f64::NAN),
        qr.band_time(&th, 4.712, 0.02),
        qr_xc[0],
        qr_xc.last().unwrap_or(&f64::NAN),
        qr.lambda.last().map(|l| (l[0], l[1]))
    )?;
    let du = tg[0]
        .u
        .iter()
        .zip(&tg[1].u)
        .fold(0.0f64, |a, (x, y)| a.max((x[2] - y[2]).abs()));
    let peak = tg[0].u.iter().fold(0.0f64, |a, x| a.max(x[2].abs()));
    for (i, label) in ["without", "with"].iter().enumerate() {
        writeln!(
            r,
            "toggle {label} friction: x_B {:.4} → {:.4} m",
            tg_xb[i][0],
            tg_xb[i].last().unwrap_or(&f64::NAN)
        )?;
    }
    writeln!(
        r,
        "toggle: crank torques differ by at most {du:.4} N·m of {peak:.4} N·m ({:.1} %)",
        100.0 * du / peak
    )?;
    for p in iqv_tests::plot_fung::figures(&out, &slider, &qr, qr_xc, &tg, tg_xb)? {
        eprintln!("wrote {}", p.display());
    }
    std::fs::write(out.join("report.txt"), &r)?;
    print!("{r}");
    Ok(())
}
