//! Stratford's turbulent-separation criterion, literal reading of Eq. (8) (MODEL.md §4).
//!
//! F(x) = C_p (x dC_p/dx)^{1/2} (10⁻⁶ Re_x)^{−1/10}, Re_x = U x/ν, C_p relative to the free
//! stream, evaluated only downstream of the suction peak and only where C_p > 0 and
//! dC_p/dx > 0 (F = 0 elsewhere). With x = c x̂, F = F̂(x̂) (10⁻⁶ U c/ν)^{−1/10} where
//! F̂ = C_p (x̂ dC_p/dx̂)^{1/2} x̂^{−1/10}: speed and chord enter only by scaling the critical
//! values 0.40 and 0.35, which is what [`Thresholds`] holds.
//!
//! Rules: max F ≥ 0.40 → x_s is the first x downstream of the peak where F reaches 0.40;
//! 0.35 ≤ max F < 0.40 → x_s at the maximum of F; max F < 0.35 → x_s/c = 1.
//!
//! For α_e > 0 the cusp makes dC_p/dx ~ (c − x)^{−1/2}, so F → ∞ at the trailing edge and
//! x_s/c lies within a few per cent of it: the crossing is bracketed on a grid in φ that is
//! geometric down to φ = 10⁻⁷ and then refined by Brent's method on the exact F̂(φ).

use super::joukowski::{Section, SurfacePoint};
use super::roots::{brent, RootError};

/// The critical values of F̂ for one section at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// 0.40 (10⁻⁶ U c/ν)^{1/10}.
    pub separate: f64,
    /// 0.35 (10⁻⁶ U c/ν)^{1/10}.
    pub marginal: f64,
}

impl Thresholds {
    /// The thresholds for chord `chord` (m) at speed `speed` (m/s) in fluid of kinematic
    /// viscosity `nu` (m²/s).
    pub fn new(speed: f64, chord: f64, nu: f64) -> Self {
        let scale = (1e-6 * speed * chord / nu).powf(0.1);
        Thresholds {
            separate: 0.40 * scale,
            marginal: 0.35 * scale,
        }
    }
}

/// Which of the three rules placed the separation point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// F reached 0.40: x_s at the first crossing.
    Crossing,
    /// 0.35 ≤ max F < 0.40: x_s at the maximum.
    Maximum,
    /// max F < 0.35: no separation, x_s/c = 1.
    None,
}

/// The separation point of one section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation {
    /// x_s/c.
    pub x_s: f64,
    /// φ on the top surface of x_s.
    pub phi: f64,
    pub rule: Rule,
}

/// F̂(φ) (speed-free part of Eq. 8) on the top surface; 0 where C_p ≤ 0 or dC_p/dx ≤ 0.
#[inline]
pub fn f_hat(section: &Section, phi: f64, alpha_e: f64) -> f64 {
    f_hat_of(section.surface(phi, alpha_e))
}

/// F̂ of one surface point ([`f_hat`] without the flow evaluation).
#[inline]
pub fn f_hat_of(p: SurfacePoint) -> f64 {
    if p.cp <= 0.0 || p.dcp_dx <= 0.0 || p.x <= 0.0 {
        return 0.0;
    }
    p.cp * (p.x * p.dcp_dx).sqrt() * p.x.powf(-0.1)
}

/// Smallest φ of the search grid (x̂ within about 1e-14 of the trailing edge).
pub const PHI_MIN: f64 = 1e-7;
const N_UNIFORM: usize = 28;
const N_GEOMETRIC: usize = 56;
const PHI_SPLIT: f64 = 0.6;

/// The search grid from the suction peak `phi_peak` down to [`PHI_MIN`]: uniform to
/// φ = 0.6, then geometric (ratio about 0.79).
fn grid(phi_peak: f64, mut visit: impl FnMut(f64) -> bool) {
    let split = PHI_SPLIT.min(phi_peak);
    if phi_peak > split {
        for i in 1..=N_UNIFORM {
            let phi = phi_peak - (phi_peak - split) * i as f64 / N_UNIFORM as f64;
            if visit(phi) {
                return;
            }
        }
    }
    let ratio = (PHI_MIN / split).powf(1.0 / N_GEOMETRIC as f64);
    let mut phi = split;
    for _ in 0..N_GEOMETRIC {
        phi *= ratio;
        if visit(phi) {
            return;
        }
    }
}

/// x_s/c of `section` at effective angle `alpha_e` (≥ 0; the section is symmetric).
/// Fails (never guesses) when the crossing's root search does not converge or meets NaN.
pub fn separation(section: &Section, alpha_e: f64, th: Thresholds) -> Result<Separation, RootError> {
    let alpha_e = alpha_e.abs();
    let peak = section.suction_peak(alpha_e);
    let f = |phi: f64| f_hat(section, phi, alpha_e);
    let mut prev = (peak, f(peak));
    let mut crossing = None;
    let mut best = prev;
    grid(peak, |phi| {
        let v = f(phi);
        if v >= th.separate {
            crossing = Some((prev, (phi, v)));
            return true;
        }
        if v > best.1 {
            best = (phi, v);
        }
        prev = (phi, v);
        false
    });
    if let Some(((p0, f0), (p1, f1))) = crossing {
        let g = |phi: f64| f_hat(section, phi, alpha_e) - th.separate;
        let phi = brent(g, p0, p1, f0 - th.separate, f1 - th.separate, 1e-15, 100)?.x;
        return Ok(Separation {
            x_s: section.surface(phi, alpha_e).x,
            phi,
            rule: Rule::Crossing,
        });
    }
    if best.1 >= th.marginal {
        // refine the maximum of F̂ by golden section around the best grid point
        let phi = super::roots::golden_max(f, (best.0 * 0.8).max(0.0), (best.0 * 1.25).min(peak), 1e-12);
        return Ok(Separation {
            x_s: section.surface(phi, alpha_e).x,
            phi,
            rule: Rule::Maximum,
        });
    }
    Ok(Separation {
        x_s: 1.0,
        phi: 0.0,
        rule: Rule::None,
    })
}
