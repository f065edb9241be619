//! Live replay: a recorded run played into the live node with /clock (what
//! `ros2 bag play --clock` does, here `tests/peers/replay_player.py` in rclpy) gives the
//! same predictions as the offline replay of the same bag, stamped in bag time.
//!
//! Speaks DDS: run inside a loopback-only network namespace, e.g.
//! `/work/shared/bin/isolated env FLIPPER_LIFT_PEERS=... cargo test --offline --test replay_live`.

#[path = "replay_support.rs"]
mod support;

use std::ffi::OsStr;
use std::process::{Command, Stdio};
use support::*;

#[test]
fn live_replay_with_sim_time_equals_offline_replay() {
    assert_isolated();
    let d = temp_dir("replay-live");
    // 50 Hz per topic: a message every 10 ms, room for the player's /clock lead
    let bag = write_bag(
        &d,
        "live",
        &["--samples", "150", "--rate", "50", "--gap-at", "60", "--gap", "0.7"],
    );
    let out = d.join("live_offline");
    replay_ok(&[bag.as_os_str(), OsStr::new("-o"), out.as_os_str(), OsStr::new("-q")]);
    let offline = read_bag(&out).predictions;
    assert!(offline.len() > 200);

    let domain = unique_domain_id(70);
    let log = std::fs::File::create(d.join("node.log")).unwrap();
    let mut node = Command::new(bin())
        // the same numbers as the offline replay from the first prediction on, even when
        // the test model cache has no table for this geometry yet: wait for the table
        .args([
            "node",
            "--ros-args",
            "-p",
            "use_sim_time:=true",
            "-p",
            "model_cache.direct_while_building:=false",
        ])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("XDG_CACHE_HOME", test_cache_home())
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .expect("start the node");
    let mut player = python()
        .arg(peer_script("replay_player.py"))
        .arg(&bag)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdout(std::fs::File::create(d.join("player.out")).unwrap())
        .stderr(std::fs::File::create(d.join("player.err")).unwrap())
        .spawn()
        .expect("run replay_player.py");
    // bounded: a player that never gets its predictions (e.g. peers built from another
    // msg/) must fail the test, not hang CI (it took 15 s here; 120 s is ample)
    let t0 = std::time::Instant::now();
    while player.try_wait().expect("player status").is_none() {
        if t0.elapsed() > std::time::Duration::from_secs(120) {
            let _ = player.kill();
            let _ = node.kill();
            panic!("replay_player.py did not finish within 120 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let player = std::process::Output {
        status: player.wait().expect("replay_player.py status"),
        stdout: std::fs::read(d.join("player.out")).unwrap(),
        stderr: std::fs::read(d.join("player.err")).unwrap(),
    };
    let node_status = node.try_wait().ok().flatten();
    let _ = node.kill();
    let _ = node.wait();
    let node_log = std::fs::read_to_string(d.join("node.log")).unwrap_or_default();
    assert!(
        node_status.is_none(),
        "the node exited early ({node_status:?}): {node_log}"
    );
    assert!(
        player.status.success(),
        "replay_player.py failed: {}\nnode log: {node_log}",
        String::from_utf8_lossy(&player.stderr)
    );
    let text = String::from_utf8_lossy(&player.stdout);
    let live = parse_read_bag(&text).predictions;
    assert_eq!(
        live.len(),
        offline.len(),
        "live and offline replay made different numbers of predictions"
    );
    for (i, (l, o)) in live.iter().zip(&offline).enumerate() {
        // the live prediction is stamped in bag time: the same stamp and numbers
        let want = (o.log_time, o.msg.clone());
        assert_same_messages(
            std::slice::from_ref(&ReadPrediction {
                log_time: o.log_time,
                ..l.clone()
            }),
            std::slice::from_ref(&want),
        );
        assert_eq!(l.msg.header, o.msg.header, "prediction {i}");
    }
}
