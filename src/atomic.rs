//! Every file gelcrawl writes goes through here (run -o, sweep CSV and summary, merge, plot
//! files, compare --csv). The rules (README "Output files"):
//!
//! - A regular file (new or existing) is written to a temporary file beside it
//!   (`.NAME.XXXX.part`), synced, then renamed over it: readers see the old file or the whole new
//!   one, never a half-written one. An existing file keeps its permissions (and, where the
//!   process may, its owner); other hard links to it keep the old content.
//! - A symlink is followed (to its final target, even a dangling one) and the TARGET is replaced
//!   as above; the link stays.
//! - A character or block device or a FIFO is opened for writing and written through (nothing
//!   is replaced, so `-o /dev/null` or a pipe to a reader work); the bytes are sent only once
//!   they are complete. A FIFO is opened by [`open_waiting`], so Ctrl-C ends the wait for its
//!   reader.
//! - A directory, a socket or a path naming no file is refused with the path named.
//!
//! [`Staged`] writes several files as one unit: all are written before any is renamed into
//! place. [`check_outputs`] refuses an output that is an input or another output of the same
//! command (compared by file identity, so `./a.csv`, `a.csv` and a link to it are the same);
//! [`check_output_dir`] refuses an input or output inside an output directory.
//!
//! Every error is a [`FileError`]: refused before anything is written (bad input, exit 2), an
//! I/O failure with the OS error (exit 1), or interrupted (exit 130); README "Exit status".

use std::fs::File;
#[cfg(feature = "files")]
use std::io::Seek;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Why a file could not be written or opened; the message names the path (and the OS error).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct FileError {
    pub kind: FileErrorKind,
    pub message: String,
}

/// What kind of failure a [`FileError`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileErrorKind {
    /// Refused before anything is written: the path names no file, a directory, a socket, an
    /// input of the command, a file gelcrawl did not write (bad input).
    Refused,
    /// The OS failed to create, write, sync or rename (a full disk, no permission): the
    /// message ends with the OS error.
    Io,
    /// Ctrl-C or SIGTERM ([`interrupted`]) while waiting for the other end of a FIFO.
    Interrupted,
}

impl FileError {
    pub fn refused(message: impl Into<String>) -> FileError {
        FileError {
            kind: FileErrorKind::Refused,
            message: message.into(),
        }
    }

    pub fn io(message: impl Into<String>) -> FileError {
        FileError {
            kind: FileErrorKind::Io,
            message: message.into(),
        }
    }

    /// An I/O failure `message`, or [`FileErrorKind::Interrupted`] when `e` is the
    /// interruption of [`open_waiting`].
    pub fn from_io(e: &std::io::Error, message: String) -> FileError {
        FileError {
            kind: if is_interruption(e) {
                FileErrorKind::Interrupted
            } else {
                FileErrorKind::Io
            },
            message,
        }
    }
}

/// Raised by the command line's SIGINT/SIGTERM handler; polled while waiting for the other end
/// of a FIFO (an `open` blocked in the kernel would never see the handler's flag).
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Marks the process interrupted (Ctrl-C, SIGTERM): a wait in [`open_waiting`] ends.
pub fn raise_interrupt() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Whether [`raise_interrupt`] was called.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// The error of a wait for a FIFO ended by [`raise_interrupt`].
#[derive(Debug, thiserror::Error)]
#[error("interrupted while waiting for the other end of the FIFO {0}")]
pub struct FifoWaitInterrupted(pub PathBuf);

/// Whether `e` is the interruption of [`open_waiting`] (an io error of kind Interrupted
/// wrapping [`FifoWaitInterrupted`]).
pub fn is_interruption(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::Interrupted
        && e.get_ref()
            .is_some_and(|inner| inner.is::<FifoWaitInterrupted>())
}

/// Whether `path` (symlinks followed) is a FIFO.
#[cfg(unix)]
pub fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(path).is_ok_and(|m| m.file_type().is_fifo())
}

#[cfg(not(unix))]
pub fn is_fifo(_: &Path) -> bool {
    false
}

