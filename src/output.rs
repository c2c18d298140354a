//! Where every output goes, written so that nothing it replaces is lost.
//!
//! - A regular file, or a path that does not exist yet: the bytes go to a hidden temporary file
//!   beside it (`.NAME.XXXXXX.tmp`), which is flushed, synced and renamed over the target; on an
//!   error, Ctrl-C or SIGTERM (with a handler calling [`remove_temporaries_then`], as the
//!   command line's does) the temporary file is removed and the old file is untouched. A new
//!   file gets mode 0666 less the umask, a replaced one keeps its mode.
//! - A symbolic link: kept; its target is replaced as above.
//! - A character or block device, a FIFO, a Unix socket: opened and written directly, never
//!   unlinked or renamed over.
//! - `-`: standard output.
//!
//! Every write error (ENOSPC, EPIPE, …) is an [`Error::Write`] naming the destination.

use crate::error::Error;
use std::io::{self, BufWriter, Write};
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// An output destination as named on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    /// `-`.
    Stdout,
    /// Any other name.
    Path(PathBuf),
}

impl Destination {
    /// `-` is standard output, anything else a path.
    pub fn new(name: &Path) -> Destination {
        if name.as_os_str() == "-" {
            Destination::Stdout
        } else {
            Destination::Path(name.to_path_buf())
        }
    }

    /// The name used in messages.
    pub fn name(&self) -> String {
        match self {
            Destination::Stdout => "standard output".into(),
            Destination::Path(p) => p.display().to_string(),
        }
    }

    /// Whether the destination is a stream (standard output, a device, a FIFO, a socket), whose
    /// name says nothing about the format.
    pub fn is_stream(&self) -> bool {
        match self {
            Destination::Stdout => true,
            Destination::Path(p) => std::fs::metadata(p).is_ok_and(|m| is_special(&m.file_type())),
        }
    }
}

/// What an output file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// PNG image.
    Png,
    /// Comma-separated vertices.
    Csv,
    /// NumPy array of vertices.
    Npy,
    /// JSON scene.
    Json,
    /// Animated GIF.
    Gif,
    /// SVG drawing (`render`).
    Svg,
    /// PDF page (`render`).
    Pdf,
}

impl Format {
    /// Every format, with its name (which is also its file extension).
    pub const ALL: [(Format, &'static str); 7] = [
        (Format::Png, "png"),
        (Format::Csv, "csv"),
        (Format::Npy, "npy"),
        (Format::Json, "json"),
        (Format::Gif, "gif"),
        (Format::Svg, "svg"),
        (Format::Pdf, "pdf"),
    ];

    /// The format's name and extension.
    pub fn name(self) -> &'static str {
        Format::ALL
            .iter()
            .find(|(f, _)| *f == self)
            .map_or("", |(_, n)| n)
    }

    /// The format named `name` (case-insensitive).
    pub fn from_name(name: &str) -> Option<Format> {
        Format::ALL
            .iter()
            .find(|(_, n)| n.eq_ignore_ascii_case(name))
            .map(|(f, _)| *f)
    }

    /// The format a command writes to `dest`: `asked` (`--format`) when given, else the file's
    /// extension, else for a stream `allowed[0]`. Any format outside `allowed`, an unknown
    /// extension, or an extension that contradicts `asked` is bad input.
    pub fn choose(
        dest: &Destination,
        asked: Option<Format>,
        allowed: &[Format],
    ) -> Result<Format, Error> {
        if matches!(dest, Destination::Path(p) if p.is_dir()) {
            return Err(is_a_directory(dest));
        }
        let names = allowed.iter().map(|f| f.name()).collect::<Vec<_>>();
        let list = names.join(", ");
        let ext = match dest {
            Destination::Path(p) if !dest.is_stream() => p.extension(),
            _ => None,
        };
        let from_ext = match ext {
            Some(e) => match e.to_str().and_then(Format::from_name) {
                Some(f) if allowed.contains(&f) => Some(f),
                _ if asked.is_some() => None,
                _ => {
                    return Err(Error::Usage(format!(
                        "{}: unknown output extension `.{}` (this command writes {list})",
                        dest.name(),
                        e.to_string_lossy()
                    )))
                }
            },
            None => None,
        };
        let chosen = match (asked, from_ext) {
            (Some(a), Some(e)) if a != e => {
                return Err(Error::Usage(format!(
                    "--format {} contradicts the extension of {}",
                    a.name(),
                    dest.name()
                )))
            }
            (Some(a), _) => a,
            (None, Some(e)) => e,
            (None, None) if dest.is_stream() => allowed[0],
            (None, None) => {
                return Err(Error::Usage(format!(
                    "{}: no extension to tell the format by: name it .{} or pass --format",
                    dest.name(),
                    names.join(" or .")
                )))
            }
        };
        if !allowed.contains(&chosen) {
            return Err(Error::Usage(format!(
                "this command writes {list}, not {}",
                chosen.name()
            )));
        }
        Ok(chosen)
    }
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Format, String> {
        Format::from_name(s).ok_or_else(|| {
            let names = Format::ALL.map(|(_, n)| n);
            format!("unknown format `{s}` (known: {})", names.join(", "))
        })
    }
}

