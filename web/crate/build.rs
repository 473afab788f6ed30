//! Embeds the paper's scenarios (scenarios/paper-*.toml, not the sweep or calibration files) as the page's
//! presets, so the list follows the directory.

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    println!("cargo::rerun-if-changed={}", dir.display());
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("the scenarios directory")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| {
            let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            n.starts_with("paper-")
                && n.ends_with(".toml")
                && !n.ends_with(".sweep.toml")
                && !n.ends_with(".fit.toml")
        })
        .collect();
    files.sort();
    let mut out = String::from(
        "/// (file name, text) of every paper scenario.\npub const PRESETS: &[(&str, &str)] = &[\n",
    );
    for p in &files {
        let name = p.file_name().unwrap().to_str().unwrap();
        let path = p.canonicalize().expect("a scenario file");
        let _ = writeln!(
            out,
            "    ({name:?}, include_str!({:?})),",
            path.display().to_string()
        );
    }
    out.push_str("];\n");
    let dest = Path::new(&std::env::var("OUT_DIR").unwrap()).join("presets.rs");
    std::fs::write(dest, out).expect("OUT_DIR is writable");
}