/// Opens `path` with `options`. A FIFO's `open` blocks in the kernel until the other end is
/// opened (a reader for writing, a writer for reading) and no signal handler ends it, so it is
/// opened in a helper thread while this one polls [`interrupted`] every 20 ms: Ctrl-C gives an
/// error of kind Interrupted ([`is_interruption`]) at once. The helper, still blocked, ends
/// with the process.
pub(crate) fn open_waiting(path: &Path, options: &std::fs::OpenOptions) -> std::io::Result<File> {
    if !is_fifo(path) {
        return options.open(path);
    }
    let (tx, rx) = std::sync::mpsc::channel();
    let (p, o) = (path.to_path_buf(), options.clone());
    std::thread::spawn(move || {
        // the receiver is gone when the wait was interrupted: the file is then closed here
        let _ = tx.send(o.open(&p));
    });
    loop {
        match rx.recv_timeout(std::time::Duration::from_millis(20)) {
            Ok(r) => return r,
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if interrupted() {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::Interrupted,
                        FifoWaitInterrupted(path.to_path_buf()),
                    ));
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(std::io::Error::other("the thread opening the FIFO failed"));
            }
        }
    }
}

/// Opens `path` for reading (a FIFO through [`open_waiting`]).
pub(crate) fn open_read(path: &Path) -> std::io::Result<File> {
    open_waiting(path, std::fs::OpenOptions::new().read(true))
}

/// The directory a file is written in ("." for a bare file name).
pub fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// A temporary file beside `path` (`.NAME.XXXX.part`), to be renamed over it when complete;
/// dropped unrenamed, it deletes itself.
#[cfg(feature = "files")]
pub(crate) fn temp_beside(path: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let prefix = part_prefix(path);
    // the file gets the permissions of any new file (0666 less the umask), not tempfile's 0600
    part_builder(&prefix, 0o666).tempfile_in(parent_dir(path))
}

/// The name prefix `.NAME.` of the temporaries written beside `path` (with suffix `.part`).
fn part_prefix(path: &Path) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!(".{name}.")
}

/// A builder of `.NAME.XXXX.part` temporaries created with `mode` (less the umask) on Unix.
#[cfg(feature = "files")]
fn part_builder(prefix: &str, mode: u32) -> tempfile::Builder<'_, 'static> {
    let mut builder = tempfile::Builder::new();
    builder.prefix(prefix).suffix(".part");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(mode));
    }
    #[cfg(not(unix))]
    let _ = mode;
    builder
}

/// What writing to a path means (see the module rules).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// Replace (or create) the regular file at this path (symlinks already followed); the
    /// existing file's metadata, if any, is kept.
    Replace {
        path: PathBuf,
        existing: Option<ExistingFile>,
    },
    /// Open this device or FIFO for writing and write through.
    Direct { path: PathBuf, kind: &'static str },
}

/// The metadata of a regular file about to be replaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExistingFile {
    pub mode: u32,
    pub uid: u32,
    pub gid: u32,
}

impl Target {
    /// The path actually written (the final target of a symlink).
    pub fn path(&self) -> &Path {
        match self {
            Target::Replace { path, .. } | Target::Direct { path, .. } => path,
        }
    }
}

/// Follows `path` through any symlinks (at most 40, like the kernel) and says how it is
/// written. The error names the path.
pub fn resolve(path: &Path) -> Result<Target, FileError> {
    let refuse =
        |why: String| FileError::refused(format!("cannot write {}: {why}", path.display()));
    if path.as_os_str().is_empty() || path.file_name().is_none() {
        return Err(refuse("the path names no file".into()));
    }
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        let meta = match std::fs::symlink_metadata(&p) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                let dir = parent_dir(&p);
                if !dir.is_dir() {
                    return Err(refuse(format!(
                        "the directory {} does not exist",
                        dir.display()
                    )));
                }
                if p.file_name().is_none() {
                    return Err(refuse(format!("{} names no file", p.display())));
                }
                return Ok(Target::Replace {
                    path: p,
                    existing: None,
                });
            }
            Err(e) => return Err(refuse(e.to_string())),
        };
        let t = meta.file_type();
        if t.is_symlink() {
            let link = std::fs::read_link(&p).map_err(|e| refuse(e.to_string()))?;
            p = if link.is_absolute() {
                link
            } else {
                parent_dir(&p).join(link)
            };
            continue;
        }
        let shown = if p == path {
            String::new()
        } else {
            format!(" (the link's target {})", p.display())
        };
        return if t.is_file() {
            Ok(Target::Replace {
                path: p,
                existing: Some(existing_file(&meta)),
            })
        } else if t.is_dir() {
            Err(refuse(format!("it is a directory{shown}")))
        } else if let Some(kind) = special_kind(&t) {
            Ok(Target::Direct { path: p, kind })
        } else {
            Err(refuse(format!("it is a socket{shown}")))
        };
    }
    Err(refuse("too many levels of symbolic links".into()))
}

