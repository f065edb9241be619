//! `Model::at_speed` + `evaluate_at_speed` (the replay keeps the speed's part of the query
//! while the recorded speed holds) against `Model::evaluate` queried afresh: bit for bit,
//! on the default flipper and a rectangular fin with span tubercles, for a point reused
//! over many angles and speeds that come back after others. Pure library.

use flipper_lift::model::{Model, ModelParams, Planform};

fn bits(p: &flipper_lift::model::Prediction) -> String {
    // Debug prints every f64 in its shortest round-trip form: equal strings, equal bits
    format!("{p:?}")
}

fn check(m: &Model, name: &str) {
    let speeds = [0.05, 0.3, 2.0, 2.0000000001, 7.5, 19.0, 25.0, 0.3];
    let angles: Vec<f64> = (-60..=60).map(|k| (k as f64 * 0.5).to_radians()).collect();
    let points: Vec<_> = speeds.iter().map(|&u| m.at_speed(u).unwrap()).collect();
    // reuse each point over every angle, in an order that jumps between speeds
    for (k, &a) in angles.iter().enumerate() {
        for j in 0..speeds.len() {
            let j = (j + k) % speeds.len();
            let reused = m.evaluate_at_speed(&points[j], a).unwrap();
            let fresh = m.evaluate(speeds[j], a).unwrap();
            assert_eq!(bits(&reused), bits(&fresh), "{name}: U {} alpha {a}", speeds[j]);
        }
    }
    // invalid angles are refused through the reused point as by evaluate
    for a in [f64::NAN, 2.0, f64::INFINITY] {
        assert_eq!(
            format!("{:?}", m.evaluate_at_speed(&points[2], a).unwrap_err()),
            format!("{:?}", m.evaluate(2.0, a).unwrap_err()),
            "{name}: alpha {a}"
        );
    }
    assert!(m.at_speed(-1.0).is_err() && m.at_speed(f64::NAN).is_err());
}

#[test]
fn a_kept_speed_point_gives_what_evaluate_gives() {
    check(&Model::new(&ModelParams::default()).unwrap(), "humpback default");
    let mut p = ModelParams::default();
    p.wing.planform = Planform::Rectangular;
    p.bumps.spacing = flipper_lift::model::BumpSpacing::Span;
    p.bumps.wavelength = 0.1;
    check(&Model::new(&p).unwrap(), "rectangular, span bumps");
}
