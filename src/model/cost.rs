//! What a geometry's build will cost, estimated from its parameters before anything is
//! built (issue 9 item 3), so that a shell can refuse a geometry over a budget instead of
//! spending minutes of both cores on it.
//!
//! The estimate is a sum of terms, each a count that drives one phase of
//! [`super::Model::new`] times a cost per unit calibrated once (below):
//!
//! | term | count | phase |
//! |---|---|---|
//! | lifting-line solve | solves · N³ | dense LU of the N × N system (one solve; two for a bumped wing of another planform than the paper's ellipse, whose smooth twin is solved as well) |
//! | lifting-line matrix | solves · N² · modes, or solves · 16 N (2N + k) | the Galerkin matrix (paper's case, per cosine mode) or the quadrature moments (other planforms) |
//! | stations | K · N · (1 or 2) + sections · c | g(θ) at every kept station by Clenshaw, the Joukowski sections (one per distinct t/c: every station with bumps, one without) |
//! | speed table | K · nodes · (1 + K/8000), and K · nodes · k | a separation search per station and table node, the breaks, bins and the derived-angle grid (8 sub-nodes per interval; its candidate maxima grow with the bump frequency k) |
//!
//! with N the lifting-line modes ([`ModelParams::effective_modes`]), K the stations kept
//! after the half-span fold (M/2 for a mirror-symmetric wing with even M, else M;
//! [`ModelParams::effective_stations`]) and nodes the speed-table nodes,
//! ⌈7 ln(max_speed / speed_floor)⌉ + 1 (43 by default).
//!
//! **Unit: CPU seconds (core-seconds) of this project's 2-core development machine**, idle,
//! optimised build (`opt-level` 2, the dev and test profiles): the table phases run on both
//! cores, so the wall time there is about half, the lifting line runs on one. Calibration
//! (2026-12-15, `cargo bench --bench build_cost`, which prints the estimate against the
//! measured CPU time of `Model::new` for each of its geometries): the per-unit costs are
//! fitted by hand to the measured CPU seconds of the bench's 16 geometries (N = 64…4096,
//! K = 360…10 000, nodes 43…98, k = 0…226, every planform and both spacings; see
//! [`PER_UNIT`]), on a loaded machine (load 7–9: CPU time, unlike wall time, hardly
//! depends on it); the bench shows every geometry within the factor [`ACCURACY_FACTOR`] of
//! its measurement.

use super::params::{BumpSpacing, ModelParams, Planform};
use super::TABLE_NODES_PER_LN;

/// CPU seconds per unit of each of the [`features`], in their order (fitted as the module
/// documentation says):
/// 0. per N³ of a lifting-line LU (nalgebra, one thread), × (N/2048)^1.2 above N = 2048:
///    measured 1.4e-10 s per N³ at N = 1024 and 2048, 3.1e-10 at 4096 (the 128 MB matrix no
///    longer stays in the caches);
/// 1. per matrix entry-operation (N² · modes, or 16 N (2N + k)); 2. per station and mode
///    (Clenshaw sums of g); 3. per Joukowski section (a 60-step bisection in ε): these three
///    are below a tenth of every calibration build, their costs are from the operation counts;
/// 4. per station and table node of a bumped wing, × (1 + K/8000) (the per-cell cost grows
///    with K: 5.1e-5 s at K = 432, 9.6e-5 at K = 10 000); 5. the same for a smooth wing
///    (its searches converge at once: 6.5e-6 to 8.8e-6 measured);
/// 6. per station, table node and bump frequency k (more bumps: more breaks in speed and more
///    candidate maxima of C_L: 7.3e-5 s per cell at k = 100, 1.07e-4 at k = 200).
pub const PER_UNIT: [f64; 7] = [1.4e-10, 2.0e-9, 2.0e-9, 2.0e-5, 3.6e-5, 8.0e-6, 3.4e-7];

/// The bench's stated accuracy: every calibration geometry's estimate lies within this
/// factor of its measured CPU time (either way).
pub const ACCURACY_FACTOR: f64 = 2.0;

/// The counts that drive a build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Counts {
    /// Lifting-line modes N.
    pub modes: usize,
    /// Spanwise stations M.
    pub stations: usize,
    /// Stations kept after the half-span fold, K.
    pub kept: usize,
    /// Lifting-line solves (1, or 2 when a bumped non-elliptic wing's smooth twin is solved).
    pub solves: usize,
    /// Joukowski sections computed.
    pub sections: usize,
    /// Speed-table nodes.
    pub nodes: usize,
}

/// The estimated cost of a build and what makes it up.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildCost {
    /// Estimated CPU seconds of [`super::Model::new`] on the reference machine (see the
    /// module documentation).
    pub seconds: f64,
    /// The parameters that drive the cost, each with its share of `seconds` (0…1), largest
    /// first; shares below 5 % are left out.
    pub dominant: Vec<(&'static str, f64)>,
    /// The counts the estimate was made from.
    pub counts: Counts,
}

