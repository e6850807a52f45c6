//! SVG figures for iqv: a small multi-panel line-plot layer on `plotters` ([`Figure`]), a reader
//! for the CSV logs the runtime's simulators write ([`Table`]), and the mapping from a log to a
//! figure ([`LogPlot`], what `iqv plot` draws).

mod axis;
mod draw;
pub mod figure;
pub mod layout;
pub mod log_plot;
pub mod table;

pub use figure::{Figure, LineStyle, Panel, PlotError, Series, PALETTE};
pub use layout::{axis_unit, AxisMap, Layout, PanelLayout, Rect, SeriesLayout};
pub use log_plot::LogPlot;
pub use table::{Channel, LogError, Table};
