//! The node's own parameters (QoS, lift curve, sim time) and the whole parameter set of
//! the node: [`MODEL_PARAMS`] + [`CYCLE_PARAMS`] + [`NODE_PARAMS`], one table each, so
//! descriptions, units and ranges come from one place.

use crate::cycle::{CycleConfig, CycleMode};
use crate::model::ModelParams;
use crate::params::{
    apply_model_params, check_value, cycle_config, find_spec, get_cycle_param, get_model_param, parse_value_text,
    ParamError, ParamKind, ParamSpec, ParamValue, CYCLE_PARAMS, MODEL_PARAMS,
};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Parameters of the node shell.
pub const NODE_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "inputs.reliability",
        kind: ParamKind::String,
        unit: "",
        range: None,
        choices: &["reliable", "best_effort"],
        description:
            "QoS reliability of the input subscriptions (best_effort for sensor-data publishers); read-only after start",
    },
    ParamSpec {
        name: "inputs.depth",
        kind: ParamKind::Integer,
        unit: "",
        range: Some((1.0, 10000.0)),
        choices: &[],
        description: "keep-last depth of the input subscriptions; read-only after start",
    },
    ParamSpec {
        name: "output.depth",
        kind: ParamKind::Integer,
        unit: "",
        range: Some((1.0, 10000.0)),
        choices: &[],
        description: "keep-last depth of the lift_prediction publisher (reliable, volatile); read-only after start",
    },
    ParamSpec {
        name: "curve.reference_speed",
        kind: ParamKind::Double,
        unit: "m/s",
        range: Some((1e-3, 1e3)),
        choices: &[],
        description: "flow speed at which lift_curve is computed",
    },
    ParamSpec {
        name: "curve.alpha_min",
        kind: ParamKind::Double,
        unit: "rad",
        range: Some((-89.0 * DEG, 89.0 * DEG)),
        choices: &[],
        description: "first angle of attack of lift_curve",
    },
    ParamSpec {
        name: "curve.alpha_max",
        kind: ParamKind::Double,
        unit: "rad",
        range: Some((-89.0 * DEG, 89.0 * DEG)),
        choices: &[],
        description: "last angle of attack of lift_curve (>= curve.alpha_min)",
    },
    ParamSpec {
        name: "curve.alpha_step",
        kind: ParamKind::Double,
        unit: "rad",
        range: Some((1e-4, 1.0)),
        choices: &[],
        description: "angle step of lift_curve (at most 10000 points)",
    },
    ParamSpec {
        name: "use_sim_time",
        kind: ParamKind::Bool,
        unit: "",
        range: None,
        choices: &[],
        description: "use the time of /clock (rosgraph_msgs/Clock) as the node's ROS time",
    },
];

/// Names that cannot change once the node runs (they shape DDS entities).
pub const READ_ONLY: &[&str] = &["inputs.reliability", "inputs.depth", "output.depth"];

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

/// Everything the node is configured by.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeConfig {
    pub model: ModelParams,
    pub cycle: CycleConfig,
    pub reliability: Reliability,
    pub input_depth: usize,
    pub output_depth: usize,
    pub curve: CurveSpec,
    pub use_sim_time: bool,
    /// `cycle.rate_hz`, remembered in `on_input` mode too.
    pub rate_hz: f64,
}

impl Default for NodeConfig {
    fn default() -> Self {
        NodeConfig {
            model: ModelParams::default(),
            cycle: CycleConfig::default(),
            reliability: Reliability::Reliable,
            input_depth: 10,
            output_depth: 10,
            curve: CurveSpec {
                reference_speed: 2.6,
                alpha_min: 0.0,
                alpha_max: 30.0 * DEG,
                alpha_step: 0.5 * DEG,
            },
            use_sim_time: false,
            rate_hz: crate::params::DEFAULT_RATE_HZ,
        }
    }
}

/// Every parameter of the node, in the order they are listed.
pub fn all_specs() -> impl Iterator<Item = &'static ParamSpec> {
    MODEL_PARAMS.iter().chain(CYCLE_PARAMS.iter()).chain(NODE_PARAMS.iter())
}

/// Looks up any parameter of the node.
pub fn spec(name: &str) -> Option<&'static ParamSpec> {
    find_spec(MODEL_PARAMS, name)
        .or_else(|| find_spec(CYCLE_PARAMS, name))
        .or_else(|| find_spec(NODE_PARAMS, name))
}

/// Parses `-p NAME:=VALUE` text for any node parameter (YAML-ish scalars as rcl does).
pub fn parse_cli_value(name: &str, text: &str) -> Result<ParamValue, ParamError> {
    let s = spec(name).ok_or_else(|| ParamError::Unknown(name.to_string()))?;
    parse_value_text(s, text)
}

