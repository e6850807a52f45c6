//! Verdicts F10–F16 on Fung & Chang's robustness, force-gain and λ claims, from the issue-16
//! experiments ([`crate::fung_report::Extra`]). Thresholds: the chapter's statements read as
//! "θ reaches 5.76 rad in about 0.8 s" (the 2 % band within 0.2 s of the nominal run's) and
//! "λ_C → λ_d" (within 1 % of 15 N on the last 0.5 s), as in F1 and F3.

use crate::fung_cases::CaseRun;
use crate::fung_experiments::SliderLoad;
use crate::fung_report::{periodic_stroke, Extra, PERIODIC_FROM, STEADY};
use crate::verdict::{Claim, Verdict};

/// 1 % of λ_d = 15 N.
pub const FORCE_TOL: f64 = 0.15;

/// Whether a set-point run meets the chapter's motion and force statements, against the
/// band time `nominal` of the same mechanism with the force told exactly.
pub fn meets<const N: usize, const K: usize>(r: &CaseRun<N, K>, nominal: f64) -> (bool, bool) {
    let motion = r.band_time(0.02).is_some_and(|t| t <= nominal + 0.2);
    (motion, r.force_error_after(STEADY) <= FORCE_TOL)
}

fn short<const N: usize, const K: usize>(r: &CaseRun<N, K>) -> String {
    let tb = r
        .band_time(0.02)
        .map_or("never".to_string(), |t| format!("{t:.2} s"));
    format!(
        "2 % band {tb}, |e| {:.1e} rad, |Δλ| {:.2} N",
        r.error_after(STEADY),
        r.force_error_after(STEADY)
    )
}

/// The told-exactly run of a told list (its band time is the nominal one).
fn nominal<const N: usize, const K: usize>(runs: &[(f64, CaseRun<N, K>)]) -> f64 {
    runs.iter()
        .find(|(t, _)| *t == 1.0)
        .and_then(|(_, r)| r.band_time(0.02))
        .unwrap_or(f64::NAN)
}

fn of(runs: &[(f64, CaseRun<3, 2>)], told: f64) -> Option<&CaseRun<3, 2>> {
    runs.iter().find(|(t, _)| *t == told).map(|(_, r)| r)
}

