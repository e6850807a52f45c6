//! The SVG figures of Herman's joint-space experiments, and the plot helper on degenerate data.

use iqv_plot::{Layout, PanelLayout, SeriesLayout};
use iqv_runtime::control::joint::Law;
use iqv_runtime::sim::Log;
use iqv_tests::herman::{self, Run};
use iqv_tests::plot::{
    ddarm_figure, joint_space_figures, yasukawa_figure, Figure, Panel, PlotError, Series,
};
use std::path::PathBuf;

fn out_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Checks the document looks like an SVG with every panel title and at least one polyline
/// per series plus one per legend sample.
fn check_svg(svg: &str, fig: &Figure) {
    assert!(
        svg.starts_with("<svg"),
        "starts with {:?}",
        &svg[..svg.len().min(40)]
    );
    assert!(svg.trim_end().ends_with("</svg>"), "unterminated SVG");
    for p in &fig.panels {
        assert!(svg.contains(&p.title), "panel title {:?} missing", p.title);
        assert!(svg.contains(&p.x_label), "x label {:?} missing", p.x_label);
        assert!(
            svg.contains(&p.y_desc()),
            "y label {:?} missing",
            p.y_desc()
        );
        for s in &p.series {
            assert!(svg.contains(&s.name), "legend entry {:?} missing", s.name);
        }
    }
    let series: usize = fig.panels.iter().map(|p| p.series.len()).sum();
    let lines = svg.matches("<polyline").count() + svg.matches("<path").count();
    assert!(
        lines >= 2 * series,
        "{lines} polylines/paths for {series} series"
    );
}

#[test]
fn joint_space_figures_are_written() {
    let yas = herman::yasukawa().expect("Yasukawa runs");
    let dd = herman::ddarm().expect("DDArm runs");
    let dir = out_dir("herman_figures");
    let paths = joint_space_figures(&dir, &yas, &dd).expect("figures render");
    let names: Vec<_> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["fig3_yasukawa.svg", "fig4_ddarm.svg"]);
    for (path, fig) in paths.iter().zip([yasukawa_figure(&yas), ddarm_figure(&dd)]) {
        let svg = std::fs::read_to_string(path).expect("SVG written");
        check_svg(&svg, &fig);
        // No panel fell back to the empty-data note.
        assert!(
            !svg.contains("no data"),
            "{} has an empty panel or series",
            path.display()
        );
    }
    let fig3 = std::fs::read_to_string(&paths[0]).unwrap();
    for title in [
        "(a) desired joint velocities",
        "(b) GVC: tracking errors",
        "(c) CL: tracking errors",
        "(d) ln‖e‖: GVC vs CL",
        "(e) torques: GVC (solid) vs CL (dashed)",
        "(f) GVC: inertias N1..N3",
        "(g) GVC: kinetic energies K1..K3",
        "(h) ln K: total kinetic energy",
        "CL (Λ=15)",
        "N [kg·m²]",
        "τ [Nm]",
        "ln K [J]",
    ] {
        assert!(fig3.contains(title), "Fig. 3 lacks {title:?}");
    }
    let fig4 = std::fs::read_to_string(&paths[1]).unwrap();
    for title in [
        "(a) NQV: tracking errors",
        "(b) CL: tracking errors",
        "(c) torques: NQV (solid) vs CL (dashed)",
        "(d) NQV: inertias D1..D3",
        "(e) NQV: kinetic energies K1..K3",
        "(f) ln K: total kinetic energy",
        "D [kg·m²]",
    ] {
        assert!(fig4.contains(title), "Fig. 4 lacks {title:?}");
    }
}

fn empty_run(label: &'static str, law: Law, err_norm: Vec<f64>) -> Run {
    Run {
        label,
        law,
        log: Log::default(),
        err_norm,
    }
}

#[test]
fn runs_without_data_render_as_empty_panels() {
    let yas = [
        empty_run("GVC", Law::Classical, vec![f64::NAN; 5]),
        empty_run("CL", Law::Classical, vec![]),
        empty_run("CL (Λ=15)", Law::Classical, vec![]),
    ];
    let dd = [
        empty_run("NQV", Law::Nqv, vec![]),
        empty_run("CL", Law::Classical, vec![f64::INFINITY]),
    ];
    let dir = out_dir("herman_figures_empty");
    let paths = joint_space_figures(&dir, &yas, &dd).expect("empty runs still render");
    for path in &paths {
        let svg = std::fs::read_to_string(path).unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("no data"));
        assert!(svg.contains("e1 (no data)"));
    }
}

