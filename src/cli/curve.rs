//! `flipper_lift curve`: the lift curve C_L(α) and stall fraction at one speed, as a table,
//! CSV or SVG, computed directly (a fresh separation search at every station).

use super::error::{arg, build, Result};
use super::plot::{write_svg, Panel, Series, COLORS};
use crate::model::{Downwash, Model};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `flipper_lift curve`.
#[derive(clap::Args, Debug)]
pub struct CurveArgs {
    /// The fin (`--params`, `--set`) and the flow speed (`--speed`).
    #[command(flatten)]
    pub fin: super::FinArgs,
    /// Angles of attack in degrees: a comma-separated LIST or START:STOP:STEP
    /// (inclusive; negative angles work: --alpha-deg=-10:10:1).
    #[arg(
        long = "alpha-deg",
        default_value = "0:30:0.5",
        allow_hyphen_values = true,
        value_name = "LIST|START:STOP:STEP"
    )]
    pub alpha_deg: String,
    /// full: the lifting-line downwash; uniform: g = g_smooth at every station (Fig. 3(b) dashed).
    #[arg(long, value_enum, default_value_t = DownwashArg::Full)]
    pub downwash: DownwashArg,
    /// Print CSV on stdout instead of the table.
    #[arg(long)]
    pub csv: bool,
    /// Also draw C_L and stall fraction against alpha into this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// `--downwash`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum DownwashArg {
    Full,
    Uniform,
}

impl From<DownwashArg> for Downwash {
    fn from(d: DownwashArg) -> Self {
        match d {
            DownwashArg::Full => Downwash::Full,
            DownwashArg::Uniform => Downwash::Uniform,
        }
    }
}

/// The CSV header of `curve --csv`: the first six columns as before issue 8, then the drag,
/// the root bending moment (one half-span, N·m) and the spanwise centre of pressure (m).
pub const CSV_HEADER: &str = "alpha_deg,lift_coefficient,stall_fraction,lift,stall_margin_deg,onset_margin_deg,\
drag_coefficient,drag,root_bending_moment,span_center_of_pressure";

/// How the bumps are spaced, for the table's first line.
fn bumps_text(p: &crate::model::ModelParams) -> String {
    match p.bumps.spacing {
        crate::model::BumpSpacing::Theta => format!("k = {} (theta)", p.max_wavenumber()),
        crate::model::BumpSpacing::Span => format!("every {} m (span)", p.bumps.wavelength),
    }
}

/// Most angles one call computes.
const MAX_ANGLES: usize = 100_000;

/// Parses `LIST` or `START:STOP:STEP` (degrees).
pub fn parse_angles_deg(text: &str) -> Result<Vec<f64>> {
    let num = |s: &str| -> Result<f64> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|e| arg(format!("--alpha-deg: '{s}' is not a number: {e}")))?;
        if !v.is_finite() {
            return Err(arg(format!("--alpha-deg: '{s}' is not finite")));
        }
        Ok(v)
    };
    let v: Vec<f64> = if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(arg(format!("--alpha-deg: '{text}' is not START:STOP:STEP")));
        }
        let (a, b, st) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
        if st <= 0.0 {
            return Err(arg(format!("--alpha-deg: STEP must be > 0, got {st}")));
        }
        if b < a {
            return Err(arg(format!("--alpha-deg: STOP {b} is below START {a}")));
        }
        let n = ((b - a) / st + 1e-9).floor() as usize + 1;
        if n > MAX_ANGLES {
            return Err(arg(format!("--alpha-deg: {n} angles is more than {MAX_ANGLES}")));
        }
        (0..n).map(|i| a + st * i as f64).collect()
    } else {
        text.split(',').map(num).collect::<Result<_>>()?
    };
    if v.is_empty() {
        return Err(arg("--alpha-deg: no angles"));
    }
    if let Some(bad) = v.iter().find(|a| a.abs() >= 90.0) {
        return Err(arg(format!("--alpha-deg: {bad} deg is outside (-90, 90)")));
    }
    Ok(v)
}

