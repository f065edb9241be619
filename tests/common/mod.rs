//! Support shared by the integration tests: the node binary, the Python peers, DDS domains.
//!
//! Every test that speaks DDS must run inside a loopback-only network namespace
//! (`scripts/test-all.sh` and `.ci/run` do that); [`assert_isolated`] refuses otherwise.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::sync::atomic::{AtomicU16, Ordering};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The `flipper_lift` binary built for this test run.
pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_flipper_lift"))
}

/// Where `scripts/setup-peers.sh` installed the peers (`FLIPPER_LIFT_PEERS` or `./.peers`).
pub fn peers_prefix() -> PathBuf {
    std::env::var_os("FLIPPER_LIFT_PEERS")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(".peers"))
}

/// Environment variables from `<peers>/env.sh` (lines `export K=V`, `${X:+:$X}` tails
/// expanded against this process's environment).
pub fn peers_env() -> Vec<(String, String)> {
    let env_sh = peers_prefix().join("env.sh");
    let text = std::fs::read_to_string(&env_sh).unwrap_or_else(|e| {
        panic!(
            "the Python peers are not installed ({}: {e}); run scripts/setup-peers.sh first \
             (scripts/test-all.sh does)",
            env_sh.display()
        )
    });
    let mut out = Vec::new();
    for line in text.lines() {
        let Some(rest) = line.trim().strip_prefix("export ") else {
            continue;
        };
        let Some((k, v)) = rest.split_once('=') else {
            continue;
        };
        let mut v = v.to_string();
        // expand ${NAME:+:$NAME}
        while let Some(start) = v.find("${") {
            let end = start + v[start..].find('}').expect("unbalanced ${ in env.sh");
            let inner = &v[start + 2..end];
            let name = inner.split(':').next().unwrap_or("");
            let rep = match std::env::var(name) {
                Ok(x) if !x.is_empty() => format!(":{x}"),
                _ => String::new(),
            };
            v.replace_range(start..=end, &rep);
        }
        out.push((k.to_string(), v));
    }
    out
}

/// A `python` command of the peers venv with `env.sh` applied and DDS kept on loopback.
pub fn python() -> Command {
    let py = peers_prefix().join("venv/bin/python");
    assert!(
        py.exists(),
        "{} missing: run scripts/setup-peers.sh first (scripts/test-all.sh does)",
        py.display()
    );
    let mut c = Command::new(py);
    for (k, v) in peers_env() {
        c.env(k, v);
    }
    c.env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST");
    c.env("PYTHONUNBUFFERED", "1");
    // a node a Python script starts keeps its model cache in the build tree
    c.env("XDG_CACHE_HOME", test_cache_home());
    c
}

/// `XDG_CACHE_HOME` of every node the tests start: the model cache stays under target/.
pub fn test_cache_home() -> PathBuf {
    root().join("target/test-tmp/xdg-cache")
}

/// Path of a Python peer script under `tests/peers/`.
pub fn peer_script(name: &str) -> PathBuf {
    root().join("tests/peers").join(name)
}

static NEXT_DOMAIN: AtomicU16 = AtomicU16::new(0);

/// A DDS domain id not used by any other test of this test binary. Test binaries are
/// separated by `base` (give each test file its own base, e.g. 10, 30, 50, ...).
pub fn unique_domain_id(base: u16) -> u16 {
    let n = NEXT_DOMAIN.fetch_add(1, Ordering::SeqCst);
    assert!(n < 20, "more than 20 domains requested from one test binary");
    base + n
}

/// The network interfaces of this process's namespace.
fn interfaces() -> Vec<String> {
    let text = std::fs::read_to_string("/proc/net/dev").expect("read /proc/net/dev");
    text.lines()
        .skip(2)
        .filter_map(|l| l.split(':').next().map(|i| i.trim().to_string()))
        .collect()
}

/// True in a network namespace whose only interface is loopback.
pub fn is_isolated() -> bool {
    interfaces().iter().all(|i| i == "lo")
}

