use flipper_lift::model::*;
fn main() {
    let m = Model::new(&ModelParams::default()).unwrap();
    let u = 2.4294;
    let al: Vec<f64> = (0..=200).map(|i| (10.5 + i as f64 * 0.01).to_radians()).collect();
    let d = m.curve(u, &al).unwrap();
    let f = m.evaluate(u, 0.2).unwrap();
    println!(
        "direct clmax {:.5} deg {:.9}  fast {:.5} deg {:.9}",
        d.summary.alpha_clmax.to_degrees(),
        d.summary.cl_max,
        f.summary.alpha_clmax.to_degrees(),
        f.summary.cl_max
    );
    for p in d.points.iter().step_by(10) {
        let q = m.evaluate(u, p.alpha).unwrap();
        println!(
            "{:.2} {:.8} fast {:.8}",
            p.alpha.to_degrees(),
            p.lift_coefficient,
            q.lift_coefficient
        );
    }
}
#[allow(dead_code)]
fn modes() {
    use flipper_lift::model::lifting_line::*;
    let p = ModelParams::default();
    let ll = LiftingLineNumbers {
        sigma: std::f64::consts::PI * p.wing.root_chord / (4.0 * p.wing.semi_span),
        t: THICKNESS_FACTOR * 0.23,
        eta: 0.06,
    };
    let r = solve_galerkin(ll, &p.bumps.modes, 608).unwrap();
    for n in [37usize, 72, 73, 145, 304] {
        let b = solve_galerkin(ll, &p.bumps.modes, n).unwrap();
        let ge = (1..400)
            .map(|i| {
                let th = std::f64::consts::PI * (i as f64) / 400.0;
                (g_of(&b, th) - g_of(&r, th)).abs()
            })
            .fold(0.0, f64::max);
        println!("N {n}: cl err {:.3e} g err {:.3e}", (b[0] - r[0]).abs(), ge);
    }
}