/// A file being written: a temporary file (renamed into place by [`OutputFile::commit`]) or, for a
/// device or FIFO, an anonymous temporary file copied to it on commit (the writer may seek, a
/// FIFO cannot). Dropped without commit, nothing is left behind and the target is untouched.
#[cfg(feature = "files")]
pub struct OutputFile {
    target: Target,
    requested: PathBuf,
    temp: Temp,
}

#[cfg(feature = "files")]
enum Temp {
    Named(tempfile::NamedTempFile),
    Anonymous(File),
}

#[cfg(feature = "files")]
impl OutputFile {
    /// Prepares to write `path` (see the module rules). The error names the path.
    pub fn create(path: &Path) -> Result<OutputFile, FileError> {
        let target = resolve(path)?;
        let fail = |e: std::io::Error| {
            FileError::io(format!(
                "cannot create a temporary file for {}: {e}",
                target.path().display()
            ))
        };
        let temp = match &target {
            Target::Replace { path: p, existing } => {
                let tmp = temp_beside(p).map_err(fail)?;
                if let Some(x) = existing {
                    keep_metadata(tmp.as_file(), x);
                }
                Temp::Named(tmp)
            }
            Target::Direct { .. } => Temp::Anonymous(tempfile::tempfile().map_err(fail)?),
        };
        Ok(OutputFile {
            target,
            requested: path.to_path_buf(),
            temp,
        })
    }

    /// The file to write (seekable).
    pub fn file(&self) -> &File {
        match &self.temp {
            Temp::Named(t) => t.as_file(),
            Temp::Anonymous(f) => f,
        }
    }

    /// What this output writes to.
    pub fn target(&self) -> &Target {
        &self.target
    }

    fn fail(&self, what: &str, e: std::io::Error) -> FileError {
        failure(&self.target, &self.requested, what, e)
    }

    /// Syncs the data written through [`OutputFile::file`]; for a regular file the data is then
    /// complete on disk and only the rename remains. Returns the number of bytes.
    fn finish_data(&mut self) -> Result<u64, FileError> {
        let f = self.file();
        let len = f
            .metadata()
            .map(|m| m.len())
            .map_err(|e| self.fail("write", e))?;
        if let Temp::Named(t) = &self.temp {
            t.as_file().sync_all().map_err(|e| self.fail("write", e))?;
        }
        Ok(len)
    }

    /// Puts the written data in place: renames the temporary file over the target, or copies it
    /// to the device or FIFO. Returns the number of bytes written.
    pub fn commit(mut self) -> Result<u64, FileError> {
        let len = self.finish_data()?;
        self.place()?;
        Ok(len)
    }

    fn place(self) -> Result<(), FileError> {
        let OutputFile {
            target,
            requested,
            temp,
        } = self;
        let fail = |what: &str, e: std::io::Error| failure(&target, &requested, what, e);
        match temp {
            Temp::Named(t) => t
                .persist(target.path())
                .map(|_| ())
                .map_err(|e| fail("rename the finished file into", e.error)),
            Temp::Anonymous(mut src) => {
                src.rewind().map_err(|e| fail("write", e))?;
                let mut dst = open_waiting(target.path(), std::fs::OpenOptions::new().write(true))
                    .map_err(|e| fail("open", e))?;
                std::io::copy(&mut src, &mut dst)
                    .and_then(|_| dst.flush())
                    .map(|_| ())
                    .map_err(|e| fail("write", e))
            }
        }
    }
}

/// "cannot WHAT PATH: E", naming the link too when the target is a link's.
fn failure(target: &Target, requested: &Path, what: &str, e: std::io::Error) -> FileError {
    let shown = if target.path() == requested {
        requested.display().to_string()
    } else {
        format!(
            "{} (through the link {})",
            target.path().display(),
            requested.display()
        )
    };
    FileError::from_io(&e, format!("cannot {what} {shown}: {e}"))
}

/// The permissions and owner of a regular file being replaced.
#[cfg(unix)]
fn existing_file(meta: &std::fs::Metadata) -> ExistingFile {
    use std::os::unix::fs::MetadataExt;
    ExistingFile {
        mode: meta.mode() & 0o7777,
        uid: meta.uid(),
        gid: meta.gid(),
    }
}

