//! Shared issue-8 test geometries and a curve comparison (included by tests/model_planforms.rs,
//! tests/model_fast_path.rs, tests/model_convergence.rs, benches/model.rs and the examples
//! through `#[path]`; no tests of its own).
#![allow(dead_code)]

use flipper_lift::model::*;

/// The four geometries of the examples by name (`default`, `hydrofoil`, `uuv`, `table`), or
/// exit 2 with a message (for the examples' command line).
pub fn by_name(which: &str) -> ModelParams {
    match which {
        "default" => ModelParams::default(),
        "hydrofoil" => hydrofoil(),
        "uuv" => uuv_fin(),
        "table" => table_wing(),
        other => {
            eprintln!("unknown geometry {other:?}: default, hydrofoil, uuv or table");
            std::process::exit(2);
        }
    }
}

/// A rectangular tubercled hydrofoil in the range of the water-tunnel foils of Hansen et al.
/// 2011 and Johari et al. 2007 (t/c 0.21, tubercle wavelengths of about a quarter to a half
/// chord, amplitudes of a few percent of chord): c0 = 70 mm, s = 0.5 m, λ_b = 35 mm =
/// 0.5 c0, η = 0.06, free mount.
pub fn hydrofoil() -> ModelParams {
    let mut p = ModelParams::default();
    p.wing.planform = Planform::Rectangular;
    p.wing.semi_span = 0.5;
    p.wing.root_chord = 0.07;
    p.wing.thickness_ratio = 0.21;
    p.bumps.spacing = BumpSpacing::Span;
    p.bumps.wavelength = 0.035;
    p.bumps.amplitude = 0.06;
    p
}

/// A UUV control fin on a hull: tapered λ = 0.5, wall mount, s = 0.15 m, c0 = 0.12 m,
/// t/c 0.15, tubercles every 30 mm.
pub fn uuv_fin() -> ModelParams {
    let mut p = ModelParams::default();
    p.wing.planform = Planform::Tapered;
    p.wing.taper_ratio = 0.5;
    p.wing.semi_span = 0.15;
    p.wing.root_chord = 0.12;
    p.wing.thickness_ratio = 0.15;
    p.wing.mount = Mount::Wall;
    p.bumps.spacing = BumpSpacing::Span;
    p.bumps.wavelength = 0.03;
    p.bumps.amplitude = 0.06;
    p
}

/// A tabulated planform (a flipper-like outline: full chord to 30 % span, then tapering to a
/// 20 % tip) with the paper's `theta` bumps, k = 16.
pub fn table_wing() -> ModelParams {
    let mut p = ModelParams::default().with_bumps(0.08, 16);
    p.wing.planform = Planform::Table;
    p.wing.semi_span = 1.0;
    p.wing.root_chord = 0.3;
    p.wing.chord_table = ChordTable {
        span_fraction: vec![0.0, 0.3, 0.7, 1.0],
        chord_fraction: vec![1.0, 1.0, 0.6, 0.2],
    };
    p
}

/// Where the per-cycle α_CLmax jumps by more than 0.01° in a scan of `n` log-spaced speeds
/// over e^lo…e^hi: (the speed before, the speed after) of each jump (the ties of two maxima
/// of C_L(α), docs/model.md).
pub fn alpha_clmax_jumps(m: &Model, (lo, hi): (f64, f64), n: usize) -> Vec<(f64, f64)> {
    let fast = |u: f64| m.evaluate(u, 0.0).expect("fast path").summary.alpha_clmax;
    let mut jumps = Vec::new();
    let mut prev = (lo.exp(), fast(lo.exp()));
    for k in 1..=n {
        let u = (lo + (hi - lo) * k as f64 / n as f64).exp();
        let a = fast(u);
        if (a - prev.1).abs().to_degrees() > 0.01 {
            jumps.push((prev.0, u));
        }
        prev = (u, a);
    }
    jumps
}

/// The largest |ΔC_L| and |Δ stall fraction| between two curves at the same angles.
pub fn worst_difference(a: &flipper_lift::model::Curve, b: &flipper_lift::model::Curve) -> (f64, f64) {
    a.points.iter().zip(&b.points).fold((0.0f64, 0.0f64), |w, (x, y)| {
        (
            w.0.max((x.lift_coefficient - y.lift_coefficient).abs()),
            w.1.max((x.stall_fraction - y.stall_fraction).abs()),
        )
    })
}
