//! Model benchmark (issue: per-cycle speed). Run: `cargo bench --bench model`.
//!
//! On the default humpback parameters, on the rectangular tubercled hydrofoil of
//! tests/model_cases.rs (span bumps) and on its UUV fin (tapered, wall mount) and table
//! planform (theta bumps) it measures, in one run each:
//!   (a) the per-cycle query `Model::evaluate` with U and α changing every call
//!       (seeded pseudo-random U in [0.5, 4] m/s, α in [−20°, 25°]);
//!   (b) one direct evaluation `Model::evaluate_direct` (a fresh separation search at every
//!       station) at one (U, α), on all cores (its stations are spread over them), and
//!       (b1) the same on one thread, like (a);
//!   (c) building the model from parameters (`Model::new`).
//! and prints medians, the ratios (b)/(a) and (b1)/(a) and the accuracy of (a) against (b)
//! at the same queries. Targets: (a) ≤ 2 µs median (issue 11: ≤ 1 µs), (b)/(a) ≥ 10 000,
//! (c) ≤ 2 s. (b) and (b1) alternate query by query, so that both see the same machine.
//! `FLIPPER_LIFT_BENCH_QUICK=1` shortens it.

use flipper_lift::model::{with_build_workers, Model, ModelParams};

#[path = "../tests/model_cases.rs"]
mod cases;
use std::hint::black_box;
use std::time::Instant;

/// xorshift64*: seeded, reproducible inputs.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Medians of one case: (build s, direct s on all cores and on one thread, per-cycle s,
/// accuracy (dC_L, dsf, dangle°, dC_D)).
type Measured = (Model, f64, (f64, f64), f64, (f64, f64, f64, f64));

fn measure(p: &ModelParams, quick: bool) -> Measured {
    // (c) build
    let builds = if quick { 2 } else { 5 };
    let mut tb = Vec::new();
    let mut model = None;
    for _ in 0..builds {
        let t = Instant::now();
        model = Some(black_box(Model::new(black_box(p)).expect("parameters build")));
        tb.push(t.elapsed().as_secs_f64());
    }
    let model = model.expect("built");
    let build = median(&mut tb);

    // queries, U and alpha changing every call
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let n_q = 4096;
    let queries: Vec<(f64, f64)> = (0..n_q)
        .map(|_| (0.5 + 3.5 * rng.next(), (-20.0 + 45.0 * rng.next()).to_radians()))
        .collect();
    // (a) per-cycle: batches of all queries, median per call
    let batches = if quick { 20 } else { 200 };
    let mut ta = Vec::new();
    for _ in 0..batches {
        let t = Instant::now();
        let mut acc = 0.0;
        for &(u, a) in &queries {
            acc += model
                .evaluate(black_box(u), black_box(a))
                .map(|r| r.lift + r.drag)
                .unwrap_or(0.0);
        }
        black_box(acc);
        ta.push(t.elapsed().as_secs_f64() / n_q as f64);
    }
    let per_cycle = median(&mut ta);

    // (b) direct, and the accuracy of (a) at the same queries
    let n_d = if quick { 5 } else { 25 };
    let mut td = Vec::new();
    let mut td1 = Vec::new();
    let (mut dcl, mut dsf, mut dang, mut dcd) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for &(u, a) in queries.iter().take(n_d) {
        let t = Instant::now();
        let d = model.evaluate_direct(black_box(u), black_box(a)).expect("valid query");
        td.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let d1 = with_build_workers(1, || {
            model.evaluate_direct(black_box(u), black_box(a)).expect("valid query")
        });
        td1.push(t.elapsed().as_secs_f64());
        assert_eq!(
            format!("{d:?}"),
            format!("{d1:?}"),
            "the direct computation depends on its thread count"
        );
        let f = model.evaluate(u, a).expect("valid query");
        dcl = dcl.max((f.lift_coefficient - d.lift_coefficient).abs());
        dsf = dsf.max((f.stall_fraction - d.stall_fraction).abs());
        dcd = dcd.max((f.drag_coefficient - d.drag_coefficient).abs());
        for (x, y) in [
            (f.summary.alpha_onset, d.summary.alpha_onset),
            (f.summary.alpha_clmax, d.summary.alpha_clmax),
            (f.summary.alpha_full, d.summary.alpha_full),
        ] {
            dang = dang.max((x - y).abs().to_degrees());
        }
    }
    let direct = (median(&mut td), median(&mut td1));
    (model, build, direct, per_cycle, (dcl, dsf, dang, dcd))
}

fn main() {
    // cargo bench passes --bench; ignore arguments
    let quick = std::env::var_os("FLIPPER_LIFT_BENCH_QUICK").is_some();
    for (label, p) in [
        ("default humpback parameters", ModelParams::default()),
        (
            "rectangular hydrofoil, span bumps (tests/model_cases.rs)",
            cases::hydrofoil(),
        ),
        ("UUV fin, tapered 0.5, wall mount, span bumps", cases::uuv_fin()),
        ("table planform, theta bumps", cases::table_wing()),
    ] {
        let (model, build, (direct, direct1), per_cycle, (dcl, dsf, dang, dcd)) = measure(&p, quick);
        println!(
            "flipper_lift model benchmark ({label}, {} stations, {} speed nodes)",
            model.stations().len(),
            model.table_nodes()
        );
        println!(
            "(c) build Model::new          median {:>10.3} ms   target <= 2000 ms",
            build * 1e3
        );
        println!(
            "(b) direct evaluation         median {:>10.3} ms   (all cores)",
            direct * 1e3
        );
        println!("(b1) direct, one thread       median {:>10.3} ms", direct1 * 1e3);
        println!(
            "(a) per-cycle evaluate        median {:>10.3} us   target <= 2 us (issue 8), <= 1 us (issue 11)",
            per_cycle * 1e6
        );
        println!(
            "    ratio (b)/(a)                    {:>10.0}      target >= 10000",
            direct / per_cycle
        );
        println!("    ratio (b1)/(a), both on one thread {:>8.0}", direct1 / per_cycle);
        println!(
            "    accuracy of (a) vs (b) over the direct queries: |dC_L| <= {dcl:.2e}, |d stall fraction| <= {dsf:.2e}, |d derived angle| <= {dang:.2e} deg, |dC_D| <= {dcd:.2e}"
        );
    }
}
