//! `roverdyn report`: one self-contained HTML page a designer can mail (feature `figures`):
//! the model (its tower and payloads with their mounts), its layout from above, static
//! equilibrium, analyses I and II, the mode shapes, the frequency response to the payload, the
//! modal map over the tower's envelope, comfort against speed and the `check` table. Every
//! figure is inline SVG; the page loads nothing.

use std::fmt::Write as _;
use std::path::Path;

use roverdyn::kinematics::Layout;
use roverdyn::lagrange::TurningTower;
use roverdyn::prelude::*;
use roverdyn::response::frf::{InputPattern, frequency_response, log_frequencies};

use crate::check::check;
use crate::error::ScenarioError;
use crate::figures;
use crate::map::compute;
use crate::{ComfortReport, ComfortRequest};
use roverdyn::design::{CheckResult, Limits};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A table: header cells and rows of cells (already formatted).
fn table(out: &mut String, header: &[&str], rows: &[Vec<String>]) {
    out.push_str("<table><thead><tr>");
    for h in header {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr></thead><tbody>");
    for row in rows {
        out.push_str("<tr>");
        for cell in row {
            let _ = write!(out, "<td>{}</td>", escape(cell));
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table>\n");
}

fn analysis_error(model: &Path, e: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Range {
        place: model.display().to_string(),
        message: e.to_string(),
    }
}

/// The report of the model at `model` (loaded as `platform`) against `limits`.
///
/// # Errors
/// The analyses' errors, named by the model file.
pub fn html_report(
    model: &Path,
    platform: &Platform,
    limits: &Limits,
) -> Result<String, ScenarioError> {
    let name = figures::case_name(model);
    let layout = Layout::of(platform);
    let system = platform
        .linear_system()
        .map_err(|e| analysis_error(model, e))?;
    let analysis = platform.modal().map_err(|e| analysis_error(model, e))?;
    crate::check_finite(model, &analysis)?;
    let results = check(platform, limits)?.results;
    let mut out = String::with_capacity(1 << 20);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>roverdyn report: {n}</title>\n<style>body{{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;color:#333}}table{{border-collapse:collapse;margin:0.5em 0 1.5em}}td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}th{{background:#f0f0f0}}.pass{{color:#2a8a3e;font-weight:bold}}.fail{{color:#c4432b;font-weight:bold}}svg{{max-width:100%;height:auto}}</style></head><body>\n<h1>roverdyn report: {n}</h1>\n<p>roverdyn {v}; every figure below is drawn from the model file alone (SI units, frame and signs as in the conventions: x forward, y up, z right).</p>\n",
        n = escape(&name),
        v = env!("CARGO_PKG_VERSION")
    );
    let verdict = results.iter().all(|r| r.pass);
    let _ = writeln!(
        out,
        "<p>Design check: <span class=\"{}\">{}</span> ({} of {} checks pass; section 9).</p>",
        if verdict { "pass" } else { "fail" },
        if verdict { "PASS" } else { "FAIL" },
        results.iter().filter(|r| r.pass).count(),
        results.len()
    );

    out.push_str("<h2>1. Model</h2>\n");
    let body = platform.body();
    table(
        &mut out,
        &[
            "mass [kg]",
            "roll inertia I_x [kg m²]",
            "pitch inertia I_z [kg m²]",
            "product [kg m²]",
            "gravity [m/s²]",
        ],
        &[vec![
            format!("{}", body.mass()),
            format!("{}", body.roll_inertia()),
            format!("{}", body.pitch_inertia()),
            format!("{}", body.roll_pitch_product()),
            format!("{}", platform.gravity()),
        ]],
    );
    let rows: Vec<Vec<String>> = platform
        .suspensions()
        .iter()
        .enumerate()
        .map(|(i, s)| {
            vec![
                platform.suspension_label(i),
                format!("{}", s.x()),
                format!("{}", s.z()),
                format!("{}", s.stiffness()),
                format!("{}", s.damping()),
                s.wheel().map_or("-".into(), |w| {
                    format!("{} kg, tire {} N/m", w.mass(), w.tire_stiffness())
                }),
            ]
        })
        .collect();
    table(
        &mut out,
        &[
            "suspension",
            "x [m]",
            "z [m]",
            "k [N/m]",
            "c [N s/m]",
            "wheel",
        ],
        &rows,
    );
    if let Some(t) = platform.tower() {
        let _ = writeln!(
            out,
            "<p>Tower: {} kg, azimuth {}°, elevation {}°, base B = ({}, {}, {}) m, centre of mass G = ({}, {}, {}) m.</p>",
            t.mass(),
            crate::numbers::degrees(t.azimuth()),
            crate::numbers::degrees(t.elevation()),
            t.base()[0],
            t.base()[1],
            t.base()[2],
            t.centre_of_mass()[0],
            t.centre_of_mass()[1],
            t.centre_of_mass()[2]
        );
        let labels: Vec<String> = (0..t.mounts().len())
            .map(|i| platform.mount_label(i))
            .collect();
        mount_table(&mut out, t.mounts(), &labels);
    }
    for p in platform.payloads() {
        let (b, g) = (p.base(), p.centre_of_mass());
        let _ = writeln!(
            out,
            "<p>Payload {}: on {}, {} kg, base B = ({}, {}, {}) m, centre of mass G = ({}, {}, {}) m.</p>",
            escape(p.name()),
            escape(p.carrier().name()),
            p.mass(),
            b[0],
            b[1],
            b[2],
            g[0],
            g[1],
            g[2]
        );
        let labels: Vec<String> = (0..p.mounts().len()).map(|i| p.mount_label(i)).collect();
        mount_table(&mut out, p.mounts(), &labels);
    }
    out.push_str(&figures::layout(platform, format!("{name} — layout")).finish());

    out.push_str("<h2>2. Static equilibrium</h2>\n");
    let rows: Vec<Vec<String>> = layout
        .coordinates()
        .iter()
        .zip(&analysis.static_equilibrium)
        .map(|(c, v)| {
            vec![
                c.name.clone(),
                format!("{v:+.6e}"),
                c.quantity.unit().into(),
            ]
        })
        .collect();
    table(&mut out, &["coordinate", "q_st", "unit"], &rows);

    out.push_str("<h2>3. Analysis I: undamped modes</h2>\n");
    let names = layout.names();
    let mut header = vec!["mode", "ω [rad/s]", "f [Hz]"];
    header.extend(names.iter().copied());
    let rows: Vec<Vec<String>> = analysis
        .undamped
        .iter()
        .enumerate()
        .map(|(j, m)| {
            let mut row = vec![
                format!("{}", j + 1),
                format!("{:.6}", m.omega),
                format!("{:.6}", m.frequency_hz()),
            ];
            row.extend(m.shape.iter().map(|v| format!("{v:.6}")));
            row
        })
        .collect();
    table(&mut out, &header, &rows);
    out.push_str("<h2>4. Analysis II: damped eigenvalues</h2>\n");
    let rows: Vec<Vec<String>> = analysis
        .damped
        .iter()
        .enumerate()
        .map(|(j, m)| {
            vec![
                format!("{}", j + 1),
                format!("{:.6}", m.eigenvalue.re),
                format!("{:.6}", m.eigenvalue.im),
                format!("{:.6}", m.omega_n()),
                format!("{:.6}", m.zeta()),
                m.regime.as_str().into(),
            ]
        })
        .collect();
    table(
        &mut out,
        &[
            "mode",
            "Re s [1/s]",
            "Im s [rad/s]",
            "ω_n [rad/s]",
            "ζ",
            "regime",
        ],
        &rows,
    );

    out.push_str("<h2>5. Mode shapes</h2>\n");
    out.push_str(
        &figures::mode_shapes(
            platform,
            &layout,
            &analysis.undamped,
            format!("{name} — undamped mode shapes"),
            "at rest dashed, in the mode solid (displacements enlarged)".into(),
        )
        .finish(),
    );

    out.push_str("<h2>6. Frequency response from the road</h2>\n");
    let omegas = log_frequencies(0.1, 100.0, 1000).map_err(|e| analysis_error(model, e))?;
    let patterns = [
        InputPattern::Bounce,
        InputPattern::Roll,
        InputPattern::Pitch,
        InputPattern::Single(0),
    ];
    let weights: Vec<Vec<f64>> = patterns.iter().map(|p| p.weights(platform)).collect();
    let h = frequency_response(&system, &weights, &omegas).map_err(|e| analysis_error(model, e))?;
    let n = system.dof();
    let curves = figures::pattern_magnitudes(&patterns, &h, omegas.len(), n);
    let natural: Vec<f64> = analysis.undamped.iter().map(|m| m.omega).collect();
    out.push_str(
        &figures::frequency_response(
            &layout,
            &omegas,
            &curves,
            &natural,
            format!("{name} — transmissibility from road input"),
            "|H(iω)| from a unit road input in each pattern".into(),
        )
        .finish(),
    );

    if let Some(turning) = TurningTower::new(platform) {
        out.push_str("<h2>7. Natural frequencies over the tower's envelope</h2>\n");
        let (azimuths, elevations) = report_grid(&limits.tower_envelope);
        let angles: Vec<(f64, f64)> = elevations
            .iter()
            .flat_map(|&el| azimuths.iter().map(move |&az| (az, el)))
            .collect();
        let points = compute(&turning, &system, &angles)?;
        let (azimuth, elevation) = platform
            .tower()
            .map_or((0.0, 0.0), |t| (t.azimuth(), t.elevation()));
        let file = (crate::numbers::degrees(azimuth), natural.clone());
        let curves = figures::map_curves(
            &points,
            &azimuths,
            &elevations,
            crate::numbers::degrees(elevation),
        );
        out.push_str(
            &figures::modal_map(
                curves,
                file,
                format!("{name} — natural frequencies over the tower's azimuth"),
                "frozen tower, analysis I at each (ψ, ϑ)".into(),
            )
            .finish(),
        );
    }

    let ride = &limits.ride;
    let _ = writeln!(
        out,
        "<h2>8. Comfort against speed (ISO 8608 class {}, ISO 2631-1)</h2>",
        escape(&ride.class.trim().to_ascii_uppercase())
    );
    let [lo, hi] = ride.speed;
    let count = ride.points.clamp(2, 12);
    let mut rows = Vec::with_capacity(count);
    // The speeds whose ride is outside the linear range (a wheel leaves the road).
    let mut beyond: Vec<String> = Vec::new();
    for k in 0..count {
        let speed = lo + (hi - lo) * k as f64 / (count - 1) as f64;
        let report = ComfortReport::compute(
            platform,
            &ComfortRequest {
                class: ride.class.clone(),
                speed,
                correlation: ride.correlation,
                point: None,
                body: None,
                frequencies: roverdyn::comfort::DEFAULT_FREQUENCIES,
            },
        )?;
        let [v, x, y, total] = report.weighted_rms();
        let lift = report.largest_lift_ratio().map_or(0.0, |(ratio, _)| ratio);
        if let Some(warning) = report.linear_warning() {
            beyond.push(warning);
        }
        rows.push(vec![
            format!("{speed:.3}"),
            format!("{v:.4}"),
            format!("{x:.4}"),
            format!("{y:.4}"),
            format!("{total:.4}"),
            roverdyn::comfort::comfort_label(total).into(),
            format!("{lift:.3}"),
            if report.linear_valid() { "yes" } else { "NO" }.into(),
        ]);
    }
    table(
        &mut out,
        &[
            "speed [m/s]",
            "a_w vertical (Wk)",
            "a_w longitudinal (Wd)",
            "a_w lateral (Wd)",
            "total [m/s²]",
            "ISO 2631-1 Annex C",
            "largest lift ratio",
            "linear range (lift ratio ≤ 1/3)",
        ],
        &rows,
    );
    for warning in &beyond {
        let _ = writeln!(out, "<p class=\"fail\">Warning: {}</p>", escape(warning));
    }

    out.push_str("<h2>9. Design check</h2>\n");
    check_rows(&mut out, &results);
    if platform.body().heights().is_some() {
        manoeuvre_section(&mut out, platform, limits)?;
    }
    out.push_str("</body></html>\n");
    Ok(out)
}

/// The quasi-static load transfer (`limits`, without its ride scan): the contacts' loads, the
/// accelerations at which the first unloads, the steady turns' speeds.
fn manoeuvre_section(
    out: &mut String,
    platform: &Platform,
    limits: &Limits,
) -> Result<(), ScenarioError> {
    let report = crate::LimitsReport::compute(platform, limits, false)?;
    out.push_str("<h2>10. Manoeuvres: load transfer (quasi-static)</h2>\n");
    let t = &report.transfer;
    let rows: Vec<Vec<String>> = t
        .loads
        .iter()
        .map(|l| {
            vec![
                l.suspension.clone(),
                format!("{:.3}", l.static_load),
                format!("{:.4}", l.per_a_x),
                format!("{:.4}", l.per_a_z),
            ]
        })
        .collect();
    table(
        out,
        &[
            "suspension",
            "static contact load [N]",
            "per a_x [N per m/s²]",
            "per a_z [N per m/s²]",
        ],
        &rows,
    );
    let g = platform.gravity();
    let rows: Vec<Vec<String>> = [
        ("braking", &t.braking),
        ("accelerating", &t.accelerating),
        ("turning right", &t.turning_right),
        ("turning left", &t.turning_left),
    ]
    .into_iter()
    .map(|(name, u)| match u {
        Some(u) => vec![
            name.to_string(),
            format!("{:.4}", u.limit),
            format!("{:.3}", u.limit / g),
            u.suspension.clone(),
        ],
        None => vec![name.to_string(), "none".into(), "".into(), "".into()],
    })
    .collect();
    table(
        out,
        &[
            "manoeuvre",
            "first contact unloads at [m/s²]",
            "[g]",
            "suspension",
        ],
        &rows,
    );
    let rows: Vec<Vec<String>> = report
        .turns
        .iter()
        .map(|(r, v)| {
            vec![
                roverdyn_num::Num(*r).to_string(),
                v.map_or("no limit".into(), |v| format!("{v:.3}")),
            ]
        })
        .collect();
    table(out, &["turn radius [m]", "speed limit [m/s]"], &rows);
    Ok(())
}

/// A mounted body's mounts: label, position, stiffness and damping.
fn mount_table(out: &mut String, mounts: &[roverdyn::model::Mount], labels: &[String]) {
    let rows: Vec<Vec<String>> = mounts
        .iter()
        .zip(labels)
        .map(|(m, label)| {
            vec![
                label.clone(),
                format!("{}", m.x()),
                format!("{}", m.z()),
                format!("{}", m.stiffness()),
                format!("{}", m.damping()),
            ]
        })
        .collect();
    table(
        out,
        &["mount", "x [m]", "z [m]", "k [N/m]", "c [N s/m]"],
        &rows,
    );
}

/// Most points of the report's map (its figure draws one curve per elevation).
const REPORT_MAP_POINTS: f64 = 20_000.0;

/// The report map's grid over the tower's envelope: the envelope's elevations, and its
/// azimuths every 5° where the envelope's step is coarser — unless that makes more than
/// [`REPORT_MAP_POINTS`] points, when the envelope's own step stands; an envelope of more
/// points than that is thinned (the step of its longer axis doubled until it fits).
fn report_grid(e: &roverdyn::design::Envelope) -> (Vec<f64>, Vec<f64>) {
    let span = |[from, to]: [f64; 2]| to - from;
    let count = |range: [f64; 2], step: f64| (span(range) / step).floor() + 1.0;
    let mut azimuth_step = e.step_deg.min(5.0);
    let mut elevation_step = e.step_deg;
    if count(e.azimuth_deg, azimuth_step) * count(e.elevation_deg, elevation_step)
        > REPORT_MAP_POINTS
    {
        azimuth_step = e.step_deg;
    }
    // Thin the axis with more points, a doubling at a time (each halves its count).
    loop {
        let (a, b) = (
            count(e.azimuth_deg, azimuth_step),
            count(e.elevation_deg, elevation_step),
        );
        if a * b <= REPORT_MAP_POINTS {
            break;
        }
        if a >= b {
            azimuth_step *= 2.0;
        } else {
            elevation_step *= 2.0;
        }
    }
    let grid = |[from, to]: [f64; 2], step: f64| -> Vec<f64> {
        let n = (span([from, to]) / step).floor() as usize;
        (0..=n).map(|k| from + k as f64 * step).collect()
    };
    (
        grid(e.azimuth_deg, azimuth_step),
        grid(e.elevation_deg, elevation_step),
    )
}

fn check_rows(out: &mut String, results: &[CheckResult]) {
    out.push_str("<table><thead><tr><th>check</th><th>value</th><th>limit</th><th>verdict</th><th>detail</th></tr></thead><tbody>");
    for r in results {
        let _ = write!(
            out,
            "<tr><td>{}</td><td>{:.6}</td><td>{}</td><td class=\"{}\">{}</td><td style=\"text-align:left\">{}</td></tr>",
            escape(&r.name),
            r.value,
            r.limit,
            if r.pass { "pass" } else { "fail" },
            if r.pass { "PASS" } else { "FAIL" },
            escape(&r.detail)
        );
    }
    out.push_str("</tbody></table>\n");
}
