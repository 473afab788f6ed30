//! Recording a run as an MCAP file that replays in Foxglove (docs/foxglove.md), and reading
//! one back ([`inspect`]).
//!
//! The file is written to a temporary file beside the requested name and renamed over it only
//! when complete, so an interrupted or failed run never leaves a truncated file there, and a
//! file already under that name stays as it was.

pub mod inspect;
pub mod messages;
pub mod read;
pub mod scene;
pub mod schemas;

use crate::derived::Derived;
use crate::physics::Physics;
use crate::scenario::{Scenario, to_resolved_toml};
use crate::schedule::Phase;
use crate::simulate::{self, RunResult, SimError, StepEvent, StepObserver};
use crate::trajectory::Sample;
use messages::{LOG_INFO, LogMessage, ProfileMessage, RecordKind, StateMessage, Time, phase_name};
use scene::StrainScale;
use schemas::*;
use std::collections::BTreeMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// What the file says about where it came from.
#[derive(Debug, Clone)]
pub struct RecordConfig {
    /// The command line that produced the run.
    pub command_line: String,
    /// The scenario file's name: the name of the attachment, which holds the scenario as run
    /// (every `--set` override and `--time-scale` applied, every default filled in).
    pub scenario_file_name: String,
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordStats {
    pub path: PathBuf,
    pub bytes: u64,
    /// Messages per topic.
    pub messages: BTreeMap<String, u64>,
}

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// Refused before the run (a bad path, bad output settings), a failed write (a full disk:
    /// the OS error is in the message) or interrupted waiting for a FIFO's reader: `kind`.
    #[error("cannot write the recording {}: {message}", path.display())]
    Output {
        path: PathBuf,
        kind: crate::atomic::FileErrorKind,
        message: String,
    },
    #[error("{source}; the recording {} was not written", path.display())]
    Run {
        path: PathBuf,
        source: Box<SimError>,
    },
}

/// Log time \[ns\] of simulated time `t` \[s\] at `time_scale` simulated seconds per second of
/// playback. The log time starts at 0 (the Unix epoch) with the run, so the same command writes
/// the same file; at the default scale of 60 the app's clock reads the simulated time, hours and
/// minutes, in its minutes and seconds (docs/foxglove.md, "Timing").
pub fn log_time_ns(t: f64, time_scale: f64) -> u64 {
    (t.max(0.0) / time_scale * 1e9).round() as u64
}

/// Expected number of fixed-interval samples of a run of `duration` at `interval`.
pub fn expected_samples(duration: f64, interval: f64) -> u64 {
    (duration / interval * (1.0 + 1e-12)).floor() as u64 + 1
}

struct Channel {
    id: u16,
    sequence: u32,
}

/// A [`StepObserver`] that writes the MCAP messages as the samples and steps come (nothing of
/// the run is kept) and forwards every step to `inner`.
struct Recorder<'a, W: Write + std::io::Seek> {
    writer: mcap::Writer<W>,
    /// The recording's path: the path of a failed write's I/O error ([`Recorder::write_failed`]).
    path: PathBuf,
    inner: &'a mut dyn StepObserver,
    channels: [Channel; 4],
    counts: [u64; 4],
    time_scale: f64,
    interval: f64,
    cycles: u32,
    end: f64,
    scale: StrainScale,
    profile: ProfileMessage,
    phase: Option<Phase>,
    buf: Vec<u8>,
}

/// What the scene's text label says.
struct Label {
    cycle: usize,
    phase: Phase,
    last_step_m: Option<f64>,
}

impl Label {
    fn text(&self, t: f64, cycles: u32) -> String {
        format!(
            "t = {:.2} min   cycle {}/{} ({})   last step {}",
            t / 60.0,
            self.cycle,
            cycles,
            phase_name(self.phase),
            match self.last_step_m {
                Some(s) => format!("{:.4} cm", s * 100.0),
                None => "-".into(),
            }
        )
    }
}

const STATE: usize = 0;
const PROFILE: usize = 1;
const SCENE: usize = 2;
const LOG: usize = 3;

/// The MCAP writer's error with its cause (the OS error of a failed write: "No space left on
/// device (os error 28)"), which its own message leaves out.
fn mcap_err(e: mcap::McapError) -> String {
    match std::error::Error::source(&e) {
        Some(cause) => format!("MCAP write failed: {e}: {cause}"),
        None => format!("MCAP write failed: {e}"),
    }
}

