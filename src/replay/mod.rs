//! Replay of recorded rosbag2 runs through [`crate::cycle`]. (In progress.)

use std::path::PathBuf;

/// Command-line arguments of `flipper_lift replay`.
#[derive(clap::Args, Debug)]
pub struct ReplayArgs {
    /// Input rosbag2 directory, or a bare .mcap / .db3 file.
    pub input: PathBuf,
}

/// Runs a replay.
pub fn run(_args: ReplayArgs) -> anyhow::Result<()> {
    anyhow::bail!("replay is not implemented yet")
}
