//! `roverdyn export`: the linear model as a state-space system x' = A x + B w, y = C x + D w
//! with named states, inputs and outputs, for MATLAB (`ss(A, B, C, D)` after `jsondecode`) and
//! python-control (`control.ss(doc["A"], doc["B"], doc["C"], doc["D"])`).
//!
//! - states x = (q, q'): the coordinates in the model's order, then `<name>_dot`;
//! - inputs w = (u, u'): the road displacement under every suspension (`road_<label>`), then
//!   its rate (`road_rate_<label>`) — B = [[0, 0], [M⁻¹B_u, M⁻¹B_v]];
//! - outputs y: the coordinates (C = [I 0], D = 0), then the vertical, longitudinal and
//!   lateral acceleration of the comfort point (`point_acc_vertical`, `point_acc_longitudinal`,
//!   `point_acc_lateral`, m/s²: J q'' with J the point's velocity rows, q'' = the lower half of
//!   A x + B w, so these rows have a D part).
//!
//! The matrices are relative to the static equilibrium (gravity does not appear), in SI units.

use nalgebra::DMatrix;
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use serde::Serialize;

use crate::comfort::{BodyName, frame_of};
use crate::error::ScenarioError;

/// The state-space document (JSON keys as the field names).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct StateSpaceExport {
    /// 2n × 2n, by rows.
    pub A: Vec<Vec<f64>>,
    /// 2n × 2N, by rows.
    pub B: Vec<Vec<f64>>,
    /// (n + 3) × 2n, by rows.
    pub C: Vec<Vec<f64>>,
    /// (n + 3) × 2N, by rows.
    pub D: Vec<Vec<f64>>,
    /// The state names.
    pub states: Vec<String>,
    /// The input names.
    pub inputs: Vec<String>,
    /// The output names.
    pub outputs: Vec<String>,
    /// The comfort point: the body it rides on and its position \[m from S\].
    pub point: ExportPoint,
}

/// Where the exported accelerations are taken.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExportPoint {
    /// `platform` or `tower`.
    pub body: String,
    /// (x, y, z) \[m from S, platform axes\].
    pub position: [f64; 3],
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

impl StateSpaceExport {
    /// The state space of `platform` (its tower at the file's angles) with the comfort point
    /// `point` on `body` (defaults as `comfort`: the tower's centre of mass with a tower, else
    /// S).
    ///
    /// # Errors
    /// The model's errors, [`ScenarioError::NoTower`] for `--body tower` without one,
    /// [`ScenarioError::NotFinite`] for a non-finite point.
    pub fn of(
        platform: &Platform,
        point: Option<[f64; 3]>,
        body: Option<BodyName>,
    ) -> Result<Self, ScenarioError> {
        if let Some(v) = point.iter().flatten().find(|v| !v.is_finite()) {
            return Err(ScenarioError::NotFinite {
                place: "--point".into(),
                value: *v,
            });
        }
        let layout = Layout::of(platform);
        let (frame, centre) = frame_of(platform, &layout, body.as_ref())?;
        let body_name = body
            .unwrap_or_else(|| BodyName::default_for(platform))
            .name()
            .to_string();
        let position = point.unwrap_or(centre);
        let system = platform.linear_system().map_err(|e| ScenarioError::Range {
            place: "the model".into(),
            message: e.to_string(),
        })?;
        let n = system.dof();
        let ss = system.state_space();
        let inputs = ss.road_displacement_input.ncols();
        let b = {
            let mut b = DMatrix::zeros(2 * n, 2 * inputs);
            b.view_mut((0, 0), (2 * n, inputs))
                .copy_from(&ss.road_displacement_input);
            b.view_mut((0, inputs), (2 * n, inputs))
                .copy_from(&ss.road_velocity_input);
            b
        };
        // J: the point's (vertical, longitudinal, lateral) velocity per unit rate of each
        // coordinate (point_velocity is linear in q').
        let mut j = DMatrix::zeros(3, n);
        for k in 0..n {
            let mut unit = vec![0.0; n];
            unit[k] = 1.0;
            let v = frame.point_velocity(&unit, position);
            j[(0, k)] = v[1];
            j[(1, k)] = v[0];
            j[(2, k)] = v[2];
        }
        let lower_a = ss.a.rows(n, n).into_owned();
        let lower_b = b.rows(n, n).into_owned();
        let mut c = DMatrix::zeros(n + 3, 2 * n);
        c.view_mut((0, 0), (n, n)).fill_with_identity();
        c.view_mut((n, 0), (3, 2 * n)).copy_from(&(&j * &lower_a));
        let mut d = DMatrix::zeros(n + 3, 2 * inputs);
        d.view_mut((n, 0), (3, 2 * inputs))
            .copy_from(&(&j * &lower_b));
        let names: Vec<String> = layout.names().into_iter().map(String::from).collect();
        let mut labels = vec![String::new(); inputs];
        for e in layout.elements() {
            if let Some(i) = e.road_input() {
                labels[i].clone_from(&e.label);
            }
        }
        let states = names
            .iter()
            .cloned()
            .chain(names.iter().map(|q| format!("{q}_dot")))
            .collect();
        let input_names = labels
            .iter()
            .map(|l| format!("road_{l}"))
            .chain(labels.iter().map(|l| format!("road_rate_{l}")))
            .collect();
        let outputs = names
            .iter()
            .cloned()
            .chain(
                [
                    "point_acc_vertical",
                    "point_acc_longitudinal",
                    "point_acc_lateral",
                ]
                .map(String::from),
            )
            .collect();
        let export = Self {
            A: rows(&ss.a),
            B: rows(&b),
            C: rows(&c),
            D: rows(&d),
            states,
            inputs: input_names,
            outputs,
            point: ExportPoint {
                body: body_name,
                position,
            },
        };
        let finite = [&export.A, &export.B, &export.C, &export.D]
            .iter()
            .all(|m| m.iter().flatten().all(|v| v.is_finite()));
        if !finite {
            return Err(ScenarioError::Range {
                place: "the model".into(),
                message: "the state-space matrices are not finite".into(),
            });
        }
        Ok(export)
    }

    /// The JSON document, on one line (shortest round-trip numbers, by serde_json).
    #[must_use]
    pub fn to_json(&self) -> String {
        let mut out = serde_json::to_string(self).unwrap_or_default();
        out.push('\n');
        out
    }
}
