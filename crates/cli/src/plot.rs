//! The figures: the six-panel time history (like the paper's Figs. 7–10) and the frequency
//! response with the natural frequencies marked, drawn on a [`Canvas`] and written as SVG or
//! PNG by the file's extension.

use std::path::Path;

use roverdyn::response::Response;

use crate::canvas::{Anchor, Canvas, Color, Raster, Svg, TextStyle};

const PANEL_W: f64 = 460.0;
const PANEL_H: f64 = 190.0;
const MARGIN_L: f64 = 84.0;
const MARGIN_T: f64 = 34.0;
const GAP_X: f64 = 100.0;
const GAP_Y: f64 = 56.0;
const INK: Color = Color(0x33, 0x33, 0x33);
const GRID: Color = Color(0xdd, 0xdd, 0xdd);
const WHITE: Color = Color(0xff, 0xff, 0xff);
const PAPER: Color = Color(0xfa, 0xfa, 0xfa);
const MARK: Color = Color(0x88, 0x88, 0x88);
const COLORS: [Color; 5] = [
    Color(0x1f, 0x5f, 0xa8),
    Color(0xc4, 0x43, 0x2b),
    Color(0x2a, 0x8a, 0x3e),
    Color(0x8a, 0x4f, 0xb0),
    Color(0xd0, 0x8c, 0x10),
];

const fn style(size: f64, anchor: Anchor, vertical: bool) -> TextStyle {
    TextStyle {
        size,
        anchor,
        vertical,
        color: INK,
    }
}
const PAGE_TITLE: TextStyle = style(15.0, Anchor::Middle, false);
const PANEL_TITLE: TextStyle = style(14.0, Anchor::Start, false);
const AXIS_LABEL: TextStyle = style(12.0, Anchor::Middle, false);
const Y_LABEL: TextStyle = style(12.0, Anchor::Middle, true);
const X_TICK: TextStyle = style(11.0, Anchor::Middle, false);
const Y_TICK: TextStyle = style(11.0, Anchor::End, false);
const NOTE: TextStyle = style(10.0, Anchor::Start, false);
const LEGEND: TextStyle = style(12.0, Anchor::Start, false);

/// The output format of a plot file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Svg,
    Png,
}

/// The plot format from the file's extension (`.svg` or `.png`).
pub fn check_extension(path: &Path) -> Result<Format, String> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        other => Err(format!(
            "unknown plot format {:?}, use .svg or .png",
            other.unwrap_or("")
        )),
    }
}

/// Draws with `draw` on a canvas of the file's format (by `path`'s extension) and returns the
/// file's bytes.
pub fn render(
    path: &Path,
    width: f64,
    height: f64,
    draw: impl FnOnce(&mut dyn Canvas),
) -> Result<Vec<u8>, String> {
    let bytes = match check_extension(path)? {
        Format::Svg => {
            let mut svg = Svg::new(width, height);
            draw(&mut svg);
            svg.finish().into_bytes()
        }
        Format::Png => {
            let mut raster = Raster::new(width, height);
            draw(&mut raster);
            raster.png()
        }
    };
    Ok(bytes)
}

/// "Nice" tick values covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let raw = (hi - lo).max(1e-300) / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    ((lo / step).ceil() as i64..=(hi / step).floor() as i64)
        .map(|k| k as f64 * step)
        .collect()
}

fn label(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e-2 && v.abs() < 1e4 {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.2e}")
    }
}

/// Data range with a little headroom, never empty.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo <= 1e-300 + 1e-12 * hi.abs() {
        let pad = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Keeps the envelope of a long series: min and max of each of `buckets` runs of samples.
fn decimate(t: &[f64], v: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    if t.len() <= 2 * buckets {
        return t.iter().copied().zip(v.iter().copied()).collect();
    }
    let per = t.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for start in (0..t.len()).step_by(per) {
        let end = (start + per).min(t.len());
        let (mut imin, mut imax) = (start, start);
        for i in start..end {
            if v[i] < v[imin] {
                imin = i;
            }
            if v[i] > v[imax] {
                imax = i;
            }
        }
        let (a, b) = (imin.min(imax), imin.max(imax));
        out.push((t[a], v[a]));
        if b != a {
            out.push((t[b], v[b]));
        }
    }
    out
}

