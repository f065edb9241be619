//! Support shared by the replay tests (included with `#[path]`; as a test target of its
//! own it holds no tests): bags written and read by the third-party `rosbags` package, the
//! replay command, and the predictions the library gives for the same samples.
#![allow(dead_code)]

#[path = "common/mod.rs"]
mod common;

pub use common::*;

use flipper_lift::cycle::{CycleConfig, Input};
use flipper_lift::model::Model;
use flipper_lift::msgs::LiftPrediction;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Writes a bag with `tests/peers/bag_write.py` (rosbags) at `dir/name`.
pub fn write_bag(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut all = vec![out.as_os_str()];
    all.extend(args.iter().map(std::ffi::OsStr::new));
    peer_ok("bag_write.py", &all);
    out
}

/// Runs the Python peer `tests/peers/SCRIPT ARGS` and asserts success: its output.
pub fn peer_ok(script: &str, args: &[&std::ffi::OsStr]) -> Output {
    let r = python()
        .arg(peer_script(script))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("run {script}: {e}"));
    assert!(
        r.status.success(),
        "{script} {args:?} failed: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    r
}

/// One prediction as rosbags read it back.
#[derive(Debug, Clone)]
pub struct ReadPrediction {
    pub topic: String,
    pub log_time: i64,
    pub msg: LiftPrediction,
}

/// A bag as `tests/peers/bag_read.py` (rosbags) printed it.
#[derive(Debug, Default)]
pub struct ReadBag {
    /// (topic, type, count) per connection.
    pub topics: Vec<(String, String, u64)>,
    /// (topic, log time, value) of every Float64 message.
    pub floats: Vec<(String, i64, f64)>,
    pub predictions: Vec<ReadPrediction>,
}

impl ReadBag {
    /// The input samples (speed topic, angle topic) in log-time order, for the cycle.
    pub fn samples(&self, speed: &str, aoa: &str) -> Vec<(Input, f64, i64)> {
        self.floats
            .iter()
            .filter_map(|(t, time, v)| {
                if t == speed {
                    Some((Input::FlowSpeed, *v, *time))
                } else if t == aoa {
                    Some((Input::AngleOfAttack, *v, *time))
                } else {
                    None
                }
            })
            .collect()
    }
}

/// Reads a bag with rosbags (types from the bag's own embedded definitions).
pub fn read_bag(path: &Path) -> ReadBag {
    let r = peer_ok("bag_read.py", &[path.as_os_str()]);
    parse_read_bag(&String::from_utf8_lossy(&r.stdout))
}

/// Parses the lines bag_read.py (and replay_player.py) print.
pub fn parse_read_bag(text: &str) -> ReadBag {
    let mut b = ReadBag::default();
    for line in text.lines() {
        let f: Vec<&str> = line.split('\t').collect();
        let num = |i: usize| -> f64 { f[i].parse().unwrap_or_else(|_| panic!("{line}")) };
        match f[0] {
            "T" => b.topics.push((f[1].into(), f[2].into(), f[3].parse().unwrap())),
            "F" => b.floats.push((f[1].into(), f[2].parse().unwrap(), num(3))),
            "P" => {
                assert_eq!(f.len(), 21, "{line}");
                let msg = LiftPrediction {
                    header: flipper_lift::msgs::Header {
                        stamp: flipper_lift::msgs::Time {
                            sec: f[3].parse().unwrap(),
                            nanosec: f[4].parse().unwrap(),
                        },
                        frame_id: f[5].into(),
                    },
                    flow_speed: num(6),
                    angle_of_attack: num(7),
                    lift: num(8),
                    lift_coefficient: num(9),
                    stall_fraction: num(10),
                    stall_margin: num(11),
                    onset_margin: num(12),
                    lift_slope: num(13),
                    validity_number: num(14),
                    drag: num(15),
                    drag_coefficient: num(16),
                    root_bending_moment: num(17),
                    span_center_of_pressure: num(18),
                    status: f[19].parse().unwrap(),
                    status_text: f[20].into(),
                };
                b.predictions.push(ReadPrediction {
                    topic: f[1].into(),
                    log_time: f[2].parse().unwrap(),
                    msg,
                });
            }
            other => panic!("bag_read.py printed {other:?}: {line}"),
        }
    }
    b
}

/// Runs `flipper_lift replay ARGS`.
pub fn replay(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(bin())
        .arg("replay")
        .args(args)
        // the model cache under target/, never the user's home
        .env("XDG_CACHE_HOME", test_cache_home())
        .output()
        .expect("run flipper_lift replay")
}

/// Runs `flipper_lift replay` and asserts success.
pub fn replay_ok(args: &[&std::ffi::OsStr]) -> Output {
    let r = replay(args);
    assert!(
        r.status.success(),
        "replay {args:?} failed: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    r
}

/// The model and cycle configuration the replay uses for these `--set`s (default params file).
pub fn model_and_config(sets: &[&str]) -> (Model, CycleConfig) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (mp, cc) = flipper_lift::replay::load_config(None, &sets).expect("config");
    (Model::new(&mp).expect("model"), cc)
}

