//! Calibration, section stall, lift and the derived angles (MODEL.md §5–§8), against the
//! paper's stated behaviour and against closed forms.

use flipper_lift::model::joukowski::Section;
use flipper_lift::model::{CalibrationMode, Downwash, GeometryError, Model, ModelParams, QueryError};

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// A model for direct curves only (no speed table: these tests compare curves).
fn curves(p: &ModelParams) -> Model {
    Model::without_speed_table(p, Downwash::Full).unwrap()
}

#[test]
fn smooth_wing_stalls_everywhere_at_the_calibration_angle() {
    let m = Model::new(&ModelParams::smooth()).unwrap();
    let cal = deg(12.0);
    for u in [0.3, 1.0, 2.6, 10.0] {
        let a = m.stall_angles(u).unwrap();
        let worst = a.iter().map(|x| (x - cal).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "U = {u}: a station stalls {worst} rad away from 12 deg");
        let below = m.evaluate(u, cal - deg(0.01)).unwrap();
        let above = m.evaluate(u, cal + deg(0.01)).unwrap();
        assert_eq!(below.stall_fraction, 0.0);
        assert!((above.stall_fraction - 1.0).abs() < 1e-12);
        assert!((below.lift_coefficient - m.attached_lift_slope() * (cal - deg(0.01))).abs() < 1e-9);
        // a stalled wing keeps C_l,post = 0.6 everywhere
        assert!((above.lift_coefficient - 0.6).abs() < 1e-12);
        let s = below.summary;
        for v in [s.alpha_onset, s.alpha_clmax, s.alpha_full] {
            assert!(
                (v - cal).abs() < deg(1e-4),
                "U = {u}: derived angle {} deg",
                v.to_degrees()
            );
        }
    }
}

#[test]
fn fixed_speed_calibration_has_the_literal_reynolds_dependence() {
    let mut p = ModelParams::smooth();
    p.stall.calibration_mode = CalibrationMode::FixedSpeed;
    let m = curves(&p);
    let onset = |u: f64| m.curve(u, &[0.0]).unwrap().summary.alpha_onset.to_degrees();
    // exactly at the calibration speed; MODEL.md: near 6.5–8 deg at 1 m/s, near 16 deg at 6 m/s
    assert!((onset(2.6) - 12.0).abs() < 1e-4, "{}", onset(2.6));
    let (o1, o6) = (onset(1.0), onset(6.0));
    assert!((6.0..8.5).contains(&o1), "1 m/s: {o1}");
    assert!((15.0..17.5).contains(&o6), "6 m/s: {o6}");
}

#[test]
fn troughs_stall_before_bumps() {
    // eta = 0.1, k = 36: stations near the root at a trough (S = -1) and at a bump (S = +1)
    let m = curves(&ModelParams::default().with_bumps(0.1, 36));
    let a = m.stall_angles(2.6).unwrap();
    let st = m.stations();
    let (mut trough, mut bump) = ((f64::MAX, 0), (f64::MIN, 0));
    for (j, s) in st.iter().enumerate() {
        if s.theta.to_degrees() < 60.0 {
            continue; // the root half of the flipper
        }
        if s.shape < -0.99 && a[j] < trough.0 {
            trough = (a[j], j);
        }
        if s.shape > 0.99 && a[j] > bump.0 {
            bump = (a[j], j);
        }
    }
    assert!(
        trough.0 < deg(12.0) && bump.0 > deg(12.0),
        "trough {} bump {}",
        trough.0.to_degrees(),
        bump.0.to_degrees()
    );
    // every trough station near the root stalls before every bump station there
    let max_trough = st
        .iter()
        .zip(&a)
        .filter(|(s, _)| s.theta.to_degrees() > 60.0 && s.shape < -0.9)
        .map(|(_, a)| *a)
        .fold(f64::MIN, f64::max);
    let min_bump = st
        .iter()
        .zip(&a)
        .filter(|(s, _)| s.theta.to_degrees() > 60.0 && s.shape > 0.9)
        .map(|(_, a)| *a)
        .fold(f64::MAX, f64::min);
    assert!(
        max_trough < min_bump,
        "troughs up to {} deg, bumps from {} deg",
        max_trough.to_degrees(),
        min_bump.to_degrees()
    );
}

#[test]
fn local_stall_angle_falls_monotonically_with_thickness_ratio() {
    // Fig. 3(a)
    let m = curves(&ModelParams::smooth());
    let mut prev = f64::MAX;
    for i in 0..=20 {
        let tc = 0.18 + 0.005 * i as f64;
        let a = m.local_stall_angle(tc, 2.6).unwrap();
        assert!(
            a < prev,
            "t/c {tc}: {} deg after {} deg",
            a.to_degrees(),
            prev.to_degrees()
        );
        prev = a;
    }
    // the smooth wing's own t/c stalls at alpha_cal
    assert!((m.local_stall_angle(0.23, 2.6).unwrap() - deg(12.0)).abs() < 1e-9);
}

