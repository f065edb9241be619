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
//! relay-to-relay spread beside the node/relay ratios of the runs' medians.

use flipper_lift::msgs::{Float64, LiftPrediction};
use futures::StreamExt;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Relay/node pairs of the latency part, interleaved.
const ALTERNATIONS: usize = 5;

const AOA_STEP: f64 = 1e-6; // sample i carries angle i * 1e-6 rad (< 0.1 rad for 60000 samples)

fn isolated() -> bool {
    let text = std::fs::read_to_string("/proc/net/dev").unwrap_or_default();
    text.lines()
        .skip(2)
        .filter_map(|l| l.split(':').next().map(str::trim))
        .all(|i| i == "lo")
}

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
fn relay(domain: u16) {
    let mut node = make_node(domain, "echo_relay");
    // the same QoS as the node: inputs reliable keep-last 10, output reliable keep-last 10
    let tin = topic(&node, "/angle_of_attack", "std_msgs", "Float64", &qos(10));
    let tout = topic(
        &node,
        "/lift_prediction",
        "flipper_lift_msgs",
        "LiftPrediction",
        &qos(10),
    );
    let sub: Subscription<Float64> = node.create_subscription(&tin, Some(qos(10))).expect("sub");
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

struct Proc(Child);
impl Drop for Proc {
    fn drop(&mut self) {
        let _ = Command::new("kill").arg("-TERM").arg(self.0.id().to_string()).status();
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(3) {
            if let Ok(Some(_)) = self.0.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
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
}

/// Sends `n` angles at `rate` Hz (after one flow speed) and times each prediction.
fn measure(node: &mut Node, n: usize, rate: f64, warmup: Duration) -> Run {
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
    let aoa: Publisher<Float64> = node.create_publisher(&ta, Some(qos(10))).expect("pub");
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
    let sender = {
        let sent_at = sent_at.clone();
        let done = done.clone();
        std::thread::spawn(move || {
            let period = Duration::from_secs_f64(1.0 / rate);
            let start = Instant::now();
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
                let _ = aoa.publish(Float64 {
                    data: i as f64 * AOA_STEP,
                });
            }
            done.store(true, Ordering::SeqCst);
            drop(speed);
        })
    };
    let mut lat = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    rt.block_on(async {
        let s = sub.async_stream();
        futures::pin_mut!(s);
        let mut idle_since: Option<Instant> = None;
        loop {
            match tokio::time::timeout(Duration::from_millis(200), s.next()).await {
                Ok(Some(Ok((p, _)))) => {
                    let t = Instant::now();
                    let i = (p.angle_of_attack / AOA_STEP).round() as usize;
                    if i < n && !seen[i] {
                        if let Some(t_sent) = sent_at.lock().ok().and_then(|v| v[i]) {
                            seen[i] = true;
                            lat.push((t - t_sent).as_secs_f64());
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
    }
}

fn pct(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Prints a run's figures; returns its (p50, p99), s.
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

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--relay") {
        let d: u16 = args.get(i + 1).and_then(|s| s.parse().ok()).unwrap_or(150);
        relay(d);
        return;
    }
    if !isolated() {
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
    let bin = env!("CARGO_BIN_EXE_flipper_lift");
    let me = std::env::current_exe().expect("own path");
    println!(
        "node_latency: {} mode; latency runs {n_lat} samples at {lat_rate} Hz; load run 1 kHz for {load_secs} s",
        if quick { "quick" } else { "full" }
    );

    let start_node = |domain: u16| {
        Proc(
            Command::new(bin)
                .args(["node", "--ros-args", "-p", "inputs.timeout:=100.0"])
                .env("ROS_DOMAIN_ID", domain.to_string())
                .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
                // the model cache in the build tree, never the user's home
                .env(
                    "XDG_CACHE_HOME",
                    concat!(env!("CARGO_MANIFEST_DIR"), "/target/test-tmp/xdg-cache"),
                )
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("start the node"),
        )
    };
    let start_relay = |domain: u16| {
        Proc(
            Command::new(&me)
                .args(["--relay", &domain.to_string()])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("start the relay"),
        )
    };

    // 1. latency: ALTERNATIONS relay/node pairs, interleaved so that machine load hits both
    //    alike; the relay-to-relay spread is the noise the ratio is read against
    let warm = Duration::from_millis(500);
    let mut relay: Vec<(f64, f64)> = Vec::new();
    let mut node: Vec<(f64, f64)> = Vec::new();
    let mut node_rss = (0, 0);
    for k in 0..ALTERNATIONS {
        let d = 150 + 2 * k as u16;
        {
            let _r = start_relay(d);
            let mut peer = make_node(d, &format!("bench_peer_relay_{k}"));
            let mut r = measure(&mut peer, n_lat, lat_rate, warm);
            relay.push(report(&format!("echo relay (baseline) #{k}"), &mut r));
        }
        {
            let n = start_node(d + 1);
            let mut peer = make_node(d + 1, &format!("bench_peer_node_{k}"));
            let mut r = measure(&mut peer, n_lat, lat_rate, warm);
            node.push(report(&format!("flipper_lift node #{k}"), &mut r));
            node_rss = rss_kib(n.0.id());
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

    // 2. load: 1 kHz reliable for load_secs, no prediction may be lost
    {
        let n = start_node(153);
        let mut peer = make_node(153, "bench_peer_load");
        let mut r = measure(&mut peer, 1000 * load_secs, 1000.0, warm);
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
