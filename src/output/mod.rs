//! Every path quadviz writes: resolved and checked before anything runs, and written so that
//! nothing the user has is destroyed (a device, a FIFO, an input, another output, the previous
//! good result).
//!
//! - An absent or regular file is written to a temporary file in its own directory, then
//!   renamed over it once complete: a kill, a full disk or a failed run leaves the previous file
//!   whole. A symlink is followed, and its target replaced the same way.
//! - A character device or a FIFO (`/dev/null`, a named pipe), or anything reached through
//!   `/dev` or `/proc` (`/dev/stdout`), is written in place: it is never replaced.
//! - Anything else (a directory, a block device, a socket) is refused.
//!
//! A hard stop (a second signal) settles the outputs still being written first: [`settle`].

mod in_flight;
mod write_back;

use std::fmt;
use std::fs::{self, File, Permissions};
use std::io::{self, Write as _};
use std::os::fd::AsRawFd as _;
use std::os::unix::fs::{FileTypeExt as _, MetadataExt as _, OpenOptionsExt as _, PermissionsExt as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

pub use in_flight::{Registration, note_finished, settle};
use write_back::WriteBack;

/// An output path, resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Output {
    /// As the user gave it: what messages name.
    given: PathBuf,
    /// What is written: `given` with its symlinks followed.
    target: PathBuf,
    /// A device or a FIFO, written in place.
    in_place: bool,
    /// The mode a replacement gets: the replaced file's, or the usual 0666 less the umask.
    mode: u32,
    /// Where the file is for identity checks.
    identity: Identity,
}

/// What makes two paths the same file: the same inode, or (for a file not there yet) the same
/// canonical path.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Identity {
    Inode { device: u64, inode: u64 },
    Absent(PathBuf),
}

/// Why an output path cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("cannot write {what} to {path}: the directory {dir} does not exist")]
    NoDirectory { what: String, path: String, dir: String },
    #[error(
        "cannot write {what} to {path}: it is {kind}; give a file name (a regular file, a device such as /dev/null, or a FIFO)"
    )]
    NotAFile {
        what: String,
        path: String,
        kind: &'static str,
    },
    #[error("cannot write {what} to {path}: {reason}")]
    Unusable { what: String, path: String, reason: String },
    #[error(
        "{first_what} and {second_what} are the same file ({first} and {second}): writing one would destroy the other; give {second_what} another path"
    )]
    Same {
        first_what: String,
        first: String,
        second_what: String,
        second: String,
    },
}

impl Output {
    /// Resolve `path`, an output holding `what` (e.g. "the recording"), before anything runs.
    pub fn resolve(path: &Path, what: &str) -> Result<Output, OutputError> {
        let shown = || path.display().to_string();
        let unusable = |reason: String| OutputError::Unusable {
            what: what.to_owned(),
            path: shown(),
            reason,
        };
        match fs::metadata(path) {
            Ok(meta) => {
                let kind = meta.file_type();
                let identity = Identity::Inode {
                    device: meta.dev(),
                    inode: meta.ino(),
                };
                let refused = if kind.is_dir() {
                    Some("a directory")
                } else if kind.is_block_device() {
                    Some("a block device")
                } else if kind.is_socket() {
                    Some("a socket")
                } else {
                    None
                };
                if let Some(kind) = refused {
                    return Err(OutputError::NotAFile {
                        what: what.to_owned(),
                        path: shown(),
                        kind,
                    });
                }
                // A device, a FIFO, or a file reached through /dev or /proc (`--summary
                // /dev/stdout` redirected to a file must write into the shell's open file, not
                // replace it).
                let in_place = !kind.is_file() || path.starts_with("/dev") || path.starts_with("/proc");
                // /dev/stdout names a pipe that has no path: a device is written where it is.
                let target = if in_place {
                    path.to_owned()
                } else {
                    fs::canonicalize(path).map_err(|e| unusable(e.to_string()))?
                };
                Ok(Output {
                    given: path.to_owned(),
                    target,
                    in_place,
                    mode: meta.permissions().mode() & 0o7777,
                    identity,
                })
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                // Absent, or a symlink to an absent file: written through the link.
                let target = match fs::read_link(path) {
                    Ok(link) => path.parent().unwrap_or(Path::new("")).join(link),
                    Err(_) => path.to_owned(),
                };
                let name = target.file_name().ok_or_else(|| unusable("it names no file".into()))?;
                let dir = directory_of(&target);
                let no_directory = || OutputError::NoDirectory {
                    what: what.to_owned(),
                    path: shown(),
                    dir: dir.display().to_string(),
                };
                if !fs::metadata(dir).is_ok_and(|m| m.is_dir()) {
                    return Err(no_directory());
                }
                let target = fs::canonicalize(dir).map_err(|_| no_directory())?.join(name);
                Ok(Output {
                    given: path.to_owned(),
                    identity: Identity::Absent(target.clone()),
                    target,
                    in_place: false,
                    mode: 0o666,
                })
            }
            Err(e) => Err(unusable(e.to_string())),
        }
    }

