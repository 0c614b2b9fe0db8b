//! The platform with its tower and wheels against independent limits: rigid mounts (one
//! composite body), the two-mass quarter car, and the π-periodicity of the tower's inertia.

use std::path::PathBuf;

use roverdyn::prelude::*;
use roverdyn_suite::limits::{
    composite_frequencies, four_corner_platform, quarter_car_frequencies, stiffened_mounts,
};

fn tower_model() -> Platform {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    Platform::from_toml_file(root.join("examples/tower.toml")).unwrap()
}

fn lowest_three(p: &Platform) -> Vec<f64> {
    let a = p.modal().unwrap();
    a.undamped.iter().take(3).map(|m| m.omega).collect()
}

/// Largest relative gap between the lowest three frequencies and the composite body's.
fn gap(p: &Platform) -> f64 {
    let composite = composite_frequencies(p);
    lowest_three(p)
        .iter()
        .zip(&composite)
        .map(|(a, b)| ((a - b) / b).abs())
        .fold(0.0, f64::max)
}

#[test]
fn rigid_mounts_converge_to_the_composite_body_at_rate_one_over_k() {
    for (az, el) in [(0.0, 0.0), (35.0, 25.0), (120.0, -15.0)] {
        let p = tower_model()
            .with_tower_angles(f64::to_radians(az), f64::to_radians(el))
            .unwrap();
        let e2 = gap(&stiffened_mounts(&p, 1e2));
        let e3 = gap(&stiffened_mounts(&p, 1e3));
        let e4 = gap(&stiffened_mounts(&p, 1e4));
        // With 100 times stiffer mounts the lowest three frequencies lie within about 2e-4 of
        // the composite body's (measured 1.7e-4 to 1.8e-4); each further factor of ten leaves a
        // tenth of the gap: the penalty error is O(1/k).
        assert!(e2 < 1e-3 && e2 > 1e-6, "{e2:e}");
        for (a, b) in [(e2, e3), (e3, e4)] {
            let ratio = b / a;
            assert!((0.08..0.12).contains(&ratio), "az {az}: {a:e} -> {b:e}");
        }
        assert!(e4 < 1e-5, "{e4:e}");
    }
}

#[test]
fn symmetric_four_corners_have_the_quarter_car_bounce_pair() {
    let (m, k, m_u, k_t) = (120.0, 2.5e4, 7.0, 1.8e5);
    let p = four_corner_platform(m, k, m_u, k_t);
    let a = p.modal().unwrap();
    assert_eq!(a.undamped.len(), 7);
    let expected = quarter_car_frequencies(m / 4.0, k, m_u, k_t);
    for w in expected {
        let closest = a
            .undamped
            .iter()
            .map(|mode| (mode.omega - w).abs() / w)
            .fold(f64::INFINITY, f64::min);
        assert!(
            closest < 1e-12,
            "quarter car {w}: nearest mode off by {closest:e}"
        );
    }
    // The bounce modes are the ones with all four wheels in phase and no pitch or roll.
    let bounce: Vec<_> = a
        .undamped
        .iter()
        .filter(|mode| mode.shape[1].abs() < 1e-9 && mode.shape[2].abs() < 1e-9)
        .collect();
    assert!(bounce.len() >= 2);
}

#[test]
fn tower_frequencies_are_pi_periodic_in_azimuth() {
    let p = tower_model();
    for (az, el) in [(10.0, 0.0), (47.0, 30.0), (-80.0, 60.0)] {
        let at = |a: f64| {
            let q = p
                .clone()
                .with_tower_angles(f64::to_radians(a), f64::to_radians(el))
                .unwrap();
            q.modal()
                .unwrap()
                .undamped
                .iter()
                .map(|m| m.omega)
                .collect::<Vec<_>>()
        };
        let (w0, w1) = (at(az), at(az + 180.0));
        for (a, b) in w0.iter().zip(&w1) {
            assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
        }
        // …and not periodic with a shorter period: a quarter turn changes them.
        let w2 = at(az + 90.0);
        let change = w0
            .iter()
            .zip(&w2)
            .map(|(a, b)| (a - b).abs() / b)
            .fold(0.0, f64::max);
        assert!(change > 1e-4, "{change:e}");
    }
}

