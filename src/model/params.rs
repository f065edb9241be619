//! Plain-number inputs of the model: geometry, fluid, stall rule and numerics.
//!
//! Everything is SI and radians. The defaults are the humpback flipper of
//! `MODEL.md` (semi-span 3.6 m, aspect ratio 6.1 per flipper, t/c = 0.23) with the
//! typical humpback bump amplitude η = 0.06 and wavenumber k = 36.

use super::error::GeometryError;

/// One cosine mode of the chord modulation `S(θ) = Σ s_k cos(kθ)` (MODEL.md §1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BumpMode {
    /// Wavenumber k in θ (k/2 bumps across the full span). Positive integer.
    pub wavenumber: u32,
    /// Coefficient s_k of the mode (dimensionless). The default single mode has 1.
    pub coefficient: f64,
}

/// The smooth planform c_s(y) (MODEL.md §9), y = s cos θ, c0 = c_s(0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Planform {
    /// c_s = c0 sin θ: the paper's flipper (default).
    #[default]
    Elliptic,
    /// c_s = c0.
    Rectangular,
    /// c_s = c0 (1 − (1 − λ)|y|/s), λ = [`Wing::taper_ratio`].
    Tapered,
    /// c_s/c0 piecewise linear in |y|/s through [`Wing::chord_table`].
    Table,
}

impl Planform {
    /// Whether the chord has a kink: at the root (`tapered`, `table`) and at the table's knots.
    /// There the lifting-line quadrature is split ([`super::wing::Geometry::breakpoints`]) and
    /// the automatic mode count has a higher floor ([`MIN_MODES_KINKED`]).
    pub fn has_chord_kink(self) -> bool {
        matches!(self, Planform::Tapered | Planform::Table)
    }

    /// Every planform, in parameter order.
    pub const ALL: [Planform; 4] = [
        Planform::Elliptic,
        Planform::Rectangular,
        Planform::Tapered,
        Planform::Table,
    ];
    /// The parameter spelling (`elliptic`, `rectangular`, `tapered`, `table`).
    pub fn as_str(self) -> &'static str {
        match self {
            Planform::Elliptic => "elliptic",
            Planform::Rectangular => "rectangular",
            Planform::Tapered => "tapered",
            Planform::Table => "table",
        }
    }
    /// Parses the parameter spelling.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.as_str() == s)
    }
}

/// The chord table of [`Planform::Table`]: c_s/c0 piecewise linear in |y|/s.
#[derive(Debug, Clone, PartialEq)]
pub struct ChordTable {
    /// |y|/s of the knots: strictly increasing from 0 to 1.
    pub span_fraction: Vec<f64>,
    /// c_s/c0 at the knots: > 0, except possibly at span fraction 1 (a pointed tip).
    pub chord_fraction: Vec<f64>,
}

/// How the wing is mounted (MODEL.md §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mount {
    /// The span −s…s is one wing in the free stream (the paper's pair of flippers): lift,
    /// drag and area are for the whole span (default).
    #[default]
    Free,
    /// One fin of span s on a wall or hull (a mirror at the root): lift, drag and area are
    /// those of the one fin, half the full-span values; C_L, C_D and stall fraction are
    /// unchanged. Choice (issue 8 says the mount "halves … moment"): the root bending moment
    /// M_root = ∫_0^s l y dy is already the one half-span's (MODEL.md §10), so it and y_cp
    /// are the same numbers for both mounts; halving M_root as well would move y_cp to half
    /// its physical place.
    Wall,
}

impl Mount {
    /// Every mount, in parameter order.
    pub const ALL: [Mount; 2] = [Mount::Free, Mount::Wall];
    /// The parameter spelling (`free`, `wall`).
    pub fn as_str(self) -> &'static str {
        match self {
            Mount::Free => "free",
            Mount::Wall => "wall",
        }
    }
    /// Parses the parameter spelling.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.as_str() == s)
    }
}

