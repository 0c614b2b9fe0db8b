//! The look shared by every figure: page, panels with frame, grid, ticks and labels, colours
//! and text styles.

use crate::axis::{Ticks, decade_label, with_exponent};
use crate::svg::{Anchor, Color, Stroke, Svg, TextStyle};

pub const PANEL_W: f64 = 460.0;
pub const PANEL_H: f64 = 190.0;
pub const MARGIN_L: f64 = 84.0;
pub const MARGIN_T: f64 = 44.0;
pub const GAP_X: f64 = 100.0;
pub const GAP_Y: f64 = 60.0;

pub const INK: Color = Color(0x33, 0x33, 0x33);
pub const GRID: Color = Color(0xdd, 0xdd, 0xdd);
pub const WHITE: Color = Color(0xff, 0xff, 0xff);
pub const PAPER: Color = Color(0xfa, 0xfa, 0xfa);
pub const MARK: Color = Color(0x88, 0x88, 0x88);
pub const COLORS: [Color; 6] = [
    Color(0x1f, 0x5f, 0xa8),
    Color(0xc4, 0x43, 0x2b),
    Color(0x2a, 0x8a, 0x3e),
    Color(0x8a, 0x4f, 0xb0),
    Color(0xd0, 0x8c, 0x10),
    Color(0x16, 0x9c, 0xa8),
];

/// The colour of series `k`.
pub fn color(k: usize) -> Color {
    COLORS[k % COLORS.len()]
}

const fn style(size: f64, anchor: Anchor, vertical: bool) -> TextStyle {
    TextStyle {
        size,
        anchor,
        vertical,
        color: INK,
    }
}
pub const PAGE_TITLE: TextStyle = style(15.0, Anchor::Middle, false);
pub const SUBTITLE: TextStyle = style(11.0, Anchor::Middle, false);
pub const PANEL_TITLE: TextStyle = style(13.0, Anchor::Start, false);
pub const AXIS_LABEL: TextStyle = style(12.0, Anchor::Middle, false);
pub const Y_LABEL: TextStyle = style(12.0, Anchor::Middle, true);
pub const X_TICK: TextStyle = style(11.0, Anchor::Middle, false);
pub const Y_TICK: TextStyle = style(11.0, Anchor::End, false);
pub const NOTE: TextStyle = style(10.0, Anchor::Start, false);
pub const LEGEND: TextStyle = style(12.0, Anchor::Start, false);

/// The page: background, title and an optional subtitle line.
pub fn page(svg: &mut Svg, title: &str, subtitle: &str) {
    let (width, height) = svg.size();
    svg.rect(0.0, 0.0, width, height, Some(PAPER), None);
    svg.text(width / 2.0, 20.0, title, &PAGE_TITLE);
    if !subtitle.is_empty() {
        svg.text(width / 2.0, 36.0, subtitle, &SUBTITLE);
    }
}

/// A linear or logarithmic (base 10) axis mapping data values onto a pixel interval.
#[derive(Debug, Clone, Copy)]
pub struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
    from: f64,
    to: f64,
}

impl Scale {
    /// Linear: `lo` at pixel `from`, `hi` at `to`.
    pub fn linear(lo: f64, hi: f64, from: f64, to: f64) -> Self {
        Self {
            lo,
            hi,
            log: false,
            from,
            to,
        }
    }

    /// Logarithmic over the decades `lo`..`hi` (log10 of the values).
    pub fn log(lo: f64, hi: f64, from: f64, to: f64) -> Self {
        Self {
            lo,
            hi,
            log: true,
            from,
            to,
        }
    }

    /// The pixel of value `v`: NaN for a non-positive value on a log axis (a gap in a line).
    pub fn px(&self, v: f64) -> f64 {
        let s = if self.log {
            if v > 0.0 { v.log10() } else { f64::NAN }
        } else {
            v
        };
        let span = (self.hi - self.lo).max(f64::MIN_POSITIVE);
        self.from + (s - self.lo) / span * (self.to - self.from)
    }

