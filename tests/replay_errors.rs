//! Bad input to `flipper_lift replay`: each case exits non-zero with a message naming the
//! file and the problem, and leaves no output that looks finished (no OUTPUT, no partial
//! directory, no CSV). Also: a truncated MCAP never panics the reader, wherever it is cut.
//!
//! Needs the Python peers (rosbags) to write the bags. Speaks no DDS.

#[path = "replay_support.rs"]
mod support;

use std::ffi::OsStr;
use std::path::Path;
use support::*;

fn os<S: AsRef<OsStr> + ?Sized>(s: &S) -> &OsStr {
    s.as_ref()
}

/// Runs a replay expected to fail into `dir/out`; returns stderr after checking the exit
/// status and that nothing named `out*` was left in `dir`.
fn fails(dir: &Path, input: &Path, extra: &[&str]) -> String {
    let out = dir.join("out");
    let csv = dir.join("out.csv");
    let mut args = vec![os(input), os("-o"), os(&out), os("--csv"), os(&csv)];
    args.extend(extra.iter().map(os));
    let r = replay(&args);
    let err = String::from_utf8_lossy(&r.stderr).into_owned();
    assert!(!r.status.success(), "replay of {} succeeded", input.display());
    assert!(
        !err.contains("panicked"),
        "replay of {} panicked: {err}",
        input.display()
    );
    let left = entries_starting_with(dir, "out");
    assert!(left.is_empty(), "left behind: {left:?} ({err})");
    err
}

#[test]
fn a_missing_topic_lists_the_topics_present() {
    let d = temp_dir("err-topic");
    let bag = write_bag(&d, "bag", &["--samples", "20"]);
    let err = fails(&d, &bag, &["--aoa-topic", "/alpha"]);
    assert!(err.contains("'/alpha'"), "{err}");
    assert!(err.contains(&bag.display().to_string()), "{err}");
    assert!(err.contains("/flow_speed (std_msgs/msg/Float64)"), "{err}");
    assert!(err.contains("/angle_of_attack"), "{err}");
}

#[test]
fn a_topic_of_the_wrong_type_is_named_with_its_type_and_file() {
    let d = temp_dir("err-type");
    let bag = write_bag(&d, "bag", &["--samples", "20", "--aoa-type", "std_msgs/msg/String"]);
    let err = fails(&d, &bag, &[]);
    assert!(err.contains("'/angle_of_attack'"), "{err}");
    assert!(err.contains("std_msgs/msg/String"), "{err}");
    assert!(err.contains("bag.mcap"), "{err}");
    // the same in SQLite
    let bag = write_bag(
        &d,
        "bag3",
        &[
            "--storage",
            "sqlite3",
            "--samples",
            "20",
            "--aoa-type",
            "std_msgs/msg/Int32",
        ],
    );
    let err = fails(&d, &bag, &[]);
    assert!(err.contains("std_msgs/msg/Int32") && err.contains("bag3.db3"), "{err}");
}

#[test]
fn a_truncated_mcap_is_an_error_naming_the_file() {
    let d = temp_dir("err-trunc");
    let bag = write_bag(&d, "bag", &["--samples", "300"]);
    let file = bag.join("bag.mcap");
    let bytes = std::fs::read(&file).unwrap();
    // cut mid-record, in the data section
    std::fs::write(&file, &bytes[..bytes.len() * 2 / 3 + 3]).unwrap();
    let err = fails(&d, &bag, &[]);
    assert!(err.contains("bag.mcap"), "{err}");
    assert!(err.contains("MCAP"), "{err}");
    // a bare truncated file too
    let err = fails(&d, &file, &[]);
    assert!(err.contains("bag.mcap"), "{err}");
}