/// Planform and section geometry of the full wing (two flippers mirrored, −s…s).
#[derive(Debug, Clone, PartialEq)]
pub struct Wing {
    /// Semi-span s: root to tip of one flipper (or of the one fin of a `wall` mount), m. Positive.
    pub semi_span: f64,
    /// Root chord c0 = c_s(0) of the smooth planform, m. Positive.
    pub root_chord: f64,
    /// Thickness ratio t0/c0 of the smooth wing (constant along the span); 0 < t/c < 0.5.
    pub thickness_ratio: f64,
    /// The smooth planform.
    pub planform: Planform,
    /// Tip over root chord λ of the `tapered` planform, 0 < λ ≤ 1 (ignored by the others).
    pub taper_ratio: f64,
    /// The knots of the `table` planform (ignored by the others).
    pub chord_table: ChordTable,
    /// Free wing or fin on a wall.
    pub mount: Mount,
}

/// How the bumps are spaced (MODEL.md §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BumpSpacing {
    /// S = Σ s_k cos kθ, evenly in θ (the paper's; default), [`Bumps::modes`].
    #[default]
    Theta,
    /// S = cos(2π|y|/λ_b), evenly along the span, λ_b = [`Bumps::wavelength`]; a crest at the root.
    Span,
}

impl BumpSpacing {
    /// Every spacing, in parameter order.
    pub const ALL: [BumpSpacing; 2] = [BumpSpacing::Theta, BumpSpacing::Span];
    /// The parameter spelling (`theta`, `span`).
    pub fn as_str(self) -> &'static str {
        match self {
            BumpSpacing::Theta => "theta",
            BumpSpacing::Span => "span",
        }
    }
    /// Parses the parameter spelling.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.as_str() == s)
    }
}

/// Leading-edge bumps: `c = c_s (1 + η S)` (MODEL.md §1, §9).
#[derive(Debug, Clone, PartialEq)]
pub struct Bumps {
    /// Amplitude η relative to the local chord (dimensionless); 0 is the smooth wing.
    pub amplitude: f64,
    /// Cosine modes of S(θ) (`theta` spacing). Empty with η = 0 is the smooth wing.
    pub modes: Vec<BumpMode>,
    /// Spacing of the bumps.
    pub spacing: BumpSpacing,
    /// λ_b, m: the spanwise wavelength of `span` spacing (ignored by `theta`).
    pub wavelength: f64,
}

/// Drag (MODEL.md §10).
#[derive(Debug, Clone, PartialEq)]
pub struct Drag {
    /// C_d of an attached section (profile drag), default 0.01.
    pub profile_coefficient: f64,
    /// C_D,max of a stalled section, C_d = C_D,max sin²|α|; 0 = automatic (Viterna–Corrigan
    /// 1.11 + 0.018·AR).
    pub post_stall_max: f64,
}

/// The fluid.
#[derive(Debug, Clone, PartialEq)]
pub struct Fluid {
    /// Density ρ, kg/m³ (enters the lift in newtons only).
    pub density: f64,
    /// Kinematic viscosity ν, m²/s (enters the Stratford criterion through Re).
    pub kinematic_viscosity: f64,
}

/// Which speed calibrates the per-station separation thresholds (MODEL.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CalibrationMode {
    /// Thresholds and sections both at the current flow speed (default): the smooth
    /// wing stalls at exactly α_cal at every speed.
    CurrentSpeed,
    /// Thresholds at [`Stall::calibration_speed`], sections at the current speed: the
    /// literal Reynolds dependence of Eq. (8).
    FixedSpeed,
}

impl CalibrationMode {
    /// The parameter spelling (`current_speed`, `fixed_speed`).
    pub fn as_str(self) -> &'static str {
        match self {
            CalibrationMode::CurrentSpeed => "current_speed",
            CalibrationMode::FixedSpeed => "fixed_speed",
        }
    }
    /// Parses the parameter spelling.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "current_speed" => Some(CalibrationMode::CurrentSpeed),
            "fixed_speed" => Some(CalibrationMode::FixedSpeed),
            _ => None,
        }
    }
}

/// The calibrated section-stall rule and the derived angles (MODEL.md §5, §6).
#[derive(Debug, Clone, PartialEq)]
pub struct Stall {
    /// α_cal: the smooth wing's stall angle, rad (default 12°).
    pub calibration_angle: f64,
    /// Which speed the calibration uses.
    pub calibration_mode: CalibrationMode,
    /// U_cal, m/s: the calibration speed in `fixed_speed` mode.
    pub calibration_speed: f64,
    /// C_l,post: section lift coefficient of a stalled section (default 0.6).
    pub post_stall_lift_coefficient: f64,
    /// Stall fraction that defines α_onset (default 0.01).
    pub onset_fraction: f64,
    /// Stall fraction that defines α_full (default 0.99).
    pub full_fraction: f64,
    /// Speed floor, m/s: below it stall is evaluated at the floor and flagged (default 0.05).
    pub speed_floor: f64,
}

/// Discretisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Numerics {
    /// Number N of sine modes of the lifting line; 0 picks N = max(8k + 16, 64) (MODEL.md §2).
    pub modes: usize,
    /// Number M of cell-centred spanwise stations over θ ∈ (0, π); 0 picks it from k.
    pub stations: usize,
    /// Highest flow speed of the per-cycle speed table, m/s (default 20). Above it stall is
    /// evaluated at this speed and the result is flagged.
    pub max_speed: f64,
}

/// Every input of the model. `Default` is the humpback flipper (η = 0.06, k = 36).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelParams {
    pub wing: Wing,
    pub bumps: Bumps,
    pub fluid: Fluid,
    pub stall: Stall,
    pub drag: Drag,
    pub numerics: Numerics,
}

/// Root chord of the humpback flipper, c0 = 4s/(π·6.1) with s = 3.6 m (MODEL.md table).
pub fn humpback_root_chord(semi_span: f64) -> f64 {
    4.0 * semi_span / (std::f64::consts::PI * 6.1)
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            wing: Wing {
                semi_span: 3.6,
                root_chord: humpback_root_chord(3.6),
                thickness_ratio: 0.23,
                planform: Planform::Elliptic,
                taper_ratio: 0.5,
                chord_table: ChordTable {
                    span_fraction: vec![0.0, 1.0],
                    chord_fraction: vec![1.0, 1.0],
                },
                mount: Mount::Free,
            },
            bumps: Bumps {
                amplitude: 0.06,
                modes: vec![BumpMode {
                    wavenumber: 36,
                    coefficient: 1.0,
                }],
                spacing: BumpSpacing::Theta,
                wavelength: 0.4,
            },
            fluid: Fluid {
                density: 1025.0,
                kinematic_viscosity: 1.35e-6,
            },
            stall: Stall {
                calibration_angle: 12f64.to_radians(),
                calibration_mode: CalibrationMode::CurrentSpeed,
                calibration_speed: 2.6,
                post_stall_lift_coefficient: 0.6,
                onset_fraction: 0.01,
                full_fraction: 0.99,
                speed_floor: 0.05,
            },
            drag: Drag {
                profile_coefficient: 0.01,
                post_stall_max: 0.0,
            },
            numerics: Numerics {
                modes: 0,
                stations: 0,
                max_speed: 20.0,
            },
        }
    }
}

/// Largest bump wavenumber k accepted (the node's `bumps.wavenumber` range is the same).
pub const MAX_WAVENUMBER: u32 = 400;

/// Smallest automatic mode count for a planform other than the paper's ellipse (or `span`
/// spacing). Measured (smooth thin rectangular wings, AR 4 and 6): the lift slope changes by
/// less than 1e-8 beyond N = 128, while g itself converges only algebraically near a
/// finite-chord tip and at a chord kink (Galerkin against collocation: 4e-5 at N = 256 on the
/// rectangle, 7e-4 change of g at a tapered root between N = 128 and 256; both in
/// tests/model_planforms.rs). 128 keeps the build cheap with that margin.
pub const MIN_MODES_GENERAL: usize = 128;

/// Smallest automatic mode count for a planform with a chord kink
/// ([`Planform::has_chord_kink`]: `tapered` at its root, `table` there and at its knots). At a kink g converges only like 1/N, and C_L and the
/// stall fraction with it. Against 8N (session 20, 0–30°, 0.5 and 2 m/s) the UUV fin of the
/// tests (tapered 0.5, span bumps) was 7.0e-5 in C_L and 1.5e-4 in stall fraction off at its
/// former N = 272, the table wing of the tests 2.8e-4 / 2.5e-4 at N = 144; with N = 512,
/// against 4N, 2.2e-5 / 4.3e-5 and 3.1e-5 / 3.7e-5: inside the 1e-4 to which the station
/// counts are chosen (`lift_and_stall_fraction_converge_in_modes`, tests/model_planforms.rs;
/// build +20 ms on both).
pub const MIN_MODES_KINKED: usize = 512;