/// The writer handed to [`write()`]'s closure. It remembers the first I/O error of the destination,
/// so that error is what gets reported however the closure wrapped it.
pub struct Sink<'a> {
    inner: &'a mut dyn Write,
    error: Option<io::Error>,
}

impl Sink<'_> {
    fn record(&mut self, e: io::Error) -> io::Error {
        let stand_in = io::Error::new(e.kind(), e.to_string());
        self.error.get_or_insert(e);
        stand_in
    }
}

impl Write for Sink<'_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.inner.write(buf).map_err(|e| self.record(e))
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.inner.write_all(buf).map_err(|e| self.record(e))
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush().map_err(|e| self.record(e))
    }
}

/// Writes `text` to standard output and flushes it: a closed pipe or a full device is an error
/// (the CLI's exit 3 and one line), never a panic as `print!` would give.
pub fn print(text: &str) -> Result<(), Error> {
    let mut out = io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|source| Error::Write {
            path: "standard output".into(),
            source,
        })
}

/// Whether `a` and `b` name one existing file, by identity (device and inode), so that
/// symlinks, `./` and other spellings of the same file count: an output that is one of the
/// command's inputs would destroy it.
pub fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// An I/O error inside a [`write()`] closure (the destination's name is filled in by [`write()`]).
pub fn failed(source: io::Error) -> Error {
    Error::Write {
        path: String::new(),
        source,
    }
}

/// Temporary files being written, removed by the signal handler.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A hidden folder `.NAME.XXXXXX` in `parent` for files written before they are moved into
/// place (`animate --frames-dir`); until [`forget_temporary`], the signal handler removes it
/// with what it holds, and dropping it removes it too.
pub fn temporary_dir(parent: &Path, name: &str) -> io::Result<tempfile::TempDir> {
    let mut files = pending();
    let dir = tempfile::Builder::new()
        .prefix(&temporary_prefix(name))
        .tempdir_in(parent)
        .map_err(without_path)?;
    files.push(dir.path().to_path_buf());
    Ok(dir)
}

/// Takes a [`temporary_dir`] off the signal handler's list.
pub fn forget_temporary(path: &Path) {
    pending().retain(|p| p != path);
}

/// Removes a temporary file or folder.
fn remove_temporary(path: &Path) {
    if std::fs::remove_file(path).is_err() {
        let _ = std::fs::remove_dir_all(path);
    }
}

/// Removes the temporary files being written, now, without waiting for their writers (for a
/// process about to end: out of memory). Nothing is removed while another thread holds the list.
pub fn remove_temporaries_now() {
    if let Ok(files) = PENDING.try_lock() {
        files.iter().for_each(|f| remove_temporary(f));
    }
}

/// Removes the temporary files being written and then runs `end` (a signal handler ending the
/// process) with their list held: no writer renames a temporary file into place after this.
pub fn remove_temporaries_then(end: impl FnOnce()) {
    let files = pending();
    files.iter().for_each(|f| remove_temporary(f));
    end();
}

/// An output named by a directory: the user's naming, exit 2.
fn is_a_directory(dest: &Destination) -> Error {
    Error::Usage(format!(
        "{} is a directory: name a file (in it or elsewhere)",
        dest.name()
    ))
}

fn is_special(t: &std::fs::FileType) -> bool {
    t.is_char_device() || t.is_block_device() || t.is_fifo() || t.is_socket()
}

/// `path` with its chain of symbolic links followed (the last link's target need not exist).
fn resolve_links(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) => dir.join(target),
                    None => target,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// Writes what `produce` writes to `dest` (see the module's rules). `produce` gets a buffered
