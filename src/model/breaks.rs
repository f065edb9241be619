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
//! on each side from the nodes and the bisection samples of that side only ([`Override`]).

/// A polynomial through up to four points (t, v), t in table-interval units from the left
/// node of the interval it serves; evaluated in Lagrange form.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Part {
    n: usize,
    t: [f64; 4],
    v: [f64; 4],
}

impl Part {
    fn new(points: &[(f64, f64)]) -> Self {
        let mut p = Part::default();
        for &(t, v) in points.iter().take(4) {
            p.t[p.n] = t;
            p.v[p.n] = v;
            p.n += 1;
        }
        p
    }

    /// The polynomial at `t`.
    #[inline]
    pub fn eval(&self, t: f64) -> f64 {
        let mut s = 0.0;
        for i in 0..self.n {
            let mut l = 1.0;
            for k in 0..self.n {
                if k != i {
                    l *= (t - self.t[k]) / (self.t[i] - self.t[k]);
                }
            }
            s += l * self.v[i];
        }
        s
    }

    /// Bounds of the polynomial over [a, b]: 257 samples, widened by 1e-3 of their range.
    /// The margin covers what lies between samples: the polynomial has degree n ≤ 3, so by
    /// Markov's inequality |p''| ≤ n²(n² − 1)/3 · (2/w)² · R/2 = 48 R/w² over a width w
    /// where its range is R, and between samples h = w/256 apart it exceeds them by at most
    /// h²/8 · |p''| = 6R/65536 < 1e-4 R. (Build time only: not on the per-cycle path.)
    fn range(&self, a: f64, b: f64) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        let n = 256;
        for i in 0..=n {
            let v = self.eval(a + (b - a) * i as f64 / n as f64);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        let m = 1e-3 * (hi - lo) + 1e-10;
        (lo - m, hi + m)
    }
}

/// The interpolation of one station's α_st over one table interval: `left` below `split`,
/// `right` from it on (no split: `split` = +∞ and only `left` is used).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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

/// A located break of one station in table interval `interval`: the last sample on the
/// left branch (t_left, v_left) and the first on the right branch, t in interval units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Break {
    pub station: usize,
    pub interval: usize,
    pub t_left: f64,
    pub v_left: f64,
    pub t_right: f64,
    pub v_right: f64,
    /// One more sample of each branch inside the interval, halfway between the break and
    /// the node (a branch can start steeply, like the square root of the distance).
    pub mid_left: (f64, f64),
    pub mid_right: (f64, f64),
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

/// Locates the break of a station in interval `m` of its node values `a` by bisection
/// (`at(t)` = α_st at t ∈ [0, 1] of the interval, a fresh separation search): a sample is
/// on the left branch if it is closer to the continuation of the left nodes than to that of
/// the right ones (for a change from or to 0 or `never`: if it is in the same state as the
/// left node). 14 halvings: the break is known to 6e-5 of an interval. Then one more
/// sample on each side, halfway to the node.
pub fn locate(station: usize, a: &[f64], m: usize, never: f64, at: impl Fn(f64) -> f64) -> Break {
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
    let (mut tl, mut vl, mut tr, mut vr) = (0.0, x, 1.0, y);
    for _ in 0..14 {
        let t = 0.5 * (tl + tr);
        let v = at(t);
        if on_left(t, v) {
            (tl, vl) = (t, v);
        } else {
            (tr, vr) = (t, v);
        }
    }
    let (ml, mr) = (0.5 * tl, 0.5 * (tr + 1.0));
    Break {
        station,
        interval: m,
        t_left: tl,
        v_left: vl,
        t_right: tr,
        v_right: vr,
        mid_left: (ml, if tl > 0.0 { at(ml) } else { x }),
        mid_right: (mr, if tr < 1.0 { at(mr) } else { y }),
    }
}

