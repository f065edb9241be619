//! The planform, the bumps and the spanwise stations: geometry, sections and lifting-line
//! result per station (MODEL.md §1, §2, §6, §9, §10).
//!
//! Stations are cell-centred, θ_j = (j − ½)π/M, j = 1..M, with weights dy = s sin θ_j π/M,
//! for every planform and bump spacing. When the wing is mirror-symmetric about the root
//! (`span` spacing always; `theta` spacing when every bump mode has an even wavenumber) and
//! M is even, only j = 1..M/2 (y > 0) are kept with doubled weights; the mirror neighbour of
//! the last kept station is itself.

use super::error::GeometryError;
use super::joukowski::Section;
use super::lifting_line::{self, g_of, LiftingLineNumbers, THICKNESS_FACTOR};
use super::params::{BumpSpacing, ModelParams, Mount, Planform};
use super::Downwash;
use std::f64::consts::PI;

/// One spanwise station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// θ_j, rad (π/2 is the root).
    pub theta: f64,
    /// y_j = s cos θ_j, m.
    pub y: f64,
    /// Width of the cell dy = s sin θ_j π/M, m (one cell, without the fold multiplicity).
    pub dy: f64,
    /// S(θ_j).
    pub shape: f64,
    /// Local chord c(θ_j) = c_s (1 + ηS), m.
    pub chord: f64,
    /// Local t/c = (t0/c0)/(1 + ηS).
    pub thickness_ratio: f64,
    /// The exact Joukowski profile with that t/c.
    pub section: Section,
    /// Smooth-wing chord c_s(θ_j) at the same θ, m (for the calibration threshold).
    pub smooth_chord: f64,
    /// g(θ_j) = α_e/α.
    pub g: f64,
    /// Planform area of the cell (times the fold multiplicity), m².
    pub area: f64,
    /// π (c + (4/(3√3)) t) g · dy: attached lift per (ρU²α), m².
    pub attached: f64,
    /// ½ c C_l,post dy: stalled lift per (ρU² sign α), m².
    pub stalled: f64,
    /// The weights of the attached state (MODEL.md §10), see [`Weights`].
    pub on: Weights,
    /// The weights of the stalled state.
    pub off: Weights,
}

/// Per-station weights of one state (attached or stalled), all per ρU², from which the
/// per-cycle sums are built (MODEL.md §6, §10). With α the angle of attack, the station's
/// contributions are, attached: lift `lift`·|α|·sgn α, drag `induced`·α² + `profile`,
/// moment `moment`·|α|·sgn α, half-span lift `half`·|α|·sgn α; stalled: lift `lift`·sgn α,
/// drag `induced`·|α| + `profile`·sin²α, moment `moment`·sgn α, half-span lift `half`·sgn α,
/// stalled area `area`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Weights {
    /// Lift weight (the station's `attached` or `stalled`), m².
    pub lift: f64,
    /// Induced drag weight, lift · (1 − g) (d_i = l α (1 − g)), m².
    pub induced: f64,
    /// Profile drag weight ½ c C_d dy (attached) or ½ c C_D,max dy (stalled), m².
    pub profile: f64,
    /// Root bending moment weight: lift weight · y · (share of the station in the half
    /// y > 0), m³.
    pub moment: f64,
    /// Lift weight of the half y > 0 (the lift weight times the share), m².
    pub half: f64,
    /// Stalled planform area (the stalled state only), m².
    pub area: f64,
}

impl Weights {
    /// `self += w · f`.
    #[inline(always)]
    pub fn add_scaled(&mut self, w: &Weights, f: f64) {
        self.lift += f * w.lift;
        self.induced += f * w.induced;
        self.profile += f * w.profile;
        self.moment += f * w.moment;
        self.half += f * w.half;
        self.area += f * w.area;
    }

    /// `self += w`.
    #[inline(always)]
    pub fn add(&mut self, w: &Weights) {
        self.lift += w.lift;
        self.induced += w.induced;
        self.profile += w.profile;
        self.moment += w.moment;
        self.half += w.half;
        self.area += w.area;
    }
}