#[test]
fn helper_survives_nan_inf_constant_and_non_positive_data() {
    let t: Vec<f64> = (0..200).map(|i| f64::from(i) * 0.01).collect();
    let wave: Vec<f64> = t.iter().map(|t| (5.0 * t).sin()).collect();
    let mut holes = wave.clone();
    for i in (0..200).step_by(17) {
        holes[i] = f64::NAN;
    }
    holes[50] = f64::INFINITY;
    holes[51] = f64::NEG_INFINITY;
    let mut t_holes = t.clone();
    t_holes[3] = f64::NAN;
    let fig = Figure::new(3, 3)
        .size(1200, 900)
        .title("degenerate data")
        .panel(
            Panel::new("with holes", "t [s]", "y [rad]")
                .series(Series::new("holes", &t, &holes))
                .series(Series::new("x holes", &t_holes, &wave).dashed()),
        )
        .panel(
            Panel::new("log of a sine", "t [s]", "y [J]")
                .log_y()
                .series(Series::new("sin", &t, &wave))
                .series(Series::new("zeros", &t, &vec![0.0; t.len()])),
        )
        .panel(Panel::new("all missing", "t [s]", "y").series(Series::new(
            "nan",
            &t,
            &vec![f64::NAN; t.len()],
        )))
        .panel(Panel::new("no series", "t [s]", "y"))
        .panel(Panel::new("constant", "t [s]", "y").series(Series::new("c", &t, &[3.0; 200])))
        .panel(Panel::new("constant zero", "t [s]", "y").series(Series::new("z", &t, &[0.0; 200])))
        .panel(Panel::new("single point", "t [s]", "y").series(Series::new("p", &[1.0], &[2.0])))
        .panel(Panel::new("huge and tiny", "t [s]", "y").with_series([
            Series::new("huge", &[0.0, 1.0], &[f64::MAX, -f64::MAX]),
            Series::new("tiny", &[0.0, 1.0, 2.0], &[1e-300, 2e-300, 1e-300]).dashed(),
        ]))
        .panel(
            Panel::new("mismatched lengths", "t [s]", "y").series(Series::new(
                "short",
                &t,
                &wave[..10],
            )),
        );
    let svg = fig.to_svg_string().expect("degenerate data renders");
    assert!(svg.starts_with("<svg"));
    for title in [
        "with holes",
        "log of a sine",
        "all missing",
        "no series",
        "huge and tiny",
    ] {
        assert!(svg.contains(title), "{title}");
    }
    assert!(svg.contains("ln y [J]"));
    assert!(svg.contains("nan (no data)"));
    assert!(svg.contains("zeros (no data)"));
    assert!(
        !svg.contains("NaN") && !svg.contains("inf"),
        "non-finite number leaked"
    );
    fig.write_svg(out_dir("plot_helper").join("degenerate.svg"))
        .expect("written");
}

#[test]
fn layout_mistakes_are_errors() {
    let p = || Panel::new("p", "x", "y");
    let err = Figure::new(1, 1).panel(p()).panel(p()).to_svg_string();
    assert!(
        matches!(
            err,
            Err(PlotError::TooManyPanels {
                panels: 2,
                rows: 1,
                cols: 1
            })
        ),
        "{err:?}"
    );
    let err = Figure::new(0, 2).to_svg_string();
    assert!(matches!(err, Err(PlotError::TooSmall { .. })), "{err:?}");
    let err = Figure::new(2, 2).size(100, 100).panel(p()).to_svg_string();
    assert!(matches!(err, Err(PlotError::TooSmall { .. })), "{err:?}");
    let missing = out_dir("plot_helper").join("no/such/dir/fig.svg");
    let err = Figure::new(1, 1).panel(p()).write_svg(&missing);
    match err {
        Err(e @ PlotError::Io { .. }) => assert!(e.to_string().contains("no/such/dir")),
        other => panic!("expected an I/O error, got {other:?}"),
    }
}

// ---- What a reader sees: checks on the drawn geometry (`Figure::layout`). ----

