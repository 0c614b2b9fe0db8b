//! Load transfer and the ride speed limit against constructions that do not use them: the
//! contacts' static loads carry the weight; a horizontal acceleration moves load between the
//! contacts without changing their sum; the pitch and roll moments the contacts take are the
//! d'Alembert forces' about the pitch and roll centres, from the masses and heights alone; the
//! ride speed limit brackets the speed where `check`'s ride checks turn from pass to fail.

use approx::assert_relative_eq;
use roverdyn_design::{RideLimits, load_transfer, ride_speed_limit};
use roverdyn_model::Platform;

const HEIGHTS: &str = "ground_height = 0.4\npitch_centre_height = 0.1\nroll_centre_height = 0.05\n";
const HG: f64 = 0.4;
const HP: f64 = 0.1;
const HR: f64 = 0.05;

fn riding(file: &str) -> Platform {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    // The example's own ground_height replaced by these heights.
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("ground_height"))
        .map(|l| format!("{l}\n"))
        .collect();
    let text = text.replacen("[body]\n", &format!("[body]\n{HEIGHTS}"), 1);
    Platform::from_toml_str(&text, &path).unwrap()
}

#[test]
fn the_paper_platform_transfers_load_as_its_moments_say() {
    let p = riding("examples/paper.toml");
    let t = load_transfer(&p).unwrap();
    let m = p.body().mass();
    let g = p.gravity();
    let sum = |f: &dyn Fn(usize) -> f64| (0..t.loads.len()).map(f).sum::<f64>();
    // The weight on the contacts, and no net vertical load from a horizontal acceleration.
    assert_relative_eq!(
        sum(&|i| t.loads[i].static_load),
        m * g,
        max_relative = 1e-12
    );
    assert!(sum(&|i| t.loads[i].per_a_x).abs() < 1e-9 * m);
    assert!(sum(&|i| t.loads[i].per_a_z).abs() < 1e-9 * m);
    // The contacts take the pitch moment m a_x (h_g − h_p) (braking loads the front) and the
    // roll moment m a_z (h_g − h_r) (a right turn loads the left side, z < 0).
    let s = p.suspensions();
    assert_relative_eq!(
        sum(&|i| t.loads[i].per_a_x * s[i].x()),
        -m * (HG - HP),
        max_relative = 1e-10
    );
    assert_relative_eq!(
        sum(&|i| t.loads[i].per_a_z * s[i].z()),
        -m * (HG - HR),
        max_relative = 1e-10
    );
    // The limits are the first zero of N_st + a dN/da, found here by brute force.
    let brute = |per: &dyn Fn(usize) -> f64, sign: f64| {
        (0..t.loads.len())
            .filter(|&i| sign * per(i) < 0.0)
            .map(|i| t.loads[i].static_load / (-sign * per(i)))
            .fold(f64::INFINITY, f64::min)
    };
    let braking = t.braking.as_ref().unwrap();
    assert_relative_eq!(braking.limit, brute(&|i| t.loads[i].per_a_x, -1.0));
    let front = &t.loads[s.iter().position(|s| s.x() > 0.0).unwrap()];
    assert!(front.per_a_x < 0.0, "braking (a_x < 0) loads the front");
    let right = t.turning_right.as_ref().unwrap();
    assert_relative_eq!(right.limit, brute(&|i| t.loads[i].per_a_z, 1.0));
    let at = t
        .loads
        .iter()
        .position(|l| l.suspension == right.suspension)
        .unwrap();
    assert!(s[at].z() > 0.0, "a right turn unloads a right-side contact");
    assert!(t.loads[at].per_a_z < 0.0);
    // At the limit that contact's load is zero, and every other one's is not below it.
    for l in &t.loads {
        let n = l.static_load - braking.limit * l.per_a_x;
        assert!(
            n > -1e-9 * m * g,
            "{} at the braking limit: {n}",
            l.suspension
        );
    }
    assert_relative_eq!(
        t.turn_speed(10.0).unwrap(),
        (right.limit.min(t.turning_left.as_ref().unwrap().limit) * 10.0).sqrt()
    );
}

#[test]
fn the_tower_adds_its_pitch_moment_from_its_mass_and_height() {
    let p = riding("examples/tower.toml");
    let t = load_transfer(&p).unwrap();
    let tower = p.tower().unwrap();
    let (m, m_w) = (p.body().mass(), tower.mass());
    let y_g = tower.centre_of_mass()[1];
    let s = p.suspensions();
    let pitch: f64 = t.loads.iter().zip(s).map(|(l, s)| l.per_a_x * s.x()).sum();
    // Σ m_b a_x (height of G_b above the pitch centre), the mounts' stiffness aside.
    assert_relative_eq!(
        pitch,
        -((m + m_w) * (HG - HP) + m_w * y_g),
        max_relative = 1e-9
    );
    let roll: f64 = t.loads.iter().zip(s).map(|(l, s)| l.per_a_z * s.z()).sum();
    assert_relative_eq!(
        roll,
        -((m + m_w) * (HG - HR) + m_w * y_g),
        max_relative = 1e-9
    );
    let weight: f64 = t.loads.iter().map(|l| l.static_load).sum();
    assert_relative_eq!(weight, (m + m_w) * p.gravity(), max_relative = 1e-12);
}

