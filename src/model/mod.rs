//! The aerodynamic model of van Nierop, Alben & Brenner (PRL 100, 054502, 2008) as pinned
//! by `MODEL.md`: a pure library (no I/O, no ROS, no clock, no logging).
//!
//! Build a [`Model`] once per geometry ([`Model::new`]); then [`Model::evaluate`] answers a
//! (flow speed, angle of attack) query in about a microsecond, and [`Model::curve`] gives
//! the whole lift curve at one speed.

pub mod breaks;
pub mod cache;
pub mod cost;
pub mod error;
pub mod joukowski;
pub mod levels;
pub mod lift;
pub mod lifting_line;
pub mod params;
pub mod roots;
pub mod stall;
pub mod stratford;
pub mod wing;

pub use error::{check_query, GeometryError, NumericalFailure, QueryError, SolverFailure};
pub use params::{
    BumpMode, BumpSpacing, Bumps, CalibrationMode, ChordTable, Drag, Fluid, ModelParams, Mount, Numerics, Planform,
    Stall, Wing, MAX_WAVENUMBER, MIN_MODES_GENERAL, MIN_MODES_KINKED,
};
use std::sync::Arc;

/// Which downwash the sections see (MODEL.md §8, the paper's Fig. 3(b)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Downwash {
    /// The full lifting-line downwash, including the bumps' non-uniform part (default).
    #[default]
    Full,
    /// g = g_s(θ), the g of the same planform without bumps, at every station: the bumps'
    /// non-uniform part removed (Fig. 3(b), dashed; for the ellipse g_s is the constant
    /// g_smooth, spanwise-uniform).
    Uniform,
}

/// The flow speed's part of a per-cycle query ([`Model::at_speed`]), reusable for every
/// angle at that speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedPoint {
    flow_speed: f64,
    flags: Flags,
    /// The speed table's interpolation weights and the stall summary at this speed; none
    /// for a model built without a speed table (queries then go to the direct path).
    table: Option<TablePoint>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct TablePoint {
    base: usize,
    w: [f64; 4],
    i: usize,
    tt: f64,
    summary: StallSummary,
}

impl SpeedPoint {
    /// The flow speed it was made for, m/s.
    pub fn flow_speed(&self) -> f64 {
        self.flow_speed
    }
}

/// Conditions under which a result was computed but should be read with care (MODEL.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Flags {
    /// The speed was below `stall.speed_floor`: stall was evaluated at the floor.
    pub below_speed_floor: bool,
    /// |α| above 30°: outside what the model was built for.
    pub outside_angle_range: bool,
    /// The speed was above `numerics.max_speed`: stall was evaluated at that speed.
    pub above_max_speed: bool,
}

impl Flags {
    /// True when no flag is set.
    pub fn is_clear(&self) -> bool {
        !(self.below_speed_floor || self.outside_angle_range || self.above_max_speed)
    }
}

/// The derived angles of the lift curve at one speed (MODEL.md §6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallSummary {
    /// α_onset: where the stall fraction first reaches `stall.onset_fraction`, rad.
    pub alpha_onset: f64,
    /// α_CLmax: the angle of the largest C_L, rad.
    pub alpha_clmax: f64,
    /// The largest C_L.
    pub cl_max: f64,
    /// α_full: where the stall fraction reaches `stall.full_fraction`, rad.
    pub alpha_full: f64,
}

/// The answer to one (U, α) query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Flow speed U of the query, m/s.
    pub flow_speed: f64,
    /// Angle of attack α of the query, rad.
    pub angle_of_attack: f64,
    /// Lift L, N; sign of α: of the full span (both flippers) for a `free` mount, of the
    /// one fin for `wall`.
    pub lift: f64,
    /// C_L = L / (½ρU²A), A the planform area (of the same span as L).
    pub lift_coefficient: f64,
    /// Drag D (induced + profile, MODEL.md §10), N, ≥ 0; same span as L.
    pub drag: f64,
    /// C_D = D / (½ρU²A).
    pub drag_coefficient: f64,
    /// Root bending moment of one half-span M_root = ∫_0^s l(y) y dy, N·m; sign of α. The
    /// same number for both mounts (a `wall` fin is that half-span; see [`Mount::Wall`]).
    pub root_bending_moment: f64,
    /// Spanwise centre of pressure y_cp = M_root / L_half, m from the root (0 when L = 0).
    pub span_center_of_pressure: f64,
    /// Stalled planform area / A, 0…1.
    pub stall_fraction: f64,
    /// α_CLmax − |α|, rad.
    pub stall_margin: f64,
    /// α_onset − |α|, rad.
    pub onset_margin: f64,
    /// Local dC_L/dα at the operating point, 1/rad.
    pub lift_slope: f64,
    /// The derived angles at this speed.
    pub summary: StallSummary,
    /// The paper's validity number 4πη|α|s/(λ sin θ) at the root (θ = π/2), λ = 4s/k for
    /// `theta` spacing; for `span` spacing (choice, issue 8) 4πη|α|s/λ_b with the physical
    /// wavelength λ = λ_b.
    pub validity_number: f64,
    /// Read-with-care conditions.
    pub flags: Flags,
}

/// One point of a lift curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// α, rad.
    pub alpha: f64,
    /// C_L.
    pub lift_coefficient: f64,
    /// Stall fraction, 0…1.
    pub stall_fraction: f64,
    /// Lift, N (span as [`Prediction::lift`]).
    pub lift: f64,
    /// C_D.
    pub drag_coefficient: f64,
    /// Drag, N.
    pub drag: f64,
    /// Root bending moment of one half-span, N·m.
    pub root_bending_moment: f64,
    /// Spanwise centre of pressure, m from the root.
    pub span_center_of_pressure: f64,
    /// Stall margin α_CLmax − |α|, rad.
    pub stall_margin: f64,
    /// Onset margin α_onset − |α|, rad.
    pub onset_margin: f64,
}

/// A lift curve C_L(α), stall fraction(α) at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Flow speed, m/s.
    pub flow_speed: f64,
    /// The points, in the order of the angles asked for.
    pub points: Vec<CurvePoint>,
    /// Derived angles at this speed.
    pub summary: StallSummary,
    /// Flags of the speed (angle flags are per point and not kept here).
    pub flags: Flags,
}

/// Number of speed-table nodes per unit of ln U (the table is uniform in ln U between the
/// speed floor and `numerics.max_speed`): 7 per unit, 43 nodes for 0.05…20 m/s. With it
/// (and the breaks of breaks.rs) the per-cycle path meets 1e-4 / 0.01° against the direct
/// path over the whole range (tests/model_fast_path.rs); 4.5 per unit did not (1.3e-4).
pub const TABLE_NODES_PER_LN: f64 = 7.0;

/// Largest error of a station's α_st (rad) left to the cubic through the four table nodes of
/// an interval; where a fresh search at the interval's middle shows more, the interval is
/// refined (`refine_steep_stretches`). 1e-5 rad: 2e-5 in stall fraction at the root station
/// of a 24-station wing, a fifth of the issue's 1e-4 (a miss of 1.6e-4 rad there gave 3.3e-4).
pub const REFINE_TOL: f64 = 1e-5;

/// Station-intervals whose estimated cubic error exceeds this (rad) get the middle search:
/// the estimate (`CUBIC_ERROR_PER_D4` × the fourth difference of the nodes) was up to 6×
/// below the miss at the middle on the default flipper, so it is set that far below
/// [`REFINE_TOL`].
pub const REFINE_TRIGGER: f64 = REFINE_TOL / 6.0;

/// The cubic's interpolation error per unit fourth difference of the nodes at the
/// interval's middle: |t(t+1)(t−1)(t−2)|/4! at t = ½ = 9/16/24.
const CUBIC_ERROR_PER_D4: f64 = 9.0 / 16.0 / 24.0;

/// A built model: the geometry-only work done, ready for per-cycle queries.
///
/// Built by [`Model::new`]: the lifting line is solved, the stations and their exact
/// Joukowski sections are set up, and a table of per-station stall angles (and the derived
/// angles) is computed at speeds uniform in ln U from the speed floor to
/// `numerics.max_speed`. [`Model::evaluate`] interpolates that table (4-point Lagrange in
/// ln U; one-sided around the breaks of a station's α_st in speed located at build time,
/// see [`breaks`]; through three more samples where a fresh search at an interval's middle
/// shows that the interpolation misses α_st by more than [`REFINE_TOL`]) and sums the
/// stations: no separation search at query time.
/// [`Model::evaluate_direct`] does a fresh separation search at every station instead; the
/// two agree within 1e-4 in C_L and stall fraction and 0.01° in the derived angles.
#[derive(Debug, Clone)]
pub struct Model {
    params: ModelParams,
    downwash: Downwash,
    wing: wing::Stations,
    /// α_e of the smooth wing at α_cal.
    alpha_e_cal: f64,
    /// Fixed-speed mode: thresholds x_crit per station (speed-independent).
    fixed_x_crit: Option<Vec<f64>>,
    table: SpeedTable,
    validity_per_alpha: f64,
    /// Without a speed table: the direct computation's speed part at the last speed queried.
    memo: DirectMemo,
}

/// The speed part of a direct evaluation (the stations' stall cells and the derived angles)
/// at one stall speed, kept by a model without a speed table so that a run of queries at
/// the same speed (the node between two speed samples, while its table is being built)
/// does one separation search, not one per query. Keyed by the bits of the stall speed:
/// a hit gives exactly what a fresh search gives (the same function of the same number).
/// A clone starts empty.
#[derive(Default)]
struct DirectMemo(std::sync::Mutex<Option<(u64, DirectPart)>>);

/// The speed part of a direct evaluation: the stations' stall cells and the derived angles.
type DirectPart = Arc<(Vec<lift::Cell>, StallSummary)>;

impl Clone for DirectMemo {
    fn clone(&self) -> Self {
        DirectMemo::default()
    }
}

impl std::fmt::Debug for DirectMemo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("DirectMemo")
    }
}

impl DirectMemo {
    fn get(&self, u: f64) -> Option<DirectPart> {
        let held = self.0.lock().unwrap_or_else(|e| e.into_inner());
        held.as_ref().filter(|(k, _)| *k == u.to_bits()).map(|(_, p)| p.clone())
    }

    fn put(&self, u: f64, part: DirectPart) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = Some((u.to_bits(), part));
    }
}

/// The message of a caught panic.
fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

