//! Start-up discovery against an rclpy (Fast DDS) controller that announced itself long
//! before the node starts (issue 11, item 1), checked on the wire rather than on the clock.
//!
//! Fast DDS answers the node's first SPDP at once with HEARTBEATs of its SEDP writers. A node
//! that drops them (they arrive before RustDDS has the writer proxies) asks for Fast DDS's
//! SEDP data only after Fast DDS's next SEDP HEARTBEAT, a full EDP heartbeat period (1 s)
//! later, and its first prediction comes 1.1 s late. The test sniffs loopback with
//! scripts/rtps_trace.py (an AF_PACKET socket: root in the network namespace) and asserts the
//! order: the node's ACKNACK requesting Fast DDS's SEDP publications comes before Fast DDS's
//! second HEARTBEAT of them. The order does not depend on machine load (the second HEARTBEAT
//! is 1 s after the first; a node that has the HEARTBEAT answers within milliseconds).
//!
//! Without the fix the node sometimes still wins the race (the discovery thread creates the
//! proxies before the event loop reads the HEARTBEATs: 3 of 8 warm starts in one bench run),
//! so the test makes STARTS starts and every one must show the order; an unfixed node passes
//! all of them with a probability of about (3/8)^5 < 1 %.
//!
//! Run inside a loopback-only namespace, as root:
//!   ../shared/bin/isolated env FLIPPER_LIFT_PEERS=... cargo test --offline --test node_discovery

mod node_common;
use node_common::common::{assert_isolated, root, unique_domain_id, Proc};
use node_common::*;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

const BASE: u16 = 30;
const STARTS: usize = 5;

/// scripts/rtps_trace.py on lo for `seconds`, its lines as they come.
fn trace(seconds: f64) -> (Proc, Receiver<String>) {
    let mut child = Command::new("python3")
        .arg(root().join("scripts/rtps_trace.py"))
        .arg(seconds.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start scripts/rtps_trace.py (python3)");
    let out = child.stdout.take().expect("stdout");
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        for l in BufReader::new(out).lines().map_while(Result::ok) {
            if tx.send(l).is_err() {
                break;
            }
        }
    });
    (Proc(child), rx)
}

/// Fields of a trace line: source GUID prefix (first 4 bytes), destination port, rest.
fn fields(line: &str) -> Option<(&str, u16, &str)> {
    let mut it = line.splitn(4, ' ');
    let _t = it.next()?;
    let src = it.next()?;
    let port = it.next()?.strip_prefix("->")?.parse().ok()?;
    Some((src, port, it.next()?))
}

/// Index of Fast DDS's second HEARTBEAT of its SEDP publications writer to the node and of
/// the node's first ACKNACK requesting samples of it, from the lines of one start.
fn order(lines: &[String], domain: u16) -> (Option<usize>, Option<usize>) {
    // the domain's ports (RTPS: PB 7400 + DG 250 × domain), other domains' traffic ignored
    let lo = 7400 + 250 * domain;
    let ours = |p: u16| (lo..lo + 250).contains(&p);
    // Fast DDS's GUID prefixes begin with its vendor id 01.0f, RustDDS's with 01.12
    let fast_hb = "HEARTBEAT(sedp_pub_w>sedp_pub_r ";
    let hbs: Vec<(usize, u16)> = lines
        .iter()
        .enumerate()
        .filter_map(|(i, l)| {
            let (src, port, rest) = fields(l)?;
            (src.starts_with("010f") && ours(port) && rest.contains(fast_hb)).then_some((i, port))
        })
        .collect();
    let Some(&(_, node_port)) = hbs.first() else {
        return (None, None);
    };
    // ACKNACK(sedp_pub_w>sedp_pub_r ack<B nack[a..b]) with a non-empty set, to Fast DDS
    let request = lines.iter().position(|l| {
        fields(l).is_some_and(|(src, port, rest)| {
            src.starts_with("0112")
                && ours(port)
                && port != node_port
                && rest.split("ACKNACK(sedp_pub_w>sedp_pub_r ack<").skip(1).any(|a| {
                    a.split_once("nack[")
                        .is_some_and(|(_, set)| set.starts_with(|c: char| c.is_ascii_digit()))
                })
        })
    });
    (hbs.get(1).map(|h| h.0), request)
}

#[test]
fn the_node_requests_fast_dds_sedp_data_on_its_first_heartbeat() {
    assert_isolated();
    for start in 0..STARTS {
        let d = unique_domain_id(BASE);
        let ctl = PeerProc::start("startup_peer.py", d, &["controller", "60"]);
        ctl.next("started", Duration::from_secs(60))
            .expect("controller started");
        // past Fast DDS's initial announcements (about 0.5 s); its next one is 3 s after them
        std::thread::sleep(Duration::from_secs(2));
        let (tracer, rx) = trace(8.0);
        std::thread::sleep(Duration::from_millis(500)); // python up, socket bound
        let node = NodeProc::start(d, &["-p", "inputs.timeout:=100.0"]);
        // the first prediction follows the node's request for the SEDP data; a slow
        // (1.1 s late) start still gets there
        let first = ctl.next("first", Duration::from_secs(30));
        std::thread::sleep(Duration::from_millis(300));
        drop(node);
        drop(ctl);
        drop(tracer); // SIGTERM: its stdout closes, the reader thread ends
        let lines: Vec<String> = rx.iter().collect();
        assert!(first.is_some(), "start {start}: no prediction reached the controller");
        let (second_hb, request) = order(&lines, d);
        let request = request
            .unwrap_or_else(|| panic!("start {start}: no ACKNACK requesting Fast DDS's SEDP publications: {lines:#?}"));
        if let Some(second) = second_hb {
            assert!(
                request < second,
                "start {start}: the node requested Fast DDS's SEDP publications (line {request}) \
                 only after Fast DDS's second HEARTBEAT of them (line {second}): the first one \
                 was dropped\n{}",
                lines.join("\n")
            );
        }
    }
}
