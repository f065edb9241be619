//! One declaration per parameter: [`PARAMS`].
//!
//! Each [`ParamSpec`] holds the name, type, unit, bounds or choices, description, where the
//! value lives in [`Config`] (a getter and a setter) and, for geometry that only some
//! planforms or spacings use, when it is ignored. Everything else derives from the table:
//! lookup ([`spec`]), [`Config::get`] / [`Config::with`], the ROS 2 descriptors, the params
//! files, `--set`, `-p`, and the docs ([`markdown_table`]). Cross-field checks of the model
//! stay in [`ModelParams::validate`] (the library must be usable alone); the only
//! cross-field checks here are the node's own (the lift-curve grid).

use super::{check_value, ParamError, ParamKind, ParamValue};
use crate::core::inputs::FinPose;
use crate::cycle::{CycleConfig, CycleMode};
use crate::model::{BumpMode, BumpSpacing, CalibrationMode, ModelParams, Mount, Planform};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Default of `cycle.rate_hz`.
pub const DEFAULT_RATE_HZ: f64 = 100.0;

/// Default of `numerics.build_budget`, estimated CPU seconds of a model build
/// ([`crate::model::cost`]): ten times the default humpback's (about 1 s), room for every
/// shipped params file and for four times the default stations, while the largest values the
/// declarations allow (minutes of both cores) are refused before anything is built.
pub const DEFAULT_BUILD_BUDGET: f64 = 10.0;

/// Input reliability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reliability {
    Reliable,
    BestEffort,
}

/// The lift-curve grid.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSpec {
    pub reference_speed: f64,
    pub alpha_min: f64,
    pub alpha_max: f64,
    pub alpha_step: f64,
}

impl CurveSpec {
    /// The angles alpha_min, alpha_min + step, ..., up to alpha_max (included within a
    /// millionth of a step).
    pub fn alphas(&self) -> Vec<f64> {
        let n = ((self.alpha_max - self.alpha_min) / self.alpha_step + 1e-6).floor() as usize;
        (0..=n).map(|i| self.alpha_min + i as f64 * self.alpha_step).collect()
    }
}

/// Where the flow at the fin comes from (`inputs.mode`, issue 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputsMode {
    /// `flow_speed` and `angle_of_attack`.
    Scalar,
    /// `velocity`, `current` and `joint_states` with the fin pose ([`crate::inputs`]).
    Kinematic,
}

impl InputsMode {
    pub const ALL: &'static [&'static str] = &["scalar", "kinematic"];
    pub fn as_str(self) -> &'static str {
        match self {
            InputsMode::Scalar => "scalar",
            InputsMode::Kinematic => "kinematic",
        }
    }
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "scalar" => Some(InputsMode::Scalar),
            "kinematic" => Some(InputsMode::Kinematic),
            _ => None,
        }
    }
}

/// A `double_array` of length 3 (checked by [`check_value`]) as a vector.
fn vec3(v: &ParamValue) -> [f64; 3] {
    let a = v.as_f64s();
    [0, 1, 2].map(|i| a.get(i).copied().unwrap_or(0.0))
}

/// Everything flipper_lift is configured by: the model, the cycle and the node's own
/// settings. `curve`, `span` and `figures` use [`Config::model`], `replay` the model and
/// the cycle, the node all of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    pub model: ModelParams,
    pub cycle: CycleConfig,
    pub reliability: Reliability,
    pub input_depth: usize,
    pub output_depth: usize,
    pub curve: CurveSpec,
    pub use_sim_time: bool,
    /// `cycle.rate_hz`, remembered in `on_input` mode too.
    pub rate_hz: f64,
    /// `inputs.mode`.
    pub inputs_mode: InputsMode,
    /// `fin.joint`: the joint of `joint_states` whose position is the deflection.
    pub fin_joint: String,
    /// `fin.position`, `fin.orientation_rpy`.
    pub fin: FinPose,
    /// `numerics.build_budget`: the largest estimated build cost accepted, CPU s; 0 = no
    /// limit. Kept out of [`ModelParams`]: it is no geometry, so changing it rebuilds nothing.
    pub build_budget: f64,
    /// `model_cache.enabled`, `model_cache.dir`: the on-disk table cache.
    pub model_cache: ModelCacheConfig,
}