#[test]
fn a_model_without_ground_height_is_refused_naming_it() {
    let e = load_transfer(&Platform::paper()).unwrap_err().to_string();
    assert!(
        e.starts_with("ground_height: the model has no [body] ground_height"),
        "{e}"
    );
}

#[test]
fn the_ride_speed_limit_brackets_the_change_from_pass_to_fail() {
    let p = riding("examples/paper.toml");
    // examples/damping.toml's ride limits (the defaults fail the lift ratio at 0.1 m/s).
    let ride = RideLimits {
        max_weighted_rms: 1.25,
        max_lift_ratio: 1.1,
        ..RideLimits::default()
    };
    let limit = ride_speed_limit(&p, &ride).unwrap();
    let check = limit
        .check
        .clone()
        .expect("class C fails somewhere below 20 m/s");
    let verdict = |speed: f64| {
        let limits = roverdyn_design::Limits {
            ride: RideLimits {
                speed: [speed, speed],
                points: 1,
                ..ride.clone()
            },
            ..roverdyn_design::Limits::default()
        };
        roverdyn_design::check(&p, &limits)
            .unwrap()
            .results
            .into_iter()
            .filter(|r| r.name.starts_with("ride "))
            .find(|r| !r.pass)
            .map(|r| r.name)
    };
    assert!(limit.speed > 0.1 && limit.speed < 20.0, "{limit:?}");
    let defaults = ride_speed_limit(&p, &RideLimits::default()).unwrap();
    assert!(
        defaults.speed.abs() < f64::MIN_POSITIVE,
        "fails at the first speed already"
    );
    assert_eq!(defaults.check.as_deref(), Some("ride lift_ratio"));
    assert_eq!(verdict(limit.speed), None, "the limit passes");
    assert_eq!(verdict(limit.speed + 1e-3).as_deref(), Some(check.as_str()));
}

/// A ride height so large that the loads overflow is an error, not "no contact unloads"; a
/// radius so large that a·R overflows still has a finite speed.
#[test]
fn overflowing_heights_are_refused_and_huge_radii_have_speeds() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tower.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("ground_height = 0.45", "ground_height = 1e308");
    let p = Platform::from_toml_str(&text, &path).unwrap();
    let e = load_transfer(&p).unwrap_err().to_string();
    assert!(
        e.contains("the load transfer overflows double precision (ground_height = 1e308 m)"),
        "{e}"
    );
    let t = load_transfer(&riding("examples/tower.toml")).unwrap();
    let v = t.turn_speed(1e308).unwrap();
    assert!(v.is_finite() && v > 1e153, "{v}");
}

/// The review's cases: a contact that pulls at rest is refused; a transfer within rounding of
/// zero (the sprung centre of mass at the centres' height, full anti-dive) unloads nothing
/// (it gave 2.7e17 m/s²); a vanishing moment arm (ground_height 1e-310) likewise, not inf.
#[test]
fn degenerate_transfers_are_refused_or_unload_nothing() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paper.toml");
    let paper = std::fs::read_to_string(&path).unwrap();
    let with =
        |from: &str, to: &str| Platform::from_toml_str(&paper.replace(from, to), &path).unwrap();
    let forward = paper
        .replace("x = -0.10", "x = 0.30")
        .replace("x = -0.75", "x = 0.50");
    let e = load_transfer(&Platform::from_toml_str(&forward, &path).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("contact pulls at rest"), "{e}");
    // 144 kg at S, 0.05 m above the centres, balanced by a ballast 0.4 m below S:
    // (144 + m) 0.05 = 0.4 m → m = 7.2 / 0.35.
    let ballast = format!(
        "{}\n[[payload]]\nname = \"ballast\"\non = \"platform\"\nmass = {}\ninertia = [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]]\nbase = {{ x = 0.0, y = -0.3, z = 0.0 }}\ncentre_of_mass = {{ x = 0.0, y = -0.4, z = 0.0 }}\n{}",
        paper.replace(
            "ground_height = 0.45",
            "ground_height = 0.45\npitch_centre_height = 0.4\nroll_centre_height = 0.4"
        ),
        7.2 / 0.35,
        (1..=3)
            .map(|k| format!(
                "[[payload.mount]]\nname = \"b{k}\"\nx = {}\nz = {}\nstiffness = 1e6\ndamping = 100.0\n",
                [0.2, -0.2, 0.0][k - 1],
                [0.1, 0.1, -0.2][k - 1]
            ))
            .collect::<String>()
    );
    let balanced = Platform::from_toml_str(&ballast, &path);
    let t = load_transfer(&balanced.unwrap()).unwrap();
    assert!(t.braking.is_none() && t.turning_left.is_none(), "{t:?}");
    let t = load_transfer(&with("ground_height = 0.45", "ground_height = 1e-310")).unwrap();
    assert!(t.braking.is_none() && t.turning_right.is_none(), "{t:?}");
}
