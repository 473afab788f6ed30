//! Reading a gelcrawl recording back: topics, counts, duration, the stored scenario, and the
//! per-cycle steps recomputed from the logged cycle-end states.

use super::messages::RecordKind;
use super::read::{ReadOptions, Recording, read_bytes};
use super::schemas::METADATA_NAME;
use crate::observe::least_squares_slope;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub struct TopicSummary {
    pub topic: String,
    pub schema: String,
    pub messages: u64,
}

/// One cycle as recomputed from the log.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedCycle {
    /// 1-based.
    pub index: usize,
    /// Simulated time of the cycle end \[s\].
    pub t_s: f64,
    /// Centre at the cycle end \[m\].
    pub centre_m: f64,
    /// Centre at the cycle end minus the centre at its start \[m\].
    pub step_m: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Inspection {
    pub bytes: u64,
    pub chunks: usize,
    pub compression: String,
    pub topics: Vec<TopicSummary>,
    /// First and last log time \[ns\].
    pub log_start_ns: u64,
    pub log_end_ns: u64,
    /// Simulated time span of the states \[s\].
    pub simulated_start_s: f64,
    pub simulated_end_s: f64,
    /// The gelcrawl metadata record (version, command line, resolved scenario...).
    pub metadata: BTreeMap<String, String>,
    /// Attachments: name, media type, size in bytes.
    pub attachments: Vec<(String, String, u64)>,
    pub sample_states: u64,
    pub cycles: Vec<LoggedCycle>,
    /// Least-squares step over the cycles (as `gelcrawl run` reports it) \[m\].
    pub mean_step_m: Option<f64>,
}

/// A recording whose records contradict each other: bad input.
fn bad(msg: impl std::fmt::Display) -> crate::Error {
    crate::error::input!("not a readable gelcrawl recording: {msg}")
}