#[test]
fn bumps_start_stall_earlier_finish_later_and_flatten_the_curve() {
    let mut prev_clmax = f64::MAX;
    let mut prev_full = 0.0;
    for eta in [0.0, 0.025, 0.05, 0.12] {
        let m = curves(&ModelParams::default().with_bumps(eta, 16));
        let s = m.curve(2.6, &[0.0]).unwrap().summary;
        if eta > 0.0 {
            assert!(
                s.alpha_onset < deg(12.0),
                "eta {eta}: onset {}",
                s.alpha_onset.to_degrees()
            );
            assert!(
                s.alpha_full > deg(12.0),
                "eta {eta}: full {}",
                s.alpha_full.to_degrees()
            );
        }
        assert!(
            s.cl_max < prev_clmax + 1e-12,
            "eta {eta}: C_L,max {} after {}",
            s.cl_max,
            prev_clmax
        );
        assert!(
            s.alpha_full >= prev_full,
            "eta {eta}: alpha_full {}",
            s.alpha_full.to_degrees()
        );
        prev_clmax = s.cl_max;
        prev_full = s.alpha_full;
    }
}

#[test]
fn bump_wavelength_has_little_influence() {
    // Fig. 4(a): 8 bumps (k = 16) against 4 bumps (k = 8) at the same amplitude
    for eta in [0.025, 0.05, 0.12] {
        let s16 = curves(&ModelParams::default().with_bumps(eta, 16))
            .curve(2.6, &[0.0])
            .unwrap()
            .summary;
        let s8 = curves(&ModelParams::default().with_bumps(eta, 8))
            .curve(2.6, &[0.0])
            .unwrap()
            .summary;
        assert!(
            (s16.cl_max - s8.cl_max).abs() < 0.05 * s16.cl_max,
            "eta {eta}: {} vs {}",
            s16.cl_max,
            s8.cl_max
        );
    }
}

#[test]
fn non_uniform_downwash_delays_the_end_of_stall() {
    // Fig. 3(b): eta = 0.1, k = 36, full against uniform (g = g_smooth) downwash
    let p = ModelParams::default().with_bumps(0.1, 36);
    let full = Model::without_speed_table(&p, Downwash::Full)
        .unwrap()
        .curve(2.6, &[0.0])
        .unwrap()
        .summary;
    let uni = Model::without_speed_table(&p, Downwash::Uniform)
        .unwrap()
        .curve(2.6, &[0.0])
        .unwrap()
        .summary;
    assert!(
        full.alpha_full > uni.alpha_full + deg(0.5),
        "full {} uniform {}",
        full.alpha_full.to_degrees(),
        uni.alpha_full.to_degrees()
    );
}

#[test]
fn trough_has_the_deeper_suction_peak() {
    // Fig. 2: alpha = 6 deg, eta = 0.1, k = 36: trough section theta = 85 deg against the root bump
    let p = ModelParams::default().with_bumps(0.1, 36);
    let m = curves(&p);
    let min_cp = |theta_deg: f64| {
        let th = theta_deg.to_radians();
        let shape = (36.0 * th).cos();
        let tc = 0.23 / (1.0 + 0.1 * shape);
        let s = Section::with_thickness_ratio(tc).unwrap();
        let ae = deg(6.0) * m.g(th);
        let peak = s.suction_peak(ae);
        s.surface(peak, ae).cp
    };
    let (trough, bump) = (min_cp(85.0), min_cp(90.0));
    assert!(trough < bump - 0.05, "trough C_p,min {trough} vs bump {bump}");
}

#[test]
fn lift_is_odd_and_stall_even_in_alpha() {
    let m = Model::new(&ModelParams::default()).unwrap();
    for u in [0.7, 2.6, 9.0] {
        for d in [0.5, 5.0, 9.0, 11.0, 14.0, 25.0, 45.0] {
            for f in [Model::evaluate, Model::evaluate_direct] {
                let (p, n) = (f(&m, u, deg(d)).unwrap(), f(&m, u, -deg(d)).unwrap());
                assert_eq!(p.lift_coefficient, -n.lift_coefficient, "U {u} alpha {d}");
                assert_eq!(p.lift, -n.lift);
                assert_eq!(p.stall_fraction, n.stall_fraction);
                assert_eq!(p.lift_slope, n.lift_slope);
                assert_eq!(p.stall_margin, n.stall_margin);
                assert!(p.lift > 0.0);
            }
        }
    }
}

#[test]
fn lift_slope_is_the_derivative_of_the_lift_coefficient() {
    let m = Model::new(&ModelParams::default()).unwrap();
    let u = 2.6;
    for d in [3.0, 7.3, 9.1, 10.7, 13.3, 16.2] {
        let a = deg(d);
        let h = 1e-7;
        let fd = (m.evaluate(u, a + h).unwrap().lift_coefficient - m.evaluate(u, a - h).unwrap().lift_coefficient)
            / (2.0 * h);
        let s = m.evaluate(u, a).unwrap().lift_slope;
        assert!(
            (fd - s).abs() < 1e-3 * s.abs().max(1.0),
            "alpha {d}: slope {s} vs finite difference {fd}"
        );
    }
}

