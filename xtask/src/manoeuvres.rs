//! `cargo xtask validate`, section 12: manoeuvres, quasi-static. The load transfer of
//! `roverdyn limits` (K⁻¹ Q of the d'Alembert loads, each contact's N = −k δ) against what
//! the masses and heights alone say: the contacts carry the weight, a horizontal acceleration
//! moves load between them without changing the sum, and they take the pitch and roll moments
//! Σ m_b a (height of G_b above the pitch or roll centre); at each limit the first contact's
//! load is zero and no other is below it.

use std::path::Path;

use roverdyn::design::load_transfer;
use roverdyn::model::Platform;

use crate::validate::line;

pub fn run(root: &Path) -> Result<bool, roverdyn::Error> {
    println!("\n12. Manoeuvres: quasi-static load transfer (roverdyn limits)");
    let mut ok = true;
    for name in ["paper.toml", "tower.toml"] {
        let platform = Platform::from_toml_file(root.join("examples").join(name))?;
        let Some(h) = platform.body().heights() else {
            println!("  examples/{name} has no ground_height  FAIL");
            ok = false;
            continue;
        };
        let t = match load_transfer(&platform) {
            Ok(t) => t,
            Err(e) => {
                println!("  examples/{name}: {e}  FAIL");
                ok = false;
                continue;
            }
        };
        // The sprung bodies: (mass, height of the centre of mass above S).
        let mut bodies = vec![(platform.body().mass(), 0.0)];
        if let Some(tower) = platform.tower() {
            bodies.push((tower.mass(), tower.centre_of_mass()[1]));
        }
        for p in platform.payloads() {
            bodies.push((p.mass(), p.centre_of_mass()[1]));
        }
        let sprung: f64 = bodies.iter().map(|(m, _)| m).sum();
        let lifted: f64 = bodies.iter().map(|(m, y)| m * y).sum();
        let s = platform.suspensions();
        let unsprung: f64 = s.iter().filter_map(|s| s.wheel()).map(|w| w.mass()).sum();
        let weight = (sprung + unsprung) * platform.gravity();
        let sum = |f: &dyn Fn(usize) -> f64| (0..t.loads.len()).map(f).sum::<f64>();
        println!(
            "  examples/{name}: S {} m above the road, centres at {} and {} m",
            h.ground(),
            h.pitch_centre(),
            h.roll_centre()
        );
        line(
            &mut ok,
            "    static contact loads vs the weight (relative)",
            (sum(&|i| t.loads[i].static_load) - weight).abs() / weight,
            1e-12,
        );
        line(
            &mut ok,
            "    net load of a horizontal acceleration, a_x and a_z (relative to m_s)",
            sum(&|i| t.loads[i].per_a_x)
                .abs()
                .max(sum(&|i| t.loads[i].per_a_z).abs())
                / sprung,
            1e-12,
        );
        let pitch = -(sprung * (h.ground() - h.pitch_centre()) + lifted);
        line(
            &mut ok,
            "    pitch moment the contacts take vs m_s (h_g - h_p) + sum m_b y_G (relative)",
            (sum(&|i| t.loads[i].per_a_x * s[i].x()) - pitch).abs() / pitch.abs(),
            1e-10,
        );
        let roll = -(sprung * (h.ground() - h.roll_centre()) + lifted);
        line(
            &mut ok,
            "    roll moment the contacts take vs m_s (h_g - h_r) + sum m_b y_G (relative)",
            (sum(&|i| t.loads[i].per_a_z * s[i].z()) - roll).abs() / roll.abs(),
            1e-10,
        );
        for (what, unloading, per_x, per_z) in [
            ("braking", &t.braking, -1.0, 0.0),
            ("accelerating", &t.accelerating, 1.0, 0.0),
            ("turning right", &t.turning_right, 0.0, 1.0),
            ("turning left", &t.turning_left, 0.0, -1.0),
        ] {
            let Some(u) = unloading else {
                println!("    {what}: no contact unloads  FAIL");
                ok = false;
                continue;
            };
            let loads: Vec<f64> = t
                .loads
                .iter()
                .map(|l| l.static_load + u.limit * (per_x * l.per_a_x + per_z * l.per_a_z))
                .collect();
            let least = loads.iter().copied().fold(f64::INFINITY, f64::min);
            println!(
                "    {what:<14} {:.4} m/s² ({:.3} g): suspension {} unloads first",
                u.limit,
                u.limit / platform.gravity(),
                u.suspension
            );
            line(
                &mut ok,
                "      the least contact load at that acceleration (relative to the weight)",
                least.abs() / weight,
                1e-12,
            );
        }
    }
    Ok(ok)
}
