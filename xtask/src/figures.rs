//! The paper's Figs. 7–10 made numbers: beating and decay of the free vibration, and the
//! resonance amplitudes under the all-wheel harmonic input.

use roverdyn::excitation::{Harmonic, SmoothRoad};
use roverdyn::prelude::*;
use roverdyn::response::frf::{InputPattern, frequency_response};
use roverdyn::response::{Method, SimulationOptions, simulate};

/// Steady amplitudes from the FRF and from a long simulation must agree to this (relative).
const STEADY_TOLERANCE: f64 = 1e-6;

/// Prints one check of a figure against what the paper says, and whether it holds.
fn verdict(ok: &mut bool, what: &str, holds: bool) {
    *ok &= holds;
    println!("  check: {what:<96} {}", if holds { "ok" } else { "FAIL" });
}

/// Local maxima of |v| (the sampled envelope of an oscillation): (t, |v|).
fn peaks(t: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
    (1..v.len() - 1)
        .filter(|&k| v[k].abs() >= v[k - 1].abs() && v[k].abs() > v[k + 1].abs())
        .map(|k| (t[k], v[k].abs()))
        .collect()
}

/// Local minima of an envelope given by its peaks.
fn envelope_minima(p: &[(f64, f64)]) -> Vec<(f64, f64)> {
    (1..p.len().saturating_sub(1))
        .filter(|&i| p[i].1 < p[i - 1].1 && p[i].1 < p[i + 1].1)
        .map(|i| p[i])
        .collect()
}

