//! Verdicts on the mechanism papers' claims: Fung & Chang's §4 checklist (F1–F9; F10–F16 in
//! [`crate::claims_fung`],
//! mechanisms.md §7) and Šabanović & Uzunović's planar-contact and bilateral results (S1–S6,
//! mechanisms.md §8; S7–S11 in [`crate::claims_smc`]), from the `fung` and `sabanovic` runs.

use crate::bilateral::Demo;
use crate::fung::{FungRun, MechRun, THETA_D};
use crate::sabanovic::ContactSummary;
use crate::verdict::{time, Claim, Verdict};

/// What the `fung` report measured, gathered for its verdicts.
#[derive(Debug)]
pub struct FungMeasured<'a> {
    pub slider: &'a FungRun,
    pub quick_return: &'a MechRun<3, 2>,
    /// x_C of the quick-return run.
    pub qr_xc: &'a [f64],
    /// Toggle without and with joint friction, and their x_B.
    pub toggle: &'a [MechRun<3, 2>; 2],
    pub toggle_xb: &'a [Vec<f64>; 2],
    /// The issue-16 experiments (F10–F16).
    pub extra: &'a crate::fung_report::Extra,
}

fn first_last(v: &[f64]) -> (f64, f64) {
    (
        v.first().copied().unwrap_or(f64::NAN),
        v.last().copied().unwrap_or(f64::NAN),
    )
}

