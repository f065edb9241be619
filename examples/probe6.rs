use flipper_lift::model::*;
fn main() {
    let mut p = ModelParams::default();
    p.numerics.max_speed = 5.0;
    p.stall.speed_floor = 0.4;
    let m = Model::new(&p).unwrap();
    let n = 20000;
    let mut s = 0.0;
    for i in 0..n {
        let u = 0.5 + 3.5 * ((i * 7919) % 1000) as f64 / 1000.0;
        let a = (0.0f64).to_radians() + 0.0 * i as f64;
        s += m.evaluate(u, a).unwrap().lift;
    }
    println!("{s}");
}
