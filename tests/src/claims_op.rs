//! Verdicts on Herman's operational-space claims (C13–C21, IQV note §7) from the `herman_op`
//! runs. The Fig. 6 claims are judged on the R2 (N-weighted) reading of (55) \[R\]; R1, the
//! printed weighting, gets its own row.

use crate::herman_op::{max_torque, OpRun, HORIZON};
use crate::verdict::{ratio_range, time, Claim, Verdict};
use iqv_models::yasukawa_heavy::YasukawaHeavyParams as P;

const TABLE2: &str = "the heavy Yasukawa arm is a reconstruction of the lost Table 2 [R]";

/// First time after which `a`'s orientation error stays below `b`'s.
fn crossing(a: &OpRun, b: &OpRun) -> Option<f64> {
    let (ta, ea, eb) = (a.log.t(), a.column("eo_norm"), b.column("eo_norm"));
    let n = ta.len().min(ea.len()).min(eb.len());
    match (0..n).rposition(|i| ea[i] >= eb[i]) {
        None => ta.first().copied(),
        Some(i) => ta.get(i + 1).copied(),
    }
}

fn range(r: &OpRun, name: &str) -> (f64, f64) {
    r.column(name)
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
}

/// The verdicts of the Fig. 6–8 claims and of the overall scale.
pub fn claims(gvc: &[OpRun; 3], ngvc: &[OpRun; 2]) -> Vec<Claim> {
    let (r1, r2, cl) = (&gvc[0], &gvc[1], &gvc[2]);
    let (ng, cl7) = (&ngvc[0], &ngvc[1]);
    let t = |x| time(x, HORIZON);
    let mut v = Vec::new();

    let (t2, tc) = (r2.convergence(1e-2), cl.convergence(1e-2));
    let near2 = t2.is_some_and(|x| (x - 2.0).abs() <= 0.5);
    v.push(Claim::new(
        "C13",
        "GVC position and orientation errors → 0 after ≈ 2 s; CL needs > 3 s (Fig. 6(a–d))",
        format!("t(‖e‖<1e-2) GVC R2 {} vs CL {}", t(t2), t(tc)),
        Verdict::grade(near2 && tc.is_none(), t2.is_some() && tc.is_none()),
        "holds if GVC (R2) converges in 2 ± 0.5 s and CL not by 3 s",
        "",
        "tests/tests/herman_op.rs::c13_gvc_converges_in_about_two_seconds_and_classical_does_not",
    ));
    let t1 = r1.convergence(1e-2);
    let (lo, hi) = ratio_range(
        r1.log.t(),
        r1.column("ep_norm"),
        cl.column("ep_norm"),
        1.0,
        f64::INFINITY,
    );
    let same = lo >= 0.8 && hi <= 1.25;
    v.push(Claim::new(
        "C13 (R1)",
        "the same with GVC's weighting as printed (R1)",
        format!(
            "t(‖e‖<1e-2) R1 {}; ‖e_p‖ R1 / CL ×{lo:.3}…×{hi:.3} at every sample of [1, 3] s",
            t(t1)
        ),
        Verdict::grade(t1.is_some_and(|x| (x - 2.0).abs() <= 0.5), t1.is_some() && !same),
        "holds if R1 converges in 2 ± 0.5 s",
        "as printed, (55) with R1 behaves like CL; only the N-weighted R2 reading reproduces Fig. 6 (reconstruction choice)",
        "none (report only; `herman_op` report C13 line)",
    ));

    let x = crossing(r2, cl);
    let (e2, ec) = (r2.at("eo_norm", 0.3), cl.at("eo_norm", 0.3));
    let early = ec < e2;
    let cross_ok = x.is_some_and(|x| (0.6..=1.3).contains(&x));
    v.push(Claim::new(
        "C14",
        "CL orientation error smaller early; GVC better after ≈ 0.9–1 s (Fig. 6(b,d,g))",
        format!("‖e_o‖(0.3 s) GVC {e2:.3} vs CL {ec:.3}; GVC below CL for good from {}", t(x)),
        Verdict::grade(early && cross_ok, early || cross_ok),
        "holds if CL is smaller at 0.3 s and GVC stays below CL from a time in 0.6–1.3 s",
        "GVC is already better at 0.3 s; the curves cross again late (reconstructed task and gains, lost Table 2)",
        "none (report only; `herman_op` report C14 line)",
    ));

    let (s2, sc) = (
        ln_slope(r2, "T", 1.0, HORIZON),
        ln_slope(cl, "T", 1.0, HORIZON),
    );
    let lower_end = r2.last("T") < cl.last("T");
    v.push(Claim::new(
        "C15",
        "after 1 s K_GVC decays faster than K_CL (Fig. 6(e))",
        format!(
            "fitted d ln K/dt on [1, 3] s GVC {s2:.2} vs CL {sc:.2} 1/s; K(3 s) {:.2e} vs {:.2e} J",
            r2.last("T"),
            cl.last("T")
        ),
        Verdict::grade(s2 < sc - 0.5 && lower_end, s2 < sc),
        "holds if the fitted ln K lines part by more than 1 (slopes differ by > 0.5 1/s) over [1, 3] s and K_GVC ends lower",
        "",
        "tests/tests/herman_op.rs::c15_c16_gvc_reduces_energy_and_position_error_faster",
    ));

    let (p2, pc) = (r2.last("ep_norm"), cl.last("ep_norm"));
    v.push(Claim::new(
        "C16",
        "‖e_p‖_GVC < ‖e_p‖_CL (Fig. 6(f))",
        format!("‖e_p‖(3 s) GVC {p2:.2e} vs CL {pc:.2e} m"),
        Verdict::grade(p2 < 0.1 * pc, p2 < pc),
        "holds if GVC's is below a tenth of CL's at 3 s",
        "",
        "tests/tests/herman_op.rs::c15_c16_gvc_reduces_energy_and_position_error_faster",
    ));

    let (g0, c0) = (
        r2.max_abs_between("tau3", 0.0, 0.2),
        cl.max_abs_between("tau3", 0.0, 0.2),
    );
    let (g1, c1) = (
        r2.max_abs_between("tau3", 0.3, HORIZON),
        cl.max_abs_between("tau3", 0.3, HORIZON),
    );
    let comparable = (0.5..=2.0).contains(&(g1 / c1));
    v.push(Claim::new(
        "C17",
        "GVC Q3 large before 0.2 s (axis ≈ 600 N·m), CL Q3 smaller; comparable after ≈ 0.3 s (Fig. 6(h,i))",
        format!("max|τ3| on [0, 0.2] s GVC {g0:.0} vs CL {c0:.0} N·m; on [0.3, 3] s {g1:.0} vs {c1:.0} N·m"),
        Verdict::grade(g0 >= 3.0 * c0 && comparable, g0 >= 3.0 * c0 || comparable),
        "holds if GVC's early peak is ≥ 3× CL's and the later maxima agree within a factor 2",
        "",
        "tests/tests/herman_op.rs::c17_gvc_demands_a_large_early_torque_on_joint_3",
    ));

    let (tn, tc) = (ng.convergence(1e-3), cl7.convergence(1e-2));
    let near = tn.is_some_and(|x| (x - 1.5).abs() <= 0.5);
    v.push(Claim::new(
        "C18",
        "NGVC errors → 0 after ≈ 1.5 s; CL not at steady state by 3 s (Fig. 7(a–d))",
        format!("t(‖e‖<1e-3) NGVC {}; t(‖e‖<1e-2) CL {}", t(tn), t(tc)),
        Verdict::grade(near && tc.is_none(), tn.is_some() && tc.is_none()),
        "holds if NGVC converges in 1.5 ± 0.5 s and CL not by 3 s",
        "",
        "tests/tests/herman_op.rs::c18_c19_c21_ngvc_converges_with_comparable_torques",
    ));

    let ratio = max_torque(ng) / max_torque(cl7);
    v.push(Claim::new(
        "C19",
        "NGVC max torques not much larger than CL's (Fig. 7(e,f))",
        format!(
            "max|τ| NGVC {:.0} vs CL {:.0} N·m (×{ratio:.2})",
            max_torque(ng),
            max_torque(cl7)
        ),
        Verdict::grade(ratio <= 1.5, ratio <= 3.0),
        "holds if the ratio is ≤ 1.5 (≤ 3: partly)",
        "",
        "tests/tests/herman_op.rs::c18_c19_c21_ngvc_converges_with_comparable_torques",
    ));

    v.push(c20(ng));
    v.push(c21(ng, cl7));

    let ktot = ng.max_abs_between("T", 0.0, HORIZON);
    // The paper's axes: Q3 of GVC reaches ≈ 600 N·m (Fig. 6(h)), K peaks at ≈ 140 J (Fig. 8(c)).
    let tau_ratio = r2.max_abs_between("tau3", 0.0, HORIZON) / 600.0;
    let k_ratio = ktot / 140.0;
    let within = |r: f64| (0.5..=2.0).contains(&r);
    v.push(Claim::new(
        "scale",
        "magnitudes: GVC Q3 up to ≈ 600 N·m (Fig. 6(h)), NGVC K up to ≈ 140 J (Fig. 8(c))",
        format!("max|τ3| GVC ×{tau_ratio:.1} the paper's, peak K NGVC ×{k_ratio:.1}; max|τ| GVC {:.0} N·m", max_torque(r2)),
        Verdict::grade(within(tau_ratio) && within(k_ratio), within(tau_ratio) || within(k_ratio)),
        "holds if both are within a factor 2 of the paper's",
        TABLE2,
        "none (report only)",
    ));
    v
}

