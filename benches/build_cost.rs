//! Build-cost estimate against the measured build (issue 9 item 3). Run:
//! `cargo bench --bench build_cost` (about two minutes of both cores; nice it on a shared
//! machine). `FLIPPER_LIFT_BENCH_QUICK=1` leaves out the three costliest geometries.
//!
//! For each geometry it builds `Model::new` once and prints the counts, the estimate of
//! `model::cost::estimate` (CPU seconds), the measured CPU seconds of the process during the
//! build (getrusage: user + system of every thread), their ratio, and the wall time.
//! `FLIPPER_LIFT_BENCH_FEATURES=1` also prints the raw cost features (the calibration
//! input of `model::cost::PER_UNIT`). Target: every ratio within
//! `model::cost::ACCURACY_FACTOR` either way.

use flipper_lift::model::cost::{estimate, features, ACCURACY_FACTOR};
use flipper_lift::model::{BumpSpacing, CalibrationMode, ChordTable, Model, ModelParams, Mount, Planform};
use std::hint::black_box;
use std::time::Instant;

#[path = "../tests/model_cases.rs"]
mod cases;

/// CPU seconds (user + system) of this process so far.
fn cpu_seconds() -> f64 {
    // SAFETY: getrusage writes the struct we pass and nothing else.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

fn with(f: impl FnOnce(&mut ModelParams)) -> ModelParams {
    let mut p = ModelParams::default();
    f(&mut p);
    p
}

fn geometries(quick: bool) -> Vec<(&'static str, ModelParams)> {
    let mut g = vec![
        ("default humpback (k 36)", ModelParams::default()),
        ("smooth elliptic", ModelParams::smooth()),
        ("humpback, modes 1024", with(|p| p.numerics.modes = 1024)),
        ("humpback, modes 2048", with(|p| p.numerics.modes = 2048)),
        ("humpback, stations 4000", with(|p| p.numerics.stations = 4000)),
        ("humpback, k 100", ModelParams::default().with_bumps(0.06, 100)),
        (
            "humpback, fixed_speed",
            with(|p| p.stall.calibration_mode = CalibrationMode::FixedSpeed),
        ),
        (
            "humpback, 0.001..1000 m/s",
            with(|p| {
                p.numerics.max_speed = 1000.0;
                p.stall.speed_floor = 0.001;
            }),
        ),
        ("hydrofoil (rectangular, span bumps)", cases::hydrofoil()),
        ("uuv fin (tapered, wall, span bumps)", cases::uuv_fin()),
        (
            "table planform, k 36",
            with(|p| {
                p.wing.planform = Planform::Table;
                p.wing.chord_table = ChordTable {
                    span_fraction: vec![0.0, 0.5, 1.0],
                    chord_fraction: vec![1.0, 0.8, 0.3],
                };
            }),
        ),
        (
            "rectangular wall, smooth",
            with(|p| {
                p.bumps.amplitude = 0.0;
                p.wing.planform = Planform::Rectangular;
                p.wing.mount = Mount::Wall;
            }),
        ),
    ];
    if !quick {
        g.push(("humpback, modes 4096", with(|p| p.numerics.modes = 4096)));
        g.push(("humpback, stations 20000", with(|p| p.numerics.stations = 20000)));
        g.push(("humpback, k 200", ModelParams::default().with_bumps(0.06, 200)));
        g.push((
            "span bumps, wavelength 0.1 m",
            with(|p| {
                p.bumps.spacing = BumpSpacing::Span;
                p.bumps.wavelength = 0.1;
            }),
        ));
    }
    g
}

fn main() {
    let quick = std::env::var_os("FLIPPER_LIFT_BENCH_QUICK").is_some();
    let show_features = std::env::var_os("FLIPPER_LIFT_BENCH_FEATURES").is_some();
    println!("flipper_lift build-cost bench: estimate (model::cost) vs measured Model::new, CPU seconds");
    println!(
        "| geometry | N | M (kept) | nodes | estimate CPU s | measured CPU s | estimate / measured | wall s | dominant |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut worst: f64 = 1.0;
    for (label, p) in geometries(quick) {
        let est = estimate(&p);
        let (c, f) = features(&p);
        let (cpu0, t0) = (cpu_seconds(), Instant::now());
        black_box(Model::new(black_box(&p)).expect("the geometry builds"));
        let (cpu, wall) = (cpu_seconds() - cpu0, t0.elapsed().as_secs_f64());
        let ratio = est.seconds / cpu;
        worst = worst.max(ratio.max(1.0 / ratio));
        println!(
            "| {label} | {} | {} ({}) | {} | {:.2} | {:.2} | {:.2} | {:.2} | {} |",
            c.modes,
            c.stations,
            c.kept,
            c.nodes,
            est.seconds,
            cpu,
            ratio,
            wall,
            est.reasons()
        );
        if show_features {
            let f: Vec<String> = f.iter().map(|x| format!("{x:e}")).collect();
            println!("FEATURES {cpu:.4} {}", f.join(" "));
        }
    }
    println!(
        "worst factor between estimate and measurement: {worst:.2} (target <= {ACCURACY_FACTOR}); {}",
        if worst <= ACCURACY_FACTOR { "met" } else { "MISSED" }
    );
}
