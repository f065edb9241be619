//! Issue 8 / MODEL.md §9–§10: planforms, span-spaced bumps, the general-chord lifting line,
//! the generalised calibration, drag, root bending moment, y_cp, the mount and `span()`.
//! Every check compares with an independent reference named in its comment.

use flipper_lift::model::lifting_line::{
    g_from_collocation, g_of, solve_collocation_general, solve_galerkin, solve_quadrature, LiftingLineNumbers,
    THICKNESS_FACTOR,
};
use flipper_lift::model::wing::Geometry;
use flipper_lift::model::*;
use std::f64::consts::PI;

#[path = "model_cases.rs"]
mod cases;
use cases::{hydrofoil, table_wing, uuv_fin};

fn smooth(mut p: ModelParams) -> ModelParams {
    p.bumps.amplitude = 0.0;
    p
}

fn mu_of(p: &ModelParams) -> impl Fn(f64) -> f64 {
    let g = Geometry::new(p);
    move |th| g.mu(th)
}

fn numbers(p: &ModelParams) -> LiftingLineNumbers {
    LiftingLineNumbers {
        sigma: PI * p.wing.root_chord / (4.0 * p.wing.semi_span),
        t: THICKNESS_FACTOR * p.wing.thickness_ratio,
        eta: p.bumps.amplitude,
    }
}

#[test]
fn quadrature_galerkin_reproduces_the_closed_system_for_the_ellipse() {
    // MODEL.md §9: for elliptic + theta the quadrature system is §2's closed system (the
    // reference is the independent closed-form coupling matrix of lifting_line.rs)
    for p in [
        ModelParams::default(),
        ModelParams::default().with_bumps(0.1, 16),
        ModelParams::default().with_bumps(0.12, 7),
    ] {
        let n = p.effective_modes();
        let closed = solve_galerkin(numbers(&p), &p.bumps.modes, n).unwrap();
        let geo = Geometry::new(&p);
        let panels = geo.panels(2.0 * n as f64 + geo.bump_frequency(), 1);
        let quad = solve_quadrature(mu_of(&p), &panels, n).unwrap();
        let worst = closed.iter().zip(&quad).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(
            worst < 1e-10,
            "k {}: max |db| = {worst:.2e}",
            p.bumps.modes[0].wavenumber
        );
    }
}

