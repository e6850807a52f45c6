//! Herman's experiments issue 16 found missing: Fig. 2 and C2 (DDArm, GVC vs CL), the CL run
//! with a larger k_D (p. 275), the total kinetic energy of Figs. 3(g), 4(e), 8(c), θ_d of
//! Fig. 3(a), Fig. 5 (desired task) and Fig. 7(b, d) (orientation-error components). Each test
//! asserts measured quantities of the simulated plant with a margin taken from the paper's words.

use iqv_models::ddarm::Ddarm;
use iqv_models::yasukawa_heavy::{YasukawaHeavy, YasukawaHeavyTool};
use iqv_runtime::control::joint::Law;
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::TaskMap;
use iqv_tests::herman::{self, Run};
use iqv_tests::herman_kd::{self, Sweep, KD_GRID};
use iqv_tests::herman_op::{self, OpRun};
use iqv_tests::plot::Figure;
use iqv_tests::plot_herman_more as more;
use std::sync::OnceLock;

fn yasukawa() -> &'static [Run; 3] {
    static R: OnceLock<[Run; 3]> = OnceLock::new();
    R.get_or_init(|| herman::yasukawa().expect("simulation runs"))
}

/// Fig. 2's pair: GVC and CL (k_D = 10, Λ = 15) on the DDArm.
fn fig2() -> &'static (Run, Run) {
    static R: OnceLock<(Run, Run)> = OnceLock::new();
    R.get_or_init(|| {
        let m = Ddarm::default();
        (
            herman::ddarm_gvc().expect("GVC runs"),
            herman::run(&m, "CL", Law::Classical, 10.0, 15.0, 0.0).expect("CL runs"),
        )
    })
}

fn yasukawa_sweep() -> &'static Sweep {
    static R: OnceLock<Sweep> = OnceLock::new();
    R.get_or_init(|| herman_kd::yasukawa(&yasukawa()[0]).expect("sweep runs"))
}

fn ngvc() -> &'static [OpRun; 2] {
    static R: OnceLock<[OpRun; 2]> = OnceLock::new();
    R.get_or_init(|| herman_op::ngvc_case().expect("simulation runs"))
}

#[test]
fn c2_gvc_reduces_the_ddarm_kinetic_energy_faster() {
    let (gvc, cl) = fig2();
    let (sg, sc) = (
        gvc.ln_slope("T", 1.0, herman::HORIZON),
        cl.ln_slope("T", 1.0, herman::HORIZON),
    );
    let (kg, kc) = (gvc.last("T"), cl.last("T"));
    println!("C2: d ln K/dt on [1, 2] s GVC {sg:.2} vs CL {sc:.2}; K(2 s) {kg:.2e} vs {kc:.2e} J");
    // Fig. 2(i) on a log axis: "reduced faster" — GVC's ln K line falls by more than 1 per
    // second more than CL's after t_f, and K_GVC ends more than a decade lower.
    assert!(sg < sc - 1.0, "slopes GVC {sg} vs CL {sc}");
    assert!(kg < 0.1 * kc, "K(2 s) GVC {kg:e} vs CL {kc:e}");
    // Both loops are asymptotically stable (K falls after t_f in both).
    assert!(sc < 0.0, "CL's K does not decay: {sc}");
}

