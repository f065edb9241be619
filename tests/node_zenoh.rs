//! The node on Zenoh (`RMW_IMPLEMENTATION=rmw_zenoh_cpp`, rmw_zenoh's wire format) with
//! Python peers of the `eclipse-zenoh` binding (tests/peers/zenoh_peer.py; installed by
//! scripts/setup-peers.sh, pinned to the zenoh version of Cargo.lock): a Python router on
//! 7447 and client-mode peers through it. Predictions are checked field by field against
//! `Model::evaluate` (the peer decodes the CDR with rosbags' typestore registered from
//! msg/), `lift_curve` against `Model::curve` for a late joiner, the parameter services with
//! a refusal and a runtime geometry change, and the node's liveliness tokens against the
//! type hashes of rosidl's generated type-description JSON in the peers' install (not the
//! project's hasher). Fails (does not skip) if the peers are missing.
//!
//! Zenoh scouting is multicast: run only inside the loopback-only namespace, one test
//! binary at a time on these ports (scripts/test-all.sh's DDS lane), e.g.
//! `../shared/bin/isolated env FLIPPER_LIFT_PEERS=$PWD/.peers cargo test --offline --test node_zenoh`.

mod node_common;
use flipper_lift::model::{Model, ModelParams};
use flipper_lift::msgs::LiftPrediction;
use node_common::common::{assert_isolated, peers_prefix, unique_domain_id};
use node_common::*;
use serde_json::Value;
use std::time::Duration;

const BASE: u16 = 160;

/// The node on Zenoh with `envs` (and no other middleware variable of the caller's). It
/// answers with its speed table only (`model_cache.direct_while_building:=false`): several
/// peers here publish before the node starts and compare its first prediction, and a
/// geometry change's, with `Model::evaluate` to rounding; by default, without a cached
/// table, those would be the direct computation's (within 1e-4), as on CI's cold test cache.
fn zenoh_node(d: u16, args: &[&str], envs: &[(&str, &str)]) -> NodeProc {
    let mut e = vec![("RMW_IMPLEMENTATION", "rmw_zenoh_cpp")];
    e.extend_from_slice(envs);
    let fixed = ["node", "--ros-args", "-p", "model_cache.direct_while_building:=false"];
    let n = NodeProc::start_env(d, &[&fixed[..], args].concat(), &e);
    assert!(
        wait_for_log(&n, "ready on Zenoh", Duration::from_secs(60)),
        "node not ready:\n{}",
        n.log_text()
    );
    n
}

/// [`zenoh_node`] connecting to `ep` (ZENOH_CONFIG_OVERRIDE `connect/endpoints`): a router
/// there or a peer listening there.
fn zenoh_node_to(d: u16, ep: &str, args: &[&str]) -> NodeProc {
    let override_ = format!("connect/endpoints=[\"{ep}\"]");
    zenoh_node(d, args, &[("ZENOH_CONFIG_OVERRIDE", override_.as_str())])
}

/// A Zenoh router (Python) on tcp/127.0.0.1:`port`.
fn router(d: u16, port: u16) -> PeerProc {
    let r = PeerProc::start("zenoh_peer.py", d, &["router", &port.to_string()]);
    assert!(
        r.next("ready", Duration::from_secs(30)).is_some(),
        "router did not start"
    );
    r
}

/// The RIHS01 of `pkg/kind/name` from rosidl's generated JSON in the peers' install.
fn rosidl_hash(pkg: &str, kind: &str, name: &str) -> String {
    let p = peers_prefix();
    for base in [p.join("venv/share"), p.join("msgs-install/share")] {
        let f = base.join(pkg).join(kind).join(format!("{name}.json"));
        if let Ok(text) = std::fs::read_to_string(&f) {
            let v: Value = serde_json::from_str(&text).expect("rosidl JSON");
            let full = format!("{pkg}/{kind}/{name}");
            let h = v["type_hashes"]
                .as_array()
                .expect("type_hashes")
                .iter()
                .find(|h| h["type_name"] == full.as_str())
                .expect("own hash");
            return h["hash_string"].as_str().expect("hash").to_string();
        }
    }
    panic!(
        "no rosidl type description of {pkg}/{kind}/{name} under {}",
        p.display()
    );
}

