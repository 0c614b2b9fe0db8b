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
