//! The library's one error type, [`Error`], and its [`Result`] (docs/layout.md "Errors").
//!
//! Every public function returns [`Result`], or a narrower error that converts into [`Error`]
//! with `From` where callers gain from matching it (a scenario's [`ScenarioError`], a run's
//! [`SimError`], a file's [`FileError`], the hot path's allocation-free `VelocityError` and
//! `OdeError`). The variant says what went wrong, and [`Error::kind`] is what the command line
//! maps to its exit status in one place: [`ErrorKind::Input`] 2, [`ErrorKind::Simulation`] and
//! [`ErrorKind::Io`] 1, [`ErrorKind::Interrupted`] 130 (README "Exit status").
//!
//! [`Error::Context`] prefixes a message ("in sweep file s.toml: ...") and keeps the kind of
//! the error it wraps. An interrupted driver keeps what it finished in its [`Interruption`]
//! ([`Error::interruption`]): a comparison's finished points, a sweep's recorded count.

use std::fmt::Display;
use std::path::PathBuf;

use crate::atomic::{FileError, FileErrorKind};
use crate::scenario::ScenarioError;
use crate::simulate::SimError;
use crate::units::UnitError;

/// `Result<T, Error>`, the return type of the library's public functions.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in the library. Each message is one line naming what failed
/// (the field, value and valid range for bad input; the path and OS error for I/O).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a scenario, spec or option out of its range, a refused output path.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A simulation failed (the solver, every grid point, some of a grid's points).
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The OS failed to read or write a file (a full disk, no permission); `message` names the
    /// path and ends with the OS error.
    #[error("{message}")]
    Io {
        path: Option<PathBuf>,
        message: String,
    },
    /// Stopped by its `stop` poll (Ctrl-C, SIGTERM, a deadline), with what was finished.
    #[error(transparent)]
    Interrupted(#[from] Interruption),
    /// `context: source`, of the kind of `source`.
    #[error("{context}: {source}")]
    Context { context: String, source: Box<Error> },
}

/// What kind an [`Error`] is: the command line's exit status (2, 1, 1, 130).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    Input,
    Simulation,
    Io,
    Interrupted,
}

/// Bad input (exit status 2).
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// A scenario that could not be read (its field, value and range).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A quantity whose number or unit could not be read.
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// An output path refused before anything was written ([`FileErrorKind::Refused`]).
    #[error(transparent)]
    Refused(FileError),
    /// Any other bad input (a sweep, calibration or trajectory file, an option), its message
    /// naming the field, the value and what is accepted.
    #[error("{0}")]
    Invalid(String),
}