pub fn run(
    platform: &Platform,
    system: &LinearSystem,
    analysis: &ModalAnalysis,
) -> Result<bool, roverdyn::Error> {
    let mut ok = true;
    let omega = |j: usize| analysis.undamped[3 - j].omega; // paper numbering

    println!("\n5. Fig. 7: free vibration from y0 = 0.02 m (exact method, dt = 1 ms, 10 s)");
    let options = SimulationOptions {
        duration: 10.0,
        initial: vec![0.02, 0.0, 0.0],
        ..SimulationOptions::default()
    };
    let r = simulate(
        system,
        &SmoothRoad {
            suspensions: platform.suspensions().len(),
        },
        &options,
    )?;
    let difference = omega(2) - omega(3);
    println!(
        "  omega_02 - omega_03 = {difference:.4} rad/s (paper: about 4.4 rad/s) -> beat period 2 pi / dw = {:.4} s",
        std::f64::consts::TAU / difference
    );
    // (mean spacing of envelope minima, time to fall below 5 %) for phi, then theta.
    let mut measured = Vec::new();
    for (dof, name) in [(2usize, "phi (roll)"), (1, "theta (pitch)")] {
        let series: Vec<f64> = (0..r.len()).map(|k| r.q(k)[dof]).collect();
        let p = peaks(&r.t, &series);
        let minima = envelope_minima(&p);
        let largest = p.iter().map(|x| x.1).fold(0.0, f64::max);
        let below = p
            .iter()
            .find(|x| x.1 < 0.05 * largest)
            .map_or(f64::NAN, |x| x.0);
        let spacing: Vec<f64> = minima.windows(2).map(|w| w[1].0 - w[0].0).collect();
        let mean_spacing = spacing.iter().take(4).sum::<f64>() / spacing.len().clamp(1, 4) as f64;
        println!(
            "  {name:<14} envelope minima at {} s; mean spacing of the first ones {:.3} s; envelope below 5 % of its peak from t = {below:.3} s",
            minima
                .iter()
                .take(5)
                .map(|m| format!("{:.3}", m.0))
                .collect::<Vec<_>>()
                .join(", "),
            mean_spacing
        );
        measured.push((mean_spacing, below));
    }
    let beats = [
        ("modes 1-2", omega(1) - omega(2)),
        ("modes 1-3", omega(1) - omega(3)),
        ("modes 2-3", difference),
    ];
    let periods: Vec<String> = beats
        .iter()
        .map(|(n, dw)| format!("{n} {:.3} s", std::f64::consts::TAU / dw))
        .collect();
    println!("  beat periods 2 pi / dw: {}", periods.join(", "));
    // Which beat the envelope of phi shows: the pair whose period is nearest the spacing.
    let (pair, period) = beats
        .iter()
        .map(|(n, dw)| (*n, std::f64::consts::TAU / dw))
        .min_by(|a, b| {
            (a.1 - measured[0].0)
                .abs()
                .total_cmp(&(b.1 - measured[0].0).abs())
        })
        .unwrap_or(("none", f64::NAN));
    println!(
        "  paper: beating clearly visible in phi, some in theta, 'due to' the 4.4 rad/s gap of modes 2-3;"
    );
    println!("  minimum amplitude after 'the order of 3 s'.");
    println!(
        "  roverdyn: the envelope minima of phi are {:.3} s apart, nearest the beat of {pair} ({period:.3} s);",
        measured[0].0
    );
    println!(
        "  the amplitudes fall below 5 % of their peak after {:.2} s (phi) and {:.2} s (theta).",
        measured[0].1, measured[1].1
    );
    verdict(
        &mut ok,
        &format!(
            "omega_02 - omega_03 = {difference:.4} rad/s is the paper's 'about 4.4' (|diff| <= 0.05)"
        ),
        (difference - 4.4).abs() <= 0.05,
    );
    verdict(
        &mut ok,
        &format!(
            "decay below 5 % 'of the order of 3 s': phi {:.2} s, theta {:.2} s within 1.5..4.5 s",
            measured[0].1, measured[1].1
        ),
        measured.iter().all(|m| (1.5..=4.5).contains(&m.1)),
    );
    let beat_12 = std::f64::consts::TAU / (omega(1) - omega(2));
    verdict(
        &mut ok,
        &format!(
            "phi's envelope minima ({:.3} s apart) beat at modes 1-2 ({beat_12:.3} s) within 5 %",
            measured[0].0
        ),
        (measured[0].0 - beat_12).abs() <= 0.05 * beat_12,
    );

    println!(
        "\n6. Figs. 8-10: all six inputs 0.02 m, phase 0 (bounce pattern); steady amplitudes [m, rad]"
    );
    println!(
        "  {:<22} {:>12} {:>12} {:>12}   {:>26}",
        "excitation", "|y|", "|theta|", "|phi|", "FRF vs simulation (max rel)"
    );
    let bounce = InputPattern::Bounce.weights(platform);
    let cases = [
        ("0.5 omega_03 (off)", 0.5 * omega(3)),
        ("omega_01 (Fig. 8)", omega(1)),
        ("omega_02 (Fig. 9)", omega(2)),
        ("omega_03 (Fig. 10)", omega(3)),
    ];
    let omegas: Vec<f64> = cases.iter().map(|c| c.1).collect();
    let h = &frequency_response(system, &[bounce], &omegas)?[0];
    let mut amplitudes = Vec::new();
    for (k, (name, w)) in cases.iter().enumerate() {
        let amp: [f64; 3] = std::array::from_fn(|i| 0.02 * h[3 * k + i].norm());
        // Independent route: simulate 25 s and read the amplitude over the last 2 s.
        let road = Harmonic::uniform(platform.suspensions().len(), 0.02, *w, 0.0)?;
        let sim = simulate(
            system,
            &road,
            &SimulationOptions {
                duration: 25.0,
                dt: 5e-4,
                method: Method::Dopri5,
                rtol: 1e-11,
                atol: 1e-13,
                ..SimulationOptions::default()
            },
        )?;
        let tail = sim.len() - 4001;
        let simulated: [f64; 3] = std::array::from_fn(|i| {
            (tail..sim.len())
                .map(|s| sim.q(s)[i].abs())
                .fold(0.0, f64::max)
        });
        let worst = (0..3)
            .map(|i| (simulated[i] - amp[i]).abs() / amp[i])
            .fold(0.0, f64::max);
        // Sampling at 0.5 ms reads a peak low by at most (w dt)^2 / 8.
        let allowed = STEADY_TOLERANCE + (w * 5e-4).powi(2) / 8.0;
        let pass = worst <= allowed;
        ok &= pass;
        println!(
            "  {name:<22} {:>12.5e} {:>12.5e} {:>12.5e}   {worst:>16.2e} (<= {allowed:.1e}) {}",
            amp[0],
            amp[1],
            amp[2],
            if pass { "ok" } else { "FAIL" }
        );
        amplitudes.push(amp);
    }
    println!("  amplification against 0.5 omega_03, and what the paper says:");
    let claims = [
        (
            1,
            "omega_01: 'significant increase of y and phi'",
            [true, false, true],
        ),
        (
            2,
            "omega_02: 'significant increase of phi'",
            [false, false, true],
        ),
        (
            3,
            "omega_03: 'significant increase of theta'",
            [false, true, false],
        ),
    ];
    for (j, claim, named) in claims {
        let ratio: [f64; 3] = std::array::from_fn(|i| amplitudes[j][i] / amplitudes[0][i]);
        let strongest = (0..3)
            .max_by(|&a, &b| ratio[a].total_cmp(&ratio[b]))
            .unwrap_or(0);
        let agrees = named[strongest] && (0..3).filter(|&i| named[i]).all(|i| ratio[i] > 2.0);
        ok &= agrees;
        println!(
            "    {claim:<48} y x{:.1}, theta x{:.1}, phi x{:.1}: {}",
            ratio[0],
            ratio[1],
            ratio[2],
            if agrees {
                "agrees (check ok)".to_string()
            } else {
                format!(
                    "differs (largest growth in {}): FAIL",
                    ["y", "theta", "phi"][strongest]
                )
            }
        );
    }
    // The paper also sees beating in the forced runs started from rest: theta at omega_02
    // (Fig. 9, "slightly") and phi at omega_03 (Fig. 10). Measure the envelope over 5 s.
    println!("  beating in the forced runs from rest (first 5 s, exact method):");
    for (j, dof, name, words) in [
        (2usize, 1usize, "theta", "'slightly visible' (Fig. 9)"),
        (3, 2, "phi", "'visible' (Fig. 10)"),
    ] {
        let road = Harmonic::uniform(platform.suspensions().len(), 0.02, omega(j), 0.0)?;
        let run = simulate(
            system,
            &road,
            &SimulationOptions {
                duration: 5.0,
                ..SimulationOptions::default()
            },
        )?;
        let series: Vec<f64> = (0..run.len()).map(|k| run.q(k)[dof]).collect();
        let p = peaks(&run.t, &series);
        let minima = envelope_minima(&p);
        // Modulation depth of the envelope after the first 0.2 s: (max - min) / (max + min).
        let late: Vec<f64> = p.iter().filter(|x| x.0 > 0.2).map(|x| x.1).collect();
        let (lo, hi) = late
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
        // A forced run from rest beats at |omega_forcing - omega_free| of the other modes.
        let mut spacing: Vec<f64> = minima.windows(2).map(|w| w[1].0 - w[0].0).collect();
        spacing.sort_by(f64::total_cmp);
        let median = spacing.get(spacing.len() / 2).copied().unwrap_or(f64::NAN);
        println!(
            "    {name} at omega_0{j}: envelope minima at {} s (median spacing {median:.3} s; 2 pi / (omega_02 - omega_03) = {:.3} s), modulation depth {:.2}; paper: {words}",
            minima
                .iter()
                .take(4)
                .map(|m| format!("{:.2}", m.0))
                .collect::<Vec<_>>()
                .join(", "),
            std::f64::consts::TAU / (omega(2) - omega(3)),
            (hi - lo) / (hi + lo)
        );
        let beat = std::f64::consts::TAU / (omega(2) - omega(3));
        verdict(
            &mut ok,
            &format!(
                "{name} at omega_0{j} beats at the modes 2-3 gap: spacing {median:.3} s within 10 % of {beat:.3} s, depth {:.2} >= 0.2",
                (hi - lo) / (hi + lo)
            ),
            (median - beat).abs() <= 0.1 * beat && (hi - lo) / (hi + lo) >= 0.2,
        );
    }
    Ok(ok)
}
