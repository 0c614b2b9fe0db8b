//! Figures as SVG: the six-panel time history (like the paper's Figs. 7–10) and the frequency
//! response with the natural frequencies marked.

use std::fmt::Write as _;

use roverdyn::response::Response;

const PANEL_W: f64 = 460.0;
const PANEL_H: f64 = 190.0;
const MARGIN_L: f64 = 78.0;
const MARGIN_T: f64 = 34.0;
const GAP_X: f64 = 95.0;
const GAP_Y: f64 = 56.0;
const COLORS: [&str; 4] = ["#1f5fa8", "#c4432b", "#2a8a3e", "#8a4fb0"];

/// Checks the plot file's extension: `.svg` is written; other formats are refused by name.
pub fn check_extension(path: &std::path::Path) -> Result<(), String> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("svg") => Ok(()),
        Some("png") => Err("PNG output is not supported yet, use an .svg file".into()),
        other => Err(format!(
            "unknown plot format {:?}, use an .svg file",
            other.unwrap_or("")
        )),
    }
}

/// "Nice" tick values covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-300);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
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

struct Panel {
    x0: f64,
    y0: f64,
    width: f64,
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

impl Panel {
    fn frame(&self, svg: &mut String, title: &str, xlabel: &str, ylabel: &str) {
        let _ = writeln!(
            svg,
            r##"<rect x="{:.1}" y="{:.1}" width="{PANEL_W}" height="{PANEL_H}" fill="white" stroke="#333"/>"##,
            self.x0, self.y0
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="14" font-weight="bold">{title}</text>"#,
            self.x0,
            self.y0 - 8.0
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{xlabel}</text>"#,
            self.x0 + PANEL_W / 2.0,
            self.y0 + PANEL_H + 34.0
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle" transform="rotate(-90 {:.1} {:.1})">{ylabel}</text>"#,
            self.x0 - 60.0,
            self.y0 + PANEL_H / 2.0,
            self.x0 - 60.0,
            self.y0 + PANEL_H / 2.0
        );
    }

