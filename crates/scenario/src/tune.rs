//! `roverdyn tune`: change the free parameters of a model until `check` passes, preferring the
//! smallest change. Format of the free-parameter file: docs/cli.md, "tune".
//!
//! Each `[[free]]` group is one variable: every key it matches (key paths as in
//! `sensitivity`, `*` matching one segment: a name or an index) takes the group's value,
//! within \[`min`, `max`\]. The variables are searched by Nelder–Mead (argmin) on a unit scale —
//! logarithmic when `min > 0`, linear otherwise — minimising
//!
//! `cost = Σ_g (ln(x_g / x_g⁰))² + [any check fails] · (10³ G + 10⁴ Σ v_i²)`,
//!
//! with the first sum the change of each of the G groups from its starting value (the
//! geometric mean of its keys' values, brought into the bounds; a relative change for linear
//! groups) and v_i each failing check's violation relative to its limit: every passing design
//! costs less than every failing one (a change within the bounds costs at most
//! (ln(max/min))² per group, below 10³), and among passing designs the least changed wins.
//! Up to 400 iterations from a simplex of ±25 % of each range.

use std::path::Path;

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use serde::Deserialize;

use crate::check::{CheckResult, Limits, check};
use crate::error::ScenarioError;
use crate::sensitivity::{LoadedModel, Parameter};

/// Iterations of the search.
const MAX_ITERATIONS: u64 = 400;
/// Weight of the violations.
const VIOLATION_WEIGHT: f64 = 1e4;
/// What failing at all costs, per group: more than any change within the bounds.
const FAILING: f64 = 1e3;

/// One `[[free]]` group.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeGroup {
    /// Key paths, `*` matching one segment.
    pub keys: Vec<String>,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

/// The free-parameter file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeFile {
    /// The groups.
    pub free: Vec<FreeGroup>,
}

impl FreeFile {
    /// Reads and checks a free-parameter file.
    ///
    /// # Errors
    /// [`ScenarioError::Read`], [`ScenarioError::Syntax`], or [`ScenarioError::Range`] for an
    /// empty file or group or bounds that are not finite with min < max.
    pub fn from_toml_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let file: Self = crate::file::parse_toml(&text, path)?;
        let bad = |place: String, message: String| ScenarioError::Range { place, message };
        if file.free.is_empty() {
            return Err(bad(
                path.display().to_string(),
                "needs at least one [[free]] group".into(),
            ));
        }
        for (i, g) in file.free.iter().enumerate() {
            let place = format!("{}: free {}", path.display(), i + 1);
            if g.keys.is_empty() {
                return Err(bad(place, "needs at least one key".into()));
            }
            if !(g.min.is_finite() && g.max.is_finite() && g.min < g.max) {
                return Err(bad(
                    place,
                    format!("needs finite min < max, got {} .. {}", g.min, g.max),
                ));
            }
        }
        Ok(file)
    }
}

/// A group resolved against the model: its parameters, bounds, scale and starting value.
#[derive(Debug, Clone)]
struct Variable {
    parameters: Vec<Parameter>,
    min: f64,
    max: f64,
    log: bool,
    start: f64,
}

