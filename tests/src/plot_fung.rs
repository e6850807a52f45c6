//! Paper-style figures of Fung & Chang's experiments: one figure per chapter figure (Figs. 5–11),
//! panels in the chapter's order and letters (its §4 text: "Figure 5(a) … 5(d)", "Figures
//! 9(a)-(c) show … θ1, θ2 and θ5", …), and the issue-16 studies.

use crate::fung::{FungRun, MechRun};
use crate::plot::{Figure, Panel, PlotError, Series};
use std::path::{Path, PathBuf};

const T: &str = "t [s]";

fn s(name: &str, t: &[f64], y: Vec<f64>, colour: usize) -> Series {
    Series::new(name, t, &y).colour(colour)
}

/// The chapter's sign of a multiplier column (λ_paper = −λ_std).
fn chapter_lambda<const N: usize, const K: usize>(r: &MechRun<N, K>, i: usize) -> Vec<f64> {
    r.lambda_plant.iter().map(|l| -l[i]).collect()
}

/// Fig. 5 (chapter §4.1): (a) crank angle, (b) slider position, (c) applied torque τ,
/// (d) sliding surface s1 — the order of the chapter's text ("Figure 5(a) … 5(d)").
pub fn fig5_slider_crank(r: &FungRun) -> Figure {
    let t = &r.t;
    Figure::new(2, 2)
        .size(1200, 760)
        .title("Fig. 5 — slider-crank, force/motion SMC (standard sign)")
        .panel(
            Panel::new("(a) crank angle θ (and rod angle φ)", T, "θ, φ [rad]")
                .with_series([s("θ", t, r.theta.clone(), 0), s("φ", t, r.phi.clone(), 1)]),
        )
        .panel(
            Panel::new("(b) slider position x_B (+ lp)", T, "x_B [m]").with_series([s(
                "x_B",
                t,
                r.x_b.clone(),
                0,
            )]),
        )
        .panel(
            Panel::new("(c) applied torque τ", T, "u [N·m]").with_series([
                s(
                    "u_θ (crank) [N·m]",
                    t,
                    r.u.iter().map(|u| u[1]).collect(),
                    0,
                ),
                s("u_φ [N·m]", t, r.u.iter().map(|u| u[0]).collect(), 1),
            ]),
        )
        .panel(
            Panel::new("(d) sliding surface s1", T, "s1 [rad/s]").with_series([s(
                "s1",
                t,
                r.s1.clone(),
                0,
            )]),
        )
}

/// Fig. 6: (a) the multiplier λ_C, (b) and (c) the constraint forces of joints 1 and 2.
pub fn fig6_slider_crank(r: &FungRun) -> Figure {
    let t = &r.t;
    Figure::new(3, 1)
        .size(800, 900)
        .title("Fig. 6 — slider-crank multiplier and constraint forces (chapter sign)")
        .panel(
            Panel::new("(a) Lagrange multiplier λ_C", T, "λ [N]").with_series([s(
                "λ",
                t,
                r.lambda_plant.iter().map(|l| -l).collect(),
                0,
            )]),
        )
        .panel(
            Panel::new("(b) constraint force f1 (joint 1)", T, "f1 [N]").with_series([s(
                "f1",
                t,
                r.f.iter().map(|f| f[0]).collect(),
                0,
            )]),
        )
        .panel(
            Panel::new("(c) constraint force f2 (joint 2)", T, "f2 [N]").with_series([s(
                "f2",
                t,
                r.f.iter().map(|f| f[1]).collect(),
                0,
            )]),
        )
}

fn coords<const N: usize, const K: usize>(r: &MechRun<N, K>, names: &[&str]) -> Vec<Series> {
    names
        .iter()
        .enumerate()
        .map(|(i, n)| s(n, &r.t, r.coordinate(i), i))
        .collect()
}

