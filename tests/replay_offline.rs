//! Offline replay of bags written by the third-party `rosbags` package (MCAP and SQLite),
//! read back with rosbags, each prediction compared with the library's cycle over the same
//! samples and with `Model::evaluate` at its own (U, α); determinism; bare files and
//! multi-file bags.
//!
//! Needs the Python peers (`FLIPPER_LIFT_PEERS`, scripts/setup-peers.sh). Speaks no DDS.

#[path = "replay_support.rs"]
mod support;

use std::ffi::OsStr;
use support::*;

fn os<S: AsRef<OsStr> + ?Sized>(s: &S) -> &OsStr {
    s.as_ref()
}

/// Replays `bag` with `sets`, reads input and output back with rosbags, and checks every
/// prediction against the library. Returns the output as read.
fn replay_and_check(bag: &std::path::Path, out: &std::path::Path, sets: &[&str]) -> ReadBag {
    let mut args: Vec<&OsStr> = vec![os(bag), os("-o"), os(out), os("--quiet")];
    for s in sets {
        args.push(os("--set"));
        args.push(os(*s));
    }
    replay_ok(&args);
    assert!(out.join("metadata.yaml").is_file());
    let input = read_bag(bag);
    let output = read_bag(out);
    let (model, config) = model_and_config(sets);
    let want = reference_predictions(&model, &config, &input.samples("/flow_speed", "/angle_of_attack"));
    assert!(want.len() > 10, "too few predictions to mean anything");
    assert_same_predictions(&output.predictions, &want, &config.frame_id);
    assert_matches_model(&model, &output.predictions);
    // the inputs are passed through unchanged, in log-time order
    assert_eq!(output.floats, input.floats);
    let types: Vec<(&str, &str)> = output
        .topics
        .iter()
        .map(|(t, ty, _)| (t.as_str(), ty.as_str()))
        .collect();
    assert!(types.contains(&("/lift_prediction", "flipper_lift_msgs/msg/LiftPrediction")));
    assert!(types.contains(&("/flow_speed", "std_msgs/msg/Float64")));
    output
}

#[test]
fn mcap_bag_from_rosbags_gives_the_library_predictions() {
    let d = temp_dir("replay-mcap");
    // a 0.8 s silence of the angle topic makes stale predictions (inputs.timeout 0.5 s)
    let bag = write_bag(
        &d,
        "run",
        &[
            "--storage",
            "mcap",
            "--samples",
            "400",
            "--gap-at",
            "150",
            "--gap",
            "0.8",
        ],
    );
    let out = replay_and_check(&bag, &d.join("run_out"), &[]);
    let statuses: std::collections::BTreeSet<u8> = out.predictions.iter().map(|p| p.msg.status).collect();
    assert!(statuses.contains(&1), "no stale prediction: {statuses:?}");
    assert!(statuses.contains(&0), "no ok prediction: {statuses:?}");
    assert!(
        out.predictions.iter().any(|p| p.msg.stall_fraction > 0.0),
        "the manoeuvre never stalls"
    );
}

#[test]
fn sqlite3_bag_from_rosbags_gives_the_library_predictions() {
    let d = temp_dir("replay-db3");
    let bag = write_bag(
        &d,
        "humble",
        &["--storage", "sqlite3", "--version", "8", "--samples", "300"],
    );
    replay_and_check(&bag, &d.join("humble_out"), &[]);
}

#[test]
fn timer_mode_and_other_parameters_follow_the_params() {
    let d = temp_dir("replay-timer");
    let bag = write_bag(&d, "t", &["--samples", "200", "--rate", "80"]);
    let sets = [
        "cycle.mode=timer",
        "cycle.rate_hz=30",
        "output.frame_id=flipper",
        "bumps.amplitude=0.1",
    ];
    let out = replay_and_check(&bag, &d.join("t_out"), &sets);
    assert!(out.predictions.iter().all(|p| p.msg.header.frame_id == "flipper"));
    // ~2.5 s of bag at 30 Hz
    let n = out.predictions.len();
    assert!((70..=80).contains(&n), "{n} predictions");
}

