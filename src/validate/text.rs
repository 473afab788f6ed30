//! The text format of a validation [`Report`]: per claim its statement and source, the
//! paper's value, each model's value with its verdict and rule, and the verdict with its note.

use super::Report;
use std::fmt::Write;

/// The report as text (what `gelcrawl validate` prints).
pub fn render(r: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Validation of {} against Vernerey & Shen 2017 (N = {}; schedule modes: {})",
        r.scenario,
        r.elements,
        r.modes.join(", ")
    );
    for (k, c) in r.claims.iter().enumerate() {
        let _ = writeln!(out);
        let _ = writeln!(out, "{}. {} [{}]", k + 1, c.claim, c.id);
        let _ = writeln!(out, "   source:  {}", c.source);
        let _ = writeln!(out, "   paper:   {}", c.paper);
        for m in &c.model {
            let _ = writeln!(out, "   {}: {}", m.mode, m.value);
            let _ = writeln!(out, "      {}: {}", m.verdict.text(), m.rule);
        }
        let _ = writeln!(out, "   verdict: {} ({})", c.verdict.text(), c.note);
    }
    let count = |v| r.claims.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{} claims: {} agree, {} disagree, {} not testable with the model",
        r.claims.len(),
        count(super::Verdict::Agrees),
        count(super::Verdict::Disagrees),
        count(super::Verdict::NotTestable)
    );
    out
}
