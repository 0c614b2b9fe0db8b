//! Fuzzing campaign of the `roverdyn` command, on the stable toolchain: generated and mutated
//! model files (with generated `[[payload]]` trees too), scenario files, profile CSVs and flags
//! for every subcommand, run in-process by `roverdyn_cli::invoke`. Every input must give exit 0
//! or 2 (or 1 for a `check` that fails, with its report), never a panic; on 2 nothing on stdout
//! and one `error:` line on stderr (after any warnings); on 0 (and a check's 1) no NaN,
//! infinity or null printed; never a control character on stderr. A model whose generated
//! payloads hold a fault no model may pass (a cycle of carriers, a reserved name, an
//! asymmetric inertia, …) and that was not mutated must be refused with exit 2.
//!
//! Inputs are built from a *choice sequence* drawn by proptest (a vector of integers the
//! builder consumes, 0 when it runs out), so that a failure shrinks to a short sequence, that
//! is, a simple input. A failing input is written to `tests/fuzz-corpus/` (commit it); every
//! file there is replayed first.
//!
//! `cargo test` runs a short campaign (`ROVERDYN_FUZZ_CASES`, default 1500);
//! `cargo xtask fuzz --cases N [--seed S]` runs a long one in release mode.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use serde_json::{Value, json};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The choices a builder consumes; 0 once they run out.
struct Choices<'a> {
    values: &'a [u32],
    next: usize,
}

impl Choices<'_> {
    fn below(&mut self, n: usize) -> usize {
        let v = self.values.get(self.next).copied().unwrap_or(0);
        self.next += 1;
        (v as usize) % n.max(1)
    }

    fn pick<'b, T: ?Sized>(&mut self, items: &[&'b T]) -> &'b T {
        items[self.below(items.len())]
    }

    fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }
}

/// One input: the arguments (after the program name) and the files they name, by file name
/// inside the case's directory (`@` in an argument is replaced by that directory); `refuse`
/// when the command must exit 2 (its model holds a payload no model may pass, or it resumes or
/// merges another sweep's file). A sweep's files are made by `setup` (commands run first, their
/// outcome not judged) and damaged by `damage` ([`damage`]); on exit 0 each pair of `same`
/// files must be equal (a resumed or merged file and the uninterrupted sweep's).
#[derive(Debug, Clone, PartialEq, Default)]
struct Case {
    args: Vec<String>,
    files: Vec<(String, String)>,
    refuse: bool,
    setup: Vec<Vec<String>>,
    damage: Vec<Vec<String>>,
    same: Vec<(String, String)>,
    agree: Vec<(String, String)>,
}

impl Case {
    fn to_json(&self) -> Value {
        let files: Vec<Value> = self.files.iter().map(|(n, t)| json!([n, t])).collect();
        let mut v = json!({ "args": self.args, "files": files });
        if self.refuse {
            v["refuse"] = json!(true);
        }
        if !self.setup.is_empty() {
            v["setup"] = json!(self.setup);
        }
        if !self.damage.is_empty() {
            v["damage"] = json!(self.damage);
        }
        for (key, pairs) in [("same", &self.same), ("agree", &self.agree)] {
            if !pairs.is_empty() {
                let pairs: Vec<Value> = pairs.iter().map(|(a, b)| json!([a, b])).collect();
                v[key] = json!(pairs);
            }
        }
        v
    }

    fn from_json(v: &Value) -> Self {
        let strings = |v: &Value| v.as_str().unwrap_or_default().to_string();
        let lists = |v: &Value| -> Vec<Vec<String>> {
            v.as_array()
                .into_iter()
                .flatten()
                .map(|l| l.as_array().into_iter().flatten().map(strings).collect())
                .collect()
        };
        let pairs = |v: &Value| -> Vec<(String, String)> {
            lists(v)
                .into_iter()
                .map(|p| {
                    (
                        p.first().cloned().unwrap_or_default(),
                        p.get(1).cloned().unwrap_or_default(),
                    )
                })
                .collect()
        };
        Self {
            args: v["args"]
                .as_array()
                .into_iter()
                .flatten()
                .map(strings)
                .collect(),
            files: v["files"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|p| (strings(&p[0]), strings(&p[1])))
                .collect(),
            refuse: v["refuse"].as_bool().unwrap_or(false),
            setup: lists(&v["setup"]),
            damage: lists(&v["damage"]),
            same: pairs(&v["same"]),
            agree: pairs(&v["agree"]),
        }
    }
}

const MODELS: [&str; 8] = [
    "examples/paper.toml",
    "examples/tower.toml",
    "tests/data/overdamped.toml",
    "tests/data/symmetric.toml",
    "tests/data/eight_wheels.toml",
    "tests/data/tower_wheels.toml",
    "examples/payloads.toml",
    "tests/data/payload_chain.toml",
];

/// The committed models with a tower.
const TOWER_MODELS: [&str; 4] = [
    "examples/tower.toml",
    "tests/data/tower_wheels.toml",
    "examples/payloads.toml",
    "tests/data/payload_tree.toml",
];

/// Values a flag may take: ordinary ones most of the time, else the extremes that broke
/// things before.
const ORDINARY: [&str; 10] = ["0", "1", "2", "0.5", "10", "90", "3.7", "0.01", "0.3", "-1"];
const EXTREME: [&str; 15] = [
    "1e-9",
    "1e9",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "abc",
    "",
    "1e17",
    "18446744073709551615",
    "-0",
    "1e-3",
    // An escape sequence and a bell: a message quoting it must print their escapes.
    "1\u{1b}[31m\u{7}",
];

/// Text values a model or scenario key may be given instead of its own (the last ones aimed at
/// a payload's keys: a carrier or name, a tensor, a point).
const TOML_VALUES: [&str; 22] = [
    "0",
    "-1",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "\"abc\"",
    "[]",
    "{}",
    "18446744073709551616",
    "1e309",
    "-0.0",
    "true",
    "0.001",
    "\"tower\"",
    "\"platform\"",
    "\"camera\"",
    "\"w\"",
    "[[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]",
    "{ x = 0.0, y = 0.1, z = 0.0 }",
];

/// Lines a mutation may insert.
const LINES: [&str; 14] = [
    "zz = 1",
    "[[suspension]]",
    "[tower]",
    "[[tower.mount]]",
    "mass = 5",
    "x = 0.1",
    "unsprung_mass = 20",
    "[body",
    "[[payload]]",
    "[[payload.mount]]",
    "on = \"tower\"",
    "name = \"camera\"",
    "inertia = [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]]",
    "on = \"mast\"",
];

/// Applies up to three mutations to a TOML (or CSV) text.
fn mutate(text: &str, c: &mut Choices<'_>) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for _ in 0..c.below(4) {
        if lines.is_empty() {
            break;
        }
        let at = c.below(lines.len());
        match c.below(6) {
            0 => {
                // Replace the value of a `key = value` line.
                if let Some((key, _)) = lines[at].split_once('=') {
                    let key = key.to_string();
                    lines[at] = format!("{key}= {}", c.pick(&TOML_VALUES));
                }
            }
            1 => {
                lines.remove(at);
            }
            2 => {
                let copy = lines[at].clone();
                lines.insert(at, copy);
            }
            3 => lines.insert(at, c.pick(&LINES).to_string()),
            4 => {
                let keep = c.below(lines[at].len() + 1);
                let cut: String = lines[at].chars().take(keep).collect();
                lines[at] = cut;
                lines.truncate(at + 1);
            }
            _ => {
                // Replace a character by a random printable one, or now and then by a
                // control character (an escape, a bell, a tab) that messages must not echo.
                let chars: Vec<char> = lines[at].chars().collect();
                if !chars.is_empty() {
                    let i = c.below(chars.len());
                    let replacement = if c.chance(10) {
                        ['\u{1b}', '\u{7}', '\t', '\r'][c.below(4)]
                    } else {
                        char::from(b' ' + c.below(95) as u8)
                    };
                    lines[at] = chars
                        .iter()
                        .enumerate()
                        .map(|(j, &ch)| if j == i { replacement } else { ch })
                        .collect();
                }
            }
        }
    }
    lines.join("\n") + "\n"
}

/// An ordinary value three times in four, else an extreme one.
fn either(c: &mut Choices<'_>, ordinary: &[&str], extreme: &[&str]) -> String {
    if c.chance(75) {
        c.pick(ordinary).to_string()
    } else {
        c.pick(extreme).to_string()
    }
}

fn number(c: &mut Choices<'_>) -> String {
    either(c, &ORDINARY, &EXTREME)
}

/// A duration and a step that make at most about 10⁴ samples, or one absurd value.
fn duration(c: &mut Choices<'_>) -> String {
    either(
        c,
        &["0.01", "0.1", "1", "2", "0.5"],
        &["1e9", "1e17", "nan", "-1", "0", "0.0105"],
    )
}

