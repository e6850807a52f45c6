//! Figures of the bilateral demo ([`crate::bilateral::demo`]): positions with the contact
//! interval shaded, the operator and environment forces, and the replay against its recording;
//! the scaled session and the moved-wall replays.

use crate::bilateral::{BilateralLog, Demo, MovedWall, Scaling};
use crate::intervals;
use crate::plot::{Figure, Panel, PlotError, Series};
use std::path::{Path, PathBuf};

const T: &str = "t [s]";

fn mm(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| 1e3 * x).collect()
}

/// The bilateral session: positions, forces, position error and force sum, σ_b.
pub fn bilateral_figure(d: &Demo) -> Figure {
    let b = &d.bilateral;
    let t = &b.t;
    let contact = b.contact_intervals();
    let neg_fe: Vec<f64> = b.f_e.iter().map(|f| -f).collect();
    let s1: Vec<f64> = b.sigma.iter().map(|s| s[0]).collect();
    let s2: Vec<f64> = b.sigma.iter().map(|s| s[1]).collect();
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Bilateral control (33)–(35): master/slave with an operator spring and a wall (contact shaded)")
        .panel(
            Panel::new("(a) positions", T, "x [mm]")
                .shade(contact.iter().copied())
                .with_series([
                    Series::new("x_op", t, &mm(&b.x_op)).colour(7).dashed(),
                    Series::new("x_m", t, &mm(&b.x_m)).colour(0),
                    Series::new("x_s", t, &mm(&b.x_s)).colour(1).dashed(),
                ]),
        )
        .panel(
            Panel::new("(b) forces", T, "f [N]")
                .shade(contact.iter().copied())
                .with_series([
                    Series::new("f_h", t, &b.f_h).colour(0),
                    Series::new("−f_e", t, &neg_fe).colour(1).dashed(),
                ]),
        )
        .panel(
            Panel::new("(c) position error x_s − x_m", T, "e_x [mm]")
                .shade(contact.iter().copied())
                .series(Series::new("e_x", t, &mm(&b.position_error()))),
        )
        .panel(
            Panel::new("(d) force sum f_h + f_e", T, "f_h + f_e [N]")
                .shade(contact.iter().copied())
                .series(Series::new("f_h + f_e", t, &b.force_sum())),
        )
        .panel(
            Panel::new("(e) torques", T, "τ [N]").with_series([
                Series::new("τ_m", t, &b.tau_m).colour(0),
                Series::new("τ_s", t, &b.tau_s).colour(1).dashed(),
            ]),
        )
        .panel(
            Panel::new("(f) sliding variable σ_b", T, "σ [m/s]").with_series([
                Series::new("σ_b1", t, &s1).colour(0),
                Series::new("σ_b2", t, &s2).colour(1).dashed(),
            ]),
        )
}

/// The replay against the recording: positions, forces, and the replay manifold.
pub fn replay_figure(d: &Demo) -> Figure {
    let r = &d.replay;
    let t = &r.t;
    let contact = intervals(t, &r.contact);
    let dx: Vec<f64> = r.x_rep.iter().zip(&r.x_rec).map(|(a, b)| a - b).collect();
    let df: Vec<f64> = r.f_rep.iter().zip(&r.f_rec).map(|(a, b)| a - b).collect();
    Figure::new(3, 2)
        .size(1200, 1040)
        .title("Haptic motion reproduction (36)–(37): replay without the operator vs the recording")
        .panel(
            Panel::new("(a) slave position", T, "x [mm]")
                .shade(contact.iter().copied())
                .with_series([
                    Series::new("recorded", t, &mm(&r.x_rec)).colour(0),
                    Series::new("replayed", t, &mm(&r.x_rep)).colour(1).dashed(),
                ]),
        )
        .panel(
            Panel::new("(b) contact force", T, "f_e [N]")
                .shade(contact.iter().copied())
                .with_series([
                    Series::new("recorded", t, &r.f_rec).colour(0),
                    Series::new("replayed", t, &r.f_rep).colour(1).dashed(),
                ]),
        )
        .panel(
            Panel::new("(c) replay position error", T, "x_rep − x_rec [mm]")
                .shade(contact.iter().copied())
                .series(Series::new("x_rep − x_rec", t, &mm(&dx)).colour(0)),
        )
        .panel(
            Panel::new("(d) replay force error", T, "f_rep − f_rec [N]")
                .shade(contact.iter().copied())
                .series(Series::new("f_rep − f_rec", t, &df).colour(1)),
        )
        .panel(
            Panel::new("(e) replay manifold σ", T, "σ [m/s]").series(Series::new("σ", t, &r.sigma)),
        )
}

/// Writes `bilateral.svg` and `reproduction.svg` into `out` (which must exist).
///
/// # Errors
/// A drawing or I/O error.
pub fn figures(out: &Path, d: &Demo) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for (name, fig) in [
        ("bilateral.svg", bilateral_figure(d)),
        ("reproduction.svg", replay_figure(d)),
    ] {
        let path = out.join(name);
        fig.write_svg(&path)?;
        written.push(path);
    }
    Ok(written)
}

