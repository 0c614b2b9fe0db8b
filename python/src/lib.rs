//! `roverdyn._roverdyn`: the native half of the Python package. Every computation is the
//! `roverdyn` command itself, run in-process (`roverdyn_cli::invoke`) with the GIL released,
//! so a Python result is the CLI's JSON or CSV by construction; the Python half
//! (`roverdyn/__init__.py`) builds the arguments and turns the documents into dicts of numpy
//! arrays. A command's error (exit code 2) raises `RoverdynError` (a `ValueError`) with the
//! CLI's one-line message; a panic, which no input should reach, is caught here and raised the
//! same way rather than crossing into the interpreter.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    _roverdyn,
    RoverdynError,
    PyValueError,
    "A roverdyn input or computation error; the message is the CLI's."
);

/// Runs `roverdyn ARGS…`; returns (exit code, stdout). Exit code 2 raises `RoverdynError`
/// with the message (without the CLI's `error: ` prefix).
#[pyfunction]
fn run(py: Python<'_>, args: Vec<String>) -> PyResult<(u8, String)> {
    let outcome = py.detach(move || {
        std::panic::catch_unwind(move || {
            roverdyn_cli::invoke(std::iter::once("roverdyn".to_string()).chain(args))
        })
    });
    match outcome {
        Ok(o) if o.code == 2 => {
            let message = o.stderr.trim_end();
            let message = message.strip_prefix("error: ").unwrap_or(message);
            Err(RoverdynError::new_err(message.to_string()))
        }
        Ok(o) => Ok((o.code, o.stdout)),
        Err(_) => Err(RoverdynError::new_err(
            "internal error: the computation panicked (please report it with its input)",
        )),
    }
}

/// A model given as JSON (the model file's tables and keys) written as the TOML text of a
/// model file.
#[pyfunction]
fn json_to_toml(json: &str) -> PyResult<String> {
    let value: serde_json::Value = serde_json::from_str(json)
        .map_err(|e| RoverdynError::new_err(format!("the model dict: {e}")))?;
    let table: toml::Table = serde_json::from_value(value).map_err(|e| {
        RoverdynError::new_err(format!("the model dict is not a model file's tables: {e}"))
    })?;
    Ok(table.to_string())
}

/// A CSV of numbers (a `simulate` or `frf` output): (column names, values by rows, rows).
/// A field that is not a number raises `RoverdynError` naming its line and column.
#[pyfunction]
fn parse_numeric_csv(text: &str) -> PyResult<(Vec<String>, Vec<f64>, usize)> {
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut values = Vec::with_capacity(text.len() / 12);
    let mut rows = 0;
    for (index, line) in lines.enumerate() {
        for (column, field) in line.split(',').enumerate() {
            let v = field.parse::<f64>().map_err(|_| {
                RoverdynError::new_err(format!(
                    "CSV line {}, column {}: `{field}` is not a number",
                    index + 2,
                    column + 1
                ))
            })?;
            values.push(v);
        }
        rows += 1;
    }
    if values.len() != rows * names.len() {
        return Err(RoverdynError::new_err(
            "the CSV rows do not all have the header's columns",
        ));
    }
    Ok((names, values, rows))
}

/// The native module.
#[pymodule]
fn _roverdyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RoverdynError", m.py().get_type::<RoverdynError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(json_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(parse_numeric_csv, m)?)?;
    Ok(())
}
