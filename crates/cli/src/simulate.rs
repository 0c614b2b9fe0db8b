//! `roverdyn simulate`: the flags (roverdyn-scenario's [`Overrides`]) over the scenario file →
//! the run → CSV, plot, summary. The schema, the merge and the road live in roverdyn-scenario.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use roverdyn::response::ResponseError;
use roverdyn_scenario::{Overrides, Scenario, ScenarioFile};

use roverdyn_scenario::figures as plot;

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// A scenario TOML file with [simulation] and [excitation] tables; flags override it.
    #[arg(long)]
    scenario: Option<PathBuf>,
    #[command(flatten)]
    flags: Overrides,
}

pub fn run(args: &SimulateArgs, warnings: &mut Vec<String>) -> Result<String, String> {
    let file = match &args.scenario {
        Some(path) => ScenarioFile::from_toml_file(path).map_err(|e| e.to_string())?,
        None => ScenarioFile::default(),
    };
    let scenario = Scenario::resolve(&file, args.scenario.as_deref(), &args.flags, warnings)
        .map_err(|e| e.to_string())?;
    if let Some(p) = &scenario.plot {
        plot::check_extension(p).map_err(|e| format!("--plot {}: {e}", p.display()))?;
    }
    // An output that is one of the run's inputs is refused before anything is written.
    let mut inputs = vec![(scenario.model.as_path(), "model file")];
    if let Some(path) = &args.scenario {
        inputs.push((path.as_path(), "scenario file"));
    }
    if let roverdyn_scenario::RoadSpec::Profile { path, .. } = &scenario.road_spec {
        inputs.push((path.as_path(), "road profile"));
    }
    for (flag, path) in [("--output", &scenario.output), ("--plot", &scenario.plot)] {
        if let Some(path) = path {
            crate::output::refuse_inputs(path, flag, &inputs)?;
        }
    }
    warnings.extend(scenario.warnings());
    let csv = scenario.csv();
    let method = scenario.options.method.as_str();
    let slewing = scenario.slewing();
    let samples = scenario.options.samples().max(0.0);
    let q_st: Vec<f64> = scenario
        .system
        .static_equilibrium()
        .iter()
        .copied()
        .collect();
    let inputs = scenario.system.road_displacement_input().ncols();
    // The figure keeps only the envelopes it draws, whatever the run's length.
    let mut figure = scenario.plot.as_ref().map(|_| {
        plot::TimeHistoryData::new(
            &scenario.layout,
            scenario.absolute.then_some(q_st.as_slice()),
            inputs,
            samples as usize,
        )
        .with_manoeuvre(scenario.manoeuvre.as_ref(), samples as usize)
    });
    let figure_bytes = |figure: &plot::TimeHistoryData| -> Result<Option<Vec<u8>>, String> {
        let Some(path) = &scenario.plot else {
            return Ok(None);
        };
        let subtitle = format!(
            "{}; {}; method {method}",
            scenario.start(),
            if scenario.absolute {
                "absolute (static equilibrium included)"
            } else {
                "relative to static equilibrium"
            },
        );
        let title = format!(
            "{} — {}",
            plot::case_name(&scenario.model),
            scenario.title()
        );
        let svg = figure.svg(&scenario.platform, title, subtitle);
        plot::encode(path, &svg)
            .map(Some)
            .map_err(|e| format!("--plot {}: {e}", path.display()))
    };
    // A CSV to a file streams: memory stays that of one block (and the figure's envelopes).
    if let Some(path) = &scenario.output {
        if let Some(p) = scenario
            .plot
            .as_ref()
            .filter(|p| crate::output::same_output(path, p))
        {
            return Err(crate::output::one_file(p, "CSV", "plot"));
        }
        let mut file = crate::output::Stream::create(path)?;
        // What the contacts and stops did, gathered block by block.
        let mut log = scenario
            .options
            .contacts
            .as_ref()
            .map(roverdyn_scenario::ContactLog::new);
        let run = csv
            .stream(
                scenario.road.as_ref(),
                &scenario.options,
                slewing.as_ref(),
                &mut |text| file.write(text),
                &mut |block, from| {
                    if let Some(f) = figure.as_mut() {
                        f.add(block, from);
                    }
                    if let Some(log) = log.as_mut() {
                        log.add(block, from);
                    }
                },
            )
            .map_err(|e| e.to_string())?;
        let mut files = crate::output::Outputs::default();
        let mut summary = format!(
            "wrote {} ({} samples, t = 0..{} s, method {method}, {} evaluations)\n",
            path.display(),
            run.samples,
            run.last_t,
            run.evaluations
        );
        if let Some(log) = log {
            let _ = writeln!(summary, "{}", log.finished().summary());
        }
        if let (Some(p), Some(f)) = (&scenario.plot, &figure) {
            if let Some(bytes) = figure_bytes(f)? {
                files.add(p, bytes, "plot");
                let _ = writeln!(summary, "wrote {}", p.display());
            }
        }
        files.add_stream(file);
        files.commit()?;
        return Ok(summary);
    }
    // The CSV goes to stdout whole: refused before the run when it would not fit.
    let budget = roverdyn::response::MEMORY_BUDGET_BYTES;
    if let Some(bytes) = csv.whole_bytes(&scenario.options, slewing.is_some()) {
        if bytes > budget {
            let e = ResponseError::TooManySamples {
                samples,
                bytes,
                budget,
            };
            return Err(format!(
                "{e}; or write the CSV with --output FILE, which streams it"
            ));
        }
    }
    let response = scenario.simulate().map_err(|e| match e {
        // Kept whole (CSV on stdout): say how to run it with bounded memory.
        ResponseError::TooManySamples { .. } => {
            format!("{e}; or write the CSV with --output FILE, which streams it")
        }
        _ => e.to_string(),
    })?;
    let text = csv
        .whole(&response, slewing.as_ref())
        .map_err(|e| e.to_string())?;
    let mut files = crate::output::Outputs::default();
    if let (Some(path), Some(f)) = (&scenario.plot, figure.as_mut()) {
        f.add(&response, 0);
        if let Some(bytes) = figure_bytes(f)? {
            files.add(path, bytes, "plot");
        }
    }
    files.commit()?;
    Ok(text)
}