/// Where the built speed tables are kept ([`crate::model::cache`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelCacheConfig {
    pub enabled: bool,
    /// "" for the XDG location ($XDG_CACHE_HOME/flipper_lift, else ~/.cache/flipper_lift).
    pub dir: String,
    /// While the speed table of a geometry not in the cache is built, predict by the direct
    /// computation (the node comes up, and a geometry change is answered, at once) instead
    /// of waiting for the table.
    pub direct_while_building: bool,
}

impl ModelCacheConfig {
    /// The cache these settings name (`None`: off, or no directory to be had).
    pub fn cache(&self) -> Option<crate::cache::TableCache> {
        crate::cache::TableCache::from_settings(self.enabled, &self.dir)
    }
}

impl Default for Config {
    fn default() -> Self {
        Config {
            model: ModelParams::default(),
            cycle: CycleConfig::default(),
            reliability: Reliability::BestEffort,
            input_depth: 10,
            output_depth: 10,
            curve: CurveSpec {
                reference_speed: 2.6,
                alpha_min: 0.0,
                alpha_max: 30.0 * DEG,
                alpha_step: 0.5 * DEG,
            },
            use_sim_time: false,
            rate_hz: DEFAULT_RATE_HZ,
            inputs_mode: InputsMode::Scalar,
            fin_joint: "fin_joint".into(),
            fin: FinPose::default(),
            build_budget: DEFAULT_BUILD_BUDGET,
            model_cache: ModelCacheConfig {
                enabled: true,
                dir: String::new(),
                direct_while_building: true,
            },
        }
    }
}

/// One parameter's declaration.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    /// Dotted name, e.g. `wing.semi_span`.
    pub name: &'static str,
    /// Type.
    pub kind: ParamKind,
    /// Unit (SI), or "" for dimensionless.
    pub unit: &'static str,
    /// Inclusive numeric bounds (of the value, or of every element of an array).
    pub range: Option<(f64, f64)>,
    /// For arrays of a fixed length (a vector): that length.
    pub length: Option<usize>,
    /// For strings: the allowed values.
    pub choices: &'static [&'static str],
    /// One-line description.
    pub description: &'static str,
    /// Fixed once the node runs (it shapes DDS endpoints).
    pub read_only: bool,
    /// The current value in a configuration.
    pub get: fn(&Config) -> ParamValue,
    /// Stores a value already checked by [`check_value`] (so of the declared type).
    pub set: fn(&mut Config, &ParamValue),
    /// `Some(reason)` when the configuration's geometry does not use the parameter.
    pub ignored_when: Option<fn(&Config) -> Option<String>>,
}

impl ParamSpec {
    const fn new(
        name: &'static str,
        kind: ParamKind,
        unit: &'static str,
        get: fn(&Config) -> ParamValue,
        set: fn(&mut Config, &ParamValue),
        description: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            kind,
            unit,
            range: None,
            length: None,
            choices: &[],
            description,
            read_only: false,
            get,
            set,
            ignored_when: None,
        }
    }
    const fn range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
    const fn length(mut self, n: usize) -> Self {
        self.length = Some(n);
        self
    }
    const fn choices(mut self, c: &'static [&'static str]) -> Self {
        self.choices = c;
        self
    }
    const fn read_only(mut self) -> Self {
        self.read_only = true;
        self
    }
    const fn ignored_when(mut self, f: fn(&Config) -> Option<String>) -> Self {
        self.ignored_when = Some(f);
        self
    }
}

/// A `double` parameter stored in a field of [`Config`].
macro_rules! double {
    ($name:literal, $unit:literal, $($field:ident).+, $desc:expr) => {
        ParamSpec::new(
            $name,
            ParamKind::Double,
            $unit,
            |c| ParamValue::Double(c.$($field).+),
            |c, v| c.$($field).+ = v.as_f64(),
            $desc,
        )
    };
}

/// An `integer` parameter stored in a `usize` field of [`Config`].
macro_rules! count {
    ($name:literal, $($field:ident).+, $desc:expr) => {
        ParamSpec::new(
            $name,
            ParamKind::Integer,
            "",
            |c| ParamValue::Integer(c.$($field).+ as i64),
            |c, v| c.$($field).+ = v.as_i64().max(0) as usize,
            $desc,
        )
    };
}

/// A `string` parameter holding one of the spellings of an enum with `as_str`, `parse` and `ALL`.
macro_rules! choice {
    ($name:literal, $($field:ident).+, $ty:ty, $desc:expr) => {
        ParamSpec::new(
            $name,
            ParamKind::String,
            "",
            |c| ParamValue::String(c.$($field).+.as_str().to_string()),
            // check_value has limited the string to the choices, so parse succeeds
            |c, v| {
                if let Some(x) = <$ty>::parse(v.as_str()) {
                    c.$($field).+ = x
                }
            },
            $desc,
        )
    };
}

