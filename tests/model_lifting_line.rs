//! Lifting line (MODEL.md §2) against closed forms, the paper's first-order coefficients,
//! a second method (collocation) and a third (the perturbation series).

use flipper_lift::model::lifting_line::*;
use flipper_lift::model::wing::planform_area;
use flipper_lift::model::{BumpMode, Model, ModelParams};
use std::f64::consts::PI;

fn numbers(p: &ModelParams) -> LiftingLineNumbers {
    LiftingLineNumbers {
        sigma: PI * p.wing.root_chord / (4.0 * p.wing.semi_span),
        t: THICKNESS_FACTOR * p.wing.thickness_ratio,
        eta: p.bumps.amplitude,
    }
}

fn one(k: u32) -> Vec<BumpMode> {
    vec![BumpMode {
        wavenumber: k,
        coefficient: 1.0,
    }]
}

#[test]
fn smooth_wing_has_the_closed_form_g_and_lift_slope() {
    let p = ModelParams::smooth();
    let ll = numbers(&p);
    // MODEL.md table: sigma = 0.163934, T = 0.177054
    assert!((ll.sigma - 0.163934).abs() < 5e-7, "sigma {}", ll.sigma);
    assert!((ll.t - 0.177054).abs() < 5e-7, "T {}", ll.t);
    let b = solve_galerkin(ll, &[], 64).unwrap();
    let g = 1.0 / (1.0 + ll.sigma * (1.0 + ll.t));
    for i in 1..50 {
        let th = PI * i as f64 / 50.0;
        assert!((g_of(&b, th) - g).abs() < 1e-14, "g({th}) = {} vs {g}", g_of(&b, th));
    }
    let m = Model::new(&p).unwrap();
    let s = p.wing.semi_span;
    let ar = 8.0 * s / (PI * p.wing.root_chord);
    let closed = 2.0 * PI * (1.0 + ll.t) / (1.0 + 2.0 * (1.0 + ll.t) / ar);
    assert!((m.attached_lift_slope() - closed).abs() < 1e-12 * closed);
    // and the station quadrature of the section lifts reproduces it (attached, small alpha)
    let a = 2f64.to_radians();
    let pr = m.evaluate_direct(2.6, a).unwrap();
    assert!(
        (pr.lift_coefficient - closed * a).abs() < 1e-10,
        "{} vs {}",
        pr.lift_coefficient,
        closed * a
    );
}

#[test]
fn bumpy_wing_quadrature_matches_the_galerkin_lift() {
    // attached C_L from summing section lifts equals alpha 4 pi s^2 (1 - b1)/A
    let p = ModelParams::default().with_bumps(0.1, 16);
    let m = Model::new(&p).unwrap();
    let a = 1f64.to_radians();
    let pr = m.evaluate_direct(2.6, a).unwrap();
    assert_eq!(pr.stall_fraction, 0.0);
    let rel = (pr.lift_coefficient - m.attached_lift_slope() * a).abs() / (m.attached_lift_slope() * a);
    assert!(rel < 1e-9, "relative difference {rel}");
}

#[test]
fn first_order_terms_are_the_papers_closed_forms() {
    for p in [ModelParams::default(), ModelParams::default().with_bumps(0.1, 8)] {
        let ll = numbers(&p);
        let n = p.effective_modes();
        let terms = perturbation_terms(ll.sigma, &p.bumps.modes, n, 1);
        let (b00, b01, b10) = first_order_closed_form(ll.sigma, &p.bumps.modes, n);
        for q in 0..n {
            assert!((terms[0][0][q] - b00[q]).abs() < 1e-15);
            assert!((terms[0][1][q] - b01[q]).abs() < 1e-15, "b01[{q}]");
            assert!(
                (terms[1][0][q] - b10[q]).abs() < 1e-15,
                "b10[{q}] {} vs {}",
                terms[1][0][q],
                b10[q]
            );
        }
        // the only non-zero first-order bump coefficients are q = k ± 1 (paper: lambda = 4s/q)
        let k = p.bumps.modes[0].wavenumber as usize;
        for (q, v) in b10.iter().enumerate() {
            let qq = q + 1;
            if qq != k + 1 && qq != k - 1 {
                assert_eq!(*v, 0.0, "b10 at q = {qq}");
            } else {
                assert!(v.abs() > 1e-4, "b10 at q = {qq} = {v}");
            }
        }
        // and the exact Galerkin solution's eta-derivative at eta = 0 is b10 (central difference,
        // error O(eta^2))
        let h = 1e-4;
        let mut lp = ll;
        lp.t = 0.0;
        lp.eta = h;
        let bp = solve_galerkin(lp, &p.bumps.modes, n).unwrap();
        lp.eta = -h;
        let bm = solve_galerkin(lp, &p.bumps.modes, n).unwrap();
        for q in 0..n {
            let d = (bp[q] - bm[q]) / (2.0 * h);
            assert!(
                (d - b10[q]).abs() < 1e-6,
                "d b/d eta at q = {}: {d} vs {}",
                q + 1,
                b10[q]
            );
        }
    }
}

