//! The time integrators, each written once over [`crate::RightHandSide`]: classical RK4,
//! Dormand–Prince 5(4) with dense output, Newmark-β. The fixed-step methods step on the grid of
//! [`crate::grid::Pieces`]; all of them record through [`crate::recorder::Recorder`].

mod dopri5;
mod newmark;
mod rk4;

pub(crate) use dopri5::dopri5;
pub(crate) use newmark::newmark;
pub(crate) use rk4::{check_rk4_step, rk4};
