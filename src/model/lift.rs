//! Lift, stall fraction and the derived angles from per-station stall angles
//! (MODEL.md §6).
//!
//! Quadrature: a plain "stalled or not" sum over stations resonates with the bump period, so
//! each stall boundary is located inside its cell. Per station j the quantity
//! d(θ) = |α| − α_st(θ) is interpolated linearly between cell centres; each half-cell is
//! stalled over the fraction of it where d > 0. With the cell-edge value
//! m = (α_st,j + α_st,j±1)/2, the stalled fraction of a half-cell is piecewise linear in
//! |α| between α_st,j and m, so C_L(α) is continuous and piecewise quadratic, the stall
//! fraction continuous, piecewise linear and non-decreasing in |α|.
//!
//! L = ρU² Σ_j [(1 − f_j) π(c + (4/(3√3))t) α_e + f_j ½ c C_l,post sign α] dy,
//! C_L = L/(½ρU²A), stall fraction = Σ f_j c dy / A. Downwash is not recomputed after
//! sections stall.

use super::wing::Station;
use super::StallSummary;

/// A station's stall angle and its two cell-edge values, rad.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Edges {
    pub alpha_st: f64,
    pub left: f64,
    pub right: f64,
}

/// Edge values from per-station stall angles (at a free end the neighbour is the station
/// itself; with the fold the mirror neighbour of the last station is itself too).
pub fn edges_from(alpha_st: &[f64]) -> Vec<Edges> {
    let n = alpha_st.len();
    (0..n)
        .map(|j| {
            let a = alpha_st[j];
            let l = if j > 0 { alpha_st[j - 1] } else { a };
            let r = if j + 1 < n { alpha_st[j + 1] } else { a };
            Edges {
                alpha_st: a,
                left: 0.5 * (a + l),
                right: 0.5 * (a + r),
            }
        })
        .collect()
}

/// Stalled fraction of a half-cell and its derivative in |α|.
#[inline(always)]
fn half(a: f64, centre: f64, edge: f64) -> (f64, f64) {
    let c = a - centre;
    let e = a - edge;
    if c > 0.0 && e > 0.0 {
        (1.0, 0.0)
    } else if c <= 0.0 && e <= 0.0 {
        (0.0, 0.0)
    } else {
        let delta = (edge - centre).abs();
        (if c > 0.0 { c } else { e } / delta, 1.0 / delta)
    }
}

/// Raw sums of one evaluation: C_L, stall fraction, dC_L/dα.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sums {
    pub lift_coefficient: f64,
    pub stall_fraction: f64,
    pub lift_slope: f64,
}

/// Accumulator over stations (shared by the direct and the table path).
#[derive(Debug, Clone, Copy, Default)]
pub struct Accumulator {
    lift: f64,
    area: f64,
    slope: f64,
}

impl Accumulator {
    /// Adds station `st` with stall data `e` at |α| = `a`, sign `sgn`.
    #[inline(always)]
    pub fn add(&mut self, st: &Station, e: &Edges, a: f64, sgn: f64) {
        let (fl, dl) = half(a, e.alpha_st, e.left);
        let (fr, dr) = half(a, e.alpha_st, e.right);
        let f = 0.5 * (fl + fr);
        let df = 0.5 * (dl + dr);
        self.lift += (1.0 - f) * st.attached * a * sgn + f * st.stalled * sgn;
        self.area += f * st.area;
        self.slope += (1.0 - f) * st.attached - df * (st.attached * a - st.stalled);
    }

    /// The sums, normalised by the planform area.
    pub fn finish(self, planform_area: f64) -> Sums {
        Sums {
            lift_coefficient: 2.0 * self.lift / planform_area,
            stall_fraction: (self.area / planform_area).clamp(0.0, 1.0),
            lift_slope: 2.0 * self.slope / planform_area,
        }
    }
}

/// C_L, stall fraction and slope at α from explicit per-station edges.
pub fn sums(stations: &[Station], edges: &[Edges], planform_area: f64, alpha: f64) -> Sums {
    let a = alpha.abs();
    let sgn = if alpha < 0.0 { -1.0 } else { 1.0 };
    let mut acc = Accumulator::default();
    for (st, e) in stations.iter().zip(edges) {
        acc.add(st, e, a, sgn);
    }
    acc.finish(planform_area)
}

/// Largest |α| of interest, rad (the stall angle of a station that never stalls).
const TOP: f64 = super::stall::NEVER;

/// The derived angles of the curve given by `edges`: α_onset and α_full by bisection on the
/// (monotone) stall fraction, α_CLmax exactly, as the best vertex or breakpoint of the
/// piecewise-quadratic C_L(α).
pub fn summarize(
    stations: &[Station],
    edges: &[Edges],
    planform_area: f64,
    onset: f64,
    full: f64,
) -> StallSummary {
    let sf = |a: f64| sums(stations, edges, planform_area, a).stall_fraction;
    let level = |target: f64| -> f64 {
        if sf(TOP) < target {
            return TOP;
        }
        let (mut lo, mut hi) = (0.0, TOP);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if sf(mid) >= target {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    };
    let alpha_onset = level(onset);
    let alpha_full = level(full);
    // breakpoints of the piecewise-linear fractions
    let mut bp: Vec<f64> = Vec::with_capacity(3 * edges.len() + 2);
    bp.push(0.0);
    for e in edges {
        for v in [e.alpha_st, e.left, e.right] {
            if v > 0.0 && v < TOP {
                bp.push(v);
            }
        }
    }
    bp.push(TOP);
    bp.sort_by(f64::total_cmp);
    bp.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
    let cl = |a: f64| sums(stations, edges, planform_area, a).lift_coefficient;
    let mut best = (0.0, cl(0.0));
    let mut c_prev = best.1;
    for w in bp.windows(2) {
        let (x0, x1) = (w[0], w[1]);
        let c1 = cl(x1);
        let xm = 0.5 * (x0 + x1);
        let cm = cl(xm);
        if c1 > best.1 {
            best = (x1, c1);
        }
        // quadratic through the three points: interior vertex if concave
        let h = 0.5 * (x1 - x0);
        let curv = c_prev - 2.0 * cm + c1;
        if curv < 0.0 && h > 0.0 {
            let t = 0.5 * (c_prev - c1) / curv; // vertex offset from xm in units of h
            if t.abs() < 1.0 {
                let xv = xm + t * h;
                let cv = cl(xv);
                if cv > best.1 {
                    best = (xv, cv);
                }
            }
        }
        c_prev = c1;
    }
    StallSummary {
        alpha_onset,
        alpha_clmax: best.0,
        cl_max: best.1,
        alpha_full,
    }
}