/// Checks one sweep: the chapter's k_D = 10 does not match, the found k_D does (re-simulated on
/// its own, not taken from the sweep's table) and half the bisection step below it does not.
fn check_sweep<M>(model: &M, s: &Sweep)
where
    M: iqv_runtime::ForwardDynamics<3>
        + iqv_runtime::CoriolisMatrix<3>
        + iqv_runtime::MassMatrixDot<3>
        + iqv_runtime::Factorizations<3>,
{
    print!("{}", herman_kd::report(s));
    let at10 = s.chapter().expect("k_D = 10 is swept");
    assert!(
        !at10.matches(&s.reference),
        "{}: CL with the chapter's k_D = 10 already matches {} ({:?} vs {:?})",
        s.robot,
        s.reference_label,
        at10.t_conv,
        s.reference.t_conv
    );
    let m = s.matched.expect("some k_D up to 320 matches");
    assert!(m.kd > KD_GRID[0] && m.kd <= KD_GRID[KD_GRID.len() - 1]);
    let again = herman_kd::matched_run(model, s, "CL (k_D matched)")
        .expect("runs")
        .expect("matched");
    let t = again.convergence(herman_kd::THRESHOLD).expect("settles");
    let t_ref = s.reference.t_conv.expect("the IQV run settles");
    assert!(t <= t_ref, "matched k_D {}: {t} vs {t_ref}", m.kd);
    // The bisection's resolution: the grid step / 2^BISECTIONS below the match does not match.
    let step = m.kd / 2f64.powi(herman_kd::BISECTIONS as i32 + 1);
    let below = herman::run(model, "CL", Law::Classical, m.kd - step, s.lambda, 0.0).expect("runs");
    let tb = below.convergence(herman_kd::THRESHOLD);
    assert!(
        tb.is_none_or(|tb| tb > t_ref - 0.02),
        "k_D {} already settles at {tb:?} (IQV {t_ref}): the sweep did not find the smallest",
        m.kd - step
    );
}

#[test]
fn classical_needs_a_larger_kd_to_match_gvc() {
    check_sweep(&iqv_models::yasukawa::Yasukawa::default(), yasukawa_sweep());
    let s = herman_kd::ddarm(&fig2().0).expect("sweep runs");
    check_sweep(&Ddarm::default(), &s);
    // "bigger gain coefficients", not a different order of magnitude of the same law: against
    // GVC (whose velocity gain L k_D Lᵀ is of the order of k_D) a few times 10 suffices.
    assert!(s.matched.is_some_and(|m| m.kd <= 80.0), "{:?}", s.matched);
}

/// A run's name, its total K and its K1..K3.
type EnergySplit<'a> = (&'a str, &'a [f64], [&'a [f64]; 3]);

/// max |T − ΣK_k| relative to max T.
fn split_residual(t: &[f64], k: [&[f64]; 3]) -> f64 {
    let peak = t.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let worst = (0..t.len()).fold(0.0f64, |a, i| {
        a.max((t[i] - k[0][i] - k[1][i] - k[2][i]).abs())
    });
    worst / peak
}

#[test]
fn total_kinetic_energy_is_the_sum_of_the_quasi_velocity_terms() {
    let gvc = &yasukawa()[0];
    let (ddgvc, _) = fig2();
    let ng = &ngvc()[0];
    let cases: [EnergySplit; 3] = [
        (
            "Fig. 3(g) GVC",
            gvc.column("T"),
            [gvc.column("K1"), gvc.column("K2"), gvc.column("K3")],
        ),
        (
            "Fig. 2(h) GVC",
            ddgvc.column("T"),
            [ddgvc.column("K1"), ddgvc.column("K2"), ddgvc.column("K3")],
        ),
        (
            "Fig. 8(c) NGVC",
            ng.column("T"),
            [ng.column("K1"), ng.column("K2"), ng.column("K3")],
        ),
    ];
    for (name, t, k) in cases {
        assert!(
            !t.is_empty() && k.iter().all(|k| k.len() == t.len()),
            "{name}"
        );
        let r = split_residual(t, k);
        println!("{name}: max|K − ΣK_k| / max K = {r:.1e}");
        // K = Σ ½ N_k ν_k² (or ½ ϑ_k²) is an identity of the factorization: rounding only.
        assert!(r < 1e-9, "{name}: {r:e}");
    }
    // The energy is carried by the motion: K peaks while θ_d moves and decays after t_f.
    let peak_t = gvc.log.t()[gvc
        .column("T")
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(i, _)| i)];
    assert!((0.2..0.8).contains(&peak_t), "K peaks at {peak_t} s");

    // The figures draw that total, as a separate (dashed) series in the split panels.
    let has_total = |fig: &Figure, letter: &str, want: &[f64]| {
        let p = fig
            .panels
            .iter()
            .find(|p| p.title.starts_with(letter))
            .unwrap_or_else(|| panic!("no panel {letter}"));
        let s = p
            .series
            .iter()
            .find(|s| s.name == "K (total)")
            .unwrap_or_else(|| panic!("{letter} has no total K"));
        let drawn = s.points.iter().fold(0.0f64, |a, p| a.max(p.1));
        let peak = want.iter().fold(0.0f64, |a, b| a.max(*b));
        assert!(
            (drawn - peak).abs() <= 1e-9 * peak,
            "{letter}: {drawn} vs {peak}"
        );
        assert!(p.series.len() == 4, "{letter}: K1..K3 and K");
    };
    has_total(&more::yasukawa_figure(yasukawa()), "(g)", gvc.column("T"));
    has_total(&more::ngvc_fig8(ngvc()), "(c)", ng.column("T"));
    has_total(
        &more::ddarm_gvc_figure(&fig2().0, &fig2().1, None),
        "(h)",
        ddgvc.column("T"),
    );
}

