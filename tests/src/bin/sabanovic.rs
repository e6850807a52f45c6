//! Šabanović & Uzunović's observer-based contact experiment, reconstructed:
//! `cargo run --release -p iqv-tests --bin sabanovic [-- OUT_DIR]` prints the report and writes
//! it with the SVG figures to OUT_DIR (default `target/sabanovic`).

use iqv_tests::sabanovic::{
    run_contact, run_force_task, run_hybrid_task, summarize, ContactSetup, Law,
};
use std::fmt::Write as _;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/sabanovic".into()),
    );
    std::fs::create_dir_all(&out)?;
    let (compliant, stiff) = (ContactSetup::default(), ContactSetup::stiff());
    let regimes = [
        (
            "compliant obstacle (K_e = 2000 N/m, the notes' values)",
            &compliant,
        ),
        ("stiff obstacle (K_e = 1e5 N/m, relay K = 1000 N)", &stiff),
    ];
    let mut r = String::new();
    writeln!(r, "Šabanović & Uzunović 2022, planar contact example (reconstructed [R]; plant heavier than nominal, joint friction)")?;
    let mut runs = Vec::new();
    for (regime, setup) in regimes {
        for law in [Law::Observer, Law::Classical] {
            let run = run_contact(setup, law)?;
            let s = summarize(setup, &run);
            writeln!(
                r,
                "{regime}, {}: {} contact transitions ({} contacts); free-motion error ≤ {:.2e} m; |y − y_ref| in contact ≤ {:.2e} m; x-force error RMS {:.3} N, max {:.3} N (λ_ref = {} N)",
                law.label(), s.transitions, s.contacts_made, s.free_error, s.contact_y_error, s.force_rms, s.force_max, setup.force_ref
            )?;
            runs.push((regime, setup, law, run));
        }
    }
    let force = run_force_task(&compliant, 3.0)?;
    writeln!(
        r,
        "force task: |λ − λ_ref| ≤ {:.4} N after 0.3 s (λ_ref = 10 + 3 sin 2t N), σ band {:.2e}",
        force.force_error(0.3),
        force.sigma_band(0.3)[0]
    )?;
    let hybrid = run_hybrid_task(&compliant, 3.0)?;
    let band = hybrid.sigma_band(0.3);
    writeln!(
        r,
        "hybrid task: σ bands {:.2e} (motion), {:.2e} (force) after 0.3 s, {} contact transitions",
        band[0], band[1], hybrid.contacts.transitions
    )?;
    let refs: Vec<_> = runs
        .iter()
        .map(|(regime, setup, law, run)| (*regime, *setup, *law, run))
        .collect();
    for p in iqv_tests::plot_sabanovic::figures(&out, &refs, &force, &hybrid)? {
        eprintln!("wrote {}", p.display());
    }
    std::fs::write(out.join("report.txt"), &r)?;
    print!("{r}");
    Ok(())
}
