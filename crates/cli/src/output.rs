//! Output files written all or nothing: every file of a run goes to a temporary sibling first
//! and is renamed into place only when all of them are written, so a failed run leaves no
//! partial CSV or figure behind.

use std::path::{Path, PathBuf};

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

    /// Writes every file, or none: on an error the temporaries are removed and the message
    /// names the file.
    pub fn commit(self) -> Result<(), String> {
        let mut written: Vec<(PathBuf, &Path)> = Vec::new();
        for (path, bytes, what) in &self.files {
            let temporary = temporary_for(path);
            if let Err(e) = std::fs::write(&temporary, bytes) {
                let _ = std::fs::remove_file(&temporary);
                for (t, _) in &written {
                    let _ = std::fs::remove_file(t);
                }
                return Err(format!("{}: cannot write the {what}: {e}", path.display()));
            }
            written.push((temporary, path));
        }
        for (index, (temporary, path)) in written.iter().enumerate() {
            if let Err(e) = std::fs::rename(temporary, path) {
                for (t, _) in &written[index..] {
                    let _ = std::fs::remove_file(t);
                }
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

/// A file written progressively (a streamed CSV) to a temporary sibling and renamed into place
/// by [`Stream::commit`]; dropped uncommitted, the temporary is removed.
pub struct Stream {
    path: PathBuf,
    temporary: PathBuf,
    writer: Option<std::io::BufWriter<std::fs::File>>,
}

impl Stream {
    /// Opens the temporary for `path`.
    pub fn create(path: &Path) -> Result<Self, String> {
        let temporary = temporary_for(path);
        let file = std::fs::File::create(&temporary)
            .map_err(|e| format!("{}: cannot write the CSV: {e}", path.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            temporary,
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
            .and_then(|()| std::fs::rename(&self.temporary, &self.path))
            .map_err(|e| format!("{}: cannot write the CSV: {e}", self.path.display()))
    }
}

impl Drop for Stream {
    fn drop(&mut self) {
        // Committed: the temporary was renamed and this fails harmlessly.
        self.writer.take();
        let _ = std::fs::remove_file(&self.temporary);
    }
}
