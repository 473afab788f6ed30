//! MCAP recording: a run's file read back with the `mcap` crate has every topic, monotone log
//! times, the expected message counts, and states whose centre and steps match the run's own
//! result exactly; every message validates against its channel's JSON schema and the scene and
//! log messages against Foxglove's official schemas; failed and interrupted recordings leave no
//! file and keep an existing one.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use gelcrawl::record::inspect::inspect_file;
use gelcrawl::record::messages::{PhaseName, RecordKind};
use gelcrawl::record::read::{ReadOptions, Recording, read_bytes};
use gelcrawl::record::schemas::*;
use gelcrawl::record::{self, RecordConfig, RecordError, RecordStats, log_time_ns};
use gelcrawl::scenario::{Scenario, to_resolved_toml};
use gelcrawl::simulate::{RunResult, SimError, StepEvent};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn config() -> RecordConfig {
    RecordConfig {
        command_line: "gelcrawl run -o run.mcap".into(),
        scenario_file_name: "paper-c0.67-sw0.5.toml".into(),
    }
}

fn no_progress() -> impl FnMut(&StepEvent) -> gelcrawl::Result<()> {
    |_e: &StepEvent| Ok(())
}

struct Recorded {
    _dir: tempfile::TempDir,
    path: PathBuf,
    data: Vec<u8>,
    scenario: Scenario,
    result: RunResult,
    stats: RecordStats,
    /// The raw JSON payloads (for the schema validation)
    msgs: Vec<Msg>,
    /// The typed messages, read by the library's reader
    rec: Recording,
}

/// One recording of the default scenario, shared by the tests of this file.
fn recorded() -> &'static Recorded {
    static R: OnceLock<Recorded> = OnceLock::new();
    R.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.mcap");
        let scenario = Scenario::embedded_default();
        let (result, stats) =
            record::record_run(&scenario, &config(), &path, &mut no_progress(), &|| false)
                .expect("the default scenario records");
        let data = std::fs::read(&path).unwrap();
        let msgs = messages(&data);
        let rec = read_bytes(&data, ReadOptions { profiles: true }).expect("reads back");
        Recorded {
            msgs,
            rec,
            _dir: dir,
            path,
            data,
            scenario,
            result,
            stats,
        }
    })
}

struct Msg {
    topic: String,
    log_time: u64,
    json: serde_json::Value,
}

fn messages(data: &[u8]) -> Vec<Msg> {
    mcap::MessageStream::new(data)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            Msg {
                topic: m.channel.topic.clone(),
                log_time: m.log_time,
                json: serde_json::from_slice(&m.data).expect("payload is JSON"),
            }
        })
        .collect()
}

fn samples(s: &Scenario) -> u64 {
    record::expected_samples(s.duration(), s.output.sample_interval)
}

#[test]
fn every_topic_with_the_expected_counts_and_monotone_log_times() {
    let r = recorded();
    let s = &r.scenario;
    let n = samples(s);
    let cycles = s.schedule.cycles as u64;
    assert_eq!(n, 769, "64 min at 5 s");
    let msgs = &r.msgs;
    let mut counts: BTreeMap<&str, u64> = BTreeMap::new();
    for m in msgs {
        *counts.entry(m.topic.as_str()).or_default() += 1;
    }
    let expected: BTreeMap<&str, u64> = [
        (TOPIC_STATE, n + cycles),
        (TOPIC_PROFILE, n),
        (TOPIC_SCENE, n),
        (TOPIC_LOG, 3 * cycles),
    ]
    .into_iter()
    .collect();
    assert_eq!(counts, expected);
    let stats: BTreeMap<&str, u64> = r
        .stats
        .messages
        .iter()
        .map(|(k, v)| (k.as_str(), *v))
        .collect();
    assert_eq!(stats, expected, "reported counts");
    assert!(
        msgs.windows(2).all(|w| w[0].log_time <= w[1].log_time),
        "log times never decrease"
    );
    // samples at k * dt, log time = simulated time / time scale
    let dt = s.output.sample_interval;
    let states: Vec<&Msg> = msgs
        .iter()
        .filter(|m| m.topic == TOPIC_STATE && m.json["record"] == "sample")
        .collect();
    for (k, m) in states.iter().enumerate() {
        let t = m.json["t_s"].as_f64().unwrap();
        assert!(
            (t - k as f64 * dt).abs() < 1e-9 * s.duration(),
            "sample {k} at {t}"
        );
        assert_eq!(m.log_time, log_time_ns(t, s.output.time_scale));
    }
    let last = msgs.iter().map(|m| m.log_time).max().unwrap();
    assert_eq!(last, log_time_ns(s.duration(), s.output.time_scale));
    assert_eq!(last, 64_000_000_000, "the default run replays in 64 s");
}

