//! `flipper_lift figures --out DIR`: the paper's Fig. 2, 3(a), 3(b) and 4(a) recomputed with
//! this model, each as CSV and SVG (MODEL.md §8 says what they show).

use super::error::{arg, CliError, Result};
use super::plot::{write_svg, Panel, Series, COLORS};
use crate::model::joukowski::Section;
use crate::model::{Downwash, Model, ModelParams};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `flipper_lift figures`.
#[derive(clap::Args, Debug)]
pub struct FiguresArgs {
    /// Directory to write fig2.csv/.svg, fig3a.*, fig3b.*, fig4a.* into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Flow speed of every figure, m/s (the paper's 2.6).
    #[arg(long, default_value_t = 2.6, value_name = "M_PER_S")]
    pub speed: f64,
}

fn model(eta: f64, k: u32, downwash: Downwash) -> Result<Model> {
    Model::without_speed_table(&ModelParams::default().with_bumps(eta, k), downwash).map_err(|err| CliError::Build {
        what: format!("building the model for eta = {eta}, k = {k}"),
        err,
    })
}

fn write(dir: &Path, name: &str, csv: &str, panels: &[Panel]) -> Result<()> {
    let c = dir.join(format!("{name}.csv"));
    std::fs::write(&c, csv).map_err(|err| CliError::Io {
        what: format!("writing {}", c.display()),
        err,
    })?;
    write_svg(&dir.join(format!("{name}.svg")), panels, 760, 440)?;
    eprintln!("wrote {} and {name}.svg", c.display());
    Ok(())
}

fn alphas_deg(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step).round() as usize;
    (0..=n).map(|i| lo + step * i as f64).collect()
}

/// Fig. 2: top-surface C_p of the root bump (θ = 90°) and the neighbouring trough (θ = 85°)
/// at α = 6°, η = 0.1, k = 36.
fn fig2(dir: &Path) -> Result<()> {
    let m = model(0.1, 36, Downwash::Full)?;
    let mut csv = String::from("section,theta_deg,x_over_c,cp\n");
    let mut series = Vec::new();
    for (name, theta_deg, color) in [("bump", 90.0f64, COLORS[3]), ("trough", 85.0, COLORS[1])] {
        let th = theta_deg.to_radians();
        let tc = 0.23 / (1.0 + 0.1 * (36.0 * th).cos());
        let s = Section::with_thickness_ratio(tc)?;
        let ae = 6f64.to_radians() * m.g(th);
        let mut pts = Vec::new();
        for i in 1..400 {
            let phi = std::f64::consts::PI * (1.0 - (i as f64 / 400.0).powi(2));
            let p = s.surface(phi, ae);
            writeln!(csv, "{name},{theta_deg},{:.6},{:.6}", p.x, p.cp)?;
            pts.push((p.x, p.cp));
        }
        series.push(Series {
            name: format!("{name} (theta = {theta_deg} deg, t/c = {tc:.4})"),
            points: pts,
            color,
            dashed: false,
        });
    }
    write(
        dir,
        "fig2",
        &csv,
        &[Panel {
            title: "Fig. 2(a): top-surface C_p, alpha = 6 deg, eta = 0.1, k = 36".into(),
            x_label: "x/c".into(),
            y_label: "C_p".into(),
            series,
        }],
    )
}

/// Fig. 3(a): local stall angle against t/c.
fn fig3a(dir: &Path, speed: f64) -> Result<()> {
    let m = model(0.0, 36, Downwash::Full)?;
    let mut csv = String::from("thickness_ratio,stall_angle_deg\n");
    let mut pts = Vec::new();
    for i in 0..=40 {
        let tc = 0.16 + 0.0035 * i as f64;
        let a = m.local_stall_angle(tc, speed)?.to_degrees();
        writeln!(csv, "{tc:.4},{a:.6}")?;
        pts.push((tc, a));
    }
    write(
        dir,
        "fig3a",
        &csv,
        &[Panel {
            title: "Fig. 3(a): local stall angle against thickness ratio".into(),
            x_label: "t/c".into(),
            y_label: "stall angle (deg)".into(),
            series: vec![Series {
                name: String::new(),
                points: pts,
                color: COLORS[3],
                dashed: false,
            }],
        }],
    )
}

