//! Fung & Chang's cases with applied forces the controller is not told exactly, the force
//! gain K, the periodic quick-return, λ(0) and the chapter's representation (issue 16),
//! judged on the plant's coordinates and multipliers. Thresholds from the chapter's statements
//! as in `claims_fung` (2 % band, 1 % of λ_d = 15 N).

use iqv_models::slider_crank::SliderCrank;
use iqv_runtime::constrained::solve_dependent;
use iqv_runtime::nalgebra::{SMatrix, SVector, Vector2};
use iqv_runtime::{CoriolisMatrix, ReducedMap};
use iqv_tests::claims_fung::FORCE_TOL;
use iqv_tests::fung_cases::CaseRun;
use iqv_tests::fung_chapter::ChapterSliderCrank;
use iqv_tests::fung_experiments::SliderLoad;
use iqv_tests::fung_report::{periodic_stroke, run, text, Extra, PERIODIC_FROM, STEADY};
use std::sync::OnceLock;

fn extra() -> &'static Extra {
    static R: OnceLock<Extra> = OnceLock::new();
    R.get_or_init(|| {
        let t0 = std::time::Instant::now();
        let e = run().unwrap();
        println!(
            "{}\n(runs: {:.2} s)",
            text(&e).unwrap(),
            t0.elapsed().as_secs_f64()
        );
        e
    })
}

fn told<const N: usize, const K: usize>(runs: &[(f64, CaseRun<N, K>)], t: f64) -> &CaseRun<N, K> {
    &runs.iter().find(|(x, _)| *x == t).unwrap().1
}

#[test]
fn slider_crank_forces_degrade_tracking_and_force_when_unknown() {
    let e = extra();
    let e0 = (iqv_tests::fung::THETA0 - iqv_tests::fung::THETA_D).abs();
    for load in [SliderLoad::Friction, SliderLoad::External, SliderLoad::Both] {
        let r = |t: f64| {
            &e.slider
                .iter()
                .find(|(l, x, _)| *l == load && *x == t)
                .unwrap()
                .2
        };
        let (exact, half, none) = (r(1.0), r(0.5), r(0.0));
        // Told exactly, the forces are cancelled: the nominal 0.8 s and λ = λ_d.
        let tb = exact.band_time(0.02).unwrap();
        assert!((0.6..1.0).contains(&tb), "{load:?}: {tb}");
        assert!(exact.force_error_after(STEADY) < 1e-2, "{load:?}");
        // The residual error is the unknown part's: half of it with a 50 % estimate.
        let ratio_e = half.error_after(STEADY) / none.error_after(STEADY);
        let ratio_f = half.force_error_after(STEADY) / none.force_error_after(STEADY);
        println!("{load:?}: e ratio {ratio_e:.3}, force ratio {ratio_f:.3}");
        assert!((0.3..0.65).contains(&ratio_e), "{load:?}: {ratio_e}");
        assert!((0.3..0.65).contains(&ratio_f), "{load:?}: {ratio_f}");
        // Unaware, the force error exceeds the 1 % of λ_d the chapter's Fig. 6a shows.
        assert!(none.force_error_after(STEADY) > FORCE_TOL, "{load:?}");
    }
    // The external force (and the sum) keeps θ out of the 2 % band: F10 does not hold.
    for load in [SliderLoad::External, SliderLoad::Both] {
        let none = &e
            .slider
            .iter()
            .find(|(l, x, _)| *l == load && *x == 0.0)
            .unwrap()
            .2;
        assert!(none.band_time(0.02).is_none(), "{load:?}");
        assert!(none.error_after(STEADY) > 0.02 * e0, "{load:?}");
    }
}

