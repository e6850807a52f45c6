//! `iqv-plot` on logs the runtime's simulators wrote (`Log` and the constrained `DaeLog`): the CSV read back, drawn, and the SVG
//! checked for the channel names, the units and one polyline per channel.

use iqv_models::planar2::Planar2;
use iqv_models::slider_crank::SliderCrank;
use iqv_plot::{LogPlot, Table};
use iqv_runtime::control::{ControlError, Controller};
use iqv_runtime::nalgebra::{SVector, Vector2};
use iqv_runtime::sim::dae::{simulate_constrained, DaeOptions};
use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options, Sample};

/// `τ = −D q̇`: a damped swing.
struct Damper;

impl<const N: usize> Controller<N> for Damper {
    fn torque(
        &mut self,
        _t: f64,
        _q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        Ok(-0.5 * qd)
    }
}

/// Polylines drawn in a series colour (axes and ticks are black polylines too).
fn polylines(svg: &str) -> usize {
    svg.split("<polyline")
        .skip(1)
        .filter(|p| {
            !p.split('>')
                .next()
                .unwrap_or("")
                .contains("stroke=\"#000000\"")
        })
        .count()
}

/// The text of every `<text>` element, trimmed (plotters puts it on its own line).
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>'))
        .filter_map(|(_, rest)| rest.split_once("</text>"))
        .map(|(inner, _)| inner.trim().to_string())
        .collect()
}

#[test]
fn a_simulator_log_is_plotted_with_named_channels_units_and_phases() {
    let arm = Planar2::default();
    // A user channel with a unit in its name, and a phase (the elbow bent past 0.3 rad).
    let extra = |s: &Sample<'_, 2>, sink: &mut dyn FnMut(&str, f64)| {
        sink("power [W]", s.tau.dot(s.qd));
        sink("bent [phase]", f64::from(u8::from(s.q[1].abs() > 0.3)));
    };
    let opts = Rk4Options {
        log_every: 0.01,
        channels: Some(&extra),
        ..Rk4Options::new(1e-3)
    };
    let log = simulate_rk4_with(
        &Plant::new(&arm),
        &mut Damper,
        Vector2::new(0.4, 0.5),
        Vector2::zeros(),
        3.0,
        &opts,
    )
    .unwrap();
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("plot_log");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("planar2.csv");
    log.write_csv(&csv).unwrap();

    let table = Table::read_csv(&csv).unwrap();
    assert_eq!(table.names().len(), log.names().len());
    assert_eq!(
        table.channel("q1").unwrap().values,
        log.column("q1").unwrap()
    );
    let (fig, notes) = LogPlot::default().figure_and_notes(&table).unwrap();
    assert!(notes.is_empty(), "{notes:?}");
    let titles: Vec<&str> = fig.panels.iter().map(|p| p.title.as_str()).collect();
    assert_eq!(titles, ["q", "qd", "tau", "T", "V", "power"]);
    let bent = &fig.panels[0].shaded;
    assert!(!bent.is_empty(), "the elbow starts bent: a shaded phase");
    assert_eq!(bent[0].0, 0.0);

    let out = dir.join("planar2.svg");
    fig.write_svg(&out).unwrap();
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let channels = ["q1", "q2", "qd1", "qd2", "tau1", "tau2", "T", "V", "power"];
    let text = texts(&svg);
    for c in channels {
        assert!(text.iter().any(|t| t == c), "legend entry {c} missing");
    }
    // Units from the runtime's names and from the header.
    for label in ["t [s]", "T [J]", "V [J]", "power [W]"] {
        assert!(text.iter().any(|t| t == label), "{label} missing");
    }
    // One polyline per channel plus one legend sample each (no gaps in this log).
    assert_eq!(polylines(&svg), 2 * channels.len());
    // The phase is shaded (translucent rectangles), not drawn as a line.
    assert!(!text.iter().any(|t| t.starts_with("bent")));
    assert!(svg.contains("fill=\"#FFC878\""), "no shaded band");

    // A channel subset, by name and pattern.
    let fig = LogPlot {
        channels: vec!["q?".into(), "power".into()],
        ..LogPlot::default()
    }
    .figure(&table)
    .unwrap();
    let svg = fig.to_svg_string().unwrap();
    assert_eq!(polylines(&svg), 2 * 3);
    assert!(!texts(&svg).iter().any(|t| t == "tau1"));
}

#[test]
fn a_constrained_simulator_log_is_plotted_too() {
    let m = SliderCrank::default();
    let q = Vector2::new(0.3, 4.712);
    let q = iqv_runtime::constrained::solve_dependent::<2, 1, _>(&m, &q, 1e-13, 20).unwrap();
    let mut passive = |_: f64, _: &Vector2<f64>, _: &Vector2<f64>| Ok(Vector2::zeros());
    let opts = DaeOptions {
        dt: 1e-3,
        log_every: 0.01,
        ..DaeOptions::default()
    };
    let log =
        simulate_constrained::<2, 1, _>(&m, &mut passive, q, Vector2::zeros(), 0.5, &opts).unwrap();
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("plot_log");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("slider_crank.csv");
    log.write_csv(&csv).unwrap();
    let fig = LogPlot::default()
        .figure(&Table::read_csv(&csv).unwrap())
        .unwrap();
    let titles: Vec<&str> = fig.panels.iter().map(|p| p.title.as_str()).collect();
    assert_eq!(
        titles,
        ["q", "qd", "u", "lambda", "phi_drift", "velocity_drift"]
    );
    let svg = fig.to_svg_string().unwrap();
    let text = texts(&svg);
    for c in ["q1", "q2", "qd1", "qd2", "u1", "u2", "lambda1", "phi_drift"] {
        assert!(text.iter().any(|t| t == c), "legend entry {c} missing");
    }
    // Lines that lie on each other (the drifts, both ≈ 0) are restyled dashed, and a dashed
    // line is many polylines: count the drawn series on the layout instead.
    assert!(polylines(&svg) >= 2 * 9);
    let layout = fig.layout().unwrap();
    let drawn: usize = layout
        .panels
        .iter()
        .flat_map(|p| &p.series)
        .filter(|s| !s.px.is_empty())
        .count();
    assert_eq!(drawn, 9);
    assert!(
        layout.problems().iter().all(|e| !e.contains("coincide")),
        "{:?}",
        layout.problems()
    );
}
