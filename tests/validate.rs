//! `gelcrawl validate` (docs/validation.md): the committed report is the command's output,
//! word for word (docs/results/validate.txt and .json, and the output block of
//! docs/validation.md); the JSON has the documented fields, with each verdict following its
//! rule's outcome; the command stops on its stop poll and names bad input.
//!
//! `GELCRAWL_BLESS=1 cargo test --release --test validate` rewrites the three (only when the
//! model's results move on purpose, in a commit that says why).

mod common;

use common::{gelcrawl_in, ok, stderr, stdout};
use std::path::Path;

const REPO: &str = env!("CARGO_MANIFEST_DIR");
const DOC: &str = "docs/validation.md";
const TEXT: &str = "docs/results/validate.txt";
const JSON: &str = "docs/results/validate.json";
/// The tag on the line before the fenced output block of docs/validation.md.
const BLOCK_TAG: &str = "<!--q:block file/docs/results/validate.txt-->";

fn repo() -> &'static Path {
    Path::new(REPO)
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(repo().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The document with its output block replaced by `output` (the `$ gelcrawl validate` line
/// kept), or the block as it stands when `output` is None.
fn doc_block(doc: &str, output: Option<&str>) -> (String, String) {
    let lines: Vec<&str> = doc.lines().collect();
    let tag = lines
        .iter()
        .position(|l| l.trim() == BLOCK_TAG)
        .unwrap_or_else(|| panic!("{DOC}: no line {BLOCK_TAG}"));
    assert!(
        lines[tag + 1].starts_with("```"),
        "{DOC}: no fence after the tag"
    );
    assert_eq!(
        lines[tag + 2],
        "$ gelcrawl validate",
        "{DOC}: the block's command"
    );
    let end = tag
        + 3
        + lines[tag + 3..]
            .iter()
            .position(|l| l.starts_with("```"))
            .expect("the block's closing fence");
    let block: String = lines[tag + 3..end]
        .iter()
        .map(|l| format!("{l}\n"))
        .collect();
    let mut out: Vec<String> = lines[..tag + 3].iter().map(|l| l.to_string()).collect();
    out.extend(output.unwrap_or(&block).lines().map(|l| l.to_string()));
    out.extend(lines[end..].iter().map(|l| l.to_string()));
    (block, out.join("\n") + "\n")
}

#[test]
fn committed_report_is_the_commands_output() {
    let text = gelcrawl_in(repo(), &["validate"]);
    ok(&text);
    let json = gelcrawl_in(repo(), &["validate", "--json"]);
    ok(&json);
    let (text, json) = (stdout(&text), stdout(&json));
    let doc = read(DOC);
    if std::env::var_os("GELCRAWL_BLESS").is_some() {
        std::fs::write(repo().join(TEXT), &text).unwrap();
        std::fs::write(repo().join(JSON), &json).unwrap();
        std::fs::write(repo().join(DOC), doc_block(&doc, Some(&text)).1).unwrap();
        return;
    }
    let hint = "(bless with GELCRAWL_BLESS=1 cargo test --release --test validate)";
    assert_eq!(
        read(TEXT),
        text,
        "{TEXT} differs from `gelcrawl validate` {hint}"
    );
    assert_eq!(
        read(JSON),
        json,
        "{JSON} differs from `gelcrawl validate --json` {hint}"
    );
    assert_eq!(
        doc_block(&doc, None).0,
        text,
        "{DOC}'s output block differs {hint}"
    );
}

#[test]
fn json_has_the_documented_fields() {
    let out = gelcrawl_in(
        repo(),
        &["validate", "--json", "--set", "numerics.elements=25"],
    );
    ok(&out);
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).expect("JSON");
    assert_eq!(v["elements"], 25);
    let modes: Vec<&str> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    assert_eq!(modes[0], "fixed");
    let claims = v["claims"].as_array().expect("claims[]");
    let verdicts = ["agrees", "disagrees", "not_testable"];
    let mut ids = Vec::new();
    for c in claims {
        for key in ["id", "claim", "source", "paper", "note"] {
            assert!(
                c[key].as_str().is_some_and(|s| !s.is_empty()),
                "{key} of {c}"
            );
        }
        ids.push(c["id"].as_str().unwrap().to_string());
        let model = c["model"].as_array().expect("model[]");
        // every schedule mode appears once in every claim's model values
        for m in &modes {
            assert_eq!(
                model.iter().filter(|x| x["mode"] == *m).count(),
                1,
                "mode {m} in {}",
                c["id"]
            );
        }
        for m in model {
            assert!(verdicts.contains(&m["verdict"].as_str().unwrap()), "{m}");
            let rule = m["rule"].as_str().unwrap();
            // the verdict is the rule's printed outcome (no hand-written verdict)
            match m["verdict"].as_str().unwrap() {
                "agrees" => assert!(rule.ends_with(": yes"), "{rule}"),
                "disagrees" => assert!(rule.ends_with(": no"), "{rule}"),
                _ => assert!(
                    !rule.ends_with(": yes") && !rule.ends_with(": no"),
                    "{rule}"
                ),
            }
            assert!(m["quantities"].is_array());
        }
        assert_eq!(c["verdict"], model[0]["verdict"], "{}", c["id"]);
    }
    for id in [
        "step-c0.67-sw0.5",
        "zero-step-sw0",
        "step-grows-with-sw",
        "sw0.3-moves",
        "optimum-c",
        "cstar-decreases",
        "step-linear-in-length",
        "anchor-back-front",
        "alpha-formula",
        "eps-ap",
        "durations",
        "return-to-l0",
    ] {
        assert!(ids.iter().any(|x| x == id), "claim {id} missing: {ids:?}");
    }
    let mut sorted = ids.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), ids.len(), "duplicate ids: {ids:?}");
    // the durations are inputs under the fixed schedule: never a verdict there
    let d = claims.iter().find(|c| c["id"] == "durations").unwrap();
    let fixed = d["model"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["mode"] == "fixed")
        .unwrap();
    assert_eq!(fixed["verdict"], "not_testable");
    // the symmetric ratchet's step vanishes by symmetry, far below the 0.005 cm resolution
    let z = claims.iter().find(|c| c["id"] == "zero-step-sw0").unwrap();
    for q in z["model"][0]["quantities"].as_array().unwrap() {
        assert!(q["value"].as_f64().unwrap().abs() < 1e-8, "{q}");
    }
}

#[test]
fn stops_on_its_poll_and_names_bad_input() {
    // the report takes about 2 s on 2 cores; --max-time stops it between solver steps
    let out = gelcrawl_in(repo(), &["validate", "--max-time", "0.05"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("stopped by --max-time"),
        "{}",
        stderr(&out)
    );
    assert!(stdout(&out).is_empty());
    let out = gelcrawl_in(repo(), &["validate", "--set", "schedule.cycles=1"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("schedule.cycles = 1"),
        "{}",
        stderr(&out)
    );
}
