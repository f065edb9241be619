//! The node with a real rclpy peer (Jazzy from PyPI, Fast DDS, flipper_lift_msgs built from
//! msg/ by scripts/setup-peers.sh): predictions and lift_curve against the library,
//! parameters through AsyncParameterClient, sim time from an rclpy /clock publisher, and a
//! LiftPrediction round trip through rclpy. Fails (does not skip) if the peers are missing.
//! Run inside a loopback-only namespace: `scripts/test-all.sh`, or
//! `../shared/bin/isolated env FLIPPER_LIFT_PEERS=... cargo test --offline --test node_rclpy`.

mod node_common;
use flipper_lift::model::{Model, ModelParams};
use flipper_lift::msgs::{Header, LiftPrediction, Time};
use node_common::common::{assert_isolated, peer_script, python, unique_domain_id};
use node_common::*;
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::time::Duration;

const BASE: u16 = 90;

fn domain() -> u16 {
    assert_isolated();
    unique_domain_id(BASE)
}

#[test]
fn rclpy_predictions_and_curve_match_the_library() {
    let d = domain();
    let _n = NodeProc::start(d, &[]);
    let inputs = "2.6,0.1;1.0,0.25;4.0,-0.15;0.03,0.1;2.0,0.6;2.0,nan;-1.0,0.1;2.0,1.6;2.0,0.2";
    let lines = run_peer("rclpy_peer.py", d, &["predict", "/", inputs], Duration::from_secs(90));
    let m = default_model();
    let preds: Vec<&Value> = lines.iter().filter(|l| l["kind"] == "prediction").collect();
    assert_eq!(preds.len(), 9, "{lines:?}");
    let want_status = [0u8, 0, 0, 2, 3, 4, 4, 4, 0];
    for (p, want) in preds.iter().zip(want_status) {
        let msg = to_prediction(&p["msg"]);
        assert_eq!(msg.status, want, "{p}");
        for x in [
            msg.lift,
            msg.lift_coefficient,
            msg.stall_fraction,
            msg.stall_margin,
            msg.lift_slope,
        ] {
            assert!(x.is_finite(), "NaN-free: {p}");
        }
        if want == LiftPrediction::STATUS_INVALID_INPUT {
            assert!(msg.lift == 0.0 && msg.lift_coefficient == 0.0, "{p}");
        } else {
            assert_matches_library(&msg, m);
        }
    }
    let c = lines.iter().find(|l| l["kind"] == "curve").expect("curve line");
    assert_curve_matches(&to_curve(&c["msg"]), m, 2.6);
}

#[test]
fn rclpy_wrench_in_the_fin_frame_matches_the_library() {
    let d = domain();
    let _n = NodeProc::start(d, &["-p", "output.frame_id:=fin"]);
    let inputs = "2.6,0.2;2.6,-0.2;1.0,0.35;3.0,-0.05";
    let lines = run_peer("rclpy_peer.py", d, &["wrench", inputs], Duration::from_secs(90));
    let m = default_model();
    let ws: Vec<&Value> = lines.iter().filter(|l| l["kind"] == "wrench").collect();
    assert_eq!(ws.len(), 4, "{lines:?}");
    for w in ws {
        let (u, a) = (f(&w["input"][0]), f(&w["input"][1]));
        let msg = to_prediction(&w["msg"]);
        assert_eq!(msg.header.frame_id, "fin");
        assert_eq!(w["count_same_stamp"], 1, "one wrench per prediction: {w}");
        assert_matches_library(&msg, m);
        let e = m.evaluate(u, a).unwrap();
        let force: Vec<f64> = (0..3).map(|i| f(&w["force"][i])).collect();
        let torque: Vec<f64> = (0..3).map(|i| f(&w["torque"][i])).collect();
        // MODEL.md §10 written out from the library's lift and drag; same binary code on
        // the same inputs, so equal to rounding (1e-9 relative, floor 1e-3 of the value)
        let fx = e.lift * a.sin() - e.drag * a.cos();
        let fy = e.lift * a.cos() + e.drag * a.sin();
        assert!(
            close(force[0], fx, 1e-9) && close(force[1], fy, 1e-9),
            "{w}: F vs ({fx}, {fy})"
        );
        assert_eq!(force[2], 0.0);
        // F_y has the sign of alpha; along the flow U(−cos α, sin α, 0) the force is the drag, >= 0
        assert_eq!(force[1].signum(), a.signum(), "{w}");
        let along = -force[0] * a.cos() + force[1] * a.sin();
        assert!(along >= -1e-9 * e.lift.abs(), "drag opposes the flow: {along}");
        assert!(
            (along - e.drag).abs() <= 1e-9 * e.lift.abs().max(1.0),
            "{along} vs D {}",
            e.drag
        );
        // the default mount is free: no torque about the wing's centre
        assert_eq!(torque, [0.0, 0.0, 0.0]);
    }
}