    /// Axis ticks and grid; `fx`, `fy` map data to pixels; `xs`, `ys` the tick values.
    fn grid(&self, svg: &mut String, xs: &[(f64, String)], ys: &[(f64, String)]) {
        for (px, text) in xs {
            let _ = writeln!(
                svg,
                r##"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}" stroke="#ddd"/>"##,
                self.y0,
                self.y0 + PANEL_H
            );
            let _ = writeln!(
                svg,
                r#"<text x="{px:.1}" y="{:.1}" font-size="11" text-anchor="middle">{text}</text>"#,
                self.y0 + PANEL_H + 15.0
            );
        }
        for (py, text) in ys {
            let _ = writeln!(
                svg,
                r##"<line x1="{:.1}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#ddd"/>"##,
                self.x0,
                self.x0 + self.width
            );
            let _ = writeln!(
                svg,
                r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{text}</text>"#,
                self.x0 - 5.0,
                py + 4.0
            );
        }
    }
}

fn polyline(svg: &mut String, points: &[(f64, f64)], color: &str) {
    svg.push_str(r#"<polyline fill="none" stroke-width="1.2" stroke=""#);
    svg.push_str(color);
    svg.push_str(r#"" points=""#);
    for (x, y) in points {
        let _ = write!(svg, "{x:.2},{y:.2} ");
    }
    svg.push_str("\"/>\n");
}

/// Keeps the envelope of a long series: min and max of each of `buckets` runs of samples.
fn decimate(t: &[f64], v: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    if t.len() <= 2 * buckets {
        return t.iter().copied().zip(v.iter().copied()).collect();
    }
    let per = t.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in (0..t.len()).collect::<Vec<_>>().chunks(per) {
        let (mut imin, mut imax) = (chunk[0], chunk[0]);
        for &i in chunk {
            if v[i] < v[imin] {
                imin = i;
            }
            if v[i] > v[imax] {
                imax = i;
            }
        }
        let (a, b) = if imin < imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((t[a], v[a]));
        if b != a {
            out.push((t[b], v[b]));
        }
    }
    out
}

fn header(width: f64, height: f64, title: &str) -> String {
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="Helvetica, Arial, sans-serif">"#
    );
    let _ = writeln!(
        svg,
        r##"<rect width="100%" height="100%" fill="#fafafa"/>"##
    );
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="20" font-size="15" text-anchor="middle">{}</text>"#,
        width / 2.0,
        escape(title)
    );
    svg
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Six panels: y, θ, φ (left) and their rates (right) against time.
pub fn time_history(
    r: &Response,
    static_equilibrium: Option<&[f64]>,
    title: &str,
) -> Result<String, String> {
    let width = MARGIN_L + 2.0 * PANEL_W + GAP_X + 20.0;
    let height = MARGIN_T + 3.0 * (PANEL_H + GAP_Y) + 10.0;
    let mut svg = header(width, height, title);
    let names = [
        ("y", "y [m]"),
        ("θ (pitch)", "θ [rad]"),
        ("φ (roll)", "φ [rad]"),
    ];
    let rates = [
        ("dy/dt", "y' [m/s]"),
        ("dθ/dt", "θ' [rad/s]"),
        ("dφ/dt", "φ' [rad/s]"),
    ];
    let offset = static_equilibrium.unwrap_or(&[0.0, 0.0, 0.0]);
    let (t0, t1) = (r.t[0], r.t[r.len() - 1]);
    for col in 0..2 {
        for dof in 0..3 {
            let panel = Panel {
                x0: MARGIN_L + col as f64 * (PANEL_W + GAP_X),
                y0: MARGIN_T + 10.0 + dof as f64 * (PANEL_H + GAP_Y),
                width: PANEL_W,
            };
            let values: Vec<f64> = (0..r.len())
                .map(|k| {
                    if col == 0 {
                        r.q(k)[dof] + offset[dof]
                    } else {
                        r.q_dot(k)[dof]
                    }
                })
                .collect();
            let (lo, hi) = range(values.iter().copied());
            let fx = |t: f64| panel.x0 + (t - t0) / (t1 - t0).max(1e-300) * PANEL_W;
            let fy = |v: f64| panel.y0 + PANEL_H - (v - lo) / (hi - lo) * PANEL_H;
            let (name, unit) = if col == 0 { names[dof] } else { rates[dof] };
            panel.frame(&mut svg, name, "t [s]", unit);
            let xs: Vec<(f64, String)> = ticks(t0, t1)
                .into_iter()
                .map(|t| (fx(t), label(t)))
                .collect();
            let ys: Vec<(f64, String)> = ticks(lo, hi)
                .into_iter()
                .map(|v| (fy(v), label(v)))
                .collect();
            panel.grid(&mut svg, &xs, &ys);
            let points: Vec<(f64, f64)> = decimate(&r.t, &values, 1500)
                .into_iter()
                .map(|(t, v)| (fx(t), fy(v)))
                .collect();
            polyline(&mut svg, &points, COLORS[0]);
        }
    }
    svg.push_str("</svg>\n");
    Ok(svg)
}

/// Three panels (|H| of y, θ, φ, log–log) with one curve per input pattern and dashed lines
/// at the natural frequencies (`natural` ascending, labelled in the paper's numbering).
pub fn frequency_response(
    omegas: &[f64],
    curves: &[(String, Vec<[f64; 3]>)],
    natural: &[f64],
    title: &str,
) -> String {
    let width = MARGIN_L + PANEL_W * 1.6 + 180.0;
    let height = MARGIN_T + 3.0 * (PANEL_H + GAP_Y) + 10.0;
    let mut svg = header(width, height, title);
    let w = PANEL_W * 1.6;
    let units = ["|y/u| [m/m]", "|θ/u| [rad/m]", "|φ/u| [rad/m]"];
    let (lx0, lx1) = (omegas[0].log10(), omegas[omegas.len() - 1].log10());
    for dof in 0..3 {
        let panel = Panel {
            x0: MARGIN_L,
            y0: MARGIN_T + 10.0 + dof as f64 * (PANEL_H + GAP_Y),
            width: w,
        };
        let logs = curves
            .iter()
            .flat_map(|(_, c)| c.iter().map(move |v| v[dof]))
            .filter(|v| *v > 0.0)
            .map(f64::log10);
        let (lo, hi) = range(logs);
        let (lo, hi) = (lo.max(hi - 8.0), hi);
        let fx = |om: f64| panel.x0 + (om.log10() - lx0) / (lx1 - lx0) * w;
        let fy = |v: f64| {
            panel.y0 + PANEL_H - ((v.max(1e-300).log10()).clamp(lo, hi) - lo) / (hi - lo) * PANEL_H
        };
        let _ = writeln!(
            svg,
            r##"<rect x="{:.1}" y="{:.1}" width="{w}" height="{PANEL_H}" fill="white" stroke="#333"/>"##,
            panel.x0, panel.y0
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="14" font-weight="bold">{}</text>"#,
            panel.x0,
            panel.y0 - 8.0,
            ["y", "θ (pitch)", "φ (roll)"][dof]
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">ω [rad/s]</text>"#,
            panel.x0 + w / 2.0,
            panel.y0 + PANEL_H + 34.0
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle" transform="rotate(-90 {:.1} {:.1})">{}</text>"#,
            panel.x0 - 60.0,
            panel.y0 + PANEL_H / 2.0,
            panel.x0 - 60.0,
            panel.y0 + PANEL_H / 2.0,
            units[dof]
        );
        let decades_x: Vec<(f64, String)> = (lx0.ceil() as i32..=lx1.floor() as i32)
            .map(|d| (fx(10f64.powi(d)), label(10f64.powi(d))))
            .collect();
        let decades_y: Vec<(f64, String)> = (lo.ceil() as i32..=hi.floor() as i32)
            .map(|d| (fy(10f64.powi(d)), format!("1e{d}")))
            .collect();
        panel.grid(&mut svg, &decades_x, &decades_y);
        for (j, wn) in natural.iter().enumerate() {
            let px = fx(*wn);
            let _ = writeln!(
                svg,
                r##"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}" stroke="#888" stroke-dasharray="4 3"/>"##,
                panel.y0,
                panel.y0 + PANEL_H
            );
            if dof == 0 {
                // The paper's numbering: ω01 is the highest.
                let _ = writeln!(
                    svg,
                    r#"<text x="{:.1}" y="{:.1}" font-size="10">ω0{} = {:.3}</text>"#,
                    px + 3.0,
                    panel.y0 + 12.0 + 12.0 * j as f64,
                    natural.len() - j,
                    wn
                );
            }
        }
        for (c, (name, values)) in curves.iter().enumerate() {
            let series: Vec<f64> = values.iter().map(|v| v[dof]).collect();
            let points: Vec<(f64, f64)> = decimate(omegas, &series, 1500)
                .into_iter()
                .map(|(om, v)| (fx(om), fy(v)))
                .collect();
            polyline(&mut svg, &points, COLORS[c % COLORS.len()]);
            if dof == 0 {
                let _ = writeln!(
                    svg,
                    r#"<text x="{:.1}" y="{:.1}" font-size="12" fill="{}">— {name}</text>"#,
                    panel.x0 + w + 12.0,
                    panel.y0 + 16.0 + 16.0 * c as f64,
                    COLORS[c % COLORS.len()]
                );
            }
        }
    }
    svg.push_str("</svg>\n");
    svg
}
