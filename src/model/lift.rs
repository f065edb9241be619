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

    /// Starts from sums already made (lift per ρU², stalled area, slope numerator).
    pub fn from_sums(lift: f64, area: f64, slope: f64) -> Self {
        Accumulator { lift, area, slope }
    }

    /// Adds a station known to be attached (stalled fraction 0).
    #[inline(always)]
    pub fn add_attached(&mut self, st: &Station, a: f64, sgn: f64) {
        self.lift += st.attached * a * sgn;
        self.slope += st.attached;
    }

    /// Adds a station known to be fully stalled.
    #[inline(always)]
    pub fn add_stalled(&mut self, st: &Station, sgn: f64) {
        self.lift += st.stalled * sgn;
        self.area += st.area;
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

/// α_onset and α_full: where the (non-decreasing) stall fraction first reaches `onset` and
/// `full`, by bisection to 1e-16 rad; [`TOP`] where it never does.
pub fn levels(stations: &[Station], edges: &[Edges], planform_area: f64, onset: f64, full: f64) -> (f64, f64) {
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
    (level(onset), level(full))
}

/// Where on the curve a maximum of C_L sits, by the identity of the breakpoints that make
/// it: a breakpoint is (station index, 0 = centre α_st / 1 = left edge / 2 = right edge).
/// Identities, unlike positions, can be followed from one speed to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MaxAt {
    /// α = 0.
    Zero,
    /// At a breakpoint.
    Breakpoint(u32),
    /// At the vertex of the quadratic piece between two breakpoints.
    Vertex(u32, u32),
}

fn breakpoint_value(edges: &[Edges], id: u32) -> f64 {
    let e = &edges[(id / 3) as usize];
    match id % 3 {
        0 => e.alpha_st,
        1 => e.left,
        _ => e.right,
    }
}

/// The position and value of the candidate maximum `at` on the curve given by `edges`
/// (a point of the curve itself, so never above its true maximum).
pub fn candidate_value(stations: &[Station], edges: &[Edges], planform_area: f64, at: MaxAt) -> (f64, f64) {
    let cl = |a: f64| sums(stations, edges, planform_area, a).lift_coefficient;
    match at {
        MaxAt::Zero => (0.0, cl(0.0)),
        MaxAt::Breakpoint(id) => {
            let x = breakpoint_value(edges, id).clamp(0.0, TOP);
            (x, cl(x))
        }
        MaxAt::Vertex(i0, i1) => {
            let x0 = breakpoint_value(edges, i0).clamp(0.0, TOP);
            let x1 = breakpoint_value(edges, i1).clamp(0.0, TOP);
            let (x0, x1) = if x0 <= x1 { (x0, x1) } else { (x1, x0) };
            let (c0, c1) = (cl(x0), cl(x1));
            let mut best = if c0 >= c1 { (x0, c0) } else { (x1, c1) };
            if let Some((xv, cv)) = vertex(x0, x1, c0, cl(0.5 * (x0 + x1)), c1, cl) {
                if cv > best.1 {
                    best = (xv, cv);
                }
            }
            best
        }
    }
}

/// The vertex of the quadratic through (x0, c0), (xm, cm), (x1, c1), xm the midpoint, if
/// it is a maximum strictly inside; evaluated on the curve.
fn vertex(x0: f64, x1: f64, c0: f64, cm: f64, c1: f64, cl: impl Fn(f64) -> f64) -> Option<(f64, f64)> {
    let h = 0.5 * (x1 - x0);
    let curv = c0 - 2.0 * cm + c1;
    if curv < 0.0 && h > 0.0 {
        let t = 0.5 * (c0 - c1) / curv; // vertex offset from the midpoint in units of h
        if t.abs() < 1.0 {
            let xv = 0.5 * (x0 + x1) + t * h;
            return Some((xv, cl(xv)));
        }
    }
    None
}

