//! End-to-end latency and load of the node on loopback, against a bare ros2-client echo
//! relay measured in the same run (same QoS, same payload path: Float64 angle of attack in,
//! LiftPrediction out). Reports p50, p99, max and the node's resident memory.
//!
//! DDS multicasts on every interface, so this refuses to run outside a loopback-only
//! network namespace:
//!   ../shared/bin/isolated cargo bench --bench node_latency            (in this project)
//!   unshare -rn sh -c 'ip link set lo up && ip link set lo multicast on &&
//!     ip route add 224.0.0.0/4 dev lo; cargo bench --offline --bench node_latency'
//! Build first outside the namespace (`cargo bench --no-run`). `-- --quick` (or
//! NODE_LATENCY_QUICK=1) shortens every phase (the 60 s 1 kHz load run becomes 5 s).
//! The latency part alternates relay and node ALTERNATIONS (5) times and states the
//! relay-to-relay spread beside the node/relay ratios of the runs' medians (the target), and
//! the ratio pair by pair (each relay run and the node run after it) with its median. The
//! baseline relay runs from a copy of this executable (its own code pages, as the node has
//! its own), its input with the node's default QoS (best effort). Each alternation also
//! measures two relays beside it, each printed with its ratios: (1) the same copy with a
//! reliable input, (2) the baseline up to session 21: this executable itself (whose code is
//! the measuring peer's) with a reliable input.
//!
//! `-- --compare PATH` adds a run to every alternation, of the flipper_lift binary at PATH (a
//! build of another commit), and prints its ratios beside this build's.
//!
//! Two more modes (issue 9), each instead of the above:
//! - `-- --rebuild [--nice 10,19,idle] [--workers 1,2]`: prediction latency at rest, then while an rclpy peer
//!   (tests/peers/rebuild_peer.py, `FLIPPER_LIFT_PEERS`) keeps the node rebuilding an
//!   accepted but costly geometry (numerics.stations 4000 / 4002 in turn, about 5 CPU s
//!   each), then at rest again; p50/p99 of each and the ratio of the p99 during rebuilds to
//!   the mean p99 at rest (target <= 2), for each priority of the build threads given
//!   (`FLIPPER_LIFT_BUILD_NICE`: a nice value or `idle`; default the node's 10) and each
//!   rebuild worker count (`FLIPPER_LIFT_BUILD_WORKERS`; default the node's, every core but
//!   one). The node runs with `model_cache.enabled:=false`, so that every rebuild builds.
//! - `-- --soak [--minutes N]` (default 10): 1 kHz reliable input (the node with
//!   `inputs.reliability reliable`, keep-last 1000 on every endpoint) for N minutes; a per-minute table of sent, received,
//!   lost, p50/p99 latency and the node's VmRSS. Targets: 0 lost, RSS growth < 1 MiB after
//!   the first minute, p99 stable.

use flipper_lift::msgs::{Float64, LiftPrediction};
use futures::StreamExt;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
// ros2-client is built with both backends: the DDS entities are under `dds`
use ros2_client::dds::{Context, Node, Publisher, Subscription};
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Relay/node pairs of the latency part, interleaved.
const ALTERNATIONS: usize = 5;

const AOA_STEP: f64 = 1e-6; // sample i carries angle i * 1e-6 rad (< 0.1 rad for 60000 samples)
/// The soak's step: 1e-7 rad, so that 10 minutes at 1 kHz stay below 0.06 rad.
const SOAK_STEP: f64 = 1e-7;

#[path = "../tests/common/mod.rs"]
mod common;

