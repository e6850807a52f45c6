//! Paper-style figures of the observer-based contact experiment (Šabanović & Uzunović, Figs.
//! 1–6 of their planar example): the tip path with the obstacle, x and y against their
//! references, and the x-force against its reference, contact phases shaded.

use crate::plot::{Figure, Panel, PlotError, Series};
use crate::sabanovic::{ContactRun, ContactSetup, Law, TaskRun};
use std::path::{Path, PathBuf};

const T: &str = "t [s]";

fn col(v: &[[f64; 2]], i: usize) -> Vec<f64> {
    v.iter().map(|p| p[i]).collect()
}

/// One law's run: path, x, y and the x-force (figures 1–3 for law (i), 4–6 for law (ii)).
pub fn contact_figure(setup: &ContactSetup, run: &ContactRun, law: Law, regime: &str) -> Figure {
    let t = &run.t;
    let shade = run.contact_intervals();
    let o = &setup.obstacle;
    let angles: Vec<f64> = (0..=180)
        .map(|k| f64::from(k) * std::f64::consts::TAU / 180.0)
        .collect();
    let circle_x: Vec<f64> = angles
        .iter()
        .map(|a| o.centre[0] + o.radius * a.cos())
        .collect();
    let circle_y: Vec<f64> = angles
        .iter()
        .map(|a| o.centre[1] + o.radius * a.sin())
        .collect();
    let lambda_ref = vec![setup.force_ref; t.len()];
    Figure::new(2, 2)
        .size(1200, 800)
        .title(format!("{} — {regime}; contact phases shaded", law.label()))
        .panel(
            Panel::new("(a) tip path and obstacle", "x [m]", "y [m]")
                .equal_aspect()
                .with_series([
                    Series::new("obstacle", &circle_x, &circle_y).colour(3),
                    Series::new("reference", &col(&run.x_ref, 0), &col(&run.x_ref, 1))
                        .colour(1)
                        .dashed(),
                    Series::new("tip", &col(&run.x, 0), &col(&run.x, 1)).colour(0),
                ]),
        )
        .panel(
            Panel::new("(b) x position", T, "x [m]")
                .shade(shade.clone())
                .with_series([
                    Series::new("x", t, &col(&run.x, 0)).colour(0),
                    Series::new("x_ref", t, &col(&run.x_ref, 0))
                        .colour(1)
                        .dashed(),
                ]),
        )
        .panel(
            Panel::new("(c) y position", T, "y [m]")
                .shade(shade.clone())
                .with_series([
                    Series::new("y", t, &col(&run.x, 1)).colour(0),
                    Series::new("y_ref", t, &col(&run.x_ref, 1))
                        .colour(1)
                        .dashed(),
                ]),
        )
        .panel(
            Panel::new("(d) x-force on the obstacle", T, "λ_x [N]")
                .shade(shade)
                .with_series([
                    Series::new("λ_x", t, &col(&run.lambda, 0)).colour(0),
                    Series::new("λ_ref", t, &lambda_ref).colour(1).dashed(),
                ]),
        )
}

/// The force task and the hybrid task: force against reference and the sliding variables.
pub fn task_figure(force: &TaskRun, hybrid: &TaskRun) -> Figure {
    let sig = |r: &TaskRun, i: usize| -> Vec<f64> { r.sigma.iter().map(|s| s[i]).collect() };
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Force task (26)–(27) and hybrid task (28)–(31) on the obstacle (plant heavier than nominal, joint friction)")
        .panel(Panel::new("(a) force task: normal force", T, "λ [N]").with_series([
            Series::new("λ", &force.t, &force.force).colour(0),
            Series::new("λ_ref", &force.t, &force.force_ref).colour(1).dashed(),
        ]))
        .panel(Panel::new("(b) force task: σ_λ = (λ − λ_ref)/D_e", T, "σ [m/s]").with_series([
            Series::new("σ_λ", &force.t, &sig(force, 0)).colour(0),
        ]))
        .panel(Panel::new("(c) hybrid: y tracking", T, "y [m]").with_series([
            Series::new("y", &hybrid.t, &col(&hybrid.x, 1)).colour(0),
            Series::new("y_ref", &hybrid.t, &col(&hybrid.x_ref, 1)).colour(1).dashed(),
        ]))
        .panel(Panel::new("(d) hybrid: sliding variables", T, "σ [m/s]").with_series([
            Series::new("σ_x (y row)", &hybrid.t, &sig(hybrid, 0)).colour(0),
            Series::new("σ_λf (x row)", &hybrid.t, &sig(hybrid, 1)).colour(1),
        ]))
        .panel(Panel::new("(e) hybrid: x force", T, "λ_x [N]").with_series([
            Series::new("λ_x", &hybrid.t, &hybrid.force).colour(2),
        ]))
}

/// Writes the figures into `out`: the compliant and the stiff obstacle under both laws, and
/// the force/hybrid tasks.
pub fn figures(
    out: &Path,
    runs: &[(&str, &ContactSetup, Law, &ContactRun)],
    force: &TaskRun,
    hybrid: &TaskRun,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut paths = Vec::new();
    for (regime, setup, law, run) in runs {
        let tag = match law {
            Law::Observer => "i",
            Law::Classical => "ii",
        };
        let slug: String = regime
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric())
            .collect();
        let p = out.join(format!("contact_{slug}_{tag}.svg"));
        contact_figure(setup, run, *law, regime).write_svg(&p)?;
        paths.push(p);
    }
    let p = out.join("force_hybrid_tasks.svg");
    task_figure(force, hybrid).write_svg(&p)?;
    paths.push(p);
    Ok(paths)
}
