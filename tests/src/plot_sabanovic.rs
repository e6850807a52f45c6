//! Paper-style figures of the observer-based contact experiment (Šabanović & Uzunović, Figs.
//! 1–6 of their planar example): the tip path with the obstacle, x and y against their
//! references, and the x- and y-forces, contact phases shaded; the functional-relationship task
//! (13) and the disturbance-observer comparison.

use crate::plot::{Figure, Panel, PlotError, Series};
use crate::sabanovic::{ContactRun, ContactSetup, Law, TaskRun};
use crate::sabanovic_dob::{DobRun, DobSetup, Estimator};
use crate::sabanovic_functional::{FunctionalRun, FunctionalSetup};
use std::path::{Path, PathBuf};

const T: &str = "t [s]";

fn col(v: &[[f64; 2]], i: usize) -> Vec<f64> {
    v.iter().map(|p| p[i]).collect()
}

/// One law's run in the paper's arrangement (Figs. 1–3 for law (i), 4–6 for law (ii)): (a) the
/// tip path with the obstacle (Fig. 1/4), (b) the sliding variables, then the x column (Fig.
/// 2/5: (c) position, (e) force) and the y column (Fig. 3/6: (d) position, (f) force). `x_e`,
/// `y_e` are the obstacle point closest to the tip, as in the paper.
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
    // The closest obstacle point c + R (x − c)/‖x − c‖.
    let closest = |i: usize| -> Vec<f64> {
        run.x
            .iter()
            .map(|p| {
                let d = [p[0] - o.centre[0], p[1] - o.centre[1]];
                let n = (d[0] * d[0] + d[1] * d[1]).sqrt().max(1e-12);
                o.centre[i] + o.radius * d[i] / n
            })
            .collect()
    };
    let lambda_ref = vec![setup.force_ref; t.len()];
    Figure::new(3, 2)
        .size(1200, 1100)
        .title(format!("{} — {regime}; contact phases shaded", law.label()))
        .panel(
            Panel::new("(a) tip path and obstacle (Fig. 1/4)", "x [m]", "y [m]")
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
            Panel::new("(b) sliding variables σ_xλ", T, "σ [m/s]")
                .shade(shade.clone())
                .with_series([
                    Series::new("σ_x", t, &col(&run.sigma, 0)).colour(0),
                    Series::new("σ_y", t, &col(&run.sigma, 1))
                        .colour(1)
                        .dashed(),
                ]),
        )
        .panel(
            Panel::new("(c) x position (Fig. 2/5)", T, "x [m]")
                .shade(shade.clone())
                .with_series([
                    Series::new("x", t, &col(&run.x, 0)).colour(0),
                    Series::new("x_ref", t, &col(&run.x_ref, 0))
                        .colour(1)
                        .dashed(),
                    Series::new("x_e", t, &closest(0)).colour(3).dashed(),
                ]),
        )
        .panel(
            Panel::new("(d) y position (Fig. 3/6)", T, "y [m]")
                .shade(shade.clone())
                .with_series([
                    Series::new("y", t, &col(&run.x, 1)).colour(0),
                    Series::new("y_ref", t, &col(&run.x_ref, 1))
                        .colour(1)
                        .dashed(),
                    Series::new("y_e", t, &closest(1)).colour(3).dashed(),
                ]),
        )
        .panel(
            Panel::new("(e) x-force on the obstacle (Fig. 2/5)", T, "λ_x [N]")
                .shade(shade.clone())
                .with_series([
                    Series::new("λ_x", t, &col(&run.lambda, 0)).colour(0),
                    Series::new("λ_ref", t, &lambda_ref).colour(1).dashed(),
                ]),
        )
        .panel(
            Panel::new(
                "(f) y-force on the obstacle (Fig. 3/6; no y reference)",
                T,
                "λ_y [N]",
            )
            .shade(shade)
            .series(Series::new("λ_y", t, &col(&run.lambda, 1)).colour(0)),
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

/// The functional-relationship task (13): the two devices, the relation error `ξ1` and the
/// rotary tracking error `ξ2`, the torques.
pub fn functional_figure(setup: &FunctionalSetup, run: &FunctionalRun) -> Figure {
    let t = &run.t;
    let cam: Vec<f64> = run.q.iter().map(|q| setup.radius * q[0].sin()).collect();
    let mm = |v: Vec<f64>| -> Vec<f64> { v.iter().map(|x| 1e3 * x).collect() };
    let step = [(setup.t_step, setup.t_end)];
    // (c), (d) from 0.5 s, the window of S7's bands (the start-up transient hides them).
    let from = run.t.iter().position(|t| *t >= 0.5).unwrap_or(0);
    let tail = |v: Vec<f64>| -> Vec<f64> { v[from.min(v.len())..].to_vec() };
    let tt = &t[from.min(t.len())..];
    Figure::new(2, 2)
        .size(1200, 760)
        .title("Functional relationship (13): slider q2 held on r sin q1 while q1 follows θ_ref (step load shaded)")
        .panel(Panel::new("(a) rotary device", T, "q1 [rad]").with_series([
            Series::new("q1", t, &col(&run.q, 0)).colour(0),
            Series::from_fn("θ_ref", t, |t| setup.theta_ref(t).0).colour(1).dashed(),
        ]))
        .panel(Panel::new("(b) linear device", T, "q2 [mm]").shade(step).with_series([
            Series::new("q2", t, &mm(col(&run.q, 1))).colour(0),
            Series::new("r sin q1", t, &mm(cam)).colour(1).dashed(),
        ]))
        .panel(
            Panel::new("(c) relation error ξ1 = q2 − r sin q1, from 0.5 s", T, "ξ1 [mm]")
                .shade(step)
                .series(Series::new("ξ1", tt, &tail(mm(col(&run.xi, 0))))),
        )
        .panel(
            Panel::new("(d) rotary error ξ2 = q1 − θ_ref, from 0.5 s", T, "ξ2 [mrad]")
                .shade(step)
                .series(Series::new("ξ2", tt, &tail(mm(col(&run.xi, 1))))),
        )
}

/// The DOB comparison: tracking error of the three controllers (full run and the step's
/// window) and their y task forces.
pub fn dob_figure(setup: &DobSetup, runs: &[DobRun]) -> Figure {
    let step = [(setup.t_step, setup.t_end)];
    let err = |r: &DobRun| -> Vec<f64> { r.error.iter().map(|e| 1e3 * e).collect() };
    let fy = |r: &DobRun| -> Vec<f64> { r.force.iter().map(|f| f[1]).collect() };
    let mut a = Panel::new("(a) tracking error, all three", T, "‖e‖ [mm]").shade(step);
    // (b) from 0.5 s: the start-up transient would hide the EC/DOB difference.
    let mut b = Panel::new("(b) tracking error, EC vs DOB, from 0.5 s", T, "‖e‖ [mm]").shade(step);
    let mut c = Panel::new("(c) y task force", T, "f_y [N]").shade(step);
    for (i, (which, r)) in Estimator::ALL.iter().zip(runs).enumerate() {
        let s = Series::new(which.label(), &r.t, &err(r)).colour(i);
        let s = if i == 1 { s.dashed() } else { s };
        a = a.series(s.clone());
        if i < 2 {
            let from = r.t.iter().position(|t| *t >= 0.5).unwrap_or(0);
            let e = err(r);
            let z = Series::new(which.label(), &r.t[from..], &e[from..]).colour(i);
            b = b.series(if i == 1 { z.dashed() } else { z });
            let f = Series::new(which.label(), &r.t, &fy(r)).colour(i);
            c = c.series(if i == 1 { f.dashed() } else { f });
        }
    }
    Figure::new(2, 2)
        .size(1200, 760)
        .title("Disturbance observer vs equivalent-control observer: tip circle (1 s period), 5 N step force from 1.5 s (shaded)")
        .panel(a)
        .panel(b)
        .panel(c)
}

/// Writes `functional.svg` and `dob_vs_ec.svg` into `out`.
///
/// # Errors
/// A drawing or I/O error.
pub fn more_figures(
    out: &Path,
    functional: &FunctionalSetup,
    run: &FunctionalRun,
    dob: &DobSetup,
    dob_runs: &[DobRun],
) -> Result<Vec<PathBuf>, PlotError> {
    let mut paths = Vec::new();
    for (name, fig) in [
        ("functional.svg", functional_figure(functional, run)),
        ("dob_vs_ec.svg", dob_figure(dob, dob_runs)),
    ] {
        let p = out.join(name);
        fig.write_svg(&p)?;
        paths.push(p);
    }
    Ok(paths)
}