thread_local! {
    /// The most worker threads a build on this thread may use (0 = no cap).
    static WORKER_CAP: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Runs `f` (typically a model build) on the calling thread with at most `max` worker
/// threads (at least 1) for the build's parallel parts, instead of one per core. The node's
/// runtime rebuilds leave a core to the prediction path this way. Results do not depend on
/// the worker count (every item is computed by the same function; only the split changes).
/// The previous cap comes back when `f` returns or unwinds.
pub fn with_build_workers<R>(max: usize, f: impl FnOnce() -> R) -> R {
    struct Restore(usize);
    impl Drop for Restore {
        fn drop(&mut self) {
            WORKER_CAP.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(WORKER_CAP.with(|c| c.replace(max.max(1))));
    f()
}

/// `f(0..min_parallel)` serially below `min_parallel` items or on one core, else on all
/// cores (plain scoped threads, interleaved so that costly items spread; no I/O), or on as
/// many as [`with_build_workers`] allows. A panicking `f` (serial or in a worker) is an
/// error with its message, never a hole.
fn par_map_from<T: Send, F: Fn(usize) -> T + Sync>(
    n: usize,
    min_parallel: usize,
    f: F,
) -> Result<Vec<T>, NumericalFailure> {
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let cap = WORKER_CAP.with(|c| c.get());
    let threads = if cap == 0 { cores } else { cores.min(cap) }.clamp(1, 8);
    let run = |t: usize, step: usize| (t..n).step_by(step).map(&f).collect::<Vec<_>>();
    if threads == 1 || n < min_parallel.max(2) {
        return std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(0, 1)))
            .map_err(|p| NumericalFailure::Panicked(panic_message(p)));
    }
    let mut parts = Vec::with_capacity(threads);
    let mut panicked = None;
    std::thread::scope(|scope| {
        let run = &run;
        let handles: Vec<_> = (0..threads).map(|t| scope.spawn(move || run(t, threads))).collect();
        for h in handles {
            match h.join() {
                Ok(v) => parts.push(v),
                Err(p) => {
                    panicked.get_or_insert_with(|| panic_message(p));
                }
            }
        }
    });
    if let Some(m) = panicked {
        return Err(NumericalFailure::Panicked(m));
    }
    // worker t holds items t, t + threads, ...: interleave them back
    let mut iters: Vec<_> = parts.into_iter().map(|v| v.into_iter()).collect();
    Ok((0..n)
        .map(|i| iters[i % threads].next().expect("interleaved part"))
        .collect())
}

/// `f(0..n)` on all cores; see [`par_map_from`].
fn par_map<T: Send, F: Fn(usize) -> T + Sync>(n: usize, f: F) -> Result<Vec<T>, NumericalFailure> {
    par_map_from(n, 2, f)
}

#[cfg(test)]
mod par_map_tests {
    use super::*;

    #[test]
    fn par_map_keeps_the_order_and_turns_a_worker_panic_into_an_error() {
        assert_eq!(
            par_map(1001, |i| i * 3).unwrap(),
            (0..1001).map(|i| i * 3).collect::<Vec<_>>()
        );
        assert_eq!(par_map(0, |i| i).unwrap(), Vec::<usize>::new());
        for n in [1, 1000] {
            // n = 1 runs serially, 1000 on the workers (if there are two cores or more)
            let r = par_map(n, |i| if i == n / 2 { panic!("worker boom at {i}") } else { i });
            assert_eq!(r, Err(NumericalFailure::Panicked(format!("worker boom at {}", n / 2))));
        }
    }

    #[test]
    fn a_worker_cap_limits_the_threads_and_changes_no_bit_of_the_table() {
        let ids = |n| {
            let seen = std::sync::Mutex::new(std::collections::HashSet::new());
            par_map(n, |_| {
                seen.lock().unwrap().insert(std::thread::current().id());
                std::thread::sleep(std::time::Duration::from_millis(1));
            })
            .unwrap();
            seen.into_inner().unwrap()
        };
        let caller = std::thread::current().id();
        // capped at 1: every item on the calling thread, none on a worker
        let one = with_build_workers(1, || ids(64));
        assert_eq!(one.into_iter().collect::<Vec<_>>(), vec![caller]);
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        if cores >= 2 {
            // uncapped (and the cap restored after the call): one worker per core, up to 8
            assert_eq!(ids(64).len(), cores.min(8));
        }
        // the same geometry built with one worker and with all: the same table, bit for bit
        let p = ModelParams::smooth();
        let key = [7u8; 32];
        let all = Model::new(&p).unwrap().table_image(&key).unwrap();
        let single = with_build_workers(1, || Model::new(&p))
            .unwrap()
            .table_image(&key)
            .unwrap();
        assert!(all == single, "tables differ with the worker count");
    }

    #[test]
    fn a_bin_summed_in_two_passes_gives_the_bits_of_one_pass() {
        let m = Model::new(&ModelParams::default().with_bumps(0.1, 36)).unwrap();
        let (mut n, mut partial) = (0, 0);
        for iu in 0..40 {
            let s = m.at_speed(0.3 + 0.2 * iu as f64).unwrap();
            for ia in -60..=60 {
                let a = (ia as f64 * 0.5).to_radians();
                let two = m.evaluate_at_split(&s, a, MEMBERS_SPLIT).unwrap();
                let one = m.evaluate_at_split(&s, a, 0).unwrap();
                for (x, y) in [
                    (two.lift, one.lift),
                    (two.drag, one.drag),
                    (two.stall_fraction, one.stall_fraction),
                    (two.lift_slope, one.lift_slope),
                    (two.root_bending_moment, one.root_bending_moment),
                    (two.span_center_of_pressure, one.span_center_of_pressure),
                ] {
                    assert_eq!(x.to_bits(), y.to_bits(), "U {} alpha {a}", s.flow_speed());
                }
                n += 1;
                partial += usize::from(two.stall_fraction > 0.0 && two.stall_fraction < 1.0);
            }
        }
        // the comparison covered partly stalled wings, where the passes differ in their work
        assert!(partial > n / 4, "{partial} of {n} partly stalled");
    }

    #[test]
    fn the_worker_cap_is_restored_when_the_build_panics() {
        let before = WORKER_CAP.with(|c| c.get());
        let r = std::panic::catch_unwind(|| with_build_workers(1, || panic!("build")));
        assert!(r.is_err());
        assert_eq!(
            WORKER_CAP.with(|c| c.get()),
            before,
            "a panic left the cap on the thread"
        );
        assert_eq!(with_build_workers(3, || WORKER_CAP.with(|c| c.get())), 3);
        assert_eq!(WORKER_CAP.with(|c| c.get()), before);
    }

    #[test]
    fn a_failing_or_panicking_station_is_an_error_of_the_lowest_station() {
        let mut p = ModelParams::smooth();
        p.numerics.stations = 128;
        let m = Model::without_speed_table(&p, Downwash::Full).unwrap();
        let n = m.wing.stations.len();
        assert!(n >= 64, "{n} stations: the parallel path needs 64");
        let r = m.map_stations(|j, _| if j == 40 { panic!("station {j}") } else { Ok(j as f64) });
        let g: GeometryError = r.unwrap_err().into();
        assert_eq!(
            g,
            GeometryError::WorkerPanicked {
                message: "station 40".into()
            }
        );
        let fail = |j: usize| SolverFailure {
            station: j,
            flow_speed: 2.0,
            cause: roots::RootError::NotConverged {
                x: 0.1,
                residual: 1e-3,
                iterations: 200,
                bracket: 1e-4,
            },
        };
        // stations 7, 17, 27, ... fail; on two workers 7 and 17 are on different ones
        let r = m.map_stations(|j, _| if j % 10 == 7 { Err(fail(j)) } else { Ok(0.0) });
        let g: GeometryError = r.unwrap_err().into();
        assert_eq!(g, GeometryError::Solver(fail(7)));
        let text = g.to_string();
        assert!(
            text.contains("station 7") && text.contains("200 iterations") && text.contains("1e-3"),
            "{text}"
        );
        let q: QueryError = NumericalFailure::Solver(fail(3)).into();
        assert_eq!(q, QueryError::Solver(fail(3)));
    }
}

/// ⌊x⌋ clamped into [lo, hi] with lo ≥ 0, by the truncating cast (one instruction where
/// `floor` is a libm call on the baseline x86-64 target): it differs from ⌊x⌋ only for
/// x < 0, which the clamp maps to `lo` either way (NaN to `lo` too, as `floor` would).
#[inline(always)]
fn floor_into(x: f64, lo: isize, hi: isize) -> usize {
    debug_assert!(lo >= 0);
    (x as isize).clamp(lo, hi) as usize
}

/// The first node of the 4-point stencil serving interval `i` of a grid of `nodes` nodes
/// (centred on it, shifted inwards at the ends).
#[inline]
fn stencil_base(i: usize, nodes: usize) -> usize {
    i.saturating_sub(1).min(nodes - 4)
}

/// Stencil start and 4-point Lagrange weights at fractional node position `x` on a uniform
/// grid of `nodes` nodes (the stencil is shifted inwards at the ends).
#[inline]
fn lagrange4(x: f64, nodes: usize) -> (usize, [f64; 4]) {
    let base = stencil_base(floor_into(x, 0, nodes as isize - 2), nodes);
    (base, lagrange4_weights(x - base as f64))
}

/// The 4-point Lagrange weights at position `t` of a stencil whose nodes sit at 0, 1, 2, 3.
#[inline(always)]
fn lagrange4_weights(t: f64) -> [f64; 4] {
    let w0 = -(t - 1.0) * (t - 2.0) * (t - 3.0) / 6.0;
    let w1 = t * (t - 2.0) * (t - 3.0) / 2.0;
    let w2 = -t * (t - 1.0) * (t - 3.0) / 2.0;
    let w3 = t * (t - 1.0) * (t - 2.0) / 6.0;
    [w0, w1, w2, w3]
}

/// Over the weight sets `ws` of a stencil's positions: which nodes get a positive weight
/// somewhere, and the largest total negative weight, widened (× 1.02 + 1e-3) for the
/// positions between the samples. What bounds an interpolated value through the nodes'
/// values (the station bounds and the packed candidates' ranges).
fn sign_reach(ws: impl Iterator<Item = [f64; 4]>) -> ([bool; 4], f64) {
    let mut pos = [false; 4];
    let mut neg = 0.0f64;
    for w in ws {
        for (p, &x) in pos.iter_mut().zip(&w) {
            *p |= x > 0.0;
        }
        neg = neg.max(-w.iter().filter(|&&x| x < 0.0).sum::<f64>());
    }
    (pos, neg * 1.02 + 1e-3)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SpeedTableChoice {
    Build,
    Skip,
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct SpeedTable {
    ln_lo: f64,
    step: f64,
    nodes: usize,
    /// Cells (stall angles of each station and its neighbours) per station per node: index j * nodes + m.
    edges: Vec<lift::Cell>,
    /// Per interval and station (index i * n_st + j): bounds (lo, hi) of the
    /// interpolated cell's range over that interval. |α| ≤ lo: the station is attached,
    /// |α| ≥ hi: stalled, without interpolating.
    bounds: Vec<(f64, f64)>,
    /// Per interval and |α| bin (index i * BINS + b): the sums of the stations that
    /// are attached or stalled over the whole bin, and the range of `members` holding the
    /// others, which the query sums one by one: station indices, with the [`NEAR_BREAK`] bit
    /// set where the station needs [`SpeedTable::cell`] rather than the cubics alone.
    bins: Vec<Bin>,
    members: Vec<u16>,
    /// The derived angles on a grid SUB times finer in ln U, computed at build time from the
    /// interpolated stall angles (the per-cycle path's own curves): α_onset, α_full per
    /// sub-node, and the candidate maxima of C_L: every point of the curve within NEAR_MAX
    /// of its maximum at some sub-node, identified by its breakpoints so that it can be
    /// followed in speed, with its (α, C_L) at every sub-node (index c * sub_nodes + s).
    /// The query takes the largest interpolated C_L among the candidates of its sub-stencil,
    /// so a switch of the maximum from one local maximum to another is followed, not smeared;
    /// where that pick is wrong (maxima within the candidates' C_L error of each other), the
    /// tie segments below hold the per-cycle curve's own α_CLmax.
    sub_nodes: usize,
    sub_levels: Vec<(f64, f64)>,
    sub_candidates: Vec<(f64, f64)>,
    sub_stencil_candidates: Vec<Vec<u32>>,
    n_candidates: usize,
    /// Per sub-interval k the stretches where α_CLmax is the per-cycle curve's own
    /// (`ties[tie_index[k]..tie_index[k + 1]]`, [`TieSegment`]).
    tie_index: Vec<u32>,
    ties: Vec<TieSegment>,
    /// The query's copy of the two fields above: each sub-stencil's candidates with their
    /// four (α, C_L) values side by side (`packed[packed_start[sb]..packed_start[sb + 1]]`),
    /// so that the query reads one short run of memory instead of one scattered row per
    /// candidate. Derived ([`SpeedTable::pack_candidates`]), not stored in the cache file.
    #[serde(skip)]
    packed: Vec<PackedCandidate>,
    #[serde(skip)]
    packed_start: Vec<u32>,
    /// α_onset and α_full piecewise across the jumps of the per-cycle curve where a
    /// sub-interval's cubic stencil crosses one (levels.rs).
    levels: levels::Levels,
    /// Stations whose α_st breaks in speed near an interval (breaks.rs): per interval and
    /// station (index i * n_st + j) an index into `overrides`, or u32::MAX for the cubic.
    n_st: usize,
    over_index: Vec<u32>,
    overrides: Vec<breaks::Override>,
    /// Number of located breaks (diagnostics).
    n_breaks: usize,
    /// Number of the overrides that refine a steep smooth stretch (no break; diagnostics).
    n_refined: usize,
}

/// One candidate maximum of a sub-stencil as the query reads it: C_L and α at the stencil's
/// four sub-nodes, and whether it is interpolated linearly ([`LINEAR`]).
#[derive(Debug, Clone, Copy, Default)]
struct PackedCandidate {
    cl: [f64; 4],
    alpha: [f64; 4],
    linear: bool,
}

/// Which weights the query can give the four sub-nodes of sub-stencil `sb` (of `n`): for the
/// cubic, the nodes of positive weight somewhere and the largest total negative weight
/// (sampled at 65 points per sub-interval served, with a margin, as the station bounds); for
/// linear interpolation the nodes it can use. Stencil `sb` serves the sub-interval `sb + 1`,
/// the first one also sub-interval 0 and the last one also the last.
fn stencil_reach(sb: usize, n: usize) -> ([bool; 4], f64, std::ops::RangeInclusive<usize>) {
    let (from, to) = match (sb == 0, sb + 1 == n) {
        (true, true) => (0.0, 3.0),
        (true, false) => (0.0, 2.0),
        (false, true) => (1.0, 3.0),
        (false, false) => (1.0, 2.0),
    };
    let steps = (65.0 * (to - from)) as usize;
    let (pos, neg) = sign_reach((0..=steps).map(|q| lagrange4_weights(from + (to - from) * q as f64 / steps as f64)));
    (pos, neg, from as usize..=to as usize)
}

/// The range of a candidate's interpolated C_L over the positions its stencil serves
/// (`reach` from [`stencil_reach`]): a convex combination of the nodes the linear weights
/// use, or for the cubic [min_P − N (max − min_P), max_P + N (max_P − min)] with P the
/// nodes of positive weight and N the largest total negative weight (as the station bounds).
fn candidate_range(p: &PackedCandidate, reach: &([bool; 4], f64, std::ops::RangeInclusive<usize>)) -> (f64, f64) {
    let (pos, neg, linear_nodes) = reach;
    let v = &p.cl;
    if p.linear {
        return linear_nodes
            .clone()
            .fold((f64::MAX, f64::MIN), |(a, b), k| (a.min(v[k]), b.max(v[k])));
    }
    let (mn, mx) = v.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let (mut mn_p, mut mx_p) = (f64::MAX, f64::MIN);
    for k in (0..4).filter(|&k| pos[k]) {
        mn_p = mn_p.min(v[k]);
        mx_p = mx_p.max(v[k]);
    }
    (mn_p - neg * (mx - mn_p), mx_p + neg * (mx_p - mn))
}

/// Sub-intervals of the derived-angle grid per speed-table interval.
const SUB: usize = 8;

/// How far beyond the candidates' interpolated α the per-cycle curve's maximum is searched
/// ([`Model::clmax_window`]), rad (0.01°: ten times the candidates' α error).
const TIE_MARGIN: f64 = 0.01 * std::f64::consts::PI / 180.0;

/// Where the candidates' pick of α_CLmax differs from the per-cycle curve's own by more than
/// this (rad, 0.003°: three times the candidates' α error, a third of the issue's 0.01°),
/// the table stores the per-cycle curve's α_CLmax instead ([`TieSegment`]).
const TIE_DELTA: f64 = 0.003 * std::f64::consts::PI / 180.0;

/// The per-cycle curve's α_CLmax is checked against the candidates' pick at this many
/// evenly spaced points of every sub-interval (and at both sides of every jump of the pick).
const TIE_SAMPLES: usize = 8;

/// Where the pick and the curve part, the boundary is bisected down to this (sub-steps:
/// 1.8e-6 in ln U).
const TIE_BISECT: f64 = 1e-4;

/// A stretch of a sub-interval, local positions [x0, x1) of it, where the candidates'
/// pick of α_CLmax is wrong (two or more maxima of C_L within the candidates' C_L error of
/// each other: they cross in speed a little away from where the interpolated candidates
/// cross): α_CLmax there is the per-cycle curve's own, linear between knots (x, α) taken
/// exactly at build time (two knots at the same x where it jumps: the right one holds).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct TieSegment {
    x0: f64,
    x1: f64,
    knots: Vec<(f64, f64)>,
}

impl TieSegment {
    fn eval(&self, x: f64) -> f64 {
        let k = &self.knots;
        let r = k.partition_point(|p| p.0 <= x).clamp(1, k.len().max(1));
        if k.len() == 1 || r == k.len() {
            return k[r - 1].1;
        }
        let ((xa, a), (xb, b)) = (k[r - 1], k[r]);
        if xb <= xa {
            return b;
        }
        a + (b - a) * ((x - xa) / (xb - xa)).clamp(0.0, 1.0)
    }
}

/// Flag in a sub-stencil candidate entry: interpolate this candidate linearly.
const LINEAR: u32 = 1 << 31;

/// Flag in a bin member entry: the station or a neighbour has an override on this interval
/// (station counts are at most 20 000, below this bit).
const NEAR_BREAK: u16 = 1 << 15;

/// Bins with at most this many members are summed in two passes (`evaluate_at`); larger
/// ones (rare: wide cells at low speed) in one.
const MEMBERS_SPLIT: usize = 64;
const ATTACHED: u8 = 0;
const PARTIAL: u8 = 1;
const STALLED: u8 = 2;

/// A bin member at |α| = `a` with its bounds `(lo, hi)` in the speed interval: attached at
/// or below `lo`, stalled at or above `hi`, partly stalled between.
#[inline(always)]
fn member_kind(a: f64, (lo, hi): (f64, f64)) -> u8 {
    u8::from(a > lo) * (1 + u8::from(a >= hi))
}
/// Largest third difference over a sub-stencil of a candidate's α (rad) and C_L for which
/// its cubic interpolation is trusted: the cubic then departs from the chord through the
/// middle nodes by at most ~6 % of these (6e-7 rad, 6e-7). A candidate whose identity
/// stands for another point at the far end of its window shows it in α (jumps of 1e-4 rad
/// and more). SMOOTH_CL was 1e-6: then smooth candidates of a curved C_L(U) (third
/// difference 4e-6 near maximum lift of the rectangular hydrofoil at 2.6 m/s) went linear,
/// whose chord error Δ²/8 ≈ 4e-6 exceeded the near-tie of a dozen maxima within 5e-6 and
/// picked a maximum 0.0117° from the direct one (now 1e-3°).
const SMOOTH_ANGLE: f64 = 1e-5;
const SMOOTH_CL: f64 = 1e-5;

/// Width of the |α| bins of the per-cycle query, rad (0.25°).
const BIN_WIDTH: f64 = 0.25 * std::f64::consts::PI / 180.0;
/// Bins covering 0 ≤ |α| < 90°.
const BINS: usize = 361;

#[derive(Debug, Clone, Copy, Default, serde::Serialize, serde::Deserialize)]
struct Bin {
    /// Σ attached-state weights (lift, drag, moment) of the stations attached over the
    /// whole bin.
    on: wing::Weights,
    /// Σ stalled-state weights (and areas) of the stations stalled over the whole bin.
    off: wing::Weights,
    start: u32,
    end: u32,
}

impl SpeedTable {
    /// The fractional node position of speed `u`: (ln u − ln u_0) / step.
    #[inline]
    fn pos(&self, u: f64) -> f64 {
        (u.ln() - self.ln_lo) / self.step
    }

    /// The table interval holding node position `x` and the position in it, 0…1.
    #[inline]
    fn interval(&self, x: f64) -> (usize, f64) {
        let i = floor_into(x, 0, self.nodes as isize - 2);
        (i, x - i as f64)
    }

    /// The override of station `j` on interval `i`, if it has one.
    #[inline]
    fn override_of(&self, i: usize, j: usize) -> Option<&breaks::Override> {
        match self.over_index[i * self.n_st + j] {
            u32::MAX => None,
            k => Some(&self.overrides[k as usize]),
        }
    }

    /// The cell of station `j` from the cubics alone: [`SpeedTable::cell`] where neither the
    /// station nor its neighbours have an override on the interval (the per-cycle query
    /// knows this from the member's [`NEAR_BREAK`] bit and skips the three override loads).
    #[inline]
    fn cell_cubic(&self, j: usize, base: usize, w: &[f64; 4]) -> lift::Cell {
        let row = &self.edges[j * self.nodes + base..j * self.nodes + base + 4];
        let mix = |f: fn(&lift::Cell) -> f64| {
            // stall angles are >= 0: a cubic overshoot below 0 would stall a section at α = 0
            (w[0] * f(&row[0]) + w[1] * f(&row[1]) + w[2] * f(&row[2]) + w[3] * f(&row[3])).max(0.0)
        };
        lift::Cell {
            alpha_st: mix(|x| x.alpha_st),
            left: mix(|x| x.left),
            right: mix(|x| x.right),
        }
    }

    /// The cell of bin member `m` (a station index with the [`NEAR_BREAK`] bit): from the
    /// cubics inline, through [`Self::cell`] (kept out of line) near a break. Inlined into
    /// the per-cycle loop: as a call, the loop's body was long enough (six registers saved
    /// and restored per member) that the loads of successive members' rows, which miss the
    /// cache, overlapped less.
    #[inline(always)]
    fn member_cell(&self, m: u16, base: usize, w: &[f64; 4], i: usize, t: f64) -> lift::Cell {
        let j = (m & !NEAR_BREAK) as usize;
        if m & NEAR_BREAK == 0 {
            self.cell_cubic(j, base, w)
        } else {
            self.cell_near_break(j, base, w, i, t)
        }
    }

    /// [`Self::cell`], not inlined: the rare path of [`Self::member_cell`].
    #[inline(never)]
    fn cell_near_break(&self, j: usize, base: usize, w: &[f64; 4], i: usize, t: f64) -> lift::Cell {
        self.cell(j, base, w, i, t)
    }

    /// The interpolated cell of station `j` at speed `u` (stencil `base`, weights `w`,
    /// interval `i`, position `t`): the cubic in ln U, or a station's override where its
    /// α_st breaks nearby.
    #[inline]
    fn cell(&self, j: usize, base: usize, w: &[f64; 4], i: usize, t: f64) -> lift::Cell {
        let mut c = self.cell_cubic(j, base, w);
        let jl = if j > 0 { j - 1 } else { j };
        let jr = if j + 1 < self.n_st { j + 1 } else { j };
        for (js, field) in [(j, &mut c.alpha_st), (jl, &mut c.left), (jr, &mut c.right)] {
            if let Some(o) = self.override_of(i, js) {
                *field = o.eval(t);
            }
        }
        c
    }

    /// The weights on the derived-angle grid at node position `x`, with the weights of plain
    /// linear interpolation between the two sub-nodes around it on the same stencil.
    #[inline]
    fn sub_weights(&self, x: f64) -> (usize, [f64; 4], [f64; 4]) {
        let x = x * SUB as f64;
        let (base, w) = lagrange4(x, self.sub_nodes);
        let i = floor_into(x, base as isize, base as isize + 2);
        let frac = (x - i as f64).clamp(0.0, 1.0);
        let mut lin = [0.0; 4];
        lin[i - base] = 1.0 - frac;
        lin[i - base + 1] = frac;
        (base, w, lin)
    }

    /// The derived angles at node position `x` from the uniform derived-angle grid: the
    /// levels by the cubic on the sub-nodes, C_L,max the largest interpolated candidate.
    #[inline]
    fn uniform_summary(&self, x: f64) -> StallSummary {
        let (sb, sw, lw) = self.sub_weights(x);
        let lv = &self.sub_levels[sb..sb + 4];
        let run = &self.packed[self.packed_start[sb] as usize..self.packed_start[sb + 1] as usize];
        let weights = |p: &PackedCandidate| if p.linear { &lw } else { &sw };
        // the first candidate of largest C_L, without a branch on each comparison; its α
        // only once it is known
        let (mut best, mut cl_max) = (usize::MAX, f64::MIN);
        for (k, p) in run.iter().enumerate() {
            let (w, v) = (weights(p), &p.cl);
            let cl = w[0] * v[0] + w[1] * v[1] + w[2] * v[2] + w[3] * v[3];
            let better = cl > cl_max;
            cl_max = if better { cl } else { cl_max };
            best = if better { k } else { best };
        }
        let alpha_clmax = run.get(best).map_or(0.0, |p| {
            let (w, a) = (weights(p), &p.alpha);
            w[0] * a[0] + w[1] * a[1] + w[2] * a[2] + w[3] * a[3]
        });
        StallSummary {
            alpha_onset: sw[0] * lv[0].0 + sw[1] * lv[1].0 + sw[2] * lv[2].0 + sw[3] * lv[3].0,
            alpha_clmax,
            cl_max,
            alpha_full: sw[0] * lv[0].1 + sw[1] * lv[1].1 + sw[2] * lv[2].1 + sw[3] * lv[3].1,
        }
    }

    /// Builds `packed` and `packed_start` from `sub_candidates` and `sub_stencil_candidates`
    /// (after the build, and after a table is read from the cache). A candidate whose C_L
    /// cannot reach, anywhere the stencil serves, what another candidate of the stencil
    /// surely reaches there is left out: the query would never pick it (the largest wins),
    /// so the results are the same bits, from fewer candidates.
    fn pack_candidates(&mut self) {
        let ns = self.sub_nodes;
        self.packed.clear();
        self.packed_start.clear();
        let n_st = self.sub_stencil_candidates.len();
        for (sb, list) in self.sub_stencil_candidates.iter().enumerate() {
            self.packed_start.push(self.packed.len() as u32);
            let reach = stencil_reach(sb, n_st);
            let packed: Vec<PackedCandidate> = list
                .iter()
                .map(|&entry| {
                    let c = (entry & !LINEAR) as usize;
                    let v = &self.sub_candidates[c * ns + sb..c * ns + sb + 4];
                    PackedCandidate {
                        cl: [v[0].1, v[1].1, v[2].1, v[3].1],
                        alpha: [v[0].0, v[1].0, v[2].0, v[3].0],
                        linear: entry & LINEAR != 0,
                    }
                })
                .collect();
            let ranges: Vec<(f64, f64)> = packed.iter().map(|p| candidate_range(p, &reach)).collect();
            // 1e-9: far above the rounding of the four-term sums (C_L of order 1)
            let surely = ranges.iter().map(|r| r.0).fold(f64::MIN, f64::max) - 1e-9;
            self.packed.extend(
                packed
                    .iter()
                    .zip(&ranges)
                    .filter(|(_, r)| r.1 >= surely)
                    .map(|(p, _)| *p),
            );
        }
        self.packed_start.push(self.packed.len() as u32);
    }

    fn speed(&self, m: usize) -> f64 {
        (self.ln_lo + self.step * m as f64).exp()
    }

    /// α_CLmax of a [`TieSegment`] of sub-interval `k` holding local position `f`, if any.
    #[inline]
    fn tie_alpha(&self, k: usize, f: f64) -> Option<f64> {
        let (a, b) = (*self.tie_index.get(k)? as usize, *self.tie_index.get(k + 1)? as usize);
        self.ties[a..b]
            .iter()
            .find(|s| f >= s.x0 && f < s.x1)
            .map(|s| s.eval(f))
    }
}

/// The table's per-cycle curve for levels.rs: its exact levels and C_L,max.
struct LevelSource<'a> {
    table: &'a SpeedTable,
    model: &'a Model,
}

impl LevelSource<'_> {
    /// The per-cycle cells at position `tt` of table interval `i`.
    fn cells(&self, i: usize, tt: f64) -> Vec<lift::Cell> {
        let t = self.table;
        let (base, w) = lagrange4(i as f64 + tt, t.nodes);
        (0..t.n_st).map(|j| t.cell(j, base, &w, i, tt)).collect()
    }

    /// The exact values of the per-cycle curve at position `tt` of table interval `i`.
    fn at(&self, i: usize, tt: f64) -> levels::Values {
        let cells = self.cells(i, tt);
        let p = &self.model.params.stall;
        let m = &self.model.wing;
        let (s, _) = lift::summarize(&m.stations, &cells, m.area, p.onset_fraction, p.full_fraction);
        [s.alpha_onset, s.alpha_full, s.cl_max]
    }
}

