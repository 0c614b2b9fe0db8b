//! # roverdyn-plot
//!
//! The figures of roverdyn, drawn from plain numbers (this crate knows no physics):
//!
//! - [`time_history`]: the road input and each coordinate and its rate against time (the
//!   paper's Figs. 7–10);
//! - [`frequency_response`]: |H(iω)| log–log per coordinate, one curve per input pattern, the
//!   natural frequencies marked;
//! - [`modal_map`]: the natural frequencies over the tower's azimuth, one curve per elevation;
//! - [`mode_shapes`]: every mode drawn from the side and from behind (the paper's Figs. 4–6);
//! - [`layout_top`]: the layout from above (suspensions, mounts, reference points, payloads'
//!   outlines).
//!
//! Each figure is an SVG document ([`Svg`]); [`encode`] writes it as SVG text or renders it to
//! PNG with [resvg](https://docs.rs/resvg) and the embedded DejaVu Sans, so both formats show
//! the same shapes and text sizes.

mod axis;
mod figures;
mod font;
mod panel;
mod svg;

use std::path::Path;
use std::sync::{Arc, OnceLock};

pub use axis::{Envelope, Ticks, decade_label, decimate, range, single};
pub use figures::{
    Axis, Curve, FrequencyResponse, MapCurves, Mark, ModalMap, ModeShapes, ModeView, Outline, Part,
    PartKind, RoadTraces, TimeHistory, Trace, frequency_response, layout_top, modal_map,
    mode_shapes, time_history,
};
pub use svg::{Anchor, Color, FONT_FAMILY, Stroke, Svg, TextStyle};

/// DejaVu Sans (Bitstream Vera licence, `fonts/LICENSE-DejaVu.txt`): every text of a PNG.
const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// Largest PNG side \[px\]: a figure is a few thousand pixels at most; beyond this a layout
/// went wrong, and the pixel buffer would be gigabytes.
pub const MAX_PNG_SIDE: u32 = 16_384;

/// What can go wrong writing a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The file's extension names no format we write.
    #[error("unknown plot format {0:?}, use .svg or .png")]
    UnknownFormat(String),
    /// resvg could not read the SVG (a bug of this crate if it happens).
    #[error("the figure's SVG is not valid: {0}")]
    Svg(String),
    /// The figure is too large (or empty) to render.
    #[error(
        "a {width} × {height} px figure cannot be rendered as PNG (at most {MAX_PNG_SIDE} px a side)", width = roverdyn_num::num(.width), height = roverdyn_num::num(.height)
    )]
    Size {
        /// Width \[px\].
        width: f64,
        /// Height \[px\].
        height: f64,
    },
    /// The PNG encoder failed.
    #[error("cannot encode the PNG: {0}")]
    Png(String),
}

/// The file format of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// SVG text.
    Svg,
    /// PNG raster, one pixel per SVG unit.
    Png,
}

impl Format {
    /// The format from a file's extension (`.svg` or `.png`, any case).
    ///
    /// # Errors
    /// [`PlotError::UnknownFormat`] for any other extension.
    pub fn of(path: &Path) -> Result<Self, PlotError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        match extension.as_str() {
            "svg" => Ok(Self::Svg),
            "png" => Ok(Self::Png),
            _ => Err(PlotError::UnknownFormat(extension)),
        }
    }
}

/// The bytes of the figure `svg` in `format`.
///
/// # Errors
/// [`PlotError`] if the SVG cannot be rendered (too large) or encoded.
pub fn encode(svg: &Svg, format: Format) -> Result<Vec<u8>, PlotError> {
    match format {
        Format::Svg => Ok(svg.finish().into_bytes()),
        Format::Png => {
            let (width, height) = svg.size();
            let side = f64::from(MAX_PNG_SIDE);
            if !(width >= 1.0 && height >= 1.0 && width <= side && height <= side) {
                return Err(PlotError::Size { width, height });
            }
            png(&svg.finish())
        }
    }
}

/// The font database with the embedded font, loaded once.
fn fonts() -> Arc<resvg::usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<resvg::usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = resvg::usvg::fontdb::Database::new();
            db.load_font_data(FONT.to_vec());
            db.set_sans_serif_family(FONT_FAMILY);
            Arc::new(db)
        })
        .clone()
}

/// Width \[px\] of `text` set at `size` px in the embedded font: the sum of its characters'
/// advance widths (DejaVu Sans's `hmtx`; kerning, which moves a line by well under a pixel, is
/// left out). Placing text where it must not be cut (the mode figure's notes column) uses this
/// instead of [`TextStyle::width`]'s estimate, which is up to 10 % too wide for digits and
/// spaces. A character the font lacks counts as the font's missing-glyph box. Runs of spaces
/// count once and leading and trailing spaces not at all, as SVG sets them.
#[must_use]
pub fn text_width(text: &str, size: f64) -> f64 {
    let font = font::metrics();
    let mut units = 0u32;
    let mut space = false;
    for c in text.trim_matches(' ').chars() {
        if c == ' ' && space {
            continue;
        }
        space = c == ' ';
        units += u32::from(font.advance(c));
    }
    f64::from(units) / f64::from(font.units_per_em) * size
}

/// Renders SVG text to PNG bytes with the embedded font, one pixel per SVG unit.
///
/// # Errors
/// [`PlotError`] if the SVG does not parse, is larger than [`MAX_PNG_SIDE`] or cannot be
/// encoded.
pub fn png(svg: &str) -> Result<Vec<u8>, PlotError> {
    let options = resvg::usvg::Options {
        font_family: FONT_FAMILY.to_string(),
        fontdb: fonts(),
        ..resvg::usvg::Options::default()
    };
    let tree =
        resvg::usvg::Tree::from_str(svg, &options).map_err(|e| PlotError::Svg(e.to_string()))?;
    let size = tree.size();
    let (width, height) = (size.width().ceil(), size.height().ceil());
    let side = f64::from(MAX_PNG_SIDE) as f32;
    let too_large = PlotError::Size {
        width: f64::from(width),
        height: f64::from(height),
    };
    if !(width >= 1.0 && height >= 1.0 && width <= side && height <= side) {
        return Err(too_large);
    }
    let mut pixmap = resvg::tiny_skia::Pixmap::new(width as u32, height as u32).ok_or(too_large)?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| PlotError::Png(e.to_string()))
}