fn step(c: &mut Choices<'_>) -> String {
    either(
        c,
        &["1e-3", "1e-2", "2e-4", "5e-3"],
        &["0.3", "0", "-1", "nan", "1e-300", "0.0007"],
    )
}

/// The model file of a case: a committed one, `percent` times in 100 with generated payloads
/// ([`payloads`]), mutated or not; with `tower`, one with a tower nine times in ten. `refuse`
/// is set when the file is certain to be refused (a payload fault, unmutated).
fn model(
    c: &mut Choices<'_>,
    files: &mut Vec<(String, String)>,
    refuse: &mut bool,
    tower: bool,
    percent: usize,
) -> String {
    let base = if tower && c.chance(90) {
        c.pick(&TOWER_MODELS)
    } else {
        c.pick(&MODELS)
    };
    let mut text = std::fs::read_to_string(root().join(base))
        .unwrap_or_else(|e| panic!("the committed {base}: {e}"));
    // Not at a run-out choice (0): the inputs of a short sequence stay the committed files.
    let mut invalid = false;
    if !c.chance(100 - percent) {
        let (tables, bad) = payloads(c, &text);
        text.push_str(&tables);
        invalid = bad;
    }
    if c.chance(10) {
        // The heights a manoeuvre needs (a second ground_height is a duplicate key).
        let line = c.pick(&[
            "ground_height = 0.45",
            "ground_height = -1.0",
            "ground_height = 1e300",
            "pitch_centre_height = 0.2",
            "roll_centre_height = 10.0",
            "pitch_centre_height = 0.44\nroll_centre_height = 0.0",
        ]);
        text = text.replacen("[body]\n", &format!("[body]\n{line}\n"), 1);
    }
    if c.chance(10) {
        // Contact and travel limits on the first suspension (their keys all three or none).
        let keys = c.pick(&[
            "contact = \"unilateral\"",
            "contact = \"bilateral\"",
            "contact = \"sticky\"",
            "travel_extension = 0.01\ntravel_compression = 0.01\nstop_stiffness = 1e6",
            "travel_extension = 1e-9\ntravel_compression = 1e-9\nstop_stiffness = 1e300",
            "travel_extension = 0.01\nstop_stiffness = 1e6",
            "travel_extension = -0.01\ntravel_compression = 0.01\nstop_stiffness = 1e6",
            "contact = \"unilateral\"\ntravel_extension = 0.002\ntravel_compression = 0.002\nstop_stiffness = 1e7",
        ]);
        text = text.replacen("[[suspension]]\n", &format!("[[suspension]]\n{keys}\n"), 1);
    }
    if c.chance(40) {
        text = mutate(&text, c);
    } else {
        *refuse |= invalid;
    }
    files.push(("model.toml".into(), text));
    "@/model.toml".into()
}

/// The committed file at `path`, mutated with a chance of `percent` in 100.
fn committed(path: &str, percent: usize, c: &mut Choices<'_>) -> String {
    let text = std::fs::read_to_string(root().join(path))
        .unwrap_or_else(|e| panic!("the committed {path}: {e}"));
    if c.chance(percent) {
        mutate(&text, c)
    } else {
        text
    }
}

/// Names a generated payload may take instead of its own (TOML string contents): reserved,
/// malformed, or quoting a control character.
const BAD_NAMES: [&str; 8] = [
    "platform",
    "tower",
    "w",
    "Cam",
    "a-b",
    "",
    "x y",
    "cam\\u001b[31m",
];

/// The `[[payload]]` names of a model file's text, in file order.
fn payload_names(text: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut in_payload = false;
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            in_payload = line == "[[payload]]";
        } else if let Some(rest) = line.strip_prefix("name = \"").filter(|_| in_payload) {
            names.push(rest.split('"').next().unwrap_or_default().to_string());
            in_payload = false;
        }
    }
    names
}

/// One to three `[[payload]]` tables for a model file whose text is `base`: random carriers
/// (the platform, the tower, another payload — earlier or later in the file, so that carriers
/// may also form a cycle — or a body that is not there), names, inertias, points and mounts;
/// each payload with one fault in four (a bad or repeated name, mass, inertia, point, too few
/// or collinear mounts, a mount name used twice, a bad mount value, a missing or unknown key).
/// A run-out choice sequence gives one valid payload on the platform. Returns the tables and
/// whether the model must be refused (a fault no model may pass).
/// The key-path label of the base model's first suspension: its `name`, or "1" without one
/// (a payload mount of that label is refused; "1" is free beside a suspension named "front").
fn first_suspension_label(base: &str) -> String {
    base.split("[[suspension]]")
        .nth(1)
        .and_then(|table| table.split("\n[").next())
        .and_then(|table| {
            table.lines().find_map(|line| {
                let value = line.split('#').next()?.trim().strip_prefix("name")?;
                let value = value.trim_start().strip_prefix('=')?.trim();
                Some(value.trim_matches('"').to_string())
            })
        })
        .unwrap_or_else(|| "1".into())
}

