//! `roverdyn sweep` and `sweep-merge` end to end: the command's rows (on two threads, the
//! undamped basis reused along grid rows) against the typed sweep's rebuilt route; shards that
//! merge to exactly the unsharded CSV; invalid variants as error rows; the `check` and
//! `comfort` rows against the single commands; `--resume`; bad arguments as exit 2. The typed
//! API (fast routes against a full re-analysis, the designs' strata and nets) is tested in
//! `crates/design/tests/sweep.rs`.

mod cli_support;
use cli_support::*;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use roverdyn_scenario::LoadedModel;
use roverdyn_scenario::sweep::{Design, Sweep, Vary};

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
        let meta = std::fs::read(dir.join("full.csv.meta")).unwrap();
        for cut in [
            expected.len() / 3,
            expected.len() / 2 + 7,
            header_len,
            header_len - 3,
            0,
        ] {
            let part = dir.join("part.csv");
            std::fs::write(&part, &expected[..cut]).unwrap();
            std::fs::write(dir.join("part.csv.meta"), &meta).unwrap();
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
    // A file of another header (its description this sweep's) and one without a description.
    let other = dir.join("other.csv");
    std::fs::write(&other, "variant,body.mass,omega_1\n0,1.0,2.0\n").unwrap();
    let args = [
        "sweep",
        "examples/paper.toml",
        "--vary",
        "body.mass=100:200:20",
        "--output",
        other.to_str().unwrap(),
        "--resume",
    ];
    let described = roverdyn(&args[..6]);
    assert_eq!(described.status.code(), Some(0));
    std::fs::write(&other, "variant,body.mass,omega_1\n0,1.0,2.0\n").unwrap();
    let out = roverdyn(&args);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("header"));
    std::fs::remove_file(dir.join("other.csv.meta")).unwrap();
    let out = roverdyn(&args);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("no "),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A scratch folder for one test, empty.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("roverdyn-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Exit 2, one line on stderr that contains every one of `expected`, nothing on stdout.
fn refused(out: &Output, expected: &[&str], what: &str) {
    let message = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{what}: {message}");
    assert_eq!(message.lines().count(), 1, "{what}: {message}");
    assert!(out.stdout.is_empty(), "{what}");
    for e in expected {
        assert!(message.contains(e), "{what}: {message} (expected `{e}`)");
    }
}

/// A step longer than its range (or finer than doubles resolve) is refused, not collapsed to
/// one variant at TO: `50:400:1e12` once gave one variant at 400.
#[test]
fn a_step_that_does_not_fit_its_range_is_refused() {
    for range in ["50:400:1e12", "0:1e-10:1", "1e17:1.0000000000000003e17:1"] {
        let vary = format!("suspension.*.damping={range}");
        let out = roverdyn(&["sweep", "examples/paper.toml", "--vary", &vary]);
        refused(&out, &["--vary suspension.*.damping: the step"], range);
    }
    let one = roverdyn(&[
        "sweep",
        "examples/paper.toml",
        "--vary",
        "body.mass=150:150:1e12",
    ]);
    assert_eq!(one.status.code(), Some(0), "FROM = TO is one value");
    assert_eq!(String::from_utf8_lossy(&one.stdout).lines().count(), 2);
}

/// The sweep of `args` (after the model) written to `path` (with its description).
fn sweep_to(model: &str, args: &[&str], path: &Path) -> Vec<u8> {
    let mut all = vec!["sweep", model];
    all.extend_from_slice(args);
    all.extend(["--output", path.to_str().unwrap()]);
    let out = roverdyn(&all);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{all:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read(path).unwrap()
}

/// `--resume` of another sweep's file is refused, whatever differs — the range, the seed, the
/// design, the road class, the task, a value of the model — naming the file and what differs,
/// and leaves the file as it was; the same sweep (its model file moved, a comment added)
/// continues it to exactly the uninterrupted file.
#[test]
fn resume_refuses_another_sweeps_file() {
    let dir = scratch("resume-foreign");
    let paper = std::fs::read_to_string(root().join("examples/paper.toml")).unwrap();
    let changed = dir.join("changed.toml");
    std::fs::write(&changed, paper.replacen("mass = 144.0", "mass = 145.0", 1)).unwrap();
    assert_ne!(paper, std::fs::read_to_string(&changed).unwrap());
    let commented = dir.join("commented.toml");
    std::fs::write(&commented, format!("# a comment\n{paper}")).unwrap();
    let model = "examples/paper.toml";
    let base: &[&str] = &[
        "--vary",
        "suspension.*.damping=100:800:1",
        "--design",
        "lhs",
        "--samples",
        "40",
        "--seed",
        "3",
        "--what",
        "comfort",
        "--class",
        "C",
        "--speed",
        "2",
    ];
    let full = dir.join("full.csv");
    let expected = sweep_to(model, base, &full);
    let meta = std::fs::read(dir.join("full.csv.meta")).unwrap();
    let part = dir.join("part.csv");
    let cut = expected.len() / 2;
    let with = |from: &str, to: &str| -> Vec<String> {
        base.iter()
            .map(|a| {
                if *a == from {
                    to.to_string()
                } else {
                    (*a).to_string()
                }
            })
            .collect()
    };
    let foreign: [(&str, Vec<String>, &str); 6] = [
        (
            model,
            with(
                "suspension.*.damping=100:800:1",
                "suspension.*.damping=100:900:1",
            ),
            "its vary is",
        ),
        (
            model,
            with("3", "4"),
            "its design is `lhs samples 40 seed 3`",
        ),
        (model, with("lhs", "sobol"), "its design is"),
        (model, with("C", "D"), "its task is `comfort class C"),
        (
            model,
            with("comfort", "modal").into_iter().take(8).collect(),
            "its task is",
        ),
        (changed.to_str().unwrap(), with("", ""), "its model is"),
    ];
    for (model, args, expected_message) in &foreign {
        std::fs::write(&part, &expected[..cut]).unwrap();
        std::fs::write(dir.join("part.csv.meta"), &meta).unwrap();
        let mut all = vec!["sweep", *model];
        all.extend(args.iter().map(String::as_str));
        all.extend(["--output", part.to_str().unwrap(), "--resume"]);
        let out = roverdyn(&all);
        refused(
            &out,
            &[
                "part.csv.meta: --resume: the file is another sweep's",
                expected_message,
            ],
            expected_message,
        );
        assert_eq!(
            std::fs::read(&part).unwrap(),
            &expected[..cut],
            "{expected_message}: file kept"
        );
    }
    // The same sweep: its model file moved and commented (the same model value).
    std::fs::write(&part, &expected[..cut]).unwrap();
    std::fs::write(dir.join("part.csv.meta"), &meta).unwrap();
    let mut all = vec!["sweep", commented.to_str().unwrap()];
    all.extend_from_slice(base);
    all.extend(["--output", part.to_str().unwrap(), "--resume"]);
    let out = roverdyn(&all);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read(&part).unwrap(), expected);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--resume` checks every row it keeps: a row numbered 999 in a design of 8, a missing
/// variant, a repeated one, a row with an extra field, an unterminated quote, a row of
/// another shard, values that are not the design's, a number that is not one — each refused
/// naming the file and line; the file is left as it was.
#[test]
fn resume_checks_the_rows_it_keeps() {
    let dir = scratch("resume-rows");
    let args: &[&str] = &["--vary", "suspension.1.stiffness=-1000:6000:1000"];
    let full = dir.join("full.csv");
    let expected = sweep_to("examples/paper.toml", args, &full);
    let meta = std::fs::read(dir.join("full.csv.meta")).unwrap();
    let text = String::from_utf8(expected.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines.len(),
        9,
        "a header and 8 variants, the first an error row"
    );
    let keep = |rows: &[String]| format!("{}\n{}\n", lines[0], rows.join("\n"));
    let row = |k: usize| lines[k + 1].to_string();
    let damaged: [(String, &str); 9] = [
        (
            keep(&[row(0), row(1), row(7).replacen('7', "999", 1)]),
            "line 4: --resume: variant 999 where shard 1/1 has variant 2",
        ),
        (
            keep(&[row(0), row(2), row(3)]),
            "line 3: --resume: variant 2 where shard 1/1 has variant 1",
        ),
        (
            keep(&[row(0), row(1), row(1)]),
            "line 4: --resume: variant 1 where",
        ),
        (
            keep(&[row(0), format!("{},9", row(1)), row(2)]),
            "line 3: --resume: 10 fields, the header has 9",
        ),
        (
            keep(&[row(0), row(1), format!("{}\"x", row(2))]),
            "line 4: --resume: field 9 opens a quote",
        ),
        (
            keep(&[row(0), row(1).replacen("0.0,", "1.0,", 1)]),
            "line 3: --resume: variant 1: `suspension.1.stiffness` is 1.0 in the file, 0.0 in this sweep's design",
        ),
        (
            keep(&[row(0), row(1).replacen(',', ",x", 3)]),
            "line 3: --resume: variant 1:",
        ),
        (
            keep(&[row(0).replacen(",\"", ",1,\"", 1).replacen(",,", ",", 1)]),
            "line 2: --resume: variant 0: an error row with a value",
        ),
        (
            keep(&[row(1)]),
            "line 2: --resume: variant 1 where shard 1/1 has variant 0",
        ),
    ];
    let part = dir.join("part.csv");
    for (content, expected_message) in &damaged {
        std::fs::write(&part, content).unwrap();
        std::fs::write(dir.join("part.csv.meta"), &meta).unwrap();
        let mut all = vec!["sweep", "examples/paper.toml"];
        all.extend_from_slice(args);
        all.extend(["--output", part.to_str().unwrap(), "--resume"]);
        let out = roverdyn(&all);
        refused(
            &out,
            &["part.csv line ", expected_message],
            expected_message,
        );
        assert_eq!(&std::fs::read_to_string(&part).unwrap(), content);
    }
    // A shard's file resumed as another shard: its description says so.
    let shard = dir.join("shard.csv");
    let mut sharded = args.to_vec();
    sharded.extend(["--shard", "2/3"]);
    sweep_to("examples/paper.toml", &sharded, &shard);
    let mut all = vec!["sweep", "examples/paper.toml"];
    all.extend_from_slice(args);
    all.extend([
        "--shard",
        "1/3",
        "--output",
        shard.to_str().unwrap(),
        "--resume",
    ]);
    refused(
        &roverdyn(&all),
        &["its shard is `2/3`, this run's `1/3`"],
        "shard",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `sweep-merge` refuses, naming the file and line: a shard cut mid-row, a row with an extra
/// field or an unterminated quote, a row of another shard, a row `sweep` cannot write (a quoted
/// empty error beside numbers, a value that is no number), a shard of another sweep with the
/// same header, a shard without its description, and `--variants` other than the design's
/// (`--variants 7` of 8 rows once named variant 8 as missing). Merged to a file, the shards
/// give exactly the unsharded sweep's file and description.
#[test]
fn merge_refuses_damaged_and_foreign_shards() {
    let dir = scratch("merge-damaged");
    let design: &[&str] = &["--vary", "suspension.1.stiffness=-1000:6000:1000"];
    let whole = sweep_to("examples/paper.toml", design, &dir.join("whole.csv"));
    let mut shards = Vec::new();
    for k in 1..=2 {
        let path = dir.join(format!("s{k}.csv"));
        let shard = format!("{k}/2");
        let mut args = design.to_vec();
        args.extend(["--shard", &shard]);
        sweep_to("examples/paper.toml", &args, &path);
        shards.push(path.to_str().unwrap().to_string());
    }
    let merge = |files: &[&str], extra: &[&str]| {
        let mut args = vec!["sweep-merge"];
        args.extend_from_slice(files);
        args.extend_from_slice(extra);
        roverdyn(&args)
    };
    let all = dir.join("all.csv");
    let out = merge(
        &[&shards[1], &shards[0]],
        &["--output", all.to_str().unwrap()],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read(&all).unwrap(), whole);
    assert_eq!(
        std::fs::read(dir.join("all.csv.meta")).unwrap(),
        std::fs::read(dir.join("whole.csv.meta")).unwrap()
    );
    let text = std::fs::read_to_string(&shards[0]).unwrap();
    let meta = std::fs::read(format!("{}.meta", shards[0])).unwrap();
    let damaged = |name: &str, content: &str| {
        let path = dir.join(name);
        std::fs::write(&path, content).unwrap();
        std::fs::write(dir.join(format!("{name}.meta")), &meta).unwrap();
        path.to_str().unwrap().to_string()
    };
    let lines: Vec<&str> = text.lines().collect();
    let cases = [
        (
            damaged("cut.csv", &text[..text.len() - 5]),
            "cut.csv line 5: the row is cut (no line end)",
        ),
        (
            damaged("extra.csv", &text.replacen(",\n", ",,\n", 2)),
            "extra.csv line 3: 10 fields, the header has 9",
        ),
        (
            damaged(
                "quote.csv",
                &format!("{}\n{}\n{}\"\n", lines[0], lines[1], lines[2]),
            ),
            "quote.csv line 3: field 9 opens a quote",
        ),
        (
            damaged(
                "shard.csv",
                &format!(
                    "{}\n{}\n{}\n",
                    lines[0],
                    lines[1],
                    lines[2].replacen('2', "3", 1)
                ),
            ),
            "shard.csv line 3: variant 3 is not of the file's shard 1/2",
        ),
        (
            damaged(
                "beyond.csv",
                &format!(
                    "{}\n{}\n{}\n",
                    lines[0],
                    lines[1],
                    lines[2].replacen('2', "998", 1)
                ),
            ),
            "beyond.csv line 3: variant 998 is beyond the design's 8 variants",
        ),
        // Rows `sweep` cannot have written: a quoted empty error beside the numbers (found by
        // the fuzz campaign), a value that is no number.
        (
            damaged("empty.csv", &text.replacen(",\n", ",\"\"\n", 1)),
            "empty.csv line 3: variant 2: the error `\"\"` is not a message in double quotes",
        ),
        (
            damaged("value.csv", &text.replacen("\n2,1000.0,", "\n2,abc,", 1)),
            "value.csv line 3: variant 2: a value `abc` that is not a number",
        ),
    ];
    for (file, expected) in &cases {
        refused(&merge(&[file, &shards[1]], &[]), &[expected], expected);
    }
    // Another sweep with the same header: another range of the same key.
    let other = dir.join("other.csv");
    sweep_to(
        "examples/paper.toml",
        &[
            "--vary",
            "suspension.1.stiffness=0:7000:1000",
            "--shard",
            "2/2",
        ],
        &other,
    );
    assert_eq!(
        std::fs::read_to_string(&other).unwrap().lines().next(),
        text.lines().next()
    );
    refused(
        &merge(&[&shards[0], other.to_str().unwrap()], &[]),
        &["other.csv.meta: another sweep than", "its vary is"],
        "another sweep",
    );
    refused(
        &merge(&[&shards[0], &shards[1]], &["--variants", "7"]),
        &["--variants 7: the shards' sweep has 8 variants"],
        "--variants",
    );
    std::fs::remove_file(dir.join("cut.csv.meta")).unwrap();
    refused(
        &merge(&[dir.join("cut.csv").to_str().unwrap(), &shards[1]], &[]),
        &["cut.csv: no ", "cut.csv.meta beside it"],
        "no meta",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An output that is an input is refused before anything is written: the model (`sweep`,
/// `map`), the limits file, a shard (`sweep-merge`), a hard link to the model; the files
/// stay as they were.
#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = scratch("output-input");
    let model = dir.join("model.toml");
    std::fs::copy(root().join("examples/tower.toml"), &model).unwrap();
    let limits = dir.join("limits.toml");
    std::fs::copy(root().join("examples/limits.toml"), &limits).unwrap();
    let link = dir.join("link.toml");
    std::fs::hard_link(&model, &link).unwrap();
    let before = std::fs::read(&model).unwrap();
    let m = model.to_str().unwrap();
    let vary = ["--vary", "tower.mount.*.damping=50:400:50"];
    let cases: [(Vec<&str>, &str); 5] = [
        (
            vec!["sweep", m, vary[0], vary[1], "--output", m],
            "is the model file this run reads",
        ),
        (
            vec![
                "sweep",
                m,
                vary[0],
                vary[1],
                "--output",
                link.to_str().unwrap(),
            ],
            "is the model file",
        ),
        (
            vec![
                "sweep",
                m,
                vary[0],
                vary[1],
                "--what",
                "check",
                "--limits",
                limits.to_str().unwrap(),
                "--output",
                limits.to_str().unwrap(),
            ],
            "is the limits file",
        ),
        (
            vec!["map", m, "--azimuth", "0:90:45", "--output", m],
            "is the model file",
        ),
        (
            vec!["map", m, "--azimuth", "0:90:45", "--plot", m],
            "--plot",
        ),
    ];
    for (args, expected) in &cases {
        refused(&roverdyn(args), &[expected], expected);
        assert_eq!(std::fs::read(&model).unwrap(), before, "{args:?}");
    }
    let shard = dir.join("s.csv");
    let written = sweep_to(m, &vary, &shard);
    let s = shard.to_str().unwrap();
    refused(
        &roverdyn(&["sweep-merge", s, "--output", s]),
        &["--output", "is the shard this run reads"],
        "merge",
    );
    assert_eq!(std::fs::read(&shard).unwrap(), written);
    assert!(!dir.join("model.toml.meta").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Without `--output` the rows stream to stdout as they are computed: the first rows of a
/// 10⁸-variant design arrive at once, and a reader that closes the pipe (`| head`) ends the
/// run at the next block, quietly, with code 0 (it once held the whole CSV, 232 s, then
/// aborted for want of memory).
#[test]
fn stdout_streams_and_a_closed_pipe_ends_the_run() {
    use std::io::BufRead;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_roverdyn"))
        .args([
            "sweep",
            "examples/paper.toml",
            "--vary",
            "suspension.*.damping=50:800:1",
            "--vary",
            "suspension.*.stiffness=20000:80000:1",
            "--design",
            "lhs",
            "--samples",
            "100000000",
            "--jobs",
            "2",
        ])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let stdout = child.stdout.take().unwrap();
    let (send, receive) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let lines: Vec<String> = std::io::BufReader::new(stdout)
            .lines()
            .take(3)
            .map(Result::unwrap)
            .collect();
        // The pipe closes here, as `head -3` closes it.
        let _ = send.send(lines);
    });
    let deadline = std::time::Duration::from_secs(60);
    let Ok(lines) = receive.recv_timeout(deadline) else {
        let _ = child.kill();
        panic!("no rows on stdout within {deadline:?}: stdout does not stream");
    };
    assert!(
        lines[0].starts_with("variant,suspension.*.damping,"),
        "{lines:?}"
    );
    assert!(
        lines[1].starts_with("0,") && lines[2].starts_with("1,"),
        "{lines:?}"
    );
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > deadline {
            let _ = child.kill();
            panic!("the run goes on {deadline:?} after its reader closed the pipe");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}
