//! Breaks of the per-station stall angles in speed, for the speed table.
//!
//! α_st(θ_j, U) is smooth in U for most stations, but not everywhere: a station whose section
//! separates already as α_e → 0 has α_st = 0 (MODEL.md §5 choice), and it leaves that
//! state with a kink or a jump; one that never stalls has α_st = 90°; and where x_s/c is
//! not monotone in α_e the root followed from α_e,cal can jump to another branch. A cubic
//! through four table nodes across such a break misplaces the station (this was the
//! fast-path error of up to 2e-2 below 0.4 m/s and 1.3e-3 with `fixed_speed` calibration).
//!
//! At build time every (station, table interval) whose node values show a break is located
//! by bisection in ln U with fresh separation searches, and the station is then interpolated
//! on each side from the nodes and the samples of that side only ([`Override`]).
//!
//! A branch can start steeply: on small chords at low speed (chord Re below about 2e4) a
//! station leaving α_st = 0 jumps to a few degrees and then rises like a small power of the
//! distance τ to the break (measured: α_st⁴ nearly linear in τ, so α_st ~ τ^{1/4} on top of
//! the jump). A polynomial in t through a few points misses that by up to 6e-2 rad. Each
//! branch is therefore interpolated in z = ln τ (4-point Lagrange over its points sorted in
//! z), where a jump followed by any power law a + b τ^p is smooth, and sampled at distances
//! graded geometrically towards the break ([`FILL_FLOOR`], [`FILL_TOP`]); the
//! bisection's own samples of each branch are kept as points too.

/// The grading of a regular branch's samples in the distance τ to the break (τ in table
/// intervals): every factor √2 in τ from [`FILL_TOP`] down to 1/16, every factor 2 from there
/// down to [`FILL_FLOOR`] (a target counts as covered by a sample or node within a factor
/// 2^{1/4} of it; the bisection's samples cover some). On points h = ln √2 apart in z the
/// 4-point interpolation of a + bτ^p (= a + b e^{pz}, fourth derivative p⁴ b e^{pz}, largest
/// at the stencil's top, at most 2τ) errs inside the stencil by at most
/// p⁴ b (2τ)^p · (9/16) h⁴/24 ≤ 6.8e-4 p⁴ bτ^p; h = ln 2 apart (below 1/16) by
/// 2.2e-2 p⁴ bτ^p, there a small part of the rise.
pub const FILL_FLOOR: f64 = 1e-3;

/// The largest distance to the break that gets fill samples: from there on the nodes are
/// within a factor 1.4 of each other in τ (nodes at τ ≥ 2.4 one interval apart).
pub const FILL_TOP: f64 = 2.5;

/// The graded fill targets of a branch reaching `reach` intervals from its break, largest
/// first.
fn fill_targets(reach: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut tau = reach.min(FILL_TOP);
    while tau >= FILL_FLOOR {
        out.push(tau);
        tau /= if tau > 1.0 / 16.0 {
            std::f64::consts::SQRT_2
        } else {
            2.0
        };
    }
    out
}

/// Samples of another break farther than this from it (intervals) are used as points of a
/// branch that ends at it; closer in, that branch may already turn steeply.
const FAR: f64 = 0.25;

/// Distance to the break (intervals) where the interpolation variable turns from ln τ to τ
/// ([`z_of_distance`]).
pub const LOG_SCALE: f64 = 0.1;

/// The interpolation variable of a branch: z = τ/τ_s + ln(τ/(τ + τ_s)), τ_s = [`LOG_SCALE`].
/// Near the break (τ ≪ τ_s) it is ln τ − ln τ_s, in which a jump followed by a power law
/// a + bτ^p is smooth; far from it it is τ/τ_s − τ_s/τ + …, nearly τ itself (the map's
/// curvature relative to its slope 2τ_s²/τ³, 2e-3 one interval out), in which the smooth
/// part of α_st(U) is. Pure ln τ spreads the far nodes unevenly and bends a smooth α_st(U):
/// it biased every fixed_speed station by 1e-3 of α_st (1.9e-4 in stall fraction); ln τ + τ/τ_s
/// still bent it by 1.2e-5 rad one interval out. Analytic and increasing for τ > 0.
#[inline]
pub fn z_of_distance(tau: f64) -> f64 {
    tau / LOG_SCALE + (tau / (tau + LOG_SCALE)).ln()
}

