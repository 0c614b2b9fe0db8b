//! A user of the scenario crate: `roverdyn simulate --scenario examples/resonance.toml` from
//! Rust — the file read, a flag merged over it, the road built, and the run streamed block by
//! block into the same CSV the command writes (byte for byte; here to
//! `resonance-from-rust.csv` beside the scenario). Run: `cargo run --example scenario`.

use std::io::Write;
use std::path::Path;

use roverdyn_scenario::{Overrides, Scenario, ScenarioFile};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/resonance.toml");
    let file = ScenarioFile::from_toml_file(&path)?;
    // As `--output …` on the command line: a flag wins over the file's `output`.
    let flags = Overrides {
        output: Some(path.with_file_name("resonance-from-rust.csv")),
        ..Overrides::default()
    };
    let mut warnings = Vec::new();
    let scenario = Scenario::resolve(&file, Some(&path), &flags, &mut warnings)?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let csv = scenario.csv();
    let out = scenario
        .output
        .as_ref()
        .ok_or("the scenario names no output")?;
    let mut writer = std::io::BufWriter::new(std::fs::File::create(out)?);
    let run = csv.stream(
        scenario.road.as_ref(),
        &scenario.options,
        scenario.slewing().as_ref(),
        &mut |text| writer.write_all(text.as_bytes()).map_err(|e| e.to_string()),
        &mut |_, _| {},
    )?;
    writer.flush()?;
    println!(
        "wrote {} ({} samples, t = 0..{} s): {}",
        out.display(),
        run.samples,
        run.last_t,
        scenario.title()
    );
    Ok(())
}
