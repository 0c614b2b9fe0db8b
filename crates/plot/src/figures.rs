//! The four figures. Each takes plain numbers and returns its [`Svg`].

use crate::axis::{Envelope, decimate, range, single};
use crate::panel::{
    GAP_X, GAP_Y, INK, LEGEND, MARGIN_L, MARGIN_T, MARK, NOTE, PANEL_H, PANEL_TITLE, PANEL_W,
    Panel, Scale, WHITE, color, page,
};
use crate::svg::{Anchor, Color, Stroke, Svg, TextStyle};

/// Points kept per drawn series (the min–max envelope of longer series, [`decimate`]).
const BUCKETS: usize = 1500;
/// Height of one legend line \[px\].
const LINE: f64 = 16.0;

/// A named series.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub name: String,
    /// One value per abscissa.
    pub values: Vec<f64>,
}

/// Draws `curves` in a panel's clip, one colour each, against `x` (decimated).
fn draw_curves(svg: &mut Svg, panel: &Panel, xs: (&[f64], &Scale), y: &Scale, curves: &[Curve]) {
    let (abscissa, x) = xs;
    let series: Vec<(&[f64], &[f64])> = curves
        .iter()
        .map(|c| (abscissa, c.values.as_slice()))
        .collect();
    draw_series(svg, panel, x, y, &series);
}

/// Draws each (abscissa, values) series in a panel's clip, one colour each (decimated).
fn draw_series(svg: &mut Svg, panel: &Panel, x: &Scale, y: &Scale, series: &[(&[f64], &[f64])]) {
    panel.clip(svg, |svg| {
        for (k, (abscissa, values)) in series.iter().enumerate() {
            let points: Vec<(f64, f64)> = decimate(abscissa, values, BUCKETS)
                .into_iter()
                .map(|(a, v)| (x.px(a), y.px(v)))
                .collect();
            svg.polyline(&points, &Stroke::solid(color(k), 1.2));
        }
    });
}

impl Envelope {
    /// The envelope a time-history figure draws of a series of `len` samples: with it a long
    /// run's figure needs no more than its envelope kept (a [`Trace`]'s `times`), and is the
    /// same figure as from every sample.
    #[must_use]
    pub fn drawn(len: usize) -> Self {
        Self::new(len, BUCKETS)
    }
}

/// Writes `entries` (text, colour) left to right from (x, y), wrapping at `right`; returns the
/// baseline of the last line.
fn legend_row(svg: &mut Svg, x: f64, y: f64, right: f64, entries: &[(String, Color)]) -> f64 {
    let (mut pen, mut baseline) = (x, y);
    for (text, colour) in entries {
        let style = TextStyle {
            color: *colour,
            ..LEGEND
        };
        let width = style.width(text);
        if pen > x && pen + width > right {
            pen = x;
            baseline += LINE;
        }
        svg.text(pen, baseline, text, &style);
        pen += width + 18.0;
    }
    baseline
}

// ---------------------------------------------------------------- time history

/// A coordinate or rate against time: panel title, axis label with unit, values.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Panel title, e.g. `θ (pitch)`.
    pub title: String,
    /// Axis label with unit, e.g. `θ [rad]`.
    pub unit: String,
    /// One value per time.
    pub values: Vec<f64>,
    /// The values' own times (an [`Envelope`] of a long run); `None`: the figure's `t`.
    pub times: Option<Vec<f64>>,
}

/// The road input panel: the road height under each suspension.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadTraces {
    /// One curve per suspension, named by its label.
    pub curves: Vec<Curve>,
    /// Each curve's own times (envelopes of a long run); `None`: the figure's `t`.
    pub times: Option<Vec<Vec<f64>>>,
}

/// The time-history figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeHistory<'a> {
    /// Page title (the case: model file and excitation).
    pub title: String,
    /// Second line (method, initial condition, reference of the coordinates).
    pub subtitle: String,
    /// Times \[s\], ascending: the axis runs from the first to the last, and a trace without
    /// `times` of its own has one value per time.
    pub t: &'a [f64],
    /// The road input, drawn across the top; `None` without a road.
    pub road: Option<RoadTraces>,
    /// Per row: the coordinate (left panel) and its rate (right panel).
    pub rows: Vec<(Trace, Trace)>,
}