/// One branch of a station's α_st near a break, as a function of the distance τ to the
/// break: τ = dir · (t − t_ref), t in table-interval units from the left node of the
/// interval it serves. Points (z, v) with z = [`z_of_distance`] of τ ascending; evaluated by 4-point Lagrange
/// interpolation in z over the four consecutive points around the query (clamped to the
/// points' range; a single point is a constant).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Part {
    t_ref: f64,
    dir: f64,
    /// The points' t (the caller's frame), in the order of `z`: kept so that samples can be
    /// added ([`Part::with`]).
    t: Vec<f64>,
    z: Vec<f64>,
    v: Vec<f64>,
    /// With four points or more, per stencil start b the values divided by their Lagrange
    /// denominators, v_i / Π_{k≠i} (z_i − z_k) over the stencil b..b + 4 (no division per
    /// query: this is on the per-cycle path).
    scaled: Vec<[f64; 4]>,
}

impl Part {
    /// The branch through `points` (t, v) (absolute t in the caller's frame) at distance
    /// `dir · (t − t_ref)` from the break; points at τ ≤ 0 or repeated z are dropped.
    fn new(t_ref: f64, dir: f64, points: &[(f64, f64)]) -> Self {
        let zv: Vec<(f64, f64, f64)> = points
            .iter()
            .filter(|p| dir * (p.0 - t_ref) > 0.0)
            .map(|&(t, v)| (z_of_distance(dir * (t - t_ref)), v, t))
            .collect();
        Self::with_z(t_ref, dir, zv)
    }

    /// A part interpolated in t itself (z = t; `dir` 0 marks it): a smooth stretch with no
    /// break near (see [`Override::refined`]).
    fn in_t(points: &[(f64, f64)]) -> Self {
        Self::with_z(0.0, 0.0, points.iter().map(|&(t, v)| (t, v, t)).collect())
    }

    /// The part through the points (z, v, t).
    fn with_z(t_ref: f64, dir: f64, mut zv: Vec<(f64, f64, f64)>) -> Self {
        zv.sort_by(|a, b| a.0.total_cmp(&b.0));
        zv.dedup_by(|a, b| (a.0 - b.0).abs() <= 1e-9);
        let z: Vec<f64> = zv.iter().map(|p| p.0).collect();
        let v: Vec<f64> = zv.iter().map(|p| p.1).collect();
        let t: Vec<f64> = zv.iter().map(|p| p.2).collect();
        let scaled = (0..(z.len() + 1).saturating_sub(4))
            .map(|b| {
                let mut c = [0.0; 4];
                for (i, ci) in c.iter_mut().enumerate() {
                    let den: f64 = (0..4).filter(|&k| k != i).map(|k| z[b + i] - z[b + k]).product();
                    *ci = v[b + i] / den;
                }
                c
            })
            .collect();
        Part {
            t_ref,
            dir,
            t,
            z,
            v,
            scaled,
        }
    }

    /// The branch through its points and `extra` (t, v) (those at τ ≤ 0 dropped; a point
    /// at the z of one it has replaces nothing).
    fn with(&self, extra: &[(f64, f64)]) -> Part {
        let mut pts: Vec<(f64, f64)> = self.t.iter().copied().zip(self.v.iter().copied()).collect();
        pts.extend_from_slice(extra);
        if self.dir == 0.0 {
            return Part::in_t(&pts);
        }
        Part::new(self.t_ref, self.dir, &pts)
    }

    /// The start of the four points used around `z` (0 with fewer than four points).
    #[inline]
    fn stencil(&self, z: f64) -> usize {
        let n = self.z.len();
        if n <= 4 {
            return 0;
        }
        let k = self.z.partition_point(|&x| x <= z);
        k.saturating_sub(2).min(n - 4)
    }

