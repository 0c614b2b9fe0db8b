//! `roverdyn sweep`: the modal analysis, the ride or the design checks of every variant of a
//! design space, as a CSV (streamed to `--output`, resumable), on every core, optionally one
//! shard of it; `sweep-merge` joins the shards.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use roverdyn_scenario::LoadedModel;
use roverdyn_scenario::sweep::{Design, Sweep, Task, Vary};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DesignName {
    /// The Cartesian product of the --vary ranges.
    Grid,
    /// A Latin hypercube of --samples points in the box of the ranges.
    Lhs,
    /// The first --samples points of a seeded Owen-scrambled Sobol sequence in the box.
    Sobol,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum What {
    /// Undamped frequencies and damping ratios.
    Modal,
    /// The random-road ride (needs --class and --speed): weighted and unweighted r.m.s.
    /// accelerations at the comfort point.
    Comfort,
    /// The design checks of --limits (or the defaults): pass, and each check's value.
    Check,
}

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The TOML model file.
    model: PathBuf,
    /// KEY=FROM:TO:STEP: a model key path as `sensitivity` lists it (`*` for any one segment,
    /// e.g. suspension.*.damping), both ends inclusive. Repeat for more axes.
    #[arg(long = "vary", required = true, allow_hyphen_values = true)]
    vary: Vec<String>,
    /// How the variants fill the box.
    #[arg(long, value_enum, default_value_t = DesignName::Grid)]
    design: DesignName,
    /// Number of points of an lhs or sobol design.
    #[arg(long)]
    samples: Option<u64>,
    /// Seed of an lhs or sobol design (default 1).
    #[arg(long)]
    seed: Option<u64>,
    /// What each variant computes.
    #[arg(long, value_enum, default_value_t = What::Modal)]
    what: What,
    /// ISO 8608 road class A..H (--what comfort).
    #[arg(long)]
    class: Option<String>,
    /// Forward speed [m/s] (--what comfort).
    #[arg(long)]
    speed: Option<f64>,
    /// The limits file (--what check; default: the built-in limits).
    #[arg(long)]
    limits: Option<PathBuf>,
    /// Threads (default: every core; at most 1024).
    #[arg(long)]
    jobs: Option<usize>,
    /// K/N: compute only the variants v with v mod N = K - 1 (1-based K).
    #[arg(long)]
    shard: Option<String>,
    /// Stream the CSV to this file (and print a summary) instead of printing it; rows are
    /// written as they are computed.
    #[arg(long)]
    output: Option<PathBuf>,
    /// Continue an interrupted --output file: keep its complete rows, compute the rest.
    #[arg(long)]
    resume: bool,
}

/// `K/N` → (K, N).
fn parse_shard(text: &str) -> Result<(u64, u64), String> {
    let bad = || format!("--shard: expected K/N with 1 <= K <= N (e.g. 3/16), got `{text}`");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n) = (
        k.trim().parse::<u64>().map_err(|_| bad())?,
        n.trim().parse::<u64>().map_err(|_| bad())?,
    );
    if n == 0 || k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The task of `--what` with its own flags (and no flag of another task).
fn task(args: &SweepArgs) -> Result<Task, String> {
    let comfort_flags = args.class.is_some() || args.speed.is_some();
    match args.what {
        What::Modal | What::Check if comfort_flags => {
            Err("--class and --speed apply to --what comfort".into())
        }
        What::Modal | What::Comfort if args.limits.is_some() => {
            Err("--limits applies to --what check".into())
        }
        What::Modal => Ok(Task::Modal),
        What::Comfort => Ok(Task::Comfort(roverdyn_scenario::ComfortRequest {
            class: args
                .class
                .clone()
                .ok_or("--what comfort needs --class A..H")?,
            speed: args.speed.ok_or("--what comfort needs --speed V (m/s)")?,
            correlation: 0.0,
            point: None,
            body: None,
            frequencies: roverdyn::comfort::DEFAULT_FREQUENCIES,
        })),
        What::Check => crate::load_limits(args.limits.as_deref()).map(Task::Check),
    }
}

