//! The RIHS01 type hashes of the topics the node declares itself on Zenoh, computed with the
//! project's REP-2011 hasher ([`crate::replay::type_hash::rihs01`]) from the `.msg`
//! definitions: the project's own from `msg/`, the ROS 2 Jazzy ones written out below
//! (fields only: comments and constants are not part of the hash).

use crate::replay::schema::{HEADER_MSG, LIFT_PREDICTION_MSG, TIME_MSG};
use crate::replay::type_hash::rihs01;

const LIFT_CURVE_MSG: &str = include_str!("../../../msg/msg/LiftCurve.msg");
const FLOAT64_MSG: &str = "float64 data\n";
const VECTOR3_MSG: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const WRENCH_MSG: &str = "Vector3 force\nVector3 torque\n";
const WRENCH_STAMPED_MSG: &str = "std_msgs/Header header\nWrench wrench\n";
const TWIST_MSG: &str = "Vector3 linear\nVector3 angular\n";
const TWIST_STAMPED_MSG: &str = "std_msgs/Header header\nTwist twist\n";
const VECTOR3_STAMPED_MSG: &str = "std_msgs/Header header\nVector3 vector\n";
const JOINT_STATE_MSG: &str =
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n";
const CLOCK_MSG: &str = "builtin_interfaces/Time clock\n";
const DIAGNOSTIC_ARRAY_MSG: &str = "std_msgs/Header header\nDiagnosticStatus[] status\n";
const DIAGNOSTIC_STATUS_MSG: &str = "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\nstring message\nstring hardware_id\nKeyValue[] values\n";
const KEY_VALUE_MSG: &str = "string key\nstring value\n";

const TIME: (&str, &str) = ("builtin_interfaces/msg/Time", TIME_MSG);
const HEADER: (&str, &str) = ("std_msgs/msg/Header", HEADER_MSG);
const VECTOR3: (&str, &str) = ("geometry_msgs/msg/Vector3", VECTOR3_MSG);

/// The RIHS01 hash of `pkg/Name` for the message types the node declares on Zenoh itself,
/// or `None` for any other.
pub fn of(pkg: &str, name: &str) -> Option<String> {
    let full = format!("{pkg}/msg/{name}");
    let (msg, refs): (&str, Vec<(&str, &str)>) = match (pkg, name) {
        ("flipper_lift_msgs", "LiftPrediction") => (LIFT_PREDICTION_MSG, vec![HEADER, TIME]),
        ("flipper_lift_msgs", "LiftCurve") => (LIFT_CURVE_MSG, vec![HEADER, TIME]),
        ("std_msgs", "Float64") => (FLOAT64_MSG, vec![]),
        ("geometry_msgs", "WrenchStamped") => (
            WRENCH_STAMPED_MSG,
            vec![HEADER, TIME, ("geometry_msgs/msg/Wrench", WRENCH_MSG), VECTOR3],
        ),
        ("geometry_msgs", "TwistStamped") => (
            TWIST_STAMPED_MSG,
            vec![HEADER, TIME, ("geometry_msgs/msg/Twist", TWIST_MSG), VECTOR3],
        ),
        ("geometry_msgs", "Vector3Stamped") => (VECTOR3_STAMPED_MSG, vec![HEADER, TIME, VECTOR3]),
        ("sensor_msgs", "JointState") => (JOINT_STATE_MSG, vec![HEADER, TIME]),
        ("rosgraph_msgs", "Clock") => (CLOCK_MSG, vec![TIME]),
        ("diagnostic_msgs", "DiagnosticArray") => (
            DIAGNOSTIC_ARRAY_MSG,
            vec![
                HEADER,
                TIME,
                ("diagnostic_msgs/msg/DiagnosticStatus", DIAGNOSTIC_STATUS_MSG),
                ("diagnostic_msgs/msg/KeyValue", KEY_VALUE_MSG),
            ],
        ),
        _ => return None,
    };
    Some(rihs01(&full, msg, &refs))
}

#[cfg(test)]
mod tests {
    #[test]
    fn published_jazzy_hashes() {
        // std_msgs/msg/Float64 in every ROS 2 Jazzy install (share/std_msgs/msg/Float64.json);
        // the node's other types are checked against rosidl's JSON by tests/node_zenoh.rs
        assert_eq!(
            super::of("std_msgs", "Float64").as_deref(),
            Some("RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a")
        );
        assert_eq!(super::of("std_msgs", "String"), None);
    }
}