#[test]
fn replays_are_byte_identical() {
    let d = temp_dir("replay-determinism");
    let bag = write_bag(&d, "det", &["--samples", "300"]);
    let out = d.join("det_lift");
    let csv = d.join("det.csv");
    let args = [os(&bag), os("--quiet"), os("--csv"), os(&csv)];
    replay_ok(&args); // default output: <input stem>_lift next to the input
    let files = ["metadata.yaml", "det_lift_0.mcap"];
    let first: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(out.join(f)).unwrap()).collect();
    let first_csv = std::fs::read(&csv).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1100));
    let mut args2 = args.to_vec();
    args2.push(os("--force"));
    replay_ok(&args2);
    for (f, a) in files.iter().zip(&first) {
        let b = std::fs::read(out.join(f)).unwrap();
        assert!(a == &b, "{f} differs between two replays");
    }
    assert!(first_csv == std::fs::read(&csv).unwrap(), "CSV differs");
    let csv_text = String::from_utf8(first_csv).unwrap();
    let rows = csv_text.lines().count() - 1;
    assert_eq!(rows, read_bag(&out).predictions.len());
}

/// The replay evaluates predictions on several threads in batches of 16 384 input messages
/// (`src/replay/batch.rs`); the cycle runs on one thread. A bag of three batches and a bit,
/// in both cycle modes: every thread count writes the same bytes as one thread, and the
/// one-thread output is the library's cycle (checked against `reference_predictions`).
#[test]
fn thread_count_changes_no_byte() {
    let d = temp_dir("replay-threads");
    // a cruise with rudder work: the speed changes every 100th step, the angle every step
    let bag = write_bag(
        &d,
        "cruise",
        &["--samples", "26000", "--rate", "200", "--speed-hold", "100"],
    );
    for (mode, sets) in [
        ("on_input", vec![]),
        ("timer", vec!["cycle.mode=timer", "cycle.rate_hz=170"]),
    ] {
        let run = |out: &std::path::Path, threads: &str| {
            let mut args = vec![os(&bag), os("-o"), os(out), os("--quiet"), os("--threads"), os(threads)];
            for s in &sets {
                args.push(os("--set"));
                args.push(os(*s));
            }
            replay_ok(&args);
        };
        let one = d.join(format!("{mode}_1"));
        run(&one, "1");
        let input = read_bag(&bag);
        let output = read_bag(&one);
        let (model, config) = model_and_config(&sets);
        let samples = input.samples("/flow_speed", "/angle_of_attack");
        assert!(
            samples.len() > 3 * 16384,
            "{} input messages: fewer than three batches",
            samples.len()
        );
        let want = reference_predictions(&model, &config, &samples);
        assert!(want.len() > 20_000, "{mode}: only {} predictions", want.len());
        assert_same_predictions(&output.predictions, &want, &config.frame_id);
        let reference = std::fs::read(one.join(format!("{mode}_1_0.mcap"))).unwrap();
        for threads in ["2", "3", "0"] {
            let out = d.join(format!("{mode}_{threads}"));
            run(&out, threads);
            let got = std::fs::read(out.join(format!("{mode}_{threads}_0.mcap"))).unwrap();
            assert!(
                got == reference,
                "{mode}: --threads {threads} wrote other bytes than --threads 1"
            );
        }
    }
}