/// Fewest stations per bump wavelength at the root accepted for an explicit
/// `numerics.stations` with `span` spacing (the automatic count gives 48).
pub const MIN_STATIONS_PER_BUMP: f64 = 8.0;

impl ModelParams {
    /// The smooth elliptic wing (η = 0) with the other defaults.
    pub fn smooth() -> Self {
        let mut p = Self::default();
        p.bumps.amplitude = 0.0;
        p
    }

    /// The same parameters with one bump mode of wavenumber `k` and amplitude `eta`.
    pub fn with_bumps(mut self, eta: f64, k: u32) -> Self {
        self.bumps.amplitude = eta;
        self.bumps.modes = vec![BumpMode {
            wavenumber: k,
            coefficient: 1.0,
        }];
        self
    }

    /// Largest wavenumber among the modes with a non-zero coefficient (0 for a smooth wing).
    pub fn max_wavenumber(&self) -> u32 {
        if self.bumps.amplitude == 0.0 {
            return 0;
        }
        self.bumps
            .modes
            .iter()
            .filter(|m| m.coefficient != 0.0)
            .map(|m| m.wavenumber)
            .max()
            .unwrap_or(0)
    }

    /// The highest bump frequency in θ that the discretisation must resolve: max k for
    /// `theta` spacing, 2πs/λ_b (the frequency of cos(2π|y|/λ_b) at the root) for `span`;
    /// 0 for a smooth wing.
    pub fn bump_frequency(&self) -> f64 {
        if self.bumps.amplitude == 0.0 {
            return 0.0;
        }
        match self.bumps.spacing {
            BumpSpacing::Theta => self.max_wavenumber() as f64,
            BumpSpacing::Span => 2.0 * std::f64::consts::PI * self.wing.semi_span / self.bumps.wavelength,
        }
    }

    /// Lifting-line mode count actually used: `numerics.modes`, or for the paper's case
    /// (elliptic planform, `theta` spacing) N = max(8k + 16, 64) (MODEL.md §2); for any
    /// other planform or spacing N = max(8k + 16, [`MIN_MODES_GENERAL`]) with k the bump
    /// frequency in θ ([`ModelParams::bump_frequency`], rounded up), and at least
    /// [`MIN_MODES_KINKED`] where the chord has a kink (`tapered`, `table`); at
    /// most 4096.
    pub fn effective_modes(&self) -> usize {
        if self.numerics.modes > 0 {
            return self.numerics.modes;
        }
        let paper = self.wing.planform == Planform::Elliptic
            && (self.bumps.spacing == BumpSpacing::Theta || self.bumps.amplitude == 0.0);
        if paper {
            (8 * self.max_wavenumber() as usize + 16).max(64)
        } else {
            let k = self.bump_frequency().ceil() as usize;
            let least = if self.wing.planform.has_chord_kink() {
                MIN_MODES_KINKED
            } else {
                MIN_MODES_GENERAL
            };
            (8 * k + 16).clamp(least, 4096)
        }
    }

    /// Station count actually used: `numerics.stations`, or M = max(24k, 720) rounded up
    /// to an even number for `theta` spacing (48 stations per bump wavelength at the root;
    /// the convergence tests in `tests/model_convergence.rs` show C_L and stall fraction
    /// within 1e-4 of a run with four times as many stations), and M = max(16k, 720) with
    /// k = 2πs/λ_b (the θ-frequency of the bumps at the root) for `span` spacing: 32
    /// stations per wavelength at the root, M ≥ 32πs/λ_b. Choice: 32, not 48, to keep the
    /// build of the rectangular tubercled foil of the tests down (2/3 of the stations; the
    /// build grows faster than linearly in M there); tests/model_planforms.rs
    /// shows C_L and stall fraction within 1e-4 of a 4× finer run there (measured 2.6e-5 /
    /// 4.2e-5 for λ_b = 35 mm; at λ_b = 30 mm 24 per wavelength gave 4.4e-5 / 8.7e-5 and 16
    /// gave 1.4e-4 / 2.1e-4). Not
    /// checked against the 20 000 limit here: [`ModelParams::checked_stations`] is.
    pub fn effective_stations(&self) -> usize {
        if self.numerics.stations > 0 {
            self.numerics.stations
        } else {
            let per = match self.bumps.spacing {
                BumpSpacing::Theta => 24.0,
                BumpSpacing::Span => 16.0,
            };
            let m = ((per * self.bump_frequency()).ceil() as usize).max(720);
            m + (m % 2)
        }
    }

