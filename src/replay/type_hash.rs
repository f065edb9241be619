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
    let digest = sha256(json.as_bytes());
    let mut s = String::from("RIHS01_");
    for b in digest {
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

/// SHA-256 (FIPS 180-4).
pub fn sha256(data: &[u8]) -> [u8; 32] {
    const K: [u32; 64] = [
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5, 0xd807aa98,
        0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786,
        0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8,
        0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13,
        0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819,
        0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a,
        0x5b9cca4f, 0x682e6ff3, 0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2,
    ];
    let mut h: [u32; 8] = [
        0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19,
    ];
    let mut msg = data.to_vec();
    msg.push(0x80);
    while msg.len() % 64 != 56 {
        msg.push(0);
    }
    msg.extend_from_slice(&((data.len() as u64).wrapping_mul(8)).to_be_bytes());
    for block in msg.chunks_exact(64) {
        let mut w = [0u32; 64];
        for (i, word) in block.chunks_exact(4).enumerate() {
            w[i] = u32::from_be_bytes([word[0], word[1], word[2], word[3]]);
        }
        for i in 16..64 {
            let s0 = w[i - 15].rotate_right(7) ^ w[i - 15].rotate_right(18) ^ (w[i - 15] >> 3);
            let s1 = w[i - 2].rotate_right(17) ^ w[i - 2].rotate_right(19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16].wrapping_add(s0).wrapping_add(w[i - 7]).wrapping_add(s1);
        }
        let mut v = h;
        for i in 0..64 {
            let s1 = v[4].rotate_right(6) ^ v[4].rotate_right(11) ^ v[4].rotate_right(25);
            let ch = (v[4] & v[5]) ^ (!v[4] & v[6]);
            let t1 = v[7]
                .wrapping_add(s1)
                .wrapping_add(ch)
                .wrapping_add(K[i])
                .wrapping_add(w[i]);
            let s0 = v[0].rotate_right(2) ^ v[0].rotate_right(13) ^ v[0].rotate_right(22);
            let maj = (v[0] & v[1]) ^ (v[0] & v[2]) ^ (v[1] & v[2]);
            let t2 = s0.wrapping_add(maj);
            v = [
                t1.wrapping_add(t2),
                v[0],
                v[1],
                v[2],
                v[3].wrapping_add(t1),
                v[4],
                v[5],
                v[6],
            ];
        }
        for (a, b) in h.iter_mut().zip(v) {
            *a = a.wrapping_add(b);
        }
    }
    let mut out = [0u8; 32];
    for (i, x) in h.iter().enumerate() {
        out[4 * i..4 * i + 4].copy_from_slice(&x.to_be_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(b: &[u8]) -> String {
        b.iter().map(|x| format!("{x:02x}")).collect()
    }

    #[test]
    fn sha256_test_vectors() {
        assert_eq!(
            hex(&sha256(b"")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            hex(&sha256(b"abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(
            hex(&sha256(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
        );
    }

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