impl<'a, W: Write + std::io::Seek> Recorder<'a, W> {
    fn new(
        w: W,
        path: &Path,
        s: &Scenario,
        physics: &Physics,
        cfg: &RecordConfig,
        inner: &'a mut dyn StepObserver,
    ) -> Result<Self, String> {
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(format!("gelcrawl {}", env!("CARGO_PKG_VERSION")))
            .create(w)
            .map_err(mcap_err)?;
        // the metadata and the attachment first: written after a channel, either would close
        // the chunk holding the schema and channel records, leaving a chunk without messages and
        // without a message index, which Foxglove refuses to play
        let resolved = to_resolved_toml(s);
        let mut meta = BTreeMap::new();
        meta.insert("gelcrawl_version".into(), env!("CARGO_PKG_VERSION").into());
        meta.insert("command_line".into(), cfg.command_line.clone());
        meta.insert("scenario_name".into(), s.name.clone());
        meta.insert("scenario_file".into(), cfg.scenario_file_name.clone());
        meta.insert("resolved_scenario".into(), resolved.clone());
        meta.insert("time_scale".into(), format!("{:?}", s.output.time_scale));
        meta.insert(
            "sample_interval_s".into(),
            format!("{:?}", s.output.sample_interval),
        );
        meta.insert("cycles".into(), s.schedule.cycles.to_string());
        meta.insert("duration_s".into(), format!("{:?}", s.duration()));
        writer
            .write_metadata(&mcap::records::Metadata {
                name: METADATA_NAME.into(),
                metadata: meta,
            })
            .map_err(mcap_err)?;
        writer
            .attach(&mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: cfg.scenario_file_name.clone(),
                media_type: "application/toml".into(),
                data: std::borrow::Cow::Borrowed(resolved.as_bytes()),
            })
            .map_err(mcap_err)?;
        let mut ids = [0u16; 4];
        for (k, (topic, name, data)) in channel_schemas().iter().enumerate() {
            let schema = writer
                .add_schema(name, "jsonschema", data.as_bytes())
                .map_err(mcap_err)?;
            ids[k] = writer
                .add_channel(schema, topic, "json", &BTreeMap::new())
                .map_err(mcap_err)?;
        }
        let d = Derived::from_physics(physics);
        Ok(Recorder {
            writer,
            path: path.to_path_buf(),
            inner,
            channels: ids.map(|id| Channel { id, sequence: 0 }),
            counts: [0; 4],
            time_scale: s.output.time_scale,
            interval: s.output.sample_interval,
            cycles: s.schedule.cycles,
            end: if s.schedule.protocol.is_some() {
                f64::INFINITY
            } else {
                s.duration()
            },
            scale: StrainScale::new(d.eps_collapsed, d.eps_swollen),
            profile: ProfileMessage::default(),
            phase: None,
            buf: Vec::new(),
        })
    }

    fn write_json<T: serde::Serialize + ?Sized>(
        &mut self,
        k: usize,
        t: f64,
        msg: &T,
    ) -> Result<(), String> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg).map_err(|e| format!("JSON encoding: {e}"))?;
        let data = std::mem::take(&mut self.buf);
        let r = self.write_bytes(k, t, &data);
        self.buf = data;
        r
    }

    fn write_bytes(&mut self, k: usize, t: f64, data: &[u8]) -> Result<(), String> {
        let ns = log_time_ns(t, self.time_scale);
        let ch = &mut self.channels[k];
        let header = mcap::records::MessageHeader {
            channel_id: ch.id,
            sequence: ch.sequence,
            log_time: ns,
            publish_time: ns,
        };
        ch.sequence += 1;
        self.counts[k] += 1;
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(mcap_err)
    }

    fn log(&mut self, t: f64, message: String) -> Result<(), String> {
        let msg = LogMessage {
            timestamp: Time::from_ns(log_time_ns(t, self.time_scale)),
            level: LOG_INFO,
            message,
            name: "gelcrawl".into(),
            file: String::new(),
            line: 0,
        };
        self.write_json(LOG, t, &msg)
    }

    /// A failed write (the mcap writer's message, with the OS error): an I/O failure of the
    /// recording's path, which the run's error carries out of the observer (`SimError::Observer`)
    /// to the exit code 1 and Python's `OSError`.
    fn write_failed(&self, message: String) -> crate::Error {
        crate::Error::Io {
            path: Some(self.path.clone()),
            message,
        }
    }

    fn finish(mut self) -> Result<(W, BTreeMap<String, u64>), String> {
        self.writer.finish().map_err(mcap_err)?;
        let counts = TOPICS
            .iter()
            .zip(self.counts)
            .map(|(t, c)| (t.to_string(), c))
            .collect();
        Ok((self.writer.into_inner(), counts))
    }
}

