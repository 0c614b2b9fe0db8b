//! The sweep's files: the description beside each `--output` file (`OUTPUT.meta`:
//! [`SweepMeta`], which sweep wrote it), `--resume` (continue an interrupted file in place
//! after checking that it is this sweep's and every row it keeps) and `sweep-merge` (join the
//! shards' files, streaming, checking that they are shards of one sweep, that every row is
//! whole and that no variant is missing or repeated).
//!
//! The CSV itself stays a plain table (its first line the header, one line per variant), so
//! that `pandas.read_csv`, numpy and the `csv` module read it as they always did; what
//! identifies the sweep is the sidecar, a small TOML document.

use std::io::BufRead;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Sweep, first_of_shard};
use crate::error::ScenarioError;

/// The format of [`SweepMeta`] this build writes and reads.
pub const META_FORMAT: u32 = 1;

/// What a sweep's CSV file belongs to: written beside it as `OUTPUT.meta` (TOML) by
/// `sweep --output`, checked by `--resume` (every field) and by `sweep-merge` (every field but
/// `shard`; the merged file's is `1/1`). Two runs with equal descriptions write the same rows.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepMeta {
    /// The description's format ([`META_FORMAT`]).
    pub roverdyn_sweep: u32,
    /// The model file as the command named it: information, not compared (a model moved or
    /// renamed is the same model).
    pub model_file: String,
    /// The model as a value: [`digest`] of its canonical text (`Platform::to_toml_string`),
    /// so a comment or the order of keys does not matter, a value does.
    pub model: String,
    /// The axes, `KEY=FROM:TO:STEP` in shortest digits ([`super::Vary::canonical`]).
    pub vary: Vec<String>,
    /// `grid`, or `lhs samples N seed S`, or `sobol samples N seed S`.
    pub design: String,
    /// `modal`, `comfort class C speed V …` or `check limits <digest>`.
    pub task: String,
    /// The variants of the whole design.
    pub variants: u64,
    /// `K/N`: the variants v with v mod N = K − 1.
    pub shard: String,
}

impl SweepMeta {
    /// The description as the `.meta` file holds it, with a comment saying what it is (the
    /// same for a sweep's file and for its shards merged).
    #[must_use]
    pub fn to_toml(&self) -> String {
        format!(
            "# The sweep that wrote the CSV beside this file: `roverdyn sweep --resume` and `sweep-merge` check it.\n{}",
            toml::to_string(self).unwrap_or_default()
        )
    }

