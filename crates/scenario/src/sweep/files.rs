//! The sweep's files: `--resume` (continue an interrupted `--output` file in place) and
//! `sweep-merge` (join the shards' files, streaming, checking that no variant is missing or
//! repeated).

use crate::error::ScenarioError;

/// Opens `path` to continue a sweep: its header must be `header`; a partial last line (the
/// run was interrupted while writing it) is cut; the next variant is the one after the last
/// complete row's, which must belong to `shard`. A missing or empty file starts afresh.
/// Returns (the file, positioned at its end; the first variant to compute; the last one found).
///
/// # Errors
/// [`ScenarioError::Range`] naming the file when it cannot be read or written, its header is
/// not `header`, it ends without a complete line, or its last row has no variant number or
/// belongs to another shard.
pub fn resume(
    path: &std::path::Path,
    header: &str,
    shard: (u64, u64),
) -> Result<(std::fs::File, u64, Option<u64>), ScenarioError> {
    use std::io::{Read, Seek, SeekFrom, Write};
    let refuse = |message: String| ScenarioError::Range {
        place: path.display().to_string(),
        message,
    };
    let at = |e: std::io::Error| refuse(format!("cannot continue the CSV: {e}"));
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(at)?;
    let length = file.metadata().map_err(at)?.len();
    if length == 0 {
        file.write_all(header.as_bytes()).map_err(at)?;
        return Ok((file, 0, None));
    }
    let mut head = vec![0u8; header.len().min(length as usize)];
    file.read_exact(&mut head).map_err(at)?;
    if head != header.as_bytes() {
        return Err(refuse(
            "--resume: the file's header is not this sweep's (other keys, model or task)".into(),
        ));
    }
    // The last complete line: search back from the end in blocks.
    let tail_len = length.min(1 << 16);
    file.seek(SeekFrom::Start(length - tail_len)).map_err(at)?;
    let mut tail = vec![0u8; tail_len as usize];
    file.read_exact(&mut tail).map_err(at)?;
    let end = tail
        .iter()
        .rposition(|b| *b == b'\n')
        .map(|i| length - tail_len + i as u64 + 1)
        .ok_or_else(|| refuse("--resume: no complete line at the end".into()))?;
    let body = &tail[..(end - (length - tail_len)) as usize];
    let last_line = body[..body.len() - 1]
        .rsplit(|b| *b == b'\n')
        .next()
        .unwrap_or_default();
    let last = if end <= header.len() as u64 {
        None
    } else {
        let text = String::from_utf8_lossy(last_line);
        let v = text
            .split(',')
            .next()
            .and_then(|v| v.parse::<u64>().ok())
            .ok_or_else(|| refuse("--resume: the last row has no variant number".into()))?;
        if v % shard.1 != shard.0 - 1 {
            return Err(refuse(format!(
                "--resume: the last row is variant {v}, not of shard {}/{}",
                shard.0, shard.1
            )));
        }
        Some(v)
    };
    file.set_len(end).map_err(at)?;
    file.seek(SeekFrom::End(0)).map_err(at)?;
    Ok((file, last.map_or(0, |v| v + 1), last))
}

/// Merges shard CSVs of one design (each sorted by `variant`, as `sweep` writes them) into one,
/// streaming: the headers must be equal, and the variants together must be 0, 1, …, N − 1
/// with none repeated (N = `variants` when given, else one past the largest). Hands the text
/// to `sink`; returns N.
///
/// # Errors
/// [`ScenarioError::Range`] naming the file and line of a different header, a row without a
/// variant number, a file out of order, a repeated or a missing variant; a read error.
pub fn merge(
    inputs: Vec<(String, Box<dyn std::io::BufRead>)>,
    variants: Option<u64>,
    sink: &mut dyn FnMut(&str) -> Result<(), ScenarioError>,
) -> Result<u64, ScenarioError> {
    struct Input {
        name: String,
        lines: std::io::Lines<Box<dyn std::io::BufRead>>,
        line: usize,
        head: Option<(u64, String)>,
    }
    let error = |place: String, message: String| ScenarioError::Range { place, message };
    let advance = |input: &mut Input| -> Result<(), ScenarioError> {
        let previous = input.head.as_ref().map(|(v, _)| *v);
        input.head = match input.lines.next() {
            None => None,
            Some(line) => {
                let line = line.map_err(|e| error(input.name.clone(), e.to_string()))?;
                input.line += 1;
                let variant = line
                    .split(',')
                    .next()
                    .and_then(|v| v.parse::<u64>().ok())
                    .ok_or_else(|| {
                        error(
                            format!("{} line {}", input.name, input.line),
                            "the row does not start with a variant number".into(),
                        )
                    })?;
                if previous.is_some_and(|p| variant <= p) {
                    return Err(error(
                        format!("{} line {}", input.name, input.line),
                        format!(
                            "variant {variant} after {}: the file is not sorted (or repeats a variant)",
                            previous.unwrap_or(0)
                        ),
                    ));
                }
                Some((variant, line))
            }
        };
        Ok(())
    };
    if inputs.is_empty() {
        return Err(error("sweep-merge".into(), "give at least one CSV".into()));
    }
    let mut open = Vec::with_capacity(inputs.len());
    let mut header: Option<(String, String)> = None;
    for (name, reader) in inputs {
        let mut lines = std::io::BufRead::lines(reader);
        let first = lines
            .next()
            .transpose()
            .map_err(|e| error(name.clone(), e.to_string()))?
            .ok_or_else(|| error(name.clone(), "the file is empty (no header)".into()))?;
        match &header {
            None => header = Some((name.clone(), first)),
            Some((first_name, h)) if *h != first => {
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
            lines,
            line: 1,
            head: None,
        };
        advance(&mut input)?;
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
        let (variant, line) = open[k].head.take().unwrap_or_default();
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
        block.push_str(&line);
        block.push('\n');
        if block.len() > 1 << 20 {
            sink(&block)?;
            block.clear();
        }
        expected += 1;
        advance(&mut open[k])?;
    }
    sink(&block)?;
    if let Some(n) = variants {
        if expected != n {
            return Err(error(
                "sweep-merge".into(),
                format!(
                    "{expected} variants merged, the design has {n}: variants {expected}.. are missing"
                ),
            ));
        }
    }
    Ok(expected)
}
