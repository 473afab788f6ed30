//! The library/CLI split, checked on the source: no module of the library (everything under
//! src/ except src/main.rs and src/cli/) prints to stdout or stderr or uses the CLI's crates
//! (clap, indicatif, ctrlc), nor anyhow (the library returns `gelcrawl::Error`, docs/layout.md
//! "Errors"; anyhow is no dependency of the library's package). Printing, argument parsing, progress bars and exit codes belong to
//! the CLI; the library returns data and reports progress through observer traits.
//!
//! The rule read from the source: comments (`//`, `/* */`) and string literals are blanked out
//! first, then the code of `#[cfg(test)]` items (a unit-test module may print a diagnostic) is
//! dropped: from the attribute to the end of the item it annotates (its matching brace). What
//! remains is production code, searched for the macros and crate paths by token boundary.

use std::path::{Path, PathBuf};

const FORBIDDEN_MACROS: [&str; 5] = ["println", "eprintln", "print", "eprint", "dbg"];
const FORBIDDEN_CRATES: [&str; 4] = ["clap", "indicatif", "ctrlc", "anyhow"];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The library's source files: src/ without the binary (main.rs and cli/).
fn library_files() -> Vec<PathBuf> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.retain(|p| {
        let rel = p.strip_prefix(&src).unwrap();
        rel != Path::new("main.rs") && !rel.starts_with("cli")
    });
    files.sort();
    files
}

/// The text with comments and the contents of string and char literals replaced by spaces
/// (newlines kept, so line numbers stay right).
fn strip_comments_and_strings(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    let mut i = 0;
    while i < c.len() {
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
        } else if c[i] == 'r' && matches!(c.get(i + 1), Some('"') | Some('#')) && {
            // a raw string r"..." or r#"..."#, not an identifier ending in r
            let prev_ident = i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_');
            let mut j = i + 1;
            while c.get(j) == Some(&'#') {
                j += 1;
            }
            !prev_ident && c.get(j) == Some(&'"')
        } {
            let mut hashes = 0;
            i += 1;
            while c[i] == '#' {
                hashes += 1;
                i += 1;
            }
            out.push('"');
            i += 1;
            while i < c.len() {
                if c[i] == '"' && (0..hashes).all(|k| c.get(i + 1 + k) == Some(&'#')) {
                    i += 1 + hashes;
                    break;
                }
                out.push(blank(c[i]));
                i += 1;
            }
            out.push('"');
        } else if c[i] == '"' {
            out.push('"');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
            out.push('"');
            i += 1;
        } else if c[i] == '\'' && (c.get(i + 2) == Some(&'\'') || (c.get(i + 1) == Some(&'\\'))) {
            // a char literal ('x', '\n', '\''), not a lifetime
            out.push('\'');
            i += 1;
            while i < c.len() && c[i] != '\'' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(' ');
                    i += 1;
                }
            }
            out.push('\'');
            i += 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// The code without the items marked `#[cfg(test)]`: from the attribute to the `;` or the
/// closing brace of the item (comments and strings already blanked, so braces balance).
fn without_test_items(code: &str) -> String {
    let mut out = code.to_string();
    let marker = "#[cfg(test)]";
    let mut from = 0;
    while let Some(at) = out[from..].find(marker).map(|k| k + from) {
        let bytes = out.as_bytes();
        let mut j = at + marker.len();
        let mut depth = 0usize;
        let mut end = out.len();
        while j < bytes.len() {
            match bytes[j] {
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = j + 1;
                        break;
                    }
                }
                b';' if depth == 0 => {
                    end = j + 1;
                    break;
                }
                _ => {}
            }
            j += 1;
        }
        let blanked: String = out[at..end]
            .chars()
            .map(|ch| if ch == '\n' { '\n' } else { ' ' })
            .collect();
        out.replace_range(at..end, &blanked);
        from = at + blanked.len();
    }
    out
}

fn is_ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// The 1-based lines where `word` appears as a whole identifier followed by `after`
/// (e.g. `println` + `!`, `clap` + `::`).
fn occurrences(code: &str, word: &str, after: &[&str]) -> Vec<usize> {
    let mut lines = Vec::new();
    for (n, line) in code.lines().enumerate() {
        let mut from = 0;
        while let Some(k) = line[from..].find(word).map(|k| k + from) {
            let before_ok = line[..k].chars().next_back().is_none_or(|ch| !is_ident(ch));
            let rest = line[k + word.len()..].trim_start();
            if before_ok && after.iter().any(|a| rest.starts_with(a)) {
                lines.push(n + 1);
            }
            from = k + word.len();
        }
    }
    lines
}

/// Every violation as `path:line: what`.
fn violations(path: &Path, text: &str) -> Vec<String> {
    let code = without_test_items(&strip_comments_and_strings(text));
    let mut found = Vec::new();
    for m in FORBIDDEN_MACROS {
        for line in occurrences(&code, m, &["!"]) {
            found.push(format!("{}:{line}: {m}!", path.display()));
        }
    }
    for c in FORBIDDEN_CRATES {
        // `use clap::...`, `clap::Args`, `#[derive(clap::Args)]`, `extern crate clap;`
        for line in occurrences(&code, c, &["::", ";", "as "]) {
            found.push(format!("{}:{line}: uses {c}", path.display()));
        }
    }
    found
}