fn qos(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Wait(Duration::from_millis(100)),
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

fn make_node(domain: u16, name: &str) -> Node {
    let dp = rustdds::DomainParticipantBuilder::new(domain)
        .with_only_networks([std::net::Ipv4Addr::LOCALHOST])
        .build()
        .expect("participant");
    let ctx = Context::from_domain_participant(dp).expect("context");
    ctx.new_node(
        NodeName::new("/", name).expect("name"),
        NodeOptions::new().enable_rosout(false).start_parameter_services(false),
    )
    .expect("node")
}

fn topic(node: &Node, name: &str, pkg: &str, ty: &str, q: &QosProfile) -> rustdds::Topic {
    node.create_topic(&Name::parse(name).expect("name"), MessageTypeName::new(pkg, ty), q)
        .expect("topic")
}

/// The baseline: angle_of_attack (Float64) in, a LiftPrediction carrying it out, nothing else.
/// The input's QoS is the node's default (`flipper_lift::node::qos::input`: best effort,
/// volatile, keep-last 10), or with `reliable_input` reliable keep-last 10 (the baseline up
/// to session 21); the output reliable keep-last 10, as the node's.
fn relay(domain: u16, reliable_input: bool) {
    let mut node = make_node(domain, "echo_relay");
    let in_q = if reliable_input {
        qos(10)
    } else {
        flipper_lift::node::qos::input(flipper_lift::node::params::Reliability::BestEffort, 10)
    };
    let tin = topic(&node, "/angle_of_attack", "std_msgs", "Float64", &in_q);
    let tout = topic(
        &node,
        "/lift_prediction",
        "flipper_lift_msgs",
        "LiftPrediction",
        &qos(10),
    );
    let sub: Subscription<Float64> = node.create_subscription(&tin, Some(in_q)).expect("sub");
    let publ: Publisher<LiftPrediction> = node.create_publisher(&tout, Some(qos(10))).expect("pub");
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("runtime");
    rt.block_on(async {
        let s = sub.async_stream();
        futures::pin_mut!(s);
        let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).expect("sig");
        loop {
            tokio::select! {
                Some(Ok((m, _))) = s.next() => {
                    let _ = publ.publish(LiftPrediction {
                        flow_speed: 2.6,
                        angle_of_attack: m.data,
                        status_text: "ok".into(),
                        ..Default::default()
                    });
                }
                _ = term.recv() => break,
            }
        }
    });
}

/// A copy of the bench's executable for the baseline relay to run from, removed on drop.
struct RelayCopy(std::path::PathBuf);

impl RelayCopy {
    fn new(exe: &std::path::Path) -> Self {
        let dir = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/target/test-tmp"));
        std::fs::create_dir_all(&dir).expect("target/test-tmp");
        let p = dir.join(format!("node_latency_relay-{}", std::process::id()));
        std::fs::copy(exe, &p).expect("copy the bench executable for the relay");
        RelayCopy(p)
    }
}

