//! `roverdyn.sweep`: the design space of a model computed by `roverdyn_scenario::sweep` (the
//! CLI's sweep, its fast routes and thread pool) with the rows kept as numbers and handed to
//! Python as numpy columns — no CSV between the two. The run goes on a thread of its own with
//! the GIL released while the calling thread watches for Ctrl-C (the interpreter's signal
//! handlers run only there) and stops the pool within a row per thread.

use std::sync::atomic::{AtomicBool, Ordering};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use roverdyn_scenario::sweep as typed;
use roverdyn_scenario::sweep::{DesignKind, Rows, Sweep, Vary, What};

use crate::RoverdynError;
use crate::model::{NativeModel, limits_of};

fn error(e: impl std::fmt::Display) -> PyErr {
    RoverdynError::new_err(e.to_string())
}

/// The columns as they arrive, block by block: the variant numbers, one column per key and
/// per result, and the invalid rows' (row, message).
struct Columns {
    variants: Vec<i64>,
    columns: Vec<Vec<f64>>,
    errors: Vec<(usize, String)>,
}

impl Columns {
    fn new(count: usize, rows: u64) -> PyResult<Self> {
        let too_many = || {
            error(format!(
                "sweep: {rows} rows of {count} columns do not fit in memory"
            ))
        };
        let rows = usize::try_from(rows).map_err(|_| too_many())?;
        let mut variants = Vec::new();
        variants.try_reserve_exact(rows).map_err(|_| too_many())?;
        let mut columns = Vec::with_capacity(count);
        for _ in 0..count {
            let mut column = Vec::new();
            column.try_reserve_exact(rows).map_err(|_| too_many())?;
            columns.push(column);
        }
        Ok(Self {
            variants,
            columns,
            errors: Vec::new(),
        })
    }

    fn extend(&mut self, rows: Rows) {
        let offset = self.variants.len();
        // A variant number is below MAX_VARIANTS, far inside i64.
        self.variants.extend(
            rows.variants
                .iter()
                .map(|&v| i64::try_from(v).unwrap_or(i64::MAX)),
        );
        let (keys, width) = (rows.keys, rows.width);
        for r in 0..rows.len() {
            let values = &rows.values[r * keys..(r + 1) * keys];
            let numbers = &rows.numbers[r * width..(r + 1) * width];
            for (column, value) in self.columns.iter_mut().zip(values.iter().chain(numbers)) {
                column.push(*value);
            }
        }
        self.errors.extend(
            rows.errors
                .into_iter()
                .map(|(at, message)| (offset + at, message)),
        );
    }
}