#[test]
fn the_mcap_reader_never_panics_on_a_cut_or_damaged_file() {
    let d = temp_dir("err-cuts");
    let bag = write_bag(&d, "bag", &["--samples", "50"]);
    let bytes = std::fs::read(bag.join("bag.mcap")).unwrap();
    let f = d.join("cut.mcap");
    let wanted = ["/flow_speed", "/angle_of_attack"];
    let step = (bytes.len() / 200).max(1);
    for cut in (0..bytes.len()).step_by(step) {
        std::fs::write(&f, &bytes[..cut]).unwrap();
        let r = std::panic::catch_unwind(|| flipper_lift::replay::bag_read::read_bag(&f, &wanted));
        let r = r.unwrap_or_else(|_| panic!("reader panicked on a file cut at {cut}"));
        let e = r.expect_err("a cut file must be an error");
        assert!(e.to_string().contains("cut.mcap"), "{e}");
    }
    for pos in (8..bytes.len() - 8).step_by(step) {
        let mut b = bytes.clone();
        b[pos] ^= 0x5a;
        std::fs::write(&f, &b).unwrap();
        let r = std::panic::catch_unwind(|| flipper_lift::replay::bag_read::read_bag(&f, &wanted));
        assert!(r.is_ok(), "reader panicked on a byte flipped at {pos}");
    }
}

#[test]
fn a_corrupt_db3_is_an_error_naming_the_file() {
    let d = temp_dir("err-db3");
    let bag = write_bag(&d, "bag", &["--storage", "sqlite3", "--samples", "300"]);
    let file = bag.join("bag.db3");
    let bytes = std::fs::read(&file).unwrap();
    let mut b = bytes.clone();
    for x in b.iter_mut().skip(100).take(4000) {
        *x = 0xee;
    }
    std::fs::write(&file, &b).unwrap();
    let err = fails(&d, &bag, &[]);
    assert!(err.contains("bag.db3"), "{err}");
    // not a database at all
    std::fs::write(&file, b"this is not SQLite").unwrap();
    let err = fails(&d, &bag, &[]);
    assert!(err.contains("bag.db3"), "{err}");
    // truncated
    std::fs::write(&file, &bytes[..bytes.len() / 2]).unwrap();
    let err = fails(&d, &bag, &[]);
    assert!(err.contains("bag.db3"), "{err}");
}

#[test]
fn unreadable_inputs_are_named() {
    let d = temp_dir("err-dir");
    // no such path
    let missing = d.join("nowhere");
    let err = fails(&d, &missing, &[]);
    assert!(err.contains("nowhere"), "{err}");
    // a directory that is not a bag
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::write(empty.join("notes.txt"), "x").unwrap();
    let err = fails(&d, &empty, &[]);
    assert!(err.contains("empty") && err.contains("no metadata.yaml"), "{err}");
    // metadata.yaml naming a file that is not there
    let bag = write_bag(&d, "bag", &["--samples", "20"]);
    std::fs::remove_file(bag.join("bag.mcap")).unwrap();
    let err = fails(&d, &bag, &[]);
    assert!(err.contains("bag.mcap") && err.contains("missing"), "{err}");
    // metadata.yaml that is not YAML
    std::fs::write(bag.join("metadata.yaml"), "rosbag2_bagfile_information: [").unwrap();
    let err = fails(&d, &bag, &[]);
    assert!(err.contains("metadata.yaml"), "{err}");
    // a file where a directory must be (fails for root too, unlike a chmod 000 directory)
    let blocker = d.join("blocker");
    std::fs::write(&blocker, "a file").unwrap();
    let err = fails(&d, &blocker.join("bag"), &[]);
    assert!(err.contains("blocker"), "{err}");
}