/// The verdicts of the chapter's §4 claims.
pub fn fung(m: &FungMeasured) -> Vec<Claim> {
    let s = m.slider;
    let horizon = s.t.last().copied().unwrap_or(0.0);
    let mut v = Vec::new();
    let tb = s.band_time(THETA_D, 0.02);
    v.push(Claim::new(
        "F1",
        "slider-crank: θ 4.712 → 5.76 rad in about 0.8 s (Fig. 5a)",
        format!("2 % band from {}", time(tb, horizon)),
        Verdict::grade(tb.is_some_and(|t| (t - 0.8).abs() <= 0.2), tb.is_some()),
        "holds if θ enters the 2 % band in 0.8 ± 0.2 s",
        "",
        "tests/tests/fung_slider_crank.rs::crank_reaches_the_set_point_in_about_0_8_s",
    ));
    let (x0, x1) = first_last(&s.x_b);
    let ok = |x: f64, want: f64| (x - want).abs() <= 2e-3;
    v.push(Claim::new(
        "F2",
        "slider-crank: x_B 0.343 → 0.443 m (Fig. 5b)",
        format!("x_B {x0:.4} → {x1:.4} m"),
        Verdict::grade(
            ok(x0, 0.343) && ok(x1, 0.443),
            ok(x0, 0.343) || ok(x1, 0.443),
        ),
        "holds if both ends are within 2 mm",
        "",
        "tests/tests/fung_slider_crank.rs::slider_moves_from_0_343_to_0_443_m",
    ));
    // The plant's multiplier (the simulated mechanism's KKT solve), not the controller's.
    let lam = s.tail_mean(&s.lambda_plant, 0.5);
    let lam0 = s.lambda_plant.first().copied().unwrap_or(f64::NAN);
    let conv = (lam + 15.0).abs() <= 0.15;
    v.push(Claim::new(
        "F3",
        "slider-crank: λ_C → λ_d = 15, from λ(0) = 0 (Fig. 6a)",
        format!("plant λ (last 0.5 s) {lam:.3}, λ(0) {lam0:.2} (standard sign: λ_d = −15)"),
        Verdict::grade(conv && lam0.abs() <= 1.0, conv),
        "holds if λ is within 1 % of λ_d and starts within 1 of 0",
        "the plant's λ(0) starts near its reference, as the controller's does; no representation starts at 0 (F15)",
        "tests/tests/fung_slider_crank.rs::multiplier_and_constraint_forces_reach_the_references",
    ));
    let f1 = s.tail_mean(&s.f.iter().map(|f| f[0]).collect::<Vec<_>>(), 0.5);
    let f2 = s.tail_mean(&s.f.iter().map(|f| f[1]).collect::<Vec<_>>(), 0.5);
    let near = |x: f64, want: f64| (x - want).abs() <= 0.02 * want.abs();
    v.push(Claim::new(
        "F4",
        "slider-crank: f1 → 4.51 N, f2 → −1.30 N (Figs. 6b, 6c)",
        format!("f1 {f1:.3} N, f2 {f2:.3} N"),
        Verdict::grade(
            near(f1, 4.51) && near(f2, -1.30),
            near(f1, 4.51) || near(f2, -1.30),
        ),
        "holds if both are within 2 %",
        "",
        "tests/tests/fung_slider_crank.rs::multiplier_and_constraint_forces_reach_the_references",
    ));
    let qr = m.quick_return;
    let th = qr.coordinate(2);
    let tq = qr.band_time(&th, 4.712, 0.02);
    let qh = qr.t.last().copied().unwrap_or(0.0);
    v.push(Claim::new(
        "F5",
        "quick-return: θ π → 4.712 rad in about 0.9 s (Fig. 7a)",
        format!("2 % band from {}", time(tq, qh)),
        Verdict::grade(tq.is_some_and(|t| (t - 0.9).abs() <= 0.2), tq.is_some()),
        "holds if θ enters the 2 % band in 0.9 ± 0.2 s",
        "",
        "tests/tests/mechanisms_more.rs::quick_return_crank_turns_from_pi_to_4_712_in_about_a_second",
    ));
    let (c0, c1) = first_last(m.qr_xc);
    let stroke = c1 - c0;
    v.push(Claim::new(
        "F6",
        "quick-return: x_C(0) = 2.167 m, stroke 0.85 m (Fig. 7b)",
        format!("x_C {c0:.3} → {c1:.3} m (stroke {stroke:.3} m)"),
        // x_C(0) = S is fixed by construction (mechanisms.md §3): only the stroke is measured.
        Verdict::grade((stroke.abs() - 0.85).abs() <= 0.05, false),
        "holds if the stroke is within 5 cm (x_C(0) = S by construction, not a result)",
        "the set-point motion π → 3π/2 moves the slider less than 0.85 m; the notes do not say how the chapter's stroke was measured (reason not found)",
        "none (report only; `fung` report quick-return line)",
    ));
    let lq = qr
        .lambda_plant
        .last()
        .map_or([f64::NAN; 2], |l| [l[0], l[1]]);
    v.push(Claim::new(
        "F7",
        "quick-return: λ_C → 15 (Fig. 8a)",
        format!("plant λ(end) ({:.3}, {:.3})", lq[0], lq[1]),
        Verdict::grade(
            lq.iter().all(|l| (l + 15.0).abs() <= 0.15),
            lq.iter().any(|l| (l + 15.0).abs() <= 0.15),
        ),
        "holds if every multiplier ends within 1 % of −15 (standard sign)",
        "",
        "tests/tests/mechanisms_more.rs::quick_return_crank_turns_from_pi_to_4_712_in_about_a_second",
    ));
    let tg = m.toggle;
    let th1 = tg[0].q.last().map_or(f64::NAN, |q| q[2]);
    let (b0, b1) = first_last(&m.toggle_xb[0]);
    let th_ok = (th1 - THETA_D).abs() <= 0.02 * (THETA_D - 4.712);
    v.push(Claim::new(
        "F8",
        "toggle: θ1 → 5.76 rad; x_B 0.104 → 0.114 m (Figs. 9, 10a)",
        format!("θ1(end) {th1:.4} rad; x_B {b0:.4} → {b1:.4} m"),
        // x_B's ends follow from θ1 by the fitted r1, r3, f (mechanisms.md §4): reported, not graded.
        Verdict::grade(th_ok, false),
        "holds if θ1 ends in the 2 % band (x_B's ends are fixed by the fitted geometry, not a result)",
        "",
        "tests/tests/mechanisms_more.rs::toggle_crank_reaches_5_76_rad_with_and_without_friction",
    ));
    let du = tg[0]
        .u
        .iter()
        .zip(&tg[1].u)
        .fold(0.0f64, |a, (x, y)| a.max((x[2] - y[2]).abs()));
    let peak = tg[0].u.iter().fold(0.0f64, |a, x| a.max(x[2].abs()));
    v.push(Claim::new(
        "F9",
        "toggle: τ almost identical with and without friction (Fig. 10c)",
        format!(
            "max|Δτ| {du:.4} of {peak:.4} N·m ({:.1} %)",
            100.0 * du / peak
        ),
        Verdict::grade(du <= 0.1 * peak, du <= 0.25 * peak),
        "holds if the difference is ≤ 10 % of the peak torque (the friction is told to the controller exactly, so this shows its cancellation, not robustness: unaware, see F12)",
        "",
        "tests/tests/mechanisms_more.rs::toggle_crank_reaches_5_76_rad_with_and_without_friction",
    ));
    v.extend(crate::claims_fung::claims(m.extra));
    v
}