impl levels::Source for LevelSource<'_> {
    fn exact(&self, x: f64) -> levels::Values {
        let xn = x / SUB as f64;
        let (i, tt) = self.table.interval(xn);
        self.at(i, tt)
    }

    fn levels(&self, x: f64) -> [f64; 2] {
        let (i, tt) = self.table.interval(x / SUB as f64);
        let cells = self.cells(i, tt);
        let (p, m) = (&self.model.params.stall, &self.model.wing);
        let (onset, full) = lift::levels_of(&m.stations, &cells, m.area, p.onset_fraction, p.full_fraction);
        [onset, full]
    }

    fn candidates_cl_max(&self, x: f64) -> f64 {
        self.table.uniform_summary(x / SUB as f64).cl_max
    }
}

impl Model {
    /// Validates `params` and builds the model (lifting line, sections, speed table).
    pub fn new(params: &ModelParams) -> Result<Self, GeometryError> {
        Self::with_downwash(params, Downwash::Full)
    }

    /// As [`Model::new`] with a choice of downwash.
    pub fn with_downwash(params: &ModelParams, downwash: Downwash) -> Result<Self, GeometryError> {
        Self::build(params, downwash, SpeedTableChoice::Build)
    }

    /// A model for curves and direct evaluations only: no speed table is built (start-up in
    /// milliseconds instead of about a second), and [`Model::evaluate`] falls back to the
    /// direct computation (tens of milliseconds a call). For the `curve` and `figures`
    /// commands and tests; never for a control loop.
    pub fn without_speed_table(params: &ModelParams, downwash: Downwash) -> Result<Self, GeometryError> {
        Self::build(params, downwash, SpeedTableChoice::Skip)
    }

