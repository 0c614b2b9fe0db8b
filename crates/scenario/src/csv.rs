//! The CSV schemas (docs/cli.md): `simulate` (whole or streamed block by block) and
//! `frf`. Every number is written by [`crate::numbers::push`].

use roverdyn::excitation::{Manoeuvre, RoadInput};
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use roverdyn::response::frf::InputPattern;
use roverdyn::response::{
    Energies, Response, ResponseError, SimulationOptions, Slewing, element_outputs, energy,
    energy_slewing, simulate_blocks, simulate_blocks_with_energy, simulate_slewing_blocks,
};

use crate::error::ScenarioError;
use crate::numbers::push;

/// Samples per block of a streamed run.
pub const STREAM_BLOCK: usize = 4096;

/// What a streamed run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamedRun {
    /// Samples written.
    pub samples: usize,
    /// Right-hand-side evaluations (or steps) of the solver.
    pub evaluations: usize,
    /// Time of the last sample \[s\].
    pub last_t: f64,
}

/// The `simulate` CSV of one model: which columns, and how the values are referred.
#[derive(Debug, Clone, Copy)]
pub struct SimulateCsv<'a> {
    /// The model (its tower adds the angle columns).
    pub platform: &'a Platform,
    /// Its coordinates and elements.
    pub layout: &'a Layout,
    /// Its linear system (static equilibrium, energies).
    pub system: &'a LinearSystem,
    /// Add the static equilibrium to q and the static deflections to the elements.
    pub absolute: bool,
    /// Add the energy columns.
    pub energy: bool,
    /// A point whose accelerations get columns (vertical, longitudinal, lateral), and whether
    /// their ISO 2631-1 weighted values too (Wk, Wd, Wd realised at the output rate 1/dt).
    pub point: Option<(roverdyn::comfort::Point, bool)>,
    /// A driving manoeuvre: its columns `s,v,a_x,a_z` (and `manoeuvre_work` with the energy).
    pub manoeuvre: Option<&'a Manoeuvre>,
}

/// The digital weightings of the point's three accelerations, with their state.
type PointFilters = Option<[roverdyn::comfort::DigitalWeighting; 3]>;

/// Where [`SimulateCsv`]'s rows go, field by field: the CSV's text ([`Text`]) or an array's
/// numbers (a `Vec<f64>`, row after row), the same values either way.
trait Fields {
    /// The row's first field (t).
    fn first(&mut self, v: f64);
    /// Each further field.
    fn next(&mut self, v: f64);
    /// The row's end.
    fn end(&mut self);
}

/// The CSV's text, every number in shortest round-trip digits ([`push`]).
struct Text {
    out: String,
    buffer: zmij::Buffer,
}

impl Text {
    fn new(out: String) -> Self {
        Self {
            out,
            buffer: zmij::Buffer::new(),
        }
    }
}

impl Fields for Text {
    fn first(&mut self, v: f64) {
        push(&mut self.out, &mut self.buffer, v);
    }
    fn next(&mut self, v: f64) {
        self.out.push(',');
        push(&mut self.out, &mut self.buffer, v);
    }
    fn end(&mut self) {
        self.out.push('\n');
    }
}

impl Fields for Vec<f64> {
    fn first(&mut self, v: f64) {
        self.push(v);
    }
    fn next(&mut self, v: f64) {
        self.push(v);
    }
    fn end(&mut self) {}
}

/// The energy columns of a block of a streamed run: its account, and what came before it —
/// the integrals up to the block's first sample (dissipated, road work, drive work, manoeuvre
/// work) and the run's E(0).
#[derive(Debug)]
struct BlockEnergies<'e> {
    account: &'e Energies,
    before: [f64; 4],
    /// The run's kinetic and elastic energy at t = 0.
    initial: [f64; 2],
}

impl BlockEnergies<'_> {
    /// (dissipated, road_work, drive_work, manoeuvre_work, energy_balance) at sample k of the
    /// block.
    fn at(&self, k: usize) -> [f64; 5] {
        let e = self.account;
        let [d, r, w, m] = self.before;
        let (d, r) = (e.dissipated[k] + d, e.road_work[k] + r);
        let (w, m) = (e.drive_work[k] + w, e.manoeuvre_work[k] + m);
        let [k0, v0] = self.initial;
        [
            d,
            r,
            w,
            m,
            e.kinetic[k] + e.elastic[k] + d - r - w - m - k0 - v0,
        ]
    }
}