/// Least-squares slope of `ln` of a column against `t` over `[t0, t1]`, in 1/s.
pub fn ln_slope(r: &OpRun, name: &str, t0: f64, t1: f64) -> f64 {
    let pts: Vec<(f64, f64)> = r
        .log
        .t()
        .iter()
        .zip(r.column(name))
        .filter(|(t, _)| **t >= t0 && **t <= t1)
        .map(|(t, y)| (*t, y.ln()))
        .collect();
    let n = pts.len() as f64;
    let (mt, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, y)| (a + t / n, b + y / n));
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), (t, y)| {
        (a + (t - mt) * (y - my), b + (t - mt) * (t - mt))
    });
    num / den
}

/// The verdicts on Fig. 5 (the desired motion, as reconstructed) and on the orientation-error
/// components of Fig. 7(b, d).
pub fn claims_more(ngvc: &[OpRun; 2]) -> Vec<Claim> {
    use crate::herman_op::{desired_extent, orientation_settling, TF_GVC, TF_NGVC};
    let t = |x| time(x, HORIZON);
    let mut v = Vec::new();

    let ext = [desired_extent(TF_GVC), desired_extent(TF_NGVC)];
    // The paper's curves are read off a plot: each extent within ±25 % of it.
    let shape = |d: &crate::herman_op::DesiredExtent| {
        d.pz_highest
            && (1.5..=2.5).contains(&d.pz_max)
            && (-1.9..=-1.1).contains(&d.pxy_min)
            && d.o_range.0 >= -2.5
            && d.o_range.1 <= 1.9
    };
    let whole = |d: &crate::herman_op::DesiredExtent| d.moving_until >= 0.9 * HORIZON;
    let fmt = |d: &crate::herman_op::DesiredExtent| {
        format!(
            "t_f = {} s: max p_dz {:.2} m, min(p_dx, p_dy) {:.2} m, o_d {:.2}…{:.2} rad, moving until {:.2} s",
            d.t_f, d.pz_max, d.pxy_min, d.o_range.0, d.o_range.1, d.moving_until
        )
    };
    v.push(Claim::new(
        "Fig. 5",
        "desired motion: p_dz highest (≈ 2 m), p_dx, p_dy down to ≈ −1.5 m, o_d within ≈ −2…1.5 rad, over the whole 3 s",
        ext.iter().map(fmt).collect::<Vec<_>>().join("; "),
        Verdict::grade(
            ext.iter().all(|d| shape(d) && whole(d)),
            ext.iter().any(shape),
        ),
        "holds if, for both cases, p_dz is highest throughout, the extents are within ±25 % of the paper's and x_d moves until ≥ 2.7 s",
        "x_d is reconstructed as FK(θ_d) with the §6.1 quintic (the chapter shows x_d only as a plot [R]); with the cases' t_f = 2 s and 1 s it stops at t_f, where Fig. 5 evolves over the whole 3 s (the note's t_f ≈ 3 s reading is not the one run)",
        "tests/tests/herman_more.rs::fig5_desired_operational_motion",
    ));

    let (ng, cl) = (&ngvc[0], &ngvc[1]);
    let n = orientation_settling(ng, 1e-3);
    let c = orientation_settling(cl, 1e-2);
    let near = n.iter().all(|x| x.is_some_and(|x| (x - 1.5).abs() <= 0.5));
    let cl_slow = c.iter().any(Option::is_none);
    let cl_all_slow = c.iter().all(Option::is_none);
    v.push(Claim::new(
        "C18 (e_o)",
        "NGVC orientation errors → 0 after ≈ 1.5 s; CL's not at steady state by 3 s (Fig. 7(b, d))",
        format!(
            "|e_oφ|, |e_oϑ| NGVC < 1e-3 from {} / {}; CL < 1e-2 from {} / {}",
            t(n[0]),
            t(n[1]),
            t(c[0]),
            t(c[1])
        ),
        Verdict::grade(near && cl_all_slow, n.iter().all(Option::is_some) && cl_slow),
        "holds if both NGVC components settle (< 1e-3) in 1.5 ± 0.5 s and neither CL component settles (< 1e-2) by 3 s",
        "",
        "tests/tests/herman_more.rs::fig7_orientation_error_components",
    ));
    v
}