/// Linear ticks covering \[lo, hi\] as (pixel, label) pairs, placed by `to_pixel`.
fn linear_ticks(lo: f64, hi: f64, to_pixel: impl Fn(f64) -> f64) -> Vec<(f64, String)> {
    ticks(lo, hi)
        .into_iter()
        .map(|v| (to_pixel(v), label(v)))
        .collect()
}

/// One panel: frame, title, axis labels, ticks with grid lines.
struct Panel {
    x0: f64,
    y0: f64,
    width: f64,
}

impl Panel {
    fn frame(&self, c: &mut dyn Canvas, title: &str, xlabel: &str, ylabel: &str) {
        c.rect(self.x0, self.y0, self.width, PANEL_H, WHITE, Some(INK));
        c.text(self.x0, self.y0 - 8.0, title, &PANEL_TITLE);
        c.text(
            self.x0 + self.width / 2.0,
            self.y0 + PANEL_H + 34.0,
            xlabel,
            &AXIS_LABEL,
        );
        c.text(self.x0 - 62.0, self.y0 + PANEL_H / 2.0, ylabel, &Y_LABEL);
    }

    fn grid(&self, c: &mut dyn Canvas, xs: &[(f64, String)], ys: &[(f64, String)]) {
        for (px, text) in xs {
            c.line(*px, self.y0, *px, self.y0 + PANEL_H, GRID, false);
            c.text(*px, self.y0 + PANEL_H + 15.0, text, &X_TICK);
        }
        for (py, text) in ys {
            c.line(self.x0, *py, self.x0 + self.width, *py, GRID, false);
            c.text(self.x0 - 5.0, py + 4.0, text, &Y_TICK);
        }
    }
}

fn page(c: &mut dyn Canvas, width: f64, height: f64, title: &str) {
    c.rect(0.0, 0.0, width, height, PAPER, None);
    c.text(width / 2.0, 20.0, title, &PAGE_TITLE);
}

/// Width and height of [`time_history`] with `rows` coordinates [px].
pub fn time_history_size(rows: usize) -> (f64, f64) {
    (
        MARGIN_L + 2.0 * PANEL_W + GAP_X + 20.0,
        MARGIN_T + rows as f64 * (PANEL_H + GAP_Y) + 10.0,
    )
}

/// One coordinate of the time history: its index in q and the panels' titles and axis labels.
pub struct Trace {
    pub index: usize,
    pub name: &'static str,
    pub unit: &'static str,
    pub rate_name: &'static str,
    pub rate_unit: &'static str,
}

/// The platform's y, θ, φ.
pub const PLATFORM_TRACES: [Trace; 3] = [
    Trace {
        index: 0,
        name: "y",
        unit: "y [m]",
        rate_name: "dy/dt",
        rate_unit: "y' [m/s]",
    },
    Trace {
        index: 1,
        name: "θ (pitch)",
        unit: "θ [rad]",
        rate_name: "dθ/dt",
        rate_unit: "θ' [rad/s]",
    },
    Trace {
        index: 2,
        name: "φ (roll)",
        unit: "φ [rad]",
        rate_name: "dφ/dt",
        rate_unit: "φ' [rad/s]",
    },
];

/// The tower's pitch and roll at coordinate indices `pitch`, `roll`.
pub fn tower_traces(pitch: usize, roll: usize) -> [Trace; 2] {
    [
        Trace {
            index: pitch,
            name: "θ_w (tower pitch)",
            unit: "θ_w [rad]",
            rate_name: "dθ_w/dt",
            rate_unit: "θ_w' [rad/s]",
        },
        Trace {
            index: roll,
            name: "φ_w (tower roll)",
            unit: "φ_w [rad]",
            rate_name: "dφ_w/dt",
            rate_unit: "φ_w' [rad/s]",
        },
    ]
}