/// Runs `script` with bash in a private mount namespace (`$1` = `dir`, `$2` = the binary,
/// `$3` = `bag`) and returns its stderr and success; fails the test, never skips, when the
/// namespace or the mount cannot be had (CI runs as root, where both work).
fn in_mount_namespace(script: &str, dir: &Path, bag: &Path) -> (String, bool) {
    let r = std::process::Command::new("unshare")
        .args(["-m", "--propagation", "private", "bash", "-c", script, "mount-test"])
        .arg(dir)
        .arg(bin())
        .arg(bag)
        .env("XDG_CACHE_HOME", test_cache_home())
        .output()
        .expect("unshare");
    let err = String::from_utf8_lossy(&r.stderr).to_string();
    assert!(
        !err.contains("unshare:") && !err.contains("mount:"),
        "no private mount namespace for this case: {err}"
    );
    (err, r.status.success())
}

#[test]
fn an_output_that_cannot_be_written_is_refused_and_leaves_nothing() {
    let d = temp_dir("err-unwritable");
    let bag = write_bag(&d, "bag", &["--samples", "50"]);
    let before = std::fs::read(bag.join("bag.mcap")).unwrap();
    // the output's parent is a file
    let blocker = d.join("blocker");
    std::fs::write(&blocker, "a file").unwrap();
    let r = replay(&[os(&bag), os("-o"), os(&blocker.join("out")), os("-q")]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success(), "wrote below a file: {err}");
    assert!(err.contains("blocker") && !err.contains("panicked"), "{err}");
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "a file");
    // a read-only directory: a read-only bind mount in a private mount namespace, which
    // refuses root as well (CI runs as root)
    let ro = d.join("ro");
    std::fs::create_dir_all(&ro).unwrap();
    let script = r#"mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" && exec "$2" replay "$3" -o "$1/out" -q"#;
    let (err, ok) = in_mount_namespace(script, &ro, &bag);
    assert!(!ok, "wrote into a read-only directory: {err}");
    assert!(err.contains("ro/out") && !err.contains("panicked"), "{err}");
    assert!(
        std::fs::read_dir(&ro).unwrap().next().is_none(),
        "left something in the read-only directory"
    );
    // the input is untouched
    assert_eq!(std::fs::read(bag.join("bag.mcap")).unwrap(), before);
}

#[test]
fn a_full_filesystem_is_an_error_that_leaves_nothing() {
    // the output on a 256 KiB tmpfs in a private mount namespace: the predictions of 20 000
    // samples (several MB) cannot fit, so the write fails part-way (ENOSPC)
    let d = temp_dir("err-full");
    let bag = write_bag(&d, "bag", &["--samples", "20000"]);
    let before = std::fs::read(bag.join("bag.mcap")).unwrap();
    let full = d.join("full");
    std::fs::create_dir_all(&full).unwrap();
    let script = r#"mount -t tmpfs -o size=256k flipper-full "$1" && "$2" replay "$3" -o "$1/out" --csv "$1/out.csv" -q; rc=$?; ls -A "$1" >&2; echo "left: $(ls -A "$1" | wc -l)" >&2; exit $rc"#;
    let (err, ok) = in_mount_namespace(script, &full, &bag);
    assert!(!ok, "a replay into a full filesystem succeeded: {err}");
    // a clear error: the OS's words and the output named, never a panic
    assert!(
        err.contains("No space left on device") && err.contains("full/out"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    // nothing left on the full filesystem: no partial output directory, no partial CSV
    assert!(err.contains("left: 0"), "partial output left behind: {err}");
    // the input is untouched
    assert_eq!(std::fs::read(bag.join("bag.mcap")).unwrap(), before);
}

#[test]
fn an_existing_output_is_kept_unless_forced() {
    let d = temp_dir("err-exists");
    let bag = write_bag(&d, "bag", &["--samples", "20"]);
    let out = d.join("done");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "mine").unwrap();
    let r = replay(&[os(&bag), os("-o"), os(&out)]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("done") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("keep.txt")).unwrap(), "mine");
    assert_eq!(entries_starting_with(&d, "done"), vec!["done".to_string()]);
    // with --force it is replaced, and nothing else is left
    replay_ok(&[os(&bag), os("-o"), os(&out), os("--force"), os("-q")]);
    assert!(out.join("metadata.yaml").is_file());
    assert!(!out.join("keep.txt").exists());
    assert_eq!(entries_starting_with(&d, "done"), vec!["done".to_string()]);
}

