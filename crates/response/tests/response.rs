//! Time response against independent closed forms: modal superposition of the free vibration,
//! phasor + modal solution of the harmonic forcing; energy balance; errors.

use nalgebra::{Complex, DMatrix, DVector};
use roverdyn_excitation::{Harmonic, RoadInput, SmoothRoad};
use roverdyn_kinematics::Layout;
use roverdyn_linear::LinearSystem;
use roverdyn_modal::{ModalOptions, damped_modes_eigen};
use roverdyn_model::{Body, Platform, Suspension};
use roverdyn_response::frf::{InputPattern, frequency_response};
use roverdyn_response::*;

fn paper() -> (Platform, LinearSystem) {
    let p = Platform::paper();
    let s = LinearSystem::from_platform(&p).unwrap();
    (p, s)
}

/// The free response x(t) = Re Σ_j c_j v_j e^{s_j t} over all 2n eigenpairs (v_j the
/// state-space eigenvectors of the damped modes and their conjugates), V c = x0.
fn modal_free_response(system: &LinearSystem, x0: &[f64], times: &[f64]) -> Vec<DVector<f64>> {
    let modes = damped_modes_eigen(system, &ModalOptions::default()).unwrap();
    let mut pairs: Vec<(Complex<f64>, DVector<Complex<f64>>)> = Vec::new();
    for m in &modes {
        pairs.push((m.eigenvalue, m.state_vector()));
        if m.eigenvalue.im > 0.0 {
            pairs.push((m.eigenvalue.conj(), m.state_vector().conjugate()));
        }
    }
    let v = DMatrix::from_columns(&pairs.iter().map(|p| p.1.clone()).collect::<Vec<_>>());
    let x0c = DVector::from_iterator(x0.len(), x0.iter().map(|&x| Complex::new(x, 0.0)));
    let c = v.clone().lu().solve(&x0c).unwrap();
    times
        .iter()
        .map(|&t| {
            let mut x = DVector::<Complex<f64>>::zeros(x0.len());
            for (j, (s, vj)) in pairs.iter().enumerate() {
                x += vj * (c[j] * (s * t).exp());
            }
            x.map(|z| z.re)
        })
        .collect()
}

fn max_state_error(r: &Response, reference: &[DVector<f64>]) -> f64 {
    (0..r.len())
        .map(|k| (state(r, k) - &reference[k]).amax())
        .fold(0.0, f64::max)
}

#[test]
fn exact_free_vibration_matches_the_modal_closed_form() {
    let (_, sys) = paper();
    let options = SimulationOptions {
        duration: 10.0,
        dt: 1e-3,
        initial: vec![0.02, 0.0, 0.0],
        ..SimulationOptions::default()
    };
    let r = simulate(&sys, &SmoothRoad { suspensions: 6 }, &options).unwrap();
    assert_eq!(r.len(), 10_001);
    assert!((r.t[10_000] - 10.0).abs() < 1e-12);
    let reference = modal_free_response(&sys, &[0.02, 0.0, 0.0, 0.0, 0.0, 0.0], &r.t);
    let scale = reference.iter().map(|x| x.amax()).fold(0.0, f64::max);
    let error = max_state_error(&r, &reference);
    assert!(
        error < 1e-10 * scale.max(1.0),
        "exact vs modal: {error:e} (scale {scale:e})"
    );
}

#[test]
fn integrators_converge_to_the_exact_free_response() {
    let (_, sys) = paper();
    let road = SmoothRoad { suspensions: 6 };
    let base = SimulationOptions {
        duration: 3.0,
        dt: 1e-3,
        initial: vec![0.02, 0.0, 0.0],
        ..SimulationOptions::default()
    };
    let exact = simulate(&sys, &road, &base).unwrap();
    let reference: Vec<DVector<f64>> = (0..exact.len()).map(|k| state(&exact, k)).collect();
    // Measured errors (max over the state, velocities dominate): rk4 ~ 1e-7, dopri5 at the
    // default tolerances ~ 1e-9, newmark (2nd order) ~ 5e-3 of the 0.6 m/s velocity scale.
    for (method, tolerance) in [
        (Method::Rk4, 1e-6),
        (Method::Dopri5, 1e-7),
        (Method::Newmark, 2e-2),
    ] {
        let r = simulate(
            &sys,
            &road,
            &SimulationOptions {
                method,
                ..base.clone()
            },
        )
        .unwrap();
        let e = max_state_error(&r, &reference);
        assert!(e < tolerance, "{method:?}: {e:e}");
    }
}

