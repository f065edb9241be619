//! The per-cycle path (speed table + interpolation) against the direct computation (a
//! fresh separation search at every station at exactly that speed), MODEL.md §4–§6.
//!
//! Tolerances are the issue's: 1e-4 in C_L and stall fraction, 0.01° in the derived angles.
//! Speeds are chosen between table nodes and between the nodes of the finer derived-angle
//! grid (where interpolation error is largest), plus the ends of the table; both signs of α.
//!
//! Between table nodes most stations' α_st(U) is a smooth function interpolated by a cubic
//! in ln U; where a station's α_st breaks in speed (it leaves the state "separated as
//! α_e → 0", or jumps to another branch of x_s/c = x_crit), the break is located at build
//! time and the station is interpolated one-sidedly (src/model/breaks.rs). Without that,
//! the worst differences were 2e-2 below 0.4 m/s, 1.3e-3 with fixed_speed calibration and
//! 1.3e-4 for eta = 0.1; with it every case below meets the tolerances over the
//! whole table range 0.05…20 m/s. Measured worst (2026-12-13): humpback 2.0e-5 in C_L,
//! 9.5e-5 in stall fraction (both below 0.4 m/s), 1.7e-3°; fixed_speed 1.5e-6, 7.5e-3°;
//! eta = 0.1 9e-7, 2.9e-6, 2.3e-4°.
//!
//! Since 2026-12-15 each branch next to a break is interpolated in ln of the distance to it
//! and sampled geometrically towards it (breaks.rs): small chords at low speed (chord Re
//! below 2e4) leave α_st = 0 with a jump and a steep τ^{1/4}-like rise that a cubic in ln U
//! missed by up to 6e-2 rad at a station. Measured worst then: humpback 2.1e-5 / 9.5e-5 /
//! 1.0e-3°; fixed_speed 2.3e-6 / 4.8e-6 / 7.5e-3°; eta = 0.1 1.2e-5 / 4.9e-5 / 7.6e-4°.
//!
//! Not covered by these speeds: within 1.5e-8 of a table interval of a located break (the
//! bisection's resolution, `breaks::HALVINGS`) the station concerned can still be on the
//! wrong side.

use flipper_lift::model::{CalibrationMode, Model, ModelParams};
use flipper_lift::params::{Config, ParamValue};

/// Speeds between nodes: at 0.37 and 0.5 of table intervals (the 0.37 points fall between
/// derived-angle sub-nodes too).
fn off_node_speeds(m: &Model, min_speed: f64) -> Vec<f64> {
    let s = m.table_speeds();
    let mut v = Vec::new();
    for i in 0..s.len() - 1 {
        for f in [0.37, 0.5] {
            let u = (s[i].ln() + f * (s[i + 1].ln() - s[i].ln())).exp();
            if u >= min_speed {
                v.push(u);
            }
        }
    }
    v.push(2.6);
    v.push(s[s.len() - 1] * 0.9999);
    v
}

struct Worst {
    cl: f64,
    sf: f64,
    angle_deg: f64,
    cd: f64,
    cl_max: f64,
}

fn compare(m: &Model, speeds: &[f64]) -> Worst {
    let alphas: Vec<f64> = (-50..=50).map(|i| (i as f64 * 0.6).to_radians()).collect();
    let mut w = Worst {
        cl: 0.0,
        sf: 0.0,
        angle_deg: 0.0,
        cd: 0.0,
        cl_max: 0.0,
    };
    for &u in speeds {
        let direct = m.curve(u, &alphas).unwrap();
        for p in &direct.points {
            let fast = m.evaluate(u, p.alpha).unwrap();
            w.cl = w.cl.max((fast.lift_coefficient - p.lift_coefficient).abs());
            w.sf = w.sf.max((fast.stall_fraction - p.stall_fraction).abs());
            w.cd = w.cd.max((fast.drag_coefficient - p.drag_coefficient).abs());
        }
        let fast = m.evaluate(u, 0.1).unwrap().summary;
        let d = direct.summary;
        for (a, b) in [
            (fast.alpha_onset, d.alpha_onset),
            (fast.alpha_clmax, d.alpha_clmax),
            (fast.alpha_full, d.alpha_full),
        ] {
            w.angle_deg = w.angle_deg.max((a - b).abs().to_degrees());
        }
        w.cl_max = w.cl_max.max((fast.cl_max - d.cl_max).abs());
    }
    w
}