#[test]
fn cycle_end_states_match_the_run_exactly() {
    let r = recorded();
    let msgs = &r.msgs;
    let ends: Vec<_> = r
        .rec
        .states
        .iter()
        .filter(|m| m.message.record == RecordKind::CycleEnd)
        .collect();
    assert_eq!(ends.len(), r.result.cycles.len());
    for (e, c) in ends.iter().zip(&r.result.cycles) {
        let e = &e.message;
        assert_eq!(e.finished_cycle, Some(c.index as u32));
        assert_eq!(e.centre_m, c.centre_m);
        assert_eq!(e.length_m, c.length_m);
        assert_eq!(e.last_step_m, Some(c.step_m));
    }
    // the recomputation in `inspect` is exact
    let i = inspect_file(&r.path).unwrap();
    assert_eq!(i.cycles.len(), r.result.cycles.len());
    for (l, c) in i.cycles.iter().zip(&r.result.cycles) {
        assert_eq!(l.index, c.index);
        assert_eq!(l.step_m, c.step_m, "cycle {}", c.index);
        assert_eq!(l.centre_m, c.centre_m);
    }
    assert_eq!(i.mean_step_m, r.result.mean_step_m);
    // and a sample's state carries the step of the last finished cycle, also the sample at the
    // very end of the run, exactly at the end of the last cycle
    let last_sample = r
        .rec
        .states
        .iter()
        .rev()
        .find(|m| m.message.record == RecordKind::Sample)
        .unwrap();
    assert_eq!(
        last_sample.message.last_step_m,
        r.result.cycles.last().map(|c| c.step_m)
    );
    // no finished cycle before the first cycle ends: the field is absent, not null
    let first = msgs.iter().find(|m| m.topic == TOPIC_STATE).unwrap();
    assert!(first.json.get("last_step_m").is_none(), "{}", first.json);
    assert!(first.json.get("finished_cycle").is_none());
}

/// At a cycle end the sample and the cycle-end record are the same instant of the same cycle:
/// they agree on the phase (the last phase of the cycle that ends), the cycle, the step and the
/// positions.
#[test]
fn the_sample_at_a_cycle_end_agrees_with_the_cycle_end_record() {
    let r = recorded();
    let states = &r.rec.states;
    let mut checked = 0;
    for e in states
        .iter()
        .filter(|m| m.message.record == RecordKind::CycleEnd)
    {
        let e = &e.message;
        let s = states
            .iter()
            .map(|m| &m.message)
            .find(|m| m.record == RecordKind::Sample && m.t_s == e.t_s)
            .expect("the cycle ends on a sample instant (8 min is a multiple of 5 s)");
        assert_eq!(s.phase, e.phase, "t = {}", e.t_s);
        assert_eq!(s.phase, PhaseName::Deswell, "a cycle ends hot");
        assert_eq!(s.cycle, e.cycle);
        assert_eq!(Some(s.cycle), e.finished_cycle);
        assert_eq!(s.cycles_finished, e.cycles_finished);
        assert_eq!(s.last_step_m, e.last_step_m);
        checked += 1;
    }
    assert_eq!(checked, r.result.cycles.len());
    // and the scene label of that sample says so
    let ends: Vec<u64> = states
        .iter()
        .filter(|m| m.message.record == RecordKind::CycleEnd)
        .map(|m| m.log_time)
        .collect();
    for m in r
        .msgs
        .iter()
        .filter(|m| m.topic == TOPIC_SCENE && ends.contains(&m.log_time))
    {
        let text = m.json["entities"][3]["texts"][0]["text"].as_str().unwrap();
        assert!(text.contains("(deswell)"), "{text}");
    }
}

