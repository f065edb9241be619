//! The ROS 2 node: a thin shell over [`crate::model`] and [`crate::cycle`]. (In progress.)

/// Command-line arguments of `flipper_lift node`.
#[derive(clap::Args, Debug, Default)]
pub struct NodeArgs {
    /// ROS arguments: `--ros-args --params-file FILE -p name:=value -r from:=to ...`
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    pub ros_args: Vec<String>,
}

/// Runs the node.
pub fn run(_args: NodeArgs) -> anyhow::Result<()> {
    anyhow::bail!("the node is not implemented yet")
}

/// Runs the node from raw arguments starting at `--ros-args`.
pub fn run_from_args(args: &[String]) -> anyhow::Result<()> {
    run(NodeArgs {
        ros_args: args.to_vec(),
    })
}