#[test]
fn without_tower_and_wheels_nothing_changes() {
    // The bare platform keeps its three coordinates and the paper's ω01.
    let p = Platform::paper();
    let a = p.modal().unwrap();
    assert_eq!(a.undamped.len(), 3);
    assert!((a.undamped[2].omega - 46.624917).abs() < 5e-7);
}

#[test]
fn turning_tower_terms_match_the_hand_formulas() {
    use roverdyn::lagrange::{SlewState, TurningTower};
    let p = tower_model();
    let turning = TurningTower::new(&p).unwrap();
    let frozen = p.linear_system().unwrap();
    let states = [
        ([0.3, 1.2, -0.8], [0.2, 0.0, 0.0]),
        ([1.1, -0.4, 2.0], [0.5, 0.9, -1.5]),
        ([-2.0, 2.5, 0.3], [-0.3, -0.6, 0.7]),
        ([0.0, 0.0, 0.0], [0.9, 0.3, 4.0]),
    ];
    for (azimuth, elevation) in states {
        let state = SlewState { azimuth, elevation };
        let ad = turning.terms(&state);
        let hand = roverdyn_suite::limits::hand_turning_terms(&p, &state, 1e-4);
        let (t, f) = (4, 5);
        let block = |m: &nalgebra::DMatrix<f64>| [m[(t, t)], m[(t, f)], m[(f, t)], m[(f, f)]];
        // The rotational part of M is M(t) less the frozen M at ψ = ϑ = 0 plus J_w there.
        let at_zero =
            roverdyn_suite::limits::hand_turning_terms(&p, &SlewState::at_rest(0.0, 0.0), 1e-4);
        let mass = block(&ad.mass);
        let frozen_mass = block(frozen.mass());
        for i in 0..4 {
            let rotational = mass[i] - frozen_mass[i] + at_zero.mass[i];
            assert!(
                (rotational - hand.mass[i]).abs() < 1e-12,
                "M {i}: {rotational} vs {}",
                hand.mass[i]
            );
            for (name, a, b) in [
                ("Mdot", block(&ad.mass_rate)[i], hand.mass_rate[i]),
                ("G", block(&ad.gyroscopic)[i], hand.gyroscopic[i]),
                (
                    "Ndot-P",
                    block(&ad.stiffness_correction)[i],
                    hand.stiffness_correction[i],
                ),
            ] {
                assert!(
                    (a - b).abs() < 1e-7 * (1.0 + b.abs()),
                    "{name} {i}: {a} vs {b}"
                );
            }
        }
        for (i, g) in [t, f].into_iter().enumerate() {
            assert!(
                (ad.load[g] - hand.load[i]).abs() < 1e-7 * (1.0 + hand.load[i].abs()),
                "load {i}: {} vs {}",
                ad.load[g],
                hand.load[i]
            );
        }
        // Nothing outside the tower's pitch and roll depends on time.
        for r in 0..6 {
            for c in 0..6 {
                if ![t, f].contains(&r) || ![t, f].contains(&c) {
                    assert!(ad.mass_rate[(r, c)].abs() <= 0.0);
                    assert!(ad.gyroscopic[(r, c)].abs() <= 0.0);
                    assert!(
                        (ad.mass[(r, c)] - frozen.mass()[(r, c)]).abs()
                            <= 1e-15 * frozen.mass().amax()
                    );
                }
            }
        }
    }
}

mod slewing {
    use super::tower_model;
    use roverdyn::excitation::{Slew, SmoothRoad};
    use roverdyn::kinematics::Layout;
    use roverdyn::lagrange::TurningTower;
    use roverdyn::prelude::*;
    use roverdyn::response::{
        Method, SimulationOptions, Slewing, energy_slewing, simulate_slewing,
        simulate_slewing_with_energy,
    };

    /// The tower model, its linear system and its turning tower.
    fn turning_tower() -> (Platform, LinearSystem, TurningTower) {
        let p = tower_model();
        let system = p.linear_system().unwrap();
        let tower = TurningTower::new(&p).unwrap();
        (p, system, tower)
    }

    /// `system` with `slewing` on a smooth road.
    fn simulate_with(
        system: &LinearSystem,
        slewing: &Slewing<'_>,
        options: &SimulationOptions,
    ) -> roverdyn::response::Response {
        simulate_slewing(system, slewing, &SmoothRoad { suspensions: 6 }, options).unwrap()
    }