/// Two panels per row — a coordinate and its rate against time — under the road input.
#[must_use]
pub fn time_history(data: &TimeHistory<'_>) -> Svg {
    let rows = data.rows.len() + usize::from(data.road.is_some());
    let width = MARGIN_L + 2.0 * PANEL_W + GAP_X + 20.0;
    let height = MARGIN_T + rows as f64 * (PANEL_H + GAP_Y) + 10.0;
    let mut svg = Svg::new(width, height);
    page(&mut svg, &data.title, &data.subtitle);
    let (t0, t1) = match (data.t.first(), data.t.last()) {
        (Some(a), Some(b)) if b > a => (*a, *b),
        (Some(a), _) => (*a, *a + 1.0),
        _ => (0.0, 1.0),
    };
    let top = |row: usize| MARGIN_T + 16.0 + row as f64 * (PANEL_H + GAP_Y);
    let mut row = 0;
    if let Some(road) = &data.road {
        let panel = Panel::new(MARGIN_L, top(0), 2.0 * PANEL_W + GAP_X);
        let (lo, hi) = range(road.curves.iter().flat_map(|c| c.values.iter().copied()));
        let (x, y) = (panel.x_linear(t0, t1), panel.y_linear(lo, hi));
        panel.draw(
            &mut svg,
            "road input under each suspension",
            (&x, "t [s]"),
            (&y, "u [m]"),
        );
        let series: Vec<(&[f64], &[f64])> = road
            .curves
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let t = road.times.as_ref().map_or(data.t, |t| t[k].as_slice());
                (t, c.values.as_slice())
            })
            .collect();
        draw_series(&mut svg, &panel, &x, &y, &series);
        let entries: Vec<(String, Color)> = road
            .curves
            .iter()
            .enumerate()
            .map(|(k, c)| (format!("— {}", c.name), color(k)))
            .collect();
        let title_end = panel.x0 + PANEL_TITLE.width("road input under each suspension") + 24.0;
        legend_row(
            &mut svg,
            title_end,
            panel.y0 - 8.0,
            panel.x0 + panel.width,
            &entries,
        );
        row = 1;
    }
    for (r, (value, rate)) in data.rows.iter().enumerate() {
        for (col, trace) in [value, rate].into_iter().enumerate() {
            let panel = Panel::new(
                MARGIN_L + col as f64 * (PANEL_W + GAP_X),
                top(row + r),
                PANEL_W,
            );
            let (lo, hi) = range(trace.values.iter().copied());
            let (x, y) = (panel.x_linear(t0, t1), panel.y_linear(lo, hi));
            panel.draw(&mut svg, &trace.title, (&x, "t [s]"), (&y, &trace.unit));
            let t = trace.times.as_deref().unwrap_or(data.t);
            draw_series(&mut svg, &panel, &x, &y, &[(t, trace.values.as_slice())]);
        }
    }
    svg
}

// ---------------------------------------------------------------- frequency response

/// One panel of the frequency response: a coordinate and one curve per input pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Panel title, e.g. `θ (pitch)`.
    pub title: String,
    /// Axis label with unit, e.g. `|θ/u| [rad/m]`.
    pub unit: String,
    /// |H| per pattern, one value per frequency.
    pub curves: Vec<Curve>,
}

/// The frequency-response figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse<'a> {
    /// Page title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// Frequencies, ascending, positive (rad/s or Hz: as `x_label` says).
    pub omegas: &'a [f64],
    /// The x axis's label with its unit, e.g. `ω [rad/s]`.
    pub x_label: String,
    /// One panel per coordinate.
    pub axes: Vec<Axis>,
    /// Natural frequencies (in the x axis's unit) with their names (`ω03`), marked by dashed
    /// lines, and the unit their values are listed in (`rad/s`).
    pub natural: Vec<(String, f64)>,
    /// The unit of the listed natural frequencies.
    pub natural_unit: String,
}

