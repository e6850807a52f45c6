//! The reconstructed contact experiment of Šabanović & Uzunović (mechanisms.md §8, values
//! [R]) and the force and hybrid tasks on the same arm and obstacle, under model mismatch
//! (heavier links) and unmodelled joint friction.

use iqv_tests::sabanovic::{
    run_contact, run_force_task, run_hybrid_task, summarize, ContactRun, ContactSetup, Law,
};

/// Largest |σ| after 0.5 s away from contact switches (±50 ms), per row.
fn sigma_band(run: &ContactRun) -> [f64; 2] {
    let switches: Vec<f64> = run
        .contact_intervals()
        .iter()
        .flat_map(|&(a, b)| [a, b])
        .collect();
    let mut band = [0.0f64; 2];
    for (t, s) in run.t.iter().zip(&run.sigma) {
        if *t > 0.5 && switches.iter().all(|w| (t - w).abs() > 0.05) {
            band[0] = band[0].max(s[0].abs());
            band[1] = band[1].max(s[1].abs());
        }
    }
    band
}

#[test]
fn observer_based_law_tracks_y_and_regulates_the_x_force() {
    let setup = ContactSetup::default();
    let run = run_contact(&setup, Law::Observer).unwrap();
    let s = summarize(&setup, &run);
    let band = sigma_band(&run);
    println!(
        "{} (K_e = 2000 N/m): {s:?}, σ band {band:?}",
        Law::Observer.label()
    );
    // Two clean contact phases, one per revolution of the reference.
    assert_eq!((s.transitions, s.contacts_made), (4, 2));
    assert!(s.free_error < 6e-3, "free-motion error {}", s.free_error);
    assert!(
        s.contact_y_error < 2e-4,
        "y error in contact {}",
        s.contact_y_error
    );
    assert!(s.force_samples > 500 && s.regulated_share > 0.99);
    assert!(s.force_rms < 0.5 && s.force_max < 2.5, "force error {s:?}");
    // σ in m/s; the x row sees the force limit engage and release as the reference enters
    // and leaves the obstacle.
    assert!(band[0] < 3e-2 && band[1] < 1e-2, "σ band {band:?}");
}

#[test]
fn classical_law_does_not_control_the_x_force() {
    let setup = ContactSetup::default();
    let (i, ii) = (
        summarize(&setup, &run_contact(&setup, Law::Observer).unwrap()),
        summarize(&setup, &run_contact(&setup, Law::Classical).unwrap()),
    );
    println!(
        "K_e = 2000 N/m: contact transitions (i) {} vs (ii) {}; x-force RMS error (i) {:.3} N vs (ii) {:.3} N",
        i.transitions, ii.transitions, i.force_rms, ii.force_rms
    );
    assert!(
        ii.force_rms > 10.0 * i.force_rms && ii.force_rms > 5.0,
        "{ii:?}"
    );
}

#[test]
fn classical_law_makes_and_breaks_contact_on_a_stiff_obstacle() {
    let setup = ContactSetup::stiff();
    let (i, ii) = (
        summarize(&setup, &run_contact(&setup, Law::Observer).unwrap()),
        summarize(&setup, &run_contact(&setup, Law::Classical).unwrap()),
    );
    println!(
        "K_e = 1e5 N/m: contact transitions (i) {} vs (ii) {}; x-force RMS error (i) {:.3} N vs (ii) {:.3} N",
        i.transitions, ii.transitions, i.force_rms, ii.force_rms
    );
    assert!(i.transitions <= 8, "(i) {i:?}");
    assert!(ii.transitions >= 4 * i.transitions, "(ii) {ii:?}");
    assert!(i.force_rms < 0.5 && ii.force_rms > 20.0, "{i:?} {ii:?}");
}

#[test]
fn force_task_tracks_a_varying_force_reference() {
    let run = run_force_task(&ContactSetup::default(), 3.0).unwrap();
    let (band, err) = (run.sigma_band(0.3), run.force_error(0.3));
    let drift = run
        .x
        .iter()
        .zip(&run.x_ref)
        .zip(&run.t)
        .filter(|(_, t)| **t >= 0.3)
        .fold(0.0f64, |m, ((x, r), _)| m.max((x[1] - r[1]).abs()));
    println!(
        "force task: |λ − λ_ref| ≤ {err:.4} N, σ band {band:?}, contact point drift {drift:.2e} m"
    );
    assert_eq!(run.contacts.transitions, 0, "contact kept");
    assert!(err < 0.05 && band[0] < 2e-3 && drift < 1e-3);
}