#[test]
fn fig3a_draws_the_tracked_desired_positions() {
    let gvc = &yasukawa()[0];
    let fig = more::yasukawa_figure(yasukawa());
    // No panel letter repeats once θ_d has its own panel.
    let letters: Vec<&str> = fig
        .panels
        .iter()
        .filter_map(|p| p.title.split_once(") ").map(|(l, _)| l))
        .collect();
    let unique: std::collections::BTreeSet<&&str> = letters.iter().collect();
    assert_eq!(unique.len(), letters.len(), "repeated letters: {letters:?}");
    let p = &fig.panels[0];
    assert!(p.title.contains("θd"), "{}", p.title);
    assert_eq!(p.series.len(), 3);
    let traj = herman::trajectory();
    for (i, s) in p.series.iter().enumerate() {
        let (q, e) = (
            gvc.column(&format!("q{}", i + 1)),
            gvc.column(&format!("e{}", i + 1)),
        );
        assert_eq!(s.points.len(), q.len());
        // The drawn θ_d is the reference the loop tracked: θ_d = θ + e at every logged row.
        let worst = s
            .points
            .iter()
            .zip(q.iter().zip(e))
            .fold(0.0f64, |a, (p, (q, e))| a.max((p.1 - (q + e)).abs()));
        assert!(worst < 1e-12, "θd{}: {worst:e}", i + 1);
        // From θ_i to θ_f.
        let (first, last) = (s.points[0].1, s.points[s.points.len() - 1].1);
        assert!((first - traj.start()[i]).abs() < 1e-12);
        assert!((last - traj.goal()[i]).abs() < 1e-12);
    }
}

#[test]
fn fig5_desired_operational_motion() {
    use herman_op::{desired_extent, TF_GVC, TF_NGVC};
    for tf in [TF_GVC, TF_NGVC] {
        let d = desired_extent(tf);
        println!("Fig. 5, t_f = {tf}: {d:?}");
        // The paper's Fig. 5, read off the plot (±25 %): p_dz highest, up to ≈ 2 m; p_dx and
        // p_dy down to ≈ −1.5 m; orientations within ≈ −2…1.5 rad.
        assert!(d.pz_highest);
        assert!((1.5..=2.5).contains(&d.pz_max), "{}", d.pz_max);
        assert!((-1.9..=-1.1).contains(&d.pxy_min), "{}", d.pxy_min);
        assert!(d.o_range.0 >= -2.5 && d.o_range.1 <= 1.9, "{:?}", d.o_range);
        // What does not hold: the paper's x_d moves over the whole 3 s, ours stops at t_f (the
        // report's "holds partly"). A t_f ≥ 2.7 s reconstruction would make this fail.
        assert!((d.moving_until - tf).abs() <= 4e-3, "{}", d.moving_until);
    }
    // The drawn x_d is the one the NGVC loop tracked: x_d ⊖ FK(θ) = the logged e_x.
    let r = &ngvc()[0];
    let model = YasukawaHeavy::default();
    let map = YasukawaHeavyTool { model: &model };
    let t = r.log.t();
    let xd = herman_op::desired(TF_NGVC, t);
    let mut worst = 0.0f64;
    for (i, x) in xd.iter().enumerate() {
        let q = SVector::from([1, 2, 3].map(|k| r.column(&format!("q{k}"))[i]));
        let e = map.difference(&SVector::from(*x), &map.value(&q));
        for k in 0..5 {
            worst = worst.max((e[k] - r.column(&format!("ex{}", k + 1))[i]).abs());
        }
    }
    assert!(worst < 1e-9, "x_d ⊖ FK(θ) vs logged e_x: {worst:e}");
    let fig = more::desired_op_figure(t);
    assert_eq!(fig.panels.len(), 2);
    assert_eq!(fig.panels[0].series.len(), 6);
    assert_eq!(fig.panels[1].series.len(), 4);
}