    /// The interpolating polynomial of the stencil starting at `base`, at `z`.
    #[inline]
    fn lagrange(&self, base: usize, z: f64) -> f64 {
        if let Some(c) = self.scaled.get(base) {
            let zs = &self.z[base..base + 4];
            let d = [z - zs[0], z - zs[1], z - zs[2], z - zs[3]];
            let (d01, d23) = (d[0] * d[1], d[2] * d[3]);
            return c[0] * d[1] * d23 + c[1] * d[0] * d23 + c[2] * d01 * d[3] + c[3] * d01 * d[2];
        }
        let m = (self.z.len() - base).min(4);
        let (zs, vs) = (&self.z[base..base + m], &self.v[base..base + m]);
        let mut s = 0.0;
        for i in 0..m {
            let mut l = 1.0;
            for k in 0..m {
                if k != i {
                    l *= (z - zs[k]) / (zs[i] - zs[k]);
                }
            }
            s += l * vs[i];
        }
        s
    }

    /// z of `t`, clamped to the points' range.
    #[inline]
    fn z_of(&self, t: f64) -> f64 {
        let tau = self.dir * (t - self.t_ref);
        let (z0, z1) = (self.z[0], self.z[self.z.len() - 1]);
        if self.dir == 0.0 {
            t.clamp(z0, z1)
        } else if tau <= 0.0 {
            z0
        } else {
            z_of_distance(tau).clamp(z0, z1)
        }
    }

    /// The branch at `t`.
    #[inline]
    pub fn eval(&self, t: f64) -> f64 {
        match self.z.len() {
            0 => 0.0,
            1 => self.v[0],
            _ => {
                let z = self.z_of(t);
                self.lagrange(self.stencil(z), z)
            }
        }
    }

    /// Bounds of the branch over t ∈ [a, b]. On each piece between consecutive points the
    /// branch is one cubic in z: 65 samples per piece, widened by 2e-3 of the whole range.
    /// By Markov's inequality a cubic of range R over a width w has |p''| ≤ 48 R/w², so
    /// between samples h = w/64 apart it exceeds them by at most h²/8 · |p''| = 1.5e-3 R.
    /// (Build time only: not on the per-cycle path.)
    fn range(&self, a: f64, b: f64) -> (f64, f64) {
        if self.z.len() <= 1 {
            let v = self.eval(a);
            return (v, v);
        }
        let (za, zb) = {
            let (x, y) = (self.z_of(a), self.z_of(b));
            (x.min(y), x.max(y))
        };
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for k in 0..self.z.len() - 1 {
            let (p0, p1) = (self.z[k].max(za), self.z[k + 1].min(zb));
            if p0 > p1 {
                continue;
            }
            let base = self.stencil(0.5 * (self.z[k] + self.z[k + 1]));
            for i in 0..=64 {
                let v = self.lagrange(base, p0 + (p1 - p0) * i as f64 / 64.0);
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        let m = 2e-3 * (hi - lo) + 1e-10;
        (lo - m, hi + m)
    }
}

/// The interpolation of one station's α_st over one table interval: `left` below `split`,
/// `right` from it on (no split: `split` = +∞ and only `left` is used).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Override {
    pub split: f64,
    pub left: Part,
    pub right: Part,
}

impl Override {
    /// α_st at `t` in the interval (clamped at 0 like the cubic path).
    #[inline]
    pub fn eval(&self, t: f64) -> f64 {
        if t < self.split {
            self.left.eval(t)
        } else {
            self.right.eval(t)
        }
        .max(0.0)
    }

    /// Bounds over the interval t ∈ [0, 1].
    pub fn range(&self) -> (f64, f64) {
        let (lo, hi) = if self.split >= 1.0 {
            self.left.range(0.0, 1.0)
        } else if self.split <= 0.0 {
            self.right.range(0.0, 1.0)
        } else {
            let (a, b) = self.left.range(0.0, self.split);
            let (c, d) = self.right.range(self.split, 1.0);
            (a.min(c), b.max(d))
        };
        (lo.max(0.0), hi.max(0.0))
    }
}

impl Override {
    /// A station's α_st over one table interval where it has no break but the cubic through
    /// the four table nodes misses it (a steep smooth stretch: a thick small wing's root
    /// station at low speed falls 4–5° per interval): 4-point Lagrange in t over `points`
    /// (t, α_st), t in the interval's units from its left node: the cubic's four nodes and
    /// samples inside the interval.
    pub fn refined(points: &[(f64, f64)]) -> Override {
        Override {
            split: f64::INFINITY,
            left: Part::in_t(points),
            right: Part::default(),
        }
    }