#[test]
fn every_chunk_compression_is_read_by_rosbags_the_same_and_is_deterministic() {
    let d = temp_dir("replay-compression");
    let bag = write_bag(&d, "c", &["--samples", "300"]);
    let run = |name: &str, compression: Option<&str>| -> (Vec<u8>, Vec<u8>) {
        let out = d.join(name);
        let mut args = vec![os(&bag), os("-o"), os(&out), os("--quiet"), os("--force")];
        if let Some(c) = compression {
            args.push(os("--compression"));
            args.push(os(c));
        }
        replay_ok(&args);
        let mcap = std::fs::read(out.join(format!("{name}_0.mcap"))).unwrap();
        let meta = std::fs::read(out.join("metadata.yaml")).unwrap();
        (mcap, meta)
    };
    // the default is uncompressed chunks
    let (plain, plain_meta) = run("c_none", None);
    assert!(
        plain == run("c_none", Some("none")).0,
        "--compression none is not the default"
    );
    let plain_read = read_bag(&d.join("c_none"));
    assert!(plain_read.predictions.len() > 100);
    for c in ["lz4", "zstd"] {
        let name = format!("c_{c}");
        let (first, meta) = run(&name, Some(c));
        assert!(
            first == run(&name, Some(c)).0,
            "--compression {c}: MCAP differs between two replays"
        );
        assert!(first.len() < plain.len(), "--compression {c} is no smaller than none");
        // the compression is in the chunks only: metadata.yaml is the same but for the file name
        let meta = String::from_utf8(meta).unwrap().replace(&name, "c_none");
        assert_eq!(meta, String::from_utf8(plain_meta.clone()).unwrap());
        let read = read_bag(&d.join(&name));
        assert_eq!(read.topics, plain_read.topics, "--compression {c}");
        assert_eq!(read.floats, plain_read.floats, "--compression {c}");
        assert_eq!(
            format!("{:?}", read.predictions),
            format!("{:?}", plain_read.predictions),
            "--compression {c}"
        );
    }
}

#[test]
fn every_crc_of_the_output_checks_out_with_the_mcap_package() {
    // The output's chunk CRCs and data-section CRC, validated by the third-party `mcap`
    // package's reader (tests/peers/mcap_validate.py), for each chunk compression. The MCAP
    // writer is the mcap crate with patches/mcap-0.26.0-message-writes.patch, which writes a
    // message's header in one piece and hashes an uncompressed chunk once for both of its
    // CRCs; the data-section CRC combines every chunk's, so a bag of several chunks is
    // needed (8000 samples per topic: ~3 MB, three or more 1 MiB chunks). A CRC of 0 would
    // mean "not computed" and pass any reader: none may be 0.
    let d = temp_dir("replay-crcs");
    let bag = write_bag(&d, "v", &["--samples", "8000"]);
    for c in ["none", "lz4", "zstd"] {
        let out = d.join(format!("v_{c}"));
        replay_ok(&[os(&bag), os("-o"), os(&out), os("--quiet"), os("--compression"), os(c)]);
        let file = out.join(format!("v_{c}_0.mcap"));
        // fails (the mcap package's CRCValidationError) where a CRC does not match
        let r = peer_ok("mcap_validate.py", &[file.as_os_str()]);
        let v: serde_json::Value = serde_json::from_slice(&r.stdout).expect("mcap_validate.py prints JSON");
        // 16 000 inputs passed through and a prediction for every sample after the first
        assert_eq!(v["messages"], 16_000 + 15_999, "--compression {c}: {v}");
        assert!(v["chunks"].as_u64().unwrap() >= 3, "--compression {c}: {v}");
        assert_eq!(v["chunk_crcs_zero"], 0, "--compression {c}: {v}");
        assert_ne!(v["data_section_crc"], 0, "--compression {c}: {v}");
        let name = if c == "none" { "" } else { c };
        assert_eq!(v["compressions"], serde_json::json!([name]), "--compression {c}: {v}");
    }
}

