//! Support for the node's topic-level tests: the node as a child process (killed on drop)
//! and a Rust ros2-client peer. Every user must call `common::assert_isolated()` first.
#![allow(dead_code)]

use flipper_lift::msgs::{Float64, Header, LiftCurve, LiftPrediction, Time};
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
// ros2-client is built with both backends: the DDS entities are under `dds`
use ros2_client::dds::{Context, Node, Publisher, Subscription};
use ros2_client::{MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::Value;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

#[path = "../common/mod.rs"]
pub mod common;

/// The node process; SIGKILLed on drop if still running.
pub struct NodeProc {
    pub child: Child,
    pub log: PathBuf,
}

/// Whether a node's log says where its speed table came from (read from the cache, built
/// before the node came up, built after it) or that it could not be built.
pub fn table_line_in(log: &str) -> bool {
    [
        "speed table read from the model cache",
        "speed table built",
        "speed table ready",
        "speed table build failed",
    ]
    .iter()
    .any(|l| log.contains(l))
}

impl NodeProc {
    /// Starts `flipper_lift node --ros-args ARGS` on `domain`, loopback only.
    pub fn start(domain: u16, args: &[&str]) -> NodeProc {
        Self::start_cmd(domain, &[&["node", "--ros-args"], args].concat())
    }

    /// Starts `flipper_lift ARGS...` on `domain`.
    pub fn start_cmd(domain: u16, args: &[&str]) -> NodeProc {
        Self::start_env(domain, args, &[])
    }

    /// Starts `flipper_lift ARGS...` on `domain` with extra environment variables. For the
    /// `node` command, returns once the node's speed table is in (read from the test model
    /// cache, or built after the start while the node served the direct computation), so
    /// that a test comparing the node's numbers with `Model::evaluate` to rounding sees the
    /// table's; or once the node exited, or after 120 s (the test's own checks then fail).
    /// Not with `--log-level` (the line may be filtered): such tests do not compare numbers.
    pub fn start_env(domain: u16, args: &[&str], envs: &[(&str, &str)]) -> NodeProc {
        let mut n = Self::start_serving(domain, args, envs);
        if args.first() == Some(&"node") && !args.contains(&"--log-level") {
            n.wait_for_table(Duration::from_secs(120));
        }
        n
    }

    /// Waits until the log says where the speed table came from (or that it failed), the
    /// process exited, or `timeout` passed.
    pub fn wait_for_table(&mut self, timeout: Duration) {
        let t0 = Instant::now();
        while t0.elapsed() < timeout && self.is_running() {
            if table_line_in(&self.log_text()) {
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// [`Self::start_env`] without waiting for the speed table.
    pub fn start_serving(domain: u16, args: &[&str], envs: &[(&str, &str)]) -> NodeProc {
        let dir = common::root().join("target/test-tmp");
        std::fs::create_dir_all(&dir).expect("test-tmp");
        let log = dir.join(format!("node-{}-{domain}.log", std::process::id()));
        let f = std::fs::File::create(&log).expect("log file");
        let child = Command::new(common::bin())
            .args(args)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            .env_remove("ROS_LOCALHOST_ONLY")
            .env_remove("RCUTILS_CONSOLE_OUTPUT_FORMAT")
            // the model cache of every test node in the build tree, never the user's home
            .env("XDG_CACHE_HOME", common::test_cache_home())
            .envs(envs.iter().copied())
            .stdout(Stdio::null())
            .stderr(f)
            .spawn()
            .expect("start the node");
        NodeProc { child, log }
    }

    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    pub fn is_running(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    /// Sends a signal (`TERM`, `INT`) and waits up to `timeout` for the exit status.
    pub fn signal_and_wait(&mut self, sig: &str, timeout: Duration) -> Option<std::process::ExitStatus> {
        let _ = Command::new("kill")
            .arg(format!("-{sig}"))
            .arg(self.child.id().to_string())
            .status();
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if let Ok(Some(s)) = self.child.try_wait() {
                return Some(s);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }
}

impl Drop for NodeProc {
    fn drop(&mut self) {
        if self.is_running() {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

pub fn reliable(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Wait(Duration::from_millis(100)),
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

pub fn best_effort(depth: usize) -> QosProfile {
    reliable(depth).reliability(Reliability::BestEffort)
}

pub fn latched() -> QosProfile {
    reliable(1).durability(Durability::TransientLocal)
}

/// A Rust ros2-client peer on `domain`, loopback only.
pub struct Peer {
    pub node: Node,
}

impl Peer {
    pub fn new(domain: u16, name: &str) -> Peer {
        let dp = rustdds::DomainParticipantBuilder::new(domain)
            .with_only_networks([std::net::Ipv4Addr::LOCALHOST])
            .build()
            .expect("participant");
        let ctx = Context::from_domain_participant(dp).expect("context");
        let node = ctx
            .new_node(
                NodeName::new("/", name).expect("name"),
                NodeOptions::new().enable_rosout(false).start_parameter_services(false),
            )
            .expect("node");
        Peer { node }
    }

    pub fn publisher<T: Serialize>(&mut self, topic: &str, pkg: &str, ty: &str, q: QosProfile) -> Publisher<T> {
        let t = self
            .node
            .create_topic(&Name::parse(topic).expect("topic"), MessageTypeName::new(pkg, ty), &q)
            .expect("topic");
        self.node.create_publisher(&t, Some(q)).expect("publisher")
    }

    pub fn subscription<T: DeserializeOwned + 'static>(
        &mut self,
        topic: &str,
        pkg: &str,
        ty: &str,
        q: QosProfile,
    ) -> Subscription<T> {
        let t = self
            .node
            .create_topic(&Name::parse(topic).expect("topic"), MessageTypeName::new(pkg, ty), &q)
            .expect("topic");
        self.node.create_subscription(&t, Some(q)).expect("subscription")
    }

    pub fn float_pub(&mut self, topic: &str, q: QosProfile) -> Publisher<Float64> {
        self.publisher(topic, "std_msgs", "Float64", q)
    }

    pub fn prediction_sub(&mut self, topic: &str) -> Subscription<LiftPrediction> {
        self.subscription(topic, "flipper_lift_msgs", "LiftPrediction", reliable(1000))
    }

    pub fn curve_sub(&mut self, topic: &str) -> Subscription<LiftCurve> {
        self.subscription(topic, "flipper_lift_msgs", "LiftCurve", latched())
    }
}

/// The next message on `sub` within `timeout`.
pub fn recv<T: DeserializeOwned + 'static>(sub: &Subscription<T>, timeout: Duration) -> Option<T> {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        match sub.take() {
            Ok(Some((m, _))) => return Some(m),
            Ok(None) => std::thread::sleep(Duration::from_micros(500)),
            Err(e) => panic!("receive error: {e:?}"),
        }
    }
    None
}

/// Every message on `sub` during `d`.
pub fn drain<T: DeserializeOwned + 'static>(sub: &Subscription<T>, d: Duration) -> Vec<T> {
    let t0 = Instant::now();
    let mut v = Vec::new();
    while t0.elapsed() < d {
        match sub.take() {
            Ok(Some((m, _))) => v.push(m),
            _ => std::thread::sleep(Duration::from_micros(500)),
        }
    }
    v
}

/// Publishes (speed, aoa) every 100 ms until a prediction with these inputs arrives
/// (DDS matching takes 0.2–3 s and volatile samples sent before that are lost).
pub fn first_prediction(
    speed: &Publisher<Float64>,
    aoa: &Publisher<Float64>,
    sub: &Subscription<LiftPrediction>,
    u: f64,
    a: f64,
    timeout: Duration,
) -> LiftPrediction {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        let _ = speed.publish(Float64 { data: u });
        let _ = aoa.publish(Float64 { data: a });
        if let Some(p) = recv(sub, Duration::from_millis(100)) {
            if same(p.flow_speed, u) && same(p.angle_of_attack, a) {
                // flush what the other sends produced
                let _ = drain(sub, Duration::from_millis(50));
                return p;
            }
        }
    }
    panic!("no prediction for ({u}, {a}) within {timeout:?}");
}

pub fn same(x: f64, y: f64) -> bool {
    (x - y).abs() <= 1e-12 * y.abs().max(1.0)
}

/// |a - b| <= tol * max(|b|, 1e-3): relative, with a floor for values near zero.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1e-3)
}

/// The default model (what the node builds with no parameters), built once per binary.
pub fn default_model() -> &'static flipper_lift::model::Model {
    static M: std::sync::OnceLock<flipper_lift::model::Model> = std::sync::OnceLock::new();
    M.get_or_init(|| {
        flipper_lift::model::Model::new(&flipper_lift::model::ModelParams::default()).expect("default model")
    })
}

/// Asserts a published prediction equals the library's `Model::evaluate` for its inputs.
pub fn assert_matches_library(p: &LiftPrediction, m: &flipper_lift::model::Model) {
    let e = m.evaluate(p.flow_speed, p.angle_of_attack).expect("valid inputs");
    // same binary code on the same inputs, the inputs carried exactly by CDR: equal to
    // rounding (1e-9 relative leaves room for a peer printing floats in decimal)
    common::assert_numbers_match(p, &e, 1e-9, "node vs library");
}

/// Asserts a lift_curve equals `Model::curve` on the default grid (0..30 deg, 0.5 deg).
pub fn assert_curve_matches(c: &LiftCurve, m: &flipper_lift::model::Model, reference_speed: f64) {
    let alphas: Vec<f64> = (0..=60).map(|i| (i as f64 * 0.5).to_radians()).collect();
    let want = m.curve(reference_speed, &alphas).expect("curve");
    assert!(same(c.reference_speed, reference_speed));
    assert_eq!(c.angle_of_attack.len(), alphas.len());
    for (i, p) in want.points.iter().enumerate() {
        assert!(close(c.angle_of_attack[i], p.alpha, 1e-12), "alpha[{i}]");
        assert!(
            close(c.lift_coefficient[i], p.lift_coefficient, 1e-9),
            "C_L[{i}]: {} vs {}",
            c.lift_coefficient[i],
            p.lift_coefficient
        );
        assert!(
            close(c.stall_fraction[i], p.stall_fraction, 1e-9),
            "stall_fraction[{i}]"
        );
        assert!(
            close(c.drag_coefficient[i], p.drag_coefficient, 1e-9),
            "C_D[{i}]: {} vs {}",
            c.drag_coefficient[i],
            p.drag_coefficient
        );
    }
    assert_eq!(c.drag_coefficient.len(), alphas.len());
    assert!(close(c.aspect_ratio, m.aspect_ratio(), 1e-12), "aspect ratio");
    assert!(close(c.alpha_onset, want.summary.alpha_onset, 1e-9));
    assert!(close(c.alpha_clmax, want.summary.alpha_clmax, 1e-9));
    assert!(close(c.cl_max, want.summary.cl_max, 1e-9));
    assert!(close(c.alpha_full, want.summary.alpha_full, 1e-9));
}

// ---- Python peers (tests/peers/*.py) printing JSON lines ----

/// Runs the Python peer `script` (tests/peers/) to completion (bounded) and returns its
/// JSON lines; panics with its output if it fails.
pub fn run_peer(script: &str, d: u16, args: &[&str], timeout: Duration) -> Vec<Value> {
    let mut child = spawn_peer(script, d, args, Stdio::piped());
    let t0 = std::time::Instant::now();
    loop {
        if let Ok(Some(_)) = child.try_wait() {
            break;
        }
        if t0.elapsed() > timeout {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().expect("peer output");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{script} {args:?} failed ({:?}):\nstdout:\n{text}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    text.lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("bad JSON line {l}: {e}")))
        .collect()
}

/// Starts the Python peer `script` (tests/peers/) on domain `d`, stdout piped.
fn spawn_peer(script: &str, d: u16, args: &[&str], stderr: Stdio) -> Child {
    let mut c = common::python();
    c.arg(common::peer_script(script))
        .args(args)
        .env("ROS_DOMAIN_ID", d.to_string())
        .stdout(Stdio::piped())
        .stderr(stderr);
    c.spawn().unwrap_or_else(|e| panic!("start {script}: {e}"))
}

/// A JSON number, or NaN for anything else (the peers print non-finite floats as strings).
pub fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// A peer's JSON prediction (rclpy_peer.py and cyclone_peer.py print the same keys).
pub fn to_prediction(m: &Value) -> LiftPrediction {
    let ns = m["stamp_ns"].as_i64().expect("stamp");
    LiftPrediction {
        header: Header {
            stamp: Time::from_nanos(ns),
            frame_id: m["frame_id"].as_str().unwrap_or("").into(),
        },
        flow_speed: f(&m["flow_speed"]),
        angle_of_attack: f(&m["angle_of_attack"]),
        lift: f(&m["lift"]),
        lift_coefficient: f(&m["lift_coefficient"]),
        stall_fraction: f(&m["stall_fraction"]),
        stall_margin: f(&m["stall_margin"]),
        onset_margin: f(&m["onset_margin"]),
        lift_slope: f(&m["lift_slope"]),
        validity_number: f(&m["validity_number"]),
        drag: f(&m["drag"]),
        drag_coefficient: f(&m["drag_coefficient"]),
        root_bending_moment: f(&m["root_bending_moment"]),
        span_center_of_pressure: f(&m["span_center_of_pressure"]),
        status: m["status"].as_u64().expect("status") as u8,
        status_text: m["status_text"].as_str().unwrap_or("").into(),
    }
}

/// A peer's JSON lift curve.
pub fn to_curve(m: &Value) -> LiftCurve {
    let v = |k: &str| m[k].as_array().expect(k).iter().map(f).collect::<Vec<_>>();
    LiftCurve {
        header: Header {
            stamp: Time::default(),
            frame_id: m["frame_id"].as_str().unwrap_or("").into(),
        },
        reference_speed: f(&m["reference_speed"]),
        angle_of_attack: v("angle_of_attack"),
        lift_coefficient: v("lift_coefficient"),
        stall_fraction: v("stall_fraction"),
        alpha_onset: f(&m["alpha_onset"]),
        alpha_clmax: f(&m["alpha_clmax"]),
        cl_max: f(&m["cl_max"]),
        alpha_full: f(&m["alpha_full"]),
        drag_coefficient: v("drag_coefficient"),
        aspect_ratio: f(&m["aspect_ratio"]),
    }
}

/// A Python peer (tests/peers/) running in the background, its JSON lines read as they
/// come; SIGKILLed on drop.
pub struct PeerProc {
    pub child: Child,
    lines: std::sync::mpsc::Receiver<Value>,
}

impl PeerProc {
    pub fn start(script: &str, d: u16, args: &[&str]) -> PeerProc {
        let mut child = spawn_peer(script, d, args, Stdio::null());
        let stdout = child.stdout.take().expect("stdout");
        let (tx, lines) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            use std::io::BufRead;
            for l in std::io::BufReader::new(stdout).lines().map_while(Result::ok) {
                let v = serde_json::from_str(&l).unwrap_or_else(|e| panic!("bad JSON line {l}: {e}"));
                if tx.send(v).is_err() {
                    break;
                }
            }
        });
        PeerProc { child, lines }
    }

    /// The next line with `kind` within `timeout` (other lines are skipped).
    pub fn next(&self, kind: &str, timeout: Duration) -> Option<Value> {
        let t0 = Instant::now();
        while let Some(left) = timeout.checked_sub(t0.elapsed()) {
            match self.lines.recv_timeout(left) {
                Ok(v) if v["kind"] == kind => return Some(v),
                Ok(_) => {}
                Err(_) => return None,
            }
        }
        None
    }

    /// SIGKILL, as a crash would.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for PeerProc {
    fn drop(&mut self) {
        self.kill();
    }
}