/// Asserts the worst differences over the whole table range against `tol` (C_L and stall
/// fraction) and `tol_deg` (derived angles).
fn check(m: &Model, label: &str, tol: f64, tol_deg: f64) {
    check_cd(m, label, tol, tol_deg, 1e-5)
}

/// As [`check`], with C_D within `tol_cd` (issue 8: 1e-5).
fn check_cd(m: &Model, label: &str, tol: f64, tol_deg: f64, tol_cd: f64) {
    let (breaks, overridden) = m.table_breaks();
    let w = compare(m, &off_node_speeds(m, 0.0));
    eprintln!(
        "{label} (0.05..20 m/s, {breaks} breaks, {overridden} one-sided intervals): worst |dC_L| = {:.2e}, \
         |d stall fraction| = {:.2e}, |d angle| = {:.2e} deg, |dC_D| = {:.2e}, |dC_L,max| = {:.2e}",
        w.cl, w.sf, w.angle_deg, w.cd, w.cl_max
    );
    assert!(w.cd <= tol_cd, "{label}: |dC_D| {}", w.cd);
    // C_L,max (published in lift_curve) to the C_L tolerance
    assert!(
        w.cl <= tol && w.sf <= tol && w.cl_max <= tol,
        "{label}: |dC_L| {} |dsf| {} |dC_L,max| {}",
        w.cl,
        w.sf,
        w.cl_max
    );
    assert!(
        w.angle_deg <= tol_deg,
        "{label}: derived angles off by {} deg",
        w.angle_deg
    );
}

#[test]
fn fast_path_matches_direct_humpback_current_speed() {
    let m = Model::new(&ModelParams::default()).unwrap();
    // the default geometry has breaks to handle (low speeds, tips): the test exercises them
    assert!(m.table_breaks().0 > 0);
    check(&m, "humpback current_speed", 1e-4, 0.01);
}

#[test]
fn fast_path_matches_direct_fixed_speed_calibration() {
    let mut p = ModelParams::default();
    p.stall.calibration_mode = CalibrationMode::FixedSpeed;
    let m = Model::new(&p).unwrap();
    check(&m, "humpback fixed_speed", 1e-4, 0.01);
}

#[test]
fn fast_path_matches_direct_paper_fig3b_wing() {
    // eta = 0.1, k = 36: the paper's Fig. 3(b) case, far from the default geometry
    let m = Model::new(&ModelParams::default().with_bumps(0.1, 36)).unwrap();
    check(&m, "eta 0.1 k 36", 1e-4, 0.01);
}

#[path = "model_cases.rs"]
mod planforms;

/// As [`check`], separately below and from `split` m/s: the tolerances from `split`
/// on (derived angles within `high_deg`, the 0.01° where met), the measured looser
/// bounds `low` (C_L and stall fraction, derived angles in degrees, C_D) below it.
fn check_split(m: &Model, label: &str, split: f64, low: (f64, f64, f64), high_deg: f64) {
    let speeds = off_node_speeds(m, 0.0);
    let (lo, hi): (Vec<f64>, Vec<f64>) = speeds.iter().partition(|&&u| u < split);
    let (breaks, overridden) = m.table_breaks();
    for (range, v, (tol, tol_deg, tol_cd)) in [("below", lo, low), ("from", hi, (1e-4, high_deg, 1e-5))] {
        let w = compare(m, &v);
        eprintln!(
            "{label} ({range} {split} m/s, {breaks} breaks, {overridden} one-sided intervals): worst |dC_L| = {:.2e}, \
             |d stall fraction| = {:.2e}, |d angle| = {:.2e} deg, |dC_D| = {:.2e}",
            w.cl, w.sf, w.angle_deg, w.cd
        );
        assert!(
            w.cl <= tol && w.sf <= tol,
            "{label} {range} {split}: |dC_L| {} |dsf| {}",
            w.cl,
            w.sf
        );
        assert!(
            w.angle_deg <= tol_deg,
            "{label} {range} {split}: angles off by {} deg",
            w.angle_deg
        );
        assert!(w.cd <= tol_cd, "{label} {range} {split}: |dC_D| {}", w.cd);
    }
}