/// A `double_array` parameter stored in a `Vec<f64>` field of [`Config`].
macro_rules! doubles {
    ($name:literal, $($field:ident).+, $desc:expr) => {
        ParamSpec::new(
            $name,
            ParamKind::DoubleArray,
            "",
            |c| ParamValue::DoubleArray(c.$($field).+.clone()),
            |c, v| c.$($field).+ = v.as_f64s(),
            $desc,
        )
    };
}

const PLANFORMS: &[&str] = &["elliptic", "rectangular", "tapered", "table"];
const MOUNTS: &[&str] = &["free", "wall"];
const SPACINGS: &[&str] = &["theta", "span"];

fn unless_planform(c: &Config, p: Planform) -> Option<String> {
    (c.model.wing.planform != p).then(|| format!("wing.planform is {}", c.model.wing.planform.as_str()))
}

fn unless_spacing(c: &Config, s: BumpSpacing) -> Option<String> {
    (c.model.bumps.spacing != s).then(|| format!("bumps.spacing is {}", c.model.bumps.spacing.as_str()))
}

fn cycle_mode(c: &Config) -> ParamValue {
    ParamValue::String(
        match c.cycle.mode {
            CycleMode::OnInput => "on_input",
            CycleMode::Timer { .. } => "timer",
        }
        .into(),
    )
}

fn set_cycle_mode(c: &mut Config, v: &ParamValue) {
    c.cycle.mode = match v.as_str() {
        "timer" => CycleMode::Timer { rate_hz: c.rate_hz },
        _ => CycleMode::OnInput,
    };
}

fn set_rate(c: &mut Config, v: &ParamValue) {
    c.rate_hz = v.as_f64();
    if let CycleMode::Timer { .. } = c.cycle.mode {
        c.cycle.mode = CycleMode::Timer { rate_hz: c.rate_hz };
    }
}

/// The single bump mode's wavenumber (the coefficient of an existing mode is kept).
fn set_wavenumber(c: &mut Config, v: &ParamValue) {
    let coefficient = c.model.bumps.modes.first().map(|m| m.coefficient).unwrap_or(1.0);
    c.model.bumps.modes = vec![BumpMode {
        wavenumber: v.as_i64().clamp(0, u32::MAX as i64) as u32,
        coefficient,
    }];
}

