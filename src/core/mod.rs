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

/// How the node's model-build threads run (the model's workers inherit it), always below the
/// prediction path, which runs at the process's own priority.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BuildPriority {
    /// Linux `SCHED_IDLE`: the build runs only on CPU time that no normal thread wants, so a
    /// waking prediction thread preempts it at once.
    Idle,
    /// A nice value (0..=19) under the normal policy.
    Nice(i32),
}

/// The build threads' priority: `FLIPPER_LIFT_BUILD_NICE` (`idle`, or a nice value 0..=19,
/// for `benches/node_latency.rs --rebuild`, which compares them), else `default`.
pub fn build_priority(default: BuildPriority) -> BuildPriority {
    match std::env::var("FLIPPER_LIFT_BUILD_NICE").ok().as_deref() {
        Some("idle") => BuildPriority::Idle,
        Some(v) => v
            .parse()
            .ok()
            .filter(|n| (0..=19).contains(n))
            .map(BuildPriority::Nice)
            .unwrap_or(default),
        None => default,
    }
}

/// The worker threads of a runtime rebuild: every core but one, at least one, so that the
/// prediction path keeps a core; or `FLIPPER_LIFT_BUILD_WORKERS` (>= 1), for
/// `benches/node_latency.rs --rebuild`.
pub fn rebuild_workers() -> usize {
    std::env::var("FLIPPER_LIFT_BUILD_WORKERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|n: &usize| *n >= 1)
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map_or(1, |n| n.get())
                .saturating_sub(1)
                .max(1)
        })
}

/// The message of a caught panic (`"no message"` if it carried none).
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".into())
}