/// The derived angles of the curve given by `edges`: α_onset and α_full by bisection on the
/// (monotone) stall fraction, α_CLmax exactly, as the best vertex or breakpoint of the
/// piecewise-quadratic C_L(α) found by a sweep over the sorted breakpoints (O(M log M));
/// with the identity of that maximum and of every point within [`NEAR_MAX`] of it.
pub fn summarize(
    stations: &[Station],
    edges: &[Edges],
    planform_area: f64,
    onset: f64,
    full: f64,
) -> (StallSummary, Vec<MaxAt>) {
    let (alpha_onset, alpha_full) = levels(stations, edges, planform_area, onset, full);
    // Each half-cell h of station j stalls over [lo_h, hi_h] (its centre and edge values),
    // its fraction rising linearly: f_h = (a − lo)/Δ. With A/2·C_L(a) =
    // Σ att·a − Σ_h ½ f_h (att·a − P), the sum over transitioning halves is a quadratic in a
    // and over stalled halves a linear function: the sweep keeps their coefficients.
    struct Ev {
        x: f64,
        id: u32,
        kind: u8, // 0: a transition starts, 1: it ends, 2: a zero-width step
        j: u32,
        delta: f64,
        lo: f64,
    }
    let mut ev: Vec<Ev> = Vec::with_capacity(4 * edges.len());
    let mut s_att = 0.0;
    for (j, (st, e)) in stations.iter().zip(edges).enumerate() {
        s_att += st.attached;
        for (k, edge) in [(1u32, e.left), (2, e.right)] {
            let (c_id, e_id) = (3 * j as u32, 3 * j as u32 + k);
            let (lo, lo_id, hi, hi_id) = if e.alpha_st <= edge {
                (e.alpha_st, c_id, edge, e_id)
            } else {
                (edge, e_id, e.alpha_st, c_id)
            };
            let delta = hi - lo;
            if delta > 0.0 {
                ev.push(Ev {
                    x: lo,
                    id: lo_id,
                    kind: 0,
                    j: j as u32,
                    delta,
                    lo,
                });
                ev.push(Ev {
                    x: hi,
                    id: hi_id,
                    kind: 1,
                    j: j as u32,
                    delta,
                    lo,
                });
            } else {
                ev.push(Ev {
                    x: lo,
                    id: lo_id,
                    kind: 2,
                    j: j as u32,
                    delta,
                    lo,
                });
            }
        }
    }
    ev.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.id.cmp(&b.id)));
    let scale = 2.0 / planform_area;
    // A/2·C_L(a) = −q2 a² + (s_att − q1 − l1) a − (q0 + l0)
    let (mut q2, mut q1, mut q0, mut l1, mut l0) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let value =
        |a: f64, q2: f64, q1: f64, q0: f64, l1: f64, l0: f64| scale * (-q2 * a * a + (s_att - q1 - l1) * a - (q0 + l0));
    let mut best = (0.0, 0.0, MaxAt::Zero);
    let mut seen: Vec<(f64, MaxAt)> = vec![(0.0, MaxAt::Zero)];
    let mut prev: Option<(f64, u32)> = None;
    let mut i = 0;
    while i < ev.len() {
        let x = ev[i].x;
        if x >= TOP {
            break;
        }
        // the interval (prev, x) with the current coefficients: interior vertex?
        if let Some((x0, id0)) = prev {
            if q2 > 0.0 {
                let xv = (s_att - q1 - l1) / (2.0 * q2);
                if xv > x0 && xv < x {
                    let cv = value(xv, q2, q1, q0, l1, l0);
                    seen.push((cv, MaxAt::Vertex(id0, ev[i].id)));
                    if cv > best.1 {
                        best = (xv, cv, MaxAt::Vertex(id0, ev[i].id));
                    }
                }
            }
        }
        // the value at the breakpoint (continuous)
        let cx = value(x, q2, q1, q0, l1, l0);
        if x > 0.0 {
            seen.push((cx, MaxAt::Breakpoint(ev[i].id)));
            if cx > best.1 {
                best = (x, cx, MaxAt::Breakpoint(ev[i].id));
            }
        }
        // apply every event at x
        let first_id = ev[i].id;
        while i < ev.len() && ev[i].x.to_bits() == x.to_bits() {
            let e = &ev[i];
            let st = &stations[e.j as usize];
            let (att, p) = (st.attached, st.stalled);
            let w = 0.5 / if e.delta > 0.0 { e.delta } else { 1.0 };
            match e.kind {
                0 => {
                    q2 += w * att;
                    q1 -= w * (p + att * e.lo);
                    q0 += w * p * e.lo;
                }
                1 => {
                    q2 -= w * att;
                    q1 += w * (p + att * e.lo);
                    q0 -= w * p * e.lo;
                    l1 += 0.5 * att;
                    l0 -= 0.5 * p;
                }
                _ => {
                    l1 += 0.5 * att;
                    l0 -= 0.5 * p;
                }
            }
            i += 1;
        }
        prev = Some((x, first_id));
    }
    let mut near: Vec<MaxAt> = seen
        .into_iter()
        .filter(|(c, _)| *c >= best.1 - NEAR_MAX)
        .map(|(_, at)| at)
        .collect();
    near.retain(|a| *a != best.2);
    near.insert(0, best.2);
    (
        StallSummary {
            alpha_onset,
            alpha_clmax: best.0,
            cl_max: best.1,
            alpha_full,
        },
        near,
    )
}

