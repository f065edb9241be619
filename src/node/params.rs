//! The node's parameters: the whole [`Config`] (model, cycle and the node's own settings)
//! declared once in [`crate::params::decl::PARAMS`]; this module keeps the node's names
//! for it and loads it from the ROS arguments.

pub use crate::params::decl::{all_specs, spec, Config as NodeConfig, CurveSpec, Reliability};
use crate::params::load::{load, Loaded, Source};
use crate::params::{parse_value_text, ParamError, ParamValue};

/// Names that cannot change once the node runs (they shape DDS entities): the declarations
/// marked read-only (a unit test checks that the two agree).
pub const READ_ONLY: &[&str] = &[
    "inputs.reliability",
    "inputs.depth",
    "output.depth",
    "inputs.mode",
    "model_cache.enabled",
    "model_cache.dir",
];

/// Parses `-p NAME:=VALUE` text for any node parameter.
pub fn parse_cli_value(name: &str, text: &str) -> Result<ParamValue, ParamError> {
    let s = spec(name).ok_or_else(|| ParamError::Unknown(name.to_string()))?;
    parse_value_text(s, text)
}

/// The parameters of the node from its ROS arguments: every `--params-file` and `-p` in
/// command-line order, resolved as rcl does for the node's fully qualified name. The
/// caller logs [`Loaded::warnings`] (undeclared names, once).
///
/// Without any `--params-file`, the default file comes first
/// ([`crate::params::default_params_file_here`]: the install prefix's, as `ros2 run` starts
/// the node, or the checkout's), so `-p` still overrides it.
pub fn load_ros(ros: &super::args::RosArgs) -> Result<Loaded, ParamError> {
    let mut sources = ros.param_sources();
    if !sources
        .iter()
        .any(|s| matches!(s, Source::File(_) | Source::Text { .. }))
    {
        if let Some(f) = crate::params::default_params_file_here() {
            sources.insert(0, Source::File(f));
        }
    }
    load(&ros.fqn(), &NodeConfig::default(), &sources)
}

/// The parameters from params-file texts (for node `fqn`) and `-p` pairs: the files first,
/// then `-p`, as [`load_ros`] does for arguments in that order. Undeclared names in the
/// files are ignored (see [`load_ros`] to get them); returns the declared names given.
pub fn initial_config(
    files: &[(String, String)],
    cli: &[(String, String)],
    fqn: &str,
) -> Result<(NodeConfig, Vec<(String, ParamValue)>), ParamError> {
    let sources: Vec<Source> = files
        .iter()
        .map(|(name, text)| Source::Text {
            name: name.clone(),
            text: text.clone(),
        })
        .chain(cli.iter().map(|(n, t)| Source::RosParam(format!("{n}:={t}"))))
        .collect();
    let l = load(fqn, &NodeConfig::default(), &sources)?;
    Ok((l.config, l.given))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn read_only_matches_the_declarations() {
        let marked: Vec<&str> = all_specs().filter(|s| s.read_only).map(|s| s.name).collect();
        assert_eq!(marked, READ_ONLY);
    }

    #[test]
    fn initial_config_files_then_p() {
        let f = (
            "f.yaml".to_string(),
            "/ns/flipper_lift:\n  ros__parameters:\n    cycle:\n      mode: timer\n      rate_hz: 20\n    junk: 1\n"
                .to_string(),
        );
        let (c, given) = initial_config(
            std::slice::from_ref(&f),
            &[("cycle.rate_hz".into(), "50".into())],
            "/ns/flipper_lift",
        )
        .unwrap();
        assert_eq!(c.timer_rate(), Some(50.0));
        assert_eq!(given.len(), 2);
        let (c, _) = initial_config(&[f], &[], "/flipper_lift").unwrap();
        assert_eq!(c.timer_rate(), None);
        assert!(initial_config(&[], &[("nope".into(), "1".into())], "/flipper_lift").is_err());
    }
}
