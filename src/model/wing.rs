//! The spanwise stations: geometry, sections and lifting-line result per station
//! (MODEL.md §1, §2, §6).
//!
//! Stations are cell-centred, θ_j = (j − ½)π/M, j = 1..M, with weights dy = s sin θ_j π/M.
//! When every bump mode has an even wavenumber the wing is symmetric about the root
//! (S(π − θ) = S(θ)), and only j = 1..M/2 are kept with doubled weights; the mirror
//! neighbour of the last kept station is itself.

use super::error::GeometryError;
use super::joukowski::Section;
use super::lifting_line::{self, g_of, LiftingLineNumbers, THICKNESS_FACTOR};
use super::params::ModelParams;
use super::Downwash;

/// One spanwise station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// θ_j, rad (π/2 is the root).
    pub theta: f64,
    /// S(θ_j).
    pub shape: f64,
    /// Local chord c(θ_j), m.
    pub chord: f64,
    /// Local t/c = (t0/c0)/(1 + ηS).
    pub thickness_ratio: f64,
    /// The exact Joukowski profile with that t/c.
    pub section: Section,
    /// Smooth-wing chord at the same θ, c0 sin θ_j, m (for the calibration threshold).
    pub smooth_chord: f64,
    /// g(θ_j) = α_e/α.
    pub g: f64,
    /// Planform area of the cell (times the fold multiplicity), m².
    pub area: f64,
    /// π (c + (4/(3√3)) t) g · dy: attached lift per (ρU²α), m².
    pub attached: f64,
    /// ½ c C_l,post dy: stalled lift per (ρU² sign α), m².
    pub stalled: f64,
}

/// The stations and the wing-level numbers.
#[derive(Debug, Clone)]
pub struct Stations {
    pub stations: Vec<Station>,
    /// Whether the half-span fold is used.
    pub folded: bool,
    /// Planform area A of the full span, m² (closed form of ∫c dy).
    pub area: f64,
    /// The lifting-line coefficients b_1..b_N (α = 1).
    pub b: Vec<f64>,
    /// Attached lift slope 4πs²(1 − b₁)/A, 1/rad.
    pub attached_slope: f64,
    /// g of the smooth wing, 1/(1 + σ(1+T)).
    pub g_smooth: f64,
    /// The Joukowski profile of the smooth wing (t/c = t0/c0).
    pub smooth_section: Section,
    pub numbers: LiftingLineNumbers,
}

/// Planform area A = ∫c dy = s c0 (π/2 − (π/4) η s_2): only a k = 2 mode changes it.
pub fn planform_area(p: &ModelParams) -> f64 {
    let s2: f64 = p
        .bumps
        .modes
        .iter()
        .filter(|m| m.wavenumber == 2)
        .map(|m| m.coefficient)
        .sum();
    let pi = std::f64::consts::PI;
    p.wing.semi_span * p.wing.root_chord * (pi / 2.0 - pi / 4.0 * p.bumps.amplitude * s2)
}

/// Builds the stations: lifting line solve, sections, weights.
pub fn build(p: &ModelParams, downwash: Downwash) -> Result<Stations, GeometryError> {
    let s = p.wing.semi_span;
    let c0 = p.wing.root_chord;
    let tc0 = p.wing.thickness_ratio;
    let eta = p.bumps.amplitude;
    let modes = &p.bumps.modes;
    let pi = std::f64::consts::PI;
    let numbers = LiftingLineNumbers {
        sigma: pi * c0 / (4.0 * s),
        t: THICKNESS_FACTOR * tc0,
        eta,
    };
    let n = p.effective_modes();
    let b = lifting_line::solve_galerkin(numbers, modes, n)?;
    let area = planform_area(p);
    let attached_slope = 4.0 * pi * s * s * (1.0 - b[0]) / area;
    let g_smooth = 1.0 / (1.0 + numbers.sigma * (1.0 + numbers.t));
    let smooth_section = Section::with_thickness_ratio(tc0)?;
    let m = p.effective_stations();
    let folded = m.is_multiple_of(2) && (eta == 0.0 || modes.iter().all(|md| md.wavenumber.is_multiple_of(2)));
    let kept = if folded { m / 2 } else { m };
    let mult = if folded { 2.0 } else { 1.0 };
    let cpost = p.stall.post_stall_lift_coefficient;
    let mut stations = Vec::with_capacity(kept);
    // sections depend on t/c only: cache the last solve (the smooth wing has one t/c)
    let mut last: Option<(f64, Section)> = None;
    for j in 0..kept {
        let theta = (j as f64 + 0.5) * pi / m as f64;
        let shape = if eta == 0.0 {
            0.0
        } else {
            lifting_line::shape(modes, theta)
        };
        let sin = theta.sin();
        let chord = c0 * sin * (1.0 + eta * shape);
        let tc = tc0 / (1.0 + eta * shape);
        let section = match last {
            Some((t, sec)) if t.to_bits() == tc.to_bits() => sec,
            _ => {
                let sec = Section::with_thickness_ratio(tc)?;
                last = Some((tc, sec));
                sec
            }
        };
        let g = match downwash {
            Downwash::Full => g_of(&b, theta),
            Downwash::Uniform => g_smooth,
        };
        let dy = s * sin * pi / m as f64 * mult;
        let thickness = tc0 * c0 * sin;
        stations.push(Station {
            theta,
            shape,
            chord,
            thickness_ratio: tc,
            section,
            smooth_chord: c0 * sin,
            g,
            area: chord * dy,
            attached: pi * (chord + THICKNESS_FACTOR * thickness) * g * dy,
            stalled: 0.5 * chord * cpost * dy,
        });
    }
    Ok(Stations {
        stations,
        folded,
        area,
        b,
        attached_slope,
        g_smooth,
        smooth_section,
        numbers,
    })
}