impl NodeConfig {
    /// A new configuration from `self` with `assignments` applied (checked per
    /// parameter, then as a whole). Unknown names are errors.
    pub fn with(&self, assignments: &[(String, ParamValue)]) -> Result<NodeConfig, ParamError> {
        for (n, v) in assignments {
            let s = spec(n).ok_or_else(|| ParamError::Unknown(n.clone()))?;
            check_value(s, v)?;
        }
        let (model, rest) = apply_model_params(&self.model, assignments)?;
        let mut base_cycle = self.cycle.clone();
        if let CycleMode::Timer { .. } = base_cycle.mode {
            base_cycle.mode = CycleMode::Timer { rate_hz: self.rate_hz };
        }
        let mut cycle = cycle_config(&base_cycle, &rest)?;
        let mut rate_hz = self.rate_hz;
        for (n, v) in &rest {
            if n == "cycle.rate_hz" {
                match v {
                    ParamValue::Double(d) => rate_hz = *d,
                    ParamValue::Integer(i) => rate_hz = *i as f64,
                    _ => {}
                }
            }
        }
        if let CycleMode::Timer { .. } = cycle.mode {
            cycle.mode = CycleMode::Timer { rate_hz };
        }
        let mut c = NodeConfig {
            model,
            cycle,
            rate_hz,
            ..self.clone()
        };
        for (n, v) in &rest {
            let Some(s) = find_spec(NODE_PARAMS, n) else {
                continue;
            };
            match (s.name, check_value(s, v)?) {
                ("inputs.reliability", ParamValue::String(x)) => {
                    c.reliability = if x == "best_effort" {
                        Reliability::BestEffort
                    } else {
                        Reliability::Reliable
                    }
                }
                ("inputs.depth", ParamValue::Integer(i)) => c.input_depth = i as usize,
                ("output.depth", ParamValue::Integer(i)) => c.output_depth = i as usize,
                ("curve.reference_speed", ParamValue::Double(d)) => c.curve.reference_speed = d,
                ("curve.alpha_min", ParamValue::Double(d)) => c.curve.alpha_min = d,
                ("curve.alpha_max", ParamValue::Double(d)) => c.curve.alpha_max = d,
                ("curve.alpha_step", ParamValue::Double(d)) => c.curve.alpha_step = d,
                ("use_sim_time", ParamValue::Bool(b)) => c.use_sim_time = b,
                _ => {}
            }
        }
        if c.curve.alpha_max < c.curve.alpha_min {
            return Err(ParamError::Invalid(format!(
                "curve.alpha_max ({}) must be >= curve.alpha_min ({})",
                c.curve.alpha_max, c.curve.alpha_min
            )));
        }
        if (c.curve.alpha_max - c.curve.alpha_min) / c.curve.alpha_step > 10000.0 {
            return Err(ParamError::Invalid(
                "lift_curve would have more than 10000 points: raise curve.alpha_step".into(),
            ));
        }
        Ok(c)
    }

    /// The current value of any parameter of the node.
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        if let Some(v) = get_model_param(&self.model, name) {
            return Some(v);
        }
        if name == "cycle.rate_hz" {
            return Some(ParamValue::Double(self.rate_hz));
        }
        if let Some(v) = get_cycle_param(&self.cycle, name) {
            return Some(v);
        }
        Some(match name {
            "inputs.reliability" => ParamValue::String(
                match self.reliability {
                    Reliability::Reliable => "reliable",
                    Reliability::BestEffort => "best_effort",
                }
                .into(),
            ),
            "inputs.depth" => ParamValue::Integer(self.input_depth as i64),
            "output.depth" => ParamValue::Integer(self.output_depth as i64),
            "curve.reference_speed" => ParamValue::Double(self.curve.reference_speed),
            "curve.alpha_min" => ParamValue::Double(self.curve.alpha_min),
            "curve.alpha_max" => ParamValue::Double(self.curve.alpha_max),
            "curve.alpha_step" => ParamValue::Double(self.curve.alpha_step),
            "use_sim_time" => ParamValue::Bool(self.use_sim_time),
            _ => return None,
        })
    }

    /// Timer rate when in timer mode.
    pub fn timer_rate(&self) -> Option<f64> {
        match self.cycle.mode {
            CycleMode::Timer { rate_hz } => Some(rate_hz),
            CycleMode::OnInput => None,
        }
    }
}

/// The parameters from params-file texts (for node `fqn`) and `-p` pairs, applied in
/// order (files first, then `-p`, as rcl does). Names that are not the node's are errors.
pub fn initial_config(
    files: &[(String, String)],
    cli: &[(String, String)],
    fqn: &str,
) -> anyhow::Result<(NodeConfig, Vec<(String, ParamValue)>)> {
    use anyhow::Context;
    let mut assignments = Vec::new();
    for (path, text) in files {
        let a = crate::params_file::parse_params_file(text, fqn).with_context(|| format!("params file {path}"))?;
        assignments.extend(a);
    }
    for (n, t) in cli {
        let v = parse_cli_value(n, t).with_context(|| format!("-p {n}:={t}"))?;
        assignments.push((n.clone(), v));
    }
    let config = NodeConfig::default().with(&assignments).context("invalid parameters")?;
    Ok((config, assignments))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_node_param_reads_back_and_round_trips() {
        let c = NodeConfig::default();
        for s in all_specs() {
            let v = c.get(s.name).unwrap_or_else(|| panic!("{}", s.name));
            let d = c.with(&[(s.name.to_string(), v)]).unwrap();
            assert_eq!(d, c, "{}", s.name);
            assert!(!s.description.is_empty());
        }
    }

    #[test]
    fn refusals_have_reasons() {
        let c = NodeConfig::default();
        let e = c
            .with(&[("wing.semi_span".into(), ParamValue::Double(-1.0))])
            .unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        let e = c.with(&[("nope".into(), ParamValue::Double(1.0))]).unwrap_err();
        assert!(e.to_string().contains("nope"));
        let e = c
            .with(&[("curve.alpha_max".into(), ParamValue::Double(-0.1))])
            .unwrap_err();
        assert!(e.to_string().contains("alpha_min"), "{e}");
        assert!(c.with(&[("use_sim_time".into(), ParamValue::Integer(1))]).is_err());
    }

    #[test]
    fn curve_grid_includes_the_end() {
        let a = NodeConfig::default().curve.alphas();
        assert_eq!(a.len(), 61);
        assert!((a[60] - 30.0 * DEG).abs() < 1e-12);
    }
}
