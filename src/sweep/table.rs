//! The sweep CSV on disk: reading it back (to resume or merge), appending rows as points
//! finish, and rewriting it in grid order once complete.

use super::row::{PointResult, RESULT_COLUMNS, SweepRow};
use crate::error::{Context, Result, bail, foreign};
use std::fs::File;
use std::path::Path;

/// A sweep CSV: the header and the typed rows, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCsv {
    pub header: Vec<String>,
    pub rows: Vec<SweepRow>,
    /// An incomplete last line (the process was killed while writing it) was dropped.
    pub dropped_partial_row: bool,
}

impl SweepCsv {
    /// The number of axis columns (between `point` and `status`).
    pub fn axes(&self) -> usize {
        self.header.len() - 1 - RESULT_COLUMNS.len()
    }
}

/// Reads a sweep CSV; `Ok(None)` if it does not exist, an empty table if it is empty. A last
/// line without its newline is dropped (and flagged) when `allow_partial`, and an error
/// otherwise; but a file without one whole line is never a sweep CSV (gelcrawl writes the
/// header line whole, by a rename, before any row), so it is refused, not taken for a row cut
/// off by a kill.
pub fn read(path: &Path, allow_partial: bool) -> Result<Option<SweepCsv>> {
    let bytes = match crate::limits::read_results(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    let complete = match bytes.iter().rposition(|&b| b == b'\n') {
        Some(i) => i + 1,
        None => 0,
    };
    let dropped_partial_row = complete < bytes.len();
    if complete == 0 && !bytes.is_empty() {
        bail!(
            "{} is not a gelcrawl sweep CSV: it holds {} bytes and no whole line (a sweep CSV \
             starts with its header line `point,…`); refusing to resume or replace it: move it \
             away or choose another output",
            path.display(),
            bytes.len()
        );
    }
    if dropped_partial_row && !allow_partial {
        bail!(
            "{} ends in an incomplete row: the sweep that wrote it did not finish; rerun it",
            path.display()
        );
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(&bytes[..complete]);
    let mut records = reader.records();
    let header: Vec<String> = match records.next() {
        Some(h) => h
            .with_context(|| format!("{}: unreadable header", path.display()))?
            .iter()
            .map(str::to_string)
            .collect(),
        None if bytes.is_empty() => {
            return Ok(Some(SweepCsv {
                header: Vec::new(),
                rows: Vec::new(),
                dropped_partial_row,
            }));
        }
        None => bail!("{} is empty", path.display()),
    };
    if header.first().map(String::as_str) != Some("point")
        || header.len() < 1 + RESULT_COLUMNS.len()
        || header[header.len() - RESULT_COLUMNS.len()..] != RESULT_COLUMNS[..]
    {
        bail!(
            "{} is not a gelcrawl sweep CSV: its header is not `point, <axes>, {}`",
            path.display(),
            RESULT_COLUMNS.join(", ")
        );
    }
    let axes = header.len() - 1 - RESULT_COLUMNS.len();
    let mut rows = Vec::new();
    for (i, rec) in records.enumerate() {
        let line = i + 2;
        let rec =
            rec.with_context(|| format!("{}: line {line} is not valid CSV", path.display()))?;
        if rec.len() != header.len() {
            bail!(
                "{}: line {line} has {} cells, the header has {}",
                path.display(),
                rec.len(),
                header.len()
            );
        }
        let point: usize = rec[0].parse().with_context(|| {
            format!(
                "{}: line {line}: point {:?} is not a grid index",
                path.display(),
                &rec[0]
            )
        })?;
        // the result columns by name and type (PointResult), after the point and the axes
        let results: csv::StringRecord = rec.iter().skip(1 + axes).collect();
        let result: PointResult = results.deserialize(None).with_context(|| {
            format!(
                "{}: line {line} is not a sweep result row (columns `{}`)",
                path.display(),
                RESULT_COLUMNS.join(", ")
            )
        })?;
        rows.push(SweepRow {
            point,
            axes: rec.iter().skip(1).take(axes).map(str::to_string).collect(),
            result,
        });
    }
    Ok(Some(SweepCsv {
        header,
        rows,
        dropped_partial_row,
    }))
}

fn writer<W: std::io::Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new().has_headers(false).from_writer(w)
}

/// The CSV text of a header and rows (written through serde: [`SweepRow`]).
pub fn to_bytes(header: &[String], rows: &[SweepRow]) -> Result<Vec<u8>> {
    let mut w = writer(Vec::new());
    w.write_record(header).map_err(foreign)?;
    for r in rows {
        w.serialize(r).map_err(foreign)?;
    }
    w.into_inner().map_err(|e| foreign(e.into_error()))
}

/// Writes the table sorted by grid index, atomically.
pub fn write_sorted(path: &Path, header: &[String], rows: &mut [SweepRow]) -> Result<()> {
    rows.sort_by_key(|r| r.point);
    Ok(crate::atomic::write_file(path, &to_bytes(header, rows)?)?)
}

/// Appends rows to a sweep CSV as points finish; each row is flushed to the file at once.
pub struct Appender {
    w: csv::Writer<File>,
}

impl Appender {
    /// Opens `path` for appending (it must hold the header already).
    pub fn open(path: &Path) -> Result<Appender> {
        let f = crate::atomic::open_waiting(path, std::fs::OpenOptions::new().append(true))
            .map_err(|e| {
                crate::atomic::FileError::from_io(
                    &e,
                    format!("cannot open {} for appending: {e}", path.display()),
                )
            })?;
        Ok(Appender { w: writer(f) })
    }

    pub(crate) fn append(&mut self, row: &SweepRow) -> std::io::Result<()> {
        self.w.serialize(row).map_err(std::io::Error::other)?;
        self.w.flush()
    }
}