    fn build(params: &ModelParams, downwash: Downwash, table: SpeedTableChoice) -> Result<Self, GeometryError> {
        params.validate()?;
        let wing = wing::build(params, downwash)?;
        // MODEL.md §9: α_e,cal = α_cal · g_s,max, g_s,max the largest g of the smooth
        // planform over the stations, so that the smooth wing's station of largest g (and
        // with it the whole smooth wing) first stalls at exactly α_cal; for the elliptic
        // planform g_s is constant and this is §5's α_cal/(1 + σ(1+T)).
        let alpha_e_cal = params.stall.calibration_angle * wing.g_smooth_max;
        let mut model = Model {
            params: params.clone(),
            downwash,
            wing,
            alpha_e_cal,
            fixed_x_crit: None,
            table: SpeedTable {
                ln_lo: 0.0,
                step: 1.0,
                nodes: 0,
                edges: Vec::new(),
                bounds: Vec::new(),
                bins: Vec::new(),
                members: Vec::new(),
                sub_nodes: 0,
                sub_levels: Vec::new(),
                sub_candidates: Vec::new(),
                sub_stencil_candidates: Vec::new(),
                n_candidates: 0,
                tie_index: Vec::new(),
                ties: Vec::new(),
                packed: Vec::new(),
                packed_start: Vec::new(),
                levels: levels::Levels::default(),
                n_st: 0,
                over_index: Vec::new(),
                overrides: Vec::new(),
                n_breaks: 0,
                n_refined: 0,
            },
            validity_per_alpha: 0.0,
            memo: DirectMemo::default(),
        };
        if params.stall.calibration_mode == CalibrationMode::FixedSpeed {
            let u = params.stall.calibration_speed;
            model.fixed_x_crit = Some(model.map_stations(|j, st| model.x_crit(j, st, u))?);
        }
        let eta = params.bumps.amplitude.abs();
        model.validity_per_alpha = match params.bumps.spacing {
            // 4πη|α|s/(λ sin θ) at the root with λ = 4s/k: πη Σ|s_k| k per |α|
            BumpSpacing::Theta => {
                let ksum: f64 = params
                    .bumps
                    .modes
                    .iter()
                    .map(|m| m.coefficient.abs() * m.wavenumber as f64)
                    .sum();
                std::f64::consts::PI * eta * ksum
            }
            // choice (issue 8): the same number with the physical wavelength, 4πη|α|s/λ_b
            BumpSpacing::Span => 4.0 * std::f64::consts::PI * eta * params.wing.semi_span / params.bumps.wavelength,
        };
        if table == SpeedTableChoice::Build {
            model.table = model.build_table()?;
        }
        Ok(model)
    }

    /// Applies `f` to every station, on all cores from 64 stations (interleaved: the costly
    /// tips spread over the workers). The first failing station (lowest index) or a worker
    /// panic is the error.
    fn map_stations<F>(&self, f: F) -> Result<Vec<f64>, NumericalFailure>
    where
        F: Fn(usize, &wing::Station) -> Result<f64, SolverFailure> + Sync,
    {
        let st = &self.wing.stations;
        par_map_from(st.len(), 64, |j| f(j, &st[j]))?
            .into_iter()
            .map(|r| r.map_err(NumericalFailure::Solver))
            .collect()
    }

    /// x_crit of a station: x_s/c of the smooth wing's section at the same θ at α_e,cal and
    /// speed `u`.
    fn x_crit(&self, j: usize, st: &wing::Station, u: f64) -> Result<f64, SolverFailure> {
        stall::x_s(
            &self.wing.smooth_section,
            st.smooth_chord,
            self.alpha_e_cal,
            u,
            self.params.fluid.kinematic_viscosity,
        )
        .map_err(|cause| SolverFailure {
            station: j,
            flow_speed: u,
            cause,
        })
    }

    /// Per-station stall angles at speed `u` (a fresh separation search at every station).
    /// Every search starts its bracket at α_e,cal, in the table as in the direct path, so
    /// that where x_s/c is not monotone in α_e both find the same root. Where the bracket
    /// holds several roots (next to a break in speed, where a station's α_st jumps between
    /// branches) the separation search and the threshold point's can still pick different
    /// ones: so the breaks are located with this search (the threshold point makes the first
    /// halvings, this search checks their window and makes the rest: `breaks::locate`), the
    /// refinement samples next to breaks are this search's, and the table's nodes and its
    /// other samples the threshold point's (session 14; on the hydrofoil the two jumped
    /// 1.8e-4 of a table interval apart at one break, where the breaks' own location is good
    /// to 1.5e-8).
    fn stall_angles_at(&self, u: f64) -> Result<Vec<f64>, NumericalFailure> {
        self.map_stations(|j, st| self.station_stall_angle(j, st, u))
    }

    /// [`Model::stall_angles_at`] for the speed table's build: the same roots, found at the
    /// threshold point ([`stall::stall_angle_at_threshold_point`]).
    fn table_stall_angles_at(&self, u: f64) -> Result<Vec<f64>, NumericalFailure> {
        // x_crit depends on the station only through its smooth chord: where all share one
        // (the rectangular planforms), one separation search of the smooth section serves all
        let st = &self.wing.stations;
        let shared = self.fixed_x_crit.is_none()
            && st
                .iter()
                .all(|s| s.smooth_chord.to_bits() == st[0].smooth_chord.to_bits());
        let x_crit = if shared {
            Some(self.x_crit(0, &st[0], u).map_err(NumericalFailure::Solver)?)
        } else {
            None
        };
        self.map_stations(|j, st| self.stall_search(j, st, u, true, x_crit).map(|(a, _)| a))
    }

    /// The stall angle of one station at speed `u` (a fresh separation search).
    fn station_stall_angle(&self, j: usize, st: &wing::Station, u: f64) -> Result<f64, SolverFailure> {
        self.stall_search(j, st, u, false, None).map(|(a, _)| a)
    }

    /// One station's stall-angle search at speed `u`, by [`stall::stall_angle`] or at the
    /// threshold point (the speed table's nodes and its samples away from breaks: the root
    /// found there where its checks hold; the direct computation keeps the whole separation
    /// search at every step, as the reference the fast path is checked against); the second
    /// value says whether the threshold point gave the root. `x_crit`: the station's
    /// threshold if already known.
    fn stall_search(
        &self,
        j: usize,
        st: &wing::Station,
        u: f64,
        threshold_point: bool,
        x_crit: Option<f64>,
    ) -> Result<(f64, bool), SolverFailure> {
        let x_crit = match (&self.fixed_x_crit, x_crit) {
            (Some(x), _) => x[j],
            (None, Some(x)) => x,
            (None, None) => self.x_crit(j, st, u)?,
        };
        let pr = stall::StallProblem {
            section: &st.section,
            chord: st.chord,
            g: st.g,
            x_crit,
            speed: u,
            nu: self.params.fluid.kinematic_viscosity,
        };
        let found = if threshold_point {
            stall::stall_angle_at_threshold_point(&pr, self.alpha_e_cal)
        } else {
            stall::stall_angle(&pr, self.alpha_e_cal).map(|a| (a, false))
        };
        found.map(|(a, used)| (a.alpha, used)).map_err(|cause| SolverFailure {
            station: j,
            flow_speed: u,
            cause,
        })
    }

    /// Refines the station-intervals without an override where the cubic through the four
    /// table nodes misses α_st (see [`REFINE_TOL`]): candidates by the fourth difference of
    /// the node values, then a fresh search at the interval's middle; where the cubic misses
    /// that by more than the tolerance, two more at its quarters, and an
    /// [`breaks::Override::refined`] through the nodes and the three samples. Returns the
    /// number of refined station-intervals.
    fn refine_steep_stretches(
        &self,
        alpha: &[f64],
        nodes: usize,
        lo: f64,
        step: f64,
        over_index: &mut [u32],
        overrides: &mut Vec<breaks::Override>,
    ) -> Result<usize, NumericalFailure> {
        let n_st = self.wing.stations.len();
        if nodes < 5 {
            return Ok(0);
        }
        let never = stall::NEVER;
        let mut candidates: Vec<(usize, usize, f64)> = Vec::new();
        for j in 0..n_st {
            let a = &alpha[j * nodes..(j + 1) * nodes];
            for i in 0..nodes - 1 {
                if over_index[i * n_st + j] != u32::MAX {
                    continue;
                }
                let b = stencil_base(i, nodes);
                // the states at 0 and NEVER are the breaks' business
                if a[b..b + 4].iter().any(|&v| v <= 0.0 || v >= never) {
                    continue;
                }
                let d4 = [b as isize - 1, b as isize]
                    .into_iter()
                    .filter(|&w| w >= 0 && (w as usize) + 4 < nodes)
                    .map(|w| {
                        let w = w as usize;
                        (a[w] - 4.0 * a[w + 1] + 6.0 * a[w + 2] - 4.0 * a[w + 3] + a[w + 4]).abs()
                    })
                    .fold(0.0, f64::max);
                if CUBIC_ERROR_PER_D4 * d4 > REFINE_TRIGGER {
                    let (_, w) = lagrange4(i as f64 + 0.5, nodes);
                    let cubic: f64 = (0..4).map(|q| w[q] * a[b + q]).sum();
                    candidates.push((j, i, cubic));
                }
            }
        }
        // ... and the overrides next to breaks whose branch misses it at the middle
        for (i, row) in over_index.chunks(n_st).enumerate().take(nodes - 1) {
            for (j, &k) in row.iter().enumerate() {
                if k != u32::MAX {
                    let o: &breaks::Override = &overrides[k as usize];
                    if !o.split.is_finite() || (o.split - 0.5).abs() > 0.1 {
                        candidates.push((j, i, o.eval(0.5)));
                    }
                }
            }
        }
        // next to a break, the direct computation's own search (where the bracket holds
        // several roots, it and the threshold point's can pick different ones: the branch
        // samples must be those of the breaks, located with it); elsewhere the threshold point
        let next_to_break: &[u32] = over_index;
        let search = |j: usize, x: f64| {
            let at_point = next_to_break[(x as usize) * n_st + j] == u32::MAX;
            self.stall_search(j, &self.wing.stations[j], (lo + step * x).exp(), at_point, None)
                .map(|(a, _)| a)
        };
        let mid = par_map(candidates.len(), |k| {
            let (j, i, _) = candidates[k];
            search(j, i as f64 + 0.5)
        })?
        .into_iter()
        .collect::<Result<Vec<_>, SolverFailure>>()?;
        let missed: Vec<(usize, usize, f64)> = candidates
            .iter()
            .zip(&mid)
            .filter(|((_, _, cubic), &v)| (cubic - v).abs() > REFINE_TOL)
            .map(|(&(j, i, _), &v)| (j, i, v))
            .collect();
        let quarters = par_map(2 * missed.len(), |k| {
            let (j, i, _) = missed[k / 2];
            search(j, i as f64 + if k % 2 == 0 { 0.25 } else { 0.75 })
        })?
        .into_iter()
        .collect::<Result<Vec<_>, SolverFailure>>()?;
        let mut refined = 0;
        for (k, &(j, i, v_mid)) in missed.iter().enumerate() {
            let samples = [(0.25, quarters[2 * k]), (0.5, v_mid), (0.75, quarters[2 * k + 1])];
            let slot = &mut over_index[i * n_st + j];
            if *slot != u32::MAX {
                // a branch next to a break: the samples on its side, where they are not in
                // the states at 0 and NEVER that the break separates
                let extra: Vec<(f64, f64)> = samples.into_iter().filter(|p| p.1 > 0.0 && p.1 < never).collect();
                let o = &mut overrides[*slot as usize];
                *o = o.with_samples(&extra);
                continue;
            }
            if samples.iter().any(|p| p.1 <= 0.0 || p.1 >= never) {
                continue; // a break the nodes did not show: left to the cubic
            }
            refined += 1;
            let b = stencil_base(i, nodes);
            let mut pts: Vec<(f64, f64)> = (0..4)
                .map(|q| ((b + q) as f64 - i as f64, alpha[j * nodes + b + q]))
                .collect();
            pts.extend(samples);
            *slot = overrides.len() as u32;
            overrides.push(breaks::Override::refined(&pts));
        }
        Ok(refined)
    }

