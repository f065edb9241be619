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
//! The second test checks the same for a service request that arrives before the node has
//! the proxy of its writer (the sample itself dropped, not a HEARTBEAT).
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

/// scripts/rtps_trace.py on lo for `seconds`, its lines as they come, once its socket is
/// bound (its first line, `listening`: a fixed sleep was not always enough on a loaded CI
/// machine, and a trace that missed the start-up has no request to find).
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
    let tracer = Proc(child); // killed on drop, also if the assertion below fails
    let first = rx.recv_timeout(Duration::from_secs(60));
    assert_eq!(
        first.as_deref(),
        Ok("listening"),
        "scripts/rtps_trace.py did not bind its socket"
    );
    (tracer, rx)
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

/// Rounds of calls (one rclpy process each) and calls per round.
const ROUNDS: usize = 2;
const CALLS: usize = 10;

/// The `(writer, sequence number)` of every DATA a Fast DDS participant sent in `line`
/// (`DATA(user:00001803 #1)`), and of every sample RustDDS requested in it
/// (`ACKNACK(user:00001803>user:00000a04 ack<1 nack[1..1])`: writer, first..last).
fn data_of(rest: &str) -> Vec<(&str, u64)> {
    rest.split("DATA(user:")
        .skip(1)
        .filter_map(|a| {
            let (w, r) = a.split_once(" #")?;
            let n = r.split(')').next()?.parse().ok()?;
            Some((w, n))
        })
        .collect()
}

fn requests_of(rest: &str) -> Vec<(&str, u64, u64)> {
    rest.split("ACKNACK(user:")
        .skip(1)
        .filter_map(|a| {
            let (w, r) = a.split_once('>')?;
            let (_, set) = r.split_once("nack[")?;
            let (a, b) = set.split(']').next()?.split_once("..")?;
            Some((w, a.parse().ok()?, b.parse().ok()?))
        })
        .collect()
}

/// The last sequence number a Fast DDS HEARTBEAT of writer `w` in `rest` announces.
fn heartbeat_last(rest: &str, w: &str) -> Option<u64> {
    rest.split(&format!("HEARTBEAT(user:{w}>"))
        .nth(1)
        .and_then(|r| r.split(' ').nth(1))
        .and_then(|s| s.split(')').next())
        .and_then(|s| s.split_once(".."))
        .and_then(|(_, l)| l.parse().ok())
}

