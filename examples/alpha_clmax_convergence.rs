//! How well the direct computation itself fixes α_CLmax: its α_CLmax (and C_L,max) with the
//! shipped numerics against the same computation with 1.5× and 2× the stations and 2× the
//! lifting-line modes, at log-spaced speeds over 0.05–20 m/s (docs/model.md, "α_CLmax where
//! two maxima tie"). Beside it, the fast path against the shipped direct computation at the
//! same speeds.
//!
//!   cargo run --release --example alpha_clmax_convergence [default|hydrofoil|uuv|table] [speeds]
//!
//! For each variant: the share of the speeds where α_CLmax differs from the shipped direct
//! computation's by more than 0.01°, the largest difference, and the largest C_L,max
//! difference (default 200 speeds: about a minute on two cores for the default flipper).
#[path = "../tests/model_cases.rs"]
mod cases;
use flipper_lift::model::*;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "default".into());
    let n: usize = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    let p = cases::by_name(&which);
    let (m0, k0) = (p.effective_stations(), p.effective_modes());
    let shipped = Model::new(&p).expect("model");
    let variant = |stations: usize, modes: usize| {
        let mut q = p.clone();
        q.numerics.stations = stations + stations % 2;
        q.numerics.modes = modes;
        Model::without_speed_table(&q, Downwash::Full).expect("variant")
    };
    let variants = [
        (format!("stations x1.5 ({})", m0 * 3 / 2), variant(m0 * 3 / 2, k0)),
        (format!("stations x2 ({})", 2 * m0), variant(2 * m0, k0)),
        (format!("modes x2 ({})", 2 * k0), variant(m0, 2 * k0)),
    ];
    let (lo, hi) = (0.05f64.ln(), 20f64.ln());
    // speeds off any regular grid (a golden-ratio sequence in ln U)
    let speeds: Vec<f64> = (0..n)
        .map(|i| (lo + (hi - lo) * ((i as f64 + 0.5) * 0.618_033_988_749_895).fract()).exp())
        .collect();
    println!("{which}: shipped numerics {m0} stations, {k0} modes; {n} speeds over 0.05-20 m/s");
    let base: Vec<StallSummary> = speeds
        .iter()
        .map(|&u| shipped.curve(u, &[0.0]).expect("direct").summary)
        .collect();
    let report = |name: &str, other: &dyn Fn(f64) -> StallSummary| {
        let (mut off, mut worst, mut worst_cl) = (0usize, 0.0f64, 0.0f64);
        for (&u, b) in speeds.iter().zip(&base) {
            let s = other(u);
            let d = (s.alpha_clmax - b.alpha_clmax).abs().to_degrees();
            if d > 0.01 {
                off += 1;
            }
            worst = worst.max(d);
            worst_cl = worst_cl.max((s.cl_max - b.cl_max).abs());
        }
        println!(
            "{name:<28} alpha_CLmax > 0.01 deg from the shipped direct at {off:>4} of {n} speeds ({:.1} %), \
             largest {worst:.3} deg; C_L,max at most {worst_cl:.1e} apart",
            100.0 * off as f64 / n as f64
        );
    };
    report("fast path (shipped table)", &|u| {
        shipped.evaluate(u, 0.0).expect("fast").summary
    });
    for (name, m) in &variants {
        report(name, &|u| m.curve(u, &[0.0]).expect("direct").summary);
    }
}