#[test]
fn lift_in_newtons_and_margins() {
    let m = Model::new(&ModelParams::default()).unwrap();
    let p = m.evaluate(2.6, deg(5.0)).unwrap();
    let q = 0.5 * 1025.0 * 2.6 * 2.6;
    assert!((p.lift - q * m.planform_area() * p.lift_coefficient).abs() < 1e-9 * p.lift);
    assert!((p.stall_margin - (p.summary.alpha_clmax - deg(5.0))).abs() < 1e-15);
    assert!((p.onset_margin - (p.summary.alpha_onset - deg(5.0))).abs() < 1e-15);
    assert!(p.flags.is_clear());
    // the validity number of MODEL.md §7 at the root: 4 pi eta |alpha| s / lambda, lambda = 4s/k
    let expect = 4.0 * std::f64::consts::PI * 0.06 * deg(5.0) * 3.6 / (4.0 * 3.6 / 36.0);
    assert!((p.validity_number - expect).abs() < 1e-12);
    // the paper's own Fig. 3(b) case has about 2.4 at the root near 12 deg
    let m = curves(&ModelParams::default().with_bumps(0.1, 36));
    let v = m.evaluate(2.6, deg(12.2)).unwrap().validity_number;
    assert!((v - 2.4).abs() < 0.05, "{v}");
}

#[test]
fn bad_queries_are_errors_and_edges_are_flagged() {
    let m = Model::new(&ModelParams::smooth()).unwrap();
    assert!(matches!(m.evaluate(f64::NAN, 0.1), Err(QueryError::SpeedNotFinite(_))));
    assert!(matches!(
        m.evaluate(f64::INFINITY, 0.1),
        Err(QueryError::SpeedNotFinite(_))
    ));
    assert!(matches!(m.evaluate(0.0, 0.1), Err(QueryError::SpeedNotPositive(_))));
    assert!(matches!(m.evaluate(-2.0, 0.1), Err(QueryError::SpeedNotPositive(_))));
    assert!(matches!(m.evaluate(2.0, f64::NAN), Err(QueryError::AngleNotFinite(_))));
    assert!(matches!(
        m.evaluate(2.0, f64::NEG_INFINITY),
        Err(QueryError::AngleNotFinite(_))
    ));
    assert!(matches!(m.evaluate(2.0, deg(90.0)), Err(QueryError::AngleTooLarge(_))));
    assert!(matches!(
        m.evaluate_direct(2.0, -deg(95.0)),
        Err(QueryError::AngleTooLarge(_))
    ));
    assert!(m.curve(2.0, &[0.1, f64::NAN]).is_err());
    let slow = m.evaluate(0.01, 0.1).unwrap();
    assert!(slow.flags.below_speed_floor && slow.lift.is_finite());
    let steep = m.evaluate(2.0, deg(45.0)).unwrap();
    assert!(steep.flags.outside_angle_range && steep.lift_coefficient.is_finite());
    let fast = m.evaluate(50.0, 0.1).unwrap();
    assert!(fast.flags.above_max_speed && fast.lift.is_finite());
    for u in [0.01, 0.05, 1.0, 19.99, 20.0, 50.0, 1e6] {
        for a in [-1.5, -0.5, 0.0, 0.3, 1.5] {
            let p = m.evaluate(u, a).unwrap();
            for v in [
                p.lift,
                p.lift_coefficient,
                p.stall_fraction,
                p.stall_margin,
                p.onset_margin,
                p.lift_slope,
            ] {
                assert!(v.is_finite(), "U {u} alpha {a}: {p:?}");
            }
        }
    }
}

#[test]
fn invalid_geometry_names_the_parameter() {
    type Edit = Box<dyn Fn(&mut ModelParams)>;
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(|p| p.wing.semi_span = -1.0), "wing.semi_span"),
        (Box::new(|p| p.wing.root_chord = f64::NAN), "wing.root_chord"),
        (Box::new(|p| p.wing.thickness_ratio = 0.5), "wing.thickness_ratio"),
        (Box::new(|p| p.wing.thickness_ratio = 0.0), "wing.thickness_ratio"),
        (Box::new(|p| p.bumps.amplitude = 1.0), "bumps.amplitude"),
        (
            Box::new(|p| p.fluid.kinematic_viscosity = 0.0),
            "fluid.kinematic_viscosity",
        ),
        (Box::new(|p| p.stall.calibration_angle = 2.0), "stall.calibration_angle"),
        // k ≤ 400 keeps the 24 k automatic stations within the 20 000 allowed explicitly
        (Box::new(|p| p.bumps.modes[0].wavenumber = 401), "bumps.wavenumber"),
        (Box::new(|p| p.bumps.modes[0].wavenumber = 0), "bumps.wavenumber"),
        (Box::new(|p| p.numerics.stations = 20001), "numerics.stations"),
    ];
    for (f, name) in cases {
        let mut p = ModelParams::default();
        f(&mut p);
        match Model::new(&p) {
            Err(e @ GeometryError::OutOfRange { .. }) => assert!(e.to_string().contains(name), "{e}"),
            other => panic!("{name}: expected an out-of-range error, got {other:?}"),
        }
    }
}
