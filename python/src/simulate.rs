//! `Model.simulate`: the keywords as `roverdyn_scenario::Overrides` (the CLI's `simulate`
//! flags, typed), the run streamed block by block straight into one float64 array (no text),
//! the CLI's warnings as `RoverdynWarning`s, Ctrl-C checked at every block.

use std::path::PathBuf;

use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use roverdyn_scenario::{ContactLog, Overrides, Scenario, ScenarioFile};

use crate::RoverdynError;
use crate::model::NativeModel;

pub(crate) fn error(e: impl std::fmt::Display) -> PyErr {
    RoverdynError::new_err(e.to_string())
}

/// The keywords `simulate` takes besides duration and dt (their CLI flags with `_` for `-`;
/// `road_class` is `--class`).
pub const OPTIONS: [&str; 30] = [
    "method",
    "contact",
    "rtol",
    "atol",
    "initial",
    "initial_velocity",
    "road",
    "amplitude",
    "omega",
    "phase",
    "height",
    "length",
    "speed",
    "start",
    "track",
    "road_class",
    "seed",
    "profile",
    "energy",
    "absolute",
    "point",
    "body",
    "weighted",
    "slew",
    "slew_duration",
    "slew_start",
    "speed_profile",
    "curvature",
    "azimuth",
    "elevation",
];

/// One of the CLI's named values (`method`, `road`, `track`) from its name.
fn named<T: serde::de::DeserializeOwned>(key: &str, value: &Bound<'_, PyAny>) -> PyResult<T> {
    let text: String = value
        .extract()
        .map_err(|_| error(format!("simulate: {key}: expected a string, got {value}")))?;
    serde_json::from_value(serde_json::Value::String(text))
        .map_err(|e| error(format!("simulate: {key}: {e}")))
}

fn number(key: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(error(format!(
            "simulate: {key}: expected a number, got {value}"
        )));
    }
    value
        .extract()
        .map_err(|_| error(format!("simulate: {key}: expected a number, got {value}")))
}

/// Shortest round-trip text of a number, as the CLI reads it back.
fn text(v: f64) -> String {
    format!("{v:?}")
}

/// A dict key that becomes part of a flag's `NAME=VALUE,…` text: a name without `=`, `,` or
/// `:`, which would splice other assignments into it.
fn plain_name(key: &str, name: String) -> PyResult<String> {
    if name.contains(['=', ',', ':']) {
        return Err(error(format!(
            "simulate: {key}: `{name}` is not a name (it holds `=`, `,` or `:`)"
        )));
    }
    Ok(name)
}

/// `{"y": 0.02, "phi": 0.1}` as the flag's `y=0.02,phi=0.1`.
fn assignments(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    let dict = value.cast::<PyDict>().map_err(|_| {
        error(format!(
            "simulate: {key}: expected a dict such as {{\"y\": 0.02}}"
        ))
    })?;
    let mut parts = Vec::new();
    for (name, v) in dict.iter() {
        let name: String = name
            .extract()
            .map_err(|_| error(format!("simulate: {key}: a coordinate must be a string")))?;
        let name = plain_name(key, name)?;
        parts.push(format!(
            "{name}={}",
            text(number(&format!("{key}.{name}"), &v)?)
        ));
    }
    Ok(parts.join(","))
}

/// A slew as the flag's `azimuth_deg=0:90[,elevation_deg=0:30]`: that text, or a dict of
/// angle → (from, to).
fn slew(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(s.to_string());
    }
    let dict = value.cast::<PyDict>().map_err(|_| {
        error("simulate: slew: expected {\"azimuth_deg\": (from, to)} or \"azimuth_deg=0:90\"")
    })?;
    let mut parts = Vec::new();
    for (name, ends) in dict.iter() {
        let name: String = name
            .extract()
            .map_err(|_| error("simulate: slew: an angle's name must be a string"))?;
        let name = plain_name("slew", name)?;
        let (from, to): (f64, f64) = ends.extract().map_err(|_| {
            error(format!(
                "simulate: slew: {name}: expected (from, to) in degrees"
            ))
        })?;
        parts.push(format!("{name}={}:{}", text(from), text(to)));
    }
    Ok(parts.join(","))
}

/// A manoeuvre's points as the flag's `A:B,A:B,...`: that text, or a sequence of (a, b) pairs
/// (`[(0, 2), (1, 0)]`, numpy's n × 2 array too).
fn pairs(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(s.to_string());
    }
    // A numpy array as its nested list; each point a 2-sequence (a tuple or a list).
    let listed = match value.hasattr("tolist") {
        Ok(true) => value.call_method0("tolist")?,
        _ => value.clone(),
    };
    let expected = || {
        error(format!(
            "simulate: {key}: expected [(a, b), ...] pairs of numbers or \"a:b,a:b\", got {value}"
        ))
    };
    let rows: Vec<Vec<f64>> = listed.extract().map_err(|_| expected())?;
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| match r.as_slice() {
            [a, b] => Ok((*a, *b)),
            _ => Err(expected()),
        })
        .collect::<PyResult<_>>()?;
    if points.is_empty() {
        return Err(error(format!(
            "simulate: {key}: expected at least one (a, b) point"
        )));
    }
    let parts: Vec<String> = points
        .iter()
        .map(|(a, b)| format!("{}:{}", text(*a), text(*b)))
        .collect();
    Ok(parts.join(","))
}

