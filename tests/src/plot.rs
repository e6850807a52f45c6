//! The figures of Herman's joint-space experiments ([`joint_space_figures`]), drawn with the
//! shared figure code of `iqv-plot` (re-exported here so the other figure modules keep their
//! paths).

use crate::herman::{self, Run};
pub use iqv_plot::{Figure, LineStyle, Panel, PlotError, Series, PALETTE};
use iqv_runtime::trajectory::Trajectory;
use std::path::{Path, PathBuf};

const T_LABEL: &str = "t [s]";

/// The error axis of Figs. 3(b), 3(c), 4(a), 4(b): "[−0.25, 0.05] rad" (iqv_theory.md §1, E4).
const E_LO: f64 = -0.25;
const E_HI: f64 = 0.05;

/// Series `prefix1..prefix3` of a run, coloured by joint.
fn joint_series(run: &Run, prefix: &str, legend: &str) -> Vec<Series> {
    (1..=3)
        .map(|i| {
            Series::new(
                format!("{legend}{i}"),
                run.log.t(),
                run.column(&format!("{prefix}{i}")),
            )
            .colour(i - 1)
        })
        .collect()
}

/// Torques of two runs overlaid: `a` solid, `b` dashed, same colour per joint.
fn torque_panel(title: &str, a: &Run, b: &Run) -> Panel {
    let mut p = Panel::new(title, T_LABEL, "τ [Nm]");
    for (run, dashed) in [(a, false), (b, true)] {
        for s in joint_series(run, "tau", "τ") {
            let s = Series {
                name: format!("{} {}", s.name, run.label),
                ..s
            };
            p = p.series(if dashed { s.dashed() } else { s });
        }
    }
    p
}

/// `ln` of a column, one series per run.
fn log_panel<'a>(
    title: &str,
    y_label: &str,
    runs: impl IntoIterator<Item = &'a Run>,
    y: impl Fn(&'a Run) -> &'a [f64],
) -> Panel {
    Panel::new(title, T_LABEL, y_label).log_y().with_series(
        runs.into_iter()
            .map(|r| Series::new(r.label, r.log.t(), y(r))),
    )
}

/// Fig. 3 of the chapter: the Yasukawa runs `[GVC, CL, CL (Λ=15)]` of [`herman::yasukawa`].
pub fn yasukawa_figure(yasukawa: &[Run; 3]) -> Figure {
    let [gvc, cl, _] = yasukawa;
    let traj = herman::trajectory();
    let t = gvc.log.t();
    let desired = Panel::new("(a) desired joint velocities", T_LABEL, "q̇d [rad/s]")
        .with_series((0..3).map(|i| {
            let s = Series::from_fn(format!("q̇d{}", i + 1), t, |t| traj.sample(t).qd[i]);
            // Joints 1 and 2 both move by −π: q̇d2 lies on q̇d1 and is dashed to show both.
            if i == 1 {
                s.dashed()
            } else {
                s
            }
        }))
        // iqv_theory.md §6.1: "Fig. 3(a)'s v_d axis spans ±6".
        .show_y(-6.0, 6.0);
    Figure::new(4, 2)
        .size(1200, 1360)
        .title("Fig. 3 — Yasukawa, joint space: GVC vs classical (CL)")
        .panel(desired)
        .panel(
            Panel::new(
                format!("(b) {}: tracking errors", gvc.label),
                T_LABEL,
                "e [rad]",
            )
            .with_series(joint_series(gvc, "e", "e"))
            .show_y(E_LO, E_HI),
        )
        .panel(
            Panel::new(
                format!("(c) {}: tracking errors", cl.label),
                T_LABEL,
                "e [rad]",
            )
            .with_series(joint_series(cl, "e", "e"))
            .show_y(E_LO, E_HI),
        )
        .panel(
            Panel::new(
                format!("(d) ln‖e‖: {} vs {}", gvc.label, cl.label),
                T_LABEL,
                "‖e‖ [rad]",
            )
            .log_y()
            .with_series([gvc, cl].map(|r| Series::new(r.label, r.log.t(), &r.err_norm)))
            // §1 E5: the top tick of Fig. 3(d) is ln‖e‖ = 0 (the bottom is not stated; the
            // lower end here is ‖e(0)‖ = 0.2·√3, a point of the data).
            .show_y(0.2 * 3f64.sqrt(), 1.0),
        )
        // §5 (Table 2 placeholder): the magnitudes seen in Fig. 3 are |Q| ≲ 200 Nm, N ≲ 10 kgm²,
        // K_peak ≈ 150 J (§1 E5).
        .panel(
            torque_panel(
                &format!(
                    "(e) torques: {} (solid) vs {} (dashed)",
                    gvc.label, cl.label
                ),
                gvc,
                cl,
            )
            .show_y(-200.0, 200.0),
        )
        .panel(
            Panel::new(
                format!("(f) {}: inertias N1..N3", gvc.label),
                T_LABEL,
                "N [kg·m²]",
            )
            .with_series(joint_series(gvc, "N", "N"))
            .show_y(0.0, 10.0),
        )
        .panel(
            Panel::new(
                format!("(g) {}: kinetic energies K1..K3", gvc.label),
                T_LABEL,
                "K [J]",
            )
            .with_series(joint_series(gvc, "K", "K"))
            .show_y(0.0, 150.0),
        )
        // §1 E5: "Fig. 3(h) runs from +10 down to −25" (ln K).
        .panel(
            log_panel("(h) ln K: total kinetic energy", "K [J]", yasukawa, |r| {
                r.column("T")
            })
            .show_y((-25f64).exp(), 10f64.exp()),
        )
}