fn close(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// Asserts two prediction streams are the same, prediction by prediction: time, header,
/// status, every number (live node against offline replay: two shells of one cycle).
pub fn assert_same_messages(got: &[ReadPrediction], want: &[(i64, LiftPrediction)]) {
    assert_eq!(got.len(), want.len(), "number of predictions");
    for (i, (g, (t, w))) in got.iter().zip(want).enumerate() {
        let ctx = format!("prediction {i} at {t} ns: got {g:?}, want {w:?}");
        assert_eq!(g.log_time, *t, "log time, {ctx}");
        assert_eq!(g.msg.header, w.header, "header, {ctx}");
        assert_eq!(g.msg.status, w.status, "status, {ctx}");
        assert_eq!(g.msg.status_text, w.status_text, "status text, {ctx}");
        for ((name, a), (_, b)) in g.msg.numbers().into_iter().zip(w.numbers()) {
            assert!(close(a, b), "{name}: {a} vs {b}, {ctx}");
        }
    }
}

/// One prediction the documented cycle rules (README, `cycle.rs` header) require.
#[derive(Debug, Clone)]
pub struct Expected {
    /// When it is made (the bag's log time of the output message), ns.
    pub log_time: i64,
    /// `header.stamp`: the arrival of the newest sample used, ns.
    pub stamp: i64,
    pub status: u8,
    /// Which inputs are stale (flow speed, angle of attack).
    pub stale: (bool, bool),
    /// `Model::evaluate` at the held inputs; `None` for an INVALID_INPUT prediction.
    pub model: Option<flipper_lift::model::Prediction>,
}

/// The predictions a sample sequence must give, written from the rules, not from
/// `flipper_lift::cycle` or `replay::driver` (the code under test):
/// - a valid sample is held with its arrival time; an invalid one (NaN, ±inf, U ≤ 0,
///   |α| ≥ 90°) is not held, gives an INVALID_INPUT prediction stamped at its arrival at
///   once, and every prediction is INVALID_INPUT (stamped at the newer of its arrival and
///   the newest held sample) until a valid sample of that input arrives;
/// - `on_input`: a prediction after every valid sample once both inputs are held;
///   `timer`: ticks at t0 + round(k·1e9/rate) (t0 the first sample's time) before each
///   sample and up to and including the last sample's time;
/// - status: invalid > stale (age > timeout) > below speed floor > |α| > 30° or U above
///   max speed > ok; numbers from `Model::evaluate` at the held samples.
pub fn reference_predictions(model: &Model, config: &CycleConfig, samples: &[(Input, f64, i64)]) -> Vec<Expected> {
    use flipper_lift::cycle::CycleMode;
    const U: usize = 0;
    const A: usize = 1;
    let valid = |k: usize, v: f64| {
        v.is_finite()
            && if k == U {
                v > 0.0
            } else {
                v.abs() < std::f64::consts::FRAC_PI_2
            }
    };
    let timeout_ns = (config.timeout * 1e9) as i64;
    let mut held: [Option<(f64, i64)>; 2] = [None; 2];
    let mut invalid: [Option<i64>; 2] = [None; 2];
    let invalid_at = |log_time: i64, stamp: i64| Expected {
        log_time,
        stamp,
        status: LiftPrediction::STATUS_INVALID_INPUT,
        stale: (false, false),
        model: None,
    };
    let predict = |held: &[Option<(f64, i64)>; 2], invalid: &[Option<i64>; 2], now: i64| -> Option<Expected> {
        let newest = held.iter().flatten().map(|h| h.1).max().unwrap_or(i64::MIN);
        if let Some(t) = invalid.iter().flatten().next() {
            return Some(invalid_at(now, (*t).max(newest)));
        }
        let ((u, tu), (a, ta)) = (held[U]?, held[A]?);
        let e = model.evaluate(u, a).expect("held samples are valid");
        let stale = (now - tu > timeout_ns, now - ta > timeout_ns);
        let status = if stale.0 || stale.1 {
            LiftPrediction::STATUS_STALE_INPUT
        } else if e.flags.below_speed_floor {
            LiftPrediction::STATUS_SPEED_BELOW_FLOOR
        } else if e.flags.outside_angle_range || e.flags.above_max_speed {
            LiftPrediction::STATUS_OUTSIDE_VALIDATED_RANGE
        } else {
            LiftPrediction::STATUS_OK
        };
        Some(Expected {
            log_time: now,
            stamp: tu.max(ta),
            status,
            stale,
            model: Some(e),
        })
    };
    let rate = match config.mode {
        CycleMode::Timer { rate_hz } => Some(rate_hz),
        CycleMode::OnInput => None,
    };
    let t0 = samples.first().map(|s| s.2).unwrap_or(0);
    let tick = |k: u64, r: f64| t0 + (k as f64 * 1e9 / r).round() as i64;
    let mut k = 0u64;
    let mut out = Vec::new();
    for &(input, v, t) in samples {
        if let Some(r) = rate {
            while tick(k, r) < t {
                out.extend(predict(&held, &invalid, tick(k, r)));
                k += 1;
            }
        }
        let i = if input == Input::FlowSpeed { U } else { A };
        if valid(i, v) {
            held[i] = Some((v, t));
            invalid[i] = None;
            if rate.is_none() {
                out.extend(predict(&held, &invalid, t));
            }
        } else {
            invalid[i] = Some(t);
            out.push(invalid_at(t, t));
        }
    }
    if let (Some(r), Some(last)) = (rate, samples.last()) {
        while tick(k, r) <= last.2 {
            out.extend(predict(&held, &invalid, tick(k, r)));
            k += 1;
        }
    }
    out
}

/// Asserts that `got` (read back by rosbags) is `want` (the rules over the same samples),
/// prediction by prediction: time, stamp, frame, status and its text, every number.
pub fn assert_same_predictions(got: &[ReadPrediction], want: &[Expected], frame_id: &str) {
    assert_eq!(got.len(), want.len(), "number of predictions");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let ctx = format!("prediction {i}: got {g:?}, want {w:?}");
        assert_eq!(g.log_time, w.log_time, "log time, {ctx}");
        assert_eq!(g.msg.header.stamp.to_nanos(), w.stamp, "stamp, {ctx}");
        assert_eq!(g.msg.header.frame_id, frame_id, "frame, {ctx}");
        assert_eq!(g.msg.status, w.status, "status, {ctx}");
        let text = &g.msg.status_text;
        match w.status {
            LiftPrediction::STATUS_OK => assert_eq!(text, "ok", "{ctx}"),
            LiftPrediction::STATUS_STALE_INPUT => {
                assert!(text.starts_with("stale input: "), "{ctx}");
                assert_eq!(text.contains("flow_speed"), w.stale.0, "{ctx}");
                assert_eq!(text.contains("angle_of_attack"), w.stale.1, "{ctx}");
            }
            LiftPrediction::STATUS_INVALID_INPUT => assert!(text.starts_with("invalid input: "), "{ctx}"),
            _ => assert!(!text.is_empty(), "{ctx}"),
        }
        match &w.model {
            // rosbags reads the float64 fields back bit for bit
            Some(e) => assert_numbers_match(&g.msg, e, 1e-12, &ctx),
            None => assert!(
                g.msg.numbers().iter().all(|(_, x)| *x == 0.0),
                "numbers of an invalid input, {ctx}"
            ),
        }
    }
}