    /// [`ModelParams::effective_stations`], refusing a `span` wavelength that the stations
    /// cannot resolve: automatic M above 20 000, or an explicit M with fewer than
    /// [`MIN_STATIONS_PER_BUMP`] stations per bump at the root (M < 8πs/λ_b).
    pub fn checked_stations(&self) -> Result<usize, GeometryError> {
        let m = self.effective_stations();
        let span_bumps = self.bumps.spacing == BumpSpacing::Span && self.bumps.amplitude != 0.0;
        if span_bumps {
            // stations per wavelength at the root: (2π/k)/(π/M) = 2M/k
            let k = self.bump_frequency();
            if self.numerics.stations == 0 && m > 20000 {
                return Err(GeometryError::OutOfRange {
                    name: "bumps.wavelength",
                    value: self.bumps.wavelength,
                    bound: "too short for the stations: 32 per wavelength at the root need more than 20000 \
                            (lambda_b >= 32 pi s / 20000 = 0.00503 s)",
                });
            }
            if (m as f64) < MIN_STATIONS_PER_BUMP / 2.0 * k {
                return Err(GeometryError::OutOfRange {
                    name: "bumps.wavelength",
                    value: self.bumps.wavelength,
                    bound: "too short for numerics.stations: fewer than 8 stations per wavelength at the root \
                            (need numerics.stations >= 8 pi s / lambda_b, or 0 for automatic)",
                });
            }
        }
        Ok(m)
    }

    /// C_D,max of a stalled section: `drag.post_stall_max`, or with 0 the Viterna–Corrigan
    /// value 1.11 + 0.018·AR, AR = (2s)²/A (MODEL.md §10), `area` = A of the full span.
    pub fn effective_post_stall_max(&self, area: f64) -> f64 {
        if self.drag.post_stall_max > 0.0 {
            self.drag.post_stall_max
        } else {
            let s = self.wing.semi_span;
            1.11 + 0.018 * 4.0 * s * s / area
        }
    }

