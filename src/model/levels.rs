//! The levels α_onset and α_full of the per-cycle path across the jumps and steep stretches
//! of its curve in speed.
//!
//! The speed table's α_st of a station jumps where a break was located (breaks.rs: the
//! override switches branches at its `split`); the per-cycle curve, and with it the derived
//! angles, jump there too. Where the wing is partly stalled at α = 0 (small chords, low
//! speed) α_onset(U) is a sawtooth: it steps by a few hundredths of a degree each time one
//! more station leaves the stalled-at-α = 0 state, and between steps it follows the steep
//! τ^{1/4} rise of the branches next to the breaks. A cubic in ln U through the uniform
//! derived-angle sub-nodes across such a step missed it by up to the step (0.030° on the
//! rectangular tubercled hydrofoil at 0.061 m/s, 0.021° between the test's speeds).
//!
//! Here a sub-interval of the derived-angle grid is interpolated piecewise where its cubic
//! stencil crosses a switch of an override that changes a level, or where the third
//! difference of its sub-nodes exceeds [`SMOOTH`] (a kink or step of a level where it moves
//! to another cell's piece of the stall-fraction curve: 0.035° in α_onset at t/c 0.2975,
//! partly stalled at α = 0; checking the cubic against exact levels at two points per
//! sub-interval found the same and cost a third more build time). Knots: the sub-nodes,
//! every such switch (a knot with two values: the levels just left of `split`, left
//! branches, and at it, as the override evaluates `t ≥ split`), and, inside those
//! sub-intervals, points added by bisection where the interpolant misses the exact levels
//! of the per-cycle curve ([`lift::summarize`](super::lift::summarize)) by more than
//! [`TOL_ANGLE`] at the thirds of a gap (down to [`MIN_GAP`] of a sub-step: the steep
//! branch just after a break). Between two switches each level is interpolated by 4-point
//! Lagrange over the knots of that piece only, centred on the gap served and shifted
//! inwards at the piece's ends (fewer than four knots in a piece: all of them). At every
//! knot (the table nodes among them) and on both sides of every switch the interpolant
//! passes through the exact value. C_L,max is carried at the same knots (a third value: it
//! jumps with the levels where a station's α_st breaks, and between its jumps it rises or
//! falls with the branch: a sawtooth the candidates' cubic missed by up to 8e-4 at t/c 0.28);
//! the pieces and the bisection are decided by the levels (a C_L,max target for every gap
//! made the hydrofoil's build 1.6–1.8× slower: over its 2 s budget), so a switch that
//! moves only C_L,max still makes a piece, a kink of C_L,max alone does not; inside the
//! pieces, where C_L,max has a kink because the maximum moves to another local maximum, it
//! is bisected too, but only where it disagrees with the candidate maxima (step 3b of
//! [`Levels::new`]: a few exact values a build); α_CLmax keeps the candidate maxima of the
//! uniform grid and the tie segments (mod.rs): it is an argmax, which jumps between two
//! maxima wherever their C_L cross, and pieces between knots would blend the two.

use super::{NumericalFailure, SUB};

/// Values interpolated: α_onset, α_full (rad), C_L,max.
pub type Values = [f64; N];

/// Number of values per knot.
pub const N: usize = 3;

/// Knots closer than this (sub-steps) count as one point: a sub-node that close to a switch
/// is represented by the switch's value on its side.
const SAME: f64 = 1e-9;

/// Changes across a switch at most this are not a jump (a break of a station away from the
/// derived values; the piece's stencils would only be one-sided for nothing).
const NO_JUMP: f64 = 1e-12;

/// Target of the piecewise interpolation, rad (1e-3°: a tenth of the 0.01°, the
/// rest left to the table's own error against the direct computation).
pub const TOL_ANGLE: f64 = 1.75e-5;

/// Target of the piecewise C_L,max across a switch of the maximum (step 3b of
/// [`Levels::new`]): a tenth of the C_L tolerance.
pub const TOL_CL: f64 = 1e-5;