/// A geometry whose estimated build cost exceeds the budget.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "estimated model build {seconds:.1} CPU s exceeds numerics.build_budget = {budget} s ({reasons}; N = {modes} \
     lifting-line modes, {stations} stations, {nodes} speed-table nodes): lower those parameters, or raise \
     numerics.build_budget (0 = no limit)",
    seconds = cost.seconds,
    reasons = cost.reasons(),
    modes = cost.counts.modes,
    stations = cost.counts.stations,
    nodes = cost.counts.nodes
)]
pub struct OverBudget {
    /// The estimate.
    pub cost: BuildCost,
    /// The budget it exceeds, CPU s.
    pub budget: f64,
}

impl BuildCost {
    /// `name share%` of every dominant parameter, comma-separated (e.g.
    /// `numerics.modes 74 %, numerics.stations 26 %`).
    pub fn reasons(&self) -> String {
        self.dominant
            .iter()
            .map(|(n, s)| format!("{n} {:.0} %", 100.0 * s))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// `Ok` when `budget` is 0 (no limit) or the estimate is within it.
    pub fn check(self, budget: f64) -> Result<(), OverBudget> {
        if budget > 0.0 && self.seconds > budget {
            Err(OverBudget { cost: self, budget })
        } else {
            Ok(())
        }
    }
}

/// Speed-table nodes for `numerics.max_speed` and `stall.speed_floor`, as the build picks
/// them.
pub fn table_nodes(max_speed: f64, speed_floor: f64) -> usize {
    (((max_speed.ln() - speed_floor.ln()) * TABLE_NODES_PER_LN).ceil() as usize + 1).max(4)
}

/// The counts of `p`'s build (as the build derives them; `p` need not be validated, but the
/// counts of an invalid geometry mean nothing).
pub fn counts(p: &ModelParams) -> Counts {
    let modes = p.effective_modes();
    let stations = p.effective_stations();
    let kept = if stations.is_multiple_of(2) && p.is_mirror_symmetric() {
        stations / 2
    } else {
        stations
    };
    let bumped = p.bumps.amplitude != 0.0;
    Counts {
        modes,
        stations,
        kept,
        solves: if p.wing.planform != Planform::Elliptic && bumped {
            2
        } else {
            1
        },
        sections: if bumped { kept } else { 1 },
        nodes: table_nodes(p.numerics.max_speed, p.stall.speed_floor),
    }
}

/// The parameter that sets the lifting-line mode count of `p`.
fn modes_driver(p: &ModelParams) -> &'static str {
    if p.numerics.modes > 0 {
        "numerics.modes"
    } else if p.bumps.amplitude == 0.0 {
        "wing.planform"
    } else {
        match p.bumps.spacing {
            BumpSpacing::Theta => "bumps.wavenumber",
            BumpSpacing::Span => "bumps.wavelength",
        }
    }
}

/// The parameter that sets the station count of `p`.
fn stations_driver(p: &ModelParams) -> &'static str {
    let per = match p.bumps.spacing {
        BumpSpacing::Theta => 24.0,
        BumpSpacing::Span => 16.0,
    };
    if p.numerics.stations > 0 || per * p.bump_frequency() <= 720.0 {
        "numerics.stations"
    } else {
        match p.bumps.spacing {
            BumpSpacing::Theta => "bumps.wavenumber",
            BumpSpacing::Span => "bumps.wavelength",
        }
    }
}

/// The speed-range parameter further from its default (it sets the table's node count).
fn speed_driver(p: &ModelParams) -> &'static str {
    if (p.numerics.max_speed / 20.0).ln() >= (0.05 / p.stall.speed_floor).ln() {
        "numerics.max_speed"
    } else {
        "stall.speed_floor"
    }
}

/// The counts of `p`'s build and the seven cost features of [`PER_UNIT`] (which turns them
/// into seconds); public for the calibration bench.
pub fn features(p: &ModelParams) -> (Counts, [f64; 7]) {
    let c = counts(p);
    let (n, k, solves) = (c.modes as f64, c.kept as f64, c.solves as f64);
    // the paper's case (elliptic, `theta` spacing or smooth) is solved by Galerkin, the rest
    // by quadrature (wing::solve_lifting_line)
    let paper =
        p.wing.planform == Planform::Elliptic && (p.bumps.spacing == BumpSpacing::Theta || p.bumps.amplitude == 0.0);
    let matrix = if paper {
        let active = p.bumps.modes.iter().filter(|m| m.coefficient != 0.0).count().max(1);
        solves * n * n * active as f64
    } else {
        solves * 16.0 * n * (2.0 * n + p.bump_frequency())
    };
    let g_evals = if p.wing.planform == Planform::Elliptic {
        1.0
    } else {
        2.0
    };
    let cells = k * c.nodes as f64;
    let grown = cells * (1.0 + k / 8000.0);
    let bumped = p.bumps.amplitude != 0.0;
    (
        c,
        [
            solves * n * n * n * (n / 2048.0).max(1.0).powf(1.2),
            matrix,
            k * n * g_evals,
            c.sections as f64,
            if bumped { grown } else { 0.0 },
            if bumped { 0.0 } else { grown },
            cells * p.bump_frequency(),
        ],
    )
}