#[test]
fn fast_path_matches_direct_rectangular_span_bumps() {
    // issue 8: the tubercled rectangular hydrofoil (λ_b = 0.5 c0, η = 0.06). C_L, stall
    // fraction and C_D meet the issue over the whole range since the branches next to a
    // break are sampled densely towards it and interpolated in ln of the distance (breaks.rs;
    // before: 5.6e-4, 1.9e-3, 1.7e-5 below 0.25 m/s). Below 0.25 m/s the wing is partly
    // stalled at α = 0 (α_onset ≈ −0.95°) and α_onset(U) is a sawtooth: it jumps by
    // 0.025–0.03° each time one of the 70 mm stations leaves the stalled-at-α = 0 state.
    // Until 2026-12-15 the derived-angle grid was interpolated in speed across those jumps
    // (α_onset 0.030° off at 0.061 m/s); now α_onset and α_full are interpolated piecewise
    // between the switches of the overrides (src/model/levels.rs). Measured (2026-12-15):
    // below 0.25 m/s 1.8e-5 in C_L, 8.9e-5 in stall fraction, 5.0e-4°, 8.4e-7 in C_D; from
    // 0.25 m/s 5.8e-6, 2.8e-5, 1.0e-3° (α_CLmax was 0.0117° off at 2.6 m/s, a near-tie of
    // C_L maxima; see SMOOTH_CL), 1.3e-7.
    let m = Model::new(&planforms::hydrofoil()).unwrap();
    assert!(m.table_level_pieces().0 > 0, "the sawtooth's jumps are in the table");
    check_split(&m, "rectangular, span bumps", 0.25, (1e-4, 0.01, 1e-5), 0.01);
}

#[test]
fn derived_angles_follow_the_sawtooth_of_the_hydrofoil_below_025() {
    // The sawtooth of α_onset(U) below 0.25 m/s (see above) sampled densely: 24 speeds per
    // table interval (three per derived-angle sub-step), α_onset and α_full against the
    // direct computation within the 0.01°. The fast path jumps at the located break
    // (bisection midpoint), the direct one at the true break: within 3e-5 of a table
    // interval of one they can differ by a whole step; no speed here falls in such a window
    // (the test would show it). Measured worst (2026-12-15): 3.0e-3° (jumps only as knots,
    // no bisection of the steep stretches: 0.021°; before levels.rs: 0.030°).
    //
    // α_CLmax too, within 0.01° at every one of these speeds. Here C_L(α) has local maxima
    // of nearly the same height (0.026° apart at 0.1624 m/s), and α_CLmax jumps from one to
    // the other where their C_L cross. Until 2026-12-25 the fast path put that jump where
    // its interpolated candidates' C_L cross, ~1e-3 m/s later, and was 0.0277° off in
    // between (3 of 271 speeds beyond 0.01°); now the table stores the per-cycle curve's own
    // α_CLmax there (TieSegment in src/model/mod.rs), and the two jumps lie within ~1e-6 in
    // ln U of each other.
    let m = Model::new(&planforms::hydrofoil()).unwrap();
    let s = m.table_speeds();
    let mut worst: f64 = 0.0;
    let (mut worst_clmax, mut n) = ((0.0, 0.0), 0);
    for k in 0..s.len() - 1 {
        for q in 0..24 {
            let u = (s[k].ln() + (q as f64 + 0.5) / 24.0 * (s[k + 1].ln() - s[k].ln())).exp();
            if u >= 0.25 {
                continue;
            }
            let d = m.curve(u, &[0.0]).unwrap().summary;
            let f = m.evaluate(u, 0.0).unwrap().summary;
            n += 1;
            for (a, b) in [(f.alpha_onset, d.alpha_onset), (f.alpha_full, d.alpha_full)] {
                let e = (a - b).abs().to_degrees();
                assert!(e <= 0.01, "U = {u}: {} vs {} deg", a.to_degrees(), b.to_degrees());
                worst = worst.max(e);
            }
            let e = (f.alpha_clmax - d.alpha_clmax).abs().to_degrees();
            assert!(
                e <= 0.01,
                "U = {u}: alpha_CLmax {} vs {} deg",
                f.alpha_clmax.to_degrees(),
                d.alpha_clmax.to_degrees()
            );
            if e > worst_clmax.0 {
                worst_clmax = (e, u);
            }
        }
    }
    eprintln!(
        "hydrofoil below 0.25 m/s, 24 speeds per interval ({n}): worst |d alpha_onset, alpha_full| = {worst:.2e} deg, \
         |d alpha_CLmax| = {:.2e} deg at {:.4} m/s",
        worst_clmax.0, worst_clmax.1
    );
}

