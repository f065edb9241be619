//! `flipper_lift params [--ros-args ...]`: the parameters the node would run with, resolved
//! from its ROS arguments exactly as the node resolves them, printed in the layout
//! `ros2 param dump` writes (so the output is itself a params file), or `--markdown`: the
//! table of every declared parameter.

use crate::node::args::RosArgs;
use crate::node::params::load_ros;

/// Arguments of `flipper_lift params`.
#[derive(clap::Args, Debug, Default)]
pub struct ParamsArgs {
    /// Print the declarations as a Markdown table (name, type, unit, default, range, description).
    #[arg(long)]
    pub markdown: bool,
    /// ROS arguments as the node takes them: `--ros-args --params-file FILE -p name:=value -r __node:=N -r __ns:=/NS`.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    pub ros_args: Vec<String>,
}

/// The text `flipper_lift params` prints for these ROS arguments, and the warnings it
/// writes to stderr.
pub fn render(ros_args: &[String]) -> Result<(String, Vec<String>), super::error::CliError> {
    let ros = RosArgs::parse(ros_args)?;
    let loaded = load_ros(&ros)?;
    Ok((loaded.dump(&ros.fqn()), loaded.warnings()))
}

/// Runs `flipper_lift params`.
pub fn run(a: ParamsArgs) -> Result<(), super::error::CliError> {
    if a.markdown {
        print!("{}", crate::params::markdown_table());
        return Ok(());
    }
    let (text, warnings) = render(&a.ros_args)?;
    for w in warnings {
        eprintln!("flipper_lift: warning: {w}");
    }
    print!("{text}");
    Ok(())
}
