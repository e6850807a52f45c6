//! The Herman figures and panels `plot.rs` / `plot_op.rs` lack (issue 16): Fig. 2 (DDArm, GVC vs
//! CL), θ_d in Fig. 3(a), the total kinetic energy next to the K_k of Figs. 3(g), 4(e), 8(c),
//! Fig. 5 (the desired operational-space motion), Fig. 7–8 in the paper's panel order with the
//! orientation-error components (7(b, d)), and the CL k_D sweep of p. 275. Drawn with the shared
//! figure API; the base Figs. 3 and 4 come from [`crate::plot`] and get panels added here.

use crate::herman::{self, Run};
use crate::herman_kd::Sweep;
use crate::herman_op::{self, OpRun};
use crate::plot::{Figure, Panel, PlotError, Series};
use iqv_runtime::trajectory::Trajectory;
use std::path::{Path, PathBuf};

const T: &str = "t [s]";

/// Series `prefix1..prefix3` of a run, coloured by joint.
fn joints(run: &Run, prefix: &str, legend: &str) -> Vec<Series> {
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

/// The total kinetic energy `K` (column `T`), black-ish (palette colour 3), dashed so a K_k
/// that carries nearly all of it stays visible under it.
pub fn total_energy(t: &[f64], k: &[f64]) -> Series {
    Series::new("K (total)", t, k).colour(3).dashed()
}

/// Desired joint positions θ_d of the §6.1 quintic on the grid `t`.
pub fn desired_positions(t: &[f64]) -> Panel {
    let traj = herman::trajectory();
    Panel::new("(a) desired joint positions θd", T, "θd [rad]").with_series(
        (0..3)
            .map(|i| Series::from_fn(format!("θd{}", i + 1), t, |t| traj.sample(t).q[i]).colour(i)),
    )
}

fn desired_velocities(t: &[f64]) -> Panel {
    let traj = herman::trajectory();
    Panel::new("(a) desired joint velocities", T, "q̇d [rad/s]").with_series((0..3).map(|i| {
        let s = Series::from_fn(format!("q̇d{}", i + 1), t, |t| traj.sample(t).qd[i]).colour(i);
        // q̇d2 = q̇d1 (both joints move by −π): dashed so both show.
        if i == 1 {
            s.dashed()
        } else {
            s
        }
    }))
}

/// Adds `s` to the first panel whose title starts with `letter` (e.g. "(g)"); appends a panel
/// (growing the grid) if there is none, so the series is never dropped.
fn add_to_panel(mut fig: Figure, letter: &str, title: &str, y: &str, s: Series) -> Figure {
    if let Some(p) = fig.panels.iter_mut().find(|p| p.title.starts_with(letter)) {
        p.series.push(s);
        p.title = format!("{} + total K (dashed)", p.title);
        return fig;
    }
    grow(fig, Panel::new(format!("{letter} {title}"), T, y).series(s))
}

/// Appends a panel, adding a row when the grid is full.
fn grow(mut fig: Figure, p: Panel) -> Figure {
    if fig.panels.len() >= fig.rows * fig.cols {
        let per_row = fig.size.1 / u32::try_from(fig.rows.max(1)).unwrap_or(1);
        fig.rows += 1;
        fig.size.1 += per_row;
    }
    fig.panels.push(p);
    fig
}

/// Fig. 3 of [`crate::plot::yasukawa_figure`] with θ_d as its own first panel (one unit per
/// axis; the paper draws θ_d and v_d in one panel) and the total K in (g).
pub fn yasukawa_figure(yas: &[Run; 3]) -> Figure {
    let mut fig = crate::plot::yasukawa_figure(yas);
    let gvc = &yas[0];
    fig.panels.insert(0, desired_positions(gvc.log.t()));
    // The paper's (a) holds θ_d and q̇_d: here they are (a) and (a′), so no letter repeats.
    if let Some(p) = fig.panels.get_mut(1) {
        if let Some(rest) = p.title.strip_prefix("(a) ") {
            p.title = format!("(a′) {rest}");
        }
    }
    let per_row = fig.size.1 / u32::try_from(fig.rows.max(1)).unwrap_or(1);
    fig.rows += 1;
    fig.size.1 += per_row;
    add_to_panel(
        fig,
        "(g)",
        "kinetic energy",
        "K [J]",
        total_energy(gvc.log.t(), gvc.column("T")),
    )
}

/// Fig. 4 of [`crate::plot::ddarm_figure`] with the total K in (e).
pub fn ddarm_figure(dd: &[Run; 2]) -> Figure {
    let nqv = &dd[0];
    add_to_panel(
        crate::plot::ddarm_figure(dd),
        "(e)",
        "kinetic energy",
        "K [J]",
        total_energy(nqv.log.t(), nqv.column("T")),
    )
}

fn torque_panel(title: String, run: &Run) -> Panel {
    Panel::new(title, T, "τ [N·m]").with_series(joints(run, "tau", "τ"))
}

/// Fig. 2: the DDArm under GVC (30) against CL (28) with §6.1's gains (the chapter's Fig. 2
/// gains are on a missing page), and CL with the k_D of the sweep that matches GVC, if found.
/// `cl_matched` is that run and its k_D.
pub fn ddarm_gvc_figure(gvc: &Run, cl: &Run, cl_matched: Option<(&Run, f64)>) -> Figure {
    let t = gvc.log.t();
    let mut norms = vec![
        Series::new(gvc.label, t, &gvc.err_norm).colour(0),
        Series::new("CL k_D=10", cl.log.t(), &cl.err_norm).colour(1),
    ];
    let mut energies = vec![
        Series::new(gvc.label, t, gvc.column("T")).colour(0),
        Series::new("CL k_D=10", cl.log.t(), cl.column("T")).colour(1),
    ];
    if let Some((m, kd)) = cl_matched {
        let name = format!("CL k_D={kd:.1} (matches GVC)");
        norms.push(
            Series::new(&name, m.log.t(), &m.err_norm)
                .colour(2)
                .dashed(),
        );
        energies.push(
            Series::new(name, m.log.t(), m.column("T"))
                .colour(2)
                .dashed(),
        );
    }
    let mut kin = joints(gvc, "K", "K");
    kin.push(total_energy(t, gvc.column("T")));
    Figure::new(5, 2)
        .size(1200, 1700)
        .title("Fig. 2 — DDArm, joint space: GVC vs classical (CL), §6.1 gains [R]")
        .panel(desired_positions(t))
        .panel(desired_velocities(t))
        .panel(
            Panel::new(format!("(b) {}: tracking errors", gvc.label), T, "e [rad]")
                .with_series(joints(gvc, "e", "e")),
        )
        .panel(
            Panel::new("(c) CL: tracking errors", T, "e [rad]").with_series(joints(cl, "e", "e")),
        )
        .panel(
            Panel::new("(d) ln‖e‖", T, "‖e‖ [rad]")
                .log_y()
                .with_series(norms),
        )
        .panel(torque_panel(format!("(e) {}: torques", gvc.label), gvc))
        .panel(torque_panel("(f) CL: torques".into(), cl))
        .panel(
            Panel::new(
                format!("(g) {}: inertias N1..N3", gvc.label),
                T,
                "N [kg·m²]",
            )
            .with_series(joints(gvc, "N", "N")),
        )
        .panel(
            Panel::new(
                format!("(h) {}: K1..K3 and total K (dashed)", gvc.label),
                T,
                "K [J]",
            )
            .with_series(kin),
        )
        .panel(
            Panel::new("(i) ln K: total kinetic energy", T, "K [J]")
                .log_y()
                .with_series(energies),
        )
}

/// The CL k_D sweeps: t(‖e‖<1e-3) against k_D with the IQV run's as a level line, and max|τ|.
pub fn kd_sweep_figure(sweeps: &[&Sweep]) -> Figure {
    let mut fig = Figure::new(sweeps.len().max(1), 2)
        .size(
            1200,
            340 * u32::try_from(sweeps.len().max(1)).unwrap_or(1) + 40,
        )
        .title("CL with a larger k_D (p. 275): settling time and torque against k_D");
    for s in sweeps {
        let mut pts = s.points.clone();
        pts.sort_by(|a, b| a.kd.total_cmp(&b.kd));
        let kd: Vec<f64> = pts.iter().map(|p| p.kd).collect();
        // Not settled within the horizon: drawn at the horizon.
        let tc: Vec<f64> = pts
            .iter()
            .map(|p| p.t_conv.unwrap_or(herman::HORIZON))
            .collect();
        let tau: Vec<f64> = pts.iter().map(|p| p.max_tau).collect();
        let level = |y: f64| vec![y; kd.len()];
        fig = fig
            .panel(
                Panel::new(
                    format!(
                        "{} vs {}: t(‖e‖<1e-3) of CL (Λ = {})",
                        s.robot, s.reference_label, s.lambda
                    ),
                    "k_D [N·m·s/rad]",
                    "t_conv [s]",
                )
                .series(Series::new("CL", &kd, &tc).colour(1))
                .series(
                    Series::new(
                        s.reference_label,
                        &kd,
                        &level(s.reference.t_conv.unwrap_or(herman::HORIZON)),
                    )
                    .colour(0)
                    .dashed(),
                ),
            )
            .panel(
                Panel::new(
                    format!("{} vs {}: max|τ| of CL", s.robot, s.reference_label),
                    "k_D [N·m·s/rad]",
                    "max|τ| [N·m]",
                )
                .series(Series::new("CL", &kd, &tau).colour(1))
                .series(
                    Series::new(s.reference_label, &kd, &level(s.reference.max_tau))
                        .colour(0)
                        .dashed(),
                ),
            );
    }
    fig
}

const P_LABELS: [&str; 3] = ["p_dx", "p_dy", "p_dz"];
const O_LABELS: [&str; 2] = ["o_dφ", "o_dϑ"];

/// Fig. 5: the desired task x_d = FK(θ_d) \[R\], for the Fig. 6 case (t_f = 2 s, solid) and the
/// Fig. 7–8 case (t_f = 1 s, dashed; the chapter uses one Fig. 5 for both).
pub fn desired_op_figure(t: &[f64]) -> Figure {
    let cases = [(herman_op::TF_GVC, false), (herman_op::TF_NGVC, true)];
    let mut pos = Panel::new("(a) desired positions", T, "p_d [m]");
    let mut ori = Panel::new("(b) desired orientations", T, "o_d [rad]");
    for (tf, dashed) in cases {
        let x = herman_op::desired(tf, t);
        let style = |s: Series| if dashed { s.dashed() } else { s };
        for (k, name) in P_LABELS.iter().enumerate() {
            let y: Vec<f64> = x.iter().map(|r| r[k]).collect();
            pos = pos.series(style(
                Series::new(format!("{name} (t_f={tf} s)"), t, &y).colour(k),
            ));
        }
        for (k, name) in O_LABELS.iter().enumerate() {
            let y: Vec<f64> = x.iter().map(|r| r[3 + k]).collect();
            ori = ori.series(style(
                Series::new(format!("{name} (t_f={tf} s)"), t, &y).colour(k),
            ));
        }
    }
    Figure::new(1, 2)
        .size(1200, 400)
        .title("Fig. 5 — heavy Yasukawa: desired operational-space motion x_d = FK(θ_d) [R]")
        .panel(pos)
        .panel(ori)
}

fn op_cols(r: &OpRun, cols: &[(&str, &str)]) -> Vec<Series> {
    cols.iter()
        .enumerate()
        .map(|(i, (c, l))| Series::new(*l, r.log.t(), r.column(c)).colour(i))
        .collect()
}

const POS: [(&str, &str); 3] = [("ex1", "e_px"), ("ex2", "e_py"), ("ex3", "e_pz")];
const ORI: [(&str, &str); 2] = [("ex4", "e_oφ"), ("ex5", "e_oϑ")];
const TAU: [(&str, &str); 3] = [("tau1", "τ1"), ("tau2", "τ2"), ("tau3", "τ3")];

/// Fig. 7 in the paper's order: position and orientation errors of NGVC (a, b) and CL (c, d),
/// torques of NGVC (e) and CL (f).
pub fn ngvc_fig7(runs: &[OpRun; 2]) -> Figure {
    let [ng, cl] = runs;
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Fig. 7 — heavy Yasukawa, operational space: NGVC (59) vs classical (50)")
        .panel(Panel::new("(a) NGVC: position errors", T, "e_p [m]").with_series(op_cols(ng, &POS)))
        .panel(
            Panel::new("(b) NGVC: orientation errors", T, "e_o [rad]")
                .with_series(op_cols(ng, &ORI)),
        )
        .panel(Panel::new("(c) CL: position errors", T, "e_p [m]").with_series(op_cols(cl, &POS)))
        .panel(
            Panel::new("(d) CL: orientation errors", T, "e_o [rad]").with_series(op_cols(cl, &ORI)),
        )
        .panel(Panel::new("(e) NGVC: torques", T, "τ [N·m]").with_series(op_cols(ng, &TAU)))
        .panel(Panel::new("(f) CL: torques", T, "τ [N·m]").with_series(op_cols(cl, &TAU)))
}

/// Fig. 8(b). Where two entries coincide (with the reconstructed arm Φ12 ≡ Φ13 ≡ 0), the
/// later one is dashed and the title says so, so neither hides the other.
fn off_diagonal(ng: &OpRun) -> Panel {
    let cols = [("Phi12", "Φ12"), ("Phi13", "Φ13"), ("Phi23", "Φ23")];
    let same = |a: &str, b: &str| {
        let (x, y) = (ng.column(a), ng.column(b));
        x.len() == y.len() && x.iter().zip(y).all(|(p, q)| (p - q).abs() <= 1e-12)
    };
    let mut notes = Vec::new();
    let series = op_cols(ng, &cols).into_iter().enumerate().map(|(i, s)| {
        match (0..i).find(|&j| same(cols[j].0, cols[i].0)) {
            Some(j) => {
                notes.push(format!("{} = {}: dashed", cols[i].1, cols[j].1));
                s.dashed()
            }
            None => s,
        }
    });
    let series: Vec<Series> = series.collect();
    let title = if notes.is_empty() {
        "(b) Φ off-diagonal".to_string()
    } else {
        format!("(b) Φ off-diagonal ({})", notes.join(", "))
    };
    Panel::new(title, T, "Φ_ki [√(kg)·m]").with_series(series)
}

/// Fig. 8 in the paper's order: Φ diagonal (a), off-diagonal (b), K_k with the total K (c),
/// ln K of both laws (d).
pub fn ngvc_fig8(runs: &[OpRun; 2]) -> Figure {
    let [ng, cl] = runs;
    let mut kin = op_cols(ng, &[("K1", "K1"), ("K2", "K2"), ("K3", "K3")]);
    kin.push(total_energy(ng.log.t(), ng.column("T")));
    Figure::new(2, 2)
        .size(1200, 700)
        .title("Fig. 8 — NGVC diagnostics: Φ, kinetic energy split, ln K")
        .panel(
            Panel::new("(a) Φ diagonal", T, "Φ_kk [√(kg)·m]").with_series(op_cols(
                ng,
                &[("Phi11", "Φ11"), ("Phi22", "Φ22"), ("Phi33", "Φ33")],
            )),
        )
        .panel(off_diagonal(ng))
        .panel(Panel::new("(c) NGVC: K1..K3 and total K (dashed)", T, "K [J]").with_series(kin))
        .panel(
            Panel::new("(d) ln K", T, "K [J]").log_y().with_series(
                [ng, cl]
                    .into_iter()
                    .enumerate()
                    .map(|(i, r)| Series::new(r.label, r.log.t(), r.column("T")).colour(i)),
            ),
        )
}

fn write(out: &Path, figs: Vec<(&str, Figure)>) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::with_capacity(figs.len());
    for (name, fig) in figs {
        let path = out.join(name);
        fig.write_svg(&path)?;
        written.push(path);
    }
    Ok(written)
}

