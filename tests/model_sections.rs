//! Exact Joukowski sections (MODEL.md §3) and the literal Stratford criterion (§4).

use flipper_lift::model::joukowski::Section;
use flipper_lift::model::roots::golden_max;
use flipper_lift::model::stratford::{f_hat, separation, Rule, Thresholds};
use std::f64::consts::PI;

/// Dense sampling of the profile: (min x, max x, max thickness), chord-normalised.
fn sampled_geometry(s: &Section) -> (f64, f64, f64) {
    let n = 400_000;
    let (mut xmin, mut xmax, mut ymax) = (f64::MAX, f64::MIN, 0.0f64);
    for i in 0..=n {
        let (x, y) = s.point(PI * i as f64 / n as f64);
        xmin = xmin.min(x);
        xmax = xmax.max(x);
        ymax = ymax.max(y);
    }
    (xmin, xmax, 2.0 * ymax)
}

#[test]
fn exact_thickness_ratio_and_chord() {
    // MODEL.md: t/c = 0.23 needs eps ~ 0.21725; the first-order eps = (4/(3 sqrt 3)) t/c
    // gives a real t/c of only 0.194
    let s = Section::with_thickness_ratio(0.23).unwrap();
    assert!((s.eps - 0.21725).abs() < 5e-5, "eps {}", s.eps);
    let first = Section::new(4.0 / (3.0 * 3f64.sqrt()) * 0.23);
    assert!(
        (first.thickness_ratio() - 0.194).abs() < 5e-4,
        "{}",
        first.thickness_ratio()
    );
    for tc in [0.05, 0.12, 0.23, 0.3, 0.45] {
        let s = Section::with_thickness_ratio(tc).unwrap();
        let (xmin, xmax, t) = sampled_geometry(&s);
        // chord from the leading edge (phi = pi) to the cusp (phi = 0), normalised to 1
        assert!(
            xmin.abs() < 1e-12 && (xmax - 1.0).abs() < 1e-12,
            "tc {tc}: x in [{xmin}, {xmax}]"
        );
        assert!((t - tc).abs() < 1e-9, "tc {tc}: sampled thickness {t}");
        let chord = 2.0 + (1.0 + 2.0 * s.eps) + 1.0 / (1.0 + 2.0 * s.eps);
        assert!((s.chord_map() - chord).abs() < 1e-15);
    }
}

/// The largest y of the top surface by the crate's golden-section search over φ (y(φ) is
/// unimodal on (0, π)), from the profile's points alone: the reference for the closed form.
fn searched_thickness(s: &Section) -> f64 {
    let y = |phi: f64| s.point(phi).1;
    2.0 * y(golden_max(y, 1e-9, PI - 1e-9, 1e-13))
}

#[test]
fn closed_form_thickness_matches_a_search_over_the_profile() {
    // The search's own error: y is flat at its maximum (an error δ in φ costs ~δ² there),
    // but 1 − 1/|ζ|² in `point` loses ~1e-16/ε relative: 1e-12 covers ε ≥ 1e-3. Where
    // the profile is thick the two agree to a few ulps.
    for eps in [1e-3, 0.01, 0.05, 0.1, 0.21725, 0.3, 0.5, 1.0, 2.0, 5.0, 50.0] {
        let s = Section::new(eps);
        let (closed, searched) = (s.thickness_ratio(), searched_thickness(&s));
        let tol = if eps >= 0.05 { 4e-15 } else { 1e-12 };
        assert!(
            (closed / searched - 1.0).abs() < tol,
            "eps {eps}: closed form {closed}, search {searched}"
        );
    }
}

#[test]
fn symmetric_section_has_no_lift_at_zero_incidence() {
    let s = Section::with_thickness_ratio(0.23).unwrap();
    assert!(s.pressure_lift_coefficient(0.0, 4096).abs() < 1e-12);
}