    /// The path as given, for messages.
    pub fn path(&self) -> &Path {
        &self.given
    }

    /// Written in place (a device or a FIFO), so never replaced.
    pub fn in_place(&self) -> bool {
        self.in_place
    }

    /// Start writing. Until [`Pending::commit`], the bytes go to a temporary file that a drop,
    /// a failure or a hard stop removes, leaving what was at the path untouched. A FIFO is
    /// opened once it has a reader, or fails with [`NoReader`] once `stop` is set.
    pub fn begin(&self, stop: &AtomicBool) -> io::Result<Pending> {
        let mut pending = self.begin_unregistered(stop)?;
        if let Some(temp) = &pending.temp {
            pending.registration = Some(Registration::remove(temp.to_path_buf(), self.given.clone()));
        }
        Ok(pending)
    }

    /// [`Self::begin`] for a writer that registers its own way to settle a hard stop.
    pub(crate) fn begin_unregistered(&self, stop: &AtomicBool) -> io::Result<Pending> {
        if self.in_place {
            let file = open_in_place(&self.target, stop)?;
            return Ok(Pending {
                output: self.clone(),
                file,
                temp: None,
                registration: None,
                write_back: None,
            });
        }
        let dir = self.target.parent().unwrap_or(Path::new("."));
        let name = self.target.file_name().map(|n| n.to_string_lossy()).unwrap_or_default();
        let (file, temp) = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(".partial")
            .permissions(Permissions::from_mode(self.mode))
            .tempfile_in(dir)?
            .into_parts();
        Ok(Pending {
            output: self.clone(),
            file,
            temp: Some(temp),
            registration: None,
            write_back: None,
        })
    }

    /// Write `bytes` as the whole file (a FIFO once it has a reader, as [`Self::begin`] says).
    pub fn write(&self, bytes: &[u8], stop: &AtomicBool) -> io::Result<()> {
        let mut pending = self.begin(stop)?;
        pending.file().write_all(bytes)?;
        pending.commit()
    }

    /// Whether the two write the same file.
    pub fn same_file(&self, other: &Output) -> bool {
        self.identity == other.identity
    }

    /// Whether this output would write over `input` (an existing file read by the run).
    fn is(&self, input: &Path) -> bool {
        identity_of(input).is_some_and(|id| id == self.identity)
    }
}

/// A file being written.
pub struct Pending {
    output: Output,
    file: File,
    /// None when written in place.
    temp: Option<tempfile::TempPath>,
    registration: Option<Registration>,
    write_back: Option<WriteBack>,
}

impl fmt::Debug for Pending {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Pending")
            .field("output", &self.output.given)
            .finish_non_exhaustive()
    }
}

impl Pending {
    /// Where the bytes go now: the temporary file, or the device itself.
    pub fn path(&self) -> &Path {
        self.temp.as_deref().unwrap_or(&self.output.target)
    }

    pub fn file(&mut self) -> &mut File {
        &mut self.file
    }

    /// For a large file about to replace one: send its pages to the disk as they are written,
    /// so that [`Self::commit`]'s sync has little left to wait for.
    pub fn write_back_early(&mut self) -> io::Result<()> {
        if self.temp.is_some() && self.write_back.is_none() && replaces(&self.output.target) {
            self.write_back = Some(WriteBack::start(&self.file)?);
        }
        Ok(())
    }

    /// The file is complete: make it durable and give it its name.
    pub fn commit(self) -> io::Result<()> {
        let target = self.output.target.clone();
        self.commit_as(&target)
    }