/// [`Sink`]; its error is returned, except that a failure of the destination itself is always
/// reported as an [`Error::Write`] naming `dest`.
pub fn write(
    dest: &Destination,
    produce: impl FnOnce(&mut Sink<'_>) -> Result<(), Error>,
) -> Result<(), Error> {
    let name = dest.name();
    let err = |source| Error::Write {
        path: name.clone(),
        source,
    };
    match dest {
        Destination::Stdout => {
            let mut out = BufWriter::with_capacity(1 << 16, io::stdout().lock());
            stream(&mut out, produce, &name)
        }
        Destination::Path(path) => {
            let real = resolve_links(path).map_err(err)?;
            match std::fs::metadata(&real) {
                Ok(m) if m.is_dir() => Err(is_a_directory(dest)),
                Ok(m) if m.file_type().is_socket() => {
                    let s = std::os::unix::net::UnixStream::connect(&real).map_err(err)?;
                    stream(&mut BufWriter::with_capacity(1 << 16, s), produce, &name)
                }
                Ok(m) if is_special(&m.file_type()) => {
                    let f = std::fs::OpenOptions::new()
                        .write(true)
                        .open(&real)
                        .map_err(err)?;
                    stream(&mut BufWriter::with_capacity(1 << 16, f), produce, &name)
                }
                Ok(m) => replace(&real, Some(&m), produce, &name),
                Err(e) if e.kind() == io::ErrorKind::NotFound => {
                    replace(&real, None, produce, &name)
                }
                Err(e) => Err(err(e)),
            }
        }
    }
}

/// Runs `produce` on `w` and flushes it, reporting destination failures as write errors.
fn stream<W: Write>(
    w: &mut W,
    produce: impl FnOnce(&mut Sink<'_>) -> Result<(), Error>,
    name: &str,
) -> Result<(), Error> {
    let mut sink = Sink {
        inner: w,
        error: None,
    };
    let result = produce(&mut sink).and_then(|()| sink.flush().map_err(failed));
    match (result, sink.error) {
        (Ok(()), _) => Ok(()),
        (Err(_), Some(source)) => Err(Error::Write {
            path: name.to_string(),
            source,
        }),
        (Err(Error::Write { path, source }), None) if path.is_empty() => Err(Error::Write {
            path: name.to_string(),
            source,
        }),
        (Err(e), None) => Err(e),
    }
}

/// Bytes of a file name: the temporary file's (`.NAME.XXXXXX.tmp`) must fit too.
const NAME_MAX: usize = 255;

/// `.NAME.`, NAME cut (at a character boundary) so that the temporary file's name, 12 bytes
/// longer, fits in [`NAME_MAX`]: any name the target may have, its temporary file may have.
fn temporary_prefix(name: &str) -> String {
    let mut end = name.len().min(NAME_MAX - 12);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    format!(".{}.", &name[..end])
}

/// tempfile's error names the temporary file (`… at path "/dir/.x.png.XXXXXX.tmp"`), which
/// means nothing to the user (the message names the output): the system's error alone.
fn without_path(e: io::Error) -> io::Error {
    let text = e.to_string();
    match text.split_once(" at path ") {
        Some((head, _)) => io::Error::new(e.kind(), head.to_string()),
        None => e,
    }
}

/// Gives the temporary file `file` the owner and group of the file `old` it replaces where the
/// process may (root may; an owner may keep a group of theirs), and returns the mode it may
/// keep: without set-user-ID if the owner was not kept, without set-group-ID if the group was
/// not, so a replaced file never carries them to a new owner.
fn keep_owner(file: &std::fs::File, old: &std::fs::Metadata) -> u32 {
    use std::os::unix::fs::{fchown, MetadataExt};
    let _ = fchown(file, Some(old.uid()), Some(old.gid()))
        .or_else(|_| fchown(file, None, Some(old.gid())));
    let (owner, group) = file.metadata().map_or((false, false), |m| {
        (m.uid() == old.uid(), m.gid() == old.gid())
    });
    let mut mode = old.permissions().mode() & 0o7777;
    if !owner {
        mode &= !0o4000;
    }
    if !group {
        mode &= !0o2000;
    }
    mode
}

/// The atomic replacement of the regular file (or new path) `real`.
fn replace(
    real: &Path,
    old: Option<&std::fs::Metadata>,
    produce: impl FnOnce(&mut Sink<'_>) -> Result<(), Error>,
    name: &str,
) -> Result<(), Error> {
    let err = |source| Error::Write {
        path: name.to_string(),
        source,
    };
    let dir = match real.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let file_name = real
        .file_name()
        .ok_or_else(|| err(io::Error::other("not a file name")))?;
    let prefix = temporary_prefix(&file_name.to_string_lossy());
    let tmp = {
        // Registered before the file exists, so a signal never leaves it behind.
        let mut files = pending();
        let tmp = tempfile::Builder::new()
            .prefix(&prefix)
            .suffix(".tmp")
            .permissions(std::fs::Permissions::from_mode(
                old.map_or(0o666, |m| m.permissions().mode() & 0o777),
            ))
            .tempfile_in(dir)
            .map_err(|e| err(without_path(e)))?;
        files.push(tmp.path().to_path_buf());
        tmp
    };
    let tmp_path = tmp.path().to_path_buf();
    let result = (|| {
        let mut w = BufWriter::with_capacity(1 << 16, tmp.as_file());
        stream(&mut w, produce, name)?;
        drop(w);
        if let Some(old) = old {
            // The umask narrowed the mode at creation; a replaced file keeps its own, and its
            // owner where it may.
            let mode = keep_owner(tmp.as_file(), old);
            tmp.as_file()
                .set_permissions(std::fs::Permissions::from_mode(mode))
                .map_err(err)?;
        }
        tmp.as_file().sync_all().map_err(err)?;
        let files = pending();
        let persisted = tmp.persist(real).map_err(|e| err(e.error));
        drop(files);
        persisted?;
        // The rename itself is durable once the directory is synced (not every filesystem can).
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    pending().retain(|p| *p != tmp_path);
    result
}
