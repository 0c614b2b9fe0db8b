//! `roverdyn sweep`: the modal analysis (or the ride, or the design checks: [`Task`]) of every
//! variant of a design space — parameters of the model file varied over ranges, on every core,
//! in shards that independent jobs compute and `sweep-merge` joins, streamed out in variant
//! order as CSV.
//!
//! A variant is a value for each `--vary` key; a key is a key path as in `sensitivity`, where
//! `*` stands for any one segment (`suspension.*.damping` sets every suspension's damping to
//! the same value), matched against the model by `Platform::params`. The design space (grid,
//! LHS, Sobol) and the analysis of a variant (the fast routes from the exact derivative
//! matrices, the undamped basis reused along a grid row, the rebuilt reference route) are
//! `roverdyn_design::sweep`'s, over typed parameters; this module keeps the command's side:
//! the `--vary` text, the tasks' columns, the CSV rows with the model file's messages, the
//! shards and the thread pool, `--resume` and `sweep-merge` ([`resume`], [`merge`]).

mod files;

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use roverdyn::design::DesignError;
use roverdyn::design::sweep as typed;
use roverdyn::model::ModelError;

use crate::error::ScenarioError;
use crate::sensitivity::LoadedModel;

pub use files::{META_FORMAT, MergeInput, Resumed, SweepMeta, digest, merge, meta_path, resume};
pub use typed::{Design, MAX_VARIANTS, SOBOL_AXES, SOBOL_BLOCK};

/// One `--vary KEY=FROM:TO:STEP`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The key as written (the CSV column).
    pub key: String,
    /// FROM.
    pub from: f64,
    /// TO.
    pub to: f64,
    /// The grid values FROM, FROM + STEP, …, TO.
    pub values: Vec<f64>,
    /// STEP (`None` for one value, `KEY=VALUE`).
    pub step: Option<f64>,
}

impl Vary {
    /// Parses `KEY=FROM:TO:STEP` (or `KEY=VALUE`).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] naming `--vary` for a missing `=`, a malformed range or a step
    /// that does not divide it.
    pub fn parse(text: &str) -> Result<Self, ScenarioError> {
        let Some((key, range)) = text.split_once('=') else {
            return Err(ScenarioError::Range {
                place: "--vary".into(),
                message: format!(
                    "expected KEY=FROM:TO:STEP (e.g. suspension.*.damping=200:800:100), got `{text}`"
                ),
            });
        };
        let key = key.trim().to_string();
        let place = format!("--vary {key}");
        let values = crate::map::grid_values(
            &place,
            range,
            "(e.g. 200:800:100)",
            "values a sweep axis takes",
        )?;
        let (from, to) = (values[0], values[values.len() - 1]);
        // The text passed `grid_values`: a third part is a finite number.
        let step = range
            .split(':')
            .nth(2)
            .and_then(|s| s.trim().parse::<f64>().ok());
        Ok(Self {
            key,
            from,
            to,
            values,
            step,
        })
    }

    /// `KEY=FROM:TO:STEP` (or `KEY=VALUE`) with the numbers in shortest digits: equal for two
    /// texts exactly when they give the same values (the sweep's file description, [`SweepMeta`]).
    #[must_use]
    pub fn canonical(&self) -> String {
        use roverdyn_num::Num;
        match self.step {
            Some(step) => format!(
                "{}={}:{}:{}",
                self.key,
                Num(self.from),
                Num(self.to),
                Num(step)
            ),
            None => format!("{}={}", self.key, Num(self.from)),
        }
    }
}

/// What each variant computes, by name (`--what`): the request before its options are checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum What {
    /// ω and ζ.
    Modal,
    /// The random-road ride (needs a road class and a speed).
    Comfort,
    /// The design checks of the limits (or the defaults).
    Check,
}

