//! The quoted-number check (docs/testing.md, "Quoted numbers"): every simulated number quoted in
//! README.md or docs/*.md carries an invisible tag naming the output that produces it, and this
//! test recomputes each one and fails when the printed digits no longer round to it
//! (|printed - value| <= half a unit of the last printed digit).
//!
//! A tag follows the number (or its unit) on the same line:
//!
//! - `0.3189 cm<!--q:golden/run-default.stdout /mean_step_steady_m*100-->`: a golden output of
//!   tests/golden.rs (which re-runs the command and fails when it changes), read from the
//!   committed file; `run/NAME SEL` the stdout of a run of tests/quoted/runs.txt, executed here;
//!   `file/PATH SEL` a committed result file of a long study, listed with its producing script
//!   in tests/quoted/files.txt.
//! - SEL: a JSON pointer (`/cycles/0/step_m`; `/cycles/*/step_m` sums over the array), a text line (`@steady step#2`: the 2nd number
//!   on the first line containing "steady step"), or a CSV cell (`[s_over_w=0.3;confinement=
//!   0.67]step_cm`, `[3]step_cm` for the 3rd data row); an optional `*K` scales the value
//!   (m to cm: `*100`, a fraction to %: `*100`).
//! - `<!--q:diff SRC_A SRC_B SEL-->`: |A - B| of the value SEL picks from each (an error
//!   against a reference run); `<!--q:reldiff SRC_A SRC_B SEL-->`: (A - B) / |B|, signed, its
//!   `*K` scaling the ratio (`*100`: in %); `SEL_A vs SEL_B` picks a different value from each.
//! - `<!--q:input WHY-->`: a scenario parameter or a literature value, not simulated.
//! - `<!--q:timing YYYY-MM-DD MACHINE-->`: a wall-clock measurement (exempt, dated).
//! - `<!--q:history YYYY-MM-DD WHAT-->`: a measurement of an older build kept in a history
//!   (docs/performance.md): dated, not re-checked.
//! - `<!--q:block SRC [timing DATE MACHINE]-->` on the line before a fenced block of output:
//!   every line of the block (bar `$ ...` command lines and `...` elisions; a trailing `...`
//!   cuts a line short) must be a line of SRC with the same text, every number within its
//!   printed digits. With `timing`, wall times (the solver line's closing `, 0.049 s`, any
//!   number in seconds) and throughputs (`points/s`) are exempt.
//!
//! The lint: a number followed by cm, mm, µm, um, %, min, s, kPa, steps or cycles in prose
//! (outside fenced blocks, inline code and comments) must carry one of these tags, and a block
//! showing `$ gelcrawl ...` output must carry a block tag. The numbers not tagged yet are
//! listed one by one in tests/quoted/baseline.txt: a new untagged number fails, and so does a
//! baseline entry that no longer occurs (so the list only shrinks). `GELCRAWL_QUOTED_BASELINE=1`
//! rewrites it (review the diff: it must only lose lines). docs/scenario.md is generated and
//! left to its generator.

mod common;
use common::split_args;

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_gelcrawl");
const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// Units after which a number in prose counts as a quoted result (the lint).
const UNITS: &[&str] = &[
    "cm", "mm", "µm", "um", "%", "min", "s", "kPa", "steps", "cycles",
];

