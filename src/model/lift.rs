//! Lift, stall fraction and the derived angles from per-station stall angles
//! (MODEL.md §6).
//!
//! Quadrature: a plain "stalled or not" sum over stations resonates with the bump period, so
//! each stall boundary is located inside its cell. Over the cell of station j (cell-centred,
//! x ∈ [−½, ½] in cell widths) α_st(θ) is reconstructed as the quadratic q_j(x) through the
//! stall angles of the station and its two neighbours (at a free end or at the fold the
//! missing neighbour is the station itself, which at the fold is the mirror image); the
//! cell is stalled over the part where q_j(x) < |α|, computed exactly (a quadratic's
//! roots). The stalled fraction f_j(|α|) is continuous and non-decreasing; C_L is continuous
//! and smooth between breakpoints (the values of q_j at the cell edges and at its extremum).
//!
//! Choice (MODEL.md §6 says "e.g. linear interpolation"): linear interpolation of α − α_st
//! between centres cuts every crest and trough of α_st(θ) at the centre values, and near
//! those the stalled width goes like √(|α| − α_extremum): the default M = 864 then errs by
//! 4.9e-3 in stall fraction against a 16× finer run at the worst angle. The quadratic
//! reconstruction errs by 5e-5 there (tests/model_convergence.rs), at the same cost per
//! station.
//!
//! L = ρU² Σ_j [(1 − f_j) π(c + (4/(3√3))t) α_e + f_j ½ c C_l,post sign α] dy,
//! C_L = L/(½ρU²A), stall fraction = Σ f_j c dy / A. Downwash is not recomputed after
//! sections stall.

use super::wing::{Load, Station, Weights};
use super::StallSummary;

/// A station's stall angle and those of its two neighbours, rad: the data of the quadratic
/// reconstruction of α_st(θ) over the station's cell.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    /// α_st at the station (the cell centre, x = 0).
    pub alpha_st: f64,
    /// α_st at the left neighbour's centre (x = −1).
    pub left: f64,
    /// α_st at the right neighbour's centre (x = +1).
    pub right: f64,
}

impl Cell {
    /// q(x) = c x² + b x + a0 (x in cell widths from the centre): (c, b, a0).
    #[inline(always)]
    pub fn coefficients(&self) -> (f64, f64, f64) {
        (
            0.5 * (self.right - 2.0 * self.alpha_st + self.left),
            0.5 * (self.right - self.left),
            self.alpha_st,
        )
    }

    /// The reconstruction at x ∈ [−½, ½].
    #[inline(always)]
    pub fn q(&self, x: f64) -> f64 {
        let (c, b, a0) = self.coefficients();
        (c * x + b) * x + a0
    }

    /// Where the extremum of q lies, clamped into the cell (an edge when q is monotone there).
    #[inline]
    pub fn extremum_x(&self) -> f64 {
        let (c, b, _) = self.coefficients();
        if c != 0.0 {
            (-b / (2.0 * c)).clamp(-0.5, 0.5)
        } else {
            -0.5
        }
    }

    /// The three breakpoint values of the cell's stalled fraction: q at the extremum (clamped
    /// into the cell), at the left edge and at the right edge.
    #[inline]
    pub fn breakpoints(&self) -> [f64; 3] {
        [self.q(self.extremum_x()), self.q(-0.5), self.q(0.5)]
    }

    /// Whether the cell is surely attached (0) or surely stalled (2) at |α| = `a`, from a
    /// range of q that needs no division (q = a0 + b x + c x² on |x| ≤ ½ lies within
    /// a0 ± |b|/2 plus c/4 on its side), widened by 1e-12 rad so that [`Cell::fraction`]
    /// gives exactly f = 0 or 1 (and df = 0) there; 1 where it may be partly stalled.
    #[inline(always)]
    pub fn surely(&self, a: f64) -> u8 {
        let (c, b, a0) = self.coefficients();
        let half_b = 0.5 * b.abs();
        if a < a0 - half_b + (0.25 * c).min(0.0) - 1e-12 {
            0
        } else if a > a0 + half_b + (0.25 * c).max(0.0) + 1e-12 {
            2
        } else {
            1
        }
    }

    /// min and max of q over the cell: attached for |α| ≤ min, stalled for |α| ≥ max.
    #[inline]
    pub fn range(&self) -> (f64, f64) {
        let [e, l, r] = self.breakpoints();
        (e.min(l).min(r), e.max(l).max(r))
    }

    /// Stalled fraction of the cell at |α| = `a` (the measure of q < a over the cell) and
    /// its derivative in a.
    #[inline(always)]
    pub fn fraction(&self, a: f64) -> (f64, f64) {
        let (c, b, a0) = self.coefficients();
        let k = a0 - a; // q(x) − a = c x² + b x + k
        if c == 0.0 {
            if b == 0.0 {
                return (if k < 0.0 { 1.0 } else { 0.0 }, 0.0);
            }
            let r = -k / b;
            let inside = r > -0.5 && r < 0.5;
            let f = if b > 0.0 { r + 0.5 } else { 0.5 - r };
            return (f.clamp(0.0, 1.0), if inside { 1.0 / b.abs() } else { 0.0 });
        }
        let d = b * b - 4.0 * c * k;
        if d <= 0.0 {
            // q − a keeps the sign of c over the whole line
            return (if c > 0.0 { 0.0 } else { 1.0 }, 0.0);
        }
        let s = d.sqrt();
        // the two roots without cancellation; |q'| = √d at both
        let qq = -0.5 * (b + s.copysign(b));
        let (x1, x2) = (qq / c, k / qq);
        let (r1, r2) = if x1 <= x2 { (x1, x2) } else { (x2, x1) };
        let overlap = (r2.min(0.5) - r1.max(-0.5)).max(0.0);
        let inside = (r1 > -0.5 && r1 < 0.5) as u8 + (r2 > -0.5 && r2 < 0.5) as u8;
        let f = if c > 0.0 { overlap } else { 1.0 - overlap };
        (f.clamp(0.0, 1.0), f64::from(inside) / s)
    }
}

