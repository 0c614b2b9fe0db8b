//! Re-tuning: the free parameters of a model changed, least, until [`check`] passes.
//!
//! Each [`FreeGroup`] is one variable: all its parameters take the group's value, within
//! \[`min`, `max`\]. The variables are searched by Nelder–Mead (argmin) on a unit scale —
//! logarithmic when `min > 0`, linear otherwise — minimising
//!
//! `cost = Σ_g (ln(x_g / x_g⁰))² + [any check fails] · (10³ G + 10⁴ Σ v_i²)`,
//!
//! with the first sum the change of each of the G groups from its starting value (the
//! geometric mean of its parameters' values, brought into the bounds; a relative change for
//! linear groups) and v_i each failing check's violation relative to its limit (at least
//! 10⁻³): every passing
//! design costs less than every failing one (a change within the bounds costs at most
//! (ln(max/min))² per group, below 10³), and among passing designs the least changed wins.
//! Up to 400 iterations and 1000 cost evaluations from a simplex of ±25 % of each range; the
//! best design evaluated wins. A violation against a zero limit is relative to the check's
//! value in the starting design. One parameter in two groups is refused.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use roverdyn_model::{Param, Platform};

use crate::{CheckReport, CheckResult, DesignError, Limits, check};

/// The search's budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TuneOptions {
    /// Nelder–Mead iterations (default 400).
    pub max_iterations: u64,
    /// Cost evaluations, each a model change and a check (default 1000): an iteration takes
    /// one to n + 2 of them, so the iterations alone do not bound the time.
    pub max_evaluations: usize,
}

impl Default for TuneOptions {
    fn default() -> Self {
        Self {
            max_iterations: 400,
            max_evaluations: 1000,
        }
    }
}
/// Weight of the violations.
const VIOLATION_WEIGHT: f64 = 1e4;
/// What failing at all costs, per group: more than any change within the bounds.
const FAILING: f64 = 1e3;
/// The search's stop when the evaluations are spent.
const BUDGET_SPENT: &str = "the evaluation budget is spent";

/// One variable of the search: parameters that take one value, within \[`min`, `max`\].
#[derive(Debug, Clone, PartialEq)]
pub struct FreeGroup {
    /// The parameters (at least one).
    pub params: Vec<Param>,
    /// Lower bound, in the parameters' unit.
    pub min: f64,
    /// Upper bound (> `min`).
    pub max: f64,
}

/// A group resolved against the model: its parameters and their values, bounds, scale and
/// starting value.
#[derive(Debug, Clone)]
struct Variable {
    params: Vec<(Param, f64)>,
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

/// How far a check is from passing, relative to `scale` (its limit, or for a zero limit its
/// value in the starting design): 0 when it passes, never a division by zero.
fn violation(r: &CheckResult, scale: f64) -> f64 {
    if r.pass {
        return 0.0;
    }
    ((r.value - r.limit).abs() / scale).max(1e-3)
}

/// The scale of each check's violation: its limit; for a zero limit, its starting value (so a
/// design halfway to it is half as far); 1 when both are zero.
fn scales(before: &CheckReport) -> Vec<f64> {
    before
        .results
        .iter()
        .map(|r| {
            [r.limit.abs(), r.value.abs()]
                .into_iter()
                .find(|v| *v > 0.0 && v.is_finite())
                .unwrap_or(1.0)
        })
        .collect()
}

/// One tuned group: before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct TunedGroup {
    /// Its parameters.
    pub params: Vec<Param>,
    /// Their values before (each parameter's own).
    pub before: Vec<f64>,
    /// The group's value after.
    pub after: f64,
}

/// The outcome of a tune.
#[derive(Debug, Clone)]
pub struct Tuned {
    /// The model with the tuned values.
    pub platform: Platform,
    /// Per group, before and after.
    pub groups: Vec<TunedGroup>,
    /// The checks before.
    pub before: CheckReport,
    /// The checks after.
    pub after: CheckReport,
    /// Cost evaluations (model changes and checks) spent.
    pub evaluations: usize,
    /// A failing check the free parameters do not move (its value the same at every vertex of
    /// the starting simplex), when the search was skipped for it; the design is the start.
    pub unreachable: Option<String>,
}

impl Tuned {
    /// Whether every check passes after the tune.
    #[must_use]
    pub fn passes(&self) -> bool {
        self.after.passed()
    }
}