/// Every parameter, in the order they are listed (`ros2 param list`, docs): the model's,
/// then the cycle's, then the node's own.
pub static PARAMS: &[ParamSpec] = &[
    // ---- model: wing
    double!("wing.semi_span", "m", model.wing.semi_span, "semi-span s: root to tip of one flipper (of the one fin for wing.mount wall)")
        .range(1e-3, 1e3),
    double!("wing.root_chord", "m", model.wing.root_chord, "root chord c0 of the smooth planform").range(1e-4, 1e3),
    double!("wing.thickness_ratio", "", model.wing.thickness_ratio, "thickness ratio t0/c0 of the smooth wing (constant along the span)")
        .range(1e-3, 0.499),
    choice!("wing.planform", model.wing.planform, Planform, "smooth planform: elliptic (the paper's flipper), rectangular, tapered (wing.taper_ratio) or table (wing.chord_table.*)")
        .choices(PLANFORMS),
    double!("wing.taper_ratio", "", model.wing.taper_ratio, "tip over root chord lambda of the tapered planform (0 < lambda <= 1)")
        .range(1e-3, 1.0)
        .ignored_when(|c| unless_planform(c, Planform::Tapered)),
    doubles!("wing.chord_table.span_fraction", model.wing.chord_table.span_fraction, "table planform: |y|/s of the knots, increasing from 0 to 1")
        .range(0.0, 1.0)
        .ignored_when(|c| unless_planform(c, Planform::Table)),
    doubles!("wing.chord_table.chord_fraction", model.wing.chord_table.chord_fraction, "table planform: c_s/c0 at the knots (> 0, 0 allowed at the tip), piecewise linear between them")
        .range(0.0, 1e3)
        .ignored_when(|c| unless_planform(c, Planform::Table)),
    choice!("wing.mount", model.wing.mount, Mount, "free: the span -s..s in the free stream (both flippers); wall: one fin of span s on a hull (lift, drag, area halved)")
        .choices(MOUNTS),
    // ---- model: bumps
    double!("bumps.amplitude", "", model.bumps.amplitude, "bump amplitude eta relative to the local chord (0 = smooth wing)").range(0.0, 0.999),
    ParamSpec::new(
        "bumps.wavenumber",
        ParamKind::Integer,
        "",
        |c| ParamValue::Integer(c.model.bumps.modes.first().map(|m| m.wavenumber as i64).unwrap_or(1)),
        set_wavenumber,
        "theta spacing: bump wavenumber k of S = cos(k theta), k/2 bumps across the full span",
    )
    .range(1.0, crate::model::MAX_WAVENUMBER as f64)
    .ignored_when(|c| unless_spacing(c, BumpSpacing::Theta)),
    choice!("bumps.spacing", model.bumps.spacing, BumpSpacing, "theta: bumps evenly spaced in theta (the paper's); span: evenly along the span every bumps.wavelength")
        .choices(SPACINGS),
    double!("bumps.wavelength", "m", model.bumps.wavelength, "span spacing: spanwise wavelength lambda_b of the bumps (crest at the root)")
        .range(1e-4, 1e3)
        .ignored_when(|c| unless_spacing(c, BumpSpacing::Span)),
    // ---- model: fluid
    double!("fluid.density", "kg/m^3", model.fluid.density, "fluid density rho (enters the forces in newtons only)").range(1e-3, 1e5),
    double!("fluid.kinematic_viscosity", "m^2/s", model.fluid.kinematic_viscosity, "kinematic viscosity nu (enters the Stratford criterion through Re)")
        .range(1e-9, 1.0),
    // ---- model: stall
    double!("stall.calibration_angle", "rad", model.stall.calibration_angle, "alpha_cal: the smooth wing's stall angle, which calibrates the separation thresholds")
        .range(0.1 * DEG, 60.0 * DEG),
    choice!("stall.calibration_mode", model.stall.calibration_mode, CalibrationMode, "current_speed: thresholds at the current flow speed; fixed_speed: thresholds at stall.calibration_speed")
        .choices(&["current_speed", "fixed_speed"]),
    double!("stall.calibration_speed", "m/s", model.stall.calibration_speed, "U_cal: calibration speed used in fixed_speed mode").range(1e-3, 1e3),
    double!("stall.post_stall_lift_coefficient", "", model.stall.post_stall_lift_coefficient, "C_l,post: section lift coefficient of a stalled section")
        .range(0.0, 3.0),
    double!("stall.onset_fraction", "", model.stall.onset_fraction, "stall fraction that defines alpha_onset").range(1e-4, 0.5),
    double!("stall.full_fraction", "", model.stall.full_fraction, "stall fraction that defines alpha_full").range(0.5, 0.9999),
    double!("stall.speed_floor", "m/s", model.stall.speed_floor, "below this flow speed stall is evaluated at the floor and the result is flagged")
        .range(1e-3, 10.0),
    // ---- model: drag
    double!("drag.profile_coefficient", "", model.drag.profile_coefficient, "C_d of an attached section (profile drag)").range(0.0, 1.0),
    double!("drag.post_stall_max", "", model.drag.post_stall_max, "C_D,max of a stalled section, C_d = C_D,max sin^2|alpha|; 0 = automatic (Viterna-Corrigan 1.11 + 0.018 AR)")
        .range(0.0, 3.0),
    // ---- model: numerics
    count!("numerics.modes", model.numerics.modes, "number N of lifting-line sine modes; 0 = automatic (max(8k+16, 64) for the elliptic planform with theta bumps, else at least 128, and 512 with a chord kink: tapered, table)").range(0.0, 4096.0),
    count!("numerics.stations", model.numerics.stations, "number M of spanwise stations; 0 = automatic (max(24k, 720))").range(0.0, 20000.0),
    double!("numerics.max_speed", "m/s", model.numerics.max_speed, "highest flow speed of the per-cycle speed table; above it stall is evaluated there and flagged")
        .range(0.1, 1000.0),
    // ---- cycle (node and replay)
    ParamSpec::new(
        "cycle.mode",
        ParamKind::String,
        "",
        cycle_mode,
        set_cycle_mode,
        "on_input: a prediction after each new sample of either input (once both arrived); timer: at cycle.rate_hz",
    )
    .choices(&["on_input", "timer"]),
    ParamSpec::new("cycle.rate_hz", ParamKind::Double, "Hz", |c| ParamValue::Double(c.rate_hz), set_rate, "prediction rate in timer mode")
        .range(0.1, 10000.0),
    double!("inputs.timeout", "s", cycle.timeout, "an input older than this makes the prediction carry the stale status").range(1e-3, 3600.0),
    ParamSpec::new(
        "output.frame_id",
        ParamKind::String,
        "",
        |c| ParamValue::String(c.cycle.frame_id.clone()),
        |c, v| c.cycle.frame_id = v.as_str().to_string(),
        "header.frame_id of the predictions",
    ),
    // ---- node
    ParamSpec::new(
        "inputs.reliability",
        ParamKind::String,
        "",
        |c| {
            ParamValue::String(
                match c.reliability {
                    Reliability::Reliable => "reliable",
                    Reliability::BestEffort => "best_effort",
                }
                .into(),
            )
        },
        |c, v| {
            c.reliability = match v.as_str() {
                "reliable" => Reliability::Reliable,
                _ => Reliability::BestEffort,
            }
        },
        "QoS reliability of the input subscriptions: best_effort (sensor data, REP-2003: matches reliable and best-effort publishers) or reliable (matches reliable publishers only); read-only after start",
    )
    .choices(&["reliable", "best_effort"])
    .read_only(),
    count!("inputs.depth", input_depth, "keep-last depth of the input subscriptions; read-only after start")
        .range(1.0, 10000.0)
        .read_only(),
    count!("output.depth", output_depth, "keep-last depth of the lift_prediction publisher (reliable, volatile); read-only after start")
        .range(1.0, 10000.0)
        .read_only(),
    double!("curve.reference_speed", "m/s", curve.reference_speed, "flow speed at which lift_curve is computed").range(1e-3, 1e3),
    double!("curve.alpha_min", "rad", curve.alpha_min, "first angle of attack of lift_curve").range(-89.0 * DEG, 89.0 * DEG),
    double!("curve.alpha_max", "rad", curve.alpha_max, "last angle of attack of lift_curve (>= curve.alpha_min)").range(-89.0 * DEG, 89.0 * DEG),
    double!("curve.alpha_step", "rad", curve.alpha_step, "angle step of lift_curve (at most 10000 points)").range(1e-4, 1.0),
    ParamSpec::new(
        "use_sim_time",
        ParamKind::Bool,
        "",
        |c| ParamValue::Bool(c.use_sim_time),
        |c, v| c.use_sim_time = v.as_bool(),
        "use the time of /clock (rosgraph_msgs/Clock) as the node's ROS time",
    ),
    // ---- node: kinematic inputs (issue 10)
    choice!("inputs.mode", inputs_mode, InputsMode, "scalar: flow_speed and angle_of_attack; kinematic: velocity, current and joint_states with the fin pose (fin.*); read-only after start")
        .choices(InputsMode::ALL)
        .read_only(),
    ParamSpec::new(
        "fin.joint",
        ParamKind::String,
        "",
        |c| ParamValue::String(c.fin_joint.clone()),
        |c, v| c.fin_joint = v.as_str().to_string(),
        "kinematic inputs: the joint in joint_states whose position is the fin's deflection about its span axis",
    ),
    ParamSpec::new(
        "fin.position",
        ParamKind::DoubleArray,
        "m",
        |c| ParamValue::DoubleArray(c.fin.position.to_vec()),
        |c, v| c.fin.position = vec3(v),
        "kinematic inputs: origin of the fin frame (root quarter-chord point) in the vehicle body frame, [x, y, z]",
    )
    .range(-1e4, 1e4)
    .length(3),
    ParamSpec::new(
        "fin.orientation_rpy",
        ParamKind::DoubleArray,
        "rad",
        |c| ParamValue::DoubleArray(c.fin.orientation_rpy.to_vec()),
        |c, v| c.fin.orientation_rpy = vec3(v),
        "kinematic inputs: roll, pitch, yaw of the neutral fin frame in the body frame (R = Rz(yaw) Ry(pitch) Rx(roll), as tf2)",
    )
    .range(-7.0, 7.0)
    .length(3),
    // ---- model: build cost (issue 9)
    double!("numerics.build_budget", "s", build_budget, "largest estimated model build accepted, CPU seconds of the reference 2-core machine (model::cost; about 1 for the default flipper); a geometry estimated above it is refused before building, naming the costly parameters; 0 = no limit")
        .range(0.0, 1e6),
    // ---- node: start-up (issue 11)
    ParamSpec::new(
        "model_cache.enabled",
        ParamKind::Bool,
        "",
        |c| ParamValue::Bool(c.model_cache.enabled),
        |c, v| c.model_cache.enabled = v.as_bool(),
        "keep built speed tables on disk (model_cache.dir) and start from them when valid; read-only after start",
    )
    .read_only(),
    ParamSpec::new(
        "model_cache.dir",
        ParamKind::String,
        "",
        |c| ParamValue::String(c.model_cache.dir.clone()),
        |c, v| c.model_cache.dir = v.as_str().to_string(),
        "directory of the speed-table cache; empty: $XDG_CACHE_HOME/flipper_lift, else ~/.cache/flipper_lift; read-only after start",
    )
    .read_only(),
    ParamSpec::new(
        "model_cache.direct_while_building",
        ParamKind::Bool,
        "",
        |c| ParamValue::Bool(c.model_cache.direct_while_building),
        |c, v| c.model_cache.direct_while_building = v.as_bool(),
        "while the speed table of a geometry not in the model cache is built (a first start, a new geometry), predict by the direct computation of the same model (milliseconds a prediction, within the table's 1e-4 in C_L) instead of waiting for the table; false: the node comes up, and a geometry change is answered, only with its table (outputs bit-reproducible from the first prediction)",
    ),
];