/// Summarises a recording read by [`read`](super::read).
pub fn inspect_recording(r: &Recording) -> crate::Result<Inspection> {
    let (mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut initial_centre: Option<f64> = None;
    let mut ends: Vec<(usize, f64, f64)> = Vec::new();
    let mut sample_states = 0;
    for st in &r.states {
        let m = &st.message;
        t0 = t0.min(m.t_s);
        t1 = t1.max(m.t_s);
        match m.record {
            RecordKind::CycleEnd => {
                let index = m
                    .finished_cycle
                    .ok_or_else(|| bad("a cycle_end state has no finished_cycle"))?;
                ends.push((index as usize, m.t_s, m.centre_m));
            }
            RecordKind::Sample => {
                sample_states += 1;
                if m.t_s == 0.0 && initial_centre.is_none() {
                    initial_centre = Some(m.centre_m);
                }
            }
        }
    }
    ends.sort_by_key(|e| e.0);
    let mut cycles = Vec::with_capacity(ends.len());
    if !ends.is_empty() {
        let mut prev = initial_centre.ok_or_else(|| bad("no state at t = 0"))?;
        for (i, &(index, t_s, centre_m)) in ends.iter().enumerate() {
            if index != i + 1 {
                return Err(bad(format!("cycle-end records skip from {i} to {index}")));
            }
            cycles.push(LoggedCycle {
                index,
                t_s,
                centre_m,
                step_m: centre_m - prev,
            });
            prev = centre_m;
        }
    }
    let centres: Vec<f64> = initial_centre
        .into_iter()
        .chain(cycles.iter().map(|c| c.centre_m))
        .collect();
    let topics = r
        .channels
        .iter()
        .map(|c| TopicSummary {
            topic: c.topic.clone(),
            schema: c.schema_name.clone(),
            messages: c.messages,
        })
        .collect();
    let attachments = r
        .attachments
        .iter()
        .map(|a| (a.name.clone(), a.media_type.clone(), a.data.len() as u64))
        .collect();
    let compression = r
        .chunks
        .first()
        .map(|c| c.compression.clone())
        .unwrap_or_default();
    Ok(Inspection {
        bytes: r.bytes,
        chunks: r.chunks.len(),
        compression,
        topics,
        log_start_ns: r.log_start_ns,
        log_end_ns: r.log_end_ns,
        simulated_start_s: if t0.is_finite() { t0 } else { 0.0 },
        simulated_end_s: if t1.is_finite() { t1 } else { 0.0 },
        metadata: r.metadata.clone(),
        attachments,
        sample_states,
        cycles,
        mean_step_m: least_squares_slope(&centres),
    })
}

/// Reads a recording from its bytes.
pub fn inspect_bytes(data: &[u8]) -> crate::Result<Inspection> {
    inspect_recording(&read_bytes(data, ReadOptions::default())?)
}

/// Reads a recording from a file.
pub fn inspect_file(path: &Path) -> crate::Result<Inspection> {
    // streamed: the file is never held in memory (read::read_file)
    let i = inspect_recording(&super::read::read_file(path, ReadOptions::default())?)
        .map_err(|e| e.context(path.display()))?;
    if !i.metadata.contains_key("gelcrawl_version") {
        return Err(crate::error::input!(
            "{} is an MCAP file but not a gelcrawl recording (it has no `{METADATA_NAME}` \
             metadata record with a gelcrawl_version); inspect it with a general MCAP tool",
            printable(&path.display().to_string())
        ));
    }
    Ok(i)
}

// one escaping for every report that prints user-supplied text (crate::report)
use crate::report::{printable, printable_with};

/// The human-readable summary (`gelcrawl inspect`).
pub fn report(path: &Path, i: &Inspection) -> String {
    let mut o = String::new();
    let meta = |k: &str| printable(i.metadata.get(k).map(String::as_str).unwrap_or("-"));
    let _ = writeln!(
        o,
        "file        {} ({:.1} kB, {} {} chunks)",
        printable(&path.display().to_string()),
        i.bytes as f64 / 1e3,
        i.chunks,
        if i.compression.is_empty() {
            "uncompressed".to_string()
        } else {
            printable(&i.compression)
        }
    );
    let _ = writeln!(o, "written by  gelcrawl {}", meta("gelcrawl_version"));
    let _ = writeln!(o, "command     {}", meta("command_line"));
    let _ = writeln!(
        o,
        "scenario    {} (from {})",
        meta("scenario_name"),
        meta("scenario_file")
    );
    let _ = writeln!(
        o,
        "duration    {:.2} min simulated, {:.2} s of playback (time scale {}, samples every {} s)",
        (i.simulated_end_s - i.simulated_start_s) / 60.0,
        (i.log_end_ns - i.log_start_ns) as f64 / 1e9,
        meta("time_scale"),
        meta("sample_interval_s")
    );
    let _ = writeln!(o, "\ntopics");
    for t in &i.topics {
        let _ = writeln!(
            o,
            "  {:<18} {:<22} {:>7} messages",
            printable(&t.topic),
            printable(&t.schema),
            t.messages
        );
    }
    for (name, media, size) in &i.attachments {
        let _ = writeln!(
            o,
            "attachment  {} ({}, {size} bytes)",
            printable(name),
            printable(media)
        );
    }
    let _ = writeln!(o, "\ncycles recomputed from the logged cycle-end states");
    let _ = writeln!(
        o,
        "{:>5} {:>10} {:>11} {:>10}",
        "cycle", "step [cm]", "centre [cm]", "t [min]"
    );
    // steps and centres to the digits `run`'s report prints (docs/model.md §11 "Printed digits")
    for c in &i.cycles {
        let _ = writeln!(
            o,
            "{:>5} {:>10.3} {:>11.3} {:>10.2}",
            c.index,
            c.step_m * 100.0,
            c.centre_m * 100.0,
            c.t_s / 60.0
        );
    }
    match i.mean_step_m {
        Some(m) if !i.cycles.is_empty() => {
            let _ = writeln!(
                o,
                "mean step (LSQ, cycles 1-{})   {:.4} cm/cycle",
                i.cycles.len(),
                m * 100.0
            );
        }
        _ => {
            let _ = writeln!(o, "no finished cycle in the log");
        }
    }
    let _ = writeln!(o, "\nresolved scenario stored in the file:");
    let scenario = printable_with(
        i.metadata
            .get("resolved_scenario")
            .map(String::as_str)
            .unwrap_or("-"),
        true,
    );
    for line in scenario.lines() {
        let _ = writeln!(o, "  {line}");
    }
    o
}