/// Asserts that each prediction with numbers equals `Model::evaluate` at its own (U, α).
pub fn assert_matches_model(model: &Model, got: &[ReadPrediction]) {
    let mut checked = 0;
    for g in got {
        if g.msg.status == LiftPrediction::STATUS_INVALID_INPUT {
            continue;
        }
        let p = model
            .evaluate(g.msg.flow_speed, g.msg.angle_of_attack)
            .expect("evaluate");
        assert_numbers_match(&g.msg, &p, 1e-12, &format!("{g:?}"));
        checked += 1;
    }
    assert!(checked > 0, "no prediction with numbers to check");
}

/// Entries of `dir` whose name starts with `prefix` (to find partial outputs).
pub fn entries_starting_with(dir: &Path, prefix: &str) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with(prefix))
                .collect()
        })
        .unwrap_or_default()
}

/// Writes a bare MCAP file with the mcap crate (lz4 chunks of `chunk_size` bytes, CRCs and
/// summary as the crate writes them): `messages` are (topic, log time ns, value) of
/// std_msgs/msg/Float64, in the order given (which need not be log-time order).
pub fn write_mcap(path: &Path, messages: &[(&str, u64, f64)], chunk_size: u64) {
    use flipper_lift::msgs::Float64;
    use std::collections::BTreeMap;
    let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(Some(mcap::Compression::Lz4))
        .chunk_size(Some(chunk_size))
        .create(f)
        .unwrap();
    let schema = w
        .add_schema("std_msgs/msg/Float64", "ros2msg", b"float64 data\n")
        .unwrap();
    let mut channels = BTreeMap::new();
    for (topic, t, v) in messages {
        let id = *channels
            .entry(topic.to_string())
            .or_insert_with(|| w.add_channel(schema, topic, "cdr", &BTreeMap::new()).unwrap());
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence: 0,
            log_time: *t,
            publish_time: *t,
        };
        let data = flipper_lift::replay::cdr::encode(&Float64 { data: *v }).unwrap();
        w.write_to_known_channel(&header, &data).unwrap();
    }
    w.finish().unwrap();
}

/// `n` samples per topic, speed and angle alternating 10 ms apart, changing every sample.
pub fn manoeuvre(n: usize) -> Vec<(&'static str, u64, f64)> {
    let mut m = Vec::new();
    for i in 0..n {
        let t = 1_700_000_000_000_000_000 + i as u64 * 20_000_000;
        m.push(("/flow_speed", t, 1.0 + (i % 17) as f64 * 0.15));
        m.push(("/angle_of_attack", t + 10_000_000, -0.2 + (i % 23) as f64 * 0.03));
    }
    m
}
