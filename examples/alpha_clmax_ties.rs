//! Where the fast path's α_CLmax differs from the direct computation's by more than 0.01°:
//! the ties of two maxima of C_L(α) (docs/model.md, "α_CLmax where two maxima tie").
//!
//!   cargo run --release --example alpha_clmax_ties [default|hydrofoil|uuv|table]
//!
//! Scans the fast path at 400 000 log-spaced speeds over 0.05–20 m/s for jumps of α_CLmax
//! beyond 0.01°, bisects the direct computation's jump within 1 % around each (about 20
//! direct computations per jump: 10–45 s), and prints each window between the two jumps,
//! the share of the ln U range they cover, the largest α_CLmax error inside them and how far
//! the direct C_L at the fast α_CLmax lies below the direct C_L,max there.
#[path = "../tests/model_cases.rs"]
mod cases;
use flipper_lift::model::*;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "hydrofoil".into());
    let p = cases::by_name(&which);
    let m = Model::new(&p).expect("model");
    let fast = |u: f64| m.evaluate(u, 0.0).expect("fast").summary.alpha_clmax;
    let direct = |u: f64| m.curve(u, &[0.0]).expect("direct").summary.alpha_clmax;
    let (lo, hi) = (0.05f64.ln(), 20f64.ln());
    let jumps = cases::alpha_clmax_jumps(&m, (lo, hi), 400_000);
    println!("{which}: {} jumps of the fast alpha_CLmax beyond 0.01 deg", jumps.len());
    let (mut total, mut widest, mut worst_deg, mut worst_gap) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for &(a, b) in &jumps {
        let (fa, fb) = (fast(a), fast(b));
        // the direct jump: where the direct α_CLmax is nearer the fast one after the jump
        let after = |u: f64| {
            let x = direct(u);
            (x - fb).abs() < (x - fa).abs()
        };
        let (mut l, mut h) = (a * 0.99, b * 1.01);
        if after(l) || !after(h) {
            println!("{:.6} m/s: no single direct jump within 1 %", (a * b).sqrt());
            continue;
        }
        for _ in 0..30 {
            let mid = (l * h).sqrt();
            if after(mid) {
                h = mid
            } else {
                l = mid
            }
        }
        let (uf, ud) = ((a * b).sqrt(), (l * h).sqrt());
        let w = (ud / uf).ln().abs();
        total += w;
        widest = widest.max(w);
        // inside the window
        let um = (uf * ud).sqrt();
        let f = m.evaluate(um, 0.0).expect("fast").summary;
        let d = m.curve(um, &[f.alpha_clmax]).expect("direct");
        let e = (f.alpha_clmax - d.summary.alpha_clmax).abs().to_degrees();
        let gap = d.summary.cl_max - d.points[0].lift_coefficient;
        worst_deg = worst_deg.max(e);
        worst_gap = worst_gap.max(gap);
        println!(
            "{uf:.6} m/s: fast jump {:.4} deg, direct jump at {ud:.7} m/s, window {w:.2e} in ln U, \
             inside {e:.4} deg off, direct C_L {gap:.1e} below C_L,max",
            (fb - fa).abs().to_degrees()
        );
    }
    println!(
        "windows: {total:.3e} in ln U = {:.2} % of the range, widest {widest:.2e}; inside them alpha_CLmax \
         at most {worst_deg:.3} deg off, the direct C_L at the fast alpha_CLmax at most {worst_gap:.1e} below C_L,max",
        100.0 * total / (hi - lo)
    );
}
