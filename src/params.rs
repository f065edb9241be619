//! The parameter registry: every user-facing parameter's dotted name, type, unit,
//! description and bounds, and how it maps onto [`ModelParams`].
//!
//! One table serves the params files, `--set NAME=VALUE` on the command line and the ROS 2
//! parameters of the node, so the three can never disagree. Names are fixed (users rely on
//! them); units are SI and angles radians (REP-103).

use crate::model::{BumpMode, CalibrationMode, ModelParams};
use thiserror::Error;

/// A parameter value, as in ROS 2 (`rcl_interfaces/ParameterValue`) restricted to what
/// flipper_lift uses.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Bool(bool),
    Integer(i64),
    Double(f64),
    String(String),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Integer(i) => write!(f, "{i}"),
            ParamValue::Double(d) => write!(f, "{d}"),
            ParamValue::String(s) => write!(f, "{s}"),
        }
    }
}

/// The type of a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    Bool,
    Integer,
    Double,
    String,
}

impl ParamKind {
    /// Lower-case name, as in error messages.
    pub fn name(self) -> &'static str {
        match self {
            ParamKind::Bool => "bool",
            ParamKind::Integer => "integer",
            ParamKind::Double => "double",
            ParamKind::String => "string",
        }
    }
}

/// One parameter's description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Dotted name, e.g. `wing.semi_span`.
    pub name: &'static str,
    /// Type.
    pub kind: ParamKind,
    /// Unit (SI), or "" for dimensionless.
    pub unit: &'static str,
    /// Inclusive numeric bounds (for Double and Integer), checked when set.
    pub range: Option<(f64, f64)>,
    /// For strings: the allowed values.
    pub choices: &'static [&'static str],
    /// One-line description.
    pub description: &'static str,
}