/// Two panels per traced coordinate: the coordinate (left) and its rate (right) against time.
pub fn time_history(
    c: &mut dyn Canvas,
    r: &Response,
    traces: &[&Trace],
    static_equilibrium: Option<&[f64]>,
    title: &str,
) {
    let (width, height) = time_history_size(traces.len());
    page(c, width, height, title);
    let (t0, t1) = (r.t[0], r.t[r.len() - 1]);
    for col in 0..2 {
        for (row, trace) in traces.iter().enumerate() {
            let dof = trace.index;
            let offset = static_equilibrium
                .and_then(|q| q.get(dof))
                .copied()
                .unwrap_or(0.0);
            let panel = Panel {
                x0: MARGIN_L + col as f64 * (PANEL_W + GAP_X),
                y0: MARGIN_T + 10.0 + row as f64 * (PANEL_H + GAP_Y),
                width: PANEL_W,
            };
            let values: Vec<f64> = (0..r.len())
                .map(|k| {
                    if col == 0 {
                        r.q(k)[dof] + offset
                    } else {
                        r.q_dot(k)[dof]
                    }
                })
                .collect();
            let (lo, hi) = range(values.iter().copied());
            let fx = |t: f64| panel.x0 + (t - t0) / (t1 - t0).max(1e-300) * PANEL_W;
            let fy = |v: f64| panel.y0 + PANEL_H - (v - lo) / (hi - lo) * PANEL_H;
            let (name, unit) = if col == 0 {
                (trace.name, trace.unit)
            } else {
                (trace.rate_name, trace.rate_unit)
            };
            panel.frame(c, name, "t [s]", unit);
            panel.grid(c, &linear_ticks(t0, t1, fx), &linear_ticks(lo, hi, fy));
            let points: Vec<(f64, f64)> = decimate(&r.t, &values, 1500)
                .into_iter()
                .map(|(t, v)| (fx(t), fy(v)))
                .collect();
            c.polyline(&points, COLORS[0]);
        }
    }
}

/// Width and height of [`frequency_response`] with `panels` panels [px].
pub fn frequency_response_size(panels: usize) -> (f64, f64) {
    (
        MARGIN_L + PANEL_W * 1.6 + 180.0,
        MARGIN_T + panels as f64 * (PANEL_H + GAP_Y) + 10.0,
    )
}

/// A panel's title and y-axis label.
pub struct Axis {
    /// Panel title, e.g. `θ (pitch)`.
    pub title: &'static str,
    /// Axis label with unit, e.g. `|θ/u| [rad/m]`.
    pub unit: &'static str,
}

/// The FRF panels of the platform's y, θ, φ.
pub const PLATFORM_AXES: [Axis; 3] = [
    Axis {
        title: "y",
        unit: "|y/u| [m/m]",
    },
    Axis {
        title: "θ (pitch)",
        unit: "|θ/u| [rad/m]",
    },
    Axis {
        title: "φ (roll)",
        unit: "|φ/u| [rad/m]",
    },
];

/// The FRF panels of the tower's (the payload's) pitch and roll.
pub const TOWER_AXES: [Axis; 2] = [
    Axis {
        title: "θ_w (tower pitch)",
        unit: "|θ_w/u| [rad/m]",
    },
    Axis {
        title: "φ_w (tower roll)",
        unit: "|φ_w/u| [rad/m]",
    },
];

