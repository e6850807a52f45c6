//! `iqv plot`: a simulation log (CSV) as an SVG figure, through `iqv-plot`.

use crate::progress::Stages;
use iqv_compiler::Error;
use iqv_plot::{LogPlot, Table};
use std::path::{Path, PathBuf};

/// A log this large (bytes) takes a noticeable while to read.
const BIG_LOG: u64 = 16 << 20;

/// What `iqv plot` was asked for.
#[derive(Debug)]
pub struct Request {
    pub log: PathBuf,
    pub output: PathBuf,
    pub channels: Vec<String>,
    pub panels: Vec<String>,
    pub x: Option<String>,
    pub shade: Vec<String>,
    pub title: Option<String>,
    pub full_resolution: bool,
}

/// Reads, draws and writes; each stage is reported through `stages` (which stays quiet for a
/// small log). Notes about non-finite values go to stderr.
pub fn run(req: Request, stages: &Stages) -> Result<(), Error> {
    let usage = |e: &dyn std::fmt::Display| Error::Usage(format!("error: {e}"));
    let bytes = std::fs::metadata(&req.log).map(|m| m.len()).unwrap_or(0);
    // Reading runs at roughly 25 MiB/s in a debug build: announce a big log up front.
    stages.long_stage(
        &format!("reading {} ({})", req.log.display(), size(bytes)),
        bytes > BIG_LOG,
    );
    let table = Table::read_csv(&req.log).map_err(|e| usage(&e))?;
    let rows = table.channels.first().map_or(0, |c| c.values.len());
    stages.stage(&format!(
        "read {rows} rows × {} channels",
        table.channels.len()
    ));
    let plot = LogPlot {
        channels: req.channels,
        // `--panel 'q*,qd*'` once per panel: the patterns of one panel are comma-separated.
        panels: req
            .panels
            .iter()
            .map(|p| p.split(',').map(str::to_string).collect())
            .collect(),
        x: req.x,
        shade: req.shade,
        title: req.title.or_else(|| Some(file_name(&req.log))),
        full_resolution: req.full_resolution,
        ..LogPlot::default()
    };
    let (fig, notes) = plot.figure_and_notes(&table).map_err(|e| usage(&e))?;
    for n in &notes {
        eprintln!("note: {n}");
    }
    let series: usize = fig.panels.iter().map(|p| p.series.len()).sum();
    stages.stage(&format!(
        "drawing {series} channels in {} panels",
        fig.panels.len()
    ));
    let svg = fig.to_svg_string().map_err(|e| usage(&e))?;
    iqv_plot::figure::write_atomically(&req.output, svg.as_bytes()).map_err(|e| usage(&e))?;
    eprintln!(
        "wrote {} ({series} channels, {} panels, {rows} rows, {})",
        req.output.display(),
        fig.panels.len(),
        size(svg.len() as u64)
    );
    Ok(())
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

fn size(bytes: u64) -> String {
    if bytes >= 1 << 20 {
        format!("{:.1} MiB", bytes as f64 / f64::from(1 << 20))
    } else {
        format!("{:.1} KiB", bytes as f64 / 1024.0)
    }
}