/// Off Unix (a wasm32 build of the core, which writes no files) there are no modes or owners.
#[cfg(not(unix))]
fn existing_file(_: &std::fs::Metadata) -> ExistingFile {
    ExistingFile {
        mode: 0o644,
        uid: 0,
        gid: 0,
    }
}

/// The kind of a file written through rather than replaced: a device or a FIFO.
#[cfg(unix)]
fn special_kind(t: &std::fs::FileType) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    if t.is_char_device() {
        Some("character device")
    } else if t.is_block_device() {
        Some("block device")
    } else if t.is_fifo() {
        Some("FIFO")
    } else {
        None
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> Option<&'static str> {
    None
}

#[cfg(not(unix))]
fn keep_metadata(_: &File, _: &ExistingFile) {}

/// Gives the replacement the replaced file's permissions and, where allowed, its owner.
#[cfg(unix)]
fn keep_metadata(f: &File, x: &ExistingFile) {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    // the owner first: a chown may clear the set-id bits that set_permissions then restores
    if let Ok(m) = f.metadata()
        && (m.uid() != x.uid || m.gid() != x.gid)
    {
        // only root may give a file away; otherwise the new file is the writer's (documented)
        let _ = std::os::unix::fs::fchown(f, Some(x.uid), Some(x.gid));
    }
    let _ = f.set_permissions(std::fs::Permissions::from_mode(x.mode));
}

/// Writes `contents` to `path` under the module rules. The error names the path.
#[cfg(feature = "files")]
pub fn write_file(path: &Path, contents: &[u8]) -> Result<(), FileError> {
    let out = OutputFile::create(path)?;
    out.file()
        .write_all(contents)
        .map_err(|e| out.fail("write", e))?;
    out.commit().map(|_| ())
}

/// Writes `contents` to `path` under the module rules (without the `files` feature: the
/// temporary file `.NAME.PID-N.part` beside a regular file is created here, not by the
/// tempfile crate, and removed if the write fails). The error names the path.
#[cfg(not(feature = "files"))]
pub fn write_file(path: &Path, contents: &[u8]) -> Result<(), FileError> {
    use std::sync::atomic::AtomicUsize;
    static SERIAL: AtomicUsize = AtomicUsize::new(0);
    let target = resolve(path)?;
    let fail = |what: &str, e: std::io::Error| failure(&target, path, what, e);
    match &target {
        Target::Replace { path: p, existing } => {
            let n = SERIAL.fetch_add(1, Ordering::Relaxed);
            let temp =
                parent_dir(p).join(format!("{}{}-{n}.part", part_prefix(p), std::process::id()));
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&temp)
                .map_err(|e| fail("create a temporary file for", e))?;
            if let Some(x) = existing {
                keep_metadata(&f, x);
            }
            let written = f
                .write_all(contents)
                .and_then(|_| f.sync_all())
                .map_err(|e| fail("write", e))
                .and_then(|_| {
                    std::fs::rename(&temp, p).map_err(|e| fail("rename the finished file into", e))
                });
            if written.is_err() {
                let _ = std::fs::remove_file(&temp);
            }
            written
        }
        Target::Direct { .. } => {
            let mut f = open_waiting(target.path(), std::fs::OpenOptions::new().write(true))
                .map_err(|e| fail("open", e))?;
            f.write_all(contents)
                .and_then(|_| f.flush())
                .map_err(|e| fail("write", e))
        }
    }
}

/// Several files written as one unit: every file is written and synced before any is put in
/// place, so a full disk or an error leaves all the old files as they were.
#[cfg(feature = "files")]
#[derive(Default)]
pub struct Staged {
    outputs: Vec<OutputFile>,
}

#[cfg(feature = "files")]
impl Staged {
    pub fn new() -> Staged {
        Staged::default()
    }

    /// Writes `contents` for `path` (not yet in place).
    pub fn add(&mut self, path: &Path, contents: &[u8]) -> Result<(), FileError> {
        let mut out = OutputFile::create(path)?;
        out.file()
            .write_all(contents)
            .map_err(|e| out.fail("write", e))?;
        out.finish_data()?;
        self.outputs.push(out);
        Ok(())
    }

    /// Puts every file in place (renames; no data is written any more for regular files).
    pub fn commit(self) -> Result<(), FileError> {
        for out in self.outputs {
            out.place()?;
        }
        Ok(())
    }
}

