//! `roverdyn sweep` and `sweep-merge` end to end: the command's rows (on two threads, the
//! undamped basis reused along grid rows) against the typed sweep's rebuilt route; shards that
//! merge to exactly the unsharded CSV; invalid variants as error rows; the `check` and
//! `comfort` rows against the single commands; `--resume`; bad arguments as exit 2. The typed
//! API (fast routes against a full re-analysis, the designs' strata and nets) is tested in
//! `crates/design/tests/sweep.rs`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use roverdyn_scenario::LoadedModel;
use roverdyn_scenario::sweep::{Design, Sweep, Vary};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn roverdyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_roverdyn"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs")
}

fn text(name: &str) -> LoadedModel {
    LoadedModel::read(&root().join(name)).expect("a valid model")
}

/// A grid whose last axis is a damping reuses the undamped modes of M and K along each row of
/// the grid (the command's path): every row of the CSV, on two threads, equals the rebuilt
/// model's ω and ζ to 1e-9 — including the rows after an invalid variant (a negative
/// damping: M and K unchanged, the row an error) and across the threads' blocks. Both orders
/// of the azimuth and mass axes, so that each changes alone somewhere.
#[test]
fn reused_undamped_modes_agree_with_the_rebuilt_model() {
    let (azimuth, mass) = ("tower.azimuth_deg=0:100:20", "body.mass=140:150:10");
    for axes in [
        [azimuth, mass, "tower.mount.*.damping=-50:400:50"],
        [mass, azimuth, "tower.mount.*.damping=-50:400:50"],
    ] {
        let mut args = vec!["sweep", "examples/tower.toml", "--jobs", "2"];
        for axis in axes {
            args.extend(["--vary", axis]);
        }
        let out = roverdyn(&args);
        assert_eq!(out.status.code(), Some(0));
        let sweep = Sweep::new(
            text("examples/tower.toml"),
            axes.iter().map(|k| Vary::parse(k).unwrap()).collect(),
            Design::Grid,
        )
        .unwrap();
        let csv = String::from_utf8(out.stdout).unwrap();
        let rows: Vec<&str> = csv.lines().skip(1).collect();
        assert_eq!(rows.len() as u64, sweep.variants());
        let typed = sweep.typed();
        let n = typed.dof();
        for (v, row) in rows.iter().enumerate() {
            let fields: Vec<&str> = row.split(',').collect();
            let values = typed.values(v as u64).unwrap();
            match typed.modes_rebuilt(&values) {
                Ok(modes) => {
                    let expected = modes.omega.iter().chain(&modes.zeta);
                    for (field, expected) in fields[4..4 + 2 * n].iter().zip(expected) {
                        let got: f64 = field.parse().unwrap();
                        assert!(
                            (got - expected).abs() <= 1e-9 * expected.abs(),
                            "{axes:?} variant {v} {values:?}: {got} vs {expected}"
                        );
                    }
                }
                Err(_) => assert!(fields[4].is_empty() && row.contains("damping"), "{row}"),
            }
        }
    }
}

