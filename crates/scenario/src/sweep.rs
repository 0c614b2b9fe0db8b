//! `roverdyn sweep`: the modal analysis of every variant of a design space — parameters of the
//! model file varied over ranges, on every core, in shards that independent jobs compute and
//! `sweep-merge` joins, streamed out in variant order.
//!
//! A variant is a value for each `--vary` key; a key is a key path as in `sensitivity`, where
//! `*` stands for any one segment (`suspension.*.damping` sets every suspension's damping to
//! the same value). Designs: `grid`, the Cartesian product of the ranges (both ends
//! inclusive; the last `--vary` runs fastest), and `lhs`, N points of a Latin hypercube in
//! the box: along every axis each of the N equal strata holds exactly one point. The strata
//! are permuted by a keyed bijection of 0..N and each point is jittered inside its stratum by
//! a hash of (seed, axis, variant), so any variant is computed from its index alone: shards
//! need no shared state and memory does not grow with N.
//!
//! Evaluation. Stiffness, damping, tire and unsprung-mass values and the platform's mass and
//! inertias enter M, C and K linearly, so a variant of those is M₀ + Σ Δp ∂M/∂p (and C, K)
//! with the exact derivative matrices written from the model's structure (the ones
//! `sensitivity` uses), assembled once: no TOML, no derivation per variant. Any other key (a
//! position, a tower angle or part) rebuilds the platform from the modified model file, the
//! reference route; so does a value outside its key's range, so that the error row carries
//! the model file's own message. A test compares both routes on random variants.

use std::fmt::Write as _;

use nalgebra::DMatrix;
use roverdyn::prelude::*;

use crate::error::ScenarioError;
use crate::sensitivity::{ModelText, Parameter, closed_form_derivatives};

/// Most variants in one design (10¹²: a guard against a typo in a step, not a memory bound —
/// a sweep streams).
pub const MAX_VARIANTS: u64 = 1_000_000_000_000;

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
        Ok(Self {
            key,
            from,
            to,
            values,
        })
    }
}

/// How the variants fill the box of the `--vary` ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Design {
    /// The Cartesian product of the grids.
    Grid,
    /// A Latin hypercube of `samples` points drawn with `seed`.
    Lhs {
        /// N.
        samples: u64,
        /// The seed.
        seed: u64,
    },
}

/// How a varied key's value becomes the variant's matrices.
#[derive(Debug, Clone)]
enum Route {
    /// M, C, K linear in the value: per matched parameter its value in the file and ∂M, ∂C,
    /// ∂K, and the smallest value the model accepts (`strict`: the value must exceed
    /// `lowest`).
    Linear {
        parts: Vec<(f64, [DMatrix<f64>; 3])>,
        lowest: f64,
        strict: bool,
    },
    /// Rebuild the platform from the model file.
    Rebuild,
}

/// A prepared sweep: the model, the axes with the parameters each key matched, the design.
#[derive(Debug, Clone)]
pub struct Sweep {
    text: ModelText,
    axes: Vec<(Vary, Vec<Parameter>, Route)>,
    design: Design,
    base: LinearSystem,
    variants: u64,
}

/// The result of one variant: ω (ascending) and ζ, or the reason it is not a valid model.
pub type Outcome = Result<(Vec<f64>, Vec<f64>), String>;

/// Whether `key` (with `*` for any one segment) names `parameter`.
fn matches(key: &str, parameter: &str) -> bool {
    let (a, b): (Vec<&str>, Vec<&str>) = (key.split('.').collect(), parameter.split('.').collect());
    a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| *x == "*" || x == y)
}

/// The range a linear key's value must stay in, as the model file checks it: (lowest,
/// strict). `None` for keys that are not linear in M, C and K.
fn linear_range(key: &str) -> Option<(f64, bool)> {
    let last = key.rsplit('.').next()?;
    let body = key.starts_with("body.");
    match last {
        "stiffness" | "tire_stiffness" | "unsprung_mass" => Some((0.0, true)),
        "damping" | "tire_damping" => Some((0.0, false)),
        "mass" | "roll_inertia" | "pitch_inertia" if body => Some((0.0, true)),
        "roll_pitch_product" if body => Some((f64::NEG_INFINITY, false)),
        _ => None,
    }
}