/// A directory of files written as one unit (`run --vtk DIR`): the files go into a temporary
/// directory beside DIR (`.NAME.XXXX.part`), each synced as it is written; [`OutputDir::commit`]
/// puts the whole directory in place. Dropped uncommitted, the temporary directory is removed
/// and DIR is as it was. An existing DIR is replaced only when every entry in it is a file
/// this writer's caller owns (`owned(name)`, e.g. a previous run's series), so a directory
/// holding anything else is never emptied; a symlink or a file at DIR is refused. Only the
/// entries found by [`OutputDir::create`] are removed: a file that appeared in DIR since then
/// (another program's, or this command's own `-o DIR/x`) makes the commit refuse, and is never
/// deleted.
#[cfg(feature = "files")]
pub struct OutputDir {
    target: PathBuf,
    temp: tempfile::TempDir,
    /// The entries of the existing DIR being replaced (name, identity); None for a new DIR.
    replace: Option<Vec<DirEntryId>>,
}

/// A file of a directory: its name and (device, inode).
#[cfg(feature = "files")]
type DirEntryId = (std::ffi::OsString, Option<(u64, u64)>);

/// The entries of the directory `path` (names and identities, symlinks not followed).
#[cfg(feature = "files")]
fn dir_entries(path: &Path) -> std::io::Result<Vec<(DirEntryId, bool)>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(path)? {
        let entry = entry?;
        let is_file = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
        let id = if is_file {
            identity(&entry.path())
        } else {
            None
        };
        out.push(((entry.file_name(), id), is_file));
    }
    Ok(out)
}

/// The first entry of the directory `path` that is not one of `known` (same name and
/// identity), if any.
#[cfg(feature = "files")]
fn foreign_entry(path: &Path, known: &[DirEntryId]) -> std::io::Result<Option<String>> {
    Ok(dir_entries(path)?
        .into_iter()
        .find(|(e, is_file)| !*is_file || !known.contains(e))
        .map(|((name, _), _)| name.to_string_lossy().into_owned()))
}

