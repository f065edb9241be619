//! Start-up and geometry-change latency of the node as an rclpy (Fast DDS) controller sees
//! it, against an rclpy echo node started the same way in the same run (issue 11, item 1).
//!
//! Each run: an rclpy controller (tests/peers/startup_peer.py) is started on a fresh domain
//! and is already publishing flow_speed and angle_of_attack (every 2 ms, reliable) when the
//! subject process is spawned; the bench times spawn → the subject's ready line and spawn →
//! the first lift_prediction the controller receives (CLOCK_MONOTONIC on both sides). The
//! subjects, interleaved run by run so that machine load hits them alike:
//!   echo        an rclpy node republishing angle_of_attack as a LiftPrediction (baseline)
//!   node-cold   flipper_lift with its model cache empty (the table is built)
//!   node-warm   flipper_lift with the cache the cold run of the same run wrote
//!   node-nocache  flipper_lift with model_cache.enabled false (no table to read: the node
//!               predicts by the direct computation until its table is built)
//!   node-wait   model_cache.enabled false and model_cache.direct_while_building false: the
//!               node comes up only with its table (the start-up before the direct phase)
//! and, once per run on the warm, the uncached and the waiting node, a geometry change:
//! `set_parameters wing.semi_span` to a span not used before (a cache miss) from a second
//! rclpy process, timed from the request going out to its answer and to the first
//! prediction of the new model, and from the node's log line saying it received the request
//! ("building model generation", read from its stderr) to that prediction: the node's own
//! part, without the fresh rclpy process's service discovery (which now and then delays the
//! request itself by up to a second, and the answer by 3 s); on the warm node then back to
//! the start-up span (a cache hit), timed the same way.
//!
//! DDS multicasts on every interface: runs only in a loopback-only network namespace.
//!   cargo bench --no-run --offline --bench startup        (outside: build)
//!   FLIPPER_LIFT_PEERS=/work/main/.peers ../shared/bin/isolated \
//!     cargo bench --offline --bench startup -- --runs 9
//! (`cargo test --offline --bench startup -- --runs 9` runs it on the test profile's
//! binaries, opt-level 2, sharing the test build.)
//! `--runs N` (default 9), `--only a,b` to run some subjects only, `--controller-age S`
//! (default 0.5): seconds from the controller's "started" line to the spawn. The age decides
//! the DDS discovery path: while Fast DDS still sends its initial announcements (about the
//! first 0.5 s) the node often hears one before its own first announcement and discovery
//! takes ~0.1 s; with an older controller it takes ~1.1 s (see the README's start-up notes).

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{ChildStdout, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

#[path = "../tests/common/mod.rs"]
mod common;

/// CLOCK_MONOTONIC in ns (Python's time.monotonic_ns reads the same clock).
fn mono_ns() -> i64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the timespec it is given and nothing else.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec * 1_000_000_000 + ts.tv_nsec
}

/// Every line of `r` with the monotonic time it was read.
fn lines<R: std::io::Read + Send + 'static>(r: R) -> Receiver<(i64, String)> {
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        for l in BufReader::new(r).lines() {
            let Ok(l) = l else { break };
            if tx.send((mono_ns(), l)).is_err() {
                break;
            }
        }
    });
    rx
}

/// The next line of `rx` containing `pat` within `timeout`, with its read time.
fn wait_for(rx: &Receiver<(i64, String)>, pat: &str, timeout: Duration) -> Option<(i64, String)> {
    let end = mono_ns() + timeout.as_nanos() as i64;
    loop {
        let left = end - mono_ns();
        if left <= 0 {
            return None;
        }
        match rx.recv_timeout(Duration::from_nanos(left as u64)) {
            Ok((t, l)) if l.contains(pat) => return Some((t, l)),
            Ok(_) => {}
            Err(_) => return None,
        }
    }
}

/// The `"t": N` of a JSON line of the peer.
fn json_t(line: &str) -> i64 {
    let v: serde_json::Value = serde_json::from_str(line).expect("peer JSON line");
    v["t"].as_i64().expect("t")
}

fn peer(domain: u16, args: &[&str]) -> (common::Proc, Receiver<(i64, String)>) {
    let mut c = common::python();
    c.arg(common::peer_script("startup_peer.py"))
        .args(args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::null());
    let mut child = c.spawn().expect("start the rclpy peer");
    let out: ChildStdout = child.stdout.take().expect("stdout");
    (common::Proc(child), lines(out))
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Subject {
    Echo,
    NodeCold,
    NodeWarm,
    NodeNoCache,
    NodeWait,
}

impl Subject {
    fn name(self) -> &'static str {
        match self {
            Subject::Echo => "echo",
            Subject::NodeCold => "node-cold",
            Subject::NodeWarm => "node-warm",
            Subject::NodeNoCache => "node-nocache",
            Subject::NodeWait => "node-wait",
        }
    }
}

