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
    // a directory that cannot be listed (only meaningful when not root)
    let locked = d.join("locked");
    std::fs::create_dir_all(&locked).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o000)).unwrap();
    let r = replay(&[os(&locked), os("-o"), os(&d.join("out"))]);
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("locked"), "{err}");
    assert!(entries_starting_with(&d, "out").is_empty());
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
    let bag = write_bag(&d, "bag", &["--samples", "50000"]);
    let out = d.join("out");
    let child = std::process::Command::new(bin())
        .arg("replay")
        .arg(&bag)
        .arg("-o")
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // interrupt while it runs (model built, bag being read or replayed)
    std::thread::sleep(std::time::Duration::from_millis(1000));
    unsafe_kill(child.id());
    let r = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    if r.status.success() {
        // finished before the signal: then it must be complete
        assert!(out.join("metadata.yaml").is_file());
        eprintln!("note: replay finished before SIGINT");
        return;
    }
    assert!(err.contains("interrupted"), "{err}");
    assert!(!out.exists());
    assert!(entries_starting_with(&d, "out").is_empty());
}

fn unsafe_kill(pid: u32) {
    let st = std::process::Command::new("kill")
        .arg("-INT")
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
