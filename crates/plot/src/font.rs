//! The embedded font's horizontal metrics, read from its `cmap` (format 4: the Basic
//! Multilingual Plane) and `hmtx` tables: how wide a text is set, without laying it out.

use std::sync::OnceLock;

/// Advance widths of the embedded font in font units.
#[derive(Debug)]
pub struct Metrics {
    /// Font units per em (`head`).
    pub units_per_em: u16,
    /// Advance width per glyph id (`hmtx`; ids past the table take its last width).
    advances: Vec<u16>,
    /// The `cmap` format-4 segments: (first, last, delta, glyph ids in the glyph array or
    /// `None` for delta-mapped segments).
    segments: Vec<Segment>,
    /// The format-4 subtable's glyph id array (indexed through `id_range_offset`).
    glyph_ids: Vec<u16>,
}

#[derive(Debug, Clone, Copy)]
struct Segment {
    start: u16,
    end: u16,
    delta: u16,
    /// Index into `glyph_ids` of the glyph of `start`, when the segment maps through it.
    first_id: Option<usize>,
}

impl Metrics {
    /// Advance width of `c` in font units (that of glyph 0, the missing-glyph box, when the font
    /// has no glyph for it).
    pub fn advance(&self, c: char) -> u16 {
        let glyph = u16::try_from(u32::from(c))
            .ok()
            .and_then(|code| self.glyph(code))
            .unwrap_or(0);
        let last = self.advances.last().copied().unwrap_or(0);
        self.advances
            .get(usize::from(glyph))
            .copied()
            .unwrap_or(last)
    }

    fn glyph(&self, code: u16) -> Option<u16> {
        let s = self.segments.iter().find(|s| s.end >= code)?;
        if code < s.start {
            return None;
        }
        let id = match s.first_id {
            None => code,
            Some(first) => {
                let id = *self.glyph_ids.get(first + usize::from(code - s.start))?;
                if id == 0 {
                    return None;
                }
                id
            }
        };
        Some(id.wrapping_add(s.delta))
    }
}

/// The embedded font's metrics, read once.
///
/// # Panics
/// If the embedded font lacks its `head`, `hhea`, `hmtx` or a format-4 `cmap` (it has them: a
/// unit test reads it).
pub fn metrics() -> &'static Metrics {
    static METRICS: OnceLock<Metrics> = OnceLock::new();
    METRICS.get_or_init(|| read(crate::FONT).expect("the embedded font has its metrics"))
}

fn u16_at(data: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_be_bytes([*data.get(at)?, *data.get(at + 1)?]))
}

fn u32_at(data: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_be_bytes([
        *data.get(at)?,
        *data.get(at + 1)?,
        *data.get(at + 2)?,
        *data.get(at + 3)?,
    ]))
}

/// The offset of table `tag` in the font file.
fn table(data: &[u8], tag: &[u8; 4]) -> Option<usize> {
    let count = usize::from(u16_at(data, 4)?);
    (0..count)
        .map(|i| 12 + 16 * i)
        .find(|at| data.get(*at..*at + 4) == Some(tag.as_slice()))
        .and_then(|at| usize::try_from(u32_at(data, at + 8)?).ok())
}

fn read(data: &[u8]) -> Option<Metrics> {
    let units_per_em = u16_at(data, table(data, b"head")? + 18)?;
    let metrics = usize::from(u16_at(data, table(data, b"hhea")? + 34)?);
    let hmtx = table(data, b"hmtx")?;
    let advances = (0..metrics)
        .map(|i| u16_at(data, hmtx + 4 * i))
        .collect::<Option<Vec<u16>>>()?;
    let cmap = table(data, b"cmap")?;
    // The Windows Unicode BMP subtable (platform 3, encoding 1), format 4.
    let subtable = (0..usize::from(u16_at(data, cmap + 2)?))
        .map(|i| cmap + 4 + 8 * i)
        .find(|at| u16_at(data, *at) == Some(3) && u16_at(data, at + 2) == Some(1))
        .and_then(|at| usize::try_from(u32_at(data, at + 4)?).ok())
        .map(|offset| cmap + offset)?;
    if u16_at(data, subtable)? != 4 {
        return None;
    }
    let length = usize::from(u16_at(data, subtable + 2)?);
    let count = usize::from(u16_at(data, subtable + 6)?) / 2;
    let ends = subtable + 14;
    let starts = ends + 2 * count + 2;
    let deltas = starts + 2 * count;
    let ranges = deltas + 2 * count;
    let array = ranges + 2 * count;
    let glyph_ids = (array..subtable + length)
        .step_by(2)
        .map(|at| u16_at(data, at))
        .collect::<Option<Vec<u16>>>()?;
    let segments = (0..count)
        .map(|i| {
            let range = usize::from(u16_at(data, ranges + 2 * i)?);
            // id_range_offset counts bytes from its own place to the glyph of `start`.
            let first_id = match range {
                0 => None,
                _ => Some((ranges + 2 * i + range).checked_sub(array)? / 2),
            };
            Some(Segment {
                start: u16_at(data, starts + 2 * i)?,
                end: u16_at(data, ends + 2 * i)?,
                delta: u16_at(data, deltas + 2 * i)?,
                first_id,
            })
        })
        .collect::<Option<Vec<Segment>>>()?;
    Some(Metrics {
        units_per_em,
        advances,
        segments,
        glyph_ids,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_dejavu_sans_advances() {
        // DejaVu Sans: 2048 units per em; a digit 1303 units, a space 651, `m` 1995.
        let m = metrics();
        assert_eq!(m.units_per_em, 2048);
        assert_eq!(m.advance('0'), 1303);
        assert_eq!(m.advance('9'), 1303);
        assert_eq!(m.advance(' '), 651);
        assert_eq!(m.advance('m'), 1995);
        // θ and φ are in the font; a private-use character falls back to the missing glyph.
        assert!(m.advance('θ') > 0 && m.advance('φ') > 0);
        assert_eq!(m.advance('\u{e000}'), m.advances[0]);
    }
}