#[test]
fn rclpy_parameters_get_set_describe_and_refusal() {
    let d = domain();
    let _n = NodeProc::start(d, &[]);
    let lines = run_peer(
        "rclpy_peer.py",
        d,
        &["params", "/flipper_lift"],
        Duration::from_secs(120),
    );
    let get = |k: &str| {
        lines
            .iter()
            .find(|l| l["kind"] == k)
            .unwrap_or_else(|| panic!("no {k} in {lines:?}"))
    };
    let names: Vec<&str> = get("list")["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for n in [
        "wing.semi_span",
        "bumps.wavenumber",
        "cycle.mode",
        "inputs.timeout",
        "output.depth",
        "curve.reference_speed",
        "use_sim_time",
    ] {
        assert!(names.contains(&n), "{n} not listed: {names:?}");
    }
    let p = ModelParams::default();
    let vals = get("get")["values"].as_array().unwrap();
    assert_eq!(vals[0][0], 3); // double
    assert!(same(f(&vals[0][1]), p.wing.semi_span));
    assert_eq!(vals[1][0], 2); // integer
    assert_eq!(vals[1][2].as_i64().unwrap(), p.bumps.modes[0].wavenumber as i64);
    assert_eq!(vals[2][3], p.stall.calibration_mode.as_str());
    assert_eq!(vals[3][0], 1);
    let ds = get("describe")["descriptors"].as_array().unwrap();
    assert!(ds[0]["description"].as_str().unwrap().contains("[m]"), "{}", ds[0]);
    assert_eq!(ds[0]["fr"].as_array().unwrap().len(), 1);
    assert_eq!(ds[1]["ir"].as_array().unwrap().len(), 1);
    assert_eq!(ds[2]["read_only"], true);
    for r in get("refusals")["results"].as_array().unwrap() {
        assert_eq!(r["ok"], false, "{r}");
        assert!(
            !r["reason"].as_str().unwrap().is_empty(),
            "refusal without a reason: {r}"
        );
    }
    assert!(
        same(f(&get("after_refusal")["semi_span"]), p.wing.semi_span),
        "old value kept"
    );
    // /parameter_events (rclpy's ParameterEvent subscriber, filtered to this node): refused
    // sets publish nothing, the accepted one exactly its change
    // (the node's start-up event of all parameters as new may be seen, if the peer was early)
    for e in get("events_after_refusals")["events"].as_array().unwrap() {
        assert_eq!(e["changed"], serde_json::json!([]), "an event after refused sets: {e}");
    }
    assert_eq!(get("accepted")["result"]["ok"], true);
    assert_eq!(
        get("events_after_accepted")["events"],
        serde_json::json!([{"new": [], "changed": [["bumps.amplitude", 3, 0.0, 0, "", false]], "deleted": []}]),
        "one event, for the accepted change only"
    );
    assert!(same(f(&get("get_after")["amplitude"]), 0.0));
    // the republished curve is the smooth wing's, the first the default geometry's
    assert_curve_matches(&to_curve(&get("curve0")["msg"]), default_model(), 2.6);
    let mut smooth = p.clone();
    smooth.bumps.amplitude = 0.0;
    let ms = Model::new(&smooth).unwrap();
    assert_curve_matches(&to_curve(&get("curve1")["msg"]), &ms, 2.6);
}

#[test]
fn rclpy_clock_drives_sim_time() {
    let d = domain();
    let _n = NodeProc::start(d, &["-p", "use_sim_time:=true", "-p", "inputs.timeout:=1000.0"]);
    let lines = run_peer("rclpy_peer.py", d, &["simtime"], Duration::from_secs(60));
    let s = &lines[0];
    let (lo, hi) = (s["first_clock"].as_i64().unwrap(), s["last_clock"].as_i64().unwrap());
    let stamps = s["stamps"].as_array().unwrap();
    assert!(!stamps.is_empty(), "{s}");
    // before the first /clock arrives the node's time is 0; after that stamps are sim time
    let sim: Vec<i64> = stamps.iter().map(|v| v.as_i64().unwrap()).filter(|t| *t != 0).collect();
    assert!(!sim.is_empty(), "{s}");
    for t in sim {
        assert!(
            t >= lo && t <= hi,
            "stamp {t} outside the published sim time [{lo}, {hi}]"
        );
    }
}