pub fn run(args: &SweepArgs) -> Result<String, String> {
    let task = task(args)?;
    let design = match args.design {
        DesignName::Grid => {
            if args.samples.is_some() || args.seed.is_some() {
                return Err("--samples and --seed apply to --design lhs or sobol, not grid".into());
            }
            Design::Grid
        }
        DesignName::Lhs => Design::Lhs {
            samples: args
                .samples
                .ok_or("--design lhs needs --samples N (the number of points)")?,
            seed: args.seed.unwrap_or(1),
        },
        DesignName::Sobol => Design::Sobol {
            samples: args
                .samples
                .ok_or("--design sobol needs --samples N (the number of points)")?,
            seed: args.seed.unwrap_or(1),
        },
    };
    let shard = args.shard.as_deref().map_or(Ok((1, 1)), parse_shard)?;
    let jobs = match args.jobs {
        Some(0) => return Err("--jobs must be at least 1".into()),
        Some(j) if j > roverdyn_scenario::sweep::MAX_JOBS => {
            return Err(format!(
                "--jobs: at most {} threads, got {j}",
                roverdyn_scenario::sweep::MAX_JOBS
            ));
        }
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let axes = args
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    let text = LoadedModel::read(&args.model).map_err(|e| e.to_string())?;
    let sweep = Sweep::new(text, axes, design)
        .and_then(|s| s.with_task(task))
        .map_err(|e| format!("{}: {e}", args.model.display()))?;
    let header = sweep.header();
    match &args.output {
        Some(path) => {
            let cannot =
                |e: std::io::Error| format!("{}: cannot write the CSV: {e}", path.display());
            // In place, block by block (flushed): an interrupted run leaves its complete rows.
            let (file, start, resumed) = if args.resume {
                roverdyn_scenario::sweep::resume(path, &header, shard).map_err(|e| e.to_string())?
            } else {
                let mut file = std::fs::File::create(path).map_err(cannot)?;
                std::io::Write::write_all(&mut file, header.as_bytes()).map_err(cannot)?;
                (file, 0, None)
            };
            let mut writer = std::io::BufWriter::with_capacity(1 << 20, file);
            let todo = sweep.shard_rows(shard, start);
            let bar = crate::progress::bar(todo);
            let (rows, invalid) = sweep
                .run(shard, start, jobs, &mut |text, lines| {
                    use std::io::Write;
                    if let Some(bar) = &bar {
                        bar.inc(lines);
                    }
                    writer
                        .write_all(text.as_bytes())
                        .and_then(|()| writer.flush())
                        .map_err(|e| roverdyn_scenario::ScenarioError::Range {
                            place: path.display().to_string(),
                            message: format!("cannot write the CSV: {e}"),
                        })
                })
                .map_err(|e| e.to_string())?;
            if let Some(bar) = bar {
                bar.finish_and_clear();
            }
            std::io::Write::flush(&mut writer).map_err(cannot)?;
            let from = resumed.map_or_else(String::new, |v| format!(", resumed after variant {v}"));
            Ok(format!(
                "wrote {} ({rows} of {} variants, shard {}/{}{from}; {invalid} invalid)\n",
                path.display(),
                sweep.variants(),
                shard.0,
                shard.1
            ))
        }
        None if args.resume => Err("--resume continues an --output file".into()),
        None => {
            let mut csv = header;
            let bar = crate::progress::bar(sweep.shard_rows(shard, 0));
            sweep
                .run(shard, 0, jobs, &mut |text, lines| {
                    if let Some(bar) = &bar {
                        bar.inc(lines);
                    }
                    csv.push_str(text);
                    Ok(())
                })
                .map_err(|e| e.to_string())?;
            if let Some(bar) = bar {
                bar.finish_and_clear();
            }
            Ok(csv)
        }
    }
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard CSVs (any order).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The number of variants in the whole design (checks that none is missing at the end).
    #[arg(long)]
    variants: Option<u64>,
    /// Write the merged CSV here (and print a summary) instead of printing it.
    #[arg(long)]
    output: Option<PathBuf>,
}

pub fn merge(args: &MergeArgs) -> Result<String, String> {
    let mut inputs: Vec<(String, Box<dyn std::io::BufRead>)> = Vec::new();
    for path in &args.inputs {
        let file = std::fs::File::open(path)
            .map_err(|e| format!("{}: cannot read the file: {e}", path.display()))?;
        inputs.push((
            path.display().to_string(),
            Box::new(std::io::BufReader::new(file)),
        ));
    }
    match &args.output {
        Some(path) => {
            let mut file = crate::output::Stream::create(path)?;
            let n = roverdyn_scenario::sweep::merge(inputs, args.variants, &mut |text| {
                file.write(text)
                    .map_err(|message| roverdyn_scenario::ScenarioError::Range {
                        place: path.display().to_string(),
                        message,
                    })
            })
            .map_err(|e| e.to_string())?;
            file.commit()?;
            Ok(format!(
                "wrote {} ({n} variants from {} files)\n",
                path.display(),
                args.inputs.len()
            ))
        }
        None => {
            let mut csv = String::new();
            roverdyn_scenario::sweep::merge(inputs, args.variants, &mut |text| {
                csv.push_str(text);
                Ok(())
            })
            .map_err(|e| e.to_string())?;
            Ok(csv)
        }
    }
}
