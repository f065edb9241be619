//! Round-trip latency of the node on Zenoh, peer to peer and through a router, beside the
//! node on DDS, in one run and by one method: the bench sends one `angle_of_attack`
//! sample, waits for the `lift_prediction` that carries it, then sends the next (ping-pong,
//! so the figure is one hop in + the cycle + one hop out, no queueing). Reports p50, p99
//! and max per path.
//!
//! - DDS: the node on RustDDS, the bench a ros2-client DDS peer (loopback only);
//! - Zenoh peer to peer: the bench opens a peer session listening on tcp/127.0.0.1:7461 and
//!   the node (`RMW_IMPLEMENTATION=rmw_zenoh_cpp`) connects to it (`ZENOH_CONFIG_OVERRIDE`);
//! - Zenoh through a router: the bench runs a router on tcp/127.0.0.1:7462 and talks to the
//!   node through it from a client-mode session (client → router → node and back).
//!
//! DDS multicasts and Zenoh scouts: this refuses to run outside a loopback-only namespace.
//!   cargo bench --no-run --offline --bench zenoh_latency      (outside: build)
//!   ../shared/bin/isolated cargo bench --offline --bench zenoh_latency   (N=2000; -- --quick: 300)

use flipper_lift::msgs::{Float64, LiftPrediction};
use flipper_lift::node::zenoh::{hashes, wire};
use futures::StreamExt;
use ros2_client::dds::{Context, Node, Publisher, Subscription};
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use std::process::{Command, Stdio};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::time::{Duration, Instant};
use zenoh::Wait;

#[path = "../tests/common/mod.rs"]
mod common;

fn start_node(domain: u16, envs: &[(&str, &str)]) -> common::Proc {
    common::Proc(
        Command::new(env!("CARGO_BIN_EXE_flipper_lift"))
            // up only with its speed table: the latency measured is the table's from the
            // first ping (without a cached table the node would predict by the direct
            // computation, milliseconds a prediction at a new speed, until it is built)
            .args([
                "node",
                "--ros-args",
                "-p",
                "inputs.timeout:=100.0",
                "-p",
                "model_cache.direct_while_building:=false",
            ])
            .env("ROS_DOMAIN_ID", domain.to_string())
            .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            .envs(envs.iter().copied())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start the node"),
    )
}

/// Sends a (topic, value) sample.
type Send = Box<dyn FnMut(&str, f64)>;

/// Ping-pong: `n` angles one after another, each timed to the prediction carrying it
/// (after the node answered once and a warm-up of 50).
fn pingpong(mut send: Send, rx: &Receiver<(f64, Instant)>, n: usize) -> Vec<f64> {
    let t0 = Instant::now();
    loop {
        assert!(t0.elapsed() < Duration::from_secs(60), "the node never answered");
        send("flow_speed", 2.6);
        send("angle_of_attack", 0.0);
        if rx.recv_timeout(Duration::from_millis(200)).is_ok() {
            break;
        }
    }
    std::thread::sleep(Duration::from_millis(300));
    while rx.try_recv().is_ok() {}
    let mut lat = Vec::with_capacity(n);
    for i in 0..n + 50 {
        let a = 0.01 + 1e-6 * i as f64;
        let t = Instant::now();
        send("angle_of_attack", a);
        loop {
            match rx.recv_timeout(Duration::from_secs(5)) {
                Ok((got, at)) if (got - a).abs() < 1e-12 => {
                    if i >= 50 {
                        lat.push((at - t).as_secs_f64());
                    }
                    break;
                }
                Ok(_) => {}
                Err(_) => panic!("no prediction for sample {i}"),
            }
        }
    }
    lat
}

fn report(name: &str, mut v: Vec<f64>) {
    v.sort_by(|a, b| a.total_cmp(b));
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize] * 1e6;
    println!(
        "{name:<32} n {:>5}   p50 {:>8.1} us   p99 {:>8.1} us   max {:>8.1} us",
        v.len(),
        q(0.5),
        q(0.99),
        q(1.0)
    );
}

