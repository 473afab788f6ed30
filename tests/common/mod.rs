//! Helpers shared by the CLI tests (`mod common;` in each test file): the binary under test and
//! running it in a temporary directory. Each test file uses only some of them.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output, Stdio};

/// The binary under test; GELCRAWL_TEST_BIN runs the tests against another build (e.g. the
/// one before a fix, to see them fail).
pub fn bin() -> String {
    std::env::var("GELCRAWL_TEST_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_gelcrawl").into())
}

/// Runs the binary in `dir` with no stdin and captures its output.
pub fn gelcrawl_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("the binary runs")
}

/// Runs a shell script in `dir`.
pub fn sh(dir: &Path, script: &str) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .current_dir(dir)
        .output()
        .expect("sh runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Asserts the command succeeded, showing its stderr otherwise.
pub fn ok(o: &Output) {
    assert!(o.status.success(), "failed: {}", stderr(o));
}

/// `a.zip(b)` that first asserts both have the same length: a zip of result lists of unequal
/// length would silently compare only their common prefix.
pub fn zip_eq<A, B>(a: A, b: B) -> std::iter::Zip<A::IntoIter, B::IntoIter>
where
    A: IntoIterator,
    B: IntoIterator,
    A::IntoIter: ExactSizeIterator,
    B::IntoIter: ExactSizeIterator,
{
    let (a, b) = (a.into_iter(), b.into_iter());
    assert_eq!(
        a.len(),
        b.len(),
        "zipped lists of unequal length ({} and {})",
        a.len(),
        b.len()
    );
    a.zip(b)
}

/// Splits a command line on spaces; "double quotes" group words (tests/golden/commands.txt,
/// tests/quoted/runs.txt).
pub fn split_args(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut any = false;
    for ch in s.chars() {
        match ch {
            '"' => {
                quoted = !quoted;
                any = true;
            }
            ' ' if !quoted => {
                if any {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            c => {
                cur.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(cur);
    }
    out
}

/// The embedded default scenario with `--set`-style overrides (the in-process tests).
pub fn scenario(overrides: &[&str]) -> gelcrawl::scenario::Scenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    gelcrawl::scenario::load_scenario(gelcrawl::scenario::DEFAULT_SCENARIO_TOML, "test", &o)
        .expect("valid test scenario")
}

/// Runs `s` with no observer.
pub fn simulate(s: &gelcrawl::scenario::Scenario) -> gelcrawl::simulate::RunResult {
    let mut obs = |_: &gelcrawl::simulate::StepEvent| -> gelcrawl::Result<()> { Ok(()) };
    gelcrawl::simulate::run(s, &mut obs, &|| false).expect("run succeeds")
}

/// The eigenvalues of a dense matrix (a monodromy, `periodic::dense_monodromy`) as (re, im),
/// largest modulus first.
pub fn eigenvalues_by_modulus(m: &nalgebra::DMatrix<f64>) -> Vec<(f64, f64)> {
    let mut z: Vec<(f64, f64)> = m
        .complex_eigenvalues()
        .iter()
        .map(|z| (z.re, z.im))
        .collect();
    z.sort_by(|a, b| b.0.hypot(b.1).total_cmp(&a.0.hypot(a.1)));
    z
}
