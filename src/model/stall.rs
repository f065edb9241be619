//! Calibration and per-station stall angles (MODEL.md §5).
//!
//! Per station θ the threshold x_crit(θ) is x_s/c of the smooth wing's section at the same θ
//! (chord c0 sin θ, t/c = t0/c0, α_e = α_cal/(1 + σ(1+T))). A section of the actual wing is
//! stalled iff its x_s/c < x_crit(θ). Its stall angle is α_st = α_e*/g(θ) with
//! x_s/c(α_e*) = x_crit, found by bracketed root finding (Brent) from a starting guess.
//!
//! Since x_s/c decreases with α_e, f(α_e) = x_s/c(α_e) − x_crit is positive below the stall
//! angle and negative above. Near the tips (within about 0.3° of θ = 0, π; area ~1e-7)
//! x_s/c is not monotone: the bracket found from the guess is used; a station that does not
//! stall below |α| = 90° gets [`NEVER`]. A root search that does not converge (or meets NaN)
//! is an error carrying the solver's residual and iteration count, never a substitute.
//!
//! The speed table's build finds the same roots at the threshold point
//! ([`stall_angle_at_threshold_point`]: x_s/c = x_crit is a point φ_crit of the geometry, so
//! the root is also where F̂(φ_crit, α_e) reaches the separation threshold, one flow
//! evaluation instead of a separation search), each checked with the separation search on
//! both sides of it; the direct computation keeps [`stall_angle`].

use super::joukowski::Section;
use super::roots::{brent, RootError};
use super::stratford::{f_hat_of, separation, Thresholds};

/// Stall angle of a station that does not stall for any |α| < 90°, rad.
pub const NEVER: f64 = std::f64::consts::FRAC_PI_2;

/// Absolute tolerance of the stall-angle root in α_e, rad.
pub const TOLERANCE: f64 = 1e-11;

/// Evaluations the stall-angle root search may spend (it needs 10–40).
pub const MAX_ITERATIONS: usize = 200;

