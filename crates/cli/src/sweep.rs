//! `roverdyn sweep`: the modal analysis, the ride or the design checks of every variant of a
//! design space, as a CSV (streamed to `--output` with its description beside it, resumable,
//! or to stdout), on every core, optionally one shard of it; `sweep-merge` joins the shards.

use std::io::Write;
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use roverdyn_scenario::LoadedModel;
use roverdyn_scenario::sweep::{self, Sweep, Task, Vary};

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
    /// written as they are computed, and the sweep's description beside it (FILE.meta).
    #[arg(long)]
    output: Option<PathBuf>,
    /// Continue an interrupted --output file of this same sweep (checked against FILE.meta
    /// and row by row): keep its complete rows, compute the rest.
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
    let what = match args.what {
        What::Modal => sweep::What::Modal,
        What::Comfort => sweep::What::Comfort,
        What::Check => sweep::What::Check,
    };
    let limits = args
        .limits
        .as_deref()
        .map(|path| crate::load_limits(Some(path)));
    sweep::task(what, args.class.clone(), args.speed, limits)
}

/// Runs the sweep: rows to `--output` (in place, block by block, with the sweep's description
/// beside it), else to `stdout` as they are computed when the caller streams (the binary),
/// else into the returned text (`invoke`, the Python bindings).
pub fn run(args: &SweepArgs, stdout: Option<&mut (dyn Write + Send)>) -> Result<String, String> {
    let task = task(args)?;
    let kind = match args.design {
        DesignName::Grid => sweep::DesignKind::Grid,
        DesignName::Lhs => sweep::DesignKind::Lhs,
        DesignName::Sobol => sweep::DesignKind::Sobol,
    };
    let design = sweep::design(kind, args.samples, args.seed)?;
    let shard = args.shard.as_deref().map_or(Ok((1, 1)), parse_shard)?;
    let jobs = sweep::jobs(args.jobs)?;
    if args.resume && args.output.is_none() {
        return Err("--resume continues an --output file".into());
    }
    let axes = args
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    if let Some(path) = &args.output {
        // The CSV is written in place and its description beside it: neither may be a file
        // the run reads.
        let mut inputs = vec![(args.model.as_path(), "model file")];
        if let Some(limits) = &args.limits {
            inputs.push((limits.as_path(), "limits file"));
        }
        crate::output::refuse_inputs(path, "--output", &inputs)?;
        if crate::output::is_regular(path) {
            let meta = roverdyn_scenario::sweep::meta_path(path);
            crate::output::refuse_inputs(&meta, "--output's description", &inputs)?;
        }
    }
    let text = LoadedModel::read(&args.model).map_err(|e| e.to_string())?;
    let sweep = Sweep::new(text, axes, design)
        .and_then(|s| s.with_task(task))
        .map_err(|e| format!("{}: {e}", args.model.display()))?;
    let header = sweep.header();
    match &args.output {
        Some(path) => to_file(&sweep, path, args.resume, shard, jobs),
        None => {
            // Rows streaming to a terminal would tear through a bar drawn on the same screen.
            let on_screen =
                stdout.is_some() && std::io::IsTerminal::is_terminal(&std::io::stdout());
            let bar = if on_screen {
                None
            } else {
                crate::progress::bar(sweep.shard_rows(shard, 0))
            };
            let mut csv = String::new();
            // The header goes out with the first block, so that an error before any row (a
            // thread pool that cannot start) leaves stdout empty.
            let mut header = Some(header);
            let mut closed = false;
            let mut stdout = stdout;
            let outcome = sweep.run(shard, 0, jobs, &mut |text, lines| {
                if let Some(bar) = &bar {
                    bar.inc(lines);
                }
                let Some(out) = stdout.as_deref_mut() else {
                    csv.push_str(header.take().as_deref().unwrap_or_default());
                    csv.push_str(text);
                    return Ok(());
                };
                let head = header.take().unwrap_or_default();
                out.write_all(head.as_bytes())
                    .and_then(|()| out.write_all(text.as_bytes()))
                    .and_then(|()| out.flush())
                    .map_err(|e| {
                        closed = e.kind() == std::io::ErrorKind::BrokenPipe;
                        roverdyn_scenario::ScenarioError::Range {
                            place: "stdout".into(),
                            message: format!("cannot write the CSV: {e}"),
                        }
                    })
            });
            if let Some(bar) = bar {
                bar.finish_and_clear();
            }
            match outcome {
                // A reader that went away (`roverdyn sweep … | head`) ends the run quietly.
                Err(_) if closed => return Ok(String::new()),
                Err(e) => return Err(e.to_string()),
                Ok(_) => {}
            }
            let head = header.take().unwrap_or_default();
            match stdout {
                Some(out) => {
                    // No rows (a shard past the design's end): the header alone.
                    match out.write_all(head.as_bytes()).and_then(|()| out.flush()) {
                        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                        Err(e) => return Err(format!("stdout: cannot write the CSV: {e}")),
                        Ok(()) => {}
                    }
                    Ok(String::new())
                }
                None => {
                    csv.insert_str(0, &head);
                    Ok(csv)
                }
            }
        }
    }
}