    /// The tower model slewing on a smooth road.
    fn simulate(slew: &Slew, options: &SimulationOptions) -> roverdyn::response::Response {
        let (_, system, tower) = turning_tower();
        simulate_with(
            &system,
            &Slewing {
                tower: &tower,
                slew,
            },
            options,
        )
    }

    /// A run at 1 kHz (rtol 1e-10) and its worst energy balance relative to the drive work.
    fn run(method: Method, slew: &Slew, duration: f64) -> (roverdyn::response::Response, f64) {
        let options = SimulationOptions {
            duration,
            dt: 1e-3,
            method,
            rtol: 1e-10,
            atol: 1e-13,
            ..SimulationOptions::default()
        };
        let (p, system, tower) = turning_tower();
        let slewing = Slewing {
            tower: &tower,
            slew,
        };
        let layout = Layout::of(&p);
        let road = SmoothRoad { suspensions: 6 };
        let r = simulate_slewing_with_energy(&system, &layout, &slewing, &road, &options).unwrap();
        let e = energy_slewing(&system, &layout, &r, &slewing).unwrap();
        let drive = e.drive_work.iter().map(|w| w.abs()).fold(0.0, f64::max);
        let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
        (r, worst / drive)
    }

    #[test]
    fn integrators_agree_and_balance_the_drive_work() {
        let slew = Slew::new((0.0, 1.6), (0.0, 0.5), 0.3, 1.5).unwrap();
        let (reference, balance) = run(Method::Dopri5, &slew, 3.0);
        assert!(
            balance < 1e-6,
            "dopri5 balance {balance:e} of the drive work"
        );
        for (method, agree, tolerance) in [(Method::Rk4, 1e-6, 1e-6), (Method::Newmark, 2e-3, 1e-3)]
        {
            let (r, balance) = run(method, &slew, 3.0);
            assert!(balance < tolerance, "{method:?} balance {balance:e}");
            let scale = (0..r.len())
                .map(|k| reference.q(k)[4].abs())
                .fold(0.0, f64::max);
            let gap = (0..r.len())
                .map(|k| (r.q(k)[4] - reference.q(k)[4]).abs())
                .fold(0.0, f64::max);
            assert!(
                gap < agree * scale,
                "{method:?}: theta_w differs by {gap:e} of {scale:e}"
            );
        }
    }

    #[test]
    fn accelerations_are_the_rate_of_the_integrated_velocities() {
        // q'' of a slewing run is computed on first use from the time-varying equations at each
        // sample: it must be the time derivative of the integrated q' (central differences at
        // Δt = 0.1 ms: truncation (ω Δt)²/6 ≈ 5e-5 for the fastest mode, 169 rad/s; the two
        // samples beside the slew's ends are left out, where the jerk jumps and the difference
        // is only first order). Measured: 1.0e-5 of the peak.
        let slew = Slew::new((0.0, 1.6), (0.0, 0.5), 0.02, 0.25).unwrap();
        let options = SimulationOptions {
            duration: 0.3,
            dt: 1e-4,
            method: Method::Dopri5,
            rtol: 1e-11,
            atol: 1e-14,
            ..SimulationOptions::default()
        };
        let r = simulate(&slew, &options);
        let copy = r.clone();
        let (mut worst, mut peak) = (0.0f64, 0.0f64);
        for k in 1..r.len() - 1 {
            if [0.02, 0.27]
                .iter()
                .any(|b: &f64| (r.t[k] - b).abs() < 1.5 * options.dt)
            {
                continue;
            }
            for i in 0..r.dof() {
                let rate = (r.q_dot(k + 1)[i] - r.q_dot(k - 1)[i]) / (2.0 * options.dt);
                worst = worst.max((r.q_ddot(k)[i] - rate).abs());
                peak = peak.max(rate.abs());
            }
        }
        assert!(peak > 1e-3, "the slew moves the tower: {peak:e}");
        assert!(worst < 1e-4 * peak, "{worst:e} against a peak of {peak:e}");
        // A clone computes the same q'' on its own.
        assert_eq!(copy.q_ddot(1000), r.q_ddot(1000));
        assert_eq!(copy, r);
    }