fn payloads(c: &mut Choices<'_>, base: &str) -> (String, bool) {
    let tower = base.lines().any(|l| l.trim() == "[tower]");
    let existing = payload_names(base);
    let suspension_one = first_suspension_label(base);
    let count = 1 + c.below(3);
    let words = ["cam", "box", "mast", "head", "lidar_2"];
    let mut names: Vec<String> = (0..count)
        .map(|i| format!("{}{i}", c.pick(&words)))
        .collect();
    let mut invalid = false;
    // Which payload has which fault: a choice per payload (0, a run-out choice, is none).
    let faults: Vec<usize> = (0..count)
        .map(|_| if c.chance(75) { 0 } else { 1 + c.below(10) })
        .collect();
    for (i, &fault) in faults.iter().enumerate() {
        if fault == 1 {
            // A bad name, or one another payload has.
            let k = c.below(BAD_NAMES.len() + 2);
            names[i] = match k {
                k if k < BAD_NAMES.len() => BAD_NAMES[k].to_string(),
                k if k == BAD_NAMES.len() && i > 0 => names[c.below(i)].clone(),
                _ => existing
                    .first()
                    .cloned()
                    .unwrap_or_else(|| "platform".into()),
            };
            invalid = true;
        }
    }
    // Carriers (None: the default, the platform): another payload one time in four (so that
    // carriers may form a cycle), the payload itself one in twenty.
    let carriers: Vec<Option<String>> = (0..count)
        .map(|i| match c.below(20) {
            0..=5 => None,
            6 | 7 => Some("platform".to_string()),
            8..=10 => Some(if tower { "tower" } else { "platform" }.to_string()),
            11..=15 if count > 1 => Some(names[(i + 1 + c.below(count - 1)) % count].clone()),
            11..=15 => None,
            16 => Some(names[i].clone()),
            17 => Some(
                existing
                    .get(c.below(existing.len().max(1)))
                    .cloned()
                    .unwrap_or_else(|| "tower".into()),
            ),
            _ => Some(
                c.pick(&["nowhere", "tower", "", "Platform", "w"])
                    .to_string(),
            ),
        })
        .collect();
    let known = |on: &str| {
        on == "platform"
            || (on == "tower" && tower)
            || names.iter().any(|n| n == on)
            || existing.iter().any(|n| n == on)
    };
    for on in carriers.iter().flatten() {
        invalid |= !known(on);
    }
    // A cycle among the generated payloads (the file's own form a tree).
    for start in 0..count {
        let mut at = start;
        for _ in 0..count {
            let Some(next) = carriers[at]
                .as_ref()
                .and_then(|on| names.iter().position(|n| n == on))
            else {
                break;
            };
            at = next;
            if at == start {
                invalid = true;
                break;
            }
        }
    }
    let mut text = String::new();
    // The first mount label of each payload so far.
    let mut first_labels: Vec<String> = Vec::new();
    for (i, &fault) in faults.iter().enumerate() {
        let name = &names[i];
        text.push_str(&format!("\n[[payload]]\nname = \"{name}\"\n"));
        if let Some(on) = &carriers[i] {
            text.push_str(&format!("on = \"{on}\"\n"));
        }
        let mass = if fault == 2 {
            let (value, bad) = [
                ("0.0", true),
                ("-1.0", true),
                ("nan", true),
                ("inf", true),
                ("1e300", false),
                ("1e-300", false),
            ][c.below(6)];
            invalid |= bad;
            value
        } else {
            c.pick(&["2.5", "12.0", "0.8"])
        };
        let [jx, jy, jz] = [
            ["0.01", "0.02", "0.015"],
            ["0.3", "0.5", "0.4"],
            ["0.0881", "0.1525", "0.1156"],
        ][c.below(3)];
        let xz = c.pick(&["0.0", "0.001", "-0.002"]);
        let tensor = |d: [&str; 3], upper: &str, lower: &str| {
            format!(
                "[[{}, 0.0, {upper}], [0.0, {}, 0.0], [{lower}, 0.0, {}]]",
                d[0], d[1], d[2]
            )
        };
        let inertia = if fault == 3 {
            let (value, bad) = match c.below(10) {
                0 => (tensor([jx, jy, jz], "0.002", "0.001"), true),
                1 => (tensor([jx, jy, jz], "1.0", "1.0"), true),
                2 => (tensor(["-0.3", jy, jz], xz, xz), true),
                3 => (tensor([jx, "nan", jz], xz, xz), true),
                4 => (tensor(["0.0", "0.0", "0.0"], "0.0", "0.0"), true),
                5 => (tensor([jx, jy, "0.0"], "0.0", "0.0"), true),
                6 => ("[[1.0, 0.0], [0.0, 1.0]]".to_string(), true),
                7 => (tensor([jx, jy, jz], "0.0", "-0.0"), false),
                8 => (tensor(["1e300", "1e300", "1e300"], xz, xz), false),
                _ => (tensor(["1e-300", "1e-300", "1e-300"], "0.0", "0.0"), false),
            };
            invalid |= bad;
            value
        } else {
            tensor([jx, jy, jz], xz, xz)
        };
        let (bx, by, bz, g) = [
            (0.2, 0.1, 0.0, "{ x = 0.2, y = 0.2, z = 0.0 }"),
            (-0.3, 0.15, 0.1, "{ x = -0.28, y = 0.3, z = 0.12 }"),
            (0.0, 0.62, 0.0, "{ x = 0.02, y = 0.7, z = 0.0 }"),
        ][c.below(3)];
        let mut base = format!("{{ x = {bx:?}, y = {by:?}, z = {bz:?} }}");
        let mut centre = g.to_string();
        if fault == 4 {
            let (value, bad) = [
                ("{ x = nan, y = 0.1, z = 0.0 }", true),
                ("{ x = 0.1, z = 0.0 }", true),
                ("{ x = 0.1, y = 0.1, z = 0.0, w = 1.0 }", true),
                ("\"here\"", true),
                ("{ x = 0.1, y = 1e300, z = 0.0 }", false),
            ][c.below(5)];
            invalid |= bad;
            if c.chance(50) {
                base = value.to_string();
            } else {
                centre = value.to_string();
            }
        }
        // A missing, mistyped, repeated or unknown key, or the mass.
        text.push_str(match (fault == 9).then(|| c.below(4)) {
            Some(0) => "",
            Some(1) => "mass = \"heavy\"\n",
            Some(2) => "mass = 1.0\nmass = 2.0\n",
            Some(_) => "zz = 1.0\n",
            None => "",
        });
        if fault == 9 {
            invalid = true;
        } else {
            text.push_str(&format!("mass = {mass}\n"));
        }
        text.push_str(&format!(
            "inertia = {inertia}\nbase = {base}\ncentre_of_mass = {centre}\n"
        ));
        // Mounts: three or four around the base point, unnamed or named after the payload.
        let mut count = 3 + c.below(2);
        if fault == 5 {
            count = c.below(3);
            invalid = true;
        }
        let mut layout: Vec<(f64, f64)> = [
            [(0.1, 0.1), (0.1, -0.1), (-0.1, 0.0), (-0.1, 0.1)],
            [(0.05, 0.05), (0.05, -0.05), (-0.05, 0.0), (-0.05, 0.05)],
            [(0.3, 0.2), (0.3, -0.2), (-0.3, 0.0), (-0.3, 0.2)],
        ][c.below(3)]
        .to_vec();
        if fault == 6 {
            let k = c.below(4);
            invalid |= k < 3;
            layout = (0..4)
                .map(|j| {
                    let s = f64::from(j) * 0.1 - 0.1;
                    match k {
                        0 => (s, 0.0),          // along x: roll free
                        1 => (0.0, s),          // along z: pitch free
                        2 => (0.05, 0.05),      // one point
                        _ => (s, 1e-3 * s * s), // nearly collinear, but not
                    }
                })
                .collect();
        }
        let named = c.chance(50);
        let mut labels: Vec<Option<String>> = (0..count)
            .map(|j| named.then(|| format!("{name}_m{}", j + 1)))
            .collect();
        if fault == 7 && count > 0 {
            // A mount label another element has: suspension 1's, a tower mount's, the payload's
            // own first mount's, a position its other (unnamed) mounts take (and suspension
            // 2's label), an earlier payload's first mount's.
            let own_first = labels[0]
                .clone()
                .unwrap_or_else(|| format!("{name}_mount1"));
            match c.below(5) {
                1 if tower => labels[count - 1] = Some("w1".into()),
                2 if count > 1 => labels[count - 1] = Some(own_first),
                3 => {
                    labels.iter_mut().for_each(|l| *l = None);
                    labels[0] = Some("2".into());
                }
                4 if !first_labels.is_empty() => {
                    labels[count - 1] = Some(first_labels[c.below(first_labels.len())].clone());
                }
                _ => labels[count - 1] = Some(suspension_one.clone()),
            }
            invalid = true;
        }
        if count > 0 {
            first_labels.push(
                labels[0]
                    .clone()
                    .unwrap_or_else(|| format!("{name}_mount1")),
            );
        }
        let stiffness = if fault == 8 {
            let (value, bad) = [
                ("0.0", true),
                ("-1.0", true),
                ("nan", true),
                ("1e300", false),
                ("1e-300", false),
            ][c.below(5)];
            invalid |= bad;
            value
        } else {
            c.pick(&["2.0e4", "5.0e3", "1.5e5"])
        };
        let damping = if fault == 10 {
            let (value, bad) = [("-1.0", true), ("nan", true), ("1e300", false)][c.below(3)];
            invalid |= bad;
            value
        } else {
            c.pick(&["20.0", "0.0", "60.0"])
        };
        for j in 0..count {
            let (dx, dz) = layout[j % layout.len()];
            text.push_str("\n[[payload.mount]]\n");
            if let Some(label) = &labels[j] {
                text.push_str(&format!("name = \"{label}\"\n"));
            }
            text.push_str(&format!(
                "x = {:?}\nz = {:?}\nstiffness = {stiffness}\ndamping = {damping}\n",
                bx + dx,
                bz + dz
            ));
        }
    }
    (text, invalid)
}

/// A limits file for `tune` and `report`: modal limits and a ride grid of two speeds (so that an
/// optimisation's hundred checks stay quick), mutated or not.
/// A limit of 0 (which no design meets exactly: `tune` once divided by it) and a tower envelope
/// of extreme ranges (the report's map once overflowed on them) are among the variations.
fn limits(c: &mut Choices<'_>) -> String {
    let separation = c.pick(&["0.05", "0.0", "1e300"]);
    let sag = c.pick(&["0.02", "0.0", "1e-300"]);
    let mut text = format!(
        "min_separation = {separation}\nmin_damping = 0.1\n[ride]\nclass = \"C\"\n\
         speed = [1.0, 1.5]\npoints = 2\nmax_lift_ratio = 1.1\n[static]\nmax_sag = {sag}\n"
    );
    if c.chance(30) {
        text.push_str("[tower_envelope]\n");
        text.push_str(c.pick(&[
            "azimuth_deg = [-1e300, 1e300]\nstep_deg = 1e299\n",
            "azimuth_deg = [0.0, 1e7]\nstep_deg = 1e6\n",
            "azimuth_deg = [0.0, 90.0]\nelevation_deg = [0.0, 0.0]\nstep_deg = 45.0\n",
            "elevation_deg = [0.0, 60.0]\nstep_deg = 1e-3\n",
        ]));
    }
    if c.chance(30) {
        text.push_str("[manoeuvre]\n");
        text.push_str(c.pick(&[
            "min_braking = 3.0\nmin_lateral = 2.0\n",
            "radius = [5.0, 1e-300, 1e300]\n",
            "radius = []\n",
            "min_braking = 1e300\n",
            "min_lateral = -1.0\nradius = [0.0]\n",
        ]));
    }
    if c.chance(60) { mutate(&text, c) } else { text }
}