/// C20 from the NGVC run (also rerun by the sensitivity study on other parameter sets).
pub fn c20(ng: &OpRun) -> Claim {
    let diag = ["Phi11", "Phi22", "Phi33"].map(|c| range(ng, c));
    let off = ["Phi12", "Phi13", "Phi23"].map(|c| range(ng, c));
    // Each entry on its own: the diagonal within −0.5…5, an off-diagonal entry varying within −0.3…1.
    let in_range = diag
        .iter()
        .filter(|&&(lo, hi)| lo >= -0.5 && hi <= 5.0)
        .count()
        + off
            .iter()
            .filter(|&&(lo, hi)| lo >= -0.3 && hi <= 1.0 && hi - lo > 0.05)
            .count();
    let fmt = |(lo, hi): (f64, f64)| {
        if lo.is_finite() {
            format!("{:.2}…{:.2}", lo + 0.0, hi + 0.0)
        } else {
            "not logged".to_string()
        }
    };
    Claim::new(
        "C20",
        "Φ11, Φ22, Φ33 within ≈ 0–4; Φ12, Φ13, Φ23 within ≈ −0.2…0.8 (Fig. 8(a,b))",
        format!(
            "Φ11 {}, Φ22 {}, Φ33 {}; Φ12 {}, Φ13 {}, Φ23 {}",
            fmt(diag[0]), fmt(diag[1]), fmt(diag[2]), fmt(off[0]), fmt(off[1]), fmt(off[2])
        ),
        Verdict::grade(in_range == 6, in_range >= 3),
        "holds if each diagonal entry stays in −0.5…5 and each off-diagonal entry varies within −0.3…1 (partly: 3 of the 6)",
        &format!(
            "Φ12 and Φ13 are identically zero (in-plane links) and Φ11, Φ22 reach ≈ 3× the paper's range; {}; \
             the lost Table 2 cannot be the cause: Herman's published m3 = {} kg at l2 = {} m give Φ11 = √M11 ≥ √m3·l2 = {:.2} \
             whenever the upper arm is horizontal, as at the end of the motion; so either the chapter scales Φ differently \
             or its override list is read wrongly here (note §5.1)",
            crate::sensitivity_report::cited("C20"),
            P::DEFAULT.m3,
            P::DEFAULT.l2,
            P::DEFAULT.m3.sqrt() * P::DEFAULT.l2
        ),
        "none (report only; logged Phi columns of the NGVC run)",
    )
}