/// One log–log panel per coordinate; dashed lines at the natural frequencies, tagged above the
/// first panel (staggered so that tags do not overlap); legend and the natural frequencies'
/// values in a band below the panels, clear of every curve.
#[must_use]
pub fn frequency_response(data: &FrequencyResponse<'_>) -> Svg {
    let w = PANEL_W * 1.6;
    let title_column = 150.0;
    let legend_lines = 3.0;
    let width = MARGIN_L + w + title_column;
    let top = MARGIN_T + 40.0;
    let height = top + data.axes.len() as f64 * (PANEL_H + GAP_Y) + legend_lines * LINE + 10.0;
    let mut svg = Svg::new(width, height);
    page(&mut svg, &data.title, &data.subtitle);
    let positive = |v: &&f64| **v > 0.0 && v.is_finite();
    let (lx0, lx1) = match (
        data.omegas.iter().find(positive),
        data.omegas.iter().rev().find(positive),
    ) {
        (Some(a), Some(b)) if b > a => (a.log10(), b.log10()),
        (Some(a), _) => (a.log10() - 1.0, a.log10() + 1.0),
        _ => (-1.0, 1.0),
    };
    let mut last_bottom = top;
    for (p, axis) in data.axes.iter().enumerate() {
        let panel = Panel::new(MARGIN_L, top + p as f64 * (PANEL_H + GAP_Y), w);
        let logs = axis
            .curves
            .iter()
            .flat_map(|c| c.values.iter().copied())
            .filter(|v| *v > 0.0)
            .map(f64::log10);
        let (lo, hi) = range(logs);
        // At most eight decades: deeper notches are cut by the clip.
        let lo = lo.max(hi - 8.0);
        let x = Scale::log(lx0, lx1, panel.x0, panel.x0 + w);
        let y = Scale::log(lo, hi, panel.y0 + PANEL_H, panel.y0);
        panel.draw(&mut svg, "", (&x, &data.x_label), (&y, &axis.unit));
        svg.text(
            panel.x0 + w + 12.0,
            panel.y0 + 16.0,
            &axis.title,
            &PANEL_TITLE,
        );
        panel.clip(&mut svg, |svg| {
            for (_, omega) in data.natural.iter().filter(|(_, o)| x.contains(*o)) {
                let px = x.px(*omega);
                svg.line(
                    px,
                    panel.y0,
                    px,
                    panel.y0 + PANEL_H,
                    &Stroke::dashed(MARK, 1.0),
                );
            }
        });
        draw_curves(&mut svg, &panel, (data.omegas, &x), &y, &axis.curves);
        if p == 0 {
            natural_tags(&mut svg, &panel, &x, &data.natural);
        }
        last_bottom = panel.y0 + PANEL_H;
    }
    let right = width - 10.0;
    let patterns: Vec<(String, Color)> = data
        .axes
        .first()
        .map(|a| {
            a.curves
                .iter()
                .enumerate()
                .map(|(k, c)| (format!("— {}", c.name), color(k)))
                .collect()
        })
        .unwrap_or_default();
    let y = legend_row(&mut svg, MARGIN_L, last_bottom + 56.0, right, &patterns);
    let values: Vec<(String, Color)> = data
        .natural
        .iter()
        .map(|(name, omega)| (format!("{name} = {omega:.3} {}", data.natural_unit), INK))
        .collect();
    legend_row(&mut svg, MARGIN_L, y + LINE, right, &values);
    svg
}

/// The natural frequencies' names above the panel's frame, each centred on its dashed line,
/// raised to a second or third row where it would overlap its neighbour.
fn natural_tags(svg: &mut Svg, panel: &Panel, x: &Scale, natural: &[(String, f64)]) {
    let style = TextStyle {
        anchor: Anchor::Middle,
        color: MARK,
        ..NOTE
    };
    let mut shown: Vec<(f64, &str)> = natural
        .iter()
        .filter(|(_, o)| x.contains(*o))
        .map(|(name, o)| (x.px(*o), name.as_str()))
        .collect();
    shown.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut row_end = [f64::NEG_INFINITY; 3];
    for (px, name) in shown {
        let half = style.width(name) / 2.0 + 2.0;
        let row = row_end.iter().position(|end| px - half > *end).unwrap_or(0);
        row_end[row] = px + half;
        svg.text(px, panel.y0 - 4.0 - 11.0 * row as f64, name, &style);
    }
}

// ---------------------------------------------------------------- modal map

/// The modal map's curves: the azimuth grid \[deg\] and, per drawn elevation \[deg\], every
/// frequency's values over it (`series[j][k]` = ω_j at azimuth k, rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct MapCurves {
    /// Azimuths \[deg\], ascending.
    pub azimuths: Vec<f64>,
    /// Per elevation \[deg\]: ω_j over the azimuths.
    pub curves: Vec<(f64, Vec<Vec<f64>>)>,
}

/// The modal map figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalMap {
    /// Page title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// The curves.
    pub map: MapCurves,
    /// The model file's azimuth \[deg\] and its natural frequencies \[rad/s\], marked.
    pub file: (f64, Vec<f64>),
}

