//! Property tests of the model over random valid geometries and operating points (proptest;
//! failing seeds are kept in proptest-regressions/prop_model.txt and replayed first).
//!
//! Geometries are small (24–64 stations, few modes) so that a case builds in milliseconds;
//! each geometry is probed at many operating points. Case counts: `PROPTEST_CASES`
//! (default 32 geometries here, so the file stays within the CI budget).
//! Operating points: chord Reynolds numbers U c0/ν from 1e5 to 1e6 (the paper's regime).
//! Below it (U c0/ν ≈ 2.6e4) the wing is partly stalled at α = 0; there the levels came out
//! negative until 2026-12-24 (a level reached on a cell whose reconstructed stall angle dips
//! below 0; now 0, the third property below) and the fast path's α_onset was 0.35° from the
//! direct one. The fast-path
//! property is asserted for t/c 0.10–0.22 and bump amplitude ≤ 0.12 (widened from 0.05 on
//! 2026-12-15: 256 cases pass, on main 187dd2a as on branch fastpath); thicker, random search
//! found the documented tolerance exceeded (α_onset by 0.0137° at t/c 0.264, 28 stations;
//! stall fraction by 1.6e-4 at t/c 0.277, η 0.088; and on 2026-12-15 with t/c up to 0.3:
//! α_onset −0.177° vs −0.166° where the wing is partly stalled at α = 0, U c0/ν 3.9e5):
//! reported to the lead, seeds in the tests branch's readme note. On 2026-12-15 (branch
//! fastpath2, src/model/levels.rs) the derived-angle levels became piecewise across their
//! jumps and kinks; with the fast-path property over t/c 0.08–0.3 random search then found
//! (a) α_onset fast −0.4734° vs direct −0.4756° (before: −0.520° vs −0.482°; t/c 0.2975,
//! s 1.036 m, c0 0.205 m, η 0.036, k 5, 28 stations, U c0/ν 4.3e5: covered now), but still
//! (b) C_L,max 1.0990 vs 1.0979 (t/c 0.298, c0 0.05 m, s 1.448 m, η 0.029, k 4, 60
//! stations, U c0/ν 2.8e5; the candidate maxima, not levels.rs) and (c) α_onset −1.4971° vs
//! −1.4846° (t/c 0.292, s 0.2 m, c0 0.355 m, η 0.082, k 10, 50 stations, U c0/ν 1e5), where
//! the direct α_onset itself flips between −1.485° and −1.497° from one speed to the next
//! 0.3 % away (per-station α_st switching branches faster than the speed table resolves;
//! the table's own curve is within 3e-4° of its interpolated levels): the range stays.
//! Later on 2026-12-15 C_L,max became a third value of levels.rs (its sawtooth across the
//! breaks, test `cl_max_follows_the_sawtooth_of_a_thick_small_wing`): over t/c 0.22–0.3,
//! 100 random geometries per round, the code before failed 6 rounds of 6 (4 on C_L,max, up
//! to 1.9e-4; one stall fraction, one α_CLmax), the code after 7 of 12: on the per-query
//! stall fraction (up to 2.3e-4) in 5, C_L (1.9e-4) in 1 and C_L,max (1.15e-4) in 1, the
//! table's own resolution of thick sections' stall angles; so the range stays 0.10–0.22.
//! On 2026-12-24 the table started refining the station-intervals where its cubic misses a
//! fresh search at the middle (mod.rs `REFINE_TOL`; the case of seed 12, t/c 0.298, was
//! 1.4e-3 off in stall fraction over its table): over t/c 0.22–0.3, 9 rounds of 100 (seeds
//! 1–8 and 12, `PROPTEST_RNG_SEED`) then passed. The range in CI stays 0.10–0.22 all the same:
//! 900 cases bound a failure rate only to about 1e-3 per case, and CI's 32 random cases a run
//! would then fail now and then.
//! Properties, each against an independent reference (not the function under test):
//! - every output finite, stall fraction in [0, 1];
//! - stall fraction non-decreasing in |α| at fixed U (the stalled set only grows);
//! - C_L odd in α (the wing is symmetric): C_L(−α) = −C_L(α);
//! - the per-cycle fast path equals the direct computation within the documented
//!   tolerance (1e-4 in C_L, C_L,max and stall fraction, 0.01° in α_onset, α_CLmax and
//!   α_full);
//! - down to chord Reynolds 1e4, fast and direct: no derived angle below 0, α_onset ≤
//!   α_full, and α_onset = 0 where the stall fraction at α = 0 is 1 % or more.

