use flipper_lift::model::*;
fn main() {
    let alphas: Vec<f64> = (0..=44).map(|i| (4.0 + i as f64 * 0.37).to_radians()).collect();
    for u in [1.0, 2.6] {
        let mut curves = Vec::new();
        for m in [864usize, 1728, 3456, 6912] {
            let mut p = ModelParams::default();
            p.numerics.stations = m;
            curves.push((
                m,
                Model::without_speed_table(&p, Downwash::Full)
                    .unwrap()
                    .curve(u, &alphas)
                    .unwrap(),
            ));
        }
        let r = &curves[3].1;
        for (m, c) in &curves[..3] {
            let mut w = (0.0f64, 0.0f64, 0.0f64);
            for (i, (x, y)) in c.points.iter().zip(&r.points).enumerate() {
                let d = (x.lift_coefficient - y.lift_coefficient).abs();
                if d > w.0 {
                    w.0 = d;
                    w.2 = alphas[i].to_degrees();
                }
                w.1 = w.1.max((x.stall_fraction - y.stall_fraction).abs());
            }
            println!("U {u} M {m}: dCL {:.2e} (at {:.2} deg) dsf {:.2e}", w.0, w.2, w.1);
        }
    }
}