/// Fig. 7 (chapter §4.2): (a) crank angle, (b) ram position x_C, (c) τ, (d) s1.
pub fn fig7_quick_return(r: &MechRun<3, 2>, x_c: Vec<f64>) -> Figure {
    let t = &r.t;
    Figure::new(2, 2)
        .size(1200, 760)
        .title("Fig. 7 — quick-return, force/motion SMC (reconstructed parameters)")
        .panel(
            Panel::new("(a) crank angle θ (and φ, β)", T, "φ, β, θ [rad]")
                .with_series(coords(r, &["φ", "β", "θ"])),
        )
        .panel(Panel::new("(b) ram position x_C", T, "x_C [m]").with_series([s("x_C", t, x_c, 0)]))
        .panel(
            Panel::new("(c) applied torque τ (and rocker force u_φ)", T, "u [N·m]").with_series([
                s("u_θ (crank)", t, r.u.iter().map(|u| u[2]).collect(), 0),
                s("u_φ (rocker)", t, r.u.iter().map(|u| u[0]).collect(), 1),
            ]),
        )
        .panel(
            Panel::new("(d) sliding surface s1", T, "s1 [rad/s]").with_series([s(
                "s1",
                t,
                r.s1.clone(),
                0,
            )]),
        )
}

fn forces<const N: usize, const K: usize, M: iqv_runtime::Constraints<N, K>>(
    m: &M,
    r: &MechRun<N, K>,
) -> Vec<iqv_runtime::nalgebra::SVector<f64, N>> {
    crate::fung_experiments::constraint_forces(m, &r.q, &r.lambda_plant)
}

fn col(f: &[iqv_runtime::nalgebra::SVector<f64, 3>], i: usize) -> Vec<f64> {
    f.iter().map(|f| f[i]).collect()
}

/// Fig. 8: (a) the multipliers λ_C, (b)–(d) the constraint forces f = Φ_Qᵀλ of joints 1–3.
pub fn fig8_quick_return(r: &MechRun<3, 2>) -> Figure {
    let f = forces(&iqv_models::quick_return::QuickReturn::default(), r);
    let t = &r.t;
    Figure::new(2, 2)
        .size(1200, 760)
        .title("Fig. 8 — quick-return multipliers and constraint forces f = Φ_Qᵀλ (plant λ, chapter sign)")
        .panel(Panel::new("(a) Lagrange multipliers λ_C", T, "λ [N]").with_series([s("λ1", t, chapter_lambda(r, 0), 0), s("λ2", t, chapter_lambda(r, 1), 1)]))
        .panel(Panel::new("(b) f1 (on φ)", T, "f1 [N·m]").with_series([s("f1", t, col(&f, 0), 0)]))
        .panel(Panel::new("(c) f2 (on β)", T, "f2 [N·m]").with_series([s("f2", t, col(&f, 1), 0)]))
        .panel(Panel::new("(d) f3 (on θ)", T, "f3 [N·m]").with_series([s("f3", t, col(&f, 2), 0)]))
}

/// No friction solid, with friction dashed.
fn pair(a: &MechRun<3, 2>, b: &MechRun<3, 2>, ya: Vec<f64>, yb: Vec<f64>) -> [Series; 2] {
    [
        s("no friction", &a.t, ya, 0),
        s("with friction", &b.t, yb, 1).dashed(),
    ]
}

/// Fig. 9 (chapter §4.3): the toggle's angles (a) θ1, (b) θ2, (c) θ5, without and with joint
/// friction (coordinates Q = [θ5 θ2 θ1]).
pub fn fig9_toggle(runs: &[MechRun<3, 2>; 2]) -> Figure {
    let [a, b] = runs;
    let angle = |letter: &str, name: &str, i: usize| {
        Panel::new(
            format!("({letter}) angle {name}"),
            T,
            format!("{name} [rad]"),
        )
        .with_series(pair(a, b, a.coordinate(i), b.coordinate(i)))
    };
    Figure::new(3, 1)
        .size(800, 900)
        .title("Fig. 9 — toggle angles without and with joint friction (reconstructed; friction told to the controller, as F9)")
        .panel(angle("a", "θ1", 2))
        .panel(angle("b", "θ2", 1))
        .panel(angle("c", "θ5", 0))
}

