//! Double-array parameters through the running node's parameter services and
//! `/parameter_events`, with an rclpy client (`tests/peers/params_services_peer.py`): describe
//! (type 8, element range), set atomically, get back, refusal naming the parameter, and the
//! event carrying the array. Expected values are the ones written here by hand.
//! Run inside `../shared/bin/isolated` with `FLIPPER_LIFT_PEERS` set.

mod node_common;

use node_common::common::{assert_isolated, unique_domain_id};
use node_common::*;
use serde_json::Value;
use std::time::Duration;

const BASE: u16 = 150;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(f).collect()
}

#[test]
fn double_arrays_through_the_parameter_services_and_events() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    let _n = NodeProc::start(d, &[]);
    let lines = run_peer(
        "params_services_peer.py",
        d,
        &["arrays", "/flipper_lift"],
        Duration::from_secs(120),
    );
    let get = |k: &str| {
        lines
            .iter()
            .find(|l| l["kind"] == k)
            .unwrap_or_else(|| panic!("no {k} in {lines:?}"))
    };
    let names: Vec<&str> = get("list")["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for n in [
        "wing.planform",
        "wing.chord_table.span_fraction",
        "wing.chord_table.chord_fraction",
        "wing.mount",
    ] {
        assert!(names.contains(&n), "{n} not listed: {names:?}");
    }
    let ds = get("describe");
    assert_eq!(ds["type"], 8); // PARAMETER_DOUBLE_ARRAY
    assert_eq!(floats(&ds["fr"][0]), [0.0, 1.0]);
    assert_eq!(get("before")["type"], 8);
    assert_eq!(floats(&get("before")["values"]), [0.0, 1.0]); // ModelParams::default's table
    assert_eq!(get("set")["ok"], true, "{:?}", get("set"));
    let g = get("get");
    assert_eq!(g["types"], serde_json::json!([8, 8]));
    assert_eq!(floats(&g["values"][0]), [0.0, 0.3, 1.0]);
    assert_eq!(floats(&g["values"][1]), [1.0, 0.9, 0.3]);
    let r = get("refusal");
    assert_eq!(r["ok"], false);
    let reason = r["reason"].as_str().unwrap();
    assert!(
        reason.contains("wing.chord_table.span_fraction") && reason.contains("out of range"),
        "{reason}"
    );
    let ev = get("events")["changed"].as_array().unwrap();
    let sf = ev
        .iter()
        .find(|e| e[0] == "wing.chord_table.span_fraction")
        .unwrap_or_else(|| panic!("no event for the table: {ev:?}"));
    assert_eq!(sf[1], 8);
    assert_eq!(floats(&sf[2]), [0.0, 0.3, 1.0]);
    assert!(ev.iter().any(|e| e[0] == "wing.planform" && e[3] == "table"), "{ev:?}");
}

#[test]
fn the_node_warns_once_about_what_its_params_files_do_not_declare() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    let dir = node_common::common::temp_dir("params-node-warn");
    let f = dir.join("junk.yaml");
    std::fs::write(
        &f,
        "/**:\n  ros__parameters:\n    junk: 1\n    wing:\n      spam: 2\n      semi_span: 3.0\n",
    )
    .unwrap();
    let g = dir.join("other.yaml");
    std::fs::write(
        &g,
        "/*/flipper_lift:\n  ros__parameters:\n    wing:\n      semi_span: 1.0\n",
    )
    .unwrap();
    let mut n = NodeProc::start(
        d,
        &[
            "--params-file",
            f.to_str().unwrap(),
            "--params-file",
            g.to_str().unwrap(),
        ],
    );
    let t0 = std::time::Instant::now();
    while !n.log_text().contains("has no entry") && t0.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(100));
    }
    let log = n.log_text();
    assert!(n.is_running(), "undeclared names are not fatal: {log}");
    let undeclared: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("not declared by flipper_lift"))
        .collect();
    assert_eq!(undeclared.len(), 1, "{log}");
    assert!(undeclared[0].ends_with(": junk, wing.spam"), "{log}");
    let unmatched: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("has no entry for this node"))
        .collect();
    assert_eq!(unmatched.len(), 1, "{log}");
    assert!(
        unmatched[0].contains("other.yaml") && unmatched[0].contains("/*/flipper_lift"),
        "{log}"
    );
}

/// Issue 9 item 3: the largest values the declarations allow (minutes of both cores) are
/// refused at once through set_parameters, the reason naming the parameter and the budget;
/// the node keeps its values and still accepts a cheap geometry. Expected names and values
/// are the ones written here.
#[test]
fn geometries_over_the_build_budget_are_refused_through_set_parameters() {
    assert_isolated();
    let d = unique_domain_id(BASE);
    let _n = NodeProc::start(d, &[]);
    let lines = run_peer(
        "params_services_peer.py",
        d,
        &["budget", "/flipper_lift"],
        Duration::from_secs(180),
    );
    let sets: Vec<&Value> = lines.iter().filter(|l| l["kind"] == "set").collect();
    assert_eq!(sets.len(), 3, "{lines:?}");
    for s in sets {
        let name = s["name"].as_str().unwrap();
        let reason = s["reason"].as_str().unwrap();
        assert_eq!(s["ok"], false, "{name} must be refused: {s:?}");
        assert!(
            reason.contains(name) && reason.contains("numerics.build_budget"),
            "{name}: {reason}"
        );
        // refused before building: the default build alone takes about 0.5 s, these minutes
        assert!(f(&s["seconds"]) < 5.0, "{name} answered after {} s", s["seconds"]);
    }
    let after = lines.iter().find(|l| l["kind"] == "after").expect("after");
    assert_eq!(
        after["values"],
        serde_json::json!([0, 0, 36]),
        "the node's values are kept"
    );
    let cheap = lines.iter().find(|l| l["kind"] == "cheap").expect("cheap");
    assert_eq!(cheap["ok"], true, "{cheap:?}");
}
