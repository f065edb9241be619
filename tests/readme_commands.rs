//! Every `flipper_lift` command the README shows in a code block (`curve`, `span`, `figures`,
//! `params`, `replay`; also spelled `cargo run --release -- ...`) runs as written and succeeds,
//! with the README's relative paths (`params/...`) and `~` pointing at a scratch home that
//! holds the recorded run the replay example names. The commands that start the node speak
//! DDS and are run by the node, workspace and example tests instead.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shell lines of the README's fenced code blocks, continuation lines joined.
fn code_lines(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    let mut pending = String::new();
    for raw in text.lines() {
        let line = raw.trim();
        if line.starts_with("```") {
            inside = !inside;
            pending.clear();
            continue;
        }
        if !inside {
            continue;
        }
        if let Some(head) = line.strip_suffix('\\') {
            pending.push_str(head);
            pending.push(' ');
            continue;
        }
        pending.push_str(line);
        out.push(std::mem::take(&mut pending));
    }
    out
}

/// The README's commands of the shells that need no DDS, as `flipper_lift ARGS` lines with
/// their comments removed.
fn readme_commands() -> Vec<String> {
    let text = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    code_lines(&text)
        .into_iter()
        .filter_map(|l| {
            let l = l.replacen("cargo run --release -- ", "flipper_lift ", 1);
            let l = match l.find(" #") {
                Some(i) => l[..i].trim().to_string(),
                None => l.trim().to_string(),
            };
            let sub = l.strip_prefix("flipper_lift ")?.split_whitespace().next()?.to_string();
            ["curve", "span", "figures", "params", "replay"]
                .contains(&sub.as_str())
                .then_some(l)
        })
        .collect()
}

fn peers_python() -> PathBuf {
    let prefix = std::env::var_os("FLIPPER_LIFT_PEERS")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(".peers"));
    let py = prefix.join("venv/bin/python");
    assert!(
        py.exists(),
        "{py:?} missing: run scripts/setup-peers.sh first (scripts/test-all.sh does)"
    );
    py
}

/// A scratch home: `params/` of this checkout, and `~/bags/dive_0412`, a recorded run written
/// by rosbags (the third-party writer), for the replay example.
fn scratch_home() -> PathBuf {
    let d = root()
        .join("target/test-tmp")
        .join(format!("readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("bags")).unwrap();
    std::os::unix::fs::symlink(root().join("params"), d.join("params")).unwrap();
    let out = Command::new(peers_python())
        .arg(root().join("tests/peers/bag_write.py"))
        .arg(d.join("bags/dive_0412"))
        .args(["--storage", "mcap", "--samples", "300"])
        .output()
        .expect("bag_write.py");
    assert!(
        out.status.success(),
        "bag_write.py: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    d
}

fn run_line(home: &Path, line: &str) -> std::process::Output {
    // `flipper_lift` is this build's binary; the line runs as the README shows it (quotes,
    // `~`, redirections), in the scratch home
    let script = format!("flipper_lift() {{ \"$FLIPPER_LIFT_BIN\" \"$@\"; }}; cd \"$HOME\" && {line}");
    Command::new("bash")
        .arg("-c")
        .arg(script)
        .env("HOME", home)
        // the node's model cache under the scratch home, whatever the caller's XDG says
        .env_remove("XDG_CACHE_HOME")
        .env("FLIPPER_LIFT_BIN", env!("CARGO_BIN_EXE_flipper_lift"))
        .env_remove("AMENT_PREFIX_PATH")
        .output()
        .expect("bash")
}

#[test]
fn the_readme_parses_into_commands() {
    let cmds = readme_commands();
    // the parse must find what the README shows: several of each kind
    for sub in ["curve", "span", "figures", "replay"] {
        assert!(
            cmds.iter().any(|c| c.starts_with(&format!("flipper_lift {sub}"))),
            "no `{sub}` command found in the README's code blocks: {cmds:#?}"
        );
    }
    assert!(cmds.len() >= 12, "only {} commands found: {cmds:#?}", cmds.len());
    // continuation lines are joined
    assert!(cmds
        .iter()
        .any(|c| c.contains("wing.planform=table") && c.contains("chord_fraction")));
}

#[test]
fn every_readme_command_runs() {
    let home = scratch_home();
    let mut failures = Vec::new();
    for line in readme_commands() {
        let out = run_line(&home, &line);
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        if !out.status.success() || err.contains("panicked") {
            failures.push(format!("{line}\n  exit {:?}\n  {err}", out.status.code()));
        }
    }
    assert!(
        failures.is_empty(),
        "README commands that fail:\n{}",
        failures.join("\n")
    );
    // what the commands say they write is there
    for f in [
        "curve.csv",
        "lift.svg",
        "span.svg",
        "hydrofoil_span.svg",
        "dive.csv",
        "bags/dive_0412_lift/metadata.yaml",
    ] {
        assert!(home.join(f).is_file(), "{f} was not written");
    }
    let _ = std::fs::remove_dir_all(&home);
}
