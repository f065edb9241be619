//! The node with a peer on a second, independent DDS implementation: Eclipse Cyclone DDS
//! from PyPI (`cyclonedds`, installed by scripts/setup-peers.sh), with no ROS 2 at all and
//! the ROS 2 wire conventions written out by hand in tests/peers/cyclone_peer.py (topics
//! `rt/...`, types `pkg::msg::dds_::Name_`, XCDR1). Predictions and the latched lift_curve
//! are checked against the library. Fails (does not skip) if the peer is missing.
//! Run inside a loopback-only namespace: `scripts/test-all.sh`, or
//! `../shared/bin/isolated env FLIPPER_LIFT_PEERS=... cargo test --offline --test node_cyclone`.

mod node_common;
use flipper_lift::msgs::LiftPrediction;
use node_common::common::{assert_isolated, unique_domain_id};
use node_common::*;
use std::time::Duration;

const BASE: u16 = 120;

#[test]
fn cyclone_dds_peer_gets_the_librarys_predictions_and_the_latched_curve() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    let _n = NodeProc::start(d, &[]);
    // OK at three speeds and both signs, below the speed floor, above 30°, then invalid
    // samples (NaN, negative speed), each of which must come back as INVALID_INPUT, zeros
    let inputs = "2.6,0.1;1.0,0.25;4.0,-0.15;0.03,0.1;2.0,0.6;2.0,nan;-1.0,0.1;2.0,0.2";
    let lines = run_peer("cyclone_peer.py", d, &["predict", inputs], Duration::from_secs(120));
    let preds: Vec<_> = lines.iter().filter(|l| l["kind"] == "prediction").collect();
    assert_eq!(preds.len(), 8, "{lines:?}");
    let want_status = [0u8, 0, 0, 2, 3, 4, 4, 0];
    let m = default_model();
    for (p, want) in preds.iter().zip(want_status) {
        let msg = to_prediction(&p["msg"]);
        assert_eq!(msg.status, want, "{p}");
        for (name, x) in msg.numbers() {
            assert!(x.is_finite(), "{name} not finite: {p}");
        }
        if want == LiftPrediction::STATUS_INVALID_INPUT {
            assert!(msg.numbers().iter().all(|(_, x)| *x == 0.0), "{p}");
        } else {
            assert!(
                same(msg.flow_speed, f(&p["input"][0])) && same(msg.angle_of_attack, f(&p["input"][1])),
                "the prediction is for the pair sent: {p}"
            );
            assert_matches_library(&msg, m);
        }
    }
    let c = lines.iter().find(|l| l["kind"] == "curve").expect("curve line");
    assert_curve_matches(&to_curve(&c["msg"]), m, 2.6);
}
