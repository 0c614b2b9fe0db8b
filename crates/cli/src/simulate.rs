//! `roverdyn simulate`: the flags (roverdyn-scenario's [`Overrides`]) over the scenario file →
//! the run → CSV, plot, summary. The schema, the merge and the road live in roverdyn-scenario.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use roverdyn::response::ResponseError;
use roverdyn_scenario::{Overrides, Scenario, ScenarioFile, SimulateCsv};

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
    warnings.extend(scenario.newmark_warning());
    let csv = SimulateCsv {
        platform: &scenario.platform,
        layout: &scenario.layout,
        system: &scenario.system,
        absolute: scenario.absolute,
        energy: scenario.energy,
        point: scenario.point,
    };
    let method = scenario.options.method.as_str();
    // A CSV to a file without a figure streams: memory stays that of one block.
    if let (Some(path), None, None) = (&scenario.output, &scenario.plot, &scenario.slew) {
        let mut file = crate::output::Stream::create(path)?;
        let run = csv
            .stream(scenario.road.as_ref(), &scenario.options, &mut |text| {
                file.write(text)
            })
            .map_err(|e| e.to_string())?;
        file.commit()?;
        return Ok(format!(
            "wrote {} ({} samples, t = 0..{} s, method {method}, {} evaluations)\n",
            path.display(),
            run.samples,
            run.last_t,
            run.evaluations
        ));
    }
    let slewing = scenario.slewing();
    let response = scenario.simulate().map_err(|e| match e {
        // Kept whole (CSV on stdout, a figure): say how to run it with bounded memory.
        ResponseError::TooManySamples { .. } if slewing.is_none() => {
            format!("{e}; or write the CSV with --output FILE and no --plot, which streams it")
        }
        _ => e.to_string(),
    })?;
    let text = csv
        .whole(&response, slewing.as_ref())
        .map_err(|e| e.to_string())?;
    let mut summary = String::new();
    let mut files = crate::output::Outputs::default();
    if let Some(path) = &scenario.plot {
        let q_st: Vec<f64> = scenario
            .system
            .static_equilibrium()
            .iter()
            .copied()
            .collect();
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
        let svg = plot::time_history(
            &response,
            &scenario.layout,
            &scenario.platform,
            scenario.absolute.then_some(q_st.as_slice()),
            title,
            subtitle,
        );
        let bytes =
            plot::encode(path, &svg).map_err(|e| format!("--plot {}: {e}", path.display()))?;
        files.add(path, bytes, "plot");
    }
    match &scenario.output {
        Some(path) => {
            files.add(path, text.into_bytes(), "CSV");
            files.commit()?;
            let _ = writeln!(
                summary,
                "wrote {} ({} samples, t = 0..{} s, method {method}, {} evaluations)",
                path.display(),
                response.len(),
                response.t[response.len() - 1],
                response.evaluations
            );
            if let Some(p) = &scenario.plot {
                let _ = writeln!(summary, "wrote {}", p.display());
            }
            Ok(summary)
        }
        None => {
            files.commit()?;
            Ok(text)
        }
    }
}