/// The same as [`summarize`] by brute force: every breakpoint and quadratic vertex evaluated
/// with a full sum over the stations (O(M²)). The reference for the sweep in tests.
pub fn summarize_brute_force(
    stations: &[Station],
    edges: &[Edges],
    planform_area: f64,
    onset: f64,
    full: f64,
) -> (StallSummary, Vec<MaxAt>) {
    let (alpha_onset, alpha_full) = levels(stations, edges, planform_area, onset, full);
    // breakpoints of the piecewise-linear fractions, with their identities
    let mut bp: Vec<(f64, u32)> = Vec::with_capacity(3 * edges.len());
    for (j, e) in edges.iter().enumerate() {
        for (k, v) in [e.alpha_st, e.left, e.right].into_iter().enumerate() {
            if v > 0.0 && v < TOP {
                bp.push((v, 3 * j as u32 + k as u32));
            }
        }
    }
    bp.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    bp.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-15);
    let cl = |a: f64| sums(stations, edges, planform_area, a).lift_coefficient;
    let mut best = (0.0, cl(0.0), MaxAt::Zero);
    let mut seen: Vec<(f64, MaxAt)> = vec![(best.1, MaxAt::Zero)];
    let mut prev: Option<(f64, u32, f64)> = None; // (x, id, C_L)
    for &(x1, id1) in &bp {
        let c1 = cl(x1);
        seen.push((c1, MaxAt::Breakpoint(id1)));
        if c1 > best.1 {
            best = (x1, c1, MaxAt::Breakpoint(id1));
        }
        let (x0, c0) = match prev {
            Some((x, _, c)) => (x, c),
            None => (0.0, cl(0.0)),
        };
        if let Some((xv, cv)) = vertex(x0, x1, c0, cl(0.5 * (x0 + x1)), c1, cl) {
            let at = match prev {
                Some((_, id0, _)) => MaxAt::Vertex(id0, id1),
                None => MaxAt::Breakpoint(id1),
            };
            seen.push((cv, at));
            if cv > best.1 {
                best = (xv, cv, at);
            }
        }
        prev = Some((x1, id1, c1));
    }
    // every point within NEAR_MAX of the maximum: one of them is the maximum at nearby speeds
    let mut near: Vec<MaxAt> = seen
        .into_iter()
        .filter(|(c, _)| *c >= best.1 - NEAR_MAX)
        .map(|(_, at)| at)
        .collect();
    near.retain(|a| *a != best.2);
    near.insert(0, best.2);
    (
        StallSummary {
            alpha_onset,
            alpha_clmax: best.0,
            cl_max: best.1,
            alpha_full,
        },
        near,
    )
}

/// Candidates of the maximum kept per speed node: points of the curve within this of C_L,max.
pub const NEAR_MAX: f64 = 1e-4;

#[cfg(test)]
// exact equality on purpose: the same computation must give bit-identical numbers
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;
    use crate::model::{Model, ModelParams};

    #[test]
    fn sweep_summary_equals_brute_force() {
        for (eta, k, u) in [(0.06, 36, 2.6), (0.1, 36, 0.7), (0.12, 8, 6.0), (0.0, 1, 2.6)] {
            let mut p = ModelParams::default().with_bumps(eta, k);
            p.numerics.stations = 240;
            let m = Model::without_speed_table(&p, crate::model::Downwash::Full).unwrap();
            let e = edges_from(&m.stall_angles(u).unwrap());
            let (a, near) = summarize(m.stations(), &e, m.planform_area(), 0.01, 0.99);
            let (b, _) = summarize_brute_force(m.stations(), &e, m.planform_area(), 0.01, 0.99);
            assert!(
                (a.cl_max - b.cl_max).abs() < 1e-12,
                "eta {eta}: {} vs {}",
                a.cl_max,
                b.cl_max
            );
            assert!(
                (a.alpha_clmax - b.alpha_clmax).abs() < 1e-9,
                "eta {eta}: {} vs {}",
                a.alpha_clmax,
                b.alpha_clmax
            );
            assert_eq!(a.alpha_onset, b.alpha_onset);
            // the identity of the maximum gives back its place and value
            let (x, c) = candidate_value(m.stations(), &e, m.planform_area(), near[0]);
            assert!((x - a.alpha_clmax).abs() < 1e-9 && (c - a.cl_max).abs() < 1e-12);
        }
    }
}