/// One panel per natural frequency (two columns): ω_j against azimuth, one colour per
/// elevation, the model file's angles marked (dashed line at its azimuth, a square per mode).
#[must_use]
pub fn modal_map(data: &ModalMap) -> Svg {
    let map = &data.map;
    let n = map.curves.first().map_or(0, |(_, s)| s.len());
    let rows = n.div_ceil(2) as f64;
    let width = MARGIN_L + 2.0 * PANEL_W + GAP_X + 20.0;
    let height = MARGIN_T + rows * (PANEL_H + GAP_Y) + 50.0;
    let mut svg = Svg::new(width, height);
    page(&mut svg, &data.title, &data.subtitle);
    let (a0, a1) = match (map.azimuths.first(), map.azimuths.last()) {
        (Some(a), Some(b)) if b > a => (*a, *b),
        (Some(a), _) => (*a - 1.0, *a + 1.0),
        _ => (0.0, 1.0),
    };
    let (file_azimuth, file_omegas) = (&data.file.0, &data.file.1);
    for j in 0..n {
        let panel = Panel::new(
            MARGIN_L + (j % 2) as f64 * (PANEL_W + GAP_X),
            MARGIN_T + 16.0 + (j / 2) as f64 * (PANEL_H + GAP_Y),
            PANEL_W,
        );
        let values = || {
            map.curves
                .iter()
                .flat_map(|(_, s)| s[j].iter().copied())
                .chain(file_omegas.get(j).copied())
        };
        let (lo, hi) = range(values());
        let (x, y) = (panel.x_linear(a0, a1), panel.y_linear(lo, hi));
        // A frequency that does not move (a wheel hop the tower does not couple) is drawn flat
        // on a padded axis whose ticks need not show it: the title does.
        let title = match single(values()) {
            Some(v) => format!("ω{} = {v:.6} rad/s at every angle", j + 1),
            None => format!("ω{}", j + 1),
        };
        panel.draw(&mut svg, &title, (&x, "azimuth ψ [°]"), (&y, "ω [rad/s]"));
        let curves: Vec<Curve> = map
            .curves
            .iter()
            .map(|(elevation, s)| Curve {
                name: format!("{elevation}"),
                values: s[j].clone(),
            })
            .collect();
        draw_curves(&mut svg, &panel, (&map.azimuths, &x), &y, &curves);
        if let (true, Some(&v)) = (x.contains(*file_azimuth), file_omegas.get(j)) {
            let px = x.px(*file_azimuth);
            svg.line(
                px,
                panel.y0,
                px,
                panel.y0 + PANEL_H,
                &Stroke::dashed(MARK, 1.0),
            );
            svg.rect(px - 3.5, y.px(v) - 3.5, 7.0, 7.0, Some(INK), None);
        }
    }
    let mut entries: Vec<(String, Color)> = map
        .curves
        .iter()
        .enumerate()
        .map(|(k, (elevation, _))| (format!("— elevation ϑ = {elevation}°"), color(k)))
        .collect();
    entries.push(("■ the model file's angles".to_string(), INK));
    legend_row(&mut svg, MARGIN_L, height - 24.0, width - 10.0, &entries);
    svg
}

// ---------------------------------------------------------------- mode shapes

/// What a drawn part is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartKind {
    /// A rigid body's outline (a polyline through its points).
    Body,
    /// A spring–damper between its two points (the second may be the ground).
    Spring,
    /// An unsprung wheel at its single point.
    Wheel,
}

/// A part of the drawing: points at rest (x, y, z) \[m, platform axes from S\] and their
/// displacement in the mode (any common scale: the figure scales each mode to be seen).
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// What it is.
    pub kind: PartKind,
    /// Points at rest.
    pub rest: Vec<[f64; 3]>,
    /// Their displacements in the mode (same length as `rest`).
    pub shift: Vec<[f64; 3]>,
}

/// One mode: its heading, the lines printed beside its views, and its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeView {
    /// Heading, e.g. `mode 1: ω = 29.810 rad/s (paper ω03)`.
    pub title: String,
    /// Lines printed to the right (components of the shape, displacement per suspension).
    pub lines: Vec<String>,
    /// The parts.
    pub parts: Vec<Part>,
}

/// The mode-shape figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShapes {
    /// Page title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// One row per mode.
    pub modes: Vec<ModeView>,
}