/// The task `what` with its options (`--class`, `--speed`, `--limits`: the limits as loaded),
/// refusing an option of another task; the messages name the CLI's flags.
///
/// # Errors
/// An option of another task, a comfort task without its class or speed, the limits' error.
pub fn task(
    what: What,
    class: Option<String>,
    speed: Option<f64>,
    limits: Option<Result<roverdyn::design::Limits, String>>,
) -> Result<Task, String> {
    let comfort_options = class.is_some() || speed.is_some();
    match what {
        What::Modal | What::Check if comfort_options => {
            Err("--class and --speed apply to --what comfort".into())
        }
        What::Modal | What::Comfort if limits.is_some() => {
            Err("--limits applies to --what check".into())
        }
        What::Modal => Ok(Task::Modal),
        What::Comfort => Ok(Task::Comfort(crate::comfort::ComfortRequest {
            class: class.ok_or("--what comfort needs --class A..H")?,
            speed: speed.ok_or("--what comfort needs --speed V (m/s)")?,
            correlation: 0.0,
            point: None,
            body: None,
            frequencies: roverdyn::comfort::DEFAULT_FREQUENCIES,
        })),
        What::Check => limits
            .unwrap_or_else(|| Ok(roverdyn::design::Limits::default()))
            .map(Task::Check),
    }
}

/// The design space by name (`--design`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignKind {
    /// The Cartesian product of the ranges.
    Grid,
    /// A Latin hypercube of `samples` points.
    Lhs,
    /// The first `samples` points of a seeded Owen-scrambled Sobol sequence.
    Sobol,
}

/// The design of `kind` with its options (`--samples`, `--seed`, default seed 1).
///
/// # Errors
/// Samples or a seed for a grid; a drawn design without samples.
pub fn design(kind: DesignKind, samples: Option<u64>, seed: Option<u64>) -> Result<Design, String> {
    match kind {
        DesignKind::Grid if samples.is_some() || seed.is_some() => {
            Err("--samples and --seed apply to --design lhs or sobol, not grid".into())
        }
        DesignKind::Grid => Ok(Design::Grid),
        DesignKind::Lhs => Ok(Design::Lhs {
            samples: samples.ok_or("--design lhs needs --samples N (the number of points)")?,
            seed: seed.unwrap_or(1),
        }),
        DesignKind::Sobol => Ok(Design::Sobol {
            samples: samples.ok_or("--design sobol needs --samples N (the number of points)")?,
            seed: seed.unwrap_or(1),
        }),
    }
}

/// The number of threads for `--jobs` (default: every core).
///
/// # Errors
/// 0 or more than [`MAX_JOBS`].
pub fn jobs(jobs: Option<usize>) -> Result<usize, String> {
    match jobs {
        Some(0) => Err("--jobs must be at least 1".into()),
        Some(j) if j > MAX_JOBS => Err(format!("--jobs: at most {MAX_JOBS} threads, got {j}")),
        Some(j) => Ok(j),
        None => Ok(std::thread::available_parallelism().map_or(1, usize::from)),
    }
}

/// Most threads of one sweep (`--jobs`): more would only exhaust the machine's memory for
/// thread stacks and blocks, not add speed.
pub const MAX_JOBS: usize = 1024;

/// A prepared sweep: the typed sweep of the model (`roverdyn_design::sweep::Sweep`), the keys
/// as written, the model file's path for the messages, the task and its columns.
#[derive(Debug, Clone)]
pub struct Sweep {
    sweep: typed::Sweep,
    keys: Vec<String>,
    /// The axes as [`Vary::canonical`] writes them.
    axes: Vec<String>,
    path: PathBuf,
    /// The model value's digest ([`files::digest`] of `Platform::to_toml_string`).
    model: String,
    /// What each variant computes, and the names of its result columns.
    task: Task,
    columns: Vec<String>,
}

