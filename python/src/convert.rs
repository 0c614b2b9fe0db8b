//! Values between Rust and Python without text: a document (`serde_json::Value`, the CLI's JSON
//! before it is printed) as Python objects — regular nested lists of numbers as numpy arrays —
//! and a model dict's Python objects as TOML values.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

/// The shape of a regular nested list of numbers (`[]` for a number), `None` for anything
/// else (an empty list, a string, a ragged or mixed list, an object).
fn numeric_shape(value: &Value) -> Option<Vec<usize>> {
    match value {
        Value::Number(_) => Some(Vec::new()),
        Value::Array(items) if !items.is_empty() => {
            let first = numeric_shape(&items[0])?;
            for item in &items[1..] {
                if numeric_shape(item)? != first {
                    return None;
                }
            }
            let mut shape = vec![items.len()];
            shape.extend(first);
            Some(shape)
        }
        _ => None,
    }
}

fn flatten(value: &Value, out: &mut Vec<f64>) {
    match value {
        Value::Number(n) => out.push(n.as_f64().unwrap_or(f64::NAN)),
        Value::Array(items) => items.iter().for_each(|v| flatten(v, out)),
        _ => {}
    }
}

/// A document as Python objects: objects as dicts (in the document's order), a regular list
/// of numbers (of any depth) as a float64 numpy array, other lists as lists.
pub fn document<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => match numeric_shape(value).filter(|s| !s.is_empty()) {
            Some(shape) => {
                let mut flat = Vec::with_capacity(shape.iter().product());
                flatten(value, &mut flat);
                PyArray1::from_vec(py, flat).reshape(shape)?.into_any()
            }
            None => {
                let list = PyList::empty(py);
                for item in items {
                    list.append(document(py, item)?)?;
                }
                list.into_any()
            }
        },
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (key, item) in map {
                dict.set_item(key, document(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// A TOML value as Python objects (a model's tables as dicts, arrays as lists).
pub fn toml_to_py<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(toml_to_py(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (key, item) in table {
                dict.set_item(key, toml_to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// A dict of a file's tables (a model's, limits', free parameters') as TOML: dicts with string
/// keys, lists and tuples, bools, ints, floats (numpy scalars and arrays too, through `tolist`)
/// and strings. Errors are `RoverdynError`s naming the dict (`what`: "the limits dict") and the
/// key (`suspension[2].stiffness`).
pub fn dict_to_toml(tables: &Bound<'_, PyDict>, what: &str) -> PyResult<toml::Table> {
    match value_to_toml(tables.as_any(), "", what)? {
        toml::Value::Table(table) => Ok(table),
        _ => Err(crate::RoverdynError::new_err(format!(
            "{what}: expected a dict of tables"
        ))),
    }
}

/// One value of a dict named `what` in messages, at `key` (its path of keys and indices).
fn value_to_toml(value: &Bound<'_, PyAny>, key: &str, what: &str) -> PyResult<toml::Value> {
    let place = if key.is_empty() {
        what.to_string()
    } else {
        format!("{what}: {key}")
    };
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return value
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| {
                crate::RoverdynError::new_err(format!("{place}: the integer {value} is too large"))
            });
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict.iter() {
            let Ok(name) = k.extract::<String>() else {
                return Err(crate::RoverdynError::new_err(format!(
                    "{place}: a key must be a string, got {}",
                    k.repr()?
                )));
            };
            let inner = if key.is_empty() {
                name.clone()
            } else {
                format!("{key}.{name}")
            };
            table.insert(name, value_to_toml(&v, &inner, what)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in value.try_iter()?.enumerate() {
            items.push(value_to_toml(&item?, &format!("{key}[{i}]"), what)?);
        }
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars and arrays (and anything else with `tolist`) as their Python values.
    if value.hasattr("tolist")? {
        let plain = value.call_method0("tolist")?;
        if !plain.is(value) {
            return value_to_toml(&plain, key, what);
        }
    }
    Err(crate::RoverdynError::new_err(format!(
        "{place}: a {} is not a file's value (a number, string, bool, list or dict)",
        value.get_type().name()?
    )))
}