/// The smallest gap (sub-steps) the bisection splits: 2⁻⁸ of a sub-step, 5e-4 of a table
/// interval (about eight times the located breaks' own uncertainty).
pub const MIN_GAP: f64 = 1.0 / 256.0;

/// Whether `a` and `b` differ by more than `tol` in any of their first `n` values.
fn differ(a: &[f64], b: &[f64], tol: f64, n: usize) -> bool {
    (0..n).any(|c| (a[c] - b[c]).abs() > tol)
}

/// One knot: at sub-step position `x` (global), the values just left of it and at it (the
/// same for a sub-node or an added point); `split` is the override's switch position in its
/// table interval for a jump, NaN otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knot {
    pub x: f64,
    pub split: f64,
    pub left: Values,
    pub right: Values,
}

impl Knot {
    fn is_jump(&self) -> bool {
        !self.split.is_nan()
    }
}

/// One segment of a sub-interval: serves positions t < `end` in the table interval
/// (interval units), by Lagrange interpolation over `n` knots at `x` (sub-steps from the
/// sub-interval's start), values divided by their Lagrange denominators.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Segment {
    end: f64,
    n: u8,
    x: [f64; 4],
    v: [Values; 4],
}

impl Segment {
    /// From a stencil of (position relative to the sub-interval, value) knots.
    fn new(end: f64, st: &[(f64, Values)]) -> Self {
        let n = st.len();
        let mut seg = Segment {
            end,
            n: n as u8,
            x: [0.0; 4],
            v: [[0.0; N]; 4],
        };
        for i in 0..n {
            seg.x[i] = st[i].0;
            let den: f64 = (0..n).filter(|&q| q != i).map(|q| st[i].0 - st[q].0).product();
            for c in 0..N {
                seg.v[i][c] = st[i].1[c] / den;
            }
        }
        seg
    }

    #[inline]
    fn eval(&self, p: f64) -> Values {
        let n = self.n as usize;
        let mut out = [0.0; N];
        for i in 0..n {
            let mut w = 1.0;
            for k in 0..n {
                if k != i {
                    w *= p - self.x[k];
                }
            }
            for (o, v) in out.iter_mut().zip(&self.v[i]) {
                *o += w * v;
            }
        }
        out
    }
}

/// The stencil serving global position `x` (sub-steps; `right`: at a jump knot at x take
/// its right side, as the query does at t = split) from `knots` (sorted, distinct): the
/// knots of the piece between the switches around x, centred on the gap holding x.
fn stencil(knots: &[Knot], x: f64) -> Vec<(f64, Values)> {
    // the gap: knots[g] <= x < knots[g + 1] (a knot at x belongs to the gap it starts)
    let g = knots.partition_point(|k| k.x <= x + SAME).saturating_sub(1);
    let lo = (0..=g).rev().find(|&q| knots[q].is_jump()).unwrap_or(0);
    let hi = (g + 1..knots.len())
        .find(|&q| knots[q].is_jump())
        .unwrap_or(knots.len() - 1);
    let n = (hi - lo + 1).min(4);
    let b = g.saturating_sub(1).clamp(lo, hi + 1 - n);
    (b..b + n)
        .map(|q| {
            let k = &knots[q];
            // a jump knot at the piece's start gives its right value, at its end its left
            (k.x, if q == lo && k.is_jump() { k.right } else { k.left })
        })
        .collect()
}

/// Lagrange interpolation through `st` at `x`.
fn lagrange(st: &[(f64, Values)], x: f64) -> Values {
    let mut out = [0.0; N];
    for (i, (xi, vi)) in st.iter().enumerate() {
        let w: f64 = st
            .iter()
            .enumerate()
            .filter(|&(q, _)| q != i)
            .map(|(_, (xq, _))| (x - xq) / (xi - xq))
            .product();
        for c in 0..N {
            out[c] += w * vi[c];
        }
    }
    out
}