fn build(c: &mut Choices<'_>) -> Case {
    let mut files = Vec::new();
    let mut refuse = false;
    let mut args: Vec<String> = Vec::new();
    let push = |args: &mut Vec<String>, flag: &str, value: String| {
        args.push(flag.into());
        args.push(value);
    };
    // tune and report are slower than the rest (an optimisation, a whole page): one case in
    // 150 each, so that `cargo test` meets about ten of each and a campaign thousands (not at
    // 0: a run-out choice sequence reads zeros).
    let command = match c.below(150) {
        148 => 15,
        149 => 16,
        144..=147 => return sweep_files(c),
        142 | 143 => return sweep_routes(c),
        _ => c.below(15),
    };
    match command {
        16 => {
            args.push("report".into());
            let tower = c.chance(50);
            args.push(model(c, &mut files, &mut refuse, tower, 10));
            if c.chance(50) {
                files.push(("limits.toml".into(), limits(c)));
                push(&mut args, "--limits", "@/limits.toml".into());
            }
            if c.chance(90) {
                push(
                    &mut args,
                    "--output",
                    c.pick(&["@/report.html", "@/missing/dir/report.html"])
                        .into(),
                );
            }
        }
        15 => {
            args.push("tune".into());
            let tower = c.chance(50);
            args.push(model(c, &mut files, &mut refuse, tower, 0));
            files.push(("limits.toml".into(), limits(c)));
            push(&mut args, "--limits", "@/limits.toml".into());
            files.push(("free.toml".into(), committed("examples/free.toml", 60, c)));
            push(&mut args, "--free", "@/free.toml".into());
            if c.chance(90) {
                push(&mut args, "--output", "@/tuned.toml".into());
            }
        }
        14 => {
            args.push("export".into());
            let tower = c.chance(50);
            args.push(model(c, &mut files, &mut refuse, tower, 25));
            for _ in 0..c.below(4) {
                match c.below(5) {
                    0 => push(
                        &mut args,
                        "--point",
                        c.pick(&["0,0.4,0", "1,2", "0,0,inf", "1e300,0,0", "-1,-2,-3"])
                            .into(),
                    ),
                    1 => push(
                        &mut args,
                        "--body",
                        c.pick(&["platform", "tower", "wheel", "camera", "cam0", "mast"])
                            .into(),
                    ),
                    2 => push(&mut args, "--azimuth", number(c)),
                    3 => push(&mut args, "--elevation", number(c)),
                    _ => push(&mut args, "--format", c.pick(&["json", "yaml"]).into()),
                }
            }
            if c.chance(30) {
                push(&mut args, "--output", "@/ss.json".into());
            }
        }
        13 => {
            args.push("sweep".into());
            let tower = c.chance(50);
            args.push(model(c, &mut files, &mut refuse, tower, 25));
            // At most 3 axes of at most 9 values: a few hundred variants per input.
            for _ in 0..=c.below(3) {
                let key = c.pick(&[
                    "suspension.*.damping",
                    "suspension.1.stiffness",
                    "body.mass",
                    "body.roll_inertia",
                    "tower.azimuth_deg",
                    "tower.mount.*.damping",
                    "suspension.*.x",
                    "suspension.*.tire_stiffness",
                    "nope.key",
                    "suspension.*",
                    "payload.*.mass",
                    "payload.*.mount.*.stiffness",
                    "payload.camera.inertia.xz",
                    "payload.*.base.y",
                ]);
                let range = either(
                    c,
                    &["100:900:100", "0:1:0.5", "-1000:1000:1000", "5", "0:180:45"],
                    &[
                        "1e300:1.5e300:0.5e300",
                        "1:2:0",
                        "a:b:c",
                        "nan:1:1",
                        "1e-300:2e-300:1e-300",
                        "1:2:0.3",
                        "=",
                        "",
                        // A step longer than the range, one finer than doubles resolve.
                        "50:400:1e12",
                        "0:1e-10:1",
                        "1e17:1.0000000000000003e17:1",
                        "-1e308:1e308:1e308",
                    ],
                );
                push(&mut args, "--vary", format!("{key}={range}"));
            }
            for _ in 0..c.below(4) {
                match c.below(6) {
                    0 => {
                        push(
                            &mut args,
                            "--design",
                            c.pick(&["grid", "lhs", "sobol"]).into(),
                        );
                        push(
                            &mut args,
                            "--samples",
                            c.pick(&["5", "50", "0", "-1", "1e3"]).into(),
                        );
                    }
                    1 => push(
                        &mut args,
                        "--seed",
                        c.pick(&["1", "0", "18446744073709551615", "-3"]).into(),
                    ),
                    2 => push(
                        &mut args,
                        "--shard",
                        c.pick(&["1/2", "2/2", "3/2", "0/1", "1/0", "x"]).into(),
                    ),
                    3 => push(&mut args, "--jobs", c.pick(&["1", "2", "0", "5000"]).into()),
                    4 => {
                        push(
                            &mut args,
                            "--what",
                            c.pick(&["modal", "comfort", "check", "nope"]).into(),
                        );
                        if c.chance(60) {
                            push(&mut args, "--class", c.pick(&["C", "Z"]).into());
                            push(&mut args, "--speed", number(c));
                        }
                    }
                    _ => {
                        push(&mut args, "--output", "@/sweep.csv".into());
                        if c.chance(30) {
                            args.push("--resume".into());
                        }
                    }
                }
            }
        }
        12 => {
            args.push("sensitivity".into());
            let tower = c.chance(50);
            args.push(model(c, &mut files, &mut refuse, tower, 25));
            if c.chance(50) {
                push(
                    &mut args,
                    "--format",
                    c.pick(&["text", "json", "csv"]).into(),
                );
            }
        }
        11 => {
            args.push("check".into());
            let tower = c.chance(50);
            args.push(model(c, &mut files, &mut refuse, tower, 10));
            if c.chance(70) {
                let text = committed("examples/limits.toml", 60, c);
                files.push(("limits.toml".into(), text));
                push(&mut args, "--limits", "@/limits.toml".into());
            }
            if c.chance(50) {
                push(
                    &mut args,
                    "--format",
                    c.pick(&["text", "json", "yaml"]).into(),
                );
            }
        }
        10 => {
            args.push("comfort".into());
            let tower = c.chance(50);
            args.push(model(c, &mut files, &mut refuse, tower, 25));
            if c.chance(90) {
                push(
                    &mut args,
                    "--class",
                    c.pick(&["A", "c", "H", "Z", "", "CC"]).into(),
                );
            }
            if c.chance(90) {
                push(&mut args, "--speed", number(c));
            }
            for _ in 0..c.below(4) {
                match c.below(5) {
                    0 => push(&mut args, "--correlation", number(c)),
                    1 => push(
                        &mut args,
                        "--point",
                        c.pick(&["0,0.4,0", "1,2", "a,b,c", "0,0,inf", "1e300,0,0"])
                            .into(),
                    ),
                    2 => push(
                        &mut args,
                        "--body",
                        c.pick(&["platform", "tower", "wheel", "camera", "cam0", "mast"])
                            .into(),
                    ),
                    3 => push(
                        &mut args,
                        "--frequencies",
                        c.pick(&["2", "50", "1", "0", "2000000", "-1"]).into(),
                    ),
                    _ => push(&mut args, "--format", c.pick(&["text", "json"]).into()),
                }
            }
        }
        0..=2 => {
            args.push("modal".into());
            let tower = c.chance(50);
            args.push(model(c, &mut files, &mut refuse, tower, 25));
            let mut used = [false; 4];
            for _ in 0..c.below(4) {
                let which = if tower { c.below(4) } else { 3 };
                if std::mem::replace(&mut used[which], true) {
                    continue;
                }
                match which {
                    0 => push(&mut args, "--azimuth", number(c)),
                    1 => push(&mut args, "--elevation", number(c)),
                    2 => push(&mut args, "--azimuth-rate", number(c)),
                    _ => push(
                        &mut args,
                        "--format",
                        c.pick(&["text", "json", "xml"]).into(),
                    ),
                }
            }
        }
        3..=6 => {
            args.push("simulate".into());
            if c.chance(20) {
                let text = std::fs::read_to_string(root().join("examples/resonance.toml"))
                    .expect("committed scenario")
                    .replace("paper.toml", "model.toml")
                    .replace("resonance.csv", "scenario.csv");
                files.push(("scenario.toml".into(), mutate(&text, c)));
                model(c, &mut files, &mut false, false, 25);
                push(&mut args, "--scenario", "@/scenario.toml".into());
            } else {
                let tower = c.chance(30);
                args.push(model(c, &mut files, &mut refuse, tower, 25));
            }
            push(&mut args, "--duration", duration(c));
            if c.chance(70) {
                push(&mut args, "--dt", step(c));
            }
            if c.chance(15) {
                push(
                    &mut args,
                    "--point",
                    c.pick(&["0.06,0.45,0", "0,0,0", "1,2", "0,nan,0", "1e300,1e300,0"])
                        .into(),
                );
                if c.chance(50) {
                    args.push("--weighted".into());
                }
                if c.chance(30) {
                    push(
                        &mut args,
                        "--body",
                        c.pick(&["platform", "tower", "x", "battery", "head"])
                            .into(),
                    );
                }
            }
            let road = c.pick(&[
                "smooth", "harmonic", "bump", "curb", "iso8608", "profile", "x",
            ]);
            if c.chance(80) {
                push(&mut args, "--road", road.into());
                // The road's own options, mostly ordinary.
                let own: &[&str] = match road {
                    "harmonic" => &["--amplitude", "--omega"],
                    "bump" | "curb" => &["--height", "--length", "--speed"],
                    "iso8608" => &["--class", "--speed"],
                    "profile" => &["--speed"],
                    _ => &[],
                };
                for flag in own {
                    if c.chance(90) {
                        let value = match *flag {
                            "--class" => c.pick(&["A", "C", "H", "Z", ""]).to_string(),
                            "--omega" => either(c, &["30", "5", "100"], &EXTREME),
                            "--amplitude" | "--height" => {
                                either(c, &["0.02", "0.05", "-0.03"], &EXTREME)
                            }
                            "--length" => either(c, &["0.05", "1e-4", "1", "1e-6"], &EXTREME),
                            _ => either(c, &["2", "0.5", "10"], &EXTREME),
                        };
                        push(&mut args, flag, value);
                    }
                }
                if road == "profile" && c.chance(90) {
                    let rows = [
                        "distance,left,right",
                        "-5,0,0",
                        "1,0.01,0",
                        "2,0,0.02",
                        "60,0,0",
                        "3,nan,0",
                    ];
                    let text: Vec<&str> = rows.iter().copied().take(2 + c.below(5)).collect();
                    let text = text.join("\n") + "\n";
                    let text = if c.chance(30) { mutate(&text, c) } else { text };
                    files.push(("road.csv".into(), text));
                    push(&mut args, "--profile", "@/road.csv".into());
                }
            }
            for _ in 0..c.below(6) {
                match c.below(19) {
                    18 => push(
                        &mut args,
                        "--contact",
                        c.pick(&["unilateral", "bilateral", "sticky", ""]).into(),
                    ),
                    16 => push(
                        &mut args,
                        "--speed-profile",
                        c.pick(&[
                            "0:2,0.5:2,1.5:0",
                            "0:2",
                            "0:0.5,2:3",
                            "0:-1",
                            "0:2,0:1",
                            "1:2",
                            "0:1e300",
                            "0:1e-300,1e-300:1e300",
                            "bogus",
                            "0:2,",
                        ])
                        .into(),
                    ),
                    17 => push(
                        &mut args,
                        "--curvature",
                        c.pick(&["0:0,5:0.2", "0:-0.3", "0:1e300", "0:0.1,-1:0", "0:nan"])
                            .into(),
                    ),
                    0 => push(
                        &mut args,
                        "--method",
                        c.pick(&["exact", "rk4", "dopri5", "newmark"]).into(),
                    ),
                    1 => push(&mut args, "--amplitude", number(c)),
                    2 => push(&mut args, "--omega", number(c)),
                    3 => push(&mut args, "--height", number(c)),
                    4 => push(&mut args, "--length", number(c)),
                    5 => push(&mut args, "--speed", number(c)),
                    6 => push(&mut args, "--start", number(c)),
                    7 => push(
                        &mut args,
                        "--class",
                        c.pick(&["A", "C", "H", "Z", ""]).into(),
                    ),
                    8 => push(
                        &mut args,
                        "--initial",
                        c.pick(&[
                            "y=0.02",
                            "y=0.01,theta=0.01",
                            "q=1",
                            "y=nan",
                            "y",
                            "theta_w=0.1",
                            "y_camera=0.01",
                            "phi_cam0=0.02",
                        ])
                        .into(),
                    ),
                    9 => args.push(c.pick(&["--energy", "--absolute"]).into()),
                    10 => push(
                        &mut args,
                        "--slew",
                        c.pick(&[
                            "azimuth_deg=0:90",
                            "azimuth_deg=0:90,elevation_deg=0:30",
                            "bogus",
                            "azimuth_deg=0:1e300",
                        ])
                        .into(),
                    ),
                    11 => push(&mut args, "--slew-duration", number(c)),
                    12 => push(&mut args, "--rtol", number(c)),
                    13 => {
                        let rows = [
                            "distance,left,right",
                            "0,0,0",
                            "1,0.01,0",
                            "2,0,0.02",
                            "50,0,0",
                            "3,nan,0",
                        ];
                        let text: Vec<&str> = rows.iter().copied().take(2 + c.below(5)).collect();
                        files.push(("road.csv".into(), mutate(&(text.join("\n") + "\n"), c)));
                        push(&mut args, "--profile", "@/road.csv".into());
                    }
                    14 => push(&mut args, "--output", "@/out.csv".into()),
                    _ => push(
                        &mut args,
                        "--plot",
                        c.pick(&["@/out.svg", "@/out.png", "@/out.bmp"]).into(),
                    ),
                }
            }
        }
        7 | 8 => {
            args.push("frf".into());
            args.push(model(c, &mut files, &mut refuse, false, 25));
            for _ in 0..c.below(5) {
                match c.below(6) {
                    0 => push(&mut args, "--from", number(c)),
                    1 => push(&mut args, "--to", number(c)),
                    2 => push(
                        &mut args,
                        "--points",
                        c.pick(&["2", "10", "100", "0", "1", "18446744073709551615", "-3"])
                            .into(),
                    ),
                    3 => push(
                        &mut args,
                        "--suspension",
                        c.pick(&["1", "6", "0", "99", "x"]).into(),
                    ),
                    4 => push(&mut args, "--output", "@/frf.csv".into()),
                    _ => push(
                        &mut args,
                        "--plot",
                        c.pick(&["@/frf.svg", "@/frf.png"]).into(),
                    ),
                }
            }
        }
        _ if c.chance(40) => {
            args.push("limits".into());
            args.push(model(c, &mut files, &mut refuse, false, 25));
            if c.chance(60) {
                files.push(("limits.toml".into(), limits(c)));
                push(&mut args, "--limits", "@/limits.toml".into());
            }
            if c.chance(50) {
                push(
                    &mut args,
                    "--format",
                    c.pick(&["text", "json", "xml"]).into(),
                );
            }
        }
        _ => {
            args.push("map".into());
            args.push(model(c, &mut files, &mut refuse, true, 25));
            let (good, bad) = (
                ["0:180:30", "0:10:5", "0:0:1", "-90:90:45", "0:60:20"],
                [
                    "0:180:0",
                    "0:180:-1",
                    "a:b:c",
                    "1e300:1e301:1",
                    "0:1e6:1e-3",
                    "10:0:5",
                    "0:90",
                    "0:180:7",
                    "0:360:1e300",
                    "0:1e-10:1",
                    "0:2e300:1e300",
                    "-1e-7",
                    "-1e308:1e308:1e308",
                ],
            );
            let (a, e) = (either(c, &good, &bad), either(c, &good, &bad));
            push(&mut args, "--azimuth", a);
            push(&mut args, "--elevation", e);
            if c.chance(30) {
                push(
                    &mut args,
                    "--plot",
                    c.pick(&["@/map.svg", "@/map.png"]).into(),
                );
            }
        }
    }
    Case {
        args,
        files,
        refuse,
        ..Case::default()
    }
}

