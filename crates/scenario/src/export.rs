//! `roverdyn export`'s document: the linear model as a state-space system x' = A x + B w,
//! y = C x + D w with named states, inputs and outputs (`roverdyn_design::state_space`, whose
//! docs define them), for MATLAB (`ss(A, B, C, D)` after `jsondecode`) and python-control
//! (`control.ss(doc["A"], doc["B"], doc["C"], doc["D"])`). The outputs' point is the comfort
//! point (`--point`, `--body`).

use nalgebra::DMatrix;
use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use serde::Serialize;

use crate::comfort::{BodyName, frame_of};
use crate::error::{ScenarioError, design_error};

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
    /// `point` on `body` (defaults as `comfort`: the body's centre of mass; the tower with a
    /// tower, else the platform).
    ///
    /// # Errors
    /// The model's errors, [`ScenarioError::NoTower`] for `--body tower` without one,
    /// [`ScenarioError::UnknownBody`], [`ScenarioError::NotFinite`] for a non-finite point.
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
        // The body's errors as `--body` reports them.
        frame_of(platform, &Layout::of(platform), body.as_ref())?;
        let ss = roverdyn::design::state_space(platform, point, body.as_ref().map(BodyName::name))
            .map_err(design_error)?;
        Ok(Self {
            A: rows(&ss.a),
            B: rows(&ss.b),
            C: rows(&ss.c),
            D: rows(&ss.d),
            states: ss.states,
            inputs: ss.inputs,
            outputs: ss.outputs,
            point: ExportPoint {
                body: ss.body,
                position: ss.position,
            },
        })
    }

    /// The JSON document, on one line (shortest round-trip numbers, by serde_json).
    #[must_use]
    pub fn to_json(&self) -> String {
        let mut out = serde_json::to_string(self).unwrap_or_default();
        out.push('\n');
        out
    }
}
