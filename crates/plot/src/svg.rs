//! A small SVG writer: the one surface every figure draws on. PNG is this SVG rendered by
//! resvg ([`crate::encode`]), so both formats show the same shapes and text sizes.

use std::fmt::Write as _;

/// The font every text is set in. It is embedded for PNG rendering, so a PNG looks the same on
/// every machine; an SVG viewer without it falls back to the listed sans-serif fonts.
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// Largest coordinate written \[px\]: finite points beyond it are pulled in to it. Such points
/// lie far outside every panel, whose clip hides them either way; the bound keeps the numbers
/// short and the renderer's arithmetic finite.
const FAR: f64 = 1e5;

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Color(pub u8, pub u8, pub u8);

impl Color {
    fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// Horizontal anchoring of a text at its origin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The text starts at the origin.
    Start,
    /// The text is centred on the origin.
    Middle,
    /// The text ends at the origin.
    End,
}

/// How a text is set: size \[px\], anchoring, orientation (`vertical` turns it 90°
/// counter-clockwise about its origin) and colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextStyle {
    /// Font size \[px\].
    pub size: f64,
    /// Anchoring at the origin.
    pub anchor: Anchor,
    /// Turned to read bottom to top.
    pub vertical: bool,
    /// Colour.
    pub color: Color,
}

impl TextStyle {
    /// Estimated width \[px\] of `text` in this style: DejaVu Sans averages about 0.6 em per
    /// character, enough to place legends and labels clear of each other.
    #[must_use]
    pub fn width(&self, text: &str) -> f64 {
        0.6 * self.size * text.chars().count() as f64
    }
}

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Colour.
    pub color: Color,
    /// Width \[px\].
    pub width: f64,
    /// Dashed (4 px on, 3 px off) instead of solid.
    pub dashed: bool,
}

impl Stroke {
    /// A solid stroke.
    #[must_use]
    pub const fn solid(color: Color, width: f64) -> Self {
        Self {
            color,
            width,
            dashed: false,
        }
    }

    /// A dashed stroke.
    #[must_use]
    pub const fn dashed(color: Color, width: f64) -> Self {
        Self {
            color,
            width,
            dashed: true,
        }
    }

    fn attributes(&self) -> String {
        let dash = if self.dashed {
            r#" stroke-dasharray="4 3""#
        } else {
            ""
        };
        format!(
            r#"stroke="{}" stroke-width="{}"{dash}"#,
            self.color.hex(),
            self.width
        )
    }
}

/// A coordinate as written: finite, within ±[`FAR`].
fn coordinate(v: f64) -> f64 {
    v.clamp(-FAR, FAR)
}

/// Documents made so far in this process: each gets its own number, so that the ids of its
/// clip paths stay unique when several figures share one HTML page (ids are page-global).
static DOCUMENTS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// An SVG document under construction. Coordinates in pixels, y down; a text's `y` is its
/// baseline.
#[derive(Debug)]
pub struct Svg {
    body: String,
    width: f64,
    height: f64,
    clips: usize,
    document: usize,
}

impl Svg {
    /// An empty document of `width` × `height` px.
    #[must_use]
    pub fn new(width: f64, height: f64) -> Self {
        Self {
            body: String::new(),
            width,
            height,
            clips: 0,
            document: DOCUMENTS.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// Width and height \[px\].
    #[must_use]
    pub fn size(&self) -> (f64, f64) {
        (self.width, self.height)
    }

    /// The document's text.
    #[must_use]
    pub fn finish(&self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"{FONT_FAMILY}, Helvetica, Arial, sans-serif\">\n{}</svg>\n",
            self.body,
            w = self.width,
            h = self.height
        )
    }

    /// A rectangle with optional fill and outline.
    pub fn rect(
        &mut self,
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        fill: Option<Color>,
        stroke: Option<Color>,
    ) {
        let fill = fill.map_or("none".to_string(), Color::hex);
        let stroke = stroke.map_or("none".to_string(), Color::hex);
        let _ = writeln!(
            self.body,
            r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{fill}" stroke="{stroke}"/>"#,
            coordinate(x),
            coordinate(y),
            w.clamp(0.0, FAR),
            h.clamp(0.0, FAR)
        );
    }

    /// A circle of radius `r` around (cx, cy).
    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, fill: Option<Color>, stroke: &Stroke) {
        let fill = fill.map_or("none".to_string(), Color::hex);
        let _ = writeln!(
            self.body,
            r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="{fill}" {}/>"#,
            coordinate(cx),
            coordinate(cy),
            r.clamp(0.0, FAR),
            stroke.attributes()
        );
    }

