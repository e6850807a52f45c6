//! Verdicts on Herman's joint-space claims (C1–C12, IQV note §7) from the `herman` runs.

use crate::herman::{dominance, max_torque, max_torque_difference, Run, HORIZON};
use crate::verdict::{ratio_range, time, Claim, Verdict};

/// The reconstructed models stand in for the lost parameter tables; the sensitivity study
/// (`crate::sensitivity`) says whether other plausible parameters would change the verdict.
fn tables(id: &str) -> String {
    format!(
        "depends on the lost Tables 1–2 (the DDArm/Yasukawa parameters are reconstructions [R]); {}",
        crate::sensitivity_report::cited(id)
    )
}

/// Why no table can make N3 the largest on the §6.1 motion (C1, C6).
const N3_BOUND: &str = "structurally, N3 = 1/(M⁻¹)₃₃ ≤ M33 and M22 − M33 = J2 + m2 c2² + m3 l2 (l2 + 2 c3 cos θ3) > 0 \
while cos θ3 ≥ 0 (all of this motion), so N3 < N2 = M22 for in-plane links whatever the table holds";

fn pct(x: f64) -> String {
    format!("{:.0} %", 100.0 * x)
}

fn shares(s: [f64; 3], name: &str) -> String {
    format!(
        "{name}1/{name}2/{name}3 largest {} / {} / {} of the time",
        pct(s[0]),
        pct(s[1]),
        pct(s[2])
    )
}

/// `K(t_end)` of a run.
fn k_end(r: &Run) -> f64 {
    r.last("T")
}