    /// Reads the description in the file `meta` (a CSV's [`meta_path`]).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] naming `meta` when it cannot be read, is not a description or
    /// of another format.
    pub fn read(meta: &Path) -> Result<Self, ScenarioError> {
        let refuse = |message: String| ScenarioError::Range {
            place: meta.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(meta).map_err(|e| {
            refuse(format!(
                "cannot read the sweep's description ({e}): `sweep --output` writes it beside the CSV"
            ))
        })?;
        let meta: Self = toml::from_str(&text)
            .map_err(|e| refuse(format!("not a sweep's description: {}", e.message().trim())))?;
        if meta.roverdyn_sweep != META_FORMAT {
            return Err(refuse(format!(
                "a description of format {}, this roverdyn reads format {META_FORMAT}",
                meta.roverdyn_sweep
            )));
        }
        Ok(meta)
    }

    /// The first field in which `self` and `other` differ (with `shard` or not): its name and
    /// both values.
    #[must_use]
    pub fn difference(&self, other: &Self, shard: bool) -> Option<(&'static str, String, String)> {
        let fields = |m: &Self| {
            [
                ("format", m.roverdyn_sweep.to_string()),
                ("model", format!("{} (of {})", m.model, m.model_file)),
                ("vary", m.vary.join(" ")),
                ("design", m.design.clone()),
                ("task", m.task.clone()),
                ("variants", m.variants.to_string()),
                ("shard", m.shard.clone()),
            ]
        };
        let (mine, theirs) = (fields(self), fields(other));
        let same_model = self.model == other.model;
        mine.into_iter()
            .zip(theirs)
            .filter(|((name, _), _)| shard || *name != "shard")
            .find(|((name, a), (_, b))| {
                if *name == "model" {
                    !same_model
                } else {
                    a != b
                }
            })
            .map(|((name, a), (_, b))| (name, a, b))
    }

    /// The shard (K, N) the description names.
    fn shard(&self) -> Option<(u64, u64)> {
        let (k, n) = self.shard.split_once('/')?;
        let (k, n) = (k.parse::<u64>().ok()?, n.parse::<u64>().ok()?);
        (n > 0 && (1..=n).contains(&k)).then_some((k, n))
    }
}

/// The description file of the CSV `csv`: `csv` with `.meta` appended (`sweep.csv.meta`).
#[must_use]
pub fn meta_path(csv: &Path) -> PathBuf {
    let mut name = csv.file_name().map(ToOwned::to_owned).unwrap_or_default();
    name.push(".meta");
    csv.with_file_name(name)
}

/// A digest of `text` (FNV-1a, 64 bits, as `fnv1a64:` and 16 hexadecimal digits): tells one
/// model or limits value from another, not a defence against a forger.
#[must_use]
pub fn digest(text: &str) -> String {
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    for byte in text.bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{hash:016x}")
}

/// The fields of one row (without its line end) as `sweep` writes them: a field is plain (no
/// comma, no quote) or in double quotes with inner quotes doubled; quoted fields keep their
/// quotes.
///
/// # Errors
/// What is wrong with the row: a quote in a plain field, text after a closing quote, a quote
/// that is not closed.
pub(super) fn fields(row: &str) -> Result<Vec<&str>, String> {
    let bytes = row.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    loop {
        let mut end = start;
        if bytes.get(start) == Some(&b'"') {
            end += 1;
            loop {
                match bytes.get(end) {
                    None => {
                        return Err(format!(
                            "field {} opens a quote that the row does not close",
                            out.len() + 1
                        ));
                    }
                    Some(b'"') if bytes.get(end + 1) == Some(&b'"') => end += 2,
                    Some(b'"') => {
                        end += 1;
                        break;
                    }
                    Some(_) => end += 1,
                }
            }
            if !matches!(bytes.get(end), None | Some(b',')) {
                return Err(format!(
                    "field {} has text after its closing quote",
                    out.len() + 1
                ));
            }
        } else {
            while let Some(&b) = bytes.get(end) {
                match b {
                    b',' => break,
                    b'"' => {
                        return Err(format!(
                            "field {} has a quote inside an unquoted value",
                            out.len() + 1
                        ));
                    }
                    _ => end += 1,
                }
            }
        }
        out.push(&row[start..end]);
        if end >= bytes.len() {
            return Ok(out);
        }
        start = end + 1;
    }
}

/// Checks the fields of a row after its values — the task's results under `columns`, then
/// `error` — as `sweep` writes them: finite numbers (`true`/`false` under `pass`) and an empty
/// error, or no numbers at all and a non-empty error in double quotes.
///
/// # Errors
/// What does not match.
pub(super) fn check_results(fields: &[&str], columns: &[impl AsRef<str>]) -> Result<(), String> {
    let Some((error, numbers)) = fields.split_last() else {
        return Err("the row has no `error` field".into());
    };
    let names = columns.iter().map(AsRef::as_ref);
    if error.is_empty() {
        for (field, column) in numbers.iter().zip(names) {
            let fine = if column == "pass" {
                matches!(*field, "true" | "false")
            } else {
                field.parse::<f64>().is_ok_and(f64::is_finite)
            };
            if !fine {
                return Err(format!("`{column}` is `{field}`, not a number"));
            }
        }
        Ok(())
    } else if !(error.len() > 2 && error.starts_with('"') && error.ends_with('"')) {
        Err(format!(
            "the error `{error}` is not a message in double quotes"
        ))
    } else if let Some(column) = numbers
        .iter()
        .zip(names)
        .find_map(|(field, column)| (!field.is_empty()).then_some(column))
    {
        Err(format!("an error row with a value in `{column}`"))
    } else {
        Ok(())
    }
}

/// A variant number as `sweep` writes it (decimal digits, no sign).
fn variant_number(field: &str) -> Option<u64> {
    (!field.is_empty() && field.bytes().all(|b| b.is_ascii_digit()))
        .then(|| field.parse().ok())
        .flatten()
}

/// Reads the next line of `reader` into `line` (cleared first), with its `\n` if it has one.
/// Returns false at the end.
fn next_line(reader: &mut dyn BufRead, line: &mut Vec<u8>) -> std::io::Result<bool> {
    line.clear();
    Ok(reader.read_until(b'\n', line)? > 0)
}

/// A file opened to continue a sweep ([`resume`]).
#[derive(Debug)]
pub struct Resumed {
    /// The file, positioned at its end (after its last complete row).
    pub file: std::fs::File,
    /// The first variant to compute.
    pub next: u64,
    /// The last variant the file holds.
    pub last: Option<u64>,
    /// The file was missing or empty: nothing is written yet, neither its description nor the
    /// header.
    pub fresh: bool,
}

/// Opens `path` to continue `sweep`'s shard `shard`: a missing or empty file starts afresh
/// (the caller writes the description and the header). Otherwise the description beside it
/// (`OUTPUT.meta`) must be this sweep's, field for field; its header must be this sweep's;
/// every row it keeps must be whole, in the shard's order (its first variant, then every
/// N-th), with the variant's values and well-formed numbers or an error; a partial last line
/// (the run was interrupted while writing it) is cut.
///
/// # Errors
/// [`ScenarioError::Range`] naming the file (and line) when it cannot be read or written, its
/// description is missing or another sweep's, its header is not `header`, or a row it would
/// keep is damaged, out of order or of another design.
pub fn resume(path: &Path, sweep: &Sweep, shard: (u64, u64)) -> Result<Resumed, ScenarioError> {
    use std::io::{Seek, SeekFrom};
    let refuse = |place: String, message: String| ScenarioError::Range {
        place,
        message: format!("--resume: {message}"),
    };
    let name = path.display().to_string();
    let at = |e: std::io::Error| refuse(name.clone(), format!("cannot continue the CSV: {e}"));
    let header = sweep.header();
    let meta = sweep.meta(shard);
    let meta_file = meta_path(path);
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(at)?;
    let length = file.metadata().map_err(at)?.len();
    if length == 0 {
        return Ok(Resumed {
            file,
            next: first_of_shard(shard, 0),
            last: None,
            fresh: true,
        });
    }
    if !meta_file.exists() {
        return Err(refuse(
            name.clone(),
            format!(
                "no {} beside the file, so nothing tells that its rows are this sweep's (`sweep --output` writes it; remove the file or run without --resume)",
                meta_file.display()
            ),
        ));
    }
    let found = SweepMeta::read(&meta_file).map_err(|e| match e {
        ScenarioError::Range { place, message } => refuse(place, message),
        other => other,
    })?;
    if let Some((field, theirs, mine)) = found.difference(&meta, true) {
        return Err(refuse(
            meta_file.display().to_string(),
            format!("the file is another sweep's: its {field} is `{theirs}`, this run's `{mine}`"),
        ));
    }
    let mut reader = std::io::BufReader::with_capacity(1 << 20, &mut file);
    let mut line = Vec::new();
    next_line(&mut reader, &mut line).map_err(at)?;
    if line != header.as_bytes() {
        return Err(refuse(
            format!("{name} line 1"),
            "the file's header is not this sweep's (other keys, model or task)".into(),
        ));
    }
    let columns = header.trim_end().split(',').count();
    let mut kept = line.len() as u64;
    let (mut expected, mut last) = (first_of_shard(shard, 0), None);
    let mut number = 1;
    while next_line(&mut reader, &mut line).map_err(at)? {
        number += 1;
        // The last line without its line end is the row the interrupted run was writing.
        let Some(row) = line.strip_suffix(b"\n") else {
            break;
        };
        let place = || format!("{name} line {number}");
        let row = std::str::from_utf8(row)
            .map_err(|_| refuse(place(), "the row is not UTF-8 text".into()))?;
        let fields = fields(row).map_err(|why| refuse(place(), why))?;
        if fields.len() != columns {
            return Err(refuse(
                place(),
                format!("{} fields, the header has {columns}", fields.len()),
            ));
        }
        let variant = variant_number(fields[0]).ok_or_else(|| {
            refuse(
                place(),
                "the row does not start with a variant number".into(),
            )
        })?;
        if expected >= sweep.variants() {
            return Err(refuse(
                place(),
                format!(
                    "variant {variant} after the shard's last: the design has {} variants",
                    sweep.variants()
                ),
            ));
        }
        if variant != expected {
            return Err(refuse(
                place(),
                format!(
                    "variant {variant} where shard {}/{} has variant {expected}",
                    shard.0, shard.1
                ),
            ));
        }
        sweep
            .check_row(variant, &fields)
            .map_err(|why| refuse(place(), format!("variant {variant}: {why}")))?;
        kept += line.len() as u64;
        last = Some(variant);
        expected = variant.saturating_add(shard.1);
    }
    drop(reader);
    file.set_len(kept).map_err(at)?;
    file.seek(SeekFrom::End(0)).map_err(at)?;
    Ok(Resumed {
        file,
        next: expected,
        last,
        fresh: false,
    })
}

/// One shard's file for [`merge`]: its name in messages, its rows and its description.
pub struct MergeInput {
    /// The file's name in messages.
    pub name: String,
    /// The CSV.
    pub rows: Box<dyn BufRead>,
    /// The description beside it ([`SweepMeta::read`] of [`meta_path`]).
    pub meta: SweepMeta,
}

impl std::fmt::Debug for MergeInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MergeInput")
            .field("name", &self.name)
            .field("meta", &self.meta)
            .finish_non_exhaustive()
    }
}