/// Markdown files the check covers: README.md and docs/*.md, except the generated key table.
fn doc_files() -> Vec<PathBuf> {
    let mut files = vec![PathBuf::from("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(Path::new(REPO).join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .filter(|p| p.file_name().is_some_and(|n| n != "scenario.md"))
        .map(|p| p.strip_prefix(REPO).unwrap().to_path_buf())
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// A number token: its text and byte range. A sign counts only after a space, `(`, `=`, `[`,
/// `,` or `/` (so "2-8" is 2 and 8); U+2212 is a minus too.
#[derive(Debug, Clone)]
struct Num {
    text: String,
    start: usize,
    end: usize,
}

fn numbers(s: &str) -> Vec<Num> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let prev_ok =
            |k: usize| k == 0 || !(b[k - 1].is_ascii_alphanumeric() || b"._".contains(&b[k - 1]));
        let sign_ok = |k: usize| {
            k == 0 || b" (=[,/\t".contains(&b[k - 1]) || (k >= 1 && s[..k].ends_with('\u{a0}'))
        };
        let (sign, j0) = if b[i] == b'-' && sign_ok(i) {
            (true, i + 1)
        } else if s[i..].starts_with('\u{2212}') && sign_ok(i) {
            (true, i + 3)
        } else {
            (false, i)
        };
        let digit_at = |k: usize| k < b.len() && b[k].is_ascii_digit();
        let starts = digit_at(j0) || (j0 < b.len() && b[j0] == b'.' && digit_at(j0 + 1));
        if !starts || (!sign && !prev_ok(i)) {
            i += if s.is_char_boundary(i + 1) {
                1
            } else {
                s[i..].chars().next().unwrap().len_utf8()
            };
            continue;
        }
        let mut j = j0;
        while digit_at(j) {
            j += 1;
        }
        if j < b.len() && b[j] == b'.' && digit_at(j + 1) {
            j += 1;
            while digit_at(j) {
                j += 1;
            }
        }
        if j + 1 < b.len() && (b[j] == b'e' || b[j] == b'E') {
            let k = if b[j + 1] == b'-' || b[j + 1] == b'+' {
                j + 2
            } else {
                j + 1
            };
            if digit_at(k) {
                j = k;
                while digit_at(j) {
                    j += 1;
                }
            }
        }
        let text = s[j0..j].to_string();
        out.push(Num {
            text: if sign { format!("-{text}") } else { text },
            start: i,
            end: j,
        });
        i = j;
    }
    out
}

/// The value of a printed number and half a unit of its last printed digit.
fn printed(text: &str) -> (f64, f64) {
    let v: f64 = text.parse().unwrap();
    let (mant, exp) = match text.find(['e', 'E']) {
        Some(k) => (&text[..k], text[k + 1..].parse::<i32>().unwrap()),
        None => (text, 0),
    };
    let decimals = mant.find('.').map_or(0, |k| mant.len() - k - 1) as i32;
    (v, 0.5 * 10f64.powi(exp - decimals))
}

fn within_digits(text: &str, value: f64) -> bool {
    let (p, half) = printed(text);
    value.is_finite() && (p - value).abs() <= half * (1.0 + 1e-9) + 1e-12 * value.abs()
}

/// A source of values: an output text, by kind.
enum Source {
    Json(serde_json::Value),
    Csv(Vec<String>, Vec<Vec<String>>),
    Text(String),
}

fn parse_source(name: &str, text: String) -> Source {
    if name.ends_with(".csv") {
        let mut r = csv::ReaderBuilder::new()
            .flexible(true)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let head = r.headers().unwrap().iter().map(str::to_string).collect();
        let rows = r
            .records()
            .map(|x| x.unwrap().iter().map(str::to_string).collect())
            .collect();
        return Source::Csv(head, rows);
    }
    match serde_json::from_str(&text) {
        Ok(v) => Source::Json(v),
        Err(_) => Source::Text(text),
    }
}

fn table(path: &str) -> Vec<Vec<String>> {
    std::fs::read_to_string(Path::new(REPO).join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.split('|').map(|c| c.trim().to_string()).collect())
        .collect()
}

/// Every source a tag may name, loaded once: golden outputs, the runs of tests/quoted/runs.txt
/// (run in parallel, only those some tag uses) and the committed files of tests/quoted/files.txt.
fn load_sources(used: &[String]) -> HashMap<String, Result<String, String>> {
    let mut out = HashMap::new();
    let runs: HashMap<String, String> = table("tests/quoted/runs.txt")
        .into_iter()
        .map(|c| (c[0].clone(), c[1].clone()))
        .collect();
    let files: HashMap<String, String> = table("tests/quoted/files.txt")
        .into_iter()
        .map(|c| (c[0].clone(), c.get(1).cloned().unwrap_or_default()))
        .collect();
    let mut to_run = Vec::new();
    for src in used {
        if out.contains_key(src) {
            continue;
        }
        if let Some(f) = src.strip_prefix("golden/") {
            let p = Path::new(REPO).join("tests/golden/out").join(f);
            out.insert(
                src.clone(),
                std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display())),
            );
        } else if let Some(f) = src.strip_prefix("file/") {
            let r = match files.get(f) {
                Some(producer) if !producer.is_empty() => {
                    std::fs::read_to_string(Path::new(REPO).join(f))
                        .map_err(|e| format!("{f}: {e}"))
                }
                _ => Err(format!(
                    "{f} is not listed with its producing script in tests/quoted/files.txt"
                )),
            };
            out.insert(src.clone(), r);
        } else if let Some(name) = src.strip_prefix("run/") {
            match runs.get(name) {
                Some(args) => {
                    out.insert(src.clone(), Err("not run".into()));
                    to_run.push((src.clone(), split_args(args)));
                }
                None => {
                    out.insert(
                        src.clone(),
                        Err(format!("no run {name:?} in tests/quoted/runs.txt")),
                    );
                }
            }
        } else {
            out.insert(
                src.clone(),
                Err(format!(
                    "unknown source {src:?} (golden/FILE, run/NAME or file/PATH)"
                )),
            );
        }
    }
    let results: Vec<(String, Result<String, String>)> = std::thread::scope(|s| {
        let handles: Vec<_> = to_run
            .iter()
            .map(|(src, args)| {
                s.spawn(move || {
                    let o = Command::new(BIN)
                        .args(args)
                        .current_dir(REPO)
                        .output()
                        .unwrap();
                    let r = if o.status.success() {
                        Ok(String::from_utf8_lossy(&o.stdout).into_owned())
                    } else {
                        Err(format!(
                            "gelcrawl {} failed: {}",
                            args.join(" "),
                            String::from_utf8_lossy(&o.stderr)
                        ))
                    };
                    (src.clone(), r)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    out.extend(results);
    out
}

/// Splits a selector's trailing `*K` scale off.
fn scale_of(sel: &str) -> (&str, f64) {
    if let Some(k) = sel.rfind('*')
        && let Ok(x) = sel[k + 1..].trim().parse::<f64>()
    {
        return (sel[..k].trim_end(), x);
    }
    (sel, 1.0)
}

fn cell_value(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok()
}

/// The value a selector picks from a source.
fn select(src: &Source, sel: &str) -> Result<f64, String> {
    let (sel, scale) = scale_of(sel.trim());
    let v = match src {
        Source::Json(v) if sel.contains("/*/") => {
            // the sum over an array: /cycles/*/step_m (the distance travelled)
            let (head, tail) = sel.split_once("/*").unwrap();
            let items = v
                .pointer(head)
                .and_then(|a| a.as_array())
                .ok_or_else(|| format!("no array {head} in the JSON"))?;
            let mut sum = 0.0;
            for it in items {
                sum += it
                    .pointer(tail)
                    .and_then(serde_json::Value::as_f64)
                    .ok_or_else(|| format!("no number {tail} in an item of {head}"))?;
            }
            sum
        }
        Source::Json(v) => {
            let x = v
                .pointer(sel)
                .ok_or_else(|| format!("no {sel} in the JSON"))?;
            x.as_f64()
                .or_else(|| x.as_bool().map(|b| f64::from(u8::from(b))))
                .ok_or_else(|| format!("{sel} is {x}, not a number"))?
        }
        Source::Text(t) => {
            let body = sel
                .strip_prefix('@')
                .ok_or_else(|| format!("a text source needs @LINE#K, not {sel:?}"))?;
            let (pat, k) = body
                .rsplit_once('#')
                .ok_or_else(|| format!("{sel:?}: no #K"))?;
            let k: usize = k.parse().map_err(|_| format!("{sel:?}: bad #K"))?;
            let line = t
                .lines()
                .find(|l| l.contains(pat))
                .ok_or_else(|| format!("no line contains {pat:?}"))?;
            let nums = numbers(line);
            let n = nums
                .get(k.wrapping_sub(1))
                .ok_or_else(|| format!("{pat:?}: the line has {} numbers", nums.len()))?;
            n.text.parse::<f64>().unwrap()
        }
        Source::Csv(head, rows) => {
            let body = sel
                .strip_prefix('[')
                .ok_or_else(|| format!("a CSV source needs [ROW]COLUMN, not {sel:?}"))?;
            let (filter, col) = body
                .split_once(']')
                .ok_or_else(|| format!("{sel:?}: no ]"))?;
            let ci = head
                .iter()
                .position(|h| h == col)
                .ok_or_else(|| format!("no column {col:?}"))?;
            let row = if let Ok(i) = filter.trim().parse::<usize>() {
                rows.get(i.wrapping_sub(1))
                    .ok_or_else(|| format!("no row {i}"))?
            } else {
                // COL=VALUE: numerically when VALUE is a number, else the exact text
                let conds: Vec<(usize, &str)> = filter
                    .split(';')
                    .map(|c| {
                        let (k, v) = c.split_once('=').ok_or(format!("{c:?}: no ="))?;
                        let i = head
                            .iter()
                            .position(|h| h == k.trim())
                            .ok_or(format!("no column {k:?}"))?;
                        Ok((i, v.trim()))
                    })
                    .collect::<Result<_, String>>()?;
                let matches = |cell: &str, v: &str| match (cell_value(cell), cell_value(v)) {
                    (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * y.abs().max(1e-300),
                    _ => cell.trim() == v,
                };
                let hits: Vec<&Vec<String>> = rows
                    .iter()
                    .filter(|r| {
                        conds
                            .iter()
                            .all(|(i, v)| r.get(*i).is_some_and(|c| matches(c, v)))
                    })
                    .collect();
                match hits.as_slice() {
                    [r] => *r,
                    _ => return Err(format!("{} rows match {filter:?}, not 1", hits.len())),
                }
            };
            let c = row.get(ci).map_or("", |s| s);
            cell_value(c).ok_or_else(|| format!("{col} is {c:?}, not a number"))?
        }
    };
    Ok(v * scale)
}

/// One tag found in a document.
#[derive(Debug)]
struct Tag {
    file: String,
    line: usize,
    kind: String,
    body: String,
    /// The tagged number (value tags) or the fenced block's lines (block tags).
    number: Option<String>,
    block: Vec<String>,
}

#[derive(Default)]
struct Scan {
    tags: Vec<Tag>,
    /// Untagged hits of the lint: "FILE: NUMBER UNIT" or "FILE: block $ COMMAND".
    untagged: Vec<String>,
    errors: Vec<String>,
}

/// Strips inline code spans and HTML comments from a prose line (keeps byte positions by
/// blanking), returning the blanked text.
fn blank_code(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut in_code = false;
    let mut rest = line;
    while let Some(c) = rest.chars().next() {
        if !in_code && rest.starts_with("<!--") {
            let end = rest.find("-->").map_or(rest.len(), |k| k + 3);
            out.extend(std::iter::repeat_n(' ', end));
            rest = &rest[end..];
            continue;
        }
        if c == '`' {
            in_code = !in_code;
            out.push(' ');
        } else if in_code {
            out.extend(std::iter::repeat_n(' ', c.len_utf8()));
        } else {
            out.push(c);
        }
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// The tags of one line, outside inline code: (start, end, kind, body).
fn tags_in(line: &str) -> Vec<(usize, usize, String, String)> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = line[from..].find("<!--q:") {
        let start = from + k;
        let Some(e) = line[start..].find("-->") else {
            break;
        };
        if line[..start].matches('`').count() % 2 == 1 {
            from = start + 6; // inside inline code: shown, not a tag
            continue;
        }
        let inner = line[start + 6..start + e].trim();
        let (kind, body) = inner.split_once(' ').unwrap_or((inner, ""));
        out.push((
            start,
            start + e + 3,
            kind.to_string(),
            body.trim().to_string(),
        ));
        from = start + e + 3;
    }
    out
}

/// The unit word right after a number, if it is one of the lint's units.
fn unit_after(s: &str) -> Option<&'static str> {
    let t = s.trim_start_matches([' ', '\u{a0}']);
    UNITS.iter().copied().find(|u| {
        t.starts_with(u)
            && !t[u.len()..]
                .chars()
                .next()
                .is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

fn scan(file: &str, text: &str) -> Scan {
    let mut sc = Scan::default();
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        if line.trim_start().starts_with("```") {
            // a fenced block: the tag is on the line before it
            let fence_indent = line.len() - line.trim_start().len();
            let mut j = i + 1;
            while j < lines.len() && !lines[j].trim_start().starts_with("```") {
                j += 1;
            }
            let body: Vec<String> = lines[i + 1..j.min(lines.len())]
                .iter()
                .map(|l| l.get(fence_indent..).unwrap_or(l.trim_start()).to_string())
                .collect();
            let prev = if i > 0 { lines[i - 1] } else { "" };
            let tag = tags_in(prev)
                .into_iter()
                .find(|t| matches!(t.2.as_str(), "block" | "input" | "timing" | "history"));
            match tag {
                Some((_, _, kind, b)) if kind == "block" => sc.tags.push(Tag {
                    file: file.into(),
                    line: i,
                    kind,
                    body: b,
                    number: None,
                    block: body,
                }),
                Some(_) => {}
                None => {
                    if let Some(cmd) = body.iter().find(|l| l.starts_with("$ gelcrawl")) {
                        // an output example: it must be checked
                        let has_output = body.iter().any(|l| {
                            !l.starts_with('$') && !l.trim().is_empty() && !numbers(l).is_empty()
                        });
                        if has_output {
                            sc.untagged.push(format!("{file}: block {cmd}"));
                        }
                    }
                }
            }
            i = j + 1;
            continue;
        }
        // value tags: the number right before each tag, skipping its unit
        let mut prev_end = 0;
        for (start, end, kind, body) in tags_in(line) {
            if kind == "block" {
                prev_end = end;
                continue; // on the line before a fence
            }
            let before = blank_code(&line[prev_end..start]);
            let trimmed = before
                .trim_end()
                .trim_end_matches(|c: char| {
                    c.is_alphabetic() || "%/°²³·µ^-)$".contains(c) || c == '\u{a0}'
                })
                .trim_end_matches([' ', '\u{a0}']);
            let num = numbers(trimmed)
                .last()
                .filter(|n| n.end == trimmed.len())
                .map(|n| n.text.clone());
            if num.is_none() && !matches!(kind.as_str(), "input" | "timing" | "history") {
                sc.errors.push(format!(
                    "{file}:{}: tag <!--q:{kind} {body}--> follows no number",
                    i + 1
                ));
            }
            sc.tags.push(Tag {
                file: file.into(),
                line: i + 1,
                kind,
                body,
                number: num,
                block: Vec::new(),
            });
            prev_end = end;
        }
        // the lint: numbers with units, each followed (after the unit) by a tag
        let prose = blank_code(line);
        for n in numbers(&prose) {
            let Some(unit) = unit_after(&prose[n.end..]) else {
                continue;
            };
            // the tag right after the number or glued to its unit ("0.32 cm/cycle<!--q:")
            let after_num = line[n.end..].trim_start_matches([' ', '\u{a0}']);
            let word = after_num.split(char::is_whitespace).next().unwrap_or("");
            let tagged = word.contains("<!--q:");
            if !tagged {
                sc.untagged.push(format!("{file}: {} {unit}", n.text));
            }
        }
        i += 1;
    }
    sc
}

/// Checks one block against its source text: each shown line a line of the output.
fn check_block(tag: &Tag, src: &str, errs: &mut Vec<String>) {
    let timing = tag.body.contains(" timing ");
    let skeleton = |s: &str| -> (String, Vec<Num>) {
        let nums = numbers(s);
        let mut sk = String::new();
        let mut last = 0;
        for n in &nums {
            sk.push_str(&s[last..n.start]);
            sk.push('#');
            last = n.end;
        }
        sk.push_str(&s[last..]);
        (sk.split_whitespace().collect::<Vec<_>>().join(" "), nums)
    };
    let src_lines: Vec<(String, Vec<Num>, &str)> = src
        .lines()
        .map(|l| {
            let (sk, n) = skeleton(l);
            (sk, n, l)
        })
        .collect();
    // the shown lines appear in the output in order
    let mut from = 0;
    for (k, shown) in tag.block.iter().enumerate() {
        let t = shown.trim();
        if t.is_empty() || t.starts_with('$') || t == "..." {
            continue;
        }
        let (cut, t) = match t.strip_suffix("...") {
            Some(p) => (true, p.trim_end()),
            None => (false, t),
        };
        let (sk, nums) = skeleton(t);
        let at = format!("{}:{} (block line {})", tag.file, tag.line, k + 1);
        let Some(pos) = src_lines[from..]
            .iter()
            .position(|(s, _, _)| if cut { s.starts_with(&sk) } else { *s == sk })
        else {
            errs.push(format!(
                "{at}: {t:?} is not a line of the output (in order)"
            ));
            continue;
        };
        let (_, snums, sline) = &src_lines[from + pos];
        from += pos + 1;
        let wall = timing && sline.trim_start().starts_with("solver") && sline.ends_with(" s");
        for (i, n) in nums.iter().enumerate() {
            let unit = t[n.end..].trim_start();
            let timed = unit.starts_with("points/s")
                || (unit.starts_with('s') && !unit[1..].starts_with(char::is_alphanumeric));
            if (wall && i + 1 == snums.len()) || (timing && timed) {
                continue; // a wall time or throughput, exempt (dated in the tag)
            }
            let v: f64 = snums[i].text.parse().unwrap();
            if !within_digits(&n.text, v) {
                errs.push(format!("{at}: {} printed, the output has {}", n.text, v));
            }
        }
    }
}

fn is_date(s: &str) -> bool {
    let b = s.as_bytes();
    b.len() == 10
        && b[4] == b'-'
        && b[7] == b'-'
        && b.iter()
            .enumerate()
            .all(|(i, c)| i == 4 || i == 7 || c.is_ascii_digit())
}

fn baseline_path() -> PathBuf {
    Path::new(REPO).join("tests/quoted/baseline.txt")
}

#[test]
fn every_quoted_number_is_produced_by_a_checked_output() {
    let mut scans = Vec::new();
    let mut errs = Vec::new();
    for f in doc_files() {
        let text = std::fs::read_to_string(Path::new(REPO).join(&f)).unwrap();
        let sc = scan(&f.display().to_string(), &text);
        errs.extend(sc.errors.iter().cloned());
        scans.push(sc);
    }
    let tags: Vec<&Tag> = scans.iter().flat_map(|s| &s.tags).collect();
    let mut used: Vec<String> = Vec::new();
    for t in &tags {
        match t.kind.as_str() {
            "input" => {
                if t.body.is_empty() {
                    errs.push(format!(
                        "{}:{}: an input tag says what it is",
                        t.file, t.line
                    ));
                }
            }
            "timing" | "history" => {
                let mut w = t.body.split_whitespace();
                if !w.next().is_some_and(is_date) || w.next().is_none() {
                    errs.push(format!(
                        "{}:{}: a {} tag needs YYYY-MM-DD and the machine or build",
                        t.file, t.line, t.kind
                    ));
                }
            }
            "diff" | "reldiff" => {
                let w: Vec<&str> = t.body.split_whitespace().collect();
                used.extend(w.iter().take(2).map(|x| x.to_string()));
            }
            _ => {
                let src = if t.kind == "block" {
                    t.body.split_whitespace().next().unwrap_or("").to_string()
                } else {
                    t.kind.clone()
                };
                used.push(src);
            }
        }
    }
    let sources = load_sources(&used);
    let mut parsed: HashMap<String, Source> = HashMap::new();
    let mut checked = 0;
    for t in &tags {
        if matches!(t.kind.as_str(), "input" | "timing" | "history") {
            continue;
        }
        let at = format!("{}:{}", t.file, t.line);
        if t.kind == "block" {
            let src = t.body.split_whitespace().next().unwrap_or("");
            if t.body.contains(" timing ") {
                let d = t.body.split(" timing ").nth(1).unwrap_or("");
                let mut w = d.split_whitespace();
                if !w.next().is_some_and(is_date) || w.next().is_none() {
                    errs.push(format!("{at}: the block's timing needs a date and machine"));
                }
            }
            match &sources[src] {
                Ok(text) => check_block(t, text, &mut errs),
                Err(e) => errs.push(format!("{at}: {e}")),
            }
            checked += 1;
            continue;
        }
        if t.kind == "diff" || t.kind == "reldiff" {
            let Some(num) = &t.number else { continue };
            let mut w = t.body.splitn(3, ' ');
            let (a, b, sel) = (
                w.next().unwrap_or(""),
                w.next().unwrap_or(""),
                w.next().unwrap_or(""),
            );
            // reldiff scales the ratio, not the values
            let (sel, k) = if t.kind == "reldiff" {
                scale_of(sel)
            } else {
                (sel, 1.0)
            };
            // `SEL_A vs SEL_B`: a different selector for each source
            let (sel_a, sel_b) = sel.split_once(" vs ").unwrap_or((sel, sel));
            let mut pick = |name: &str, sel: &str| -> Result<f64, String> {
                let text = sources
                    .get(name)
                    .cloned()
                    .unwrap_or(Err("no source".into()))?;
                let src = parsed
                    .entry(name.to_string())
                    .or_insert_with(|| parse_source(name, text));
                select(src, sel).map_err(|e| format!("{name} {sel}: {e}"))
            };
            match (pick(a, sel_a), pick(b, sel_b)) {
                (Ok(x), Ok(y)) => {
                    let v = if t.kind == "diff" {
                        (x - y).abs()
                    } else {
                        k * (x - y) / y.abs()
                    };
                    if within_digits(num, v) {
                        checked += 1;
                    } else {
                        errs.push(format!(
                            "{at}: {num} printed, {} {} gives {v:.6e}",
                            t.kind, t.body
                        ));
                    }
                }
                (Err(e), _) | (_, Err(e)) => errs.push(format!("{at}: {e}")),
            }
            continue;
        }
        let text = match &sources[&t.kind] {
            Ok(x) => x,
            Err(e) => {
                errs.push(format!("{at}: {e}"));
                continue;
            }
        };
        let src = parsed
            .entry(t.kind.clone())
            .or_insert_with(|| parse_source(&t.kind, text.clone()));
        let Some(num) = &t.number else { continue };
        match select(src, &t.body) {
            Ok(v) if within_digits(num, v) => checked += 1,
            Ok(v) => errs.push(format!(
                "{at}: {num} printed, {} {} gives {v:.6e}",
                t.kind, t.body
            )),
            Err(e) => errs.push(format!("{at}: {} {}: {e}", t.kind, t.body)),
        }
    }
    eprintln!("quoted: {checked} numbers and blocks checked");

    // the lint, against the baseline of numbers not tagged yet
    let mut now: BTreeMap<String, usize> = BTreeMap::new();
    for u in scans.iter().flat_map(|s| &s.untagged) {
        *now.entry(u.clone()).or_default() += 1;
    }
    if std::env::var_os("GELCRAWL_QUOTED_BASELINE").is_some() {
        let mut text = String::from(
            "# tests/quoted.rs: numbers with units in README.md and docs/*.md not tagged yet, one\n\
             # line per occurrence. Only ever remove lines (tag the number, docs/testing.md).\n",
        );
        for (k, n) in &now {
            for _ in 0..*n {
                text.push_str(k);
                text.push('\n');
            }
        }
        std::fs::write(baseline_path(), text).unwrap();
    } else {
        let mut base: BTreeMap<String, usize> = BTreeMap::new();
        for l in std::fs::read_to_string(baseline_path())
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        {
            *base.entry(l.to_string()).or_default() += 1;
        }
        for (k, n) in &now {
            let b = base.get(k).copied().unwrap_or(0);
            if *n > b {
                errs.push(format!(
                    "untagged: {k} ({n} occurrences, baseline {b}): tag it (docs/testing.md, \
                     \"Quoted numbers\")"
                ));
            }
        }
        for (k, b) in &base {
            let n = now.get(k).copied().unwrap_or(0);
            if n < *b {
                errs.push(format!(
                    "tests/quoted/baseline.txt lists {k} {b} times, the docs have {n}: remove \
                     the stale lines"
                ));
            }
        }
    }
    assert!(errs.is_empty(), "quoted numbers:\n{}", errs.join("\n"));
}

#[test]
fn the_checker_sees_a_drifted_number_and_an_untagged_one() {
    // half a unit of the last printed digit
    assert!(within_digits("0.32", 0.3249));
    assert!(!within_digits("0.32", 0.3251));
    assert!(within_digits("1617", 1617.4));
    assert!(!within_digits("1617", 1606.0));
    assert!(within_digits("1e-7", 1.4e-7));
    assert!(!within_digits("1e-10", 1e-7));
    assert!(!within_digits("0.32", f64::NAN));
    let n: Vec<String> = numbers("cycles 2-8, eps -1.5e-3 (x=-2) and \u{2212}0.5, c0.67")
        .into_iter()
        .map(|n| n.text)
        .collect();
    assert_eq!(n, ["2", "8", "-1.5e-3", "-2", "-0.5"]);
    // a tagged number, an untagged one, an input and a code span
    let sc = scan(
        "x.md",
        "step 0.32 cm<!--q:golden/a /b*100--> and 1.2 mm, R = 3 mm<!--q:input radius--> `4 cm`\n",
    );
    assert_eq!(sc.untagged, ["x.md: 1.2 mm"]);
    assert_eq!(sc.tags.len(), 2);
    assert_eq!(sc.tags[0].number.as_deref(), Some("0.32"));
    let json = parse_source("a", "{\"b\": 0.0031996}".into());
    assert!((select(&json, "/b*100").unwrap() - 0.31996).abs() < 1e-12);
    let text = parse_source(
        "t",
        "steady step (cycles 2-8)      0.3189 cm/cycle\n".into(),
    );
    assert_eq!(select(&text, "@steady step#3").unwrap(), 0.3189);
    let csv = parse_source("c.csv", "s,c,step\n0.3,0.67,1.5\n0.5,0.67,3.2\n".into());
    assert_eq!(select(&csv, "[s=0.5;c=0.67]step").unwrap(), 3.2);
    assert_eq!(select(&csv, "[1]step").unwrap(), 1.5);
    // a block line that drifted
    let tag = Tag {
        file: "x.md".into(),
        line: 1,
        kind: "block".into(),
        body: "golden/x timing 2026-12-19 vm".into(),
        number: None,
        block: vec![
            "$ gelcrawl run".into(),
            "steady step (cycles 2-8)      0.3190 cm/cycle".into(),
            "solver  bdf: 5 steps, 0.049 s".into(),
        ],
    };
    let mut errs = Vec::new();
    check_block(
        &tag,
        "steady step (cycles 2-8)      0.3189 cm/cycle\nsolver  bdf: 5 steps, 0.037 s\n",
        &mut errs,
    );
    assert_eq!(errs.len(), 1, "{errs:?}");
}