/// The piecewise levels: per sub-interval a range of `segments` (empty: the
/// uniform path).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Levels {
    piece: Vec<(u32, u32)>,
    segments: Vec<Segment>,
}

/// What [`Levels::new`] needs of the table at a global sub-step position (never asked
/// exactly at a switch): the exact values of the per-cycle curve (for a knot), and its
/// levels alone (cheaper: the bisection's checks, which look at the levels only).
pub trait Source: Sync {
    fn exact(&self, x: f64) -> Values;
    fn levels(&self, x: f64) -> [f64; 2] {
        let v = self.exact(x);
        [v[0], v[1]]
    }
    /// C_L,max of the uniform grid's candidate maxima at `x` (the query's path outside the
    /// pieces); NaN where there is none (then step 3b of [`Levels::new`] checks nothing).
    fn candidates_cl_max(&self, _x: f64) -> f64 {
        f64::NAN
    }
}

/// Largest third difference of a level over a sub-stencil (rad) for which its uniform cubic
/// is trusted: the cubic then departs from the chord through the middle nodes by at most
/// ~6 % of it (6e-7 rad), as SMOOTH_ANGLE of the candidate maxima (mod.rs). Larger: the
/// sub-interval is interpolated piecewise and bisected where it misses.
const SMOOTH: f64 = 1e-5;

/// A parallel map over 0..n (the table build's `par_map`).
pub type Map = dyn Fn(usize, &(dyn Fn(usize) -> Values + Sync)) -> Result<Vec<Values>, NumericalFailure>;

/// Rounds of bisection: MIN_GAP from a whole sub-step.
const ROUNDS: usize = 8;

/// Bisection of `gaps` (sub-step positions between neighbouring knots): in each round a gap
/// whose interpolant `misses` at either third gets a knot at its middle (the exact values)
/// and its two halves go to the next round; a gap that passed is not checked again; at most
/// [`ROUNDS`] rounds, down to [`MIN_GAP`].
fn bisect<S: Source>(
    knots: &mut Vec<Knot>,
    mut gaps: Vec<(f64, f64)>,
    src: &S,
    map: &Map,
    misses: &(dyn Fn(f64, &Values) -> bool + Sync),
) -> Result<(), NumericalFailure> {
    for _ in 0..ROUNDS {
        // only gaps wide enough to split
        gaps.retain(|g| g.1 - g.0 > 2.0 * MIN_GAP * (1.0 - 1e-9));
        if gaps.is_empty() {
            break;
        }
        let knots_now = &*knots;
        let gaps_now = &gaps;
        let err = map(2 * gaps.len(), &|q| {
            let (a, b) = gaps_now[q / 2];
            let x = a + (b - a) * (1 + q % 2) as f64 / 3.0;
            let f = lagrange(&stencil(knots_now, x), x);
            let mut flag = [0.0; N];
            flag[0] = if misses(x, &f) { 1.0 } else { 0.0 };
            flag
        })?;
        let failed: Vec<(f64, f64)> = gaps
            .iter()
            .enumerate()
            .filter(|&(q, _)| err[2 * q][0] > 0.0 || err[2 * q + 1][0] > 0.0)
            .map(|(_, &g)| g)
            .collect();
        if failed.is_empty() {
            break;
        }
        let vals = map(failed.len(), &|q| src.exact(0.5 * (failed[q].0 + failed[q].1)))?;
        knots.extend(failed.iter().zip(vals).map(|(&(a, b), v)| Knot {
            x: 0.5 * (a + b),
            split: f64::NAN,
            left: v,
            right: v,
        }));
        knots.sort_by(|a, b| a.x.total_cmp(&b.x));
        gaps = failed
            .iter()
            .flat_map(|&(a, b)| [(a, 0.5 * (a + b)), (0.5 * (a + b), b)])
            .collect();
    }
    Ok(())
}