#[test]
fn summary_indexes_metadata_and_attachment() {
    let r = recorded();
    let summary = mcap::Summary::read(&r.data).unwrap().expect("a summary");
    assert!(!summary.chunk_indexes.is_empty());
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == "zstd")
    );
    // every message is in a message index
    let indexed: usize = summary
        .chunk_indexes
        .iter()
        .filter(|c| !c.message_index_offsets.is_empty())
        .map(|c| {
            summary
                .read_message_indexes(&r.data, c)
                .unwrap()
                .values()
                .map(Vec::len)
                .sum::<usize>()
        })
        .sum();
    assert_eq!(indexed as u64, r.stats.messages.values().sum::<u64>());
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count, r.stats.messages.values().sum::<u64>());
    let topics: Vec<String> = {
        let mut c: Vec<_> = summary.channels.values().collect();
        c.sort_by_key(|c| c.id);
        c.iter().map(|c| c.topic.clone()).collect()
    };
    assert_eq!(topics, TOPICS);
    for c in summary.channels.values() {
        assert_eq!(c.message_encoding, "json");
        assert_eq!(c.schema.as_ref().unwrap().encoding, "jsonschema");
    }
    let i = inspect_file(&r.path).unwrap();
    assert_eq!(
        i.metadata.get("resolved_scenario"),
        Some(&to_resolved_toml(&r.scenario))
    );
    assert_eq!(
        i.metadata.get("gelcrawl_version").map(String::as_str),
        Some(env!("CARGO_PKG_VERSION"))
    );
    assert_eq!(
        i.metadata.get("command_line").map(String::as_str),
        Some("gelcrawl run -o run.mcap")
    );
    // the stored scenario reads back to the same scenario
    let back =
        gelcrawl::scenario::parse_scenario_str(&i.metadata["resolved_scenario"], "stored").unwrap();
    assert_eq!(back, r.scenario);
    assert_eq!(summary.attachment_indexes.len(), 1);
    let a = mcap::read::attachment(&r.data, &summary.attachment_indexes[0]).unwrap();
    assert_eq!(a.name, "paper-c0.67-sw0.5.toml");
    // the attachment is the scenario as run
    assert_eq!(&a.data[..], to_resolved_toml(&r.scenario).as_bytes());
    // the file has the permissions of any new file there, not those of a private temporary
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let plain = r.path.with_file_name("plain");
        std::fs::write(&plain, b"").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&r.path), mode(&plain));
        std::fs::remove_file(&plain).unwrap();
    }
    let text = gelcrawl::record::inspect::report(&r.path, &i);
    for part in [
        "/crawler/state",
        "777 messages",
        "64.00 min simulated",
        "mean step",
    ] {
        assert!(text.contains(part), "report lacks {part:?}:\n{text}");
    }
}

fn validator(schema: &serde_json::Value) -> jsonschema::Validator {
    jsonschema::validator_for(schema).expect("a valid JSON schema")
}

