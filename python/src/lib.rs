//! `roverdyn._roverdyn`: the native half of the Python package. Models are values in memory
//! ([`model::NativeModel`]: the typed `roverdyn_model::Platform`, validated when made, its
//! parameters by key path, with the CLI's messages); their matrices, modal analysis, time
//! responses, FRFs, comfort and state space are computed here and cross as Python objects and
//! numpy arrays, not text ([`convert`]); sweeps keep their rows as numbers ([`sweep`]). Every
//! computation runs with the GIL released ([`guarded`]); `simulate`, `sweep` and `map` stop at
//! Ctrl-C. An error raises `RoverdynError` (a `ValueError`) with the CLI's one-line message; a
//! panic, which no input should reach, is caught and raised the same way rather than crossing
//! into the interpreter.

mod convert;
mod model;
mod simulate;
mod sweep;

use pyo3::create_exception;
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;

create_exception!(
    _roverdyn,
    RoverdynError,
    PyValueError,
    "A roverdyn input or computation error; the message is the CLI's."
);

create_exception!(
    _roverdyn,
    RoverdynWarning,
    PyUserWarning,
    "A roverdyn warning (the CLI's warning line): the call went on."
);

/// An output file written all or nothing: a temporary sibling, renamed into place by
/// [`Temporary::commit`], removed when dropped uncommitted (a failed or interrupted run).
pub(crate) struct Temporary {
    path: std::path::PathBuf,
    temporary: std::path::PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
    what: &'static str,
}

impl Temporary {
    pub(crate) fn create(path: &std::path::Path, what: &'static str) -> PyResult<Self> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        // Unique per call, not only per process: two threads writing the same output must not
        // share (and remove) one temporary.
        static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let temporary = path.with_file_name(format!(
            ".{name}.roverdyn-{}-{call}.tmp",
            std::process::id()
        ));
        let file = std::fs::File::create(&temporary)
            .map_err(|e| RoverdynError::new_err(format!("{what} {}: {e}", path.display())))?;
        Ok(Self {
            path: path.to_path_buf(),
            temporary,
            file: Some(std::io::BufWriter::new(file)),
            what,
        })
    }

    fn failed(&self, e: &std::io::Error) -> PyErr {
        RoverdynError::new_err(format!("{} {}: {e}", self.what, self.path.display()))
    }

    pub(crate) fn write(&mut self, bytes: &[u8]) -> PyResult<()> {
        use std::io::Write as _;
        match self.file.as_mut() {
            Some(f) => f.write_all(bytes).map_err(|e| self.failed(&e)),
            None => Ok(()),
        }
    }

    pub(crate) fn commit(mut self) -> PyResult<()> {
        use std::io::Write as _;
        if let Some(mut f) = self.file.take() {
            f.flush().map_err(|e| self.failed(&e))?;
        }
        std::fs::rename(&self.temporary, &self.path).map_err(|e| self.failed(&e))
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        // After a commit the temporary is gone; otherwise it must not stay behind.
        self.file.take();
        let _ = std::fs::remove_file(&self.temporary);
    }
}

/// `f` run with the GIL released; a panic in it (which no input should reach) is caught and
/// raised as `RoverdynError` rather than crossing into the interpreter.
pub(crate) fn guarded<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)))
        .map_err(|_| internal())
}

/// The error of a caught panic.
/// Each of the CLI's warning lines as a [`RoverdynWarning`] (the call goes on).
pub(crate) fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    for warning in warnings {
        PyErr::warn(
            py,
            &py.get_type::<RoverdynWarning>(),
            &std::ffi::CString::new(warning.as_str()).unwrap_or_default(),
            1,
        )?;
    }
    Ok(())
}

pub(crate) fn internal() -> PyErr {
    RoverdynError::new_err(
        "internal error: the computation panicked (please report it with its input)",
    )
}

/// The native module.
#[pymodule]
fn _roverdyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // numpy's API is loaded on the first array a process makes; loading it runs Python code,
    // where a pending Ctrl-C would make the numpy crate panic. Load it now, at import.
    let _ = numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add("RoverdynError", m.py().get_type::<RoverdynError>())?;
    m.add("RoverdynWarning", m.py().get_type::<RoverdynWarning>())?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_class::<model::NativeModel>()?;
    Ok(())
}