    /// The second route to a slew's drive work: a run 200 samples per slew (dopri5, rtol
    /// 1e-11, without the energy audit), the drive power x'ᵀr − ½x'ᵀṀx' − x'ᵀ(Ṅ − P)x with
    /// r = (b − ȧ) − (Ṅ − P)q_st from the turning tower's terms at each sample, and Simpson's
    /// rule over the slew (the power is zero outside it, smooth inside, and the slew's ends
    /// are samples: the rule's error is of order (Δt/T)⁴, 1e-9 here).
    fn drive_work_on_a_fine_grid(slew: &Slew) -> f64 {
        let (_, system, tower) = turning_tower();
        let slewing = Slewing {
            tower: &tower,
            slew,
        };
        let [start, end] = slew.breakpoints();
        let dt = (end - start) / 200.0;
        let options = SimulationOptions {
            duration: end + 10.0 * dt,
            dt,
            method: Method::Dopri5,
            rtol: 1e-11,
            atol: 1e-14,
            ..SimulationOptions::default()
        };
        let r = simulate_with(&system, &slewing, &options);
        let q_st = system.static_equilibrium();
        let first = (start / dt).round() as usize;
        assert!(
            (r.t[first] - start).abs() < 1e-9 * dt && (r.t[first + 200] - end).abs() < 1e-9 * dt
        );
        let power = |k: usize| {
            let terms = tower.terms(&slewing.state(r.t[k]));
            let x = nalgebra::DVector::from_column_slice(r.q(k));
            let v = nalgebra::DVector::from_column_slice(r.q_dot(k));
            let load = &terms.load - &terms.stiffness_correction * &q_st;
            v.dot(&load)
                - 0.5 * v.dot(&(&terms.mass_rate * &v))
                - v.dot(&(&terms.stiffness_correction * &x))
        };
        (0..100)
            .map(|j| {
                let k = first + 2 * j;
                dt / 3.0 * (power(k) + 4.0 * power(k + 1) + power(k + 2))
            })
            .sum()
    }

    /// Issue 18: a 90° azimuth slew in 1 ms at Δt = 1 ms gave `drive_work` 0 and an energy
    /// balance of 12.7 J (the account integrated the drive power at the samples, where it is
    /// zero). The account follows the integrator's steps: at Δt = 1 ms dopri5 balances a 1 ms
    /// and a 10 ms slew within 1e-6 of the drive work (measured 1.3e-10, 7.8e-9), and the work
    /// agrees with the fine-grid quadrature within 1e-6 (4.0e-8, 2.5e-8). rk4 and newmark
    /// refuse Δt = 1 ms for these slews (they would step over them); with the step their
    /// documented tolerances (1e-6, 1e-3) need on so violent a slew — T/100 and T/200 — they
    /// balance within them (rk4 1.3e-8, 6.7e-9; newmark 2.2e-4, 1.7e-4) and agree with the
    /// second route within 1e-6 and 1e-3 (rk4 6.1e-8, 2.9e-8; newmark 2.1e-4). Their balance
    /// is their integration error: at the admitted T/20 it is 1.2e-5 (rk4) and 2.3e-2
    /// (newmark), and the second route says the same.
    #[test]
    fn short_slews_balance_the_drive_work_with_every_method() {
        for duration in [1e-3, 1e-2] {
            let slew = Slew::new(
                (0.0, std::f64::consts::FRAC_PI_2),
                (0.0, 0.0),
                0.2,
                duration,
            )
            .unwrap();
            let reference = drive_work_on_a_fine_grid(&slew);
            assert!(reference > 1e-3, "the drives do work: {reference:e} J");
            for (method, dt, balance_tolerance, agreement) in [
                (Method::Dopri5, 1e-3, 1e-6, 1e-6),
                (Method::Rk4, duration / 100.0, 1e-6, 1e-6),
                (Method::Newmark, duration / 200.0, 1e-3, 1e-3),
            ] {
                if method != Method::Dopri5 {
                    let coarse = SimulationOptions {
                        duration: 0.3,
                        method,
                        ..SimulationOptions::default()
                    };
                    let (_, system, tower) = turning_tower();
                    let slewing = Slewing {
                        tower: &tower,
                        slew: &slew,
                    };
                    let refused = simulate_slewing(
                        &system,
                        &slewing,
                        &SmoothRoad { suspensions: 6 },
                        &coarse,
                    );
                    assert!(
                        matches!(
                            refused,
                            Err(roverdyn::response::ResponseError::SlewNotResolved { .. })
                        ),
                        "{method:?} at 1 ms: {refused:?}"
                    );
                }
                let (_, e) = account(method, &slew, 0.3, dt);
                let drive = e.drive_work[e.drive_work.len() - 1];
                let worst = (0..e.kinetic.len())
                    .map(|k| e.balance(k).abs())
                    .fold(0.0, f64::max);
                assert!(
                    worst < balance_tolerance * drive,
                    "{method:?}, T = {duration} s: balance {worst:e} J of {drive:e} J"
                );
                assert!(
                    (drive - reference).abs() < agreement * reference,
                    "{method:?}, T = {duration} s: drive work {drive:e} J, fine grid {reference:e} J"
                );
            }
        }
    }