#[test]
fn hybrid_task_keeps_contact_and_tracks_y() {
    let run = run_hybrid_task(&ContactSetup::default(), 3.0).unwrap();
    let (band, err) = (run.sigma_band(0.3), run.force_error(0.3));
    let ey = run
        .x
        .iter()
        .zip(&run.x_ref)
        .zip(&run.t)
        .filter(|(_, t)| **t >= 0.3)
        .fold(0.0f64, |m, ((x, r), _)| m.max((x[1] - r[1]).abs()));
    // The force the x row settles at, independently of the controller: with the reference
    // 2 cm inside and sliding (c e_x = −hλ_x), the spring K_e p meets c (p − 0.02) = −h K_e p,
    // so p = 0.02 c / (c + h K_e) and λ_x = K_e p (20 N with the default values).
    let s = ContactSetup::default();
    let (ke, c, h) = (s.obstacle.stiffness, s.c, s.h);
    let static_force = ke * 0.02 * c / (c + h * ke);
    let settled: Vec<f64> = run
        .t
        .iter()
        .zip(&run.force)
        .filter(|(t, _)| **t >= 0.3)
        .map(|(_, f)| *f)
        .collect();
    let mean = settled.iter().sum::<f64>() / settled.len() as f64;
    println!(
        "hybrid task: σ band {band:?}, |y − y_ref| ≤ {ey:.2e} m, |λ_x − λ_implied| ≤ {err:.3} N, \
         mean λ_x {mean:.2} N (static balance {static_force:.2} N)"
    );
    assert_eq!(run.contacts.transitions, 0, "contact kept");
    assert!(band.iter().all(|b| *b < 2e-3) && ey < 1e-4);
    // The y motion along the curved surface tilts the normal by up to ~11°, hence 10 %.
    assert!(
        (mean / static_force - 1.0).abs() < 0.1,
        "{mean} vs {static_force}"
    );
}

#[test]
fn contact_figures_render() {
    use iqv_tests::plot_sabanovic::{contact_figure, figures};
    let setup = ContactSetup::default();
    let run = run_contact(&setup, Law::Observer).unwrap();
    let force = run_force_task(&setup, 1.0).unwrap();
    let hybrid = run_hybrid_task(&setup, 1.0).unwrap();
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sabanovic_figures");
    std::fs::create_dir_all(&dir).unwrap();
    let paths = figures(
        &dir,
        &[("compliant", &setup, Law::Observer, &run)],
        &force,
        &hybrid,
    )
    .unwrap();
    let names: Vec<_> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["contact_compliant_i.svg", "force_hybrid_tasks.svg"]);
    let fig = contact_figure(&setup, &run, Law::Observer, "compliant");
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for p in &fig.panels {
        assert!(svg.contains(&p.title), "panel {:?} missing", p.title);
    }
    // The two contact phases are shaded in panels (b)–(d): at least six filled rectangles.
    assert_eq!(fig.panels[1].shaded.len(), 2);
    assert!(svg.matches("<rect").count() >= 6, "shaded bands missing");
    assert!(!svg.contains("no data"));
}

#[test]
fn sensor_low_pass_and_actuator_lag_act_as_configured() {
    use iqv_runtime::nalgebra::Vector2;
    use iqv_tests::sabanovic::{ContactPlant, ForceSensor};
    let setup = ContactSetup {
        force_filter: 0.005,
        actuator_lag: 0.005,
        ..ContactSetup::default()
    };
    // A unit force step read at 1 ms samples through a 5 ms low-pass: 1 − e^{−k/5}.
    let mut sensor = ForceSensor::new(&setup);
    assert_eq!(sensor.read(Vector2::zeros()), Vector2::zeros());
    for k in 1..=5 {
        let want = 1.0 - (-f64::from(k) / 5.0).exp();
        let got = sensor.read(Vector2::new(1.0, 0.0))[0];
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
    // Free motion (tip far from the obstacle): after one sample of a torque step the lagged
    // actuator has moved the arm less, by about the lag's share of the impulse.
    let x0 = Vector2::new(0.3, 0.35);
    let no_lag = ContactSetup::default();
    let (mut lagged, mut ideal) = (
        ContactPlant::at_rest(&setup, x0),
        ContactPlant::at_rest(&no_lag, x0),
    );
    let tau = Vector2::new(1.0, 0.0);
    lagged.advance(&tau).unwrap();
    ideal.advance(&tau).unwrap();
    let ratio = lagged.qd[0] / ideal.qd[0];
    // The lag is stepped at the start of each of the 10 sub-steps (h = 0.1 ms) and held:
    // the mean applied share is 1 − (1/10) Σ_k e^{−k h/τ}, τ = 5 ms.
    let want = 1.0 - (1..=10).map(|k| (-0.02 * f64::from(k)).exp()).sum::<f64>() / 10.0;
    println!("velocity ratio after one sample {ratio:.4} (lag model {want:.4})");
    assert!((ratio / want - 1.0).abs() < 0.01, "{ratio} vs {want}");
}
