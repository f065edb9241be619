//! Throughput of the whole offline replay (read, predict, write) against the third-party
//! `rosbags` package merely reading and deserialising the same bag in Python, in the same
//! run. Not a test: `cargo bench --bench replay_throughput` (needs the Python peers,
//! `FLIPPER_LIFT_PEERS`, for rosbags).
//!
//! Two bags of one million input messages each (500 000 samples per topic at 200 Hz),
//! written by rosbags (MCAP, uncompressed, as `ros2 bag record` does by default) under
//! `target/bench-replay/` and reused by later runs:
//! - `manoeuvre`: speed 0.5..4 m/s and angle -20..25 deg both changing every sample;
//! - `cruise`: the same, but the speed changes only every 100th sample (rudder work).
//!
//! The replay runs in on_input mode, so every message after the first yields a
//! prediction. Each case first replays once cold (the model cache, here under
//! `target/bench-replay/xdg-cache`, emptied: the speed table is built), then alternates a
//! warm replay (table from the cache) and rosbags `REPLAY_BENCH_ROUNDS` times (default 3)
//! and reports medians; the replay's own split (model build / reading, replay and writing)
//! comes from its summary. Targets (issue 11): the whole replay ≥ 5× faster than
//! the read alone, and ≥ 2 M input messages/s on `cruise`.
//!
//! Environment: `REPLAY_BENCH_SAMPLES` (per topic, default 500000),
//! `REPLAY_BENCH_ROUNDS` (default 3), `REPLAY_BENCH_THREADS` (the replay's --threads,
//! default 0 = one per core).

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name).ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let samples: usize = env_or("REPLAY_BENCH_SAMPLES", 500_000);
    let rounds: usize = env_or("REPLAY_BENCH_ROUNDS", 3).max(1);
    let threads: String = env_or("REPLAY_BENCH_THREADS", "0".to_string());
    let messages = 2 * samples;
    let dir = common::root().join("target/bench-replay");
    std::fs::create_dir_all(&dir).expect("create target/bench-replay");
    println!("replay_throughput: {messages} input messages per bag, {rounds} rounds, --threads {threads}");
    for (name, hold, target) in [("manoeuvre", 1, None), ("cruise", 100, Some(2e6))] {
        let bag = dir.join(format!("{name}_{messages}"));
        ensure_bag(&bag, samples, messages, hold);
        let out = dir.join(format!("{name}_{messages}_lift"));
        let cache = dir.join("xdg-cache");
        let _ = std::fs::remove_dir_all(&cache);
        let (cold_whole, cold_build, _) = replay(&bag, &out, &threads, &cache);
        let (mut whole, mut build, mut rest, mut read) = (vec![], vec![], vec![], vec![]);
        for _ in 0..rounds {
            let (w, b, r) = replay(&bag, &out, &threads, &cache);
            whole.push(w);
            build.push(b);
            rest.push(r);
            read.push(rosbags_read(&bag, messages));
        }
        let (w, b, r, rb) = (median(whole.clone()), median(build), median(rest), median(read.clone()));
        let spread = |v: &[f64]| {
            let (lo, hi) = v.iter().fold((f64::MAX, f64::MIN), |a, &x| (a.0.min(x), a.1.max(x)));
            format!("{lo:.3}..{hi:.3}")
        };
        println!("{name} (speed changes every {hold} sample(s)):");
        println!("  cold (no cached table): whole process {cold_whole:.3} s, of which model build {cold_build:.3} s");
        println!(
            "  flipper_lift replay, warm, whole process: {w:7.3} s ({} s)  {:>10.0} input messages/s",
            spread(&whole),
            messages as f64 / w
        );
        println!("    of which model build {b:.3} s, reading, replay and writing {r:.3} s");
        println!(
            "  rosbags read + deserialise only:         {rb:7.3} s ({} s)  {:>10.0} messages/s",
            spread(&read),
            messages as f64 / rb
        );
        let ratio = rb / w;
        println!("  speed-up of the whole replay over the read alone: {ratio:.2}x (target >= 5x)");
        if ratio < 5.0 {
            println!("  TARGET MISSED (speed-up)");
        }
        if let Some(t) = target {
            if (messages as f64 / w) < t {
                println!("  TARGET MISSED (>= {:.0} M input messages/s)", t / 1e6);
            }
        }
    }
}

/// One whole replay (release binary, process start and model build or cache read
/// included), its model cache under `cache`: wall s, and
/// the model build and the rest as the replay's summary gives them.
fn replay(bag: &Path, out: &Path, threads: &str, cache: &Path) -> (f64, f64, f64) {
    // the previous round's output goes first, untimed: replacing an old output (unlinking
    // 240 MB, ~0.04 s here) is not part of replaying, and rosbags is not charged for it either
    let _ = std::fs::remove_dir_all(out);
    let t = Instant::now();
    let r = Command::new(common::bin())
        .env("XDG_CACHE_HOME", cache)
        .arg("replay")
        .arg(bag)
        .arg("-o")
        .arg(out)
        .args(["--force", "--threads", threads])
        .output()
        .expect("run flipper_lift replay");
    let wall = t.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "replay failed: {err}");
    // "took: 2.99 s (...): opening 0.00 s, model build 1.55 s, reading, replay and writing 1.45 s"
    let after = |key: &str| -> f64 {
        err.split(key)
            .nth(1)
            .and_then(|s| s.split_whitespace().next())
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("no '{key}' in the replay's summary: {err}"))
    };
    (wall, after("model build "), after("reading, replay and writing "))
}

/// rosbags reading and deserialising every message, nothing else: s, timed inside Python.
fn rosbags_read(bag: &Path, messages: usize) -> f64 {
    let py = common::python()
        .arg(common::peer_script("bag_read_only.py"))
        .arg(bag)
        .output()
        .expect("run bag_read_only.py");
    assert!(
        py.status.success(),
        "bag_read_only.py failed: {}",
        String::from_utf8_lossy(&py.stderr)
    );
    let text = String::from_utf8_lossy(&py.stdout);
    assert!(
        text.contains(&format!("\"messages\": {messages}")),
        "rosbags read a different number of messages: {text}"
    );
    text.split("\"seconds\":")
        .nth(1)
        .and_then(|s| s.trim().trim_end_matches('}').trim().parse().ok())
        .expect("bag_read_only.py output")
}

fn ensure_bag(bag: &Path, samples: usize, messages: usize, hold: usize) {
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
        .args(["--speed-hold", &hold.to_string()])
        .output()
        .expect("run bag_write.py");
    assert!(
        r.status.success(),
        "bag_write.py failed: {}",
        String::from_utf8_lossy(&r.stderr)
    );
}