#[cfg(feature = "files")]
impl OutputDir {
    /// Prepares to write the directory `path`. The error names the path and why.
    pub fn create(path: &Path, owned: &dyn Fn(&str) -> bool) -> Result<OutputDir, FileError> {
        let shown = path.display();
        let replace = match std::fs::symlink_metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                if !parent_dir(path).is_dir() {
                    return Err(FileError::refused(format!(
                        "cannot write the directory {shown}: the directory {} does not exist",
                        parent_dir(path).display()
                    )));
                }
                None
            }
            Err(e) => {
                return Err(FileError::refused(format!(
                    "cannot write the directory {shown}: {e}"
                )));
            }
            Ok(m) if m.file_type().is_symlink() => {
                return Err(FileError::refused(format!(
                    "cannot write the directory {shown}: it is a symbolic link; give the \
                     directory itself"
                )));
            }
            Ok(m) if !m.is_dir() => {
                return Err(FileError::refused(format!(
                    "cannot write the directory {shown}: it exists and is not a directory"
                )));
            }
            Ok(_) => {
                let entries = dir_entries(path).map_err(|e| {
                    FileError::io(format!("cannot read the directory {shown}: {e}"))
                })?;
                for ((name, _), is_file) in &entries {
                    let name = name.to_string_lossy();
                    if !is_file || !owned(&name) {
                        return Err(FileError::refused(format!(
                            "the directory {shown} holds {name}, which gelcrawl did not write: \
                             refusing to replace it; give a new or empty directory"
                        )));
                    }
                }
                Some(entries.into_iter().map(|(e, _)| e).collect())
            }
        };
        let prefix = part_prefix(path);
        // the mode of any new directory (0777 less the umask), not tempfile's 0700
        let temp = part_builder(&prefix, 0o777)
            .tempdir_in(parent_dir(path))
            .map_err(|e| {
                FileError::io(format!(
                    "cannot create a temporary directory for {shown}: {e}"
                ))
            })?;
        Ok(OutputDir {
            target: path.to_path_buf(),
            temp,
            replace,
        })
    }

    /// Writes the file `name` (a plain file name) of the directory, synced.
    pub fn write(&self, name: &str, contents: &[u8]) -> Result<(), FileError> {
        let p = self.temp.path().join(name);
        let fail = |e: std::io::Error| {
            FileError::io(format!(
                "cannot write {} in {}: {e}",
                name,
                self.target.display()
            ))
        };
        let mut f = File::create(&p).map_err(fail)?;
        f.write_all(contents).map_err(fail)?;
        f.sync_data().map_err(fail)
    }

    /// Puts the directory in place: renames it to the target. An existing target (checked by
    /// [`OutputDir::create`]) must still hold only the entries found then; it is moved aside,
    /// and once the new one is in place those entries are removed, and nothing else.
    pub fn commit(self) -> Result<(), FileError> {
        let shown = self.target.display().to_string();
        let staged = self.temp.keep();
        let undo = |e: std::io::Error, what: &str| {
            let _ = std::fs::remove_dir_all(&staged);
            FileError::io(format!("cannot {what} {shown}: {e}"))
        };
        let Some(old) = &self.replace else {
            return std::fs::rename(&staged, &self.target)
                .map_err(|e| undo(e, "rename the finished directory into"));
        };
        match foreign_entry(&self.target, old) {
            Err(e) => return Err(undo(e, "read the directory")),
            Ok(Some(name)) => {
                // the new series is kept where it was written: nothing is lost
                return Err(FileError::refused(format!(
                    "{name} appeared in the directory {shown} while this run wrote its series \
                     (gelcrawl did not write it): refusing to replace {shown}; the new series \
                     is in {}",
                    staged.display()
                )));
            }
            Ok(None) => {}
        }
        let aside = tempfile::Builder::new()
            .prefix(&part_prefix(&self.target))
            .suffix(".old")
            .tempdir_in(parent_dir(&self.target))
            .map_err(|e| undo(e, "move aside the old"))?
            .keep();
        // rename over the empty placeholder directory (allowed for an empty target)
        std::fs::rename(&self.target, &aside).map_err(|e| {
            let _ = std::fs::remove_dir(&aside);
            undo(e, "move aside the old")
        })?;
        if let Err(e) = std::fs::rename(&staged, &self.target) {
            let _ = std::fs::rename(&aside, &self.target);
            return Err(undo(e, "rename the finished directory into"));
        }
        // remove the old series' files only: one that arrived between the check above and the
        // move stays (and so does the directory holding it)
        for (name, id) in old {
            let p = aside.join(name);
            if identity_no_follow(&p) == *id {
                let _ = std::fs::remove_file(&p);
            }
        }
        if std::fs::remove_dir(&aside).is_err() {
            return Err(FileError::io(format!(
                "the new series is in {shown}, but files appeared in the old {shown} while it \
                 was replaced (gelcrawl did not write them): they are kept in {}",
                aside.display()
            )));
        }
        Ok(())
    }
}

/// The identity of a regular file at `path`, not following a symlink; None for anything else.
#[cfg(feature = "files")]
fn identity_no_follow(path: &Path) -> Option<(u64, u64)> {
    std::fs::symlink_metadata(path)
        .ok()
        .filter(|m| m.is_file())
        .and_then(|_| identity(path))
}

/// Temporary files or directories (`.NAME.XXXX.part`) beside the target of `path` (a file,
/// or a directory such as `run --vtk DIR`'s): left by a write that was killed (SIGKILL, power
/// loss), or in progress in another process; never removed automatically, so that another
/// writer's file is not deleted under it.
pub fn leftover_temporaries(path: &Path) -> Vec<PathBuf> {
    let target = match resolve(path) {
        Ok(Target::Replace { path: target, .. }) => target,
        Ok(Target::Direct { .. }) => return Vec::new(),
        // a directory is written beside itself (OutputDir)
        Err(_) if path.is_dir() || !path.exists() => path.to_path_buf(),
        Err(_) => return Vec::new(),
    };
    let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Vec::new();
    };
    let prefix = format!(".{name}.");
    let mut found: Vec<PathBuf> = std::fs::read_dir(parent_dir(&target))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.starts_with(&prefix) && n.ends_with(".part")
        })
        .map(|e| e.path())
        .collect();
    found.sort();
    found
}

