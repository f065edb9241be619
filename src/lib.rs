//! # flipper_lift
//!
//! Real-time lift, stall fraction and stall margin of a hydrofoil or flipper with
//! leading-edge bumps (tubercles), from the aerodynamic model of van Nierop, Alben &
//! Brenner, *How bumps on whale flippers delay stall*, PRL 100, 054502 (2008), with the
//! choices pinned in `MODEL.md`.
//!
//! - [`model`]: the aerodynamic model, a pure library (no I/O, no ROS, no clock).
//! - [`params`], [`params_file`]: the parameter registry and ROS 2 params files.
//! - [`core`]: pure and synchronous logic under the shells: the prediction cycle shared
//!   by the live node and the replay ([`cycle`], re-exported), the output messages, and the
//!   node's state machine.
//! - [`msgs`]: the ROS 2 messages as plain Rust structs.
//! - [`node`], [`replay`], [`cli`]: the thin shells (ROS 2 node, rosbag2 replay, commands).
#![deny(clippy::float_cmp)]

pub mod cache;
pub mod cli;
pub mod core;
pub use crate::core::cycle;
pub mod model;
pub mod msgs;
pub mod node;
pub mod params;
pub mod params_file;
pub mod replay;