use flipper_lift::model::{Model, ModelParams};
use flipper_lift::params::{Config, ParamValue};
use proptest::prelude::*;

/// A geometry: name = value assignments inside the documented bounds.
fn geometry() -> impl Strategy<Value = Vec<(&'static str, ParamValue)>> {
    geometry_within(0.08..0.3, 0.0..0.12)
}

/// A geometry with thickness ratio and bump amplitude in the given ranges.
fn geometry_within(
    tc: std::ops::Range<f64>,
    eta: std::ops::Range<f64>,
) -> impl Strategy<Value = Vec<(&'static str, ParamValue)>> {
    (
        0.2f64..2.0,  // semi-span, m
        0.05f64..0.6, // root chord, m
        tc,           // thickness ratio
        eta,          // bump amplitude (of the chord)
        1i64..12,     // bump wavenumber
        12i64..33,    // stations (half the station count of the wing)
        4.0f64..12.0, // max speed, m/s
    )
        .prop_map(|(s, c, t, eta, k, n, umax)| {
            vec![
                ("wing.semi_span", ParamValue::Double(s)),
                ("wing.root_chord", ParamValue::Double(c)),
                ("wing.thickness_ratio", ParamValue::Double(t)),
                ("bumps.amplitude", ParamValue::Double(eta)),
                ("bumps.wavenumber", ParamValue::Integer(k)),
                ("numerics.stations", ParamValue::Integer(2 * n)),
                ("numerics.max_speed", ParamValue::Double(umax)),
            ]
        })
}