    /// The file is complete: make it durable and give it the name `target`, a path in the same
    /// directory as the output's (one written in place stays where it is).
    pub fn commit_as(mut self, target: &Path) -> io::Result<()> {
        let Some(temp) = self.temp.take() else {
            return self.file.flush();
        };
        drop(self.write_back.take());
        // A file about to be replaced is first made durable, so that a crash of the system just
        // after the rename cannot leave a torn file where the user's was. A new path holds
        // nothing to lose: it is not synced (for a recording, the sync takes longer than the
        // run). The bytes may have been written through another handle (Rerun opens the path).
        if replaces(target) {
            File::open(&temp)?.sync_all()?;
        }
        // Unregistered under the same lock as the rename, so that a hard stop sees either the
        // temporary file or the finished one.
        let mut held = in_flight::hold();
        if let Some(registration) = self.registration.take() {
            registration.leave(&mut held);
        }
        temp.persist(target).map_err(|e| e.error)
    }

    /// Where the output's file will be, once committed: its own path, or the device.
    pub fn target(&self) -> &Path {
        &self.output.target
    }
}

/// How often a FIFO with no reader is tried again.
const READER_POLL: Duration = Duration::from_millis(20);

/// A FIFO had no reader when the run was stopped.
#[derive(Debug, thiserror::Error)]
#[error("stopped while waiting for a reader of the FIFO {0}: nothing was written")]
pub struct NoReader(PathBuf);

/// A device or a FIFO, opened to be written in place. A FIFO with no reader is waited for
/// without blocking, so that a stop still ends the wait: a blocking open(2) would hold the
/// process past every signal but SIGKILL.
fn open_in_place(path: &Path, stop: &AtomicBool) -> io::Result<File> {
    loop {
        let opened = fs::OpenOptions::new()
            .write(true)
            .truncate(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(path);
        match opened {
            Ok(file) => {
                // Written like any file from here on: blocking while the reader catches up.
                let fd = file.as_raw_fd();
                // SAFETY: fcntl(2) on a descriptor this function owns, with F_GETFL / F_SETFL.
                let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
                if flags < 0 || unsafe { libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK) } < 0 {
                    return Err(io::Error::last_os_error());
                }
                return Ok(file);
            }
            Err(e) if e.raw_os_error() == Some(libc::ENXIO) => {
                if stop.load(Ordering::SeqCst) {
                    return Err(io::Error::other(NoReader(path.to_owned())));
                }
                std::thread::sleep(READER_POLL);
            }
            Err(e) => return Err(e),
        }
    }
}

/// Whether writing `target` would replace a file there.
fn replaces(target: &Path) -> bool {
    fs::symlink_metadata(target).is_ok()
}

/// The directory `path` is in: its parent, or `.` for a bare file name.
pub fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// The identity of an existing file; none if it cannot be read (its reader will say why).
fn identity_of(path: &Path) -> Option<Identity> {
    fs::metadata(path).ok().map(|meta| Identity::Inode {
        device: meta.dev(),
        inode: meta.ino(),
    })
}

/// Refuse outputs that are the same file as an input, or as each other. `inputs` and `outputs`
/// name what each holds, e.g. ("the scenario", path).
pub fn check_distinct(inputs: &[(&str, &Path)], outputs: &[(&str, &Output)]) -> Result<(), OutputError> {
    let same = |first_what: &str, first: &Path, second_what: &str, second: &Path| OutputError::Same {
        first_what: first_what.to_owned(),
        first: first.display().to_string(),
        second_what: second_what.to_owned(),
        second: second.display().to_string(),
    };
    for (k, (what, output)) in outputs.iter().enumerate() {
        if let Some((input_what, input)) = inputs.iter().find(|(_, input)| output.is(input)) {
            return Err(same(input_what, input, what, output.path()));
        }
        if let Some((other_what, other)) = outputs[..k].iter().find(|(_, other)| other.same_file(output)) {
            return Err(same(other_what, other.path(), what, output.path()));
        }
    }
    Ok(())
}

/// Standard output as an output, for identity checks (`--stdout` beside `--summary
/// /dev/stdout`); none if it cannot be examined.
pub fn stdout() -> Option<Output> {
    Output::resolve(Path::new("/dev/stdout"), "the recording (standard output)").ok()
}

#[cfg(test)]
mod tests;
