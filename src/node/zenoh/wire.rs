//! rmw_zenoh's wire format for the endpoints the node declares itself (see [`super`] for
//! why): data key expressions, liveliness tokens with their QoS field, entity GIDs and the
//! 33-byte attachment. Written from rmw_zenoh's sources (ros2/rmw_zenoh,
//! `rmw_zenoh_cpp/src/detail/liveliness_utils.cpp`: `TopicInfo`, `Entity`, `qos_to_keyexpr`,
//! `mangle_name`; `attachment_helpers.cpp`; `docs/design.md`), pure and unit-tested.

use ros2_client::qos::{Durability, History, Reliability};
use ros2_client::QosProfile;

/// An entity kind of a liveliness token (rmw_zenoh's `MP`, `MS`, `SS`, `SC`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Publisher,
    Subscription,
}

impl Kind {
    fn code(self) -> &'static str {
        match self {
            Kind::Publisher => "MP",
            Kind::Subscription => "MS",
        }
    }
}

/// `pkg/Name` → rmw_zenoh's (and DDS's) type name `pkg::msg::dds_::Name_`.
pub fn dds_type(pkg: &str, name: &str) -> String {
    format!("{pkg}::msg::dds_::{name}_")
}

/// The data key of a topic: `<domain>/<name without leading and trailing '/'>/<type>/<hash>`
/// (`TopicInfo`: the namespace's slashes stay key separators).
pub fn topic_key(domain: u16, topic: &str, dds_type: &str, hash: &str) -> String {
    format!("{domain}/{}/{dds_type}/{hash}", topic.trim_matches('/'))
}

/// rmw_zenoh's `mangle_name`: every `/` becomes `%` (a token has no empty chunks), and an
/// empty name is `%`.
pub fn mangle(name: &str) -> String {
    if name.is_empty() {
        "%".into()
    } else {
        name.replace('/', "%")
    }
}

/// Who declares a token: the session, node and entity ids and the node's names.
#[derive(Debug, Clone)]
pub struct Owner<'a> {
    pub domain: u16,
    pub zid: &'a str,
    pub node_id: u64,
    /// The node's namespace (`/` for none) and name.
    pub namespace: &'a str,
    pub node: &'a str,
}

/// The liveliness token of a publisher or subscription:
/// `@ros2_lv/<domain>/<zid>/<node id>/<entity id>/<MP|MS>/<enclave>/<namespace>/<node>/<topic>/<type>/<hash>/<qos>`
/// with the enclave (none here), namespace and topic mangled.
pub fn token(
    o: &Owner,
    entity_id: u64,
    kind: Kind,
    topic: &str,
    dds_type: &str,
    hash: &str,
    qos: &QosProfile,
) -> String {
    let ns = if o.namespace == "/" { "" } else { o.namespace };
    format!(
        "@ros2_lv/{}/{}/{}/{entity_id}/{}/%/{}/{}/{}/{dds_type}/{hash}/{}",
        o.domain,
        o.zid,
        o.node_id,
        kind.code(),
        mangle(ns),
        o.node,
        mangle(topic),
        qos_field(qos)
    )
}

/// rmw_zenoh's compact QoS field, a delta against its default profile (reliable,
/// volatile, keep-last 42, no deadline, lifespan or lease): each policy is written only if
/// it differs, as rmw's enum value:
/// `<reliability>:<durability>:<history>,<depth>:<deadline s>,<ns>:<lifespan s>,<ns>:<liveliness>,<lease s>,<ns>`.
/// Deadline, lifespan and lease are not used by the node (infinite: empty).
pub fn qos_field(q: &QosProfile) -> String {
    // rmw/types.h: RELIABLE 1, BEST_EFFORT 2; TRANSIENT_LOCAL 1, VOLATILE 2; KEEP_LAST 1, KEEP_ALL 2
    let reliability = match q.reliability {
        Reliability::Reliable { .. } => "",
        Reliability::BestEffort => "2",
    };
    let durability = match q.durability {
        Durability::Volatile => "",
        Durability::TransientLocal => "1",
    };
    let (history, depth) = match q.history {
        History::KeepLast { depth: 42 } => ("", String::new()),
        History::KeepLast { depth } => ("", depth.to_string()),
        History::KeepAll => ("2", String::new()),
    };
    format!("{reliability}:{durability}:{history},{depth}:,:,:,,")
}

/// The depth of a keep-last profile (rmw_zenoh's 42 for keep-all and depth 0).
pub fn depth(q: &QosProfile) -> usize {
    match q.history {
        History::KeepLast { depth } if depth > 0 => depth,
        _ => 42,
    }
}