/// What each variant computes (`--what`).
#[derive(Debug, Clone)]
pub enum Task {
    /// ω and ζ (`omega_1…omega_n, zeta_1…zeta_n`).
    Modal,
    /// The random-road ride: `weighted_rms_{vertical,longitudinal,lateral,total}` and
    /// `acceleration_rms_{vertical,longitudinal,lateral}` \[m/s²\] as `comfort` computes them.
    Comfort(crate::comfort::ComfortRequest),
    /// The design checks: `pass` (`true`/`false`), then each check's value under its name.
    Check(roverdyn::design::Limits),
}

impl Sweep {
    /// Prepares the sweep of `text` over `axes` (`roverdyn_design::sweep::Sweep::new`).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] naming the flag for a key that matches no parameter of the
    /// model, a parameter on two keys, no axis, a drawn design of 0 samples, a design of more
    /// than [`MAX_VARIANTS`] or a Sobol design of more than [`SOBOL_AXES`] keys; naming the
    /// model when its equations fail.
    pub fn new(text: LoadedModel, axes: Vec<Vary>, design: Design) -> Result<Self, ScenarioError> {
        let platform = text.platform()?;
        // A key that matches nothing is an axis of no parameters, which the typed sweep
        // refuses in its order of checks; its message is the model's reason.
        let mut unmatched = Vec::with_capacity(axes.len());
        let mut typed_axes = Vec::with_capacity(axes.len());
        let mut keys = Vec::with_capacity(axes.len());
        let canonical: Vec<String> = axes.iter().map(Vary::canonical).collect();
        for vary in axes {
            let params = match platform.params(&vary.key) {
                Ok(params) => params,
                Err(reason) => {
                    unmatched.push((typed_axes.len(), reason.to_string()));
                    Vec::new()
                }
            };
            typed_axes.push(typed::Vary::new(params, vary.values));
            keys.push(vary.key);
        }
        let range = |place: String, message: String| ScenarioError::Range { place, message };
        let flag = |axis: usize| format!("--vary {}", keys[axis]);
        let sweep = typed::Sweep::new(&platform, typed_axes, design).map_err(|e| match e {
            DesignError::NoAxes => range(
                "--vary".into(),
                "give at least one KEY=FROM:TO:STEP".into(),
            ),
            DesignError::Equations(message) => range("the model".into(), message),
            DesignError::SobolAxes { axes, max } => range(
                "--design sobol".into(),
                format!("has at most {max} axes, got {axes} --vary keys (use --design lhs)"),
            ),
            DesignError::NoParameters { axis } => {
                let reason = unmatched
                    .iter()
                    .find(|(a, _)| *a == axis)
                    .map(|(_, r)| r.as_str())
                    .unwrap_or_default();
                range(
                    flag(axis),
                    format!("matches no parameter of the model (keys as `roverdyn sensitivity` lists them, `*` for any one segment): {reason}"),
                )
            }
            DesignError::RepeatedParameter { param, axis, other } => range(
                flag(axis),
                format!("`{param}` is also varied by `{}`", keys[other]),
            ),
            // A grid's size comes from the ranges, a drawn design's from --samples.
            DesignError::TooManyVariants { max } => range(
                if design == Design::Grid {
                    "--vary"
                } else {
                    "--samples"
                }
                .into(),
                format!("the design has more than {max} variants"),
            ),
            DesignError::NoSamples => range("--samples".into(), "must be at least 1".into()),
            DesignError::Model(e) => ScenarioError::Model(e),
            other => range("--vary".into(), other.to_string()),
        })?;
        let n = sweep.dof();
        let columns = (1..=n)
            .map(|j| format!("omega_{j}"))
            .chain((1..=n).map(|j| format!("zeta_{j}")))
            .collect();
        Ok(Self {
            model: files::digest(&platform.to_toml_string()),
            sweep,
            keys,
            axes: canonical,
            path: text.path().to_path_buf(),
            task: Task::Modal,
            columns,
        })
    }

