//! Golden outputs: every command of `tests/golden/commands.txt` is run and what it prints and
//! writes is compared with the files captured under `tests/golden/` before the library/CLI
//! refactor. The comparison is on numbers, not on text: every number must parse to the same
//! f64 as before (JSON values, CSV cells, and the numbers of a text report in order), so text
//! layout may change but no result may. Wall-clock times, throughput and machine paths are
//! masked. `GELCRAWL_BLESS=1` rewrites the golden files (only for a change that alters results
//! on purpose, in its own commit, with the reason).

mod common;
use common::split_args;

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_gelcrawl");
const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// JSON keys whose values are wall-clock measurements (or derived from them).
const MASKED_KEYS: &[&str] = &["wall_time_s", "points_per_second", "fastest", "elapsed_s"];

struct Case {
    name: String,
    args: Vec<String>,
    files: Vec<String>,
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(Path::new(REPO).join("tests/golden/commands.txt")).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let cols: Vec<&str> = l.split('|').collect();
            assert!(cols.len() == 3, "three columns in {l:?}");
            Case {
                name: cols[0].trim().to_string(),
                args: split_args(cols[1].trim()),
                files: cols[2].split_whitespace().map(str::to_string).collect(),
            }
        })
        .collect()
}

/// Replaces machine-specific paths by placeholders.
fn normalise(text: &str, out: &Path) -> String {
    text.replace(BIN, "{bin}")
        .replace(&out.display().to_string(), "{out}")
        .replace(REPO, "{repo}")
}

/// The numbers of a text report, in order, with wall-clock fragments removed.
fn text_numbers(text: &str) -> Vec<f64> {
    let mut nums = Vec::new();
    for line in text.lines() {
        if line.contains("points/s") {
            continue; // a sweep's throughput line
        }
        let mut line = line.to_string();
        // inspect's "file PATH (7053.5 kB, 55 zstd chunks)": the size counts the recorded
        // command line and paths, whose lengths depend on the machine's folders (a path a few
        // bytes longer moves the last digit), so it is masked; the chunk count stays
        if line.starts_with("file ")
            && let (Some(a), Some(b)) = (line.rfind('('), line.rfind(" kB, "))
            && a < b
        {
            line.replace_range(a + 1..b + 5, "");
        }
        // the solver line ends with the wall-clock time ", 0.055 s"
        if line.trim_start().starts_with("solver")
            && let Some(k) = line.rfind(", ")
            && line.ends_with(" s")
        {
            line.truncate(k);
        }
        nums.extend(numbers_in(&line));
    }
    nums
}

fn numbers_in(s: &str) -> Vec<f64> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'.') && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i + 1;
        while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
            j += 1;
        }
        if j + 1 < b.len() && (b[j] == b'e' || b[j] == b'E') {
            let k = if b[j + 1] == b'-' || b[j + 1] == b'+' {
                j + 2
            } else {
                j + 1
            };
            if k < b.len() && b[k].is_ascii_digit() {
                j = k;
                while j < b.len() && b[j].is_ascii_digit() {
                    j += 1;
                }
            }
        }
        let tok = s[i..j].trim_end_matches('.');
        if let Ok(x) = tok.parse::<f64>() {
            out.push(x);
        }
        i = j;
    }
    out
}