/// Waits until the node's log contains `text`.
pub fn wait_for_log(n: &NodeProc, text: &str, timeout: Duration) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        if n.log_text().contains(text) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}

/// The flow at a fin at `r` (body frame) for kinematic inputs, written out (MODEL.md §10 and
/// issue 10), independent of src/core/inputs.rs: w = −(v + ω × r) + c in the body frame; for
/// the neutral orientation the fin frame is the body frame turned by δ about z, so
/// w_fin = Rz(−δ) w; U = |(w_x, w_y)|, α = atan2(w_y, −w_x).
pub fn kinematic_flow(v: [f64; 3], omega: [f64; 3], c: [f64; 3], delta: f64, r: [f64; 3]) -> (f64, f64) {
    let wxr = [
        omega[1] * r[2] - omega[2] * r[1],
        omega[2] * r[0] - omega[0] * r[2],
        omega[0] * r[1] - omega[1] * r[0],
    ];
    let w: Vec<f64> = (0..3).map(|i| -(v[i] + wxr[i]) + c[i]).collect();
    let (s, k) = delta.sin_cos();
    let (fx, fy) = (k * w[0] + s * w[1], -s * w[0] + k * w[1]);
    (fx.hypot(fy), fy.atan2(-fx))
}

/// A kinematic-input prediction: the flow `want` (U, α) to a few ulps (the same f64
/// arithmetic in another order), OK, stamped with the inputs' header stamp `stamp_s` (not the
/// arrival time), and the library's numbers for that flow.
pub fn assert_kinematic_prediction(p: &LiftPrediction, want: (f64, f64), stamp_s: i64, label: &str) {
    let (u, alpha) = want;
    assert!(
        close(p.flow_speed, u, 1e-12) && close(p.angle_of_attack, alpha, 1e-12),
        "{label}: node (U, α) = ({}, {}), expected ({u}, {alpha})",
        p.flow_speed,
        p.angle_of_attack
    );
    assert_eq!(p.status, LiftPrediction::STATUS_OK, "{label}: {}", p.status_text);
    assert_eq!(p.header.stamp.to_nanos(), stamp_s * 1_000_000_000, "{label}: stamp");
    assert_matches_library(p, default_model());
}

/// The node arguments of the kinematic worked example: the port fin 1.2 m aft and 0.3 m to
/// port (at [`FIN_POSITION`]), deflection from `joint_states` entry `port_fin`.
pub const KINEMATIC_FIN_ARGS: [&str; 6] = [
    "-p",
    "inputs.mode:=kinematic",
    "-p",
    "fin.joint:=port_fin",
    "-p",
    "fin.position:=[-1.2, 0.3, 0.0]",
];

/// The fin position of [`KINEMATIC_FIN_ARGS`] (body frame, m).
pub const FIN_POSITION: [f64; 3] = [-1.2, 0.3, 0.0];