    fn build_table(&self) -> Result<SpeedTable, NumericalFailure> {
        let lo = self.params.stall.speed_floor.ln();
        let hi = self.params.numerics.max_speed.ln();
        let nodes = (((hi - lo) * TABLE_NODES_PER_LN).ceil() as usize + 1).max(4);
        let step = (hi - lo) / (nodes - 1) as f64;
        let n_st = self.wing.stations.len();
        let mut edges = vec![lift::Cell::default(); n_st * nodes];
        // α_st per station per node: index j * nodes + m
        let mut alpha = vec![0.0; n_st * nodes];
        for m in 0..nodes {
            let u = (lo + step * m as f64).exp();
            let a = self.table_stall_angles_at(u)?;
            for (j, ej) in lift::cells_from(&a).iter().enumerate() {
                edges[j * nodes + m] = *ej;
                alpha[j * nodes + m] = a[j];
            }
        }
        // breaks in speed: suspects from the node values, located by fresh searches
        let never = stall::NEVER;
        let suspects: Vec<(usize, usize)> = (0..n_st)
            .flat_map(|j| {
                let a = &alpha[j * nodes..(j + 1) * nodes];
                (0..nodes - 1)
                    .filter(move |&m| breaks::suspect(a, m, never))
                    .map(move |m| (j, m))
            })
            .collect();
        let located = par_map(suspects.len(), |k| {
            let (j, m) = suspects[k];
            let st = &self.wing.stations[j];
            // how far each branch reaches beyond the interval before the table's end or
            // another suspect interval of the station (at most 3 intervals counted)
            let free = |step: isize| -> f64 {
                (1..=3)
                    .take_while(|&n| {
                        let q = m as isize + step * n;
                        q >= 0 && q < nodes as isize - 1 && suspects.binary_search(&(j, q as usize)).is_err()
                    })
                    .count() as f64
            };
            // the first failed search is the result (locate itself needs a number: NEVER)
            let failed = std::cell::Cell::new(None);
            let reach = (free(-1), free(1));
            let search = |t: f64, at_point: bool| {
                self.stall_search(j, st, (lo + step * (m as f64 + t)).exp(), at_point, None)
                    .map_or_else(
                        |e| {
                            failed.set(failed.get().or(Some(e)));
                            never
                        },
                        |(a, _)| a,
                    )
            };
            let a = &alpha[j * nodes..(j + 1) * nodes];
            let b = breaks::locate(j, a, m, never, reach, |t| search(t, false), |t| search(t, true));
            failed.get().map_or(Ok(b), Err)
        })?
        .into_iter()
        .collect::<Result<Vec<_>, SolverFailure>>()?;
        let n_breaks = located.len();
        let mut over_index = vec![u32::MAX; (nodes - 1) * n_st];
        let mut overrides = Vec::new();
        {
            let mut by_station: Vec<Vec<breaks::Break>> = vec![Vec::new(); n_st];
            for b in located {
                by_station[b.station].push(b);
            }
            for (j, brk) in by_station.iter().enumerate() {
                if brk.is_empty() {
                    continue;
                }
                let a = &alpha[j * nodes..(j + 1) * nodes];
                for i in 0..nodes - 1 {
                    if let Some(o) = breaks::override_for(a, brk, i, stencil_base(i, nodes)) {
                        over_index[i * n_st + j] = overrides.len() as u32;
                        overrides.push(o);
                    }
                }
            }
        }
        let n_refined = self.refine_steep_stretches(&alpha, nodes, lo, step, &mut over_index, &mut overrides)?;
        // per interval and station: bounds of the interpolated cell's range over the interval.
        // The cell's q(x) is linear in its three values and the 4-point Lagrange weights sum
        // to 1, so at every x, with P the stencil nodes that get a positive weight somewhere
        // in the interval and N the largest total of the negative weights there, q lies in
        // [min_P − N (max − min_P), max_P + N (max_P − min)] of the nodes' q ranges (N =
        // 1/8 inside the table, where P is the interval's own two nodes; 0.31 in the end
        // intervals). Where the interpolated values can be clamped at 0 (below) or a station
        // has an override, q is bounded through the box of its three values instead: its
        // weights at |x| ≤ ½ have negative parts ≤ 1/8.
        let stencil_weights = |i: usize| sign_reach((0..=64).map(|k| lagrange4(i as f64 + k as f64 / 64.0, nodes).1));
        let mut bounds = Vec::with_capacity((nodes - 1) * n_st);
        // per interval and station: whether it or a neighbour has an override (NEAR_BREAK)
        let mut near_break = Vec::with_capacity((nodes - 1) * n_st);
        for i in 0..nodes - 1 {
            let base = stencil_base(i, nodes);
            let (pos, neg) = stencil_weights(i);
            for j in 0..n_st {
                let (mut mn, mut mx, mut mn_p, mut mx_p) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
                let (mut fmn, mut fmx, mut fmn_p, mut fmx_p) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
                for (k, e) in edges[j * nodes + base..j * nodes + base + 4].iter().enumerate() {
                    let (lo, hi) = e.range();
                    let (flo, fhi) = (e.alpha_st.min(e.left).min(e.right), e.alpha_st.max(e.left).max(e.right));
                    mn = mn.min(lo);
                    mx = mx.max(hi);
                    fmn = fmn.min(flo);
                    fmx = fmx.max(fhi);
                    if pos[k] {
                        mn_p = mn_p.min(lo);
                        mx_p = mx_p.max(hi);
                        fmn_p = fmn_p.min(flo);
                        fmx_p = fmx_p.max(fhi);
                    }
                }
                let (q_lo, q_hi) = (mn_p - neg * (mx - mn_p) - 1e-12, mx_p + neg * (mx_p - mn) + 1e-12);
                let (f_lo, f_hi) = (fmn_p - neg * (fmx - fmn_p) - 1e-12, fmx_p + neg * (fmx_p - fmn) + 1e-12);
                // overrides of this station or its neighbours on this interval
                let jl = if j > 0 { j - 1 } else { j };
                let jr = if j + 1 < n_st { j + 1 } else { j };
                let mut ov: Option<(f64, f64)> = None;
                for js in [jl, j, jr] {
                    let k = over_index[i * n_st + js];
                    if k != u32::MAX {
                        let (a, b) = overrides[k as usize].range();
                        ov = Some(ov.map_or((a, b), |(x, y)| (x.min(a), y.max(b))));
                    }
                }
                near_break.push(ov.is_some());
                if f_lo > 0.0 && ov.is_none() {
                    bounds.push((q_lo, q_hi));
                } else {
                    let (mut g_lo, mut g_hi) = (f_lo.max(0.0), f_hi.max(0.0));
                    if let Some((a, b)) = ov {
                        g_lo = g_lo.min(a);
                        g_hi = g_hi.max(b);
                    }
                    let m = 0.125 * (g_hi - g_lo) + 1e-12;
                    bounds.push((g_lo - m, g_hi + m));
                }
            }
        }
        // the bins of each interval on all cores (each interval's bins and members are its
        // own; concatenated in order, the member ranges shifted by what comes before)
        let per_interval = par_map(nodes - 1, |i| {
            let bd = &bounds[i * n_st..(i + 1) * n_st];
            let mut bins = Vec::with_capacity(BINS);
            let mut members = Vec::new();
            for b in 0..BINS {
                let (b0, b1) = (b as f64 * BIN_WIDTH, (b + 1) as f64 * BIN_WIDTH);
                let mut bin = Bin {
                    start: members.len() as u32,
                    ..Bin::default()
                };
                for (j, (st, &(lo, hi))) in self.wing.stations.iter().zip(bd).enumerate() {
                    if lo >= b1 {
                        bin.on.add(&st.on);
                    } else if hi <= b0 {
                        bin.off.add(&st.off);
                    } else {
                        let near = near_break[i * n_st + j];
                        members.push(j as u16 | if near { NEAR_BREAK } else { 0 });
                    }
                }
                bin.end = members.len() as u32;
                bins.push(bin);
            }
            (bins, members)
        })?;
        let mut bins = Vec::with_capacity((nodes - 1) * BINS);
        let mut members = Vec::with_capacity(per_interval.iter().map(|(_, m)| m.len()).sum());
        for (b, m) in per_interval {
            let shift = members.len() as u32;
            bins.extend(b.into_iter().map(|bin| Bin {
                start: bin.start + shift,
                end: bin.end + shift,
                ..bin
            }));
            members.extend(m);
        }
        let mut table = SpeedTable {
            ln_lo: lo,
            step,
            nodes,
            edges,
            bounds,
            bins,
            members,
            sub_nodes: (nodes - 1) * SUB + 1,
            sub_levels: Vec::new(),
            sub_candidates: Vec::new(),
            sub_stencil_candidates: Vec::new(),
            n_candidates: 0,
            tie_index: Vec::new(),
            ties: Vec::new(),
            packed: Vec::new(),
            packed_start: Vec::new(),
            levels: levels::Levels::default(),
            n_st,
            over_index,
            overrides,
            n_breaks,
            n_refined,
        };
        self.build_sub_table(&mut table)?;
        Ok(table)
    }

