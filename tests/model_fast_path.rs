//! The per-cycle path (speed table + interpolation) against the direct computation (a
//! fresh separation search at every station at exactly that speed), MODEL.md §4–§6.
//!
//! Tolerances are the issue's: 1e-4 in C_L and stall fraction, 0.01° in the derived angles.
//! Speeds are chosen midway between table nodes (where interpolation error is largest),
//! plus the ends of the table, and both signs of α are checked.

use flipper_lift::model::{CalibrationMode, Model, ModelParams};

fn off_node_speeds(m: &Model) -> Vec<f64> {
    let s = m.table_speeds();
    let mut v = Vec::new();
    // geometric midpoints of a spread of intervals, including the first and the last
    for i in [0, 1, s.len() / 4, s.len() / 2, 3 * s.len() / 4, s.len() - 2] {
        v.push((s[i] * s[i + 1]).sqrt());
    }
    v.push(2.6);
    v.push(s[0] * 1.0001);
    v.push(s[s.len() - 1] * 0.9999);
    v
}

fn check(m: &Model, label: &str) {
    let alphas: Vec<f64> = (-60..=60).map(|i| (i as f64 * 0.5).to_radians()).collect();
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for u in off_node_speeds(m) {
        let direct = m.curve(u, &alphas).unwrap();
        for p in &direct.points {
            let fast = m.evaluate(u, p.alpha).unwrap();
            let dcl = (fast.lift_coefficient - p.lift_coefficient).abs();
            let dsf = (fast.stall_fraction - p.stall_fraction).abs();
            worst.0 = worst.0.max(dcl);
            worst.1 = worst.1.max(dsf);
            assert!(
                dcl <= 1e-4 && dsf <= 1e-4,
                "{label}: U = {u} m/s, alpha = {:.2} deg: fast C_L {} sf {} vs direct {} {}",
                p.alpha.to_degrees(),
                fast.lift_coefficient,
                fast.stall_fraction,
                p.lift_coefficient,
                p.stall_fraction
            );
        }
        let fast = m.evaluate(u, 0.1).unwrap().summary;
        let d = direct.summary;
        for (name, a, b) in [
            ("alpha_onset", fast.alpha_onset, d.alpha_onset),
            ("alpha_clmax", fast.alpha_clmax, d.alpha_clmax),
            ("alpha_full", fast.alpha_full, d.alpha_full),
        ] {
            let err = (a - b).abs().to_degrees();
            worst.2 = worst.2.max(err);
            assert!(
                err <= 0.01,
                "{label}: U = {u}: {name} fast {} deg vs direct {} deg",
                a.to_degrees(),
                b.to_degrees()
            );
        }
        assert!(
            (fast.cl_max - d.cl_max).abs() <= 1e-4,
            "{label}: U = {u}: cl_max {} vs {}",
            fast.cl_max,
            d.cl_max
        );
    }
    eprintln!(
        "{label}: worst |dC_L| = {:.2e}, |d sf| = {:.2e}, |d angle| = {:.2e} deg",
        worst.0, worst.1, worst.2
    );
}

#[test]
fn fast_path_matches_direct_humpback_current_speed() {
    let m = Model::new(&ModelParams::default()).unwrap();
    check(&m, "humpback current_speed");
}

#[test]
fn fast_path_matches_direct_fixed_speed_calibration() {
    let mut p = ModelParams::default();
    p.stall.calibration_mode = CalibrationMode::FixedSpeed;
    let m = Model::new(&p).unwrap();
    check(&m, "humpback fixed_speed");
}

#[test]
fn fast_path_matches_direct_paper_fig3b_wing() {
    // eta = 0.1, k = 36: the paper's Fig. 3(b) case, far from the default geometry
    let m = Model::new(&ModelParams::default().with_bumps(0.1, 36)).unwrap();
    check(&m, "eta 0.1 k 36");
}