    /// A straight line.
    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, stroke: &Stroke) {
        self.polyline(&[(x1, y1), (x2, y2)], stroke);
    }

    /// A polyline through `points`. A point with a non-finite coordinate is left out and breaks
    /// the line there (a gap, never a segment to a made-up place).
    pub fn polyline(&mut self, points: &[(f64, f64)], stroke: &Stroke) {
        let attributes = stroke.attributes();
        for run in points
            .split(|(x, y)| !x.is_finite() || !y.is_finite())
            .filter(|run| run.len() >= 2)
        {
            let _ = write!(
                self.body,
                r#"<polyline fill="none" stroke-linejoin="round" {attributes} points=""#
            );
            for (x, y) in run {
                let _ = write!(self.body, "{:.2},{:.2} ", coordinate(*x), coordinate(*y));
            }
            self.body.push_str("\"/>\n");
        }
    }

    /// `text` at (x, y) in `style`.
    pub fn text(&mut self, x: f64, y: f64, text: &str, style: &TextStyle) {
        let anchor = match style.anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let rotate = if style.vertical {
            format!(r#" transform="rotate(-90 {x:.1} {y:.1})""#)
        } else {
            String::new()
        };
        let _ = writeln!(
            self.body,
            r#"<text x="{x:.1}" y="{y:.1}" font-size="{}" text-anchor="{anchor}" fill="{}"{rotate}>{}</text>"#,
            style.size,
            style.color.hex(),
            escape(text)
        );
    }

    /// Draws with `draw` clipped to the rectangle (x, y, w, h): data outside a panel's range is
    /// cut at the frame, not drawn along its edge.
    pub fn clipped(&mut self, x: f64, y: f64, w: f64, h: f64, draw: impl FnOnce(&mut Self)) {
        self.clips += 1;
        let id = format!("clip{}-{}", self.document, self.clips);
        let _ = writeln!(
            self.body,
            r#"<clipPath id="{id}"><rect x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}"/></clipPath><g clip-path="url(#{id})">"#
        );
        draw(self);
        self.body.push_str("</g>\n");
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polyline_breaks_at_non_finite_points_and_bounds_far_ones() {
        let mut svg = Svg::new(10.0, 10.0);
        let ink = Stroke::solid(Color(0, 0, 0), 1.0);
        svg.polyline(
            &[
                (0.0, 0.0),
                (1.0, 1.0),
                (f64::NAN, 2.0),
                (3.0, 3.0),
                (4.0, 1e300),
            ],
            &ink,
        );
        let text = svg.finish();
        assert_eq!(text.matches("<polyline").count(), 2, "{text}");
        assert!(text.contains("4.00,100000.00"), "{text}");
        assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
    }

    #[test]
    fn text_is_escaped() {
        let mut svg = Svg::new(10.0, 10.0);
        let style = TextStyle {
            size: 10.0,
            anchor: Anchor::Start,
            vertical: false,
            color: Color(0, 0, 0),
        };
        svg.text(0.0, 0.0, "a<b & \"c\"", &style);
        assert!(svg.finish().contains("a&lt;b &amp; &quot;c&quot;"));
    }
}
