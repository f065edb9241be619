//! The core shared by the shells: pure and synchronous, testable without DDS or files.
//!
//! - [`cycle`]: freshness, status, `on_input` / `timer`, time shifts (node and replay).
//! - [`outputs`]: `LiftPrediction`, `WrenchStamped` and `LiftCurve` from model results.
//! - [`inputs`]: the flow at the fin from kinematic inputs (vehicle motion, current, deflection).
//! - [`diagnostics`]: the node's `/diagnostics` status from what it counted.
//! - [`params`]: the parameter services' requests and answers, middleware-neutral.
//! - [`machine`]: the node's state machine (events in, actions out) under the DDS adapter
//!   of [`crate::node`].

pub mod cycle;
pub mod diagnostics;
pub mod inputs;
pub mod machine;
pub mod outputs;
pub mod params;