/// Why a parameter could not be read or set.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum ParamError {
    #[error("unknown parameter '{0}'")]
    Unknown(String),
    #[error("parameter '{name}' must be of type {expected}, got '{got}'")]
    WrongType {
        name: String,
        expected: &'static str,
        got: String,
    },
    #[error("parameter '{name}' = {value} is out of range [{min}, {max}]")]
    OutOfRange {
        name: String,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("parameter '{name}' = '{value}' is not one of {choices:?}")]
    BadChoice {
        name: String,
        value: String,
        choices: &'static [&'static str],
    },
    #[error("'{0}' is not of the form NAME=VALUE")]
    BadAssignment(String),
    #[error("params file: {0}")]
    File(String),
    #[error("{0}")]
    Invalid(String),
}

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The model's parameters (everything [`ModelParams`] holds that users set).
pub const MODEL_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "wing.semi_span",
        kind: ParamKind::Double,
        unit: "m",
        range: Some((1e-3, 1e3)),
        choices: &[],
        description: "semi-span s: root to tip of one flipper",
    },
    ParamSpec {
        name: "wing.root_chord",
        kind: ParamKind::Double,
        unit: "m",
        range: Some((1e-4, 1e3)),
        choices: &[],
        description: "root chord c0 of the smooth elliptic planform",
    },
    ParamSpec {
        name: "wing.thickness_ratio",
        kind: ParamKind::Double,
        unit: "",
        range: Some((1e-3, 0.499)),
        choices: &[],
        description: "thickness ratio t0/c0 of the smooth wing (constant along the span)",
    },
    ParamSpec {
        name: "bumps.amplitude",
        kind: ParamKind::Double,
        unit: "",
        range: Some((0.0, 0.999)),
        choices: &[],
        description: "bump amplitude eta relative to the local chord (0 = smooth wing)",
    },
    ParamSpec {
        name: "bumps.wavenumber",
        kind: ParamKind::Integer,
        unit: "",
        range: Some((1.0, crate::model::MAX_WAVENUMBER as f64)),
        choices: &[],
        description: "bump wavenumber k of S = cos(k theta): k/2 bumps across the full span",
    },
    ParamSpec {
        name: "fluid.density",
        kind: ParamKind::Double,
        unit: "kg/m^3",
        range: Some((1e-3, 1e5)),
        choices: &[],
        description: "fluid density rho (enters the lift in newtons only)",
    },
    ParamSpec {
        name: "fluid.kinematic_viscosity",
        kind: ParamKind::Double,
        unit: "m^2/s",
        range: Some((1e-9, 1.0)),
        choices: &[],
        description: "kinematic viscosity nu (enters the Stratford criterion through Re)",
    },
    ParamSpec {
        name: "stall.calibration_angle",
        kind: ParamKind::Double,
        unit: "rad",
        range: Some((0.1 * DEG, 60.0 * DEG)),
        choices: &[],
        description: "alpha_cal: the smooth wing's stall angle, which calibrates the separation thresholds",
    },
    ParamSpec {
        name: "stall.calibration_mode",
        kind: ParamKind::String,
        unit: "",
        range: None,
        choices: &["current_speed", "fixed_speed"],
        description:
            "current_speed: thresholds at the current flow speed; fixed_speed: thresholds at stall.calibration_speed",
    },
    ParamSpec {
        name: "stall.calibration_speed",
        kind: ParamKind::Double,
        unit: "m/s",
        range: Some((1e-3, 1e3)),
        choices: &[],
        description: "U_cal: calibration speed used in fixed_speed mode",
    },
    ParamSpec {
        name: "stall.post_stall_lift_coefficient",
        kind: ParamKind::Double,
        unit: "",
        range: Some((0.0, 3.0)),
        choices: &[],
        description: "C_l,post: section lift coefficient of a stalled section",
    },
    ParamSpec {
        name: "stall.onset_fraction",
        kind: ParamKind::Double,
        unit: "",
        range: Some((1e-4, 0.5)),
        choices: &[],
        description: "stall fraction that defines alpha_onset",
    },
    ParamSpec {
        name: "stall.full_fraction",
        kind: ParamKind::Double,
        unit: "",
        range: Some((0.5, 0.9999)),
        choices: &[],
        description: "stall fraction that defines alpha_full",
    },
    ParamSpec {
        name: "stall.speed_floor",
        kind: ParamKind::Double,
        unit: "m/s",
        range: Some((1e-3, 10.0)),
        choices: &[],
        description: "below this flow speed stall is evaluated at the floor and the result is flagged",
    },
    ParamSpec {
        name: "numerics.modes",
        kind: ParamKind::Integer,
        unit: "",
        range: Some((0.0, 4096.0)),
        choices: &[],
        description: "number N of lifting-line sine modes; 0 = automatic (max(8k+16, 64))",
    },
    ParamSpec {
        name: "numerics.stations",
        kind: ParamKind::Integer,
        unit: "",
        range: Some((0.0, 20000.0)),
        choices: &[],
        description: "number M of spanwise stations; 0 = automatic (max(24k, 720))",
    },
    ParamSpec {
        name: "numerics.max_speed",
        kind: ParamKind::Double,
        unit: "m/s",
        range: Some((0.1, 1000.0)),
        choices: &[],
        description: "highest flow speed of the per-cycle speed table; above it stall is evaluated there and flagged",
    },
];

/// Looks a spec up by name in a table.
pub fn find_spec<'a>(table: &'a [ParamSpec], name: &str) -> Option<&'a ParamSpec> {
    table.iter().find(|s| s.name == name)
}

/// Checks a value against its spec (type, range, choices) and returns it normalised
/// (an integer given for a double becomes a double).
pub fn check_value(spec: &ParamSpec, value: &ParamValue) -> Result<ParamValue, ParamError> {
    let wrong = || ParamError::WrongType {
        name: spec.name.to_string(),
        expected: spec.kind.name(),
        got: value.to_string(),
    };
    let v = match (spec.kind, value) {
        (ParamKind::Bool, ParamValue::Bool(b)) => ParamValue::Bool(*b),
        (ParamKind::Integer, ParamValue::Integer(i)) => ParamValue::Integer(*i),
        (ParamKind::Double, ParamValue::Double(d)) => ParamValue::Double(*d),
        (ParamKind::Double, ParamValue::Integer(i)) => ParamValue::Double(*i as f64),
        (ParamKind::String, ParamValue::String(s)) => ParamValue::String(s.clone()),
        _ => return Err(wrong()),
    };
    let num = match &v {
        ParamValue::Integer(i) => Some(*i as f64),
        ParamValue::Double(d) => Some(*d),
        _ => None,
    };
    if let (Some(x), Some((lo, hi))) = (num, spec.range) {
        if !(x.is_finite() && x >= lo && x <= hi) {
            return Err(ParamError::OutOfRange {
                name: spec.name.to_string(),
                value: x,
                min: lo,
                max: hi,
            });
        }
    }
    if let ParamValue::String(s) = &v {
        if !spec.choices.is_empty() && !spec.choices.contains(&s.as_str()) {
            return Err(ParamError::BadChoice {
                name: spec.name.to_string(),
                value: s.clone(),
                choices: spec.choices,
            });
        }
    }
    Ok(v)
}