/// The estimated CPU seconds of `Model::new(p)` and the parameters that drive them (pure: no
/// build, no clock). The table term, a product of stations and speed nodes, is shared
/// between the station and the speed-range parameters in proportion to how far each count
/// is above its default (logarithmically); at or below the defaults all of it goes to the
/// stations.
pub fn estimate(p: &ModelParams) -> BuildCost {
    let (c, f) = features(p);
    let t = |i: usize| PER_UNIT[i] * f[i];
    let (lifting_line, stations, table) = (t(0) + t(1), t(2) + t(3), t(4) + t(5) + t(6));
    let seconds = lifting_line + stations + table;
    let k = c.kept as f64;
    let default_nodes = table_nodes(20.0, 0.05) as f64;
    let over = |x: f64, base: f64| (x / base).ln().max(0.0);
    let (w_st, w_sp) = (over(k, 360.0), over(c.nodes as f64, default_nodes));
    let speed_share = if w_st + w_sp > 0.0 { w_sp / (w_st + w_sp) } else { 0.0 };
    let mut shares: Vec<(&'static str, f64)> = Vec::new();
    let mut add = |name: &'static str, s: f64| match shares.iter_mut().find(|(n, _)| *n == name) {
        Some(e) => e.1 += s,
        None => shares.push((name, s)),
    };
    add(modes_driver(p), lifting_line / seconds);
    add(stations_driver(p), (stations + table * (1.0 - speed_share)) / seconds);
    add(speed_driver(p), table * speed_share / seconds);
    shares.retain(|(_, s)| *s >= 0.05);
    shares.sort_by(|a, b| b.1.total_cmp(&a.1));
    BuildCost {
        seconds,
        dominant: shares,
        counts: c,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The counts of the default humpback, by hand from MODEL.md §2 and the build: N = 8k + 16
    /// = 304, M = 24k = 864 folded to 432, one section per station, ⌈7 ln(20/0.05)⌉ + 1 = 43
    /// nodes (7 ln 400 = 41.94).
    #[test]
    fn counts_of_the_default_humpback() {
        let c = counts(&ModelParams::default());
        assert_eq!(
            c,
            Counts {
                modes: 304,
                stations: 864,
                kept: 432,
                solves: 1,
                sections: 432,
                nodes: 43
            }
        );
        // a bumped rectangle solves its smooth twin too; a smooth wing has one section
        let mut p = ModelParams::default();
        p.wing.planform = Planform::Rectangular;
        assert_eq!(counts(&p).solves, 2);
        assert_eq!(counts(&ModelParams::smooth()).sections, 1);
    }

    #[test]
    fn the_largest_values_are_over_ten_seconds_and_named() {
        let with = |f: &dyn Fn(&mut ModelParams)| {
            let mut p = ModelParams::default();
            f(&mut p);
            estimate(&p)
        };
        for (name, e) in [
            ("numerics.modes", with(&|p| p.numerics.modes = 4096)),
            ("numerics.stations", with(&|p| p.numerics.stations = 20000)),
            ("bumps.wavenumber", with(&|p| p.bumps.modes[0].wavenumber = 400)),
            ("stall.speed_floor", with(&|p| p.stall.speed_floor = 1e-30)),
        ] {
            assert!(e.seconds > 10.0, "{name}: {e:?}");
            assert_eq!(e.dominant[0].0, name, "{e:?}");
            let err = e.check(10.0).unwrap_err().to_string();
            assert!(err.contains(name) && err.contains("numerics.build_budget"), "{err}");
        }
        // the shares are of the whole estimate
        let e = with(&|p| {
            p.numerics.modes = 4096;
            p.numerics.stations = 20000;
        });
        let total: f64 = e.dominant.iter().map(|d| d.1).sum();
        assert!(total <= 1.0 + 1e-12 && total > 0.95, "{e:?}");
    }

    #[test]
    fn zero_is_no_limit_and_the_estimate_grows_with_every_count() {
        let big = {
            let mut p = ModelParams::default();
            p.numerics.stations = 20000;
            estimate(&p)
        };
        assert!(big.clone().check(0.0).is_ok());
        assert!(big.clone().check(1e6).is_ok());
        assert!(big.check(1.0).is_err());
        let base = estimate(&ModelParams::default()).seconds;
        for f in [
            |p: &mut ModelParams| p.numerics.modes = 600,
            |p: &mut ModelParams| p.numerics.stations = 2000,
            |p: &mut ModelParams| p.numerics.max_speed = 100.0,
            |p: &mut ModelParams| p.wing.planform = Planform::Tapered,
        ] {
            let mut p = ModelParams::default();
            f(&mut p);
            assert!(estimate(&p).seconds > base, "{p:?}");
        }
    }
}