/// The model with every variable at its unit coordinate.
fn design(
    platform: &Platform,
    variables: &[Variable],
    units: &[f64],
) -> Result<Platform, DesignError> {
    let values: Vec<(Param, f64)> = variables
        .iter()
        .zip(units)
        .flat_map(|(v, t)| {
            let value = v.value(*t);
            v.params.iter().map(move |(p, _)| (p.clone(), value))
        })
        .collect();
    Ok(platform.with_values(&values)?)
}

/// The cost of the search (module docs), its count of evaluations and the best design seen.
struct Search<'a> {
    platform: &'a Platform,
    variables: &'a [Variable],
    limits: &'a Limits,
    evaluations: &'a AtomicUsize,
    budget: usize,
    scales: &'a [f64],
    best: &'a Mutex<Option<(f64, Vec<f64>)>>,
}

impl Search<'_> {
    fn evaluate(&self, units: &[f64]) -> Option<f64> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let candidate = design(self.platform, self.variables, units).ok()?;
        let report = check(&candidate, self.limits).ok()?;
        let violations: f64 = report
            .results
            .iter()
            .zip(self.scales)
            .map(|(r, scale)| violation(r, *scale).powi(2))
            .sum();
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
        Some(change + failing)
    }
}

impl CostFunction for Search<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, units: &Self::Param) -> Result<f64, argmin::core::Error> {
        if self.evaluations.load(Ordering::Relaxed) >= self.budget {
            return Err(argmin::core::Error::msg(BUDGET_SPENT));
        }
        // A design the model rejects (or whose analysis fails) is as bad as can be.
        let cost = self.evaluate(units).unwrap_or(f64::MAX / 4.0);
        let mut best = self
            .best
            .lock()
            .map_err(|_| argmin::core::Error::msg("poisoned"))?;
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            *best = Some((cost, units.clone()));
        }
        Ok(cost)
    }
}

/// The name of a check that fails at every vertex of `simplex` with one and the same value
/// (bit for bit), if any: it does not depend on the free parameters. Each vertex costs an
/// evaluation; a vertex the model rejects ends the test (`None`).
fn unreachable(
    platform: &Platform,
    limits: &Limits,
    variables: &[Variable],
    simplex: &[Vec<f64>],
    evaluations: &AtomicUsize,
) -> Option<String> {
    let mut fixed: Option<Vec<CheckResult>> = None;
    for vertex in simplex {
        evaluations.fetch_add(1, Ordering::Relaxed);
        let candidate = design(platform, variables, vertex).ok()?;
        let report = check(&candidate, limits).ok()?;
        fixed = Some(match fixed {
            None => report.results.into_iter().filter(|r| !r.pass).collect(),
            Some(failing) => failing
                .into_iter()
                .filter(|f| {
                    report.results.iter().any(|r| {
                        r.name == f.name && !r.pass && r.value.to_bits() == f.value.to_bits()
                    })
                })
                .collect(),
        });
        if fixed.as_ref().is_some_and(Vec::is_empty) {
            return None;
        }
    }
    fixed?.into_iter().next().map(|r| r.name)
}

/// Tunes the `free` groups of `platform` against `limits`.
///
/// # Errors
/// [`DesignError::Free`] for a group without parameters, with bounds that are not finite with
/// min < max, whose parameters the model does not have, or with a parameter of an earlier
/// group; the checks' errors for the
/// starting design and the model's for the tuned one.
///
/// # Example
/// ```
/// use roverdyn_design::{FreeGroup, Limits, tune};
/// use roverdyn_model::{Param, Platform};
/// let paper = Platform::paper();
/// let dampers = paper.params("suspension.*.damping")?;
/// let mut limits = Limits::default();
/// limits.ride.points = 2; // a coarse speed grid keeps the example quick
/// let tuned = tune(&paper, &limits, &[FreeGroup { params: dampers, min: 100.0, max: 2000.0 }])?;
/// assert_eq!(tuned.groups[0].params.len(), 6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn tune(
    platform: &Platform,
    limits: &Limits,
    free: &[FreeGroup],
) -> Result<Tuned, DesignError> {
    tune_with(platform, limits, free, &TuneOptions::default())
}

