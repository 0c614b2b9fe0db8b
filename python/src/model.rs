//! `roverdyn._roverdyn.NativeModel`: a validated model in memory (the typed
//! `roverdyn_model::Platform` and how messages name it), its parameters by key path, its
//! matrices and its modal analysis — the library's values, with the CLI's messages.

use std::path::{Path, PathBuf};

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use roverdyn_scenario::{LoadedModel, ModalReport, ScenarioError};

use crate::RoverdynError;
use crate::convert::{dict_to_toml, document, toml_to_py};

/// How a model given as a dict is named in messages.
pub const DICT: &str = "the model dict";

fn error(e: impl std::fmt::Display) -> PyErr {
    RoverdynError::new_err(e.to_string())
}

/// A validated model (immutable): the platform, the file it was read from while unchanged, and
/// how messages name it (the file's path, or "the model dict").
#[pyclass(frozen, module = "roverdyn._roverdyn")]
#[derive(Debug, Clone)]
pub struct NativeModel {
    pub(crate) model: LoadedModel,
    /// The file holding exactly this model, if any (read by the CLI-backed calls).
    pub(crate) file: Option<PathBuf>,
}

impl NativeModel {
    pub(crate) fn platform(&self) -> &Platform {
        self.model.as_platform()
    }

    pub(crate) fn named(&self) -> &Path {
        self.model.path()
    }

    /// The platform with the tower at the given angles \[deg\] (`None`: the model's).
    fn at_angles(&self, azimuth: Option<f64>, elevation: Option<f64>) -> PyResult<Platform> {
        roverdyn_scenario::at_angles(self.platform().clone(), self.named(), azimuth, elevation)
            .map_err(error)
    }
}

/// A file's value given as its path or a dict of its tables (named `dict` in messages):
/// `from_str` reads the dict's TOML text, `from_file` the path; `expected` is the message for
/// anything else.
fn file_or_dict<T>(
    given: &Bound<'_, PyAny>,
    dict: &str,
    expected: &str,
    from_str: impl FnOnce(&str, &Path) -> Result<T, ScenarioError>,
    from_file: impl FnOnce(&Path) -> Result<T, ScenarioError>,
) -> PyResult<T> {
    match given.cast::<PyDict>() {
        Ok(tables) => {
            let table = dict_to_toml(tables, dict)?;
            from_str(&table.to_string(), Path::new(dict)).map_err(error)
        }
        Err(_) => {
            let path: PathBuf = given.extract().map_err(|_| error(expected))?;
            from_file(&path).map_err(error)
        }
    }
}

/// Limits given as a limits file's path or a dict of its tables (named "the limits dict" in
/// messages); `None` when not given.
pub(crate) fn limits_of(
    given: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<roverdyn::design::Limits>> {
    given
        .map(|given| {
            file_or_dict(
                given,
                "the limits dict",
                "limits: expected a limits file's path or a dict of its tables",
                roverdyn_scenario::LimitsFile::from_toml_str,
                roverdyn_scenario::LimitsFile::from_toml_file,
            )
        })
        .transpose()
}

/// An n × m matrix (column-major in nalgebra) as a C-ordered float64 array.
fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect();
    if m.nrows() == 0 {
        return Ok(PyArray2::zeros(py, [0, m.ncols()], false));
    }
    PyArray2::from_vec2(py, &rows).map_err(error)
}

#[pymethods]
impl NativeModel {
    /// The model file at `path`, validated now.
    #[staticmethod]
    fn from_toml(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let model = crate::guarded(py, || LoadedModel::read(&path))?.map_err(error)?;
        Ok(Self {
            model,
            file: Some(path),
        })
    }

    /// A model from a dict of the model file's tables, validated now; messages name it
    /// "the model dict".
    #[staticmethod]
    fn from_dict(tables: &Bound<'_, PyDict>) -> PyResult<Self> {
        let table = dict_to_toml(tables, DICT)?;
        let model =
            LoadedModel::from_toml_str(&table.to_string(), Path::new(DICT)).map_err(error)?;
        Ok(Self { model, file: None })
    }