#[test]
fn conservative_exact_solution_conserves_energy() {
    let (platform, _) = paper();
    let undamped: Vec<Suspension> = platform
        .suspensions()
        .iter()
        .enumerate()
        .map(|(i, s)| Suspension::new(i + 1, None, s.x(), s.z(), s.stiffness(), 0.0).unwrap())
        .collect();
    let p = Platform::new(Body::new(144.0, 35.0, 110.0, 0.0).unwrap(), undamped, 9.81).unwrap();
    let sys = LinearSystem::from_platform(&p).unwrap();
    let options = SimulationOptions {
        initial: vec![0.02, 0.01, -0.02],
        initial_velocity: vec![0.1, 0.0, 0.3],
        ..SimulationOptions::default()
    };
    let r = simulate(&sys, &SmoothRoad { suspensions: 6 }, &options).unwrap();
    let e = energy(&sys, &Layout::of(&p), &r).unwrap();
    let e0 = e.kinetic[0] + e.elastic[0];
    for k in (0..r.len()).step_by(97) {
        assert!(
            ((e.kinetic[k] + e.elastic[k]) - e0).abs() <= 1e-9 * e0,
            "t = {}",
            r.t[k]
        );
    }
}

#[test]
fn damped_energy_balance_per_integrator() {
    let (platform, sys) = paper();
    let road = SmoothRoad { suspensions: 6 };
    let base = SimulationOptions {
        duration: 5.0,
        initial: vec![0.02, 0.0, 0.0],
        ..SimulationOptions::default()
    };
    // Tolerances relative to E(0): the Simpson quadrature of the dissipation (measured 9e-8 at
    // Δt = 1 ms: the dissipated power oscillates at up to 2ω01 = 93 rad/s) plus each method's
    // own error.
    for (method, tolerance) in [
        (Method::Exact, 3e-7),
        (Method::Rk4, 3e-7),
        (Method::Dopri5, 3e-7),
        (Method::Newmark, 1e-3),
    ] {
        let r = simulate(
            &sys,
            &road,
            &SimulationOptions {
                method,
                ..base.clone()
            },
        )
        .unwrap();
        let e = energy(&sys, &Layout::of(&platform), &r).unwrap();
        let e0 = e.kinetic[0] + e.elastic[0];
        let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
        assert!(
            worst <= tolerance * e0,
            "{method:?}: balance off by {:e} of E(0)",
            worst / e0
        );
        assert!(
            e.dissipated[r.len() - 1] > 0.5 * e0,
            "most of the energy is gone after 5 s"
        );
    }
}

/// Independent exact solution of the harmonic forcing u_i = A sin(ωt): the particular
/// solution Im\[H(ω) A e^{iωt}\] plus the free response of the initial mismatch.
fn harmonic_reference(
    sys: &LinearSystem,
    platform: &Platform,
    amplitude: f64,
    omega: f64,
    times: &[f64],
) -> Vec<DVector<f64>> {
    let p = InputPattern::Bounce.weights(platform);
    let h = &frequency_response(sys, &[p], &[omega]).unwrap()[0];
    let particular = |t: f64| {
        let e = Complex::new(0.0, omega * t).exp() * amplitude;
        let q: Vec<f64> = h.iter().map(|hj| (hj * e).im).collect();
        let v: Vec<f64> = h
            .iter()
            .map(|hj| (hj * e * Complex::new(0.0, omega)).im)
            .collect();
        DVector::from_iterator(6, q.into_iter().chain(v))
    };
    let x0 = -particular(0.0);
    let homogeneous = modal_free_response(sys, x0.as_slice(), times);
    times
        .iter()
        .zip(homogeneous)
        .map(|(&t, xh)| particular(t) + xh)
        .collect()
}

