//! Verdicts on the Šabanović & Uzunović experiments added for issue 16 part 2 (S7–S11): the
//! functional-relationship task (13), scaled bilateral control, the disturbance-observer
//! alternative, the y-direction forces of Figs. 3 and 6, and the moved-wall replay.

use crate::bilateral::{MovedWall, ScaledErrors, Scaling};
use crate::sabanovic::ContactSummary;
use crate::sabanovic_dob::DobSummary;
use crate::verdict::{Claim, Verdict};

/// What the `sabanovic` report measured for S7–S11.
#[derive(Debug)]
pub struct MoreMeasured<'a> {
    /// `max |ξ1|` \[m\] and `max |ξ2|` \[rad\] after 0.5 s, and the cam radius \[m\].
    pub functional: [f64; 2],
    pub cam_radius: f64,
    pub scaling: Scaling,
    pub scaled: &'a ScaledErrors,
    /// The static equilibrium `x_m` of the scaled session's hold phase \[m\].
    pub scaled_equilibrium: f64,
    /// EC, DOB, DOB without ẍ_ref.
    pub dob: [&'a DobSummary; 3],
    /// Laws (i), (ii) on the compliant obstacle, then on the stiff one.
    pub contact: [&'a ContactSummary; 4],
    /// The moved-wall replays and the wall stiffness \[N/m\].
    pub moved: &'a [MovedWall],
    pub k_e: f64,
}

/// Finds the moved-wall run with `shift` and `kh`.
pub fn find(moved: &[MovedWall], shift: f64, kh: f64) -> Option<&MovedWall> {
    moved
        .iter()
        .find(|r| (r.shift - shift).abs() < 1e-12 && (r.kh - kh).abs() < 1e-12)
}

/// The verdicts S7–S11.
pub fn sabanovic_more(m: &MoreMeasured) -> Vec<Claim> {
    let mut v = Vec::new();
    let [x1, x2] = m.functional;
    let ok = x1 <= 0.01 * m.cam_radius && x2 <= 1e-3;
    v.push(Claim::new(
        "S7",
        "functional relationship (13): two systems held on ξ(q1, q2) = 0 by the same controller with Ω = M_ξ⁻¹",
        format!(
            "cam ξ = [q2 − r sin q1; q1 − θ_ref]: max |ξ1| {x1:.2e} m (r = {} m), max |ξ2| {x2:.2e} rad after 0.5 s",
            m.cam_radius
        ),
        Verdict::grade(ok, x1 <= 0.05 * m.cam_radius),
        "holds if |ξ1| ≤ 1 % of r and |ξ2| ≤ 1 mrad after 0.5 s",
        "",
        "tests/tests/smc_more.rs::functional_relation_is_held_by_the_observer_based_law",
    ));
    let s = m.scaled;
    let ratio = s.slave_peak / s.master_peak;
    let ok = s.position <= 2e-4 && s.force <= 0.05 * s.peak_force;
    v.push(Claim::new(
        "S8",
        "bilateral control with position and force scaling is solved the same way (§4)",
        format!(
            "α = {}, β = {}: max |x_s − αx_m| {:.2e} m; max |f_h + βf_e| in contact {:.3} N of max βf_e {:.3} N; x_s/x_m peaks {ratio:.4}; x_m hold {:.4} m (static balance {:.4} m)",
            m.scaling.alpha, m.scaling.beta, s.position, s.force, s.peak_force, s.master_peak, m.scaled_equilibrium
        ),
        Verdict::grade(ok, s.position <= 1e-3 || s.force <= 0.05 * s.peak_force),
        "holds if |x_s − αx_m| ≤ 0.2 mm and |f_h + βf_e| ≤ 5 % of the peak βf_e",
        "",
        "tests/tests/smc_more.rs::scaled_bilateral_control_holds_both_relations",
    ));
    let [ec, dob, blind] = m.dob;
    let rejects = |d: &DobSummary| d.loaded_rms <= 1.1 * d.tracking_rms;
    v.push(Claim::new(
        "S9",
        "the generalized disturbance can be estimated by a simple disturbance observer instead (remark under (13), ref. [22])",
        format!(
            "tip circle (1 s period) with a 5 N step: tracking RMS EC {:.2e}, DOB {:.2e}, DOB without ẍ_ref {:.2e} m; step peak EC {:.2e}, DOB {:.2e} m; loaded RMS EC {:.2e}, DOB {:.2e} m; force variation EC {:.1}, DOB {:.1} N/s",
            ec.tracking_rms, dob.tracking_rms, blind.tracking_rms, ec.step_peak, dob.step_peak, ec.loaded_rms, dob.loaded_rms, ec.force_variation, dob.force_variation
        ),
        Verdict::grade(
            rejects(ec) && rejects(dob) && dob.tracking_rms <= ec.tracking_rms,
            rejects(dob),
        ),
        "holds if both reject the step (loaded RMS ≤ 1.1× unloaded) and the DOB tracks no worse than the EC observer; the DOB needs ẍ_ref, without it it is the worst of the three",
        "",
        "tests/tests/smc_more.rs::dob_and_equivalent_control_observer_side_by_side",
    ));
    let [o, c, so, sc] = m.contact;
    let contrast = |i: &ContactSummary, ii: &ContactSummary| ii.y_force_max >= 2.0 * i.y_force_max;
    v.push(Claim::new(
        "S10",
        "Figs. 3 and 6: y-direction position and interaction force, (i) vs (ii)",
        format!(
            "λ_y in the middle of the contact phases (0.1 s trimmed at each end), max (RMS): compliant (i) {:.2} ({:.2}) N, (ii) {:.2} ({:.2}) N; stiff (i) {:.2} ({:.2}) N, (ii) {:.2} ({:.2}) N",
            o.y_force_max, o.y_force_rms, c.y_force_max, c.y_force_rms, so.y_force_max, so.y_force_rms, sc.y_force_max, sc.y_force_rms
        ),
        Verdict::grade(contrast(o, c) && contrast(so, sc), contrast(o, c) || contrast(so, sc)),
        "the text states no y-force claim; graded on the figures' contrast: holds if (ii)'s λ_y peak is ≥ 2× (i)'s on both obstacles",
        "",
        "tests/tests/smc_more.rs::y_direction_forces_follow_the_contact_normal_and_are_drawn",
    ));
    let frac = |kh: f64| {
        find(m.moved, 0.001, kh).map_or(f64::NAN, |r| r.force_error.abs() / (m.k_e * 0.001))
    };
    let (demo, strong, pos) = (frac(0.01), frac(0.1), frac(0.0));
    let lost = find(m.moved, 0.005, 0.01).map_or(f64::NAN, |r| r.force_error / r.recorded);
    v.push(Claim::new(
        "S11",
        "replay reproduces the force accurately even with the environment moved, x_e^rep ≠ x_e^rec (§4 E, (37))",
        format!(
            "wall moved 1 mm: hold-phase force error {:.1} % of K_eΔ at kh = 0.01 (the demo), {:.1} % at kh = 0.1, {:.1} % position-only (kh = 0); (37) predicts c/(c + khK_e); wall moved 5 mm at kh = 0.01: contact lost, error {:.0} % of f_rec",
            100.0 * demo, 100.0 * strong, 100.0 * pos, 100.0 * lost
        ),
        Verdict::grade(demo <= 0.1, strong <= 0.1 && demo < pos),
        "holds if the force error is ≤ 10 % of K_eΔ at the demo's gains",
        "the error is not removed but divided by 1 + khK_e/c_bx, as (37) itself says: accurate only for khK_e ≫ c_bx (5.7 % at kh = 0.1), and a shift larger than the replay's penetration loses contact",
        "tests/tests/smc_more.rs::moved_wall_replay_reduces_the_force_error_as_37_predicts",
    ));
    v
}