#[test]
fn cl_max_follows_the_sawtooth_of_a_thick_small_wing() {
    // A random-search find (tests/prop_model.rs, t/c 0.28, s 0.2 m, c0 0.05 m, nearly
    // smooth, 34 stations): C_L,max(U) rises with a station's branch up to its break at
    // ~8.745 m/s and drops by 1e-3 there, a sawtooth. The candidate maxima's cubic stayed
    // flat through it (8.2e-4 off at 8.744 m/s); carried as a third value of levels.rs,
    // across the break as a knot, it follows (measured 4.4e-6). Sampled every 3 mm/s over
    // 8.66–8.78 m/s against the direct computation, to the C_L tolerance 1e-4.
    let set: Vec<(String, ParamValue)> = vec![
        ("wing.semi_span".into(), ParamValue::Double(0.2)),
        ("wing.root_chord".into(), ParamValue::Double(0.05)),
        ("wing.thickness_ratio".into(), ParamValue::Double(0.2796728702671113)),
        ("bumps.amplitude".into(), ParamValue::Double(0.004428836391013343)),
        ("bumps.wavenumber".into(), ParamValue::Integer(1)),
        ("numerics.stations".into(), ParamValue::Integer(34)),
        ("numerics.max_speed".into(), ParamValue::Double(10.650527509640005)),
    ];
    let m = Model::new(&Config::default().with(&set).unwrap().model).unwrap();
    let mut worst: f64 = 0.0;
    let mut jumped = false;
    let mut last = None;
    for q in 0..=40 {
        let u = 8.66 + 0.003 * q as f64;
        let d = m.curve(u, &[0.0]).unwrap().summary;
        let f = m.evaluate(u, 0.0).unwrap().summary;
        let e = (f.cl_max - d.cl_max).abs();
        assert!(e <= 1e-4, "U = {u}: C_L,max fast {} direct {}", f.cl_max, d.cl_max);
        worst = worst.max(e);
        // the direct curve does have the drop here (the case is what it is said to be)
        if let Some(prev) = last {
            jumped |= prev - d.cl_max > 5e-4;
        }
        last = Some(d.cl_max);
    }
    assert!(jumped, "no drop of the direct C_L,max in 8.66..8.78 m/s");
    eprintln!("thick small wing, 8.66..8.78 m/s: worst |dC_L,max| = {worst:.2e}");
}

#[test]
fn fast_path_matches_direct_tapered_span_bumps() {
    // issue 8: tapered 0.5, span bumps, on a wall
    let m = Model::new(&planforms::uuv_fin()).unwrap();
    check(&m, "tapered 0.5, span bumps, wall", 1e-4, 0.01);
}

#[test]
fn fast_path_matches_direct_table_theta_bumps() {
    // issue 8: a tabulated planform with the paper's theta bumps (k = 16). Measured
    // (2026-12-15): 1.6e-5 in C_L, 5.7e-5 in stall fraction, 1.0e-3°, 4.6e-7 in C_D (before
    // the branches in ln distance: 8.3e-4, 2.1e-3, 0.015°, 2.0e-5 below 0.25 m/s).
    let m = Model::new(&planforms::table_wing()).unwrap();
    check(&m, "table, theta bumps", 1e-4, 0.01);
}

