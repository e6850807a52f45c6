//! Paper-style figures of Fung & Chang's experiments (Figs. 5–11).

use crate::fung::{FungRun, MechRun};
use crate::plot::{Figure, Panel, PlotError, Series};
use std::path::{Path, PathBuf};

const T: &str = "t [s]";

fn s(name: &str, t: &[f64], y: Vec<f64>, colour: usize) -> Series {
    Series::new(name, t, &y).colour(colour)
}

/// Figs. 5–6: the slider-crank.
pub fn slider_crank_figure(r: &FungRun) -> Figure {
    let t = &r.t;
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Figs. 5–6 — slider-crank, force/motion SMC (standard sign; λ and f in the chapter's sign)")
        .panel(Panel::new("(a) angles", T, "θ, φ [rad]").with_series([s("θ", t, r.theta.clone(), 0), s("φ", t, r.phi.clone(), 1)]))
        .panel(Panel::new("(b) slider position x_B (+ lp)", T, "x_B [m]").with_series([s("x_B", t, r.x_b.clone(), 0)]))
        .panel(Panel::new("(c) generalized forces", T, "u [N·m]").with_series([s("u_θ (crank) [N·m]", t, r.u.iter().map(|u| u[1]).collect(), 0), s("u_φ [N·m]", t, r.u.iter().map(|u| u[0]).collect(), 1)]))
        .panel(Panel::new("(d) sliding surface s1", T, "s1 [rad/s]").with_series([s("s1", t, r.s1.clone(), 0)]))
        .panel(Panel::new("(e) multiplier λ (chapter sign)", T, "λ [N]").with_series([s("λ", t, r.lambda_plant.iter().map(|l| -l).collect(), 0)]))
        .panel(Panel::new("(f) constraint forces", T, "f [N]").with_series([s("f1", t, r.f.iter().map(|f| f[0]).collect(), 0), s("f2", t, r.f.iter().map(|f| f[1]).collect(), 1)]))
}

fn coords<const N: usize, const K: usize>(r: &MechRun<N, K>, names: &[&str]) -> Vec<Series> {
    names
        .iter()
        .enumerate()
        .map(|(i, n)| s(n, &r.t, r.coordinate(i), i))
        .collect()
}

/// Figs. 7–8: the quick-return mechanism.
pub fn quick_return_figure(r: &MechRun<3, 2>, x_c: Vec<f64>) -> Figure {
    let t = &r.t;
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Figs. 7–8 — quick-return, force/motion SMC (reconstructed parameters)")
        .panel(
            Panel::new("(a) angles", T, "φ, β, θ [rad]").with_series(coords(r, &["φ", "β", "θ"])),
        )
        .panel(Panel::new("(b) ram position x_C", T, "x_C [m]").with_series([s("x_C", t, x_c, 0)]))
        .panel(
            Panel::new("(c) crank torque", T, "u_θ [N·m]").with_series([s(
                "u_θ",
                t,
                r.u.iter().map(|u| u[2]).collect(),
                0,
            )]),
        )
        .panel(
            Panel::new("(d) sliding surface s1", T, "s1 [rad/s]").with_series([s(
                "s1",
                t,
                r.s1.clone(),
                0,
            )]),
        )
        .panel(
            Panel::new("(e) multipliers (chapter sign)", T, "λ [N]").with_series([
                s("λ1", t, r.lambda_plant.iter().map(|l| -l[0]).collect(), 0),
                s("λ2", t, r.lambda_plant.iter().map(|l| -l[1]).collect(), 1),
            ]),
        )
        .panel(
            Panel::new("(f) rocker generalized force", T, "u_φ [N·m]").with_series([s(
                "u_φ",
                t,
                r.u.iter().map(|u| u[0]).collect(),
                0,
            )]),
        )
}

/// Figs. 9–11: the toggle mechanism with and without joint friction.
pub fn toggle_figure(runs: &[MechRun<3, 2>; 2], x_b: [Vec<f64>; 2]) -> Figure {
    let [a, b] = runs;
    let t = &a.t;
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Figs. 9–11 — toggle, force/motion SMC, without and with joint friction (reconstructed)")
        .panel(Panel::new("(a) angles (no friction)", T, "θ [rad]").with_series(coords(a, &["θ5", "θ2", "θ1"])))
        .panel(Panel::new("(b) slider position x_B", T, "x_B [m]").with_series([s("no friction", t, x_b[0].clone(), 0), s("with friction", &b.t, x_b[1].clone(), 1).dashed()]))
        .panel(Panel::new("(c) crank torque", T, "u_θ1 [N·m]").with_series([s("no friction", t, a.u.iter().map(|u| u[2]).collect(), 0), s("with friction", &b.t, b.u.iter().map(|u| u[2]).collect(), 1).dashed()]))
        .panel(Panel::new("(d) sliding surface s1", T, "s1 [rad/s]").with_series([s("no friction", t, a.s1.clone(), 0), s("with friction", &b.t, b.s1.clone(), 1).dashed()]))
        .panel(Panel::new("(e) multipliers (chapter sign)", T, "λ [N]").with_series([s("λ1", t, a.lambda_plant.iter().map(|l| -l[0]).collect(), 0), s("λ2", t, a.lambda_plant.iter().map(|l| -l[1]).collect(), 1)]))
        .panel(Panel::new("(f) torque difference (friction − none)", T, "Δu_θ1 [N·m]").with_series([s("Δu", t, a.u.iter().zip(&b.u).map(|(x, y)| y[2] - x[2]).collect(), 0)]))
}

/// Writes the three figures into `out`.
pub fn figures(
    out: &Path,
    slider: &FungRun,
    qr: &MechRun<3, 2>,
    qr_xc: Vec<f64>,
    toggle: &[MechRun<3, 2>; 2],
    toggle_xb: [Vec<f64>; 2],
) -> Result<Vec<PathBuf>, PlotError> {
    let paths = [
        out.join("fig5_6_slider_crank.svg"),
        out.join("fig7_8_quick_return.svg"),
        out.join("fig9_11_toggle.svg"),
    ];
    slider_crank_figure(slider).write_svg(&paths[0])?;
    quick_return_figure(qr, qr_xc).write_svg(&paths[1])?;
    toggle_figure(toggle, toggle_xb).write_svg(&paths[2])?;
    Ok(paths.to_vec())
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

fn forces<const N: usize, const K: usize, M: iqv_runtime::Constraints<N, K>>(
    m: &M,
    r: &MechRun<N, K>,
) -> Vec<iqv_runtime::nalgebra::SVector<f64, N>> {
    crate::fung_experiments::constraint_forces(m, &r.q, &r.lambda_plant)
}

/// Fig. 8(b–d): the quick-return's constraint forces f1–f3.
pub fn quick_return_forces_figure(r: &MechRun<3, 2>) -> Figure {
    let f = forces(&iqv_models::quick_return::QuickReturn::default(), r);
    let col = |i: usize| f.iter().map(|f| f[i]).collect::<Vec<f64>>();
    Figure::new(3, 1)
        .size(800, 900)
        .title("Fig. 8(b–d) — quick-return constraint forces f = Φ_Qᵀλ (plant λ, chapter sign)")
        .panel(Panel::new("(b) f1 (on φ)", T, "f1 [N·m]").with_series([s("f1", &r.t, col(0), 0)]))
        .panel(Panel::new("(c) f2 (on β)", T, "f2 [N·m]").with_series([s("f2", &r.t, col(1), 0)]))
        .panel(Panel::new("(d) f3 (on θ)", T, "f3 [N·m]").with_series([s("f3", &r.t, col(2), 0)]))
}

/// Figs. 9, 10(b), 11(b–d): the toggle's angles with and without friction side by side, x_C,
/// and the constraint forces f1–f3 (friction dashed).
pub fn toggle_more_figure(runs: &[MechRun<3, 2>; 2]) -> Figure {
    let m = iqv_models::toggle::Toggle::default();
    let [a, b] = runs;
    let fa = forces(&m, a);
    let fb = forces(&m, b);
    let col = |f: &[iqv_runtime::nalgebra::SVector<f64, 3>], i: usize| {
        f.iter().map(|f| f[i]).collect::<Vec<f64>>()
    };
    let pair = |i: usize| {
        [
            s("no friction", &a.t, col(&fa, i), 0),
            s("with friction", &b.t, col(&fb, i), 1).dashed(),
        ]
    };
    let xc = |r: &MechRun<3, 2>| r.q.iter().map(|q| m.x_c(q)).collect::<Vec<f64>>();
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Figs. 9, 10(b), 11(b–d) — toggle without and with friction (reconstructed; friction told to the controller, as F9)")
        .panel(Panel::new("(a) angles, no friction", T, "angle [rad]").with_series(coords(a, &["θ5", "θ2", "θ1"])))
        .panel(Panel::new("(b) angles, with friction", T, "angle [rad]").with_series(coords(b, &["θ5", "θ2", "θ1"])))
        .panel(Panel::new("(c) Fig. 10(b): slider position x_C", T, "x_C [m]").with_series([s("no friction", &a.t, xc(a), 0), s("with friction", &b.t, xc(b), 1).dashed()]))
        .panel(Panel::new("(d) Fig. 11(b): f1 (on θ5)", T, "f1 [N·m]").with_series(pair(0)))
        .panel(Panel::new("(e) Fig. 11(c): f2 (on θ2)", T, "f2 [N·m]").with_series(pair(1)))
        .panel(Panel::new("(f) Fig. 11(d): f3 (on θ1)", T, "f3 [N·m]").with_series(pair(2)))
}

/// Writes the issue-16 figures into `out`.
pub fn extra_figures(
    out: &Path,
    qr: &MechRun<3, 2>,
    toggle: &[MechRun<3, 2>; 2],
    e: &crate::fung_report::Extra,
) -> Result<Vec<PathBuf>, PlotError> {
    let figs = [
        ("fung_disturbances.svg", disturbance_figure(e)),
        ("fung_force_gain.svg", k_figure(e)),
        ("fung_quick_return_periodic.svg", periodic_figure(e)),
        (
            "fig8bcd_quick_return_forces.svg",
            quick_return_forces_figure(qr),
        ),
        ("fig9_10b_11_toggle_more.svg", toggle_more_figure(toggle)),
    ];
    let mut paths = Vec::new();
    for (name, fig) in figs {
        let p = out.join(name);
        fig.write_svg(&p)?;
        paths.push(p);
    }
    Ok(paths)
}