/// What the per-cycle sums need of a station, packed into two cache lines (the same numbers
/// as the station's; the per-cycle path reads these instead of the whole [`Station`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(64))]
pub struct Load {
    pub on: Weights,
    pub off: Weights,
    pub attached: f64,
    pub stalled: f64,
}

impl Load {
    pub fn of(st: &Station) -> Self {
        Load {
            on: st.on,
            off: st.off,
            attached: st.attached,
            stalled: st.stalled,
        }
    }
}

/// The stations and the wing-level numbers.
#[derive(Debug, Clone)]
pub struct Stations {
    pub stations: Vec<Station>,
    /// The per-cycle part of each station ([`Load`]), packed: what the per-cycle sums read.
    pub loads: Vec<Load>,
    /// Whether the half-span fold is used.
    pub folded: bool,
    /// Planform area A of the full span, m² (closed form of ∫c dy, or Gauss–Legendre).
    pub area: f64,
    /// The lifting-line coefficients b_1..b_N (α = 1).
    pub b: Vec<f64>,
    /// The lifting-line coefficients of the same planform without bumps (η = 0).
    pub b_smooth: Vec<f64>,
    /// Attached lift slope 4πs²(1 − b₁)/A, 1/rad.
    pub attached_slope: f64,
    /// g of the smooth elliptic wing, 1/(1 + σ(1+T)) with σ = πc0/(4s) (MODEL.md §2; the
    /// elliptic planform's g_s; other planforms use `b_smooth`).
    pub g_smooth: f64,
    /// g_s,max: the largest g of the smooth planform over the stations (MODEL.md §9).
    pub g_smooth_max: f64,
    /// The Joukowski profile of the smooth wing (t/c = t0/c0).
    pub smooth_section: Section,
    pub numbers: LiftingLineNumbers,
}

/// The planform and bump geometry of a parameter set, as functions of θ.
#[derive(Debug, Clone)]
pub struct Geometry {
    planform: Planform,
    spacing: BumpSpacing,
    s: f64,
    c0: f64,
    tc0: f64,
    eta: f64,
    taper: f64,
    table: Vec<(f64, f64)>,
    modes: Vec<super::params::BumpMode>,
    wavelength: f64,
    symmetric: bool,
}

impl Geometry {
    /// The geometry of `p` (not validated here: [`ModelParams::validate`] does that).
    pub fn new(p: &ModelParams) -> Self {
        Geometry {
            planform: p.wing.planform,
            spacing: p.bumps.spacing,
            s: p.wing.semi_span,
            c0: p.wing.root_chord,
            tc0: p.wing.thickness_ratio,
            eta: p.bumps.amplitude,
            taper: p.wing.taper_ratio,
            table: p
                .wing
                .chord_table
                .span_fraction
                .iter()
                .copied()
                .zip(p.wing.chord_table.chord_fraction.iter().copied())
                .collect(),
            modes: p.bumps.modes.clone(),
            wavelength: p.bumps.wavelength,
            symmetric: p.is_mirror_symmetric(),
        }
    }

    /// The same geometry without bumps.
    pub fn smooth(&self) -> Self {
        Geometry {
            eta: 0.0,
            ..self.clone()
        }
    }

    /// Whether this is the paper's case (elliptic planform, `theta` spacing), for which the
    /// closed Galerkin system of §2 and the closed-form area are used.
    pub fn is_paper_case(&self) -> bool {
        self.planform == Planform::Elliptic && (self.spacing == BumpSpacing::Theta || self.eta == 0.0)
    }

    /// Whether the wing is mirror-symmetric about the root (S(π − θ) = S(θ)).
    pub fn is_symmetric(&self) -> bool {
        self.symmetric
    }

    /// c_s(θ)/c0 of the smooth planform (MODEL.md §9).
    pub fn smooth_chord_fraction(&self, theta: f64) -> f64 {
        let f = theta.cos().abs().min(1.0);
        match self.planform {
            Planform::Elliptic => theta.sin(),
            Planform::Rectangular => 1.0,
            Planform::Tapered => 1.0 - (1.0 - self.taper) * f,
            Planform::Table => table_value(&self.table, f),
        }
    }