impl SimulateCsv<'_> {
    /// The columns' names, in order (docs/cli.md, "simulate").
    #[must_use]
    pub fn columns(&self) -> Vec<String> {
        let names = self.layout.names();
        let (own, further) = names.split_at(3);
        let mut out = vec!["t".to_string()];
        out.extend(own.iter().map(|name| (*name).to_string()));
        out.extend(own.iter().map(|name| format!("{name}_dot")));
        for name in further {
            out.extend([(*name).to_string(), format!("{name}_dot")]);
        }
        out.extend(names.iter().map(|name| format!("{name}_ddot")));
        for e in self.layout.elements() {
            let (deflection, force) = e.columns();
            out.extend([deflection.to_string(), force.to_string()]);
        }
        let tower = self.platform.tower();
        if tower.is_some() {
            out.extend(["azimuth_deg", "elevation_deg"].map(String::from));
        }
        if self.energy {
            out.extend(["kinetic", "elastic", "dissipated", "road_work"].map(String::from));
            if tower.is_some() {
                out.push("drive_work".into());
            }
            out.push("energy_balance".into());
        }
        if let Some((_, weighted)) = self.point {
            out.extend(
                [
                    "point_acc_vertical",
                    "point_acc_longitudinal",
                    "point_acc_lateral",
                ]
                .map(String::from),
            );
            if weighted {
                out.extend(
                    [
                        "point_acc_vertical_wk",
                        "point_acc_longitudinal_wd",
                        "point_acc_lateral_wd",
                    ]
                    .map(String::from),
                );
            }
        }
        if self.manoeuvre.is_some() {
            out.extend(["s", "v", "a_x", "a_z"].map(String::from));
            if self.energy {
                out.push("manoeuvre_work".into());
            }
        }
        out.extend(
            self.contact_labels()
                .map(|label| format!("contact_{label}")),
        );
        out
    }

    /// The labels of the unilateral road elements, whose `contact_<label>` columns end the
    /// row.
    fn contact_labels(&self) -> impl Iterator<Item = &str> {
        self.layout
            .elements()
            .iter()
            .filter(|e| e.unilateral)
            .map(|e| e.label.as_str())
    }

    /// The header row (with its newline).
    #[must_use]
    pub fn header(&self) -> String {
        let mut out = self.columns().join(",");
        out.push('\n');
        out
    }

    /// The bytes a run of `options` kept whole ([`SimulateCsv::whole`]: the CSV going to
    /// stdout) would hold at its peak — its samples (t, q, q', q'', u, u', and while the tower
    /// slews the energy integrals), the element outputs, the energy account and the CSV text
    /// at its longest (every field 24 characters and a comma). `None` for a duration or step
    /// the run itself refuses.
    #[must_use]
    pub fn whole_bytes(&self, options: &SimulationOptions, slewing: bool) -> Option<f64> {
        let (duration, dt) = (options.duration, options.dt);
        if !(duration.is_finite() && dt.is_finite() && duration > 0.0 && dt > 0.0) {
            return None;
        }
        let samples = options.samples();
        // A manoeuvre's frame accelerations are stored as two more inputs.
        let frame = if options.drive.is_some() { 2 } else { 0 };
        let (n, m) = (
            self.layout.dof() as f64,
            (self.layout.inputs() + frame) as f64,
        );
        let elements = self.layout.elements().len() as f64;
        let fields = self.columns().len() as f64;
        let along_steps = slewing || options.needs_step_integrals();
        let integrals = if along_steps && self.energy { 4.0 } else { 0.0 };
        // kinetic, elastic, the rates, the running integrals and their work vectors.
        let account = if self.energy { 10.0 } else { 0.0 };
        let doubles = 1.0 + 3.0 * n + 2.0 * m + integrals + 2.0 * elements + account;
        Some(samples * (8.0 * doubles + 25.0 * fields + 1.0))
    }

    /// Fresh digital weightings for the point's columns at output step `dt` \[s\], if wanted.
    fn filters(&self, dt: f64) -> PointFilters {
        use roverdyn::comfort::{WD, WK};
        match self.point {
            Some((_, true)) => Some([
                WK.digital(1.0 / dt),
                WD.digital(1.0 / dt),
                WD.digital(1.0 / dt),
            ]),
            _ => None,
        }
    }

    /// The whole CSV (header and every row) of a response computed in one piece, slewing or
    /// not.
    ///
    /// # Errors
    /// [`ScenarioError::Response`] if the response does not fit the model;
    /// [`ScenarioError::Overflow`] if a derived value overflows.
    pub fn whole(
        &self,
        response: &Response,
        slewing: Option<&Slewing<'_>>,
    ) -> Result<String, ScenarioError> {
        let account = self
            .energy
            .then(|| match slewing {
                Some(s) => energy_slewing(self.system, self.layout, response, s),
                None => energy(self.system, self.layout, response),
            })
            .transpose()?;
        let energies = account.as_ref().map(|account| BlockEnergies {
            account,
            before: [0.0; 4],
            initial: [account.kinetic[0], account.elastic[0]],
        });
        let mut csv = Text::new(self.header());
        csv.out.reserve(response.len() * 300);
        let dt = if response.len() > 1 {
            response.t[1] - response.t[0]
        } else {
            1.0
        };
        let mut filters = self.filters(dt);
        self.rows(
            &mut csv,
            slewing,
            response,
            0,
            energies.as_ref(),
            &mut filters,
        )?;
        Ok(csv.out)
    }

    /// Runs the simulation block by block ([`simulate_blocks`], or
    /// [`simulate_slewing_blocks`] while the tower slews: the energy account then taken along
    /// the integrator's steps) and hands the CSV text — header first, then each block's rows —
    /// to `sink`, and each block with the index of its first new sample to `observe` (a
    /// figure's data), so memory stays that of one block. The text is the same as
    /// [`SimulateCsv::whole`]'s of the same run.
    ///
    /// # Errors
    /// The run's [`ScenarioError::Response`] (a `sink` error becomes
    /// [`ResponseError::Sink`] with its message); [`ScenarioError::Overflow`].
    pub fn stream(
        &self,
        road: &dyn RoadInput,
        options: &SimulationOptions,
        slewing: Option<&Slewing<'_>>,
        sink: &mut dyn FnMut(&str) -> Result<(), String>,
        observe: &mut dyn FnMut(&Response, usize),
    ) -> Result<StreamedRun, ScenarioError> {
        sink(&self.header()).map_err(ResponseError::Sink)?;
        let mut text = Text::new(String::new());
        let mut flush = |text: &mut Text| {
            sink(&text.out)?;
            text.out.clear();
            Ok(())
        };
        self.stream_into(road, options, slewing, &mut text, &mut flush, observe)
    }

    /// [`SimulateCsv::stream`]'s run with each block's rows handed to `sink` as numbers
    /// (row after row, [`SimulateCsv::columns`] per row) instead of text: the same values the
    /// CSV prints, for an array filled without text (the Python package).
    ///
    /// # Errors
    /// As [`SimulateCsv::stream`].
    pub fn stream_values(
        &self,
        road: &dyn RoadInput,
        options: &SimulationOptions,
        slewing: Option<&Slewing<'_>>,
        sink: &mut dyn FnMut(&[f64]) -> Result<(), String>,
        observe: &mut dyn FnMut(&Response, usize),
    ) -> Result<StreamedRun, ScenarioError> {
        let mut values: Vec<f64> = Vec::new();
        let mut flush = |values: &mut Vec<f64>| {
            sink(values)?;
            values.clear();
            Ok(())
        };
        self.stream_into(road, options, slewing, &mut values, &mut flush, observe)
    }

    /// The run of [`SimulateCsv::stream`] with the rows of each block written to `out` and
    /// handed on by `flush`.
    fn stream_into<F: Fields>(
        &self,
        road: &dyn RoadInput,
        options: &SimulationOptions,
        slewing: Option<&Slewing<'_>>,
        out: &mut F,
        flush: &mut dyn FnMut(&mut F) -> Result<(), String>,
        observe: &mut dyn FnMut(&Response, usize),
    ) -> Result<StreamedRun, ScenarioError> {
        // What came before the block: the integrals at its first sample and the run's E(0).
        let mut before = [0.0; 4];
        let mut initial: Option<[f64; 2]> = None;
        let (mut first, mut last_t) = (true, 0.0);
        let mut overflow = None;
        let mut filters = self.filters(options.dt);
        let mut each = |block: &Response| {
            // A run's integrals taken along its steps (slewing, or under a manoeuvre) run from
            // t = 0 in every block; from the samples they start at the block's first sample,
            // and `before` carries them over.
            let account = self
                .energy
                .then(|| match slewing {
                    Some(s) => energy_slewing(self.system, self.layout, block, s),
                    None => energy(self.system, self.layout, block),
                })
                .transpose()?;
            let energies = account.as_ref().map(|account| BlockEnergies {
                account,
                before,
                initial: *initial.get_or_insert([account.kinetic[0], account.elastic[0]]),
            });
            // Later blocks begin with the previous block's last sample, written already.
            let from = usize::from(!std::mem::replace(&mut first, false));
            observe(block, from);
            match self.rows(
                &mut *out,
                slewing,
                block,
                from,
                energies.as_ref(),
                &mut filters,
            ) {
                Ok(()) => {}
                Err(ScenarioError::Response(e)) => return Err(e),
                Err(e) => {
                    let message = e.to_string();
                    overflow = Some(e);
                    return Err(ResponseError::Sink(message));
                }
            }
            flush(&mut *out).map_err(ResponseError::Sink)?;
            // Integrals taken along the steps run from t = 0 already.
            if let Some(e) = energies.as_ref().filter(|_| !block.has_step_integrals()) {
                let [d, r, w, m, _] = e.at(block.len() - 1);
                before = [d, r, w, m];
            }
            last_t = block.t[block.len() - 1];
            Ok(())
        };
        let run = match slewing {
            Some(s) => {
                let layout = self.energy.then_some(self.layout);
                simulate_slewing_blocks(
                    self.system,
                    s,
                    road,
                    options,
                    layout,
                    STREAM_BLOCK,
                    &mut each,
                )
            }
            // A manoeuvre's account is taken along the steps too (knots between the samples).
            None if self.energy && options.needs_step_integrals() => simulate_blocks_with_energy(
                self.system,
                self.layout,
                road,
                options,
                STREAM_BLOCK,
                &mut each,
            ),
            None => simulate_blocks(self.system, road, options, STREAM_BLOCK, &mut each),
        };
        match (run, overflow) {
            (_, Some(e)) => Err(e),
            (run, None) => {
                let run = run?;
                Ok(StreamedRun {
                    samples: run.samples,
                    evaluations: run.evaluations,
                    last_t,
                })
            }
        }
    }

    /// The CSV rows (no header) of values [`SimulateCsv::stream_values`] handed on, row after
    /// row: the text [`SimulateCsv::stream`] writes for them.
    #[must_use]
    pub fn rows_text(&self, values: &[f64]) -> String {
        rows_text(values, self.columns().len())
    }

    /// The rows of samples `from..` of `r` into `out`; `energies` for the energy columns (of a
    /// whole run: its own account; of a block: see [`BlockEnergies`]).
    fn rows(
        &self,
        out: &mut impl Fields,
        slewing: Option<&Slewing<'_>>,
        r: &Response,
        from: usize,
        energies: Option<&BlockEnergies<'_>>,
        filters: &mut PointFilters,
    ) -> Result<(), ScenarioError> {
        let q_st: Vec<f64> = self.system.static_equilibrium().iter().copied().collect();
        let static_equilibrium = self.absolute.then_some(q_st.as_slice());
        let tower = self.platform.tower();
        let elements = element_outputs(self.layout, r, static_equilibrium)?;
        let contacts = self.contact_labels().count();
        if elements.contact_elements.len() != contacts {
            return Err(ScenarioError::Range {
                place: "the run".into(),
                message: format!(
                    "the model has {contacts} unilateral road contacts but the response was run \
                     with {} (run it with its contacts: SimulationOptions::contacts)",
                    elements.contact_elements.len()
                ),
            });
        }
        let zeros = vec![0.0; self.layout.dof()];
        let offset = static_equilibrium.unwrap_or(&zeros);
        // The solvers refuse a non-finite state, but a finite one can still overflow what is
        // derived from it (an energy of k u² with u = 1e300): the first such value is an error.
        let overflow: std::cell::Cell<Option<f64>> = std::cell::Cell::new(None);
        let field = |out: &mut dyn Fields, v: f64| {
            if !v.is_finite() && overflow.get().is_none() {
                overflow.set(Some(v));
            }
            out.next(v);
        };
        for k in from..r.len() {
            out.first(r.t[k]);
            let (q, q_dot) = (r.q(k), r.q_dot(k));
            for i in 0..3 {
                field(out, q[i] + offset[i]);
            }
            for v in &q_dot[..3] {
                field(out, *v);
            }
            for i in 3..q.len() {
                field(out, q[i] + offset[i]);
                field(out, q_dot[i]);
            }
            for v in r.q_ddot(k) {
                field(out, *v);
            }
            for i in 0..elements.elements {
                let j = k * elements.elements + i;
                field(out, elements.deflection[j]);
                field(out, elements.force[j]);
            }
            if let Some(t) = tower {
                let (azimuth, elevation) = match slewing {
                    Some(s) => {
                        let (a, e) = s.slew.state(r.t[k]);
                        (a[0], e[0])
                    }
                    None => (t.azimuth(), t.elevation()),
                };
                field(out, azimuth.to_degrees());
                field(out, elevation.to_degrees());
            }
            if let Some(block) = energies {
                let e = block.account;
                let [dissipated, road_work, drive_work, _, balance] = block.at(k);
                for v in [e.kinetic[k], e.elastic[k], dissipated, road_work] {
                    field(out, v);
                }
                if tower.is_some() {
                    field(out, drive_work);
                }
                field(out, balance);
            }
            if let Some((point, _)) = &self.point {
                let a = point.frame.point_velocity(r.q_ddot(k), point.position);
                let axes = [a[1], a[0], a[2]];
                for v in axes {
                    field(out, v);
                }
                if let Some(filters) = filters.as_mut() {
                    for (filter, v) in filters.iter_mut().zip(axes) {
                        field(out, filter.step(v));
                    }
                }
            }
            if let Some(m) = self.manoeuvre {
                let t = r.t[k];
                // The accelerations the equations took at this sample (at a knot: one side's,
                // as its q''), or the manoeuvre's own where they took none (a steady one).
                let (a_x, a_z) = r
                    .frame_accelerations(k)
                    .unwrap_or_else(|| m.accelerations(t));
                for v in [m.distance(t), m.speed(t), a_x, a_z] {
                    field(out, v);
                }
                if let Some(block) = energies {
                    field(out, block.at(k)[3]);
                }
            }
            for &c in &elements.contact[k * contacts..(k + 1) * contacts] {
                field(out, if c { 1.0 } else { 0.0 });
            }
            out.end();
            if let Some(value) = overflow.get() {
                return Err(ScenarioError::Overflow { t: r.t[k], value });
            }
        }
        Ok(())
    }
}