/// Three shards (grid, LHS and Sobol) merge to exactly the unsharded file, byte for byte, whatever
/// the number of threads; a missing shard or a repeated one is exit 2.
#[test]
fn shards_merge_to_the_whole_design() {
    let dir = std::env::temp_dir().join(format!("roverdyn-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let at = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let designs: [&[&str]; 3] = [
        &[
            "--vary",
            "suspension.*.damping=200:800:100",
            "--vary",
            "body.mass=100:200:10",
        ],
        &[
            "--vary",
            "suspension.*.stiffness=30000:60000:1000",
            "--design",
            "lhs",
            "--samples",
            "500",
            "--seed",
            "9",
        ],
        &[
            "--vary",
            "suspension.*.stiffness=30000:60000:1000",
            "--vary",
            "suspension.*.damping=200:800:100",
            "--design",
            "sobol",
            "--samples",
            "300",
        ],
    ];
    for design in designs {
        let mut whole = vec!["sweep", "examples/paper.toml", "--jobs", "1"];
        whole.extend_from_slice(design);
        let reference = roverdyn(&whole);
        assert_eq!(reference.status.code(), Some(0));
        let mut shards = Vec::new();
        for k in 1..=3 {
            let path = at(&format!("shard{k}.csv"));
            let shard = format!("{k}/3");
            let mut args = vec!["sweep", "examples/paper.toml", "--jobs", "2"];
            args.extend_from_slice(design);
            args.extend(["--shard", &shard, "--output", &path]);
            let out = roverdyn(&args);
            assert_eq!(
                out.status.code(),
                Some(0),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            shards.push(path);
        }
        let mut merge = vec![
            "sweep-merge",
            shards[2].as_str(),
            shards[0].as_str(),
            shards[1].as_str(),
        ];
        let merged = roverdyn(&merge);
        assert_eq!(merged.status.code(), Some(0));
        assert_eq!(merged.stdout, reference.stdout, "{design:?}");
        merge.pop();
        let missing = roverdyn(&merge);
        assert_eq!(missing.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&missing.stderr).contains("is missing"));
        let repeated = roverdyn(&["sweep-merge", shards[0].as_str(), shards[0].as_str()]);
        assert_eq!(repeated.status.code(), Some(2));
        assert!(repeated.stdout.is_empty());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A variant the model refuses is a row with the model's message in `error`, not a failed
/// run; the other rows are computed.
#[test]
fn an_invalid_variant_is_an_error_row() {
    let out = roverdyn(&[
        "sweep",
        "examples/paper.toml",
        "--vary",
        "suspension.1.stiffness=-1000:1000:1000",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let csv = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "variant,suspension.1.stiffness,omega_1,omega_2,omega_3,zeta_1,zeta_2,zeta_3,error"
    );
    assert_eq!(lines.len(), 4);
    assert!(lines[1].starts_with("0,-1000.0,,,,,,,\""), "{}", lines[1]);
    assert!(lines[1].contains("`stiffness` must be > 0, got -1000 N/m"));
    assert!(lines[3].starts_with("2,1000.0,") && lines[3].ends_with(','));
}

/// Bad arguments: one message on stderr naming what is wrong, exit 2, nothing on stdout.
#[test]
fn bad_sweep_arguments_exit_2() {
    let cases: [(&[&str], &str); 10] = [
        (
            &["--vary", "suspension.*.dampng=1:2:1"],
            "matches no parameter",
        ),
        (&["--vary", "body.mass=100:200:30"], "does not divide"),
        (&["--vary", "body.mass"], "expected KEY=FROM:TO:STEP"),
        (&["--vary", "body.mass=1:2:1", "--shard", "4/3"], "--shard"),
        (
            &["--vary", "body.mass=1:2:1", "--design", "lhs"],
            "--samples",
        ),
        (
            &["--vary", "body.mass=1:2:1", "--design", "sobol"],
            "--design sobol needs --samples",
        ),
        (
            &["--vary", "body.mass=1:2:1", "--seed", "4"],
            "apply to --design lhs or sobol",
        ),
        (
            &[
                "--vary",
                "body.mass=1:2:1",
                "--design",
                "sobol",
                "--samples",
                "1000000000001",
            ],
            "--samples: the design has more than",
        ),
        (
            &["--vary", "body.mass=1:2:1", "--jobs", "100000"],
            "--jobs: at most 1024 threads, got 100000",
        ),
        (
            &[
                "--vary",
                "suspension.*.damping=1:2:1",
                "--vary",
                "suspension.2.damping=1:2:1",
            ],
            "also varied",
        ),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["sweep", "examples/paper.toml"];
        args.extend_from_slice(extra);
        let out = roverdyn(&args);
        let msg = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {msg}");
        assert!(msg.contains(expected), "{extra:?}: {msg}");
        assert_eq!(msg.lines().count(), 1, "{msg}");
        assert!(out.stdout.is_empty());
    }
}

/// `--what check` and `--what comfort` rows are the `check` and `comfort` documents of the
/// model with the variant's values written in.
#[test]
fn check_and_comfort_rows_are_the_single_commands() {
    let dir = std::env::temp_dir().join(format!("roverdyn-sweep-what-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let paper = std::fs::read_to_string(root().join("examples/paper.toml")).unwrap();
    for damping in [150.0, 600.0] {
        // The variant's model, written by hand: every suspension's damping replaced.
        let model = dir.join(format!("damping-{damping}.toml"));
        std::fs::write(
            &model,
            paper.replace("damping = 80.0", &format!("damping = {damping:.1}")),
        )
        .unwrap();
        let vary = format!("suspension.*.damping={damping}");
        let checks = roverdyn(&[
            "sweep",
            "examples/paper.toml",
            "--vary",
            &vary,
            "--what",
            "check",
            "--limits",
            "examples/limits.toml",
        ]);
        assert_eq!(
            checks.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&checks.stderr)
        );
        let csv = String::from_utf8(checks.stdout).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        let header: Vec<&str> = lines[0].split(',').collect();
        let row: Vec<&str> = lines[1].split(',').collect();
        let single = roverdyn(&[
            "check",
            model.to_str().unwrap(),
            "--limits",
            "examples/limits.toml",
            "--format",
            "json",
        ]);
        let doc: serde_json::Value = serde_json::from_slice(&single.stdout).unwrap();
        let all_pass = doc["checks"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["pass"] == true);
        assert_eq!(
            row[header.iter().position(|h| *h == "pass").unwrap()],
            all_pass.to_string()
        );
        for c in doc["checks"].as_array().unwrap() {
            let name = c["name"].as_str().unwrap();
            let column = header
                .iter()
                .position(|h| *h == name)
                .unwrap_or_else(|| panic!("{name}"));
            let value: f64 = row[column].parse().unwrap();
            assert!(
                (value - c["value"].as_f64().unwrap()).abs() <= 1e-12 * value.abs().max(1e-300),
                "{name}"
            );
        }
        let ride = roverdyn(&[
            "sweep",
            "examples/paper.toml",
            "--vary",
            &vary,
            "--what",
            "comfort",
            "--class",
            "C",
            "--speed",
            "2",
        ]);
        assert_eq!(ride.status.code(), Some(0));
        let csv = String::from_utf8(ride.stdout).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        let header: Vec<&str> = lines[0].split(',').collect();
        let row: Vec<&str> = lines[1].split(',').collect();
        let single = roverdyn(&[
            "comfort",
            model.to_str().unwrap(),
            "--class",
            "C",
            "--speed",
            "2",
            "--format",
            "json",
        ]);
        let doc: serde_json::Value = serde_json::from_slice(&single.stdout).unwrap();
        for (group, axis) in [
            ("weighted_rms", "total"),
            ("weighted_rms", "vertical"),
            ("acceleration_rms", "vertical"),
        ] {
            let column = header
                .iter()
                .position(|h| *h == format!("{group}_{axis}"))
                .unwrap();
            let value: f64 = row[column].parse().unwrap();
            let expected = doc[group][axis].as_f64().unwrap();
            assert!(
                (value - expected).abs() <= 1e-12 * expected,
                "{group}_{axis}: {value} vs {expected}"
            );
        }
    }
    let wrong = roverdyn(&[
        "sweep",
        "examples/paper.toml",
        "--vary",
        "body.mass=100",
        "--what",
        "modal",
        "--class",
        "C",
    ]);
    assert_eq!(wrong.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--resume` continues a file cut anywhere (mid-row, after the header, empty) to exactly the
/// uninterrupted output, for the whole design and for a shard; a file of another sweep is
/// refused.
#[test]
fn resume_continues_an_interrupted_file() {
    let dir = std::env::temp_dir().join(format!("roverdyn-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let design = [
        "--vary",
        "suspension.*.damping=200:800:10",
        "--vary",
        "body.mass=100:200:20",
    ];
    for shard in ["1/1", "2/3"] {
        let full = dir.join("full.csv");
        let mut args = vec!["sweep", "examples/paper.toml", "--shard", shard];
        args.extend(design);
        let mut whole = args.clone();
        let full_path = full.to_str().unwrap().to_string();
        whole.extend(["--output", &full_path]);
        assert_eq!(roverdyn(&whole).status.code(), Some(0));
        let expected = std::fs::read(&full).unwrap();
        let header_len = expected.iter().position(|b| *b == b'\n').unwrap() + 1;
        for cut in [
            expected.len() / 3,
            expected.len() / 2 + 7,
            header_len,
            header_len - 3,
            0,
        ] {
            let part = dir.join("part.csv");
            std::fs::write(&part, &expected[..cut]).unwrap();
            let part_path = part.to_str().unwrap().to_string();
            let mut resumed = args.clone();
            resumed.extend(["--output", &part_path, "--resume"]);
            let out = roverdyn(&resumed);
            if cut == header_len - 3 {
                // A cut inside the header: not this sweep's header any more.
                assert_eq!(out.status.code(), Some(2));
                continue;
            }
            assert_eq!(
                out.status.code(),
                Some(0),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            assert_eq!(
                std::fs::read(&part).unwrap(),
                expected,
                "shard {shard}, cut at {cut}"
            );
        }
    }
    let other = dir.join("other.csv");
    std::fs::write(&other, "variant,body.mass,omega_1\n0,1.0,2.0\n").unwrap();
    let out = roverdyn(&[
        "sweep",
        "examples/paper.toml",
        "--vary",
        "body.mass=100:200:20",
        "--output",
        other.to_str().unwrap(),
        "--resume",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("header"));
    std::fs::remove_dir_all(&dir).unwrap();
}