/// Merges shard CSVs of one sweep (each sorted by `variant`, as `sweep` writes them) into one,
/// streaming. The descriptions must be equal but for the shard, the headers equal, every row
/// whole (a line end, its header's number of fields, quotes closed), in its file's shard and
/// in order; the variants together must be 0, 1, …, N − 1 with none repeated, N the
/// descriptions' `variants` (`variants`, when given, must be that N). Hands the text to
/// `sink`; returns the merged file's description (shard `1/1`).
///
/// # Errors
/// [`ScenarioError::Range`] naming the file (and line) of another sweep's description, a
/// different header, a damaged row, a row of another shard, a file out of order, a repeated or
/// a missing variant; `--variants` for a count that is not the design's; a read error.
pub fn merge(
    inputs: Vec<MergeInput>,
    variants: Option<u64>,
    sink: &mut dyn FnMut(&str) -> Result<(), ScenarioError>,
) -> Result<SweepMeta, ScenarioError> {
    let error = |place: String, message: String| ScenarioError::Range { place, message };
    let Some(first) = inputs.first() else {
        return Err(error("sweep-merge".into(), "give at least one CSV".into()));
    };
    let first_name = first.name.clone();
    let mut merged = first.meta.clone();
    merged.shard = "1/1".into();
    let design = merged.variants;
    if let Some(n) = variants.filter(|n| *n != design) {
        return Err(error(
            format!("--variants {n}"),
            format!(
                "the shards' sweep has {design} variants ({}.meta)",
                first.name
            ),
        ));
    }
    let mut columns = Columns::default();
    let mut header: Option<(String, String)> = None;
    let mut open = Vec::with_capacity(inputs.len());
    let mut line = Vec::new();
    for input in inputs {
        let MergeInput {
            name,
            mut rows,
            meta,
        } = input;
        if let Some((field, theirs, mine)) = meta.difference(&merged, false) {
            return Err(error(
                format!("{name}.meta"),
                format!(
                    "another sweep than {first_name}'s: its {field} is `{theirs}`, not `{mine}`"
                ),
            ));
        }
        let shard = meta.shard().ok_or_else(|| {
            error(
                format!("{name}.meta"),
                format!("`shard = {:?}` is not K/N", meta.shard),
            )
        })?;
        let read = |e: std::io::Error| error(name.clone(), e.to_string());
        if !next_line(&mut *rows, &mut line).map_err(read)? {
            return Err(error(name.clone(), "the file is empty (no header)".into()));
        }
        let first_line = String::from_utf8(std::mem::take(&mut line)).map_err(|_| {
            error(
                format!("{name} line 1"),
                "the header is not UTF-8 text".into(),
            )
        })?;
        let Some(text) = first_line.strip_suffix('\n') else {
            return Err(error(
                format!("{name} line 1"),
                "the header is cut (no line end)".into(),
            ));
        };
        match &header {
            None => {
                let names = fields(text).map_err(|why| error(format!("{name} line 1"), why))?;
                let keys = merged.vary.len();
                if names.len() < keys + 2
                    || names[0] != "variant"
                    || names[names.len() - 1] != "error"
                {
                    return Err(error(
                        format!("{name} line 1"),
                        format!(
                            "not a sweep's header of {keys} keys (variant, the keys, the results, error)"
                        ),
                    ));
                }
                columns = Columns {
                    count: names.len(),
                    keys,
                    results: names[1 + keys..names.len() - 1]
                        .iter()
                        .map(|n| (*n).to_string())
                        .collect(),
                };
                header = Some((name.clone(), text.to_string()));
            }
            Some((first_name, h)) if h != text => {
                return Err(error(
                    format!("{name} line 1"),
                    format!(
                        "the header differs from {first_name}'s: not a shard of the same sweep"
                    ),
                ));
            }
            Some(_) => {}
        }
        let mut input = Input {
            name,
            rows,
            line: 1,
            shard,
            head: None,
            last: None,
        };
        advance(&mut input, &mut line, &columns, design)?;
        open.push(input);
    }
    let (_, header) = header.unwrap_or_default();
    sink(&format!("{header}\n"))?;
    let mut expected = 0u64;
    let mut block = String::new();
    // The input whose next variant is smallest (a handful of shards: a scan is enough).
    while let Some(k) = (0..open.len())
        .filter(|&k| open[k].head.is_some())
        .min_by_key(|&k| open[k].head.as_ref().map(|(v, _)| *v))
    {
        let (variant, row) = open[k].head.take().unwrap_or_default();
        if variant != expected {
            let message = if variant < expected {
                format!("variant {variant} appears in more than one file")
            } else {
                format!("variant {expected} is missing (the next one is {variant})")
            };
            return Err(error(
                format!("{} line {}", open[k].name, open[k].line),
                message,
            ));
        }
        block.push_str(&row);
        block.push('\n');
        if block.len() > 1 << 20 {
            sink(&block)?;
            block.clear();
        }
        expected += 1;
        advance(&mut open[k], &mut line, &columns, design)?;
    }
    sink(&block)?;
    if expected != design {
        return Err(error(
            "sweep-merge".into(),
            format!(
                "{expected} variants merged, the design has {design}: variants {expected}.. are missing"
            ),
        ));
    }
    Ok(merged)
}

