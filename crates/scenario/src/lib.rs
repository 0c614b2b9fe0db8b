//! # roverdyn-scenario
//!
//! What the `roverdyn` command does, as a library: a Rust user reads a scenario, merges
//! settings over it, builds the road and writes the same documents as the CLI.
//!
//! - [`ScenarioFile`]: the scenario file's schema (`[simulation]`, `[excitation]`, `[slew]`),
//!   serde both ways, unknown keys and wrong types rejected with line, column and key;
//! - [`Overrides`] and [`Scenario::resolve`]: flags merged over a file (a flag wins; the file's
//!   paths are relative to its folder), the model loaded, options, road and slew built;
//! - [`RoadSpec`]: a road by its parameters, built into an excitation for a platform (a
//!   measured profile must cover the ground the run passes);
//! - result schemas: [`ModalReport`] (the `modal --format json` document, `serde::Serialize`),
//!   [`SimulateCsv`] (the `simulate` CSV, whole or streamed block by block), [`frf_csv`],
//!   and the modal map ([`map`]: grid, analysis per point on every core, CSV, closest
//!   approach), [`ComfortReport`] (the `comfort` document: random-road ride, ISO 2631-1
//!   weighted), [`sensitivity`] (`sensitivity`: ∂ω, ∂ζ, ∂s for every parameter of the model
//!   file by its key path), [`check`] (`check`: design limits, pass/fail), [`tune`] (`tune`:
//!   the free parameters changed, least, until `check` passes), [`sweep`] (`sweep`: the
//!   CSV of every variant of a design space — the variants' analysis is
//!   `roverdyn_design::sweep`'s —, sharded, streamed, resumed and merged),
//!   [`StateSpaceExport`] (`export`: A, B, C, D with named states, inputs and outputs);
//! - `figures` (feature `figures`): the commands' figures from these results, drawn by
//!   roverdyn-plot, and `html_report` (`report`: one self-contained HTML page).
//!
//! ```
//! use std::path::Path;
//! use roverdyn_scenario::{Overrides, RoadKind, Scenario, ScenarioFile, SimulateCsv};
//!
//! let model = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/paper.toml");
//! let file = ScenarioFile::from_toml_str(
//!     "[simulation]\nduration = 0.5\n[excitation]\nroad = \"harmonic\"\namplitude = 0.01\nomega = 30.0\n",
//!     Path::new("run.toml"),
//! )?;
//! // A flag over the file: the model, and the method.
//! let flags = Overrides { model: Some(model.into()), method: Some(roverdyn_scenario::MethodName::Rk4), ..Overrides::default() };
//! let scenario = Scenario::resolve(&file, None, &flags, &mut Vec::new())?;
//! assert_eq!(scenario.road_spec.kind(), RoadKind::Harmonic);
//! let response = roverdyn::response::simulate(&scenario.system, scenario.road.as_ref(), &scenario.options)?;
//! let csv = SimulateCsv { platform: &scenario.platform, layout: &scenario.layout, system: &scenario.system, absolute: false, energy: false, point: None, manoeuvre: None }
//!     .whole(&response, None)?;
//! assert!(csv.starts_with("t,y,theta,phi,y_dot,theta_dot,phi_dot,"));
//! assert_eq!(csv.lines().count(), 1 + 501);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod check;
mod comfort;
mod contact;
mod csv;
mod error;
mod export;
#[cfg(feature = "figures")]
pub mod figures;
mod file;
mod frf;
pub mod limits;
pub mod map;
mod modal;
pub mod numbers;
pub mod paths;
mod plan;
#[cfg(feature = "figures")]
mod report;
mod road;
mod sensitivity;
pub mod sweep;
mod tune;

pub use check::{LimitsFile, check, check_document, check_json, check_text, check_warning};
pub use comfort::{BodyName, ComfortReport, ComfortRequest, linear_range_warning};
pub use contact::{ContactLog, Flight, StopRecord};
pub use csv::{STREAM_BLOCK, SimulateCsv, StreamedRun, frf_csv, frf_table};
pub use error::{Place, ScenarioError};
pub use export::{ExportPoint, StateSpaceExport};
pub use file::{
    ContactName, ExcitationTable, MethodName, PerSuspension, RoadKind, ScenarioFile,
    SimulationTable, SlewEnds, SlewTable, Track,
};
pub use frf::{FrfRequest, FrfRun};
pub use limits::LimitsReport;
pub use modal::{
    DampedEntry, ModalReport, TowerEntry, UndampedEntry, analyse as modal_analysis, check_finite,
    text,
};
pub use plan::{Overrides, Scenario, at_angles, load_platform, parse_coordinates, parse_point};
#[cfg(feature = "figures")]
pub use report::html_report;
pub use road::{RoadSpec, describe_road};
pub use roverdyn::design::Sensitivity;
pub use sensitivity::{
    LoadedModel, Parameter, sensitivity, sensitivity_document, sensitivity_json, sensitivity_text,
};
pub use tune::{FreeFile, FreeGroup, tune, tune_document, tune_json, tune_text};