/// Fig. 3(b): stalled area against α, full and uniform downwash, η = 0.1, k = 36.
fn fig3b(dir: &Path, speed: f64) -> Result<()> {
    let al = alphas_deg(4.0, 24.0, 0.1);
    let rad: Vec<f64> = al.iter().map(|d| d.to_radians()).collect();
    let full = model(0.1, 36, Downwash::Full)?.curve(speed, &rad)?;
    let uni = model(0.1, 36, Downwash::Uniform)?.curve(speed, &rad)?;
    let mut csv = String::from("alpha_deg,stalled_percent_full_downwash,stalled_percent_uniform_downwash\n");
    for (i, d) in al.iter().enumerate() {
        writeln!(
            csv,
            "{d:.2},{:.6},{:.6}",
            100.0 * full.points[i].stall_fraction,
            100.0 * uni.points[i].stall_fraction
        )?;
    }
    let pts = |c: &crate::model::Curve| -> Vec<(f64, f64)> {
        al.iter()
            .zip(&c.points)
            .map(|(d, p)| (*d, 100.0 * p.stall_fraction))
            .collect()
    };
    write(
        dir,
        "fig3b",
        &csv,
        &[Panel {
            title: "Fig. 3(b): wing area in stall, eta = 0.1, k = 36".into(),
            x_label: "angle of attack (deg)".into(),
            y_label: "stalled area (%)".into(),
            series: vec![
                Series {
                    name: "full downwash".into(),
                    points: pts(&full),
                    color: COLORS[0],
                    dashed: false,
                },
                Series {
                    name: "uniform downwash".into(),
                    points: pts(&uni),
                    color: COLORS[0],
                    dashed: true,
                },
            ],
        }],
    )
}

/// Fig. 4(a): C_L against α for η = 0, 0.025, 0.05, 0.12 with k = 16 (8 bumps per wing,
/// solid) and k = 8 (4 bumps, dashed).
fn fig4a(dir: &Path, speed: f64) -> Result<()> {
    let al = alphas_deg(0.0, 26.0, 0.1);
    let rad: Vec<f64> = al.iter().map(|d| d.to_radians()).collect();
    let mut cols = vec![(
        "eta0".to_string(),
        model(0.0, 16, Downwash::Full)?.curve(speed, &rad)?,
        COLORS[0],
        false,
    )];
    for (eta, color) in [(0.025, COLORS[1]), (0.05, COLORS[2]), (0.12, COLORS[3])] {
        for (k, dashed) in [(16u32, false), (8, true)] {
            cols.push((
                format!("eta{eta}_k{k}"),
                model(eta, k, Downwash::Full)?.curve(speed, &rad)?,
                color,
                dashed,
            ));
        }
    }
    let mut csv = String::from("alpha_deg");
    for (n, ..) in &cols {
        write!(csv, ",cl_{n}")?;
    }
    csv.push('\n');
    for (i, d) in al.iter().enumerate() {
        write!(csv, "{d:.2}")?;
        for (_, c, ..) in &cols {
            write!(csv, ",{:.6}", c.points[i].lift_coefficient)?;
        }
        csv.push('\n');
    }
    let series = cols
        .iter()
        .map(|(n, c, color, dashed)| Series {
            name: n.replace('_', " "),
            points: al
                .iter()
                .zip(&c.points)
                .map(|(d, p)| (*d, p.lift_coefficient))
                .collect(),
            color: *color,
            dashed: *dashed,
        })
        .collect();
    write(
        dir,
        "fig4a",
        &csv,
        &[Panel {
            title: "Fig. 4(a): lift curves, k = 16 solid, k = 8 dashed".into(),
            x_label: "angle of attack (deg)".into(),
            y_label: "C_L".into(),
            series,
        }],
    )
}

/// Runs `flipper_lift figures`.
pub fn run(a: FiguresArgs) -> Result<()> {
    if !(a.speed.is_finite() && a.speed > 0.0) {
        return Err(arg(format!("--speed must be a finite speed > 0 m/s, got {}", a.speed)));
    }
    std::fs::create_dir_all(&a.out).map_err(|err| CliError::Io {
        what: format!("creating {}", a.out.display()),
        err,
    })?;
    fig2(&a.out)?;
    fig3a(&a.out, a.speed)?;
    fig3b(&a.out, a.speed)?;
    fig4a(&a.out, a.speed)?;
    Ok(())
}