impl Levels {
    /// The piecewise values on the sub-grid `sub` (values per sub-node) with the switches
    /// `jumps` (knots with `split` set; those that change nothing are dropped).
    /// `map` runs a closure over 0..n (in parallel in the table build).
    pub fn new<S: Source>(sub: &[Values], jumps: &[Knot], src: &S, map: &Map) -> Result<Self, NumericalFailure> {
        let ns = sub.len();
        let mut piece = vec![(0u32, 0u32); ns.saturating_sub(1)];
        if ns < 4 {
            return Ok(Levels {
                piece,
                segments: Vec::new(),
            });
        }
        let mut jumps: Vec<Knot> = jumps
            .iter()
            .copied()
            .filter(|j| differ(&j.left, &j.right, NO_JUMP, N))
            .collect();
        jumps.sort_by(|a, b| a.x.total_cmp(&b.x));
        jumps.dedup_by(|a, b| (a.x - b.x).abs() <= SAME);
        // 1. sub-intervals whose uniform stencil sb..sb + 3 crosses a switch, (sb, sb + 3]
        let mut flagged: Vec<bool> = (0..ns - 1)
            .map(|k| {
                let sb = k.saturating_sub(1).min(ns - 4);
                let i = jumps.partition_point(|j| j.x <= sb as f64);
                i < jumps.len() && jumps[i].x <= (sb + 3) as f64
            })
            .collect();
        // ... or whose stencil's third difference shows a kink or step of a level that is
        //    not at a switch (the level moving to another cell's piece of the stall-fraction
        //    curve): no summaries needed to find them
        for (k, f) in flagged.iter_mut().enumerate() {
            let sb = k.saturating_sub(1).min(ns - 4);
            let v = &sub[sb..sb + 4];
            *f |= (0..2).any(|c| (v[3][c] - 3.0 * v[2][c] + 3.0 * v[1][c] - v[0][c]).abs() > SMOOTH);
        }
        // 2. knots: sub-nodes (not within SAME of a switch) and switches
        let mut knots: Vec<Knot> = jumps.clone();
        for (s, v) in sub.iter().enumerate() {
            let sf = s as f64;
            let i = jumps.partition_point(|j| j.x < sf - SAME);
            if i < jumps.len() && (jumps[i].x - sf).abs() <= SAME {
                continue;
            }
            knots.push(Knot {
                x: sf,
                split: f64::NAN,
                left: *v,
                right: *v,
            });
        }
        knots.sort_by(|a, b| a.x.total_cmp(&b.x));
        // 3. bisection of the gaps inside flagged sub-intervals where the interpolant errs at
        //    the gap's thirds
        let in_flagged = |knots: &[Knot]| -> Vec<(f64, f64)> {
            knots
                .windows(2)
                .filter(|w| {
                    let k = (w[0].x + SAME).floor().max(0.0) as usize;
                    k < ns - 1 && flagged[k]
                })
                .map(|w| (w[0].x, w[1].x))
                .collect()
        };
        let gaps = in_flagged(&knots);
        bisect(&mut knots, gaps, src, map, &|x, f| {
            differ(&src.levels(x), f, TOL_ANGLE, 2)
        })?;
        // 3b. C_L,max where the maximum of C_L(α) moves from one local maximum to another: a
        //     kink of C_L,max(U) that the levels need not show, so step 3 may leave a wide
        //     gap across it (a thick small wing: 1.3e-4 off, 1/12 of a table interval past
        //     a node). The uniform grid's candidate maxima follow such a switch (the largest
        //     of their cubics), so where they and this interpolant disagree by more than
        //     TOL_CL at a gap's thirds the exact value decides, and the gaps it misses by more
        //     than TOL_CL are bisected as in step 3. Elsewhere the two agree and no exact
        //     value is computed.
        let gaps = in_flagged(&knots);
        bisect(&mut knots, gaps, src, map, &|x, f| {
            (f[2] - src.candidates_cl_max(x)).abs() > TOL_CL && (src.exact(x)[2] - f[2]).abs() > TOL_CL
        })?;
        // 4. the segments of the flagged sub-intervals
        let mut segments = Vec::new();
        for (k, slot) in piece.iter_mut().enumerate() {
            if !flagged[k] {
                continue;
            }
            let kf = k as f64;
            let start = segments.len() as u32;
            let inside = knots.iter().filter(|j| j.x > kf + SAME && j.x < kf + 1.0 - SAME);
            let mut starts = vec![kf];
            let mut ends = Vec::new();
            for j in inside {
                starts.push(j.x);
                // the switch's own position for a jump, else the knot's (continuous there)
                let i = (k / SUB) as f64;
                ends.push(if j.is_jump() { j.split } else { j.x / SUB as f64 - i });
            }
            ends.push(f64::INFINITY);
            for (a, end) in starts.into_iter().zip(ends) {
                let st: Vec<(f64, Values)> = stencil(&knots, a).into_iter().map(|(x, v)| (x - kf, v)).collect();
                segments.push(Segment::new(end, &st));
            }
            *slot = (start, segments.len() as u32);
        }
        Ok(Levels { piece, segments })
    }