/// One panel per axis (|H| log–log) with one curve per input pattern (`values[k][panel]` at
/// frequency k) and dashed lines at the natural frequencies (`natural` ascending, labelled in
/// the paper's numbering).
pub fn frequency_response(
    c: &mut dyn Canvas,
    omegas: &[f64],
    axes: &[&Axis],
    curves: &[(String, Vec<Vec<f64>>)],
    natural: &[f64],
    title: &str,
) {
    let (width, height) = frequency_response_size(axes.len());
    page(c, width, height, title);
    let w = PANEL_W * 1.6;
    let (lx0, lx1) = (omegas[0].log10(), omegas[omegas.len() - 1].log10());
    for (dof, axis) in axes.iter().enumerate() {
        let panel = Panel {
            x0: MARGIN_L,
            y0: MARGIN_T + 10.0 + dof as f64 * (PANEL_H + GAP_Y),
            width: w,
        };
        let logs = curves
            .iter()
            .flat_map(|(_, v)| v.iter().map(move |h| h[dof]))
            .filter(|v| *v > 0.0)
            .map(f64::log10);
        let (lo, hi) = range(logs);
        let lo = lo.max(hi - 8.0);
        let fx = |om: f64| panel.x0 + (om.log10() - lx0) / (lx1 - lx0) * w;
        let fy = |v: f64| {
            panel.y0 + PANEL_H - (v.max(1e-300).log10().clamp(lo, hi) - lo) / (hi - lo) * PANEL_H
        };
        panel.frame(c, axis.title, "ω [rad/s]", axis.unit);
        let xs: Vec<(f64, String)> = (lx0.ceil() as i32..=lx1.floor() as i32)
            .map(|d| (fx(10f64.powi(d)), label(10f64.powi(d))))
            .collect();
        let ys: Vec<(f64, String)> = (lo.ceil() as i32..=hi.floor() as i32)
            .map(|d| (fy(10f64.powi(d)), format!("1e{d}")))
            .collect();
        panel.grid(c, &xs, &ys);
        let shown = |wn: &f64| (omegas[0]..=omegas[omegas.len() - 1]).contains(wn);
        for (j, wn) in natural.iter().enumerate().filter(|(_, wn)| shown(wn)) {
            let px = fx(*wn);
            c.line(px, panel.y0, px, panel.y0 + PANEL_H, MARK, true);
            if dof == 0 {
                // The paper's numbering: ω01 is the highest.
                let text = format!("ω0{} = {wn:.3}", natural.len() - j);
                c.text(px + 3.0, panel.y0 + 12.0 + 12.0 * j as f64, &text, &NOTE);
            }
        }
        for (k, (name, values)) in curves.iter().enumerate() {
            let series: Vec<f64> = values.iter().map(|h| h[dof]).collect();
            let points: Vec<(f64, f64)> = decimate(omegas, &series, 1500)
                .into_iter()
                .map(|(om, v)| (fx(om), fy(v)))
                .collect();
            let color = COLORS[k % COLORS.len()];
            c.polyline(&points, color);
            if dof == 0 {
                c.text(
                    panel.x0 + w + 12.0,
                    panel.y0 + 16.0 + 16.0 * k as f64,
                    &format!("— {name}"),
                    &TextStyle { color, ..LEGEND },
                );
            }
        }
    }
}

/// The modal map's curves: the azimuth grid \[deg\] and, per drawn elevation \[deg\], every
/// frequency's values over it (`series[j][k]` = ω_j at azimuth k, rad/s).
pub struct MapCurves {
    pub azimuths: Vec<f64>,
    pub curves: Vec<(f64, Vec<Vec<f64>>)>,
}

/// Width and height of [`modal_map`] for `n` frequencies [px].
pub fn modal_map_size(n: usize) -> (f64, f64) {
    let rows = n.div_ceil(2) as f64;
    (
        MARGIN_L + 2.0 * PANEL_W + GAP_X + 20.0,
        MARGIN_T + rows * (PANEL_H + GAP_Y) + 40.0,
    )
}

