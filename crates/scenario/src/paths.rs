//! Paths a run reads and writes: an output that is one of its inputs is refused before
//! anything is written (the CLI's commands and the Python package share this).

use std::path::Path;

/// Whether `a` and `b` are one existing file (the same path after links, or on Unix the same
/// device and inode: a hard link too).
pub fn same_existing_file(a: &Path, b: &Path) -> bool {
    let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if x.dev() == y.dev() && x.ino() == y.ino() {
            return true;
        }
    }
    let _ = (x, y);
    std::fs::canonicalize(a)
        .ok()
        .zip(std::fs::canonicalize(b).ok())
        .is_some_and(|(p, q)| p == q)
}

/// Refuses an output `path` (given by `flag`) that is one of the run's `inputs` (path, what it
/// is): writing it would destroy what the run reads.
pub fn refuse_inputs(path: &Path, flag: &str, inputs: &[(&Path, &str)]) -> Result<(), String> {
    match inputs
        .iter()
        .find(|(input, _)| same_existing_file(path, input))
    {
        Some((_, what)) => Err(format!(
            "{flag} {}: is the {what} this run reads (writing it would destroy it)",
            path.display()
        )),
        None => Ok(()),
    }
}