fn dds(domain: u16, n: usize) -> Vec<f64> {
    let _node = start_node(domain, &[]);
    let q = QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Wait(Duration::from_millis(100)),
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 });
    let dp = rustdds::DomainParticipantBuilder::new(domain)
        .with_only_networks([std::net::Ipv4Addr::LOCALHOST])
        .build()
        .expect("participant");
    let ctx = Context::from_domain_participant(dp).expect("context");
    let mut node: Node = ctx
        .new_node(
            NodeName::new("/", "bench_dds").expect("name"),
            NodeOptions::new().enable_rosout(false).start_parameter_services(false),
        )
        .expect("node");
    let topic = |node: &Node, name: &str, pkg: &str, ty: &str| {
        node.create_topic(&Name::parse(name).expect("name"), MessageTypeName::new(pkg, ty), &q)
            .expect("topic")
    };
    let ts = topic(&node, "/flow_speed", "std_msgs", "Float64");
    let ta = topic(&node, "/angle_of_attack", "std_msgs", "Float64");
    let tp = topic(&node, "/lift_prediction", "flipper_lift_msgs", "LiftPrediction");
    let speed: Publisher<Float64> = node.create_publisher(&ts, None).expect("pub");
    let aoa: Publisher<Float64> = node.create_publisher(&ta, None).expect("pub");
    let sub: Subscription<LiftPrediction> = node.create_subscription(&tp, None).expect("sub");
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("runtime");
        rt.block_on(async {
            let s = sub.async_stream();
            futures::pin_mut!(s);
            while let Some(Ok((p, _))) = s.next().await {
                if tx.send((p.angle_of_attack, Instant::now())).is_err() {
                    break;
                }
            }
        });
    });
    let send: Send = Box::new(move |t, x| {
        let _ = if t == "flow_speed" { &speed } else { &aoa }.publish(Float64 { data: x });
    });
    pingpong(send, &rx, n)
}

fn zconfig(mode: &str, listen: Option<&str>, connect: Option<&str>) -> zenoh::Config {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", &format!("\"{mode}\"")).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    c.insert_json5(
        "listen/endpoints",
        &format!("[{}]", listen.map(|l| format!("\"{l}\"")).unwrap_or_default()),
    )
    .unwrap();
    if let Some(e) = connect {
        c.insert_json5("connect/endpoints", &format!("[\"{e}\"]")).unwrap();
    }
    c
}

/// The node on Zenoh, connected to `node_connect`; the bench's session `s` talks to it.
fn zenoh(domain: u16, s: zenoh::Session, node_connect: &str, n: usize) -> Vec<f64> {
    let o = format!("connect/endpoints=[\"{node_connect}\"]");
    let _node = start_node(
        domain,
        &[("RMW_IMPLEMENTATION", "rmw_zenoh_cpp"), ("ZENOH_CONFIG_OVERRIDE", &o)],
    );
    let key = |t: &str, pkg: &str, ty: &str| {
        wire::topic_key(domain, t, &wire::dds_type(pkg, ty), &hashes::of(pkg, ty).expect("hash"))
    };
    let (tx, rx): (Sender<(f64, Instant)>, _) = channel();
    let _sub = s
        .declare_subscriber(key("/lift_prediction", "flipper_lift_msgs", "LiftPrediction"))
        .callback(move |sample| {
            let at = Instant::now();
            if let Ok(p) = flipper_lift::replay::cdr::decode::<LiftPrediction>(&sample.payload().to_bytes()) {
                let _ = tx.send((p.angle_of_attack, at));
            }
        })
        .wait()
        .expect("subscriber");
    let speed = s
        .declare_publisher(key("/flow_speed", "std_msgs", "Float64"))
        .wait()
        .expect("pub");
    let aoa = s
        .declare_publisher(key("/angle_of_attack", "std_msgs", "Float64"))
        .wait()
        .expect("pub");
    let gid = wire::gid("bench");
    let mut seq = 0;
    let send: Send = Box::new(move |t, x| {
        seq += 1;
        let payload = flipper_lift::replay::cdr::encode(&Float64 { data: x }).expect("cdr");
        let att = wire::attachment(seq, 0, &gid).to_vec();
        let p = if t == "flow_speed" { &speed } else { &aoa };
        let _ = p.put(payload).attachment(att).wait();
    });
    let lat = pingpong(send, &rx, n);
    drop(s);
    lat
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if !common::is_isolated() {
        eprintln!(
            "zenoh_latency: refusing to run outside a loopback-only network namespace \
             (../shared/bin/isolated cargo bench --offline --bench zenoh_latency)"
        );
        std::process::exit(2);
    }
    let quick = args.iter().any(|a| a == "--quick");
    let n = if quick { 300 } else { 2000 };
    println!("zenoh_latency: ping-pong, {n} samples per path (after 50 warm-up)");
    report("DDS (RustDDS, loopback)", dds(171, n));
    let p2p = zenoh::open(zconfig("peer", Some("tcp/127.0.0.1:7461"), None))
        .wait()
        .expect("peer session");
    report("Zenoh peer to peer", zenoh(172, p2p, "tcp/127.0.0.1:7461", n));
    let router = zenoh::open(zconfig("router", Some("tcp/127.0.0.1:7462"), None))
        .wait()
        .expect("router");
    let client = zenoh::open(zconfig("client", None, Some("tcp/127.0.0.1:7462")))
        .wait()
        .expect("client session");
    report(
        "Zenoh client -> router -> node",
        zenoh(173, client, "tcp/127.0.0.1:7462", n),
    );
    drop(router);
}
