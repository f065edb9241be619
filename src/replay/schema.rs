//! The message definitions written into output bags, in the `ros2msg` encoding rosbag2
//! uses: the type's `.msg` text, then each dependency after a line of 80 `=` and a
//! `MSG: pkg/Name` line (the layout `ros2 bag record` writes and rosbags, Foxglove and
//! PlotJuggler read).

/// `flipper_lift_msgs/msg/LiftPrediction`, from `msg/msg/LiftPrediction.msg`.
pub const LIFT_PREDICTION_MSG: &str = include_str!("../../msg/msg/LiftPrediction.msg");

/// `std_msgs/msg/Header` (ROS 2 Jazzy).
pub const HEADER_MSG: &str = "# Standard metadata for higher-level stamped data types.
# This is generally used to communicate timestamped data
# in a particular coordinate frame.

# Two-integer timestamp that is expressed as seconds and nanoseconds.
builtin_interfaces/Time stamp

# Transform frame with which this data is associated.
string frame_id
";

/// `builtin_interfaces/msg/Time` (ROS 2 Jazzy).
pub const TIME_MSG: &str = "# This message communicates ROS Time defined here:
# https://design.ros2.org/articles/clock_and_time.html

# The seconds component, valid over all int32 values.
int32 sec

# The nanoseconds component, valid in the range [0, 1e9), to be added to the seconds component.
# e.g.
# The time -1.7 seconds is represented as {sec: -2, nanosec: 3e8}
# The time 1.7 seconds is represented as {sec: 1, nanosec: 7e8}
uint32 nanosec
";

/// `std_msgs/msg/Float64`, used for inputs read from a `.db3` without message definitions.
pub const FLOAT64_MSG: &str = "float64 data\n";

/// The separator line before each dependency.
pub const SEPARATOR: &str = "================================================================================";

/// The full `ros2msg` schema text of `flipper_lift_msgs/msg/LiftPrediction`.
pub fn lift_prediction_schema() -> String {
    let mut s = String::from(LIFT_PREDICTION_MSG.trim_end());
    for (name, text) in [("std_msgs/Header", HEADER_MSG), ("builtin_interfaces/Time", TIME_MSG)] {
        s.push('\n');
        s.push_str(SEPARATOR);
        s.push_str("\nMSG: ");
        s.push_str(name);
        s.push('\n');
        s.push_str(text.trim_end());
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_has_every_dependency_once() {
        let s = lift_prediction_schema();
        assert!(s.starts_with("# One prediction"));
        assert_eq!(s.matches(SEPARATOR).count(), 2);
        assert!(s.contains("\nMSG: std_msgs/Header\n"));
        assert!(s.contains("\nMSG: builtin_interfaces/Time\n"));
        assert!(s.contains("string status_text\n"));
    }
}