#[derive(Default)]
struct Stats {
    ready: Vec<f64>,
    first: Vec<f64>,
    set_answer: Vec<f64>,
    set_first: Vec<f64>,
    set_node: Vec<f64>,
    hit_answer: Vec<f64>,
    hit_first: Vec<f64>,
}

fn summary(v: &[f64]) -> String {
    if v.is_empty() {
        return "-".into();
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    format!(
        "median {:.3} s  min {:.3}  max {:.3}  all [{}]",
        s[s.len() / 2],
        s[0],
        s[s.len() - 1],
        v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(" ")
    )
}

/// One start-up of `subject` in front of a running controller on `domain`.
fn run_once(subject: Subject, domain: u16, cache: &Path, age: Duration, stats: &mut Stats) {
    let (_ctl, ctl) = peer(domain, &["controller", "60"]);
    wait_for(&ctl, "\"started\"", Duration::from_secs(30)).expect("controller started");
    // already publishing, its participant announced
    std::thread::sleep(age);
    let t0 = mono_ns();
    let (subject_proc, ready_rx, ready_pat) = match subject {
        Subject::Echo => {
            let (p, rx) = peer(domain, &["echo"]);
            (p, rx, "\"ready\"")
        }
        _ => {
            let enabled = !matches!(subject, Subject::NodeNoCache | Subject::NodeWait);
            let direct = subject != Subject::NodeWait;
            let mut c = Command::new(env!("CARGO_BIN_EXE_flipper_lift"));
            c.args(["node", "--ros-args", "-p", "inputs.timeout:=100.0"])
                .args(["-p", &format!("model_cache.enabled:={enabled}")])
                .args(["-p", &format!("model_cache.dir:={}", cache.display())])
                .args(["-p", &format!("model_cache.direct_while_building:={direct}")])
                .env("ROS_DOMAIN_ID", domain.to_string())
                .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
                .env_remove("RCUTILS_CONSOLE_OUTPUT_FORMAT")
                .stdout(Stdio::null())
                .stderr(Stdio::piped());
            let mut child = c.spawn().expect("start the node");
            let err = child.stderr.take().expect("stderr");
            (common::Proc(child), lines(err), " ready on domain")
        }
    };
    let first = wait_for(&ctl, "\"first\"", Duration::from_secs(30)).expect("first prediction");
    let model_line = (subject != Subject::Echo)
        .then(|| wait_for(&ready_rx, "model ready in", Duration::from_secs(5)).expect("model line"));
    let ready = wait_for(&ready_rx, ready_pat, Duration::from_secs(5)).expect("ready line");
    let ready_t = if subject == Subject::Echo {
        json_t(&ready.1)
    } else {
        ready.0
    };
    stats.ready.push((ready_t - t0) as f64 * 1e-9);
    stats.first.push((json_t(&first.1) - t0) as f64 * 1e-9);
    // a node that came up without its table: wait for it (so that the cold run writes the
    // cache the warm run reads, and the switch to the table, a change of C_L in the 6th
    // digit, is not taken for the geometry change's first prediction below)
    let direct = !matches!(subject, Subject::Echo | Subject::NodeWait);
    if direct && !model_line.is_some_and(|l| l.1.contains("read from the model cache")) {
        wait_for(&ready_rx, "speed table ready", Duration::from_secs(60)).expect("table line");
    }

    if matches!(subject, Subject::NodeWarm | Subject::NodeNoCache | Subject::NodeWait) {
        // a span not used before: a cache miss, a fresh build
        let (a, f, n) = geometry_change(domain, &ctl, &ready_rx, 3.6 + 0.001 * domain as f64, direct);
        stats.set_answer.push(a);
        stats.set_first.push(f);
        stats.set_node.push(n);
        if subject == Subject::NodeWarm {
            // back to the start-up geometry (3.6 m, params/humpback_flipper.yaml): a cache hit
            let (a, f, _) = geometry_change(domain, &ctl, &ready_rx, 3.6, false);
            stats.hit_answer.push(a);
            stats.hit_first.push(f);
        }
    }
    drop(subject_proc);
}

/// Sets `wing.semi_span` from a fresh rclpy process: seconds from the request going out to
/// its answer and to the controller's first prediction of the new model, and from the
/// node's "building model generation" line (`node`: its stderr) to that prediction; with
/// `table_after`, then waits for the node's switch to the new geometry's table.
fn geometry_change(
    domain: u16,
    ctl: &Receiver<(i64, String)>,
    node: &Receiver<(i64, String)>,
    span: f64,
    table_after: bool,
) -> (f64, f64, f64) {
    let (_set, set) = peer(domain, &["setparam", "wing.semi_span", &format!("{span}")]);
    let sent = wait_for(&set, "set_sent", Duration::from_secs(30)).expect("set_sent");
    let answer = wait_for(&set, "set_result", Duration::from_secs(60)).expect("set_result");
    assert!(answer.1.contains("\"ok\": true"), "set refused: {}", answer.1);
    // the controller prints kind=pred at every change of C_L at its fixed inputs (the first
    // at its first prediction): the first one after the request is the new model's
    let t_sent = json_t(&sent.1);
    let changed = std::iter::from_fn(|| wait_for(ctl, "\"pred\"", Duration::from_secs(30)))
        .find(|(_, l)| json_t(l) > t_sent)
        .expect("prediction of the new model");
    let received = wait_for(node, "building model generation", Duration::from_secs(5)).expect("request line");
    if table_after {
        wait_for(node, "speed table ready", Duration::from_secs(60)).expect("table line");
    }
    (
        (json_t(&answer.1) - t_sent) as f64 * 1e-9,
        (json_t(&changed.1) - t_sent) as f64 * 1e-9,
        (json_t(&changed.1) - received.0) as f64 * 1e-9,
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if !common::is_isolated() {
        eprintln!(
            "startup: refusing to run: DDS multicasts on every interface and this network namespace has more \
             than loopback. Run it as\n  ../shared/bin/isolated cargo bench --offline --bench startup"
        );
        std::process::exit(2);
    }
    let runs: usize = args
        .iter()
        .position(|a| a == "--runs")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(9);
    let age = Duration::from_secs_f64(
        args.iter()
            .position(|a| a == "--controller-age")
            .and_then(|i| args.get(i + 1))
            .and_then(|s| s.parse().ok())
            .unwrap_or(0.5),
    );
    let mut subjects = vec![
        Subject::Echo,
        Subject::NodeNoCache,
        Subject::NodeWait,
        Subject::NodeCold,
        Subject::NodeWarm,
    ];
    if let Some(only) = args.iter().position(|a| a == "--only").and_then(|i| args.get(i + 1)) {
        subjects.retain(|s| only.split(',').any(|o| o == s.name()));
    }
    let cache = common::temp_dir("startup-cache");
    println!(
        "startup: {runs} runs of {:?}; the controller {:.1} s old at each spawn; cache {}",
        subjects.iter().map(|s| s.name()).collect::<Vec<_>>(),
        age.as_secs_f64(),
        cache.display()
    );
    let mut stats: Vec<Stats> = subjects.iter().map(|_| Stats::default()).collect();
    let mut domain = 100u16;
    if subjects.contains(&Subject::NodeWarm) && !subjects.contains(&Subject::NodeCold) {
        // without a cold run before it the first warm start would build the table: one
        // uncounted start fills the cache
        let _ = std::fs::remove_dir_all(&cache);
        run_once(Subject::NodeCold, domain, &cache, age, &mut Stats::default());
        println!("warm-up start (fills the cache, not counted) done");
    }
    for run in 0..runs {
        for (k, &s) in subjects.iter().enumerate() {
            if s == Subject::NodeCold {
                let _ = std::fs::remove_dir_all(&cache);
            }
            domain += 1;
            run_once(s, domain, &cache, age, &mut stats[k]);
            println!(
                "run {run} {:<13} ready {:.3} s  first prediction {:.3} s",
                s.name(),
                stats[k].ready.last().copied().unwrap_or(f64::NAN),
                stats[k].first.last().copied().unwrap_or(f64::NAN)
            );
        }
    }
    println!();
    for (s, st) in subjects.iter().zip(&stats) {
        println!("{:<13} spawn -> ready line:        {}", s.name(), summary(&st.ready));
        println!("{:<13} spawn -> first prediction:  {}", s.name(), summary(&st.first));
        if !st.set_answer.is_empty() {
            println!(
                "{:<13} set_parameters -> answer:   {}",
                s.name(),
                summary(&st.set_answer)
            );
            println!(
                "{:<13} set_parameters -> new model's first prediction: {}",
                s.name(),
                summary(&st.set_first)
            );
            println!(
                "{:<13} request at the node -> new model's first prediction: {}",
                s.name(),
                summary(&st.set_node)
            );
        }
        if !st.hit_answer.is_empty() {
            let n = s.name();
            println!("{n:<13} back to a cached geometry: answer {}", summary(&st.hit_answer));
            println!(
                "{n:<13} back to a cached geometry: first prediction {}",
                summary(&st.hit_first)
            );
        }
    }
}