fn predictions(lines: &[Value]) -> Vec<(&Value, LiftPrediction)> {
    lines
        .iter()
        .filter(|l| l["kind"] == "prediction")
        .map(|l| (l, to_prediction(&l["msg"])))
        .collect()
}

#[test]
fn through_a_router_predictions_curve_parameters_and_tokens_as_rmw_zenoh() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    // the default session: peer mode, connecting to tcp/localhost:7447 (nothing set)
    let _r = router(d, 7447);
    // the geometry change below is answered only with its table (zenoh_node)
    let n = zenoh_node(d, &[], &[]);
    let log = n.log_text();
    assert!(
        log.contains("mode peer, connect [\"tcp/localhost:7447\"]") && log.contains("routers 1"),
        "{log}"
    );
    let ep = "tcp/127.0.0.1:7447";

    // OK at three speeds and both signs, below the speed floor, above 30°, then invalid
    // samples (NaN, negative speed): INVALID_INPUT with zeros
    let inputs = "2.6,0.1;1.0,0.25;4.0,-0.15;0.03,0.1;2.0,0.6;2.0,nan;-1.0,0.1;2.0,0.2";
    let lines = run_peer(
        "zenoh_peer.py",
        d,
        &["predict", ep, "client", inputs],
        Duration::from_secs(120),
    );
    let preds = predictions(&lines);
    assert_eq!(preds.len(), 8, "{lines:?}");
    let want_status = [0u8, 0, 0, 2, 3, 4, 4, 0];
    let m = default_model();
    let key = format!(
        "{d}/lift_prediction/flipper_lift_msgs::msg::dds_::LiftPrediction_/{}",
        rosidl_hash("flipper_lift_msgs", "msg", "LiftPrediction")
    );
    let mut last_seq = 0;
    for ((l, msg), want) in preds.iter().zip(want_status) {
        assert_eq!(msg.status, want, "{l}");
        assert_eq!(l["key"], key.as_str(), "the data key carries rosidl's hash");
        // rmw_zenoh's attachment: 33 bytes, the publisher's sequence number counting up
        assert_eq!(l["attachment"][0], 33, "{l}");
        let seq = l["attachment"][1].as_i64().expect("seq");
        assert!(seq > last_seq, "{l}");
        last_seq = seq;
        if want == LiftPrediction::STATUS_INVALID_INPUT {
            assert!(msg.numbers().iter().all(|(_, x)| *x == 0.0), "{l}");
        } else {
            assert!(
                same(msg.flow_speed, f(&l["input"][0])) && same(msg.angle_of_attack, f(&l["input"][1])),
                "the prediction is for the pair sent: {l}"
            );
            assert_matches_library(msg, m);
        }
    }

    // a late joiner (the curve was published at start) gets lift_curve from the cache
    let lines = run_peer("zenoh_peer.py", d, &["curve", ep, "client"], Duration::from_secs(60));
    let c = lines.iter().find(|l| l["kind"] == "curve").expect("curve line");
    assert_curve_matches(&to_curve(&c["msg"]), m, 2.6);

    // the node's liveliness tokens: its node token, its endpoints with rosidl's hashes
    let lines = run_peer("zenoh_peer.py", d, &["tokens", ep, "client"], Duration::from_secs(60));
    let keys: Vec<&str> = lines[0]["keys"]
        .as_array()
        .expect("keys")
        .iter()
        .filter_map(Value::as_str)
        .filter(|k| k.contains("/flipper_lift"))
        .collect();
    let want = [
        ("MP", "%lift_prediction", "flipper_lift_msgs", "msg", "LiftPrediction"),
        ("MP", "%lift_curve", "flipper_lift_msgs", "msg", "LiftCurve"),
        ("MP", "%wrench", "geometry_msgs", "msg", "WrenchStamped"),
        ("MP", "%diagnostics", "diagnostic_msgs", "msg", "DiagnosticArray"),
        ("MP", "%rosout", "rcl_interfaces", "msg", "Log"),
        ("MP", "%parameter_events", "rcl_interfaces", "msg", "ParameterEvent"),
        ("MS", "%flow_speed", "std_msgs", "msg", "Float64"),
        ("MS", "%angle_of_attack", "std_msgs", "msg", "Float64"),
        ("MS", "%clock", "rosgraph_msgs", "msg", "Clock"),
        (
            "SS",
            "%flipper_lift%get_parameters",
            "rcl_interfaces",
            "srv",
            "GetParameters",
        ),
        (
            "SS",
            "%flipper_lift%set_parameters",
            "rcl_interfaces",
            "srv",
            "SetParameters",
        ),
        (
            "SS",
            "%flipper_lift%set_parameters_atomically",
            "rcl_interfaces",
            "srv",
            "SetParametersAtomically",
        ),
        (
            "SS",
            "%flipper_lift%list_parameters",
            "rcl_interfaces",
            "srv",
            "ListParameters",
        ),
        (
            "SS",
            "%flipper_lift%describe_parameters",
            "rcl_interfaces",
            "srv",
            "DescribeParameters",
        ),
        (
            "SS",
            "%flipper_lift%get_parameter_types",
            "rcl_interfaces",
            "srv",
            "GetParameterTypes",
        ),
    ];
    assert!(
        keys.iter().any(|k| k.contains("/NN/%/%/flipper_lift")),
        "node token: {keys:#?}"
    );
    for (kind, topic, pkg, sub, ty) in want {
        let needle = format!(
            "/{kind}/%/%/flipper_lift/{topic}/{pkg}::{sub}::dds_::{ty}_/{}/",
            rosidl_hash(pkg, sub, ty)
        );
        assert!(
            keys.iter().any(|k| k.contains(&needle)),
            "no token {needle} among {keys:#?}"
        );
    }
    // lift_curve's token says transient local (rmw_zenoh's QoS field, durability 1)
    assert!(
        keys.iter()
            .any(|k| k.contains("%lift_curve/") && k.ends_with("/:1:,1:,:,:,,")),
        "{keys:#?}"
    );

    // parameters: a get, a set with one refusal and a geometry change, a get again
    let lines = run_peer(
        "zenoh_peer.py",
        d,
        &["params", ep, "client", "/flipper_lift"],
        Duration::from_secs(120),
    );
    let gets: Vec<&Value> = lines.iter().filter(|l| l["kind"] == "get").collect();
    assert_eq!(gets.len(), 2, "{lines:?}");
    let v = &gets[0]["values"];
    assert_eq!((v[0]["type"].as_u64(), f(&v[0]["double"])), (Some(3), 0.5), "{v}");
    let span0 = ModelParams::default().wing.semi_span;
    assert_eq!(f(&v[1]["double"]), span0);
    assert_eq!(v[2]["type"], 0, "an unknown name is NOT_SET");
    let set = lines.iter().find(|l| l["kind"] == "set").expect("set line");
    let r = set["results"].as_array().expect("results");
    assert_eq!(r[0]["successful"], true, "{r:?}");
    assert_eq!(r[1]["successful"], false, "{r:?}");
    assert!(r[1]["reason"].as_str().unwrap().contains("wing.semi_span"), "{r:?}");
    assert_eq!(r[2]["successful"], true, "{r:?}");
    let v = &gets[1]["values"];
    assert_eq!((f(&v[0]["double"]), f(&v[1]["double"])), (0.7, 2.0), "{v}");

    // the new geometry is in force: predictions equal a model built with semi_span 2.0
    let mut p2 = ModelParams::default();
    p2.wing.semi_span = 2.0;
    let m2 = Model::new(&p2).expect("model with semi_span 2.0");
    let lines = run_peer(
        "zenoh_peer.py",
        d,
        &["predict", ep, "client", "2.6,0.1;3.0,0.2"],
        Duration::from_secs(60),
    );
    let preds = predictions(&lines);
    assert_eq!(preds.len(), 2, "{lines:?}");
    for (_, msg) in &preds {
        assert_eq!(msg.status, 0);
        assert_matches_library(msg, &m2);
    }
    assert!(
        (preds[0].1.lift - m.evaluate(2.6, 0.1).unwrap().lift).abs() > 1e-6,
        "the geometry changed the lift"
    );
}