/// Parses the text of a value given on a command line (`--set`, `-p`) into the type of
/// `spec`: `true`/`false`, integers, reals, or a string.
pub fn parse_value_text(spec: &ParamSpec, text: &str) -> Result<ParamValue, ParamError> {
    let t = text.trim();
    let wrong = || ParamError::WrongType {
        name: spec.name.to_string(),
        expected: spec.kind.name(),
        got: text.to_string(),
    };
    let v = match spec.kind {
        ParamKind::Bool => match t {
            "true" | "True" | "TRUE" => ParamValue::Bool(true),
            "false" | "False" | "FALSE" => ParamValue::Bool(false),
            _ => return Err(wrong()),
        },
        ParamKind::Integer => ParamValue::Integer(t.parse::<i64>().map_err(|_| wrong())?),
        ParamKind::Double => {
            let d = t.parse::<f64>().map_err(|_| wrong())?;
            ParamValue::Double(d)
        }
        ParamKind::String => ParamValue::String(t.trim_matches(|c| c == '"' || c == '\'').to_string()),
    };
    check_value(spec, &v)
}

/// Splits `NAME=VALUE`.
pub fn split_assignment(text: &str) -> Result<(&str, &str), ParamError> {
    match text.split_once('=') {
        Some((n, v)) if !n.trim().is_empty() => Ok((n.trim(), v)),
        _ => Err(ParamError::BadAssignment(text.to_string())),
    }
}

/// Sets one model parameter by name. The value is checked against its spec; the whole
/// geometry is checked later by [`ModelParams::validate`].
pub fn set_model_param(p: &mut ModelParams, name: &str, value: &ParamValue) -> Result<(), ParamError> {
    let spec = find_spec(MODEL_PARAMS, name).ok_or_else(|| ParamError::Unknown(name.to_string()))?;
    let v = check_value(spec, value)?;
    let d = match &v {
        ParamValue::Double(d) => *d,
        ParamValue::Integer(i) => *i as f64,
        _ => f64::NAN,
    };
    match name {
        "wing.semi_span" => p.wing.semi_span = d,
        "wing.root_chord" => p.wing.root_chord = d,
        "wing.thickness_ratio" => p.wing.thickness_ratio = d,
        "bumps.amplitude" => p.bumps.amplitude = d,
        "bumps.wavenumber" => {
            let coefficient = p.bumps.modes.first().map(|m| m.coefficient).unwrap_or(1.0);
            p.bumps.modes = vec![BumpMode {
                wavenumber: d as u32,
                coefficient,
            }];
        }
        "fluid.density" => p.fluid.density = d,
        "fluid.kinematic_viscosity" => p.fluid.kinematic_viscosity = d,
        "stall.calibration_angle" => p.stall.calibration_angle = d,
        "stall.calibration_mode" => {
            if let ParamValue::String(s) = &v {
                // check_value has already limited s to the choices
                p.stall.calibration_mode = CalibrationMode::parse(s).unwrap_or(p.stall.calibration_mode);
            }
        }
        "stall.calibration_speed" => p.stall.calibration_speed = d,
        "stall.post_stall_lift_coefficient" => p.stall.post_stall_lift_coefficient = d,
        "stall.onset_fraction" => p.stall.onset_fraction = d,
        "stall.full_fraction" => p.stall.full_fraction = d,
        "stall.speed_floor" => p.stall.speed_floor = d,
        "numerics.modes" => p.numerics.modes = d as usize,
        "numerics.stations" => p.numerics.stations = d as usize,
        "numerics.max_speed" => p.numerics.max_speed = d,
        _ => return Err(ParamError::Unknown(name.to_string())),
    }
    Ok(())
}

