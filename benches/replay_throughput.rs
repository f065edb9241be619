//! Throughput of the whole offline replay (read, predict, write) against the third-party
//! `rosbags` package merely reading and deserialising the same bag in Python, in the same
//! run. Not a test: `cargo bench --bench replay_throughput` (needs the Python peers,
//! `FLIPPER_LIFT_PEERS`, for rosbags).
//!
//! The bag: one million input messages of a manoeuvre (speed 0.5..4 m/s and angle
//! -20..25 deg both changing every sample, 500 000 samples per topic at 200 Hz each),
//! written by rosbags (MCAP, uncompressed, as `ros2 bag record` does by default) under
//! `target/bench-replay/` and reused by later runs. The replay runs in on_input mode, so
//! every message after the first yields a prediction. Target: the whole replay at least
//! 2x faster than the read alone.
//!
//! Environment: `REPLAY_BENCH_SAMPLES` (per topic, default 500000).

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn main() {
    let samples: usize = std::env::var("REPLAY_BENCH_SAMPLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(500_000);
    let messages = 2 * samples;
    let dir = common::root().join("target/bench-replay");
    std::fs::create_dir_all(&dir).expect("create target/bench-replay");
    let bag = dir.join(format!("manoeuvre_{messages}"));
    ensure_bag(&bag, samples, messages);

    // the whole replay, release binary, process start and model build included
    let out = dir.join(format!("manoeuvre_{messages}_lift"));
    let t = Instant::now();
    let r = Command::new(common::bin())
        .arg("replay")
        .arg(&bag)
        .arg("-o")
        .arg(&out)
        .args(["--force", "--quiet"])
        .output()
        .expect("run flipper_lift replay");
    let replay_s = t.elapsed().as_secs_f64();
    assert!(
        r.status.success(),
        "replay failed: {}",
        String::from_utf8_lossy(&r.stderr)
    );

    // rosbags reading and deserialising every message, nothing else
    let t = Instant::now();
    let py = common::python()
        .arg(common::peer_script("bag_read_only.py"))
        .arg(&bag)
        .output()
        .expect("run bag_read_only.py");
    let python_total_s = t.elapsed().as_secs_f64();
    assert!(
        py.status.success(),
        "bag_read_only.py failed: {}",
        String::from_utf8_lossy(&py.stderr)
    );
    let text = String::from_utf8_lossy(&py.stdout);
    let read_s: f64 = text
        .split("\"seconds\":")
        .nth(1)
        .and_then(|s| s.trim().trim_end_matches('}').trim().parse().ok())
        .expect("bag_read_only.py output");
    assert!(
        text.contains(&format!("\"messages\": {messages}")),
        "rosbags read a different number of messages: {text}"
    );

    let ratio = read_s / replay_s;
    println!("replay_throughput: {messages} input messages");
    println!(
        "  flipper_lift replay (read, predict, write; whole process): {replay_s:8.3} s  {:>10.0} messages/s",
        messages as f64 / replay_s
    );
    println!(
        "  rosbags read + deserialise only (timed inside Python):     {read_s:8.3} s  {:>10.0} messages/s",
        messages as f64 / read_s
    );
    println!("  (rosbags process including interpreter start and imports: {python_total_s:.3} s)");
    println!("  speed-up of the whole replay over the read alone: {ratio:.2}x (target >= 2x)");
    if ratio < 2.0 {
        println!("  TARGET MISSED");
    }
}

fn ensure_bag(bag: &Path, samples: usize, messages: usize) {
    let meta = bag.join("metadata.yaml");
    if let Ok(text) = std::fs::read_to_string(&meta) {
        if text.contains(&format!("message_count: {messages}\n")) {
            return;
        }
    }
    let _ = std::fs::remove_dir_all(bag);
    eprintln!("replay_throughput: writing {} with rosbags ...", bag.display());
    let r = common::python()
        .arg(common::peer_script("bag_write.py"))
        .arg(bag)
        .args(["--samples", &samples.to_string(), "--rate", "200"])
        .output()
        .expect("run bag_write.py");
    assert!(
        r.status.success(),
        "bag_write.py failed: {}",
        String::from_utf8_lossy(&r.stderr)
    );
}