#[test]
fn fig7_orientation_error_components() {
    let [ng, cl] = ngvc();
    let n = herman_op::orientation_settling(ng, 1e-3);
    let c = herman_op::orientation_settling(cl, 1e-2);
    println!("Fig. 7(b, d): NGVC {n:?} (< 1e-3), CL {c:?} (< 1e-2)");
    // "Both errors tend to zero after about 1.5 s" (NGVC): each component, 1.5 ± 0.5 s.
    for x in n {
        let x = x.expect("NGVC orientation component settles");
        assert!((x - 1.5).abs() <= 0.5, "{x}");
    }
    // CL: "the same conclusion" as for the position — not at steady state by 3 s.
    assert!(c.iter().all(Option::is_none), "{c:?}");
    let end = [cl.last("ex4").abs(), cl.last("ex5").abs()];
    assert!(end.iter().all(|e| *e > 1e-2), "{end:?}");
    // The figure draws those components in (b) and (d).
    let fig = more::ngvc_fig7(ngvc());
    for (letter, run) in [("(b)", ng), ("(d)", cl)] {
        let p = fig
            .panels
            .iter()
            .find(|p| p.title.starts_with(letter))
            .expect("panel");
        assert!(p.title.contains("orientation"));
        for (s, col) in p.series.iter().zip(["ex4", "ex5"]) {
            let drawn = s.points.iter().fold(0.0f64, |a, p| a.max(p.1.abs()));
            let want = run.column(col).iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert!(drawn == want && want > 0.0, "{letter} {col}");
        }
    }
}

#[test]
fn new_figures_render() {
    let dir = std::env::temp_dir().join(format!("iqv_herman_more_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (gvc, cl) = fig2();
    let yas = yasukawa();
    let s = yasukawa_sweep();
    let nqv = herman::run(&Ddarm::default(), "NQV", Law::Nqv, 10.0, 15.0, 150.0).expect("runs");
    let dd = [
        nqv,
        herman::run(&Ddarm::default(), "CL", Law::Classical, 10.0, 15.0, 0.0).unwrap(),
    ];
    let paths = more::joint_space_figures(&dir, yas, &dd, gvc, &[s], Some((cl, 10.0))).unwrap();
    let ops = more::operational_figures(&dir, ngvc()).unwrap();
    for p in paths.iter().chain(&ops) {
        let svg = std::fs::read_to_string(p).unwrap();
        assert!(
            svg.contains("<svg") && svg.len() > 10_000,
            "{}",
            p.display()
        );
    }
    // Coinciding curves stay distinguishable (issue 16: "Φ12 hides under Φ13"): in every new
    // figure, two series with the same points differ in line style.
    let figs = [
        more::ngvc_fig8(ngvc()),
        more::ngvc_fig7(ngvc()),
        more::ddarm_gvc_figure(gvc, cl, None),
        more::yasukawa_figure(yas),
    ];
    let mut coinciding = 0;
    for fig in &figs {
        for p in &fig.panels {
            for (i, a) in p.series.iter().enumerate() {
                for b in &p.series[i + 1..] {
                    if a.points == b.points {
                        coinciding += 1;
                        assert_ne!(a.style, b.style, "{}: {} hides {}", p.title, b.name, a.name);
                    }
                }
            }
        }
    }
    // Φ12 ≡ Φ13 ≡ 0 with the reconstructed arm (the C20 row), so at least that pair is checked.
    assert!(coinciding >= 1);
    let fig2 = more::ddarm_gvc_figure(gvc, cl, None);
    assert_eq!(fig2.panels.len(), 10, "(a) twice, (b)…(i)");
    assert!(fig2.panels.last().unwrap().title.starts_with("(i)"));
    std::fs::remove_dir_all(&dir).ok();
}