    /// The energy account of a run at 1 kHz output (rtol 1e-10) with step `dt`.
    fn account(
        method: Method,
        slew: &Slew,
        duration: f64,
        dt: f64,
    ) -> (roverdyn::response::Response, roverdyn::response::Energies) {
        let options = SimulationOptions {
            duration,
            dt,
            method,
            rtol: 1e-10,
            atol: 1e-13,
            ..SimulationOptions::default()
        };
        let (p, system, tower) = turning_tower();
        let slewing = Slewing {
            tower: &tower,
            slew,
        };
        let layout = Layout::of(&p);
        let road = SmoothRoad { suspensions: 6 };
        let r = simulate_slewing_with_energy(&system, &layout, &slewing, &road, &options).unwrap();
        let e = energy_slewing(&system, &layout, &r, &slewing).unwrap();
        (r, e)
    }

    /// rk4 and newmark split their step at the slew's start and end, where the jerk jumps
    /// (as dopri5 lands there): before, a slew starting half-way through a step cost rk4 its
    /// order over that step — 6.2e-4 of the peak against dopri5 at rtol 1e-12 instead of the
    /// 3.5e-6 of the same slew started on a sample (now 3.4e-6 for both). Each split leaves a
    /// knot at the slew's start and end inside their output intervals.
    #[test]
    fn fixed_steps_split_at_the_slew_start_and_end() {
        let (_, system, tower) = turning_tower();
        let road = SmoothRoad { suspensions: 6 };
        let run = |method: Method, start: f64, tight: bool| {
            let slew = Slew::new((0.0, 1.6), (0.0, 0.35), start, 0.05).unwrap();
            let slewing = Slewing {
                tower: &tower,
                slew: &slew,
            };
            let options = SimulationOptions {
                duration: 0.3,
                method,
                rtol: if tight { 1e-12 } else { 1e-9 },
                atol: if tight { 1e-15 } else { 1e-12 },
                ..SimulationOptions::default()
            };
            simulate_slewing(&system, &slewing, &road, &options).unwrap()
        };
        let error = |r: &roverdyn::response::Response, reference: &roverdyn::response::Response| {
            let (mut worst, mut peak) = (0.0f64, 0.0f64);
            for k in 0..r.len() {
                for i in 0..r.dof() {
                    worst = worst.max((r.q(k)[i] - reference.q(k)[i]).abs());
                    peak = peak.max(reference.q(k)[i].abs());
                }
            }
            worst / peak
        };
        let on_grid = error(
            &run(Method::Rk4, 0.1, false),
            &run(Method::Dopri5, 0.1, true),
        );
        let off = run(Method::Rk4, 0.1005, false);
        let off_grid = error(&off, &run(Method::Dopri5, 0.1005, true));
        assert!(on_grid < 1e-5, "{on_grid:e}");
        assert!(
            off_grid < 2.0 * on_grid,
            "off the grid {off_grid:e}, on it {on_grid:e}"
        );
        for r in [off, run(Method::Newmark, 0.1005, false)] {
            let knots: Vec<f64> = r.knots().iter().map(|k| k.t).collect();
            assert_eq!(knots.len(), 2, "{knots:?}");
            assert!(
                (knots[0] - 0.1005).abs() < 1e-12 && (knots[1] - 0.1505).abs() < 1e-12,
                "{knots:?}"
            );
        }
    }

