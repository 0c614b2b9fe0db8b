//! `cargo xtask <task>`: project automation (rust-analyzer style, one small binary).
//!
//! - `validate`: roverdyn against the paper's printed values, independent routes against each
//!   other, and the errata of the printed formulas; exit 1 when a check fails.
//! - `ci`: what `.ci/run` runs (fmt, clippy, tests, validate, docs), via `$CARGO`.
//! - `report-screenshot`: `roverdyn report` rendered in headless Chromium, checked not blank and
//!   free of console errors (Chromium installed by `scripts/install-chromium.sh` if missing)
//! - `fuzz [--cases N] [--seed S] [--jobs J]`: a long fuzzing campaign of the CLI
//!   (`tests/fuzz.rs` in release mode): J processes of N/J inputs each, seeds S, S+1, …

mod comfort;
mod contact;
mod design;
mod driving;
mod figures;
mod manoeuvres;
mod multibody;
mod payloads;
mod roads;
mod screenshot;
mod validate;

use std::path::PathBuf;
use std::process::{Command, ExitCode};

fn main() -> ExitCode {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        Some("validate") => validate::run(&root()),
        Some("ci") => ci(),
        Some("fuzz") => fuzz(&std::env::args().skip(2).collect::<Vec<_>>()),
        Some("report-screenshot") => screenshot::run(&root()),
        _ => {
            eprintln!(
                "usage: cargo xtask <validate|ci|fuzz [--cases N] [--seed S] [--jobs J]|report-screenshot>"
            );
            ExitCode::from(2)
        }
    }
}

/// The workspace root: the parent of this crate's manifest directory.
fn root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map_or(manifest.clone(), PathBuf::from)
}

fn ci() -> ExitCode {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let steps: [&[&str]; 5] = [
        &["fmt", "--all", "--", "--check"],
        &[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ],
        &["test", "--workspace"],
        &["xtask", "validate"],
        &[
            "doc",
            "--workspace",
            "--no-deps",
            "--exclude",
            "roverdyn-cli",
            "--exclude",
            "xtask",
            "--exclude",
            "roverdyn-python",
            "--quiet",
        ],
    ];
    for args in steps {
        eprintln!("$ cargo {}", args.join(" "));
        let ok = Command::new(&cargo)
            .args(args)
            .env("RUSTDOCFLAGS", "-D warnings")
            .current_dir(root())
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}

/// The long campaign: builds the fuzz test once in release mode, then runs `jobs` copies in
/// parallel with consecutive seeds, each with its share of the cases.
fn fuzz(args: &[String]) -> ExitCode {
    let value = |flag: &str, default: u64| -> Result<u64, String> {
        match args.iter().position(|a| a == flag) {
            None => Ok(default),
            Some(i) => args
                .get(i + 1)
                .and_then(|v| v.parse().ok())
                .ok_or(format!("{flag} needs a whole number")),
        }
    };
    let parsed = (|| {
        Ok::<_, String>((
            value("--cases", 1_000_000)?,
            value("--seed", 1)?,
            value("--jobs", 2)?,
        ))
    })();
    let (cases, seed, jobs) = match parsed {
        Ok((c, s, j)) if j >= 1 => (c, s, j),
        Ok(_) => {
            eprintln!("fuzz: --jobs must be >= 1");
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("fuzz: {e}");
            return ExitCode::from(2);
        }
    };
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let test = ["test", "--release", "-p", "roverdyn-cli", "--test", "fuzz"];
    // Optimized, but with the overflow checks and debug assertions of a debug build: an
    // integer overflow is a panic to find, not a silent wrap.
    let checked = [
        ("CARGO_PROFILE_RELEASE_OVERFLOW_CHECKS", "true"),
        ("CARGO_PROFILE_RELEASE_DEBUG_ASSERTIONS", "true"),
    ];
    let built = Command::new(&cargo)
        .args(test)
        .envs(checked)
        .arg("--no-run")
        .current_dir(root())
        .status()
        .is_ok_and(|s| s.success());
    if !built {
        return ExitCode::FAILURE;
    }
    let start = std::time::Instant::now();
    let children: Vec<_> = (0..jobs)
        .map(|j| {
            let share = cases / jobs + u64::from(j < cases % jobs);
            Command::new(&cargo)
                .args(test)
                .args(["--", "generated", "--nocapture"])
                .envs(checked)
                .env("ROVERDYN_FUZZ_CASES", share.to_string())
                .env("ROVERDYN_FUZZ_SEED", (seed + j).to_string())
                .current_dir(root())
                .spawn()
        })
        .collect();
    let mut ok = true;
    for child in children {
        ok &= child.is_ok_and(|mut c| c.wait().is_ok_and(|s| s.success()));
    }
    eprintln!(
        "fuzz: {cases} inputs in {jobs} jobs from seed {seed} in {:.0} s: {}",
        start.elapsed().as_secs_f64(),
        if ok {
            "no failure"
        } else {
            "FAILED (see above; the input is in tests/fuzz-corpus/)"
        }
    );
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