/// The sweep's rows to the `--output` file `path`, in place, block by block (flushed): an
/// interrupted run leaves its complete rows, which `--resume` continues. A regular file gets
/// the sweep's description beside it (`OUTPUT.meta`), written before the header.
fn to_file(
    sweep: &Sweep,
    path: &std::path::Path,
    resume: bool,
    shard: (u64, u64),
    jobs: usize,
) -> Result<String, String> {
    let cannot = |e: std::io::Error| format!("{}: cannot write the CSV: {e}", path.display());
    let regular = crate::output::is_regular(path);
    let (mut file, start, resumed, fresh) = if resume {
        if !regular {
            return Err(format!(
                "{}: --resume continues a regular file, not a device or pipe",
                path.display()
            ));
        }
        let r = roverdyn_scenario::sweep::resume(path, sweep, shard).map_err(|e| e.to_string())?;
        (r.file, r.next, r.last, r.fresh)
    } else {
        // Emptied first, so that the file never holds another sweep's rows under this
        // sweep's description.
        (std::fs::File::create(path).map_err(cannot)?, 0, None, true)
    };
    if fresh {
        if regular {
            let meta = roverdyn_scenario::sweep::meta_path(path);
            let mut files = crate::output::Outputs::default();
            files.add(
                &meta,
                sweep.meta(shard).to_toml().into_bytes(),
                "sweep's description",
            );
            files.commit()?;
        }
        file.write_all(sweep.header().as_bytes()).map_err(cannot)?;
    }
    let mut writer = std::io::BufWriter::with_capacity(1 << 20, file);
    let todo = sweep.shard_rows(shard, start);
    let bar = crate::progress::bar(todo);
    let (rows, invalid) = sweep
        .run(shard, start, jobs, &mut |text, lines| {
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
    writer.flush().map_err(cannot)?;
    let from = resumed.map_or_else(String::new, |v| format!(", resumed after variant {v}"));
    Ok(format!(
        "wrote {} ({rows} of {} variants, shard {}/{}{from}; {invalid} invalid)\n",
        path.display(),
        sweep.variants(),
        shard.0,
        shard.1
    ))
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard CSVs (any order), each with its description beside it (FILE.meta).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The number of variants in the whole design (optional: the descriptions give it; must
    /// match them).
    #[arg(long)]
    variants: Option<u64>,
    /// Write the merged CSV here (and print a summary) instead of printing it.
    #[arg(long)]
    output: Option<PathBuf>,
}

pub fn merge(args: &MergeArgs) -> Result<String, String> {
    use roverdyn_scenario::sweep::{MergeInput, SweepMeta, meta_path};
    let mut inputs = Vec::with_capacity(args.inputs.len());
    let mut read = Vec::with_capacity(2 * args.inputs.len());
    for path in &args.inputs {
        read.push((path.as_path(), "shard"));
    }
    let metas: Vec<_> = args.inputs.iter().map(|p| meta_path(p)).collect();
    for meta in &metas {
        read.push((meta.as_path(), "shard's description"));
    }
    if let Some(output) = &args.output {
        crate::output::refuse_inputs(output, "--output", &read)?;
        if crate::output::is_regular(output) {
            crate::output::refuse_inputs(&meta_path(output), "--output's description", &read)?;
        }
    }
    for (path, meta) in args.inputs.iter().zip(&metas) {
        let file = std::fs::File::open(path)
            .map_err(|e| format!("{}: cannot read the file: {e}", path.display()))?;
        let name = path.display().to_string();
        if !meta.exists() {
            return Err(format!(
                "{name}: no {} beside it, so nothing tells which sweep the rows are of (`sweep --output` writes it)",
                meta.display()
            ));
        }
        let meta = SweepMeta::read(meta).map_err(|e| e.to_string())?;
        inputs.push(MergeInput {
            name,
            rows: Box::new(std::io::BufReader::with_capacity(1 << 16, file)),
            meta,
        });
    }
    match &args.output {
        Some(path) => {
            let mut file = crate::output::Stream::create(path)?;
            let merged = roverdyn_scenario::sweep::merge(inputs, args.variants, &mut |text| {
                file.write(text)
                    .map_err(|message| roverdyn_scenario::ScenarioError::Range {
                        place: path.display().to_string(),
                        message,
                    })
            })
            .map_err(|e| e.to_string())?;
            // The merged file is the whole sweep's: its description says shard 1/1. Written
            // first, removed again if the CSV cannot be put in place.
            let meta = crate::output::is_regular(path).then(|| meta_path(path));
            if let Some(meta) = &meta {
                let mut files = crate::output::Outputs::default();
                files.add(meta, merged.to_toml().into_bytes(), "sweep's description");
                files.commit()?;
            }
            if let Err(e) = file.commit() {
                if let Some(meta) = &meta {
                    let _ = std::fs::remove_file(meta);
                }
                return Err(e);
            }
            Ok(format!(
                "wrote {} ({} variants from {} files)\n",
                path.display(),
                merged.variants,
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