    /// Checks every bound; the error names the parameter and the bound. The wavenumber is
    /// at most [`MAX_WAVENUMBER`], so the automatic station count 24 k stays within the
    /// 20 000 stations allowed explicitly (the per-cycle tables index stations in 15 bits).
    pub fn validate(&self) -> Result<(), GeometryError> {
        fn positive(name: &'static str, v: f64) -> Result<(), GeometryError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(GeometryError::OutOfRange {
                    name,
                    value: v,
                    bound: "must be finite and > 0",
                })
            }
        }
        positive("wing.semi_span", self.wing.semi_span)?;
        positive("wing.root_chord", self.wing.root_chord)?;
        let tc = self.wing.thickness_ratio;
        if !(tc.is_finite() && tc > 0.0 && tc < 0.5) {
            return Err(GeometryError::OutOfRange {
                name: "wing.thickness_ratio",
                value: tc,
                bound: "must satisfy 0 < t/c < 0.5",
            });
        }
        let eta = self.bumps.amplitude;
        if !eta.is_finite() {
            return Err(GeometryError::OutOfRange {
                name: "bumps.amplitude",
                value: eta,
                bound: "must be finite",
            });
        }
        for m in &self.bumps.modes {
            if m.wavenumber == 0 || m.wavenumber > MAX_WAVENUMBER {
                return Err(GeometryError::OutOfRange {
                    name: "bumps.wavenumber",
                    value: m.wavenumber as f64,
                    bound: "must be an integer in 1..=400",
                });
            }
            if !m.coefficient.is_finite() {
                return Err(GeometryError::OutOfRange {
                    name: "bumps.coefficient",
                    value: m.coefficient,
                    bound: "must be finite",
                });
            }
        }
        match self.bumps.spacing {
            BumpSpacing::Theta => {
                let sum: f64 = self.bumps.modes.iter().map(|m| m.coefficient.abs()).sum();
                if eta.abs() * sum >= 1.0 {
                    return Err(GeometryError::OutOfRange {
                        name: "bumps.amplitude",
                        value: eta,
                        bound: "|η|·Σ|s_k| must be < 1 so that the chord stays positive everywhere",
                    });
                }
            }
            BumpSpacing::Span => {
                if eta.abs() >= 1.0 {
                    return Err(GeometryError::OutOfRange {
                        name: "bumps.amplitude",
                        value: eta,
                        bound: "|η| must be < 1 with span spacing (S = cos(2π|y|/λ_b) reaches ±1) so that the chord stays positive everywhere",
                    });
                }
                let w = self.bumps.wavelength;
                if !(w.is_finite() && w > 0.0) {
                    return Err(GeometryError::OutOfRange {
                        name: "bumps.wavelength",
                        value: w,
                        bound: "must be finite and > 0 (m)",
                    });
                }
            }
        }
        self.validate_planform()?;
        let cd = self.drag.profile_coefficient;
        if !(cd.is_finite() && (0.0..=1.0).contains(&cd)) {
            return Err(GeometryError::OutOfRange {
                name: "drag.profile_coefficient",
                value: cd,
                bound: "must satisfy 0 <= C_d <= 1",
            });
        }
        let cdm = self.drag.post_stall_max;
        if !(cdm.is_finite() && (0.0..=3.0).contains(&cdm)) {
            return Err(GeometryError::OutOfRange {
                name: "drag.post_stall_max",
                value: cdm,
                bound: "must satisfy 0 <= C_D,max <= 3 (0 = automatic 1.11 + 0.018 AR)",
            });
        }
        if self.wing.mount == Mount::Wall && !self.is_mirror_symmetric() {
            let odd = self
                .bumps
                .modes
                .iter()
                .find(|m| m.coefficient != 0.0 && !m.wavenumber.is_multiple_of(2))
                .map_or(0.0, |m| m.wavenumber as f64);
            return Err(GeometryError::OutOfRange {
                name: "wing.mount",
                value: odd,
                bound: "wall needs a mirror-symmetric wing: bumps.spacing span, or theta with even bumps.wavenumber only (this value is the odd wavenumber)",
            });
        }
        positive("fluid.density", self.fluid.density)?;
        positive("fluid.kinematic_viscosity", self.fluid.kinematic_viscosity)?;
        let a = self.stall.calibration_angle;
        if !(a.is_finite() && a > 0.0 && a < 60f64.to_radians()) {
            return Err(GeometryError::OutOfRange {
                name: "stall.calibration_angle",
                value: a,
                bound: "must satisfy 0 < α_cal < 60° (1.0472 rad)",
            });
        }
        positive("stall.calibration_speed", self.stall.calibration_speed)?;
        let cpost = self.stall.post_stall_lift_coefficient;
        if !(cpost.is_finite() && (0.0..=3.0).contains(&cpost)) {
            return Err(GeometryError::OutOfRange {
                name: "stall.post_stall_lift_coefficient",
                value: cpost,
                bound: "must satisfy 0 <= C_l,post <= 3",
            });
        }
        let fo = self.stall.onset_fraction;
        if !(fo.is_finite() && fo > 0.0 && fo < 1.0) {
            return Err(GeometryError::OutOfRange {
                name: "stall.onset_fraction",
                value: fo,
                bound: "must satisfy 0 < fraction < 1",
            });
        }
        let ff = self.stall.full_fraction;
        if !(ff.is_finite() && ff > fo && ff < 1.0) {
            return Err(GeometryError::OutOfRange {
                name: "stall.full_fraction",
                value: ff,
                bound: "must satisfy stall.onset_fraction < fraction < 1",
            });
        }
        positive("stall.speed_floor", self.stall.speed_floor)?;
        let vmax = self.numerics.max_speed;
        if !(vmax.is_finite() && vmax > 2.0 * self.stall.speed_floor && vmax <= 1000.0) {
            return Err(GeometryError::OutOfRange {
                name: "numerics.max_speed",
                value: vmax,
                bound: "must satisfy 2·stall.speed_floor < max_speed <= 1000 m/s",
            });
        }
        if self.numerics.modes != 0 && self.numerics.modes < 2 {
            return Err(GeometryError::OutOfRange {
                name: "numerics.modes",
                value: self.numerics.modes as f64,
                bound: "must be 0 (automatic) or >= 2",
            });
        }
        if self.numerics.modes > 4096 {
            return Err(GeometryError::OutOfRange {
                name: "numerics.modes",
                value: self.numerics.modes as f64,
                bound: "must be <= 4096",
            });
        }
        let m = self.numerics.stations;
        if m != 0 && !(16..=20000).contains(&m) {
            return Err(GeometryError::OutOfRange {
                name: "numerics.stations",
                value: m as f64,
                bound: "must be 0 (automatic) or 16..=20000",
            });
        }
        self.checked_stations()?;
        Ok(())
    }

    /// Whether the wing is mirror-symmetric about the root: `span` spacing, a smooth wing, or
    /// `theta` modes with even wavenumbers only (MODEL.md §9).
    pub fn is_mirror_symmetric(&self) -> bool {
        self.bumps.amplitude == 0.0
            || self.bumps.spacing == BumpSpacing::Span
            || self
                .bumps
                .modes
                .iter()
                .all(|m| m.coefficient == 0.0 || m.wavenumber.is_multiple_of(2))
    }

    /// The planform's own parameters, checked only for the planform that uses them
    /// (`wing.taper_ratio` for `tapered`, `wing.chord_table` for `table`; MODEL.md §9).
    /// The table's ends are compared exactly on purpose: §9 wants them at exactly 0 and 1.
    #[allow(clippy::float_cmp)]
    fn validate_planform(&self) -> Result<(), GeometryError> {
        let err =
            |name: &'static str, value: f64, bound: &'static str| Err(GeometryError::OutOfRange { name, value, bound });
        match self.wing.planform {
            Planform::Elliptic | Planform::Rectangular => Ok(()),
            Planform::Tapered => {
                let l = self.wing.taper_ratio;
                if l.is_finite() && l > 0.0 && l <= 1.0 {
                    Ok(())
                } else {
                    err("wing.taper_ratio", l, "must satisfy 0 < λ <= 1")
                }
            }
            Planform::Table => {
                let t = &self.wing.chord_table;
                let (f, c) = (&t.span_fraction, &t.chord_fraction);
                if f.len() != c.len() {
                    return err(
                        "wing.chord_table.chord_fraction",
                        c.len() as f64,
                        "must have as many entries as wing.chord_table.span_fraction (this value is its length)",
                    );
                }
                if f.len() < 2 {
                    return err(
                        "wing.chord_table.span_fraction",
                        f.len() as f64,
                        "needs at least 2 entries (this value is its length)",
                    );
                }
                if let Some(&x) = f.iter().find(|x| !x.is_finite()) {
                    return err("wing.chord_table.span_fraction", x, "entries must be finite");
                }
                if f[0] != 0.0 {
                    return err(
                        "wing.chord_table.span_fraction",
                        f[0],
                        "must start at exactly 0 (the root)",
                    );
                }
                if f[f.len() - 1] != 1.0 {
                    return err(
                        "wing.chord_table.span_fraction",
                        f[f.len() - 1],
                        "must end at exactly 1 (the tip)",
                    );
                }
                if let Some(w) = f.windows(2).find(|w| w[1] <= w[0]) {
                    return err(
                        "wing.chord_table.span_fraction",
                        w[1],
                        "must be strictly increasing (this value is the first that is not)",
                    );
                }
                if let Some(&x) = c.iter().find(|x| !x.is_finite()) {
                    return err("wing.chord_table.chord_fraction", x, "entries must be finite");
                }
                if let Some(&x) = c[..c.len() - 1].iter().find(|&&x| x <= 0.0) {
                    return err(
                        "wing.chord_table.chord_fraction",
                        x,
                        "must be > 0 (only the last entry, at the tip, may be 0)",
                    );
                }
                if c[c.len() - 1] < 0.0 {
                    return err(
                        "wing.chord_table.chord_fraction",
                        c[c.len() - 1],
                        "the tip entry must be >= 0",
                    );
                }
                Ok(())
            }
        }
    }
}
