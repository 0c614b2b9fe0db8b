//! Two drawing surfaces for the figures: SVG text and an RGB raster written as PNG (with the
//! generated DejaVu Sans atlas of `font.rs`; no image library needed).

use std::fmt::Write as _;

use crate::font::{ASCENT, GLYPHS};

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Color(pub u8, pub u8, pub u8);

impl Color {
    fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// Horizontal anchoring of a text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

/// How a text is set: size [px], anchoring, orientation (`vertical` turns it 90° counter-
/// clockwise about its origin) and colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextStyle {
    pub size: f64,
    pub anchor: Anchor,
    pub vertical: bool,
    pub color: Color,
}

/// What the figures draw with. Coordinates in pixels, y down; text `y` is its baseline.
pub trait Canvas {
    fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, fill: Color, stroke: Option<Color>);
    fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, color: Color, dashed: bool);
    fn polyline(&mut self, points: &[(f64, f64)], color: Color);
    /// `text` at (x, y) in `style`.
    fn text(&mut self, x: f64, y: f64, text: &str, style: &TextStyle);
}

/// An SVG document.
pub struct Svg {
    body: String,
    width: f64,
    height: f64,
}

impl Svg {
    pub fn new(width: f64, height: f64) -> Self {
        Self {
            body: String::new(),
            width,
            height,
        }
    }

    pub fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n{}</svg>\n",
            self.body,
            w = self.width,
            h = self.height
        )
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Canvas for Svg {
    fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, fill: Color, stroke: Option<Color>) {
        let stroke = stroke.map_or("none".to_string(), Color::hex);
        let _ = writeln!(
            self.body,
            r#"<rect x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" fill="{}" stroke="{stroke}"/>"#,
            fill.hex()
        );
    }

    fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, color: Color, dashed: bool) {
        let dash = if dashed {
            r#" stroke-dasharray="4 3""#
        } else {
            ""
        };
        let _ = writeln!(
            self.body,
            r#"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="{}"{dash}/>"#,
            color.hex()
        );
    }

    fn polyline(&mut self, points: &[(f64, f64)], color: Color) {
        let _ = write!(
            self.body,
            r#"<polyline fill="none" stroke-width="1.2" stroke="{}" points=""#,
            color.hex()
        );
        for (x, y) in points {
            let _ = write!(self.body, "{x:.2},{y:.2} ");
        }
        self.body.push_str("\"/>\n");
    }

    fn text(&mut self, x: f64, y: f64, text: &str, style: &TextStyle) {
        let (size, vertical, color) = (style.size, style.vertical, style.color);
        let anchor = match style.anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let rotate = if vertical {
            format!(r#" transform="rotate(-90 {x:.1} {y:.1})""#)
        } else {
            String::new()
        };
        let _ = writeln!(
            self.body,
            r#"<text x="{x:.1}" y="{y:.1}" font-size="{size}" text-anchor="{anchor}" fill="{}"{rotate}>{}</text>"#,
            color.hex(),
            escape(text)
        );
    }
}

/// An RGB raster.
pub struct Raster {
    width: usize,
    height: usize,
    pixels: Vec<u8>,
}

impl Raster {
    pub fn new(width: f64, height: f64) -> Self {
        let (width, height) = (width.ceil() as usize, height.ceil() as usize);
        Self {
            width,
            height,
            pixels: vec![255; width * height * 3],
        }
    }

    /// Blends `color` into pixel (x, y) with coverage `alpha` ∈ [0, 1].
    fn blend(&mut self, x: i64, y: i64, color: Color, alpha: f64) {
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height || alpha <= 0.0 {
            return;
        }
        let i = (y as usize * self.width + x as usize) * 3;
        let a = alpha.min(1.0);
        for (c, target) in [color.0, color.1, color.2].into_iter().enumerate() {
            let old = f64::from(self.pixels[i + c]);
            self.pixels[i + c] = (old + (f64::from(target) - old) * a).round() as u8;
        }
    }