#[test]
fn quick_return_cutting_force_unknown_leaves_a_large_error() {
    let e = extra();
    let exact = told(&e.quick_return, 1.0);
    let tb = exact.band_time(0.02).unwrap();
    assert!((tb - 0.9).abs() <= 0.2, "{tb}");
    assert!(exact.force_error_after(STEADY) < 1e-2);
    // No gravity: nothing but −L s1 holds the unknown load at the set-point.
    let none = told(&e.quick_return, 0.0);
    let band = 0.02 * (std::f64::consts::PI - 4.712_f64).abs();
    assert!(
        none.error_after(STEADY) > 10.0 * band,
        "{}",
        none.error_after(STEADY)
    );
    assert!(none.force_error_after(STEADY) > 10.0 * FORCE_TOL);
    let half = told(&e.quick_return, 0.5);
    assert!(half.error_after(STEADY) < none.error_after(STEADY));
    assert!(half.error_after(STEADY) > band);
}

#[test]
fn toggle_motion_survives_unknown_forces_but_the_multipliers_do_not() {
    let e = extra();
    let (exact, none) = (told(&e.toggle, 1.0), told(&e.toggle, 0.0));
    let (t1, t0) = (
        exact.band_time(0.02).unwrap(),
        none.band_time(0.02).unwrap(),
    );
    assert!((t1 - t0).abs() <= 0.05, "{t1} {t0}");
    assert!(none.error_after(STEADY) < 0.02 * (iqv_tests::fung::THETA_D - 4.712));
    let f = none.force_error_after(STEADY);
    assert!(exact.force_error_after(STEADY) < 1e-2);
    assert!(f > FORCE_TOL && f < 0.15 * 15.0, "{f}");
}

#[test]
fn force_gain_shrinks_the_error_only_with_a_measured_multiplier() {
    let e = extra();
    let err = |r: &CaseRun<2, 1>| r.force_error_after(STEADY);
    let (m0, s0, x0) = (
        err(&e.k_model[0].1),
        err(&e.k_sensor[0].1),
        e.k_exact[0].1.force_error_after(0.0),
    );
    assert!(m0 > FORCE_TOL);
    for i in 0..e.k_model.len() {
        let k = e.k_model[i].0;
        // The model's λ omits the unknown force: K does not reduce its error.
        assert!(err(&e.k_model[i].1) >= 0.8 * m0, "K = {k}");
        // An ideal sensor: error = λ0 / (1 + K).
        let scaled = (1.0 + k) * err(&e.k_sensor[i].1);
        assert!(
            (scaled - s0).abs() <= 0.05 * s0,
            "K = {k}: {scaled} vs {s0}"
        );
        // Told exactly: the reaching-phase peak also scales as 1/(1 + K).
        let xs = (1.0 + k) * e.k_exact[i].1.force_error_after(0.0);
        assert!((xs - x0).abs() <= 0.05 * x0, "K = {k}: {xs} vs {x0}");
        // A sampled sensor: the sensor's result below K = 1, divergence above.
        let sampled = &e.k_sampled[i].1;
        if k < 1.0 {
            assert!(sampled.diverged_at.is_none());
            assert!(
                (err(sampled) - err(&e.k_sensor[i].1)).abs() <= 0.05 * s0,
                "K = {k}"
            );
        } else if k > 1.0 {
            assert!(sampled.diverged_at.is_some(), "K = {k}");
        }
    }
}

#[test]
fn periodic_quick_return_tracks_but_the_multipliers_chatter() {
    let e = extra();
    let [exact, none] = &e.periodic;
    assert!(exact.horizon() >= 2.99 && exact.diverged_at.is_none());
    assert!(exact.error_after(PERIODIC_FROM) <= 0.02);
    assert!(none.error_after(PERIODIC_FROM) > exact.error_after(PERIODIC_FROM));
    // Stroke 2LR/D and time ratio (π + 2 asin(R/D))/(π − 2 asin(R/D)) = 2 follow from the [R]
    // geometry: a check of the run, not a result.
    let (stroke, ratio) = periodic_stroke(exact);
    assert!(
        (stroke - 0.85).abs() < 0.01 && (ratio - 2.0).abs() < 0.15,
        "{stroke} {ratio}"
    );
    // F14: the multipliers leave the 1 % band by far in motion (sgn switching of Y1).
    assert!(exact.force_rms_after(PERIODIC_FROM) > FORCE_TOL);
}