#[test]
fn harmonic_resonance_dopri5_matches_the_exact_solution_and_foh_error_is_as_documented() {
    let (platform, sys) = paper();
    for omega in [46.624917, 34.226910, 29.809825] {
        let road = Harmonic::uniform(6, 0.02, omega, 0.0).unwrap();
        let options = SimulationOptions {
            duration: 4.0,
            method: Method::Dopri5,
            rtol: 1e-10,
            atol: 1e-12,
            ..SimulationOptions::default()
        };
        let r = simulate(&sys, &road, &options).unwrap();
        let reference = harmonic_reference(&sys, &platform, 0.02, omega, &r.t);
        for dof in 0..3 {
            let peak = reference.iter().map(|x| x[dof].abs()).fold(0.0, f64::max);
            let error = (0..r.len())
                .map(|k| (r.q(k)[dof] - reference[k][dof]).abs())
                .fold(0.0, f64::max);
            assert!(
                error <= 1e-6 * peak,
                "ω = {omega}, dof {dof}: {error:e} vs peak {peak:e}"
            );
        }
        // First-order hold: the exact method's error is of order (ωΔt)²/12 of the peak.
        let foh = simulate(
            &sys,
            &road,
            &SimulationOptions {
                method: Method::Exact,
                ..options.clone()
            },
        )
        .unwrap();
        let peak = reference.iter().map(|x| x[0].abs()).fold(0.0, f64::max);
        let error = (0..foh.len())
            .map(|k| (foh.q(k)[0] - reference[k][0]).abs())
            .fold(0.0, f64::max);
        let estimate = (omega * 1e-3).powi(2) / 12.0;
        assert!(
            error / peak < 2.0 * estimate && error / peak > 0.01 * estimate,
            "ω = {omega}: FOH error {:e} vs estimate {estimate:e}",
            error / peak
        );
    }
}

#[test]
fn road_work_balances_with_input() {
    let (platform, sys) = paper();
    let road = Harmonic::uniform(6, 0.01, 30.0, 0.3).unwrap();
    let r = simulate(
        &sys,
        &road,
        &SimulationOptions {
            duration: 2.0,
            method: Method::Dopri5,
            ..SimulationOptions::default()
        },
    )
    .unwrap();
    let e = energy(&sys, &Layout::of(&platform), &r).unwrap();
    let scale = e.road_work.iter().map(|w| w.abs()).fold(0.0, f64::max);
    let worst = (0..r.len()).map(|k| e.balance(k).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-6 * scale, "{worst:e} vs {scale:e}");
}