    /// The derived-angle grid: at each sub-node, the interpolated stall angles give the
    /// per-cycle path's curve, whose α_onset, α_full and candidate maxima are stored.
    fn build_sub_table(&self, t: &mut SpeedTable) -> Result<(), NumericalFailure> {
        let st = &self.wing.stations;
        let area = self.wing.area;
        let (onset, full) = (self.params.stall.onset_fraction, self.params.stall.full_fraction);
        let ns = t.sub_nodes;
        let edges_at = |s: usize| -> Vec<lift::Cell> {
            let u = (t.ln_lo + t.step / SUB as f64 * s as f64).exp();
            let x = t.pos(u);
            let (base, w) = lagrange4(x, t.nodes);
            let (i, tt) = t.interval(x);
            (0..st.len()).map(|j| t.cell(j, base, &w, i, tt)).collect()
        };
        // 1. the exact summary of the per-cycle curve at every sub-node
        let per_node = par_map(ns, |s| {
            let e = edges_at(s);
            let (summary, near) = lift::summarize(st, &e, area, onset, full);
            ([summary.alpha_onset, summary.alpha_full, summary.cl_max], near)
        })?;
        let mut maxima: Vec<lift::MaxAt> = per_node.iter().flat_map(|(_, near)| near.iter().copied()).collect();
        maxima.sort();
        maxima.dedup();
        // 2. each candidate's (α, C_L) on a window of sub-nodes around those where it is near
        //    the maximum (3 sub-nodes either side, so that every sub-stencil in which it is
        //    compared is covered); elsewhere it is never compared
        let mut window = vec![(usize::MAX, 0usize); maxima.len()];
        for (s, (_, near)) in per_node.iter().enumerate() {
            for at in near {
                if let Ok(c) = maxima.binary_search(at) {
                    window[c].0 = window[c].0.min(s.saturating_sub(3));
                    window[c].1 = window[c].1.max((s + 3).min(ns - 1));
                }
            }
        }
        let values = par_map(ns, |s| {
            let e = edges_at(s);
            maxima
                .iter()
                .zip(&window)
                .map(|(at, w)| {
                    if s >= w.0 && s <= w.1 {
                        lift::candidate_value(st, &e, area, *at)
                    } else {
                        (0.0, f64::MIN)
                    }
                })
                .collect::<Vec<_>>()
        })?;
        let mut cand = vec![(0.0, f64::MIN); maxima.len() * ns];
        for (s, v) in values.iter().enumerate() {
            for (c, x) in v.iter().enumerate() {
                cand[c * ns + s] = *x;
            }
        }
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); ns - 3];
        for (s, (_, near)) in per_node.iter().enumerate() {
            for at in near {
                if let Ok(c) = maxima.binary_search(at) {
                    for list in lists.iter_mut().take(s + 1).skip(s.saturating_sub(3)) {
                        list.push(c as u32);
                    }
                }
            }
        }
        for l in &mut lists {
            l.sort_unstable();
            l.dedup();
        }
        // A candidate's identity can stand for a different point at the far end of its
        // window (an extremum breakpoint flips to the other cell edge where the cell's
        // reconstruction turns from convex to concave; a stationary point between two
        // breakpoints vanishes): its values then jump inside the stencil and a cubic through
        // them overshoots. Such a (stencil, candidate) is marked and interpolated linearly
        // between the two sub-nodes around the query speed instead.
        for (sb, l) in lists.iter_mut().enumerate() {
            for c in l.iter_mut() {
                let v = &cand[*c as usize * ns + sb..*c as usize * ns + sb + 4];
                let d3 = |f: fn(&(f64, f64)) -> f64| (f(&v[3]) - 3.0 * f(&v[2]) + 3.0 * f(&v[1]) - f(&v[0])).abs();
                let smooth =
                    v.iter().all(|x| x.1 > f64::MIN) && d3(|x| x.0) <= SMOOTH_ANGLE && d3(|x| x.1) <= SMOOTH_CL;
                if !smooth {
                    *c |= LINEAR;
                }
            }
        }
        let sub_values: Vec<levels::Values> = per_node.iter().map(|(v, _)| *v).collect();
        t.sub_stencil_candidates = lists;
        t.sub_levels = sub_values.iter().map(|v| (v[0], v[1])).collect();
        t.sub_candidates = cand;
        t.n_candidates = maxima.len();
        t.pack_candidates();
        self.build_ties(t)?;
        // 3. the levels piecewise where a sub-stencil crosses a switch of an override (a
        //    located break in the interval it serves), with both sides of the switch (just
        //    left of `split` and at it) as knots (levels.rs)
        let t_now: &SpeedTable = t;
        let src = LevelSource {
            table: t_now,
            model: self,
        };
        let switches: Vec<(usize, f64)> = (0..t_now.nodes - 1)
            .flat_map(|i| (0..t_now.n_st).map(move |j| (i, j)))
            .filter_map(|(i, j)| t_now.override_of(i, j).map(|o| (i, o.split)))
            .filter(|&(_, split)| split > 0.0 && split < 1.0)
            .collect();
        let jumps = par_map(switches.len(), |q| {
            let (i, split) = switches[q];
            levels::Knot {
                x: (i as f64 + split) * SUB as f64,
                split,
                // the largest position below split: every override there takes its left part
                left: src.at(i, f64::from_bits(split.to_bits() - 1)),
                right: src.at(i, split),
            }
        })?;
        let map = |n: usize, f: &(dyn Fn(usize) -> levels::Values + Sync)| par_map(n, f);
        let lv = levels::Levels::new(&sub_values, &jumps, &src, &map)?;
        t.levels = lv;
        Ok(())
    }

    /// The [`TieSegment`]s of table `t` (after its candidates are packed): in every
    /// sub-interval, the per-cycle curve's α_CLmax ([`Self::exact_clmax`]) against the
    /// candidates' pick at [`TIE_SAMPLES`] + 1 points and at both sides of every jump of the
    /// pick (found on a grid of 256 and bisected); wherever the two part by more than
    /// [`TIE_DELTA`] the boundary is bisected to [`TIE_BISECT`], and so is every jump of the
    /// curve's α_CLmax inside such a stretch.
    fn build_ties(&self, t: &mut SpeedTable) -> Result<(), NumericalFailure> {
        let tv: &SpeedTable = t;
        let n_sub = tv.sub_nodes - 1;
        let segs = par_map(n_sub, |k| {
            let node = |f: f64| (k as f64 + f) / SUB as f64;
            let pick = |f: f64| tv.uniform_summary(node(f)).alpha_clmax.max(0.0);
            let exact = |f: f64| {
                let (lo, hi) = Self::clmax_window(tv, node(f));
                self.exact_clmax(tv, node(f), lo, hi).0.max(0.0)
            };
            // probe positions: the samples, and both sides of each jump of the pick
            let mut probes: Vec<f64> = (0..=TIE_SAMPLES).map(|j| j as f64 / TIE_SAMPLES as f64).collect();
            let grid = 256;
            let mut prev = pick(0.0);
            for g in 1..=grid {
                let f = g as f64 / grid as f64;
                let a = pick(f);
                if (a - prev).abs() > TIE_DELTA {
                    let (mut l, mut r) = ((g - 1) as f64 / grid as f64, f);
                    let al = pick(l);
                    while r - l > TIE_BISECT {
                        let m = 0.5 * (l + r);
                        if (pick(m) - al).abs() <= TIE_DELTA {
                            l = m;
                        } else {
                            r = m;
                        }
                    }
                    probes.push(l);
                    probes.push(r);
                }
                prev = a;
            }
            probes.sort_by(f64::total_cmp);
            probes.dedup();
            // (position, the curve's α_CLmax, whether the pick is off it)
            let point = |f: f64| {
                let e = exact(f);
                (f, e, (pick(f) - e).abs() > TIE_DELTA)
            };
            let mut pts: Vec<(f64, f64, bool)> = probes.iter().map(|&f| point(f)).collect();
            // bisect every change of "off", and every jump of the curve's α_CLmax between two
            // points that are off
            let mut q = 0;
            while q + 1 < pts.len() {
                let (p0, p1) = (pts[q], pts[q + 1]);
                let split = p0.2 != p1.2 || (p0.2 && p1.2 && (p0.1 - p1.1).abs() > TIE_DELTA);
                if split && p1.0 - p0.0 > TIE_BISECT {
                    let m = point(0.5 * (p0.0 + p1.0));
                    pts.insert(q + 1, m);
                } else {
                    q += 1;
                }
            }
            // the stretches where the pick is off
            let mut out = Vec::new();
            let mut q = 0;
            while q < pts.len() {
                if !pts[q].2 {
                    q += 1;
                    continue;
                }
                let start = q;
                while q < pts.len() && pts[q].2 {
                    q += 1;
                }
                let run = &pts[start..q];
                // from midway to the point before (a boundary located to TIE_BISECT) to midway
                // to the point after
                let x0 = if start == 0 {
                    0.0
                } else {
                    0.5 * (pts[start - 1].0 + run[0].0)
                };
                let x1 = if q == pts.len() {
                    1.0
                } else {
                    0.5 * (run[run.len() - 1].0 + pts[q].0)
                };
                out.push(TieSegment {
                    x0,
                    x1,
                    knots: run.iter().map(|p| (p.0, p.1)).collect(),
                });
            }
            out
        })?;
        t.tie_index = Vec::with_capacity(n_sub + 1);
        t.ties = Vec::new();
        for s in segs {
            t.tie_index.push(t.ties.len() as u32);
            t.ties.extend(s);
        }
        t.tie_index.push(t.ties.len() as u32);
        Ok(())
    }

    fn summary_of(&self, e: &[lift::Cell]) -> (StallSummary, Vec<lift::MaxAt>) {
        lift::summarize(
            &self.wing.stations,
            e,
            self.wing.area,
            self.params.stall.onset_fraction,
            self.params.stall.full_fraction,
        )
    }

    /// The parameters this model was built from.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    /// The downwash choice this model was built with.
    pub fn downwash(&self) -> Downwash {
        self.downwash
    }

    /// Planform area A of the full span, m² (for both mounts; the C_L, C_D and stall
    /// fraction are per this area).
    pub fn planform_area(&self) -> f64 {
        self.wing.area
    }

    /// The area lift and drag are reported for, m²: A of the full span for a `free` mount,
    /// A/2 (the one fin) for `wall` (MODEL.md §9).
    pub fn reference_area(&self) -> f64 {
        match self.params.wing.mount {
            Mount::Free => self.wing.area,
            Mount::Wall => 0.5 * self.wing.area,
        }
    }

    /// g_s,max: the largest g of the same planform without bumps over the stations
    /// (MODEL.md §9); α_e,cal = α_cal · g_s,max.
    pub fn smooth_g_max(&self) -> f64 {
        self.wing.g_smooth_max
    }

    /// g_s(θ) of the same planform without bumps.
    pub fn smooth_g(&self, theta: f64) -> f64 {
        lifting_line::g_of(&self.wing.b_smooth, theta)
    }

    /// C_D,max of a stalled section actually used (`drag.post_stall_max` or Viterna–Corrigan).
    pub fn post_stall_drag_max(&self) -> f64 {
        self.params.effective_post_stall_max(self.wing.area)
    }

    /// Aspect ratio AR = (2s)²/A with the full-span area (for both mounts, MODEL.md §9).
    pub fn aspect_ratio(&self) -> f64 {
        let s = self.params.wing.semi_span;
        4.0 * s * s / self.wing.area
    }

    /// The mount the lift, drag, area and moment are reported for.
    pub fn mount(&self) -> Mount {
        self.params.wing.mount
    }

    /// The attached (unstalled) lift slope 4πs²(1 − b₁)/A, 1/rad.
    pub fn attached_lift_slope(&self) -> f64 {
        self.wing.attached_slope
    }

    /// The lifting-line coefficients b_1..b_N (α = 1).
    pub fn lifting_line_coefficients(&self) -> &[f64] {
        &self.wing.b
    }

    /// g(θ) = α_e/α at θ of the downwash this model uses.
    pub fn g(&self, theta: f64) -> f64 {
        match self.downwash {
            Downwash::Full => lifting_line::g_of(&self.wing.b, theta),
            Downwash::Uniform => lifting_line::g_of(&self.wing.b_smooth, theta),
        }
    }

    /// The stations (θ, chord, t/c, g, weights, ...). With a symmetric wing only the half
    /// θ < π/2 is kept, with doubled weights.
    pub fn stations(&self) -> &[wing::Station] {
        &self.wing.stations
    }

    /// Whether only half the span is kept (symmetric wing).
    pub fn is_folded(&self) -> bool {
        self.wing.folded
    }

    /// Number of speed-table nodes.
    pub fn table_nodes(&self) -> usize {
        self.table.nodes
    }

    /// Whether queries use a speed table (else [`Self::evaluate`] is the direct computation).
    pub fn has_speed_table(&self) -> bool {
        self.table.nodes > 0
    }

    /// Speeds of the table nodes, m/s.
    pub fn table_speeds(&self) -> Vec<f64> {
        (0..self.table.nodes).map(|m| self.table.speed(m)).collect()
    }

    /// Per-station stall angles α_st(θ_j, U), rad, as the per-cycle path has them: the speed
    /// table's interpolation (with its overrides). `None` without a speed table. For tests
    /// against [`Self::stall_angles`].
    pub fn table_stall_angles(&self, flow_speed: f64) -> Result<Option<Vec<f64>>, QueryError> {
        check_query(flow_speed, 0.0)?;
        let Some(p) = self.speed_point(flow_speed).table else {
            return Ok(None);
        };
        Ok(Some(
            (0..self.wing.stations.len())
                .map(|j| self.table.cell(j, p.base, &p.w, p.i, p.tt).alpha_st)
                .collect(),
        ))
    }

    /// Per-station stall angles α_st(θ_j, U), rad, by a fresh separation search at every
    /// station (the direct computation).
    pub fn stall_angles(&self, flow_speed: f64) -> Result<Vec<f64>, QueryError> {
        check_query(flow_speed, 0.0)?;
        let (u, _) = self.stall_speed(flow_speed);
        Ok(self.stall_angles_at(u)?)
    }

    /// The stall angle of the smooth wing's root section scaled to thickness ratio `tc`
    /// (thickness t0 kept, chord t0/tc), with the root's threshold, under the smooth
    /// downwash (g_s,max: for the ellipse the uniform g of §2), at speed `flow_speed`: the
    /// paper's Fig. 3(a).
    pub fn local_stall_angle(&self, tc: f64, flow_speed: f64) -> Result<f64, GeometryError> {
        let p = &self.params;
        let section = joukowski::Section::with_thickness_ratio(tc)?;
        let c0 = p.wing.root_chord;
        let t0 = p.wing.thickness_ratio * c0;
        let nu = p.fluid.kinematic_viscosity;
        let u_crit = match p.stall.calibration_mode {
            CalibrationMode::CurrentSpeed => flow_speed,
            CalibrationMode::FixedSpeed => p.stall.calibration_speed,
        };
        let failure = |cause| SolverFailure {
            station: usize::MAX,
            flow_speed,
            cause,
        };
        let x_crit = stall::x_s(&self.wing.smooth_section, c0, self.alpha_e_cal, u_crit, nu).map_err(failure)?;
        let pr = stall::StallProblem {
            section: &section,
            chord: t0 / tc,
            g: self.wing.g_smooth_max,
            x_crit,
            speed: flow_speed,
            nu,
        };
        Ok(stall::stall_angle(&pr, self.alpha_e_cal).map_err(failure)?.alpha)
    }

    /// The speed at which stall is evaluated, and the flags of that choice.
    fn stall_speed(&self, u: f64) -> (f64, Flags) {
        let floor = self.params.stall.speed_floor;
        let top = self.params.numerics.max_speed;
        let flags = Flags {
            below_speed_floor: u < floor,
            outside_angle_range: false,
            above_max_speed: u > top,
        };
        (u.clamp(floor, top), flags)
    }

    fn finish(&self, u: f64, alpha: f64, s: lift::Sums, summary: StallSummary, mut flags: Flags) -> Prediction {
        let a = alpha.abs();
        flags.outside_angle_range = a > 30f64.to_radians();
        let q = 0.5 * self.params.fluid.density * u * u;
        let area = self.reference_area();
        Prediction {
            flow_speed: u,
            angle_of_attack: alpha,
            lift: q * area * s.lift_coefficient,
            lift_coefficient: s.lift_coefficient,
            drag: q * area * s.drag_coefficient,
            drag_coefficient: s.drag_coefficient,
            root_bending_moment: q * self.wing.area * s.moment_coefficient,
            span_center_of_pressure: s.span_center_of_pressure(),
            stall_fraction: s.stall_fraction,
            stall_margin: summary.alpha_clmax - a,
            onset_margin: summary.alpha_onset - a,
            lift_slope: s.lift_slope,
            summary,
            validity_number: self.validity_per_alpha * a,
            flags,
        }
    }

    /// The per-cycle query: lift, C_L, stall fraction, margins and slope at (U, α), from the
    /// speed table (no separation search). About a microsecond (see `cargo bench`).
    pub fn evaluate(&self, flow_speed: f64, angle_of_attack: f64) -> Result<Prediction, QueryError> {
        check_query(flow_speed, angle_of_attack)?;
        self.evaluate_at(&self.speed_point(flow_speed), angle_of_attack)
    }

    /// The part of [`Self::evaluate`] that depends on the flow speed alone: kept by a caller
    /// whose speed does not change from one query to the next (the replay while the
    /// recorded speed holds), then [`Self::evaluate_at`] per angle. `evaluate(u, α)` is
    /// exactly `evaluate_at(&speed_point(u), α)`: the same arithmetic in the same order.
    pub fn at_speed(&self, flow_speed: f64) -> Result<SpeedPoint, QueryError> {
        check_query(flow_speed, 0.0)?;
        Ok(self.speed_point(flow_speed))
    }

    /// [`Self::evaluate`] at the speed of `s` (from [`Self::at_speed`]).
    pub fn evaluate_at_speed(&self, s: &SpeedPoint, angle_of_attack: f64) -> Result<Prediction, QueryError> {
        check_query(s.flow_speed, angle_of_attack)?;
        self.evaluate_at(s, angle_of_attack)
    }

    /// The speed's part of the query, for a valid `flow_speed`.
    fn speed_point(&self, flow_speed: f64) -> SpeedPoint {
        let (u, flags) = self.stall_speed(flow_speed);
        if self.table.nodes == 0 {
            return SpeedPoint {
                flow_speed,
                flags,
                table: None,
            };
        }
        let t = &self.table;
        let x = t.pos(u);
        let (base, w) = lagrange4(x, t.nodes);
        let (i, tt) = t.interval(x);
        // the sub-interval of x: piecewise where the uniform path is not good enough
        let xs = x * SUB as f64;
        let k = floor_into(xs, 0, t.sub_nodes as isize - 2);
        let mut summary = t.uniform_summary(x);
        if let Some(a) = t.tie_alpha(k, xs - k as f64) {
            summary.alpha_clmax = a;
        }
        if let Some([onset, full, cl_max]) = t.levels.eval(k, xs - k as f64, tt) {
            (summary.alpha_onset, summary.alpha_full, summary.cl_max) = (onset, full, cl_max);
        }
        // the derived angles are |α|s: where the interpolation between a knot at 0 (a wing
        // partly stalled at α = 0) and its neighbours undershoots, 0
        summary.alpha_onset = summary.alpha_onset.max(0.0);
        summary.alpha_full = summary.alpha_full.max(0.0);
        summary.alpha_clmax = summary.alpha_clmax.max(0.0);
        SpeedPoint {
            flow_speed,
            flags,
            table: Some(TablePoint {
                base,
                w,
                i,
                tt,
                summary,
            }),
        }
    }

    /// The α window of the per-cycle curve's maximum at node position `x` of table `t`: the
    /// span of the interpolated α of the candidates whose interpolated C_L is within
    /// [`lift::NEAR_MAX`] of the largest, widened by [`TIE_MARGIN`] each side.
    fn clmax_window(t: &SpeedTable, x: f64) -> (f64, f64) {
        let (sb, sw, lw) = t.sub_weights(x);
        let run = &t.packed[t.packed_start[sb] as usize..t.packed_start[sb + 1] as usize];
        let values: Vec<(f64, f64)> = run
            .iter()
            .map(|p| {
                let w = if p.linear { &lw } else { &sw };
                (
                    w[0] * p.cl[0] + w[1] * p.cl[1] + w[2] * p.cl[2] + w[3] * p.cl[3],
                    w[0] * p.alpha[0] + w[1] * p.alpha[1] + w[2] * p.alpha[2] + w[3] * p.alpha[3],
                )
            })
            .collect();
        let best = values.iter().map(|v| v.0).fold(f64::MIN, f64::max);
        let (lo, hi) = values
            .iter()
            .filter(|v| v.0 >= best - lift::NEAR_MAX)
            .fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v.1), hi.max(v.1)));
        if lo > hi {
            return (0.0, 0.0);
        }
        ((lo - TIE_MARGIN).max(0.0), (hi + TIE_MARGIN).min(stall::NEVER))
    }

    /// The α and C_L of the largest C_L of table `t`'s per-cycle curve at node position `x`
    /// over |α| ∈ [lo, hi], exactly: the cells of the stations in transition somewhere in the
    /// window (one |α| bin at a time, from the bin's members) and the bin's sums of the
    /// others, searched at every breakpoint and interior maximum ([`lift::window_max`]); the
    /// larger of the window's ends where it holds neither.
    fn exact_clmax(&self, t: &SpeedTable, x: f64, lo: f64, hi: f64) -> (f64, f64) {
        let (base, w) = lagrange4(x, t.nodes);
        let (i, tt) = t.interval(x);
        let n_st = self.wing.stations.len();
        let bounds = &t.bounds[i * n_st..(i + 1) * n_st];
        let mut best = (lo, f64::MIN);
        let mut ends = (f64::MIN, f64::MIN);
        let b1 = ((hi / BIN_WIDTH) as usize).min(BINS - 1);
        let b0 = ((lo / BIN_WIDTH) as usize).min(b1);
        let mut active = Vec::new();
        for b in b0..=b1 {
            let wlo = lo.max(b as f64 * BIN_WIDTH);
            let whi = if b + 1 == BINS {
                hi
            } else {
                hi.min((b + 1) as f64 * BIN_WIDTH)
            };
            let bin = &t.bins[i * BINS + b];
            let (mut att, mut st) = (bin.on.lift, bin.off.lift);
            active.clear();
            for &m in &t.members[bin.start as usize..bin.end as usize] {
                let j = (m & !NEAR_BREAK) as usize;
                let ld = &self.wing.loads[j];
                // stalled or attached over the closed window only if strictly so (a cell that
                // touches an end has a breakpoint there, a point of the sweep): by its bounds
                // over the interval, else by its cell
                let (blo, bhi) = bounds[j];
                let e = (bhi >= wlo && blo <= whi).then(|| t.member_cell(m, base, &w, i, tt));
                let (clo, chi) = e.map_or((blo, bhi), |e| e.range());
                if chi < wlo {
                    st += ld.stalled;
                } else if clo > whi {
                    att += ld.attached;
                } else if let Some(e) = e {
                    // (always a cell here: bounds outside the window put it in a branch above)
                    active.push((ld.attached, ld.stalled, e));
                }
            }
            let (a, c) = lift::window_max(att, st, &active, wlo, whi, self.wing.area);
            if c > best.1 {
                best = (a, c);
            }
            if b == b0 {
                ends.0 = lift::window_value(att, st, &active, wlo, self.wing.area);
            }
            if b == b1 {
                ends.1 = lift::window_value(att, st, &active, whi, self.wing.area);
            }
        }
        // no breakpoint or stationary point in the whole window: the larger end (the first
        // of equal ones)
        if best.1 <= f64::MIN {
            best = if ends.1 > ends.0 { (hi, ends.1) } else { (lo, ends.0) };
        }
        best
    }

    /// The angle's part of the query, at a valid angle.
    fn evaluate_at(&self, s: &SpeedPoint, angle_of_attack: f64) -> Result<Prediction, QueryError> {
        self.evaluate_at_split(s, angle_of_attack, MEMBERS_SPLIT)
    }

    /// [`Self::evaluate_at`] summing a bin's members in two passes when it has at most
    /// `split` members (≤ [`MEMBERS_SPLIT`]), else in one: the same bits either way (tested).
    fn evaluate_at_split(&self, s: &SpeedPoint, angle_of_attack: f64, split: usize) -> Result<Prediction, QueryError> {
        let Some(p) = &s.table else {
            return self.evaluate_direct_memo(s.flow_speed, angle_of_attack);
        };
        let t = &self.table;
        let (base, w, i, tt) = (p.base, p.w, p.i, p.tt);
        let a = angle_of_attack.abs();
        let n_st = self.wing.stations.len();
        let bounds = &t.bounds[i * n_st..(i + 1) * n_st];
        let bin = &t.bins[i * BINS + ((a / BIN_WIDTH) as usize).min(BINS - 1)];
        // stations attached or stalled over the whole bin, summed at build time
        let mut acc = lift::Accumulator::with_sums(angle_of_attack, bin.on, bin.off);
        let members = &t.members[bin.start as usize..bin.end as usize];
        if members.len() <= split.min(MEMBERS_SPLIT) {
            // The same sums in the same order, in two passes: first the stalled fractions
            // of the stations whose cells straddle |α| (independent of each other, so the
            // square roots and divisions overlap instead of waiting behind the branches
            // and the running sums), then every member added in order, each by
            // `add_fraction` with (f, df) = (0, 0) where attached and (1, 0) where stalled:
            // the same bits as `add_attached` and `add_stalled` (w·1 = w, and the sums, which
            // start at +0 and never become −0, are unchanged by the ±0 terms), without a
            // branch on the member's kind.
            let mut frac = [(0.0, 0.0); MEMBERS_SPLIT];
            let mut partial = [0u8; MEMBERS_SPLIT];
            let mut n_partial = 0;
            for (k, &m) in members.iter().enumerate() {
                let kind = member_kind(a, bounds[(m & !NEAR_BREAK) as usize]);
                frac[k].0 = f64::from(kind == STALLED);
                partial[n_partial] = k as u8;
                n_partial += usize::from(kind == PARTIAL);
            }
            // the cells of those, and which of them straddle |α| (the others get f = 0 or
            // 1, df = 0, as `Cell::fraction` would give them); no branch on a member's
            // kind until the fractions: they mispredict, the kinds being random from one
            // query to the next. The cells first, in a loop of their own: their rows' loads
            // miss the cache, and with nothing else in the loop more of them are in flight
            // at once (5-7 % of a query)
            let mut cells = [lift::Cell::default(); MEMBERS_SPLIT];
            for (e, &k) in cells.iter_mut().zip(&partial[..n_partial]) {
                *e = t.member_cell(members[usize::from(k)], base, &w, i, tt);
            }
            let mut straddle = [0u8; MEMBERS_SPLIT];
            let mut n_straddle = 0;
            for (n, (e, &k)) in cells.iter().zip(&partial[..n_partial]).enumerate() {
                let sure = e.surely(a);
                frac[usize::from(k)].0 = f64::from(sure == STALLED);
                straddle[n_straddle] = n as u8;
                n_straddle += usize::from(sure == PARTIAL);
            }
            for &n in &straddle[..n_straddle] {
                let n = usize::from(n);
                frac[usize::from(partial[n])] = cells[n].fraction(a);
            }
            for (k, &m) in members.iter().enumerate() {
                acc.add_fraction(&self.wing.loads[(m & !NEAR_BREAK) as usize], frac[k]);
            }
        } else {
            for &m in members {
                let j = (m & !NEAR_BREAK) as usize;
                let st = &self.wing.loads[j];
                match member_kind(a, bounds[j]) {
                    ATTACHED => acc.add_attached(st),
                    STALLED => acc.add_stalled(st),
                    _ => acc.add(st, &t.member_cell(m, base, &w, i, tt)),
                }
            }
        }
        Ok(self.finish(
            s.flow_speed,
            angle_of_attack,
            acc.finish(self.wing.area),
            p.summary,
            s.flags,
        ))
    }

    /// The same query by the direct computation: a fresh separation search at every station
    /// at this speed, exact derived angles. Tens of milliseconds; for checks and curves.
    pub fn evaluate_direct(&self, flow_speed: f64, angle_of_attack: f64) -> Result<Prediction, QueryError> {
        check_query(flow_speed, angle_of_attack)?;
        let (u, flags) = self.stall_speed(flow_speed);
        let e = lift::cells_from(&self.stall_angles_at(u)?);
        let s = lift::sums(&self.wing.stations, &e, self.wing.area, angle_of_attack);
        let (summary, _) = self.summary_of(&e);
        Ok(self.finish(flow_speed, angle_of_attack, s, summary, flags))
    }

    /// [`Self::evaluate_direct`] reusing the speed part of the previous call when the stall
    /// speed is the same ([`DirectMemo`]): the fallback of [`Self::evaluate`] without a table.
    fn evaluate_direct_memo(&self, flow_speed: f64, angle_of_attack: f64) -> Result<Prediction, QueryError> {
        let (u, flags) = self.stall_speed(flow_speed);
        let part = match self.memo.get(u) {
            Some(part) => part,
            None => {
                let e = lift::cells_from(&self.stall_angles_at(u)?);
                let (summary, _) = self.summary_of(&e);
                let part = Arc::new((e, summary));
                self.memo.put(u, part.clone());
                part
            }
        };
        let s = lift::sums(&self.wing.stations, &part.0, self.wing.area, angle_of_attack);
        Ok(self.finish(flow_speed, angle_of_attack, s, part.1, flags))
    }

    /// The whole curve C_L(α), stall fraction(α) at one speed, by the direct computation
    /// (one separation search per station for the whole curve).
    pub fn curve(&self, flow_speed: f64, alphas: &[f64]) -> Result<Curve, QueryError> {
        check_query(flow_speed, 0.0)?;
        for &a in alphas {
            check_query(flow_speed, a)?;
        }
        let (u, flags) = self.stall_speed(flow_speed);
        let e = lift::cells_from(&self.stall_angles_at(u)?);
        let (summary, _) = self.summary_of(&e);
        let q = 0.5 * self.params.fluid.density * flow_speed * flow_speed;
        let area = self.reference_area();
        let points = alphas
            .iter()
            .map(|&alpha| {
                let s = lift::sums(&self.wing.stations, &e, self.wing.area, alpha);
                CurvePoint {
                    alpha,
                    lift_coefficient: s.lift_coefficient,
                    stall_fraction: s.stall_fraction,
                    lift: q * area * s.lift_coefficient,
                    drag_coefficient: s.drag_coefficient,
                    drag: q * area * s.drag_coefficient,
                    root_bending_moment: q * self.wing.area * s.moment_coefficient,
                    span_center_of_pressure: s.span_center_of_pressure(),
                    stall_margin: summary.alpha_clmax - alpha.abs(),
                    onset_margin: summary.alpha_onset - alpha.abs(),
                }
            })
            .collect();
        Ok(Curve {
            flow_speed,
            points,
            summary,
            flags,
        })
    }
}