/// Reads one model parameter by name.
pub fn get_model_param(p: &ModelParams, name: &str) -> Option<ParamValue> {
    let d = ParamValue::Double;
    Some(match name {
        "wing.semi_span" => d(p.wing.semi_span),
        "wing.root_chord" => d(p.wing.root_chord),
        "wing.thickness_ratio" => d(p.wing.thickness_ratio),
        "bumps.amplitude" => d(p.bumps.amplitude),
        "bumps.wavenumber" => ParamValue::Integer(p.bumps.modes.first().map(|m| m.wavenumber as i64).unwrap_or(1)),
        "fluid.density" => d(p.fluid.density),
        "fluid.kinematic_viscosity" => d(p.fluid.kinematic_viscosity),
        "stall.calibration_angle" => d(p.stall.calibration_angle),
        "stall.calibration_mode" => ParamValue::String(p.stall.calibration_mode.as_str().to_string()),
        "stall.calibration_speed" => d(p.stall.calibration_speed),
        "stall.post_stall_lift_coefficient" => d(p.stall.post_stall_lift_coefficient),
        "stall.onset_fraction" => d(p.stall.onset_fraction),
        "stall.full_fraction" => d(p.stall.full_fraction),
        "stall.speed_floor" => d(p.stall.speed_floor),
        "numerics.modes" => ParamValue::Integer(p.numerics.modes as i64),
        "numerics.stations" => ParamValue::Integer(p.numerics.stations as i64),
        "numerics.max_speed" => d(p.numerics.max_speed),
        _ => return None,
    })
}

/// Applies a list of (name, value) to model parameters, then validates the whole set.
/// Names not in [`MODEL_PARAMS`] are returned untouched for the caller (e.g. node parameters).
pub fn apply_model_params(
    base: &ModelParams,
    assignments: &[(String, ParamValue)],
) -> Result<(ModelParams, Vec<(String, ParamValue)>), ParamError> {
    let mut p = base.clone();
    let mut rest = Vec::new();
    for (n, v) in assignments {
        if find_spec(MODEL_PARAMS, n).is_some() {
            set_model_param(&mut p, n, v)?;
        } else {
            rest.push((n.clone(), v.clone()));
        }
    }
    p.validate().map_err(|e| ParamError::Invalid(e.to_string()))?;
    Ok((p, rest))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_model_param_round_trips() {
        let p = ModelParams::default();
        for spec in MODEL_PARAMS {
            let v = get_model_param(&p, spec.name).expect(spec.name);
            let mut q = p.clone();
            set_model_param(&mut q, spec.name, &v).unwrap_or_else(|e| panic!("{}: {e}", spec.name));
            assert_eq!(q, p, "{}", spec.name);
        }
    }

    #[test]
    fn bad_values_are_named() {
        let spec = find_spec(MODEL_PARAMS, "wing.semi_span").unwrap();
        let e = parse_value_text(spec, "abc").unwrap_err();
        assert!(e.to_string().contains("wing.semi_span"), "{e}");
        let e = parse_value_text(spec, "-1").unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        let e = parse_value_text(spec, "NaN").unwrap_err();
        assert!(e.to_string().contains("wing.semi_span"), "{e}");
        let spec = find_spec(MODEL_PARAMS, "stall.calibration_mode").unwrap();
        assert!(parse_value_text(spec, "sometimes").is_err());
        let mut p = ModelParams::default();
        assert!(matches!(
            set_model_param(&mut p, "wing.span", &ParamValue::Double(1.0)),
            Err(ParamError::Unknown(_))
        ));
    }
}