#[test]
fn the_replay_s_memory_does_not_grow_with_the_bag() {
    // Issue 11: the replay streams (input read message by message, predictions in batches of
    // 8192, at most 8 output batches in flight, batch buffers reused), so its peak resident
    // memory is the same for a bag 4× longer. Both bags are long enough for every buffer to
    // reach its steady size (60 000 and 240 000 input messages, more than seven pipeline
    // batches each), and the model comes from the cache in both (a first, unmeasured replay
    // fills it). Were the output or the input held whole, the longer bag would need about
    // 45 MB more (180 000 more input messages of ~60 bytes and as many predictions of ~190).
    // Peak RSS (ru_maxrss of the child) from Python's `resource`, measured 2026-12-24: 32.3
    // and 33.2 MB; the bound allows 6 MB of noise. With every written batch kept (a
    // deliberate break) it was 42.0 and 82.8 MB.
    let d = temp_dir("replay-memory");
    let short = write_bag(&d, "short", &["--samples", "30000"]);
    let long = write_bag(&d, "long", &["--samples", "120000"]);
    replay_ok(&[os(&short), os("-o"), os(&d.join("warm")), os("--quiet")]);
    let peak_kb = |bag: &std::path::Path, out: &str| -> u64 {
        let r = python()
            .args([
                "-c",
                "import resource, subprocess, sys\n\
                 r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL)\n\
                 print(r.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)",
            ])
            .arg(support::bin())
            .args([os("replay"), os(bag), os("-o"), os(&d.join(out)), os("--quiet")])
            .env("XDG_CACHE_HOME", test_cache_home())
            .output()
            .expect("run python");
        let text = String::from_utf8_lossy(&r.stdout).to_string();
        let v: Vec<u64> = text.split_whitespace().filter_map(|x| x.parse().ok()).collect();
        assert_eq!(v.len(), 2, "{text} {}", String::from_utf8_lossy(&r.stderr));
        assert_eq!(v[0], 0, "the replay of {} failed", bag.display());
        v[1]
    };
    let (a, b) = (peak_kb(&short, "short_out"), peak_kb(&long, "long_out"));
    eprintln!("peak RSS: {a} KB for 60 000 input messages, {b} KB for 240 000");
    assert!(
        b < a + 6 * 1024,
        "peak RSS {b} KB for 240 000 input messages against {a} KB for 60 000: memory grows with the bag"
    );
}

#[test]
fn bare_mcap_and_db3_files_and_multi_file_bags() {
    let d = temp_dir("replay-bare");
    let mbag = write_bag(&d, "m", &["--samples", "100"]);
    let sbag = write_bag(&d, "s", &["--storage", "sqlite3", "--samples", "100"]);
    let (model, config) = model_and_config(&[]);
    for (file, out) in [
        (mbag.join("m.mcap"), d.join("m_bare")),
        (sbag.join("s.db3"), d.join("s_bare")),
    ] {
        replay_ok(&[os(&file), os("-o"), os(&out), os("-q")]);
        let input = read_bag(file.parent().unwrap());
        let got = read_bag(&out);
        let want = reference_predictions(&model, &config, &input.samples("/flow_speed", "/angle_of_attack"));
        assert_same_predictions(&got.predictions, &want, &config.frame_id);
    }
    // two files, one topic each, listed in one metadata.yaml: log-time order across files
    let a = write_bag(&d, "only_u", &["--samples", "120", "--only", "speed"]);
    let b = write_bag(&d, "only_a", &["--samples", "120", "--only", "aoa"]);
    let both = d.join("both");
    std::fs::create_dir_all(&both).unwrap();
    std::fs::copy(a.join("only_u.mcap"), both.join("only_u.mcap")).unwrap();
    std::fs::copy(b.join("only_a.mcap"), both.join("only_a.mcap")).unwrap();
    let meta = std::fs::read_to_string(a.join("metadata.yaml"))
        .unwrap()
        .replace("- only_u.mcap", "- only_a.mcap\n  - only_u.mcap");
    assert!(meta.contains("only_a.mcap"));
    std::fs::write(both.join("metadata.yaml"), meta).unwrap();
    let out = d.join("both_out");
    replay_ok(&[os(&both), os("-o"), os(&out), os("-q")]);
    let ua = read_bag(&a);
    let aa = read_bag(&b);
    let mut samples = ua.samples("/flow_speed", "/angle_of_attack");
    samples.extend(aa.samples("/flow_speed", "/angle_of_attack"));
    samples.sort_by_key(|s| s.2);
    let want = reference_predictions(&model, &config, &samples);
    let got = read_bag(&out);
    assert!(want.len() > 200);
    assert_same_predictions(&got.predictions, &want, &config.frame_id);
}