/// One station of the spanwise picture at one operating point ([`Model::span`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanStation {
    /// y = s cos θ, m (−s…s, the mirrored half of a folded wing included; 0…s for a `wall`
    /// fin).
    pub y: f64,
    /// Width of the station's cell dy, m (Σ width · per-span value = the reported total).
    pub width: f64,
    /// Local chord c = c_s (1 + ηS), m.
    pub chord: f64,
    /// Local t/c.
    pub thickness_ratio: f64,
    /// g = α_e/α of the downwash the model uses.
    pub g: f64,
    /// Local stall angle α_st, rad (direct separation search; π/2 where it never stalls).
    pub alpha_stall: f64,
    /// Stalled fraction of the station's cell, 0…1.
    pub stalled: f64,
    /// Section lift coefficient l/(½ρU²c).
    pub section_lift_coefficient: f64,
    /// Lift per span l, N/m (sign of α).
    pub lift_per_span: f64,
    /// Drag per span d_i + d_p, N/m (MODEL.md §10).
    pub drag_per_span: f64,
}

impl Model {
    /// The spanwise picture at (U, α) of the wing the model reports on, by the direct
    /// computation (a fresh separation search per station), in ascending y: one entry per
    /// station over the whole span −s…s for a `free` mount; for a `wall` mount only the fin
    /// itself, root to tip (y ≥ 0: the half y < 0 is its mirror image in the hull; a station
    /// at the root, which an odd station count on an unfolded wing has, at y = 0 with half its
    /// width). Either way the per-span values integrate (Σ width · value) to the lift and drag
    /// [`Model::evaluate_direct`] reports (the fin's for `wall`).
    pub fn span(&self, flow_speed: f64, alpha: f64) -> Result<Vec<SpanStation>, QueryError> {
        check_query(flow_speed, alpha)?;
        let (u, _) = self.stall_speed(flow_speed);
        let alpha_st = self.stall_angles_at(u)?;
        let cells = lift::cells_from(&alpha_st);
        let rho_u2 = self.params.fluid.density * flow_speed * flow_speed;
        let one = |j: usize, y: f64| -> SpanStation {
            let st = &self.wing.stations[j];
            let mut acc = lift::Accumulator::new(alpha);
            acc.add(st, &cells[j]);
            // with "area" 2 the sums are the weights themselves (per ρU²)
            let w = acc.finish(2.0);
            // the station's weights are per cell (times the fold multiplicity): per span
            let per_span = st.chord / st.area;
            let lift = rho_u2 * w.lift_coefficient * per_span;
            SpanStation {
                y,
                width: st.dy,
                chord: st.chord,
                thickness_ratio: st.thickness_ratio,
                g: st.g,
                alpha_stall: alpha_st[j],
                stalled: cells[j].fraction(alpha.abs()).0,
                section_lift_coefficient: lift / (0.5 * rho_u2 * st.chord),
                lift_per_span: lift,
                drag_per_span: rho_u2 * w.drag_coefficient * per_span,
            }
        };
        let n = self.wing.stations.len();
        let fin_only = self.params.wing.mount == Mount::Wall;
        let mut out = Vec::with_capacity(if self.wing.folded { 2 * n } else { n });
        if self.wing.folded && !fin_only {
            out.extend((0..n).map(|j| one(j, -self.wing.stations[j].y)));
        }
        out.extend((0..n).rev().map(|j| one(j, self.wing.stations[j].y)));
        if fin_only {
            // the fin: y ≥ 0 (an unfolded wing's stations cover −s…s), a station at the root
            // (θ = π/2 up to rounding, as the wing's own share of the half y > 0 takes it)
            // half inside the hull
            let root = 1e-12 * self.params.wing.semi_span;
            out.retain(|s| s.y > -root);
            for s in out.iter_mut().filter(|s| s.y.abs() <= root) {
                s.y = 0.0;
                s.width *= 0.5;
            }
        }
        Ok(out)
    }
}

impl Model {
    /// Number of the stretches where α_CLmax is the per-cycle curve's own rather than the
    /// candidates' pick ([`TieSegment`]), and the share of the table's ln U range they cover.
    pub fn table_tie_segments(&self) -> (usize, f64) {
        let t = &self.table;
        let covered: f64 = t.ties.iter().map(|s| s.x1 - s.x0).sum();
        (t.ties.len(), covered / (t.sub_nodes.max(2) - 1) as f64)
    }

    /// Number of candidate maxima of C_L followed through the speed table.
    pub fn table_candidates(&self) -> usize {
        self.table.n_candidates
    }

    /// Number of breaks of per-station stall angles in speed located at build time, and of
    /// the (interval, station) pairs interpolated one-sidedly because of them.
    pub fn table_breaks(&self) -> (usize, usize) {
        (self.table.n_breaks, self.table.overrides.len() - self.table.n_refined)
    }

    /// Number of (interval, station) pairs without a break whose cubic through the table
    /// nodes missed α_st at the interval's middle by more than [`REFINE_TOL`], interpolated
    /// through three more samples instead (diagnostics).
    pub fn table_refined(&self) -> usize {
        self.table.n_refined
    }