/// C21 from the NGVC run and its CL comparison.
pub fn c21(ng: &OpRun, cl7: &OpRun) -> Claim {
    let kmax: Vec<f64> = (1..=3)
        .map(|i| ng.max_abs_between(&format!("K{i}"), 0.0, HORIZON))
        .collect();
    let ktot = ng.max_abs_between("T", 0.0, HORIZON);
    let k3_top = kmax[2] >= kmax[0] && kmax[2] >= kmax[1];
    let peak_ok = (70.0..=280.0).contains(&ktot);
    let decay = ng.at("T", 2.0) < cl7.at("T", 2.0);
    Claim::new(
        "C21",
        "NGVC: K3 dominant, K peak ≈ 140 J; after ≈ 1 s K_NGVC decays faster (Fig. 8(c,d))",
        format!(
            "peak K_k {:.0} / {:.0} / {:.0} J, peak K {ktot:.0} J; K(2 s) NGVC {:.2e} vs CL {:.2e} J",
            kmax[0],
            kmax[1],
            kmax[2],
            ng.at("T", 2.0),
            cl7.at("T", 2.0)
        ),
        Verdict::grade(k3_top && peak_ok && decay, decay),
        "holds if K3 has the largest peak, peak K is within a factor 2 of 140 J and K_NGVC(2 s) < K_CL(2 s)",
        &format!("{TABLE2}; {}", crate::sensitivity_report::cited("C21")),
        "tests/tests/herman_op.rs::c18_c19_c21_ngvc_converges_with_comparable_torques",
    )
}