/// Fig. 10: (a) slider B, (b) slider C, (c) τ, (d) s1, without and with friction; (e), not in
/// the chapter, the torque difference behind "τ almost identical".
pub fn fig10_toggle(runs: &[MechRun<3, 2>; 2], x_b: [Vec<f64>; 2]) -> Figure {
    let m = iqv_models::toggle::Toggle::default();
    let [a, b] = runs;
    let [xba, xbb] = x_b;
    let xc = |r: &MechRun<3, 2>| r.q.iter().map(|q| m.x_c(q)).collect::<Vec<f64>>();
    let tau = |r: &MechRun<3, 2>| r.u.iter().map(|u| u[2]).collect::<Vec<f64>>();
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Fig. 10 — toggle sliders, torque and sliding surface without and with joint friction (reconstructed)")
        .panel(Panel::new("(a) slider position x_B", T, "x_B [m]").with_series(pair(a, b, xba, xbb)))
        .panel(Panel::new("(b) slider position x_C", T, "x_C [m]").with_series(pair(a, b, xc(a), xc(b))))
        .panel(Panel::new("(c) applied torque τ", T, "u_θ1 [N·m]").with_series(pair(a, b, tau(a), tau(b))))
        .panel(Panel::new("(d) sliding surface s1", T, "s1 [rad/s]").with_series(pair(a, b, a.s1.clone(), b.s1.clone())))
        .panel(Panel::new("(e) torque difference (friction − none; not in the chapter)", T, "Δu_θ1 [N·m]").with_series([s("Δu", &a.t, a.u.iter().zip(&b.u).map(|(x, y)| y[2] - x[2]).collect(), 0)]))
}

/// Fig. 11: (a) the multipliers λ_C, (b)–(d) the constraint forces f1–f3 (friction dashed).
pub fn fig11_toggle(runs: &[MechRun<3, 2>; 2]) -> Figure {
    let m = iqv_models::toggle::Toggle::default();
    let [a, b] = runs;
    let (fa, fb) = (forces(&m, a), forces(&m, b));
    let force = |letter: &str, i: usize, on: &str| {
        let n = i + 1;
        Panel::new(
            format!("({letter}) f{n} (on {on})"),
            T,
            format!("f{n} [N·m]"),
        )
        .with_series(pair(a, b, col(&fa, i), col(&fb, i)))
    };
    // λ1, λ2 and their friction runs lie on one another (four lines, three styles): the
    // friction run is given by its largest gap from the nominal one instead.
    let gap = a
        .lambda_plant
        .iter()
        .zip(&b.lambda_plant)
        .flat_map(|(x, y)| [(x[0] - y[0]).abs(), (x[1] - y[1]).abs()])
        .fold(0.0f64, f64::max);
    Figure::new(2, 2)
        .size(1200, 760)
        .title("Fig. 11 — toggle multipliers and constraint forces f = Φ_Qᵀλ (plant λ, chapter sign; reconstructed)")
        .panel(
            Panel::new("(a) Lagrange multipliers λ_C (no friction)", T, "λ [N]")
                .with_series([s("λ1", &a.t, chapter_lambda(a, 0), 0), s("λ2", &a.t, chapter_lambda(a, 1), 1)])
                .note(format!("with friction (not drawn): max |λ_friction − λ_none| = {gap:.1e} N")),
        )
        .panel(force("b", 0, "θ5"))
        .panel(force("c", 1, "θ2"))
        .panel(force("d", 2, "θ1"))
}

