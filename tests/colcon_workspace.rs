//! Issue 10: flipper_lift as a ROS 2 package like any other. A throwaway colcon workspace is
//! built from a clean copy of the repository (both packages: the ament_cargo node and
//! flipper_lift_msgs) with colcon-ros-cargo and cargo-ament-build from PyPI; then, with the
//! workspace's `install/setup.sh` sourced and from outside the source tree:
//! - `ament_index_python` finds the share directory with the params and launch files, the
//!   ament index marker and `lib/flipper_lift/flipper_lift` (what `ros2 run` runs);
//! - the launch files are well-formed XML and every file they name exists in the install;
//! - the installed binary answers `curve` with the default params file found through the
//!   install prefix (and says which file it loaded);
//! - started with the argument shape launch_ros produces (repeated `--ros-args` blocks,
//!   `-r __node:=`, `-r __ns:=`, the package's params file, a temporary params file keyed by
//!   the full node name, `-p use_sim_time:=true`), it is a node from which the rclpy peer
//!   receives predictions equal to the library's, under the launched name and namespace.
//!
//! Speaks DDS: run inside a loopback-only namespace (scripts/test-all.sh does).

mod node_common;
use node_common::common::{assert_isolated, peer_script, peers_prefix, python, root, temp_dir, unique_domain_id};
use node_common::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

const BASE: u16 = 170;

/// `bash -c SCRIPT` with the workspace's setup sourced (the PyPI venv kept as underlay, as the
/// README says), from `/`, i.e. outside the source tree.
fn sourced(ws: &Path, script: &str) -> Command {
    let venv = peers_prefix().join("venv");
    let mut c = Command::new("bash");
    c.arg("-c")
        .arg(format!(
            "export AMENT_PREFIX_PATH={v}; . {ws}/install/setup.sh && cd / && {script}",
            v = venv.display(),
            ws = ws.display()
        ))
        .env_remove("FLIPPER_LIFT_PY")
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .env("XDG_CACHE_HOME", common::test_cache_home())
        .env("PATH", format!("{}:/usr/bin:/bin", venv.join("bin").display()));
    c
}

fn build_workspace() -> PathBuf {
    let ws = temp_dir("colcon-ws");
    // this checkout's target dir: `cargo test` built the dependencies there with the settings
    // of colcon's dev profile (Cargo.toml), so only the crate itself is compiled again
    let target = root().join("target");
    let out = Command::new("bash")
        .arg(root().join("tests/peers/colcon_ws.sh"))
        .arg(root())
        .arg(&ws)
        .arg(peers_prefix())
        .arg(&target)
        .output()
        .expect("run colcon_ws.sh");
    assert!(
        out.status.success(),
        "colcon build failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    ws
}

#[test]
fn colcon_workspace_builds_installs_and_runs_as_a_node() {
    assert_isolated();
    let ws = build_workspace();

    // 1. the install as ament_index_python sees it; the launch files and what they name
    let out = sourced(&ws, &format!("python {}", peer_script("installed_check.py").display()))
        .output()
        .expect("installed_check.py");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "install check failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let info: Value = serde_json::from_str(text.trim()).expect("JSON from installed_check.py");
    let share = PathBuf::from(info["share"].as_str().unwrap());
    let exe = PathBuf::from(info["exe"].as_str().unwrap());
    assert!(
        share.starts_with(&ws),
        "share dir {share:?} is not the workspace's install"
    );
    assert!(exe.starts_with(&ws), "{exe:?}");
    let one = &info["launches"]["flipper_lift.launch.xml"];
    for a in ["namespace", "node_name", "params_file", "use_sim_time"] {
        assert!(
            one["args"].get(a).is_some(),
            "flipper_lift.launch.xml lacks argument {a}"
        );
    }
    let two = &info["launches"]["two_fins.launch.xml"]["nodes"];
    let spaces: Vec<&str> = two
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["namespace"].as_str().unwrap())
        .collect();
    assert_eq!(spaces.len(), 2, "two fins: {two}");
    assert_ne!(spaces[0], spaces[1], "two fins in two namespaces: {two}");

    // 2. `curve` from the installed binary, outside the source tree: the default params
    //    file comes from the install prefix, and it says so
    let out = sourced(&ws, &format!("{} curve --csv --alpha-deg=0:20:5", exe.display()))
        .output()
        .expect("curve");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "installed curve failed: {stderr}");
    assert!(
        stdout.starts_with("alpha_deg,lift_coefficient,stall_fraction"),
        "{stdout}"
    );
    assert_eq!(stdout.lines().count(), 1 + 5, "{stdout}");
    let installed_params = share.join("params/humpback_flipper.yaml");
    assert!(
        stderr.contains(&installed_params.display().to_string()),
        "curve must say it loaded {installed_params:?}: {stderr}"
    );

    // 3. the node under launch_ros's argument shape, received by rclpy
    let d = unique_domain_id(BASE);
    let launch_params = ws.join("launch_params_test");
    std::fs::write(
        &launch_params,
        "/vehicle/rudder_lift:\n  ros__parameters:\n    use_sim_time: false\n    output:\n      frame_id: rudder\n",
    )
    .unwrap();
    let log = ws.join("node.log");
    let script = format!(
        "exec {exe} --ros-args -r __node:=rudder_lift -r __ns:=/vehicle --params-file {p} \
         --params-file {lp} --ros-args -p use_sim_time:=true",
        exe = exe.display(),
        p = installed_params.display(),
        lp = launch_params.display()
    );
    let mut node = sourced(&ws, &script)
        .env("ROS_DOMAIN_ID", d.to_string())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .expect("start the installed node");
    // its numbers are compared with the library's table path to rounding: wait until the
    // table is in (read from the test model cache, or built while the node served the
    // direct computation)
    let t0 = std::time::Instant::now();
    while t0.elapsed() < Duration::from_secs(120) && matches!(node.try_wait(), Ok(None)) {
        if table_line_in(&std::fs::read_to_string(&log).unwrap_or_default()) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let lines = run_peer(
        "rclpy_peer.py",
        d,
        &["predict", "/vehicle", "2.6,0.1;1.5,-0.2"],
        Duration::from_secs(90),
    );
    let _ = node.kill();
    let _ = node.wait();
    let node_log = std::fs::read_to_string(&log).unwrap_or_default();
    let preds: Vec<&Value> = lines.iter().filter(|l| l["kind"] == "prediction").collect();
    assert_eq!(preds.len(), 2, "{lines:?}\nnode log:\n{node_log}");
    let m = default_model();
    for p in preds {
        let msg = to_prediction(&p["msg"]);
        assert_eq!(msg.status, 0, "{p}");
        // the temporary file keyed by the full node name applied (frame_id), and the later
        // `-p use_sim_time:=true` overrode its `use_sim_time: false`: no /clock, so stamp 0
        assert_eq!(msg.header.frame_id, "rudder", "{p}");
        assert_eq!(msg.header.stamp.to_nanos(), 0, "{p}");
        assert_matches_library(&msg, m);
    }
    assert!(
        node_log.contains(&installed_params.display().to_string()),
        "the node must say which params file it loaded:\n{node_log}"
    );
    let _ = python; // the peers run through run_peer (node_common)
    let _ = std::fs::remove_dir_all(&ws);
}