/// Panics unless this process is in a network namespace whose only interface is loopback:
/// DDS multicast must never reach a real network.
pub fn assert_isolated() {
    let ifaces = interfaces();
    assert!(
        ifaces.iter().all(|i| i == "lo"),
        "DDS tests must run in a loopback-only network namespace (found interfaces {ifaces:?}); \
         use scripts/test-all.sh or ../shared/bin/isolated"
    );
}

/// A child process (the node, a peer) of a bench: SIGTERM on drop, SIGKILL if it has not
/// exited 3 s later.
pub struct Proc(pub Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = Command::new("kill").arg("-TERM").arg(self.0.id().to_string()).status();
        for _ in 0..150 {
            if let Ok(Some(_)) = self.0.try_wait() {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A fresh temporary directory under the target dir (kept on failure for inspection).
pub fn temp_dir(tag: &str) -> PathBuf {
    let base = root().join("target/test-tmp");
    std::fs::create_dir_all(&base).unwrap();
    let d = base.join(format!(
        "{tag}-{}-{}",
        std::process::id(),
        NEXT_DOMAIN.load(Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// True if `p` exists.
pub fn exists(p: &Path) -> bool {
    p.exists()
}

// ---- expected values: from `Model::evaluate`, never from the code under test ----

/// Every numeric field of a published `msg`, named, beside the library's value for it from
/// `e` (`Model::evaluate` at the message's inputs): (name, published, expected).
///
/// The message is destructured without `..`: a field added to `LiftPrediction` is a compile
/// error here until its expected value is written (one line), and the count check against
/// `LiftPrediction::numbers()` catches a field added there but not here.
pub fn expected_numbers(
    msg: &flipper_lift::msgs::LiftPrediction,
    e: &flipper_lift::model::Prediction,
) -> Vec<(&'static str, f64, f64)> {
    let flipper_lift::msgs::LiftPrediction {
        header: _,
        status: _,
        status_text: _,
        flow_speed,
        angle_of_attack,
        lift,
        lift_coefficient,
        stall_fraction,
        stall_margin,
        onset_margin,
        lift_slope,
        validity_number,
        drag,
        drag_coefficient,
        root_bending_moment,
        span_center_of_pressure,
    } = msg;
    let v = vec![
        ("flow_speed", *flow_speed, e.flow_speed),
        ("angle_of_attack", *angle_of_attack, e.angle_of_attack),
        ("lift", *lift, e.lift),
        ("lift_coefficient", *lift_coefficient, e.lift_coefficient),
        ("stall_fraction", *stall_fraction, e.stall_fraction),
        ("stall_margin", *stall_margin, e.stall_margin),
        ("onset_margin", *onset_margin, e.onset_margin),
        ("lift_slope", *lift_slope, e.lift_slope),
        ("validity_number", *validity_number, e.validity_number),
        ("drag", *drag, e.drag),
        ("drag_coefficient", *drag_coefficient, e.drag_coefficient),
        ("root_bending_moment", *root_bending_moment, e.root_bending_moment),
        (
            "span_center_of_pressure",
            *span_center_of_pressure,
            e.span_center_of_pressure,
        ),
    ];
    assert_eq!(
        v.len(),
        msg.numbers().len(),
        "expected_numbers misses a numeric field of LiftPrediction"
    );
    v
}

/// Asserts every number of `msg` equals the library's `e` to `tol` relative (floor 1e-300
/// absolute, so that 0 must be 0), and that an OK status means the library raised no flag.
pub fn assert_numbers_match(
    msg: &flipper_lift::msgs::LiftPrediction,
    e: &flipper_lift::model::Prediction,
    tol: f64,
    ctx: &str,
) {
    for (name, got, want) in expected_numbers(msg, e) {
        assert!(
            got.to_bits() == want.to_bits() || (got - want).abs() <= tol * want.abs().max(1e-300),
            "{name}: published {got} vs Model::evaluate {want} ({ctx})"
        );
    }
    if msg.status == flipper_lift::msgs::LiftPrediction::STATUS_OK {
        assert!(
            e.flags.is_clear(),
            "status OK but the library flags {:?} ({ctx})",
            e.flags
        );
    }
}