#[test]
fn stale_inputs_peer_to_peer_without_a_router() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    // the peer listens, the node connects to it directly (ZENOH_CONFIG_OVERRIDE), no router
    let ep = "tcp/127.0.0.1:7451";
    let peer = PeerProc::start("zenoh_peer.py", d, &["predict", ep, "peer", "2.0,0.1;2.1,0.12", "0.5"]);
    let n = zenoh_node_to(d, ep, &["-p", "inputs.timeout:=0.2"]);
    let log = n.log_text();
    assert!(
        log.contains(&format!("connect [\"{ep}\"]")) && log.contains("routers 0"),
        "{log}"
    );
    assert!(log.contains("no Zenoh router reached"), "{log}");
    // A arrives 0.5 s after U: U is older than inputs.timeout (0.2 s), the status says so
    for _ in 0..2 {
        let l = peer.next("prediction", Duration::from_secs(60)).expect("prediction");
        let msg = to_prediction(&l["msg"]);
        assert_eq!(msg.status, LiftPrediction::STATUS_STALE_INPUT, "{l}");
        assert!(msg.status_text.contains("flow_speed"), "{l}");
    }
}

#[test]
fn wrench_diagnostics_and_a_remapped_topic_through_a_second_router() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    // a router on another port, reached through ZENOH_CONFIG_OVERRIDE (the first test's
    // router holds 7447); the prediction topic remapped, the frame set
    let ep = "tcp/127.0.0.1:7461";
    let _r = router(d, 7461);
    let n = zenoh_node_to(
        d,
        ep,
        &[
            "-r",
            "lift_prediction:=port/lift_prediction",
            "-p",
            "output.frame_id:=fin",
        ],
    );
    let log = n.log_text();
    assert!(log.contains("routers 1"), "{log}");
    let inputs = "2.6,0.2;2.6,-0.2;1.0,0.35";
    let lines = run_peer(
        "zenoh_peer.py",
        d,
        &["outputs", ep, "client", "/port/lift_prediction", inputs],
        Duration::from_secs(120),
    );
    let m = default_model();
    let ws: Vec<&Value> = lines.iter().filter(|l| l["kind"] == "wrench").collect();
    assert_eq!(ws.len(), 3, "{lines:?}");
    let wrench_key = format!(
        "{d}/wrench/geometry_msgs::msg::dds_::WrenchStamped_/{}",
        rosidl_hash("geometry_msgs", "msg", "WrenchStamped")
    );
    for w in ws {
        let (u, a) = (f(&w["input"][0]), f(&w["input"][1]));
        let msg = to_prediction(&w["msg"]);
        // the prediction came on the remapped key (the peer subscribed to it only)
        assert_matches_library(&msg, m);
        assert_eq!(msg.header.frame_id, "fin");
        assert_eq!(w["frame_id"], "fin", "{w}");
        assert_eq!(w["count_same_stamp"], 1, "one wrench per prediction: {w}");
        assert_eq!(w["key"], wrench_key.as_str(), "{w}");
        // MODEL.md §10 written out from the library's lift and drag (free mount: no torque);
        // same binary code on the same inputs, so equal to rounding
        let e = m.evaluate(u, a).unwrap();
        let fx = e.lift * a.sin() - e.drag * a.cos();
        let fy = e.lift * a.cos() + e.drag * a.sin();
        let force: Vec<f64> = (0..3).map(|i| f(&w["force"][i])).collect();
        assert!(
            close(force[0], fx, 1e-9) && close(force[1], fy, 1e-9) && force[2] == 0.0,
            "{w}: F vs ({fx}, {fy}, 0)"
        );
        assert_eq!(force[1].signum(), a.signum(), "{w}");
        let torque: Vec<f64> = (0..3).map(|i| f(&w["torque"][i])).collect();
        assert_eq!(torque, [0.0, 0.0, 0.0], "{w}");
    }
    // diagnostics at 1 Hz on rmw_zenoh's key, with the DDS node's status name and values:
    // the peer's input publishers (declared by their liveliness tokens) counted as matched,
    // and OK while inputs are fresh
    let diag_key = format!(
        "{d}/diagnostics/diagnostic_msgs::msg::dds_::DiagnosticArray_/{}",
        rosidl_hash("diagnostic_msgs", "msg", "DiagnosticArray")
    );
    let ds: Vec<&Value> = lines.iter().filter(|l| l["kind"] == "diagnostics").collect();
    assert!(ds.len() >= 2, "diagnostics at 1 Hz over > 2 s: {lines:?}");
    let mut ok = 0;
    for dl in &ds {
        assert_eq!(dl["key"], diag_key.as_str(), "{dl}");
        let st = &dl["status"][0];
        assert_eq!(st["name"], "/flipper_lift: lift prediction", "{st}");
        assert_eq!(st["hardware_id"], "/flipper_lift", "{st}");
        if st["level"] == 0 {
            assert_eq!(st["values"]["flow_speed publishers matched"], "1", "{st}");
            assert_eq!(st["values"]["angle_of_attack publishers matched"], "1", "{st}");
            ok += 1;
        }
    }
    assert!(ok >= 1, "an OK status while inputs were fresh: {ds:?}");
}

