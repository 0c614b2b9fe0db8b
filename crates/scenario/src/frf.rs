//! `roverdyn frf`'s run: the model at its angles, the four road-input patterns (bounce, roll,
//! pitch and one suspension), the log-spaced frequencies and H(iω) — from which the CLI writes
//! the CSV ([`crate::frf_csv`]) and the figure.

use std::path::Path;

use roverdyn::kinematics::Layout;
use roverdyn::prelude::*;
use roverdyn::response::frf::{InputPattern, frequency_response, log_frequencies};

use crate::error::ScenarioError;

/// What `frf` computes: the frequency grid and the single-suspension pattern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfRequest {
    /// Lowest circular frequency \[rad/s\].
    pub from: f64,
    /// Highest circular frequency \[rad/s\].
    pub to: f64,
    /// Number of log-spaced frequencies.
    pub points: usize,
    /// The suspension (1-based) of the single-suspension pattern.
    pub suspension: usize,
}

/// The transmissibilities of a model.
#[derive(Debug, Clone)]
pub struct FrfRun {
    /// The model (at the requested tower angles).
    pub platform: Platform,
    /// Its layout.
    pub layout: Layout,
    /// The input patterns, in the CSV's order.
    pub patterns: Vec<InputPattern>,
    /// The frequencies \[rad/s\].
    pub omegas: Vec<f64>,
    /// H(iω): per pattern, per frequency and coordinate (`omegas.len() × dof`, row-major).
    pub h: Vec<Vec<nalgebra::Complex<f64>>>,
}

impl FrfRun {
    /// Computes the transmissibilities of `platform` (read from `model`, which names it in
    /// messages).
    ///
    /// # Errors
    /// [`ScenarioError::Range`] for a suspension out of range, a bad frequency grid or a failed
    /// response.
    pub fn compute(
        platform: Platform,
        model: &Path,
        request: &FrfRequest,
    ) -> Result<Self, ScenarioError> {
        let in_model = |message: String| ScenarioError::Range {
            place: model.display().to_string(),
            message,
        };
        let n_susp = platform.suspensions().len();
        if request.suspension == 0 || request.suspension > n_susp {
            return Err(ScenarioError::Range {
                place: "--suspension".into(),
                message: format!("must be in 1..={n_susp}, got {}", request.suspension),
            });
        }
        let layout = Layout::of(&platform);
        let system = platform
            .linear_system()
            .map_err(|e| in_model(e.to_string()))?;
        let omegas = log_frequencies(request.from, request.to, request.points)?;
        let patterns = vec![
            InputPattern::Bounce,
            InputPattern::Roll,
            InputPattern::Pitch,
            InputPattern::Single(request.suspension - 1),
        ];
        let weights: Vec<Vec<f64>> = patterns.iter().map(|p| p.weights(&platform)).collect();
        let h =
            frequency_response(&system, &weights, &omegas).map_err(|e| in_model(e.to_string()))?;
        Ok(Self {
            platform,
            layout,
            patterns,
            omegas,
            h,
        })
    }

    /// The undamped natural frequencies \[rad/s\] (the figure marks them).
    ///
    /// # Errors
    /// The analysis' message, after the model's path.
    pub fn natural_frequencies(&self, model: &Path) -> Result<Vec<f64>, ScenarioError> {
        let modal = self.platform.modal().map_err(|e| ScenarioError::Range {
            place: model.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(modal.undamped.iter().map(|m| m.omega).collect())
    }
}