/// The sweep's two routes against each other at magnitudes decades from the model's values:
/// a sweep of parameters linear in M, C, K (`--vary body.mass=6.4e-7`, ranges of a few values
/// between 1e-10 and 5e10 times the unit) by the fast route (`fast.csv`, made by the setup)
/// and the same sweep with one more axis that only the rebuilt route takes (`suspension.1.x`
/// at the model's own 0.75 m: the same variants, `rebuilt.csv`). On exit 0 every variant's ω
/// and ζ agree to 1e-9 ([`agree`]); the fast route once reported ω₁ = 0.42 for 30.15 rad/s.
fn sweep_routes(c: &mut Choices<'_>) -> Case {
    let tower = c.chance(40);
    let model = if tower {
        "examples/tower.toml"
    } else {
        "examples/paper.toml"
    };
    let keys: &[&str] = &[
        "body.mass",
        "body.roll_inertia",
        "body.pitch_inertia",
        "suspension.*.damping",
        "suspension.2.stiffness",
        "suspension.*.stiffness",
        "tower.mount.*.damping",
        "tower.mount.*.stiffness",
    ];
    let text = std::fs::read_to_string(root().join(model)).expect("the example model");
    let mut spec = vec!["sweep".to_string(), "@/model.toml".to_string()];
    for _ in 0..=c.below(2) {
        let key = keys[c.below(if tower { keys.len() } else { keys.len() - 2 })];
        let mantissa = [1, 2, 3, 5][c.below(4)];
        let exponent = c.below(21) as i64 - 10;
        let range = if c.chance(50) {
            format!("{mantissa}e{exponent}")
        } else {
            let last = mantissa * (2 + c.below(4));
            format!("{mantissa}e{exponent}:{last}e{exponent}:{mantissa}e{exponent}")
        };
        spec.extend(["--vary".to_string(), format!("{key}={range}")]);
    }
    let mut fast = spec.clone();
    fast.extend(["--output".into(), "@/fast.csv".into()]);
    spec.extend(["--vary", "suspension.1.x=0.75", "--output", "@/rebuilt.csv"].map(String::from));
    Case {
        args: spec,
        files: vec![("model.toml".into(), text)],
        setup: vec![fast],
        agree: vec![("rebuilt.csv".into(), "fast.csv".into())],
        ..Case::default()
    }
}

