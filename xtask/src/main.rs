//! `cargo xtask <task>`: project automation (rust-analyzer style, one small binary).
//!
//! - `validate`: roverdyn against the paper's printed values, independent routes against each
//!   other, and the errata of the printed formulas; exit 1 when a check fails.
//! - `ci`: what `.ci/run` runs (fmt, clippy, tests, validate, docs), via `$CARGO`.

mod figures;
mod multibody;
mod validate;

use std::path::PathBuf;
use std::process::{Command, ExitCode};

fn main() -> ExitCode {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        Some("validate") => validate::run(&root()),
        Some("ci") => ci(),
        _ => {
            eprintln!("usage: cargo xtask <validate|ci>");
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
