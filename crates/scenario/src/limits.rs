//! `roverdyn limits`: how hard the model may brake, accelerate and turn before a contact
//! unloads, the speed of each steady turn, and how fast it may drive before a ride check fails
//! — the document and the text. The numbers are `roverdyn_design::load_transfer` and
//! `roverdyn_design::ride_speed_limit`. Format: docs/cli.md, "limits".

use std::fmt::Write as _;
use std::path::Path;

use roverdyn::design::{Limits, LoadTransfer, RideSpeedLimit, Unloading};
use roverdyn::prelude::*;
use serde_json::{Value, json};

use crate::error::{ScenarioError, design_error};

/// A `limits` run: the load transfer, the turns' speeds and the ride speed limit.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitsReport {
    /// Per contact, and the four limits.
    pub transfer: LoadTransfer,
    /// (radius \[m\], speed \[m/s\] or `None` when no turn unloads a contact).
    pub turns: Vec<(f64, Option<f64>)>,
    /// The ride speed limit and the road class it is on, when the limits have a `[ride]`.
    pub ride: Option<(RideSpeedLimit, String)>,
}

impl LimitsReport {
    /// The report of `platform` against `limits`; the ride speed limit only when `ride` (the
    /// limits file has a `[ride]` table).
    ///
    /// # Errors
    /// The model without `ground_height`, an analysis that fails, the ride's errors.
    pub fn compute(
        platform: &Platform,
        limits: &Limits,
        ride: bool,
    ) -> Result<Self, ScenarioError> {
        let transfer = roverdyn::design::load_transfer(platform).map_err(design_error)?;
        let turns = limits
            .manoeuvre
            .radius
            .iter()
            .map(|&r| (r, transfer.turn_speed(r)))
            .collect();
        let ride = if ride {
            let limit =
                roverdyn::design::ride_speed_limit(platform, &limits.ride).map_err(design_error)?;
            Some((limit, limits.ride.class.trim().to_ascii_uppercase()))
        } else {
            None
        };
        Ok(Self {
            transfer,
            turns,
            ride,
        })
    }

    /// `limits --format json`'s document: `loads` (per contact `suspension`, `static` \[N\],
    /// `per_a_x`, `per_a_z` \[N per m/s²\]), `braking`, `accelerating`, `turning_right`,
    /// `turning_left` (`{limit [m/s²], suspension}` or null), `turns` (`{radius [m], speed
    /// [m/s] or null}`), `ride_speed_limit` (`{speed [m/s], check, class}` or null).
    #[must_use]
    pub fn document(&self) -> Value {
        let unloading = |u: &Option<Unloading>| {
            u.as_ref().map_or(
                Value::Null,
                |u| json!({ "limit": u.limit, "suspension": u.suspension }),
            )
        };
        let t = &self.transfer;
        json!({
            "loads": t.loads.iter().map(|l| json!({
                "suspension": l.suspension,
                "static": l.static_load,
                "per_a_x": l.per_a_x,
                "per_a_z": l.per_a_z,
            })).collect::<Vec<_>>(),
            "braking": unloading(&t.braking),
            "accelerating": unloading(&t.accelerating),
            "turning_right": unloading(&t.turning_right),
            "turning_left": unloading(&t.turning_left),
            "turns": self.turns.iter().map(|(r, v)| json!({ "radius": r, "speed": v })).collect::<Vec<_>>(),
            "ride_speed_limit": self.ride.as_ref().map_or(Value::Null, |(l, class)| json!({
                "speed": l.speed,
                "check": l.check,
                "class": class,
            })),
        })
    }

    /// The document as pretty-printed JSON with a final newline.
    #[must_use]
    pub fn json(&self) -> String {
        let mut out = serde_json::to_string_pretty(&self.document()).unwrap_or_default();
        out.push('\n');
        out
    }

    /// The table a designer reads: the contacts' loads, the limits in m/s² and g (with a note
    /// when a centre above the road takes part of the transfer past the springs), the turns'
    /// speeds, the ride speed limit.
    #[must_use]
    pub fn text(
        &self,
        model: &Path,
        gravity: f64,
        heights: Option<roverdyn::model::Heights>,
    ) -> String {
        let t = &self.transfer;
        let mut out = format!("roverdyn limits: {}\n\n", model.display());
        let _ = writeln!(
            out,
            "Contact loads (N, compression positive; transfer per m/s²)\n  {:<12} {:>12} {:>12} {:>12}",
            "suspension", "static", "per a_x", "per a_z"
        );
        for l in &t.loads {
            let _ = writeln!(
                out,
                "  {:<12} {:>12.3} {:>12.4} {:>12.4}",
                l.suspension, l.static_load, l.per_a_x, l.per_a_z
            );
        }
        let _ = writeln!(out, "\nWhere the first contact unloads");
        for (name, u) in [
            ("braking", &t.braking),
            ("accelerating", &t.accelerating),
            ("turning right", &t.turning_right),
            ("turning left", &t.turning_left),
        ] {
            let _ = match u {
                Some(u) => writeln!(
                    out,
                    "  {name:<14} {:>9.4} m/s² ({:.3} g), suspension {}",
                    u.limit,
                    u.limit / gravity,
                    u.suspension
                ),
                None => writeln!(
                    out,
                    "  {name:<14} no contact ever unloads (the springs carry no load transfer)"
                ),
            };
        }
        if let Some(h) = heights.filter(|h| h.pitch_centre() > 0.0 || h.roll_centre() > 0.0) {
            let _ = writeln!(
                out,
                "  (pitch centre {} m, roll centre {} m above the road: the linkages carry m_s a h \
                 of the transfer directly, outside these springs' loads, so a wheel's whole \
                 load changes more than shown)",
                roverdyn_num::Num(h.pitch_centre()),
                roverdyn_num::Num(h.roll_centre())
            );
        }
        let _ = writeln!(out, "\nSteady turns (the smaller of left and right)");
        for (r, v) in &self.turns {
            let _ = match v {
                Some(v) => writeln!(out, "  radius {:>8} m: {v:>8.3} m/s", roverdyn_num::Num(*r)),
                None => writeln!(out, "  radius {:>8} m: no limit", roverdyn_num::Num(*r)),
            };
        }
        let _ = match &self.ride {
            Some((l, class)) => match &l.check {
                Some(check) if l.speed > 0.0 => writeln!(
                    out,
                    "\nRide on class {class}: every [ride] check passes up to {:.3} m/s; above it `{check}` fails",
                    l.speed
                ),
                Some(check) => writeln!(
                    out,
                    "\nRide on class {class}: `{check}` fails already at 0.1 m/s"
                ),
                None => writeln!(
                    out,
                    "\nRide on class {class}: every [ride] check passes up to {} m/s (the scan's end)",
                    roverdyn_num::Num(l.speed)
                ),
            },
            None => writeln!(out, "\nRide: no [ride] table in the limits, no speed limit"),
        };
        out
    }
}