#[test]
fn galerkin_agrees_with_collocation() {
    for (eta, k) in [(0.06, 36), (0.1, 16), (0.12, 8)] {
        let p = ModelParams::default().with_bumps(eta, k);
        let ll = numbers(&p);
        let n = 8 * k as usize + 16;
        let b = solve_galerkin(ll, &p.bumps.modes, n).unwrap();
        let a = solve_collocation(ll, &p.bumps.modes, n).unwrap();
        // C_L/alpha: Galerkin 4 pi s^2 (1 - b1)/A, collocation 4 pi s^2 A1/A
        let rel = ((1.0 - b[0]) - a[0]).abs() / a[0];
        assert!(rel < 1e-6, "eta {eta} k {k}: 1 - b1 = {} vs A1 = {}", 1.0 - b[0], a[0]);
        for i in 1..40 {
            let th = PI * (i as f64 - 0.5) / 40.0;
            let (gg, gc) = (g_of(&b, th), g_from_collocation(&a, th));
            assert!((gg - gc).abs() < 1e-4, "eta {eta} k {k} theta {th}: {gg} vs {gc}");
        }
    }
}

#[test]
fn second_order_series_error_shrinks_like_the_third_order() {
    let p = ModelParams::default();
    let base = numbers(&p);
    let n = p.effective_modes();
    let err = |lam: f64| {
        let ll = LiftingLineNumbers {
            sigma: base.sigma,
            t: base.t * lam,
            eta: 0.1 * lam,
        };
        let exact = solve_galerkin(ll, &p.bumps.modes, n).unwrap();
        let series = perturbation_series(ll, &p.bumps.modes, n, 2);
        exact
            .iter()
            .zip(&series)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2, e4) = (err(1.0), err(0.5), err(0.25));
    let (r1, r2) = (e1 / e2, e2 / e4);
    assert!(
        (6.0..10.5).contains(&r1) && (7.0..9.5).contains(&r2),
        "error ratios {r1} {r2} (third order: 8)"
    );
    // the first-order series is worse, and shrinks like the second order
    let e1_first = {
        let ll = LiftingLineNumbers {
            sigma: base.sigma,
            t: base.t,
            eta: 0.1,
        };
        let exact = solve_galerkin(ll, &p.bumps.modes, n).unwrap();
        let s = perturbation_series(ll, &p.bumps.modes, n, 1);
        exact.iter().zip(&s).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    assert!(e1_first > 3.0 * e1, "first order {e1_first} vs second {e1}");
}

#[test]
fn lift_converges_in_modes() {
    let p = ModelParams::default();
    let ll = numbers(&p);
    let k = 36usize;
    let cl = |n: usize| 1.0 - solve_galerkin(ll, &p.bumps.modes, n).unwrap()[0];
    let reference = cl(16 * k + 32);
    // MODEL.md: N >= 4k + 1 converges C_L to about 1e-7; the default 8k + 16 better still
    assert!((cl(4 * k + 1) - reference).abs() < 1e-7 * reference);
    assert!((cl(8 * k + 16) - reference).abs() < 1e-9 * reference);
    assert_eq!(p.effective_modes(), 8 * k + 16);
    // N = 2k breaks the pair q = 2k ± 1 and gives a worse g(θ) (what stall depends on) than
    // N = k + 1; the whole pair N = 2k + 1 repairs it
    let b_ref = solve_galerkin(ll, &p.bumps.modes, 16 * k + 32).unwrap();
    let g_err = |n: usize| {
        let b = solve_galerkin(ll, &p.bumps.modes, n).unwrap();
        (1..400)
            .map(|i| {
                let th = PI * i as f64 / 400.0;
                (g_of(&b, th) - g_of(&b_ref, th)).abs()
            })
            .fold(0.0, f64::max)
    };
    let (e_k1, e_2k, e_2k1) = (g_err(k + 1), g_err(2 * k), g_err(2 * k + 1));
    assert!(e_2k > 10.0 * e_k1, "N = 2k: {e_2k}, N = k + 1: {e_k1}");
    assert!(e_2k1 < e_k1, "N = 2k + 1: {e_2k1}");
    assert!(g_err(8 * k + 16) < 1e-12);
}

#[test]
fn planform_area_is_the_integral_of_the_chord() {
    for (eta, k) in [(0.0, 36), (0.1, 36), (0.2, 2), (0.3, 3)] {
        let p = ModelParams::default().with_bumps(eta, k);
        let (s, c0) = (p.wing.semi_span, p.wing.root_chord);
        let n = 200_000;
        let num: f64 = (0..n)
            .map(|i| {
                let th = (i as f64 + 0.5) * PI / n as f64;
                c0 * th.sin() * (1.0 + eta * (k as f64 * th).cos()) * s * th.sin() * PI / n as f64
            })
            .sum();
        let a = planform_area(&p);
        assert!((a - num).abs() < 1e-9 * a, "eta {eta} k {k}: {a} vs {num}");
        if k != 2 {
            assert!((a - PI * s * c0 / 2.0).abs() < 1e-12);
        }
    }
    let _ = one(1);
}
