//! The node's kinematic inputs (`inputs.mode: kinematic`, issue 10) with a real rclpy peer
//! (Jazzy, Fast DDS; tests/peers/kin_peer.py): velocity (TwistStamped), current
//! (Vector3Stamped) and joint_states (JointState) in, lift_prediction out. Fails (does not
//! skip) if the peers are missing. Run inside a loopback-only namespace:
//! `../shared/bin/isolated env FLIPPER_LIFT_PEERS=... cargo test --offline --test node_kinematic`.

mod node_common;
use flipper_lift::msgs::LiftPrediction;
use node_common::common::{assert_isolated, unique_domain_id};
use node_common::*;
use std::time::Duration;

const BASE: u16 = 210;

/// The expected (U, α): [`kinematic_flow`] at the fin's position.
fn expected(v: [f64; 3], omega: [f64; 3], c: [f64; 3], delta: f64) -> (f64, f64) {
    kinematic_flow(v, omega, c, delta, FIN_POSITION)
}

#[test]
fn kinematic_inputs_give_the_flow_at_the_fin() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    let n = NodeProc::start(d, &KINEMATIC_FIN_ARGS);
    let cases = [
        // straight ahead at 2 m/s, deflection 0.15 rad: α = δ, U = 2
        ("2,0,0,0,0,0||port_fin=0.15", [2.0, 0.0, 0.0], [0.0; 3], [0.0; 3], 0.15),
        // yaw rate 0.5 rad/s at the fin off the centreline, no deflection
        (
            "2,0,0,0,0,0.5||port_fin=0",
            [2.0, 0.0, 0.0],
            [0.0, 0.0, 0.5],
            [0.0; 3],
            0.0,
        ),
        // a current of 0.5 m/s from astern: U = 1.5, α = δ
        (
            "2,0,0,0,0,0|0.5,0,0|port_fin=0.1",
            [2.0, 0.0, 0.0],
            [0.0; 3],
            [0.5, 0.0, 0.0],
            0.1,
        ),
        // the README's worked example: yaw rate, current and deflection together
        (
            "2,0,0,0,0,0.5|0.5,0,0|port_fin=0.1",
            [2.0, 0.0, 0.0],
            [0.0, 0.0, 0.5],
            [0.5, 0.0, 0.0],
            0.1,
        ),
    ];
    let mut arg: Vec<&str> = cases.iter().map(|c| c.0).collect();
    // then a JointState without fin.joint
    arg.push("2,0,0,0,0,0||rudder=0.2");
    let lines = run_peer(
        "kin_peer.py",
        d,
        &[&arg.join(";"), "stale=port_fin"],
        Duration::from_secs(150),
    );
    let m = lines.iter().find(|l| l["kind"] == "matched").expect("matched line");
    assert_eq!(
        (
            m["velocity"].as_i64(),
            m["current"].as_i64(),
            m["joint_states"].as_i64()
        ),
        (Some(1), Some(1), Some(1)),
        "{lines:?}"
    );
    let preds: Vec<LiftPrediction> = lines
        .iter()
        .filter(|l| l["kind"] == "prediction")
        .map(|l| to_prediction(&l["msg"]))
        .collect();
    assert_eq!(preds.len(), cases.len() + 1, "{lines:?}");
    for (i, ((text, v, w, c, delta), p)) in cases.iter().zip(&preds).enumerate() {
        // stamped with the inputs' header stamp (1000 + i s)
        let want = expected(*v, *w, *c, *delta);
        assert_kinematic_prediction(p, want, 1000 + i as i64, &format!("case {text}"));
    }
    // case 1's α is the yaw-rate term alone: atan(0.6 / 1.85), not 0
    assert!(close(preds[1].angle_of_attack, (0.6f64 / 1.85).atan(), 1e-12));
    assert!(close(preds[2].flow_speed, 1.5, 1e-12));
    let bad = preds.last().unwrap();
    assert_eq!(bad.status, LiftPrediction::STATUS_INVALID_INPUT, "{bad:?}");
    assert_eq!(
        bad.status_text,
        "invalid input: joint 'port_fin' (fin.joint) is not in joint_states (names: rudder)"
    );
    assert_eq!((bad.lift, bad.flow_speed), (0.0, 0.0));
    // stale as for the scalar inputs: velocity and joint_states 0.8 s old when the current
    // arrives (inputs.timeout 0.5 s): numbers from the held samples, stamped with the newest
    // header stamp (the current's), never presented as fresh
    let stale = lines.iter().find(|l| l["kind"] == "stale").expect("stale line");
    let st = to_prediction(&stale["msg"]);
    assert_eq!(st.status, LiftPrediction::STATUS_STALE_INPUT, "{st:?}");
    assert!(
        st.status_text.contains("velocity")
            && st.status_text.contains("joint_states")
            && !st.status_text.contains("current"),
        "{}",
        st.status_text
    );
    assert_eq!(st.header.stamp.to_nanos(), 3001 * 1_000_000_000);
    assert!(
        close(st.flow_speed, 2.0, 1e-12) && close(st.angle_of_attack, 0.1, 1e-12),
        "{st:?}"
    );
    assert_matches_library(&st, default_model());
    // the start-up line names the kinematic inputs, not the scalar ones
    let log = n.log_text();
    assert!(
        log.contains("/velocity + /current + /joint_states -> /lift_prediction") && !log.contains("/flow_speed"),
        "{log}"
    );
}
