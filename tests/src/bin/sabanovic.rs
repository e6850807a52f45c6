//! Šabanović & Uzunović's observer-based sliding-mode experiments, reconstructed: the planar
//! contact experiment (laws (i) and (ii)), the force and hybrid tasks, and the bilateral and
//! motion-reproduction demos. `cargo run --release -p iqv-tests --bin sabanovic [-- OUT_DIR]`
//! prints the report and writes it with the SVG figures to OUT_DIR (default `target/sabanovic`).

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
    let demo = iqv_tests::bilateral::demo()?;
    let b = &demo.bilateral;
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let switches: Vec<f64> = b
        .contact_intervals()
        .iter()
        .flat_map(|&(a, e)| [a, e])
        .collect();
    let sums = b.force_sum();
    let in_contact = |i: usize| b.contact[i];
    let settled = |i: usize| switches.iter().all(|w| (b.t[i] - w).abs() > 0.05);
    let pick = |keep: &dyn Fn(usize) -> bool| -> Vec<f64> {
        (0..sums.len())
            .filter(|&i| keep(i))
            .map(|i| sums[i])
            .collect()
    };
    writeln!(
        r,
        "bilateral: max |x_s − x_m| {:.2e} m; max |f_h + f_e| in contact {:.3} N ({:.3} N at the impacts, within 50 ms of a contact switch) of max f_e {:.3} N",
        max_abs(&b.position_error()),
        max_abs(&pick(&|i| in_contact(i) && settled(i))),
        max_abs(&pick(&|i| in_contact(i) && !settled(i))),
        max_abs(&b.f_e)
    )?;
    let rp = &demo.replay;
    let dx: Vec<f64> = rp.x_rep.iter().zip(&rp.x_rec).map(|(a, b)| a - b).collect();
    writeln!(
        r,
        "reproduction: max |x_rep − x_rec| {:.2e} m",
        max_abs(&dx)
    )?;
    for p in iqv_tests::plot_bilateral::figures(&out, &demo)? {
        eprintln!("wrote {}", p.display());
    }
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