#[test]
fn surface_pressure_integrates_to_the_exact_kutta_lift() {
    for tc in [0.1, 0.23, 0.35] {
        let s = Section::with_thickness_ratio(tc).unwrap();
        for deg in [1.0f64, 5.0, 10.0, 20.0] {
            let a = deg.to_radians();
            let from_pressure = s.pressure_lift_coefficient(a, 4096);
            let kutta = s.kutta_lift_coefficient(a);
            assert!(
                (from_pressure - kutta).abs() < 1e-10 * kutta,
                "tc {tc} alpha {deg}: {from_pressure} vs {kutta}"
            );
        }
    }
    // and the thin-section limit is 2 pi alpha; Eq. (1)'s (1 + T) is the thickness correction
    let thin = Section::with_thickness_ratio(0.01).unwrap();
    let a = 0.01;
    let cl = thin.kutta_lift_coefficient(a);
    assert!((cl / (2.0 * PI * a) - 1.0 - 4.0 / (3.0 * 3f64.sqrt()) * 0.01).abs() < 2e-4);
}

#[test]
fn analytic_pressure_gradient_matches_finite_differences() {
    let s = Section::with_thickness_ratio(0.23).unwrap();
    let a = 0.15;
    for phi in [0.01, 0.1, 0.5, 1.0, 2.0, 2.8] {
        let h = 1e-6 * phi;
        let (p0, p1) = (s.surface(phi - h, a), s.surface(phi + h, a));
        let fd = (p1.cp - p0.cp) / (p1.x - p0.x);
        let an = s.surface(phi, a).dcp_dx;
        assert!(
            (fd - an).abs() < 1e-5 * an.abs().max(1.0),
            "phi {phi}: fd {fd} vs analytic {an}"
        );
    }
}

#[test]
fn speed_matches_the_textbook_formula() {
    let s = Section::with_thickness_ratio(0.23).unwrap();
    let eps = s.eps;
    let a = 0.2;
    for phi in [0.3, 1.0, 2.0, 3.0] {
        // zeta = -eps + (1+eps) e^{i phi}; |1 - zeta^-2|^2 computed in complex arithmetic
        let (zr, zi) = (-eps + (1.0 + eps) * f64::cos(phi), (1.0 + eps) * f64::sin(phi));
        let r2 = zr * zr + zi * zi;
        // zeta^-2 = conj(zeta)^2 / |zeta|^4
        let (cr, ci) = (zr * zr - zi * zi, -2.0 * zr * zi);
        let (hr, hi) = (1.0 - cr / (r2 * r2), -ci / (r2 * r2));
        let q = 4.0 * (f64::sin(phi - a) + a.sin()).powi(2) / (hr * hr + hi * hi);
        assert!((s.speed_squared(phi, a) - q).abs() < 1e-12 * q, "phi {phi}");
    }
}

fn thresholds() -> Thresholds {
    // root chord of the humpback flipper at the paper's 2.6 m/s in sea water
    Thresholds::new(2.6, 0.751420, 1.35e-6)
}

#[test]
fn no_separation_at_zero_incidence_and_it_creeps_forward() {
    let s = Section::with_thickness_ratio(0.23).unwrap();
    let sep = separation(&s, 0.0, thresholds()).unwrap();
    assert_eq!(sep.x_s, 1.0);
    assert_eq!(sep.rule, Rule::None);
    let mut prev = 1.0;
    for i in 1..=80 {
        let ae = (i as f64 * 0.25).to_radians();
        let x = separation(&s, ae, thresholds()).unwrap().x_s;
        assert!(
            x < prev,
            "x_s/c must decrease with alpha_e: {x} at {} deg after {prev}",
            ae.to_degrees()
        );
        if (2.0..=15.0).contains(&ae.to_degrees()) {
            // MODEL.md: the cusp puts x_s/c between about 0.95 and 0.999
            assert!((0.95..0.9995).contains(&x), "x_s/c = {x} at {} deg", ae.to_degrees());
        }
        prev = x;
    }
}

