use flipper_lift::model::*;
fn main() {
    let p = ModelParams::default();
    let m = Model::new(&p).unwrap();
    // alpha_st of a few stations over a fine speed grid
    let js = [20usize, 60, 100, 140, 200, 300, 431];
    for i in 0..=40 {
        let u = 0.05f64 * (10f64).powf(i as f64 / 40.0);
        let a = m.stall_angles(u).unwrap();
        let row: Vec<String> = js.iter().map(|&j| format!("{:8.4}", a[j].to_degrees())).collect();
        println!("{u:7.4} {}", row.join(" "));
    }
}