/// A shard being merged: its file's name, rows and shard, the line last read, the next row
/// (its variant and text) and the last variant taken from it.
struct Input {
    name: String,
    rows: Box<dyn BufRead>,
    line: usize,
    shard: (u64, u64),
    head: Option<(u64, String)>,
    last: Option<u64>,
}

/// The header's shape: its number of fields, of keys, and the results' names.
#[derive(Debug, Default)]
struct Columns {
    count: usize,
    keys: usize,
    results: Vec<String>,
}

/// Reads `input`'s next row into its head, checked: a whole line of the header's fields
/// starting with a variant number below `design`, of the file's shard, after the one before,
/// its values finite numbers and its results as [`check_results`] wants them.
fn advance(
    input: &mut Input,
    line: &mut Vec<u8>,
    columns: &Columns,
    design: u64,
) -> Result<(), ScenarioError> {
    let previous = input.head.as_ref().map(|(v, _)| *v).or(input.last);
    let read = |e: std::io::Error| ScenarioError::Range {
        place: input.name.clone(),
        message: e.to_string(),
    };
    if !next_line(&mut *input.rows, line).map_err(read)? {
        input.head = None;
        return Ok(());
    }
    input.line += 1;
    let place = format!("{} line {}", input.name, input.line);
    let refuse = |message: String| ScenarioError::Range {
        place: place.clone(),
        message,
    };
    let Some(row) = line.strip_suffix(b"\n") else {
        return Err(refuse(
            "the row is cut (no line end): its shard's run did not finish (`sweep --resume` completes it)".into(),
        ));
    };
    let row = std::str::from_utf8(row).map_err(|_| refuse("the row is not UTF-8 text".into()))?;
    let found = fields(row).map_err(refuse)?;
    if found.len() != columns.count {
        return Err(refuse(format!(
            "{} fields, the header has {}",
            found.len(),
            columns.count
        )));
    }
    let variant = variant_number(found[0])
        .ok_or_else(|| refuse("the row does not start with a variant number".into()))?;
    if variant >= design {
        return Err(refuse(format!(
            "variant {variant} is beyond the design's {design} variants"
        )));
    }
    let (k, n) = input.shard;
    if variant % n != k - 1 {
        return Err(refuse(format!(
            "variant {variant} is not of the file's shard {k}/{n}"
        )));
    }
    if let Some(p) = previous.filter(|p| variant <= *p) {
        return Err(refuse(format!(
            "variant {variant} after {p}: the file is not sorted (or repeats a variant)"
        )));
    }
    if let Some(field) = found[1..=columns.keys]
        .iter()
        .find(|f| !f.parse::<f64>().is_ok_and(f64::is_finite))
    {
        return Err(refuse(format!(
            "variant {variant}: a value `{field}` that is not a number"
        )));
    }
    check_results(&found[1 + columns.keys..], &columns.results)
        .map_err(|why| refuse(format!("variant {variant}: {why}")))?;
    input.last = Some(variant);
    input.head = Some((variant, row.to_string()));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows split as `sweep` writes them: plain and quoted fields (inner quotes doubled,
    /// commas inside kept), and each kind of damage named.
    #[test]
    fn rows_split_into_their_fields() {
        assert_eq!(
            fields("0,1.5,,\"a, \"\"b\"\"\"").unwrap(),
            ["0", "1.5", "", "\"a, \"\"b\"\"\""]
        );
        assert_eq!(fields("").unwrap(), [""]);
        assert_eq!(fields("1,").unwrap(), ["1", ""]);
        for (row, why) in [
            (
                "0,\"open",
                "field 2 opens a quote that the row does not close",
            ),
            ("0,\"a\"b", "field 2 has text after its closing quote"),
            ("0,a\"b", "field 2 has a quote inside an unquoted value"),
        ] {
            assert_eq!(fields(row).unwrap_err(), why, "{row}");
        }
        assert_eq!(variant_number("12"), Some(12));
        for bad in ["", "+1", "-1", "1.0", "x"] {
            assert_eq!(variant_number(bad), None, "{bad}");
        }
    }

    /// The description reads back as written, names the first field that differs, and its
    /// file is the CSV's name with `.meta`.
    #[test]
    fn a_description_reads_back_and_names_what_differs() {
        let meta = SweepMeta {
            roverdyn_sweep: META_FORMAT,
            model_file: "examples/paper.toml".into(),
            model: digest("[body]\nmass = 1.0\n"),
            vary: vec!["suspension.*.damping=100:800:100".into()],
            design: "lhs samples 8 seed 1".into(),
            task: "modal".into(),
            variants: 8,
            shard: "2/3".into(),
        };
        let dir = std::env::temp_dir().join(format!("roverdyn-meta-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = meta_path(&dir.join("sweep.csv"));
        assert_eq!(path, dir.join("sweep.csv.meta"));
        std::fs::write(&path, meta.to_toml()).unwrap();
        assert_eq!(SweepMeta::read(&path).unwrap(), meta);
        assert_eq!(meta.shard(), Some((2, 3)));
        let mut other = meta.clone();
        other.model_file = "elsewhere/paper.toml".into();
        assert_eq!(
            meta.difference(&other, true),
            None,
            "the path is information"
        );
        other.shard = "1/3".into();
        assert_eq!(meta.difference(&other, false), None);
        assert_eq!(
            meta.difference(&other, true),
            Some(("shard", "2/3".into(), "1/3".into()))
        );
        other.design = "lhs samples 8 seed 2".into();
        assert_eq!(meta.difference(&other, true).unwrap().0, "design");
        std::fs::write(&path, "roverdyn_sweep = 2\n").unwrap();
        assert!(
            SweepMeta::read(&path)
                .unwrap_err()
                .to_string()
                .contains("not a sweep's description")
        );
        std::fs::remove_dir_all(&dir).unwrap();
        assert_ne!(digest("a"), digest("b"));
        assert_eq!(digest(""), "fnv1a64:cbf29ce484222325");
    }
}