/// Writes Figs. 5–11 into `out`, one SVG per chapter figure.
pub fn figures(
    out: &Path,
    slider: &FungRun,
    qr: &MechRun<3, 2>,
    qr_xc: Vec<f64>,
    toggle: &[MechRun<3, 2>; 2],
    toggle_xb: [Vec<f64>; 2],
) -> Result<Vec<PathBuf>, PlotError> {
    let figs = [
        ("fig5_slider_crank.svg", fig5_slider_crank(slider)),
        ("fig6_slider_crank.svg", fig6_slider_crank(slider)),
        ("fig7_quick_return.svg", fig7_quick_return(qr, qr_xc)),
        ("fig8_quick_return.svg", fig8_quick_return(qr)),
        ("fig9_toggle.svg", fig9_toggle(toggle)),
        ("fig10_toggle.svg", fig10_toggle(toggle, toggle_xb)),
        ("fig11_toggle.svg", fig11_toggle(toggle)),
    ];
    write_all(out, figs)
}

fn write_all<const M: usize>(
    out: &Path,
    figs: [(&str, Figure); M],
) -> Result<Vec<PathBuf>, PlotError> {
    let mut paths = Vec::new();
    for (name, fig) in figs {
        let p = out.join(name);
        fig.write_svg(&p)?;
        paths.push(p);
    }
    Ok(paths)
}

fn lambda_series<const N: usize, const K: usize>(
    name: &str,
    r: &crate::fung_cases::CaseRun<N, K>,
    i: usize,
    colour: usize,
) -> Series {
    // The chapter's sign (λ_paper = −λ_std).
    s(name, &r.t, r.lambda.iter().map(|l| -l[i]).collect(), colour)
}

/// The three estimates of a disturbance case: told exactly (solid), 50 % and unaware (dashed).
fn told_series<const N: usize, const K: usize>(
    runs: &[&crate::fung_cases::CaseRun<N, K>],
    f: impl Fn(&str, &crate::fung_cases::CaseRun<N, K>, usize) -> Series,
) -> Vec<Series> {
    runs.iter()
        .zip(crate::fung_cases::TOLD)
        .enumerate()
        .map(|(i, (r, (_, label)))| {
            let series = f(label, r, i);
            if i == 0 {
                series
            } else {
                series.dashed()
            }
        })
        .collect()
}