/// The sweep of `model` over `vary` (key, `FROM:TO:STEP` or `VALUE`, as the CLI's `--vary`
/// reads them) → a dict of numpy columns: `variant` (int64), one per key, the task's (`pass`
/// as bool), `error` (object: "" for a valid row, else the message the CSV's row holds).
#[pyfunction]
#[pyo3(signature = (model, vary, what="modal", shard=None, design="grid", samples=None, seed=None, jobs=None, road_class=None, speed=None, limits=None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    model: &NativeModel,
    vary: Vec<(String, String)>,
    what: &str,
    shard: Option<(u64, u64)>,
    design: &str,
    samples: Option<u64>,
    seed: Option<u64>,
    jobs: Option<usize>,
    road_class: Option<String>,
    speed: Option<f64>,
    limits: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let what = match what {
        "modal" => What::Modal,
        "comfort" => What::Comfort,
        "check" => What::Check,
        other => {
            return Err(error(format!(
                "what: expected \"modal\", \"comfort\" or \"check\", got {other:?}"
            )));
        }
    };
    let kind = match design {
        "grid" => DesignKind::Grid,
        "lhs" => DesignKind::Lhs,
        "sobol" => DesignKind::Sobol,
        other => {
            return Err(error(format!(
                "design: expected \"grid\", \"lhs\" or \"sobol\", got {other:?}"
            )));
        }
    };
    // The limits are read (and refused) in the CLI's order: after the task's own options.
    let limits = limits.map(|given| {
        limits_of(Some(given))
            .map(Option::unwrap_or_default)
            .map_err(|e| e.value(py).to_string())
    });
    let task = typed::task(what, road_class, speed, limits).map_err(error)?;
    let design = typed::design(kind, samples, seed).map_err(error)?;
    let shard = shard.unwrap_or((1, 1));
    let jobs = typed::jobs(jobs).map_err(error)?;
    if let Some((key, _)) = vary.iter().find(|(key, _)| key.contains('=')) {
        return Err(error(format!(
            "vary: a key is a key path without `=`, got `{key}` (the range is the value)"
        )));
    }
    let axes = vary
        .iter()
        .map(|(key, range)| Vary::parse(&format!("{key}={range}")))
        .collect::<Result<Vec<_>, _>>()
        .map_err(error)?;
    let named = model.named().display().to_string();
    let prepared = crate::guarded(py, || {
        Sweep::new(model.model.clone(), axes, design).and_then(|s| s.with_task(task))
    })?
    .map_err(|e| error(format!("{named}: {e}")))?;
    let rows = prepared.shard_rows(shard, 0);
    let keys: Vec<String> = prepared.keys().map(String::from).collect();
    let width = keys.len() + prepared.columns().len();
    let bytes = rows as f64 * (width + 1) as f64 * 8.0;
    let budget = roverdyn::response::MEMORY_BUDGET_BYTES;
    if bytes > budget {
        return Err(error(format!(
            "sweep: {rows} rows of {width} columns need {bytes:.3e} bytes, more than the memory budget of {budget:.3e} (compute it in shards, shard=(k, n))"
        )));
    }
    // A dict holds each name once: two columns of one name (two bands named alike) would lose
    // one silently.
    let names: Vec<&String> = keys.iter().chain(prepared.columns()).collect();
    if let Some((_, name)) = names
        .iter()
        .enumerate()
        .find(|(i, name)| names[..*i].contains(name))
    {
        return Err(error(format!(
            "sweep: two columns are named `{name}` (name the checks, bands or keys apart)"
        )));
    }
    let mut columns = Columns::new(width, rows)?;
    let stop = AtomicBool::new(false);
    let mut signal: Option<PyErr> = None;
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = std::sync::mpsc::channel::<()>();
            let (stop, columns, prepared) = (&stop, &mut columns, &prepared);
            let worker = scope.spawn(move || {
                let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    prepared.run_rows(shard, jobs, stop, &mut |rows| {
                        columns.extend(rows);
                        Ok(())
                    })
                }));
                let _ = done.send(());
                outcome
            });
            // Ctrl-C (or any signal handler's exception) stops the pool; the handlers run on
            // this, the interpreter's main, thread.
            while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) =
                finished.recv_timeout(std::time::Duration::from_millis(50))
            {
                if signal.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        signal = Some(e);
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            worker.join()
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    match outcome {
        Ok(Ok(result)) => {
            result.map_err(error)?;
        }
        _ => {
            return Err(error(
                "internal error: the computation panicked (please report it with its input)",
            ));
        }
    }
    let out = PyDict::new(py);
    let Columns {
        variants,
        columns,
        errors,
    } = columns;
    let count = variants.len();
    out.set_item("variant", PyArray1::from_vec(py, variants))?;
    let names = keys.iter().chain(prepared.columns());
    for (k, (name, column)) in names.zip(columns).enumerate() {
        if k == keys.len() && prepared.is_check() {
            // `pass`: 1 or 0 (as the CSV's row writer reads it), NaN (false) for an invalid row.
            let pass: Vec<bool> = column.iter().map(|v| *v > 0.5).collect();
            out.set_item(name, PyArray1::from_vec(py, pass))?;
        } else {
            out.set_item(name, PyArray1::from_vec(py, column))?;
        }
    }
    let empty = PyString::new(py, "").into_any().unbind();
    let mut messages: Vec<Py<PyAny>> = (0..count).map(|_| empty.clone_ref(py)).collect();
    for (at, message) in errors {
        messages[at] = PyString::new(py, &message).into_any().unbind();
    }
    out.set_item("error", PyArray1::from_vec(py, messages))?;
    Ok(out)
}