#[test]
fn the_separation_point_is_where_f_reaches_the_threshold() {
    let s = Section::with_thickness_ratio(0.23).unwrap();
    let th = thresholds();
    for deg in [3.0f64, 8.0, 12.0] {
        let ae = deg.to_radians();
        let sep = separation(&s, ae, th).unwrap();
        let f = f_hat(&s, sep.phi, ae);
        assert!((f - th.separate).abs() < 1e-9, "F at x_s = {f} vs {}", th.separate);
        // and F stays below the threshold between the suction peak and x_s
        let peak = s.suction_peak(ae);
        for i in 1..200 {
            let phi = sep.phi + (peak - sep.phi) * i as f64 / 200.0;
            assert!(
                f_hat(&s, phi, ae) < th.separate,
                "{deg} deg: F above threshold upstream at phi {phi}"
            );
        }
    }
}

#[test]
fn speed_only_scales_the_thresholds() {
    // F ~ U^(-1/10): a 10x faster flow equals a threshold 10^(1/10) higher
    let t1 = Thresholds::new(1.0, 0.5, 1.35e-6);
    let t10 = Thresholds::new(10.0, 0.5, 1.35e-6);
    assert!((t10.separate / t1.separate - 10f64.powf(0.1)).abs() < 1e-14);
    assert!((t1.separate / t1.marginal - 0.40 / 0.35).abs() < 1e-14);
    // faster flow (higher Re) delays separation
    let s = Section::with_thickness_ratio(0.23).unwrap();
    let ae = 0.15;
    assert!(separation(&s, ae, t10).unwrap().x_s > separation(&s, ae, t1).unwrap().x_s);
}

#[test]
fn suction_peak_is_the_maximum_of_the_surface_speed() {
    // against a brute-force scan on 200 000 points
    for tc in [0.15, 0.23, 0.3] {
        let s = Section::with_thickness_ratio(tc).unwrap();
        for deg in [0.0f64, 2.0, 6.0, 12.0, 20.0, 30.0, 45.0] {
            let ae = deg.to_radians();
            let n = 200_000;
            let (mut best_phi, mut best_q) = (0.0, f64::MIN);
            for i in 1..n {
                let phi = PI * i as f64 / n as f64;
                let q = s.speed_squared(phi, ae);
                if q > best_q {
                    best_q = q;
                    best_phi = phi;
                }
            }
            let phi = s.suction_peak(ae);
            assert!(
                (phi - best_phi).abs() < 2.0 * PI / n as f64,
                "tc {tc} alpha {deg}: {phi} vs {best_phi}"
            );
            assert!(s.speed_squared(phi, ae) >= best_q - 1e-12);
        }
    }
}

#[path = "model_cases.rs"]
mod cases;

/// Every station of a built wing carries the section of its own t/c = (t0/c0)/(1 + ηS):
/// the sections are solved once per run of equal t/c on all cores and handed back to the
/// stations in order (wing.rs). Checked against MODEL.md §3's sampled thickness, for bumps
/// in θ (the paper's flipper) and along the span (every station its own t/c).
#[test]
fn every_station_has_the_section_of_its_own_thickness_ratio() {
    use flipper_lift::model::{Model, ModelParams};
    for (name, p) in [("default", ModelParams::default()), ("hydrofoil", cases::hydrofoil())] {
        let m = Model::without_table(&p, flipper_lift::model::Downwash::Full).unwrap();
        let tc0 = p.wing.thickness_ratio;
        let mut distinct = 0;
        for (j, st) in m.stations().iter().enumerate() {
            // the station's t/c from its geometry: t0 / (c0 (1 + ηS)) = tc0 / (1 + ηS)
            let tc = tc0 / (1.0 + p.bumps.amplitude * st.shape);
            assert!((st.thickness_ratio - tc).abs() <= 1e-15 * tc, "{name} station {j}");
            let t = 2.0
                * (0..=20_000)
                    .map(|i| st.section.point(PI * i as f64 / 20_000.0).1)
                    .fold(0.0, f64::max);
            assert!(
                (t - tc).abs() < 1e-7,
                "{name} station {j}: section t/c {t}, station t/c {tc}"
            );
            if j > 0 && st.thickness_ratio != m.stations()[j - 1].thickness_ratio {
                distinct += 1;
            }
        }
        assert!(distinct > 10, "{name}: only {distinct} changes of t/c along the span");
    }
}
