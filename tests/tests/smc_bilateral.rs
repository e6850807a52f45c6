//! Bilateral master–slave control (33)–(35) and haptic motion reproduction (36)–(37) on
//! simulated 1-DOF devices with inertia mismatch and friction (`iqv_tests::bilateral`).

use iqv_runtime::control::{ControlError, Index};
use iqv_runtime::nalgebra::{Vector1, Vector2};
use iqv_runtime::smc::bilateral::{BilateralManifold, BilateralTask, Motion, SpringDamper};
use iqv_runtime::smc::law::{Convergence, SlidingLaw};
use iqv_runtime::smc::observer::{Discretization, Observer};
use iqv_runtime::smc::reproduction::{sliding_pole, RecordError, Recording, ReplayTask, Sample};
use iqv_tests::bilateral::{
    demo, replay, run_bilateral, BilateralLog, Form, ReplaySettings, Scenario, Wall,
};
use std::path::PathBuf;

/// Largest |v| over the samples whose time satisfies `keep`.
fn max_abs(t: &[f64], v: &[f64], keep: impl Fn(f64) -> bool) -> f64 {
    t.iter()
        .zip(v)
        .filter(|(t, _)| keep(**t))
        .fold(0.0, |a, (_, v)| a.max(v.abs()))
}

/// Whether `t` lies within `margin` of a contact transition (an onset or a release).
fn near_transition(contact: &[(f64, f64)], t: f64, margin: f64) -> bool {
    contact
        .iter()
        .any(|&(a, b)| (t - a).abs() < margin || (t - b).abs() < margin)
}

fn in_contact(contact: &[(f64, f64)], t: f64) -> bool {
    contact.iter().any(|&(a, b)| a <= t && t <= b)
}

/// The one contact interval of the standard session (onset ≈ 0.63 s, release ≈ 2.31 s).
fn single_contact(log: &BilateralLog) -> (f64, f64) {
    let c = log.contact_intervals();
    assert_eq!(c.len(), 1, "contact made once and released once: {c:?}");
    assert!(
        c[0].0 > 0.5 && c[0].0 < 0.8 && c[0].1 > 2.1 && c[0].1 < 2.5,
        "{c:?}"
    );
    c[0]
}

/// In free motion and in contact the slave follows the master and, in contact, the operator
/// feels the wall: |x_s − x_m| → 0 and f_h + f_e → 0, under 20–50 % mass mismatch, unmodelled
/// viscous and Coulomb friction and 25–33 % error in the nominal contact dampings.
#[test]
fn position_error_and_force_sum_vanish_in_free_motion_and_in_contact() {
    let sc = Scenario::standard();
    let log = run_bilateral(&sc).expect("runs");
    let (on, off) = single_contact(&log);
    let t = &log.t;
    let ex = log.position_error();
    let fs = log.force_sum();
    let f_contact = max_abs(t, &log.f_e, |_| true);
    let contact = [(on, off)];
    // Whole run (the operator moves from t = 0.2 s).
    let ex_all = max_abs(t, &ex, |_| true);
    // Free motion, away from the transitions.
    let free = |t: f64| !in_contact(&contact, t) && !near_transition(&contact, t, 0.05);
    let ex_free = max_abs(t, &ex, free);
    let fh_free = max_abs(t, &log.f_h, free);
    // In contact, 50 ms after the onset until 50 ms before the release (operator moving).
    let held = |t: f64| t > on + 0.05 && t < off - 0.05;
    let ex_contact = max_abs(t, &ex, held);
    let fs_contact = max_abs(t, &fs, held);
    // The hold of the operator, [1.2, 2.0] s: the static balance.
    let hold = |t: f64| (1.2..=2.0).contains(&t);
    let ex_hold = max_abs(t, &ex, hold);
    let fs_hold = max_abs(t, &fs, hold);
    let fs_transient = max_abs(t, &fs, |t| in_contact(&contact, t));
    println!(
        "contact [{on:.3}, {off:.3}] s, peak f_e = {f_contact:.3} N\n\
         |x_s − x_m|: whole run {ex_all:.2e} m, free motion {ex_free:.2e} m, contact {ex_contact:.2e} m, hold {ex_hold:.2e} m\n\
         free motion |f_h| ≤ {fh_free:.2e} N; contact |f_h + f_e| ≤ {fs_contact:.2e} N ({:.2e} of f_e), \
         hold {fs_hold:.2e} N, incl. transients {fs_transient:.2e} N",
        fs_contact / f_contact
    );
    // Static contact: the two springs balance at k_h k_e/(k_h + k_e) · 20 mm = 9.09 N.
    let f_hold = log.f_e[t.iter().position(|t| *t >= 1.5).unwrap()];
    assert!(
        (f_hold - 5000.0 * 500.0 / 5500.0 * 0.02).abs() < 1e-3,
        "{f_hold}"
    );
    assert!(ex_all < 2e-4, "{ex_all}");
    assert!(ex_free < 5e-5, "{ex_free}");
    assert!(ex_contact < 1e-4, "{ex_contact}");
    assert!(ex_hold < 1e-6, "{ex_hold}");
    assert!(fh_free < 0.01 * f_contact, "{fh_free}");
    assert!(fs_contact < 0.01 * f_contact, "{fs_contact}");
    assert!(fs_hold < 1e-4 * f_contact, "{fs_hold}");
}