/// One panel per natural frequency (two columns): ω_j against azimuth, one colour per
/// elevation (legend at the bottom), with the frequencies at the model file's angles marked
/// (dashed line at its azimuth, a square per mode).
pub fn modal_map(c: &mut dyn Canvas, map: &MapCurves, file: (f64, &[f64]), title: &str) {
    let n = map.curves.first().map_or(0, |(_, s)| s.len());
    let (width, height) = modal_map_size(n);
    page(c, width, height, title);
    let (a0, a1) = (map.azimuths[0], map.azimuths[map.azimuths.len() - 1]);
    let (file_azimuth, file_omegas) = file;
    for j in 0..n {
        let panel = Panel {
            x0: MARGIN_L + (j % 2) as f64 * (PANEL_W + GAP_X),
            y0: MARGIN_T + 10.0 + (j / 2) as f64 * (PANEL_H + GAP_Y),
            width: PANEL_W,
        };
        let values = map
            .curves
            .iter()
            .flat_map(|(_, s)| s[j].iter().copied())
            .chain(file_omegas.get(j).copied());
        let (lo, hi) = range(values);
        let fx = |a: f64| panel.x0 + (a - a0) / (a1 - a0).max(1e-300) * PANEL_W;
        let fy = |v: f64| panel.y0 + PANEL_H - (v - lo) / (hi - lo) * PANEL_H;
        panel.frame(c, &format!("ω{}", j + 1), "azimuth [deg]", "ω [rad/s]");
        panel.grid(c, &linear_ticks(a0, a1, fx), &linear_ticks(lo, hi, fy));
        for (k, (_, series)) in map.curves.iter().enumerate() {
            let points: Vec<(f64, f64)> = decimate(&map.azimuths, &series[j], 1500)
                .into_iter()
                .map(|(a, v)| (fx(a), fy(v)))
                .collect();
            c.polyline(&points, COLORS[k % COLORS.len()]);
        }
        if let (true, Some(&v)) = ((a0..=a1).contains(&file_azimuth), file_omegas.get(j)) {
            c.line(
                fx(file_azimuth),
                panel.y0,
                fx(file_azimuth),
                panel.y0 + PANEL_H,
                MARK,
                true,
            );
            c.rect(fx(file_azimuth) - 3.5, fy(v) - 3.5, 7.0, 7.0, INK, None);
        }
    }
    let y = height - 16.0;
    let mut x = MARGIN_L;
    for (k, (elevation, _)) in map.curves.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let text = format!("— elevation {elevation} deg");
        c.text(x, y, &text, &TextStyle { color, ..LEGEND });
        x += 8.0 * text.chars().count() as f64 + 16.0;
    }
    c.text(x, y, "square: the model file's angles", &LEGEND);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::canvas::crc32;

    #[test]
    fn png_is_well_formed() {
        let mut r = Raster::new(30.0, 20.0);
        r.line(0.0, 0.0, 29.0, 19.0, COLORS[0], false);
        r.text(2.0, 15.0, "θ 1.5", &LEGEND);
        let png = r.png();
        assert_eq!(&png[..8], &[0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a]);
        // IHDR: length 13, then the type, then width 30 and height 20.
        assert_eq!(&png[8..16], &[0, 0, 0, 13, b'I', b'H', b'D', b'R']);
        assert_eq!(u32::from_be_bytes([png[16], png[17], png[18], png[19]]), 30);
        assert_eq!(u32::from_be_bytes([png[20], png[21], png[22], png[23]]), 20);
        let crc = u32::from_be_bytes([png[29], png[30], png[31], png[32]]);
        assert_eq!(crc, crc32(&png[12..29]));
        assert!(png.ends_with(&[0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82]));
    }

    /// A minimal inflater for fixed-Huffman blocks with distance-1 runs: the round trip of
    /// [`crate::canvas::deflate_runs`].
    fn inflate_runs(z: &[u8]) -> Vec<u8> {
        let mut pos = 0usize;
        let mut bit = |count: u32| -> u32 {
            let mut v = 0;
            for i in 0..count {
                v |= u32::from((z[pos / 8] >> (pos % 8)) & 1) << i;
                pos += 1;
            }
            v
        };
        assert_eq!(bit(1), 1);
        assert_eq!(bit(2), 1);
        let mut out: Vec<u8> = Vec::new();
        loop {
            // Read a fixed-Huffman symbol MSB first.
            let mut code = 0u32;
            let mut len = 0;
            let symbol = loop {
                code = (code << 1) | bit(1);
                len += 1;
                match len {
                    7 if code <= 0x17 => break code + 256,
                    8 if (0x30..=0xBF).contains(&code) => break code - 0x30,
                    8 if (0xC0..=0xC7).contains(&code) => break code - 0xC0 + 280,
                    9 if code >= 0x190 => break code - 0x190 + 144,
                    _ => {}
                }
            };
            match symbol {
                0..=255 => out.push(symbol as u8),
                256 => return out,
                _ => {
                    let index = (symbol - 257) as usize;
                    let length =
                        crate::canvas::LENGTH_BASE[index] + bit(crate::canvas::LENGTH_EXTRA[index]);
                    let mut distance_code = 0;
                    for _ in 0..5 {
                        distance_code = (distance_code << 1) | bit(1);
                    }
                    assert_eq!(distance_code, 0, "only distance 1 is written");
                    let last = *out.last().unwrap();
                    out.extend(std::iter::repeat_n(last, length as usize));
                }
            }
        }
    }

    #[test]
    fn deflate_round_trip() {
        let mut data = vec![7u8, 7, 7, 7, 1, 2, 3];
        data.extend(std::iter::repeat_n(0u8, 1000));
        data.extend((0..=255u8).cycle().take(700));
        data.extend(std::iter::repeat_n(200u8, 259));
        assert_eq!(inflate_runs(&crate::canvas::deflate_runs(&data)), data);
        assert!(crate::canvas::deflate_runs(&vec![0u8; 100_000]).len() < 1000);
    }

    #[test]
    fn crc32_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn ticks_are_nice() {
        assert_eq!(ticks(0.0, 10.0), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert_eq!(label(0.25), "0.25");
        assert_eq!(label(0.0025), "2.50e-3");
    }
}