/// What the `sabanovic` report measured, gathered for its verdicts.
#[derive(Debug)]
pub struct SabanovicMeasured<'a> {
    /// Laws (i) and (ii) on the notes' compliant obstacle.
    pub compliant: [&'a ContactSummary; 2],
    /// Laws (i) and (ii) on the stiff obstacle with the 1000 N relay.
    pub stiff: [&'a ContactSummary; 2],
    /// The reference radius \[m\] and the x-force reference \[N\].
    pub ref_radius: f64,
    pub force_ref: f64,
    pub demo: &'a Demo,
}

/// The verdicts of the planar-contact (Figs. 1–6) and bilateral results.
pub fn sabanovic(m: &SabanovicMeasured) -> Vec<Claim> {
    let [obs, cls] = m.compliant;
    let [sobs, scls] = m.stiff;
    let mut v = Vec::new();
    let free_ok = obs.free_error <= 0.05 * m.ref_radius;
    v.push(Claim::new(
        "S1",
        "law (i): the reference is tracked in free motion (Fig. 1)",
        format!(
            "max ‖x − x_ref‖ in free motion {:.2e} m (reference radius {} m)",
            obs.free_error, m.ref_radius
        ),
        Verdict::grade(free_ok, obs.free_error <= 0.2 * m.ref_radius),
        "holds if the error is ≤ 5 % of the reference radius",
        "",
        "tests/tests/smc_contact.rs::observer_based_law_tracks_y_and_regulates_the_x_force",
    ));
    let y_ok = obs.contact_y_error <= 1e-3;
    let f_ok = obs.force_rms <= 0.1 * m.force_ref;
    v.push(Claim::new(
        "S2",
        "law (i): in contact y is tracked and the x-force reference is tracked (Figs. 2–3)",
        format!(
            "|y − y_ref| ≤ {:.2e} m; x-force error RMS {:.3} N of λ_ref {} N",
            obs.contact_y_error, obs.force_rms, m.force_ref
        ),
        Verdict::grade(y_ok && f_ok, y_ok || f_ok),
        "holds if |y − y_ref| ≤ 1 mm and the force error RMS ≤ 10 % of λ_ref",
        "",
        "tests/tests/smc_contact.rs::observer_based_law_tracks_y_and_regulates_the_x_force",
    ));
    let uncontrolled = cls.force_rms >= 0.3 * m.force_ref && cls.force_rms >= 5.0 * obs.force_rms;
    v.push(Claim::new(
        "S3",
        "law (ii): the x-force is not controlled (Figs. 4–6)",
        format!(
            "x-force error RMS (ii) {:.3} N vs (i) {:.3} N",
            cls.force_rms, obs.force_rms
        ),
        Verdict::grade(uncontrolled, cls.force_rms > obs.force_rms),
        "holds if (ii)'s force error RMS is ≥ 30 % of λ_ref and ≥ 5× (i)'s",
        "",
        "tests/tests/smc_contact.rs::classical_law_does_not_control_the_x_force",
    ));
    let woodpecker =
        |o: &ContactSummary, c: &ContactSummary| c.transitions >= 2 * o.transitions.max(1) + 4;
    v.push(Claim::new(
        "S4",
        "law (ii): contact is made and lost repeatedly, the woodpecker effect (Figs. 4–6)",
        format!(
            "contact transitions (i)/(ii): compliant obstacle {} / {}, stiff obstacle {} / {}",
            obs.transitions, cls.transitions, sobs.transitions, scls.transitions
        ),
        Verdict::grade(woodpecker(obs, cls), woodpecker(sobs, scls)),
        "holds if (ii) makes at least twice (i)'s transitions plus 4 on the notes' obstacle",
        "only with a stiff obstacle (K_e = 1e5 N/m) and a 1000 N relay, not with the notes' compliant one (K_e = 2000 N/m): the obstacle and gains of ref. [23] are not in the seed (reconstruction choice)",
        "tests/tests/smc_contact.rs::classical_law_makes_and_breaks_contact_on_a_stiff_obstacle",
    ));
    let b = &m.demo.bilateral;
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let ex = max_abs(&b.position_error());
    let switches: Vec<f64> = b
        .contact_intervals()
        .iter()
        .flat_map(|&(a, e)| [a, e])
        .collect();
    let sums = b.force_sum();
    let settled: Vec<f64> = (0..sums.len())
        .filter(|&i| b.contact[i] && switches.iter().all(|w| (b.t[i] - w).abs() > 0.05))
        .map(|i| sums[i])
        .collect();
    let (fs, fe) = (max_abs(&settled), max_abs(&b.f_e));
    v.push(Claim::new(
        "S5",
        "bilateral control: x_s follows x_m and f_h + f_e → 0 (transparency, §4)",
        format!("max |x_s − x_m| {ex:.2e} m; max |f_h + f_e| in contact {fs:.3} N of max f_e {fe:.3} N (50 ms after each switch excluded)"),
        Verdict::grade(ex <= 1e-3 && fs <= 0.05 * fe, ex <= 1e-3 || fs <= 0.05 * fe),
        "holds if the position error ≤ 1 mm and the force sum ≤ 5 % of the peak f_e",
        "",
        "tests/tests/smc_bilateral.rs::position_error_and_force_sum_vanish_in_free_motion_and_in_contact",
    ));
    let rp = &m.demo.replay;
    let dx: Vec<f64> = rp.x_rep.iter().zip(&rp.x_rec).map(|(a, b)| a - b).collect();
    let d = max_abs(&dx);
    v.push(Claim::new(
        "S6",
        "motion reproduction: the replay follows the recorded motion (§4)",
        format!("max |x_rep − x_rec| {d:.2e} m"),
        Verdict::grade(d <= 1e-3, d <= 1e-2),
        "holds if the replay stays within 1 mm of the recording",
        "",
        "tests/tests/smc_bilateral.rs::the_replay_without_operator_follows_the_recording",
    ));
    v
}