/// The joint-space figures in `out`: `fig2_ddarm_gvc.svg`, `fig3_yasukawa.svg` and
/// `fig4_ddarm.svg` (the [`crate::plot`] figures with the added panels), `fig_cl_kd.svg`.
pub fn joint_space_figures(
    out: &Path,
    yas: &[Run; 3],
    dd: &[Run; 2],
    dd_gvc: &Run,
    sweeps: &[&Sweep],
    dd_matched: Option<(&Run, f64)>,
) -> Result<Vec<PathBuf>, PlotError> {
    write(
        out,
        vec![
            (
                "fig2_ddarm_gvc.svg",
                ddarm_gvc_figure(dd_gvc, &dd[1], dd_matched),
            ),
            ("fig3_yasukawa.svg", yasukawa_figure(yas)),
            ("fig4_ddarm.svg", ddarm_figure(dd)),
            ("fig_cl_kd.svg", kd_sweep_figure(sweeps)),
        ],
    )
}

/// The operational-space figures in `out`: `fig5_desired_op.svg`, `fig7_ngvc.svg`,
/// `fig8_ngvc.svg` (next to [`crate::plot_op::figures`]).
pub fn operational_figures(out: &Path, ngvc: &[OpRun; 2]) -> Result<Vec<PathBuf>, PlotError> {
    let t = ngvc[0].log.t();
    write(
        out,
        vec![
            ("fig5_desired_op.svg", desired_op_figure(t)),
            ("fig7_ngvc.svg", ngvc_fig7(ngvc)),
            ("fig8_ngvc.svg", ngvc_fig8(ngvc)),
        ],
    )
}