    /// A slew shorter than `shortest_slew` (1e-6 of the later of its start and Δt) is refused;
    /// one just above it is resolved: the same slew started at 0.5 s, where the times carry
    /// 1.1e-16 s of rounding, and at 0 gives the same response within 1e-7 of its peak
    /// (measured 6.5e-10 at twice the bound: the rounding's effect, some 10–30 ulp(start)/T,
    /// is what the bound keeps small).
    #[test]
    fn a_slew_too_short_for_double_precision_is_refused_and_one_above_is_resolved() {
        use roverdyn::response::{ResponseError, shortest_slew};
        let (_, system, tower) = turning_tower();
        let road = SmoothRoad { suspensions: 6 };
        let run = |start: f64, duration: f64, length: f64| {
            let slew = Slew::new(
                (0.0, std::f64::consts::FRAC_PI_2),
                (0.0, 0.0),
                start,
                duration,
            )
            .unwrap();
            let slewing = Slewing {
                tower: &tower,
                slew: &slew,
            };
            let options = SimulationOptions {
                duration: length,
                method: Method::Dopri5,
                ..SimulationOptions::default()
            };
            simulate_slewing(&system, &slewing, &road, &options)
        };
        assert!((shortest_slew(0.0, 1e-3) - 1e-9).abs() < 1e-24);
        assert!((shortest_slew(0.5, 1e-3) - 5e-7).abs() < 1e-21);
        for (start, duration) in [(0.0, 1e-12), (0.0, 9e-10), (0.5, 4e-7), (100.0, 5e-5)] {
            let shortest = shortest_slew(start, 1e-3);
            let refused = run(start, duration, start + 0.01);
            assert!(
                matches!(refused, Err(ResponseError::SlewTooShort { duration: d, shortest: s })
                    if d.to_bits() == duration.to_bits() && s.to_bits() == shortest.to_bits()),
                "{start}, {duration}: {refused:?}"
            );
        }
        let duration = 2.0 * shortest_slew(0.5, 1e-3);
        let early = run(0.0, duration, 0.1).unwrap();
        let late = run(0.5, duration, 0.6).unwrap();
        let (mut worst, mut peak) = (0.0f64, 0.0f64);
        for k in 0..early.len() {
            for i in 0..early.dof() {
                worst = worst.max((late.q(k + 500)[i] - early.q(k)[i]).abs());
                peak = peak.max(early.q(k)[i].abs());
            }
        }
        assert!(peak > 1e-2, "{peak:e}");
        assert!(worst < 1e-7 * peak, "{worst:e} of {peak:e}");
    }

    #[test]
    fn a_slow_manoeuvre_follows_the_quasi_static_response() {
        // Over 20 s the slew's content sits far below the lowest mode (29 rad/s): inertia is
        // negligible and (K + Ṅ − P) x = (b − ȧ) − (Ṅ − P) q_st at every instant.
        let slew = Slew::new((0.0, 3.0), (0.0, 0.6), 0.0, 20.0).unwrap();
        let (r, _) = run(Method::Dopri5, &slew, 20.0);
        let p = tower_model();
        let system = p.linear_system().unwrap();
        let q_st = system.static_equilibrium();
        let tower = TurningTower::new(&p).unwrap();
        let slewing = Slewing {
            tower: &tower,
            slew: &slew,
        };
        let mut worst: f64 = 0.0;
        let mut peak: f64 = 0.0;
        for k in (2000..18000).step_by(500) {
            let terms = tower.terms(&slewing.state(r.t[k]));
            let a = system.stiffness() + &terms.stiffness_correction;
            let rhs = &terms.load - &terms.stiffness_correction * &q_st;
            let x = a.lu().solve(&rhs).unwrap();
            for i in [4, 5] {
                worst = worst.max((r.q(k)[i] - x[i]).abs());
                peak = peak.max(x[i].abs());
            }
        }
        // Measured: 6.5e-10 rad against a quasi-static peak of 9.9e-7 rad (0.07 %).
        assert!(peak > 1e-7, "the manoeuvre moves the tower: {peak:e}");
        assert!(worst < 5e-3 * peak, "{worst:e} vs peak {peak:e}");
    }
}

