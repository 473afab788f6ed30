//! Writing figures: the CSV data tables beside them and the overwrite policy (an existing file
//! is replaced only if it is this figure's; all files written before any is put in place).

use super::render::Rendered;
use crate::error::{Context, Result, bail, foreign};
use std::path::{Path, PathBuf};

/// A CSV table: a header (names with units) and rows of cells.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CsvTable {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl CsvTable {
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> CsvTable {
        CsvTable {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }
    pub fn push(&mut self, row: Vec<String>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }
    pub fn to_csv(&self) -> Result<Vec<u8>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.header).map_err(foreign)?;
        for r in &self.rows {
            w.write_record(r).map_err(foreign)?;
        }
        w.into_inner().map_err(|e| crate::error::input!("CSV: {e}"))
    }
}

/// Whether the existing file at `path` (if any) is one gelcrawl wrote for this figure: an SVG
/// or PNG of that kind, or a data CSV with the same header line. Anything else is never
/// replaced (README "Output files").
fn replaceable(path: &Path, new: &[u8]) -> Result<()> {
    use std::io::Read;
    let mut head = Vec::new();
    // a device or FIFO is written through, never replaced (and a FIFO must not be opened here:
    // that would wait for a writer)
    if crate::atomic::is_stream(path) {
        return Ok(());
    }
    match std::fs::File::open(path) {
        Ok(f) => {
            f.take(4096)
                .read_to_end(&mut head)
                .with_context(|| format!("cannot read the existing {}", path.display()))?;
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => {
            return Err(e).with_context(|| format!("cannot read the existing {}", path.display()));
        }
    }
    let first_line = |b: &[u8]| b.split(|&c| c == b'\n').next().map(<[u8]>::to_vec);
    let ours = match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => head.starts_with(b"<svg") || head.starts_with(b"<?xml"),
        Some("png") => head.starts_with(b"\x89PNG\r\n\x1a\n"),
        _ => head.is_empty() || first_line(&head) == first_line(new),
    };
    if !ours {
        bail!(
            "{} exists and is not this figure's file (gelcrawl replaces only a figure or plot \
             data it wrote): refusing to overwrite it; move it away or choose another --output \
             or --prefix",
            path.display()
        );
    }
    Ok(())
}

/// Writes every rendered figure (all of them are rendered before anything is written) into
/// the output directory, creating it if needed; returns the paths written. No file written
/// may be one of `inputs` (what the figures were read from), and an existing file is replaced
/// only if it is this figure's ([`replaceable`]); all files are written before any is put in
/// place, so a failure (e.g. a full disk) leaves every old file as it was.
pub fn write_all(
    dir: &Path,
    prefix: &str,
    figures: &[Rendered],
    inputs: &[&Path],
) -> Result<Vec<PathBuf>> {
    // a path through a file is refused (bad input, as crate::atomic refuses an output path);
    // any other OS error creating the directory (no permission, a full disk) is an I/O failure
    std::fs::create_dir_all(dir).map_err(|e| {
        let what = format!("cannot create the output directory {}", dir.display());
        match e.kind() {
            std::io::ErrorKind::AlreadyExists | std::io::ErrorKind::NotADirectory => {
                crate::error::input!("{what}: {e}")
            }
            _ => crate::Error::io(dir, what, &e),
        }
    })?;
    // encode every CSV first: nothing is written unless everything is ready
    let mut files: Vec<(PathBuf, std::borrow::Cow<[u8]>)> = Vec::new();
    for f in figures {
        let stem = format!("{prefix}{}", f.stem);
        files.push((dir.join(format!("{stem}.svg")), f.svg.as_bytes().into()));
        files.push((dir.join(format!("{stem}.png")), f.png.as_slice().into()));
        for (suffix, t) in &f.tables {
            files.push((dir.join(format!("{stem}{suffix}.csv")), t.to_csv()?.into()));
        }
    }
    let outputs: Vec<(&str, &Path)> = files
        .iter()
        .map(|(p, _)| ("the plot file", p.as_path()))
        .collect();
    let ins: Vec<(&str, &Path)> = inputs.iter().map(|p| ("the input", *p)).collect();
    crate::atomic::check_outputs(&outputs, &ins)?;
    for (path, bytes) in &files {
        replaceable(path, bytes)?;
    }
    let mut staged = crate::atomic::Staged::new();
    for (path, bytes) in &files {
        staged
            .add(path, bytes)
            .map_err(|e| crate::Error::from(e).at_path(path))?;
    }
    staged.commit()?;
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An output directory through a regular file is refused as bad input (exit 2, as
    /// crate::atomic refuses such a path), with the directory and the OS error named; nothing
    /// is written.
    #[test]
    fn an_output_directory_through_a_file_is_bad_input() {
        let d = tempfile::tempdir().unwrap();
        let file = d.path().join("notes.txt");
        std::fs::write(&file, "mine").unwrap();
        let dir = file.join("figs");
        let e = write_all(&dir, "", &[], &[]).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::Input, "{e}");
        let m = e.to_string();
        assert!(
            m.starts_with(&format!(
                "cannot create the output directory {}: ",
                dir.display()
            )) && m.contains("(os error 20)"),
            "{m}"
        );
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    }
}