impl Variable {
    /// The value at unit coordinate `t` (clamped into \[0, 1\]).
    fn value(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        if self.log {
            (self.min.ln() + t * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + t * (self.max - self.min)
        }
    }

    /// The unit coordinate of `value`.
    fn unit(&self, value: f64) -> f64 {
        if self.log {
            (value.ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (value - self.min) / (self.max - self.min)
        }
    }

    /// The change of `value` from the start: a log ratio, or relative for a linear group.
    fn change(&self, value: f64) -> f64 {
        if self.log {
            (value / self.start).ln()
        } else {
            (value - self.start) / self.start.abs().max(self.max - self.min)
        }
    }
}

/// How far a check is from passing, relative to its limit (0 when it passes).
fn violation(r: &CheckResult) -> f64 {
    if r.pass {
        return 0.0;
    }
    let scale = r.limit.abs().max(f64::MIN_POSITIVE);
    ((r.value - r.limit).abs() / scale).max(1e-3)
}

/// One tuned parameter group: before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct TunedGroup {
    /// The keys it set.
    pub keys: Vec<String>,
    /// Their values before (each key's own).
    pub before: Vec<f64>,
    /// The group's value after.
    pub after: f64,
}

/// The outcome of a tune.
#[derive(Debug, Clone)]
pub struct Tuned {
    /// The model with the tuned values.
    pub model: LoadedModel,
    /// Per group, before and after.
    pub groups: Vec<TunedGroup>,
    /// The checks before.
    pub before: Vec<CheckResult>,
    /// The checks after.
    pub after: Vec<CheckResult>,
    /// Cost evaluations (model derivations and checks) spent.
    pub evaluations: usize,
}

impl Tuned {
    /// Whether every check passes after the tune.
    #[must_use]
    pub fn passes(&self) -> bool {
        self.after.iter().all(|r| r.pass)
    }

    /// Before and after of every free parameter and every check, and the verdict.
    #[must_use]
    pub fn text(&self, model: &Path) -> String {
        use std::fmt::Write as _;
        let mut out = format!(
            "roverdyn tune: {} ({} evaluations)\n\nFree parameters\n",
            model.display(),
            self.evaluations
        );
        for g in &self.groups {
            for (key, before) in g.keys.iter().zip(&g.before) {
                let _ = writeln!(out, "  {key:<32} {before:>14.6} -> {:>14.6}", g.after);
            }
        }
        let _ = writeln!(out, "\nChecks (before -> after)");
        for (b, a) in self.before.iter().zip(&self.after) {
            let _ = writeln!(
                out,
                "  {:<22} {:>12.6} {} -> {:>12.6} {}   limit {}",
                a.name,
                b.value,
                if b.pass { "PASS" } else { "FAIL" },
                a.value,
                if a.pass { "PASS" } else { "FAIL" },
                a.limit
            );
        }
        let failing: Vec<String> = self
            .after
            .iter()
            .filter(|r| !r.pass)
            .map(|r| format!("{} (best {:.6}, limit {})", r.name, r.value, r.limit))
            .collect();
        let _ = writeln!(
            out,
            "\n{}",
            if failing.is_empty() {
                "the tuned model passes every check".to_string()
            } else {
                format!("no design within the bounds passes: {}", failing.join("; "))
            }
        );
        out
    }
}

/// The model with every variable at its unit coordinate.
///
/// # Errors
/// The model's, for a design it rejects.
fn design(
    model: &LoadedModel,
    variables: &[Variable],
    units: &[f64],
) -> Result<LoadedModel, ScenarioError> {
    model.with_values(variables.iter().zip(units).flat_map(|(v, t)| {
        let value = v.value(*t);
        v.parameters.iter().map(move |p| (p, value))
    }))
}

/// The cost of the search (module docs), and its count of evaluations.
struct Search<'a> {
    model: &'a LoadedModel,
    variables: &'a [Variable],
    limits: &'a Limits,
    evaluations: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

impl Search<'_> {
    fn evaluate(&self, units: &[f64]) -> Option<(f64, Vec<CheckResult>)> {
        self.evaluations
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let platform = design(self.model, self.variables, units)
            .ok()?
            .platform()
            .ok()?;
        let results = check(&platform, self.limits).ok()?;
        let violations: f64 = results.iter().map(|r| violation(r).powi(2)).sum();
        let change: f64 = self
            .variables
            .iter()
            .zip(units)
            .map(|(v, t)| v.change(v.value(*t)).powi(2))
            .sum();
        // Outside the unit box the value is clamped; the distance is penalised so the simplex
        // comes back.
        let outside: f64 = units.iter().map(|t| (t - t.clamp(0.0, 1.0)).powi(2)).sum();
        let failing = if violations > 0.0 || outside > 0.0 {
            FAILING * self.variables.len() as f64 + VIOLATION_WEIGHT * (violations + outside)
        } else {
            0.0
        };
        Some((change + failing, results))
    }
}

