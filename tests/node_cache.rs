//! The node with the model cache (issue 11): a corrupt table file is rebuilt with one
//! warning in the log and rewritten (the next start reads it); `model_cache.enabled false`
//! writes nothing, neither in `model_cache.dir` nor in the XDG location; a SIGTERM during the
//! first build (or while the table builds after a cold start) is a clean exit. Every cache is a fresh directory under target/test-tmp.
//! Runs in the loopback-only namespace.

mod node_common;

use node_common::common;
use node_common::*;
use std::time::Duration;

const S: Duration = Duration::from_secs(1);
const BASE: u16 = 225;

fn files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    std::fs::read_dir(dir)
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default()
}

/// Starts the node with the cache in `dir` (XDG_CACHE_HOME at `xdg`), waits for its ready
/// line and for its speed table (read from the cache, or built after the start: the node
/// serves the direct computation meanwhile), stops it and returns its log.
fn start_and_stop(domain: u16, dir: &std::path::Path, xdg: &std::path::Path, enabled: bool) -> String {
    let d = format!("model_cache.dir:={}", dir.display());
    let e = format!("model_cache.enabled:={enabled}");
    let x = xdg.display().to_string();
    let mut args = vec!["node", "--ros-args", "-p", &e];
    // an empty dir: the parameter's default (the XDG location)
    if !dir.as_os_str().is_empty() {
        args.extend(["-p", &d]);
    }
    let mut n = NodeProc::start_env(domain, &args, &[("XDG_CACHE_HOME", x.as_str())]);
    assert!(wait_for_log(&n, "ready on domain", 60 * S), "{}", n.log_text());
    if !n.log_text().contains("speed table read from the model cache") {
        assert!(wait_for_log(&n, "speed table ready", 60 * S), "{}", n.log_text());
    }
    assert!(
        n.signal_and_wait("TERM", 10 * S).is_some_and(|s| s.success()),
        "{}",
        n.log_text()
    );
    n.log_text()
}

#[test]
fn a_corrupt_cache_file_is_rebuilt_with_one_warning() {
    common::assert_isolated();
    let domain = common::unique_domain_id(BASE);
    let root = common::temp_dir("node-cache");
    let (dir, xdg) = (root.join("cache"), root.join("xdg"));
    let log = start_and_stop(domain, &dir, &xdg, true);
    assert!(
        log.contains("speed table built and written to the model cache"),
        "{log}"
    );
    let f = files(&dir);
    assert_eq!(f.len(), 1, "{f:?}");
    let mut bytes = std::fs::read(&f[0]).unwrap();
    let i = bytes.len() - 100;
    bytes[i] ^= 0x10;
    std::fs::write(&f[0], &bytes).unwrap();

    let log = start_and_stop(domain, &dir, &xdg, true);
    let warnings: Vec<&str> = log.lines().filter(|l| l.starts_with("[WARN]")).collect();
    assert_eq!(warnings.len(), 1, "{log}");
    assert!(
        warnings[0].contains("checksum") && warnings[0].contains("rebuilt"),
        "{log}"
    );

    let log = start_and_stop(domain, &dir, &xdg, true);
    assert!(log.contains("speed table read from the model cache"), "{log}");
    assert!(!log.contains("[WARN]"), "{log}");
    assert!(files(&xdg).is_empty(), "an explicit model_cache.dir leaves XDG alone");
}

#[test]
fn cache_off_writes_nothing() {
    common::assert_isolated();
    let domain = common::unique_domain_id(BASE);
    let root = common::temp_dir("node-cache-off");
    let (dir, xdg) = (root.join("cache"), root.join("xdg"));
    let log = start_and_stop(domain, &dir, &xdg, false);
    assert!(log.contains("model cache off"), "{log}");
    assert!(!dir.exists() && !xdg.exists(), "{:?} {:?}", files(&dir), files(&xdg));
    // and the XDG default when on: $XDG_CACHE_HOME/flipper_lift
    let log = start_and_stop(domain, std::path::Path::new(""), &xdg, true);
    assert!(log.contains("written to the model cache"), "{log}");
    assert_eq!(files(&xdg.join("flipper_lift")).len(), 1, "{log}");
}

#[test]
fn sigterm_during_the_first_build_is_a_clean_exit() {
    // the participant and the signal handlers exist before the model. A geometry whose
    // lifting line alone takes about a second (2048 modes, 8000 stations; the default's
    // takes tens of milliseconds): a SIGTERM then ends the node at once, cleanly
    common::assert_isolated();
    let domain = common::unique_domain_id(BASE);
    let mut n = NodeProc::start_serving(
        domain,
        &[
            "node",
            "--ros-args",
            "-p",
            "model_cache.enabled:=false",
            "-p",
            "numerics.modes:=2048",
            "-p",
            "numerics.stations:=8000",
            "-p",
            "numerics.build_budget:=0.0",
        ],
        &[],
    );
    assert!(wait_for_log(&n, "parameters from", 30 * S), "{}", n.log_text());
    std::thread::sleep(Duration::from_millis(150));
    let status = n.signal_and_wait("TERM", 10 * S);
    let log = n.log_text();
    assert!(status.is_some_and(|s| s.success()), "{status:?}: {log}");
    assert!(
        log.contains("SIGTERM: shutting down before the model was ready"),
        "{log}"
    );
    // it did not wait for the build to finish
    assert!(
        !log.contains("model ready") && !log.contains("ready on domain"),
        "{log}"
    );
}

#[test]
fn a_cold_start_serves_at_once_and_sigterm_while_the_table_builds_is_a_clean_exit() {
    // cache off: the model without its table is ready in tens of milliseconds and the node
    // comes up; its table (0.5 s idle, more under load) is built below it. A SIGTERM then
    // ends the node at once, without waiting for the table.
    common::assert_isolated();
    let domain = common::unique_domain_id(BASE);
    let mut n = NodeProc::start_serving(domain, &["node", "--ros-args", "-p", "model_cache.enabled:=false"], &[]);
    assert!(wait_for_log(&n, "ready on domain", 30 * S), "{}", n.log_text());
    let status = n.signal_and_wait("TERM", 10 * S);
    let log = n.log_text();
    assert!(status.is_some_and(|s| s.success()), "{status:?}: {log}");
    assert!(
        log.contains("model ready in") && log.contains("predictions by the direct computation"),
        "{log}"
    );
    assert!(log.contains("SIGTERM: shutting down"), "{log}");
    assert!(!log.contains("speed table ready"), "{log}");

    // model_cache.direct_while_building false: the node comes up with its table
    let mut n = NodeProc::start_serving(
        domain,
        &[
            "node",
            "--ros-args",
            "-p",
            "model_cache.enabled:=false",
            "-p",
            "model_cache.direct_while_building:=false",
        ],
        &[],
    );
    assert!(wait_for_log(&n, "ready on domain", 60 * S), "{}", n.log_text());
    let log = n.log_text();
    let ready = log.find("model ready in").expect("model ready line");
    assert!(
        log[ready..].starts_with("model ready in")
            && log[ready..log.find("ready on domain").unwrap()].contains("speed table built"),
        "{log}"
    );
    assert!(
        !log.contains("direct computation") && !log.contains("speed table ready"),
        "{log}"
    );
    assert!(n.signal_and_wait("TERM", 10 * S).is_some_and(|s| s.success()), "{log}");
}