    /// An anti-aliased dot of radius ~0.7 px at (x, y), splatted bilinearly.
    fn dot(&mut self, x: f64, y: f64, color: Color, strength: f64) {
        let (fx, fy) = (x - 0.5, y - 0.5);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (dx, dy) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        self.blend(x0, y0, color, strength * (1.0 - dx) * (1.0 - dy));
        self.blend(x0 + 1, y0, color, strength * dx * (1.0 - dy));
        self.blend(x0, y0 + 1, color, strength * (1.0 - dx) * dy);
        self.blend(x0 + 1, y0 + 1, color, strength * dx * dy);
    }

    fn segment(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, color: Color, dashed: bool) {
        let length = (x2 - x1).hypot(y2 - y1);
        let steps = (length * 3.0).ceil().max(1.0) as usize;
        for s in 0..=steps {
            let f = s as f64 / steps as f64;
            if dashed && ((f * length) / 3.5).floor() as i64 % 2 == 1 {
                continue;
            }
            self.dot(x1 + (x2 - x1) * f, y1 + (y2 - y1) * f, color, 0.55);
        }
    }

    /// The PNG file: 8-bit RGB; each row filtered with "Sub" (difference to the pixel on the
    /// left, so flat areas become runs of zeros) and compressed by [`deflate_runs`].
    pub fn png(&self) -> Vec<u8> {
        let stride = self.width * 3;
        let mut raw = Vec::with_capacity(self.height * (stride + 1));
        for row in self.pixels.chunks(stride) {
            raw.push(1);
            for (i, &byte) in row.iter().enumerate() {
                raw.push(if i >= 3 {
                    byte.wrapping_sub(row[i - 3])
                } else {
                    byte
                });
            }
        }
        let mut z = vec![0x78, 0x01];
        z.extend_from_slice(&deflate_runs(&raw));
        z.extend_from_slice(&adler32(&raw).to_be_bytes());
        let mut ihdr = Vec::new();
        ihdr.extend_from_slice(&(self.width as u32).to_be_bytes());
        ihdr.extend_from_slice(&(self.height as u32).to_be_bytes());
        ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
        let mut out = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
        for (kind, data) in [
            (b"IHDR", ihdr.as_slice()),
            (b"IDAT", z.as_slice()),
            (b"IEND", &[][..]),
        ] {
            out.extend_from_slice(&(data.len() as u32).to_be_bytes());
            let start = out.len();
            out.extend_from_slice(kind);
            out.extend_from_slice(data);
            let crc = crc32(&out[start..]);
            out.extend_from_slice(&crc.to_be_bytes());
        }
        out
    }
}

/// Bits written least-significant first, as deflate packs them.
struct BitWriter {
    bytes: Vec<u8>,
    bit: u32,
    acc: u32,
}

impl BitWriter {
    fn bits(&mut self, value: u32, count: u32) {
        for i in 0..count {
            self.acc |= ((value >> i) & 1) << self.bit;
            self.bit += 1;
            if self.bit == 8 {
                self.bytes.push(self.acc as u8);
                self.acc = 0;
                self.bit = 0;
            }
        }
    }

    /// A Huffman code, which deflate stores most-significant bit first.
    fn code(&mut self, code: u32, length: u32) {
        for i in (0..length).rev() {
            self.bits((code >> i) & 1, 1);
        }
    }

    /// Fixed-Huffman literal/length symbol (RFC 1951 §3.2.6).
    fn symbol(&mut self, s: u32) {
        match s {
            0..=143 => self.code(0x30 + s, 8),
            144..=255 => self.code(0x190 + s - 144, 9),
            256..=279 => self.code(s - 256, 7),
            _ => self.code(0xC0 + s - 280, 8),
        }
    }
}

/// Base lengths of the length symbols 257..=285 and their extra bits (RFC 1951 §3.2.5).
pub const LENGTH_BASE: [u32; 29] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131,
    163, 195, 227, 258,
];
pub const LENGTH_EXTRA: [u32; 29] = [
    0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
];