fn build(g: &[(&'static str, ParamValue)]) -> Result<Model, TestCaseError> {
    let set: Vec<(String, ParamValue)> = g.iter().map(|(n, v)| (n.to_string(), v.clone())).collect();
    let p: ModelParams = Config::default()
        .with(&set)
        .map_err(|e| TestCaseError::fail(format!("{g:?}: {e}")))?
        .model;
    // a valid geometry must build: a refusal here is a failure, not a skip
    Model::new(&p).map_err(|e| TestCaseError::fail(format!("{g:?}: {e}")))
}

/// Flow speeds of chord Reynolds numbers `re` on this wing's root chord.
fn speeds(m: &Model, re: &[f64]) -> Vec<f64> {
    let p = m.params();
    re.iter()
        .map(|r| r * p.fluid.kinematic_viscosity / p.wing.root_chord)
        .collect()
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(32),
        // tests/ has no lib.rs for proptest's default lookup: name the file
        failure_persistence: Some(Box::new(proptest::test_runner::FileFailurePersistence::Direct(
            concat!(env!("CARGO_MANIFEST_DIR"), "/proptest-regressions/prop_model.txt"),
        ))),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn outputs_are_finite_bounded_monotone_and_odd(
        g in geometry(),
        res in prop::collection::vec(1e5f64..1e6, 4),
        alphas in prop::collection::vec(0.0f64..1.5, 24),
    ) {
        let m = build(&g)?;
        for u in speeds(&m, &res) {
            let mut sorted = alphas.clone();
            sorted.sort_by(f64::total_cmp);
            let mut prev = 0.0f64;
            for &a in &sorted {
                let p = m.evaluate(u, a).map_err(|e| TestCaseError::fail(format!("{e}")))?;
                let n = m.evaluate(u, -a).map_err(|e| TestCaseError::fail(format!("{e}")))?;
                for (name, x) in [
                    ("lift", p.lift), ("lift_coefficient", p.lift_coefficient),
                    ("stall_fraction", p.stall_fraction), ("stall_margin", p.stall_margin),
                    ("onset_margin", p.onset_margin), ("lift_slope", p.lift_slope),
                    ("validity_number", p.validity_number), ("drag", p.drag),
                    ("root_bending_moment", p.root_bending_moment),
                    ("span_center_of_pressure", p.span_center_of_pressure),
                ] {
                    prop_assert!(x.is_finite(), "{name} = {x} at U {u}, alpha {a}");
                }
                prop_assert!((0.0..=1.0).contains(&p.stall_fraction), "stall fraction {}", p.stall_fraction);
                // monotone up to the rounding of a sum over the stations
                prop_assert!(p.stall_fraction >= prev - 1e-12,
                    "stall fraction fell from {prev} to {} at U {u}, alpha {a}", p.stall_fraction);
                prev = p.stall_fraction;
                // odd: the same magnitude to rounding (1e-12 relative)
                let tol = 1e-12 * p.lift_coefficient.abs().max(1e-300);
                prop_assert!((n.lift_coefficient + p.lift_coefficient).abs() <= tol,
                    "C_L({a}) = {} but C_L(-{a}) = {}", p.lift_coefficient, n.lift_coefficient);
                prop_assert_eq!(n.stall_fraction.to_bits(), p.stall_fraction.to_bits());
            }
        }
    }

    #[test]
    fn the_fast_path_agrees_with_the_direct_computation(
        g in geometry_within(0.1..0.22, 0.0..0.12),
        points in prop::collection::vec((1e5f64..1e6, -0.6f64..0.6), 6),
    ) {
        let m = build(&g)?;
        for (re, a) in points {
            let u = speeds(&m, &[re])[0];
            let f = m.evaluate(u, a).map_err(|e| TestCaseError::fail(format!("{e}")))?;
            let d = m.evaluate_direct(u, a).map_err(|e| TestCaseError::fail(format!("{e}")))?;
            // the documented fast-path tolerance (Model docs, MODEL.md)
            prop_assert!((f.lift_coefficient - d.lift_coefficient).abs() <= 1e-4,
                "C_L fast {} direct {} at U {u}, alpha {a}", f.lift_coefficient, d.lift_coefficient);
            prop_assert!((f.stall_fraction - d.stall_fraction).abs() <= 1e-4,
                "stall fraction fast {} direct {} at U {u}, alpha {a}", f.stall_fraction, d.stall_fraction);
            let deg = 0.01f64.to_radians() + 1e-12;
            for (name, x, y) in [
                ("alpha_onset", f.summary.alpha_onset, d.summary.alpha_onset),
                ("alpha_full", f.summary.alpha_full, d.summary.alpha_full),
            ] {
                prop_assert!((x - y).abs() <= deg, "{name} fast {x} direct {y} at U {u}");
            }
            // α_CLmax too (until 2026-12-25 only "C_L at the fast α_CLmax is the maximum to
            // 1e-4" where two local maxima tie, found 0.023° apart at t/c 0.158, k = 1; now the
            // table holds the per-cycle curve's own α_CLmax there, src/model/mod.rs TieSegment)
            let (x, y) = (f.summary.alpha_clmax, d.summary.alpha_clmax);
            prop_assert!((x - y).abs() <= deg, "alpha_clmax fast {x} direct {y} at U {u}");
            prop_assert!((f.summary.cl_max - d.summary.cl_max).abs() <= 1e-4,
                "cl_max fast {} direct {} at U {u}", f.summary.cl_max, d.summary.cl_max);
        }
    }

    /// MODEL.md §6: α_onset and α_full are where the stall fraction *first* reaches 1 % and
    /// 99 % as |α| grows from 0, and α_CLmax is an |α|: none is ever negative, and α_onset ≤
    /// α_full (the stall fraction does not fall). Down to chord Reynolds 1e4, where the wing
    /// is partly stalled at α = 0: where the direct stall fraction at α = 0 is already 1 %
    /// or more, the direct α_onset is exactly 0 (the reference: the model's stall fraction
    /// at α = 0, another output), and the fast one too to the documented 0.01°. Until
    /// 2026-12-24 the sweep returned levels reached on cells whose reconstructed stall
    /// angle dips below 0 (down to −1.5° here).
    #[test]
    fn derived_angles_are_never_negative_even_where_stalled_at_zero_angle(
        g in geometry(),
        res in prop::collection::vec(1e4f64..1e6, 4),
    ) {
        let m = build(&g)?;
        for u in speeds(&m, &res) {
            let f = m.evaluate(u, 0.0).map_err(|e| TestCaseError::fail(format!("{e}")))?;
            let d = m.evaluate_direct(u, 0.0).map_err(|e| TestCaseError::fail(format!("{e}")))?;
            for (label, s) in [("fast", f.summary), ("direct", d.summary)] {
                prop_assert!(
                    s.alpha_onset >= 0.0 && s.alpha_full >= s.alpha_onset && s.alpha_clmax >= 0.0,
                    "{label} at U {u}: {s:?}"
                );
            }
            if d.stall_fraction >= 0.01 {
                prop_assert_eq!(d.summary.alpha_onset, 0.0, "U {}: stall fraction {}", u, d.stall_fraction);
                prop_assert!(f.summary.alpha_onset <= 0.01f64.to_radians(),
                    "fast alpha_onset {} at U {u}, stall fraction {} at 0", f.summary.alpha_onset, d.stall_fraction);
            }
        }
    }
}
