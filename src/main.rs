//! The `flipper_lift` command: `node` (the default), `curve`, `figures`, `replay`, `params`.

use clap::{Parser, Subcommand};
use flipper_lift::{cli, node, replay};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "flipper_lift",
    version,
    about = "Lift of a flipper with leading-edge bumps (van Nierop, Alben & Brenner 2008): ROS 2 node, lift curves, replay of recorded runs"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the ROS 2 node (the default with no subcommand).
    Node(node::NodeArgs),
    /// Print (or draw) the lift curve C_L(alpha) and stall fraction at one speed.
    Curve(cli::curve::CurveArgs),
    /// Print (or draw) the spanwise picture at one operating point: chord, g, local stall
    /// angle, stalled stretches and lift per span, station by station.
    Span(cli::span::SpanArgs),
    /// Write the paper's figures (Fig. 2, 3(a), 3(b), 4(a)) as CSV and SVG.
    Figures(cli::figures::FiguresArgs),
    /// Replay a recorded rosbag2 run through the node's cycle logic.
    Replay(replay::ReplayArgs),
    /// Print the parameters the node would use for these ROS arguments (as `ros2 param dump`).
    Params(cli::params::ParamsArgs),
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().collect();
    // `flipper_lift --ros-args ...` (as ros2 run passes it) is the node.
    let result = if argv.get(1).map(|a| a == "--ros-args").unwrap_or(false) {
        node::run_from_args(&argv[1..]).map_err(anyhow::Error::from)
    } else {
        match Cli::parse().command {
            None => node::run(node::NodeArgs::default()).map_err(anyhow::Error::from),
            Some(Command::Node(a)) => node::run(a).map_err(anyhow::Error::from),
            Some(Command::Curve(a)) => cli::curve::run(a).map_err(anyhow::Error::from),
            Some(Command::Span(a)) => cli::span::run(a).map_err(anyhow::Error::from),
            Some(Command::Figures(a)) => cli::figures::run(a).map_err(anyhow::Error::from),
            Some(Command::Replay(a)) => replay::run(a).map_err(anyhow::Error::from),
            Some(Command::Params(a)) => cli::params::run(a).map_err(anyhow::Error::from),
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("flipper_lift: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