    /// The same sweep computing `task` for every variant. The columns of `check` are the
    /// checks the limits make on the model as written.
    ///
    /// # Errors
    /// The task's errors on the model as written (a class that does not exist, limits that
    /// do not fit the model).
    pub fn with_task(mut self, task: Task) -> Result<Self, ScenarioError> {
        let platform = self.sweep.platform();
        self.columns = match &task {
            Task::Modal => return Ok(self),
            Task::Comfort(request) => {
                crate::comfort::ComfortReport::compute(platform, request)?;
                [
                    "weighted_rms_vertical",
                    "weighted_rms_longitudinal",
                    "weighted_rms_lateral",
                    "weighted_rms_total",
                    "acceleration_rms_vertical",
                    "acceleration_rms_longitudinal",
                    "acceleration_rms_lateral",
                ]
                .map(String::from)
                .to_vec()
            }
            Task::Check(limits) => {
                let results = crate::check::check(platform, limits)?.results;
                std::iter::once("pass".to_string())
                    .chain(results.into_iter().map(|r| r.name))
                    .collect()
            }
        };
        self.task = task;
        Ok(self)
    }

    /// The typed sweep: the design space and the variants' modes.
    #[must_use]
    pub fn typed(&self) -> &typed::Sweep {
        &self.sweep
    }

    /// The number of variants in the whole design.
    #[must_use]
    pub fn variants(&self) -> u64 {
        self.sweep.variants()
    }

    /// The task's result columns (`omega_1…`, the ride's, or `pass` and the checks).
    #[must_use]
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Whether the first result column is `pass` (a check task).
    #[must_use]
    pub fn is_check(&self) -> bool {
        matches!(self.task, Task::Check(_))
    }