/// The cycle's parameters, shared by the node and the replay (the node declares more of
/// its own: QoS, topics, diagnostics).
pub const CYCLE_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "cycle.mode",
        kind: ParamKind::String,
        unit: "",
        range: None,
        choices: &["on_input", "timer"],
        description:
            "on_input: a prediction after each new sample of either input (once both arrived); timer: at cycle.rate_hz",
    },
    ParamSpec {
        name: "cycle.rate_hz",
        kind: ParamKind::Double,
        unit: "Hz",
        range: Some((0.1, 10000.0)),
        choices: &[],
        description: "prediction rate in timer mode",
    },
    ParamSpec {
        name: "inputs.timeout",
        kind: ParamKind::Double,
        unit: "s",
        range: Some((1e-3, 3600.0)),
        choices: &[],
        description: "an input older than this makes the prediction carry the stale status",
    },
    ParamSpec {
        name: "output.frame_id",
        kind: ParamKind::String,
        unit: "",
        range: None,
        choices: &[],
        description: "header.frame_id of the predictions",
    },
];

/// Default of `cycle.rate_hz`.
pub const DEFAULT_RATE_HZ: f64 = 100.0;

/// The cycle configuration from (name, value) pairs (names not in [`CYCLE_PARAMS`] are
/// ignored; later pairs override earlier ones). Starts from `base`.
pub fn cycle_config(
    base: &crate::cycle::CycleConfig,
    assignments: &[(String, ParamValue)],
) -> Result<crate::cycle::CycleConfig, ParamError> {
    use crate::cycle::CycleMode;
    let mut c = base.clone();
    let mut timer = matches!(c.mode, CycleMode::Timer { .. });
    let mut rate = match c.mode {
        CycleMode::Timer { rate_hz } => rate_hz,
        CycleMode::OnInput => DEFAULT_RATE_HZ,
    };
    for (n, v) in assignments {
        let Some(spec) = find_spec(CYCLE_PARAMS, n) else {
            continue;
        };
        match (spec.name, check_value(spec, v)?) {
            ("cycle.mode", ParamValue::String(s)) => timer = s == "timer",
            ("cycle.rate_hz", ParamValue::Double(d)) => rate = d,
            ("inputs.timeout", ParamValue::Double(d)) => c.timeout = d,
            ("output.frame_id", ParamValue::String(s)) => c.frame_id = s,
            _ => {}
        }
    }
    c.mode = if timer {
        CycleMode::Timer { rate_hz: rate }
    } else {
        CycleMode::OnInput
    };
    Ok(c)
}

/// Current value of a cycle parameter.
pub fn get_cycle_param(c: &crate::cycle::CycleConfig, name: &str) -> Option<ParamValue> {
    use crate::cycle::CycleMode;
    Some(match name {
        "cycle.mode" => ParamValue::String(
            match c.mode {
                CycleMode::OnInput => "on_input",
                CycleMode::Timer { .. } => "timer",
            }
            .into(),
        ),
        "cycle.rate_hz" => ParamValue::Double(match c.mode {
            CycleMode::Timer { rate_hz } => rate_hz,
            CycleMode::OnInput => DEFAULT_RATE_HZ,
        }),
        "inputs.timeout" => ParamValue::Double(c.timeout),
        "output.frame_id" => ParamValue::String(c.frame_id.clone()),
        _ => return None,
    })
}

#[cfg(test)]
mod cycle_param_tests {
    use super::*;
    use crate::cycle::{CycleConfig, CycleMode};

    #[test]
    fn cycle_params_apply_and_read_back() {
        let a = vec![
            ("cycle.mode".to_string(), ParamValue::String("timer".into())),
            ("cycle.rate_hz".to_string(), ParamValue::Integer(50)),
            ("inputs.timeout".to_string(), ParamValue::Double(0.25)),
            ("wing.semi_span".to_string(), ParamValue::Double(1.0)),
        ];
        let c = cycle_config(&CycleConfig::default(), &a).unwrap();
        assert_eq!(c.mode, CycleMode::Timer { rate_hz: 50.0 });
        assert_eq!(get_cycle_param(&c, "inputs.timeout"), Some(ParamValue::Double(0.25)));
        let bad = vec![("cycle.mode".to_string(), ParamValue::String("sometimes".into()))];
        assert!(cycle_config(&CycleConfig::default(), &bad).is_err());
    }
}
