//! The linear model as a state-space system x' = A x + B w, y = C x + D w with named states,
//! inputs and outputs:
//!
//! - states x = (q, q'): the coordinates in the model's order, then `<name>_dot`;
//! - inputs w = (u, u'): the road displacement under every suspension (`road_<label>`), then
//!   its rate (`road_rate_<label>`) — B = [[0, 0], [M⁻¹B_u, M⁻¹B_v]];
//! - outputs y: the coordinates (C = [I 0], D = 0), then the vertical, longitudinal and
//!   lateral acceleration of a point on a rigid body (`point_acc_vertical`,
//!   `point_acc_longitudinal`, `point_acc_lateral`, m/s²: J q'' with J the point's velocity
//!   rows, q'' = the lower half of A x + B w, so these rows have a D part).
//!
//! The matrices are relative to the static equilibrium (gravity does not appear), in SI units;
//! a tower is frozen at the model's angles.

use nalgebra::DMatrix;
use roverdyn_kinematics::Layout;
use roverdyn_linear::LinearSystem;
use roverdyn_model::Platform;

use crate::{DesignError, body_frame, default_body};

/// The state-space system of a model with its names.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// A, 2n × 2n.
    pub a: DMatrix<f64>,
    /// B, 2n × 2N (N road inputs).
    pub b: DMatrix<f64>,
    /// C, (n + 3) × 2n.
    pub c: DMatrix<f64>,
    /// D, (n + 3) × 2N.
    pub d: DMatrix<f64>,
    /// The state names.
    pub states: Vec<String>,
    /// The input names.
    pub inputs: Vec<String>,
    /// The output names.
    pub outputs: Vec<String>,
    /// The body the output point rides on.
    pub body: String,
    /// The output point \[m from S, platform axes\].
    pub position: [f64; 3],
}

/// The state space of `platform` with the output point `point` on `body` (defaults as
/// [`crate::comfort`]: the body's centre of mass; the tower with a tower, else the platform).
///
/// # Errors
/// [`DesignError::Request`] for a non-finite point, [`DesignError::NoSuchBody`],
/// [`DesignError::Equations`] when the equations fail or a matrix is not finite.
///
/// # Example
/// ```
/// let ss = roverdyn_design::state_space(&roverdyn_model::Platform::paper(), None, None)?;
/// assert_eq!((ss.a.nrows(), ss.b.ncols(), ss.c.nrows()), (6, 12, 6));
/// assert_eq!(ss.inputs[0], "road_1");
/// # Ok::<(), roverdyn_design::DesignError>(())
/// ```
pub fn state_space(
    platform: &Platform,
    point: Option<[f64; 3]>,
    body: Option<&str>,
) -> Result<StateSpace, DesignError> {
    if let Some(v) = point.iter().flatten().find(|v| !v.is_finite()) {
        return Err(DesignError::Request {
            what: "point",
            reason: format!("must be finite, got {}", roverdyn_num::num(v)),
        });
    }
    let layout = Layout::of(platform);
    let body = body.unwrap_or_else(|| default_body(platform)).to_string();
    let (frame, centre) = body_frame(platform, &layout, &body)?;
    let position = point.unwrap_or(centre);
    let system =
        LinearSystem::from_platform(platform).map_err(|e| DesignError::Equations(e.to_string()))?;
    let n = system.dof();
    let ss = system.state_space();
    let inputs = ss.road_displacement_input.ncols();
    let mut b = DMatrix::zeros(2 * n, 2 * inputs);
    b.view_mut((0, 0), (2 * n, inputs))
        .copy_from(&ss.road_displacement_input);
    b.view_mut((0, inputs), (2 * n, inputs))
        .copy_from(&ss.road_velocity_input);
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
    if [&ss.a, &b, &c, &d]
        .iter()
        .any(|m| m.iter().any(|v| !v.is_finite()))
    {
        return Err(DesignError::Equations(
            "the state-space matrices are not finite".into(),
        ));
    }
    Ok(StateSpace {
        a: ss.a,
        b,
        c,
        d,
        states,
        inputs: input_names,
        outputs,
        body,
        position,
    })
}