fn switch(key: &str, value: &Bound<'_, PyAny>) -> PyResult<bool> {
    if !value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(error(format!(
            "simulate: {key}: expected True or False, got {value}"
        )));
    }
    value.extract()
}

/// The keywords as the `simulate` command's flags.
pub fn overrides(
    duration: f64,
    dt: f64,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Overrides> {
    let mut flags = Overrides {
        duration: Some(duration),
        dt: Some(dt),
        ..Overrides::default()
    };
    let Some(options) = options else {
        return Ok(flags);
    };
    for (key, value) in options.iter() {
        let key: String = key.extract()?;
        if value.is_none() {
            continue;
        }
        let k = key.as_str();
        match k {
            "method" => flags.method = Some(named(k, &value)?),
            "contact" => flags.contact = Some(named(k, &value)?),
            "rtol" => flags.rtol = Some(number(k, &value)?),
            "atol" => flags.atol = Some(number(k, &value)?),
            "initial" => flags.initial = Some(assignments(k, &value)?),
            "initial_velocity" => flags.initial_velocity = Some(assignments(k, &value)?),
            "road" => flags.road = Some(named(k, &value)?),
            "amplitude" => flags.amplitude = Some(number(k, &value)?),
            "omega" => flags.omega = Some(number(k, &value)?),
            "phase" => flags.phase = Some(number(k, &value)?),
            "height" => flags.height = Some(number(k, &value)?),
            "length" => flags.length = Some(number(k, &value)?),
            "speed" => flags.speed = Some(number(k, &value)?),
            "start" => flags.start = Some(number(k, &value)?),
            "track" => flags.track = Some(named(k, &value)?),
            "road_class" | "class_" => {
                flags.class = Some(value.extract().map_err(|_| {
                    error(format!(
                        "simulate: {k}: expected an ISO 8608 class letter, got {value}"
                    ))
                })?);
            }
            "seed" => {
                flags.seed = Some(value.extract().map_err(|_| {
                    error(format!(
                        "simulate: seed: expected a whole number >= 0, got {value}"
                    ))
                })?);
            }
            "profile" => {
                let path: PathBuf = value.extract().map_err(|_| {
                    error(format!("simulate: profile: expected a path, got {value}"))
                })?;
                flags.profile = Some(path);
            }
            "energy" => flags.energy = switch(k, &value)?,
            "absolute" => flags.absolute = switch(k, &value)?,
            "weighted" => flags.weighted = switch(k, &value)?,
            "point" => {
                let point: (f64, f64, f64) = value.extract().map_err(|_| {
                    error(format!(
                        "simulate: point: expected (x, y, z) in metres, got {value}"
                    ))
                })?;
                flags.point = Some([point.0, point.1, point.2]);
            }
            "body" => {
                let name: String = value
                    .extract()
                    .map_err(|_| error(format!("simulate: body: expected a name, got {value}")))?;
                flags.body = Some(
                    name.parse()
                        .map_err(|e: String| error(format!("simulate: body: {e}")))?,
                );
            }
            "slew" => flags.slew = Some(slew(&value)?),
            "slew_duration" => flags.slew_duration = Some(number(k, &value)?),
            "slew_start" => flags.slew_start = Some(number(k, &value)?),
            "speed_profile" => flags.speed_profile = Some(pairs(k, &value)?),
            "curvature" => flags.curvature = Some(pairs(k, &value)?),
            "azimuth" | "azimuth_deg" => flags.azimuth = Some(number(k, &value)?),
            "elevation" | "elevation_deg" => flags.elevation = Some(number(k, &value)?),
            _ => {
                return Err(error(format!(
                    "simulate: unknown option `{key}` (the options: duration, dt, output, {})",
                    OPTIONS.join(", ")
                )));
            }
        }
    }
    Ok(flags)
}

/// Runs `model` with `flags`: (the CSV's column names, a samples × columns array); the CSV
/// written to `output` too when given (the text `roverdyn simulate --output` writes).
pub fn run<'py>(
    py: Python<'py>,
    model: &NativeModel,
    flags: &Overrides,
    output: Option<PathBuf>,
    flights: bool,
) -> PyResult<(Vec<String>, Bound<'py, PyAny>, Option<ContactLog>)> {
    let mut warnings = Vec::new();
    let scenario = Scenario::resolve_with(
        &ScenarioFile::default(),
        None,
        flags,
        Some((model.named(), model.platform())),
        &mut warnings,
    )
    .map_err(error)?;
    warnings.extend(scenario.warnings());
    crate::warn_all(py, &warnings)?;
    let csv = scenario.csv();
    let columns = csv.columns();
    let width = columns.len();
    // The run's own checks first, so that a bad step gets the CLI's message, not the memory
    // budget's.
    roverdyn::response::check_run(&scenario.system, scenario.road.as_ref(), &scenario.options)
        .map_err(error)?;
    let samples = scenario.options.samples().max(1.0);
    let bytes = samples * width as f64 * 8.0;
    let budget = roverdyn::response::MEMORY_BUDGET_BYTES;
    if bytes > budget {
        return Err(error(roverdyn::response::ResponseError::TooManySamples {
            samples,
            bytes,
            budget,
        }));
    }
    let slewing = scenario.slewing();
    // The CSV file, if asked for: refused up front when it is one of the run's inputs, then
    // written block by block to a temporary sibling and renamed at the end (all or nothing).
    let mut file = match &output {
        Some(path) => {
            let mut inputs = Vec::new();
            if let Some(model) = &model.file {
                inputs.push((model.as_path(), "model file"));
            }
            if let roverdyn_scenario::RoadSpec::Profile { path: profile, .. } = &scenario.road_spec
            {
                inputs.push((profile.as_path(), "road profile"));
            }
            roverdyn_scenario::paths::refuse_inputs(path, "output", &inputs).map_err(error)?;
            Some(crate::Temporary::create(path, "output")?)
        }
        None => None,
    };
    if let Some(f) = file.as_mut() {
        f.write(csv.header().as_bytes())?;
    }
    // The array is numpy's own (numpy.empty: its allocator asks for huge pages, so that
    // first touching 10⁶ rows costs tens of page faults, not tens of thousands; a failed
    // allocation is its MemoryError), filled in place block by block with the GIL released.
    let rows = samples as usize;
    let array = py
        .import("numpy")?
        .getattr("empty")?
        .call1(((rows, width),))?
        .cast_into::<PyArray2<f64>>()
        .map_err(PyErr::from)?;
    if !array.is_c_contiguous() {
        return Err(error(
            "internal error: numpy.empty gave an array that is not C-ordered",
        ));
    }
    // What the contacts and stops did, when asked for (a run without any: nothing).
    let mut log = scenario
        .options
        .contacts
        .as_ref()
        .filter(|_| flights)
        .map(ContactLog::new);
    let mut filled = 0usize;
    let mut signal: Option<PyErr> = None;
    let mut written: Option<PyErr> = None;
    {
        // numpy's borrow check: the array was just made here, so nothing else holds it.
        let mut access = array.try_readwrite().map_err(PyErr::from)?;
        let values = access.as_slice_mut().map_err(PyErr::from)?;
        let result = crate::guarded(py, || {
            let mut sink = |block: &[f64]| -> Result<(), String> {
                let end = filled + block.len();
                let Some(place) = values.get_mut(filled..end) else {
                    return Err(format!(
                        "internal error: the run gave more than its {rows} samples"
                    ));
                };
                place.copy_from_slice(block);
                filled = end;
                if let Some(f) = file.as_mut() {
                    if let Err(e) = f.write(csv.rows_text(block).as_bytes()) {
                        written = Some(e);
                        return Err("the output file".into());
                    }
                }
                // Ctrl-C (or any signal handler's exception): the interpreter's handlers run
                // at each block, and their exception ends the run.
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    signal = Some(e);
                    return Err("interrupted".into());
                }
                Ok(())
            };
            csv.stream_values(
                scenario.road.as_ref(),
                &scenario.options,
                slewing.as_ref(),
                &mut sink,
                &mut |block, from| {
                    if let Some(log) = log.as_mut() {
                        log.add(block, from);
                    }
                },
            )
        });
        if let Some(e) = signal.or(written) {
            return Err(e);
        }
        result?.map_err(error)?;
    }
    if filled != rows * width {
        return Err(error(format!(
            "internal error: the run gave {} of its {rows} samples",
            filled / width.max(1)
        )));
    }
    if let Some(f) = file {
        f.commit()?;
    }
    Ok((columns, array.into_any(), log.map(ContactLog::finished)))
}

/// A run's [`ContactLog`] as a document: `summary` (the CLI's line), `elements` (per unilateral
/// road element `label`, `lost`, `airborne` and `longest` \[s\]) and `stops` (per element with
/// travel limits `label`, `depth` \[m\], `side` or None, `t` \[s\]).
pub fn flights_document(log: &ContactLog) -> serde_json::Value {
    serde_json::json!({
        "summary": log.summary(),
        "elements": log.flights.iter().map(|f| serde_json::json!({
            "label": f.label,
            "lost": f.lost,
            "airborne": f.airborne,
            "longest": f.longest,
        })).collect::<Vec<_>>(),
        "stops": log.stops.iter().map(|s| serde_json::json!({
            "label": s.label,
            "depth": s.depth,
            "side": s.side,
            "t": s.t,
        })).collect::<Vec<_>>(),
    })
}