#[test]
fn lift_prediction_round_trips_through_rclpy() {
    let d = domain();
    let mut c = python();
    c.arg(peer_script("rclpy_peer.py"))
        .args(["echo", "30"])
        .env("ROS_DOMAIN_ID", d.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::null());
    let mut child = c.spawn().expect("rclpy echo peer");
    struct Kill(std::process::Child);
    impl Drop for Kill {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let stdout = child.stdout.take().unwrap();
    let _k = Kill(child);
    let mut first = String::new();
    BufReader::new(stdout).read_line(&mut first).unwrap();
    assert!(first.contains("echo_ready"), "{first}");
    let mut peer = Peer::new(d, "rt_peer");
    let pubr = peer.publisher::<LiftPrediction>("/rt_in", "flipper_lift_msgs", "LiftPrediction", reliable(10));
    let sub = peer.prediction_sub("/rt_out");
    let sent = LiftPrediction {
        header: Header {
            stamp: Time {
                sec: 1234,
                nanosec: 567_890,
            },
            frame_id: "fin_ü".into(),
        },
        flow_speed: 2.5,
        angle_of_attack: -0.125,
        lift: 1234.5678,
        lift_coefficient: 0.987654321,
        stall_fraction: 0.25,
        stall_margin: 0.01,
        onset_margin: -0.02,
        lift_slope: 4.4,
        validity_number: 0.3,
        drag: 56.25,
        drag_coefficient: 0.0456,
        root_bending_moment: -789.125,
        span_center_of_pressure: 1.0625,
        status: LiftPrediction::STATUS_OUTSIDE_VALIDATED_RANGE,
        status_text: "round trip".into(),
    };
    let t0 = std::time::Instant::now();
    let mut back = None;
    while t0.elapsed() < Duration::from_secs(20) && back.is_none() {
        pubr.publish(sent.clone()).unwrap();
        back = recv(&sub, Duration::from_millis(200));
    }
    assert_eq!(back.expect("echo from rclpy"), sent);
}

/// The log time (s since the epoch, as in `[INFO] [1797337620.390255483] [...]: text`) of
/// the first line containing `text`.
fn log_time(log: &str, text: &str) -> Option<f64> {
    let line = log.lines().find(|l| l.contains(text))?;
    let t = line.split(['[', ']']).nth(3)?;
    t.parse().ok()
}

/// Issue 11, cold start: without a cached table the node predicts at once by the direct
/// computation and switches to its table when that is built. An rclpy controller's
/// predictions stamped before the node's "speed table ready" line must be the library's
/// `evaluate_direct` (to rounding), those after it the library's table path `evaluate`;
/// both phases must occur (the tubercled hydrofoil with 1600 stations, whose table takes
/// about 3 s here, against a controller already waiting for the node), and the two paths
/// differ at these inputs (within the fast path's 1e-4 in C_L, not to rounding).
#[test]
fn a_cold_node_predicts_by_the_direct_computation_until_its_table_is_built() {
    use flipper_lift::params::{load, Source};
    let d = domain();
    let file = node_common::common::root().join("params/tubercle_hydrofoil.yaml");
    let args = [
        "node",
        "--ros-args",
        "--params-file",
        file.to_str().unwrap(),
        "-p",
        "model_cache.enabled:=false",
        "-p",
        "numerics.stations:=1600",
    ];
    // the controller first (Python and rclpy take a second or two to come up; it waits for
    // the node's subscriptions), then the node
    let inputs = "2.6,0.1;1.0,0.25;4.0,-0.15;2.0,0.3;3.0,0.2;0.5,0.05";
    let early =
        std::thread::spawn(move || run_peer("rclpy_peer.py", d, &["predict", "/", inputs], Duration::from_secs(90)));
    std::thread::sleep(Duration::from_secs(2));
    let mut n = NodeProc::start_serving(d, &args, &[]);
    let loaded = load(
        "/flipper_lift",
        &flipper_lift::node::params::NodeConfig::default(),
        &[
            Source::File(file.clone()),
            Source::RosParam("numerics.stations:=1600".into()),
        ],
    )
    .expect("params");
    let m = Model::new(&loaded.config.model).expect("model");
    let first = early.join().expect("the first controller");
    n.wait_for_table(Duration::from_secs(120));
    let second = run_peer("rclpy_peer.py", d, &["predict", "/", inputs], Duration::from_secs(90));
    let log = n.log_text();
    let table_at = log_time(&log, "speed table ready").unwrap_or_else(|| panic!("no table line: {log}"));
    assert!(log.contains("predictions by the direct computation"), "{log}");
    let (mut direct_phase, mut table_phase, mut differ) = (0, 0, 0);
    for p in first.iter().chain(&second).filter(|l| l["kind"] == "prediction") {
        let msg = to_prediction(&p["msg"]);
        let stamp = msg.header.stamp.sec as f64 + msg.header.stamp.nanosec as f64 * 1e-9;
        let direct = m.evaluate_direct(msg.flow_speed, msg.angle_of_attack).unwrap();
        let table = m.evaluate(msg.flow_speed, msg.angle_of_attack).unwrap();
        if (direct.lift_coefficient - table.lift_coefficient).abs() > 1e-12 {
            differ += 1;
        }
        if stamp < table_at {
            direct_phase += 1;
            node_common::common::assert_numbers_match(&msg, &direct, 1e-9, "before the table: direct");
        } else {
            table_phase += 1;
            node_common::common::assert_numbers_match(&msg, &table, 1e-9, "after the table: table");
        }
    }
    eprintln!("phases: {direct_phase} direct, {table_phase} table, {differ} differ");
    assert!(
        direct_phase >= 3 && table_phase >= 6,
        "{direct_phase} {table_phase}\n{log}"
    );
    assert!(
        differ >= 3,
        "the two paths must be told apart at these inputs: {differ}"
    );
}