/// The verdicts of the Fig. 2–4 claims.
pub fn claims(yas: &[Run; 3], dd: &[Run; 2], dd_gvc: &Run) -> Vec<Claim> {
    let (gvc, cl, cl15) = (&yas[0], &yas[1], &yas[2]);
    let (nqv, ddcl) = (&dd[0], &dd[1]);
    let t = |x| time(x, HORIZON);
    let mut v = Vec::new();

    v.push(c1(dd_gvc));

    // Fig. 2(i) is a log plot: "reduced faster" read as a steeper ln K after t_f = 1 s (when
    // θ_d stops and K must go to 0) and a lower K at the end.
    let (kg, kc) = (k_end(dd_gvc), k_end(ddcl));
    let (sg, sc) = (
        dd_gvc.ln_slope("T", 1.0, HORIZON),
        ddcl.ln_slope("T", 1.0, HORIZON),
    );
    v.push(Claim::new(
        "C2",
        "DDArm: K is reduced faster with GVC than with CL (Fig. 2(i))",
        format!("fitted d ln K/dt on [1, 2] s GVC {sg:.2} vs CL {sc:.2} 1/s; K(2 s) GVC {kg:.2e} vs CL {kc:.2e} J"),
        Verdict::grade(sg < sc - 1.0 && kg < 0.1 * kc, sg < sc || kg < kc),
        "holds if GVC's ln K falls faster by > 1 per s over [1, 2] s and K_GVC(2 s) < K_CL(2 s)/10",
        "Fig. 2's gains are on a missing page (§6.1's GVC set and Fig. 4's CL set are used) and the DDArm is a reconstruction of the lost Table 1 [R]",
        "tests/tests/herman_more.rs::c2_gvc_reduces_the_ddarm_kinetic_energy_faster",
    ));

    let (tg, tc) = (gvc.convergence(1e-3), cl.convergence(1e-3));
    let ln = |r: &Run| r.err_norm.last().copied().unwrap_or(f64::NAN).ln();
    let faster = match (tg, tc) {
        (Some(a), Some(b)) => a < b,
        (Some(_), None) => true,
        _ => false,
    };
    v.push(Claim::new(
        "C3",
        "Yasukawa: GVC errors → 0 very fast, CL slower; ln‖e‖ GVC distinctly below CL (Fig. 3(b–d))",
        format!("t(‖e‖<1e-3) GVC {} vs CL {}; ln‖e‖(2 s) {:.2} vs {:.2}", t(tg), t(tc), ln(gvc), ln(cl)),
        Verdict::grade(faster && ln(cl) - ln(gvc) > 1.0, faster),
        "holds if GVC converges first and ln‖e‖(2 s) is lower by more than 1",
        "",
        "tests/tests/herman_joint.rs::c3_gvc_converges_faster_than_classical",
    ));

    // Over the settling phase after t_f = 1 s, every log row (the two CL runs share the grid).
    let (lo, hi) = ratio_range(cl.log.t(), &cl15.err_norm, &cl.err_norm, 1.0, f64::INFINITY);
    v.push(Claim::new(
        "C4",
        "CL with GVC's set (Λ = 15) is worse than CL with Λ = 30 (p. 269)",
        format!("‖e‖ ratio Λ=15 / Λ=30 on [1, 2] s ×{lo:.3}…×{hi:.3}"),
        Verdict::grade(lo >= 1.2, lo > 1.0),
        "holds if Λ = 15 leaves ≥ 20 % more error at every sample of [1, 2] s (worse: partly)",
        "worse throughout, but by only a few per cent; reason not found (reconstructed Yasukawa parameters and gains)",
        "tests/tests/herman_joint.rs::c4_classical_with_the_gvc_lambda_is_worse",
    ));

    let (d, m) = (max_torque_difference(gvc, cl), max_torque(cl));
    v.push(Claim::new(
        "C5",
        "Yasukawa: GVC torques almost the same as CL's (Fig. 3(e))",
        format!(
            "max|τ_GVC − τ_CL| {d:.1} N·m of max|τ| {m:.1} N·m ({})",
            pct(d / m)
        ),
        Verdict::grade(d <= 0.1 * m, d <= 0.25 * m),
        "holds if the largest difference is ≤ 10 % of the largest torque (≤ 25 %: partly)",
        "reason not investigated",
        "tests/tests/herman_joint.rs::c5_gvc_torques_are_close_to_classical",
    ));

    v.push(c6(gvc));

    let k: Vec<f64> = (1..=3).map(|i| gvc.integral(&format!("K{i}"))).collect();
    let sum: f64 = k.iter().sum();
    let k2_top = k[1] >= k[0] && k[1] >= k[2];
    v.push(Claim::new(
        "C7",
        "Yasukawa + GVC: K2 carries most of the energy (Fig. 3(g))",
        format!(
            "∫K_k dt shares {} / {} / {}",
            pct(k[0] / sum),
            pct(k[1] / sum),
            pct(k[2] / sum)
        ),
        Verdict::grade(k2_top && k[1] >= 0.5 * sum, k2_top),
        "holds if K2's share of ∫K dt is the largest and ≥ 50 %",
        "",
        "none (report only; `herman` report C7 line)",
    ));

    let (kg, kc) = (k_end(gvc), k_end(cl));
    v.push(Claim::new(
        "C8",
        "Yasukawa: after some time K decays much faster with GVC (Fig. 3(h))",
        format!("K(2 s) GVC {kg:.2e} J vs CL {kc:.2e} J"),
        Verdict::grade(kg < 0.01 * kc, kg < kc),
        "holds if K_GVC(2 s) < K_CL(2 s)/100 (much faster)",
        "",
        "tests/tests/herman_joint.rs::c8_kinetic_energy_decays_faster_with_gvc",
    ));

    let nj: Vec<Option<f64>> = (0..3).map(|i| nqv.joint_convergence(i, 1e-3)).collect();
    let cj: Vec<Option<f64>> = (0..3).map(|i| ddcl.joint_convergence(i, 1e-3)).collect();
    let inf = |x: Option<f64>| x.unwrap_or(f64::INFINITY);
    let nqv_all = nj.iter().all(Option::is_some);
    let nqv_time = nj.iter().map(|&x| inf(x)).fold(0.0, f64::max);
    let cl_e3_slowest = inf(cj[2]) > inf(cj[0]) && inf(cj[2]) > inf(cj[1]);
    let cl_e3_slower = inf(cj[2]) > inf(nj[2]);
    v.push(Claim::new(
        "C9",
        "DDArm: NQV errors → 0 after ≈ 1.6 s; CL: e1, e2 fast, e3 slower than NQV (Fig. 4(a,b))",
        format!(
            "|e_i|<1e-3 NQV {} / {} / {}; CL {} / {} / {}",
            t(nj[0]), t(nj[1]), t(nj[2]), t(cj[0]), t(cj[1]), t(cj[2])
        ),
        Verdict::grade(
            nqv_all && (nqv_time - 1.6).abs() <= 0.5 && cl_e3_slower && cl_e3_slowest,
            nqv_all && cl_e3_slower,
        ),
        "holds if NQV converges in 1.6 ± 0.5 s and CL's e3 is its slowest joint and slower than NQV's",
        "NQV converges far sooner than ≈ 1.6 s and CL's slowest joint is e2, not e3 (likely the reconstructed DDArm, lost Table 1)",
        "tests/tests/herman_joint.rs::c9_nqv_errors_vanish_and_classical_e3_is_slower",
    ));

    let tn: Vec<f64> = (1..=3).map(|i| nqv.first(&format!("tau{i}"))).collect();
    let tc0 = ddcl.first("tau3");
    let q3_top = tn[2].abs() >= tn[0].abs() && tn[2].abs() >= tn[1].abs();
    let q3_big = tn[2].abs() >= 2.0 * tc0.abs();
    v.push(Claim::new(
        "C10",
        "DDArm: big initial Q3 under NQV (Fig. 4(c))",
        format!(
            "τ(0) NQV ({:.0}, {:.0}, {:.0}) N·m, CL τ3(0) {:.0} N·m",
            tn[0], tn[1], tn[2], tc0
        ),
        Verdict::grade(q3_top && q3_big, q3_big),
        "holds if |Q3(0)| is NQV's largest initial torque and ≥ 2× CL's",
        "the dominant initial torque is on joint 2, not 3 (likely the reconstructed DDArm inertias, lost Table 1)",
        "tests/tests/herman_joint.rs::c10_nqv_demands_a_large_initial_torque_on_joint_3",
    ));

    v.push(c11(nqv));

    let (kn, kc) = (k_end(nqv), k_end(ddcl));
    v.push(Claim::new(
        "C12",
        "DDArm: after ≈ 1.6 s K is cancelled much faster with NQV (Fig. 4(f))",
        format!("K(2 s) NQV {kn:.2e} J vs CL {kc:.2e} J"),
        Verdict::grade(kn < 0.01 * kc, kn < kc),
        "holds if K_NQV(2 s) < K_CL(2 s)/100",
        "",
        "tests/tests/herman_joint.rs::c12_kinetic_energy_decays_faster_with_nqv",
    ));
    v
}