/// The scaled session: `x_s` against `α x_m`, `f_h` against `−β f_e`, and the two relation
/// errors.
pub fn scaled_figure(s: Scaling, b: &BilateralLog) -> Figure {
    let t = &b.t;
    let contact = b.contact_intervals();
    let ax: Vec<f64> = b.x_m.iter().map(|x| s.alpha * x).collect();
    let bf: Vec<f64> = b.f_e.iter().map(|f| -s.beta * f).collect();
    let ex: Vec<f64> = b.x_s.iter().zip(&ax).map(|(xs, a)| xs - a).collect();
    let ef: Vec<f64> = b
        .f_h
        .iter()
        .zip(&b.f_e)
        .map(|(h, e)| h + s.beta * e)
        .collect();
    Figure::new(2, 2)
        .size(1200, 720)
        .title(format!(
            "Scaled bilateral control: x_s = {} x_m, f_h = −{} f_e (contact shaded)",
            s.alpha, s.beta
        ))
        .panel(
            Panel::new("(a) positions", T, "x [mm]")
                .shade(contact.iter().copied())
                .with_series([
                    Series::new("x_m", t, &mm(&b.x_m)).colour(7),
                    Series::new("α x_m", t, &mm(&ax)).colour(0),
                    Series::new("x_s", t, &mm(&b.x_s)).colour(1).dashed(),
                ]),
        )
        .panel(
            Panel::new("(b) forces", T, "f [N]")
                .shade(contact.iter().copied())
                .with_series([
                    Series::new("f_h", t, &b.f_h).colour(0),
                    Series::new("−β f_e", t, &bf).colour(1).dashed(),
                ]),
        )
        .panel(
            Panel::new("(c) position relation x_s − α x_m", T, "[mm]")
                .shade(contact.iter().copied())
                .series(Series::new("x_s − α x_m", t, &mm(&ex))),
        )
        .panel(
            Panel::new("(d) force relation f_h + β f_e", T, "[N]")
                .shade(contact.iter().copied())
                .series(Series::new("f_h + β f_e", t, &ef)),
        )
}

/// The moved-wall replays with the wall 1 mm farther: force and position against the recording
/// for each force weight `k h`.
pub fn moved_wall_figure(moved: &[MovedWall]) -> Figure {
    let runs: Vec<&MovedWall> = moved
        .iter()
        .filter(|m| (m.shift - 0.001).abs() < 1e-12)
        .collect();
    let mut f = Panel::new("(a) contact force, wall moved +1 mm", T, "f_e [N]");
    let mut x = Panel::new("(b) slave position, wall moved +1 mm", T, "x [mm]");
    let mut df = Panel::new("(c) force error f_rep − f_rec", T, "[N]");
    if let Some(first) = runs.first() {
        let r = &first.log;
        f = f.series(Series::new("recorded", &r.t, &r.f_rec).colour(7));
        x = x.series(Series::new("recorded", &r.t, &mm(&r.x_rec)).colour(7));
    }
    for (i, m) in runs.iter().enumerate() {
        let r = &m.log;
        let name = if m.kh == 0.0 {
            "position only (kh = 0)".to_string()
        } else {
            format!("kh = {}", m.kh)
        };
        let d: Vec<f64> = r.f_rep.iter().zip(&r.f_rec).map(|(a, b)| a - b).collect();
        let dashed = |s: Series| if i % 2 == 1 { s.dashed() } else { s };
        f = f.series(dashed(Series::new(name.clone(), &r.t, &r.f_rep).colour(i)));
        x = x.series(dashed(
            Series::new(name.clone(), &r.t, &mm(&r.x_rep)).colour(i),
        ));
        df = df.series(dashed(Series::new(name, &r.t, &d).colour(i)));
    }
    let mut pred = Panel::new(
        "(d) hold-phase force error vs (37)",
        "k h [m/(N s)]",
        "f_rep − f_rec [N]",
    );
    let kh: Vec<f64> = runs.iter().map(|m| m.kh).collect();
    let meas: Vec<f64> = runs.iter().map(|m| m.force_error).collect();
    let p: Vec<f64> = runs.iter().map(|m| m.predicted).collect();
    pred = pred.with_series([
        Series::new("measured", &kh, &meas).colour(0),
        Series::new("(37): −K_eΔ c/(c + khK_e)", &kh, &p)
            .colour(1)
            .dashed(),
    ]);
    Figure::new(2, 2)
        .size(1200, 720)
        .title("Replay with the wall moved 1 mm from where it was recorded")
        .panel(f)
        .panel(x)
        .panel(df)
        .panel(pred)
}

/// Writes `bilateral_scaled.svg` and `replay_moved_wall.svg` into `out`.
///
/// # Errors
/// A drawing or I/O error.
pub fn more_figures(
    out: &Path,
    s: Scaling,
    scaled: &BilateralLog,
    moved: &[MovedWall],
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for (name, fig) in [
        ("bilateral_scaled.svg", scaled_figure(s, scaled)),
        ("replay_moved_wall.svg", moved_wall_figure(moved)),
    ] {
        let path = out.join(name);
        fig.write_svg(&path)?;
        written.push(path);
    }
    Ok(written)
}