/// Cells from per-station stall angles (at a free end the neighbour is the station itself;
/// with the fold the mirror neighbour of the last station is itself too).
pub fn cells_from(alpha_st: &[f64]) -> Vec<Cell> {
    let n = alpha_st.len();
    (0..n)
        .map(|j| {
            let a = alpha_st[j];
            Cell {
                alpha_st: a,
                left: if j > 0 { alpha_st[j - 1] } else { a },
                right: if j + 1 < n { alpha_st[j + 1] } else { a },
            }
        })
        .collect()
}

/// Raw sums of one evaluation: C_L, stall fraction, dC_L/dα, C_D and the root bending
/// moment coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sums {
    pub lift_coefficient: f64,
    pub stall_fraction: f64,
    pub lift_slope: f64,
    /// C_D = D/(½ρU²A) (MODEL.md §10).
    pub drag_coefficient: f64,
    /// M_root/(½ρU²A), m: the root bending moment of one half-span per dynamic pressure and
    /// planform area (A of the full span; MODEL.md §10).
    pub moment_coefficient: f64,
    /// L_half/(½ρU²A): the lift of the half y > 0 (half of C_L for a symmetric wing).
    pub half_lift_coefficient: f64,
}

impl Sums {
    /// y_cp = M_root / L_half, m from the root; 0 when the half-span lift is 0.
    pub fn span_center_of_pressure(&self) -> f64 {
        if self.half_lift_coefficient.abs() > 1e-300 {
            self.moment_coefficient / self.half_lift_coefficient
        } else {
            0.0
        }
    }
}

/// What [`Accumulator`] reads of a station: its attached and stalled weights, its attached
/// and stalled lift weights. A [`Station`] or its packed [`Load`].
pub trait StationLoad {
    fn load(&self) -> (&Weights, &Weights, f64, f64);
}

impl StationLoad for Station {
    #[inline(always)]
    fn load(&self) -> (&Weights, &Weights, f64, f64) {
        (&self.on, &self.off, self.attached, self.stalled)
    }
}

impl StationLoad for Load {
    #[inline(always)]
    fn load(&self) -> (&Weights, &Weights, f64, f64) {
        (&self.on, &self.off, self.attached, self.stalled)
    }
}

/// Accumulator over stations (shared by the direct and the table path): the sums of the
/// attached-state weights times (1 − f) and of the stalled-state weights times f, f the
/// stalled fraction of each cell; the angle enters at [`Accumulator::finish`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Accumulator {
    a: f64,
    sgn: f64,
    on: Weights,
    off: Weights,
    slope: f64,
}

impl Accumulator {
    /// An empty accumulator at angle of attack `alpha` (rad).
    pub fn new(alpha: f64) -> Self {
        Self::with_sums(alpha, Weights::default(), Weights::default())
    }

    /// Starts from sums already made: the weights of the stations attached (`on`) and
    /// stalled (`off`) over a whole bin.
    #[inline]
    pub fn with_sums(alpha: f64, on: Weights, off: Weights) -> Self {
        Accumulator {
            a: alpha.abs(),
            // sign(α) of MODEL.md §6, with sign(0) = 0: a stalled section of the symmetric
            // foil at α = 0 carries no lift (the wing's C_L is odd in α, also at 0)
            sgn: if alpha < 0.0 {
                -1.0
            } else if alpha > 0.0 {
                1.0
            } else {
                0.0
            },
            on,
            off,
            slope: on.lift,
        }
    }

    /// Adds station `st` with cell data `e`.
    #[inline(always)]
    pub fn add(&mut self, st: &impl StationLoad, e: &Cell) {
        self.add_fraction(st, e.fraction(self.a));
    }

    /// [`Self::add`] with the cell's `(f, df)` ([`Cell::fraction`] at this α) made already.
    #[inline(always)]
    pub fn add_fraction(&mut self, st: &impl StationLoad, (f, df): (f64, f64)) {
        let (on, off, attached, stalled) = st.load();
        self.on.add_scaled(on, 1.0 - f);
        self.off.add_scaled(off, f);
        self.slope += transition_slope(attached, stalled, (f, df), self.a);
    }

    /// Adds a station known to be attached (stalled fraction 0).
    #[inline(always)]
    pub fn add_attached(&mut self, st: &impl StationLoad) {
        let (on, _, attached, _) = st.load();
        self.on.add(on);
        self.slope += attached;
    }

    /// Adds a station known to be fully stalled.
    #[inline(always)]
    pub fn add_stalled(&mut self, st: &impl StationLoad) {
        self.off.add(st.load().1);
    }

    /// The sums, normalised by the planform area (of the full span).
    pub fn finish(self, planform_area: f64) -> Sums {
        let (a, sgn, on, off) = (self.a, self.sgn, self.on, self.off);
        let k = 2.0 / planform_area;
        let sin = a.sin();
        Sums {
            lift_coefficient: k * (on.lift * a + off.lift) * sgn,
            stall_fraction: (off.area / planform_area).clamp(0.0, 1.0),
            lift_slope: k * self.slope,
            drag_coefficient: k * (on.induced * a * a + on.profile + off.induced * a + off.profile * sin * sin),
            moment_coefficient: k * (on.moment * a + off.moment) * sgn,
            half_lift_coefficient: k * (on.half * a + off.half) * sgn,
        }
    }
}