/// Renders `fig` and fails with every defect [`Layout::problems`] finds (a legend over an
/// extremum, coinciding lines in one style, unequal scales on an equal-aspect panel, an axis
/// label without exactly one unit after a quantity).
fn trustworthy(name: &str, fig: &Figure) -> Layout {
    let layout = fig.layout().expect("renders");
    let problems = layout.problems();
    assert!(problems.is_empty(), "{name}:\n  {}", problems.join("\n  "));
    // A "B (dashed) lies on A" note is true of the drawing.
    for p in &layout.panels {
        for note in p.notes.iter().filter(|n| n.contains(" lies on ")) {
            let pairs = p.coinciding_pairs();
            assert!(
                !pairs.is_empty(),
                "{name}: {}: {note:?} but no coinciding lines",
                p.title
            );
        }
    }
    layout
}

/// The panel titled `prefix…`.
fn panel<'a>(layout: &'a Layout, prefix: &str) -> &'a PanelLayout {
    layout
        .panel(prefix)
        .unwrap_or_else(|| panic!("no panel {prefix}"))
}

/// The series named `name`.
fn series<'a>(p: &'a PanelLayout, name: &str) -> (usize, &'a SeriesLayout) {
    p.series
        .iter()
        .enumerate()
        .find(|(_, s)| s.name == name)
        .unwrap_or_else(|| panic!("{}: no series {name}", p.title))
}

fn letters(layout: &Layout) -> String {
    layout
        .panels
        .iter()
        .filter_map(|p| p.title.strip_prefix('(')?.chars().next())
        .collect()
}