/// The modules the quasi-static theory must not import: the simulation and the drivers built on
/// it (the reference theory is computed without the dynamic model; the optimum c* over both,
/// which runs the simulation, lives in `compare::optimum`).
const ABOVE_QUASISTATIC: [&str; 6] = [
    "simulate", "periodic", "compare", "sweep", "fit", "optimize",
];

/// Lines of `code` naming one of [`ABOVE_QUASISTATIC`] as a module path (`simulate::run`,
/// `use crate::{simulate, ..}`, `use crate::simulate;`, `simulate as s`).
fn upward_imports(path: &Path, code: &str) -> Vec<String> {
    let mut found = Vec::new();
    for m in ABOVE_QUASISTATIC {
        for line in occurrences(code, m, &["::", ";", ",", "}", "as "]) {
            found.push(format!("{}:{line}: uses {m}", path.display()));
        }
    }
    found
}

#[test]
fn quasistatic_does_not_import_the_simulation() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/quasistatic");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    assert!(
        files.len() >= 5,
        "src/quasistatic/ has {} files",
        files.len()
    );
    let mut all = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        all.extend(upward_imports(
            f,
            &without_test_items(&strip_comments_and_strings(&text)),
        ));
    }
    assert!(
        all.is_empty(),
        "the quasi-static theory imports the simulation or a driver:\n{}",
        all.join("\n")
    );
    // the check finds what it looks for, and not a comment or another identifier
    let p = Path::new("x.rs");
    for bad in [
        "use crate::simulate::{self, StepEvent};",
        "fn f() { crate::simulate::run(s, o, t); }",
        "use crate::{physics, simulate};",
        "use crate::compare::optimum;",
    ] {
        assert_eq!(upward_imports(p, bad).len(), 1, "{bad}");
    }
    for ok in [
        "fn simulated() {} fn f(simulate_it: bool) {}",
        "use crate::physics::Physics;",
    ] {
        assert!(upward_imports(p, ok).is_empty(), "{ok}");
    }
}

#[test]
fn the_library_neither_prints_nor_uses_the_cli_crates() {
    let files = library_files();
    assert!(
        files.len() > 30,
        "the library's source files were found ({} of them)",
        files.len()
    );
    let mut all = Vec::new();
    for f in &files {
        all.extend(violations(f, &std::fs::read_to_string(f).unwrap()));
    }
    assert!(
        all.is_empty(),
        "printing or CLI crates in the library (move them to src/cli/):\n{}",
        all.join("\n")
    );
}

#[test]
fn the_check_finds_what_it_looks_for() {
    // the scanner itself: each of these must be caught ...
    let caught = [
        "fn f() { println!(\"x\"); }",
        "fn f() { eprintln !(\"x\"); }",
        "fn f() { print!(\"x\") }",
        "fn f() { eprint!(\"x\") }",
        "fn f() { let y = dbg!(1); }",
        "use clap::Args;",
        "#[derive(clap::Args)] struct A;",
        "fn f() { let b = indicatif::ProgressBar::new(1); }",
        "fn f() { ctrlc::set_handler(|| ()); }",
        "fn f() -> anyhow::Result<()> { Ok(()) }",
        "use anyhow::Context;",
        "#[cfg(test)] mod t {}\nfn f() { println!(\"after the test module\"); }",
    ];
    for code in caught {
        assert!(
            !violations(Path::new("x.rs"), code).is_empty(),
            "not caught: {code}"
        );
    }
    // ... and none of these (comments, strings, test modules, other identifiers)
    let allowed = [
        "// println!(\"in a comment\")\nfn f() {}",
        "/* eprintln!(\"block\") /* nested */ */ fn f() {}",
        "fn f() -> &'static str { \"println!(\\\"in a string\\\")\" }",
        "fn f() -> &'static str { r#\"use clap::Args; dbg!(x)\"# }",
        "#[cfg(test)]\nmod tests { fn t() { println!(\"{}\", '\"'); } }",
        "fn my_println() {} fn f() { my_println(); let clapper = 1; }",
        "fn f(w: &mut String) { use std::fmt::Write; let _ = writeln!(w, \"x\"); }",
        "fn f() { let c = '{'; let d = '\\''; }",
    ];
    for code in allowed {
        let v = violations(Path::new("x.rs"), code);
        assert!(v.is_empty(), "wrongly caught in {code}: {v:?}");
    }
}

/// anyhow is not a dependency of the library's package (the CLI needs none either: it maps
/// `gelcrawl::Error` by its kind).
#[test]
fn anyhow_is_no_dependency_of_the_library() {
    let manifest =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml")).unwrap();
    let deps: Vec<&str> = manifest
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .filter(|l| l.split(['=', ' ']).next() == Some("anyhow"))
        .collect();
    assert!(deps.is_empty(), "anyhow in Cargo.toml: {deps:?}");
}