#[test]
fn fast_path_matches_direct_on_thick_sections_beyond_the_property_range() {
    // tests/prop_model.rs asserts the fast path for random geometries of t/c 0.10–0.22 only
    // (coarse random wings of 24–66 stations beyond it exceeded the tolerance now and then, by
    // up to 1.2× in 2 of 6 rounds of 100 on 2026-12-15; 9 rounds of 100 passed on 2026-12-24
    // with steep stretches refined, see the next test). Two shipped shapes made thick, with
    // their own station counts. Measured (2026-12-15): hydrofoil t/c 0.26 1.3e-5 in C_L,
    // 5.9e-5 in stall fraction, 1.2e-3°; flipper t/c 0.28 1.2e-5, 5.1e-5, 1.2e-3°. With 14
    // halvings per break (breaks::HALVINGS, before) the flipper was 2.6e-4 / 4.3e-4 off at
    // α = 0, U = 1.2158 m/s, just past a break where a station leaves α_st = 0.
    let mut hydro = planforms::hydrofoil();
    hydro.wing.thickness_ratio = 0.26;
    let mut flipper = ModelParams::default();
    flipper.wing.thickness_ratio = 0.28;
    for (label, p) in [("hydrofoil, t/c 0.26", hydro), ("humpback, t/c 0.28", flipper)] {
        let m = Model::new(&p).unwrap();
        check(&m, label, 1e-4, 0.01);
    }
}

#[test]
fn a_steep_smooth_stall_angle_is_refined_between_the_table_nodes() {
    // A coarse thick random geometry of tests/prop_model.rs beyond its t/c range (found
    // 2026-12-15, seed 12; semi-span 0.2 m, root chord 0.41 m, t/c 0.298, 24 stations, an
    // aspect ratio of 0.6). Its root station's α_st falls 4–5° per table interval at
    // 0.42–0.48 m/s (32.0°, 28.0°, 23.6°, 18.9° at four nodes), with no break, and the cubic
    // through the nodes missed it by up to 1.6e-4 rad: 2.1e-4 in C_L and 3.3e-4 in stall
    // fraction at α = 27.5°, 1.6e-4 in C_L,max; over the whole table the stall fraction was
    // up to 1.4e-3 off (α ≈ −19°, 0.59 m/s), also where a branch next to a break missed
    // (0.9–1.4 m/s). Such station-intervals are found by a fresh search at the interval's
    // middle and get three more samples (Model docs, REFINE_TOL). Checked at the usual
    // off-node speeds over the whole table, and densely (11 speeds per interval over
    // 0.3–0.7 m/s, where the cubic missed most) per station: α_st within 5e-5 rad (a
    // stall-fraction error of about twice that: 3.3e-4 for the 1.6e-4 miss), C_L and stall
    // fraction within 1e-4.
    let set: Vec<(String, ParamValue)> = [
        ("wing.semi_span", ParamValue::Double(0.2)),
        ("wing.root_chord", ParamValue::Double(0.4063821803172627)),
        ("wing.thickness_ratio", ParamValue::Double(0.2980750385642523)),
        ("bumps.amplitude", ParamValue::Double(0.006117858350258809)),
        ("bumps.wavenumber", ParamValue::Integer(1)),
        ("numerics.stations", ParamValue::Integer(24)),
        ("numerics.max_speed", ParamValue::Double(4.0)),
    ]
    .into_iter()
    .map(|(n, v)| (n.to_string(), v))
    .collect();
    let m = Model::new(&Config::default().with(&set).unwrap().model).unwrap();
    assert!(m.table_refined() > 0, "no station-interval refined");
    check(&m, "thick small wing, t/c 0.298", 1e-4, 0.01);
    let s = m.table_speeds();
    let dense: Vec<f64> = (0..s.len() - 1)
        .flat_map(|i| {
            let (a, b) = (s[i].ln(), s[i + 1].ln());
            (1..12).map(move |k| (a + k as f64 / 12.0 * (b - a)).exp())
        })
        .filter(|u| (0.3..0.7).contains(u))
        .collect();
    let mut worst_st = (0.0f64, 0.0, 0);
    for &u in &dense {
        let fast = m.table_stall_angles(u).unwrap().expect("a speed table");
        for (j, (f, d)) in fast.iter().zip(m.stall_angles(u).unwrap()).enumerate() {
            if (f - d).abs() > worst_st.0 {
                worst_st = ((f - d).abs(), u, j);
            }
        }
    }
    let alphas: Vec<f64> = (-50..=50).map(|i| (i as f64 * 0.6).to_radians()).collect();
    let (mut cl, mut sf, mut cl_max) = (0.0f64, 0.0f64, (0.0f64, 0.0));
    for &u in &dense {
        let c = m.curve(u, &alphas).unwrap();
        for p in &c.points {
            let f = m.evaluate(u, p.alpha).unwrap();
            cl = cl.max((f.lift_coefficient - p.lift_coefficient).abs());
            sf = sf.max((f.stall_fraction - p.stall_fraction).abs());
        }
        // C_L,max (published in lift_curve): where the maximum moves from one local maximum
        // of C_L(alpha) to the other (0.5594 m/s) the derived-angle pieces missed it by
        // 1.33e-4 until they were checked against the candidate maxima (levels.rs, step 3b)
        let e = (m.evaluate(u, 0.0).unwrap().summary.cl_max - c.summary.cl_max).abs();
        if e > cl_max.0 {
            cl_max = (e, u);
        }
    }
    eprintln!(
        "thick small wing, {} speeds in 0.3..0.7 m/s, {} refined station-intervals: worst |d alpha_st| = {:.2e} rad \
         (station {} at {:.4} m/s), |dC_L| = {cl:.2e}, |d stall fraction| = {sf:.2e}, |dC_L,max| = {:.2e} at {:.4} m/s",
        dense.len(),
        m.table_refined(),
        worst_st.0,
        worst_st.2,
        worst_st.1,
        cl_max.0,
        cl_max.1
    );
    assert!(worst_st.0 <= 5e-5, "a station's alpha_st off by {:.2e} rad", worst_st.0);
    assert!(cl <= 1e-4 && sf <= 1e-4, "C_L {cl:.2e} or stall fraction {sf:.2e} off");
    assert!(cl_max.0 <= 1e-4, "C_L,max off by {:.2e} at {} m/s", cl_max.0, cl_max.1);
}