    /// Number of derived-angle sub-intervals interpolated piecewise across jumps of the
    /// per-cycle curve (diagnostics, levels.rs).
    pub fn table_level_pieces(&self) -> (usize, usize) {
        self.table.levels.piecewise()
    }

    /// Sizes of the per-stencil candidate lists (diagnostics).
    pub fn stencil_candidate_counts(&self) -> Vec<usize> {
        self.table.sub_stencil_candidates.iter().map(Vec::len).collect()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The rectangular tubercled hydrofoil of tests/model_cases.rs (the integration tests'
    /// copy, which the unit tests cannot reach): c0 = 70 mm, s = 0.5 m, t/c 0.21, span
    /// bumps λ_b = 35 mm, η = 0.06, free mount.
    pub(crate) fn hydrofoil() -> ModelParams {
        let mut p = ModelParams::default();
        p.wing.planform = Planform::Rectangular;
        (p.wing.semi_span, p.wing.root_chord, p.wing.thickness_ratio) = (0.5, 0.07, 0.21);
        p.bumps.spacing = BumpSpacing::Span;
        (p.bumps.wavelength, p.bumps.amplitude) = (0.035, 0.06);
        p
    }

    /// The per-cycle sums without the bins and bounds: every station through its
    /// interpolated cell.
    fn unbinned(m: &Model, u: f64, alpha: f64) -> lift::Sums {
        let t = &m.table;
        let x = t.pos(u);
        let (base, w) = lagrange4(x, t.nodes);
        let (i, tt) = t.interval(x);
        let cells: Vec<lift::Cell> = (0..t.n_st).map(|j| t.cell(j, base, &w, i, tt)).collect();
        lift::sums(&m.wing.stations, &cells, m.wing.area, alpha)
    }

    /// The speed table's stall angles come from the threshold-point search
    /// ([`stall::stall_angle_at_threshold_point`]) except next to the located breaks, the
    /// direct computation's from the separation search at every step ([`stall::stall_angle`]).
    /// Every station of the default flipper and of the hydrofoil: the table's node values,
    /// and the threshold-point search at three points inside every interval that has no break
    /// override for the station, must be the direct search's to the roots' own tolerance
    /// (both within `stall::TOLERANCE` in α_e of the one sign change: 2e-11 / g in α_st), and
    /// the threshold point must have given nearly all of them.
    #[test]
    fn the_tables_stall_angles_are_the_direct_searchs() {
        for p in [ModelParams::default(), hydrofoil()] {
            let m = Model::new(&p).unwrap();
            let t = &m.table;
            let st = &m.wing.stations;
            // (x in the table, whether the table's own node value is the one compared)
            let xs: Vec<(f64, bool)> = (0..t.nodes - 1)
                .flat_map(|i| [(0.0, true), (0.31, false), (0.5, false), (0.77, false)].map(|(f, n)| (i as f64 + f, n)))
                .chain([((t.nodes - 1) as f64, true)])
                .collect();
            let per_speed = par_map(xs.len(), |k| {
                let (x, node) = xs[k];
                let u = (t.ln_lo + t.step * x).exp();
                let (mut worst, mut n, mut by_point, mut off) = (0.0_f64, 0usize, 0usize, Vec::new());
                for (j, s) in st.iter().enumerate() {
                    let i = (x as usize).min(t.nodes - 2);
                    if !node && t.over_index[i * t.n_st + j] != u32::MAX {
                        continue;
                    }
                    let (direct, _) = m.stall_search(j, s, u, false, None).unwrap();
                    let (point, used) = m.stall_search(j, s, u, true, None).unwrap();
                    let table = if node {
                        t.edges[j * t.nodes + x as usize].alpha_st
                    } else {
                        point
                    };
                    let err = (direct - table).abs() * s.g;
                    worst = worst.max(err);
                    n += 1;
                    by_point += used as usize;
                    if err > 2.0 * stall::TOLERANCE {
                        off.push((j, u, direct, table));
                    }
                }
                (worst, n, by_point, off)
            })
            .unwrap();
            let worst = per_speed.iter().map(|r| r.0).fold(0.0, f64::max);
            let n: usize = per_speed.iter().map(|r| r.1).sum();
            let by_point: usize = per_speed.iter().map(|r| r.2).sum();
            let off: Vec<_> = per_speed.iter().flat_map(|r| r.3.iter().copied()).collect();
            eprintln!("{n} station-speeds: worst {worst:e} (α_e), {by_point} by the threshold point");
            assert!(
                off.is_empty(),
                "{} of {n} differ: {:?}",
                off.len(),
                &off[..off.len().min(8)]
            );
            assert!(by_point as f64 >= 0.99 * n as f64, "{by_point} of {n}");
        }
    }

    #[test]
    fn the_packed_candidates_pick_what_every_candidate_would() {
        // the query reads each sub-stencil's candidates from a packed run that leaves out
        // the ones its bounds show can never be the largest: the pick must be the one of
        // every candidate of the stencil, bit for bit, at positions all along the grid (the
        // end stencils, whose reach is wider, included), and some must have been left out
        // (else this checks nothing)
        // the rectangular tubercled hydrofoil of tests/model_cases.rs too: many near-equal
        // maxima, so the closest calls
        for p in [
            ModelParams::default(),
            ModelParams::default().with_bumps(0.1, 36),
            hydrofoil(),
        ] {
            let m = Model::new(&p).unwrap();
            let t = &m.table;
            let all: usize = t.sub_stencil_candidates.iter().map(Vec::len).sum();
            assert!(t.packed.len() < all, "no candidate left out ({all})");
            let nx = (t.nodes - 1) * 97;
            for q in 0..=nx {
                let x = (t.nodes - 1) as f64 * q as f64 / nx as f64;
                let (sb, sw, lw) = t.sub_weights(x);
                let mut best = (0.0, f64::MIN);
                for &entry in &t.sub_stencil_candidates[sb] {
                    let c = (entry & !LINEAR) as usize;
                    let w = if entry & LINEAR == 0 { &sw } else { &lw };
                    let v = &t.sub_candidates[c * t.sub_nodes + sb..c * t.sub_nodes + sb + 4];
                    let cl = w[0] * v[0].1 + w[1] * v[1].1 + w[2] * v[2].1 + w[3] * v[3].1;
                    if cl > best.1 {
                        best = (w[0] * v[0].0 + w[1] * v[1].0 + w[2] * v[2].0 + w[3] * v[3].0, cl);
                    }
                }
                let s = t.uniform_summary(x);
                assert!(
                    s.alpha_clmax.to_bits() == best.0.to_bits() && s.cl_max.to_bits() == best.1.to_bits(),
                    "x {x}: ({}, {}) vs every candidate's ({}, {})",
                    s.alpha_clmax,
                    s.cl_max,
                    best.0,
                    best.1
                );
            }
            // the ranges themselves: every candidate's C_L as the query interpolates it, at
            // 40 positions per sub-interval, lies inside its stencil's range for it
            let n_sb = t.sub_stencil_candidates.len();
            for q in 0..=(t.sub_nodes - 1) * 40 {
                let x = q as f64 / (40 * SUB) as f64;
                let (sb, sw, lw) = t.sub_weights(x);
                let reach = stencil_reach(sb, n_sb);
                for &entry in &t.sub_stencil_candidates[sb] {
                    let c = (entry & !LINEAR) as usize;
                    let v = &t.sub_candidates[c * t.sub_nodes + sb..c * t.sub_nodes + sb + 4];
                    let p = PackedCandidate {
                        cl: [v[0].1, v[1].1, v[2].1, v[3].1],
                        alpha: [0.0; 4],
                        linear: entry & LINEAR != 0,
                    };
                    let w = if p.linear { &lw } else { &sw };
                    let cl = w[0] * p.cl[0] + w[1] * p.cl[1] + w[2] * p.cl[2] + w[3] * p.cl[3];
                    let (lo, hi) = candidate_range(&p, &reach);
                    assert!(
                        lo - 1e-12 <= cl && cl <= hi + 1e-12,
                        "x {x}, stencil {sb}: {cl} outside [{lo}, {hi}]"
                    );
                }
            }
            eprintln!("{} of {all} stencil candidates packed", t.packed.len());
        }
    }

    #[test]
    fn bins_and_bounds_never_misclassify_a_station() {
        // the pre-summed bins must give what summing every interpolated cell gives, at speeds
        // in every interval (the end intervals included) and angles through the whole stall
        for p in [ModelParams::default(), ModelParams::default().with_bumps(0.1, 36)] {
            let m = Model::new(&p).unwrap();
            let s = m.table_speeds();
            for k in 0..s.len() - 1 {
                for f in [0.03, 0.5, 0.97] {
                    let u = (s[k].ln() + f * (s[k + 1].ln() - s[k].ln())).exp();
                    for a in (-40..=40).map(|d| (d as f64 * 0.77).to_radians()) {
                        let q = m.evaluate(u, a).unwrap();
                        let r = unbinned(&m, u, a);
                        assert!(
                            (q.lift_coefficient - r.lift_coefficient).abs() < 1e-12
                                && (q.stall_fraction - r.stall_fraction).abs() < 1e-12,
                            "U {u} alpha {a}: {} / {} vs {} / {}",
                            q.lift_coefficient,
                            q.stall_fraction,
                            r.lift_coefficient,
                            r.stall_fraction
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_exact_maximum_in_a_window_is_the_sweep_s_maximum_of_the_per_cycle_curve() {
        // Model::exact_clmax (bins, bounds, the members' cells and lift::window_max) against
        // lift::summarize on every station's interpolated cell (no bins): over 0…30° it must
        // find the same C_L,max, at an α where the per-cycle curve has that C_L, at speeds
        // across the table on the default flipper and the hydrofoil (to 1e-9: at a breakpoint
        // where a cell's range starts, the sweep and the window count the cell as attached,
        // lift::sums takes its fraction there, ~1e-10 above 0)
        for p in [ModelParams::default(), hydrofoil()] {
            let m = Model::new(&p).unwrap();
            let t = &m.table;
            for k in 0..12 {
                let x = (t.nodes - 1) as f64 * (k as f64 + 0.41) / 12.0;
                let u = (t.ln_lo + t.step * x).exp();
                let (base, w) = lagrange4(x, t.nodes);
                let (i, tt) = t.interval(x);
                let cells: Vec<lift::Cell> = (0..t.n_st).map(|j| t.cell(j, base, &w, i, tt)).collect();
                let (s, _) = lift::summarize(&m.wing.stations, &cells, m.wing.area, 0.01, 0.99);
                let (a, c) = m.exact_clmax(t, x, 0.0, 30f64.to_radians());
                let at = lift::sums(&m.wing.stations, &cells, m.wing.area, a).lift_coefficient;
                assert!(
                    (c - s.cl_max).abs() <= 2e-9 && (at - c).abs() <= 1e-9,
                    "U {u}: window maximum {c} at {a} (curve there {at}), sweep {} at {}",
                    s.cl_max,
                    s.alpha_clmax
                );
                // and inside a narrow window around the sweep's α_CLmax, the same point
                let (a2, c2) = m.exact_clmax(t, x, (s.alpha_clmax - 1e-3).max(0.0), s.alpha_clmax + 1e-3);
                assert!((c2 - s.cl_max).abs() <= 2e-9, "U {u}: narrow window {c2} at {a2}");
            }
        }
    }

    #[test]
    fn a_tie_segment_is_linear_between_its_knots_and_takes_the_right_value_at_a_jump() {
        let seg = TieSegment {
            x0: 0.1,
            x1: 0.9,
            knots: vec![(0.2, 1.0), (0.4, 2.0), (0.6, 2.5), (0.6, 7.0), (0.8, 8.0)],
        };
        // before the first knot: its value; between knots: linear; at a double knot: the
        // right one; after the last: its value
        for (x, want) in [
            (0.1, 1.0),
            (0.2, 1.0),
            (0.3, 1.5),
            (0.5, 2.25),
            (0.6, 7.0),
            (0.7, 7.5),
            (0.85, 8.0),
        ] {
            assert!((seg.eval(x) - want).abs() < 1e-12, "x {x}: {} vs {want}", seg.eval(x));
        }
        let one = TieSegment {
            x0: 0.0,
            x1: 1.0,
            knots: vec![(0.5, 3.0)],
        };
        assert_eq!(one.eval(0.0).to_bits(), 3f64.to_bits());
        assert_eq!(one.eval(0.99).to_bits(), 3f64.to_bits());
    }

    #[test]
    fn tie_segments_survive_the_cache_and_a_broken_one_is_refused() {
        let p = ModelParams::default();
        let m = Model::new(&p).unwrap();
        let (n, share) = m.table_tie_segments();
        assert!(
            n > 0 && share > 0.0 && share < 0.5,
            "{n} segments over {share} of the range"
        );
        let key = cache::key(&p, Downwash::Full);
        let image = m.table_image(&key).unwrap();
        let mut fresh = Model::without_table(&p, Downwash::Full).unwrap();
        fresh.install_table_image(&image, &key).unwrap();
        assert_eq!(fresh.table.ties, m.table.ties);
        assert_eq!(fresh.table.tie_index, m.table.tie_index);
        // a speed inside every segment: the same α_CLmax, bit for bit
        for (k, w) in m.table.tie_index.windows(2).enumerate() {
            for seg in &m.table.ties[w[0] as usize..w[1] as usize] {
                let x = (k as f64 + 0.5 * (seg.x0 + seg.x1)) / SUB as f64;
                let u = (m.table.ln_lo + m.table.step * x).exp();
                let (a, b) = (m.evaluate(u, 0.0).unwrap(), fresh.evaluate(u, 0.0).unwrap());
                assert_eq!(a.summary.alpha_clmax.to_bits(), b.summary.alpha_clmax.to_bits());
            }
        }
        let n_st = m.wing.stations.len();
        assert_eq!(m.table.check(n_st), Ok(()));
        let mut broken = m.table.clone();
        broken.ties[0].x1 = broken.ties[0].x0;
        assert!(broken.check(n_st).is_err(), "an empty segment passes");
        let mut broken = m.table.clone();
        broken.tie_index.pop();
        assert!(broken.check(n_st).is_err(), "a short index passes");
    }
}