/// One row per mode: the structure seen from the side (x forward to the right, y up) and from
/// behind (z to the right, y up), at rest dashed and displaced solid, at one length scale for
/// every view; beside them the mode's numbers, in a column that widens to its longest line
/// (up to 480 px; longer lines wrap after a comma) so that no text is cut at the
/// page's edge, and rows that grow when their notes need more lines.
#[must_use]
pub fn mode_shapes(data: &ModeShapes) -> Svg {
    const VIEW_W: f64 = 380.0;
    const VIEW_H: f64 = 170.0;
    let left = 30.0;
    let notes: Vec<Vec<String>> = data.modes.iter().map(|m| m.lines.clone()).collect();
    let (notes, notes_w) = notes_column(notes);
    let width = left + 2.0 * VIEW_W + 40.0 + notes_w;
    let most = notes.iter().map(Vec::len).max().unwrap_or(0);
    // The notes start 20 px below the row's title and end clear of the next row's title.
    let row_h = (VIEW_H + 50.0).max(20.0 + NOTE_LINE * most as f64 + 16.0);
    let height = MARGIN_T + 16.0 + data.modes.len() as f64 * row_h;
    let mut svg = Svg::new(width, height);
    page(&mut svg, &data.title, &data.subtitle);
    // One length scale [px/m] for all views: the larger extent of every rest point fits.
    let points = || {
        data.modes
            .iter()
            .flat_map(|m| m.parts.iter().flat_map(|p| p.rest.iter()))
    };
    let (bounds_x, bounds_y, bounds_z) = (
        span(points().map(|p| p[0])),
        span(points().map(|p| p[1])),
        span(points().map(|p| p[2])),
    );
    // The structure's size [m]: its larger horizontal extent.
    let size = (bounds_x.1 - bounds_x.0).max(bounds_z.1 - bounds_z.0);
    let margin = 0.25 * size.max(bounds_y.1 - bounds_y.0);
    let scale = (VIEW_W / (bounds_x.1 - bounds_x.0 + 2.0 * margin))
        .min(VIEW_W / (bounds_z.1 - bounds_z.0 + 2.0 * margin))
        .min(VIEW_H / (bounds_y.1 - bounds_y.0 + 2.0 * margin));
    let scale = if scale.is_finite() && scale > 0.0 {
        scale
    } else {
        1.0
    };
    for (row, mode) in data.modes.iter().enumerate() {
        let y0 = MARGIN_T + 24.0 + row as f64 * row_h;
        svg.text(left, y0 - 4.0, &mode.title, &PANEL_TITLE);
        // Displacements drawn at 12 % of the structure's size.
        let largest = mode
            .parts
            .iter()
            .flat_map(|p| p.shift.iter().flat_map(|s| s.iter().map(|v| v.abs())))
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        let amplify = if largest > 0.0 {
            0.12 * size / largest
        } else {
            0.0
        };
        for (v, (axis, bounds, name)) in [
            (0, bounds_x, "side: x forward →, y up"),
            (2, bounds_z, "from behind: z right →, y up"),
        ]
        .into_iter()
        .enumerate()
        {
            let x0 = left + v as f64 * (VIEW_W + 20.0);
            let top = y0 + 6.0;
            svg.rect(x0, top, VIEW_W, VIEW_H, Some(WHITE), Some(INK));
            svg.text(x0 + 4.0, top + VIEW_H + 14.0, name, &NOTE);
            let cx = x0 + VIEW_W / 2.0 - scale * (bounds.0 + bounds.1) / 2.0;
            let cy = top + VIEW_H / 2.0 + scale * (bounds_y.0 + bounds_y.1) / 2.0;
            let project = |p: [f64; 3]| (cx + scale * p[axis], cy - scale * p[1]);
            svg.clipped(x0, top, VIEW_W, VIEW_H, |svg| {
                let ground = cy - scale * bounds_y.0;
                svg.line(x0, ground, x0 + VIEW_W, ground, &Stroke::solid(MARK, 1.0));
                for part in &mode.parts {
                    draw_part(svg, part, &project, amplify);
                }
            });
        }
        let notes_x = left + 2.0 * VIEW_W + 40.0;
        for (k, line) in notes[row].iter().enumerate() {
            svg.text(notes_x, y0 + 20.0 + NOTE_LINE * k as f64, line, &NOTE);
        }
    }
    svg
}

/// The mode figure's notes column's usual width \[px\]: lines that fit it are written as given.
const NOTES_W: f64 = 300.0;
/// The widest the notes column grows to fit its longest line \[px\]; beyond it lines wrap.
const NOTES_MAX: f64 = 480.0;
/// Clear space kept between a note's end and the page's edge \[px\].
const NOTES_PAD: f64 = 10.0;
/// The set-in of a wrapped note's continuation lines (two no-break spaces).
const CONTINUED: &str = "\u{a0}\u{a0}";
/// The distance between two note lines' baselines \[px\].
const NOTE_LINE: f64 = 14.0;