/// C_L, stall fraction and slope at α from explicit per-station cells.
pub fn sums(stations: &[Station], cells: &[Cell], planform_area: f64, alpha: f64) -> Sums {
    let mut acc = Accumulator::new(alpha);
    for (st, e) in stations.iter().zip(cells) {
        acc.add(st, e);
    }
    acc.finish(planform_area)
}

/// Largest |α| of interest, rad (the stall angle of a station that never stalls).
const TOP: f64 = super::stall::NEVER;

/// α_onset and α_full: where the (non-decreasing) stall fraction first reaches `onset` and
/// `full`, by bisection to 1e-16 rad; [`TOP`] where it never does. The second method behind
/// [`summarize_brute_force`] ([`summarize`] finds them inside its own sweep).
fn levels(stations: &[Station], cells: &[Cell], planform_area: f64, onset: f64, full: f64) -> (f64, f64) {
    let sf = |a: f64| sums(stations, cells, planform_area, a).stall_fraction;
    let level = |target: f64| -> f64 {
        if sf(TOP) < target {
            return TOP;
        }
        if sf(0.0) >= target {
            return 0.0;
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
/// it: a breakpoint is (station index, 0 = extremum of the cell's reconstruction / 1 = left
/// edge / 2 = right edge). Identities, unlike positions, can be followed from one speed to
/// the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MaxAt {
    /// α = 0.
    Zero,
    /// At a breakpoint.
    Breakpoint(u32),
    /// At a stationary point of C_L between two neighbouring breakpoints.
    Vertex(u32, u32),
}

fn breakpoint_value(cells: &[Cell], id: u32) -> f64 {
    cells[(id / 3) as usize].breakpoints()[(id % 3) as usize]
}

/// A maximum of the smooth piece of C_L strictly inside (x0, x1), from the sign change of
/// its slope (bisection, 60 steps); `slope` is dC_L/d|α| on the piece.
fn interior_max(x0: f64, x1: f64, slope: impl Fn(f64) -> f64) -> Option<f64> {
    interior_max_with(x0, x1, slope(inner_right(x0, x1)), slope)
}

/// A station's share of C_L (× planform area / 2) at |α| = `a` with stalled fraction `f` of
/// its cell: (1 − f) of its attached lift, f of its stalled lift.
#[inline(always)]
fn transition_lift(attached: f64, stalled: f64, f: f64, a: f64) -> f64 {
    (1.0 - f) * attached * a + f * stalled
}

/// d/d|α| of [`transition_lift`], with `(f, df)` from [`Cell::fraction`].
#[inline(always)]
fn transition_slope(attached: f64, stalled: f64, (f, df): (f64, f64), a: f64) -> f64 {
    (1.0 - f) * attached - df * (attached * a - stalled)
}

/// The largest C_L over |α| ∈ [lo, hi] of a curve given by sums already made and the cells
/// in transition somewhere in the window: `att` is the Σ of the attached lift weights of the
/// stations attached over the whole window, `st` the Σ of the stalled lift weights of those
/// stalled over it, `active` the (attached weight, stalled weight, cell) of every other
/// station. The points looked at are those of [`summarize`]: every breakpoint in the closed
/// window, every interior stationary maximum between neighbouring ones (bisection on the
/// slope; the window's ends bound the first and last piece) and α = 0 when the window starts
/// there; the first of equal ones, in ascending α, as the sweep takes them. The window's
/// ends are not points of their own unless a breakpoint lies there (the sweep has none: on a wing stalled all through,
/// C_L = C_l,post beyond the last breakpoint, and the last cell's stalled fraction at its
/// range's end is 1 only to ~1e-10, so an end would beat the plateau's first point, which the
/// sweep reports). Returns (α, C_L), C_L = f64::MIN where the window holds none of those
/// points (or is empty, lo > hi): the caller then compares the window's ends
/// ([`window_value`]).
pub fn window_max(att: f64, st: f64, active: &[(f64, f64, Cell)], lo: f64, hi: f64, planform_area: f64) -> (f64, f64) {
    let scale = 2.0 / planform_area;
    let value = |a: f64| window_value(att, st, active, a, planform_area);
    let slope = |a: f64| {
        let mut d = att;
        for (w_on, w_off, e) in active {
            d += transition_slope(*w_on, *w_off, e.fraction(a), a);
        }
        scale * d
    };
    if lo > hi {
        return (lo, f64::MIN);
    }
    // (position, whether it is a point of the sweep): the ends, and every breakpoint in the
    // closed window (one on an end is a point there)
    let mut xs = vec![(lo, lo == 0.0), (hi, false)];
    for (_, _, e) in active {
        xs.extend(
            e.breakpoints()
                .into_iter()
                .filter(|&b| b >= lo && b <= hi)
                .map(|b| (b, true)),
        );
    }
    xs.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    xs.dedup_by(|later, first| later.0.to_bits() == first.0.to_bits());
    let mut best = (lo, f64::MIN);
    let mut consider = |x: f64, v: f64| {
        if v > best.1 {
            best = (x, v);
        }
    };
    for (k, &(x, point)) in xs.iter().enumerate() {
        if k > 0 {
            if let Some(xv) = interior_max(xs[k - 1].0, x, slope) {
                consider(xv, value(xv));
            }
        }
        if point {
            consider(x, value(x));
        }
    }
    best
}

/// C_L at |α| = `a` of the curve of [`window_max`] (`a` inside its window), as the sweep of
/// [`summarize`] values a breakpoint: a cell whose range starts at `a` or above is still
/// attached there (the left limit: a cell with all three breakpoints at `a`, a step of the
/// stall fraction, counts as attached at `a`, where C_L is largest).
pub fn window_value(att: f64, st: f64, active: &[(f64, f64, Cell)], a: f64, planform_area: f64) -> f64 {
    let mut v = att * a + st;
    for (w_on, w_off, e) in active {
        let f = if e.range().0 >= a { 0.0 } else { e.fraction(a).0 };
        v += transition_lift(*w_on, *w_off, f, a);
    }
    2.0 / planform_area * v
}

/// Where [`interior_max`] looks at the slope at the right end: just inside it (at an
/// extremum breakpoint the slope is infinite).
#[inline]
fn inner_right(x0: f64, x1: f64) -> f64 {
    x1 - 1e-9 * (x1 - x0)
}

/// [`interior_max`] with the slope at [`inner_right`] already made (`slope_right`).
fn interior_max_with(x0: f64, x1: f64, slope_right: f64, slope: impl Fn(f64) -> f64) -> Option<f64> {
    let w = x1 - x0;
    if w <= 0.0 {
        return None;
    }
    // just inside the ends: at an extremum breakpoint the slope is infinite
    let (mut lo, mut hi) = (x0 + 1e-9 * w, inner_right(x0, x1));
    // the right end first: on the rising side of C_L (most pieces the sweep does not skip)
    // that alone settles it
    if !(slope_right < 0.0 && slope(lo) > 0.0) {
        return None;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if slope(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The position and value of the candidate maximum `at` on the curve given by `cells`
/// (a point of the curve itself, so never above its true maximum).
pub fn candidate_value(stations: &[Station], cells: &[Cell], planform_area: f64, at: MaxAt) -> (f64, f64) {
    let cl = |a: f64| sums(stations, cells, planform_area, a).lift_coefficient;
    match at {
        MaxAt::Zero => (0.0, cl(0.0)),
        MaxAt::Breakpoint(id) => {
            let x = breakpoint_value(cells, id).clamp(0.0, TOP);
            (x, cl(x))
        }
        MaxAt::Vertex(i0, i1) => {
            let x0 = breakpoint_value(cells, i0).clamp(0.0, TOP);
            let x1 = breakpoint_value(cells, i1).clamp(0.0, TOP);
            let (x0, x1) = if x0 <= x1 { (x0, x1) } else { (x1, x0) };
            // On [x0, x1] a station whose cell range lies wholly above x1 is attached
            // (Cell::fraction gives exactly f = 0, df = 0 there) and one wholly below x0 is
            // stalled (f = 1, df = 0): their weights are summed once, and the ~64 evaluations
            // of the piece (the interior maximum's bisection) sum only the cells in
            // transition. The same sums as [`sums`] but for their order.
            let (mut on, mut off) = (Weights::default(), Weights::default());
            let mut active = Vec::new();
            for (j, (st, e)) in stations.iter().zip(cells).enumerate() {
                let (lo, hi) = e.range();
                if lo > x1 {
                    on.add(&st.on);
                } else if hi < x0 {
                    off.add(&st.off);
                } else {
                    active.push(j);
                }
            }
            let on_piece = |a: f64| {
                let mut acc = Accumulator::with_sums(a, on, off);
                for &j in &active {
                    acc.add(&stations[j], &cells[j]);
                }
                acc.finish(planform_area)
            };
            let cl = |a: f64| on_piece(a).lift_coefficient;
            let (c0, c1) = (cl(x0), cl(x1));
            let mut best = if c0 >= c1 { (x0, c0) } else { (x1, c1) };
            let slope = |a: f64| on_piece(a).lift_slope;
            if let Some(xv) = interior_max(x0, x1, slope) {
                let cv = cl(xv);
                if cv > best.1 {
                    best = (xv, cv);
                }
            }
            best
        }
    }
}

/// The best point and every point within [`NEAR_MAX`] of it, the best first.
fn near_list(seen: Vec<(f64, MaxAt)>, best: (f64, f64, MaxAt)) -> Vec<MaxAt> {
    let mut near: Vec<MaxAt> = seen
        .into_iter()
        .filter(|(c, _)| *c >= best.1 - NEAR_MAX)
        .map(|(_, at)| at)
        .collect();
    near.retain(|a| *a != best.2);
    near.insert(0, best.2);
    near
}

/// The derived angles of the curve given by `cells`: α_onset and α_full by bisection on the
/// (monotone) stall fraction inside the piece where it reaches each level, α_CLmax as the
/// best breakpoint or interior stationary point
/// of C_L(α), found by a sweep over the sorted breakpoints that keeps the sums of the
/// attached and the stalled cells and evaluates only the cells in transition
/// (O(M log M + breakpoints × cells in transition)); with the identity of that maximum and
/// of every point within [`NEAR_MAX`] of it.
pub fn summarize(
    stations: &[Station],
    cells: &[Cell],
    planform_area: f64,
    onset: f64,
    full: f64,
) -> (StallSummary, Vec<MaxAt>) {
    sweep(stations, cells, planform_area, onset, full, true)
}

/// α_onset and α_full of [`summarize`] alone (the same sweep and arithmetic, bit-identical,
/// without the search for the maximum of C_L and stopping once both levels are found):
/// the derived-angle knots of levels.rs.
pub fn levels_of(stations: &[Station], cells: &[Cell], planform_area: f64, onset: f64, full: f64) -> (f64, f64) {
    let (s, _) = sweep(stations, cells, planform_area, onset, full, false);
    (s.alpha_onset, s.alpha_full)
}

/// The sweep of [`summarize`]; without `with_max` only the levels.
fn sweep(
    stations: &[Station],
    cells: &[Cell],
    planform_area: f64,
    onset: f64,
    full: f64,
    with_max: bool,
) -> (StallSummary, Vec<MaxAt>) {
    #[derive(Clone, Copy)]
    enum Kind {
        Enter,
        Leave,
        Kink,
        Step,
    }
    struct Ev {
        x: f64,
        id: u32,
        kind: Kind,
        j: u32,
    }
    let mut ev: Vec<Ev> = Vec::with_capacity(3 * cells.len());
    let mut a_att = 0.0; // Σ attached weights of the cells not yet in transition
    for (j, (st, e)) in stations.iter().zip(cells).enumerate() {
        a_att += st.attached;
        let b = e.breakpoints();
        let id = |k: usize| 3 * j as u32 + k as u32;
        let mut order = [0usize, 1, 2];
        order.sort_by(|&p, &q| b[p].total_cmp(&b[q]).then(p.cmp(&q)));
        let (lo, mid, hi) = (order[0], order[1], order[2]);
        let j = j as u32;
        if b[hi] > b[lo] {
            ev.push(Ev {
                x: b[lo],
                id: id(lo),
                kind: Kind::Enter,
                j,
            });
            if b[mid] > b[lo] && b[mid] < b[hi] {
                ev.push(Ev {
                    x: b[mid],
                    id: id(mid),
                    kind: Kind::Kink,
                    j,
                });
            }
            ev.push(Ev {
                x: b[hi],
                id: id(hi),
                kind: Kind::Leave,
                j,
            });
        } else {
            ev.push(Ev {
                x: b[lo],
                id: id(lo),
                kind: Kind::Step,
                j,
            });
        }
    }
    // (x, id) is unique per event (ids are): the unstable sort gives the same order
    ev.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.id.cmp(&b.id)));
    let scale = 2.0 / planform_area;
    let mut p_st = 0.0; // Σ stalled weights of the stalled cells
    let mut active: Vec<u32> = Vec::new();
    let mut slot = vec![u32::MAX; cells.len()];
    // one cell in transition's share of C_L / scale and of its slope at |α| = a
    let value_of = |j: u32, a: f64| {
        let (st, e) = (&stations[j as usize], &cells[j as usize]);
        let f = e.fraction(a).0;
        transition_lift(st.attached, st.stalled, f, a)
    };
    let slope_of = |j: u32, a: f64| {
        let (st, e) = (&stations[j as usize], &cells[j as usize]);
        transition_slope(st.attached, st.stalled, e.fraction(a), a)
    };
    let value = |a: f64, a_att: f64, p_st: f64, active: &[u32]| {
        let mut v = a_att * a + p_st;
        for &j in active {
            v += value_of(j, a);
        }
        scale * v
    };
    let slope = |a: f64, a_att: f64, active: &[u32]| {
        let mut d = a_att;
        for &j in active {
            d += slope_of(j, a);
        }
        scale * d
    };
    // value(x, ..) and slope(r, ..) in one pass over the cells in transition (the same
    // terms in the same order: the same bits): at a breakpoint x, the value there and the
    // slope just inside the right end r of the piece that ends there
    let value_and_slope = |x: f64, r: f64, a_att: f64, p_st: f64, active: &[u32]| {
        let (mut v, mut d) = (a_att * x + p_st, a_att);
        for &j in active {
            v += value_of(j, x);
            d += slope_of(j, r);
        }
        (scale * v, scale * d)
    };
    // stall fraction: Σ areas of the stalled cells plus the fractions of those in transition
    let mut area_st = 0.0;
    // Σ areas of the cells in transition, kept for a bound: the stall fraction is at most
    // (area_st + area_active) / A, and where that stays below a level (with a margin for
    // the running sum's rounding) the level is not checked: the same results, fewer sums
    let mut area_active = 0.0;
    let slack = 1e-12 * planform_area;
    // Σ over the cells in transition of their attached and stalled lift weights, each
    // floored at 0, kept for a bound: on a piece (x0, x] every such cell adds at most
    // att⁺ x + st⁺ to C_L / scale (its (1 − f) att a + f st with 0 ≤ f ≤ 1 and 0 ≤ a ≤ x),
    // so where that bound stays below the best point so far less NEAR_MAX the piece can
    // hold neither the maximum nor a point of the near list (which keeps only points within
    // NEAR_MAX of the final best), and its interior maximum and breakpoint value are not
    // evaluated: the same results, fewer sums
    let (mut att_active, mut st_active) = (0.0f64, 0.0f64);
    let stalled_fraction = |a: f64, area_st: f64, active: &[u32]| {
        let mut s = area_st;
        for &j in active {
            s += cells[j as usize].fraction(a).0 * stations[j as usize].area;
        }
        (s / planform_area).clamp(0.0, 1.0)
    };
    // α_onset, α_full: the first |α| where the stall fraction reaches each level, by
    // bisection inside the smooth piece where it does (TOP where it never does)
    let mut found = [None::<f64>, None::<f64>];
    let targets = [onset, full];
    let mut best = (0.0, 0.0, MaxAt::Zero);
    let mut seen: Vec<(f64, MaxAt)> = vec![(0.0, MaxAt::Zero)];
    let mut prev: Option<(f64, u32)> = None;
    let mut i = 0;
    while i < ev.len() {
        let x = ev[i].x;
        if x >= TOP {
            break;
        }
        if let Some((x0, _)) = prev {
            for (slot, &target) in found.iter_mut().zip(&targets) {
                let reachable = (area_st + area_active + slack) / planform_area >= target;
                if slot.is_none() && reachable && stalled_fraction(x, area_st, &active) >= target {
                    let (mut lo, mut hi) = (x0, x);
                    for _ in 0..64 {
                        let mid = 0.5 * (lo + hi);
                        if stalled_fraction(mid, area_st, &active) >= target {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    *slot = Some(hi);
                }
            }
        }
        if !with_max && found.iter().all(Option::is_some) {
            break;
        }
        let hopeless = with_max && {
            let x0 = prev.map_or(x, |(x0, _)| x0);
            let bound = scale * ((a_att * x0).max(a_att * x) + p_st + att_active * x + st_active);
            // the margin covers the running sums' rounding (1e-13 of C_L and less)
            bound + 1e-9 < best.1 - NEAR_MAX
        };
        // the value at the breakpoint (C_L is continuous) and the slope just inside the end of
        // the piece before it
        let (cx, slope_right) = match prev {
            _ if !with_max || hopeless => (f64::MIN, f64::NAN),
            Some((x0, _)) => value_and_slope(x, inner_right(x0, x), a_att, p_st, &active),
            None => (value(x, a_att, p_st, &active), f64::NAN),
        };
        // the smooth piece (prev, x) with the current cells in transition: interior maximum?
        if let Some((x0, id0)) = prev.filter(|_| with_max && !hopeless) {
            // (a piece that starts below 0, on a wing partly stalled at α = 0, holds a
            // maximum of C_L(|α|) only at |α| > 0)
            let interior = interior_max_with(x0, x, slope_right, |a| slope(a, a_att, &active));
            if let Some(xv) = interior.filter(|&xv| xv > 0.0) {
                let cv = value(xv, a_att, p_st, &active);
                let at = MaxAt::Vertex(id0, ev[i].id);
                seen.push((cv, at));
                if cv > best.1 {
                    best = (xv, cv, at);
                }
            }
        }
        if x > 0.0 && with_max && !hopeless {
            seen.push((cx, MaxAt::Breakpoint(ev[i].id)));
            if cx > best.1 {
                best = (x, cx, MaxAt::Breakpoint(ev[i].id));
            }
        }
        let first_id = ev[i].id;
        while i < ev.len() && ev[i].x.to_bits() == x.to_bits() {
            let e = &ev[i];
            let st = &stations[e.j as usize];
            match e.kind {
                Kind::Enter => {
                    a_att -= st.attached;
                    slot[e.j as usize] = active.len() as u32;
                    active.push(e.j);
                    area_active += st.area;
                    att_active += st.attached.max(0.0);
                    st_active += st.stalled.max(0.0);
                }
                Kind::Leave => {
                    let s = slot[e.j as usize] as usize;
                    active.swap_remove(s);
                    if s < active.len() {
                        slot[active[s] as usize] = s as u32;
                    }
                    p_st += st.stalled;
                    area_st += st.area;
                    area_active -= st.area;
                    att_active -= st.attached.max(0.0);
                    st_active -= st.stalled.max(0.0);
                }
                Kind::Kink => {}
                Kind::Step => {
                    a_att -= st.attached;
                    p_st += st.stalled;
                    area_st += st.area;
                }
            }
            i += 1;
        }
        // a step of the stall fraction at x reaches a level exactly there
        for (slot, &target) in found.iter_mut().zip(&targets) {
            let reachable = (area_st + area_active + slack) / planform_area >= target;
            if slot.is_none() && reachable && stalled_fraction(x, area_st, &active) >= target {
                *slot = Some(x);
            }
        }
        prev = Some((x, first_id));
    }
    // a level reached at a breakpoint below 0 (a cell whose reconstructed stall angle dips
    // below 0, on a wing partly stalled at α = 0 at low speed) is reached at |α| = 0
    let at_or_above_zero = |v: f64| if v <= 0.0 { 0.0 } else { v };
    let (alpha_onset, alpha_full) = (
        found[0].map_or(TOP, at_or_above_zero),
        found[1].map_or(TOP, at_or_above_zero),
    );
    let near = near_list(seen, best);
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

/// The same as [`summarize`] by brute force: every breakpoint and every piece between two
/// neighbouring breakpoints evaluated with a full sum over the stations (O(M²)). The
/// reference for the sweep in tests.
pub fn summarize_brute_force(
    stations: &[Station],
    cells: &[Cell],
    planform_area: f64,
    onset: f64,
    full: f64,
) -> (StallSummary, Vec<MaxAt>) {
    let (alpha_onset, alpha_full) = levels(stations, cells, planform_area, onset, full);
    let mut bp: Vec<(f64, u32)> = Vec::with_capacity(3 * cells.len());
    for (j, e) in cells.iter().enumerate() {
        for (k, v) in e.breakpoints().into_iter().enumerate() {
            if v > 0.0 && v < TOP {
                bp.push((v, 3 * j as u32 + k as u32));
            }
        }
    }
    bp.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    bp.dedup_by(|a, b| a.0.to_bits() == b.0.to_bits());
    let cl = |a: f64| sums(stations, cells, planform_area, a).lift_coefficient;
    let slope = |a: f64| sums(stations, cells, planform_area, a).lift_slope;
    let mut best = (0.0, cl(0.0), MaxAt::Zero);
    let mut seen: Vec<(f64, MaxAt)> = vec![(best.1, MaxAt::Zero)];
    let mut prev: Option<(f64, u32)> = None;
    for &(x1, id1) in &bp {
        let c1 = cl(x1);
        seen.push((c1, MaxAt::Breakpoint(id1)));
        if c1 > best.1 {
            best = (x1, c1, MaxAt::Breakpoint(id1));
        }
        if let Some((x0, id0)) = prev {
            if let Some(xv) = interior_max(x0, x1, slope) {
                let cv = cl(xv);
                let at = MaxAt::Vertex(id0, id1);
                seen.push((cv, at));
                if cv > best.1 {
                    best = (xv, cv, at);
                }
            }
        }
        prev = Some((x1, id1));
    }
    let near = near_list(seen, best);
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

    /// The measure of q < a over the cell by sampling, for the closed form.
    fn sampled(e: &Cell, a: f64) -> f64 {
        let n = 200_000;
        (0..n).filter(|&i| e.q(-0.5 + (i as f64 + 0.5) / n as f64) < a).count() as f64 / n as f64
    }

    #[test]
    fn cell_fraction_is_the_measure_of_the_sublevel_set() {
        // crests, troughs, monotone and flat cells, extremum inside and outside
        let cells = [
            Cell {
                alpha_st: 0.30,
                left: 0.29,
                right: 0.295,
            },
            Cell {
                alpha_st: 0.20,
                left: 0.21,
                right: 0.205,
            },
            Cell {
                alpha_st: 0.25,
                left: 0.24,
                right: 0.26,
            },
            Cell {
                alpha_st: 0.25,
                left: 0.26,
                right: 0.2400001,
            },
            Cell {
                alpha_st: 0.25,
                left: 0.20,
                right: 0.31,
            },
            Cell {
                alpha_st: 0.25,
                left: 0.25,
                right: 0.25,
            },
            Cell {
                alpha_st: 0.25,
                left: 0.25,
                right: 0.26,
            },
        ];
        for e in &cells {
            let (lo, hi) = e.range();
            assert_eq!(e.fraction(lo - 1e-9).0, 0.0, "{e:?}");
            assert_eq!(e.fraction(hi + 1e-9).0, 1.0, "{e:?}");
            let mut last = 0.0;
            for i in 0..=400 {
                let a = lo - 0.01 + (hi - lo + 0.02) * i as f64 / 400.0;
                let (f, df) = e.fraction(a);
                // sampling resolution 5e-6 of the cell
                assert!(
                    (f - sampled(e, a)).abs() < 2e-5,
                    "{e:?} at {a}: {f} vs {}",
                    sampled(e, a)
                );
                assert!(f >= last, "not monotone: {e:?} at {a}");
                last = f;
                // the derivative against a central difference where the fraction is smooth
                let h = 1e-7 * (hi - lo).max(1e-9);
                if a - h > lo && a + h < hi && e.breakpoints().iter().all(|b| (a - b).abs() > 1e3 * h) {
                    let fd = (e.fraction(a + h).0 - e.fraction(a - h).0) / (2.0 * h);
                    assert!(
                        (df - fd).abs() <= 1e-5 * fd.abs().max(1.0),
                        "{e:?} at {a}: {df} vs {fd}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_surely_attached_or_stalled_cell_has_exactly_no_or_full_stall() {
        // Cell::surely lets the query add a cell as attached or stalled without its root
        // search: that must be what Cell::fraction says there, exactly (f = 0 or 1, df = 0),
        // and it must never call a cell sure where part of it is stalled. Random cells
        // (seeded xorshift: stall angles 0–0.5 rad, neighbours within ±0.2 rad, some flat,
        // some with one neighbour equal) at angles all around them, the edges of the cheap
        // range included.
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let mut rnd = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut sure, mut open) = (0usize, 0usize);
        for n in 0..20_000 {
            let a0 = 0.5 * rnd();
            let mut e = Cell {
                alpha_st: a0,
                left: (a0 + 0.4 * (rnd() - 0.5)).max(0.0),
                right: (a0 + 0.4 * (rnd() - 0.5)).max(0.0),
            };
            match n % 10 {
                0 => (e.left, e.right) = (a0, a0),
                1 => e.left = a0,
                2 => e.right = 2.0 * a0 - e.left,
                _ => {}
            }
            let (lo, hi) = e.range();
            for a in [
                lo - 1e-3,
                lo - 1e-11,
                lo,
                0.5 * (lo + hi),
                hi,
                hi + 1e-11,
                hi + 1e-3,
                a0 + 0.3 * (rnd() - 0.5),
            ] {
                let (f, df) = e.fraction(a);
                match e.surely(a) {
                    0 => assert!(f == 0.0 && df == 0.0, "{e:?} at {a}: sure attached, f {f} df {df}"),
                    2 => assert!(f == 1.0 && df == 0.0, "{e:?} at {a}: sure stalled, f {f} df {df}"),
                    _ => {
                        open += 1;
                        continue;
                    }
                }
                sure += 1;
            }
        }
        assert!(sure > 10_000 && open > 10_000, "sure {sure}, open {open}");
    }

    #[test]
    fn quadratic_reconstruction_is_exact_for_a_quadratic_profile() {
        // α_st(x) = 0.3 − 0.01 (x − 0.2)² sampled at −1, 0, 1: the stalled width at level a
        // is the cell minus the interval where the parabola is above a
        let p = |x: f64| 0.3 - 0.01 * (x - 0.2) * (x - 0.2);
        let e = Cell {
            alpha_st: p(0.0),
            left: p(-1.0),
            right: p(1.0),
        };
        for a in [0.2996, 0.2999, 0.29999, 0.299999] {
            let half = ((0.3 - a) / 0.01f64).sqrt();
            let attached = (0.2 + half).min(0.5) - (0.2 - half).max(-0.5);
            assert!((e.fraction(a).0 - (1.0 - attached)).abs() < 1e-12, "at {a}");
        }
    }

    #[test]
    fn sweep_summary_equals_brute_force() {
        // the last case: a rectangular wing with span tubercles (the hydrofoil of
        // tests/model_cases.rs, 8 stations per bump wavelength), whose many near-equal
        // maxima include interior ones (vertices)
        let mut vertices_seen = 0;
        for (eta, k, u) in [
            (0.06, 36, 2.6),
            (0.1, 36, 0.7),
            (0.12, 8, 6.0),
            (0.0, 1, 2.6),
            (-1.0f64, 0u32, 2.6),
            (-1.0, 0, 0.5),
            (-1.0, 0, 1.3),
            // partly stalled at α = 0 (stall fraction 2.4–2.8 %): α_onset is 0
            (-1.0, 0, 0.05),
            (-1.0, 0, 0.1),
            (-1.0, 0, 0.2),
        ] {
            let mut p = ModelParams::default().with_bumps(eta.max(0.0), k.max(1));
            p.numerics.stations = 240;
            if eta < 0.0 {
                p = crate::model::tests::hydrofoil();
            }
            let m = Model::without_speed_table(&p, crate::model::Downwash::Full).unwrap();
            let e = cells_from(&m.stall_angles(u).unwrap());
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
            assert!((a.alpha_onset - b.alpha_onset).abs() < 1e-12 && (a.alpha_full - b.alpha_full).abs() < 1e-12);
            // the levels alone (levels.rs' knots): the same sweep, the same numbers
            let (onset, full) = levels_of(m.stations(), &e, m.planform_area(), 0.01, 0.99);
            assert!(
                onset == a.alpha_onset && full == a.alpha_full,
                "eta {eta}: {onset} {full}"
            );
            // the identity of the maximum gives back its place and value
            let (x, c) = candidate_value(m.stations(), &e, m.planform_area(), near[0]);
            assert!((x - a.alpha_clmax).abs() < 1e-9 && (c - a.cl_max).abs() < 1e-12);
            // The near lists agree: the sweep leaves out the pieces its bound shows to lie
            // more than NEAR_MAX below the best so far, so it must still list every point
            // the brute force (which evaluates every piece) finds within NEAR_MAX, apart from
            // points within 1e-10 of that edge (rounding of the two methods' sums).
            let (_, near_b) = summarize_brute_force(m.stations(), &e, m.planform_area(), 0.01, 0.99);
            // each candidate's place and value by full sums over every station (the reference
            // for candidate_value, which sums only the cells in transition on a vertex's piece)
            let reference = |e: &[Cell], at: MaxAt| -> (f64, f64) {
                let full_cl = |x: f64| sums(m.stations(), e, m.planform_area(), x).lift_coefficient;
                let full_slope = |x: f64| sums(m.stations(), e, m.planform_area(), x).lift_slope;
                match at {
                    MaxAt::Zero => (0.0, full_cl(0.0)),
                    MaxAt::Breakpoint(id) => {
                        let x = breakpoint_value(e, id).clamp(0.0, TOP);
                        (x, full_cl(x))
                    }
                    MaxAt::Vertex(i0, i1) => {
                        let (p, q) = (
                            breakpoint_value(e, i0).clamp(0.0, TOP),
                            breakpoint_value(e, i1).clamp(0.0, TOP),
                        );
                        let (x0, x1) = (p.min(q), p.max(q));
                        let mut best = if full_cl(x0) >= full_cl(x1) {
                            (x0, full_cl(x0))
                        } else {
                            (x1, full_cl(x1))
                        };
                        if let Some(xv) = interior_max(x0, x1, full_slope) {
                            if full_cl(xv) > best.1 {
                                best = (xv, full_cl(xv));
                            }
                        }
                        best
                    }
                }
            };
            let clear = |at: &MaxAt| reference(&e, *at).1 >= a.cl_max - NEAR_MAX + 1e-10;
            let points = |list: &[MaxAt]| -> Vec<(u64, u64)> {
                list.iter()
                    .filter(|at| clear(at))
                    .map(|at| reference(&e, *at))
                    .map(|(x, c)| (x.to_bits(), c.to_bits()))
                    .collect()
            };
            let (mut pa, mut pb) = (points(&near), points(&near_b));
            pa.sort_unstable();
            pb.sort_unstable();
            assert_eq!(pa, pb, "eta {eta}: the near lists differ");
            let mut vertices = 0;
            // at this speed, and (as the table follows a candidate from sub-node to sub-node)
            // on the cells of speeds 3 % and 10 % away, where a vertex's two breakpoints need
            // no longer be neighbours
            let others: Vec<Vec<Cell>> = [1.03, 1.1]
                .iter()
                .map(|f| cells_from(&m.stall_angles(u * f).unwrap()))
                .collect();
            for &at in &near {
                for cells in std::iter::once(&e).chain(&others) {
                    let (x, c) = candidate_value(m.stations(), cells, m.planform_area(), at);
                    let (xr, cr) = reference(cells, at);
                    assert!(
                        (x - xr).abs() < 1e-12 && (c - cr).abs() < 1e-13,
                        "eta {eta}: {at:?}: ({x}, {c}) vs ({xr}, {cr})"
                    );
                }
                vertices += matches!(at, MaxAt::Vertex(..)) as usize;
            }
            assert!(
                eta == 0.0 || near.len() > 1,
                "eta {eta}: a single candidate checks little"
            );
            eprintln!(
                "eta {eta}: {} near candidates ({vertices} vertices), brute force {}",
                near.len(),
                near_b.len()
            );
            vertices_seen += vertices;
        }
        assert!(
            vertices_seen >= 2,
            "only {vertices_seen} interior maxima among the candidates"
        );
    }
}
