use flipper_lift::model::*;
fn main() {
    let p = ModelParams::default();
    let m = Model::new(&p).unwrap();
    let st = m.stations();
    // find stations where alpha_st is small at low U
    for &u in &[0.05f64, 0.06, 0.07, 0.08, 0.1, 0.15, 0.2, 0.3, 0.5] {
        let a = m.stall_angles(u).unwrap();
        let n0 = a.iter().filter(|&&x| x < 1e-6).count();
        let minj = (0..a.len()).min_by(|&i, &j| a[i].total_cmp(&a[j])).unwrap();
        println!(
            "U {u}: zero-stall stations {n0}, min alpha_st {:.4} deg at j {minj} theta {:.3} deg; root j=431: {:.4}",
            a[minj].to_degrees(),
            st[minj].theta.to_degrees(),
            a[431].to_degrees()
        );
    }
    // X(alpha_e) of a trough station near the root at low speed
    let j = 431;
    let s = &st[j];
    println!("station {j}: chord {} tc {} g {}", s.chord, s.thickness_ratio, s.g);
    for &u in &[0.05, 0.1, 0.3, 2.6] {
        let th = stratford::Thresholds::new(u, s.chord, 1.35e-6);
        let line: Vec<String> = [0.0, 0.001, 0.01, 0.05, 0.1, 0.15, 0.2]
            .iter()
            .map(|&ae| {
                let r = stratford::separation(&s.section, ae, th);
                format!("{ae}:{:.4}{:?}", r.x_s, r.rule)
            })
            .collect();
        println!(" U {u} tau {:.3}: {}", th.separate, line.join(" "));
    }
}
