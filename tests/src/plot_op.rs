//! Paper-style figures of the operational-space experiments (Herman's Figs. 6, 7 and 8), with
//! the paper's panel order and letters.

use crate::herman_op::OpRun;
use crate::plot::{Figure, Panel, PlotError, Series};
use std::path::{Path, PathBuf};

const T: &str = "t [s]";

fn cols(run: &OpRun, names: &[(&str, &str)]) -> Vec<Series> {
    names
        .iter()
        .enumerate()
        .map(|(i, (col, legend))| Series::new(*legend, run.log.t(), run.column(col)).colour(i))
        .collect()
}

fn overlay(runs: &[&OpRun], col: &str) -> Vec<Series> {
    runs.iter()
        .enumerate()
        .map(|(i, r)| Series::new(r.label, r.log.t(), r.column(col)).colour(i))
        .collect()
}

const POS: [(&str, &str); 3] = [("ex1", "e_px"), ("ex2", "e_py"), ("ex3", "e_pz")];
const ORI: [(&str, &str); 2] = [("ex4", "e_oφ"), ("ex5", "e_oϑ")];

/// The GVC (55) torques start with a spike that decays within ≈ 0.05 s (−9000 N·m at t = 0
/// in the inertia-weighted run); the torque axes are fitted past it and the spike is noted.
const SPIKE: f64 = 0.05;

fn errors(run: &OpRun, letter: char, what: &str) -> Panel {
    let (names, y): (&[(&str, &str)], &str) = if what == "position" {
        (&POS, "e_p [m]")
    } else {
        (&ORI, "e_o [rad]")
    };
    Panel::new(format!("({letter}) {}: {what} errors", run.label), T, y)
        .with_series(cols(run, names))
}

fn torque_panel(run: &OpRun, letter: char) -> Panel {
    let series = (1..=3).map(|i| {
        Series::new(format!("Q{i}"), run.log.t(), run.column(&format!("tau{i}"))).colour(i - 1)
    });
    Panel::new(
        format!("({letter}) {}: joint torques", run.label),
        T,
        "Q [N·m]",
    )
    .with_series(series)
    .y_fit_after(SPIKE)
}

/// Fig. 6, panels (a)–(i) as in the paper: GVC (inertia-weighted R2) errors, CL errors, the
/// three log comparisons (with R1 too), GVC torques, CL torques.
pub fn gvc_figure(runs: &[OpRun; 3]) -> Figure {
    let [r1, r2, cl] = runs;
    // CL before R1: where R1 lies on CL it is drawn dashed on top and a note says so.
    let cmp = [r2, cl, r1];
    Figure::new(3, 3)
        .size(1500, 1080)
        .title("Fig. 6 — heavy Yasukawa, operational space: GVC (55) vs classical (50)")
        .panel(errors(r2, 'a', "position"))
        // The paper's Fig. 6(b) axis reaches −0.4 rad (e_oϑ(0) = −0.4).
        .panel(errors(r2, 'b', "orientation").show_y(-0.4, 0.0))
        .panel(errors(cl, 'c', "position"))
        .panel(errors(cl, 'd', "orientation").show_y(-0.4, 0.0))
        .panel(
            Panel::new("(e) ln K: kinetic energy", T, "K [J]")
                .with_series(overlay(&cmp, "T"))
                .log_y(),
        )
        .panel(
            Panel::new("(f) ln‖e_p‖", T, "‖e_p‖ [m]")
                .with_series(overlay(&cmp, "ep_norm"))
                .log_y(),
        )
        .panel(
            Panel::new("(g) ln‖e_o‖", T, "‖e_o‖ [rad]")
                .with_series(overlay(&cmp, "eo_norm"))
                .log_y(),
        )
        // The paper's GVC Q3 axis reaches ≈ 600 N·m; its CL torques stay within ±200 N·m.
        .panel(torque_panel(r2, 'h').show_y(0.0, 600.0))
        .panel(torque_panel(cl, 'i').show_y(-200.0, 200.0))
}

/// Fig. 7, panels (a)–(f) as in the paper: NGVC and CL position and orientation errors, and
/// each law's joint torques.
pub fn ngvc_figure(runs: &[OpRun; 2]) -> Figure {
    let [ng, cl] = runs;
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Fig. 7 — heavy Yasukawa, operational space: NGVC (59) vs classical (50)")
        .panel(errors(ng, 'a', "position"))
        .panel(errors(ng, 'b', "orientation"))
        .panel(errors(cl, 'c', "position"))
        .panel(errors(cl, 'd', "orientation"))
        .panel(torque_panel(ng, 'e'))
        .panel(torque_panel(cl, 'f'))
}

/// Fig. 8, panels (a)–(d) as in the paper: the diagonal and the other entries of Φ, the
/// kinetic energy of each quasi-velocity, and ln K of NGVC against CL.
pub fn ngvc_phi_figure(runs: &[OpRun; 2]) -> Figure {
    let [ng, cl] = runs;
    Figure::new(2, 2)
        .size(1200, 760)
        .title(
            "Fig. 8 — heavy Yasukawa, NGVC (59): Φ, kinetic energies, ln K against classical (50)",
        )
        // The paper's ranges: diagonal ≈ 0–4, the others ≈ −0.2…0.8, K peak ≈ 140 J.
        .panel(
            Panel::new("(a) NGVC: diagonal of Φ", T, "Φ_kk [√kg·m]")
                .with_series(cols(
                    ng,
                    &[("Phi11", "Φ11"), ("Phi22", "Φ22"), ("Phi33", "Φ33")],
                ))
                .show_y(0.0, 4.0),
        )
        .panel(
            Panel::new("(b) NGVC: other entries of Φ", T, "Φ_jk [√kg·m]")
                .with_series(cols(
                    ng,
                    &[("Phi12", "Φ12"), ("Phi13", "Φ13"), ("Phi23", "Φ23")],
                ))
                .show_y(-0.2, 0.8),
        )
        .panel(
            Panel::new("(c) NGVC: K1..K3 of the quasi-velocities", T, "K [J]")
                .with_series(cols(ng, &[("K1", "K1"), ("K2", "K2"), ("K3", "K3")]))
                .show_y(0.0, 140.0),
        )
        .panel(
            Panel::new("(d) ln K: NGVC vs CL", T, "K [J]")
                .with_series(overlay(&[ng, cl], "T"))
                .log_y(),
        )
}

/// Writes `fig6_yasukawa_op.svg`, `fig7_yasukawa_op.svg` and `fig8_yasukawa_op.svg`.
///
/// # Errors
/// A drawing or I/O error.
pub fn figures(out: &Path, gvc: &[OpRun; 3], ngvc: &[OpRun; 2]) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for (name, fig) in [
        ("fig6_yasukawa_op.svg", gvc_figure(gvc)),
        ("fig7_yasukawa_op.svg", ngvc_figure(ngvc)),
        ("fig8_yasukawa_op.svg", ngvc_phi_figure(ngvc)),
    ] {
        let path = out.join(name);
        fig.write_svg(&path)?;
        written.push(path);
    }
    Ok(written)
}