/// Runs `flipper_lift curve`.
pub fn run(a: CurveArgs) -> Result<()> {
    let params = a.fin.load()?;
    let alphas_deg = parse_angles_deg(&a.alpha_deg)?;
    let alphas: Vec<f64> = alphas_deg.iter().map(|d| d.to_radians()).collect();
    let model = Model::without_speed_table(&params, a.downwash.into()).map_err(build)?;
    super::note_aspect_ratio(&model);
    let curve = model.curve(a.fin.speed, &alphas)?;
    let mut out = String::new();
    if a.csv {
        out.push_str(CSV_HEADER);
        out.push('\n');
        for (d, p) in alphas_deg.iter().zip(&curve.points) {
            writeln!(
                out,
                "{d},{:.9},{:.9},{:.6},{:.6},{:.6},{:.9},{:.6},{:.6},{:.6}",
                p.lift_coefficient,
                p.stall_fraction,
                p.lift,
                p.stall_margin.to_degrees(),
                p.onset_margin.to_degrees(),
                p.drag_coefficient,
                p.drag,
                p.root_bending_moment,
                p.span_center_of_pressure
            )?;
        }
    } else {
        writeln!(
            out,
            "flipper_lift curve: U = {} m/s, planform {}, mount {}, AR = {:.3}, eta = {}, bumps {}, downwash {:?}",
            a.fin.speed,
            params.wing.planform.as_str(),
            params.wing.mount.as_str(),
            model.aspect_ratio(),
            params.bumps.amplitude,
            bumps_text(&params),
            a.downwash
        )?;
        writeln!(
            out,
            "{:>9} {:>9} {:>9} {:>12} {:>9} {:>11} {:>11} {:>11}",
            "alpha_deg", "C_L", "stalled", "lift_N", "C_D", "drag_N", "margin_deg", "onset_deg"
        )?;
        for (d, p) in alphas_deg.iter().zip(&curve.points) {
            writeln!(
                out,
                "{d:>9.2} {:>9.5} {:>9.5} {:>12.1} {:>9.5} {:>11.2} {:>11.3} {:>11.3}",
                p.lift_coefficient,
                p.stall_fraction,
                p.lift,
                p.drag_coefficient,
                p.drag,
                p.stall_margin.to_degrees(),
                p.onset_margin.to_degrees()
            )?;
        }
        let s = curve.summary;
        writeln!(
            out,
            "summary: alpha_onset = {:.3} deg, alpha_CLmax = {:.3} deg, C_L,max = {:.5}, alpha_full = {:.3} deg",
            s.alpha_onset.to_degrees(),
            s.alpha_clmax.to_degrees(),
            s.cl_max,
            s.alpha_full.to_degrees()
        )?;
        if curve.flags.below_speed_floor {
            writeln!(out, "note: speed below stall.speed_floor: stall evaluated at the floor")?;
        }
        if curve.flags.above_max_speed {
            writeln!(
                out,
                "note: speed above numerics.max_speed: stall evaluated at that speed"
            )?;
        }
    }
    print!("{out}");
    if let Some(svg) = &a.svg {
        let cl: Vec<(f64, f64)> = alphas_deg
            .iter()
            .zip(&curve.points)
            .map(|(d, p)| (*d, p.lift_coefficient))
            .collect();
        let sf: Vec<(f64, f64)> = alphas_deg
            .iter()
            .zip(&curve.points)
            .map(|(d, p)| (*d, p.stall_fraction))
            .collect();
        let title = format!(
            "{}, eta = {}, {}, U = {} m/s",
            params.wing.planform.as_str(),
            params.bumps.amplitude,
            bumps_text(&params),
            a.fin.speed
        );
        write_svg(
            svg,
            &[
                Panel {
                    title: format!("Lift coefficient ({title})"),
                    x_label: "angle of attack (deg)".into(),
                    y_label: "C_L".into(),
                    series: vec![Series {
                        name: String::new(),
                        points: cl,
                        color: COLORS[3],
                        dashed: false,
                    }],
                },
                Panel {
                    title: "Stalled fraction of the planform".into(),
                    x_label: "angle of attack (deg)".into(),
                    y_label: "stall fraction".into(),
                    series: vec![Series {
                        name: String::new(),
                        points: sf,
                        color: COLORS[1],
                        dashed: false,
                    }],
                },
            ],
            800,
            360,
        )?;
        eprintln!("wrote {}", svg.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_angles_deg;

    #[test]
    fn angle_lists_and_ranges() {
        assert_eq!(parse_angles_deg("-10:10:5").unwrap(), vec![-10.0, -5.0, 0.0, 5.0, 10.0]);
        assert_eq!(parse_angles_deg("1, 2.5,-3").unwrap(), vec![1.0, 2.5, -3.0]);
        assert_eq!(parse_angles_deg("0:30:0.5").unwrap().len(), 61);
        for bad in ["", "a", "0:10", "0:10:0", "10:0:1", "95", "0:1:1e-9", "nan"] {
            assert!(parse_angles_deg(bad).is_err(), "{bad}");
        }
    }
}