/// Whether two sweeps' CSVs `a` and `b` of the same variants agree: row for row, both an
/// error (a message in the last field) or both results, every `omega_*` and `zeta_*` column of both
/// within 1e-9 relative.
fn agree(a: &str, b: &str) -> Result<(), String> {
    let table = |text: &str| -> (Vec<String>, Vec<String>) {
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap_or_default()
            .split(',')
            .map(String::from)
            .collect();
        (header, lines.map(String::from).collect())
    };
    let ((ha, ra), (hb, rb)) = (table(a), table(b));
    if ra.len() != rb.len() {
        return Err(format!("{} rows against {}", ra.len(), rb.len()));
    }
    let columns: Vec<(usize, usize, &String)> = ha
        .iter()
        .enumerate()
        .filter(|(_, name)| name.starts_with("omega_") || name.starts_with("zeta_"))
        .filter_map(|(i, name)| Some((i, hb.iter().position(|n| n == name)?, name)))
        .collect();
    // An error row: a quoted message, or one CSV leaves unquoted (no comma or quote in it),
    // the last field then.
    let error = |row: &str| row.contains('"') || !row.rsplit(',').next().unwrap_or("").is_empty();
    for (row, (x, y)) in ra.iter().zip(&rb).enumerate() {
        match (error(x), error(y)) {
            (true, true) => continue,
            (false, false) => {}
            _ => return Err(format!("row {row}: an error against results: {x} | {y}")),
        }
        let (fx, fy): (Vec<&str>, Vec<&str>) = (x.split(',').collect(), y.split(',').collect());
        for &(i, j, name) in &columns {
            let (u, v) = (
                fx.get(i).and_then(|f| f.parse::<f64>().ok()),
                fy.get(j).and_then(|f| f.parse::<f64>().ok()),
            );
            let (Some(u), Some(v)) = (u, v) else {
                return Err(format!("row {row}: `{name}` is not a number in both"));
            };
            if (u - v).abs() > 1e-9 * u.abs().max(v.abs()) {
                return Err(format!("row {row}: {name} = {u} against {v}"));
            }
        }
    }
    Ok(())
}

/// The check task's limits in most of [`sweep_files`]' check sweeps: two ride speeds and a
/// coarse tower envelope.
const QUICK_LIMITS: &str =
    "[ride]\nspeed = [1.0, 2.0]\npoints = 2\n[tower_envelope]\nstep_deg = 90.0\n";

/// A sweep's files resumed or merged: a small sweep A written whole (`ref.csv`, the
/// reference) and as a file or shards, damaged or not (cut anywhere, a row deleted, repeated,
/// renumbered, given a field or an open quote, a description swapped), then resumed by A or by
/// another sweep B (another range, seed, design, task, road class, shard count or model value:
/// it must be refused), or the shards merged (one perhaps missing, repeated or B's). Whatever
/// the command accepts must be the reference byte for byte.
fn sweep_files(c: &mut Choices<'_>) -> Case {
    let mut files = Vec::new();
    let base = if c.chance(50) {
        c.pick(&MODELS)
    } else {
        c.pick(&TOWER_MODELS)
    };
    let text = std::fs::read_to_string(root().join(base)).expect("a committed model");
    // The same model with one value changed (a body's or payload's first mass).
    let other = text.replacen("mass = ", "mass = 1", 1);
    files.push(("model.toml".to_string(), text));
    files.push(("other.toml".to_string(), other));
    // One or two distinct keys (an invalid variant's error row among them now and then).
    let mut keys = vec![
        [
            "suspension.*.damping=100:400:100",
            "suspension.*.damping=-100:200:100",
        ],
        ["body.mass=140:160:10", "body.mass=140:150:10"],
        [
            "suspension.*.stiffness=30000:50000:10000",
            "suspension.*.stiffness=-10000:10000:10000",
        ],
    ];
    if TOWER_MODELS.contains(&base) {
        keys.push([
            "tower.mount.*.damping=50:150:50",
            "tower.azimuth_deg=0:90:45",
        ]);
    }
    let mut spec: Vec<String> = Vec::new();
    for _ in 0..=c.below(2) {
        let key = keys.remove(c.below(keys.len()));
        spec.push("--vary".into());
        spec.push(key[c.below(2)].into());
    }
    match c.below(4) {
        0 => spec.extend(["--design", "lhs", "--samples", "7", "--seed", "2"].map(String::from)),
        1 => spec.extend(["--design", "sobol", "--samples", "6", "--seed", "5"].map(String::from)),
        _ => {}
    }
    match c.below(6) {
        0 => spec.extend(["--what", "comfort", "--class", "C", "--speed", "2"].map(String::from)),
        1 => {
            spec.extend(["--what", "check"].map(String::from));
            // Mostly a quick ride grid and envelope: the files are judged here, not the
            // checks, and the default limits cost 0.4 s a variant on a tower model.
            if c.chance(80) {
                files.push(("quick.toml".to_string(), QUICK_LIMITS.to_string()));
                spec.extend(["--limits", "@/quick.toml"].map(String::from));
            }
        }
        _ => {}
    }
    spec.extend(["--jobs".to_string(), (1 + c.below(2)).to_string()]);
    // Another sweep: one thing changed.
    let mut foreign = spec.clone();
    let mut model = "@/model.toml";
    match c.below(6) {
        0 => {
            // The first axis one step longer.
            let longer = foreign[1].split_once('=').and_then(|(key, range)| {
                let parts: Vec<f64> = range.split(':').filter_map(|p| p.parse().ok()).collect();
                (parts.len() == 3)
                    .then(|| format!("{key}={}:{}:{}", parts[0], parts[1] + parts[2], parts[2]))
            });
            foreign[1] = longer.unwrap_or_else(|| foreign[1].clone());
        }
        1 => match foreign.iter().position(|a| a == "--seed") {
            Some(at) => foreign[at + 1] = "3".into(),
            None => foreign.extend(["--design", "lhs", "--samples", "4"].map(String::from)),
        },
        2 => match foreign.iter().position(|a| a == "--class") {
            Some(at) => foreign[at + 1] = "D".into(),
            None => {
                without(&mut foreign, "--what");
                without(&mut foreign, "--limits");
                foreign.extend(
                    ["--what", "comfort", "--class", "B", "--speed", "3"].map(String::from),
                );
            }
        },
        3 => {
            if foreign.iter().any(|a| a == "--what") {
                for flag in ["--what", "--class", "--speed", "--limits"] {
                    without(&mut foreign, flag);
                }
            } else {
                foreign.extend(["--what", "check"].map(String::from));
            }
        }
        4 => foreign.extend(["--vary".to_string(), "suspension.*.x=0.1".to_string()]),
        _ => model = "@/other.toml",
    }
    let sweep = |model: &str, spec: &[String], extra: &[&str]| -> Vec<String> {
        let mut args = vec!["sweep".to_string(), model.to_string()];
        args.extend(spec.iter().cloned());
        args.extend(extra.iter().map(|a| (*a).to_string()));
        args
    };
    let mut setup = vec![sweep("@/model.toml", &spec, &["--output", "@/ref.csv"])];
    let mut damage = Vec::new();
    let lines = |c: &mut Choices<'_>| c.below(12).to_string();
    let hurt = |c: &mut Choices<'_>, file: &str, damage: &mut Vec<Vec<String>>| {
        let ops = if c.chance(50) { 0 } else { 1 + c.below(2) };
        for _ in 0..ops {
            let op = match c.below(7) {
                0 => vec!["cut".to_string(), file.into(), c.below(1001).to_string()],
                1 => vec!["delete".into(), file.into(), lines(c)],
                2 => vec!["duplicate".into(), file.into(), lines(c)],
                3 => vec!["field".into(), file.into(), lines(c)],
                4 => vec!["quote".into(), file.into(), lines(c)],
                5 => vec![
                    "renumber".into(),
                    file.into(),
                    lines(c),
                    c.pick(&["0", "1", "999", "x"]).into(),
                ],
                _ => vec!["copy".into(), "ref.csv.meta".into(), format!("{file}.meta")],
            };
            damage.push(op);
        }
    };
    let (args, same, refuse);
    if c.chance(50) {
        // Resume: the file of A (interrupted anywhere, damaged) by A or by B.
        setup.push(sweep("@/model.toml", &spec, &["--output", "@/sweep.csv"]));
        hurt(c, "sweep.csv", &mut damage);
        // (A run-out choice sequence, all zeros, keeps the simple case: A resumes A.)
        let by_b = !c.chance(60);
        args = if by_b {
            sweep(model, &foreign, &["--output", "@/sweep.csv", "--resume"])
        } else {
            sweep(
                "@/model.toml",
                &spec,
                &["--output", "@/sweep.csv", "--resume"],
            )
        };
        // A cut never empties the file ([`damage`]): another sweep's is always refused.
        refuse = by_b;
        same = vec![
            ("sweep.csv".to_string(), "ref.csv".to_string()),
            ("sweep.csv.meta".to_string(), "ref.csv.meta".to_string()),
        ];
    } else {
        // Merge: the shards of A (one perhaps B's), damaged, perhaps one missing or repeated.
        let n = 2 + c.below(2);
        let shard_of_b = if c.chance(80) { None } else { Some(c.below(n)) };
        let mut names = Vec::new();
        for k in 0..n {
            let name = format!("s{k}.csv");
            let shard = format!("{}/{n}", k + 1);
            let out = format!("@/{name}");
            setup.push(if shard_of_b == Some(k) {
                sweep(model, &foreign, &["--shard", &shard, "--output", &out])
            } else {
                sweep(
                    "@/model.toml",
                    &spec,
                    &["--shard", &shard, "--output", &out],
                )
            });
            names.push(name);
        }
        let at = c.below(n);
        let target = names[at].clone();
        hurt(c, &target, &mut damage);
        if shard_of_b == Some(at) {
            // A's description copied over B's shard forges it: the rows cannot show which
            // model computed them (docs/cli.md, sweep-merge), so that is not generated.
            damage.retain(|op| op[0] != "copy");
        }
        let mut merged: Vec<String> = names.iter().map(|n| format!("@/{n}")).collect();
        match c.below(8) {
            7 => {
                merged.remove(c.below(n));
            }
            6 => merged.push(merged[c.below(n)].clone()),
            4 | 5 => merged.reverse(),
            _ => {}
        }
        let mut all = vec!["sweep-merge".to_string()];
        all.extend(merged);
        if !c.chance(90) {
            all.extend(["--variants".to_string(), c.pick(&["4", "7", "16"]).into()]);
        }
        all.extend(["--output".to_string(), "@/all.csv".to_string()]);
        args = all;
        refuse = shard_of_b.is_some();
        same = vec![
            ("all.csv".to_string(), "ref.csv".to_string()),
            ("all.csv.meta".to_string(), "ref.csv.meta".to_string()),
        ];
    }
    Case {
        args,
        files,
        refuse,
        setup,
        damage,
        same,
        ..Case::default()
    }
}