/// σ_b reaches a band and stays there, except for the jumps of f_e at the contact transitions
/// (the wall force is discontinuous in velocity at the onset), after which it re-enters.
#[test]
fn sigma_b_reaches_and_stays_in_a_band_under_mismatch() {
    let sc = Scenario::standard();
    let log = run_bilateral(&sc).expect("runs");
    let contact = [single_contact(&log)];
    let t = &log.t;
    let s1: Vec<f64> = log.sigma.iter().map(|s| s[0]).collect();
    let s2: Vec<f64> = log.sigma.iter().map(|s| s[1]).collect();
    let keep = |t: f64| t > 0.05 && !near_transition(&contact, t, 0.05);
    let (b1, b2) = (max_abs(t, &s1, keep), max_abs(t, &s2, keep));
    let (p1, p2) = (max_abs(t, &s1, |_| true), max_abs(t, &s2, |_| true));
    // The same 50 ms windows, on the velocity scale of the motion (peak ẋ_op = 0.11 m/s).
    println!(
        "|σ_b1| ≤ {b1:.2e} m/s, |σ_b2| ≤ {b2:.2e} m/s outside 50 ms of the transitions; \
         peaks {p1:.2e}, {p2:.2e}"
    );
    assert!(b1 < 5e-3, "{b1}");
    assert!(b2 < 1e-3, "{b2}");
    // The impact: f_e jumps by about d_e ẋ_s, i.e. σ_b2 by k_f d_e ẋ_s.
    assert!(p1 < 1e-2 && p2 < 0.1, "{p1} {p2}");
    // Converged to rounding during the static hold.
    let hold = |t: f64| (1.5..=2.0).contains(&t);
    let (h1, h2) = (max_abs(t, &s1, hold), max_abs(t, &s2, hold));
    println!("hold [1.5, 2.0] s: |σ_b1| ≤ {h1:.2e}, |σ_b2| ≤ {h2:.2e}");
    assert!(h1 < 1e-9 && h2 < 1e-9, "{h1} {h2}");
}