    /// S(θ): Σ s_k cos kθ (`theta`) or cos(2π|y|/λ_b) (`span`).
    pub fn shape(&self, theta: f64) -> f64 {
        if self.eta == 0.0 {
            return 0.0;
        }
        match self.spacing {
            BumpSpacing::Theta => lifting_line::shape(&self.modes, theta),
            BumpSpacing::Span => (2.0 * PI * self.s * theta.cos().abs() / self.wavelength).cos(),
        }
    }

    /// μ(θ) = π c_eff/(4s), c_eff = c + (4/(3√3)) t = c_s (1 + ηS) + (4/(3√3)) (t0/c0) c_s
    /// (MODEL.md §9).
    pub fn mu(&self, theta: f64) -> f64 {
        let cs = self.c0 * self.smooth_chord_fraction(theta);
        let c_eff = cs * (1.0 + self.eta * self.shape(theta)) + THICKNESS_FACTOR * self.tc0 * cs;
        PI * c_eff / (4.0 * self.s)
    }

    /// The θ where the chord has a kink (plus the ends 0 and π), sorted: the root of
    /// `tapered` and `table`, the table's knots at θ = acos(±span_fraction), and the root for
    /// `span` spacing (S has a kink in |y| there).
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut v = vec![0.0, PI];
        let kinked_root = self.planform.has_chord_kink() || (self.spacing == BumpSpacing::Span && self.eta != 0.0);
        if kinked_root {
            v.push(PI / 2.0);
        }
        if self.planform == Planform::Table {
            for &(f, _) in &self.table {
                if f > 0.0 && f < 1.0 {
                    v.push(f.acos());
                    v.push((-f).acos());
                }
            }
        }
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
        v
    }

    /// The highest angular frequency in θ of the bumps: max k (`theta`) or 2πs/λ_b (`span`,
    /// its frequency at the root).
    pub fn bump_frequency(&self) -> f64 {
        if self.eta == 0.0 {
            return 0.0;
        }
        match self.spacing {
            BumpSpacing::Theta => self
                .modes
                .iter()
                .filter(|m| m.coefficient != 0.0)
                .map(|m| m.wavenumber as f64)
                .fold(0.0, f64::max),
            BumpSpacing::Span => 2.0 * PI * self.s / self.wavelength,
        }
    }

    /// Gauss–Legendre panels over (0, π) for integrands of angular frequency up to `omega`:
    /// split at every [`Geometry::breakpoints`], each piece cut into equal panels of at most
    /// two half-periods π/ω, so that the [`GL_NODES`]-point rule puts at least
    /// `GL_NODES`/2 = 8 nodes on every half-period (the rule of MODEL.md §9 "fine enough to
    /// resolve every bump"); `refine` multiplies the number of panels (convergence tests).
    pub fn panels(&self, omega: f64, refine: usize) -> Vec<(f64, f64)> {
        let bp = self.breakpoints();
        let width = 2.0 * PI / omega.max(1.0);
        let mut out = Vec::new();
        for w in bp.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = (((b - a) / width).ceil() as usize).max(1) * refine.max(1);
            for i in 0..n {
                out.push((
                    a + (b - a) * i as f64 / n as f64,
                    a + (b - a) * (i + 1) as f64 / n as f64,
                ));
            }
        }
        out
    }

    /// ∫ f(θ) dθ over (0, π) on `panels` by the [`GL_NODES`]-point Gauss–Legendre rule.
    pub fn integrate(panels: &[(f64, f64)], mut f: impl FnMut(f64, f64)) {
        let (x, w) = gauss_legendre();
        for &(a, b) in panels {
            let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
            for (xi, wi) in x.iter().zip(w.iter()) {
                f(m + h * xi, h * wi);
            }
        }
    }

    /// Planform area A = ∫c dy over the full span, m²: the closed form s c0 (π/2 − (π/4) η s_2)
    /// for the paper's case (only a k = 2 mode changes it), Gauss–Legendre in θ otherwise
    /// (A = ∫_0^π c(θ) s sin θ dθ, panels of [`Geometry::panels`]).
    pub fn area(&self) -> f64 {
        if self.is_paper_case() {
            let s2: f64 = self
                .modes
                .iter()
                .filter(|m| m.wavenumber == 2)
                .map(|m| m.coefficient)
                .sum();
            return self.s * self.c0 * (PI / 2.0 - PI / 4.0 * self.eta * s2);
        }
        let panels = self.panels(self.bump_frequency() + 8.0, 1);
        let mut a = 0.0;
        Geometry::integrate(&panels, |th, w| {
            a += w * self.c0 * self.smooth_chord_fraction(th) * (1.0 + self.eta * self.shape(th)) * self.s * th.sin();
        });
        a
    }
}