impl<W: Write + std::io::Seek> StepObserver for Recorder<'_, W> {
    fn step(&mut self, e: &StepEvent) -> crate::Result<()> {
        self.inner.step(e)?;
        let t = e.snapshot.t;
        if let Some(c) = e.finished_cycle {
            let state = StateMessage::new(&e.as_sample(), RecordKind::CycleEnd, Some(c));
            self.write_json(STATE, t, &state)
                .map_err(|m| self.write_failed(m))?;
            self.log(
                t,
                format!(
                    "cycle {}/{} finished at t = {:.2} min: step {:.4} cm, centre {:.4} cm, length {:.4} cm",
                    c.index,
                    self.cycles,
                    t / 60.0,
                    c.step_m * 100.0,
                    c.centre_m * 100.0,
                    c.length_m * 100.0
                ),
            ).map_err(|m| self.write_failed(m))?;
        }
        // the phase just after this step: a switch is logged at the step that reaches it
        if t < self.end * (1.0 - 1e-12) {
            let sched = e.crawler.schedule();
            // under the protocol the end is an event (infinite here) and the switch is known
            // once the step reaching it is accepted (docs/model.md §13)
            let just = 1e-9
                * if self.end.is_finite() {
                    self.end.max(1.0)
                } else {
                    t.max(1.0)
                };
            let after = sched.phase(t + just);
            let cycle = sched.cycle_of(t + just) + 1;
            // (the protocol's last return event switches to a cycle that is not run)
            if self.phase != Some(after) && cycle as u64 <= u64::from(self.cycles) {
                self.phase = Some(after);
                self.log(
                    t,
                    format!(
                        "{} phase begins at t = {:.2} min (cycle {cycle}/{})",
                        phase_name(after),
                        t / 60.0,
                        self.cycles
                    ),
                )
                .map_err(|m| self.write_failed(m))?;
            }
        }
        Ok(())
    }

    fn sample_interval(&self) -> Option<f64> {
        Some(self.interval)
    }

    fn sample(&mut self, e: &Sample) -> crate::Result<()> {
        // an inner observer that samples (the ParaView series) gets the recording's samples
        if self.inner.sample_interval().is_some() {
            self.inner.sample(e)?;
        }
        let t = e.snapshot.t;
        if self.phase.is_none() {
            self.phase = Some(e.phase);
            self.log(
                t,
                format!(
                    "run started: {} cycles, {} phase (cycle 1/{}), bath {:.2} degC",
                    self.cycles,
                    phase_name(e.phase),
                    self.cycles,
                    e.bath_temperature - 273.15
                ),
            )
            .map_err(|m| self.write_failed(m))?;
        }
        // the sampler labels a sample at a cycle end as the ending cycle's (crate::trajectory)
        let state = StateMessage::new(e, RecordKind::Sample, None);
        self.write_json(STATE, t, &state)
            .map_err(|m| self.write_failed(m))?;
        self.profile.fill(e);
        let mut profile = std::mem::take(&mut self.buf);
        profile.clear();
        let encoded = serde_json::to_writer(&mut profile, &self.profile)
            .map_err(|e| format!("JSON encoding: {e}"));
        let written = encoded.and_then(|()| self.write_bytes(PROFILE, t, &profile));
        self.buf = profile;
        written.map_err(|m| self.write_failed(m))?;
        let label = Label {
            cycle: e.cycle + 1,
            phase: e.phase,
            last_step_m: e.last_step_m(),
        };
        let ns = log_time_ns(t, self.time_scale);
        let scene = scene::scene_update(e, ns, &self.scale, &label.text(t, self.cycles));
        self.write_json(SCENE, t, &scene)
            .map_err(|m| self.write_failed(m))
    }
}

fn output_error(path: &Path, message: impl Into<String>) -> RecordError {
    output_failure(path, crate::atomic::FileErrorKind::Io, message)
}

fn output_failure(
    path: &Path,
    kind: crate::atomic::FileErrorKind,
    message: impl Into<String>,
) -> RecordError {
    RecordError::Output {
        path: path.to_path_buf(),
        kind,
        message: message.into(),
    }
}