/// The model form (34) `σ_b = J_b q̇ + C_b q + ξ(x_op, x_e)` on an environment that is always
/// attached (a soft spring-damper at x_e = 0, known exactly; masses and friction still wrong):
/// the same convergence as with measured forces.
#[test]
fn the_model_form_converges_on_an_attached_environment() {
    let mut sc = Scenario::standard();
    let env = SpringDamper::new(20.0, 1000.0).unwrap();
    sc.wall = Wall {
        x_e: 0.0,
        contact: env,
        unilateral: false,
    };
    sc.manifold = BilateralManifold::new(40.0, 0.01, sc.operator, env).unwrap();
    sc.form = Form::Model;
    let log = run_bilateral(&sc).expect("runs");
    let t = &log.t;
    let ex = max_abs(t, &log.position_error(), |_| true);
    let fs = log.force_sum();
    let f_peak = max_abs(t, &log.f_e, |_| true);
    let fs_moving = max_abs(t, &fs, |t| t > 0.05);
    let fs_hold = max_abs(t, &fs, |t| (1.2..=2.0).contains(&t));
    println!(
        "model form: |x_s − x_m| ≤ {ex:.2e} m, peak f_e {f_peak:.3} N, |f_h + f_e| ≤ {fs_moving:.2e} N \
         (hold {fs_hold:.2e} N)"
    );
    // Balance k_h k_e/(k_h + k_e) · 60 mm = 20 N.
    assert!((f_peak - 20.0).abs() < 0.1, "{f_peak}");
    assert!(ex < 2e-4, "{ex}");
    assert!(fs_moving < 0.01 * f_peak, "{fs_moving}");
    assert!(fs_hold < 1e-4 * f_peak, "{fs_hold}");
}

/// Record the session (master driven by the operator, slave pressed on the wall), then replay
/// the slave alone: trajectory and force follow the recording.
#[test]
fn the_replay_without_operator_follows_the_recording() {
    let d = demo().expect("demo runs");
    let r = &d.replay;
    let t = &r.t;
    let dx: Vec<f64> = r.x_rep.iter().zip(&r.x_rec).map(|(a, b)| a - b).collect();
    let df: Vec<f64> = r.f_rep.iter().zip(&r.f_rec).map(|(a, b)| a - b).collect();
    let f_peak = max_abs(t, &r.f_rec, |_| true);
    let (ex, ef) = (max_abs(t, &dx, |_| true), max_abs(t, &df, |_| true));
    let hold = |t: f64| (1.2..=2.0).contains(&t);
    let (ex_hold, ef_hold) = (max_abs(t, &dx, hold), max_abs(t, &df, hold));
    // The recorded contact; at its onset f_e jumps by about d_e ẋ_s, so a replay that touches
    // the wall a sample apart has a force error of that size for a few samples.
    let rec_flags: Vec<bool> = r.f_rec.iter().map(|f| *f > 0.0).collect();
    let rec_contact = iqv_tests::intervals(t, &rec_flags);
    let rep_contact = iqv_tests::intervals(t, &r.contact);
    let smooth = |t: f64| !near_transition(&rec_contact, t, 0.05);
    let ef_smooth = max_abs(t, &df, smooth);
    assert_eq!(rec_contact.len(), 1, "{rec_contact:?}");
    assert_eq!(
        rep_contact.len(),
        1,
        "the replay touches the wall once: {rep_contact:?}"
    );
    let shift = (
        rep_contact[0].0 - rec_contact[0].0,
        rep_contact[0].1 - rec_contact[0].1,
    );
    println!(
        "replay: |x_rep − x_rec| ≤ {ex:.2e} m, |f_rep − f_rec| ≤ {ef:.3} N; outside 50 ms of the \
         contact transitions {ef_smooth:.3e} N ({:.2} % of {f_peak:.2} N); onset/release shift \
         {shift:?} s; hold: {ex_hold:.2e} m, {ef_hold:.2e} N",
        100.0 * ef_smooth / f_peak
    );
    assert!(f_peak > 9.0, "the recording is in contact: {f_peak}");
    assert!(shift.0.abs() <= 1e-3 && shift.1.abs() <= 5e-3, "{shift:?}");
    assert!(ex < 1e-4, "{ex}");
    assert!(ef < 0.7 * f_peak, "{ef}");
    assert!(ef_smooth < 0.03 * f_peak, "{ef_smooth}");
    assert!(ex_hold < 1e-7 && ef_hold < 1e-3, "{ex_hold} {ef_hold}");
}