fn same_number(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

fn compare_json(
    want: &serde_json::Value,
    got: &serde_json::Value,
    path: &str,
    errs: &mut Vec<String>,
) {
    use serde_json::Value as V;
    match (want, got) {
        (V::Object(w), V::Object(g)) => {
            for (k, wv) in w {
                if MASKED_KEYS.contains(&k.as_str()) {
                    continue;
                }
                match g.get(k) {
                    Some(gv) => compare_json(wv, gv, &format!("{path}.{k}"), errs),
                    None => errs.push(format!("{path}.{k}: missing")),
                }
            }
        }
        (V::Array(w), V::Array(g)) => {
            if w.len() != g.len() {
                errs.push(format!("{path}: {} items, was {}", g.len(), w.len()));
            }
            for (i, (wv, gv)) in w.iter().zip(g).enumerate() {
                compare_json(wv, gv, &format!("{path}[{i}]"), errs);
            }
        }
        (V::Number(w), V::Number(g)) => {
            if !same_number(w.as_f64().unwrap(), g.as_f64().unwrap()) {
                errs.push(format!("{path}: {g}, was {w}"));
            }
        }
        (V::String(w), V::String(g)) => compare_cell(w, g, path, errs),
        (w, g) => {
            if w != g {
                errs.push(format!("{path}: {g}, was {w}"));
            }
        }
    }
}

/// A text value: numerically when both sides are numbers, else exactly.
fn compare_cell(w: &str, g: &str, path: &str, errs: &mut Vec<String>) {
    match (w.trim().parse::<f64>(), g.trim().parse::<f64>()) {
        (Ok(a), Ok(b)) if same_number(a, b) => {}
        _ if w == g => {}
        _ => errs.push(format!("{path}: {g:?}, was {w:?}")),
    }
}

fn compare_csv(want: &str, got: &str, errs: &mut Vec<String>) {
    let read = |t: &str| {
        let mut r = csv::ReaderBuilder::new()
            .flexible(true)
            .from_reader(t.as_bytes());
        let head: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
        let rows: Vec<Vec<String>> = r
            .records()
            .map(|x| x.unwrap().iter().map(str::to_string).collect())
            .collect();
        (head, rows)
    };
    let (wh, wr) = read(want);
    let (gh, gr) = read(got);
    if wr.len() != gr.len() {
        errs.push(format!("{} rows, was {}", gr.len(), wr.len()));
    }
    for (c, name) in wh.iter().enumerate() {
        let Some(gc) = gh.iter().position(|h| h == name) else {
            errs.push(format!("column {name} missing"));
            continue;
        };
        if wr.len() != gr.len() {
            errs.push(format!("{} rows, was {}", gr.len(), wr.len()));
        }
        for (i, (w, g)) in wr.iter().zip(&gr).enumerate() {
            let (w, g) = (w.get(c).map_or("", |s| s), g.get(gc).map_or("", |s| s));
            compare_cell(w, g, &format!("row {i} {name}"), errs);
        }
    }
}

/// Compares one output with its golden text; returns the differences.
fn compare(want: &str, got: &str, csv_file: bool) -> Vec<String> {
    let mut errs = Vec::new();
    if csv_file {
        compare_csv(want, got, &mut errs);
    } else if let Ok(w) = serde_json::from_str::<serde_json::Value>(want) {
        match serde_json::from_str::<serde_json::Value>(got) {
            Ok(g) => compare_json(&w, &g, "", &mut errs),
            Err(e) => errs.push(format!("not JSON any more: {e}")),
        }
    } else {
        let (w, g) = (text_numbers(want), text_numbers(got));
        if w.len() != g.len() {
            errs.push(format!("{} numbers, was {}", g.len(), w.len()));
        }
        for (i, (a, b)) in w.iter().zip(&g).enumerate() {
            if !same_number(*a, *b) {
                errs.push(format!("number {i}: {b}, was {a}"));
            }
        }
    }
    errs
}

fn golden_path(name: &str) -> PathBuf {
    Path::new(REPO).join("tests/golden/out").join(name)
}

#[test]
fn every_command_prints_and_writes_the_golden_numbers() {
    let bless = std::env::var_os("GELCRAWL_BLESS").is_some();
    let out = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for case in cases() {
        let args: Vec<String> = case
            .args
            .iter()
            .map(|a| a.replace("{out}", &out.path().display().to_string()))
            .collect();
        let o = Command::new(BIN)
            .args(&args)
            .current_dir(REPO)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}: gelcrawl {} failed: {}",
            case.name,
            case.args.join(" "),
            String::from_utf8_lossy(&o.stderr)
        );
        let mut outputs = vec![(
            format!("{}.stdout", case.name),
            normalise(&String::from_utf8_lossy(&o.stdout), out.path()),
        )];
        for f in &case.files {
            let text = std::fs::read_to_string(out.path().join(f))
                .unwrap_or_else(|e| panic!("{}: {f}: {e}", case.name));
            outputs.push((
                format!("{}.{}", case.name, f.replace('/', "-")),
                normalise(&text, out.path()),
            ));
        }
        for (file, got) in outputs {
            let path = golden_path(&file);
            if bless {
                std::fs::create_dir_all(path.parent().unwrap()).unwrap();
                std::fs::write(&path, &got).unwrap();
                continue;
            }
            let want = std::fs::read_to_string(&path).unwrap_or_else(|e| {
                panic!("{}: {e} (bless with GELCRAWL_BLESS=1)", path.display())
            });
            let errs = compare(&want, &got, file.ends_with(".csv"));
            if !errs.is_empty() {
                let shown: Vec<&String> = errs.iter().take(8).collect();
                failures.push(format!("{file} ({} differences): {shown:?}", errs.len()));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "outputs changed:\n{}",
        failures.join("\n")
    );
}

#[test]
fn the_comparison_sees_a_changed_number() {
    // the comparator itself: a change in the last digit of any kind of output is caught
    assert!(
        !compare(
            "{\"a\": [1.0, 2.5]}",
            "{\"a\": [1.0, 2.5000000000000004]}",
            false
        )
        .is_empty()
    );
    assert!(
        compare(
            "{\"a\": 1.0, \"wall_time_s\": 3}",
            "{\"a\": 1, \"wall_time_s\": 4}",
            false
        )
        .is_empty()
    );
    assert!(!compare("x,y\n1,0.3193\n", "x,y\n1,0.31930000000000003\n", true).is_empty());
    assert!(!compare("step 0.3193 cm\n", "step 0.3194 cm\n", false).is_empty());
    assert!(
        compare(
            "solver bdf: 5 steps, 0.055 s\n",
            "solver bdf: 5 steps, 0.061 s\n",
            false
        )
        .is_empty()
    );
    assert!(
        !compare(
            "solver bdf: 5 steps, 0.055 s\n",
            "solver bdf: 6 steps, 0.055 s\n",
            false
        )
        .is_empty()
    );
    assert_eq!(
        numbers_in("eps -1.5e-3, c0.67 (2-8)."),
        vec![-1.5e-3, 0.67, 2.0, -8.0]
    );
}