/// A failed simulation (exit status 1).
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// The time integration failed ([`SimError::Solver`]; an observer's failure is of the
    /// observer's kind, `From<SimError>`).
    #[error(transparent)]
    Run(SimError),
    /// The velocity solve of a state failed (outside a run).
    #[error(transparent)]
    Velocity(#[from] crate::model::VelocityError),
    /// A quasi-static integration failed.
    #[error(transparent)]
    Ode(#[from] crate::quasistatic::ode::OdeError),
    /// diffsol refused to set up a problem (`simulate::problem`).
    #[error("could not set up the diffsol problem: {0}")]
    Setup(#[from] diffsol::DiffsolError),
    /// Some grid points of a comparison or sweep failed (every row is still written).
    #[error(transparent)]
    PointsFailed(#[from] crate::compare::PointsFailed),
    /// Every grid point of an optimisation failed.
    #[error(transparent)]
    GridFailed(#[from] crate::optimize::GridFailed),
    /// Any other failed computation (a fit's residual, a figure that could not be drawn).
    #[error("{0}")]
    Failed(String),
}

/// A stopped computation (exit status 130), with what it finished.
#[derive(Debug, thiserror::Error)]
pub enum Interruption {
    /// A run stopped between two steps ([`SimError::Interrupted`]).
    #[error(transparent)]
    Run(SimError),
    /// A sweep: the points finished so far are in its CSV.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::Interrupted),
    /// A comparison: its finished points, in grid order.
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareInterrupted),
    /// A wait for the other end of a FIFO ([`FileErrorKind::Interrupted`]).
    #[error(transparent)]
    Fifo(FileError),
    /// Another stopped computation (a recording's run), its message.
    #[error("{0}")]
    Stopped(String),
}

impl Error {
    /// Bad input with `message` (naming the field, value and valid range).
    pub fn input(message: impl Into<String>) -> Error {
        Error::Input(InputError::Invalid(message.into()))
    }

    /// A failed computation with `message`.
    pub fn failed(message: impl Into<String>) -> Error {
        Error::Simulation(SimulationError::Failed(message.into()))
    }

    /// An I/O failure of `path`: `message` (naming the path) and the OS error `e`, or the
    /// interruption of a FIFO wait ([`crate::atomic::is_interruption`]).
    pub fn io(path: impl Into<PathBuf>, message: impl Display, e: &std::io::Error) -> Error {
        let message = format!("{message}: {e}");
        if crate::atomic::is_interruption(e) {
            return Error::Interrupted(Interruption::Fifo(FileError {
                kind: FileErrorKind::Interrupted,
                message,
            }));
        }
        Error::Io {
            path: Some(path.into()),
            message,
        }
    }

    /// This error with `path` as the path of an [`Error::Io`] that has none (a [`FileError`]
    /// names its path in its message only); any other error unchanged.
    pub fn at_path(self, path: &std::path::Path) -> Error {
        match self {
            Error::Io {
                path: None,
                message,
            } => Error::Io {
                path: Some(path.to_path_buf()),
                message,
            },
            Error::Context { context, source } => Error::Context {
                context,
                source: Box::new(source.at_path(path)),
            },
            e => e,
        }
    }

    /// Wraps this error as `context: self`, of the same kind.
    pub fn context(self, context: impl Display) -> Error {
        Error::Context {
            context: context.to_string(),
            source: Box::new(self),
        }
    }

    /// The error under every [`Error::Context`].
    pub fn root(&self) -> &Error {
        match self {
            Error::Context { source, .. } => source.root(),
            e => e,
        }
    }

    /// What kind of error this is (the command line's exit status).
    pub fn kind(&self) -> ErrorKind {
        match self.root() {
            Error::Input(_) => ErrorKind::Input,
            Error::Simulation(_) => ErrorKind::Simulation,
            Error::Io { .. } => ErrorKind::Io,
            Error::Interrupted(_) => ErrorKind::Interrupted,
            Error::Context { .. } => unreachable!("root() is not a context"),
        }
    }

    /// The interruption, with what it finished, when this error is one.
    pub fn interruption(&self) -> Option<&Interruption> {
        match self.root() {
            Error::Interrupted(i) => Some(i),
            _ => None,
        }
    }

    /// The failed or interrupted run's [`SimError`], when this error is one (an observer's
    /// failure is the observer's own error instead, `From<SimError>`).
    pub fn sim_error(&self) -> Option<&SimError> {
        match self.root() {
            Error::Simulation(SimulationError::Run(e))
            | Error::Interrupted(Interruption::Run(e)) => Some(e),
            _ => None,
        }
    }
}

impl From<ScenarioError> for Error {
    fn from(e: ScenarioError) -> Error {
        match &e {
            ScenarioError::Io { source, .. } if crate::atomic::is_interruption(source) => {
                Error::Interrupted(Interruption::Fifo(FileError {
                    kind: FileErrorKind::Interrupted,
                    message: e.to_string(),
                }))
            }
            _ => Error::Input(InputError::Scenario(e)),
        }
    }
}

impl From<UnitError> for Error {
    fn from(e: UnitError) -> Error {
        Error::Input(InputError::Unit(e))
    }
}

/// A run's error: an interruption, a solver failure, or its observer's error of the observer's
/// own kind under the context "observer failed at t = ... min" (a recorder's full disk stays
/// [`Error::Io`] with its path: exit 1 and Python's `OSError`, docs/layout.md "Errors").
impl From<SimError> for Error {
    fn from(e: SimError) -> Error {
        match e {
            SimError::Interrupted { .. } => Error::Interrupted(Interruption::Run(e)),
            SimError::Observer { t_min, source } => {
                (*source).context(format_args!("observer failed at t = {t_min:.3} min"))
            }
            SimError::Solver { .. } | SimError::Protocol { .. } => {
                Error::Simulation(SimulationError::Run(e))
            }
        }
    }
}

impl From<FileError> for Error {
    fn from(e: FileError) -> Error {
        match e.kind {
            FileErrorKind::Refused => Error::Input(InputError::Refused(e)),
            FileErrorKind::Io => Error::Io {
                path: None,
                message: e.message,
            },
            FileErrorKind::Interrupted => Error::Interrupted(Interruption::Fifo(e)),
        }
    }
}

macro_rules! simulation_from {
    ($($t:ty),*) => {$(
        impl From<$t> for Error {
            fn from(e: $t) -> Error {
                Error::Simulation(e.into())
            }
        }
    )*};
}
simulation_from!(
    crate::model::VelocityError,
    crate::quasistatic::ode::OdeError,
    crate::compare::PointsFailed,
    crate::optimize::GridFailed
);

macro_rules! interruption_from {
    ($($t:ty),*) => {$(
        impl From<$t> for Error {
            fn from(e: $t) -> Error {
                Error::Interrupted(e.into())
            }
        }
    )*};
}
interruption_from!(
    crate::sweep::Interrupted,
    crate::compare::CompareInterrupted
);

/// Context on a fallible result, as `anyhow::Context` gives it: the error becomes
/// `context: error`. An [`Error`] (or one that converts into it) keeps its kind; a foreign
/// error (TOML, CSV, a number that does not parse, an OS error reading an input) becomes bad
/// input ([`Error::input`]) — an output's OS error takes [`Error::io`] instead.
pub(crate) trait Context<T> {
    // its one caller is in an optional module (parallel)
    #[cfg_attr(not(feature = "parallel"), allow(dead_code))]
    fn context(self, context: impl Display) -> Result<T>;
    fn with_context<C: Display>(self, f: impl FnOnce() -> C) -> Result<T>;
}

/// An error [`Context`] can wrap: the library's own keep their kind, foreign ones are input.
pub(crate) trait Cause {
    fn into_error(self) -> Error;
}

impl Cause for Error {
    fn into_error(self) -> Error {
        self
    }
}

macro_rules! own_cause {
    ($($t:ty),*) => {$(
        impl Cause for $t {
            fn into_error(self) -> Error {
                self.into()
            }
        }
    )*};
}
own_cause!(ScenarioError, SimError, FileError, UnitError);

macro_rules! foreign_cause {
    ($($t:ty),*) => {$(
        impl Cause for $t {
            fn into_error(self) -> Error {
                Error::input(self.to_string())
            }
        }
    )*};
}
foreign_cause!(
    toml::de::Error,
    csv::Error,
    serde_json::Error,
    std::num::ParseIntError,
    std::num::ParseFloatError,
    String
);

/// An OS error reading an input: bad input (a missing or unreadable file), or the interruption
/// of a FIFO wait.
impl Cause for std::io::Error {
    fn into_error(self) -> Error {
        if crate::atomic::is_interruption(&self) {
            return Error::Interrupted(Interruption::Fifo(FileError {
                kind: FileErrorKind::Interrupted,
                message: self.to_string(),
            }));
        }
        Error::input(self.to_string())
    }
}

#[cfg(feature = "parallel")]
foreign_cause!(rayon::ThreadPoolBuildError);

/// A foreign error as bad input (its message), for `map_err` where no context is added.
pub(crate) fn foreign(e: impl Cause) -> Error {
    e.into_error()
}

/// A missing value: bad input with the context as its message.
impl<T> Context<T> for Option<T> {
    fn context(self, context: impl Display) -> Result<T> {
        self.ok_or_else(|| Error::input(context.to_string()))
    }

    fn with_context<C: Display>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.ok_or_else(|| Error::input(f().to_string()))
    }
}

impl<T, E: Cause> Context<T> for std::result::Result<T, E> {
    fn context(self, context: impl Display) -> Result<T> {
        self.map_err(|e| e.into_error().context(context))
    }

    fn with_context<C: Display>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.map_err(|e| e.into_error().context(f()))
    }
}

/// Returns early with bad input: `bail!("{key} = {value} is out of range: ...")`.
macro_rules! bail {
    ($($arg:tt)*) => {
        return Err($crate::error::Error::input(format!($($arg)*)))
    };
}
pub(crate) use bail;

/// Bad input from a format string, for `ok_or_else` and `map_err`.
macro_rules! input {
    ($($arg:tt)*) => {
        $crate::error::Error::input(format!($($arg)*))
    };
}
pub(crate) use input;

/// A recording that could not be written: of the kind of its output failure or of its run.
#[cfg(feature = "record")]
impl From<crate::record::RecordError> for Error {
    fn from(e: crate::record::RecordError) -> Error {
        use crate::record::RecordError;
        let message = e.to_string();
        match e {
            RecordError::Output { kind, .. } => FileError { kind, message }.into(),
            RecordError::Run { source, .. } => Error::from(*source).context_replaced(message),
        }
    }
}

impl Error {
    /// This error's kind with `message` as its whole text (a specific error's own wording); an
    /// I/O error keeps its path.
    #[cfg(feature = "record")]
    fn context_replaced(self, message: String) -> Error {
        match self.kind() {
            ErrorKind::Input => Error::input(message),
            ErrorKind::Simulation => Error::failed(message),
            ErrorKind::Io => Error::Io {
                path: match self.root() {
                    Error::Io { path, .. } => path.clone(),
                    _ => None,
                },
                message,
            },
            ErrorKind::Interrupted => Error::Interrupted(Interruption::Stopped(message)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disk_full() -> Error {
        Error::io(
            "rec.mcap",
            "cannot write rec.mcap",
            &std::io::Error::from_raw_os_error(28),
        )
    }

    /// An observer's failure is of the observer's kind: a full disk stays I/O with its path
    /// (exit 1, Python's OSError), an observer's interruption an interruption (exit 130), bad
    /// input bad input (exit 2); the message keeps the step loop's wording.
    #[test]
    fn an_observer_failure_keeps_the_observer_error() {
        let observer = |source: Error| SimError::Observer {
            t_min: 1.5,
            source: Box::new(source),
        };
        let e = Error::from(observer(disk_full()));
        assert_eq!(e.kind(), ErrorKind::Io);
        assert!(
            matches!(e.root(), Error::Io { path: Some(p), .. } if p == std::path::Path::new("rec.mcap")),
            "{e:?}"
        );
        assert!(e.sim_error().is_none());
        let m = e.to_string();
        assert!(
            m.starts_with("observer failed at t = 1.500 min: cannot write rec.mcap: ")
                && m.contains("(os error 28)"),
            "{m}"
        );
        let fifo = Error::Interrupted(Interruption::Fifo(FileError {
            kind: FileErrorKind::Interrupted,
            message: "interrupted while waiting".into(),
        }));
        assert_eq!(Error::from(observer(fifo)).kind(), ErrorKind::Interrupted);
        assert_eq!(
            Error::from(observer(Error::input("x = 2 is out of range"))).kind(),
            ErrorKind::Input
        );
        // the solver's own failure is still a simulation failure carrying its SimError
        let solver = Error::from(SimError::Solver {
            method: "bdf".into(),
            t_min: 2.0,
            cycle: 1,
            phase: "swell".into(),
            reason: "step size too small".into(),
            hint: String::new(),
        });
        assert_eq!(solver.kind(), ErrorKind::Simulation);
        assert!(solver.sim_error().is_some());
    }

    /// `at_path` gives a path-less I/O error (a [`FileError`]'s) its path, under any context,
    /// and leaves every other error and an existing path alone.
    #[test]
    fn at_path_fills_only_a_missing_io_path() {
        let file = Error::from(FileError::io("cannot write a.svg: No space left on device"));
        let e = file.context("plot").at_path(std::path::Path::new("a.svg"));
        assert_eq!(e.kind(), ErrorKind::Io);
        assert!(
            matches!(e.root(), Error::Io { path: Some(p), .. } if p == std::path::Path::new("a.svg"))
        );
        assert_eq!(
            e.to_string(),
            "plot: cannot write a.svg: No space left on device"
        );
        let kept = disk_full().at_path(std::path::Path::new("other"));
        assert!(
            matches!(kept.root(), Error::Io { path: Some(p), .. } if p == std::path::Path::new("rec.mcap"))
        );
        assert_eq!(
            Error::input("bad")
                .at_path(std::path::Path::new("a.svg"))
                .kind(),
            ErrorKind::Input
        );
    }
}