/// An rclpy client calls `set_parameters` as soon as its side has matched the node,
/// sometimes before the node has its proxy of the request writer (2 of 12 calls from fresh
/// processes in a trace; more often from a process that makes a new parameter client for
/// each call, as here: its participant is known, its new writer is not): that first DATA
/// is dropped, and Fast DDS announces it again only in its next periodic HEARTBEAT, 3 s
/// later. The node must request such a sample when the proxy is created: on the wire,
/// every sample of a Fast DDS writer that the node had to request (its ACKNACK lists it
/// after the DATA went by) is requested before Fast DDS's first periodic HEARTBEAT
/// announcing it (one at least 1 s after the DATA: a HEARTBEAT sent with the DATA is held
/// like the DATA and answered on the match). Load cannot reorder that: it would have to
/// delay the node by the 3 s period. And every call is answered within 1.5 s (about
/// 0.01 s here; 3 s when the request waited for the HEARTBEAT). Without the fix (the DATA's
/// sequence number not held) it failed 4 runs of 4, with the fix it passed 3 of 3 with 1-4
/// samples requested on the match. Fast DDS ignores a request for a sample it has only
/// just sent (nack suppression, lifted by its event thread): under load (two busy loops)
/// the request on the match was let pass in 1 of 8 runs and the call took 3.01 s (a CI run
/// failed the same way), so the node repeats that request while the sample is missing
/// (30 ms, then doubling); 18 of 18 runs under the same load passed, slowest call 0.047 s,
/// 0-2 samples a run asked for again. A slow call fails with its traffic in the message.
#[test]
fn a_request_that_came_before_the_writer_proxy_is_requested_on_the_match() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    let _node = NodeProc::start(d, &["-p", "inputs.timeout:=100.0"]);
    let (mut requested_early, mut repeated, mut slowest) = (0, 0, 0.0f64);
    for round in 0..ROUNDS {
        // (sent, answered) of each call, CLOCK_MONOTONIC seconds like the trace's
        let mut calls: Vec<(f64, f64)> = Vec::new();
        let (tracer, rx) = trace(60.0);
        let first = format!("{}", 50 + CALLS * round);
        let set = PeerProc::start(
            "startup_peer.py",
            d,
            &["setparams", &CALLS.to_string(), "inputs.timeout", &first],
        );
        for k in 0..CALLS {
            let r = set
                // the call itself is timed below; this covers a loaded machine's Python
                // start-up and service discovery (the peer waits up to 60 s for them)
                .next("set_call", Duration::from_secs(90))
                .unwrap_or_else(|| panic!("round {round}: no answer to call {k}"));
            assert_eq!(r["ok"], true, "round {round}, call {k}: {r}");
            let (sent, t) = (
                r["sent"].as_i64().unwrap() as f64 * 1e-9,
                r["t"].as_i64().unwrap() as f64 * 1e-9,
            );
            calls.push((sent, t));
            slowest = slowest.max(t - sent);
        }
        std::thread::sleep(Duration::from_millis(100));
        drop(set);
        drop(tracer);
        let lines: Vec<String> = rx.iter().collect();
        // (time s, source prefix, rest) of each line
        let parsed: Vec<(f64, &str, &str)> = lines
            .iter()
            .filter_map(|l| {
                let t = l.split(' ').next()?.parse().ok()?;
                fields(l).map(|(src, _, rest)| (t, src, rest))
            })
            .collect();
        for (i, &(t, src, rest)) in parsed.iter().enumerate() {
            if !src.starts_with("010f") {
                continue;
            }
            for (w, n) in data_of(rest) {
                let later = &parsed[i + 1..];
                // the node's first request of sample n after it went by
                let Some(req) = later.iter().position(|&(_, s, r)| {
                    s.starts_with("0112") && requests_of(r).iter().any(|&(rw, a, b)| rw == w && a <= n && n <= b)
                }) else {
                    continue; // received: never requested again
                };
                requested_early += 1;
                // asked again before Fast DDS resent it (the node repeats a request on the
                // match that Fast DDS ignored)
                let resent = later
                    .iter()
                    .position(|&(_, s, r)| s.starts_with("010f") && data_of(r).contains(&(w, n)));
                if later[req + 1..resent.unwrap_or(later.len()).max(req + 1)]
                    .iter()
                    .any(|&(_, s, r)| {
                        s.starts_with("0112") && requests_of(r).iter().any(|&(rw, a, b)| rw == w && a <= n && n <= b)
                    })
                {
                    repeated += 1;
                }
                // Fast DDS's first periodic HEARTBEAT of that writer announcing n, if any
                let hb = later.iter().position(|&(th, s, r)| {
                    th >= t + 1.0 && s.starts_with("010f") && heartbeat_last(r, w).is_some_and(|l| l >= n)
                });
                assert!(
                    hb.is_none_or(|h| req < h),
                    "round {round}: the node requested sample {n} of writer {w} only after Fast DDS's \
                     periodic HEARTBEAT announcing it (lines {} and {}): the DATA before the proxy \
                     was lost\n{}",
                    i + 1 + req,
                    i + 1 + hb.unwrap_or(0),
                    lines.join("\n")
                );
            }
        }
        // every call answered within 1.5 s; a slow one shows its traffic
        for &(sent, t) in &calls {
            assert!(
                t - sent < 1.5,
                "round {round}: a call took {:.3} s; the traffic from 0.2 s before it was sent to its answer:\n{}",
                t - sent,
                lines
                    .iter()
                    .filter(|l| {
                        l.split(' ')
                            .next()
                            .and_then(|x| x.parse().ok())
                            .is_some_and(|tl: f64| (sent - 0.2..=t + 0.05).contains(&tl))
                    })
                    .map(String::as_str)
                    .collect::<Vec<_>>()
                    .join("\n")
            );
        }
    }
    eprintln!(
        "{ROUNDS} x {CALLS} calls, slowest answer {slowest:.3} s, {requested_early} samples requested on the match, \
         {repeated} of them again before Fast DDS resent them"
    );
}
