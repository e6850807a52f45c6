//! The Šabanović & Uzunović experiments of issue 16 part 2: the functional-relationship task
//! (13), scaled bilateral control, the disturbance observer next to the equivalent-control
//! observer, the y-direction forces of Figs. 3 and 6, and the moved-wall replay. Every
//! assertion is on plant-measured quantities; the margins are the verdict thresholds of
//! `claims_smc.rs` (S7–S11).

use iqv_tests::bilateral::{moved_wall, run_bilateral, scaled_errors, Scaling, Scenario};
use iqv_tests::claims_smc::find;
use iqv_tests::sabanovic::{run_contact, summarize, ContactSetup, Law};
use iqv_tests::sabanovic_dob::{self as dob, DobSetup, Estimator};
use iqv_tests::sabanovic_functional::{self as functional, FunctionalSetup};

#[test]
fn functional_relation_is_held_by_the_observer_based_law() {
    let setup = FunctionalSetup::default();
    let run = functional::run(&setup).unwrap();
    let band = run.xi_band(0.5);
    let loaded = run.xi_band(setup.t_step + 0.3);
    let turned = run.q.last().unwrap()[0];
    println!(
        "ξ(0) = {:?}; max |ξ| after 0.5 s: {:.2e} m, {:.2e} rad; after the step {:.2e} m, {:.2e} rad; q1 turned {turned:.2} rad",
        run.xi[0], band[0], band[1], loaded[0], loaded[1]
    );
    // Started off the relation, so the convergence is the controller's work.
    assert!(run.xi[0][0].abs() > 0.1 * setup.radius);
    // More than a full turn: M_ξ⁻¹ = Ψ A_n⁻¹ Ψᵀ went through its whole range (cos q1 both signs).
    assert!(turned > 2.0 * std::f64::consts::PI, "{turned}");
    // S7's threshold: |ξ1| ≤ 1 % of r, |ξ2| ≤ 1 mrad, also with the unknown step load on.
    assert!(
        band[0] <= 0.01 * setup.radius && band[1] <= 1e-3,
        "{band:?}"
    );
    assert!(
        loaded[0] <= 0.01 * setup.radius && loaded[1] <= 1e-3,
        "{loaded:?}"
    );
}

#[test]
fn scaled_bilateral_control_holds_both_relations() {
    let s = Scaling::STANDARD;
    let sc = Scenario::scaled(s).unwrap();
    let log = run_bilateral(&sc).unwrap();
    let e = scaled_errors(&log, s);
    let eq = sc.scaled_equilibrium();
    println!(
        "{e:?}; static balance x_m = {eq:.5} m; contacts {:?}",
        log.contact_intervals()
    );
    assert_eq!(log.contact_intervals().len(), 1, "one contact phase");
    // S8's threshold.
    assert!(e.position <= 2e-4, "{}", e.position);
    assert!(
        e.force <= 0.05 * e.peak_force,
        "{} of {}",
        e.force,
        e.peak_force
    );
    // The scaled relations, seen at the peaks: x_s/x_m = α, and the hold position is where the
    // operator's spring balances β times the wall's (1 %).
    assert!((e.slave_peak / e.master_peak / s.alpha - 1.0).abs() < 0.01);
    assert!(
        (e.master_peak / eq - 1.0).abs() < 0.01,
        "{} vs {eq}",
        e.master_peak
    );
    // Unscaled, the same session would put the slave 2 cm deeper into the wall: the scaling acts.
    assert!(e.slave_peak < 0.6 * e.master_peak);
}

#[test]
fn dob_and_equivalent_control_observer_side_by_side() {
    let setup = DobSetup::default();
    let s: Vec<_> = Estimator::ALL
        .iter()
        .map(|&w| {
            let s = dob::summarize(&setup, &dob::run(&setup, w).unwrap());
            println!("{}: {s:?}", w.label());
            s
        })
        .collect();
    let (ec, dob, blind) = (&s[0], &s[1], &s[2]);
    // Both reject the unknown 5 N step: tracking with it on is as good as without (10 %).
    for d in [ec, dob] {
        assert!(d.loaded_rms <= 1.1 * d.tracking_rms, "{d:?}");
        assert!(d.tracking_rms < 1e-3, "{d:?}");
    }
    // Given ẍ_ref the DOB's feed-forward has no filter lag: at least 2× better tracking.
    assert!(
        dob.tracking_rms <= 0.5 * ec.tracking_rms,
        "{dob:?} vs {ec:?}"
    );
    // Without ẍ_ref it is far worse than the EC observer, which needs no reference acceleration.
    assert!(blind.tracking_rms >= 10.0 * ec.tracking_rms, "{blind:?}");
    // Same filter, same gains: equally smooth forces (within 5 %).
    assert!((dob.force_variation / ec.force_variation - 1.0).abs() < 0.05);
}