/// One final fixed-Huffman deflate block whose only back-references are runs (distance 1):
/// enough for plots, whose filtered rows are mostly zeros.
pub fn deflate_runs(data: &[u8]) -> Vec<u8> {
    let mut w = BitWriter {
        bytes: Vec::with_capacity(data.len() / 8),
        bit: 0,
        acc: 0,
    };
    w.bits(1, 1); // final block
    w.bits(1, 2); // fixed Huffman codes
    let mut i = 0;
    while i < data.len() {
        let mut run = 0;
        if i > 0 {
            while run < 258 && i + run < data.len() && data[i + run] == data[i - 1] {
                run += 1;
            }
        }
        if run >= 3 {
            let index = LENGTH_BASE
                .iter()
                .rposition(|&b| b as usize <= run)
                .unwrap_or(0);
            w.symbol(257 + index as u32);
            w.bits(run as u32 - LENGTH_BASE[index], LENGTH_EXTRA[index]);
            w.code(0, 5); // distance code 0: distance 1
            i += run;
        } else {
            w.symbol(u32::from(data[i]));
            i += 1;
        }
    }
    w.symbol(256);
    if w.bit > 0 {
        w.bytes.push(w.acc as u8);
    }
    w.bytes
}

fn adler32(data: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for chunk in data.chunks(5552) {
        for &byte in chunk {
            a += u32::from(byte);
            b += a;
        }
        a %= 65_521;
        b %= 65_521;
    }
    (b << 16) | a
}

/// CRC-32 (ISO 3309, as PNG uses), bitwise.
pub fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &byte in data {
        crc ^= u32::from(byte);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

fn text_width(text: &str) -> f64 {
    text.chars()
        .map(|c| {
            GLYPHS
                .iter()
                .find(|g| g.ch == c)
                .map_or(7.0, |g| f64::from(g.advance))
        })
        .sum()
}

impl Canvas for Raster {
    fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, fill: Color, stroke: Option<Color>) {
        for py in y.round() as i64..(y + h).round() as i64 {
            for px in x.round() as i64..(x + w).round() as i64 {
                self.blend(px, py, fill, 1.0);
            }
        }
        if let Some(s) = stroke {
            self.line(x, y, x + w, y, s, false);
            self.line(x + w, y, x + w, y + h, s, false);
            self.line(x + w, y + h, x, y + h, s, false);
            self.line(x, y + h, x, y, s, false);
        }
    }

    fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, color: Color, dashed: bool) {
        self.segment(x1, y1, x2, y2, color, dashed);
    }

    fn polyline(&mut self, points: &[(f64, f64)], color: Color) {
        for w in points.windows(2) {
            self.segment(w[0].0, w[0].1, w[1].0, w[1].1, color, false);
        }
    }

    /// The atlas has one size (13 px); `size` only scales the anchoring.
    fn text(&mut self, x: f64, y: f64, text: &str, style: &TextStyle) {
        let (vertical, color) = (style.vertical, style.color);
        let width = text_width(text);
        let shift = match style.anchor {
            Anchor::Start => 0.0,
            Anchor::Middle => width / 2.0,
            Anchor::End => width,
        };
        let mut pen = -shift;
        for c in text.chars() {
            let Some(g) = GLYPHS.iter().find(|g| g.ch == c) else {
                pen += 7.0;
                continue;
            };
            for row in 0..usize::from(g.height) {
                for col in 0..usize::from(g.width) {
                    let alpha = f64::from(g.coverage[row * usize::from(g.width) + col]) / 255.0;
                    // Offset of the pixel from the text origin, before any rotation.
                    let u = pen + f64::from(g.left) + col as f64;
                    let v = f64::from(g.top) + row as f64 - f64::from(ASCENT);
                    let (px, py) = if vertical {
                        (x + v, y - u)
                    } else {
                        (x + u, y + v)
                    };
                    self.blend(px.round() as i64, py.round() as i64, color, alpha);
                }
            }
            pen += f64::from(g.advance);
        }
    }
}
