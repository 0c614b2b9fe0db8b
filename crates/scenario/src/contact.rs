//! What the contacts and stops did in a run ([`ContactLog`]), gathered from its samples block
//! by block: per unilateral road element how often it lost the road, the total and the
//! longest time airborne; per element with travel limits its deepest stop engagement. The
//! times are the samples' with the crossings of p = 0 placed by linear interpolation between
//! the two samples around them.

use roverdyn::response::{ContactElement, Contacts, Response};

/// One unilateral road element's record.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// The element's label (its suspension's).
    pub label: String,
    /// Times it lost the road (compressed → airborne; a run that starts with it in the air
    /// counts once).
    pub lost: usize,
    /// Total time airborne \[s\].
    pub airborne: f64,
    /// The longest time airborne at once \[s\].
    pub longest: f64,
    /// The last sample seen, (t, p) with p the element's compression, and the time it last
    /// left the road (while airborne).
    last: Option<(f64, f64)>,
    left_at: Option<f64>,
}

/// One stop's deepest engagement.
#[derive(Debug, Clone, PartialEq)]
pub struct StopRecord {
    /// The element's label; `tire_` never (stops sit on springs and mounts).
    pub label: String,
    /// The deepest engagement beyond the travel \[m\] (0: never engaged).
    pub depth: f64,
    /// `extension` or `compression` for the deepest one (`None`: never engaged).
    pub side: Option<&'static str>,
    /// When \[s\].
    pub t: f64,
}

/// What the contacts and stops of a run did (see the module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactLog {
    elements: Vec<ContactElement>,
    /// Per unilateral road element.
    pub flights: Vec<Flight>,
    /// Per element with travel limits.
    pub stops: Vec<StopRecord>,
    /// The last time seen \[s\].
    t_last: f64,
}

impl ContactLog {
    /// An empty log of `contacts`' elements.
    #[must_use]
    pub fn new(contacts: &Contacts) -> Self {
        let elements = contacts.elements().to_vec();
        let flights = elements
            .iter()
            .filter(|e| e.unilateral)
            .map(|e| Flight {
                label: e.label.clone(),
                lost: 0,
                airborne: 0.0,
                longest: 0.0,
                last: None,
                left_at: None,
            })
            .collect();
        let stops = elements
            .iter()
            .filter(|e| e.travel.is_some())
            .map(|e| StopRecord {
                label: e.label.clone(),
                depth: 0.0,
                side: None,
                t: 0.0,
            })
            .collect();
        Self {
            elements,
            flights,
            stops,
            t_last: 0.0,
        }
    }

    /// Adds samples `from..` of `r` (a whole run or a block of a streamed one).
    pub fn add(&mut self, r: &Response, from: usize) {
        for k in from..r.len() {
            let t = r.t[k];
            let (q, u) = (r.q(k), r.u(k));
            let (q_dot, u_dot) = (r.q_dot(k), r.u_dot(k));
            let (mut f, mut s) = (0, 0);
            for e in &self.elements {
                let d = e.deflection(q, u);
                if e.unilateral {
                    record_flight(&mut self.flights[f], t, e.compression(d));
                    f += 1;
                }
                if let Some(travel) = e.travel {
                    // A unilateral element that does not push carries no force, its stop
                    // included: only engagements that act count.
                    let acts = e.pushes(d, e.deflection_rate(q_dot, u_dot));
                    let stop = &mut self.stops[s];
                    s += 1;
                    if !acts {
                        continue;
                    }
                    for (side, depth) in [
                        ("extension", d - travel.extension()),
                        ("compression", -d - travel.compression()),
                    ] {
                        if depth > stop.depth {
                            (stop.depth, stop.side, stop.t) = (depth, Some(side), t);
                        }
                    }
                }
            }
            self.t_last = t;
        }
    }

    /// The flights counted to the end of the run (an element still airborne at the last
    /// sample flies until then).
    #[must_use]
    pub fn finished(mut self) -> Self {
        for flight in &mut self.flights {
            if let Some(start) = flight.left_at.take() {
                let time = self.t_last - start;
                flight.airborne += time;
                flight.longest = flight.longest.max(time);
            }
        }
        self
    }

    /// Whether any element left the road or any stop engaged.
    #[must_use]
    pub fn anything_happened(&self) -> bool {
        self.flights.iter().any(|f| f.lost > 0 || f.airborne > 0.0)
            || self.stops.iter().any(|s| s.side.is_some())
    }

    /// The summary line (no newline): per element that flew, the times it lost the road and
    /// the time airborne, the elements that never did, and the deepest stop engagement.
    #[must_use]
    pub fn summary(&self) -> String {
        let ms = |t: f64| format!("{:.1} ms", t * 1e3);
        let seconds = |t: f64| roverdyn_num::num(&t).to_string();
        let mut parts = Vec::new();
        if !self.flights.is_empty() {
            let flew: Vec<String> = self
                .flights
                .iter()
                .filter(|f| f.airborne > 0.0)
                .map(|f| {
                    format!(
                        "{} lost the road {} time{}, airborne {} (longest {})",
                        f.label,
                        f.lost,
                        if f.lost == 1 { "" } else { "s" },
                        ms(f.airborne),
                        ms(f.longest)
                    )
                })
                .collect();
            let held: Vec<&str> = self
                .flights
                .iter()
                .filter(|f| f.airborne <= 0.0)
                .map(|f| f.label.as_str())
                .collect();
            let mut text = if flew.is_empty() {
                "every wheel kept the road".to_string()
            } else {
                format!("contact: {}", flew.join("; "))
            };
            if !flew.is_empty() && !held.is_empty() {
                text.push_str(&format!("; {} kept the road", held.join(", ")));
            }
            parts.push(text);
        }
        if !self.stops.is_empty() {
            let deepest = self
                .stops
                .iter()
                .filter(|s| s.side.is_some())
                .max_by(|a, b| a.depth.total_cmp(&b.depth));
            parts.push(match deepest {
                Some(s) => format!(
                    "deepest stop: {} in {} by {:.2} mm at t = {} s",
                    s.label,
                    s.side.unwrap_or_default(),
                    s.depth * 1e3,
                    seconds((s.t * 1e9).round() / 1e9)
                ),
                None => "no stop engaged".to_string(),
            });
        }
        parts.join("; ")
    }
}

/// One sample of a unilateral element's compression `p` at t into its record.
fn record_flight(flight: &mut Flight, t: f64, p: f64) {
    if let Some((t0, p0)) = flight.last {
        // The crossing of p = 0 between the two samples, linearly.
        let crossing = || {
            // (p0 and p lie on both sides of zero, so p0 − p is not zero.)
            t0 + (t - t0) * p0 / (p0 - p)
        };
        if p0 > 0.0 && p <= 0.0 {
            flight.lost += 1;
            flight.left_at = Some(crossing());
        } else if p0 <= 0.0 && p > 0.0 {
            if let Some(start) = flight.left_at.take() {
                let time = crossing() - start;
                flight.airborne += time;
                flight.longest = flight.longest.max(time);
            }
        }
    } else if p <= 0.0 {
        // Airborne from the start (a drop).
        flight.lost += 1;
        flight.left_at = Some(t);
    }
    flight.last = Some((t, p));
}