/// The notes of every mode laid into one column, and its width: [`NOTES_W`] when every line fits
/// it (then the lines are unchanged), else the longest line's width (whole pixels) up to
/// [`NOTES_MAX`], lines longer than that wrapped ([`wrap`]). Widths are measured in the embedded
/// font ([`crate::text_width`]).
fn notes_column(notes: Vec<Vec<String>>) -> (Vec<Vec<String>>, f64) {
    let width = |line: &str| crate::text_width(line, NOTE.size);
    let widest = notes
        .iter()
        .flatten()
        .map(|l| width(l))
        .fold(0.0f64, f64::max);
    if widest + NOTES_PAD <= NOTES_W {
        return (notes, NOTES_W);
    }
    let column = (widest + NOTES_PAD).ceil().min(NOTES_MAX);
    let limit = column - NOTES_PAD;
    let wrapped: Vec<Vec<String>> = notes
        .into_iter()
        .map(|lines| {
            lines
                .into_iter()
                .flat_map(|line| wrap(&line, limit, &width))
                .collect()
        })
        .collect();
    (wrapped, column)
}

/// `line` broken after its commas into lines no wider than `limit`, an item longer than that
/// broken between its characters: the continuations keep the line's indent and are set in by
/// two no-break spaces (SVG collapses ordinary leading spaces).
fn wrap(line: &str, limit: f64, width: &impl Fn(&str) -> f64) -> Vec<String> {
    if width(line) <= limit {
        return vec![line.to_string()];
    }
    let indent: String = line.chars().take_while(|c| *c == ' ').collect();
    let items: Vec<&str> = line.trim_start().split(',').map(str::trim).collect();
    let last = items.len() - 1;
    let mut lines: Vec<String> = Vec::new();
    let mut current = indent.clone();
    for (k, item) in items.iter().enumerate() {
        let comma = if k < last { "," } else { "" };
        let candidate = if k == 0 {
            format!("{current}{item}{comma}")
        } else {
            format!("{current}  {item}{comma}")
        };
        if k == 0 || width(&candidate) <= limit {
            current = candidate;
        } else {
            lines.push(current);
            current = format!("{indent}{CONTINUED}{item}{comma}");
        }
    }
    lines.push(current);
    lines
        .into_iter()
        .flat_map(|line| {
            if width(&line) <= limit {
                return vec![line];
            }
            let mut pieces = vec![String::new()];
            for c in line.chars() {
                let last = pieces.last_mut().expect("one piece at least");
                last.push(c);
                if width(last) > limit && last.chars().count() > 1 {
                    last.pop();
                    pieces.push(format!("{indent}{CONTINUED}{c}"));
                }
            }
            pieces
        })
        .collect()
}

/// The (min, max) of finite values, (−1, 1) without any.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo <= hi { (lo, hi) } else { (-1.0, 1.0) }
}

/// A part at rest (dashed, grey) and displaced by `amplify` × its shift (solid).
fn draw_part(svg: &mut Svg, part: &Part, project: &impl Fn([f64; 3]) -> (f64, f64), amplify: f64) {
    let moved: Vec<[f64; 3]> = part
        .rest
        .iter()
        .zip(&part.shift)
        .map(|(r, s)| {
            [
                r[0] + amplify * s[0],
                r[1] + amplify * s[1],
                r[2] + amplify * s[2],
            ]
        })
        .collect();
    let rest: Vec<(f64, f64)> = part.rest.iter().map(|p| project(*p)).collect();
    let moved: Vec<(f64, f64)> = moved.iter().map(|p| project(*p)).collect();
    match part.kind {
        PartKind::Body => {
            svg.polyline(&rest, &Stroke::dashed(MARK, 1.0));
            svg.polyline(&moved, &Stroke::solid(color(0), 2.0));
        }
        PartKind::Spring => {
            svg.polyline(&moved, &Stroke::solid(color(1), 1.0));
            for p in &moved {
                svg.circle(p.0, p.1, 2.0, Some(color(1)), &Stroke::solid(color(1), 1.0));
            }
        }
        PartKind::Wheel => {
            let r = 7.0;
            for p in &rest {
                svg.circle(p.0, p.1, r, None, &Stroke::dashed(MARK, 1.0));
            }
            for p in &moved {
                svg.circle(p.0, p.1, r, None, &Stroke::solid(color(2), 1.5));
            }
        }
    }
}

// ---------------------------------------------------------------- layout from above

/// A marked point of the layout drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Its label.
    pub label: String,
    /// Longitudinal position x \[m\].
    pub x: f64,
    /// Lateral position z \[m\].
    pub z: f64,
    /// What it is: 0 a suspension (circle), 1 a mount (square), 2 a reference point (cross).
    pub kind: u8,
}

/// A body drawn in the layout from above by its outline (a payload: the polygon through its
/// mounts), named, with its own marked points (its mounts).
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// Its name, written beside it (or inside it, where it fits).
    pub label: String,
    /// Its corners (x, z) \[m\], in order around it (the drawing closes it).
    pub points: Vec<(f64, f64)>,
    /// Its points (mounts): small squares in the outline's colour (their `kind` is not read),
    /// labelled where a label fits clear of every other label and mark.
    pub mounts: Vec<Mark>,
}