/// The GID of an entity: XXH3-128 of its liveliness token, low 64 bits then high 64 bits,
/// each little-endian (`Entity`'s constructor and `simplified_xxhash3.cpp`).
pub fn gid(token: &str) -> [u8; 16] {
    xxhash_rust::xxh3::xxh3_128(token.as_bytes()).to_le_bytes()
}

/// The attachment of every sample: sequence number (i64 LE), source timestamp (ns since
/// the epoch, i64 LE), the GID as a sequence of 16 bytes (length 16 as one LEB128 byte,
/// then the bytes): 33 bytes, zenoh-ext's serialization of rmw_zenoh's `AttachmentData`.
pub fn attachment(sequence: i64, timestamp_ns: i64, gid: &[u8; 16]) -> [u8; 33] {
    let mut a = [0u8; 33];
    a[..8].copy_from_slice(&sequence.to_le_bytes());
    a[8..16].copy_from_slice(&timestamp_ns.to_le_bytes());
    a[16] = 16;
    a[17..].copy_from_slice(gid);
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    const STRING_HASH: &str = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18";

    fn reliable(depth: usize) -> QosProfile {
        QosProfile::publisher_default()
            .reliability(Reliability::Reliable {
                when_full: ros2_client::qos::WhenFull::Wait(Duration::from_millis(100)),
            })
            .durability(Durability::Volatile)
            .history(History::KeepLast { depth })
    }

    #[test]
    fn keys_and_tokens_as_rmw_zenoh_writes_them() {
        // the talker of demo_nodes_cpp as rmw_zenoh's design.md shows its publisher:
        // `@ros2_lv/0/<zid>/0/10/MP/%/%/talker/%chatter/std_msgs::msg::dds_::String_/RIHS01_.../::,7:,:,:,,`
        let o = Owner {
            domain: 0,
            zid: "8b20917502ee955ac4476e0266340d5c",
            node_id: 0,
            namespace: "/",
            node: "talker",
        };
        let t = token(
            &o,
            10,
            Kind::Publisher,
            "/chatter",
            &dds_type("std_msgs", "String"),
            STRING_HASH,
            &reliable(7),
        );
        assert_eq!(
            t,
            format!("@ros2_lv/0/8b20917502ee955ac4476e0266340d5c/0/10/MP/%/%/talker/%chatter/std_msgs::msg::dds_::String_/{STRING_HASH}/::,7:,:,:,,")
        );
        assert_eq!(
            topic_key(0, "/chatter", "std_msgs::msg::dds_::String_", STRING_HASH),
            format!("0/chatter/std_msgs::msg::dds_::String_/{STRING_HASH}")
        );
        // a namespace: mangled in the token, key separators in the data key
        let o = Owner {
            namespace: "/port",
            node: "flipper_lift",
            ..o
        };
        let q = reliable(1)
            .durability(Durability::TransientLocal)
            .history(History::KeepLast { depth: 1 });
        let t = token(
            &o,
            3,
            Kind::Subscription,
            "/port/lift_curve",
            "x::msg::dds_::Y_",
            "RIHS01_0",
            &q,
        );
        assert!(
            t.contains("/MS/%/%port/flipper_lift/%port%lift_curve/x::msg::dds_::Y_/RIHS01_0/:1:,1:,:,:,,"),
            "{t}"
        );
        assert_eq!(topic_key(7, "/port/lift_curve", "T", "H"), "7/port/lift_curve/T/H");
        let be = reliable(5).reliability(Reliability::BestEffort);
        assert_eq!(qos_field(&be), "2::,5:,:,:,,");
        assert_eq!(qos_field(&reliable(42)), "::,:,:,:,,", "the default depth is left out");
        assert_eq!(depth(&reliable(0)), 42);
    }

    #[test]
    fn attachment_is_33_bytes_in_order() {
        let g = gid("@ros2_lv/0/a/0/1/MP/%/%/n/%t/T/H/::,:,:,:,,");
        assert_ne!(
            g,
            gid("@ros2_lv/0/a/0/2/MP/%/%/n/%t/T/H/::,:,:,:,,"),
            "one GID per token"
        );
        let a = attachment(3, 0x0102_0304_0506_0708, &g);
        assert_eq!(a.len(), 33);
        assert_eq!(a[..8], [3, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(a[8..16], [8, 7, 6, 5, 4, 3, 2, 1]);
        assert_eq!(a[16], 16);
        assert_eq!(a[17..], g);
        // XXH3-128 of the empty input, a published test vector of xxHash
        // (99aa06d3014798d86001c324468d497f): low 64 bits first, little-endian
        let e = gid("");
        assert_eq!(u64::from_le_bytes(e[..8].try_into().unwrap()), 0x6001c324468d497f);
        assert_eq!(u64::from_le_bytes(e[8..].try_into().unwrap()), 0x99aa06d3014798d8);
    }
}