/// The `frf` table — its columns and its values row after row, what [`frf_csv`] prints: `omega,frequency_hz`, then per pattern and coordinate
/// `<pattern>_<dof>_mag,<pattern>_<dof>_phase`; `h[p][k·n + i]` is H of pattern p at
/// frequency k for coordinate i.
///
/// # Errors
/// [`ScenarioError::NotFiniteResult`] naming ω where H is not finite (`model` names the file).
pub fn frf_table(
    model: &std::path::Path,
    layout: &Layout,
    patterns: &[InputPattern],
    omegas: &[f64],
    h: &[Vec<nalgebra::Complex<f64>>],
) -> Result<(Vec<String>, Vec<f64>), ScenarioError> {
    let n = layout.dof();
    let mut columns = vec!["omega".to_string(), "frequency_hz".to_string()];
    for p in patterns {
        for dof in layout.names() {
            columns.push(format!("{}_{dof}_mag", p.name()));
            columns.push(format!("{}_{dof}_phase", p.name()));
        }
    }
    let mut values = Vec::with_capacity(omegas.len() * columns.len());
    for (k, w) in omegas.iter().enumerate() {
        values.extend([*w, w / std::f64::consts::TAU]);
        for hp in h {
            for z in &hp[k * n..(k + 1) * n] {
                if !(z.re.is_finite() && z.im.is_finite() && z.norm().is_finite()) {
                    return Err(ScenarioError::NotFiniteResult {
                        path: model.to_path_buf(),
                        what: format!(
                            "the frequency response is not finite at omega = {w} rad/s (singular, or beyond floating-point range)"
                        ),
                    });
                }
                values.extend([z.norm(), z.arg()]);
            }
        }
    }
    Ok((columns, values))
}

