//! The `span` command, run as a user would (the built binary), against closed forms of the
//! smooth elliptic wing (MODEL.md §2, §5, §6) and against `curve` (a second command whose
//! total lift comes from the lift sums, not from the per-station rows).

use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flipper_lift"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Runs `span --csv ARGS` and returns the rows (header checked).
fn span_csv(args: &[&str]) -> Vec<Vec<f64>> {
    let out = bin().arg("span").arg("--csv").args(args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("y,chord,thickness_ratio,g,alpha_stall_deg,stalled,section_lift_coefficient,lift_per_span")
    );
    lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

const S: f64 = 3.6;
const C0: f64 = 0.751420059187965;
const TC: f64 = 0.23;
const RHO: f64 = 1025.0;
const K_T: f64 = 0.769_800_358_919_501; // 4/(3√3)

#[test]
fn smooth_elliptic_rows_are_the_closed_forms() {
    let u = 2.6;
    let a = 6f64.to_radians();
    let rows = span_csv(&[
        "--params",
        "params/smooth_elliptic.yaml",
        "--speed",
        "2.6",
        "--alpha-deg",
        "6",
    ]);
    assert!(rows.len() >= 720, "{} stations", rows.len());
    // the smooth elliptic wing: g = 1/(1 + σ(1+T)) everywhere (MODEL.md §2)
    let sigma = std::f64::consts::PI * C0 / (4.0 * S);
    let g = 1.0 / (1.0 + sigma * (1.0 + K_T * TC));
    let mut prev_y = -f64::INFINITY;
    for r in &rows {
        let (y, chord, tc, gr, ast, stalled, cl, l) = (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7]);
        assert!(y > prev_y && y.abs() < S, "rows ascend in y inside the span: {y}");
        prev_y = y;
        let c = C0 * (1.0 - (y / S).powi(2)).sqrt();
        assert!((chord - c).abs() < 1e-8, "chord at {y}: {chord} vs {c}");
        assert!((tc - TC).abs() < 1e-8);
        assert!((gr - g).abs() < 1e-8, "g at {y}: {gr} vs {g}");
        // calibrated on itself: every station of the smooth wing stalls at α_cal = 12° (§5)
        assert!((ast - 12.0).abs() < 1e-5, "stall angle at {y}: {ast}");
        assert!(stalled.abs() < 1e-12, "attached at 6 deg: {r:?}");
        // attached section lift per span ρU²π(c + (4/(3√3))t)α_e (§6), and C_l = l/(½ρU²c)
        let want = RHO * u * u * std::f64::consts::PI * (c + K_T * TC * c) * g * a;
        assert!(
            (l - want).abs() < 1e-5 * want.abs().max(1.0),
            "lift per span at {y}: {l} vs {want}"
        );
        assert!((cl - l / (0.5 * RHO * u * u * c)).abs() < 1e-6 * cl.abs().max(1.0));
    }
    // symmetric about the root
    let n = rows.len();
    for j in 0..n / 2 {
        assert!((rows[j][0] + rows[n - 1 - j][0]).abs() < 1e-9);
        assert!((rows[j][7] - rows[n - 1 - j][7]).abs() < 1e-9 * rows[j][7].abs().max(1.0));
    }
}

#[test]
fn beyond_stall_every_section_carries_the_post_stall_lift() {
    let rows = span_csv(&["--params", "params/smooth_elliptic.yaml", "--alpha-deg=-14"]);
    for r in &rows {
        assert!((r[5] - 1.0).abs() < 1e-12, "stalled at 14 deg: {r:?}");
        // C_l,post = 0.6 with the sign of α (MODEL.md §6)
        assert!((r[6] + 0.6).abs() < 1e-9, "{r:?}");
    }
}

/// Σ l dy over the rows, the cell widths from the rows alone: θ_j = acos(y_j/s) cell-centred
/// over the M stations of the span −s…s, dy = s sin θ_j π/M.
fn rows_lift(rows: &[Vec<f64>], s: f64, m: usize) -> f64 {
    rows.iter()
        .map(|r| r[7] * s * (r[0] / s).acos().sin() * std::f64::consts::PI / m as f64)
        .sum()
}

