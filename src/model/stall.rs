//! Calibration and per-station stall angles (MODEL.md §5).
//!
//! Per station θ the threshold x_crit(θ) is x_s/c of the smooth wing's section at the same θ
//! (chord c0 sin θ, t/c = t0/c0, α_e = α_cal/(1 + σ(1+T))). A section of the actual wing is
//! stalled iff its x_s/c < x_crit(θ). Its stall angle is α_st = α_e*/g(θ) with
//! x_s/c(α_e*) = x_crit, found by bracketed root finding (Brent) from a starting guess.
//!
//! Since x_s/c decreases with α_e, f(α_e) = x_s/c(α_e) − x_crit is positive below the stall
//! angle and negative above. Near the tips (within about 0.3° of θ = 0, π; area ~1e-7)
//! x_s/c is not monotone: the bracket found from the guess is used and `stall_angle` never
//! fails; a station that does not stall below |α| = 90° gets [`NEVER`].

use super::joukowski::Section;
use super::roots::brent;
use super::stratford::{separation, Thresholds};

/// Stall angle of a station that does not stall for any |α| < 90°, rad.
pub const NEVER: f64 = std::f64::consts::FRAC_PI_2;

/// Absolute tolerance of the stall-angle root in α_e, rad.
pub const TOLERANCE: f64 = 1e-11;

/// x_s/c of a section (chord `chord`, m) at α_e and flow speed `speed`.
pub fn x_s(section: &Section, chord: f64, alpha_e: f64, speed: f64, nu: f64) -> f64 {
    separation(section, alpha_e, Thresholds::new(speed, chord, nu)).x_s
}

/// Everything one station's stall-angle search needs.
#[derive(Debug, Clone, Copy)]
pub struct StallProblem<'a> {
    pub section: &'a Section,
    /// Local chord, m.
    pub chord: f64,
    /// g(θ).
    pub g: f64,
    /// The calibrated threshold x_crit(θ).
    pub x_crit: f64,
    /// Flow speed, m/s.
    pub speed: f64,
    pub nu: f64,
}

/// The result of a stall-angle search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallAngle {
    /// α_st, rad (≤ [`NEVER`]).
    pub alpha: f64,
    /// Separation searches spent.
    pub evaluations: usize,
}

/// Finds α_st for one station, starting the bracket search at α_e = `guess_alpha_e`.
pub fn stall_angle(pr: &StallProblem, guess_alpha_e: f64) -> StallAngle {
    let mut evals = 0usize;
    let mut f = |ae: f64| {
        evals += 1;
        x_s(pr.section, pr.chord, ae, pr.speed, pr.nu) - pr.x_crit
    };
    let g = pr.g.max(1e-12);
    let ae_max = (g * NEVER).min(1.5);
    let ae_min = 1e-9;
    let mut a0 = guess_alpha_e.clamp(ae_min, ae_max);
    let mut f0 = f(a0);
    if f0 == 0.0 {
        // exactly at the threshold (the smooth wing at α_cal in current_speed mode)
        return StallAngle {
            alpha: (a0 / g).min(NEVER),
            evaluations: evals,
        };
    }
    let mut step = (0.04 * a0).max(1e-5);
    let (lo, flo, hi, fhi);
    if f0 > 0.0 {
        // attached at the guess: walk up
        loop {
            let a1 = (a0 + step).min(ae_max);
            let f1 = f(a1);
            if f1 <= 0.0 {
                (lo, flo, hi, fhi) = (a0, f0, a1, f1);
                break;
            }
            if a1 >= ae_max {
                return StallAngle {
                    alpha: NEVER,
                    evaluations: evals,
                };
            }
            a0 = a1;
            f0 = f1;
            step *= 2.0;
        }
    } else {
        // stalled at the guess: walk down
        loop {
            let a1 = (a0 - step).max(ae_min);
            let f1 = f(a1);
            if f1 > 0.0 {
                (lo, flo, hi, fhi) = (a1, f1, a0, f0);
                break;
            }
            if a1 <= ae_min {
                return StallAngle {
                    alpha: 0.0,
                    evaluations: evals,
                };
            }
            a0 = a1;
            f0 = f1;
            step *= 2.0;
        }
    }
    let root = match brent(&mut f, lo, hi, flo, fhi, TOLERANCE, 200) {
        Ok(r) => r.x,
        Err(_) => 0.5 * (lo + hi),
    };
    StallAngle {
        alpha: (root / g).min(NEVER),
        evaluations: evals,
    }
}