/// The `frf` CSV: `omega,frequency_hz`, then per pattern and coordinate
/// `<pattern>_<dof>_mag,<pattern>_<dof>_phase`; `h[p][k·n + i]` is H of pattern p at
/// frequency k for coordinate i.
///
/// # Errors
/// [`ScenarioError::NotFiniteResult`] naming ω where H is not finite (`model` names the file).
pub fn frf_csv(
    model: &std::path::Path,
    layout: &Layout,
    patterns: &[InputPattern],
    omegas: &[f64],
    h: &[Vec<nalgebra::Complex<f64>>],
) -> Result<String, ScenarioError> {
    let (columns, values) = frf_table(model, layout, patterns, omegas, h)?;
    let mut csv = columns.join(",");
    csv.push('\n');
    csv.push_str(&rows_text(&values, columns.len()));
    Ok(csv)
}

/// Rows of `width` numbers as CSV lines (shortest round-trip digits, [`push`]).
fn rows_text(values: &[f64], width: usize) -> String {
    let mut text = Text::new(String::with_capacity(values.len() * 20));
    for row in values.chunks_exact(width.max(1)) {
        let mut fields = row.iter();
        if let Some(first) = fields.next() {
            text.first(*first);
        }
        fields.for_each(|v| text.next(*v));
        text.end();
    }
    text.out
}