    /// The values on sub-interval `k` at `p` sub-steps from its start, position `tt` in the
    /// table interval; None where the uniform path applies.
    #[inline]
    pub fn eval(&self, k: usize, p: f64, tt: f64) -> Option<Values> {
        let (a, b) = self.piece[k];
        if a == b {
            return None;
        }
        let segs = &self.segments[a as usize..b as usize];
        let s = segs.partition_point(|s| tt >= s.end).min(segs.len() - 1);
        Some(segs[s].eval(p))
    }

    /// Number of sub-intervals interpolated piecewise and their segments (diagnostics).
    pub fn piecewise(&self) -> (usize, usize) {
        (self.piece.iter().filter(|p| p.0 != p.1).count(), self.segments.len())
    }

    /// Whether a decoded structure fits `sub_nodes` sub-nodes: one range per sub-interval
    /// inside the segments, at most four knots per segment (so that [`Levels::eval`]
    /// cannot index out of bounds).
    pub fn check(&self, sub_nodes: usize) -> Result<(), &'static str> {
        if self.piece.len() != sub_nodes.saturating_sub(1) {
            return Err("level pieces length");
        }
        if self.segments.iter().any(|s| s.n == 0 || s.n > 4) {
            return Err("level segment knots");
        }
        if self
            .piece
            .iter()
            .any(|&(a, b)| a > b || b as usize > self.segments.len())
        {
            return Err("level segment ranges");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sawtooth with a steep start after each jump, as α_onset(U) of a partly stalled wing:
    /// f(x) = 1e-3 sin(x/10) + Σ_jumps (3e-4 + 2e-4 (x − x_j)^{1/4}) for x ≥ x_j, in the other
    /// the other value a scaled copy; the uniform path is the cubic on the sub-nodes.
    struct Saw {
        jumps: Vec<f64>,
    }

    impl Saw {
        fn f(&self, x: f64) -> Values {
            let mut v = 1e-3 * (x / 10.0).sin();
            for &j in &self.jumps {
                if x >= j {
                    v += 3e-4 + 2e-4 * (x - j).powf(0.25);
                }
            }
            [v, -2.0 * v, 0.5 * v]
        }
        fn left(&self, x: f64) -> Values {
            self.f(x - 1e-13)
        }
    }

    impl Source for Saw {
        fn exact(&self, x: f64) -> Values {
            self.f(x)
        }
    }

    impl Saw {
        /// The uniform cubic on the sub-nodes (what the query does outside the pieces).
        fn uniform(&self, x: f64) -> Values {
            let b = (x.floor() as usize).saturating_sub(1).min(20);
            let st: Vec<(f64, Values)> = (b..b + 4).map(|s| (s as f64, self.f(s as f64))).collect();
            lagrange(&st, x)
        }
    }

    fn serial(n: usize, f: &(dyn Fn(usize) -> Values + Sync)) -> Result<Vec<Values>, NumericalFailure> {
        Ok((0..n).map(f).collect())
    }

    #[test]
    fn a_steep_sawtooth_is_followed_across_its_jumps_and_exact_at_the_knots() {
        // jumps at 7.3 and 7.6 (two in one sub-interval) and 12.001 (next to a
        // sub-node), sub-steps of 1, 8 per table interval (split = x/8 − floor(x/8))
        let saw = Saw {
            jumps: vec![7.3, 7.6, 12.001],
        };
        let sub: Vec<Values> = (0..25).map(|s| saw.f(s as f64)).collect();
        let split_of = |x: f64| x / SUB as f64 - (x / SUB as f64).floor();
        let jumps: Vec<Knot> = saw
            .jumps
            .iter()
            .map(|&x| Knot {
                x,
                split: split_of(x),
                left: saw.left(x),
                right: saw.f(x),
            })
            .collect();
        let lv = Levels::new(&sub, &jumps, &saw, &serial).unwrap();
        assert!(lv.check(25).is_ok());
        let at = |x: f64| {
            let k = (x.floor() as usize).min(23);
            lv.eval(k, x - k as f64, x / SUB as f64 - (k / SUB) as f64)
        };
        // far from the jumps: the uniform path
        assert!(at(1.5).is_none() && at(20.5).is_none());
        // everywhere else within the targets: at 4001 points, and on both sides of each
        // jump; the uniform path alone errs by most of a step there
        let (mut worst, mut worst_uniform) = (0.0f64, 0.0f64);
        for q in 0..=4000 {
            let x = q as f64 * 24.0 / 4000.0;
            if saw.jumps.iter().any(|j| (x - j).abs() < 1e-6) {
                continue;
            }
            let e = saw.f(x);
            let v = at(x).unwrap_or_else(|| saw.uniform(x));
            worst = worst.max((0..N).map(|c| (v[c] - e[c]).abs()).fold(0.0, f64::max));
            worst_uniform = worst_uniform.max((saw.uniform(x)[0] - e[0]).abs());
        }
        assert!(worst <= 2.0 * TOL_ANGLE, "worst {worst}");
        assert!(
            worst_uniform > 1e-4,
            "the uniform cubic misses the jumps: {worst_uniform}"
        );
        for &x in &saw.jumps {
            let k = x.floor() as usize;
            let split = split_of(x);
            let r = lv.eval(k, x - k as f64, split).expect("piecewise");
            let l = lv
                .eval(k, x - k as f64, f64::from_bits(split.to_bits() - 1))
                .expect("piecewise");
            let (er, el) = (saw.f(x), saw.left(x));
            for c in 0..N {
                assert!(
                    (r[c] - er[c]).abs() <= 1e-12 && (l[c] - el[c]).abs() <= 1e-12,
                    "jump {x}: {l:?} {r:?}"
                );
            }
        }
        // exact at the sub-nodes (the table nodes among them), to rounding
        for s in 0..24 {
            if let Some(v) = at(s as f64) {
                assert!((v[0] - saw.f(s as f64)[0]).abs() <= 1e-15, "sub-node {s}");
            }
        }
        // a corrupt range is refused
        let mut bad = lv.clone();
        bad.segments.truncate(1);
        assert!(bad.check(25).is_err());
    }
}

#[cfg(test)]
mod kink_tests {
    use super::*;