#[test]
fn errors_name_the_problem() {
    let (_, sys) = paper();
    let road = SmoothRoad { suspensions: 6 };
    let err = simulate(
        &sys,
        &road,
        &SimulationOptions {
            dt: 0.0,
            ..SimulationOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(err.to_string(), "`dt` must be finite and > 0, got 0");
    let err = simulate(
        &sys,
        &road,
        &SimulationOptions {
            duration: f64::NAN,
            ..SimulationOptions::default()
        },
    )
    .unwrap_err();
    assert!(matches!(
        err,
        ResponseError::NotPositive {
            key: "duration",
            ..
        }
    ));
    let err = simulate(
        &sys,
        &road,
        &SimulationOptions {
            initial: vec![0.1],
            ..SimulationOptions::default()
        },
    )
    .unwrap_err();
    assert!(matches!(
        err,
        ResponseError::BadInitialCondition { key: "initial", .. }
    ));
    let err = simulate(
        &sys,
        &SmoothRoad { suspensions: 4 },
        &SimulationOptions::default(),
    )
    .unwrap_err();
    assert_eq!(
        err,
        ResponseError::InputCount {
            expected: 6,
            got: 4
        }
    );
    // RK4 at 0.1 s: far beyond 2√2/46.6 ≈ 0.06 s.
    let err = simulate(
        &sys,
        &road,
        &SimulationOptions {
            dt: 0.1,
            method: Method::Rk4,
            ..SimulationOptions::default()
        },
    )
    .unwrap_err();
    match err {
        ResponseError::StabilityLimit {
            limit, eigenvalue, ..
        } => {
            assert!(
                (limit - 2.0 * 2f64.sqrt() / eigenvalue).abs() < 0.05 * limit,
                "{limit} {eigenvalue}"
            );
        }
        other => panic!("unexpected {other}"),
    }
    let err = simulate(
        &sys,
        &road,
        &SimulationOptions {
            method: Method::Dopri5,
            rtol: -1.0,
            ..SimulationOptions::default()
        },
    )
    .unwrap_err();
    assert!(matches!(
        err,
        ResponseError::NotPositive { key: "rtol", .. }
    ));
    let _ = road.suspensions();
}

#[test]
fn duration_must_be_a_whole_number_of_intervals() {
    let (_, sys) = paper();
    let road = SmoothRoad { suspensions: 6 };
    for (duration, dt) in [(1.0, 0.3), (1e-4, 1e-3)] {
        let err = simulate(
            &sys,
            &road,
            &SimulationOptions {
                duration,
                dt,
                ..SimulationOptions::default()
            },
        )
        .unwrap_err();
        assert_eq!(err, ResponseError::NotMultiple { duration, dt });
    }
    // 0.1 / 0.001 is 100 up to rounding: accepted, the last sample at the duration.
    let r = simulate(
        &sys,
        &road,
        &SimulationOptions {
            duration: 0.1,
            dt: 0.001,
            ..SimulationOptions::default()
        },
    )
    .unwrap();
    assert_eq!(r.len(), 101);
    assert!((r.t[100] - 0.1).abs() < 1e-15);
}

#[test]
fn frf_is_unchanged_by_the_scale_of_the_matrices() {
    let (platform, sys) = paper();
    let p = vec![
        InputPattern::Bounce.weights(&platform),
        InputPattern::Single(2).weights(&platform),
    ];
    let omegas = [0.1, 29.8, 46.6, 500.0];
    let reference = frequency_response(&sys, &p, &omegas).unwrap();
    let big = 1e150;
    let scaled = LinearSystem::new(
        sys.mass() * big,
        sys.damping() * big,
        sys.stiffness() * big,
        sys.road_displacement_input() * big,
        sys.road_velocity_input() * big,
        sys.gravity_load() * big,
    )
    .unwrap();
    let h = frequency_response(&scaled, &p, &omegas).unwrap();
    // Per frequency, relative to the largest of the three amplitudes (small ones come from
    // cancellation and carry the same absolute rounding).
    for (a, b) in reference.iter().zip(&h) {
        for (x, y) in a.chunks(3).zip(b.chunks(3)) {
            let size = x.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (u, v) in x.iter().zip(y) {
                assert!((u - v).norm() <= 1e-12 * size, "{u} vs {v}");
            }
        }
    }
}

#[test]
fn equality_ignores_whether_accelerations_were_computed() {
    let (_, sys) = paper();
    let road = SmoothRoad { suspensions: 6 };
    let options = SimulationOptions {
        duration: 0.05,
        initial: vec![0.01, 0.0, 0.0],
        ..SimulationOptions::default()
    };
    let a = simulate(&sys, &road, &options).unwrap();
    let b = simulate(&sys, &road, &options).unwrap();
    let _ = a.q_ddot(3);
    assert_eq!(a, b);
    let c = simulate(
        &sys,
        &road,
        &SimulationOptions {
            initial: vec![0.02, 0.0, 0.0],
            ..options
        },
    )
    .unwrap();
    assert_ne!(a, c);
}

/// Exactly at a natural frequency of an undamped system Z(ω) is singular: an error naming ω,
/// never NaN amplitudes (3 DOF by the adjugate, 4 DOF by LU); a wrong pattern length and a
/// sweep beyond the point limit are errors too.
#[test]
fn frequency_response_reports_a_singular_impedance_and_bad_sweeps() {
    for n in [3, 4] {
        let stiffness = DMatrix::from_diagonal(&DVector::from_fn(n, |i, _| 4.0 * (i + 1) as f64));
        let system = LinearSystem::new(
            DMatrix::identity(n, n),
            DMatrix::zeros(n, n),
            stiffness,
            DMatrix::<f64>::identity(n, 2) * 3.0,
            DMatrix::zeros(n, 2),
            DVector::zeros(n),
        )
        .unwrap();
        let omegas = [1.0, 2.0, 3.0];
        let err = frequency_response(&system, &[vec![1.0, 1.0]], &omegas).unwrap_err();
        assert_eq!(
            err,
            ResponseError::SingularImpedance { omega: 2.0 },
            "n = {n}"
        );
        assert!(err.to_string().contains("singular at omega = 2 rad/s"));
        let fine = frequency_response(&system, &[vec![1.0, 1.0]], &[1.0, 3.0]).unwrap();
        assert!((fine[0][0].re - 3.0 / 3.0).abs() < 1e-15);
        assert_eq!(
            frequency_response(&system, &[vec![1.0]], &omegas).unwrap_err(),
            ResponseError::InputCount {
                expected: 2,
                got: 1
            }
        );
    }
    assert_eq!(
        frf::log_frequencies(1.0, 10.0, usize::MAX).unwrap_err(),
        ResponseError::TooManyFrequencies {
            points: usize::MAX,
            max: frf::MAX_FREQUENCIES
        }
    );
}

/// A run whose samples would exceed the memory budget is refused before anything is
/// allocated, with the sample count in the message.
#[test]
fn a_run_beyond_the_memory_budget_is_refused_up_front() {
    let (_, system) = paper();
    let options = SimulationOptions {
        duration: 1e9,
        dt: 1e-6,
        ..SimulationOptions::default()
    };
    let err = simulate(&system, &SmoothRoad { suspensions: 6 }, &options).unwrap_err();
    let ResponseError::TooManySamples { samples, .. } = err else {
        panic!("{err:?}");
    };
    assert!((samples - 1e15).abs() <= 1.0);
    assert!(err.to_string().contains("1.000000e15 samples"), "{err}");
}

/// A streamed run hands on exactly the samples of the whole run, bit for bit, block by block
/// (each later block starting with the previous one's last sample), for every method and for
/// a road with breakpoints; q'' on the blocks is the whole run's.
#[test]
fn blocks_concatenate_to_the_whole_run() {
    use roverdyn_excitation::{MovingRoad, Obstacle, ObstacleShape};
    let (platform, system) = paper();
    let points: Vec<(f64, f64)> = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let bump = || Box::new(Obstacle::new(ObstacleShape::HalfSine, 0.05, 0.003, 0.6).unwrap());
    let road = MovingRoad::new(points, 2.0, bump(), bump()).unwrap();
    for method in [Method::Exact, Method::Rk4, Method::Dopri5, Method::Newmark] {
        let options = SimulationOptions {
            duration: 1.0,
            dt: 1e-3,
            method,
            initial: vec![0.01, 0.0, 0.0],
            ..SimulationOptions::default()
        };
        let whole = simulate(&system, &road, &options).unwrap();
        let (mut t, mut q, mut a) = (Vec::<f64>::new(), Vec::new(), Vec::new());
        let mut blocks = 0;
        let run = simulate_blocks(&system, &road, &options, 64, &mut |r: &Response| {
            let skip = usize::from(blocks > 0);
            if skip == 1 {
                assert_eq!(
                    r.t[0].to_bits(),
                    t.last().unwrap().to_bits(),
                    "blocks overlap by one sample"
                );
            }
            for k in skip..r.len() {
                t.push(r.t[k]);
                q.extend_from_slice(r.q(k));
                a.extend_from_slice(r.q_ddot(k));
            }
            blocks += 1;
            Ok(())
        })
        .unwrap();
        assert_eq!(run.samples, whole.len(), "{method:?}");
        assert_eq!(run.evaluations, whole.evaluations, "{method:?}");
        assert_eq!(blocks, 1000usize.div_ceil(64), "{method:?}");
        assert_eq!(t, whole.t, "{method:?}");
        for k in 0..whole.len() {
            assert_eq!(&q[3 * k..3 * k + 3], whole.q(k), "{method:?} q at {k}");
            assert_eq!(
                &a[3 * k..3 * k + 3],
                whole.q_ddot(k),
                "{method:?} q'' at {k}"
            );
        }
    }
    // The sink's error stops the run and comes back.
    let err = simulate_blocks(
        &system,
        &SmoothRoad { suspensions: 6 },
        &SimulationOptions::default(),
        100,
        &mut |_| Err(ResponseError::NonFinite { t: -1.0 }),
    )
    .unwrap_err();
    assert_eq!(err, ResponseError::NonFinite { t: -1.0 });
}

/// The accounting refuses a layout or system that is not the response's, instead of indexing
/// out of bounds.
#[test]
fn accounting_refuses_a_foreign_layout() {
    let (platform, system) = paper();
    let r = simulate(
        &system,
        &SmoothRoad { suspensions: 6 },
        &SimulationOptions {
            duration: 0.1,
            initial: vec![0.01, 0.0, 0.0],
            ..SimulationOptions::default()
        },
    )
    .unwrap();
    let three = Platform::new(
        Body::new(10.0, 1.0, 1.0, 0.0).unwrap(),
        (1..=3)
            .map(|i| {
                Suspension::new(
                    i,
                    None,
                    f64::from(i as u8) - 2.0,
                    0.3 * f64::from(i as u8 % 2),
                    1e4,
                    10.0,
                )
                .unwrap()
            })
            .collect(),
        9.81,
    )
    .unwrap();
    let err = energy(&system, &Layout::of(&three), &r).unwrap_err();
    assert!(
        err.to_string()
            .contains("the layout has 3 coordinates and 3 road inputs, the response 3 and 6"),
        "{err}"
    );
    assert!(element_outputs(&Layout::of(&three), &r, None).is_err());
    assert!(element_outputs(&Layout::of(&platform), &r, Some(&[0.0])).is_err());
    assert!(energy(&system, &Layout::of(&platform), &r).is_ok());
}

/// A measured profile built from data (columns or any reader) drives a run; one that ends
/// before the run does is refused by the library itself, not extrapolated.
#[test]
fn measured_profiles_from_data_and_their_coverage() {
    use roverdyn_excitation::{ExcitationError, MeasuredProfile, MovingRoad};
    let (platform, system) = paper();
    let points: Vec<(f64, f64)> = platform
        .suspensions()
        .iter()
        .map(|s| (s.x(), s.z()))
        .collect();
    let track = |end: f64| {
        MeasuredProfile::new(vec![-2.0, 1.0, 1.05, end], vec![0.0, 0.0, 0.02, 0.02]).unwrap()
    };
    let text = "distance,left,right\n-2,0,0\n1,0,0\n1.05,0.02,0.02\n30,0.02,0.02\n";
    let (left, right) =
        MeasuredProfile::tracks_from_reader(text.as_bytes(), std::path::Path::new("inline"))
            .unwrap();
    assert_eq!(left, track(30.0));
    let options = SimulationOptions {
        duration: 2.0,
        ..SimulationOptions::default()
    };
    let road = MovingRoad::new(points.clone(), 2.0, Box::new(left), Box::new(right)).unwrap();
    let r = simulate(&system, &road, &options).unwrap();
    assert!(
        r.q(r.len() - 1)[0] > 0.01,
        "the platform climbed the 2 cm step"
    );
    // 5 m of road, 2 s at 2 m/s from x up to 0.75 m: needs 4.75 m.
    let short = MovingRoad::new(points, 2.0, Box::new(track(3.0)), Box::new(track(3.0))).unwrap();
    let err = simulate(&system, &short, &options).unwrap_err();
    assert!(
        matches!(err, ResponseError::Road(ExcitationError::ProfileTooShort { end, .. }) if (end - 3.0).abs() < 1e-12),
        "{err:?}"
    );
    assert!(MeasuredProfile::new(vec![0.0, 0.0], vec![0.0, 1.0]).is_err());
    assert!(MeasuredProfile::new(vec![0.0], vec![0.0]).is_err());
    assert!(MeasuredProfile::new(vec![0.0, 1.0], vec![0.0, f64::NAN]).is_err());
    assert!(MeasuredProfile::new(vec![0.0, 1.0], vec![0.0]).is_err());
}

#[test]
fn a_frequency_grid_spanning_the_whole_range_of_f64_is_finite_and_ends_at_its_bounds() {
    // to / from overflows here; the grid is taken between the logarithms instead.
    let grid = frf::log_frequencies(1e-300, 1e300, 601).expect("a valid range");
    assert!(grid.iter().all(|w| w.is_finite() && *w > 0.0));
    assert!(grid.windows(2).all(|p| p[1] > p[0]));
    assert!((grid[0] / 1e-300 - 1.0).abs() < 1e-12, "{}", grid[0]);
    assert!((grid[600] / 1e300 - 1.0).abs() < 1e-12, "{}", grid[600]);
    // One decade per point: the 300th point is 1 to within rounding.
    assert!((grid[300] - 1.0).abs() < 1e-12, "{}", grid[300]);
    // An ordinary range keeps the ratio form, point for point.
    let ordinary = frf::log_frequencies(0.1, 100.0, 4).expect("a valid range");
    let ratio = 1000f64.ln() / 3.0;
    for (k, w) in ordinary.iter().enumerate() {
        assert_eq!(w.to_bits(), (0.1 * (ratio * k as f64).exp()).to_bits());
    }
}

#[test]
fn a_frequency_beyond_the_range_of_omega_squared_m_is_named_not_called_singular() {
    let (_, system) = paper();
    let pattern = vec![1.0; system.road_displacement_input().ncols()];
    // ω² · 144 kg overflows above ≈ 1.1e153 rad/s.
    let omegas = [10.0, 1e150, 1e154, 1e160];
    match frequency_response(&system, &[pattern], &omegas) {
        Err(ResponseError::FrequencyBeyondRange { omega }) => {
            assert_eq!(omega.to_bits(), 1e154f64.to_bits())
        }
        other => panic!("expected FrequencyBeyondRange, got {other:?}"),
    }
}
