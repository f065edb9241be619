//! # flipper_lift
//!
//! Real-time lift, stall fraction and stall margin of a hydrofoil or flipper with
//! leading-edge bumps (tubercles), from the aerodynamic model of van Nierop, Alben &
//! Brenner, *How bumps on whale flippers delay stall*, PRL 100, 054502 (2008), with the
//! choices pinned in `MODEL.md`.
//!
//! - [`model`]: the aerodynamic model, a pure library (no I/O, no ROS, no clock).
//! - [`params`], [`params_file`]: the parameter registry and ROS 2 params files.
//! - [`cycle`]: the prediction cycle shared by the live node and the replay.
//! - [`msgs`]: the ROS 2 messages as plain Rust structs.
//! - [`node`], [`replay`], [`cli`]: the thin shells (ROS 2 node, rosbag2 replay, commands).
#![deny(clippy::float_cmp)]

pub mod cli;
pub mod cycle;
pub mod model;
pub mod msgs;
pub mod node;
pub mod params;
pub mod params_file;
pub mod replay;
