//! Output files written all or nothing: every regular file of a run goes to a temporary sibling
//! first and is renamed into place only when all of them are written, so a failed run leaves no
//! partial CSV or figure behind.
//!
//! A target that already exists and is not a regular file — `/dev/null`, `/dev/stdout`, a named
//! pipe — is written in place: renaming a temporary over it would replace the device by a file
//! (as root, `--output /dev/null` once turned the machine's `/dev/null` into a regular file). A
//! symbolic link is followed, so the file it points to is replaced and the link stays.
//!
//! Every temporary is registered while it exists, so that the binary's handler of SIGINT,
//! SIGTERM and SIGHUP removes them ([`remove_temporaries`]) before the process ends: a killed
//! run leaves no `.NAME.roverdyn-PID.tmp` behind. An output that is one of the run's inputs
//! (`sweep … --output MODEL.toml`) is refused before anything is written ([`refuse_inputs`]).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// The temporaries that exist now (written, not yet renamed or removed).
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn temporaries() -> MutexGuard<'static, Vec<PathBuf>> {
    TEMPORARIES.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Removes every temporary output file of the runs in progress and keeps the list locked, so
/// that no run renames or creates one until the process ends: for a signal handler that then
/// ends the process. Returns how many it removed.
pub fn remove_temporaries() -> usize {
    let mut live = temporaries();
    let count = live.len();
    for path in live.drain(..) {
        let _ = std::fs::remove_file(path);
    }
    // Held until the process exits: a run that finishes its file now must not put it in place.
    std::mem::forget(live);
    count
}

/// Registers `temporary` before it is created, so that a signal at any moment after finds it.
fn register(temporary: &Path) {
    temporaries().push(temporary.to_path_buf());
}

/// Runs `f` (which renames or removes `temporary`) with the list locked, then forgets
/// `temporary`: a signal cannot come between the two.
fn settle<T>(temporary: &Path, f: impl FnOnce() -> std::io::Result<T>) -> std::io::Result<T> {
    let mut live = temporaries();
    let out = f();
    live.retain(|p| p != temporary);
    out
}

/// Whether `path` is (or will be created as) a regular file: not a device, pipe or socket.
pub fn is_regular(path: &Path) -> bool {
    matches!(Target::of(path), Target::Replace { .. })
}

pub use roverdyn_scenario::paths::{refuse_inputs, same_existing_file};

/// Where the bytes for one output path go.
enum Target {
    /// A regular (or not yet existing) file: write `temporary`, then rename it to `file`.
    Replace { file: PathBuf, temporary: PathBuf },
    /// A device, pipe or socket: open and write it directly.
    InPlace,
}

impl Target {
    fn of(path: &Path) -> Self {
        // A dangling link or a missing file has no metadata: it is created as a regular file.
        let file = match std::fs::metadata(path) {
            Ok(meta) if !meta.is_file() && !meta.is_dir() => return Self::InPlace,
            Ok(_) => std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
            Err(_) => path.to_path_buf(),
        };
        let temporary = temporary_for(&file);
        Self::Replace { file, temporary }
    }
}

/// Whether two output paths name one file (`--output a.svg --plot a.svg`): the same path, the
/// same absolute path, or one existing file ([`same_existing_file`]: links too).
pub fn same_output(a: &Path, b: &Path) -> bool {
    a == b
        || std::path::absolute(a)
            .ok()
            .zip(std::path::absolute(b).ok())
            .is_some_and(|(x, y)| x == y)
        || same_existing_file(a, b)
}

/// The message for two outputs, the `first` and the `second`, to one file `path`.
pub fn one_file(path: &Path, first: &str, second: &str) -> String {
    format!(
        "{}: the {first} and the {second} cannot both be written to one file",
        path.display()
    )
}

/// The files a run will write.
#[derive(Default)]
pub struct Outputs {
    files: Vec<(PathBuf, Vec<u8>, &'static str)>,
    /// A file written already (a streamed CSV), renamed into place with the others.
    streamed: Option<Stream>,
}

impl Outputs {
    /// Adds `bytes` for `path`; `what` names it in an error ("CSV", "plot").
    pub fn add(&mut self, path: &Path, bytes: Vec<u8>, what: &'static str) {
        self.files.push((path.to_path_buf(), bytes, what));
    }

    /// Adds a streamed file, written in full: [`Outputs::commit`] renames it into place with
    /// the others, or removes it with them.
    pub fn add_stream(&mut self, stream: Stream) {
        self.streamed = Some(stream);
    }