/// `args` without `flag` and its value.
fn without(args: &mut Vec<String>, flag: &str) {
    if let Some(at) = args.iter().position(|a| a == flag) {
        args.drain(at..(at + 2).min(args.len()));
    }
}

/// Damages the case's files in `dir` by `ops`: `["cut", FILE, PERMILLE]` keeps that share of
/// its bytes (at least one: an empty file is a fresh start, not another sweep's),
/// `["delete" | "duplicate" | "field" | "quote", FILE, K]` removes, repeats, extends by a
/// field or leaves a quote open in line 1 + K mod (lines − 1) (a row, not the header),
/// `["renumber", FILE, K, V]` sets that row's variant to V, `["copy", FROM, TO]` copies a file.
fn damage(dir: &Path, ops: &[Vec<String>]) {
    for op in ops {
        let arg = |i: usize| op.get(i).map_or("", String::as_str);
        let path = dir.join(arg(1));
        if arg(0) == "copy" {
            let _ = std::fs::copy(&path, dir.join(arg(2)));
            continue;
        }
        let Ok(text) = std::fs::read(&path) else {
            continue;
        };
        let k: usize = arg(2).parse().unwrap_or(0);
        if arg(0) == "cut" {
            let keep = (text.len() * k.min(1000) / 1000).max(1).min(text.len());
            let _ = std::fs::write(&path, &text[..keep]);
            continue;
        }
        let text = String::from_utf8_lossy(&text).into_owned();
        let mut lines: Vec<String> = text.split_inclusive('\n').map(String::from).collect();
        if lines.len() < 2 {
            continue;
        }
        let at = 1 + k % (lines.len() - 1);
        let line = lines[at].trim_end_matches('\n').to_string();
        let end = if lines[at].ends_with('\n') { "\n" } else { "" };
        match arg(0) {
            "delete" => {
                lines.remove(at);
            }
            "duplicate" => lines.insert(at, format!("{line}\n")),
            "field" => lines[at] = format!("{line},1{end}"),
            // Leaves a quote open: a second one on the same line would close the first and
            // make a valid row whose message merely differs (which no merge can tell).
            "quote" if line.matches('"').count() % 2 == 0 => {
                lines[at] = format!("{line}\"{end}");
            }
            "renumber" => {
                let rest = line.split_once(',').map_or("", |(_, r)| r);
                lines[at] = format!("{},{rest}{end}", arg(3));
            }
            _ => {}
        }
        let _ = std::fs::write(&path, lines.concat());
    }
}

/// Outcomes of the campaign by subcommand (modal, simulate, frf, map, comfort, check,
/// sensitivity, sweep, export, tune, report, limits, other) and exit code
/// (0, 2), for the summary line.
static COUNTS: [[AtomicUsize; 2]; 13] = [
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
    [AtomicUsize::new(0), AtomicUsize::new(0)],
];

/// Cases whose model has payloads: run (exit 0 or 1), refused, and refused as they had to be.
static PAYLOAD_COUNTS: [AtomicUsize; 3] = [
    AtomicUsize::new(0),
    AtomicUsize::new(0),
    AtomicUsize::new(0),
];

fn count(case: &Case, code: u8) {
    let payloads = case
        .files
        .iter()
        .any(|(n, t)| n == "model.toml" && t.contains("[[payload]]"));
    if payloads {
        PAYLOAD_COUNTS[usize::from(code == 2)].fetch_add(1, Ordering::Relaxed);
        // (A sweep's file case's `refuse` is about the file, not the payloads.)
        if case.refuse && case.setup.is_empty() && code == 2 {
            PAYLOAD_COUNTS[2].fetch_add(1, Ordering::Relaxed);
        }
    }
    let command = [
        "modal",
        "simulate",
        "frf",
        "map",
        "comfort",
        "check",
        "sensitivity",
        "sweep",
        "export",
        "tune",
        "report",
        "limits",
    ]
    .iter()
    .position(|c| case.args.first().is_some_and(|a| a == c))
    .unwrap_or(12);
    COUNTS[command][usize::from(code == 2)].fetch_add(1, Ordering::Relaxed);
}

/// The first null in `limits`' JSON document `v` (at key path `at`) that its contract does
/// not name: `braking`, `accelerating`, `turning_right`, `turning_left` (no contact unloads),
/// `ride_speed_limit` (no `[ride]`) and its `check` (the ride never fails).
fn undocumented_null(v: &Value, at: &str) -> Option<String> {
    const MAY_BE_NULL: [&str; 6] = [
        "braking",
        "accelerating",
        "turning_right",
        "turning_left",
        "ride_speed_limit",
        "check",
    ];
    match v {
        Value::Null => {
            let key = at.rsplit('.').next().unwrap_or(at);
            (!MAY_BE_NULL.contains(&key)).then(|| at.to_string())
        }
        Value::Object(map) => map
            .iter()
            .find_map(|(k, x)| undocumented_null(x, &format!("{at}.{k}"))),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, x)| undocumented_null(x, &format!("{at}[{i}]"))),
        _ => None,
    }
}