impl Sweep {
    /// Prepares the sweep of `text` over `axes`.
    ///
    /// # Errors
    /// [`ScenarioError::Range`] for a key that matches no parameter of the model, a key given
    /// twice, no axis, an LHS of 0 samples or bounds where FROM = TO is not the only value, or a
    /// design of more than [`MAX_VARIANTS`]; the model's own errors.
    pub fn new(text: ModelText, axes: Vec<Vary>, design: Design) -> Result<Self, ScenarioError> {
        let range = |place: &str, message: String| ScenarioError::Range {
            place: place.into(),
            message,
        };
        if axes.is_empty() {
            return Err(range("--vary", "give at least one KEY=FROM:TO:STEP".into()));
        }
        let platform = text.platform()?;
        let base = platform
            .linear_system()
            .map_err(|e| range("the model", e.to_string()))?;
        let layout = roverdyn::kinematics::Layout::of(&platform);
        let parameters = text.parameters();
        let mut prepared: Vec<(Vary, Vec<Parameter>, Route)> = Vec::with_capacity(axes.len());
        for vary in axes {
            let matched: Vec<Parameter> = parameters
                .iter()
                .filter(|p| matches(&vary.key, &p.key))
                .cloned()
                .collect();
            if matched.is_empty() {
                return Err(range(
                    &format!("--vary {}", vary.key),
                    "matches no parameter of the model (keys as `roverdyn sensitivity` lists them, `*` for any one segment)".into(),
                ));
            }
            for (other, theirs, _) in &prepared {
                if let Some(p) = matched.iter().find(|p| theirs.contains(p)) {
                    return Err(range(
                        &format!("--vary {}", vary.key),
                        format!("`{}` is also varied by `{}`", p.key, other.key),
                    ));
                }
            }
            let linear = matched
                .iter()
                .map(|p| {
                    let range = linear_range(&p.key)?;
                    Some((range, (p.value, closed_form_derivatives(&layout, p)?)))
                })
                .collect::<Option<Vec<_>>>();
            let route = match linear {
                // One key, one rule: the matched parameters share their last segment.
                Some(parts) => Route::Linear {
                    lowest: parts[0].0.0,
                    strict: parts[0].0.1,
                    parts: parts.into_iter().map(|(_, part)| part).collect(),
                },
                None => Route::Rebuild,
            };
            prepared.push((vary, matched, route));
        }
        let variants = match design {
            Design::Grid => prepared.iter().try_fold(1u64, |total, (v, _, _)| {
                total
                    .checked_mul(v.values.len() as u64)
                    .filter(|t| *t <= MAX_VARIANTS)
            }),
            Design::Lhs { samples, .. } => Some(samples).filter(|s| *s <= MAX_VARIANTS),
        }
        .ok_or_else(|| {
            range(
                "--vary",
                format!("the design has more than {MAX_VARIANTS} variants"),
            )
        })?;
        if variants == 0 {
            return Err(range("--samples", "must be at least 1".into()));
        }
        Ok(Self {
            text,
            axes: prepared,
            design,
            base,
            variants,
        })
    }

    /// Whether every axis takes the fast route (M, C, K assembled from the derivative
    /// matrices) for values inside its key's range.
    #[must_use]
    pub fn is_fast(&self) -> bool {
        self.axes
            .iter()
            .all(|(_, _, route)| matches!(route, Route::Linear { .. }))
    }

    /// The number of variants in the whole design.
    #[must_use]
    pub fn variants(&self) -> u64 {
        self.variants
    }

    /// The model's number of coordinates (ω and ζ columns).
    #[must_use]
    pub fn dof(&self) -> usize {
        self.base.dof()
    }

