//! `numerics.build_budget` (issue 9 item 3): a geometry whose estimated build is over the
//! budget is refused before anything is built, by every loader and by the node core, with a
//! message naming the costly parameters; every shipped params file and the defaults are
//! accepted. The refused values are the (the largest the declarations allow); how
//! close the estimate is to a measured build is `cargo bench --bench build_cost`.

mod common;

use flipper_lift::core::machine::{Action, Answer, Event, NodeCore};
use flipper_lift::model::Model;
use flipper_lift::node::params::NodeConfig;
use flipper_lift::params::decl::DEFAULT_BUILD_BUDGET;
use flipper_lift::params::{load, ParamValue, Source};
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

/// The values, each with the name the refusal must carry.
const EXTREMES: [(&str, &str); 3] = [
    ("numerics.modes", "4096"),
    ("numerics.stations", "20000"),
    ("bumps.wavenumber", "400"),
];

#[test]
fn curve_refuses_the_largest_values_at_once_naming_them() {
    for (name, value) in EXTREMES {
        let t = Instant::now();
        let out = Command::new(common::bin())
            .current_dir(common::root())
            .args(["curve", "--set", &format!("{name}={value}")])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}={value} must be refused");
        assert!(
            stderr.contains(name) && stderr.contains("numerics.build_budget") && stderr.contains("estimated"),
            "{name}: {stderr}"
        );
        // `curve` alone took 25 s on these before (issue 9): refused before building
        assert!(t.elapsed().as_secs_f64() < 5.0, "{name}: {:?}", t.elapsed());
    }
}

#[test]
fn a_raised_budget_or_zero_lets_a_costly_geometry_through_the_loader() {
    let base = NodeConfig::default();
    let set = |s: &[&str]| {
        load(
            "/flipper_lift",
            &base,
            &s.iter().map(|x| Source::Set(x.to_string())).collect::<Vec<_>>(),
        )
    };
    let e = set(&["numerics.stations=20000"]).unwrap_err().to_string();
    assert!(e.contains("numerics.stations"), "{e}");
    // the loader only checks: nothing is built here
    for budget in ["0", "1000"] {
        let l = set(&["numerics.stations=20000", &format!("numerics.build_budget={budget}")]).unwrap();
        assert_eq!(l.config.model.numerics.stations, 20000);
    }
    // and a budget below the default geometry's estimate (about 1 CPU s) refuses the defaults
    let e = set(&["numerics.build_budget=0.1"]).unwrap_err().to_string();
    assert!(e.contains("bumps.wavenumber"), "{e}");
}

#[test]
fn every_shipped_params_file_and_the_defaults_are_within_the_default_budget() {
    let mut files: Vec<_> = std::fs::read_dir(common::root().join("params"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "{files:?}");
    let base = NodeConfig::default();
    assert_eq!(base.build_budget, DEFAULT_BUILD_BUDGET);
    let d = flipper_lift::model::cost::estimate(&base.model);
    // half the budget at most: room for a loaded machine's noise in the calibration
    assert!(d.seconds < DEFAULT_BUILD_BUDGET / 2.0, "{d:?}");
    for f in files {
        for fqn in ["/flipper_lift", "/port/flipper_lift", "/starboard/flipper_lift"] {
            let l = load(fqn, &base, &[Source::File(f.clone())])
                .unwrap_or_else(|e| panic!("{} for {fqn}: {e}", f.display()));
            let e = flipper_lift::model::cost::estimate(&l.config.model);
            assert!(e.seconds < DEFAULT_BUILD_BUDGET / 2.0, "{}: {e:?}", f.display());
        }
    }
}

/// The node core (no DDS): a set over budget is answered at once, refused, with no build
/// started, and the old model and configuration are kept.
#[test]
fn the_node_core_refuses_without_building_and_keeps_its_model() {
    // the default humpback (about a second to build): the extremes are its own parameters
    let cfg = NodeConfig::default();
    let m = Arc::new(Model::new(&cfg.model).unwrap());
    let mut core = NodeCore::new(cfg.clone(), m.clone(), "/flipper_lift");
    for (ticket, (name, value)) in EXTREMES.into_iter().enumerate() {
        let v = ParamValue::Integer(value.parse().unwrap());
        let actions = core.handle(
            Event::SetParameters {
                ticket: ticket as u64,
                atomic: false,
                parameters: vec![(name.to_string(), Ok(v))],
            },
            1_000_000_000,
        );
        assert!(
            !actions.iter().any(|a| matches!(a, Action::Build(_))),
            "{name}: a build was started"
        );
        let results: Vec<_> = actions
            .iter()
            .filter_map(|a| match a {
                Action::Answer(Answer::Set { results, .. }) => Some(results.clone()),
                _ => None,
            })
            .collect();
        assert_eq!(results.len(), 1, "{name}: one answer");
        let reason = match &results[0][0] {
            Ok(()) => panic!("{name}: accepted"),
            Err(reason) => reason,
        };
        assert!(
            reason.contains(name) && reason.contains("numerics.build_budget"),
            "{reason}"
        );
        assert!(Arc::ptr_eq(core.model(), &m));
        assert_eq!(core.config(), &cfg);
    }
}