    /// The keys as written, in `--vary` order.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.keys.iter().map(String::as_str)
    }

    /// A variant's error as its row's `error` field: the model file's message for a variant
    /// the model refuses (as loading the edited file reports it), else the file and why.
    fn message(&self, e: &DesignError) -> String {
        let place = self.path.display();
        match e {
            DesignError::Model(e) => {
                // The message the edited file gives: its path, then what is wrong.
                let source = match e {
                    ModelError::Parameter { source, .. } => source.clone(),
                    other => Box::new(other.clone()),
                };
                ModelError::InFile {
                    path: self.path.clone(),
                    source,
                }
                .to_string()
            }
            DesignError::Equations(e) => format!("{place}: the variant's equations: {e}"),
            other => format!("{place}: {other}"),
        }
    }

    /// The task's numbers for the variant with `values` alone (`pass` as 1 or 0), or why it
    /// has none. The modal rows of a block take `roverdyn_design::sweep::Sweep::evaluate`
    /// instead, which reuses the undamped basis from one variant to the next.
    fn task_numbers(&self, values: &[f64]) -> Result<Vec<f64>, String> {
        let platform = || self.sweep.platform_of(values).map_err(|e| self.message(&e));
        match &self.task {
            Task::Modal => self
                .sweep
                .modes(values)
                .map(|m| m.omega.into_iter().chain(m.zeta).collect())
                .map_err(|e| self.message(&e)),
            Task::Comfort(request) => {
                let report = crate::comfort::ComfortReport::compute(&platform()?, request)
                    .map_err(|e| e.to_string())?;
                let mut out = report.weighted_rms().to_vec();
                out.extend(report.acceleration_rms());
                if out.iter().all(|v| v.is_finite()) {
                    Ok(out)
                } else {
                    Err("the ride produced a non-finite value".into())
                }
            }
            Task::Check(limits) => {
                let results = crate::check::check(&platform()?, limits)
                    .map_err(|e| e.to_string())?
                    .results;
                let names_match = results.len() + 1 == self.columns.len()
                    && results
                        .iter()
                        .zip(&self.columns[1..])
                        .all(|(r, c)| r.name == *c);
                if !names_match {
                    return Err("the variant's checks differ from the model's".into());
                }
                let pass = results.iter().all(|r| r.pass);
                Ok(std::iter::once(f64::from(u8::from(pass)))
                    .chain(results.iter().map(|r| r.value))
                    .collect())
            }
        }
    }

    /// The description of this sweep's shard `shard` ((K, N)) for the file beside its CSV
    /// (`OUTPUT.meta`): the model as a value, the axes, the design, the task, the variants.
    #[must_use]
    pub fn meta(&self, shard: (u64, u64)) -> SweepMeta {
        use roverdyn_num::Num;
        let design = match self.sweep.design() {
            Design::Grid => "grid".to_string(),
            Design::Lhs { samples, seed } => format!("lhs samples {samples} seed {seed}"),
            Design::Sobol { samples, seed } => format!("sobol samples {samples} seed {seed}"),
        };
        let task = match &self.task {
            Task::Modal => "modal".to_string(),
            Task::Comfort(r) => {
                let mut text = format!(
                    "comfort class {} speed {} correlation {} frequencies {}",
                    r.class.trim().to_ascii_uppercase(),
                    Num(r.speed),
                    Num(r.correlation),
                    r.frequencies
                );
                if let Some([x, y, z]) = r.point {
                    text.push_str(&format!(" point {},{},{}", Num(x), Num(y), Num(z)));
                }
                if let Some(body) = &r.body {
                    text.push_str(&format!(" body {}", one_line(body)));
                }
                text
            }
            // The limits as a value (every field, shortest digits), not the file's text.
            Task::Check(limits) => {
                format!("check limits {}", files::digest(&format!("{limits:?}")))
            }
        };
        SweepMeta {
            roverdyn_sweep: META_FORMAT,
            model_file: one_line(&self.path.display().to_string()).into_owned(),
            model: self.model.clone(),
            vary: self.axes.iter().map(|a| one_line(a).into_owned()).collect(),
            design,
            task,
            variants: self.variants(),
            shard: format!("{}/{}", shard.0, shard.1),
        }
    }

    /// Checks a row of this sweep's CSV (split into `fields`, the variant number first) as
    /// `--resume` keeps it: the variant's values as this sweep writes them, then the task's
    /// results as [`files::check_results`] wants them.
    ///
    /// # Errors
    /// What does not match.
    fn check_row(&self, variant: u64, fields: &[&str]) -> Result<(), String> {
        let values = self
            .sweep
            .values(variant)
            .map_err(|e| format!("not a variant of the design: {e}"))?;
        let keys = values.len();
        if fields.len() != 2 + keys + self.columns.len() {
            return Err(format!(
                "{} fields, a row has {}",
                fields.len(),
                2 + keys + self.columns.len()
            ));
        }
        let mut buffer = zmij::Buffer::new();
        for (k, (value, field)) in values.iter().zip(&fields[1..=keys]).enumerate() {
            let mut text = String::new();
            crate::numbers::push(&mut text, &mut buffer, *value);
            if text != *field {
                return Err(format!(
                    "`{}` is {field} in the file, {text} in this sweep's design",
                    self.keys[k]
                ));
            }
        }
        files::check_results(&fields[1 + keys..], &self.columns)
    }

    /// The CSV header: `variant`, the keys, the task's columns (`omega_1…omega_n`,
    /// `zeta_1…zeta_n` for `modal`), `error`.
    #[must_use]
    pub fn header(&self) -> String {
        let mut out = String::from("variant");
        for key in self.keys() {
            out.push(',');
            out.push_str(&quote(key));
        }
        for column in &self.columns {
            out.push(',');
            out.push_str(&quote(column));
        }
        out.push_str(",error\n");
        out
    }

    /// One CSV row: the variant, its values, the task's numbers (empty for an invalid
    /// variant) and the error (empty for a valid one).
    fn row(
        &self,
        out: &mut String,
        buffer: &mut zmij::Buffer,
        v: u64,
        values: &[f64],
        outcome: Result<impl Iterator<Item = f64>, &str>,
    ) {
        let _ = write!(out, "{v}");
        for value in values {
            out.push(',');
            crate::numbers::push(out, buffer, *value);
        }
        match outcome {
            Ok(numbers) => {
                for (k, value) in numbers.enumerate() {
                    out.push(',');
                    if k == 0 && matches!(self.task, Task::Check(_)) {
                        out.push_str(if value > 0.5 { "true" } else { "false" });
                    } else {
                        crate::numbers::push(out, buffer, value);
                    }
                }
                out.push_str(",\n");
            }
            Err(message) => {
                for _ in 0..self.columns.len() {
                    out.push(',');
                }
                out.push(',');
                out.push_str(&quote(&one_line(message)));
                out.push('\n');
            }
        }
    }

    /// The rows of the variants `ids`, computed: their values, the task's numbers and the
    /// invalid rows' messages. Stops early (fewer rows) once `stop` is set.
    fn compute(&self, ids: &[u64], stop: Option<&AtomicBool>) -> Rows {
        let keys = self.keys.len();
        let width = self.columns.len();
        let mut rows = Rows {
            keys,
            width,
            variants: Vec::with_capacity(ids.len()),
            values: Vec::with_capacity(ids.len() * keys),
            numbers: Vec::with_capacity(ids.len() * width),
            errors: Vec::new(),
        };
        let stopped = || stop.is_some_and(|s| s.load(Ordering::Relaxed));
        let push = |rows: &mut Rows, v: u64, values: &[f64], outcome: Result<&[f64], String>| {
            rows.variants.push(v);
            rows.values.extend_from_slice(values);
            match outcome {
                Ok(numbers) => rows.numbers.extend_from_slice(numbers),
                Err(message) => {
                    rows.errors
                        .push((rows.variants.len() - 1, one_line(&message).into_owned()));
                    rows.numbers.extend(std::iter::repeat_n(f64::NAN, width));
                }
            }
        };
        if matches!(self.task, Task::Modal) {
            // Consecutive variants share the undamped basis of their M and K.
            let mut numbers = Vec::with_capacity(width);
            for variant in self.sweep.evaluate(ids.iter().copied()) {
                if stopped() {
                    break;
                }
                let outcome = match &variant.modes {
                    Ok(m) => {
                        numbers.clear();
                        numbers.extend(m.omega.iter().chain(&m.zeta));
                        Ok(numbers.as_slice())
                    }
                    Err(e) => Err(self.message(e)),
                };
                push(&mut rows, variant.index, &variant.values, outcome);
            }
            return rows;
        }
        for &v in ids {
            if stopped() {
                break;
            }
            let values = self.sweep.values(v).unwrap_or_default();
            let outcome = self.task_numbers(&values);
            push(
                &mut rows,
                v,
                &values,
                outcome.as_deref().map_err(Clone::clone),
            );
        }
        rows
    }

    /// The CSV text of computed rows.
    fn text(&self, rows: &Rows) -> String {
        let mut text = String::with_capacity(rows.len() * 24 * (1 + rows.keys + rows.width));
        let mut buffer = zmij::Buffer::new();
        let mut errors = rows.errors.iter().peekable();
        for r in 0..rows.len() {
            let values = &rows.values[r * rows.keys..(r + 1) * rows.keys];
            let error = errors.next_if(|(at, _)| *at == r).map(|(_, m)| m.as_str());
            let numbers = &rows.numbers[r * rows.width..(r + 1) * rows.width];
            let outcome = error.map_or(Ok(numbers.iter().copied()), Err);
            self.row(&mut text, &mut buffer, rows.variants[r], values, outcome);
        }
        text
    }

    /// How many variants shard (K, N) computes from `start` on (for a progress bar; 0 for a
    /// shard outside 1..=N).
    #[must_use]
    pub fn shard_rows(&self, (index, count): (u64, u64), start: u64) -> u64 {
        if count == 0 || index == 0 || index > count {
            return 0;
        }
        let first = first_of_shard((index, count), start);
        let variants = self.variants();
        if first >= variants {
            0
        } else {
            (variants - 1 - first) / count + 1
        }
    }

    /// Computes the variants v < [`Sweep::variants`] with v mod `count` = `index` − 1 (shard
    /// `index` of `count`, 1-based), from `start` on, on a pool of `jobs` rayon threads, and
    /// hands the CSV text to `sink` block by block in variant order, with the block's number
    /// of rows (the previous block is written while the pool computes the next). Returns
    /// (rows, invalid rows).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] for a shard outside 1..=count, more than [`MAX_JOBS`] threads
    /// or a thread pool that cannot start; `sink`'s error.
    pub fn run(
        &self,
        shard: (u64, u64),
        start: u64,
        jobs: usize,
        sink: &mut (dyn FnMut(&str, u64) -> Result<(), ScenarioError> + Send),
    ) -> Result<(u64, u64), ScenarioError> {
        self.drive(
            shard,
            start,
            jobs,
            &|ids| {
                let rows = self.compute(ids, None);
                let bad = rows.errors.len() as u64;
                (self.text(&rows), bad, ids.len() as u64)
            },
            &mut |text: String, lines| sink(&text, lines),
        )
    }

    /// As [`Sweep::run`], the rows as numbers ([`Rows`], in variant order) instead of CSV
    /// text, for a caller that keeps them in memory (the Python package). Setting `stop` ends
    /// the run within a row per thread: it returns [`ScenarioError::Range`] placed at
    /// `sweep`, "interrupted", without handing on the rows of the unfinished block.
    ///
    /// # Errors
    /// As [`Sweep::run`]; the interruption.
    pub fn run_rows(
        &self,
        shard: (u64, u64),
        jobs: usize,
        stop: &AtomicBool,
        sink: &mut (dyn FnMut(Rows) -> Result<(), ScenarioError> + Send),
    ) -> Result<(u64, u64), ScenarioError> {
        let interrupted = || ScenarioError::Range {
            place: "sweep".into(),
            message: "interrupted".into(),
        };
        let outcome = self.drive(
            shard,
            0,
            jobs,
            &|ids| {
                let rows = self.compute(ids, Some(stop));
                let bad = rows.errors.len() as u64;
                let lines = rows.len() as u64;
                (rows, bad, lines)
            },
            &mut |rows: Rows, _| {
                if stop.load(Ordering::Relaxed) {
                    return Err(interrupted());
                }
                sink(rows)
            },
        );
        if stop.load(Ordering::Relaxed) {
            return Err(interrupted());
        }
        outcome
    }

    /// The loop of [`Sweep::run`] and [`Sweep::run_rows`]: `piece` computes a thread's part
    /// of a block ((its output, invalid rows, rows)), `sink` takes the parts in order.
    fn drive<T: Send>(
        &self,
        shard: (u64, u64),
        start: u64,
        jobs: usize,
        piece: &(dyn Fn(&[u64]) -> Piece<T> + Sync),
        sink: &mut (dyn FnMut(T, u64) -> Result<(), ScenarioError> + Send),
    ) -> Result<(u64, u64), ScenarioError> {
        use rayon::prelude::*;
        let (index, count) = shard;
        if count == 0 || index == 0 || index > count {
            return Err(ScenarioError::Range {
                place: "--shard".into(),
                message: format!("expected K/N with 1 <= K <= N, got {index}/{count}"),
            });
        }
        if jobs > MAX_JOBS {
            return Err(ScenarioError::Range {
                place: "--jobs".into(),
                message: format!("at most {MAX_JOBS} threads, got {jobs}"),
            });
        }
        let jobs = jobs.max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| ScenarioError::Range {
                place: "--jobs".into(),
                message: format!("cannot start {jobs} threads: {e}"),
            })?;
        let first = first_of_shard(shard, start);
        let variants = self.variants();
        // The whole loop runs on the pool (a thread outside it would compete for the cores
        // with the workers waiting between blocks): blocks of 1024 rows per thread, one piece
        // per thread, the previous block handed on by one thread while the others compute.
        pool.install(|| {
            let (mut rows, mut invalid) = (0u64, 0u64);
            let block = 1024 * jobs as u64;
            let mut next = first;
            // (output, invalid rows, rows) of the previous block's pieces.
            let mut pending: Vec<Piece<T>> = Vec::new();
            while next < variants || !pending.is_empty() {
                let ids: Vec<u64> = (0..block)
                    .map(|k| next + k * count)
                    .take_while(|v| *v < variants)
                    .collect();
                next = ids.last().map_or(variants, |v| v + count);
                let previous = std::mem::take(&mut pending);
                let (written, computed) = rayon::join(
                    || -> Result<(u64, u64), ScenarioError> {
                        let (mut lines_done, mut bad_done) = (0, 0);
                        for (output, bad, lines) in previous {
                            sink(output, lines)?;
                            lines_done += lines;
                            bad_done += bad;
                        }
                        Ok((lines_done, bad_done))
                    },
                    || {
                        ids.par_chunks(ids.len().div_ceil(jobs).max(1))
                            .map(piece)
                            .collect::<Vec<_>>()
                    },
                );
                let (lines, bad) = written?;
                rows += lines;
                invalid += bad;
                pending = computed;
            }
            Ok((rows, invalid))
        })
    }
}