/// Applied forces with the controller told exactly, 50 % or nothing (issue 16).
pub fn disturbance_figure(e: &crate::fung_report::Extra) -> Figure {
    use crate::fung_experiments::SliderLoad;
    let sc: Vec<_> = e
        .slider
        .iter()
        .filter(|(l, _, _)| *l == SliderLoad::Both)
        .map(|(_, _, r)| r)
        .collect();
    let qr: Vec<_> = e.quick_return.iter().map(|(_, r)| r).collect();
    let tg: Vec<_> = e.toggle.iter().map(|(_, r)| r).collect();
    let err = |n: &str, r: &crate::fung_cases::CaseRun<3, 2>, i| s(n, &r.t, r.e.clone(), i);
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Applied forces the controller is told exactly, 50 % or not at all ([R] magnitudes; λ in the chapter's sign)")
        .panel(Panel::new("(a) slider-crank, F_B + F_E: crank error", T, "θ − θ_d [rad]").with_series(told_series(&sc, |n, r, i| s(n, &r.t, r.e.clone(), i))))
        .panel(Panel::new("(b) slider-crank, F_B + F_E: multiplier", T, "λ [N]").with_series(told_series(&sc, |n, r, i| lambda_series(n, r, 0, i))))
        .panel(Panel::new("(c) quick-return, cutting force P: crank error", T, "θ − θ_d [rad]").with_series(told_series(&qr, err)))
        .panel(Panel::new("(d) quick-return, P: multiplier λ1", T, "λ1 [N]").with_series(told_series(&qr, |n, r, i| lambda_series(n, r, 0, i))))
        .panel(Panel::new("(e) toggle, F_C + friction: crank error", T, "θ1 − θ1_d [rad]").with_series(told_series(&tg, err)))
        .panel(Panel::new("(f) toggle, F_C + friction: multiplier λ1", T, "λ1 [N]").with_series(told_series(&tg, |n, r, i| lambda_series(n, r, 0, i))))
}

/// The force-gain study: steady force error against K, and the reaching-phase λ for some K.
pub fn k_figure(e: &crate::fung_report::Extra) -> Figure {
    use crate::fung_report::STEADY;
    let curve = |name: &str, runs: &[(f64, crate::fung_cases::CaseRun<2, 1>)], colour| {
        let (x, y): (Vec<f64>, Vec<f64>) = runs
            .iter()
            .filter(|(_, r)| r.diverged_at.is_none())
            .map(|(k, r)| ((1.0 + k).log10(), r.force_error_after(STEADY)))
            .unzip();
        Series::new(name, &x, &y).colour(colour)
    };
    let picks = [0usize, 3, 6];
    Figure::new(1, 2)
        .size(1200, 480)
        .title("Force gain K — slider-crank, F_E = −5 N unknown to the controller")
        .panel(
            Panel::new(
                "(a) steady force error (last 0.5 s)",
                "log10(1 + K)",
                "max |λ − λ_d| [N]",
            )
            .log_y()
            .with_series([
                curve("λ from the model (the law as built)", &e.k_model, 0),
                curve("ideal force sensor", &e.k_sensor, 1),
                curve(
                    "sampled sensor (K = 1 undamped, K > 1 diverges: not drawn)",
                    &e.k_sampled,
                    2,
                )
                .dashed(),
            ]),
        )
        .panel(
            Panel::new(
                "(b) F_E told exactly: reaching-phase multiplier",
                T,
                "λ [N] (chapter sign)",
            )
            .with_series(
                picks
                    .iter()
                    .filter_map(|&i| e.k_exact.get(i))
                    .enumerate()
                    .map(|(c, (k, r))| lambda_series(&format!("K = {k}"), r, 0, c)),
            ),
        )
}

/// The periodic quick-return (three crank turns, cutting force on the working stroke).
pub fn periodic_figure(e: &crate::fung_report::Extra) -> Figure {
    let m = iqv_models::quick_return::QuickReturn::default();
    let [a, b] = &e.periodic;
    let xc =
        |r: &crate::fung_cases::CaseRun<3, 2>| r.q.iter().map(|q| m.x_c(q)).collect::<Vec<f64>>();
    Figure::new(2, 2)
        .size(1200, 760)
        .title("Quick-return, periodic motion θ_d = π + 2π t (P = 20 N on the working stroke, [R])")
        .panel(
            Panel::new("(a) crank error", T, "θ − θ_d [rad]").with_series([
                s("told exactly", &a.t, a.e.clone(), 0),
                s("unaware", &b.t, b.e.clone(), 1).dashed(),
            ]),
        )
        .panel(
            Panel::new("(b) ram position x_C", T, "x_C [m]").with_series([
                s("told exactly", &a.t, xc(a), 0),
                s("unaware", &b.t, xc(b), 1).dashed(),
            ]),
        )
        .panel(
            Panel::new("(c) multipliers, told exactly (chapter sign)", T, "λ [N]").with_series([
                lambda_series("λ1", a, 0, 0),
                lambda_series("λ2", a, 1, 1).dashed(),
            ]),
        )
        .panel(Panel::new("(d) crank torque", T, "u_θ [N·m]").with_series([
            s("told exactly", &a.t, a.u.iter().map(|u| u[2]).collect(), 0),
            s("unaware", &b.t, b.u.iter().map(|u| u[2]).collect(), 1).dashed(),
        ]))
}

/// Writes the issue-16 figures into `out`.
pub fn extra_figures(out: &Path, e: &crate::fung_report::Extra) -> Result<Vec<PathBuf>, PlotError> {
    write_all(
        out,
        [
            ("fung_disturbances.svg", disturbance_figure(e)),
            ("fung_force_gain.svg", k_figure(e)),
            ("fung_quick_return_periodic.svg", periodic_figure(e)),
        ],
    )
}
