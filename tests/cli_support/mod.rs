//! What the tests of the `roverdyn` binary share: the repository's root, a run of the binary
//! there, and a CSV on its stdout read back as numbers.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository's root (the binary runs there: the examples' paths are relative to it).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A run of the binary with `args` in the repository's root.
pub fn roverdyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_roverdyn"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs")
}

/// The CSV a successful run writes on stdout: its header and its rows as numbers.
pub fn csv(args: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    let out = roverdyn(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}