/// c_s/c0 piecewise linear through the knots at span fraction `f` (knots validated).
fn table_value(t: &[(f64, f64)], f: f64) -> f64 {
    if t.is_empty() {
        return 1.0;
    }
    for w in t.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if f <= x1 {
            let r = if x1 > x0 { (f - x0) / (x1 - x0) } else { 0.0 };
            return y0 + r * (y1 - y0);
        }
    }
    t[t.len() - 1].1
}

/// Number of Gauss–Legendre nodes per panel.
pub const GL_NODES: usize = 16;

/// Nodes and weights of the [`GL_NODES`]-point Gauss–Legendre rule on (−1, 1), by Newton's
/// iteration on the Legendre polynomial (converged to rounding).
pub fn gauss_legendre() -> ([f64; GL_NODES], [f64; GL_NODES]) {
    let n = GL_NODES;
    let mut x = [0.0; GL_NODES];
    let mut w = [0.0; GL_NODES];
    for i in 0..n {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// Planform area A = ∫c dy of the full span, m² ([`Geometry::area`]).
pub fn planform_area(p: &ModelParams) -> f64 {
    Geometry::new(p).area()
}

/// The lifting-line coefficients b (α = 1) of `geo` with `n` modes: the closed Galerkin
/// system of §2 for the paper's case, the quadrature Galerkin system otherwise.
pub fn solve_lifting_line(geo: &Geometry, numbers: LiftingLineNumbers, n: usize) -> Result<Vec<f64>, GeometryError> {
    if geo.is_paper_case() {
        let modes = if geo.eta == 0.0 { &[][..] } else { &geo.modes[..] };
        lifting_line::solve_galerkin(numbers, modes, n)
    } else {
        let panels = geo.panels(2.0 * n as f64 + geo.bump_frequency(), 1);
        lifting_line::solve_quadrature(|th| geo.mu(th), &panels, n)
    }
}

/// Builds the stations: lifting line solve, sections, weights.
pub fn build(p: &ModelParams, downwash: Downwash) -> Result<Stations, GeometryError> {
    let s = p.wing.semi_span;
    let c0 = p.wing.root_chord;
    let tc0 = p.wing.thickness_ratio;
    let eta = p.bumps.amplitude;
    let geo = Geometry::new(p);
    let numbers = LiftingLineNumbers {
        sigma: PI * c0 / (4.0 * s),
        t: THICKNESS_FACTOR * tc0,
        eta,
    };
    let n = p.effective_modes();
    let g_smooth = 1.0 / (1.0 + numbers.sigma * (1.0 + numbers.t));
    let (b, b_smooth) = if geo.planform == Planform::Elliptic {
        let mut v = vec![0.0; n];
        v[0] = g_smooth;
        (solve_lifting_line(&geo, numbers, n)?, v)
    } else if eta == 0.0 {
        let b = solve_lifting_line(&geo, numbers, n)?;
        (b.clone(), b)
    } else {
        // the wing and its smooth version: two independent solves, side by side on the
        // build's workers (each the same arithmetic wherever it runs: the same bits)
        let smooth = geo.smooth();
        let failed = |what: String| GeometryError::Numerical {
            what: format!("solving the lifting line: {what}"),
        };
        let both = super::par_map_from(2, 2, |k| {
            solve_lifting_line(if k == 0 { &geo } else { &smooth }, numbers, n)
        })
        .map_err(|e| failed(format!("{e:?}")))?;
        let [b, b_smooth]: [Result<Vec<f64>, GeometryError>; 2] = both
            .try_into()
            .map_err(|_| failed("two solves, not two results".into()))?;
        (b?, b_smooth?)
    };
    let area = geo.area();
    let attached_slope = 4.0 * PI * s * s * (1.0 - b[0]) / area;
    let smooth_section = Section::with_thickness_ratio(tc0)?;
    let m = p.checked_stations()?;
    let folded = m.is_multiple_of(2) && geo.is_symmetric();
    let kept = if folded { m / 2 } else { m };
    let mult = if folded { 2.0 } else { 1.0 };
    let cpost = p.stall.post_stall_lift_coefficient;
    let cd = p.drag.profile_coefficient;
    let cd_max = p.effective_post_stall_max(area);
    let mut stations = Vec::with_capacity(kept);
    let theta_of = |j: usize| (j as f64 + 0.5) * PI / m as f64;
    let tc_of = |theta: f64| tc0 / (1.0 + eta * geo.shape(theta));
    // sections depend on t/c only: one solve per run of equal t/c (the smooth wing has
    // one), the runs solved on all cores (each solve is the same bisection wherever it
    // runs: the same bits)
    let tcs: Vec<f64> = (0..kept).map(|j| tc_of(theta_of(j))).collect();
    let mut runs: Vec<usize> = Vec::new();
    for j in 0..kept {
        if j == 0 || tcs[j].to_bits() != tcs[j - 1].to_bits() {
            runs.push(j);
        }
    }
    let solved = super::par_map_from(runs.len(), 16, |r| Section::with_thickness_ratio(tcs[runs[r]])).map_err(|e| {
        GeometryError::Numerical {
            what: format!("solving the sections: {e:?}"),
        }
    })?;
    let mut sections = Vec::with_capacity(kept);
    for (r, sec) in solved.into_iter().enumerate() {
        let sec = sec?;
        let end = runs.get(r + 1).copied().unwrap_or(kept);
        sections.extend(std::iter::repeat_n(sec, end - runs[r]));
    }
    let mut g_smooth_max = f64::MIN;
    for (j, &section) in sections.iter().enumerate() {
        let theta = theta_of(j);
        let shape = geo.shape(theta);
        let sin = theta.sin();
        let smooth_chord = c0 * geo.smooth_chord_fraction(theta);
        let chord = smooth_chord * (1.0 + eta * shape);
        let tc = tcs[j];
        let g_s = if geo.planform == Planform::Elliptic {
            g_smooth
        } else {
            g_of(&b_smooth, theta)
        };
        g_smooth_max = g_smooth_max.max(g_s);
        let g = match downwash {
            Downwash::Full => g_of(&b, theta),
            Downwash::Uniform => g_s,
        };
        let dy = s * sin * PI / m as f64;
        let thickness = tc0 * c0 * geo.smooth_chord_fraction(theta);
        let y = s * theta.cos();
        let cell_area = chord * dy * mult;
        let attached = PI * (chord + THICKNESS_FACTOR * thickness) * g * dy * mult;
        let stalled = 0.5 * chord * cpost * dy * mult;
        // share of the station in the half y > 0: half of a folded station's doubled
        // weight; all or nothing unfolded (a station exactly at the root: half)
        let share = if folded || (theta - PI / 2.0).abs() < 1e-12 {
            0.5
        } else if y > 0.0 {
            1.0
        } else {
            0.0
        };
        let weights = |lift: f64, profile: f64, area: f64| Weights {
            lift,
            induced: lift * (1.0 - g),
            profile,
            moment: lift * y.max(0.0) * share,
            half: lift * share,
            area,
        };
        stations.push(Station {
            theta,
            y,
            dy,
            shape,
            chord,
            thickness_ratio: tc,
            section,
            smooth_chord,
            g,
            area: cell_area,
            attached,
            stalled,
            on: weights(attached, 0.5 * cd * cell_area, 0.0),
            off: weights(stalled, 0.5 * cd_max * cell_area, cell_area),
        });
    }
    let loads = stations.iter().map(Load::of).collect();
    Ok(Stations {
        stations,
        loads,
        folded,
        area,
        b,
        b_smooth,
        attached_slope,
        g_smooth,
        g_smooth_max,
        smooth_section,
        numbers,
    })
}

/// Whether lift, drag and area are reported for one fin (half the full span).
pub fn reports_half(mount: Mount) -> bool {
    mount == Mount::Wall
}