/// F10–F16.
pub fn claims(e: &Extra) -> Vec<Claim> {
    let mut v = Vec::new();
    // F10: slider-crank, F_B and F_E.
    let sc = |load: SliderLoad, told: f64| {
        e.slider
            .iter()
            .find(|(l, t, _)| *l == load && *t == told)
            .map(|(_, _, r)| r)
    };
    let loads = [SliderLoad::Friction, SliderLoad::External, SliderLoad::Both];
    let nom = sc(SliderLoad::Both, 1.0)
        .and_then(|r| r.band_time(0.02))
        .unwrap_or(f64::NAN);
    let ok = |told: f64, load| {
        sc(load, told).is_some_and(|r| {
            let (m, f) = meets(r, nom);
            m && f
        })
    };
    let measured = loads
        .iter()
        .map(|&l| {
            format!(
                "{}: unaware {}; 50 % {}",
                l.label(),
                sc(l, 0.0).map_or("-".into(), short),
                sc(l, 0.5).map_or("-".into(), short)
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    v.push(Claim::new(
        "F10",
        "slider-crank: the law is robust to slider friction F_B and an external force F_E (§2–3, §4.1)",
        format!("told exactly: 2 % band {nom:.2} s, |Δλ| < 1e-3 N; {measured}"),
        Verdict::grade(
            loads.iter().all(|&l| ok(0.0, l)),
            loads.iter().any(|&l| ok(0.5, l)),
        ),
        "holds if, with the controller unaware of each force, θ enters the 2 % band within 0.2 s of the told-exactly run and |λ − λ_d| ≤ 1 % of 15 N on the last 0.5 s; partly if a 50 % estimate does it for one force",
        "the switching term is α·Y1, the model's own torque, which at rest is only the gravity torque: it does not dominate an unknown steady load, and the force loop sees λ through the model, not the load (F13). Told exactly, the forces are cancelled, which is what F9 measured",
        "tests/tests/fung_disturbance.rs::slider_crank_forces_degrade_tracking_and_force_when_unknown",
    ));
    let qn = nominal(&e.quick_return);
    let q0 = of(&e.quick_return, 0.0);
    let q5 = of(&e.quick_return, 0.5);
    let g = |r: Option<&CaseRun<3, 2>>| {
        r.is_some_and(|r| {
            let (m, f) = meets(r, qn);
            m && f
        })
    };
    v.push(Claim::new(
        "F11",
        "quick-return: robust to the cutting force P (§4.2)",
        format!(
            "told exactly: 2 % band {qn:.2} s; unaware {}; 50 % {}",
            q0.map_or("-".into(), short),
            q5.map_or("-".into(), short)
        ),
        Verdict::grade(g(q0), g(q5)),
        "as F10, with P = 20 N [R] against the stroke",
        "the mechanism is horizontal (N_G = 0), so Y1 → 0 at the set-point and the switching term vanishes: only −L s1 (gain 1) holds the unknown load, hence a steady error of about LᵀQ_A/(Λ LᵀL)",
        "tests/tests/fung_disturbance.rs::quick_return_cutting_force_unknown_leaves_a_large_error",
    ));
    let tn = nominal(&e.toggle);
    let t0 = of(&e.toggle, 0.0);
    let (tm, tf) = t0.map_or((false, false), |r| meets(r, tn));
    v.push(Claim::new(
        "F12",
        "toggle: robust to friction and the force F_C on slider C (§4.3)",
        format!(
            "told exactly: 2 % band {tn:.2} s; unaware {}; 50 % {}",
            t0.map_or("-".into(), short),
            of(&e.toggle, 0.5).map_or("-".into(), short)
        ),
        Verdict::grade(tm && tf, tm || tf),
        "as F10, with F_C = 2 N [R] and slider-B Coulomb friction μ = 0.1",
        "the motion holds (the loads are small against the switching term), the multipliers do not: their error is the loads' own multiplier, which the model-based force loop does not see",
        "tests/tests/fung_disturbance.rs::toggle_motion_survives_unknown_forces_but_the_multipliers_do_not",
    ));
    let err = |runs: &[(f64, CaseRun<2, 1>)], i: usize| {
        runs.get(i)
            .filter(|(_, r)| r.diverged_at.is_none())
            .map_or(f64::INFINITY, |(_, r)| r.force_error_after(STEADY))
    };
    let last = e.k_model.len().saturating_sub(1);
    let (m0, m_hi) = (err(&e.k_model, 0), err(&e.k_model, last));
    let s0 = err(&e.k_sensor, 0);
    let sensor_scales = e
        .k_sensor
        .iter()
        .enumerate()
        .all(|(i, (k, _))| ((1.0 + k) * err(&e.k_sensor, i) - s0).abs() <= 0.1 * s0);
    let diverge_from = e
        .k_sampled
        .iter()
        .find(|(_, r)| r.diverged_at.is_some())
        .map_or("never".into(), |(k, _)| format!("K = {k}"));
    let k_hi = e.k_model.get(last).map_or(f64::NAN, |(k, _)| *k);
    v.push(Claim::new(
        "F13",
        "the force error can be made arbitrarily small by the gain K (§3)",
        format!(
            "F_E unknown, steady |Δλ|: λ from the model {m0:.3} N (K = 0) → {m_hi:.3} N (K = {k_hi}); ideal force sensor {s0:.3} N → {:.4} N, (1+K)·error constant within 10 %: {sensor_scales}; sampled sensor diverges from {diverge_from}; told exactly, the reaching-phase peak falls as 1/(1+K) ({:.2} → {:.3} N)",
            err(&e.k_sensor, last),
            e.k_exact.first().map_or(f64::NAN, |(_, r)| r.force_error_after(0.0)),
            e.k_exact.get(last).map_or(f64::NAN, |(_, r)| r.force_error_after(0.0)),
        ),
        Verdict::grade(m_hi <= 0.1 * m0, sensor_scales),
        "holds if the law as built (λ from its model) cuts an unknown force's steady error tenfold at the largest K; partly if a measured λ does (error × (1 + K) constant)",
        "λ = λ_d + λ0/(1+K) (mechanisms.md §1) holds for the λ the loop sees: the model's, which omits the unknown force, so K does not reduce its error; with the plant's λ measured at the same instant the claim holds, but a one-sample-delayed measurement makes the loop e_k = d − K e_(k−1), unstable for K ≥ 1",
        "tests/tests/fung_disturbance.rs::force_gain_shrinks_the_error_only_with_a_measured_multiplier",
    ));
    let [pe, pu] = &e.periodic;
    let (stroke, ratio) = periodic_stroke(pe);
    let p_track = pe.error_after(PERIODIC_FROM) <= 0.02;
    let p_force = pe.force_error_after(PERIODIC_FROM) <= FORCE_TOL;
    v.push(Claim::new(
        "F14",
        "quick-return: periodic motion with the quick return (§4.2; a cycle of the mechanism)",
        format!(
            "θ_d = π + 2π t, 3 turns, P on the working stroke told exactly: |e| ≤ {:.1e} rad, max |Δλ| {:.1} N (RMS {:.2} N); unaware: |e| ≤ {:.2} rad; stroke {stroke:.3} m, time ratio {ratio:.2}",
            pe.error_after(PERIODIC_FROM),
            pe.force_error_after(PERIODIC_FROM),
            pe.force_rms_after(PERIODIC_FROM),
            pu.error_after(PERIODIC_FROM)
        ),
        Verdict::grade(p_track && p_force, p_track),
        "holds if, after the first turn, |e| ≤ 0.02 rad and |λ − λ_d| ≤ 1 % of 15 N (stroke and time ratio are fixed by the [R] geometry, not results)",
        "the crank tracks, but where s1 crosses 0 the switch ϕ = ±α flips the whole Y1, including its part along Φ_Qᵀ; with a moving crank Y1 is large, so λ leaves the band in spikes of tens to a hundred N",
        "tests/tests/fung_disturbance.rs::periodic_quick_return_tracks_but_the_multipliers_chatter",
    ));
    let l = &e.lambda_start;
    let starts_at_zero = [l.exact.0, l.chapter.0, l.chapter_on_exact.0]
        .iter()
        .any(|x| x.abs() <= 1.0);
    v.push(Claim::new(
        "F15",
        "slider-crank: λ(0) = 0 (Fig. 6a)",
        format!(
            "plant λ(0): exact model {:.2}, chapter's representation {:.2}, chapter's controller on the exact plant {:.2}; at rest with U = 0: {:.2} (exact), {:.2} (chapter); a force sensor initialised at 0 reads 0 at t = 0 by construction",
            l.exact.0, l.chapter.0, l.chapter_on_exact.0, l.passive.0, l.passive.1
        ),
        if starts_at_zero { Verdict::Holds } else { Verdict::NotReproducible },
        "holds if any representation's plant λ(0) is within 1 N of 0",
        "no multiplier of either representation is 0 at t = 0 (the law acts at once: λ(0) = λ_d + λ0/(1+K)); the chapter's 0 matches only a plotted signal whose initial value is 0 (a memory or filter state), which the chapter does not describe (inferred)",
        "tests/tests/fung_disturbance.rs::no_representation_starts_at_lambda_zero_and_the_chapter_lambda_is_offset_by_the_rod_weight",
    ));
    let want = -15.0 - l.mu;
    let off = (l.chapter_on_exact.1 - want).abs();
    v.push(Claim::new(
        "F16",
        "the chapter's λ_d = 15 refers to its own (constraint-equivalent) M; the physical multiplier differs by μ = m2 (g + ÿ_G) (mechanisms.md §5 finding 4)",
        format!(
            "chapter's representation in controller and plant: λ → {:.3}; the same controller on the exact plant: λ → {:.3} (λ_d − m2 g = {want:.3})",
            l.chapter.1, l.chapter_on_exact.1
        ),
        Verdict::grade(
            off <= 0.01 * l.mu && (l.chapter.1 + 15.0).abs() <= FORCE_TOL,
            off <= 0.1 * l.mu,
        ),
        "holds if the physical λ ends within 1 % of m2 g of λ_d − m2 g and the chapter-model λ within 1 % of λ_d",
        "",
        "tests/tests/fung_disturbance.rs::no_representation_starts_at_lambda_zero_and_the_chapter_lambda_is_offset_by_the_rod_weight",
    ));
    v
}
