//! ROS 2 type hashes (REP-2011, `RIHS01_<sha256 hex>`) of the messages the replay writes,
//! for the rosbag2 metadata's `type_description_hash`.
//!
//! The hash is SHA-256 over the JSON of the type description as rosidl builds it
//! (`rosidl_generator_type_description`): `{"type_description": {...}, "referenced_type_descriptions": [...]}`
//! with every field's `default_value` left out, the referenced types sorted by name, keys
//! in rosidl's order and Python's `json.dumps` separators `", "` and `": "`. Constants are
//! not part of it. The descriptions are built from the `.msg` texts the replay already
//! embeds as its schema, so the hash follows the definition.

use super::schema::{HEADER_MSG, LIFT_PREDICTION_MSG, TIME_MSG};
use crate::msgs::type_names;
use sha2::{Digest, Sha256};

/// `type_description_hash` of `flipper_lift_msgs/msg/LiftPrediction`.
pub fn lift_prediction() -> String {
    rihs01(
        type_names::LIFT_PREDICTION,
        LIFT_PREDICTION_MSG,
        &[
            ("std_msgs/msg/Header", HEADER_MSG),
            ("builtin_interfaces/msg/Time", TIME_MSG),
        ],
    )
}

/// The RIHS01 hash of type `name` with definition `msg` (`.msg` text), whose nested types
/// (recursively) are all among `referenced` (full name, `.msg` text).
pub fn rihs01(name: &str, msg: &str, referenced: &[(&str, &str)]) -> String {
    let package = name.split('/').next().unwrap_or("");
    let mut refs: Vec<(&str, &str)> = referenced.to_vec();
    refs.sort_by(|a, b| a.0.cmp(b.0));
    let mut json = String::from("{\"type_description\": ");
    description_json(&mut json, name, msg, package);
    json.push_str(", \"referenced_type_descriptions\": [");
    for (i, (n, m)) in refs.iter().enumerate() {
        if i > 0 {
            json.push_str(", ");
        }
        description_json(&mut json, n, m, n.split('/').next().unwrap_or(""));
    }
    json.push_str("]}");
    let digest = Sha256::digest(json.as_bytes());
    let mut s = String::from("RIHS01_");
    for b in digest.iter() {
        s.push_str(&format!("{b:02x}"));
    }
    s
}

/// rosidl's field type ids (type_description_interfaces/msg/FieldType).
fn primitive_id(t: &str) -> Option<u8> {
    Some(match t {
        "int8" => 2,
        "uint8" | "char" => 3,
        "int16" => 4,
        "uint16" => 5,
        "int32" => 6,
        "uint32" => 7,
        "int64" => 8,
        "uint64" => 9,
        "float32" => 10,
        "float64" => 11,
        "bool" => 15,
        "byte" => 16,
        "string" => 17,
        "wstring" => 18,
        _ => return None,
    })
}

const NESTED: u8 = 1;
const ARRAY: u8 = 48;
const BOUNDED_SEQUENCE: u8 = 96;
const UNBOUNDED_SEQUENCE: u8 = 144;

/// `{"type_name": ..., "fields": [...]}` of one type, fields without default values.
fn description_json(out: &mut String, name: &str, msg: &str, package: &str) {
    out.push_str(&format!("{{\"type_name\": {}, \"fields\": [", json_str(name)));
    let mut first = true;
    for line in msg.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        let Some((ty, rest)) = line.split_once(char::is_whitespace) else {
            continue;
        };
        if rest.contains('=') {
            // a constant (`uint8 STATUS_OK=0`, `uint8 X = 1`): not a field
            continue;
        }
        let Some(field) = rest.split_whitespace().next() else {
            continue;
        };
        let (base, suffix) = match ty.find('[') {
            Some(i) => (&ty[..i], Some(&ty[i + 1..ty.len() - 1])),
            None => (ty, None),
        };
        let (base, string_capacity) = match base.split_once("<=") {
            Some((b, n)) => (b, n.parse::<u64>().unwrap_or(0)),
            None => (base, 0),
        };
        let (mut id, nested) = match primitive_id(base) {
            // bounded strings: string<=N is BOUNDED_STRING (21), wstring<=N 22
            Some(17) if string_capacity > 0 => (21, String::new()),
            Some(18) if string_capacity > 0 => (22, String::new()),
            Some(id) => (id, String::new()),
            None => (NESTED, nested_name(base, package)),
        };
        let mut capacity = 0u64;
        match suffix {
            None => {}
            Some("") => id += UNBOUNDED_SEQUENCE,
            Some(s) => match s.strip_prefix("<=") {
                Some(n) => {
                    id += BOUNDED_SEQUENCE;
                    capacity = n.parse().unwrap_or(0);
                }
                None => {
                    id += ARRAY;
                    capacity = s.parse().unwrap_or(0);
                }
            },
        }
        if !first {
            out.push_str(", ");
        }
        first = false;
        out.push_str(&format!(
            "{{\"name\": {}, \"type\": {{\"type_id\": {id}, \"capacity\": {capacity}, \"string_capacity\": {string_capacity}, \"nested_type_name\": {}}}}}",
            json_str(field),
            json_str(&nested)
        ));
    }
    out.push_str("]}");
}

/// The full name of a nested type as a `.msg` writes it: `pkg/Name` or `pkg/msg/Name`, a
/// bare `Name` of the same package, and `Header` for `std_msgs/msg/Header`.
fn nested_name(t: &str, package: &str) -> String {
    let parts: Vec<&str> = t.split('/').collect();
    match parts.as_slice() {
        [n] if *n == "Header" => "std_msgs/msg/Header".into(),
        [n] => format!("{package}/msg/{n}"),
        [p, n] => format!("{p}/msg/{n}"),
        _ => t.to_string(),
    }
}

/// A JSON string as Python's `json.dumps(ensure_ascii=True)` writes it.
fn json_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 || (c as u32) > 0x7e => {
                let mut buf = [0u16; 2];
                for u in c.encode_utf16(&mut buf) {
                    out.push_str(&format!("\\u{u:04x}"));
                }
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_of_the_ros_jazzy_types_we_embed() {
        // the hashes rosidl gives these Jazzy types (in every ROS 2 Jazzy install)
        assert_eq!(
            rihs01("builtin_interfaces/msg/Time", TIME_MSG, &[]),
            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"
        );
        assert_eq!(
            rihs01(
                "std_msgs/msg/Header",
                HEADER_MSG,
                &[("builtin_interfaces/msg/Time", TIME_MSG)]
            ),
            "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"
        );
        assert_eq!(
            rihs01("std_msgs/msg/Float64", super::super::schema::FLOAT64_MSG, &[]),
            "RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a"
        );
    }

    #[test]
    fn constants_and_comments_are_not_fields() {
        let a = rihs01("p/msg/A", "uint8 X=1\nuint8 Y = 2 # c\n# comment\nfloat64 v\n", &[]);
        let b = rihs01("p/msg/A", "float64 v\n", &[]);
        assert_eq!(a, b);
        assert_ne!(a, rihs01("p/msg/A", "float64 w\n", &[]));
    }
}
