//! Convergence in stations (MODEL.md §6): C_L and stall fraction within 1e-4 of a much finer
//! run, at several speeds, on a fine grid of angles through the whole stall.
//!
//! The quadrature reconstructs α_st(θ) over each cell as the quadratic through the station
//! and its neighbours (src/model/lift.rs). The measured worst over 4°…22° in steps of 0.02°
//! (2026-12-13), default M = 24k against 8M: η = 0.06, k = 36: 3.6e-5 in C_L, 5.4e-5 in stall fraction;
//! η = 0.1, k = 16: 8.9e-6 and 1.4e-5. Doubling M shrinks the error about 7 times.

use flipper_lift::model::{Downwash, Model, ModelParams};

#[path = "model_cases.rs"]
mod cases;

fn curve(p: &ModelParams, u: f64, alphas: &[f64]) -> flipper_lift::model::Curve {
    Model::without_speed_table(p, Downwash::Full)
        .unwrap()
        .curve(u, alphas)
        .unwrap()
}

#[test]
fn lift_and_stall_fraction_converge_in_stations() {
    let alphas: Vec<f64> = (0..=900).map(|i| (4.0 + i as f64 * 0.02).to_radians()).collect();
    for (eta, k) in [(0.06, 36), (0.1, 16)] {
        let p = ModelParams::default().with_bumps(eta, k);
        let m_default = p.effective_stations();
        let with = |mult: usize| {
            let mut q = p.clone();
            q.numerics.stations = mult * m_default;
            q
        };
        for u in [1.0, 2.6] {
            let fine = curve(&with(8), u, &alphas);
            let a = cases::worst_difference(&curve(&p, u, &alphas), &fine);
            let b = cases::worst_difference(&curve(&with(2), u, &alphas), &fine);
            eprintln!(
                "eta {eta} k {k} U {u}: M = {m_default} vs 8M: |dC_L| {:.2e}, |d sf| {:.2e}; 2M vs 8M: {:.2e}, {:.2e}",
                a.0, a.1, b.0, b.1
            );
            assert!(a.0 < 1e-4 && a.1 < 1e-4, "eta {eta} k {k} U {u}: {a:?}");
            // and it converges: doubling the stations brings it at least 3x closer
            assert!(
                b.0 < a.0 / 3.0 && b.1 < a.1 / 3.0,
                "eta {eta} k {k} U {u}: 2M {b:?} after M {a:?}"
            );
        }
    }
}

#[test]
fn a_plain_stalled_or_not_sum_would_not_converge() {
    // the sub-cell boundary location is what makes the quadrature converge: halving the
    // stations moves C_L by much more than the 1e-4 the default meets
    let alphas: Vec<f64> = (0..=30).map(|i| (8.0 + i as f64 * 0.2).to_radians()).collect();
    let p = ModelParams::default();
    let mut coarse = p.clone();
    coarse.numerics.stations = 72; // two stations per bump period
    let a = curve(&coarse, 2.6, &alphas);
    let b = curve(&p, 2.6, &alphas);
    let worst = a
        .points
        .iter()
        .zip(&b.points)
        .map(|(x, y)| (x.lift_coefficient - y.lift_coefficient).abs())
        .fold(0.0, f64::max);
    assert!(
        worst > 1e-3,
        "a coarse run agrees to {worst}: the convergence test would prove nothing"
    );
}