#[test]
fn slewing_axisymmetric_tower_splits_its_pitch_roll_pair_as_the_closed_form() {
    use roverdyn::lagrange::{SlewState, TurningTower};
    use roverdyn::modal::{ModalOptions, damped_modes_gyroscopic};
    use roverdyn::model::{ActuatorTower, Body, Mount, RigidPart, Suspension, Tower};
    // A platform so heavy and stiff that the tower stands on a fixed base; the tower
    // axisymmetric (I_xi = I_zeta for both parts), G above B, four undamped mounts on a square.
    let s = |i, x, z| Suspension::new(i, None, x, z, 1e15, 0.0).unwrap();
    let platform = Platform::new(
        Body::new(1e8, 1e8, 1e8, 0.0).unwrap(),
        vec![
            s(1, 1.0, 0.5),
            s(2, 1.0, -0.5),
            s(3, -1.0, 0.5),
            s(4, -1.0, -0.5),
        ],
        9.81,
    )
    .unwrap();
    let parts = ActuatorTower::new(
        RigidPart::new("body", 18.0, 0.9, 1.2, 0.9).unwrap(),
        RigidPart::new("rotor", 7.0, 0.4, 0.6, 0.4).unwrap(),
    );
    let (k, a, dy) = (1.5e5, 0.2, 0.4);
    let m = |j, x, z| Mount::new(j, None, x, z, k, 0.0).unwrap();
    let mounts = vec![m(1, a, a), m(2, a, -a), m(3, -a, a), m(4, -a, -a)];
    let tower = Tower::new(parts, [0.0; 3], [0.0, dy, 0.0], mounts, 0.6, 0.0).unwrap();
    let p = platform.with_tower(tower).unwrap();
    let system = p.linear_system().unwrap();
    let turning = TurningTower::new(&p).unwrap();
    // Pitch/roll of the tower about B: J = I_zeta + m d_y^2 (= I_xi + m d_y^2), k_r = 4 k a^2.
    let inertia = 0.9 + 0.4 + 25.0 * dy * dy;
    let k_r = 4.0 * k * a * a;
    let w0 = (k_r / inertia).sqrt();
    for rate in [0.0, 5.0, 40.0] {
        let terms = turning.terms(&SlewState {
            azimuth: [0.6, rate, 0.0],
            elevation: [0.0, 0.0, 0.0],
        });
        let g = rate * (1.2 + 0.6);
        assert!((terms.gyroscopic[(4, 5)] - g).abs() <= 1e-14 * g.max(1.0));
        let modes = damped_modes_gyroscopic(
            &system,
            &(terms.mass_rate + terms.gyroscopic),
            &terms.stiffness_correction,
            &ModalOptions::default(),
        )
        .unwrap();
        let shift = g / (2.0 * inertia);
        let expected = [
            (w0 * w0 + shift * shift).sqrt() - shift,
            (w0 * w0 + shift * shift).sqrt() + shift,
        ];
        for w in expected {
            let nearest = modes
                .iter()
                .map(|m| (m.eigenvalue.im - w).abs() / w)
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-9,
                "rate {rate}: closed form {w}, nearest off by {nearest:e}"
            );
        }
        // Undamped and gyroscopic: the eigenvalues stay on the imaginary axis.
        assert!(
            modes
                .iter()
                .all(|m| m.eigenvalue.re.abs() < 1e-9 * m.omega_n())
        );
    }
}