/// The override of a station on interval `i`, given its node values `a` and its breaks
/// `brk` (sorted by interval, at most one per interval), if any break lies within the
/// cubic's stencil (intervals `base..base + 3`). Each side uses the nearest points of its
/// own branch: nodes not separated from it by a break and the bisection samples, at most
/// four, nearest first.
pub fn override_for(a: &[f64], brk: &[Break], i: usize, base: usize) -> Option<Override> {
    let in_interval = |m: usize| brk.iter().find(|b| b.interval == m);
    if !(base..base + 3).any(|m| in_interval(m).is_some()) {
        return None;
    }
    let nodes = a.len();
    // points of the branch reaching node `from` going left (dir < 0) or right (dir > 0)
    let branch = |from: usize, dir: isize, out: &mut Vec<(f64, f64)>| {
        let mut k = from as isize;
        loop {
            out.push((k as f64 - i as f64, a[k as usize]));
            let next = k + dir;
            if next < 0 || next as usize >= nodes || out.len() >= 4 {
                return;
            }
            let gap = if dir < 0 { next as usize } else { k as usize };
            if let Some(b) = in_interval(gap) {
                // the samples of the break on this side, then stop
                let (t, v, (tm, vm)) = if dir < 0 {
                    (b.t_right, b.v_right, b.mid_right)
                } else {
                    (b.t_left, b.v_left, b.mid_left)
                };
                out.push((gap as f64 + tm - i as f64, vm));
                out.push((gap as f64 + t - i as f64, v));
                return;
            }
            k = next;
        }
    };
    // the points for a part serving [lo, hi]: those inside, and the nearest one beyond each
    // end (a cubic stencil around the part), without repeats, at most four
    let pick = |pts: Vec<(f64, f64)>, lo: f64, hi: f64| -> Part {
        let mut inside: Vec<(f64, f64)> = Vec::new();
        let mut below: Option<(f64, f64)> = None;
        let mut above: Option<(f64, f64)> = None;
        for p in pts {
            if inside.iter().any(|k| (k.0 - p.0).abs() <= 1e-9) {
                continue;
            }
            if p.0 < lo - 1e-9 {
                if below.is_none_or(|b| p.0 > b.0) {
                    below = Some(p);
                }
            } else if p.0 > hi + 1e-9 {
                if above.is_none_or(|a| p.0 < a.0) {
                    above = Some(p);
                }
            } else {
                inside.push(p);
            }
        }
        inside.extend(below);
        inside.extend(above);
        let centre = 0.5 * (lo + hi);
        inside.sort_by(|p, q| (p.0 - centre).abs().total_cmp(&(q.0 - centre).abs()));
        inside.truncate(4);
        Part::new(&inside)
    };
    if let Some(b) = in_interval(i) {
        let mut l = vec![(b.t_left, b.v_left), b.mid_left];
        branch(i, -1, &mut l);
        let mut r = vec![(b.t_right, b.v_right), b.mid_right];
        branch(i + 1, 1, &mut r);
        Some(Override {
            split: 0.5 * (b.t_left + b.t_right),
            left: pick(l, 0.0, b.t_left),
            right: pick(r, b.t_right, 1.0),
        })
    } else {
        let mut pts = Vec::new();
        branch(i, -1, &mut pts);
        let mut r = Vec::new();
        branch(i + 1, 1, &mut r);
        pts.extend(r);
        Some(Override {
            split: f64::INFINITY,
            left: pick(pts, 0.0, 1.0),
            right: Part::default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn part_interpolates_its_points() {
        let p = Part::new(&[(0.0, 1.0), (1.0, 3.0), (2.0, 7.0)]);
        // v = t² + t + 1
        for t in [-0.5, 0.3, 1.7] {
            assert!((p.eval(t) - (t * t + t + 1.0)).abs() < 1e-12);
        }
        let (lo, hi) = p.range(0.0, 1.0);
        assert!(lo <= 1.0 && (3.0..3.01).contains(&hi));
    }

    #[test]
    fn range_contains_the_exact_extrema_of_wiggly_cubics() {
        // Chebyshev-like cubics with their extrema between samples: the exact range, from the
        // roots of p' and the ends, lies inside the sampled bounds for every shift
        for k in 0..200 {
            let c = 0.37 + 0.0013 * k as f64; // moves the extrema across the sample grid
            let pts: Vec<(f64, f64)> = [0.0, 0.4, 0.8, 1.2]
                .iter()
                .map(|&t| {
                    let x = 2.0 * (t - c * 0.5) - 0.2;
                    (t, 4.0 * x * x * x - 3.0 * x)
                })
                .collect();
            let p = Part::new(&pts);
            let (lo, hi) = p.range(0.0, 1.0);
            let mut exact = [p.eval(0.0), p.eval(1.0)].to_vec();
            // p(t) = 4x³ − 3x with x = 2t − c − 0.2: p' = 0 at x = ±1/2
            for x in [-0.5f64, 0.5] {
                let t = (x + c + 0.2) / 2.0;
                if (0.0..=1.0).contains(&t) {
                    exact.push(p.eval(t));
                }
            }
            let (elo, ehi) = exact
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
            assert!(
                lo <= elo && hi >= ehi,
                "c {c}: sampled [{lo}, {hi}] vs exact [{elo}, {ehi}]"
            );
            // and not absurdly wide: within 2e-3 of the range
            assert!(
                elo - lo <= 2e-3 * (ehi - elo) && hi - ehi <= 2e-3 * (ehi - elo),
                "c {c}"
            );
        }
    }

    #[test]
    fn a_break_is_located_and_each_side_keeps_its_branch() {
        // α(x) = 0 below x = 5.3 and 0.1 + 0.01 (x − 5.3) above (x in node units)
        let f = |x: f64| if x < 5.3 { 0.0 } else { 0.1 + 0.01 * (x - 5.3) };
        let a: Vec<f64> = (0..10).map(|m| f(m as f64)).collect();
        let never = std::f64::consts::FRAC_PI_2;
        let found: Vec<usize> = (0..9).filter(|&m| suspect(&a, m, never)).collect();
        assert_eq!(found, vec![5]);
        let b = locate(0, &a, 5, never, |t| f(5.0 + t));
        assert!(b.t_left < 0.3 && b.t_right >= 0.3 && b.t_right - b.t_left < 1e-4);
        let brk = [b];
        // the stencil of interval i is intervals i − 1 ..= i + 1
        for i in 4..=6 {
            let base = i - 1;
            let o = override_for(&a, &brk, i, base).expect("the break is in the stencil");
            for k in 0..=20 {
                let t = k as f64 / 20.0;
                let x = i as f64 + t;
                if (x - 5.3).abs() > 1e-4 {
                    assert!(
                        (o.eval(t) - f(x)).abs() < 1e-12,
                        "i {i} t {t}: {} vs {}",
                        o.eval(t),
                        f(x)
                    );
                }
            }
        }
        assert!(override_for(&a, &brk, 3, 2).is_none());
        assert!(override_for(&a, &brk, 7, 6).is_none());
    }
}