/// A thread's part of a block of rows: its output, its invalid rows, its rows.
type Piece<T> = (T, u64, u64);

/// Computed rows of a sweep, in variant order ([`Sweep::run_rows`]): per row its variant, its
/// values (one per key) and the task's numbers (NaN for an invalid row, `pass` as 1 or 0),
/// row-major, and the invalid rows' messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Rows {
    /// Values per row (the keys).
    pub keys: usize,
    /// Numbers per row (the task's columns).
    pub width: usize,
    /// Each row's variant number.
    pub variants: Vec<u64>,
    /// `keys` values per row.
    pub values: Vec<f64>,
    /// `width` numbers per row.
    pub numbers: Vec<f64>,
    /// (row within these rows, message) of each invalid row, in row order; the message on
    /// one line, as the CSV's `error` field holds it.
    pub errors: Vec<(usize, String)>,
}

impl Rows {
    /// The number of rows.
    #[must_use]
    pub fn len(&self) -> usize {
        self.variants.len()
    }

    /// Whether there are no rows.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.variants.is_empty()
    }
}

/// The first variant of shard (K, N) from `start` on: the least v >= start with
/// v mod N = K − 1 (1 <= K <= N).
fn first_of_shard((index, count): (u64, u64), start: u64) -> u64 {
    let offset = (index - 1) % count;
    if start <= offset {
        offset
    } else {
        offset + (start - offset).div_ceil(count) * count
    }
}

/// `text` with every control character written as its escape (`\n`, `\u{1b}`): a row is one
/// line, so that `--resume` and `sweep-merge` can tell a cut row from a complete one.
fn one_line(text: &str) -> std::borrow::Cow<'_, str> {
    if text.chars().any(char::is_control) {
        text.chars()
            .map(|c| {
                if c.is_control() {
                    c.escape_default().to_string()
                } else {
                    c.to_string()
                }
            })
            .collect::<String>()
            .into()
    } else {
        text.into()
    }
}

/// A CSV field: as is, or in double quotes (inner quotes doubled) when it holds a comma, a
/// quote or a line break.
fn quote(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_keeps_commas_and_quotes() {
        assert_eq!(quote("plain"), "plain");
        assert_eq!(quote("a, b"), "\"a, b\"");
        assert_eq!(quote("say \"x\""), "\"say \"\"x\"\"\"");
    }

    #[test]
    fn a_shard_starts_at_its_first_variant_from_start() {
        assert_eq!(first_of_shard((2, 3), 0), 1);
        assert_eq!(first_of_shard((2, 3), 2), 4);
        assert_eq!(first_of_shard((2, 3), 4), 4);
        assert_eq!(first_of_shard((1, 1), 7), 7);
    }
}
