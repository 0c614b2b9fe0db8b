//! Output files written all or nothing: every regular file of a run goes to a temporary sibling
//! first and is renamed into place only when all of them are written, so a failed run leaves no
//! partial CSV or figure behind.
//!
//! A target that already exists and is not a regular file — `/dev/null`, `/dev/stdout`, a named
//! pipe — is written in place: renaming a temporary over it would replace the device by a file
//! (as root, `--output /dev/null` once turned the machine's `/dev/null` into a regular file). A
//! symbolic link is followed, so the file it points to is replaced and the link stays.

use std::path::{Path, PathBuf};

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

/// The files a run will write.
#[derive(Default)]
pub struct Outputs {
    files: Vec<(PathBuf, Vec<u8>, &'static str)>,
}

impl Outputs {
    /// Adds `bytes` for `path`; `what` names it in an error ("CSV", "plot").
    pub fn add(&mut self, path: &Path, bytes: Vec<u8>, what: &'static str) {
        self.files.push((path.to_path_buf(), bytes, what));
    }

    /// Writes every file, or none of the regular ones: on an error the temporaries are removed
    /// and the message names the file. Devices and pipes are written last, in place.
    pub fn commit(self) -> Result<(), String> {
        // Two outputs to one file (`--output a.svg --plot a.svg`): refuse before writing.
        let same = |a: &Path, b: &Path| {
            a == b
                || std::path::absolute(a)
                    .ok()
                    .zip(std::path::absolute(b).ok())
                    .is_some_and(|(x, y)| x == y)
        };
        for (k, (path, _, what)) in self.files.iter().enumerate() {
            if let Some((_, _, other)) = self.files[..k].iter().find(|(p, _, _)| same(p, path)) {
                return Err(format!(
                    "{}: the {other} and the {what} cannot both be written to one file",
                    path.display()
                ));
            }
        }
        let mut renames: Vec<(PathBuf, PathBuf, &Path)> = Vec::new();
        let remove_all = |renames: &[(PathBuf, PathBuf, &Path)]| {
            for (temporary, _, _) in renames {
                let _ = std::fs::remove_file(temporary);
            }
        };
        let mut in_place = Vec::new();
        for (path, bytes, what) in &self.files {
            match Target::of(path) {
                Target::InPlace => in_place.push((path, bytes, what)),
                Target::Replace { file, temporary } => {
                    if let Err(e) = std::fs::write(&temporary, bytes) {
                        let _ = std::fs::remove_file(&temporary);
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
        for (index, (temporary, file, path)) in renames.iter().enumerate() {
            if let Err(e) = std::fs::rename(temporary, file) {
                remove_all(&renames[index..]);
                return Err(format!("{}: cannot write the file: {e}", path.display()));
            }
        }
        Ok(())
    }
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
        let file = std::fs::File::create(open)
            .map_err(|e| format!("{}: cannot write the CSV: {e}", path.display()))?;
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

    /// Flushes and renames the file into place.
    pub fn commit(mut self) -> Result<(), String> {
        let writer = self.writer.take();
        let finished = writer.map_or(Ok(()), |w| {
            w.into_inner().map(drop).map_err(|e| e.into_error())
        });
        finished
            .and_then(|()| match &self.target {
                Target::InPlace => Ok(()),
                Target::Replace { file, temporary } => std::fs::rename(temporary, file),
            })
            .map_err(|e| format!("{}: cannot write the CSV: {e}", self.path.display()))
    }
}

impl Drop for Stream {
    fn drop(&mut self) {
        // Committed: the temporary was renamed and this fails harmlessly.
        self.writer.take();
        if let Target::Replace { temporary, .. } = &self.target {
            let _ = std::fs::remove_file(temporary);
        }
    }
}