/// [`tune`] within the budget `options`.
///
/// # Errors
/// As [`tune`].
pub fn tune_with(
    platform: &Platform,
    limits: &Limits,
    free: &[FreeGroup],
    options: &TuneOptions,
) -> Result<Tuned, DesignError> {
    let mut variables = Vec::with_capacity(free.len());
    for (i, g) in free.iter().enumerate() {
        let bad = |reason: String| DesignError::Free {
            group: i + 1,
            reason,
        };
        if g.params.is_empty() {
            return Err(bad("has no parameter".into()));
        }
        if !(g.min.is_finite() && g.max.is_finite() && g.min < g.max) {
            return Err(bad(format!(
                "needs finite min < max, got {} .. {}",
                g.min, g.max
            )));
        }
        let params = g
            .params
            .iter()
            .map(|p| Ok((p.clone(), platform.get(p).map_err(|e| bad(e.to_string()))?)))
            .collect::<Result<Vec<_>, DesignError>>()?;
        // One parameter, one value: it cannot be in two groups (nor twice in one).
        for (k, (p, _)) in params.iter().enumerate() {
            let canonical = platform.canonical(p);
            let earlier = free[..i]
                .iter()
                .position(|h| h.params.iter().any(|q| platform.canonical(q) == canonical));
            if let Some(h) = earlier {
                return Err(bad(format!("`{canonical}` is in free {} already", h + 1)));
            }
            if params[..k]
                .iter()
                .any(|(q, _)| platform.canonical(q) == canonical)
            {
                return Err(bad(format!("`{canonical}` is named twice")));
            }
        }
        let log = g.min > 0.0;
        let start = if log && params.iter().all(|(_, v)| *v > 0.0) {
            (params.iter().map(|(_, v)| v.ln()).sum::<f64>() / params.len() as f64).exp()
        } else {
            params.iter().map(|(_, v)| v).sum::<f64>() / params.len() as f64
        };
        variables.push(Variable {
            params,
            min: g.min,
            max: g.max,
            log,
            start: start.clamp(g.min, g.max),
        });
    }
    let before = check(platform, limits)?;
    let evaluations = AtomicUsize::new(0);
    let seen = Mutex::new(None);
    let search = Search {
        platform,
        variables: &variables,
        limits,
        evaluations: &evaluations,
        budget: options.max_evaluations,
        scales: &scales(&before),
        best: &seen,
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
    // A check failing at the start whose value moves at no vertex of the simplex does not
    // depend on the free parameters (a static sag against dampers): no design within the
    // bounds passes, and the search would spend its whole budget finding that out.
    if let Some(fixed) = unreachable(platform, limits, &variables, &simplex, &evaluations) {
        let spent = evaluations.load(Ordering::Relaxed);
        return finished(
            platform,
            limits,
            &variables,
            &origin,
            before,
            spent,
            Some(fixed),
        );
    }
    let search_failed = |e: argmin::core::Error| DesignError::Search(e.to_string());
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-9)
        .map_err(search_failed)?;
    let best = match Executor::new(search, solver)
        .configure(|state| state.max_iters(options.max_iterations))
        .run()
    {
        Ok(result) => result.state().best_param.clone().unwrap_or(origin),
        // The budget spent: the best design evaluated.
        Err(e) if e.to_string() == BUDGET_SPENT => seen
            .into_inner()
            .ok()
            .flatten()
            .map_or(origin, |(_, units)| units),
        Err(e) => return Err(search_failed(e)),
    };
    let best: Vec<f64> = best.iter().map(|t| t.clamp(0.0, 1.0)).collect();
    let spent = evaluations.load(Ordering::Relaxed);
    finished(platform, limits, &variables, &best, before, spent, None)
}

/// The outcome at the unit coordinates `units`: the model there, its checks, the groups' values.
fn finished(
    platform: &Platform,
    limits: &Limits,
    variables: &[Variable],
    units: &[f64],
    before: CheckReport,
    evaluations: usize,
    unreachable: Option<String>,
) -> Result<Tuned, DesignError> {
    let tuned = design(platform, variables, units)?;
    let after = check(&tuned, limits)?;
    let groups = variables
        .iter()
        .zip(units)
        .map(|(v, t)| TunedGroup {
            params: v.params.iter().map(|(p, _)| p.clone()).collect(),
            before: v.params.iter().map(|(_, value)| *value).collect(),
            after: v.value(*t),
        })
        .collect();
    Ok(Tuned {
        platform: tuned,
        groups,
        before,
        after,
        evaluations,
        unreachable,
    })
}