impl CostFunction for Search<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, units: &Self::Param) -> Result<f64, argmin::core::Error> {
        // A design the model rejects (or whose analysis fails) is as bad as can be.
        Ok(self
            .evaluate(units)
            .map_or(f64::MAX / 4.0, |(cost, _)| cost))
    }
}

/// Tunes `model`'s free parameters (`free`) against `limits`.
///
/// # Errors
/// [`ScenarioError::Range`] for a group that matches no parameter of the model or whose bounds
/// a log scale cannot take; the model's and the checks' own errors for the starting design.
pub fn tune(model: &LoadedModel, limits: &Limits, free: &FreeFile) -> Result<Tuned, ScenarioError> {
    let parameters = model.parameters();
    let mut variables = Vec::with_capacity(free.free.len());
    for (i, g) in free.free.iter().enumerate() {
        // Every parameter a key names, once, in the model's order.
        let named: Vec<Parameter> = g
            .keys
            .iter()
            .flat_map(|k| model.matching(k).unwrap_or_default())
            .collect();
        let matched: Vec<Parameter> = parameters
            .iter()
            .filter(|p| named.iter().any(|n| n.param == p.param))
            .cloned()
            .collect();
        if matched.is_empty() {
            return Err(ScenarioError::Range {
                place: format!("free {}", i + 1),
                message: format!("the keys {:?} match no parameter of the model", g.keys),
            });
        }
        let log = g.min > 0.0;
        let start = if log && matched.iter().all(|p| p.value > 0.0) {
            (matched.iter().map(|p| p.value.ln()).sum::<f64>() / matched.len() as f64).exp()
        } else {
            matched.iter().map(|p| p.value).sum::<f64>() / matched.len() as f64
        };
        variables.push(Variable {
            parameters: matched,
            min: g.min,
            max: g.max,
            log,
            start: start.clamp(g.min, g.max),
        });
    }
    let before = check(&model.platform()?, limits)?;
    let evaluations = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let search = Search {
        model,
        variables: &variables,
        limits,
        evaluations: evaluations.clone(),
    };
    let origin: Vec<f64> = variables.iter().map(|v| v.unit(v.start)).collect();
    // The starting simplex: the start and one step of a quarter of each range.
    let mut simplex = vec![origin.clone()];
    for k in 0..origin.len() {
        let mut vertex = origin.clone();
        vertex[k] = if vertex[k] > 0.75 {
            vertex[k] - 0.25
        } else {
            vertex[k] + 0.25
        };
        simplex.push(vertex);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-9)
        .map_err(|e| ScenarioError::Range {
            place: "tune".into(),
            message: e.to_string(),
        })?;
    let result = Executor::new(search, solver)
        .configure(|state| state.max_iters(MAX_ITERATIONS))
        .run()
        .map_err(|e| ScenarioError::Range {
            place: "tune".into(),
            message: e.to_string(),
        })?;
    let best = result.state().best_param.clone().unwrap_or(origin);
    let best: Vec<f64> = best.iter().map(|t| t.clamp(0.0, 1.0)).collect();
    let tuned = design(model, &variables, &best)?;
    let after = check(&tuned.platform()?, limits)?;
    let groups = variables
        .iter()
        .zip(&best)
        .map(|(v, t)| TunedGroup {
            keys: v.parameters.iter().map(|p| p.key.clone()).collect(),
            before: v.parameters.iter().map(|p| p.value).collect(),
            after: v.value(*t),
        })
        .collect();
    Ok(Tuned {
        model: tuned,
        groups,
        before,
        after,
        evaluations: evaluations.load(std::sync::atomic::Ordering::Relaxed),
    })
}
