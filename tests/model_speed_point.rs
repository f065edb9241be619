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

/// A model without a speed table answers `evaluate` by the direct computation, keeping the
/// speed part of the last query ([`Model::evaluate`]'s fallback, what the node serves while
/// its table is built): every answer must be bit for bit `evaluate_direct`'s, whether the
/// speed repeats (a kept part), changes, comes back, or falls below the speed floor (two
/// speeds, one stall speed, different flags), and from several threads at once.
#[test]
fn without_a_table_evaluate_is_the_direct_computation_bit_for_bit() {
    let m = Model::without_table(&ModelParams::default(), flipper_lift::model::Downwash::Full).unwrap();
    assert!(!m.has_speed_table());
    let floor = ModelParams::default().stall.speed_floor;
    let speeds = [2.0, 2.0, 0.7, 2.0, 0.5 * floor, 0.25 * floor, floor, 6.0, 6.0];
    let angles = [0.1, -0.2, 0.3, 0.1, 0.05, 0.4, 0.2, -0.35, 0.0];
    for (&u, &a) in speeds.iter().zip(&angles) {
        for da in [0.0, 0.013, -0.29] {
            let memo = m.evaluate(u, a + da).unwrap();
            let direct = m.evaluate_direct(u, a + da).unwrap();
            assert_eq!(bits(&memo), bits(&direct), "U {u} alpha {}", a + da);
        }
    }
    // one shared model, two threads alternating two speeds: each answer still its own
    std::thread::scope(|s| {
        for (u, a) in [(1.5, 0.15), (3.0, 0.25)] {
            let m = &m;
            s.spawn(move || {
                for k in 0..3 {
                    let alpha = a + 0.01 * k as f64;
                    assert_eq!(
                        bits(&m.evaluate(u, alpha).unwrap()),
                        bits(&m.evaluate_direct(u, alpha).unwrap()),
                        "U {u} alpha {alpha}"
                    );
                }
            });
        }
    });
}