#[test]
fn the_summary_reports_counts_span_and_stall() {
    let d = temp_dir("replay-summary");
    let bag = write_bag(&d, "sum", &["--samples", "100"]);
    let r = replay_ok(&[os(&bag), os("-o"), os(&d.join("sum_out"))]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("read:    200 input messages"), "{err}");
    assert!(err.contains("wrote:   399 messages (199 predictions"), "{err}");
    assert!(err.contains("span:    0.995 s"), "{err}");
    assert!(err.contains("stalled:"), "{err}");
    assert!(err.contains("largest stall fraction"), "{err}");
}

#[test]
fn an_mcap_file_out_of_log_time_order_is_replayed_in_log_time_order() {
    use flipper_lift::replay::bag_read::BagReader;
    use flipper_lift::replay::ReplayError;
    let d = temp_dir("replay-unordered");
    let sorted = manoeuvre(400);
    let mut shuffled = sorted.clone();
    // swap neighbours here and there, and move a late message to the front
    for i in (5..shuffled.len() - 1).step_by(37) {
        shuffled.swap(i, i + 1);
    }
    let last = shuffled.pop().unwrap();
    shuffled.insert(0, last);
    std::fs::create_dir_all(d.join("a")).unwrap();
    std::fs::create_dir_all(d.join("b")).unwrap();
    let (fa, fb) = (d.join("a/run.mcap"), d.join("b/run.mcap"));
    write_mcap(&fa, &sorted, 4096);
    write_mcap(&fb, &shuffled, 4096);
    // streamed, the shuffled file is reported as out of order (the replay then sorts it)
    let wanted = ["/flow_speed", "/angle_of_attack"];
    let mut r = BagReader::open(&fb, &wanted, &[]).unwrap();
    let err = loop {
        match r.next_message() {
            Ok(Some(_)) => continue,
            Ok(None) => panic!("the shuffled file streamed without complaint"),
            Err(e) => break e,
        }
    };
    assert!(matches!(err, ReplayError::Unordered { .. }), "{err}");
    // both replays give the same bytes
    replay_ok(&[os(&fa), os("-o"), os(&d.join("a/out")), os("-q")]);
    replay_ok(&[os(&fb), os("-o"), os(&d.join("b/out")), os("-q")]);
    for f in ["out_0.mcap", "metadata.yaml"] {
        let a = std::fs::read(d.join("a/out").join(f)).unwrap();
        let b = std::fs::read(d.join("b/out").join(f)).unwrap();
        assert!(a == b, "{f} differs between the sorted and the shuffled input");
    }
    let got = read_bag(&d.join("b/out"));
    let times: Vec<i64> = got.floats.iter().map(|f| f.1).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "inputs not in log-time order");
    assert_eq!(times.len(), sorted.len());
}

#[test]
fn the_prediction_type_hash_is_the_one_rosidl_generates() {
    // scripts/setup-peers.sh builds msg/ with rosidl, which writes the type description
    // and its RIHS01 hash next to the interface
    let json = peers_prefix().join("msgs-install/share/flipper_lift_msgs/msg/LiftPrediction.json");
    let text = std::fs::read_to_string(&json).unwrap_or_else(|e| panic!("{}: {e}", json.display()));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let want = v["type_hashes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|h| h["type_name"] == "flipper_lift_msgs/msg/LiftPrediction")
        .and_then(|h| h["hash_string"].as_str())
        .expect("LiftPrediction's hash in the rosidl JSON")
        .to_string();
    assert!(want.starts_with("RIHS01_"), "{want}");
    assert_eq!(flipper_lift::replay::type_hash::lift_prediction(), want);
    // and the replay writes it into metadata.yaml
    let d = temp_dir("replay-type-hash");
    let file = d.join("h.mcap");
    write_mcap(&file, &manoeuvre(20), 4096);
    let out = d.join("out");
    replay_ok(&[os(&file), os("-o"), os(&out), os("-q")]);
    let meta = std::fs::read_to_string(out.join("metadata.yaml")).unwrap();
    assert!(meta.contains(&format!("type_description_hash: \"{want}\"")), "{meta}");
}