/// x_s/c of a section (chord `chord`, m) at α_e and flow speed `speed`.
pub fn x_s(section: &Section, chord: f64, alpha_e: f64, speed: f64, nu: f64) -> Result<f64, RootError> {
    Ok(separation(section, alpha_e, Thresholds::new(speed, chord, nu))?.x_s)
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
pub fn stall_angle(pr: &StallProblem, guess_alpha_e: f64) -> Result<StallAngle, RootError> {
    stall_angle_within(pr, guess_alpha_e, MAX_ITERATIONS)
}

/// [`stall_angle`] with at most `max_iter` evaluations in the root search.
pub fn stall_angle_within(pr: &StallProblem, guess_alpha_e: f64, max_iter: usize) -> Result<StallAngle, RootError> {
    let mut evals = 0usize;
    let mut f = |ae: f64| {
        evals += 1;
        x_s(pr.section, pr.chord, ae, pr.speed, pr.nu).map(|x| x - pr.x_crit)
    };
    let (g, ae_min, ae_max) = limits(pr);
    let mut a0 = guess_alpha_e.clamp(ae_min, ae_max);
    let mut f0 = f(a0)?;
    if f0 == 0.0 {
        // exactly at the threshold (the smooth wing at α_cal in current_speed mode)
        return Ok(StallAngle {
            alpha: (a0 / g).min(NEVER),
            evaluations: evals,
        });
    }
    let mut step = (0.04 * a0).max(1e-5);
    let (lo, flo, hi, fhi);
    if f0 > 0.0 {
        // attached at the guess: walk up
        loop {
            let a1 = (a0 + step).min(ae_max);
            let f1 = f(a1)?;
            if f1 <= 0.0 {
                (lo, flo, hi, fhi) = (a0, f0, a1, f1);
                break;
            }
            if a1 >= ae_max {
                return Ok(StallAngle {
                    alpha: NEVER,
                    evaluations: evals,
                });
            }
            a0 = a1;
            f0 = f1;
            step *= 2.0;
        }
    } else {
        // stalled at the guess: walk down
        loop {
            let a1 = (a0 - step).max(ae_min);
            let f1 = f(a1)?;
            if f1 > 0.0 {
                (lo, flo, hi, fhi) = (a1, f1, a0, f0);
                break;
            }
            if a1 <= ae_min {
                return Ok(StallAngle {
                    alpha: 0.0,
                    evaluations: evals,
                });
            }
            a0 = a1;
            f0 = f1;
            step *= 2.0;
        }
    }
    // a failed separation search inside the root search ends it (NaN) and is reported
    let mut inner = None;
    let root = brent(
        |ae| {
            f(ae).unwrap_or_else(|e| {
                inner.get_or_insert(e);
                f64::NAN
            })
        },
        lo,
        hi,
        flo,
        fhi,
        TOLERANCE,
        max_iter,
    );
    if let Some(e) = inner {
        return Err(e);
    }
    Ok(StallAngle {
        alpha: (root?.x / g).min(NEVER),
        evaluations: evals,
    })
}

/// g (kept from 0) and the range of α_e the searches walk in.
fn limits(pr: &StallProblem) -> (f64, f64, f64) {
    let g = pr.g.max(1e-12);
    (g, 1e-9, (g * NEVER).min(1.5))
}

/// Brent tolerance of the root of h in [`stall_angle_at_threshold_point`], rad: well inside
/// [`TOLERANCE`], so that the check at ± TOLERANCE decides.
const H_TOLERANCE: f64 = 1e-13;

/// [`stall_angle`] by way of the threshold point, for the speed table's build (the direct
/// computation keeps [`stall_angle`], the reference the fast path is checked against); the
/// second value is false where the result is [`stall_angle`]'s, the checks below having
/// failed.
///
/// At the root α_e* of x_s/c(α_e) = x_crit the first crossing of F̂ = T = 0.40 (10⁻⁶ U
/// c/ν)^{1/10} downstream of the suction peak lies at the φ_crit where the section's x/c is
/// x_crit, a point of the geometry alone. So α_e* is also a root of
/// h(α_e) = F̂(φ_crit, α_e) − T, one flow evaluation at a fixed point instead of a whole
/// separation search, and h ≥ 0 implies x_s/c ≤ x_crit (F̂ reaches T at φ_crit, if not
/// before). As in [`stall_angle`], x_s/c − x_crit at the guess decides the direction of the
/// walk (exactly 0: the guess is the root); the walk and Brent's method (to 1e-13) then run
/// on h, which must have the opposite sign at the guess; the result is checked with the
/// separation search itself: x_s/c − x_crit > 0 at the bracket's lower end and at
/// α_e − [`TOLERANCE`], ≤ 0 at α_e + TOLERANCE (the direct search's guarantee: its root within
/// TOLERANCE of a sign change), or, for a station that never stalls (stalled at every
/// angle), > 0 at the walk's top (≤ 0 at its bottom). Where a check fails (F̂ above T upstream
/// of φ_crit and below it there, the maximum rule, a crossing the search grid misses, x_crit
/// ≥ 1) the result is [`stall_angle`]'s. Where x_s/c − x_crit changes sign more than once in
/// the bracket (next to a break in speed), the two can pick different roots: the build
/// locates its breaks with [`stall_angle`].
pub fn stall_angle_at_threshold_point(pr: &StallProblem, guess_alpha_e: f64) -> Result<(StallAngle, bool), RootError> {
    let mut evals = 0usize;
    if let Some(phi) = pr.section.phi_at_x(pr.x_crit) {
        let mut f = |ae: f64| {
            evals += 1;
            x_s(pr.section, pr.chord, ae, pr.speed, pr.nu).map(|x| x - pr.x_crit)
        };
        let point = pr.section.fixed_point(phi);
        let t = Thresholds::new(pr.speed, pr.chord, pr.nu).separate;
        let h = |ae: f64| f_hat_of(point.surface(ae)) - t;
        let (g, ae_min, ae_max) = limits(pr);
        let start = guess_alpha_e.clamp(ae_min, ae_max);
        // x_s/c − x_crit at the guess, as the direct search starts: exactly 0 (the smooth
        // wing's own section at α_e,cal) is its root exactly; its sign sets the walk's
        // direction, and h must agree there
        let f0 = f(start)?;
        if f0 == 0.0 {
            let a = StallAngle {
                alpha: (start / g).min(NEVER),
                evaluations: evals,
            };
            return Ok((a, true));
        }
        let (mut a0, mut h0) = (start, h(start));
        // attached at the guess: walk up; else down
        let up = f0 > 0.0;
        let mut step = (0.04 * a0).max(1e-5);
        let walked = if (h0 < 0.0) != up {
            None
        } else {
            loop {
                let a1 = if up {
                    (a0 + step).min(ae_max)
                } else {
                    (a0 - step).max(ae_min)
                };
                let h1 = h(a1);
                if (h1 >= 0.0) == up {
                    break Some(if up { ((a0, h0), (a1, h1)) } else { ((a1, h1), (a0, h0)) });
                }
                if a1 >= ae_max || a1 <= ae_min {
                    // the walk's end: never stalls (walked up) or stalled at every angle (down)
                    let end = if up { ae_max } else { ae_min };
                    if (f(end)? > 0.0) == up {
                        let a = StallAngle {
                            alpha: if up { NEVER } else { 0.0 },
                            evaluations: evals,
                        };
                        return Ok((a, true));
                    }
                    break None;
                }
                (a0, h0) = (a1, h1);
                step *= 2.0;
            }
        };
        if let Some(((lo, hlo), (hi, hhi))) = walked {
            if let Ok(r) = brent(h, lo, hi, hlo, hhi, H_TOLERANCE, MAX_ITERATIONS) {
                let f_lo = if lo.to_bits() == start.to_bits() { f0 } else { f(lo)? };
                if f_lo > 0.0 && f(r.x - TOLERANCE)? > 0.0 && f(r.x + TOLERANCE)? <= 0.0 {
                    let a = StallAngle {
                        alpha: (r.x / g).min(NEVER),
                        evaluations: evals,
                    };
                    return Ok((a, true));
                }
            }
        }
    }
    let a = stall_angle(pr, guess_alpha_e)?;
    let a = StallAngle {
        evaluations: a.evaluations + evals,
        ..a
    };
    Ok((a, false))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The threshold-point search against the direct one over sections, chords, speeds, g
    /// and thresholds x_crit taken from another section's x_s/c (as the calibration takes
    /// them from the smooth wing), and the two ends: a station that never stalls and one
    /// stalled at every angle.
    #[test]
    fn the_threshold_point_finds_the_direct_searchs_root_with_fewer_separation_searches() {
        let nu = 1e-6;
        let (mut n, mut used, mut evals_direct, mut evals_point) = (0, 0, 0, 0);
        let (mut ends, mut worst) = ([0usize; 2], 0.0_f64);
        let mut check = |pr: &StallProblem| {
            let d = stall_angle(pr, 0.15).unwrap();
            let (p, by_point) = stall_angle_at_threshold_point(pr, 0.15).unwrap();
            // both roots lie within TOLERANCE (in α_e) of the one sign change of x_s/c − x_crit
            let err = (d.alpha - p.alpha).abs() * pr.g;
            assert!(
                err <= 2.0 * TOLERANCE,
                "{pr:?}: direct {} point {} ({err:e})",
                d.alpha,
                p.alpha
            );
            worst = worst.max(err);
            n += 1;
            used += by_point as usize;
            evals_direct += d.evaluations;
            evals_point += p.evaluations;
            if d.alpha == 0.0 {
                ends[0] += 1;
            }
            if d.alpha == NEVER {
                ends[1] += 1;
            }
        };
        for tc in [0.1, 0.15, 0.21, 0.28] {
            let s = Section::with_thickness_ratio(tc).unwrap();
            for (k, smooth_tc) in [tc, 0.9 * tc, 1.1 * tc].into_iter().enumerate() {
                let smooth = Section::with_thickness_ratio(smooth_tc).unwrap();
                for chord in [0.02, 0.07, 0.3, 1.0] {
                    for speed in [0.05, 0.3, 2.0, 20.0] {
                        for cal in [0.1, 0.2, 0.3] {
                            let smooth_chord = chord * (0.95 + 0.05 * k as f64);
                            let x_crit = x_s(&smooth, smooth_chord, cal, speed, nu).unwrap();
                            for g in [0.4, 0.8, 1.1] {
                                let section = &s;
                                check(&StallProblem {
                                    section,
                                    chord,
                                    g,
                                    x_crit,
                                    speed,
                                    nu,
                                });
                            }
                        }
                    }
                }
            }
        }
        let s = Section::with_thickness_ratio(0.2).unwrap();
        // x_crit near the leading edge: separation never gets that far forward
        for x_crit in [0.02, 0.05] {
            check(&StallProblem {
                section: &s,
                chord: 0.1,
                g: 0.5,
                x_crit,
                speed: 2.0,
                nu,
            });
        }
        // x_crit just ahead of the cusp at low chord Reynolds number: stalled at every angle
        for x_crit in [0.9999, 0.99999] {
            check(&StallProblem {
                section: &s,
                chord: 0.02,
                g: 0.5,
                x_crit,
                speed: 0.05,
                nu,
            });
        }
        eprintln!("{n} searches, {used} by the threshold point, ends {ends:?}, worst {worst:e}, separation searches {evals_point} against {evals_direct}");
        assert!(
            ends[0] > 0 && ends[1] > 0,
            "both ends must be among the cases: {ends:?}"
        );
        assert!(used as f64 >= 0.95 * n as f64, "{used} of {n} by the threshold point");
        assert!(2 * evals_point < evals_direct, "{evals_point} against {evals_direct}");
    }

    #[test]
    fn the_root_is_where_the_threshold_was_put_and_running_out_is_an_error() {
        let s = Section::with_thickness_ratio(0.2).unwrap();
        let (chord, speed, nu) = (0.1, 2.0, 1e-6);
        // the threshold is x_s/c at α_e = 0.15: the stall angle must come back as 0.15 / g
        let x_crit = x_s(&s, chord, 0.15, speed, nu).unwrap();
        assert!(x_crit < 1.0, "no separation at 0.15 rad: the check would mean nothing");
        let pr = StallProblem {
            section: &s,
            chord,
            g: 0.5,
            x_crit,
            speed,
            nu,
        };
        let ok = stall_angle(&pr, 0.1).unwrap();
        // root tolerance 1e-11 in α_e; x_s/c is strictly decreasing there
        assert!((ok.alpha - 0.3).abs() < 1e-9, "{}", ok.alpha);
        // one evaluation of the root search is not enough: an error with the count, not
        // the bracket's midpoint
        match stall_angle_within(&pr, 0.1, 1) {
            Err(RootError::NotConverged {
                iterations, residual, ..
            }) => {
                assert_eq!(iterations, 1);
                assert!(residual != 0.0 && residual.is_finite());
            }
            other => panic!("{other:?}"),
        }
    }
}