/// Runs a case in a fresh directory and checks the contract; `Err` says what broke.
fn check(case: &Case, dir: &Path) -> Result<(), String> {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    for (name, text) in &case.files {
        std::fs::write(dir.join(name), text).map_err(|e| e.to_string())?;
    }
    let place = dir.to_string_lossy().into_owned();
    let with_dir = |args: &[String]| -> Vec<String> {
        std::iter::once("roverdyn".to_string())
            .chain(args.iter().map(|a| a.replace('@', &place)))
            .collect()
    };
    // The setup's outcomes are not judged, but a panic or a hang is a failure like the
    // command's; `refuse` holds only when every setup command succeeded.
    let mut setup_ok = true;
    for setup in &case.setup {
        setup_ok &= run(with_dir(setup))?.code == 0;
    }
    damage(dir, &case.damage);
    let outcome = run(with_dir(&case.args))?;
    count(case, outcome.code);
    if case.refuse && setup_ok && outcome.code != 2 {
        return Err(format!(
            "{} was not refused: exit {}",
            if case.setup.is_empty() {
                "a model with an invalid payload"
            } else {
                "another sweep's file"
            },
            outcome.code
        ));
    }
    if outcome.code == 0 {
        for (a, b) in &case.same {
            let (a, b) = (dir.join(a), dir.join(b));
            // Without the reference (its sweep was refused) there is nothing to compare.
            let Ok(reference) = std::fs::read(&b) else {
                continue;
            };
            if std::fs::read(&a).ok().as_ref() != Some(&reference) {
                return Err(format!(
                    "exit 0, but {} is not the uninterrupted sweep's {}",
                    a.display(),
                    b.display()
                ));
            }
        }
        for (a, b) in &case.agree {
            // Without the fast route's file (its sweep was refused) there is nothing to compare.
            let Ok(fast) = std::fs::read_to_string(dir.join(b)) else {
                continue;
            };
            let rebuilt = std::fs::read_to_string(dir.join(a)).map_err(|e| e.to_string())?;
            agree(&rebuilt, &fast).map_err(|why| {
                format!("exit 0, but the sweep's routes part ({a} against {b}): {why}")
            })?;
        }
    }
    if let Some(ch) = outcome
        .stderr
        .chars()
        .find(|ch| ch.is_control() && *ch != '\n')
    {
        return Err(format!(
            "stderr echoes the control character {ch:?}: {:?}",
            outcome.stderr
        ));
    }
    if outcome.code == 2 && std::env::var_os("ROVERDYN_FUZZ_VERBOSE").is_some() {
        eprintln!(
            "refused: {}",
            outcome.stderr.lines().last().unwrap_or_default()
        );
    }
    // `check` exits 1 when a limit fails and `tune` when no design passes, each with its
    // report on stdout: held to exit 0's rules.
    let is_check = case
        .args
        .first()
        .is_some_and(|a| a == "check" || a == "tune");
    match outcome.code {
        1 if is_check && outcome.stdout.is_empty() => {
            return Err("exit 1 without its report".into());
        }
        0 | 1 if outcome.code == 0 || is_check => {
            // A sweep's `error` column holds the model's messages ("got inf" is a message,
            // not a printed value): only the number columns are held to the rule.
            let numbers: String = if case.args.first().is_some_and(|a| a == "sweep") {
                outcome
                    .stdout
                    .lines()
                    .map(|l| l.split_once(",\"").map_or(l, |(head, _)| head))
                    .collect::<Vec<_>>()
                    .join("\n")
            } else {
                outcome.stdout.clone()
            };
            // `limits`' JSON writes null where its contract says so (no contact unloads, no
            // `[ride]`, a ride that never fails); anywhere else a null is a NaN serde wrote.
            let documented = case.args.first().is_some_and(|a| a == "limits");
            if let Some(doc) = documented
                .then(|| serde_json::from_str::<Value>(&numbers).ok())
                .flatten()
            {
                if let Some(place) = undocumented_null(&doc, "") {
                    return Err(format!("exit 0 printed `null` at {place}"));
                }
            }
            let bad = numbers
                .split(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '-' || ch == '.'))
                .find(|t| {
                    let t = t.to_ascii_lowercase();
                    matches!(t.as_str(), "nan" | "inf" | "-inf" | "infinity")
                        || (t == "null" && !documented)
                });
            if let Some(token) = bad {
                return Err(format!("exit 0 printed `{token}`"));
            }
            // The map's and the sweep's CSVs (and the map's summary) write shortest digits: a
            // number of more than 24 characters is a `{}` of an extreme value.
            if case
                .args
                .first()
                .is_some_and(|a| a == "map" || a == "sweep")
            {
                let long = numbers
                    .split(|ch: char| ch == ',' || ch.is_whitespace())
                    .find(|t| t.len() > 24 && t.parse::<f64>().is_ok());
                if let Some(token) = long {
                    return Err(format!(
                        "exit 0 printed a number of {} characters: {token}",
                        token.len()
                    ));
                }
            }
        }
        2 => {
            if !outcome.stdout.is_empty() {
                return Err("exit 2 with output on stdout".into());
            }
            // One `error:` line after any warnings (clap's whole help is the exception: a
            // missing subcommand).
            let lines: Vec<&str> = outcome
                .stderr
                .lines()
                .filter(|l| !l.starts_with("warning: "))
                .collect();
            let help = outcome.stderr.lines().any(|l| l.starts_with("Usage:"));
            let one_error = lines.len() == 1 && lines[0].starts_with("error: ");
            if !(help || one_error) {
                return Err(format!(
                    "exit 2 without exactly one error line: {:?}",
                    outcome.stderr
                ));
            }
        }
        other => return Err(format!("exit code {other}")),
    }
    Ok(())
}

/// Runs `args` in-process on its own thread under a watchdog: a run that computes for more
/// than ROVERDYN_FUZZ_TIMEOUT seconds (default 120) is a failure (a campaign once hung for
/// 1.5 h on one dopri5 run), saved like a panic; its thread is left behind.
fn run(args: Vec<String>) -> Result<roverdyn_cli::Outcome, String> {
    let limit = std::env::var("ROVERDYN_FUZZ_TIMEOUT")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(120u64);
    let (send, receive) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let outcome = std::panic::catch_unwind(|| roverdyn_cli::invoke(args));
        let _ = send.send(outcome);
    });
    let outcome = match receive.recv_timeout(std::time::Duration::from_secs(limit)) {
        Ok(outcome) => outcome,
        Err(_) => return Err(format!("no answer within {limit} s")),
    };
    outcome.map_err(|p| {
        let message = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| (*s).to_string()))
            .unwrap_or_default();
        format!("panicked: {message}")
    })
}

fn corpus() -> PathBuf {
    root().join("tests/fuzz-corpus")
}

/// Every input that ever failed, replayed.
#[test]
fn the_regression_corpus_passes() {
    let dir = std::env::temp_dir().join(format!("roverdyn-fuzz-corpus-{}", std::process::id()));
    let Ok(entries) = std::fs::read_dir(corpus()) else {
        return;
    };
    for entry in entries {
        let path = entry.expect("readable corpus").path();
        let text = std::fs::read_to_string(&path).expect("readable case");
        let case = Case::from_json(&serde_json::from_str(&text).expect("a JSON case"));
        if let Err(why) = check(&case, &dir) {
            panic!("{}: {why}", path.display());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The campaign: `ROVERDYN_FUZZ_CASES` inputs (default 1500) from `ROVERDYN_FUZZ_SEED`
/// (default: a fixed seed, so `cargo test` is reproducible; `cargo xtask fuzz` varies it).
#[test]
fn generated_inputs_keep_the_contract() {
    let cases: u32 = std::env::var("ROVERDYN_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1500);
    let seed: u64 = std::env::var("ROVERDYN_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20261215);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 2000,
        max_shrink_time: 120_000,
        ..Config::default()
    };
    // A panic is caught and reported as the case's failure: the default hook would print a
    // backtrace for every shrinking step.
    std::panic::set_hook(Box::new(|_| {}));
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes));
    let dir = std::env::temp_dir().join(format!("roverdyn-fuzz-{}-{seed}", std::process::id()));
    // Up to 64 choices: a model with payloads takes about ten per payload.
    let result = runner.run(&proptest::collection::vec(any::<u32>(), 0..64), |choices| {
        let case = build(&mut Choices {
            values: &choices,
            next: 0,
        });
        check(&case, &dir).map_err(|why| TestCaseError::fail(format!("{why}\n{}", case.to_json())))
    });
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(e) = result {
        // Keep the shrunk input for the corpus.
        let message = e.to_string();
        let case = message.find("{\"args\"").and_then(|start| {
            serde_json::Deserializer::from_str(&message[start..])
                .into_iter::<Value>()
                .next()?
                .ok()
        });
        if let Some(case) = case {
            let name = format!("case-{seed}-{}.json", std::process::id());
            let _ = std::fs::create_dir_all(corpus());
            let _ = std::fs::write(corpus().join(&name), format!("{case}\n"));
            eprintln!("saved tests/fuzz-corpus/{name}");
        }
        // The panic hook above is silent: say why here.
        eprintln!("{message}");
        panic!("{message}");
    }
    let summary: Vec<String> = [
        "modal",
        "simulate",
        "frf",
        "map",
        "comfort",
        "check",
        "sensitivity",
        "sweep",
        "export",
        "tune",
        "report",
        "limits",
        "other",
    ]
    .iter()
    .zip(&COUNTS)
    .map(|(name, [ok, err])| {
        let load =
            |a: &std::sync::atomic::AtomicUsize| a.load(std::sync::atomic::Ordering::Relaxed);
        format!("{name} {} ok / {} refused", load(ok), load(err))
    })
    .collect();
    let payloads = |i: usize| PAYLOAD_COUNTS[i].load(Ordering::Relaxed);
    eprintln!(
        "fuzz: {cases} inputs from seed {seed}, no failure ({}; models with payloads {} ok / {} refused, {} of them with a fault that must be refused)",
        summary.join(", "),
        payloads(0),
        payloads(1),
        payloads(2)
    );
}