/// The p. 275 remark: CL needs a bigger k_D than the IQV controllers' to give comparable
/// results, from the CL k_D sweeps of [`crate::herman_kd`].
pub fn kd_claim(sweeps: &[&crate::herman_kd::Sweep]) -> Claim {
    use crate::herman_kd::KD_GRID;
    let parts: Vec<String> = sweeps
        .iter()
        .map(|s| {
            let at10 = s
                .chapter()
                .map_or("not run".into(), |p| time(p.t_conv, HORIZON));
            let m = s
                .matched
                .map_or(format!("none up to {}", KD_GRID[KD_GRID.len() - 1]), |p| {
                    format!(
                        "k_D ≈ {:.1} (t {}, max|τ| {:.0} vs {:.0} N·m)",
                        p.kd,
                        time(p.t_conv, HORIZON),
                        p.max_tau,
                        s.reference.max_tau
                    )
                });
            format!(
                "{} vs {} (t {}): CL k_D=10 t {at10}, matches from {m}",
                s.robot,
                s.reference_label,
                time(s.reference.t_conv, HORIZON)
            )
        })
        .collect();
    let needs_more = |s: &crate::herman_kd::Sweep| {
        s.chapter().is_some_and(|p| !p.matches(&s.reference))
            && s.matched.is_some_and(|p| p.kd > KD_GRID[0])
    };
    let n = sweeps.iter().filter(|s| needs_more(s)).count();
    Claim::new(
        "C22 (k_D)",
        "CL needs a bigger k_D to give results comparable to the IQV controller's (p. 275)",
        parts.join("; "),
        Verdict::grade(n == sweeps.len() && n > 0, n > 0),
        "holds if, on each robot, CL with k_D = 10 settles (‖e‖ < 1e-3) later than the IQV run (GVC or NQV) and a larger k_D found by the sweep settles no later",
        "",
        "tests/tests/herman_more.rs::classical_needs_a_larger_kd_to_match_gvc",
    )
}

/// C1 from the DDArm GVC run (also rerun by the sensitivity study on other parameter sets).
pub fn c1(dd_gvc: &Run) -> Claim {
    let n = dominance(dd_gvc, "N");
    Claim::new(
        "C1",
        "DDArm + GVC: N3 dominant, K3 large (Fig. 2(h))",
        shares(n, "N"),
        Verdict::grade(n[2] >= 0.5, n[2] > 0.0),
        "holds if N3 is the largest N_k at least half of the time",
        &format!("{}; {N3_BOUND}", tables("C1")),
        "none (report only; `herman` report C1 line)",
    )
}

/// C6 from the Yasukawa GVC run.
pub fn c6(gvc: &Run) -> Claim {
    let n = dominance(gvc, "N");
    Claim::new(
        "C6",
        "Yasukawa + GVC: N3 dominant almost all the time, N2 in 0.4–0.6 s (Fig. 3(f))",
        shares(n, "N"),
        Verdict::grade(n[2] >= 0.5, n[2] > 0.0),
        "holds if N3 is the largest N_k at least half of the time",
        &format!("{}; {N3_BOUND}", tables("C6")),
        "none (report only; `herman` report C6 line)",
    )
}

/// C11 from the DDArm NQV run.
pub fn c11(nqv: &Run) -> Claim {
    let (ds, ks) = (dominance(nqv, "D"), dominance(nqv, "K"));
    Claim::new(
        "C11",
        "DDArm + NQV: D3 dominant; K3 dominant (Fig. 4(d,e))",
        format!("{}; {}", shares(ds, "D"), shares(ks, "K")),
        Verdict::grade(ds[2] >= 0.5 && ks[2] >= 0.5, ds[2] >= 0.5 || ks[2] >= 0.5),
        "holds if D3 and K3 are each the largest at least half of the time",
        &tables("C11"),
        "none (report only; `herman` report C11 line)",
    )
}
