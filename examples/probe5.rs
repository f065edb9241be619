use flipper_lift::model::*;
use std::time::Instant;
fn main() {
    let m = Model::new(&ModelParams::default()).unwrap();
    let n = 200000;
    for (lo, hi) in [(0.0, 0.0), (2.0, 2.0), (12.0, 12.0), (30.0, 30.0), (-20.0, 25.0)] {
        let mut s = 0.0;
        let t = Instant::now();
        for i in 0..n {
            let u = 0.5 + 3.5 * ((i * 7919) % 1000) as f64 / 1000.0;
            let a = (lo + (hi - lo) * ((i * 104729) % 1000) as f64 / 1000.0f64).to_radians();
            s += m.evaluate(u, a).unwrap().lift;
        }
        println!(
            "alpha {lo}..{hi}: {:.3} us/call ({s})",
            t.elapsed().as_secs_f64() / n as f64 * 1e6
        );
    }
}
