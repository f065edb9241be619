//! `flipper_lift span`: the spanwise picture at one operating point (U, α), one row per
//! station, computed directly (a fresh separation search at every station): where the fin
//! stalls first, and how the lift is spread along it. The rows cover the wing the lift is
//! reported for: the whole span −s…s for `wing.mount free`, the fin from root to tip
//! (0…s) for `wall` (see [`crate::model::Model::span`]).

use super::error::{arg, build, Result};
use super::plot::{write_svg, Panel, Series, COLORS};
use crate::model::{Downwash, Model};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `flipper_lift span`.
#[derive(clap::Args, Debug)]
pub struct SpanArgs {
    /// The fin (`--params`, `--set`) and the flow speed (`--speed`).
    #[command(flatten)]
    pub fin: super::FinArgs,
    /// Angle of attack in degrees (a person reads it; the model works in radians).
    #[arg(long = "alpha-deg", value_name = "A", allow_negative_numbers = true)]
    pub alpha_deg: f64,
    /// Print CSV on stdout instead of the table.
    #[arg(long)]
    pub csv: bool,
    /// Also draw chord, local stall angle against alpha and the stalled stretches into this SVG.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// The CSV header (one row per station).
pub const CSV_HEADER: &str = "y,chord,thickness_ratio,g,alpha_stall_deg,stalled,section_lift_coefficient,lift_per_span";

/// Runs `flipper_lift span`.
pub fn run(a: SpanArgs) -> Result<()> {
    let params = a.fin.load()?;
    if !(a.alpha_deg.is_finite() && a.alpha_deg.abs() < 90.0) {
        return Err(arg(format!(
            "--alpha-deg must be finite and inside (-90, 90), got {}",
            a.alpha_deg
        )));
    }
    let alpha = a.alpha_deg.to_radians();
    let model = Model::without_speed_table(&params, Downwash::Full).map_err(build)?;
    super::note_aspect_ratio(&model);
    let rows = model.span(a.fin.speed, alpha)?;
    let mut out = String::new();
    if a.csv {
        writeln!(out, "{CSV_HEADER}")?;
        for r in &rows {
            writeln!(
                out,
                // shortest round-trip form: a row read back is the model's number exactly
                "{},{},{},{},{},{},{},{}",
                r.y,
                r.chord,
                r.thickness_ratio,
                r.g,
                r.alpha_stall.to_degrees(),
                r.stalled,
                r.section_lift_coefficient,
                r.lift_per_span
            )?;
        }
    } else {
        writeln!(
            out,
            "flipper_lift span: U = {} m/s, alpha = {} deg, planform {}, mount {}, AR = {:.3}, {} stations",
            a.fin.speed,
            a.alpha_deg,
            params.wing.planform.as_str(),
            params.wing.mount.as_str(),
            model.aspect_ratio(),
            rows.len()
        )?;
        writeln!(
            out,
            "{:>10} {:>9} {:>7} {:>8} {:>10} {:>8} {:>8} {:>12}",
            "y_m", "chord_m", "t/c", "g", "a_stall", "stalled", "C_l", "lift_N_per_m"
        )?;
        for r in &rows {
            writeln!(
                out,
                "{:>10.4} {:>9.5} {:>7.4} {:>8.5} {:>10.3} {:>8.4} {:>8.4} {:>12.2}",
                r.y,
                r.chord,
                r.thickness_ratio,
                r.g,
                r.alpha_stall.to_degrees(),
                r.stalled,
                r.section_lift_coefficient,
                r.lift_per_span
            )?;
        }
        // where it stalls first: the station with the lowest local stall angle
        if let Some(first) = rows.iter().min_by(|p, q| p.alpha_stall.total_cmp(&q.alpha_stall)) {
            writeln!(
                out,
                "first to stall: |y| = {:.4} m ({:.1} % of the semi-span), at alpha = {:.3} deg",
                first.y.abs(),
                100.0 * first.y.abs() / params.wing.semi_span,
                first.alpha_stall.to_degrees()
            )?;
        }
        let stalled: f64 = rows.iter().map(|r| r.stalled * r.chord * r.width).sum();
        let area: f64 = rows.iter().map(|r| r.chord * r.width).sum();
        writeln!(out, "stalled: {:.2} % of the planform", 100.0 * stalled / area)?;
    }
    print!("{out}");
    if let Some(svg) = &a.svg {
        let pts = |f: &dyn Fn(&crate::model::SpanStation) -> f64| -> Vec<(f64, f64)> {
            rows.iter().map(|r| (r.y, f(r))).collect()
        };
        let ends = (
            rows.first().map(|r| r.y).unwrap_or(-1.0),
            rows.last().map(|r| r.y).unwrap_or(1.0),
        );
        let a_abs = a.alpha_deg.abs();
        write_svg(
            svg,
            &[
                Panel {
                    title: format!(
                        "Chord ({} planform, {} mount)",
                        params.wing.planform.as_str(),
                        params.wing.mount.as_str()
                    ),
                    x_label: "span position y (m)".into(),
                    y_label: "chord (m)".into(),
                    series: vec![Series {
                        name: String::new(),
                        points: pts(&|r| r.chord),
                        color: COLORS[0],
                        dashed: false,
                    }],
                },
                Panel {
                    title: format!(
                        "Local stall angle against |alpha| = {a_abs} deg, U = {} m/s",
                        a.fin.speed
                    ),
                    x_label: "span position y (m)".into(),
                    y_label: "angle (deg)".into(),
                    series: vec![
                        Series {
                            name: "local stall angle".into(),
                            // never-stalling stations (90 deg) would flatten the picture
                            points: pts(&|r| r.alpha_stall.to_degrees().min(3.0 * a_abs.max(10.0))),
                            color: COLORS[3],
                            dashed: false,
                        },
                        Series {
                            name: "|alpha|".into(),
                            points: vec![(ends.0, a_abs), (ends.1, a_abs)],
                            color: COLORS[1],
                            dashed: true,
                        },
                    ],
                },
                Panel {
                    title: "Stalled stretches (stalled fraction of each station)".into(),
                    x_label: "span position y (m)".into(),
                    y_label: "stalled".into(),
                    series: vec![Series {
                        name: String::new(),
                        points: pts(&|r| r.stalled),
                        color: COLORS[1],
                        dashed: false,
                    }],
                },
            ],
            800,
            300,
        )?;
        eprintln!("wrote {}", svg.display());
    }
    Ok(())
}
