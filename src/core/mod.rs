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

/// The nice value of the node's model-build threads (the model's workers inherit it): 10,
/// below the prediction path, which runs at the process's own; or `FLIPPER_LIFT_BUILD_NICE`
/// (0..=19), for `benches/node_latency.rs --rebuild`, which compares values.
pub fn build_nice() -> i32 {
    std::env::var("FLIPPER_LIFT_BUILD_NICE")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|n| (0..=19).contains(n))
        .unwrap_or(10)
}