#[test]
fn no_representation_starts_at_lambda_zero_and_the_chapter_lambda_is_offset_by_the_rod_weight() {
    let l = &extra().lambda_start;
    for (name, v) in [
        ("exact", l.exact.0),
        ("chapter", l.chapter.0),
        ("chapter on exact", l.chapter_on_exact.0),
    ] {
        assert!(v.abs() > 1.0, "{name}: λ(0) = {v}");
    }
    // Consistent representations end on λ_d; the chapter's controller on the physical
    // plant ends on λ_d − μ, μ = m2 g at rest (mechanisms.md §5 finding 4).
    assert!((l.exact.1 + 15.0).abs() < 1e-3 && (l.chapter.1 + 15.0).abs() < 1e-3);
    let want = -15.0 - l.mu;
    assert!(
        (l.chapter_on_exact.1 - want).abs() < 0.01 * l.mu,
        "{} vs {want}",
        l.chapter_on_exact.1
    );
    // The two passive multipliers differ by μ as well (U = 0 at rest).
    assert!(
        (l.passive.1 - l.passive.0 - l.mu).abs() < 0.01 * l.mu,
        "{:?}",
        l.passive
    );
}

#[test]
fn chapter_representation_has_the_exact_reduced_dynamics() {
    let (exact, chapter) = (SliderCrank::default(), ChapterSliderCrank::default());
    for th in [4.712, 5.2, 5.76, 0.4, 2.0] {
        let q = solve_dependent::<2, 1, _>(&exact, &Vector2::new(-0.3, th), 1e-14, 50).unwrap();
        let mut l = SMatrix::<f64, 2, 1>::zeros();
        exact.reduced_map_into(&q, &mut l).unwrap();
        let mut ld = SMatrix::<f64, 2, 1>::zeros();
        let qd = l * 1.7;
        exact.reduced_map_dot_into(&q, &qd, &mut ld).unwrap();
        // A, and Lᵀ(N1 q̇ + G), N1 = M L̇ + C L, of the reduced equation (eq. 36).
        type Terms<'a> =
            &'a dyn Fn(&mut SMatrix<f64, 2, 2>, &mut SMatrix<f64, 2, 2>, &mut SVector<f64, 2>);
        let terms = |m: Terms| {
            let (mut mm, mut c, mut g) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
            m(&mut mm, &mut c, &mut g);
            let n1 = (mm * ld + c * l) * 1.7;
            ((l.transpose() * mm * l)[0], (l.transpose() * (n1 + g))[0])
        };
        let a = terms(&|m, c, g| exact.joint_space_terms_into(&q, &qd, m, c, g));
        let b = terms(&|m, c, g| chapter.joint_space_terms_into(&q, &qd, m, c, g));
        // Equal on the manifold: the two full equations differ only along Φ_Qᵀ (Lᵀ removes it).
        assert!(
            (a.0 - b.0).abs() < 1e-12 * a.0.abs().max(1.0),
            "θ = {th}: {a:?} {b:?}"
        );
        assert!((a.1 - b.1).abs() < 1e-9, "θ = {th}: {a:?} {b:?}");
    }
}

#[test]
fn issue_16_figures_render_with_their_data() {
    let e = extra();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fung_issue16");
    std::fs::create_dir_all(&dir).unwrap();
    let paths = iqv_tests::plot_fung::extra_figures(&dir, e).unwrap();
    for (p, title) in paths.iter().zip([
        "(f) toggle, F_C + friction: multiplier λ1",
        "(a) steady force error",
        "(b) ram position x_C",
    ]) {
        let svg = std::fs::read_to_string(p).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains(title),
            "{}",
            p.display()
        );
        assert!(!svg.contains("no data"), "{}: an empty panel", p.display());
    }
    // The drawn disturbance curves are distinguishable: unaware and exact differ visibly.
    let sc: Vec<_> = e
        .slider
        .iter()
        .filter(|(l, _, _)| *l == SliderLoad::Both)
        .collect();
    let gap = sc[0]
        .2
        .e
        .iter()
        .zip(&sc[2].2.e)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    assert!(gap > 0.02, "{gap}");
}
