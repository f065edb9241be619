//! Faults the node must survive (issue 9.4), at topic level with real rclpy peers (Jazzy,
//! Fast DDS; scripts/setup-peers.sh): `/clock` jumping backwards in timer mode, an input
//! publisher killed and restarted, the node SIGKILLed and restarted under a waiting
//! controller, SIGTERM during a geometry rebuild. Fails (does not skip) if the peers are
//! missing. Run inside a loopback-only namespace: `scripts/test-all.sh`, or
//! `../shared/bin/isolated env FLIPPER_LIFT_PEERS=... cargo test --offline --test node_faults`.

mod node_common;
use flipper_lift::msgs::LiftPrediction;
use node_common::common::{assert_isolated, unique_domain_id};
use node_common::*;
use std::time::{Duration, Instant};

const BASE: u16 = 140;
const S: Duration = Duration::from_secs(1);
const SEC: i64 = 1_000_000_000;

fn domain() -> u16 {
    assert_isolated();
    unique_domain_id(BASE)
}

/// The next prediction on `sub` within `timeout` that satisfies `pred`.
fn wait_for(
    sub: &ros2_client::dds::Subscription<LiftPrediction>,
    timeout: Duration,
    pred: impl Fn(&LiftPrediction) -> bool,
) -> Option<LiftPrediction> {
    let t0 = Instant::now();
    while let Some(left) = timeout.checked_sub(t0.elapsed()) {
        match recv(sub, left.min(Duration::from_millis(100))) {
            Some(p) if pred(&p) => return Some(p),
            _ => {}
        }
    }
    None
}

#[test]
fn clock_jumping_back_in_timer_mode_keeps_predictions_coming() {
    let d = domain();
    let _n = NodeProc::start(
        d,
        &[
            "-p",
            "use_sim_time:=true",
            "-p",
            "cycle.mode:=timer",
            "-p",
            "cycle.rate_hz:=10.0",
        ],
    );
    // /clock 100 s → 102 s, then 50 s → 52 s, in 50 ms steps, fresh inputs with each step
    let lines = run_peer("rclpy_peer.py", d, &["clockjump"], Duration::from_secs(90));
    let l = &lines[0];
    let stamps = |k: &str| -> Vec<(i64, u64)> {
        l[k].as_array()
            .unwrap()
            .iter()
            .map(|v| (v[0].as_i64().unwrap(), v[1].as_u64().unwrap()))
            .collect()
    };
    let before = stamps("before");
    assert!(
        before.iter().filter(|(t, _)| *t >= 100 * SEC).count() >= 5,
        "ticks before the jump: {before:?}"
    );
    // after the jump: predictions in the new time (stamps < 100 s) within its first
    // second, 10 Hz → about 10; before the fix there were none until sim time passed 102 s
    let after = stamps("after");
    let first_second: Vec<_> = after.iter().filter(|(t, _)| *t <= 51 * SEC).collect();
    assert!(
        first_second.len() >= 5,
        "predictions within 1 s of sim time after /clock jumped back to 50 s: {after:?}"
    );
    for (t, status) in &first_second {
        assert!(*t >= 49 * SEC, "stamp {t} not in the new time");
        assert_eq!(*status, LiftPrediction::STATUS_OK as u64, "{after:?}");
    }
    // and still at most one tick per 100 ms of sim time
    let new_time = after.iter().filter(|(t, _)| *t < 100 * SEC).count();
    assert!(
        new_time <= 2 * 10 + 3,
        "{new_time} predictions in 2 s of sim time at 10 Hz"
    );
}