    /// The keys as written, in `--vary` order.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.axes.iter().map(|(v, _, _)| v.key.as_str())
    }

    /// The values of variant `v` (< [`Sweep::variants`]), one per axis.
    #[must_use]
    pub fn values(&self, v: u64) -> Vec<f64> {
        match self.design {
            Design::Grid => {
                let mut rest = v;
                let mut out = vec![0.0; self.axes.len()];
                for (slot, (vary, _, _)) in out.iter_mut().zip(&self.axes).rev() {
                    let len = vary.values.len() as u64;
                    *slot = vary.values[(rest % len) as usize];
                    rest /= len;
                }
                out
            }
            Design::Lhs { samples, seed } => self
                .axes
                .iter()
                .enumerate()
                .map(|(axis, (vary, _, _))| {
                    let key = mix(seed ^ mix(axis as u64 + 1));
                    let stratum = permute(v, samples, key);
                    let jitter = unit(mix(key ^ mix(v.wrapping_add(0x5bd1_e995))));
                    let fraction = (stratum as f64 + jitter) / samples as f64;
                    vary.from + (vary.to - vary.from) * fraction
                })
                .collect(),
        }
    }

    /// The modal analysis of the variant with `values` (one per axis).
    pub fn evaluate(&self, values: &[f64]) -> Outcome {
        match self.fast_system(values) {
            Some(Ok(system)) => crate::map::frequencies(&system),
            _ => self.evaluate_rebuilt(values),
        }
    }

    /// The reference route: the model file with the values written in, parsed and derived.
    pub fn evaluate_rebuilt(&self, values: &[f64]) -> Outcome {
        let mut text = self.text.clone();
        for ((_, parameters, _), value) in self.axes.iter().zip(values) {
            for p in parameters {
                text = text.with(p, *value);
            }
        }
        let platform = text.platform().map_err(|e| e.to_string())?;
        let system = platform.linear_system().map_err(|e| e.to_string())?;
        crate::map::frequencies(&system)
    }

    /// M, C, K of the variant from the prepared derivatives; `None` if an axis needs the
    /// rebuild (not linear, or a value outside its key's range).
    fn fast_system(&self, values: &[f64]) -> Option<Result<LinearSystem, String>> {
        let (mut m, mut c, mut k) = (
            self.base.mass().clone(),
            self.base.damping().clone(),
            self.base.stiffness().clone(),
        );
        for ((_, _, route), value) in self.axes.iter().zip(values) {
            let Route::Linear {
                parts,
                lowest,
                strict,
            } = route
            else {
                return None;
            };
            let inside = if *strict {
                *value > *lowest
            } else {
                *value >= *lowest
            };
            if !value.is_finite() || !inside {
                return None;
            }
            // Each matched parameter moves from its own value in the file to `value`.
            for (start, [dm, dc, dk]) in parts {
                let delta = value - start;
                for (target, d) in [(&mut m, dm), (&mut c, dc), (&mut k, dk)] {
                    for (t, x) in target.iter_mut().zip(d.iter()) {
                        *t += delta * x;
                    }
                }
            }
        }
        Some(
            LinearSystem::new(
                m,
                c,
                k,
                self.base.road_displacement_input().clone(),
                self.base.road_velocity_input().clone(),
                self.base.gravity_load().clone(),
            )
            .map_err(|e| e.to_string()),
        )
    }

    /// The CSV header: `variant`, the keys, `omega_1…omega_n`, `zeta_1…zeta_n`, `error`.
    #[must_use]
    pub fn header(&self) -> String {
        let mut out = String::from("variant");
        for key in self.keys() {
            out.push(',');
            out.push_str(&quote(key));
        }
        let n = self.dof();
        for j in 1..=n {
            let _ = write!(out, ",omega_{j}");
        }
        for j in 1..=n {
            let _ = write!(out, ",zeta_{j}");
        }
        out.push_str(",error\n");
        out
    }

    /// One CSV row: the variant, its values, ω and ζ (empty for an invalid variant) and the
    /// error (empty for a valid one).
    pub fn row(
        &self,
        out: &mut String,
        buffer: &mut zmij::Buffer,
        v: u64,
        values: &[f64],
        outcome: &Outcome,
    ) {
        let _ = write!(out, "{v}");
        for value in values {
            out.push(',');
            crate::numbers::push(out, buffer, *value);
        }
        match outcome {
            Ok((omega, zeta)) => {
                for value in omega.iter().chain(zeta) {
                    out.push(',');
                    crate::numbers::push(out, buffer, *value);
                }
                out.push_str(",\n");
            }
            Err(message) => {
                for _ in 0..2 * self.dof() {
                    out.push(',');
                }
                out.push(',');
                out.push_str(&quote(message));
                out.push('\n');
            }
        }
    }

    /// Computes the variants v < [`Sweep::variants`] with v mod `count` = `index` − 1 (shard
    /// `index` of `count`, 1-based), from `start` on, on `jobs` threads, and hands the CSV text
    /// to `sink` block by block in variant order. Returns (rows, invalid rows).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] for a shard outside 1..=count; `sink`'s error.
    pub fn run(
        &self,
        shard: (u64, u64),
        start: u64,
        jobs: usize,
        sink: &mut dyn FnMut(&str) -> Result<(), ScenarioError>,
    ) -> Result<(u64, u64), ScenarioError> {
        let (index, count) = shard;
        if count == 0 || index == 0 || index > count {
            return Err(ScenarioError::Range {
                place: "--shard".into(),
                message: format!("expected K/N with 1 <= K <= N, got {index}/{count}"),
            });
        }
        let jobs = jobs.max(1);
        // The shard's variants from `start` on: index − 1, index − 1 + count, …
        let first = {
            let offset = (index - 1) % count;
            if start <= offset {
                offset
            } else {
                offset + (start - offset).div_ceil(count) * count
            }
        };
        let (mut rows, mut invalid) = (0u64, 0u64);
        let block = 256 * jobs as u64;
        let mut next = first;
        while next < self.variants {
            let ids: Vec<u64> = (0..block)
                .map(|k| next + k * count)
                .take_while(|v| *v < self.variants)
                .collect();
            next = ids.last().map_or(self.variants, |v| v + count);
            let per_thread = ids.len().div_ceil(jobs).max(1);
            let parts: Vec<(String, u64)> = std::thread::scope(|scope| {
                let handles: Vec<_> = ids
                    .chunks(per_thread)
                    .map(|part| {
                        scope.spawn(move || {
                            let mut text =
                                String::with_capacity(part.len() * 40 * (1 + self.dof()));
                            let mut buffer = zmij::Buffer::new();
                            let mut bad = 0;
                            for &v in part {
                                let values = self.values(v);
                                let outcome = self.evaluate(&values);
                                bad += u64::from(outcome.is_err());
                                self.row(&mut text, &mut buffer, v, &values, &outcome);
                            }
                            (text, bad)
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().unwrap_or_else(|_| (String::new(), 0)))
                    .collect()
            });
            for (text, bad) in parts {
                sink(&text)?;
                invalid += bad;
            }
            rows += ids.len() as u64;
        }
        Ok((rows, invalid))
    }
}

/// Merges shard CSVs of one design (each sorted by `variant`, as `sweep` writes them) into one,
/// streaming: the headers must be equal, and the variants together must be 0, 1, …, N − 1
/// with none repeated (N = `variants` when given, else one past the largest). Hands the text
/// to `sink`; returns N.
///
/// # Errors
/// [`ScenarioError::Range`] naming the file and line of a different header, a row without a
/// variant number, a file out of order, a repeated or a missing variant; a read error.
pub fn merge(
    inputs: Vec<(String, Box<dyn std::io::BufRead>)>,
    variants: Option<u64>,
    sink: &mut dyn FnMut(&str) -> Result<(), ScenarioError>,
) -> Result<u64, ScenarioError> {
    struct Input {
        name: String,
        lines: std::io::Lines<Box<dyn std::io::BufRead>>,
        line: usize,
        head: Option<(u64, String)>,
    }
    let error = |place: String, message: String| ScenarioError::Range { place, message };
    let advance = |input: &mut Input| -> Result<(), ScenarioError> {
        let previous = input.head.as_ref().map(|(v, _)| *v);
        input.head = match input.lines.next() {
            None => None,
            Some(line) => {
                let line = line.map_err(|e| error(input.name.clone(), e.to_string()))?;
                input.line += 1;
                let variant = line
                    .split(',')
                    .next()
                    .and_then(|v| v.parse::<u64>().ok())
                    .ok_or_else(|| {
                        error(
                            format!("{} line {}", input.name, input.line),
                            "the row does not start with a variant number".into(),
                        )
                    })?;
                if previous.is_some_and(|p| variant <= p) {
                    return Err(error(
                        format!("{} line {}", input.name, input.line),
                        format!(
                            "variant {variant} after {}: the file is not sorted (or repeats a variant)",
                            previous.unwrap_or(0)
                        ),
                    ));
                }
                Some((variant, line))
            }
        };
        Ok(())
    };
    if inputs.is_empty() {
        return Err(error("sweep-merge".into(), "give at least one CSV".into()));
    }
    let mut open = Vec::with_capacity(inputs.len());
    let mut header: Option<(String, String)> = None;
    for (name, reader) in inputs {
        let mut lines = std::io::BufRead::lines(reader);
        let first = lines
            .next()
            .transpose()
            .map_err(|e| error(name.clone(), e.to_string()))?
            .ok_or_else(|| error(name.clone(), "the file is empty (no header)".into()))?;
        match &header {
            None => header = Some((name.clone(), first)),
            Some((first_name, h)) if *h != first => {
                return Err(error(
                    format!("{name} line 1"),
                    format!(
                        "the header differs from {first_name}'s: not a shard of the same sweep"
                    ),
                ));
            }
            Some(_) => {}
        }
        let mut input = Input {
            name,
            lines,
            line: 1,
            head: None,
        };
        advance(&mut input)?;
        open.push(input);
    }
    let (_, header) = header.unwrap_or_default();
    sink(&format!("{header}\n"))?;
    let mut expected = 0u64;
    let mut block = String::new();
    // The input whose next variant is smallest (a handful of shards: a scan is enough).
    while let Some(k) = (0..open.len())
        .filter(|&k| open[k].head.is_some())
        .min_by_key(|&k| open[k].head.as_ref().map(|(v, _)| *v))
    {
        let (variant, line) = open[k].head.take().unwrap_or_default();
        if variant != expected {
            let message = if variant < expected {
                format!("variant {variant} appears in more than one file")
            } else {
                format!("variant {expected} is missing (the next one is {variant})")
            };
            return Err(error(
                format!("{} line {}", open[k].name, open[k].line),
                message,
            ));
        }
        block.push_str(&line);
        block.push('\n');
        if block.len() > 1 << 20 {
            sink(&block)?;
            block.clear();
        }
        expected += 1;
        advance(&mut open[k])?;
    }
    sink(&block)?;
    if let Some(n) = variants {
        if expected != n {
            return Err(error(
                "sweep-merge".into(),
                format!(
                    "{expected} variants merged, the design has {n}: variants {expected}.. are missing"
                ),
            ));
        }
    }
    Ok(expected)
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

/// The SplitMix64 finalizer: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in [0, 1) from 53 bits of `bits`.
fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// A keyed bijection of 0..n: a four-round Feistel network on the smallest even number of
/// bits that covers n, walked until the image falls below n (it is a bijection of the
/// 2^bits domain, so the walk ends, and restricted this way it permutes 0..n).
fn permute(v: u64, n: u64, key: u64) -> u64 {
    if n <= 1 {
        return 0;
    }
    let bits = (64 - (n - 1).leading_zeros()).max(2).div_ceil(2) * 2;
    let half = bits / 2;
    let mask = (1u64 << half) - 1;
    let mut x = v;
    loop {
        let (mut left, mut right) = (x >> half, x & mask);
        for round in 0..4u64 {
            let f = mix(right ^ key.rotate_left(16 * round as u32) ^ round) & mask;
            (left, right) = (right, left ^ f);
        }
        x = (left << half) | right;
        if x < n {
            return x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_match_by_segments_with_wildcards() {
        assert!(matches("suspension.*.damping", "suspension.3.damping"));
        assert!(matches("suspension.w1.damping", "suspension.w1.damping"));
        assert!(!matches(
            "suspension.*.damping",
            "suspension.3.tire_damping"
        ));
        assert!(!matches("suspension.*", "suspension.3.damping"));
        assert!(matches("*.mass", "body.mass"));
    }

    #[test]
    fn the_feistel_walk_permutes_every_size() {
        for n in [1u64, 2, 3, 4, 5, 17, 64, 100, 1000, 4097] {
            let mut seen = vec![false; n as usize];
            for v in 0..n {
                let p = permute(v, n, 0xdead_beef);
                assert!(p < n && !seen[p as usize], "n {n}: {v} -> {p}");
                seen[p as usize] = true;
            }
        }
    }

    #[test]
    fn quoting_keeps_commas_and_quotes() {
        assert_eq!(quote("plain"), "plain");
        assert_eq!(quote("a, b"), "\"a, b\"");
        assert_eq!(quote("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