/// The default flipper and the three issue-8 geometries of tests/model_cases.rs.
fn four_geometries() -> [(&'static str, ModelParams); 4] {
    [
        ("default", ModelParams::default()),
        ("hydrofoil", planforms::hydrofoil()),
        ("UUV fin", planforms::uuv_fin()),
        ("table wing", planforms::table_wing()),
    ]
}

#[test]
fn alpha_clmax_matches_the_direct_computation_next_to_every_jump() {
    // α_CLmax is the α of the largest C_L. Where C_L(α) has two local maxima whose C_L cross
    // in speed, it jumps from one to the other (by 0.01–2° on these geometries). Near maximum
    // lift C_L(α) is flat to 1e-5 over 0.1–0.2° with 6–16 local maxima (cell breakpoints)
    // within 3e-5 of the largest, and the candidates' interpolated C_L are off their values
    // on the per-cycle curve by up to a few 1e-6 (their C_L(U) has a kink wherever another
    // cell's breakpoint passes them): alone, they put the jumps where their own C_L cross,
    // away from the direct computation's (until 2026-12-25: 1.4 % of the ln U range
    // 0.05–20 m/s more than 0.01° off on the hydrofoil, up to 0.57°; 0.14–0.43 % on the
    // others). The per-cycle curve itself is right to ~1e-8, the same for neighbouring
    // maxima, and the table now stores its α_CLmax wherever the candidates' pick departs
    // from it by more than 0.003° (TieSegment, src/model/mod.rs), the boundaries bisected to
    // 1.8e-6 in ln U. A scan with the direct jumps bisected (examples/alpha_clmax_ties.rs,
    // 2026-12-25) leaves 3.3e-4 in ln U (0.006 % of the range, widest 6.7e-5) on the
    // hydrofoil and 0.7–1.0e-4 on the others, each at a jump of the direct α_CLmax.
    // Asserted here: at ±1e-4 in ln U of every jump of the fast α_CLmax beyond 0.01° in a
    // scan of 100 000 speeds, both are within 0.01° (the jumps: where the candidates' pick
    // was wrong before; fails with the tie segments left out).
    for (label, p) in four_geometries() {
        let m = Model::new(&p).unwrap();
        let s = m.table_speeds();
        let (lo, hi) = (s[0].ln(), (s[s.len() - 1] * 0.9999).ln());
        let fast = |u: f64| m.evaluate(u, 0.0).unwrap().summary;
        let jumps = planforms::alpha_clmax_jumps(&m, (lo, hi), 100_000);
        let (mut probed, mut worst_deg) = (0, 0.0f64);
        let mut off = Vec::new();
        for &(a, b) in &jumps {
            for v in [a * f64::exp(-1e-4), b * f64::exp(1e-4)] {
                if v.ln() <= lo || v.ln() >= hi {
                    continue;
                }
                probed += 1;
                let f = fast(v);
                let d = m.curve(v, &[0.0]).unwrap().summary;
                let e = (f.alpha_clmax - d.alpha_clmax).abs().to_degrees();
                worst_deg = worst_deg.max(e);
                if e > 0.01 {
                    off.push((v, e));
                }
            }
        }
        eprintln!(
            "{label}: {} jumps of the fast alpha_CLmax beyond 0.01 deg; at {probed} speeds next to them \
             alpha_CLmax at most {worst_deg:.2e} deg from the direct one",
            jumps.len()
        );
        assert!(
            off.is_empty(),
            "{label}: alpha_CLmax more than 0.01 deg off at (U, deg) {off:?}"
        );
    }
}

#[test]
fn fast_path_matches_direct_at_random_speeds_and_angles() {
    // The other fast-path tests sample two fixed positions of every table interval; here a
    // seeded xorshift draws (U, α) anywhere in 0.05–20 m/s (log-uniform) and ±30°, on the
    // default flipper and the three issue-8 geometries: C_L and stall fraction within 1e-4,
    // C_D within 1e-5, the derived angles (α_CLmax among them) within 0.01°, C_L,max within
    // 1e-4. A probe of 300 draws each (2026-12-24): worst |dC_L| 2.7e-6, stall fraction
    // 2.3e-5, C_D 7.6e-8, α_onset/α_full 9.9e-4°, C_L,max 5.7e-6; α_CLmax beyond 0.01° at 7
    // of 300 hydrofoil draws, 1 default, 1 table wing, 0 UUV fin before the tie segments
    // (see the test above), none with them.
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut uniform = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    for (label, p) in four_geometries() {
        let m = Model::new(&p).unwrap();
        let (mut cl, mut sf, mut cd, mut deg, mut clm) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for _ in 0..60 {
            let u = (0.05f64.ln() + uniform() * 400f64.ln()).exp();
            let a = (-30.0 + 60.0 * uniform()).to_radians();
            let f = m.evaluate(u, a).unwrap();
            let d = m.evaluate_direct(u, a).unwrap();
            let (fs, ds) = (f.summary, d.summary);
            cl = cl.max((f.lift_coefficient - d.lift_coefficient).abs());
            sf = sf.max((f.stall_fraction - d.stall_fraction).abs());
            cd = cd.max((f.drag_coefficient - d.drag_coefficient).abs());
            clm = clm.max((fs.cl_max - ds.cl_max).abs());
            for (p, q) in [(fs.alpha_onset, ds.alpha_onset), (fs.alpha_full, ds.alpha_full)] {
                deg = deg.max((p - q).abs().to_degrees());
            }
            deg = deg.max((fs.alpha_clmax - ds.alpha_clmax).abs().to_degrees());
        }
        eprintln!(
            "{label}, 60 random (U, alpha): |dC_L| {cl:.1e}, |d stall fraction| {sf:.1e}, |dC_D| {cd:.1e}, \
             |d alpha_onset, alpha_CLmax, alpha_full| {deg:.1e} deg, |dC_L,max| {clm:.1e}"
        );
        assert!(
            cl <= 1e-4 && sf <= 1e-4 && clm <= 1e-4,
            "{label}: {cl:e} {sf:e} {clm:e}"
        );
        assert!(cd <= 1e-5, "{label}: |dC_D| {cd:e}");
        assert!(deg <= 0.01, "{label}: derived angles {deg} deg off");
    }
}