    /// Whether `v` lies within the axis.
    pub fn contains(&self, v: f64) -> bool {
        let s = if self.log { v.log10() } else { v };
        (self.lo..=self.hi).contains(&s)
    }

    /// Tick pixels and labels, and the power of ten factored out of a linear axis's labels.
    fn ticks(&self) -> (Vec<(f64, String)>, i32) {
        if self.log {
            let decades = (self.lo.ceil() as i32..=self.hi.floor() as i32)
                .map(|k| (self.px(10f64.powi(k)), decade_label(k)))
                .collect();
            (decades, 0)
        } else {
            let t = Ticks::linear(self.lo, self.hi);
            let ticks = t.values.iter().map(|v| self.px(*v)).zip(t.labels).collect();
            (ticks, t.exponent)
        }
    }
}

/// One panel: a framed plot area with its title, axis labels, grid and ticks.
#[derive(Debug, Clone, Copy)]
pub struct Panel {
    pub x0: f64,
    pub y0: f64,
    pub width: f64,
    pub height: f64,
}

impl Panel {
    pub fn new(x0: f64, y0: f64, width: f64) -> Self {
        Self {
            x0,
            y0,
            width,
            height: PANEL_H,
        }
    }

    /// The x axis over \[lo, hi\].
    pub fn x_linear(&self, lo: f64, hi: f64) -> Scale {
        Scale::linear(lo, hi, self.x0, self.x0 + self.width)
    }

    /// The y axis over \[lo, hi\] (up).
    pub fn y_linear(&self, lo: f64, hi: f64) -> Scale {
        Scale::linear(lo, hi, self.y0 + self.height, self.y0)
    }

    /// Draws the frame, title, grid, ticks and labels; `xlabel` and `ylabel` get the axes'
    /// common power of ten when their ticks factor one out.
    pub fn draw(
        &self,
        svg: &mut Svg,
        title: &str,
        (x, xlabel): (&Scale, &str),
        (y, ylabel): (&Scale, &str),
    ) {
        svg.rect(self.x0, self.y0, self.width, self.height, Some(WHITE), None);
        let grid = Stroke::solid(GRID, 1.0);
        let (xs, x_exponent) = x.ticks();
        let (ys, y_exponent) = y.ticks();
        let bottom = self.y0 + self.height;
        for (px, text) in &xs {
            svg.line(*px, self.y0, *px, bottom, &grid);
            svg.text(*px, bottom + 15.0, text, &X_TICK);
        }
        for (py, text) in &ys {
            svg.line(self.x0, *py, self.x0 + self.width, *py, &grid);
            svg.text(self.x0 - 5.0, py + 4.0, text, &Y_TICK);
        }
        svg.rect(self.x0, self.y0, self.width, self.height, None, Some(INK));
        svg.text(self.x0, self.y0 - 8.0, title, &PANEL_TITLE);
        svg.text(
            self.x0 + self.width / 2.0,
            bottom + 34.0,
            &with_exponent(xlabel, x_exponent),
            &AXIS_LABEL,
        );
        // Clear of the widest tick label (DejaVu Sans digits are 0.636 em wide; the turned
        // label's descenders reach 3 px right of its baseline), within the left margin (its
        // ascenders reach 9 px left).
        let widest = ys.iter().map(|(_, t)| t.chars().count()).max().unwrap_or(0);
        let beside = 5.0 + widest as f64 * 0.64 * Y_TICK.size + 5.0;
        svg.text(
            self.x0 - beside.clamp(62.0, MARGIN_L - 10.0),
            self.y0 + self.height / 2.0,
            &with_exponent(ylabel, y_exponent),
            &Y_LABEL,
        );
    }

    /// Draws with `draw` clipped to the panel's plot area.
    pub fn clip(&self, svg: &mut Svg, draw: impl FnOnce(&mut Svg)) {
        svg.clipped(self.x0, self.y0, self.width, self.height, draw);
    }
}
