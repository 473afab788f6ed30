//! Issue 22, "Data loss and resource exhaustion": seeded, deterministic fuzzing of the two
//! readers of files gelcrawl wrote, each in a few seconds. A corrupt MCAP recording (random byte
//! flips, patched record, chunk and inner-record lengths, truncations) never aborts `gelcrawl
//! inspect` or `gelcrawl plot run --mcap` (exit 0 or 2, never a signal) and stays under a 1 GB
//! address-space limit (`prlimit --as`, so an over-allocation is a failed allocation, i.e.
//! SIGABRT, not an OOM of the machine). A mutated sweep CSV never panics its reader: it parses or
//! the error names the file and the line.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

mod common;
use common::*;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// splitmix64: a fixed seed gives the same mutations on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

// ---- MCAP ----------------------------------------------------------------------------------

/// The address space a reader child may use [bytes]: the reader of a 100 kB recording needs a
/// few tens of MB; the binary's mappings and thread stacks fit well below this.
const CHILD_ADDRESS_SPACE: u64 = 1_000_000_000;

/// A small real recording (2 cycles, N = 8) and the same messages rewritten with uncompressed
/// chunks, whose inner record lengths can be patched in place.
fn recordings(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    let o = gelcrawl_in(
        dir,
        &[
            "run",
            "-q",
            "--set",
            "schedule.cycles=2",
            "--set",
            "numerics.elements=8",
            "--set",
            "output.sample_interval=30",
            "-o",
            "small.mcap",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let zstd = std::fs::read(dir.join("small.mcap")).unwrap();
    let summary = mcap::Summary::read(&zstd).unwrap().expect("a summary");
    let mut out = std::io::Cursor::new(Vec::new());
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .chunk_size(Some(4096))
        .create(&mut out)
        .unwrap();
    for idx in &summary.metadata_indexes {
        let m = mcap::read::metadata(&zstd, idx).unwrap();
        w.write_metadata(&m).unwrap();
    }
    for m in mcap::MessageStream::new(&zstd).unwrap() {
        w.write(&m.unwrap()).unwrap();
    }
    w.finish().unwrap();
    drop(w);
    (zstd, out.into_inner())
}

/// Offsets of the length fields of the top-level records (opcode at `offset - 1`), and of the
/// records inside uncompressed chunks, and of every chunk's uncompressed_size field.
fn length_fields(data: &[u8]) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let u64_at = |i: usize| u64::from_le_bytes(data[i..i + 8].try_into().unwrap());
    let (mut top, mut inner, mut sizes) = (Vec::new(), Vec::new(), Vec::new());
    let mut pos = 8;
    while pos + 9 <= data.len() - 8 {
        let (op, len) = (data[pos], u64_at(pos + 1) as usize);
        top.push(pos + 1);
        if op == 0x06 {
            let body = pos + 9;
            sizes.push(body + 16);
            let name_len = u32::from_le_bytes(data[body + 28..body + 32].try_into().unwrap());
            if name_len == 0 {
                let records = body + 32 + 8;
                let end = body + len;
                let mut r = records;
                while r + 9 <= end {
                    inner.push(r + 1);
                    r += 9 + u64_at(r + 1) as usize;
                }
            }
        }
        if op == 0x02 {
            break;
        }
        pos += 9 + len;
    }
    (top, inner, sizes)
}

/// A corrupt copy of `base`: a few random byte flips, a patched length field or a truncation.
fn mutate(base: &[u8], fields: &(Vec<usize>, Vec<usize>, Vec<usize>), rng: &mut Rng) -> Vec<u8> {
    let mut d = base.to_vec();
    // absurd lengths: 2^61 (the SIGABRT), ~15 GB, the file size times 1000, u64::MAX,
    // and random ones
    let size = d.len() as u64;
    let lengths = [
        1u64 << 61,
        15_000_000_000,
        size * 1000,
        u64::MAX,
        size,
        rng.next() % (1 << 40),
    ];
    let patch = |d: &mut Vec<u8>, at: usize, v: u64| {
        d[at..at + 8].copy_from_slice(&v.to_le_bytes());
    };
    match rng.below(5) {
        0 => {
            for _ in 0..1 + rng.below(16) {
                let i = rng.below(d.len());
                d[i] ^= 1 << rng.below(8);
            }
        }
        1 if !fields.0.is_empty() => {
            let at = fields.0[rng.below(fields.0.len())];
            patch(&mut d, at, lengths[rng.below(lengths.len())]);
        }
        2 if !fields.1.is_empty() => {
            let at = fields.1[rng.below(fields.1.len())];
            patch(&mut d, at, lengths[rng.below(lengths.len())]);
        }
        3 if !fields.2.is_empty() => {
            let at = fields.2[rng.below(fields.2.len())];
            patch(&mut d, at, lengths[rng.below(lengths.len())]);
        }
        _ => d.truncate(rng.below(d.len())),
    }
    d
}

/// `gelcrawl ARGS` under the address-space limit.
fn limited(dir: &Path, args: &[&str]) -> Output {
    Command::new("prlimit")
        .arg(format!("--as={CHILD_ADDRESS_SPACE}"))
        .arg("--")
        .arg(bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("prlimit runs")
}

/// Exit 0 (still readable) or 2 (refused, one line naming the file), never a signal or 1.
fn survived(o: &Output, file: &str, what: &str) {
    use std::os::unix::process::ExitStatusExt;
    let err = stderr(o);
    assert!(
        matches!(o.status.code(), Some(0 | 2)),
        "{what}: status {:?} (signal {:?}), stderr: {err}",
        o.status,
        o.status.signal()
    );
    if o.status.code() == Some(2) {
        assert!(
            err.contains(file),
            "{what}: the error does not name {file}: {err}"
        );
        assert!(!err.contains("panicked"), "{what}: {err}");
    }
}

#[test]
fn corrupt_recordings_never_abort_and_stay_within_memory() {
    let dir = tempfile::tempdir().unwrap();
    if !gelcrawl_in(dir.path(), &["--version"]).status.success()
        || !Command::new("prlimit")
            .args(["--as=1000000000", "--", "true"])
            .status()
            .is_ok_and(|s| s.success())
    {
        panic!("prlimit is needed to bound the reader's memory");
    }
    let (zstd, plain) = recordings(dir.path());
    // both bases are readable as they are
    for (name, base) in [("zstd.mcap", &zstd), ("plain.mcap", &plain)] {
        std::fs::write(dir.path().join(name), base).unwrap();
        let o = limited(dir.path(), &["inspect", name]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
    }
    let mut rng = Rng(22);
    let fz = length_fields(&zstd);
    let fp = length_fields(&plain);
    assert!(!fp.1.is_empty(), "the uncompressed copy has inner records");
    let started = std::time::Instant::now();
    for i in 0..160 {
        let (base, fields) = if i % 2 == 0 {
            (&zstd, &fz)
        } else {
            (&plain, &fp)
        };
        let bad = mutate(base, fields, &mut rng);
        let name = format!("m{i}.mcap");
        std::fs::write(dir.path().join(&name), &bad).unwrap();
        let o = limited(dir.path(), &["inspect", &name]);
        survived(&o, &name, &format!("inspect of mutant {i}"));
        if i % 8 == 0 {
            let out = format!("figs{i}");
            let o = limited(dir.path(), &["plot", "run", "--mcap", &name, "-o", &out]);
            survived(&o, &name, &format!("plot run --mcap of mutant {i}"));
        }
    }
    // the two reproductions, every time: an inner record of 2^61 bytes and a chunk
    // claiming 15 GB uncompressed
    let mut inner = plain.clone();
    inner[fp.1[0]..fp.1[0] + 8].copy_from_slice(&(1u64 << 61).to_le_bytes());
    let mut claim = zstd.clone();
    claim[fz.2[0]..fz.2[0] + 8].copy_from_slice(&15_000_000_000u64.to_le_bytes());
    for (name, d) in [("inner.mcap", inner), ("claim.mcap", claim)] {
        std::fs::write(dir.path().join(name), d).unwrap();
        let o = limited(dir.path(), &["inspect", name]);
        survived(&o, name, name);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    }
    assert!(
        started.elapsed().as_secs() < 30,
        "the MCAP fuzz took {:?}",
        started.elapsed()
    );
}

#[test]
fn a_truncated_recording_is_named_as_truncated() {
    let dir = tempfile::tempdir().unwrap();
    let (zstd, _) = recordings(dir.path());
    std::fs::write(dir.path().join("cut.mcap"), &zstd[..zstd.len() / 2]).unwrap();
    let o = gelcrawl_in(dir.path(), &["inspect", "cut.mcap"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cut.mcap") && err.contains("truncated") && !err.contains("magic number"),
        "{err}"
    );
}

// ---- sweep CSV -----------------------------------------------------------------------------

/// A real sweep CSV: two points of a 1-cycle default scenario at N = 8.
fn sweep_csv(dir: &Path) -> (PathBuf, Vec<u8>) {
    std::fs::write(
        dir.join("s.sweep.toml"),
        "name = \"s\"\n[set]\n\"schedule.cycles\" = 2\n\"numerics.elements\" = 8\n[[axis]]\n\
         key = \"geometry.confinement\"\nvalues = [0.5, 0.67]\n",
    )
    .unwrap();
    let o = gelcrawl_in(dir, &["sweep", "-q", "s.sweep.toml", "-o", "s.csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let path = dir.join("s.csv");
    let bytes = std::fs::read(&path).unwrap();
    (path, bytes)
}

/// A mutated CSV: byte flips, inserted CSV metacharacters, deleted or duplicated spans.
fn mutate_csv(base: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut d = base.to_vec();
    for _ in 0..1 + rng.below(4) {
        if d.is_empty() {
            break;
        }
        let i = rng.below(d.len());
        match rng.below(5) {
            0 => d[i] ^= 1 << rng.below(8),
            1 => d.insert(i, b"\",\n\r\0x-9e"[rng.below(9)]),
            2 => {
                let n = rng.below(40).min(d.len() - i);
                d.drain(i..i + n);
            }
            3 => {
                let n = rng.below(80).min(d.len() - i);
                let span: Vec<u8> = d[i..i + n].to_vec();
                d.splice(i..i, span);
            }
            _ => d[i] = rng.next() as u8,
        }
    }
    d
}

#[test]
fn mutated_sweep_csvs_parse_or_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let (_, base) = sweep_csv(dir.path());
    let started = std::time::Instant::now();
    let mut rng = Rng(2022);
    let (mut parsed, mut refused) = (0, 0);
    for i in 0..2000 {
        let bad = mutate_csv(&base, &mut rng);
        let path = dir.path().join(format!("m{i}.csv"));
        std::fs::write(&path, &bad).unwrap();
        for allow_partial in [false, true] {
            let r = std::panic::catch_unwind(|| {
                gelcrawl::sweep::table::read(&path, allow_partial).map(|t| {
                    // what resume and merge do next with a table: its axis count
                    t.map(|t| if t.header.is_empty() { 0 } else { t.axes() })
                })
            });
            let r = r.unwrap_or_else(|_| panic!("mutant {i} panicked the reader: {bad:?}"));
            match r {
                Ok(_) => parsed += 1,
                Err(e) => {
                    refused += 1;
                    let e = format!("{e:#}");
                    assert!(
                        e.contains(&path.display().to_string()),
                        "mutant {i}: the error does not name the file: {e}"
                    );
                    assert!(
                        e.contains("line ")
                            || e.contains("header")
                            || e.contains("is empty")
                            || e.contains("incomplete row"),
                        "mutant {i}: the error names no line: {e}"
                    );
                }
            }
        }
        let shard = std::panic::catch_unwind(|| {
            gelcrawl::sweep::merge::merge(
                &dir.path().join("merged.csv"),
                std::slice::from_ref(&path),
            )
        });
        assert!(shard.is_ok(), "mutant {i} panicked merge: {bad:?}");
        let _ = std::fs::remove_file(dir.path().join("merged.csv"));
    }
    assert!(
        parsed > 0 && refused > 0,
        "{parsed} parsed, {refused} refused"
    );
    // resume's check of an existing CSV, through the command line: exit 0 or 2, no panic
    for i in 0..40 {
        let bad = mutate_csv(&base, &mut rng);
        std::fs::write(dir.path().join("r.csv"), &bad).unwrap();
        let o = gelcrawl_in(
            dir.path(),
            &["sweep", "s.sweep.toml", "-o", "r.csv", "--check"],
        );
        let err = stderr(&o);
        assert!(
            matches!(o.status.code(), Some(0 | 2)) && !err.contains("panicked"),
            "sweep --check of mutant {i}: {:?} {err}",
            o.status
        );
        if o.status.code() == Some(2) {
            assert!(err.contains("r.csv"), "mutant {i}: {err}");
        }
    }
    assert!(
        started.elapsed().as_secs() < 30,
        "the CSV fuzz took {:?}",
        started.elapsed()
    );
}