#[test]
fn y_direction_forces_follow_the_contact_normal_and_are_drawn() {
    use iqv_runtime::nalgebra::Vector2;
    let mut peaks = Vec::new();
    for setup in [ContactSetup::default(), ContactSetup::stiff()] {
        for law in [Law::Observer, Law::Classical] {
            let run = run_contact(&setup, law).unwrap();
            let s = summarize(&setup, &run);
            println!(
                "{law:?}: λ_y RMS {:.3} N, max {:.3} N",
                s.y_force_rms, s.y_force_max
            );
            // The frictionless circle pushes along its normal: λ ∥ (x − c) at every contact
            // sample (the y-force is the plant's, not a drawing artefact).
            for (x, l) in run.x.iter().zip(&run.lambda) {
                let d = Vector2::new(x[0], x[1]) - setup.obstacle.centre;
                let l = Vector2::new(l[0], l[1]);
                if l.norm() > 1e-6 {
                    assert!((d.perp(&l)).abs() <= 1e-9 * d.norm() * l.norm() + 1e-12);
                    assert!(d.dot(&l) < 0.0, "the tip pushes into the obstacle");
                }
            }
            if law == Law::Observer && setup == ContactSetup::default() {
                let fig = iqv_tests::plot_sabanovic::contact_figure(&setup, &run, law, "compliant");
                let p = &fig.panels[5];
                assert!(p.title.contains("y-force"));
                let drawn: Vec<f64> = p.series[0].points.iter().map(|q| q.1).collect();
                let want: Vec<f64> = run.lambda.iter().map(|l| l[1]).collect();
                assert_eq!(drawn, want);
                assert_eq!(p.shaded, run.contact_intervals());
            }
            peaks.push(s.y_force_max);
        }
    }
    // S10's contrast: (ii)'s y-force peak at least twice (i)'s on both obstacles.
    assert!(
        peaks[1] >= 2.0 * peaks[0] && peaks[3] >= 2.0 * peaks[2],
        "{peaks:?}"
    );
}

#[test]
fn moved_wall_replay_reduces_the_force_error_as_37_predicts() {
    let sc = Scenario::standard();
    let log = run_bilateral(&sc).unwrap();
    let runs = moved_wall(&sc, &log, &[0.001, -0.001, 0.005], &[0.0, 0.01, 0.1]).unwrap();
    for r in &runs {
        println!(
            "shift {:+.3} kh {:.2}: Δf {:.3} N ((37) {:.3}), Δx {:.2e} m, f_rec {:.3} N",
            r.shift, r.kh, r.force_error, r.predicted, r.position_error, r.recorded
        );
    }
    let k_e = sc.wall.contact.stiffness();
    // With the contact kept (±1 mm, and 5 mm at kh = 0.1), the hold-phase force error is (37)'s
    // static value to 2 % of K_eΔ.
    for r in &runs {
        let kept = r.shift.abs() < 0.002 || r.kh >= 0.1;
        if kept {
            assert!(
                (r.force_error - r.predicted).abs() <= 0.02 * k_e * r.shift.abs(),
                "{} {}: {} vs {}",
                r.shift,
                r.kh,
                r.force_error,
                r.predicted
            );
        }
    }
    // Position-only replay carries the whole K_eΔ; the force weight divides it by 1 + khK_e/c.
    let at = |kh| find(&runs, 0.001, kh).unwrap().force_error.abs() / (k_e * 0.001);
    assert!((at(0.0) - 1.0).abs() < 0.02 && at(0.01) < 0.4 && at(0.1) < 0.06);
    // 5 mm farther at the demo's kh: the replay never reaches the wall, all force is lost.
    let lost = find(&runs, 0.005, 0.01).unwrap();
    assert!((lost.force_error + lost.recorded).abs() < 1e-9, "{lost:?}");
}

#[test]
fn new_figures_carry_their_data() {
    use iqv_tests::plot_bilateral::{moved_wall_figure, scaled_figure};
    use iqv_tests::plot_sabanovic::{dob_figure, functional_figure};
    let s = Scaling::STANDARD;
    let log = run_bilateral(&Scenario::scaled(s).unwrap()).unwrap();
    let fig = scaled_figure(s, &log);
    let rel = &fig.panels[3].series[0].points;
    let e = scaled_errors(&log, s);
    let drawn_max = rel.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
    assert!(
        drawn_max >= e.force,
        "the force relation panel draws f_h + βf_e"
    );
    let sc = Scenario::standard();
    let base = run_bilateral(&sc).unwrap();
    let moved = moved_wall(&sc, &base, &[0.001], &[0.0, 0.1]).unwrap();
    let fig = moved_wall_figure(&moved);
    let pts = &fig.panels[3].series[0].points;
    assert_eq!(pts.len(), 2);
    assert!((pts[0].1 - moved[0].force_error).abs() < 1e-12);
    let fs = FunctionalSetup {
        t_end: 1.0,
        ..FunctionalSetup::default()
    };
    let fr = functional::run(&fs).unwrap();
    let fig = functional_figure(&fs, &fr);
    // (c) starts at 0.5 s with the plant's ξ1 there, in mm.
    let i = fr.t.iter().position(|t| *t >= 0.5).unwrap();
    let p0 = fig.panels[2].series[0].points[0];
    assert_eq!(p0.0, fr.t[i]);
    assert!((p0.1 - 1e3 * fr.xi[i][0]).abs() < 1e-12);
    let ds = DobSetup {
        t_end: 0.6,
        ..DobSetup::default()
    };
    let runs: Vec<_> = Estimator::ALL
        .iter()
        .map(|&w| dob::run(&ds, w).unwrap())
        .collect();
    let fig = dob_figure(&ds, &runs);
    assert_eq!(fig.panels[0].series.len(), 3);
    assert_eq!(fig.panels[1].series.len(), 2);
    assert!(fig.panels[1].series[0].points[0].0 >= 0.5);
    let svg = fig.to_svg_string().unwrap();
    assert!(svg.contains("disturbance observer"));
}