/// Replay against a wall 2 mm closer (e_xe = −2 mm): in the held contact the sliding dynamics
/// (37) settle at `(c_bx + k h K_e) e_x = k h K_e e_xe` — with `k = 2`, `h = 0.005` the general
/// form gives e_x = −1.25 mm, the print's (k dropped on the left) −1.82 mm.
#[test]
fn a_moved_wall_settles_where_the_general_k_sliding_dynamics_say() {
    let sc = Scenario::standard();
    let log = run_bilateral(&sc).expect("runs");
    let mut set = ReplaySettings::standard(&sc);
    let e_xe = -0.002;
    set.wall.x_e += e_xe;
    let r = replay(&sc, &log, &set).expect("replays");
    let (kh, k_e) = (set.k * set.h, sc.wall.contact.stiffness());
    let general = kh * k_e * e_xe / (set.c_bx + kh * k_e);
    let print = kh * k_e * e_xe / (set.c_bx + set.h * k_e);
    let samples: Vec<f64> =
        r.t.iter()
            .zip(r.x_rep.iter().zip(&r.x_rec))
            .filter(|(t, _)| (1.5..=2.0).contains(*t))
            .map(|(_, (a, b))| a - b)
            .collect();
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    let spread = samples.iter().fold(0.0f64, |m, s| m.max((s - mean).abs()));
    let df =
        r.t.iter()
            .zip(r.f_rep.iter().zip(&r.f_rec))
            .filter(|(t, _)| (1.5..=2.0).contains(*t))
            .fold(0.0f64, |m, (_, (a, b))| {
                m.max((a - b - k_e * (mean - e_xe)).abs())
            });
    println!(
        "moved wall: e_x = {mean:.4e} m (spread {spread:.1e}), general (37) {general:.4e}, print {print:.4e}; \
         f_rep − f_rec − K_e(e_x − e_xe) ≤ {df:.1e} N; pole (c_bx + khK_e)/(1 + khD_e) = {:.1} 1/s",
        sliding_pole(set.c_bx, set.k, set.h, sc.wall.contact.damping(), k_e)
    );
    assert!((mean / general - 1.0).abs() < 0.01, "{mean} vs {general}");
    assert!((mean - print).abs() > 0.3 * print.abs());
    assert!(spread < 1e-6, "{spread}");
    // At rest both walls obey f = K_e(x − x_e), so the force difference is the spring on the
    // position difference; 1 % of the force the wall offset alone would give.
    assert!(df < 1e-2 * k_e * e_xe.abs(), "force consistency {df}");
}

