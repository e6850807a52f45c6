//! SVG figures for iqv: a small multi-panel line-plot layer on `plotters` ([`Figure`]), a reader
//! for the CSV logs the runtime's simulators write ([`Table`]), and the mapping from a log to a
//! figure ([`LogPlot`], what `iqv plot` draws).

pub mod figure;
pub mod log_plot;
pub mod table;

pub use figure::{Figure, LineStyle, Panel, PlotError, Series, PALETTE};
pub use log_plot::LogPlot;
pub use table::{Channel, LogError, Table};