#[test]
fn quadrature_converges_and_resolves_the_bumps() {
    // doubling the panels (16 nodes per half-period instead of 8) changes nothing beyond
    // rounding (measured <= 7e-15); halving them (4 per half-period) does not either
    // (measured <= 8e-15): the rule of 8 per half-period has margin
    for p in [hydrofoil(), uuv_fin(), table_wing()] {
        let n = p.effective_modes();
        let geo = Geometry::new(&p);
        let om = 2.0 * n as f64 + geo.bump_frequency();
        let b1 = solve_quadrature(mu_of(&p), &geo.panels(om, 1), n).unwrap();
        let b2 = solve_quadrature(mu_of(&p), &geo.panels(om, 2), n).unwrap();
        let d = b1.iter().zip(&b2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(d < 1e-11, "{:?}: refinement changes b by {d:.2e}", p.wing.planform);
        let coarse = solve_quadrature(mu_of(&p), &geo.panels(0.5 * om, 1), n).unwrap();
        let dc = coarse.iter().zip(&b2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        eprintln!("{:?}: |db| refine {d:.1e}, half-resolution {dc:.1e}", p.wing.planform);
    }
}

/// g at interior θ from the Galerkin solution and from collocation, worst difference.
fn galerkin_vs_collocation(p: &ModelParams, n: usize) -> (f64, f64) {
    let geo = Geometry::new(p);
    let b = solve_quadrature(mu_of(p), &geo.panels(2.0 * n as f64 + geo.bump_frequency(), 1), n).unwrap();
    let a = solve_collocation_general(mu_of(p), n).unwrap();
    let mut worst: f64 = 0.0;
    for i in 1..40 {
        // stay away from the tips (0.05 rad) and the root kink where both converge slowly
        let th = 0.05 + (PI / 2.0 - 0.1) * i as f64 / 40.0;
        worst = worst.max((g_of(&b, th) - g_from_collocation(&a, th)).abs());
    }
    // lift slope: 1 − b1 (Galerkin) against A_1 (collocation)
    (worst, ((1.0 - b[0]) - a[0]).abs() / a[0])
}

#[test]
fn galerkin_agrees_with_collocation_and_both_converge_in_modes() {
    // a second method (collocation of the monoplane equation at θ_j = jπ/(N+1)) converges
    // to the same g and lift slope; the difference shrinks as N grows
    for p in [
        smooth(hydrofoil()),
        smooth(uuv_fin()),
        smooth(table_wing()),
        table_wing(),
    ] {
        let (g64, s64) = galerkin_vs_collocation(&p, 64);
        let (g256, s256) = galerkin_vs_collocation(&p, 256);
        eprintln!(
            "{:?} eta {}: N 64 |dg| {g64:.1e} dslope {s64:.1e}; N 256 {g256:.1e} {s256:.1e}",
            p.wing.planform, p.bumps.amplitude
        );
        assert!(g256 < 2e-3 && s256 < 1e-4, "{:?}: {g256} {s256}", p.wing.planform);
        assert!(g256 <= g64 && s256 <= s64.max(1e-9));
    }
}

#[test]
fn lift_and_stall_fraction_converge_in_modes() {
    // the automatic mode count (`ModelParams::effective_modes`): C_L and stall fraction
    // within 1e-4 of a run with four times as many modes, over 0–30° through the whole stall,
    // the same rule the station counts follow. At a chord kink (the tapered fin's root, the
    // table's knots) the error falls only like 1/N; with the general minimum of 128 modes
    // instead of `MIN_MODES_KINKED` the UUV fin (272 modes) and the table wing (144) failed
    // it (session 20: 1.5e-4 and 2.8e-4 against 8N).
    let alphas: Vec<f64> = (0..=60).map(|d| (d as f64 * 0.5).to_radians()).collect();
    for (label, p) in [
        ("hydrofoil", hydrofoil()),
        ("uuv fin", uuv_fin()),
        ("table wing", table_wing()),
    ] {
        let n = p.effective_modes();
        let with = |modes: usize| {
            let mut q = p.clone();
            q.numerics.modes = modes;
            Model::without_speed_table(&q, Downwash::Full).unwrap()
        };
        let (auto, fine) = (with(n), with((4 * n).min(4096)));
        for u in [0.5, 2.0] {
            let (dcl, dsf) =
                cases::worst_difference(&auto.curve(u, &alphas).unwrap(), &fine.curve(u, &alphas).unwrap());
            eprintln!(
                "{label} U {u}: N {n} vs {}: |dC_L| {dcl:.2e}, |d stall fraction| {dsf:.2e}",
                (4 * n).min(4096)
            );
            assert!(dcl < 1e-4 && dsf < 1e-4, "{label} U {u}: N {n}: {dcl} {dsf}");
        }
    }
}

#[test]
fn tapered_root_kink_converges_slowly_and_is_bounded() {
    // MODEL.md §9: at a chord kink the lifting line is singular and g converges slowly in N.
    // Measured: the change of g at the root between N and 2N falls roughly like 1/N (not
    // spectrally as away from the kink); bound it so that a regression shows.
    let p = smooth(uuv_fin());
    let geo = Geometry::new(&p);
    let g_root = |n: usize| {
        let b = solve_quadrature(mu_of(&p), &geo.panels(2.0 * n as f64, 1), n).unwrap();
        (g_of(&b, PI / 2.0), g_of(&b, 1.0))
    };
    let ns = [32, 64, 128, 256, 512];
    let v: Vec<(f64, f64)> = ns.iter().map(|&n| g_root(n)).collect();
    for w in 0..ns.len() - 1 {
        let droot = (v[w + 1].0 - v[w].0).abs();
        let daway = (v[w + 1].1 - v[w].1).abs();
        eprintln!(
            "N {} -> {}: root dg {droot:.2e}, at theta=1: {daway:.2e}",
            ns[w],
            ns[w + 1]
        );
    }
    let d_128 = (v[3].0 - v[2].0).abs();
    let d_256 = (v[4].0 - v[3].0).abs();
    // measured: |g(N=256) − g(N=128)| = 7.0e-4 and |g(512) − g(256)| = 3.5e-4 at the root
    // (first order in 1/N), against 1.7e-5 and 6e-6 at θ = 1 away from the kink.
    // Slow: still above 1e-4 at N = 256 (far from spectral)...
    assert!(d_256 > 1e-4, "the root kink converges faster than expected: {d_256}");
    // ...but bounded and shrinking like 1/N
    assert!(d_128 < 1e-3 && d_256 < 0.6 * d_128, "{d_128} {d_256}");
}

#[test]
fn smooth_planforms_first_stall_at_exactly_the_calibration_angle() {
    // MODEL.md §9: with α_e,cal = α_cal g_s,max the smooth wing's station of largest g stalls
    // at exactly α_cal (direct path, fresh separation searches), every other station later;
    // a rectangular wing stalls root-first, a strongly tapered one (λ = 0.3) outboard first
    // near |y| = 0.70 s (where g of the smooth wing peaks; g → 0 at a finite-chord tip)
    let cal = ModelParams::default().stall.calibration_angle;
    let mut tapered03 = smooth(uuv_fin());
    tapered03.wing.taper_ratio = 0.3;
    tapered03.wing.mount = Mount::Free;
    let cases = [
        ("elliptic", ModelParams::smooth(), None),
        ("rectangular", smooth(hydrofoil()), Some((0.0, 0.02))),
        ("tapered 0.5", smooth(uuv_fin()), None),
        ("tapered 0.3", tapered03, Some((0.70, 0.05))),
        ("table", smooth(table_wing()), None),
    ];
    for (label, p, at) in cases {
        let m = Model::without_speed_table(&p, Downwash::Full).unwrap();
        for u in [0.3, 2.0, 8.0] {
            let a = m.stall_angles(u).unwrap();
            let (j, first) = a
                .iter()
                .enumerate()
                .fold((0, f64::MAX), |b, (j, &x)| if x < b.1 { (j, x) } else { b });
            // the root finder's tolerance in α_e is 1e-11 rad
            assert!(
                (first - cal).abs() < 1e-9,
                "{label} U {u}: first stall at {first} vs {cal}"
            );
            let st = &m.stations()[j];
            // it is the station of the largest g
            assert!(
                (st.g - m.smooth_g_max()).abs() < 1e-15,
                "{label}: stalls first at g {} < g_max {}",
                st.g,
                m.smooth_g_max()
            );
            if let Some((y, tol)) = at {
                let s = p.wing.semi_span;
                assert!(
                    (st.y.abs() / s - y).abs() < tol,
                    "{label}: first stall at |y|/s = {}",
                    st.y.abs() / s
                );
            }
        }
        // for the ellipse g_s is constant: the whole wing stalls at once, as today (§5)
        if label == "elliptic" {
            let a = m.stall_angles(2.0).unwrap();
            assert!(a.iter().all(|x| (x - cal).abs() < 1e-9));
        }
    }
}

#[test]
fn smooth_elliptic_thin_wing_has_the_classical_induced_drag() {
    // Prandtl: an elliptic load has C_Di = C_L²/(π AR) (e.g. Anderson, Fundamentals of
    // Aerodynamics, Eq. 5.62); t → 0 and C_d = 0, attached; per-cycle and direct paths
    let mut p = ModelParams::smooth();
    p.wing.thickness_ratio = 0.01;
    p.drag.profile_coefficient = 0.0;
    let m = Model::new(&p).unwrap();
    let ar = m.aspect_ratio();
    // AR = (2s)²/A = 8s/(π c0) = 2·6.1 for the two flippers (MODEL.md table)
    assert!((ar - 12.2).abs() < 1e-9, "AR {ar}");
    for deg in [1.0f64, 4.0, 8.0, -6.0] {
        for pr in [
            m.evaluate(2.0, deg.to_radians()).unwrap(),
            m.evaluate_direct(2.0, deg.to_radians()).unwrap(),
        ] {
            assert_eq!(pr.stall_fraction, 0.0);
            let want = pr.lift_coefficient.powi(2) / (PI * ar);
            // the station sums are quadratures of the same integrals: rounding-level
            assert!(
                (pr.drag_coefficient - want).abs() < 1e-12 * want.max(1e-6),
                "{deg}°: C_D {} vs {want}",
                pr.drag_coefficient
            );
        }
    }
}

#[test]
fn fully_stalled_smooth_ellipse_has_the_closed_form_drag() {
    // every station of the smooth ellipse stalls at α_cal; beyond it C_L = C_l,post and
    // C_D = C_l,post |α| (1 − g) + C_D,max sin²α with the Viterna–Corrigan C_D,max =
    // 1.11 + 0.018 AR (MODEL.md §10), g = 1/(1 + σ(1+T)) (§2) — computed here by hand
    let p = ModelParams::smooth();
    let m = Model::new(&p).unwrap();
    let sigma = PI * p.wing.root_chord / (4.0 * p.wing.semi_span);
    let g = 1.0 / (1.0 + sigma * (1.0 + THICKNESS_FACTOR * 0.23));
    let cdmax = 1.11 + 0.018 * 8.0 * p.wing.semi_span / (PI * p.wing.root_chord);
    for deg in [20.0f64, -35.0] {
        let a = deg.to_radians();
        for pr in [m.evaluate(1.5, a).unwrap(), m.evaluate_direct(1.5, a).unwrap()] {
            assert!((pr.stall_fraction - 1.0).abs() < 1e-12);
            let want = 0.6 * a.abs() * (1.0 - g) + cdmax * a.sin().powi(2);
            assert!(
                (pr.drag_coefficient - want).abs() < 1e-9,
                "{deg}: {} vs {want}",
                pr.drag_coefficient
            );
            // the stalled load c·C_l,post is elliptic: y_cp = 4s/(3π) (centroid of a half ellipse)
            let ycp = 4.0 * p.wing.semi_span / (3.0 * PI);
            assert!(
                (pr.span_center_of_pressure - ycp).abs() < 1e-5,
                "y_cp {} vs {ycp}",
                pr.span_center_of_pressure
            );
        }
    }
}

/// A smooth, thin rectangular wing of aspect ratio `ar`, full span 2 m.
fn thin_rectangle(ar: f64) -> ModelParams {
    let mut p = ModelParams::smooth();
    p.wing.planform = Planform::Rectangular;
    p.wing.semi_span = 1.0;
    p.wing.root_chord = 2.0 / ar;
    p.wing.thickness_ratio = 1e-6;
    p.drag.profile_coefficient = 0.0;
    p
}

/// Glauert's method for a rectangular wing (Glauert 1926, "The Elements of Aerofoil and
/// Airscrew Theory", ch. XI; the "many-point" form of his 4-point solution): the monoplane
/// equation Σ A_n sin nθ (sin θ + n μ) = α μ sin θ with μ = a0 c/(8s), here c = 2s/AR and
/// a0 = 2π (μ = π/(2 AR)), collocated at θ_j = jπ/(2K), j = 1..K, on the odd modes
/// n = 1, 3, …, 2K − 1 (symmetric loading). Returns Glauert's τ from dC_L/dα = π AR A_1 (α = 1)
/// through dC_L/dα = a0/(1 + a0(1 + τ)/(π AR)). A second method, independent of the
/// model's Galerkin projection with Gauss–Legendre quadrature.
fn glauert_tau_rectangular(ar: f64, k: usize) -> f64 {
    let a0 = 2.0 * PI;
    let mu = a0 * (2.0 / ar) / 8.0; // s = 1
    let mut m = nalgebra::DMatrix::<f64>::zeros(k, k);
    let mut rhs = nalgebra::DVector::<f64>::zeros(k);
    for j in 0..k {
        let th = (j + 1) as f64 * PI / (2 * k) as f64;
        for i in 0..k {
            let n = (2 * i + 1) as f64;
            m[(j, i)] = (n * th).sin() * (th.sin() + n * mu);
        }
        rhs[j] = mu * th.sin();
    }
    let a = m.lu().solve(&rhs).expect("collocation system solves");
    let slope = PI * ar * a[0];
    (a0 / slope - 1.0) * PI * ar / a0 - 1.0
}

#[test]
fn rectangular_lift_slope_and_span_efficiency_match_classical_lifting_line() {
    // Reference: Glauert's τ of a rectangular wing computed here by his collocation method
    // (second method, glauert_tau_rectangular), converged in the number of points: the
    // model's Galerkin slope must give the same τ. Measured (2026-12-15): AR 6 τ = 0.1607,
    // AR 4 τ = 0.1195 by both methods (4 digits). The former references (0.17 at AR 6 and
    // "0.13 ± 0.02" at AR 4, read from the chart of Glauert's τ as reproduced in Anderson,
    // Fundamentals of Aerodynamics) were written from memory; the published chart could not
    // be found in the reference search (2026-12-15), so the number is pinned by computation.
    // Tolerance 1e-4 in τ (measured 3e-6): the collocation's change from 64 to 256 points (asserted
    // below 5e-4; measured below 1e-6) and the model's Galerkin convergence at the finite-chord tip.
    // Span efficiency e = C_L²/(π AR C_Di) ≈ 0.95–0.96 at AR 6 (δ ≈ 0.05).
    // a0 = 2π (t/c → 0). The per-AR numbers of the model are printed.
    for ar in [6.0, 4.0] {
        let (t64, t256) = (glauert_tau_rectangular(ar, 64), glauert_tau_rectangular(ar, 256));
        assert!(
            (t64 - t256).abs() < 5e-4,
            "AR {ar}: collocation {t64} (64) vs {t256} (256)"
        );
        let tau_ref = t256;
        let p = thin_rectangle(ar);
        let m = Model::new(&p).unwrap();
        assert!((m.aspect_ratio() - ar).abs() < 1e-12);
        let a0 = 2.0 * PI;
        let slope = m.attached_lift_slope();
        let tau = (a0 / slope - 1.0) * PI * ar / a0 - 1.0;
        let pr = m.evaluate_direct(2.0, 3f64.to_radians()).unwrap();
        let e = pr.lift_coefficient.powi(2) / (PI * ar * pr.drag_coefficient);
        eprintln!("AR {ar}: slope {slope:.5}/rad, tau {tau:.6} (Glauert collocation {t64:.6} with 64 points, {t256:.6} with 256), e {e:.4}");
        assert!((tau - tau_ref).abs() < 1e-4, "AR {ar}: tau {tau} vs {tau_ref}");
        if ar == 6.0 {
            assert!((0.94..=0.97).contains(&e), "AR 6: e = {e}");
        }
        // and the station sum of the section lifts is the Galerkin lift (quadrature check)
        assert!((pr.lift_coefficient - slope * 3f64.to_radians()).abs() < 1e-4 * pr.lift_coefficient);
    }
}

#[test]
fn wall_mount_halves_lift_drag_and_area_and_keeps_the_coefficients() {
    // MODEL.md §9: `wall` reports the one fin: L, D and area halve; C_L, C_D, stall fraction,
    // M_root and y_cp are the same numbers (M_root is the one half-span's integral already)
    let free = {
        let mut p = uuv_fin();
        p.wing.mount = Mount::Free;
        Model::new(&p).unwrap()
    };
    let wall = Model::new(&uuv_fin()).unwrap();
    assert_eq!(wall.mount(), Mount::Wall);
    assert!((wall.reference_area() - 0.5 * free.reference_area()).abs() < 1e-15);
    assert_eq!(wall.aspect_ratio(), free.aspect_ratio());
    for (u, deg) in [(1.0, 4.0), (2.5, 13.0), (0.4, -18.0), (6.0, 25.0)] {
        let a = f64::to_radians(deg);
        for (f, w) in [
            (free.evaluate(u, a).unwrap(), wall.evaluate(u, a).unwrap()),
            (free.evaluate_direct(u, a).unwrap(), wall.evaluate_direct(u, a).unwrap()),
        ] {
            assert!((w.lift - 0.5 * f.lift).abs() <= 1e-12 * f.lift.abs());
            assert!((w.drag - 0.5 * f.drag).abs() <= 1e-12 * f.drag.abs());
            assert_eq!(w.lift_coefficient, f.lift_coefficient);
            assert_eq!(w.drag_coefficient, f.drag_coefficient);
            assert_eq!(w.stall_fraction, f.stall_fraction);
            assert_eq!(w.root_bending_moment, f.root_bending_moment);
            assert_eq!(w.span_center_of_pressure, f.span_center_of_pressure);
            // the fin's own moment is its lift times y_cp
            assert!(
                (w.root_bending_moment - w.lift * w.span_center_of_pressure).abs()
                    <= 1e-12 * w.root_bending_moment.abs()
            );
        }
    }
}

/// Over the spanwise rows: Σ width·l, Σ width·d, and over y > 0 Σ width·l·y (M_root) and
/// Σ width·l.
fn span_sums(st: &[SpanStation]) -> (f64, f64, f64, f64) {
    let right = || st.iter().filter(|x| x.y > 0.0);
    (
        st.iter().map(|x| x.lift_per_span * x.width).sum(),
        st.iter().map(|x| x.drag_per_span * x.width).sum(),
        right().map(|x| x.lift_per_span * x.y * x.width).sum(),
        right().map(|x| x.lift_per_span * x.width).sum(),
    )
}

/// A sum over the rows against the model's total: the same terms in another order, 1e-10.
fn same_sum(got: f64, want: f64, what: &str) {
    assert!((got - want).abs() < 1e-10 * want.abs(), "{what}: {got} vs {want}");
}

#[test]
fn a_wall_fins_span_picture_is_the_fin_root_to_tip() {
    // wall mount (MODEL.md §9): the fin is the half y ≥ 0 of the mirrored pair; its rows are
    // the free pair's rows at y > 0 value for value, and they integrate to the fin's totals
    // as evaluate_direct reports them (its per-station shares, not the span rows): half the
    // free pair's lift and drag, M_root the free pair's half-span moment. Folded (an even
    // station count) and unfolded with a station at the root (odd: half its width is the fin's).
    for stations in [360, 361] {
        let mut wall = uuv_fin();
        wall.numerics.stations = stations;
        let mut free = wall.clone();
        free.wing.mount = Mount::Free;
        let mw = Model::without_speed_table(&wall, Downwash::Full).unwrap();
        let mf = Model::without_speed_table(&free, Downwash::Full).unwrap();
        assert_eq!(mw.is_folded(), stations % 2 == 0);
        for (u, deg) in [(2.0, 6.0), (1.5, 14.0), (0.7, -20.0)] {
            let a = f64::to_radians(deg);
            let (sw, sf) = (mw.span(u, a).unwrap(), mf.span(u, a).unwrap());
            let (tw, tf) = (mw.evaluate_direct(u, a).unwrap(), mf.evaluate_direct(u, a).unwrap());
            let label = format!("{stations} stations, {u} m/s, {deg} deg");
            assert_eq!(sw.len(), stations.div_ceil(2), "{label}");
            assert!(sw.iter().all(|x| x.y >= 0.0), "{label}: a row inside the hull");
            assert!(sw.windows(2).all(|w| w[0].y < w[1].y), "{label}: ascending y");
            let free_half: Vec<_> = sf.iter().filter(|x| x.y > 1e-12).collect();
            let fin: Vec<_> = sw.iter().filter(|x| x.y > 0.0).collect();
            assert_eq!(fin.len(), free_half.len(), "{label}");
            for (w, f) in fin.iter().zip(&free_half) {
                assert_eq!((w.y, w.width, w.chord), (f.y, f.width, f.chord), "{label}");
                assert!((w.lift_per_span - f.lift_per_span).abs() <= 1e-12 * f.lift_per_span.abs().max(1.0));
            }
            if stations % 2 == 1 {
                let root = &sw[0];
                let mid = &sf[stations / 2];
                assert_eq!(root.y, 0.0, "{label}: the root station");
                assert!(
                    (root.width - 0.5 * mid.width).abs() < 1e-15,
                    "{label}: half the root cell"
                );
            }
            let (lift, drag, mom, _) = span_sums(&sw);
            same_sum(lift, tw.lift, &format!("{label}: lift"));
            same_sum(drag, tw.drag, &format!("{label}: drag"));
            same_sum(mom, tw.root_bending_moment, &format!("{label}: M_root"));
            assert!((tw.lift - 0.5 * tf.lift).abs() < 1e-10 * tf.lift.abs(), "{label}");
        }
    }
}

#[test]
fn span_stations_sum_to_the_totals() {
    // Σ width · (per-span value) over −s…s is the full-span lift and drag, and Σ over y > 0
    // of l·y·width is M_root, for a folded wing (span bumps) and an unfolded one (odd k)
    let mut odd = table_wing().with_bumps(0.08, 15);
    odd.numerics.stations = 900;
    for p in [hydrofoil(), odd] {
        let m = Model::without_speed_table(&p, Downwash::Full).unwrap();
        for (u, deg) in [(2.0, 5.0), (2.0, 14.0), (0.7, -20.0)] {
            let a = f64::to_radians(deg);
            let st = m.span(u, a).unwrap();
            let tot = m.evaluate_direct(u, a).unwrap();
            let n = if m.is_folded() {
                2 * m.stations().len()
            } else {
                m.stations().len()
            };
            assert_eq!(st.len(), n);
            assert!(st.windows(2).all(|w| w[0].y < w[1].y), "ascending y");
            assert!(st[0].y > -p.wing.semi_span && st[n - 1].y < p.wing.semi_span);
            let (lift, drag, mom, half) = span_sums(&st);
            same_sum(lift, tot.lift, "lift");
            same_sum(drag, tot.drag, "drag");
            same_sum(mom, tot.root_bending_moment, "M_root");
            assert!((mom / half - tot.span_center_of_pressure).abs() < 1e-10);
            // stalled stretches: partly stalled at 14°, consistent with the stall fraction
            let area: f64 = st.iter().map(|x| x.chord * x.width).sum();
            let stalled: f64 = st.iter().map(|x| x.stalled * x.chord * x.width).sum();
            assert!((stalled / m.planform_area() - tot.stall_fraction).abs() < 1e-10);
            // the stations' cell areas are a midpoint quadrature of A (Gauss–Legendre)
            assert!(
                (area / m.planform_area() - 1.0).abs() < 1e-5,
                "station area {area} vs A {}",
                m.planform_area()
            );
            for x in &st {
                // section lift coefficient: 2π(1+T)α_e attached (Eq. 1 with c_eff), C_l,post stalled
                if x.stalled == 0.0 {
                    // c_eff/c = 1 + (4/(3√3)) t/c with the local t/c (MODEL.md §9)
                    let want = 2.0 * PI * (1.0 + THICKNESS_FACTOR * x.thickness_ratio) * x.g * a;
                    assert!(
                        (x.section_lift_coefficient - want).abs() < 1e-12,
                        "{} vs {want}",
                        x.section_lift_coefficient
                    );
                }
                if x.stalled == 1.0 {
                    assert!((x.section_lift_coefficient - 0.6 * a.signum()).abs() < 1e-12);
                }
            }
        }
    }
}

#[test]
fn unusable_geometry_is_refused_naming_the_parameter() {
    // issue 8 / MODEL.md §9: every refusal names the parameter
    let name = |p: &ModelParams| match Model::without_speed_table(p, Downwash::Full) {
        Err(GeometryError::OutOfRange { name, .. }) => name,
        other => panic!("expected a refusal, got {:?}", other.map(|m| m.planform_area())),
    };
    let tapered = |l: f64| {
        let mut p = uuv_fin();
        p.wing.taper_ratio = l;
        p
    };
    assert_eq!(name(&tapered(0.0)), "wing.taper_ratio");
    assert_eq!(name(&tapered(1.2)), "wing.taper_ratio");
    assert_eq!(name(&tapered(f64::NAN)), "wing.taper_ratio");
    // a taper ratio the planform does not use is ignored
    let mut rect = hydrofoil();
    rect.wing.taper_ratio = -3.0;
    assert!(Model::without_speed_table(&rect, Downwash::Full).is_ok());
    let table = |f: Vec<f64>, c: Vec<f64>| {
        let mut p = table_wing();
        p.wing.chord_table = ChordTable {
            span_fraction: f,
            chord_fraction: c,
        };
        p
    };
    for (f, c, want) in [
        (
            vec![0.0, 0.5, 0.5, 1.0],
            vec![1.0, 0.8, 0.7, 0.5],
            "wing.chord_table.span_fraction",
        ),
        (
            vec![0.0, 0.6, 0.4, 1.0],
            vec![1.0, 0.8, 0.7, 0.5],
            "wing.chord_table.span_fraction",
        ),
        (vec![0.1, 1.0], vec![1.0, 0.5], "wing.chord_table.span_fraction"),
        (vec![0.0, 0.9], vec![1.0, 0.5], "wing.chord_table.span_fraction"),
        (vec![0.0], vec![1.0], "wing.chord_table.span_fraction"),
        (vec![0.0, 0.5, 1.0], vec![1.0, 0.5], "wing.chord_table.chord_fraction"),
        (
            vec![0.0, 0.5, 1.0],
            vec![1.0, 0.0, 0.5],
            "wing.chord_table.chord_fraction",
        ),
        (
            vec![0.0, 0.5, 1.0],
            vec![1.0, -0.1, 0.5],
            "wing.chord_table.chord_fraction",
        ),
        (
            vec![0.0, 0.5, 1.0],
            vec![1.0, f64::INFINITY, 0.5],
            "wing.chord_table.chord_fraction",
        ),
        (
            vec![0.0, 0.5, 1.0],
            vec![1.0, 0.5, -0.01],
            "wing.chord_table.chord_fraction",
        ),
    ] {
        assert_eq!(name(&table(f.clone(), c.clone())), want, "{f:?} {c:?}");
    }
    // a pointed tip (chord fraction 0 at span fraction 1) is allowed
    assert!(Model::without_speed_table(&table(vec![0.0, 1.0], vec![1.0, 0.0]), Downwash::Full).is_ok());
    let wave = |w: f64, m: usize| {
        let mut p = hydrofoil();
        p.bumps.wavelength = w;
        p.numerics.stations = m;
        p
    };
    assert_eq!(name(&wave(0.0, 0)), "bumps.wavelength");
    assert_eq!(name(&wave(f64::NAN, 0)), "bumps.wavelength");
    // automatic M = 32πs/λ_b above 20 000
    assert_eq!(name(&wave(0.002, 0)), "bumps.wavelength");
    // explicit M below 8 per wavelength at the root (8πs/λ_b = 359 for λ_b = 35 mm)
    assert_eq!(name(&wave(0.035, 300)), "bumps.wavelength");
    assert!(Model::without_speed_table(&wave(0.035, 400), Downwash::Full).is_ok());
    let mut chord = hydrofoil();
    chord.bumps.amplitude = 1.0;
    assert_eq!(name(&chord), "bumps.amplitude");
    let mut drag = hydrofoil();
    drag.drag.profile_coefficient = -0.01;
    assert_eq!(name(&drag), "drag.profile_coefficient");
    drag.drag.profile_coefficient = 1.5;
    assert_eq!(name(&drag), "drag.profile_coefficient");
    let mut post = hydrofoil();
    post.drag.post_stall_max = 4.0;
    assert_eq!(name(&post), "drag.post_stall_max");
    post.drag.post_stall_max = f64::NAN;
    assert_eq!(name(&post), "drag.post_stall_max");
    // wall needs a mirror-symmetric wing: theta with an odd wavenumber is refused
    let mut odd = ModelParams::default().with_bumps(0.06, 15);
    odd.wing.mount = Mount::Wall;
    assert_eq!(name(&odd), "wing.mount");
    let mut even = ModelParams::default().with_bumps(0.06, 16);
    even.wing.mount = Mount::Wall;
    assert!(Model::without_speed_table(&even, Downwash::Full).is_ok());
}

#[test]
fn span_stations_converge_for_the_hydrofoil() {
    // the automatic 32 stations per wavelength at the root: C_L and stall fraction within
    // 1e-4 of a run with four times as many stations (MODEL.md §6's convergence rule)
    let p = hydrofoil();
    let alphas: Vec<f64> = (0..60).map(|d| (d as f64 * 0.5).to_radians()).collect();
    let auto = Model::without_speed_table(&p, Downwash::Full).unwrap();
    let mut fine = p.clone();
    fine.numerics.stations = 4 * p.effective_stations();
    let fine = Model::without_speed_table(&fine, Downwash::Full).unwrap();
    for u in [0.5, 2.0] {
        let (dcl, dsf) = cases::worst_difference(&auto.curve(u, &alphas).unwrap(), &fine.curve(u, &alphas).unwrap());
        eprintln!(
            "hydrofoil U {u}: M {} vs 4x: |dC_L| {dcl:.2e}, |d stall fraction| {dsf:.2e}",
            p.effective_stations()
        );
        assert!(dcl < 1e-4 && dsf < 1e-4, "U {u}: {dcl} {dsf}");
    }
}

#[test]
fn shipped_shapes_have_the_closed_form_areas() {
    // A = ∫c dy in closed form, against the model's Gauss–Legendre area: rectangular with
    // span bumps A = 2 s c0 + 2 η c0 (λ_b/2π) sin(2πs/λ_b); the smooth tapered fin
    // A = s c0 (1 + λ). Prints the numbers the lead ships in params files.
    let p = hydrofoil();
    let (s, c0, eta, lb) = (
        p.wing.semi_span,
        p.wing.root_chord,
        p.bumps.amplitude,
        p.bumps.wavelength,
    );
    let want = 2.0 * s * c0 + 2.0 * eta * c0 * lb / (2.0 * PI) * (2.0 * PI * s / lb).sin();
    let m = Model::without_speed_table(&p, Downwash::Full).unwrap();
    assert!(
        (m.planform_area() - want).abs() < 1e-13,
        "{} vs {want}",
        m.planform_area()
    );
    let f = smooth(uuv_fin());
    let mf = Model::without_speed_table(&f, Downwash::Full).unwrap();
    let want_f = f.wing.semi_span * f.wing.root_chord * (1.0 + f.wing.taper_ratio);
    assert!(
        (mf.planform_area() - want_f).abs() < 1e-14,
        "{} vs {want_f}",
        mf.planform_area()
    );
    for (label, p) in [("tubercle hydrofoil", hydrofoil()), ("uuv fin", uuv_fin())] {
        let m = Model::without_speed_table(&p, Downwash::Full).unwrap();
        let c = m.curve(2.0, &[0.0]).unwrap();
        let d = m.evaluate_direct(2.0, 8f64.to_radians()).unwrap();
        eprintln!(
            "{label}: N {} M {} AR {:.3} A_reported {:.5} m² slope {:.4}/rad g_s,max {:.4} at 2 m/s: onset {:.2}° CLmax {:.4} at {:.2}° full {:.2}°; at 8°: L {:.2} N D {:.3} N C_D {:.4} M_root {:.3} N·m y_cp {:.4} m validity {:.3}",
            p.effective_modes(),
            p.effective_stations(),
            m.aspect_ratio(),
            m.reference_area(),
            m.attached_lift_slope(),
            m.smooth_g_max(),
            c.summary.alpha_onset.to_degrees(),
            c.summary.cl_max,
            c.summary.alpha_clmax.to_degrees(),
            c.summary.alpha_full.to_degrees(),
            d.lift,
            d.drag,
            d.drag_coefficient,
            d.root_bending_moment,
            d.span_center_of_pressure,
            d.validity_number
        );
    }
}

#[test]
fn uniform_downwash_is_the_smooth_planforms_g() {
    // MODEL.md §8/§9: `Downwash::Uniform` removes the bumps' part of the downwash: g = g_s(θ)
    // of the same planform without bumps, i.e. the Full g of a separately built smooth model
    // (the same mode count for both: the automatic one of the smooth wing is smaller, and
    // near the tips g converges slowly in N)
    let mut p = hydrofoil();
    p.numerics.modes = p.effective_modes();
    let uni = Model::without_speed_table(&p, Downwash::Uniform).unwrap();
    let smooth_full = Model::without_speed_table(&smooth(p.clone()), Downwash::Full).unwrap();
    let full = Model::without_speed_table(&p, Downwash::Full).unwrap();
    let mut differs: f64 = 0.0;
    for st in uni.stations() {
        let want = smooth_full.g(st.theta);
        assert!((st.g - want).abs() < 1e-12, "θ {}: {} vs {want}", st.theta, st.g);
        differs = differs.max((full.g(st.theta) - want).abs());
    }
    // and the bumps do change the full g (the test would pass trivially otherwise)
    assert!(differs > 1e-3, "{differs}");
}

/// MODEL.md §6: α_onset is where the stall fraction *first* reaches 1 % as |α| grows from 0.
/// Below about 0.25 m/s the hydrofoil's troughs are stalled already at α = 0 (their stall
/// angle is 0), so the stall fraction at α = 0 exceeds 1 % and α_onset is 0: the onset
/// margin is exactly −|α|, never below (it was −8e-3 rad at 0.1 m/s before, from a level
/// found on a cell whose reconstructed stall angle dips below 0). The reference is the
/// model's own stall fraction at the operating points (a different output from the
/// derived angle), and at 0.3 m/s (onset above 0) the level's crossing there.
#[test]
fn onset_is_zero_where_the_wing_is_partly_stalled_at_zero_angle() {
    let m = Model::new(&hydrofoil()).unwrap();
    let sf = |u: f64, a: f64| m.evaluate_direct(u, a).unwrap().stall_fraction;
    for u in [0.05, 0.1, 0.2] {
        assert!(sf(u, 0.0) > 0.015, "{u} m/s: {} (the case checks nothing)", sf(u, 0.0));
        for a in [0.0, 0.02, -0.05] {
            let direct = m.evaluate_direct(u, a).unwrap();
            assert_eq!(direct.summary.alpha_onset, 0.0, "{u} m/s");
            assert_eq!(direct.onset_margin, -a.abs(), "{u} m/s, α {a}");
            // the fast path: derived angles within 0.01° of the direct ones (issue 8)
            let fast = m.evaluate(u, a).unwrap();
            assert!(fast.summary.alpha_onset >= 0.0, "{u} m/s: {}", fast.summary.alpha_onset);
            assert!(
                (fast.onset_margin + a.abs()).abs() < 0.01f64.to_radians(),
                "{u} m/s, α {a}: {}",
                fast.onset_margin
            );
        }
    }
    // above the speed where α = 0 is clean, α_onset is where the stall fraction crosses 1 %
    let u = 0.3;
    assert_eq!(sf(u, 0.0), 0.0);
    let onset = m.evaluate_direct(u, 0.0).unwrap().summary.alpha_onset;
    assert!(
        onset > 0.0 && sf(u, onset - 1e-9) < 0.01 && sf(u, onset + 1e-9) >= 0.01,
        "{onset}"
    );
}

/// MODEL.md §6: a stalled section carries ½ρU²·c·C_l,post·sign(α), and sign(0) = 0: at α = 0
/// the symmetric wing has no lift even where it is partly stalled (the hydrofoil at 0.1 m/s,
/// 2.7 % stalled at α = 0), as C_L odd in α demands (C_L(−0) = −C_L(0)). It was +0.0165
/// there (sign(0) taken as +1). Just off 0 the stalled share's lift is there, with the sign
/// of α (the reference: C_L(±1e-9) = ±C_L, and C_L(1e-9) ≥ the stall fraction's share of
/// C_l,post would not be a closed form, so only its sign and oddness are asserted).
#[test]
fn a_partly_stalled_wing_has_no_lift_at_zero_angle() {
    let m = Model::new(&hydrofoil()).unwrap();
    let u = 0.1;
    for (label, p) in [
        ("direct", m.evaluate_direct(u, 0.0).unwrap()),
        ("fast", m.evaluate(u, 0.0).unwrap()),
        ("direct at -0", m.evaluate_direct(u, -0.0).unwrap()),
    ] {
        assert!(
            p.stall_fraction > 0.02,
            "{label}: the case checks nothing ({})",
            p.stall_fraction
        );
        assert_eq!(p.lift_coefficient, 0.0, "{label}");
        assert_eq!(p.lift, 0.0, "{label}");
        assert_eq!(p.root_bending_moment, 0.0, "{label}");
        assert!(
            p.lift_coefficient.is_finite() && p.span_center_of_pressure.is_finite(),
            "{label}"
        );
    }
    // the spanwise picture at α = 0: no station lifts
    for s in m.span(u, 0.0).unwrap() {
        assert_eq!(s.lift_per_span, 0.0, "y {}", s.y);
    }
    let (plus, minus) = (
        m.evaluate_direct(u, 1e-9).unwrap(),
        m.evaluate_direct(u, -1e-9).unwrap(),
    );
    assert!(plus.lift_coefficient > 0.01, "{}", plus.lift_coefficient);
    assert_eq!(minus.lift_coefficient, -plus.lift_coefficient);
}