fn official(name: &str) -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("src/record/foxglove-schemas")
        .join(format!("{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn every_message_validates_against_its_schema_and_foxglove_s() {
    let r = recorded();
    let summary = mcap::Summary::read(&r.data).unwrap().unwrap();
    let own: BTreeMap<String, jsonschema::Validator> = summary
        .channels
        .values()
        .map(|c| {
            let schema: serde_json::Value =
                serde_json::from_slice(&c.schema.as_ref().unwrap().data).unwrap();
            (c.topic.clone(), validator(&schema))
        })
        .collect();
    let scene = validator(&official("foxglove.SceneUpdate"));
    let log = validator(&official("foxglove.Log"));
    let mut checked = 0;
    for m in &r.msgs {
        let v = &own[&m.topic];
        if let Err(e) = v.validate(&m.json) {
            panic!("{} message fails its schema: {e}\n{}", m.topic, m.json);
        }
        let extra = match m.topic.as_str() {
            TOPIC_SCENE => Some(&scene),
            TOPIC_LOG => Some(&log),
            _ => None,
        };
        if let Some(v) = extra
            && let Err(e) = v.validate(&m.json)
        {
            panic!("{} message fails Foxglove's schema: {e}", m.topic);
        }
        checked += 1;
    }
    assert_eq!(checked, r.stats.messages.values().sum::<u64>());
    // a broken message is caught (the validators are not vacuous)
    let bad = serde_json::json!({ "deletions": [], "entities": [{ "id": 3 }] });
    assert!(scene.validate(&bad).is_err());
    assert!(
        own[TOPIC_STATE]
            .validate(&serde_json::json!({ "t_s": 0 }))
            .is_err()
    );
}

#[test]
fn scene_has_the_gel_channel_anchor_points_and_label() {
    let r = recorded();
    let msgs = &r.msgs;
    let scenes: Vec<&serde_json::Value> = msgs
        .iter()
        .filter(|m| m.topic == TOPIC_SCENE)
        .map(|m| &m.json)
        .collect();
    let mid = scenes[scenes.len() / 3];
    let ents = mid["entities"].as_array().unwrap();
    let ids: Vec<&str> = ents.iter().map(|e| e["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "gel",
            "channel",
            "anchor_points",
            "label",
            "stuck",
            "wall_shear"
        ]
    );
    assert_eq!(ids, gelcrawl::record::scene::ENTITY_IDS);
    // the gel cylinders add up to the crawler's length; 100 elements in 50 cylinders
    let cyl = ents[0]["cylinders"].as_array().unwrap();
    assert_eq!(cyl.len(), 50);
    let total: f64 = cyl.iter().map(|c| c["size"]["z"].as_f64().unwrap()).sum();
    let state = msgs
        .iter()
        .filter(|m| m.topic == TOPIC_STATE && m.json["record"] == "sample")
        .nth(scenes.len() / 3)
        .unwrap();
    let length = state.json["length_m"].as_f64().unwrap();
    assert!((total - length).abs() < 1e-12, "{total} vs {length}");
    // ridges at multiples of 3 mm
    for c in ents[1]["lines"].as_array().unwrap() {
        let x = c["pose"]["position"]["x"].as_f64().unwrap();
        let k = x / gelcrawl::record::scene::RIDGE_SPACING_M;
        assert!((k - k.round()).abs() < 1e-9, "ridge at {x}");
    }
    // some sample during the run shows anchor points
    assert!(
        scenes
            .iter()
            .any(|s| !s["entities"][2]["arrows"].as_array().unwrap().is_empty())
    );
    let text = ents[3]["texts"][0]["text"].as_str().unwrap();
    assert!(text.contains("cycle"), "{text}");
}

/// The inclusive node ranges of the scene's `stuck` entity (metadata `stuck_nodes`).
fn stuck_ranges(ent: &serde_json::Value) -> Vec<(usize, usize)> {
    let meta = ent["metadata"].as_array().unwrap();
    let text = meta
        .iter()
        .find(|kv| kv["key"] == "stuck_nodes")
        .expect("stuck_nodes metadata")["value"]
        .as_str()
        .unwrap();
    text.split(',')
        .filter(|r| !r.is_empty())
        .map(|r| {
            let (a, b) = r.split_once('-').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect()
}

fn meta_num(ent: &serde_json::Value, key: &str) -> f64 {
    ent["metadata"]
        .as_array()
        .unwrap()
        .iter()
        .find(|kv| kv["key"] == key)
        .unwrap_or_else(|| panic!("{key} metadata"))["value"]
        .as_str()
        .unwrap()
        .parse()
        .unwrap()
}

/// In the friction-locked case, every sample's scene marks as stuck exactly the nodes its
/// profile flags (a pair of dark bands per run of stuck nodes, spanning their positions), and
/// its wall-shear arrows point along the sign of the profile's `wall_shear_pa` (mean over each
/// arrow's nodes) with length |shear| x SHEAR_ARROW_M_PER_PA (docs/foxglove.md).
#[test]
fn locked_scene_marks_the_profiles_stuck_nodes_and_wall_shear() {
    use gelcrawl::record::scene::{
        ENTITY_IDS, MAX_SHEAR_ARROWS, SHEAR_ARROW_M_PER_PA, STUCK_MARK_M,
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("locked.mcap");
    let scenario = gelcrawl::scenario::load(None, &["friction.s_over_w=0.3".to_string()])
        .unwrap()
        .scenario;
    let (result, _) =
        record::record_run(&scenario, &config(), &path, &mut no_progress(), &|| false).unwrap();
    assert!(result.locked);
    let msgs = messages(&std::fs::read(&path).unwrap());
    let profiles: Vec<&Msg> = msgs.iter().filter(|m| m.topic == TOPIC_PROFILE).collect();
    let scenes: Vec<&Msg> = msgs.iter().filter(|m| m.topic == TOPIC_SCENE).collect();
    assert_eq!(profiles.len(), scenes.len());
    let (mut stuck_total, mut forward, mut backward) = (0, 0, 0);
    for (p, sc) in profiles.iter().zip(&scenes) {
        assert_eq!(p.log_time, sc.log_time);
        let ents = sc.json["entities"].as_array().unwrap();
        let ids: Vec<&str> = ents.iter().map(|e| e["id"].as_str().unwrap()).collect();
        assert_eq!(ids, ENTITY_IDS);
        let p = &p.json;
        let flags: Vec<u64> = p["stuck"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_u64().unwrap())
            .collect();
        let x: Vec<f64> = p["x_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let tau: Vec<f64> = p["wall_shear_pa"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        // stuck: the marked nodes are exactly the flagged ones
        let stuck = &ents[4];
        let ranges = stuck_ranges(stuck);
        let mut marked = vec![0u64; flags.len()];
        for w in ranges.windows(2) {
            assert!(w[0].1 + 1 < w[1].0, "maximal, ordered runs: {ranges:?}");
        }
        for &(a, b) in &ranges {
            assert!(a <= b && b < flags.len(), "{a}-{b}");
            for m in &mut marked[a..=b] {
                *m = 1;
            }
        }
        assert_eq!(marked, flags, "t = {}", p["t_s"]);
        let count = flags.iter().sum::<u64>();
        assert_eq!(meta_num(stuck, "stuck_count"), count as f64);
        stuck_total += count;
        // two bands (top and bottom) per run, from x_a - mark/2 to x_b + mark/2
        let cubes = stuck["cubes"].as_array().unwrap();
        assert_eq!(cubes.len(), 2 * ranges.len());
        for (k, &(a, b)) in ranges.iter().enumerate() {
            for c in &cubes[2 * k..2 * k + 2] {
                let cx = c["pose"]["position"]["x"].as_f64().unwrap();
                let len = c["size"]["x"].as_f64().unwrap();
                assert!((cx - 0.5 * len - (x[a] - 0.5 * STUCK_MARK_M)).abs() < 1e-12);
                assert!((cx + 0.5 * len - (x[b] + 0.5 * STUCK_MARK_M)).abs() < 1e-12);
            }
        }
        // wall shear: one arrow per group of nodes, sign and length from wall_shear_pa
        let shear = &ents[5];
        let per = meta_num(shear, "nodes_per_arrow") as usize;
        assert_eq!(per, tau.len().div_ceil(MAX_SHEAR_ARROWS));
        assert_eq!(meta_num(shear, "arrow_m_per_pa"), SHEAR_ARROW_M_PER_PA);
        let arrows = shear["arrows"].as_array().unwrap();
        assert_eq!(arrows.len(), tau.len().div_ceil(per));
        for (k, a) in arrows.iter().enumerate() {
            let g = k * per..((k + 1) * per).min(tau.len());
            let mean = tau[g.clone()].iter().sum::<f64>() / g.len() as f64;
            let xm = x[g.clone()].iter().sum::<f64>() / g.len() as f64;
            let len = a["shaft_length"].as_f64().unwrap() + a["head_length"].as_f64().unwrap();
            let want = mean.abs() * SHEAR_ARROW_M_PER_PA;
            assert!(
                (len - want).abs() <= 1e-12 * want.max(1e-9),
                "{len} vs {want}"
            );
            // +x: identity orientation; -x: a half turn about z
            let q = &a["pose"]["orientation"];
            let backwards = q["z"].as_f64().unwrap() == 1.0 && q["w"].as_f64().unwrap() == 0.0;
            assert_eq!(backwards, mean < 0.0, "arrow {k}: shear {mean}");
            if mean > 0.0 {
                forward += 1;
            } else if mean < 0.0 {
                backward += 1;
            }
            assert!((a["pose"]["position"]["x"].as_f64().unwrap() - xm).abs() < 1e-12);
        }
    }
    assert!(stuck_total > 0, "the locked crawler sticks");
    assert!(forward > 0 && backward > 0, "{forward} {backward}");
}

#[test]
fn strain_colour_scale() {
    use gelcrawl::record::scene::StrainScale;
    let s = StrainScale::new(-0.2, 0.4);
    assert_eq!(s.colour(0.0), [1.0, 1.0, 1.0, 1.0]);
    let red = s.colour(0.4);
    assert!(red[0] == 1.0 && red[1] < 0.2 && red[2] < 0.2);
    let blue = s.colour(-0.2);
    assert!(blue[2] == 1.0 && blue[0] < 0.2);
    assert_eq!(s.colour(9.0), red, "clamped");
    assert_eq!(
        StrainScale::new(0.1, f64::NAN),
        StrainScale {
            lo: -0.25,
            hi: 0.25
        }
    );
}

#[test]
fn a_bad_output_path_is_a_clear_error() {
    let s = Scenario::embedded_default();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("missing-dir").join("run.mcap");
    let err = record::record_run(&s, &config(), &path, &mut no_progress(), &|| false)
        .expect_err("no such directory");
    let msg = err.to_string();
    assert!(matches!(err, RecordError::Output { .. }));
    assert!(msg.contains(&path.display().to_string()), "{msg}");
    let err = record::record_run(&s, &config(), dir.path(), &mut no_progress(), &|| false)
        .expect_err("a directory");
    assert!(err.to_string().contains("directory"), "{err}");
}

fn dir_entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn an_interrupted_recording_leaves_no_file_and_keeps_an_existing_one() {
    let s = Scenario::embedded_default();
    let dir = tempfile::tempdir().unwrap();
    // stop after a few hundred steps: nothing under the name, no temporary left behind
    let path = dir.path().join("run.mcap");
    let polls = std::cell::Cell::new(0);
    let stop = || {
        polls.set(polls.get() + 1);
        polls.get() > 300
    };
    let err = record::record_run(&s, &config(), &path, &mut no_progress(), &stop).unwrap_err();
    assert!(
        matches!(
            err,
            RecordError::Run {
                ref source,
                ..
            } if matches!(**source, SimError::Interrupted { .. })
        ),
        "{err}"
    );
    assert!(err.to_string().contains("was not written"), "{err}");
    assert!(
        dir_entries(dir.path()).is_empty(),
        "{:?}",
        dir_entries(dir.path())
    );
    // an existing file is left as it was
    std::fs::write(&path, b"previous results").unwrap();
    polls.set(0);
    record::record_run(&s, &config(), &path, &mut no_progress(), &stop).unwrap_err();
    assert_eq!(std::fs::read(&path).unwrap(), b"previous results");
    assert_eq!(dir_entries(dir.path()), ["run.mcap"]);
    // an observer failure is also a failed recording
    let mut failing = |e: &StepEvent| {
        if e.snapshot.t > 600.0 {
            Err(gelcrawl::Error::failed("boom"))
        } else {
            Ok(())
        }
    };
    record::record_run(&s, &config(), &path, &mut failing, &|| false).unwrap_err();
    assert_eq!(std::fs::read(&path).unwrap(), b"previous results");
    assert_eq!(dir_entries(dir.path()), ["run.mcap"]);
}

#[test]
fn inspect_rejects_a_file_that_is_not_a_recording() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("junk.mcap");
    std::fs::write(&path, b"not an mcap file").unwrap();
    let err = inspect_file(&path).unwrap_err().to_string();
    assert!(err.contains("junk.mcap"), "{err}");
    let err = inspect_file(&dir.path().join("none.mcap"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("none.mcap"), "{err}");
    // a truncated recording is refused too
    let r = recorded();
    std::fs::write(&path, &r.data[..r.data.len() / 2]).unwrap();
    assert!(inspect_file(&path).is_err());
}

/// Every schema the recorder writes is within the subset of JSON Schema that Foxglove's parser
/// reads (one type per field, no null union, no $ref), so the next field added cannot make the
/// app drop a topic; and the check rejects what the app rejects.
#[test]
fn every_schema_written_is_within_foxglove_s_subset() {
    let r = recorded();
    assert_eq!(r.rec.channels.len(), TOPICS.len());
    for c in &r.rec.channels {
        let schema: serde_json::Value = serde_json::from_slice(&c.schema).unwrap();
        let outside = outside_foxglove_subset(&schema);
        assert!(
            outside.is_empty(),
            "{} ({}): {outside:?}",
            c.topic,
            c.schema_name
        );
    }
    // the fields the parser sees: every message field of the state schema is there
    let state = state_schema();
    for k in [
        "last_step_m",
        "finished_cycle",
        "anchor_points",
        "centre_m",
        "phase",
    ] {
        assert!(state["properties"].get(k).is_some(), "{k}");
    }
    let required = state["required"].as_array().unwrap();
    assert!(
        !required.contains(&"last_step_m".into()),
        "absent before the first cycle ends"
    );
    assert!(!required.contains(&"finished_cycle".into()));
    assert!(required.contains(&"centre_m".into()));
    // what the app refuses
    let with = |field: serde_json::Value| serde_json::json!({ "type": "object", "properties": { "f": field } });
    for bad in [
        with(serde_json::json!({ "type": ["integer", "null"] })),
        with(serde_json::json!({ "$ref": "#/definitions/X" })),
        with(serde_json::json!({ "anyOf": [{ "type": "number" }, { "type": "null" }] })),
        with(
            serde_json::json!({ "type": "array", "items": { "type": "array", "items": { "type": "number" } } }),
        ),
        with(serde_json::json!({ "type": "object" })),
        with(serde_json::json!({ "oneOf": [{ "const": "a" }] })),
        serde_json::json!({ "type": "array" }),
    ] {
        assert!(!outside_foxglove_subset(&bad).is_empty(), "accepted {bad}");
    }
    assert!(
        outside_foxglove_subset(&with(serde_json::json!({ "oneOf": [{ "const": 1 }] }))).is_empty()
    );
}

/// Every chunk has a message index and holds messages: a chunk without one (e.g. closed empty by
/// a metadata or attachment record written after the channels) makes Foxglove refuse the file.
#[test]
fn every_chunk_has_a_message_index_and_messages() {
    let r = recorded();
    let summary = mcap::Summary::read(&r.data).unwrap().unwrap();
    assert!(!r.rec.chunks.is_empty());
    assert_eq!(r.rec.chunks.len(), summary.chunk_indexes.len());
    for (k, (c, info)) in summary.chunk_indexes.iter().zip(&r.rec.chunks).enumerate() {
        assert!(
            !c.message_index_offsets.is_empty(),
            "chunk {k} has no message index"
        );
        assert!(info.indexed_messages > 0, "chunk {k} is empty");
        assert!(info.message_start_time <= info.message_end_time);
    }
    let total: usize = r.rec.chunks.iter().map(|c| c.indexed_messages).sum();
    assert_eq!(total as u64, r.stats.messages.values().sum::<u64>());
    // the chunks follow each other in time
    assert!(
        r.rec
            .chunks
            .windows(2)
            .all(|w| w[0].message_end_time <= w[1].message_start_time)
    );
}

#[test]
fn a_recorded_run_resolves_its_physics_once() {
    // the recording's strain scale and the run share one bundle (docs/model.md §10's
    // coefficients are computed once per run, as in a sweep point)
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("once.mcap");
    let mut s = Scenario::embedded_default();
    s.schedule.cycles = 1;
    s.numerics.elements = 20;
    let before = gelcrawl::physics::builds_on_this_thread();
    record::record_run(&s, &config(), &path, &mut no_progress(), &|| false).unwrap();
    assert_eq!(gelcrawl::physics::builds_on_this_thread() - before, 1);
}