#[test]
fn kinematic_inputs_peer_to_peer() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    // inputs.mode kinematic over Zenoh: TwistStamped, Vector3Stamped and JointState on
    // rmw_zenoh keys with rosidl's hashes (the peer listens, the node connects to it)
    let ep = "tcp/127.0.0.1:7452";
    let peer = PeerProc::start(
        "zenoh_peer.py",
        d,
        &["kinematic", ep, "peer", "2,0,0,0,0,0.5|0.5,0,0|port_fin=0.1"],
    );
    let _n = zenoh_node_to(d, ep, &KINEMATIC_FIN_ARGS);
    let l = peer.next("prediction", Duration::from_secs(90)).expect("prediction");
    let p = to_prediction(&l["msg"]);
    // the README's worked example: yaw rate, current and deflection together
    let want = kinematic_flow([2.0, 0.0, 0.0], [0.0, 0.0, 0.5], [0.5, 0.0, 0.0], 0.1, FIN_POSITION);
    assert_kinematic_prediction(&p, want, 1000, "over Zenoh");
}

/// A node with `use_sim_time` and `args` against the peer's /clock (from 500 s, 50 ms steps)
/// on `ep`: the sim-time range published and the nonzero prediction stamps.
fn sim_time_run(d: u16, ep: &str, args: &[&str]) -> (i64, i64, Vec<i64>) {
    let peer = PeerProc::start("zenoh_peer.py", d, &["simtime", ep, "peer"]);
    let _n = zenoh_node_to(
        d,
        ep,
        &[&["-p", "use_sim_time:=true", "-p", "inputs.timeout:=1000.0"], args].concat(),
    );
    let l = peer.next("simtime", Duration::from_secs(90)).expect("simtime summary");
    let (lo, hi) = (l["first_clock"].as_i64().unwrap(), l["last_clock"].as_i64().unwrap());
    let sim: Vec<i64> = l["stamps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap())
        .filter(|t| *t != 0)
        .collect();
    for t in &sim {
        assert!(
            *t >= lo && *t <= hi,
            "stamp {t} outside the published sim time [{lo}, {hi}]: {l}"
        );
    }
    (lo, hi, sim)
}

#[test]
fn sim_time_from_clock_peer_to_peer() {
    assert_isolated();
    // use_sim_time over Zenoh: the peer publishes /clock (rosgraph_msgs/Clock, rosidl's
    // hash) from 500 s on in 50 ms steps, each followed by the two inputs; the node stamps
    // its predictions with that clock (before the first /clock its time is 0), as
    // node_rclpy's rclpy_clock_drives_sim_time checks over DDS
    let (_, hi, sim) = sim_time_run(unique_domain_id(BASE), "tcp/127.0.0.1:7453", &[]);
    // 2 s of sim time at 20 clock steps per s, two inputs each: dozens of predictions
    assert!(sim.len() >= 20, "{sim:?}");
    // the stamps follow the clock: the last is within a step or two of the last /clock
    let last = *sim.iter().max().unwrap();
    assert!(hi - last <= 200_000_000, "last stamp {last}, last clock {hi}");
    // timer mode at 10 Hz of sim time (node_topics' sim_time_from_clock_and_timer_mode over
    // DDS): the timer runs on /clock, at most one prediction per 100 ms of it
    let (lo, hi, sim) = sim_time_run(
        unique_domain_id(BASE),
        "tcp/127.0.0.1:7454",
        &["-p", "cycle.mode:=timer", "-p", "cycle.rate_hz:=10.0"],
    );
    let span = (hi - lo) as f64 * 1e-9;
    assert!(sim.len() >= 5, "timer predictions driven by /clock: {sim:?}");
    assert!(
        sim.len() as f64 <= span * 10.0 + 2.0,
        "{} predictions in {span} s of sim time",
        sim.len()
    );
    // in order of sim time (a stamp is the newest input's arrival on the node's clock)
    assert!(sim.windows(2).all(|w| w[0] <= w[1]), "{sim:?}");
}