    /// A level with a kink away from any switch, g(x) = 1e-3 sin(x/10) + 4e-4 |x − 15.4|
    /// (the level moving from one cell's piece of the stall-fraction curve to another's).
    struct Kink;

    impl Source for Kink {
        fn exact(&self, x: f64) -> Values {
            let v = 1e-3 * (x / 10.0).sin() + 4e-4 * (x - 15.4).abs();
            [v, 0.5 * v, 0.25 * v]
        }
    }

    #[test]
    fn a_kink_away_from_the_switches_is_found_by_the_third_difference_and_bisected() {
        let (lv, worst) = kink_worst(&Kink);
        // the cubic through a kink errs by about a quarter of the slope change times a
        // sub-step (2e-4 here); piecewise with bisection towards it within 2 TOL_ANGLE
        assert!(lv.piecewise().0 > 0 && lv.piecewise().0 <= 6, "{:?}", lv.piecewise());
        assert!(worst[0] <= 2.0 * TOL_ANGLE, "worst {}", worst[0]);
    }

    /// The levels of `src` on 33 sub-nodes (no switches) and their worst error per value over
    /// sub-intervals 14, 15 and 16 (those whose stencils hold [`Kink`]'s kink, all piecewise).
    fn kink_worst<S: Source>(src: &S) -> (Levels, Values) {
        let sub: Vec<Values> = (0..33).map(|s| src.exact(s as f64)).collect();
        let serial = |n: usize, f: &(dyn Fn(usize) -> Values + Sync)| -> Result<Vec<Values>, NumericalFailure> {
            Ok((0..n).map(f).collect())
        };
        let lv = Levels::new(&sub, &[], src, &serial).unwrap();
        let mut worst = [0.0f64; N];
        for q in 0..=1000 {
            let x = 14.0 + 2.999 * q as f64 / 1000.0;
            let k = x.floor() as usize;
            let v = lv.eval(k, x - k as f64, x / SUB as f64 - (k / SUB) as f64);
            let v = v.expect("the kink's sub-intervals are piecewise");
            for (w, (a, b)) in worst.iter_mut().zip(v.iter().zip(src.exact(x))) {
                *w = w.max((a - b).abs());
            }
        }
        (lv, worst)
    }