#[test]
fn an_input_publisher_killed_and_restarted_goes_stale_then_ok() {
    let d = domain();
    let mut n = NodeProc::start(
        d,
        &[
            "-p",
            "cycle.mode:=timer",
            "-p",
            "cycle.rate_hz:=20.0",
            "-p",
            "inputs.timeout:=0.3",
        ],
    );
    let mut peer = Peer::new(d, "watcher");
    let preds = peer.prediction_sub("/lift_prediction");
    let ok = |p: &LiftPrediction| p.status == LiftPrediction::STATUS_OK && same(p.flow_speed, 2.0);
    let mut p1 = PeerProc::start("rclpy_peer.py", d, &["inputs", "120"]);
    let first = wait_for(&preds, 60 * S, ok).expect("OK predictions from the first publisher");
    assert_matches_library(&first, default_model());
    p1.kill();
    // the timer goes on: the held inputs age past inputs.timeout, predictions say so
    let stale = wait_for(&preds, 10 * S, |p| p.status == LiftPrediction::STATUS_STALE_INPUT)
        .expect("stale predictions once the publisher is gone");
    assert!(stale.status_text.contains("flow_speed"), "{}", stale.status_text);
    assert_matches_library(&stale, default_model());
    let _ = drain(&preds, Duration::from_millis(300));
    let _p2 = PeerProc::start("rclpy_peer.py", d, &["inputs", "120"]);
    let again = wait_for(&preds, 60 * S, ok).expect("OK again from a new publisher, same node");
    assert_matches_library(&again, default_model());
    assert!(n.is_running(), "{}", n.log_text());
}

#[test]
fn a_node_killed_and_restarted_gives_a_waiting_controller_lift_curve_and_predictions_again() {
    let d = domain();
    let mut n1 = NodeProc::start(d, &[]);
    let c = PeerProc::start("rclpy_peer.py", d, &["controller", "180"]);
    let m = default_model();
    let curve = c.next("curve", 60 * S).expect("lift_curve from the first node");
    assert_eq!(curve["n"], 1);
    assert_curve_matches(&to_curve(&curve["msg"]), m, 2.6);
    let p = c
        .next("prediction", 30 * S)
        .expect("a prediction after the first curve");
    assert_eq!(p["after_curve"], 1);
    assert_matches_library(&to_prediction(&p["msg"]), m);
    n1.child.kill().expect("SIGKILL");
    let _ = n1.child.wait();
    let _n2 = NodeProc::start(d, &[]);
    let curve = c
        .next("curve", 60 * S)
        .expect("lift_curve again from the restarted node");
    assert_eq!(curve["n"], 2);
    assert_curve_matches(&to_curve(&curve["msg"]), m, 2.6);
    let p = c
        .next("prediction", 30 * S)
        .expect("predictions resume after the restart");
    assert_eq!(p["after_curve"], 2);
    let msg = to_prediction(&p["msg"]);
    assert_eq!(msg.status, LiftPrediction::STATUS_OK, "{}", msg.status_text);
    assert_matches_library(&msg, m);
}

#[test]
fn sigterm_during_a_geometry_rebuild_exits_cleanly() {
    let d = domain();
    // no model cache (every rebuild builds) and the answer only with the table: the rebuild
    // takes about a second before "model generation 1 ready" (by default a geometry not in
    // the cache is in force in tens of milliseconds, its table built after; SIGTERM during
    // that table build is tests/node_cache.rs)
    let mut n = NodeProc::start(
        d,
        &[
            "-p",
            "model_cache.enabled:=false",
            "-p",
            "model_cache.direct_while_building:=false",
        ],
    );
    assert!(wait_for_log(&n, "ready on domain", 60 * S), "{}", n.log_text());
    // a new bump amplitude: a rebuild of the default geometry, about a second
    let _p = PeerProc::start("rclpy_peer.py", d, &["setparam", "bumps.amplitude", "0.05"]);
    assert!(
        wait_for_log(&n, "building model generation 1", 60 * S),
        "{}",
        n.log_text()
    );
    let s = n.signal_and_wait("TERM", 5 * S).expect("exits within 5 s of SIGTERM");
    assert!(s.success(), "{s:?}\n{}", n.log_text());
    let log = n.log_text();
    assert!(
        !log.contains("model generation 1 ready"),
        "the build had finished: the signal did not land during it\n{log}"
    );
    assert!(log.contains("SIGTERM: shutting down"), "{log}");
}