    /// The same override with samples `extra` (t, α_st) inside its interval added to the
    /// branch on their side of the split (where a branch's own points missed α_st there).
    pub fn with_samples(&self, extra: &[(f64, f64)]) -> Override {
        let l: Vec<(f64, f64)> = extra.iter().copied().filter(|p| p.0 < self.split).collect();
        let r: Vec<(f64, f64)> = extra.iter().copied().filter(|p| p.0 >= self.split).collect();
        Override {
            split: self.split,
            left: if l.is_empty() {
                self.left.clone()
            } else {
                self.left.with(&l)
            },
            right: if r.is_empty() {
                self.right.clone()
            } else {
                self.right.with(&r)
            },
        }
    }
}

/// A located break of one station in table interval `interval`: the last sample on the
/// left branch (t_left, v_left) and the first on the right branch, t in interval units,
/// and every sample of each branch inside the interval (bisection and fill samples).
#[derive(Debug, Clone, PartialEq)]
pub struct Break {
    pub station: usize,
    pub interval: usize,
    pub t_left: f64,
    pub v_left: f64,
    pub t_right: f64,
    pub v_right: f64,
    /// Samples (t, v) of the left branch, t ≤ t_left.
    pub left: Vec<(f64, f64)>,
    /// Samples of the right branch, t ≥ t_right.
    pub right: Vec<(f64, f64)>,
}

/// Whether the node values `a[m]`, `a[m + 1]` of one station enclose a break: a change
/// between 0 (separated as α_e → 0) or `never` (never stalls) and a regular value, or a
/// step much larger than both neighbouring steps.
pub fn suspect(a: &[f64], m: usize, never: f64) -> bool {
    let (x, y) = (a[m], a[m + 1]);
    let special = |v: f64| v <= 0.0 || v >= never;
    // both special but different: from 0 to never or back
    if special(x) != special(y) || (special(x) && special(y) && (x <= 0.0) != (y <= 0.0)) {
        return true;
    }
    if special(x) {
        return false;
    }
    let d = (y - x).abs();
    let dl = if m > 0 && !special(a[m - 1]) {
        (x - a[m - 1]).abs()
    } else {
        0.0
    };
    let dr = if m + 2 < a.len() && !special(a[m + 2]) {
        (a[m + 2] - y).abs()
    } else {
        0.0
    };
    d > 2e-4 && d > 4.0 * dl.max(dr)
}

/// Halvings of a break's bisection: 2⁻²⁶ = 1.5e-8 of a table interval (about 2e-9 in ln U).
/// With 14 (6e-5 of an interval) a station just past a break that leaves α_st = 0 could
/// still be taken as stalled at α = 0 inside that window: the flipper at t/c 0.28 was
/// 4.3e-4 off in stall fraction and 2.6e-4 in C_L at α = 0, U = 1.2158 m/s (test
/// `fast_path_matches_direct_on_thick_sections_beyond_the_property_range`). Each halving
/// is one separation search of one station.
pub const HALVINGS: usize = 26;

/// Halvings of [`locate`] made with the faster search: to 2⁻¹² = 2.4e-4 of an interval.
pub const FAST_HALVINGS: usize = 12;

/// Locates the break of a station in interval `m` of its node values `a` by bisection
/// (`at(t)` = α_st at t of the interval, a fresh separation search): a sample is on the
/// left branch if it is closer to the continuation of the left nodes than to that of the
/// right ones (for a change from or to 0 or `never`: if it is in the same state as the
/// left node). [`HALVINGS`] halvings: the break is known to 1.5e-8 of an interval. Every sample is kept
/// as a point of its branch; a regular branch (not 0 or `never`) is then filled with fresh
/// samples graded in the distance to the break ([`FILL_FLOOR`]), also beyond the interval:
/// `reach` = (left, right) is how far (intervals) each branch extends beyond
/// the interval's ends without another suspect interval (and inside the table). A fill
/// sample that falls on the other branch (a second break) is dropped.
///
/// `at_fast(t)` is the same α_st by the build's faster search (the threshold point,
/// [`super::stall::stall_angle_at_threshold_point`]), which can pick another root where the
/// bracket holds several, that is next to a break: it makes the first [`FAST_HALVINGS`]
/// halvings and the fill samples (a fill sample on the other branch is dropped anyway);
/// `at`, the direct computation's search, then checks the window's two ends (on their
/// sides; else the whole bisection runs again with `at`) and makes the remaining halvings,
/// so that the break is where the direct computation's α_st jumps.
pub fn locate(
    station: usize,
    a: &[f64],
    m: usize,
    never: f64,
    reach: (f64, f64),
    at: impl Fn(f64) -> f64,
    at_fast: impl Fn(f64) -> f64,
) -> Break {
    let special = |v: f64| v <= 0.0 || v >= never;
    let (x, y) = (a[m], a[m + 1]);
    let slope_l = if m > 0 && !special(a[m - 1]) && !special(x) {
        x - a[m - 1]
    } else {
        0.0
    };
    let slope_r = if m + 2 < a.len() && !special(a[m + 2]) && !special(y) {
        a[m + 2] - y
    } else {
        0.0
    };
    let on_left = |t: f64, v: f64| -> bool {
        if special(x) || special(y) {
            if special(x) {
                special(v) && (v <= 0.0) == (x <= 0.0)
            } else {
                !special(v)
            }
        } else {
            let l = x + slope_l * t;
            let r = y - slope_r * (1.0 - t);
            (v - l).abs() <= (v - r).abs()
        }
    };
    // the bisection's state: the window (t, α_st at its ends) and the samples of each side
    struct Window {
        tl: f64,
        vl: f64,
        tr: f64,
        vr: f64,
        left: Vec<(f64, f64)>,
        right: Vec<(f64, f64)>,
    }
    let fresh = || Window {
        tl: 0.0,
        vl: x,
        tr: 1.0,
        vr: y,
        left: Vec::new(),
        right: Vec::new(),
    };
    let halve = |w: &mut Window, n: usize, at: &dyn Fn(f64) -> f64| {
        for _ in 0..n {
            let t = 0.5 * (w.tl + w.tr);
            let v = at(t);
            if on_left(t, v) {
                (w.tl, w.vl) = (t, v);
                w.left.push((t, v));
            } else {
                (w.tr, w.vr) = (t, v);
                w.right.push((t, v));
            }
        }
    };
    let mut w = fresh();
    halve(&mut w, FAST_HALVINGS, &at_fast);
    // the window's ends by the direct search: on the same sides (then with its values), or
    // the whole bisection again with it
    let mut agree = true;
    for (p, is_left) in [(w.left.last_mut(), true), (w.right.last_mut(), false)] {
        if let Some(p) = p {
            let v = at(p.0);
            agree &= on_left(p.0, v) == is_left;
            p.1 = v;
        }
    }
    if agree {
        w.vl = w.left.last().map_or(x, |p| p.1);
        w.vr = w.right.last().map_or(y, |p| p.1);
        halve(&mut w, HALVINGS - FAST_HALVINGS, &at);
    } else {
        w = fresh();
        halve(&mut w, HALVINGS, &at);
    }
    let Window {
        tl,
        vl,
        tr,
        vr,
        mut left,
        mut right,
    } = w;
    // fill a regular branch: its reference, direction, distance to the node next to the
    // break, how far beyond it the branch goes, and which side it is
    let fill = |samples: &mut Vec<(f64, f64)>, t_ref: f64, dir: f64, node: f64, beyond: f64, is_left: bool| {
        let q = 2f64.powf(0.25);
        for tau in fill_targets(node + beyond.clamp(0.0, FILL_TOP)) {
            // nodes of the branch at node, node + 1, ... count as samples
            let near_node = (0..=beyond.floor() as usize).any(|n| {
                let d = node + n as f64;
                d > tau / q && d < tau * q
            });
            let covered = near_node
                || samples.iter().any(|p| {
                    let d = dir * (p.0 - t_ref);
                    d > tau / q && d < tau * q
                });
            if !covered {
                let t = t_ref + dir * tau;
                let v = at_fast(t);
                if !special(v) && on_left(t, v) == is_left {
                    samples.push((t, v));
                }
            }
        }
    };
    if !special(x) {
        fill(&mut left, tr, -1.0, tr, reach.0, true);
    }
    if !special(y) {
        fill(&mut right, tl, 1.0, 1.0 - tl, reach.1, false);
    }
    Break {
        station,
        interval: m,
        t_left: tl,
        v_left: vl,
        t_right: tr,
        v_right: vr,
        left,
        right,
    }
}

/// The override of a station on interval `i`, given its node values `a` and its breaks
/// `brk` (sorted by interval, at most one per interval), if any break lies within the
/// cubic's stencil or next to it (intervals `base − 1 ..= base + 3`: the first interval of a
/// branch can be steep enough to spoil a cubic through its far node). Each part is a branch of the break it
/// borders ([`Part`], in z = ln of the distance to that break): in the break's own interval
/// one part on each side, elsewhere the branch of the nearest break in the stencil. Its
/// points: that break's samples of the branch, the nodes of the branch up to two beyond
/// the interval served (not across another break), and another break's samples of the
/// branch that lie farther than [`FAR`] from it.
pub fn override_for(a: &[f64], brk: &[Break], i: usize, base: usize) -> Option<Override> {
    let in_interval = |m: usize| brk.iter().find(|b| b.interval == m);
    let near = base.saturating_sub(1)..base + 4;
    if !near.clone().any(|m| in_interval(m).is_some()) {
        return None;
    }
    let nodes = a.len() as isize;
    let rel = |t: f64| t - i as f64;
    // the branch of break `b` on side `dir` (+1: right of it), as a part in interval i's
    // units; `until` is the last node it needs (one side of the interval served, plus two)
    let part_of = |b: &Break, dir: isize, until: isize| -> Part {
        let m = b.interval as f64;
        let (t_ref, samples) = if dir > 0 {
            (m + b.t_left, &b.right)
        } else {
            (m + b.t_right, &b.left)
        };
        let mut pts: Vec<(f64, f64)> = samples.iter().map(|&(t, v)| (rel(m + t), v)).collect();
        // the nodes of the branch, starting next to the break
        let mut k = if dir > 0 {
            b.interval as isize + 1
        } else {
            b.interval as isize
        };
        loop {
            pts.push((rel(k as f64), a[k as usize]));
            let next = k + dir;
            if next < 0 || next >= nodes || (dir > 0 && k >= until) || (dir < 0 && k <= until) {
                break;
            }
            let gap = if dir < 0 { next as usize } else { k as usize };
            if let Some(o) = in_interval(gap) {
                // another break ends the branch: its samples of this side far from it
                let (t_far, far) = if dir > 0 {
                    (o.t_left, &o.left)
                } else {
                    (o.t_right, &o.right)
                };
                pts.extend(
                    far.iter()
                        .filter(|p| (p.0 - t_far).abs() > FAR)
                        .map(|&(t, v)| (rel(gap as f64 + t), v)),
                );
                break;
            }
            k = next;
        }
        Part::new(rel(t_ref), dir as f64, &pts)
    };
    // the last nodes a part needs: two beyond the interval's ends
    let (il, ir) = ((i as isize - 2).max(0), (i as isize + 3).min(nodes - 1));
    if let Some(b) = in_interval(i) {
        return Some(Override {
            split: 0.5 * (b.t_left + b.t_right),
            left: part_of(b, -1, il),
            right: part_of(b, 1, ir),
        });
    }
    // the nearest break of the stencil, and on which side of it interval i lies
    let (b, dir) = near
        .filter(|&m| m != i)
        .filter_map(in_interval)
        .map(|b| {
            let at = b.interval as f64 + 0.5 * (b.t_left + b.t_right);
            let (d, dir) = if b.interval < i {
                (i as f64 - at, 1)
            } else {
                (at - (i + 1) as f64, -1)
            };
            (d, b, dir)
        })
        .min_by(|p, q| p.0.total_cmp(&q.0))
        .map(|(_, b, dir)| (b, dir))?;
    Some(Override {
        split: f64::INFINITY,
        left: part_of(b, dir, if dir > 0 { ir } else { il }),
        right: Part::default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn part_interpolates_a_power_of_the_distance_and_bounds_it() {
        // v = 1 + τ^p on points graded by √2 in τ: where z ≈ ln τ (τ ≪ LOG_SCALE) the error
        // is at most 6.8e-4 p⁴ τ^p (FILL_FLOOR's bound), farther out z ≈ τ/LOG_SCALE and the
        // points are h ≈ 0.41 τ apart in τ, a cubic's error for τ^p about 0.024 h⁴ |f⁗| ≤
        // 6.6e-4 τ^p. Measured worst (2026-12-15): 1.9e-4 τ (p = 1, τ = 0.006), 8e-5 τ^{1/2},
        // 3.5e-5 τ^{1/4}. A cubic in t through four of the points errs by percents of τ^p.
        for p in [0.25, 0.5, 1.0] {
            // points from τ = 2 down (the checked τ ≤ 0.8 away from the end stencils)
            let pts: Vec<(f64, f64)> = (-2..24)
                .map(|k| {
                    let tau = 2f64.powf(-0.5 * k as f64);
                    (0.2 + tau, 1.0 + tau.powf(p))
                })
                .collect();
            let part = Part::new(0.2, 1.0, &pts);
            for k in 1..400 {
                let t = 0.2 + k as f64 / 400.0 * 0.8;
                let exact = 1.0 + (t - 0.2).powf(p);
                let tol = 6.8e-4 * (t - 0.2).powf(p) + 1e-12;
                assert!(
                    (part.eval(t) - exact).abs() <= tol,
                    "p {p} t {t}: {} vs {exact}",
                    part.eval(t)
                );
            }
            // the bounds over a range hold the exact values and are tight to 1 %
            let (lo, hi) = part.range(0.3, 0.9);
            let (elo, ehi) = (1.0 + 0.1f64.powf(p), 1.0 + 0.7f64.powf(p));
            assert!(lo <= elo && hi >= ehi, "p {p}: [{lo}, {hi}] vs [{elo}, {ehi}]");
            assert!(elo - lo <= 1e-2 * (ehi - elo) && hi - ehi <= 1e-2 * (ehi - elo));
            // a left branch: τ = t_ref − t
            let mirrored: Vec<(f64, f64)> = pts.iter().map(|&(t, v)| (0.4 - t, v)).collect();
            let left = Part::new(0.2, -1.0, &mirrored);
            assert!((left.eval(0.2 - 0.3) - (1.0 + 0.3f64.powf(p))).abs() <= 6.8e-4 * 0.3f64.powf(p));
        }
        // one point: a constant; outside the points' range: the nearest end's value
        assert_eq!(
            Part::new(0.0, 1.0, &[(0.5, 0.25)]).eval(0.9).to_bits(),
            0.25f64.to_bits()
        );
    }

    #[test]
    fn range_contains_the_extrema_of_wiggly_branches() {
        // a branch with an interior extremum between points: the sampled bounds of the
        // interpolant hold its maximum found on a fine grid
        for k in 0..100 {
            let c = 0.1 + 0.008 * k as f64; // moves the maximum across the points
            let f = |t: f64| -((t - c) * (t - c)) + 0.3 * t;
            let pts: Vec<(f64, f64)> = (0..12).map(|m| 1.0 - 0.9f64.powi(m)).map(|t| (t, f(t))).collect();
            let part = Part::new(-0.05, 1.0, &pts);
            let (lo, hi) = part.range(0.0, 1.0);
            let fine = (0..=20000).map(|i| part.eval(i as f64 / 20000.0));
            let (flo, fhi) = fine.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
            assert!(lo <= flo && hi >= fhi, "c {c}: [{lo}, {hi}] vs [{flo}, {fhi}]");
        }
    }

    #[test]
    fn the_break_is_where_the_direct_search_jumps_whatever_the_fast_one_does() {
        // the direct search jumps at x = 5.3, the fast one (its values on the rising branch
        // 1e-12 off) at 5.3 + d:
        // inside the fast halvings' last window, next to it, farther away on either side,
        // not at all in the interval; the break must be the direct one's, to HALVINGS
        let jump = |x: f64, at: f64| if x < at { 0.0 } else { 0.07 + 0.05 * (x - at).powf(0.25) };
        let a: Vec<f64> = (0..10).map(|m| jump(m as f64, 5.3)).collect();
        let never = std::f64::consts::FRAC_PI_2;
        for d in [0.0, 1e-5, -1e-5, 1e-4, -3e-4, 0.01, -0.2, 0.69] {
            let (direct, fast) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
            let b = locate(
                0,
                &a,
                5,
                never,
                (2.0, 2.0),
                |t| {
                    direct.set(direct.get() + 1);
                    jump(5.0 + t, 5.3)
                },
                |t| {
                    fast.set(fast.get() + 1);
                    // (0, the stalled-at-zero state, exactly as the searches give it)
                    let v = jump(5.0 + t, 5.3 + d);
                    if v > 0.0 {
                        v + 1e-12
                    } else {
                        v
                    }
                },
            );
            assert!(
                b.t_left < 0.3 && b.t_right >= 0.3 && b.t_right - b.t_left < 2e-8,
                "d {d}: [{}, {}]",
                b.t_left,
                b.t_right
            );
            // every kept sample of the bisection's last window is the direct search's
            assert_eq!(b.v_left.to_bits(), 0f64.to_bits(), "d {d}");
            assert_eq!(b.v_right.to_bits(), jump(5.0 + b.t_right, 5.3).to_bits(), "d {d}");
            // the fast search made the first halvings (and the fills); where the two agree
            // near the break, most of the searches are the fast one's
            assert!(fast.get() >= FAST_HALVINGS, "d {d}: {} fast", fast.get());
            if d.abs() < 2e-5 {
                assert!(
                    direct.get() <= HALVINGS - FAST_HALVINGS + 2,
                    "d {d}: {} direct",
                    direct.get()
                );
            } else {
                assert!(direct.get() >= HALVINGS, "d {d}: {} direct", direct.get());
            }
        }
    }

    #[test]
    fn a_break_is_located_and_each_side_keeps_its_branch() {
        // α(x) = 0 below x = 5.3, then a jump and a steep power-law rise, 0.07 + 0.05 (x −
        // 5.3)^{1/4} (the shape measured on small chords at low speed), x in node units
        let f = |x: f64| {
            if x < 5.3 {
                0.0
            } else {
                0.07 + 0.05 * (x - 5.3).powf(0.25)
            }
        };
        let a: Vec<f64> = (0..10).map(|m| f(m as f64)).collect();
        let never = std::f64::consts::FRAC_PI_2;
        let found: Vec<usize> = (0..9).filter(|&m| suspect(&a, m, never)).collect();
        assert_eq!(found, vec![5]);
        let calls = std::cell::Cell::new(0);
        let search = |t: f64| {
            calls.set(calls.get() + 1);
            f(5.0 + t)
        };
        let b = locate(0, &a, 5, never, (2.0, 2.0), search, search);
        assert!(b.t_left < 0.3 && b.t_right >= 0.3 && b.t_right - b.t_left < 2e-8);
        // the bisection, the check of the fast part's two ends and the fills of the one
        // regular side (at most 17 targets)
        assert!(calls.get() <= HALVINGS + 2 + 17, "{} searches", calls.get());
        let brk = [b];
        // the stencil of interval i is intervals i − 1 ..= i + 1, an override covers one more
        // on each side. Error: on the 0 side none;
        // on the rising side the τ^{1/4} term is interpolated within 6.8e-4 of the rise (the
        // bound above), but just right of the break the nearest sample is the
        // bisection's (the bound was set with 14 halvings, 6e-5 off): within 1e-3 of the
        // break up to 0.05 · (1e-3)^{1/4} = 9e-3
        for i in 3..=7 {
            let base = i - 1;
            let o = override_for(&a, &brk, i, base).expect("the break is in the stencil");
            for k in 0..=200 {
                let t = k as f64 / 200.0;
                let x = i as f64 + t;
                let d = (x - 5.3).abs();
                // (outside 1e-3: Part's bound 6.8e-4 of the rise 0.05 d^{1/4})
                let tol = if d < 1e-3 { 1e-2 } else { 6.8e-4 * 0.05 * d.powf(0.25) };
                if d > 1e-4 {
                    assert!((o.eval(t) - f(x)).abs() < tol, "i {i} t {t}: {} vs {}", o.eval(t), f(x));
                }
            }
        }
        assert!(override_for(&a, &brk, 2, 1).is_none());
        assert!(override_for(&a, &brk, 8, 7).is_none());
    }
}