/// Fig. 4 of the chapter: the DDArm runs `[NQV, CL]` of [`herman::ddarm`].
pub fn ddarm_figure(ddarm: &[Run; 2]) -> Figure {
    let [nqv, cl] = ddarm;
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Fig. 4 — DDArm, joint space: NQV vs classical (CL)")
        .panel(
            Panel::new(
                format!("(a) {}: tracking errors", nqv.label),
                T_LABEL,
                "e [rad]",
            )
            .with_series(joint_series(nqv, "e", "e"))
            .show_y(E_LO, E_HI),
        )
        .panel(
            Panel::new(
                format!("(b) {}: tracking errors", cl.label),
                T_LABEL,
                "e [rad]",
            )
            .with_series(joint_series(cl, "e", "e"))
            .show_y(E_LO, E_HI),
        )
        // (c)–(f): iqv_theory.md states no range for them.
        .panel(torque_panel(
            &format!(
                "(c) torques: {} (solid) vs {} (dashed)",
                nqv.label, cl.label
            ),
            nqv,
            cl,
        ))
        .panel(
            Panel::new(
                format!("(d) {}: inertias D1..D3", nqv.label),
                T_LABEL,
                "D [kg·m²]",
            )
            .with_series(joint_series(nqv, "D", "D")),
        )
        .panel(
            Panel::new(
                format!("(e) {}: kinetic energies K1..K3", nqv.label),
                T_LABEL,
                "K [J]",
            )
            .with_series(joint_series(nqv, "K", "K")),
        )
        .panel(log_panel(
            "(f) ln K: total kinetic energy",
            "K [J]",
            ddarm,
            |r| r.column("T"),
        ))
}

/// Writes `fig3_yasukawa.svg` and `fig4_ddarm.svg` into `out_dir` (which must exist) and
/// returns their paths.
///
/// # Errors
/// A drawing or I/O error.
pub fn joint_space_figures(
    out_dir: &Path,
    yasukawa: &[Run; 3],
    ddarm: &[Run; 2],
) -> Result<Vec<PathBuf>, PlotError> {
    let figures = [
        ("fig3_yasukawa.svg", yasukawa_figure(yasukawa)),
        ("fig4_ddarm.svg", ddarm_figure(ddarm)),
    ];
    let mut written = Vec::with_capacity(figures.len());
    for (name, fig) in figures {
        let path = out_dir.join(name);
        fig.write_svg(&path)?;
        written.push(path);
    }
    Ok(written)
}