/// Every parameter, in the order they are listed.
pub fn all_specs() -> impl Iterator<Item = &'static ParamSpec> {
    PARAMS.iter()
}

/// Looks a parameter up by name.
pub fn spec(name: &str) -> Option<&'static ParamSpec> {
    PARAMS.iter().find(|s| s.name == name)
}

impl Config {
    /// A new configuration from `self` with `assignments` applied in order (each checked
    /// against its declaration), then checked as a whole ([`ModelParams::validate`] and the
    /// lift-curve grid). Unknown names are errors; `self` is never changed.
    pub fn with(&self, assignments: &[(String, ParamValue)]) -> Result<Config, ParamError> {
        let mut c = self.clone();
        for (n, v) in assignments {
            let s = spec(n).ok_or_else(|| ParamError::Unknown(n.clone()))?;
            let v = check_value(s, v)?;
            (s.set)(&mut c, &v);
        }
        c.validate()?;
        Ok(c)
    }

    /// The whole-configuration checks: the model's own, the estimated build cost against
    /// `numerics.build_budget` (before anything is built), then the lift-curve grid.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.model.validate().map_err(|e| ParamError::Invalid(e.to_string()))?;
        crate::model::cost::estimate(&self.model)
            .check(self.build_budget)
            .map_err(|e| ParamError::Invalid(e.to_string()))?;
        if self.curve.alpha_max < self.curve.alpha_min {
            return Err(ParamError::Invalid(format!(
                "curve.alpha_max ({}) must be >= curve.alpha_min ({})",
                self.curve.alpha_max, self.curve.alpha_min
            )));
        }
        if (self.curve.alpha_max - self.curve.alpha_min) / self.curve.alpha_step > 10000.0 {
            return Err(ParamError::Invalid(
                "lift_curve would have more than 10000 points: raise curve.alpha_step".into(),
            ));
        }
        Ok(())
    }

    /// The current value of any parameter.
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        spec(name).map(|s| (s.get)(self))
    }

    /// Timer rate when in timer mode.
    pub fn timer_rate(&self) -> Option<f64> {
        match self.cycle.mode {
            CycleMode::Timer { rate_hz } => Some(rate_hz),
            CycleMode::OnInput => None,
        }
    }
}