impl Drop for RelayCopy {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Per thread of process `pid`: (name, ns on a CPU, ns runnable but waiting for one, time
/// slices), from /proc/PID/task/TID/schedstat; threads of one name summed.
fn schedstat(pid: u32) -> Vec<(String, u64, u64, u64)> {
    let mut out: Vec<(String, u64, u64, u64)> = Vec::new();
    let Ok(dir) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return out;
    };
    for e in dir.flatten() {
        let p = e.path();
        let name = std::fs::read_to_string(p.join("comm"))
            .unwrap_or_default()
            .trim()
            .to_owned();
        let st = std::fs::read_to_string(p.join("schedstat")).unwrap_or_default();
        let v: Vec<u64> = st.split_whitespace().filter_map(|x| x.parse().ok()).collect();
        if v.len() < 3 {
            continue;
        }
        match out.iter_mut().find(|t| t.0 == name) {
            Some(t) => {
                t.1 += v[0];
                t.2 += v[1];
                t.3 += v[2];
            }
            None => out.push((name, v[0], v[1], v[2])),
        }
    }
    out
}

/// What each thread of `pid` did per sample between `before` and now (µs on a CPU, µs
/// waiting for one, wake-ups), busiest first; one line.
fn cpu_per_sample(pid: u32, before: &[(String, u64, u64, u64)], samples: usize) -> String {
    let after = schedstat(pid);
    let mut rows: Vec<(String, f64, f64, f64)> = after
        .iter()
        .map(|(n, run, wait, sl)| {
            let b = before.iter().find(|t| &t.0 == n).map_or((0, 0, 0), |t| (t.1, t.2, t.3));
            let k = samples.max(1) as f64;
            (
                n.clone(),
                (run - b.0.min(*run)) as f64 / 1e3 / k,
                (wait - b.1.min(*wait)) as f64 / 1e3 / k,
                (sl - b.2.min(*sl)) as f64 / k,
            )
        })
        .filter(|r| r.1 > 0.05)
        .collect();
    rows.sort_by(|a, b| b.1.total_cmp(&a.1));
    let total: f64 = rows.iter().map(|r| r.1).sum();
    let wait: f64 = rows.iter().map(|r| r.2).sum();
    format!(
        "cpu {total:.1} us/sample, runqueue wait {wait:.1} us/sample: {}",
        rows.iter()
            .map(|r| format!("{} {:.1}/{:.1} us x{:.2}", r.0, r.1, r.2, r.3))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

fn rss_kib(pid: u32) -> (u64, u64) {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    let get = |k: &str| {
        s.lines()
            .find(|l| l.starts_with(k))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0)
    };
    (get("VmRSS:"), get("VmHWM:"))
}

struct Run {
    latencies: Vec<f64>,
    sent: usize,
    received: usize,
    /// The latency of sample i, if its prediction came back.
    by_index: Vec<Option<f64>>,
    /// When sample 0 was due.
    started: Instant,
}

/// Sends `n` angles at `rate` Hz (after one flow speed; sample i carries i · `step` rad) and
/// times each prediction.
fn measure(node: &mut Node, n: usize, rate: f64, warmup: Duration, step: f64) -> Run {
    measure_depth(node, n, rate, warmup, step, 10)
}

/// [`measure`] with the angle publisher's keep-last `depth`.
fn measure_depth(node: &mut Node, n: usize, rate: f64, warmup: Duration, step: f64, depth: usize) -> Run {
    measure_hook(node, n, rate, warmup, step, depth, || {})
}

/// [`measure_depth`], calling `at_start` on the sending thread just before sample 0.
fn measure_hook(
    node: &mut Node,
    n: usize,
    rate: f64,
    warmup: Duration,
    step: f64,
    depth: usize,
    at_start: impl FnOnce() + Send + 'static,
) -> Run {
    let ts = topic(node, "/flow_speed", "std_msgs", "Float64", &qos(10));
    let ta = topic(node, "/angle_of_attack", "std_msgs", "Float64", &qos(10));
    let tp = topic(
        node,
        "/lift_prediction",
        "flipper_lift_msgs",
        "LiftPrediction",
        &qos(2000),
    );
    let speed: Publisher<Float64> = node.create_publisher(&ts, Some(qos(10))).expect("pub");
    let aoa: Publisher<Float64> = node.create_publisher(&ta, Some(qos(depth))).expect("pub");
    let sub: Subscription<LiftPrediction> = node.create_subscription(&tp, Some(qos(2000))).expect("sub");
    // match: publish until a prediction comes back
    let t0 = Instant::now();
    let mut matched = false;
    while t0.elapsed() < Duration::from_secs(30) {
        let _ = speed.publish(Float64 { data: 2.6 });
        let _ = aoa.publish(Float64 { data: 0.0 });
        std::thread::sleep(Duration::from_millis(100));
        if let Ok(Some(_)) = sub.take() {
            matched = true;
            break;
        }
    }
    assert!(matched, "no prediction within 30 s: is the node/relay up?");
    std::thread::sleep(warmup);
    while let Ok(Some(_)) = sub.take() {}

    let sent_at: Arc<Mutex<Vec<Option<Instant>>>> = Arc::new(Mutex::new(vec![None; n]));
    let done = Arc::new(AtomicBool::new(false));
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime");
    let started = Instant::now();
    let sender = {
        let sent_at = sent_at.clone();
        let done = done.clone();
        std::thread::spawn(move || {
            let period = Duration::from_secs_f64(1.0 / rate);
            let start = started;
            at_start();
            for i in 0..n {
                let due = start + period * i as u32;
                let now = Instant::now();
                if due > now {
                    std::thread::sleep(due - now);
                }
                let t = Instant::now();
                if let Ok(mut v) = sent_at.lock() {
                    v[i] = Some(t);
                }
                let _ = aoa.publish(Float64 { data: i as f64 * step });
            }
            done.store(true, Ordering::SeqCst);
            drop(speed);
        })
    };
    let mut lat = Vec::with_capacity(n);
    let mut by_index = vec![None; n];
    rt.block_on(async {
        let s = sub.async_stream();
        futures::pin_mut!(s);
        let mut idle_since: Option<Instant> = None;
        loop {
            match tokio::time::timeout(Duration::from_millis(200), s.next()).await {
                Ok(Some(Ok((p, _)))) => {
                    let t = Instant::now();
                    let i = (p.angle_of_attack / step).round() as usize;
                    if i < n && by_index[i].is_none() {
                        if let Some(t_sent) = sent_at.lock().ok().and_then(|v| v[i]) {
                            let l = (t - t_sent).as_secs_f64();
                            by_index[i] = Some(l);
                            lat.push(l);
                        }
                    }
                    if lat.len() == n {
                        break;
                    }
                }
                _ => {
                    if done.load(Ordering::SeqCst) {
                        let since = *idle_since.get_or_insert_with(Instant::now);
                        if since.elapsed() > Duration::from_secs(2) {
                            break;
                        }
                    }
                }
            }
        }
    });
    let _ = sender.join();
    Run {
        received: lat.len(),
        latencies: lat,
        sent: n,
        by_index,
        started,
    }
}

/// [`measure`] of the process `pid`, with what its threads spent per sample over the
/// measured samples (the matching and warm-up excluded: the snapshot is taken by the sender
/// thread just before sample 0).
fn measure_cpu(node: &mut Node, pid: u32, n: usize, rate: f64, warmup: Duration) -> (Run, String) {
    let before = Arc::new(Mutex::new(Vec::new()));
    let b = before.clone();
    let r = measure_hook(node, n, rate, warmup, AOA_STEP, 10, move || {
        if let Ok(mut v) = b.lock() {
            *v = schedstat(pid);
        }
    });
    let before = before.lock().map(|v| v.clone()).unwrap_or_default();
    let line = cpu_per_sample(pid, &before, r.sent);
    (r, line)
}

fn pct(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Prints one line for the run; returns its (p50, p99), s.
fn report(name: &str, r: &mut Run) -> (f64, f64) {
    let p50 = pct(&mut r.latencies, 0.5);
    let p99 = pct(&mut r.latencies, 0.99);
    let max = pct(&mut r.latencies, 1.0);
    println!(
        "{name:<28} sent {:>6} received {:>6} lost {:>5}   p50 {:>8.1} us   p99 {:>8.1} us   max {:>8.1} us",
        r.sent,
        r.received,
        r.sent - r.received,
        p50 * 1e6,
        p99 * 1e6,
        max * 1e6
    );
    (p50, p99)
}

/// Starts the node on `domain` with `-p` assignments `params`.
fn start_node(domain: u16, params: &[&str]) -> common::Proc {
    start_node_env(domain, params, &[])
}

/// [`start_node`] with extra environment variables. Returns once the node's speed table is
/// in (read from the cache, or built after the start while the node predicted by the direct
/// computation, milliseconds a prediction at a new speed): latency is measured on the table.
fn start_node_env(domain: u16, params: &[&str], env: &[(&str, String)]) -> common::Proc {
    start_node_bin(env!("CARGO_BIN_EXE_flipper_lift"), domain, params, env)
}

/// [`start_node_env`] of the flipper_lift binary at `bin` (`--compare`: another build).
fn start_node_bin(bin: &str, domain: u16, params: &[&str], env: &[(&str, String)]) -> common::Proc {
    let mut args = vec!["node", "--ros-args"];
    for p in params {
        args.extend(["-p", p]);
    }
    let mut child = Command::new(bin)
        .args(&args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        // the model cache in the build tree, never the user's home
        .env(
            "XDG_CACHE_HOME",
            concat!(env!("CARGO_MANIFEST_DIR"), "/target/test-tmp/xdg-cache"),
        )
        .envs(env.iter().map(|(k, v)| (k, v)))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the node");
    let stderr = child.stderr.take().expect("node stderr");
    let (tx, rx) = std::sync::mpsc::channel();
    // reads the log to its end (a full pipe would block the node), reporting the table line
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(stderr).lines().map_while(Result::ok) {
            if line.contains("speed table read from the model cache") || line.contains("speed table ready") {
                let _ = tx.send(());
            }
        }
    });
    rx.recv_timeout(Duration::from_secs(60))
        .expect("the node's speed table within 60 s");
    common::Proc(child)
}

/// `--rebuild`: p99 at rest (before and after) against p99 while the node keeps rebuilding,
/// with the node's build threads at each nice value of `nices`
/// (`FLIPPER_LIFT_BUILD_NICE`; the node's own default is 10).
fn rebuild_mode(n_lat: usize, lat_rate: f64, nices: &[String], workers: &[String]) {
    let (a, b) = ("4000", "4002");
    let runs: Vec<(&String, &String)> = nices.iter().flat_map(|n| workers.iter().map(move |w| (n, w))).collect();
    for (i, (nice, w)) in runs.into_iter().enumerate() {
        let d = 160 + i as u16;
        let mut env = vec![("FLIPPER_LIFT_BUILD_NICE", nice.clone())];
        if w != "default" {
            env.push(("FLIPPER_LIFT_BUILD_WORKERS", w.clone()));
        }
        // the label of this run's lines: priority and worker count ("default": the node's)
        let nice = format!("{nice} w{w}");
        let _n = start_node_env(
            d,
            // no model cache: every rebuild is a real build, not a reload of a cached table
            &["inputs.timeout:=100.0", "model_cache.enabled:=false"],
            &env,
        );
        let mut peer = make_node(d, &format!("bench_peer_rebuild_{i}"));
        let mut rest = measure(&mut peer, n_lat, lat_rate, Duration::from_millis(500), AOA_STEP);
        let (_, rest_p99) = report(&format!("nice {nice}: at rest"), &mut rest);
        let mut py = common::python();
        let mut child = py
            .arg(common::peer_script("rebuild_peer.py"))
            .args(["/flipper_lift", a, b])
            .env("ROS_DOMAIN_ID", d.to_string())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("start tests/peers/rebuild_peer.py");
        let stdout = child.stdout.take().expect("peer stdout");
        let lines = std::thread::spawn(move || {
            use std::io::BufRead;
            std::io::BufReader::new(stdout)
                .lines()
                .map_while(Result::ok)
                .collect::<Vec<String>>()
        });
        // the first build takes a moment to start: measure once it runs
        std::thread::sleep(Duration::from_secs(5));
        let mut during = measure(&mut peer, n_lat, lat_rate, Duration::ZERO, AOA_STEP);
        let _ = Command::new("kill").arg("-TERM").arg(child.id().to_string()).status();
        let _ = child.wait();
        let (_, during_p99) = report(&format!("nice {nice}: during rebuilds"), &mut during);
        let lines = lines.join().unwrap_or_default();
        let sets: Vec<serde_json::Value> = lines
            .iter()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .filter(|v| v["kind"] == "set")
            .collect();
        let ok = sets.iter().filter(|v| v["ok"] == true).count();
        let secs: Vec<f64> = sets.iter().filter_map(|v| v["seconds"].as_f64()).collect();
        // the build in flight when the peer stopped finishes first: then at rest again
        std::thread::sleep(Duration::from_secs(15));
        let mut after = measure(&mut peer, n_lat, lat_rate, Duration::ZERO, AOA_STEP);
        let (_, after_p99) = report(&format!("nice {nice}: at rest again"), &mut after);
        println!(
            "nice {nice}: rebuilds (numerics.stations {a} / {b}) answered during the run: {} ({ok} accepted), {:.2} s each",
            sets.len(),
            secs.iter().sum::<f64>() / secs.len().max(1) as f64
        );
        println!(
            "nice {nice}: p99 during rebuilds / mean p99 at rest = {:.2} (target <= 2); the two rest runs differ by {:.2}x",
            during_p99 / (0.5 * (rest_p99 + after_p99)),
            rest_p99.max(after_p99) / rest_p99.min(after_p99)
        );
    }
}

/// `--soak`: 1 kHz reliable for `minutes`, a per-minute table.
fn soak_mode(minutes: usize) {
    let d = 155;
    // keep-last 1000 on both ends of both topics: reliable keep-last drops what a stall of
    // more than depth samples overwrites (a first run with depth 10 lost 132 of 600 000 in
    // stalls of 100-270 ms under load 10); 1000 covers 1 s at 1 kHz
    let n = start_node(
        d,
        &[
            "inputs.timeout:=3600.0",
            "inputs.reliability:=reliable",
            "inputs.depth:=1000",
            "output.depth:=1000",
        ],
    );
    let pid = n.0.id();
    let mut peer = make_node(d, "bench_peer_soak");
    let stop = Arc::new(AtomicBool::new(false));
    let sampler = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut v = Vec::new();
            while !stop.load(Ordering::SeqCst) {
                v.push((Instant::now(), rss_kib(pid).0));
                std::thread::sleep(Duration::from_millis(500));
            }
            v
        })
    };
    let per_min = 60_000;
    let r = measure(
        &mut peer,
        per_min * minutes,
        1000.0,
        Duration::from_millis(500),
        SOAK_STEP,
    );
    stop.store(true, Ordering::SeqCst);
    let rss = sampler.join().unwrap_or_default();
    println!("| minute | sent | received | lost | p50 us | p99 us | max us | node VmRSS MiB |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut rss_by_min = Vec::new();
    for m in 0..minutes {
        let w = &r.by_index[m * per_min..(m + 1) * per_min];
        let mut l: Vec<f64> = w.iter().flatten().copied().collect();
        let end = r.started + Duration::from_secs(60 * (m as u64 + 1));
        let kib = rss.iter().rev().find(|(t, _)| *t <= end).map_or(0, |x| x.1);
        rss_by_min.push(kib);
        println!(
            "| {} | {per_min} | {} | {} | {:.0} | {:.0} | {:.0} | {:.2} |",
            m + 1,
            l.len(),
            per_min - l.len(),
            pct(&mut l, 0.5) * 1e6,
            pct(&mut l, 0.99) * 1e6,
            pct(&mut l, 1.0) * 1e6,
            kib as f64 / 1024.0
        );
    }
    let lost = r.sent - r.received;
    let growth = rss_by_min.last().copied().unwrap_or(0) as f64 - rss_by_min.first().copied().unwrap_or(0) as f64;
    println!(
        "soak: {minutes} min, {} sent, {lost} lost (target 0); RSS growth after the first minute {:.3} MiB (target < 1 MiB)",
        r.sent,
        growth / 1024.0
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--relay") {
        let d: u16 = args.get(i + 1).and_then(|s| s.parse().ok()).unwrap_or(150);
        relay(d, args.iter().any(|a| a == "--reliable-input"));
        return;
    }
    if !common::is_isolated() {
        eprintln!(
            "node_latency: refusing to run: DDS multicasts on every interface and this network \
             namespace has more than loopback. Run it as\n  ../shared/bin/isolated cargo bench --bench node_latency\n\
             or inside `unshare -rn` with lo up (see the header of benches/node_latency.rs)."
        );
        std::process::exit(2);
    }
    let quick = args.iter().any(|a| a == "--quick") || std::env::var("NODE_LATENCY_QUICK").is_ok_and(|v| v == "1");
    let (n_lat, load_secs) = if quick { (500, 5) } else { (3000, 60) };
    let lat_rate = 200.0;
    if args.iter().any(|a| a == "--rebuild") {
        println!("node_latency --rebuild: {n_lat} samples at {lat_rate} Hz at rest, then during rebuilds");
        // `--nice 10,19,idle`: the build threads' priorities to compare (default: the node's)
        let list = |flag: &str, default: &str| -> Vec<String> {
            args.iter()
                .position(|a| a == flag)
                .and_then(|i| args.get(i + 1))
                .map(|v| v.split(',').map(str::to_owned).collect())
                .unwrap_or_else(|| vec![default.to_owned()])
        };
        // `--workers 1,2`: the rebuild's worker counts to compare (default: the node's, every
        // core but one)
        rebuild_mode(n_lat, lat_rate, &list("--nice", "10"), &list("--workers", "default"));
        return;
    }
    if args.iter().any(|a| a == "--soak") {
        let minutes = args
            .iter()
            .position(|a| a == "--minutes")
            .and_then(|i| args.get(i + 1))
            .and_then(|m| m.parse().ok())
            .unwrap_or(10);
        println!("node_latency --soak: 1 kHz reliable input for {minutes} min");
        soak_mode(minutes);
        return;
    }
    let me = std::env::current_exe().expect("own path");
    println!(
        "node_latency: {} mode; latency runs {n_lat} samples at {lat_rate} Hz; load run 1 kHz for {load_secs} s",
        if quick { "quick" } else { "full" }
    );

    // The baseline relay runs from a copy of this executable, as the node runs from its own:
    // run from this one, its code pages (RustDDS, ros2-client, tokio: nearly all its work)
    // would be the very pages the measuring peer in this process runs, shared in the page
    // cache and so in the CPU's caches, which no separate node can have. Its input has the
    // node's default QoS (best effort). A reliable input (whose reader's ACKNACK keeps the
    // event loop awake for the reply about one time in three) and the baseline up to session
    // 21 (this executable itself, reliable input) are measured beside it in every alternation.
    let copy = RelayCopy::new(&me);
    let start_relay = |domain: u16, exe: &std::path::Path, reliable_input: bool| {
        let mut args = vec!["--relay".to_string(), domain.to_string()];
        if reliable_input {
            args.push("--reliable-input".into());
        }
        common::Proc(
            Command::new(exe)
                .args(&args)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("start the relay"),
        )
    };

    // 1. latency: ALTERNATIONS relay/node pairs, interleaved so that machine load hits both
    //    alike; the relay-to-relay spread is the noise the ratio is read against
    let warm = Duration::from_millis(500);
    // `--compare PATH`: one more run in every alternation, of the flipper_lift binary at PATH
    // (e.g. a build of an earlier commit), for an A/B of two builds in one run
    let compare = args
        .iter()
        .position(|a| a == "--compare")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let mut relay: Vec<(f64, f64)> = Vec::new();
    let mut node: Vec<(f64, f64)> = Vec::new();
    let mut other: Vec<(f64, f64)> = Vec::new();
    // the relays measured beside the baseline, each changing one thing
    struct Variant<'a> {
        label: &'a str,
        exe: &'a std::path::Path,
        reliable_input: bool,
        domain_base: u16,
        runs: Vec<(f64, f64)>,
    }
    let mut beside = [
        Variant {
            label: "relay from its own copy, reliable input (the node's is best effort)",
            exe: copy.0.as_path(),
            reliable_input: true,
            domain_base: 190,
            runs: Vec::new(),
        },
        Variant {
            label: "relay as up to session 21 (the bench's own executable, reliable input)",
            exe: me.as_path(),
            reliable_input: true,
            domain_base: 180,
            runs: Vec::new(),
        },
    ];
    let mut node_rss = (0, 0);
    // one latency run of the process `p` on `domain`: its (p50, p99), with its CPU line
    let one = |p: &common::Proc, domain: u16, peer: &str, label: &str, cpu_tag: &str| {
        let mut peer = make_node(domain, peer);
        let (mut r, cpu) = measure_cpu(&mut peer, p.0.id(), n_lat, lat_rate, warm);
        let out = report(label, &mut r);
        println!("  {cpu_tag} {cpu}");
        out
    };
    for k in 0..ALTERNATIONS {
        let d = 140 + 2 * k as u16;
        let r0 = start_relay(d, &copy.0, false);
        relay.push(one(
            &r0,
            d,
            &format!("bench_peer_relay_{k}"),
            &format!("echo relay (baseline) #{k}"),
            "relay",
        ));
        drop(r0);
        let n = start_node(d + 1, &["inputs.timeout:=100.0"]);
        node.push(one(
            &n,
            d + 1,
            &format!("bench_peer_node_{k}"),
            &format!("flipper_lift node #{k}"),
            "node ",
        ));
        node_rss = rss_kib(n.0.id());
        drop(n);
        for (j, v) in beside.iter_mut().enumerate() {
            let d = v.domain_base + k as u16;
            let r0 = start_relay(d, v.exe, v.reliable_input);
            let label = format!("relay variant {} #{k}", j + 1);
            v.runs
                .push(one(&r0, d, &format!("bench_peer_beside_{j}_{k}"), &label, "relay"));
        }
        if let Some(bin) = &compare {
            let d = 170 + k as u16;
            let n = start_node_bin(bin, d, &["inputs.timeout:=100.0"], &[]);
            other.push(one(
                &n,
                d,
                &format!("bench_peer_compare_{k}"),
                &format!("--compare node #{k}"),
                "other",
            ));
        }
    }
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        pct(&mut v, 0.5)
    };
    let (rp50, rp99): (Vec<f64>, Vec<f64>) = relay.iter().copied().unzip();
    let (np50, np99): (Vec<f64>, Vec<f64>) = node.iter().copied().unzip();
    let spread = |v: &[f64]| {
        let (lo, hi) = (
            v.iter().cloned().fold(f64::MAX, f64::min),
            v.iter().cloned().fold(0.0, f64::max),
        );
        format!("{:.1}..{:.1} us ({:.1} %)", lo * 1e6, hi * 1e6, (hi / lo - 1.0) * 100.0)
    };
    println!(
        "relay p50 over the {ALTERNATIONS} runs {}, p99 {}; node p50 {}, p99 {}",
        spread(&rp50),
        spread(&rp99),
        spread(&np50),
        spread(&np99)
    );
    println!(
        "median of the runs' p50: node / echo relay = {:.3} (target <= 1.05); p99: {:.3} (target <= 1.5); \
         node RSS {:.1} MiB (peak {:.1} MiB)",
        median(&np50) / median(&rp50),
        median(&np99) / median(&rp99),
        node_rss.0 as f64 / 1024.0,
        node_rss.1 as f64 / 1024.0
    );
    // the same comparison pair by pair (each relay run next to the node run after it, so a
    // drift of the machine between pairs cancels): beside the headline, not instead of it
    let pairs: Vec<f64> = np50.iter().zip(&rp50).map(|(n, r)| n / r).collect();
    println!(
        "pair by pair, node p50 / relay p50: {} (median {:.3})",
        pairs.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", "),
        median(&pairs)
    );

    // a measured set's p50 and p99 spreads, its median p50 and p99 over the baseline's, and its
    // p50 pair by pair with the baseline run of the same alternation (with their median)
    let against_baseline = |runs: &[(f64, f64)]| {
        let (p50, p99): (Vec<f64>, Vec<f64>) = runs.iter().copied().unzip();
        let pairs: Vec<f64> = p50.iter().zip(&rp50).map(|(n, r)| n / r).collect();
        (
            format!(
                "p50 {}, p99 {}; median p50 / the baseline relay's = {:.3}, p99 {:.3}; pair by pair {} (median {:.3})",
                spread(&p50),
                spread(&p99),
                median(&p50) / median(&rp50),
                median(&p99) / median(&rp99),
                pairs.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", "),
                median(&pairs)
            ),
            median(&p50),
            median(&p99),
        )
    };
    for (j, v) in beside.iter().enumerate() {
        let (line, m50, m99) = against_baseline(&v.runs);
        println!(
            "relay variant {}, {}: {line}; node / it: p50 {:.3}, p99 {:.3}",
            j + 1,
            v.label,
            median(&np50) / m50,
            median(&np99) / m99
        );
    }
    if !other.is_empty() {
        let (line, m50, _) = against_baseline(&other);
        println!(
            "--compare {}: {line}; this build / --compare, median p50 {:.3}",
            compare.as_deref().unwrap_or(""),
            median(&np50) / m50
        );
    }

    // 2. load: 1 kHz reliable for load_secs, no prediction may be lost
    {
        let n = start_node(153, &["inputs.timeout:=100.0"]);
        let mut peer = make_node(153, "bench_peer_load");
        let mut r = measure(&mut peer, 1000 * load_secs, 1000.0, warm, AOA_STEP);
        let lost = r.sent - r.received;
        report("node at 1 kHz (load)", &mut r);
        let rss = rss_kib(n.0.id());
        println!(
            "load: {lost} lost predictions of {} (target 0); node RSS {:.1} MiB, peak {:.1} MiB (target <= 30 MiB)",
            r.sent,
            rss.0 as f64 / 1024.0,
            rss.1 as f64 / 1024.0
        );
    }
}