/// The identity (device, inode) of the file at `path`, following symlinks; None if it does not
/// exist.
#[cfg(unix)]
pub fn identity(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

/// Off Unix (a wasm32 build of the core) files have no inode to compare.
#[cfg(not(unix))]
pub fn identity(_: &Path) -> Option<(u64, u64)> {
    None
}

/// Whether two paths name the same file: the same inode when it exists, else the same final
/// target (symlinks followed) in the same directory.
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (identity(a), identity(b)) {
        (Some(x), Some(y)) => x == y,
        (None, None) => {
            let key = |p: &Path| -> Option<(Option<(u64, u64)>, std::ffi::OsString)> {
                let t = resolve(p).ok()?;
                let t = t.path();
                Some((identity(parent_dir(t)), t.file_name()?.to_os_string()))
            };
            match (key(a), key(b)) {
                (Some(x), Some(y)) => x == y,
                _ => a == b,
            }
        }
        _ => false,
    }
}

/// Whether `path` is a device or FIFO (written through, never replaced).
pub fn is_stream(path: &Path) -> bool {
    matches!(resolve(path), Ok(Target::Direct { .. }))
}

/// Refuses an output that is one of the inputs or another output (each given with what it is,
/// e.g. ("the sweep CSV", path)). Devices and FIFOs may be several outputs at once.
pub fn check_outputs(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> Result<(), FileError> {
    for (i, (what, out)) in outputs.iter().enumerate() {
        for (in_what, input) in inputs {
            if same_file(out, input) {
                return Err(FileError::refused(format!(
                    "{what} {} would overwrite {in_what} {}: refusing to write over an input; \
                     choose another output name",
                    out.display(),
                    input.display()
                )));
            }
        }
        for (other_what, other) in &outputs[..i] {
            if same_file(out, other) && !is_stream(out) {
                return Err(FileError::refused(format!(
                    "{what} {} and {other_what} {} are the same file: choose another output name",
                    out.display(),
                    other.display()
                )));
            }
        }
    }
    Ok(())
}

/// Whether the file `path` is inside the directory `dir` (at any depth), comparing
/// directories by identity; `dir` need not exist yet (then its name is compared).
pub fn inside_dir(path: &Path, dir: &Path) -> bool {
    let target = match resolve(path) {
        Ok(t) => t.path().to_path_buf(),
        Err(_) => path.to_path_buf(),
    };
    let parent = parent_dir(&target);
    match std::fs::canonicalize(parent) {
        Ok(real) => {
            let mut a: Option<&Path> = Some(&real);
            while let Some(d) = a {
                if same_file(d, dir) {
                    return true;
                }
                a = d.parent();
            }
            false
        }
        // the parent does not exist: it is `dir` when they name the same place
        Err(_) => same_file(parent, dir),
    }
}

/// Refuses an output directory (`what`, `dir`) that holds one of `files` (the command's inputs
/// and its other outputs, each with what it is): the directory is replaced whole, so such a
/// file would be deleted or written into it.
pub fn check_output_dir(
    (what, dir): (&str, &Path),
    files: &[(&str, &Path)],
) -> Result<(), FileError> {
    for (file_what, file) in files {
        if inside_dir(file, dir) {
            return Err(FileError::refused(format!(
                "{file_what} {} is inside {what} {}, which is replaced as a whole: choose a \
                 path outside it",
                file.display(),
                dir.display()
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn replaces_whole_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        write_file(&p, b"first").unwrap();
        write_file(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let e = write_file(&dir.path().join("missing/out.csv"), b"x").unwrap_err();
        assert!(e.message.contains("missing/out.csv"), "{e}");
        assert_eq!(e.kind, FileErrorKind::Refused);
    }

    #[test]
    fn keeps_permissions_and_follows_links() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.csv");
        std::fs::write(&real, b"old").unwrap();
        std::fs::set_permissions(&real, std::fs::Permissions::from_mode(0o640)).unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink("real.csv", &link).unwrap();
        write_file(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
        let mode = std::fs::metadata(&real).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
        // a dangling link creates its target
        let dangling = dir.path().join("d.csv");
        std::os::unix::fs::symlink("sub-target.csv", &dangling).unwrap();
        write_file(&dangling, b"x").unwrap();
        assert_eq!(
            std::fs::read(dir.path().join("sub-target.csv")).unwrap(),
            b"x"
        );
        assert!(
            write_file(dir.path(), b"x")
                .unwrap_err()
                .message
                .contains("directory")
        );
    }

    #[test]
    fn output_dir_replaces_only_its_own_files() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("series");
        let owned = |n: &str| n.ends_with(".vtu");
        let w = OutputDir::create(&out, &owned).unwrap();
        w.write("a.vtu", b"1").unwrap();
        // not in place before the commit
        assert!(!out.exists());
        w.commit().unwrap();
        assert_eq!(std::fs::read(out.join("a.vtu")).unwrap(), b"1");
        // replaced whole: the old file not written again is gone
        let w = OutputDir::create(&out, &owned).unwrap();
        w.write("b.vtu", b"2").unwrap();
        w.commit().unwrap();
        assert!(!out.join("a.vtu").exists());
        assert_eq!(std::fs::read(out.join("b.vtu")).unwrap(), b"2");
        // dropped uncommitted: nothing changes, nothing left beside
        let w = OutputDir::create(&out, &owned).unwrap();
        w.write("c.vtu", b"3").unwrap();
        drop(w);
        assert!(out.join("b.vtu").exists() && !out.join("c.vtu").exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // a foreign file: refused, named
        std::fs::write(out.join("notes.txt"), b"mine").unwrap();
        let e = OutputDir::create(&out, &owned).err().unwrap();
        assert!(e.message.contains("notes.txt"), "{e}");
        // a file at the path: refused
        let f = dir.path().join("file");
        std::fs::write(&f, b"x").unwrap();
        assert!(OutputDir::create(&f, &owned).is_err());
    }

    /// A file that appeared in DIR after `create` (another program's, or the command's own
    /// `-o DIR/run.mcap`) was deleted with the old series by the commit; now the commit
    /// refuses, the file and the old series stay, and the new series is kept beside.
    #[test]
    fn output_dir_never_removes_a_file_it_did_not_find() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("series");
        let owned = |n: &str| n.ends_with(".vtu");
        let w = OutputDir::create(&out, &owned).unwrap();
        w.write("a.vtu", b"1").unwrap();
        w.commit().unwrap();
        let w = OutputDir::create(&out, &owned).unwrap();
        w.write("b.vtu", b"2").unwrap();
        std::fs::write(out.join("run.mcap"), b"mine").unwrap();
        let e = w.commit().unwrap_err();
        assert_eq!(e.kind, FileErrorKind::Refused);
        assert!(e.message.contains("run.mcap appeared"), "{e}");
        assert_eq!(std::fs::read(out.join("run.mcap")).unwrap(), b"mine");
        assert_eq!(std::fs::read(out.join("a.vtu")).unwrap(), b"1");
        // the new series is kept in its temporary directory, and named
        let kept = leftover_temporaries(&out);
        assert_eq!(kept.len(), 1, "{kept:?}");
        assert!(e.message.contains(&kept[0].display().to_string()), "{e}");
        assert_eq!(std::fs::read(kept[0].join("b.vtu")).unwrap(), b"2");
        // once the foreign file is gone, the series is replaced
        std::fs::remove_file(out.join("run.mcap")).unwrap();
        let w = OutputDir::create(&out, &owned).unwrap();
        w.write("c.vtu", b"3").unwrap();
        w.commit().unwrap();
        assert_eq!(names_in(&out), ["c.vtu"]);
    }

    fn names_in(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn inputs_inside_an_output_directory() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::create_dir(d.join("v")).unwrap();
        let inside = d.join("v").join("x.mcap");
        let twisted = d.join("v").join("..").join("v").join("x.mcap");
        let outside = d.join("x.mcap");
        assert!(inside_dir(&inside, &d.join("v")) && inside_dir(&twisted, &d.join("v")));
        assert!(!inside_dir(&outside, &d.join("v")));
        // DIR not yet created
        assert!(inside_dir(&d.join("w").join("x"), &d.join("w")));
        let e = check_output_dir(("the dir", &d.join("v")), &[("the file", &inside)]);
        assert_eq!(e.unwrap_err().kind, FileErrorKind::Refused);
    }

    #[test]
    fn outputs_compared_by_identity() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        std::fs::write(&a, b"x").unwrap();
        let dotted = dir.path().join(".").join("a.csv");
        assert!(same_file(&a, &dotted));
        let link = dir.path().join("l.csv");
        std::os::unix::fs::symlink(&a, &link).unwrap();
        assert!(check_outputs(&[("the CSV", &link)], &[("the input", &a)]).is_err());
        let new1 = dir.path().join("n.json");
        let new2 = dir.path().join(".").join("n.json");
        assert!(check_outputs(&[("x", &new1), ("y", &new2)], &[]).is_err());
        assert!(check_outputs(&[("x", &new1)], &[("y", &a)]).is_ok());
    }
}