/// For the explicitly given `names`, one line for each that this configuration's geometry
/// does not use, e.g. `wing.taper_ratio is ignored: wing.planform is elliptic` (each name
/// once, in the order given).
pub fn ignored_by_geometry<S: AsRef<str>>(config: &Config, names: &[S]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    for n in names {
        let n = n.as_ref();
        if seen.contains(&n) {
            continue;
        }
        seen.push(n);
        if let Some(reason) = spec(n).and_then(|s| s.ignored_when).and_then(|f| f(config)) {
            out.push(format!("{n} is ignored: {reason}"));
        }
    }
    out
}

/// The declarations as a Markdown table (name, type, unit, default, range or choices,
/// description), for the README and `docs/`.
pub fn markdown_table() -> String {
    let d = Config::default();
    let mut s =
        String::from("| name | type | unit | default | range / choices | description |\n|---|---|---|---|---|---|\n");
    for p in PARAMS {
        let bounds = if !p.choices.is_empty() {
            p.choices
                .iter()
                .map(|c| format!("`{c}`"))
                .collect::<Vec<_>>()
                .join(", ")
        } else if let Some((lo, hi)) = p.range {
            format!("[{lo}, {hi}]")
        } else {
            String::new()
        };
        let mut desc = p.description.replace('|', "\\|");
        if p.read_only {
            desc.push_str(" (read-only)");
        }
        let default = match (p.get)(&d) {
            ParamValue::String(x) if x.is_empty() => "\"\"".to_string(),
            v => v.to_string(),
        };
        s.push_str(&format!(
            "| `{}` | {} | {} | `{}` | {} | {} |\n",
            p.name,
            p.kind.name(),
            p.unit,
            default,
            bounds,
            desc
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_declaration_round_trips_get_set() {
        let c = Config::default();
        for s in PARAMS {
            let v = (s.get)(&c);
            let d = c
                .with(&[(s.name.to_string(), v.clone())])
                .unwrap_or_else(|e| panic!("{}: {e}", s.name));
            assert_eq!(d, c, "{}", s.name);
            assert!(!s.description.is_empty(), "{}", s.name);
            assert_eq!(d.get(s.name), Some(v), "{}", s.name);
        }
    }

    #[test]
    fn names_are_unique_and_types_match_the_getters() {
        let c = Config::default();
        for (i, s) in PARAMS.iter().enumerate() {
            assert!(
                PARAMS[..i].iter().all(|o| o.name != s.name),
                "{} declared twice",
                s.name
            );
            // the getter's value passes the declaration's own check unchanged
            assert_eq!(check_value(s, &(s.get)(&c)).as_ref(), Ok(&(s.get)(&c)), "{}", s.name);
        }
    }

    #[test]
    fn a_set_value_is_read_back_for_each_kind() {
        // Values different from the defaults, written by hand, read back through get.
        let c = Config::default();
        let s = |x: &str| ParamValue::String(x.into());
        let cases: Vec<Vec<(&str, ParamValue)>> = vec![
            vec![("wing.semi_span", ParamValue::Double(2.5))],
            vec![
                ("wing.planform", s("tapered")),
                ("wing.taper_ratio", ParamValue::Double(0.3)),
            ],
            // a consistent table (the model validates the table as a whole)
            vec![
                ("wing.planform", s("table")),
                (
                    "wing.chord_table.span_fraction",
                    ParamValue::DoubleArray(vec![0.0, 0.4, 1.0]),
                ),
                (
                    "wing.chord_table.chord_fraction",
                    ParamValue::DoubleArray(vec![1.0, 0.9, 0.5]),
                ),
            ],
            vec![("wing.mount", s("wall"))],
            vec![
                ("bumps.spacing", s("span")),
                ("bumps.wavelength", ParamValue::Double(0.2)),
            ],
            vec![("bumps.wavenumber", ParamValue::Integer(20))],
            vec![("drag.profile_coefficient", ParamValue::Double(0.02))],
            vec![("drag.post_stall_max", ParamValue::Double(1.2))],
            vec![("cycle.mode", s("timer"))],
            vec![("cycle.rate_hz", ParamValue::Double(25.0))],
            vec![("inputs.depth", ParamValue::Integer(3))],
            vec![("use_sim_time", ParamValue::Bool(true))],
            vec![("output.frame_id", s("fin"))],
        ];
        for group in &cases {
            let a: Vec<(String, ParamValue)> = group.iter().map(|(n, v)| (n.to_string(), v.clone())).collect();
            let d = c.with(&a).unwrap_or_else(|e| panic!("{group:?}: {e}"));
            for (n, v) in group {
                assert_eq!(d.get(n).as_ref(), Some(v), "{n}");
                assert_ne!(
                    c.get(n).as_ref(),
                    Some(v),
                    "{n}: pick a value that differs from the default"
                );
            }
        }
        let d = c
            .with(&[
                ("cycle.rate_hz".into(), ParamValue::Double(25.0)),
                ("cycle.mode".into(), ParamValue::String("timer".into())),
            ])
            .unwrap();
        assert_eq!(d.timer_rate(), Some(25.0));
        assert_eq!(d.model.wing.planform, Planform::Elliptic);
    }

    #[test]
    // exact: a value given is stored as given
    #[allow(clippy::float_cmp)]
    fn refusals_name_the_parameter() {
        let c = Config::default();
        let cases: &[(&str, ParamValue, &str)] = &[
            ("wing.semi_span", ParamValue::Double(-1.0), "out of range"),
            ("wing.semi_span", ParamValue::Double(f64::NAN), "out of range"),
            ("wing.semi_span", ParamValue::String("x".into()), "type double"),
            ("wing.planform", ParamValue::String("round".into()), "not one of"),
            (
                "wing.chord_table.span_fraction",
                ParamValue::Double(0.5),
                "type double_array",
            ),
            (
                "wing.chord_table.span_fraction",
                ParamValue::DoubleArray(vec![0.0, 1.5]),
                "out of range",
            ),
            (
                "wing.chord_table.chord_fraction",
                ParamValue::DoubleArray(vec![1.0; MAX + 1]),
                "at most",
            ),
            ("use_sim_time", ParamValue::Integer(1), "type bool"),
            ("bumps.wavenumber", ParamValue::Double(3.0), "type integer"),
            ("fin.position", ParamValue::DoubleArray(vec![0.0, 1.0]), "exactly 3"),
            (
                "fin.orientation_rpy",
                ParamValue::DoubleArray(vec![0.0; 4]),
                "exactly 3",
            ),
            ("inputs.mode", ParamValue::String("twist".into()), "not one of"),
        ];
        const MAX: usize = super::super::MAX_ARRAY_LEN;
        for (n, v, why) in cases {
            let e = c.with(&[(n.to_string(), v.clone())]).unwrap_err().to_string();
            assert!(e.contains(n) && e.contains(why), "{n} = {v}: {e}");
        }
        let e = c.with(&[("nope".into(), ParamValue::Double(1.0))]).unwrap_err();
        assert!(e.to_string().contains("nope"));
        let e = c
            .with(&[("curve.alpha_max".into(), ParamValue::Double(-0.1))])
            .unwrap_err();
        assert!(e.to_string().contains("alpha_min"), "{e}");
        // a vector of 3 is stored element by element
        let k = c
            .with(&[
                ("inputs.mode".into(), ParamValue::String("kinematic".into())),
                ("fin.position".into(), ParamValue::DoubleArray(vec![-1.2, 0.3, 0.0])),
                ("fin.orientation_rpy".into(), ParamValue::IntegerArray(vec![0, 0, 1])),
            ])
            .unwrap();
        assert_eq!(k.inputs_mode, InputsMode::Kinematic);
        assert_eq!(k.fin.position, [-1.2, 0.3, 0.0]);
        assert_eq!(k.fin.orientation_rpy, [0.0, 0.0, 1.0]);
    }

    #[test]
    fn ignored_names_say_why_once() {
        let c = Config::default();
        let names = [
            "wing.taper_ratio",
            "bumps.wavelength",
            "wing.taper_ratio",
            "wing.semi_span",
        ];
        assert_eq!(
            ignored_by_geometry(&c, &names),
            vec![
                "wing.taper_ratio is ignored: wing.planform is elliptic".to_string(),
                "bumps.wavelength is ignored: bumps.spacing is theta".to_string(),
            ]
        );
        let t = c
            .with(&[
                ("wing.planform".into(), ParamValue::String("tapered".into())),
                ("bumps.spacing".into(), ParamValue::String("span".into())),
            ])
            .unwrap();
        assert_eq!(
            ignored_by_geometry(&t, &["wing.taper_ratio", "bumps.wavelength", "bumps.wavenumber"]),
            vec!["bumps.wavenumber is ignored: bumps.spacing is span".to_string()]
        );
    }

    #[test]
    fn markdown_table_has_one_row_per_declaration() {
        let t = markdown_table();
        assert_eq!(t.lines().count(), PARAMS.len() + 2);
        assert!(
            t.contains("| `wing.planform` | string |  | `elliptic` | `elliptic`, `rectangular`, `tapered`, `table` |")
        );
        assert!(
            t.contains("| `wing.semi_span` | double | m | `3.6` | [0.001, 1000] |"),
            "{t}"
        );
    }

    #[test]
    fn curve_grid_includes_the_end() {
        let a = Config::default().curve.alphas();
        assert_eq!(a.len(), 61);
        assert!((a[60] - 30.0 * DEG).abs() < 1e-12);
    }
}
