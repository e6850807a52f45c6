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