#[test]
fn layout_checks_fail_on_the_defects_they_name() {
    let t: Vec<f64> = (0..=400).map(|i| f64::from(i) * 0.01).collect();
    // A fast sine fills the whole panel: no corner is free until headroom is added.
    let fill: Vec<f64> = t.iter().map(|t| (40.0 * t).sin()).collect();
    let zero = vec![0.0; t.len()];
    let angles: Vec<f64> = (0..=180)
        .map(|k| f64::from(k) * std::f64::consts::TAU / 180.0)
        .collect();
    let (cx, cy): (Vec<f64>, Vec<f64>) = angles
        .iter()
        .map(|a| (2.0 + 0.1 * a.cos(), 0.1 * a.sin()))
        .unzip();
    let mut spike = fill.clone();
    spike[0] = -9000.0;
    spike[1] = -4000.0;
    let base = |p: Panel| Figure::new(1, 1).size(500, 360).panel(p);
    let filled = Panel::new("filled", "t [s]", "y [m]").with_series([
        Series::new("sine", &t, &fill),
        Series::new("zero", &t, &zero),
    ]);

    // The legend goes where it covers no line at all, not just no extremum.
    let l = trustworthy("filled", &base(filled.clone()));
    let p = &l.panels[0];
    assert_eq!(
        p.legend_overlap(),
        0,
        "legend {:?} over the lines",
        p.legend
    );
    let legend = p.legend.expect("a legend");
    assert!(p.area.contains((legend.x0, legend.y0)) && p.area.contains((legend.x1, legend.y1)));

    // Coinciding lines: restyled and noted by default; kept alike on request, and then the
    // check fails.
    let pair = |keep: bool| {
        let p = Panel::new("pair", "t [s]", "y [m]")
            .with_series([Series::new("a", &t, &fill), Series::new("b", &t, &fill)]);
        base(if keep { p.keep_styles() } else { p })
    };
    let l = trustworthy("pair", &pair(false));
    assert_ne!(l.panels[0].series[0].style, l.panels[0].series[1].style);
    assert_eq!(l.panels[0].notes, ["b (dashed) lies on a"]);
    let bad = pair(true).layout().unwrap().problems();
    assert!(bad.iter().any(|e| e.contains("coincide")), "{bad:?}");

    // Equal aspect: the circle is round, and without the flag it is not.
    let circle = |eq: bool| {
        let p = Panel::new("circle", "x [m]", "y [m]").series(Series::new("c", &cx, &cy));
        base(if eq { p.equal_aspect() } else { p })
    };
    let l = trustworthy("circle", &circle(true));
    let p = &l.panels[0];
    assert!((p.x.px_per_unit() / p.y.px_per_unit() - 1.0).abs() < 0.01);
    let px = &p.series[0].px[0];
    let bbox = px.iter().fold(
        [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, q| [b[0].min(q.0), b[1].max(q.0), b[2].min(q.1), b[3].max(q.1)],
    );
    let (dx, dy) = (bbox[1] - bbox[0], bbox[3] - bbox[2]);
    assert!(
        (dx / dy - 1.0).abs() < 0.03,
        "circle drawn {dx:.1} × {dy:.1} px"
    );
    let stretched = circle(false).layout().unwrap();
    let q = &stretched.panels[0];
    assert!(
        (q.x.px_per_unit() / q.y.px_per_unit() - 1.0).abs() > 0.1,
        "the unflagged circle is an ellipse"
    );
    let mut flagged = stretched.clone();
    flagged.panels[0].equal_aspect = true;
    assert!(flagged
        .problems()
        .iter()
        .any(|e| e.contains("equal-aspect")));

    // A spike at t = 0 does not set the axis: the range past it, plus the shown range, with
    // the spike clipped at the edge and noted.
    let l = trustworthy(
        "spike",
        &base(
            Panel::new("spike", "t [s]", "τ [N·m]")
                .series(Series::new("τ1", &t, &spike))
                .y_fit_after(0.05)
                .show_y(-2.0, 3.0),
        ),
    );
    let p = &l.panels[0];
    assert!(p.y.shows(-2.0, 3.0) && p.y.lo > -10.0, "{:?}", p.y);
    let (lo, hi) = p.series[0].y_range().unwrap();
    assert!(
        lo >= p.y.lo && hi <= p.y.hi,
        "drawn {lo}..{hi} outside {:?}",
        p.y
    );
    assert!(
        p.notes
            .iter()
            .any(|n| n.contains("off scale") && n.contains("τ1 -9000")),
        "{:?}",
        p.notes
    );
    let unfitted =
        base(Panel::new("spike", "t [s]", "τ [N·m]").series(Series::new("τ1", &t, &spike)))
            .layout()
            .unwrap();
    assert!(unfitted.panels[0].y.lo < -9000.0);

    // Touching intervals stay countable: one band each, each ≥ 1 px, and a note.
    let touching: Vec<(f64, f64)> = (0..23)
        .map(|k| {
            (
                1.0 + 0.004 * f64::from(k),
                1.0 + 0.004 * f64::from(k) + 0.003,
            )
        })
        .collect();
    let l = trustworthy("bands", &base(filled.shade(touching)));
    let p = &l.panels[0];
    assert_eq!(p.bands.len(), 23);
    assert!(p.bands.iter().all(|b| b.width() >= 0.99), "{:?}", p.bands);
    assert!(
        p.notes.iter().any(|n| n.starts_with("23 shaded intervals")),
        "{:?}",
        p.notes
    );

    // Units: one per axis, after a quantity.
    for (label, ok) in [
        ("[rad]", false),
        ("[m], [N/100]", false),
        ("λ", false),
        ("θ [rad]", true),
    ] {
        let l = base(Panel::new("u", "t [s]", label).series(Series::new("s", &t, &fill)))
            .layout()
            .unwrap();
        assert_eq!(l.problems().is_empty(), ok, "{label}: {:?}", l.problems());
    }
}

#[test]
fn joint_space_figures_are_trustworthy() {
    let yas = herman::yasukawa().expect("Yasukawa runs");
    let dd = herman::ddarm().expect("DDArm runs");
    let l3 = trustworthy("Fig. 3", &yasukawa_figure(&yas));
    assert_eq!(letters(&l3), "abcdefgh");
    let l4 = trustworthy("Fig. 4", &ddarm_figure(&dd));
    assert_eq!(letters(&l4), "abcdef");
    // The paper's ranges (iqv_theory.md §1 E4/E5, §5, §6.1) are on the axes; ln panels in ln.
    let fig3 = [
        ("(a)", -6.0, 6.0),
        ("(b)", -0.25, 0.05),
        ("(c)", -0.25, 0.05),
        ("(d)", -1.0, 0.0),
        ("(e)", -200.0, 200.0),
        ("(f)", 0.0, 10.0),
        ("(g)", 0.0, 150.0),
        ("(h)", -25.0, 10.0),
    ];
    let more3 = iqv_tests::plot_herman_more::yasukawa_figure(&yas)
        .layout()
        .expect("renders");
    for (prefix, lo, hi) in fig3 {
        // plot_herman_more's Fig. 3 draws θ_d as its own (a), the velocities as (a′).
        let more_prefix = if prefix == "(a)" { "(a′)" } else { prefix };
        for (l, prefix) in [(&l3, prefix), (&more3, more_prefix)] {
            let p = l
                .panels
                .iter()
                .rfind(|p| p.title.starts_with(prefix))
                .unwrap_or_else(|| panic!("no panel {prefix}"));
            assert!(p.y.shows(lo, hi), "Fig. 3{prefix}: {:?}", p.y);
        }
    }
    let more4 = iqv_tests::plot_herman_more::ddarm_figure(&dd)
        .layout()
        .expect("renders");
    for l in [&l4, &more4] {
        for prefix in ["(a)", "(b)"] {
            let y = panel(l, prefix).y;
            assert!(y.shows(-0.25, 0.05), "Fig. 4{prefix}: {y:?}");
        }
    }
}

#[test]
fn operational_space_figures_are_trustworthy() {
    use iqv_tests::{herman_op, plot_op};
    let gvc = herman_op::gvc_case().expect("Fig. 6 runs");
    let ngvc = herman_op::ngvc_case().expect("Fig. 7–8 runs");

    let l6 = trustworthy("Fig. 6", &plot_op::gvc_figure(&gvc));
    assert_eq!(letters(&l6), "abcdefghi", "the paper's panel order");
    // (h): the t = 0 spike (−9000 N·m) no longer sets the axis; the paper's ≈ 600 N·m shows.
    let h = panel(&l6, "(h)");
    assert!(h.y.shows(0.0, 600.0) && h.y.lo > -3000.0, "{:?}", h.y);
    assert!(
        h.notes.iter().any(|n| n.contains("off scale")),
        "{:?}",
        h.notes
    );
    assert!(panel(&l6, "(i)").y.shows(-200.0, 200.0));
    assert!(panel(&l6, "(b)").y.shows(-0.4, 0.0));
    // R1 lay under CL in (e)–(g): where they coincide they now differ in style.
    for prefix in ["(e)", "(f)", "(g)"] {
        let p = panel(&l6, prefix);
        let (i, r1) = series(p, "GVC R1");
        let (j, cl) = series(p, "CL");
        let pairs = p.coinciding_pairs();
        if pairs.contains(&(i.min(j), i.max(j))) {
            assert_ne!(r1.style, cl.style, "{prefix}");
        }
    }

    let l7 = trustworthy("Fig. 7", &plot_op::ngvc_figure(&ngvc));
    assert_eq!(letters(&l7), "abcdef");
    // The largest torque peak is not under the legend.
    for prefix in ["(e)", "(f)"] {
        let p = panel(&l7, prefix);
        assert!(p.legend_covers().is_empty());
        assert_eq!(p.legend_overlap(), 0, "{prefix}: legend over the lines");
    }

    let l8 = trustworthy("Fig. 8", &plot_op::ngvc_phi_figure(&ngvc));
    assert_eq!(letters(&l8), "abcd");
    let b = panel(&l8, "(b)");
    let (i, p12) = series(b, "Φ12");
    let (j, p13) = series(b, "Φ13");
    assert!(
        b.coinciding_pairs().contains(&(i, j)),
        "Φ12 and Φ13 are both zero"
    );
    assert_ne!(p12.style, p13.style, "Φ13 hid under Φ12");
    assert!(b.y.shows(-0.2, 0.8) && panel(&l8, "(a)").y.shows(0.0, 4.0));
}

#[test]
fn contact_figures_are_trustworthy() {
    use iqv_tests::plot_sabanovic::{contact_figure, task_figure};
    use iqv_tests::sabanovic::{run_contact, run_force_task, run_hybrid_task, ContactSetup, Law};
    // The stiff obstacle under the classical law: the run with many short contacts.
    let stiff = ContactSetup::stiff();
    let run = run_contact(&stiff, Law::Classical).expect("contact run");
    let l = trustworthy(
        "contact",
        &contact_figure(&stiff, &run, Law::Classical, "stiff"),
    );
    // (a) draws the circular obstacle round: equal scales, and a round drawn circle.
    let a = panel(&l, "(a)");
    assert!(
        (a.x.px_per_unit() / a.y.px_per_unit() - 1.0).abs() < 0.01,
        "{:?} {:?}",
        a.x,
        a.y
    );
    let (_, circle) = series(a, "obstacle");
    let b = circle.px.iter().flatten().fold(
        [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, q| [b[0].min(q.0), b[1].max(q.0), b[2].min(q.1), b[3].max(q.1)],
    );
    let (w, h) = (b[1] - b[0], b[3] - b[2]);
    assert!(
        (w / h - 1.0).abs() < 0.03,
        "obstacle drawn {w:.1} × {h:.1} px"
    );
    // Every contact interval is its own band, not merged.
    let n = run.contact_intervals().len();
    assert!(n >= 20, "{n} contacts");
    for prefix in ["(b)", "(c)", "(d)"] {
        let p = panel(&l, prefix);
        assert_eq!(p.bands.len(), n, "{prefix}");
        assert!(p.bands.iter().all(|b| b.width() >= 0.99));
    }
    let compliant = ContactSetup::default();
    let force = run_force_task(&compliant, 1.0).expect("force task");
    let hybrid = run_hybrid_task(&compliant, 1.0).expect("hybrid task");
    trustworthy("tasks", &task_figure(&force, &hybrid));
}

#[test]
fn bilateral_and_mechanism_figures_are_trustworthy() {
    use iqv_runtime::control::fung::{Actuation, Switching};
    use iqv_tests::{bilateral, fung, plot_bilateral, plot_fung as pf};
    let d = bilateral::demo().expect("demo runs");
    trustworthy("bilateral", &plot_bilateral::bilateral_figure(&d));
    trustworthy("replay", &plot_bilateral::replay_figure(&d));
    let slider = fung::slider_crank(Actuation::AllCoordinates, Switching::Sign, 1.0).unwrap();
    let qr = fung::quick_return().unwrap();
    let qrm = iqv_models::quick_return::QuickReturn::default();
    let xc = qr.q.iter().map(|q| qrm.x_c(q)).collect();
    let tg = fung::toggle().unwrap();
    let tgm = iqv_models::toggle::Toggle::default();
    let xb = [0, 1].map(|i| tg[i].q.iter().map(|q| tgm.x_b(q)).collect::<Vec<f64>>());
    // The chapter's panel order and letters (§4 text of Fung & Chang: "Figure 5(a) … 5(d)",
    // "Figures 9(a)-(c) show … θ1, θ2 and θ5", "Figure 11(a) … λC and 11(b)-(d) … f1, f2, f3").
    let chapter = [
        (
            "Fig. 5",
            pf::fig5_slider_crank(&slider),
            vec![
                "(a) crank angle θ",
                "(b) slider position x_B",
                "(c) applied torque τ",
                "(d) sliding surface s1",
            ],
        ),
        (
            "Fig. 6",
            pf::fig6_slider_crank(&slider),
            vec![
                "(a) Lagrange multiplier λ_C",
                "(b) constraint force f1",
                "(c) constraint force f2",
            ],
        ),
        (
            "Fig. 7",
            pf::fig7_quick_return(&qr, xc),
            vec![
                "(a) crank angle θ",
                "(b) ram position x_C",
                "(c) applied torque τ",
                "(d) sliding surface s1",
            ],
        ),
        (
            "Fig. 8",
            pf::fig8_quick_return(&qr),
            vec!["(a) Lagrange multipliers λ_C", "(b) f1", "(c) f2", "(d) f3"],
        ),
        (
            "Fig. 9",
            pf::fig9_toggle(&tg),
            vec!["(a) angle θ1", "(b) angle θ2", "(c) angle θ5"],
        ),
        (
            "Fig. 10",
            pf::fig10_toggle(&tg, xb),
            vec![
                "(a) slider position x_B",
                "(b) slider position x_C",
                "(c) applied torque τ",
                "(d) sliding surface s1",
                "(e) torque difference",
            ],
        ),
        (
            "Fig. 11",
            pf::fig11_toggle(&tg),
            vec!["(a) Lagrange multipliers λ_C", "(b) f1", "(c) f2", "(d) f3"],
        ),
    ];
    for (name, fig, titles) in chapter {
        let l = trustworthy(name, &fig);
        let drawn: Vec<&str> = l.panels.iter().map(|p| p.title.as_str()).collect();
        assert_eq!(drawn.len(), titles.len(), "{name}: {drawn:?}");
        for (d, t) in drawn.iter().zip(&titles) {
            assert!(
                d.starts_with(t),
                "{name}: panel {d:?}, the chapter has {t:?}"
            );
        }
        let expected: String = ('a'..).take(titles.len()).collect();
        assert_eq!(letters(&l), expected, "{name}");
    }
}
