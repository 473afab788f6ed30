//! `gelcrawl plot`: publication-style figures (SVG and PNG) of a run, of strain profiles and of
//! a sweep, each with the plotted data as CSV beside it (docs/plots.md).
//!
//! One file per figure kind ([`run`]: trajectory and anchor point; [`profiles`]; [`steps`];
//! [`heatmap`]), [`sweep`] reads `gelcrawl sweep` CSV files, [`style`] holds what they share.
//! Each kind's `figures` renders every figure in memory from a plain options struct and writes
//! nothing; [`write_all`] then writes them all (atomically, each beside its CSV data) and
//! returns the paths, which the CLI lists.

pub mod fit;
pub mod heatmap;
pub mod optimize;
pub mod profiles;
pub mod run;
pub mod steps;
pub mod style;
pub mod sweep;

pub use heatmap::HeatmapOptions;
pub use profiles::ProfilesOptions;
pub use run::RunPlotOptions;
pub use style::{Rendered, write_all};