/// Runs `s` and records it to `path` (written to a temporary file beside it, renamed when
/// complete). Every accepted step is also passed to `inner` (e.g. a progress bar).
pub fn record_run(
    s: &Scenario,
    cfg: &RecordConfig,
    path: &Path,
    inner: &mut dyn StepObserver,
    stop: &dyn Fn() -> bool,
) -> Result<(RunResult, RecordStats), RecordError> {
    use crate::atomic::FileErrorKind::Refused;
    if !(s.output.time_scale.is_finite() && s.output.time_scale > 0.0) {
        return Err(output_failure(
            path,
            Refused,
            "output.time_scale must be positive",
        ));
    }
    if !(s.output.sample_interval.is_finite() && s.output.sample_interval > 0.0) {
        return Err(output_failure(
            path,
            Refused,
            "output.sample_interval must be positive",
        ));
    }
    // a regular file (or a symlink's target) is written beside and renamed into place; a
    // device or FIFO is written through (crate::atomic)
    let out = crate::atomic::OutputFile::create(path).map_err(|e| {
        let prefix = format!("cannot write {}: ", path.display());
        output_failure(
            path,
            e.kind,
            e.message.strip_prefix(&prefix).unwrap_or(&e.message),
        )
    })?;
    let file = out
        .file()
        .try_clone()
        .map_err(|e| output_error(path, e.to_string()))?;
    // the physics resolved once, for the recording's strain scale and the run
    let physics = Physics::new(s);
    let mut recorder = Recorder::new(BufWriter::new(file), path, s, &physics, cfg, inner)
        .map_err(|m| output_error(path, m))?;
    let result = simulate::run_physics(&physics, &mut recorder, stop);
    // on any error `out` is dropped here, which deletes the temporary file
    let result = result.map_err(|source| RecordError::Run {
        path: path.to_path_buf(),
        source: Box::new(source),
    })?;
    let (w, messages) = recorder.finish().map_err(|m| output_error(path, m))?;
    w.into_inner()
        .map_err(|e| output_error(path, e.error().to_string()))?;
    let bytes = out
        .commit()
        .map_err(|e| output_failure(path, e.kind, e.message))?;
    Ok((
        result,
        RecordStats {
            path: path.to_path_buf(),
            bytes,
            messages,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seekable writer on a disk that fills after `room` bytes: writes beyond fail with the
    /// OS's "No space left on device".
    struct Full {
        data: std::io::Cursor<Vec<u8>>,
        room: u64,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.data.position() + buf.len() as u64 > self.room {
                return Err(std::io::Error::from_raw_os_error(28));
            }
            self.data.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl std::io::Seek for Full {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.data.seek(pos)
        }
    }

    /// The recorder's write failure mid-run comes out of the step loop as the recorder's own
    /// I/O error with the recording's path (it once became a string, and a simulation
    /// failure; CHANGELOG.md): through `SimError::Observer` and `record_run`'s `RecordError::Run`
    /// into `gelcrawl::Error`, of kind I/O (exit 1, Python's OSError).
    #[test]
    fn a_full_disk_mid_run_is_an_io_error_of_the_recording() {
        let s = crate::scenario::load(None, &["schedule.cycles=2".to_string()])
            .unwrap()
            .scenario;
        let physics = Physics::new(&s);
        let cfg = RecordConfig {
            command_line: "test".into(),
            scenario_file_name: "s.toml".into(),
        };
        let path = Path::new("dir/rec.mcap");
        let mut quiet = |_: &StepEvent| -> crate::Result<()> { Ok(()) };
        // room for the header, metadata and attachment; the first chunk does not fit
        let w = Full {
            data: Default::default(),
            room: 32 << 10,
        };
        let mut recorder = Recorder::new(BufWriter::new(w), path, &s, &physics, &cfg, &mut quiet)
            .expect("the header fits");
        let source = simulate::run_physics(&physics, &mut recorder, &|| false)
            .expect_err("the disk fills during the run");
        assert!(
            matches!(&source, SimError::Observer { t_min, .. } if *t_min > 0.0),
            "{source:?}"
        );
        let e = crate::Error::from(RecordError::Run {
            path: path.to_path_buf(),
            source: Box::new(source),
        });
        assert_eq!(e.kind(), crate::ErrorKind::Io, "{e:?}");
        assert!(
            matches!(e.root(), crate::Error::Io { path: Some(p), .. } if p == path),
            "{e:?}"
        );
        let m = e.to_string();
        assert!(
            m.starts_with("observer failed at t = ")
                && m.contains("No space left on device (os error 28)")
                && m.ends_with("; the recording dir/rec.mcap was not written"),
            "{m}"
        );
    }
}