    /// The levels of [`Kink`] (so that sub-intervals 14–16 are piecewise) and C_L,max with a
    /// kink of its own at 16.6, where the maximum moves from one local maximum of C_L(α)
    /// to another: 0.9 + 1e-3 |x − 16.6|, the larger of two straight lines. `candidates`:
    /// whether the uniform grid's candidate maxima are offered (they follow such a switch
    /// exactly here: the larger of the two lines).
    struct SwitchOfMax {
        candidates: bool,
    }

    impl Source for SwitchOfMax {
        fn exact(&self, x: f64) -> Values {
            let v = Kink.exact(x);
            [v[0], v[1], 0.9 + 1e-3 * (x - 16.6).abs()]
        }
        fn candidates_cl_max(&self, x: f64) -> f64 {
            if self.candidates {
                self.exact(x)[2]
            } else {
                f64::NAN
            }
        }
    }

    #[test]
    fn a_switch_of_the_maximum_inside_a_piece_is_bisected_for_cl_max() {
        // the levels alone bisect towards their kink at 15.4 and leave C_L,max's kink at
        // 16.6 inside a gap of the piece, where the Lagrange interpolant misses it by about
        // a quarter of the slope change times the gap (~1e-4); with the candidates' C_L,max
        // offered, the gaps where it and the interpolant disagree are checked and bisected
        // (step 3b) and C_L,max stays within 2 TOL_CL
        let worst = |src: &SwitchOfMax| {
            let (_, w) = kink_worst(src);
            // the levels stay as good as without the C_L,max check
            assert!(
                w[0] <= 2.0 * TOL_ANGLE && w[1] <= 2.0 * TOL_ANGLE,
                "levels off by {w:?}"
            );
            w[2]
        };
        let without = worst(&SwitchOfMax { candidates: false });
        let with = worst(&SwitchOfMax { candidates: true });
        eprintln!("C_L,max across a switch of the maximum: {without:.2e} without the check, {with:.2e} with it");
        assert!(
            without > 5.0 * TOL_CL,
            "the levels' own bisection already resolves it: {without}"
        );
        assert!(
            with <= 2.0 * TOL_CL,
            "C_L,max off by {with} (without the check {without})"
        );
    }
}