#[test]
fn newton_route_accepts_the_examples_and_matches_schur() {
    use roverdyn::modal::{ModalOptions, Route, damped_modes_eigen, damped_modes_newton};
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    for file in [
        "examples/paper.toml",
        "examples/tower.toml",
        "tests/data/tower_wheels.toml",
    ] {
        let p = Platform::from_toml_file(root.join(file)).unwrap();
        let sys = p.linear_system().unwrap();
        let o = ModalOptions::default();
        let undamped = roverdyn::modal::undamped_modes_eigen(&sys, &o).unwrap();
        let newton = damped_modes_newton(&sys, &undamped, &o).expect("lightly damped: accepted");
        let schur = damped_modes_eigen(&sys, &o).unwrap();
        for (a, b) in newton.iter().zip(&schur) {
            assert!(
                (a.eigenvalue - b.eigenvalue).norm() <= 1e-12 * b.eigenvalue.norm(),
                "{file}"
            );
            // The same vector up to a complex factor (a tie of the largest components, as for
            // mirror-image wheels, may scale the two by different components).
            let cosine = a.shape.dotc(&b.shape).norm() / (a.shape.norm() * b.shape.norm());
            assert!(
                (1.0 - cosine).abs() < 1e-12,
                "{file}: shapes differ, |cos| = {cosine}"
            );
        }
        let fast = ModalOptions {
            route: Route::Newton,
            ..o
        };
        assert_eq!(
            ModalAnalysis::of(&sys, &fast).unwrap().damped.len(),
            schur.len()
        );
        // One solve per mode (the wheeled model's starts far from their modes take the
        // Gauss–Seidel sweeps first; its mode at exactly √(k/m) needs none): BENCHMARKS.md's count.
        let steps = roverdyn::modal::newton_steps(&sys, &o);
        let expected = match sys.dof() {
            12 => 11,
            n => n,
        };
        assert_eq!(steps, Some(expected), "{file}");
    }
    // An overdamped platform has real eigenvalues: the route declines, Route::Newton falls back.
    let p = Platform::from_toml_file(root.join("tests/data/overdamped.toml")).unwrap();
    let sys = p.linear_system().unwrap();
    let o = ModalOptions::default();
    let undamped = roverdyn::modal::undamped_modes_eigen(&sys, &o).unwrap();
    assert!(damped_modes_newton(&sys, &undamped, &o).is_none());
    let fast = ModalOptions {
        route: Route::Newton,
        ..o
    };
    assert_eq!(
        ModalAnalysis::of(&sys, &fast).unwrap(),
        ModalAnalysis::of(&sys, &o).unwrap()
    );
}

#[test]
fn tower_frf_matches_a_long_simulation() {
    use roverdyn::excitation::Harmonic;
    use roverdyn::response::frf::{InputPattern, frequency_response};
    use roverdyn::response::{Method, SimulationOptions, simulate};
    // The payload's transmissibility by the FRF and by a 20 s dopri5 run from rest (the
    // transient has decayed to < 1e-6: the slowest decay rate is 0.76 1/s).
    let p = tower_model();
    let system = p.linear_system().unwrap();
    let (w, a) = (40.0, 0.01);
    let bounce = InputPattern::Bounce.weights(&p);
    let h = &frequency_response(&system, &[bounce], &[w]).unwrap()[0];
    let road = Harmonic::uniform(6, a, w, 0.0).unwrap();
    let options = SimulationOptions {
        duration: 20.0,
        dt: 2.5e-4,
        method: Method::Dopri5,
        rtol: 1e-11,
        atol: 1e-14,
        ..SimulationOptions::default()
    };
    let r = simulate(&system, &road, &options).unwrap();
    let period = (std::f64::consts::TAU / w / options.dt).ceil() as usize;
    let names = roverdyn::kinematics::Layout::of(&p).names().join(",");
    for (i, (hi, name)) in h.iter().zip(names.split(',')).enumerate() {
        let expected = a * hi.norm();
        let simulated = (r.len() - 2 * period..r.len())
            .map(|k| r.q(k)[i].abs())
            .fold(0.0, f64::max);
        // Sampling reads a peak low by at most (w dt)^2 / 8 = 1.3e-5.
        let rel = (simulated - expected).abs() / expected;
        assert!(
            rel < 2e-5,
            "{name}: FRF {expected:e} vs simulated {simulated:e} ({rel:e})"
        );
    }
}

fn model(name: &str) -> Platform {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    Platform::from_toml_file(root.join(name)).unwrap()
}

#[test]
fn stiff_payload_mounts_converge_to_the_composite_body() {
    // Every mount (tower and payloads) stiffened: the lowest three modes tend to one rigid
    // body's, built independently of the layout, at the penalty rate O(1/k).
    for name in ["examples/payloads.toml", "tests/data/payload_tree.toml"] {
        let p = model(name);
        let e2 = gap(&stiffened_mounts(&p, 1e2));
        let e3 = gap(&stiffened_mounts(&p, 1e3));
        let e4 = gap(&stiffened_mounts(&p, 1e4));
        assert!(e2 < 1e-2 && e2 > 1e-7, "{name}: {e2:e}");
        for (a, b) in [(e2, e3), (e3, e4)] {
            let ratio = b / a;
            assert!((0.07..0.13).contains(&ratio), "{name}: {a:e} -> {b:e}");
        }
        assert!(e4 < 1e-4, "{name}: {e4:e}");
    }
}