#[test]
fn an_interrupted_replay_leaves_nothing_that_looks_finished() {
    let d = temp_dir("err-sigint");
    let bag = write_bag(&d, "bag", &["--samples", "5000"]);
    let out = d.join("out");
    // the replay stops itself after 1000 of its 10000 input messages (test hook): the
    // interrupt then provably lands in the middle of the stream, on any machine
    let mut child = std::process::Command::new(bin())
        .arg("replay")
        .arg(&bag)
        .arg("-o")
        .arg(&out)
        .env("FLIPPER_LIFT_TEST_STOP_AFTER", "1000")
        .env("XDG_CACHE_HOME", test_cache_home())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            panic!("the replay ended ({st}) before it reached its stop point: the interrupt was not tested");
        }
        if process_state(child.id()) == Some('T') {
            break;
        }
        assert!(
            t0.elapsed().as_secs() < 120,
            "the replay never stopped at its stop point"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // the partial output exists while it runs (so its removal below means something)
    let partial = d.join(format!("out.partial-{}", child.id()));
    assert!(
        partial.is_dir(),
        "no partial output {} while stopped",
        partial.display()
    );
    signal(child.id(), "INT");
    signal(child.id(), "CONT");
    let r = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success(), "the interrupted replay succeeded: {err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(!out.exists());
    assert!(entries_starting_with(&d, "out").is_empty());
}

/// The state letter of process `pid` in /proc (R, S, T for stopped, ...).
fn process_state(pid: u32) -> Option<char> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // "pid (comm) S ...": the state follows the last ')'
    stat.rsplit(')').next()?.trim_start().chars().next()
}

fn signal(pid: u32, sig: &str) {
    let st = std::process::Command::new("kill")
        .arg(format!("-{sig}"))
        .arg(pid.to_string())
        .status()
        .unwrap();
    assert!(st.success());
}

#[test]
fn damage_found_while_streaming_leaves_no_output() {
    use flipper_lift::replay::bag_read::BagReader;
    let d = temp_dir("err-midstream");
    let file = d.join("long.mcap");
    write_mcap(&file, &manoeuvre(3000), 4096);
    let mut bytes = std::fs::read(&file).unwrap();
    // the CRC of a chunk halfway through the data section; the summary at the end is intact
    let mut chunks = Vec::new();
    let mut pos = 8; // after the magic
    while pos + 9 <= bytes.len() && bytes[pos] != 0x0f {
        // 0x0f: data end
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if bytes[pos] == 0x06 {
            chunks.push(pos);
        }
        pos += 9 + len;
    }
    assert!(chunks.len() > 10, "{} chunks", chunks.len());
    let chunk = chunks[chunks.len() / 2];
    // opcode, length, start time, end time, uncompressed size, then the uncompressed CRC
    bytes[chunk + 9 + 24] ^= 0x5a;
    std::fs::write(&file, &bytes).unwrap();
    let wanted = ["/flow_speed", "/angle_of_attack"];
    // the topics come from the intact summary: the damage is only met while streaming, after
    // the output was begun
    let mut r = BagReader::open(&file, &wanted, &[]).expect("open from the summary");
    let mut streamed = 0;
    let e = loop {
        match r.next_message() {
            Ok(Some(_)) => streamed += 1,
            Ok(None) => panic!("damaged file streamed to its end"),
            Err(e) => break e,
        }
    };
    assert!(streamed > 100, "damage found after only {streamed} messages");
    assert!(e.to_string().contains("long.mcap"), "{e}");
    let err = fails(&d, &file, &[]);
    assert!(err.contains("long.mcap") && err.contains("MCAP"), "{err}");
}