/// The layout seen from above: x forward to the right, z (right) down the page; suspensions
/// as circles, mounts as squares, reference points (S, B, G) as crosses, each labelled; the
/// platform as the rectangle through its suspensions. Each outline (a payload) is a closed line
/// in a colour of its own, its mounts small squares in that colour; its name is written where it
/// overlaps no other label or mark (inside the outline, else beside it), and its mounts' labels
/// where they fit clear of the others — a label with no room is left out (the report's tables
/// list every mount). Without outlines the figure is the one drawn before payloads existed.
#[must_use]
pub fn layout_top(title: &str, marks: &[Mark], outlines: &[Outline]) -> Svg {
    let (width, height) = (560.0, 380.0);
    let mut svg = Svg::new(width, height);
    page(&mut svg, title, "seen from above: x forward →, z (right) ↓");
    let corners = || {
        outlines.iter().flat_map(|o| {
            o.points
                .iter()
                .copied()
                .chain(o.mounts.iter().map(|m| (m.x, m.z)))
        })
    };
    let xs = span(marks.iter().map(|m| m.x).chain(corners().map(|p| p.0)));
    let zs = span(marks.iter().map(|m| m.z).chain(corners().map(|p| p.1)));
    let (frame_x, frame_y, frame_w, frame_h) = (40.0, 56.0, width - 80.0, height - 86.0);
    let margin = 0.15 * (xs.1 - xs.0).max(zs.1 - zs.0).max(1e-3);
    let scale =
        (frame_w / (xs.1 - xs.0 + 2.0 * margin)).min(frame_h / (zs.1 - zs.0 + 2.0 * margin));
    let cx = frame_x + frame_w / 2.0 - scale * (xs.0 + xs.1) / 2.0;
    let cy = frame_y + frame_h / 2.0 - scale * (zs.0 + zs.1) / 2.0;
    let at = |x: f64, z: f64| (cx + scale * x, cy + scale * z);
    svg.rect(frame_x, frame_y, frame_w, frame_h, Some(WHITE), Some(INK));
    let suspensions: Vec<&Mark> = marks.iter().filter(|m| m.kind == 0).collect();
    if !suspensions.is_empty() {
        let (x0, x1) = span(suspensions.iter().map(|m| m.x));
        let (z0, z1) = span(suspensions.iter().map(|m| m.z));
        let corners = [at(x0, z0), at(x1, z0), at(x1, z1), at(x0, z1), at(x0, z0)];
        svg.polyline(&corners, &Stroke::solid(color(0), 1.5));
    }
    let label = TextStyle {
        anchor: Anchor::Start,
        ..NOTE
    };
    // Reference points sit close together (S, B, G): their labels are stacked.
    let lift = |k: usize| {
        if marks[k].kind == 2 {
            14.0 * marks[..k].iter().filter(|m| m.kind == 2).count() as f64
        } else {
            0.0
        }
    };
    // The outlines' colours (after the platform's, the suspensions' and the mounts') and their
    // corners on the page; drawn under the marks, so that a reference point stays visible.
    let inks: Vec<Color> = (0..outlines.len()).map(|k| color(3 + k % 3)).collect();
    let polygons: Vec<Vec<(f64, f64)>> = outlines
        .iter()
        .map(|o| o.points.iter().map(|(x, z)| at(*x, *z)).collect())
        .collect();
    for (polygon, ink) in polygons.iter().zip(&inks) {
        let closed: Vec<(f64, f64)> = polygon.iter().chain(polygon.first()).copied().collect();
        svg.polyline(&closed, &Stroke::solid(*ink, 1.2));
    }
    for (outline, ink) in outlines.iter().zip(&inks) {
        for m in &outline.mounts {
            let (px, py) = at(m.x, m.z);
            svg.rect(px - 3.0, py - 3.0, 6.0, 6.0, Some(*ink), None);
        }
    }
    // What the outlines' labels must keep clear of: every mark and its label.
    let mut taken: Vec<[f64; 4]> = Vec::new();
    for (k, m) in marks.iter().enumerate() {
        let (px, py) = at(m.x, m.z);
        match m.kind {
            0 => svg.circle(px, py, 6.0, Some(WHITE), &Stroke::solid(color(1), 1.5)),
            1 => svg.rect(px - 4.0, py - 4.0, 8.0, 8.0, Some(color(2)), None),
            _ => {
                let ink = Stroke::solid(INK, 1.2);
                svg.line(px - 5.0, py - 5.0, px + 5.0, py + 5.0, &ink);
                svg.line(px - 5.0, py + 5.0, px + 5.0, py - 5.0, &ink);
            }
        }
        svg.text(px + 8.0, py - 6.0 + lift(k), &m.label, &label);
        taken.push([px - 6.0, py - 6.0, px + 6.0, py + 6.0]);
        taken.push(text_box(px + 8.0, py - 6.0 + lift(k), &label, &m.label));
    }
    for outline in outlines {
        for m in &outline.mounts {
            let (px, py) = at(m.x, m.z);
            taken.push([px - 3.0, py - 3.0, px + 3.0, py + 3.0]);
        }
    }
    let frame = [frame_x, frame_y, frame_x + frame_w, frame_y + frame_h];
    let fits = |b: &[f64; 4], taken: &[[f64; 4]]| {
        b[0] >= frame[0]
            && b[1] >= frame[1]
            && b[2] <= frame[2]
            && b[3] <= frame[3]
            && !taken.iter().any(|t| overlap(t, b))
    };
    // The names: inside the outline where the name fits there, else above it, left, right or
    // below it, farther out step by step; where nothing is free, above it.
    for ((outline, polygon), ink) in outlines.iter().zip(&polygons).zip(&inks) {
        let style = TextStyle {
            color: *ink,
            ..label
        };
        let w = style.width(&outline.label);
        let (x0, x1) = span(polygon.iter().map(|p| p.0));
        let (y0, y1) = span(polygon.iter().map(|p| p.1));
        let (mid, middle) = ((x0 + x1) / 2.0 - w / 2.0, (y0 + y1) / 2.0 + 3.5);
        let within = |b: &[f64; 4]| {
            [(b[0], b[1]), (b[2], b[1]), (b[2], b[3]), (b[0], b[3])]
                .iter()
                .all(|p| contains(polygon, *p))
        };
        let inside = (mid, middle);
        let beside = (0..4).flat_map(|far| {
            let d = 12.0 * f64::from(far);
            [
                (mid, y0 - 6.0 - d),
                (x0 - 8.0 - w - d, middle),
                (x1 + 8.0 + d, middle),
                (mid, y1 + 14.0 + d),
            ]
        });
        let inside_box = text_box(inside.0, inside.1, &style, &outline.label);
        let (x, y) = if within(&inside_box) && fits(&inside_box, &taken) {
            inside
        } else {
            beside
                .into_iter()
                .find(|(x, y)| fits(&text_box(*x, *y, &style, &outline.label), &taken))
                .unwrap_or((mid, y0 - 6.0))
        };
        svg.text(x, y, &outline.label, &style);
        taken.push(text_box(x, y, &style, &outline.label));
    }
    // The outlines' mounts' labels: beside the mark where there is room, else left out.
    for (outline, ink) in outlines.iter().zip(&inks) {
        let style = TextStyle {
            color: *ink,
            ..label
        };
        for m in &outline.mounts {
            let (px, py) = at(m.x, m.z);
            let w = style.width(&m.label);
            let place = [
                (px + 6.0, py - 5.0),
                (px + 6.0, py + 12.0),
                (px - 6.0 - w, py - 5.0),
                (px - 6.0 - w, py + 12.0),
            ]
            .into_iter()
            .find(|(x, y)| fits(&text_box(*x, *y, &style, &m.label), &taken));
            if let Some((x, y)) = place {
                svg.text(x, y, &m.label, &style);
                taken.push(text_box(x, y, &style, &m.label));
            }
        }
    }
    svg
}

/// Whether the point p lies inside the polygon (even–odd rule; a polygon of fewer than three
/// corners contains nothing).
fn contains(polygon: &[(f64, f64)], p: (f64, f64)) -> bool {
    if polygon.len() < 3 {
        return false;
    }
    let mut inside = false;
    let mut j = polygon.len() - 1;
    for (i, a) in polygon.iter().enumerate() {
        let b = polygon[j];
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < (b.0 - a.0) * (p.1 - a.1) / (b.1 - a.1) + a.0 {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// The box (left, top, right, bottom) \[px\] a start-anchored `text` at baseline (x, y) covers,
/// by [`TextStyle::width`]'s estimate, with a pixel to spare.
fn text_box(x: f64, y: f64, style: &TextStyle, text: &str) -> [f64; 4] {
    [
        x - 1.0,
        y - 0.8 * style.size - 1.0,
        x + style.width(text) + 1.0,
        y + 0.25 * style.size + 1.0,
    ]
}

/// Whether two boxes (left, top, right, bottom) overlap.
fn overlap(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}
