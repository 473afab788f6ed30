//! `gelcrawl plot`: publication-style figures (SVG and PNG) of a run, of strain profiles and of
//! a sweep, each with the plotted data as CSV beside it (docs/plots.md).
//!
//! One file per figure kind ([`run`]: trajectory and anchor point; [`profiles`]; [`steps`];
//! [`heatmap`]), [`sweep`] reads `gelcrawl sweep` CSV files. What they share: [`theme`] (font,
//! sizes, colours, looks), [`render`] (the SVG and PNG backends, frames, charts, series) and
//! [`output`] (CSV tables, the overwrite policy); numbers become text in [`crate::format`].
//! Each kind's `figures` renders every figure in memory from a plain options struct and writes
//! nothing; [`write_all`] then writes them all (atomically, each beside its CSV data) and
//! returns the paths, which the CLI lists.

pub mod fit;
pub mod heatmap;
pub mod optimize;
pub mod output;
pub mod profiles;
pub mod render;
pub mod run;
pub mod steps;
pub mod sweep;
pub mod theme;

pub use heatmap::HeatmapOptions;
pub use output::write_all;
pub use profiles::ProfilesOptions;
pub use render::Rendered;
pub use run::RunPlotOptions;
