//! gelcrawl: a time-dependent simulator of temperature-driven hydrogel crawlers in ratcheted
//! channels, after Vernerey & Shen (2017), "The mechanics of hydrogel crawlers in confined
//! environment", J. R. Soc. Interface 14:20170242.
//!
//! A PNIPAAm cylinder squeezed into a channel swells when the bath is cooled below its LCST and
//! shrinks when heated; asymmetric wall friction turns that breathing into forward steps. The
//! library integrates the full time-dependent model (docs/model.md) and measures the step per
//! cycle, the speed, the anchor points, the strains and friction locking. SI units throughout.
//!
//! # Example: scenario → run → steps
//!
//! ```
//! use gelcrawl::scenario;
//! use gelcrawl::simulate::{self, StepEvent};
//!
//! // the embedded default (the paper's c = 0.67, s/w = 0.5 experiment) with overrides, as
//! // `gelcrawl run --set KEY=VALUE` takes them; here a coarse, short run
//! let overrides = ["numerics.elements=20", "schedule.cycles=2"].map(String::from);
//! let s = scenario::load(None, &overrides)?.scenario;
//!
//! // an observer sees every accepted step (a progress bar, a recorder); `stop` is polled
//! // between steps (Ctrl-C)
//! let mut observer = |_: &StepEvent| -> gelcrawl::Result<()> { Ok(()) };
//! let run = simulate::run(&s, &mut observer, &|| false)?;
//!
//! assert_eq!(run.cycles.len(), 2);
//! for c in &run.cycles {
//!     // the step of each cycle [m]: forward, and below a centimetre for a 4 cm particle
//!     assert!(c.step_m.is_finite() && c.step_m > 0.0 && c.step_m < 0.01, "{}", c.step_m);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! `examples/steps_vs_ratchet.rs` runs the same over several ratchet designs.
//!
//! # Layout
//!
//! The numerical core, laid out by the physics: [`scenario`] (schema, units, validation and
//! the one loader, [`scenario::load`]), [`geometry`] and [`material`] (constitutive laws),
//! [`friction`], [`schedule`] (temperature), [`physics`] (a scenario resolved once into the one bundle of
//! coefficients every model takes), [`model`] (the discretised equations),
//! [`linsolve`] (the O(N) Newton solver), [`simulate`] (time stepping), [`observe`] (anchor
//! points, steps, locking), [`quasistatic`] (the paper's quasi-static theory), [`derived`] and
//! [`report`] (derived quantities and the text reports). Drivers over it: [`compare`] (dynamic
//! vs quasi-static vs measured, over grids) and [`sweep`] (resumable design studies), their
//! independent points spread over cores by [`parallel`]. Output formats: `record` (MCAP
//! recordings for Foxglove) and `plot` (SVG/PNG figures), [`atomic`] (whole-file writes);
//! [`display`] is what every picture of a run shares (the strain colour scale, the ridges), for
//! the Foxglove scene and the browser explorer (web/).
//!
//! Every public function returns [`Result`], i.e. `Result<T, `[`Error`]`>` ([`error`]: bad
//! input, a failed simulation, an I/O failure or an interruption, each a variant), or a narrower
//! error that converts into [`Error`].
//!
//! The library prints nothing and parses no command line: entry points take plain option
//! structs ([`compare::CompareOptions`], [`sweep::SweepOptions`], `plot::*Options`) and return
//! data; progress goes through observer traits ([`simulate::StepObserver`],
//! [`sweep::SweepObserver`]). The `gelcrawl` binary (src/cli/) owns arguments, printing,
//! progress bars and exit codes; tests/architecture.rs enforces the split.
//!
//! # Cargo features
//!
//! - `cli` (default): the `gelcrawl` binary only (clap, indicatif, ctrlc, and the
//!   `gelcrawl-portable-math` crate); the library never uses it. Implies `record`, `plot`.
//! - `record` (default): the `record` module, MCAP recordings (mcap, zstd).
//! - `plot` (default): the `plot` module, figures (plotters, png, the DejaVu font); with
//!   `record`, `plot run --mcap` reads recordings.
//! - `parallel` (default): grid points on all cores (rayon); without it they run one after the
//!   other with the same results.
//! - `files` (implied by `record` and `plot`): whole-file writes through the tempfile crate
//!   ([`atomic`]); without it a sweep's files are still replaced atomically.
//!
//! `cargo build --lib --no-default-features` builds the core (scenario, physics, model,
//! simulate, observe, quasistatic, compare, sweep) without any of them.
//!
//! # Maths library
//!
//! The library calls the platform's `exp`, `log`, `pow`, …: linking it changes no program's
//! maths. The `gelcrawl` binary, the Python extension and the browser explorer take them from
//! the `libm` crate instead, so their numbers agree bit for bit; a program opts in with
//! `use gelcrawl_portable_math as _;` (portable-math/, docs/model.md §11).

// The library prints nothing (src/cli/ does): a print is a lint error outside src/cli/.
#![deny(clippy::print_stdout, clippy::print_stderr, clippy::dbg_macro)]
// Index loops mirror the discretisation's subscripts (element e, node i) in the formulas.
#![allow(clippy::needless_range_loop)]

pub mod atomic;
pub mod counters;
pub mod derived;
pub mod display;
pub mod error;
pub mod estimate;
pub use error::{Error, ErrorKind, Result};
pub mod format;
pub mod friction;
pub mod geometry;
// grid axes and points (compare, sweep, fit, optimize, plot)
pub mod grid;
pub mod heat;
pub mod limits;
pub mod linsolve;
pub mod material;
pub mod model;
pub mod observe;
pub mod optim1d;
pub mod parallel;
// the periodic steady state by Newton-Krylov shooting (docs/periodic.md)
pub mod periodic;
pub mod physics;
#[cfg(feature = "record")]
pub mod record;
pub mod report;

pub mod scenario;
pub mod schedule;
pub mod simulate;
pub mod trajectory;
pub mod units;
#[cfg(feature = "vtk")]
pub mod vtk;

// the quasi-static reference theory and the dynamic-vs-quasi-static comparison
pub mod compare;
pub mod quasistatic;

// design studies over parameter grids
pub mod sweep;
// calibration against measurements and design optimisation (docs/fit.md)
pub mod fit;
pub mod optimize;
// the paper's checkable claims run on the model (docs/validation.md)
pub mod validate;
// figures (SVG, PNG and their CSV data)
#[cfg(feature = "plot")]
pub mod plot;