/// The lift column of `curve --csv ARGS` (one angle).
fn curve_lift(args: &[&str]) -> f64 {
    let out = bin().args(["curve", "--csv"]).args(args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines().nth(1).unwrap().split(',').nth(3).unwrap().parse().unwrap()
}

#[test]
fn span_lift_sums_to_the_curve_lift() {
    for (extra, alpha) in [(vec![], "9"), (vec!["--set", "bumps.amplitude=0.1"], "13.5")] {
        let mut args = vec!["--speed", "1.5", "--alpha-deg", alpha];
        args.extend(extra.iter().copied());
        let rows = span_csv(&args);
        let total = rows_lift(&rows, S, rows.len());
        let lift = curve_lift(&args);
        assert!(
            (total - lift).abs() < 1e-6 * lift.abs(),
            "alpha {alpha}: span rows sum to {total} N, curve says {lift} N"
        );
    }
}

#[test]
fn a_wall_fin_is_shown_root_to_tip_and_its_rows_sum_to_its_lift() {
    // params/uuv_fin.yaml: one fin on a hull (wing.mount wall). Its rows are the fin only,
    // 0 < y < s (the half y < 0 is the hull's mirror image), and they integrate to the lift
    // `curve` reports for the fin: half the mirrored pair's (MODEL.md §9)
    const S_FIN: f64 = 0.2; // wing.semi_span of params/uuv_fin.yaml
    for alpha in ["8", "-15"] {
        let args = [
            "--params",
            "params/uuv_fin.yaml",
            "--speed",
            "1.5",
            "--alpha-deg",
            alpha,
        ];
        let rows = span_csv(&args);
        assert!(rows.len() > 10);
        assert!(
            rows.iter().all(|r| r[0] > 0.0 && r[0] < S_FIN),
            "alpha {alpha}: a row outside the fin (0, s)"
        );
        // the pair's M stations: the fin holds half of them
        let total = rows_lift(&rows, S_FIN, 2 * rows.len());
        let lift = curve_lift(&args);
        assert!(
            (total - lift).abs() < 1e-6 * lift.abs(),
            "alpha {alpha}: the fin's rows sum to {total} N, curve says {lift} N"
        );
    }
}

#[test]
fn a_rectangular_wing_stalls_root_first() {
    let rows = span_csv(&[
        "--params",
        "params/smooth_elliptic.yaml",
        "--set",
        "wing.planform=rectangular",
        "--alpha-deg",
        "12.2",
    ]);
    // smooth: the station of largest g (the root) stalls first, at exactly α_cal (MODEL.md §9)
    let lowest = rows.iter().min_by(|p, q| p[4].total_cmp(&q[4])).unwrap();
    assert!(lowest[0].abs() < 0.05 * S, "first to stall at y = {}", lowest[0]);
    assert!((lowest[4] - 12.0).abs() < 1e-4, "{lowest:?}");
    // the stalled stations at 12.2° form one stretch around the root
    let stalled: Vec<f64> = rows.iter().filter(|r| r[5] > 0.5).map(|r| r[0]).collect();
    assert!(!stalled.is_empty());
    let reach = stalled.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    assert!(
        rows.iter().filter(|r| r[0].abs() < reach).all(|r| r[5] > 0.0),
        "one stretch around the root"
    );
    assert!(reach < 0.9 * S, "the tips are still attached: reach {reach}");
}

#[test]
fn bad_arguments_are_errors() {
    for args in [
        &["span", "--alpha-deg", "95"][..],
        &["span", "--alpha-deg", "nan"],
        &["span", "--alpha-deg", "5", "--speed", "-1"],
    ] {
        let out = bin().args(args).output().unwrap();
        assert!(!out.status.success(), "{args:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"), "{args:?}");
    }
}