    /// The model's tables as a dict (every key written out, as `to_toml` writes them).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self.platform().to_toml_string();
        let table: toml::Table = text.parse().map_err(error)?;
        toml_to_py(py, &toml::Value::Table(table))
    }

    /// The model file's text (every key written out; comments are not kept).
    fn to_toml_string(&self) -> String {
        self.platform().to_toml_string()
    }

    /// The file the model was read from while it is unchanged, else `None`.
    #[getter]
    fn file(&self) -> Option<PathBuf> {
        self.file.clone()
    }

    /// How messages name the model: the file's path or "the model dict".
    #[getter]
    fn label(&self) -> String {
        self.named().display().to_string()
    }

    /// The coordinates' names, in the order of every vector and matrix (`y`, `theta`, `phi`,
    /// then the tower's, wheels' and payloads').
    #[getter]
    fn dof(&self) -> Vec<String> {
        Layout::of(self.platform())
            .names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// The value of one parameter by its key path, in the unit of the key (degrees for
    /// `*_deg`).
    fn get(&self, key: &str) -> PyResult<f64> {
        let matches = self.model.matching(key).map_err(error)?;
        match matches.as_slice() {
            [one] if !key.contains('*') => Ok(one.value),
            _ => Err(error(format!(
                "{key}: names {} parameters; get takes one key path (params lists a pattern's)",
                matches.len()
            ))),
        }
    }

    /// The key paths a pattern names (`*` for any one segment), in the model's order.
    fn params(&self, pattern: &str) -> PyResult<Vec<String>> {
        Ok(self
            .model
            .matching(pattern)
            .map_err(error)?
            .into_iter()
            .map(|p| p.key)
            .collect())
    }

    /// Every parameter as a dict of key path → value, in the model's order.
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for p in self.model.parameters() {
            dict.set_item(p.key, p.value)?;
        }
        Ok(dict)
    }

    /// A new model with every key (or pattern) of `values` set, validated as loading the
    /// edited file would be; this one is unchanged. A parameter named by two keys is refused.
    fn with_values(&self, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut settings = Vec::new();
        let mut named: Vec<(String, String)> = Vec::new();
        for (key, value) in values.iter() {
            let key: String = key
                .extract()
                .map_err(|_| error(format!("with_values: a key must be a string, got {key}")))?;
            let value: f64 = value.extract().map_err(|_| {
                error(format!(
                    "with_values: {key}: expected a number, got {value}"
                ))
            })?;
            for p in self.model.matching(&key).map_err(error)? {
                if let Some((_, first)) = named.iter().find(|(k, _)| *k == p.key) {
                    return Err(error(format!(
                        "with_values: {} is named by two keys (`{first}` and `{key}`)",
                        p.key
                    )));
                }
                named.push((p.key.clone(), key.clone()));
                settings.push((p, value));
            }
        }
        let model = self
            .model
            .with_values(settings.iter().map(|(p, v)| (p, *v)))
            .map_err(error)?;
        Ok(Self { model, file: None })
    }

    /// M, C, K (n × n), the road inputs B_u, B_v (n × inputs: M q'' + C q' + K q = B_u u +
    /// B_v u' + f_g) and the gravity load f_g (n), at the tower's angles \[deg\] when given.
    #[pyo3(signature = (azimuth_deg=None, elevation_deg=None))]
    fn matrices<'py>(
        &self,
        py: Python<'py>,
        azimuth_deg: Option<f64>,
        elevation_deg: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let platform = self.at_angles(azimuth_deg, elevation_deg)?;
        let system = LinearSystem::from_platform(&platform).map_err(|e| {
            error(ScenarioError::System {
                path: self.named().to_path_buf(),
                source: Box::new(e.into()),
            })
        })?;
        let dict = PyDict::new(py);
        dict.set_item("M", matrix(py, system.mass())?)?;
        dict.set_item("C", matrix(py, system.damping())?)?;
        dict.set_item("K", matrix(py, system.stiffness())?)?;
        dict.set_item("B_u", matrix(py, system.road_displacement_input())?)?;
        dict.set_item("B_v", matrix(py, system.road_velocity_input())?)?;
        let load: Vec<f64> = system.gravity_load().iter().copied().collect();
        dict.set_item("f_g", PyArray1::from_vec(py, load))?;
        Ok(dict)
    }

    /// `roverdyn modal --format json`'s document as Python objects.
    #[pyo3(signature = (azimuth_deg=None, elevation_deg=None, azimuth_rate=None))]
    fn modal<'py>(
        &self,
        py: Python<'py>,
        azimuth_deg: Option<f64>,
        elevation_deg: Option<f64>,
        azimuth_rate: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let platform = self.at_angles(azimuth_deg, elevation_deg)?;
        let analysis = crate::guarded(py, || {
            roverdyn_scenario::modal_analysis(&platform, self.named(), azimuth_rate)
        })?
        .map_err(error)?;
        let layout = Layout::of(&platform);
        let report = ModalReport::new(&platform, &layout, &analysis, azimuth_rate.unwrap_or(0.0));
        let value = serde_json::to_value(&report).map_err(error)?;
        document(py, &value)
    }

    /// `roverdyn simulate`'s run: (the CSV's column names, a samples × columns float64
    /// array), the options as `simulate`'s keywords; the CSV written to `output` too.
    #[pyo3(signature = (duration, dt, output=None, **options))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        duration: f64,
        dt: f64,
        output: Option<PathBuf>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        // `flights=True` is the package's own option: the log of what the contacts did.
        let mut flights = false;
        let options = match options {
            Some(o) if o.contains("flights")? => {
                let copy = o.copy()?;
                let value = copy.get_item("flights")?;
                flights = value.map_or(Ok(false), |v| {
                    v.extract::<bool>().map_err(|_| {
                        crate::simulate::error(format!(
                            "simulate: flights: expected True or False, got {v}"
                        ))
                    })
                })?;
                copy.del_item("flights")?;
                Some(copy)
            }
            other => other.cloned(),
        };
        let flags = crate::simulate::overrides(duration, dt, options.as_ref())?;
        let (names, data, log) = crate::simulate::run(py, self, &flags, output, flights)?;
        if !flights {
            return Ok((names, data).into_pyobject(py)?.into_any());
        }
        let log = match log {
            Some(log) => crate::convert::document(py, &crate::simulate::flights_document(&log))?,
            None => py.None().into_bound(py),
        };
        Ok((names, data, log).into_pyobject(py)?.into_any())
    }

    /// `roverdyn comfort --format json`'s document: the ride on an ISO 8608 road at a speed.
    #[pyo3(signature = (road_class, speed, correlation=0.0, point=None, body=None, frequencies=roverdyn::comfort::DEFAULT_FREQUENCIES, azimuth=None, elevation=None))]
    #[allow(clippy::too_many_arguments)]
    fn comfort<'py>(
        &self,
        py: Python<'py>,
        road_class: String,
        speed: f64,
        correlation: f64,
        point: Option<(f64, f64, f64)>,
        body: Option<String>,
        frequencies: usize,
        azimuth: Option<f64>,
        elevation: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let platform = self.at_angles(azimuth, elevation)?;
        let request = roverdyn_scenario::ComfortRequest {
            class: road_class,
            speed,
            correlation,
            point: point.map(|(x, y, z)| [x, y, z]),
            body,
            frequencies,
        };
        let named = self.named().display().to_string();
        let report = crate::guarded(py, || {
            roverdyn_scenario::ComfortReport::compute(&platform, &request)
        })?
        .map_err(|e| error(format!("{named}: {e}")))?;
        crate::warn_all(py, &report.linear_warning().into_iter().collect::<Vec<_>>())?;
        document(py, &report.document())
    }

    /// `roverdyn export`'s state space: `A, B, C, D` (numpy) and `states, inputs, outputs`
    /// (names), `point` (the comfort point's body and position).
    #[pyo3(signature = (azimuth_deg=None, elevation_deg=None, point=None, body=None))]
    fn state_space<'py>(
        &self,
        py: Python<'py>,
        azimuth_deg: Option<f64>,
        elevation_deg: Option<f64>,
        point: Option<(f64, f64, f64)>,
        body: Option<String>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let platform = self.at_angles(azimuth_deg, elevation_deg)?;
        let body = body
            .map(|b| b.parse::<roverdyn_scenario::BodyName>())
            .transpose()
            .map_err(|e| error(format!("body: {e}")))?;
        let export = roverdyn_scenario::StateSpaceExport::of(
            &platform,
            point.map(|(x, y, z)| [x, y, z]),
            body,
        )
        .map_err(|e| error(format!("{}: {e}", self.named().display())))?;
        let value = serde_json::to_value(&export).map_err(error)?;
        document(py, &value)
    }

    /// `roverdyn frf`'s table: (column names, frequencies × columns float64 array).
    #[pyo3(signature = (from_=0.1, to=100.0, points=2000, suspension=1, azimuth=None, elevation=None))]
    #[allow(clippy::too_many_arguments)]
    fn frf<'py>(
        &self,
        py: Python<'py>,
        from_: f64,
        to: f64,
        points: usize,
        suspension: usize,
        azimuth: Option<f64>,
        elevation: Option<f64>,
    ) -> PyResult<(Vec<String>, Bound<'py, PyAny>)> {
        let platform = self.at_angles(azimuth, elevation)?;
        let request = roverdyn_scenario::FrfRequest {
            from: from_,
            to,
            points,
            suspension,
        };
        let named = self.named().to_path_buf();
        let (columns, values) = crate::guarded(py, || {
            let run = roverdyn_scenario::FrfRun::compute(platform, &named, &request)?;
            roverdyn_scenario::frf_table(&named, &run.layout, &run.patterns, &run.omegas, &run.h)
        })?
        .map_err(error)?;
        let rows = values.len() / columns.len().max(1);
        let array = PyArray1::from_vec(py, values).reshape([rows, columns.len()])?;
        Ok((columns, array.into_any()))
    }

    /// `roverdyn check --format json`'s document (`pass`, `checks`) against `limits`: a limits
    /// file's path, a dict of its tables (named "the limits dict" in messages) or `None` (the
    /// documented defaults).
    #[pyo3(signature = (limits=None))]
    fn check<'py>(
        &self,
        py: Python<'py>,
        limits: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let limits = limits_of(limits)?.unwrap_or_default();
        let platform = self.platform().clone();
        let report = crate::guarded(py, || roverdyn_scenario::check(&platform, &limits))?
            .map_err(|e| error(format!("{}: {e}", self.named().display())))?;
        let warnings: Vec<String> = roverdyn_scenario::check_warning(&report)
            .into_iter()
            .collect();
        crate::warn_all(py, &warnings)?;
        document(py, &roverdyn_scenario::check_document(&report))
    }

    /// `roverdyn map`'s table over the grids `azimuth` and `elevation` (`FROM:TO:STEP` or one
    /// value \[deg\], as the flags; `None`: the model's angle) as numpy columns:
    /// `azimuth_deg`, `elevation_deg`, `omega_1…` \[rad/s\], `zeta_1…`, one row per point,
    /// elevation outermost. On every core with the GIL released; Ctrl-C ends it between
    /// blocks of points.
    #[pyo3(signature = (azimuth=None, elevation=None))]
    fn map<'py>(
        &self,
        py: Python<'py>,
        azimuth: Option<String>,
        elevation: Option<String>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut signal: Option<PyErr> = None;
        let run = crate::guarded(py, || {
            roverdyn_scenario::map::MapRun::compute_until(
                self.named(),
                self.platform(),
                azimuth.as_deref(),
                elevation.as_deref(),
                &mut || match Python::attach(|py| py.check_signals()) {
                    Ok(()) => Ok(()),
                    Err(e) => {
                        signal = Some(e);
                        Err(ScenarioError::Range {
                            place: "map".into(),
                            message: "interrupted".into(),
                        })
                    }
                },
            )
        });
        if let Some(e) = signal {
            return Err(e);
        }
        let run = run?.map_err(error)?;
        let out = PyDict::new(py);
        let column = |f: &dyn Fn(&roverdyn_scenario::map::Point) -> f64| -> Vec<f64> {
            run.points.iter().map(f).collect()
        };
        out.set_item(
            "azimuth_deg",
            PyArray1::from_vec(py, column(&|p| p.azimuth)),
        )?;
        out.set_item(
            "elevation_deg",
            PyArray1::from_vec(py, column(&|p| p.elevation)),
        )?;
        for j in 0..run.dof {
            let omega = column(&|p| p.omega[j]);
            out.set_item(format!("omega_{}", j + 1), PyArray1::from_vec(py, omega))?;
        }
        for j in 0..run.dof {
            let zeta = column(&|p| p.zeta[j]);
            out.set_item(format!("zeta_{}", j + 1), PyArray1::from_vec(py, zeta))?;
        }
        Ok(out)
    }

    /// `roverdyn limits --format json`'s document (`loads`, `braking`, `accelerating`,
    /// `turning_right`, `turning_left`, `turns`, `ride_speed_limit`) against `limits` (as for
    /// `check`; the ride speed limit only when they have a `[ride]` table).
    #[pyo3(signature = (limits=None))]
    fn limits<'py>(
        &self,
        py: Python<'py>,
        limits: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let ride = match limits {
            None => false,
            Some(given) => match given.cast::<PyDict>() {
                Ok(tables) => tables.contains("ride")?,
                Err(_) => given
                    .extract::<PathBuf>()
                    .is_ok_and(|p| roverdyn_scenario::LimitsFile::has_table(&p, "ride")),
            },
        };
        let limits = limits_of(limits)?.unwrap_or_default();
        let platform = self.platform().clone();
        let report = crate::guarded(py, || {
            roverdyn_scenario::LimitsReport::compute(&platform, &limits, ride)
        })?
        .map_err(|e| error(format!("{}: {e}", self.named().display())))?;
        document(py, &report.document())
    }

    /// `roverdyn tune --format json`'s document (`pass`, `evaluations`, `parameters`,
    /// `before`, `after`; `output` None) and the tuned model (the best design the search
    /// found, whether or not it passes), against `limits` (as for `check`) with the free
    /// parameters `free`: a free-parameter file's path or a dict of its tables.
    #[pyo3(signature = (limits, free))]
    fn tune<'py>(
        &self,
        py: Python<'py>,
        limits: Option<&Bound<'py, PyAny>>,
        free: &Bound<'py, PyAny>,
    ) -> PyResult<(Self, Bound<'py, PyAny>)> {
        let limits = limits_of(limits)?.unwrap_or_default();
        let free = file_or_dict(
            free,
            "the free dict",
            "free: expected a free-parameter file's path or a dict of its tables",
            roverdyn_scenario::FreeFile::from_toml_str,
            roverdyn_scenario::FreeFile::from_toml_file,
        )?;
        let tuned = crate::guarded(py, || roverdyn_scenario::tune(&self.model, &limits, &free))?
            .map_err(error)?;
        let document = document(py, &roverdyn_scenario::tune_document(&tuned, None))?;
        let model = Self {
            model: self.model.with_platform(tuned.platform),
            file: None,
        };
        Ok((model, document))
    }

    /// `roverdyn sensitivity --format json`'s document: `parameters` (key paths) and the
    /// derivatives `d_omega`, `d_zeta`, `d_re`, `d_im` (modes × parameters arrays).
    fn sensitivity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s =
            crate::guarded(py, || roverdyn_scenario::sensitivity(&self.model))?.map_err(error)?;
        document(py, &roverdyn_scenario::sensitivity_document(&s))
    }

    /// Two models are equal when their values are (not how they are named).
    fn __eq__(&self, other: &Self) -> bool {
        self.platform() == other.platform()
    }

    fn __repr__(&self) -> String {
        format!(
            "<roverdyn.Model {} ({} DOF)>",
            self.named().display(),
            Layout::of(self.platform()).dof()
        )
    }
}