    /// Writes every file, or none of the regular ones: on an error the temporaries are removed
    /// and the message names the file. Devices and pipes are written last, in place.
    pub fn commit(mut self) -> Result<(), String> {
        // Two outputs to one file (`--output a.svg --plot a.svg`): refuse before writing.
        for (k, (path, _, what)) in self.files.iter().enumerate() {
            if let Some((_, _, other)) = self.files[..k]
                .iter()
                .find(|(p, _, _)| same_output(p, path))
            {
                return Err(one_file(path, other, what));
            }
        }
        if let Some(stream) = &self.streamed {
            if let Some((path, _, what)) = self
                .files
                .iter()
                .find(|(p, _, _)| same_output(p, &stream.path))
            {
                return Err(one_file(path, "CSV", what));
            }
        }
        // The streamed file's temporary is complete before any other file is written.
        let streamed = match self.streamed.take() {
            Some(stream) => Some(stream.finish()?),
            None => None,
        };
        let mut renames: Vec<(PathBuf, PathBuf, &Path)> = Vec::new();
        let remove_all = |renames: &[(PathBuf, PathBuf, &Path)]| {
            for (temporary, _, _) in renames {
                remove_temporary(temporary);
            }
        };
        let mut in_place = Vec::new();
        for (path, bytes, what) in &self.files {
            match Target::of(path) {
                Target::InPlace => in_place.push((path, bytes, what)),
                Target::Replace { file, temporary } => {
                    register(&temporary);
                    if let Err(e) = std::fs::write(&temporary, bytes) {
                        remove_temporary(&temporary);
                        remove_all(&renames);
                        return Err(format!("{}: cannot write the {what}: {e}", path.display()));
                    }
                    renames.push((temporary, file, path));
                }
            }
        }
        for (path, bytes, what) in in_place {
            if let Err(e) = std::fs::write(path, bytes) {
                remove_all(&renames);
                return Err(format!("{}: cannot write the {what}: {e}", path.display()));
            }
        }
        // The streamed file last: it is the largest, and its temporary goes with it on an error.
        let streamed_rename = streamed.as_ref().and_then(Finished::rename);
        if let Some(rename) = streamed_rename {
            renames.push(rename);
        }
        for (index, (temporary, file, path)) in renames.iter().enumerate() {
            if let Err(e) = settle(temporary, || std::fs::rename(temporary, file)) {
                remove_all(&renames[index..]);
                return Err(format!("{}: cannot write the file: {e}", path.display()));
            }
        }
        drop(streamed);
        Ok(())
    }
}

/// A streamed file written in full and flushed, not yet in place (see [`Stream::finish`]).
pub struct Finished {
    stream: Stream,
}

impl Finished {
    /// The (temporary, file, path) rename that puts it in place; `None` for a device or pipe,
    /// written in place already.
    fn rename(&self) -> Option<(PathBuf, PathBuf, &Path)> {
        match &self.stream.target {
            Target::InPlace => None,
            Target::Replace { file, temporary } => {
                Some((temporary.clone(), file.clone(), self.stream.path.as_path()))
            }
        }
    }
}

/// Removes `temporary` and forgets it.
fn remove_temporary(temporary: &Path) {
    let _ = settle(temporary, || std::fs::remove_file(temporary));
}

/// `dir/.name.roverdyn-<pid>.tmp` beside `path`.
fn temporary_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.roverdyn-{}.tmp", std::process::id()))
}

/// A file written progressively (a streamed CSV): a regular file goes to a temporary sibling
/// renamed into place by [`Stream::commit`] (dropped uncommitted, the temporary is removed); a
/// device or pipe is written in place.
pub struct Stream {
    path: PathBuf,
    target: Target,
    writer: Option<std::io::BufWriter<std::fs::File>>,
}

impl Stream {
    /// Opens the temporary for `path`, or `path` itself when it is a device or pipe.
    pub fn create(path: &Path) -> Result<Self, String> {
        let target = Target::of(path);
        let open = match &target {
            Target::InPlace => path,
            Target::Replace { temporary, .. } => temporary,
        };
        if let Target::Replace { temporary, .. } = &target {
            register(temporary);
        }
        let file = std::fs::File::create(open).map_err(|e| {
            if let Target::Replace { temporary, .. } = &target {
                remove_temporary(temporary);
            }
            format!("{}: cannot write the CSV: {e}", path.display())
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            target,
            writer: Some(std::io::BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// Appends `text`.
    pub fn write(&mut self, text: &str) -> Result<(), String> {
        use std::io::Write;
        let path = &self.path;
        self.writer
            .as_mut()
            .map_or(Ok(()), |w| w.write_all(text.as_bytes()))
            .map_err(|e| format!("{}: cannot write the CSV: {e}", path.display()))
    }

    /// Flushes the file, leaving its temporary to be renamed into place with the run's other
    /// files ([`Outputs::add_stream`]); dropped unrenamed, the temporary is removed.
    pub fn finish(mut self) -> Result<Finished, String> {
        let path = self.path.clone();
        let flushed = self.writer.take().map_or(Ok(()), |w| {
            w.into_inner().map(drop).map_err(|e| e.into_error())
        });
        flushed.map_err(|e| format!("{}: cannot write the CSV: {e}", path.display()))?;
        Ok(Finished { stream: self })
    }

    /// Flushes and renames the file into place.
    pub fn commit(mut self) -> Result<(), String> {
        let writer = self.writer.take();
        let finished = writer.map_or(Ok(()), |w| {
            w.into_inner().map(drop).map_err(|e| e.into_error())
        });
        finished
            .and_then(|()| match &self.target {
                Target::InPlace => Ok(()),
                Target::Replace { file, temporary } => {
                    settle(temporary, || std::fs::rename(temporary, file))
                }
            })
            .map_err(|e| format!("{}: cannot write the CSV: {e}", self.path.display()))
    }
}

impl Drop for Stream {
    fn drop(&mut self) {
        // Committed: the temporary was renamed and this fails harmlessly.
        self.writer.take();
        if let Target::Replace { temporary, .. } = &self.target {
            remove_temporary(temporary);
        }
    }
}