#[test]
fn invalid_gains_and_non_finite_inputs_are_errors() {
    let sd = SpringDamper::new(10.0, 100.0).unwrap();
    assert!(SpringDamper::new(f64::NAN, 1.0).is_err());
    assert!(BilateralManifold::new(-1.0, 0.01, sd, sd).is_err());
    assert!(BilateralManifold::new(1.0, f64::NAN, sd, sd).is_err());
    let law = SlidingLaw::new(Convergence::Linear { rho: 10.0 }).unwrap();
    let obs = Observer::new(Vector2::repeat(100.0), Discretization::ZeroOrderHold).unwrap();
    let m = BilateralManifold::new(10.0, 0.01, sd, sd).unwrap();
    assert!(BilateralTask::new(m, Vector2::new(-0.5, 1.0), law, obs).is_err());
    let mut task = BilateralTask::new(m, Vector2::new(0.5, 1.0), law, obs).unwrap();
    let z = Vector2::zeros();
    let r = task.step_measured(0.0, &Vector2::new(f64::NAN, 0.0), &z, 0.0, 0.0);
    assert!(
        matches!(r, Err(ControlError::NonFiniteValue { quantity: "device position q", index: Index::Joint(0), value }) if value.is_nan()),
        "{r:?}"
    );
    assert_eq!(
        task.step_measured(0.0, &z, &z, f64::INFINITY, 0.0),
        Err(ControlError::NonFiniteValue {
            quantity: "operator force f_h",
            index: Index::Scalar,
            value: f64::INFINITY
        })
    );
    let r = task.step_model(0.0, &z, &z, &Motion::new(0.0, f64::NAN), &Motion::default());
    assert!(
        matches!(
            r,
            Err(ControlError::NonFiniteValue {
                quantity: "operator velocity ẋ_op",
                index: Index::Scalar,
                ..
            })
        ),
        "{r:?}"
    );
    // A negative sample time is an invalid step, not a non-finite value.
    assert_eq!(
        task.step_measured(-1.0, &z, &z, 0.0, 0.0),
        Err(ControlError::InvalidStep { dt: -1.0 })
    );
    // d_h + d_e = 0: J_b singular.
    let rigid = SpringDamper::new(0.0, 100.0).unwrap();
    task.manifold = BilateralManifold::new(10.0, 0.01, rigid, rigid).unwrap();
    let r = task.step_measured(0.0, &z, &z, 0.0, 0.0);
    assert!(
        matches!(
            r,
            Err(ControlError::Singular {
                quantity: "Φ A_n⁻¹ Φᵀ",
                index: Index::Pivot(_),
                ..
            })
        ),
        "{r:?}"
    );
    // Replay.
    let law1 = SlidingLaw::new(Convergence::Linear { rho: 10.0 }).unwrap();
    let obs1 = Observer::new(Vector1::new(100.0), Discretization::ZeroOrderHold).unwrap();
    assert!(ReplayTask::new(1.0, -0.1, 1.0, law1, obs1).is_err());
    assert!(ReplayTask::new(1.0, 0.1, f64::INFINITY, law1, obs1).is_err());
    let samples = [
        Sample::record(0.0, 5.0, 0.0, 0.0, 0.0),
        Sample::record(0.1, 5.0, 0.01, 0.1, 1.0),
    ];
    let rec = Recording::new(&samples, 5.0).unwrap();
    let mut rt = ReplayTask::new(1.0, 0.1, 1.0, law1, obs1).unwrap();
    let r = rt.step(0.0, 0.0, &rec, 0.0, f64::NAN, 0.0);
    assert!(
        matches!(
            r,
            Err(ControlError::NonFiniteValue {
                quantity: "replay velocity ẋ",
                index: Index::Scalar,
                ..
            })
        ),
        "{r:?}"
    );
    let nan = [Sample {
        t: 0.0,
        sigma_x: f64::NAN,
        f_e: 0.0,
    }];
    assert_eq!(Recording::new(&nan, 5.0), Err(RecordError::NonFinite));
    let back = [samples[1], samples[0]];
    assert_eq!(Recording::new(&back, 5.0), Err(RecordError::NotIncreasing));
}

#[test]
fn figures_are_written() {
    let d = demo().expect("demo runs");
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bilateral_figures");
    std::fs::create_dir_all(&dir).unwrap();
    let paths = iqv_tests::plot_bilateral::figures(&dir, &d).expect("figures render");
    let names: Vec<_> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["bilateral.svg", "reproduction.svg"]);
    let figs = [
        iqv_tests::plot_bilateral::bilateral_figure(&d),
        iqv_tests::plot_bilateral::replay_figure(&d),
    ];
    for (path, fig) in paths.iter().zip(&figs) {
        let svg = std::fs::read_to_string(path).expect("written");
        println!("{}: {} bytes", path.display(), svg.len());
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(
            svg.len() > 20_000,
            "{} is only {} bytes",
            path.display(),
            svg.len()
        );
        assert!(
            !svg.contains("no data"),
            "{} has an empty panel",
            path.display()
        );
        for p in &fig.panels {
            assert!(svg.contains(&p.title), "panel {:?} missing", p.title);
            for s in &p.series {
                assert!(svg.contains(&s.name), "legend {:?} missing", s.name);
            }
        }
        let series: usize = fig.panels.iter().map(|p| p.series.len()).sum();
        let lines = svg.matches("<polyline").count() + svg.matches("<path").count();
        assert!(lines >= 2 * series, "{lines} lines for {series} series");
    }
    // The contact interval is shaded: one band per shaded panel, in the shading colour.
    for (path, fig) in paths.iter().zip(&figs) {
        let shaded = fig.panels.iter().filter(|p| !p.shaded.is_empty()).count();
        let svg = std::fs::read_to_string(path).unwrap();
        let bands = svg.matches("fill=\"#FFC878\"").count();
        assert!(shaded >= 3, "{shaded}");
        assert_eq!(bands, shaded, "{}: {bands} bands", path.display());
    }
}
