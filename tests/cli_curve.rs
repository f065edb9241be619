//! The `curve` and `figures` commands, run as a user would (the built binary).

use flipper_lift::model::{Downwash, Model, ModelParams};
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flipper_lift"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

#[test]
fn curve_csv_matches_the_library() {
    let out = bin()
        .args(["curve", "--csv", "--alpha-deg=-10:20:2.5", "--speed", "1.7"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "alpha_deg,lift_coefficient,stall_fraction,lift,stall_margin_deg,onset_margin_deg,\
             drag_coefficient,drag,root_bending_moment,span_center_of_pressure"
        )
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 13);
    // the shipped default file is the library's default parameters
    let m = Model::without_speed_table(&ModelParams::default(), Downwash::Full).unwrap();
    let alphas: Vec<f64> = rows.iter().map(|r| r[0].to_radians()).collect();
    let c = m.curve(1.7, &alphas).unwrap();
    for (r, p) in rows.iter().zip(&c.points) {
        assert!((r[1] - p.lift_coefficient).abs() < 1e-8, "{r:?}");
        assert!((r[2] - p.stall_fraction).abs() < 1e-8, "{r:?}");
        assert!((r[3] - p.lift).abs() < 1e-5 * p.lift.abs().max(1.0), "{r:?}");
        assert!((r[4] - p.stall_margin.to_degrees()).abs() < 1e-5, "{r:?}");
        // the issue-8 columns after the old ones, in this order
        assert!((r[6] - p.drag_coefficient).abs() < 1e-8, "{r:?}");
        assert!((r[7] - p.drag).abs() < 1e-5 * p.drag.abs().max(1.0), "{r:?}");
        assert!(
            (r[8] - p.root_bending_moment).abs() < 1e-5 * p.root_bending_moment.abs().max(1.0),
            "{r:?}"
        );
        assert!((r[9] - p.span_center_of_pressure).abs() < 1e-5, "{r:?}");
    }
    assert!(
        rows[0][1] < 0.0 && rows[0][0] < 0.0,
        "negative angles give negative lift"
    );
}

#[test]
fn curve_table_has_the_summary_and_set_works() {
    let out = bin()
        .args(["curve", "--set", "bumps.amplitude=0", "--alpha-deg", "11,13"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let summary = text.lines().find(|l| l.starts_with("summary:")).expect("summary line");
    // the smooth wing: onset, maximum and full stall all at alpha_cal = 12 deg
    assert!(
        summary.contains("alpha_onset = 12.000 deg") && summary.contains("alpha_full = 12.000 deg"),
        "{summary}"
    );
}

#[test]
fn a_low_aspect_ratio_is_noted_never_refused() {
    // smooth rectangular wing: A = 2 s c0, AR = (2s)²/A = 2s/c0 (MODEL.md §9), c0 = 0.751420 m
    // (the default); below 4 `curve` and `span` say so once on stderr and still answer
    let c0 = 0.751_420_059_187_965;
    for (cmd, semi_span) in [("curve", 0.3), ("curve", 1.4), ("curve", 1.6), ("span", 1.4)] {
        let s = semi_span.to_string();
        let out = bin()
            .args([cmd, "--alpha-deg", "5", "--set", "wing.planform=rectangular"])
            .args(["--set", "bumps.amplitude=0", "--set", &format!("wing.semi_span={s}")])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8(out.stderr).unwrap();
        let ar = 2.0 * semi_span / c0;
        let note = format!("note: aspect ratio {ar:.2} < 4: the lifting line loses accuracy");
        assert_eq!(
            err.matches("aspect ratio").count(),
            usize::from(ar < 4.0),
            "{cmd} s = {s}: {err}"
        );
        if ar < 4.0 {
            assert!(err.contains(&note), "{cmd} s = {s}: no '{note}' in {err}");
        }
    }
}

#[test]
fn bad_arguments_are_named_errors() {
    for (args, needle) in [
        (vec!["curve", "--set", "wing.span=3"], "wing.span"),
        (vec!["curve", "--set", "bumps.amplitude=abc"], "bumps.amplitude"),
        (vec!["curve", "--set", "bumps.amplitude=1.5"], "bumps.amplitude"),
        (
            vec!["curve", "--set", "wing.thickness_ratio=0.6"],
            "wing.thickness_ratio",
        ),
        (vec!["curve", "--alpha-deg", "0:95:5"], "alpha-deg"),
        (vec!["curve", "--speed", "-1"], "speed"),
        (vec!["curve", "--params", "/nonexistent.yaml"], "/nonexistent.yaml"),
    ] {
        let out = bin().args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn malformed_params_file_is_an_error() {
    let dir = std::env::temp_dir().join(format!("flipper_lift_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.yaml");
    std::fs::write(&f, "/flipper_lift:\n  ros__parameters:\n    wing: {semi_span: [1, 2\n").unwrap();
    let out = bin().args(["curve", "--params", f.to_str().unwrap()]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.yaml"));
    std::fs::write(
        &f,
        "/flipper_lift:\n  ros__parameters:\n    wing:\n      semi_span: -2.0\n",
    )
    .unwrap();
    let out = bin().args(["curve", "--params", f.to_str().unwrap()]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("wing.semi_span"));
    // kept when an assertion above fails, for a look
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn figures_writes_every_figure() {
    let dir = std::env::temp_dir().join(format!("flipper_lift_figs_{}", std::process::id()));
    let out = bin()
        .args(["figures", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in ["fig2", "fig3a", "fig3b", "fig4a"] {
        let csv = std::fs::read_to_string(dir.join(format!("{f}.csv"))).unwrap();
        assert!(csv.lines().count() > 20, "{f}.csv");
        let svg = std::fs::read_to_string(dir.join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("<polyline"), "{f}.svg");
    }
    // Fig. 3(b): full downwash reaches 99 % stalled later than uniform downwash
    let csv = std::fs::read_to_string(dir.join("fig3b.csv")).unwrap();
    let first = |col: usize| {
        csv.lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect::<Vec<_>>())
            .find(|r| r[col] >= 99.0)
            .map(|r| r[0])
            .unwrap()
    };
    assert!(first(1) > first(2) + 0.5, "full {} uniform {}", first(1), first(2));
    std::fs::remove_dir_all(&dir).unwrap();
}
