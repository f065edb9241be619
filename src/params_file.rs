//! ROS 2 params files (`--params-file`, `--params FILE`): YAML text to dotted parameters.
//!
//! Layout, as rclcpp reads it:
//! ```yaml
//! /flipper_lift:            # or flipper_lift, /ns/flipper_lift, /** (all nodes)
//!   ros__parameters:
//!     wing:
//!       semi_span: 3.6      # nested keys give the dotted name wing.semi_span
//! ```
//! Only text in, values out: reading the file is the caller's job.

use crate::params::{ParamError, ParamValue};
use yaml_rust2::{Yaml, YamlLoader};

/// Does the params-file key `key` select the node with fully qualified name `fqn`
/// (e.g. `/flipper_lift` or `/ns/flipper_lift`)? Supports `/**`, `**`, and names with or
/// without the leading slash; `/**/name` matches the name in any namespace.
pub fn key_matches_node(key: &str, fqn: &str) -> bool {
    let k = key.trim();
    if k == "/**" || k == "**" {
        return true;
    }
    let norm = |s: &str| format!("/{}", s.trim_start_matches('/'));
    let k = norm(k);
    let f = norm(fqn);
    if k == f {
        return true;
    }
    if let Some(name) = k.strip_prefix("/**/") {
        return f.rsplit('/').next() == Some(name);
    }
    false
}

/// Parses a params file and returns the parameters for node `fqn`, in file order (later
/// sections override earlier ones when applied in order).
pub fn parse_params_file(text: &str, fqn: &str) -> Result<Vec<(String, ParamValue)>, ParamError> {
    let docs = YamlLoader::load_from_str(text).map_err(|e| ParamError::File(format!("not valid YAML: {e}")))?;
    let mut out = Vec::new();
    for doc in &docs {
        let top = match doc {
            Yaml::Hash(h) => h,
            Yaml::Null => continue,
            _ => return Err(ParamError::File("the top level must be a map of node names".into())),
        };
        for (k, v) in top {
            let key = k
                .as_str()
                .ok_or_else(|| ParamError::File(format!("node key {k:?} is not a string")))?;
            if !key_matches_node(key, fqn) {
                continue;
            }
            let body = v
                .as_hash()
                .ok_or_else(|| ParamError::File(format!("'{key}' must hold a map with ros__parameters")))?;
            for (bk, bv) in body {
                match bk.as_str() {
                    Some("ros__parameters") => flatten("", bv, &mut out)?,
                    Some(other) => {
                        return Err(ParamError::File(format!(
                            "'{key}' holds '{other}'; only ros__parameters is understood"
                        )))
                    }
                    None => return Err(ParamError::File(format!("'{key}' holds a non-string key"))),
                }
            }
        }
    }
    Ok(out)
}

fn flatten(prefix: &str, y: &Yaml, out: &mut Vec<(String, ParamValue)>) -> Result<(), ParamError> {
    match y {
        Yaml::Hash(h) => {
            for (k, v) in h {
                let name = match k {
                    Yaml::String(s) => s.clone(),
                    Yaml::Integer(i) => i.to_string(),
                    other => {
                        return Err(ParamError::File(format!(
                            "key {other:?} under '{prefix}' is not a string"
                        )))
                    }
                };
                let full = if prefix.is_empty() {
                    name
                } else {
                    format!("{prefix}.{name}")
                };
                flatten(&full, v, out)?;
            }
            Ok(())
        }
        Yaml::Null if prefix.is_empty() => Ok(()),
        _ => {
            let v = scalar(prefix, y)?;
            out.push((prefix.to_string(), v));
            Ok(())
        }
    }
}

fn scalar(name: &str, y: &Yaml) -> Result<ParamValue, ParamError> {
    Ok(match y {
        Yaml::Boolean(b) => ParamValue::Bool(*b),
        Yaml::Integer(i) => ParamValue::Integer(*i),
        Yaml::Real(s) => ParamValue::Double(
            y.as_f64()
                .ok_or_else(|| ParamError::File(format!("'{name}': '{s}' is not a number")))?,
        ),
        Yaml::String(s) => ParamValue::String(s.clone()),
        Yaml::Null => return Err(ParamError::File(format!("'{name}' has no value"))),
        Yaml::Array(_) => {
            return Err(ParamError::File(format!(
                "'{name}': arrays are not used by flipper_lift"
            )))
        }
        _ => return Err(ParamError::File(format!("'{name}' has a value that is not a scalar"))),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_keys_become_dotted_names() {
        let text = "/flipper_lift:\n  ros__parameters:\n    wing:\n      semi_span: 3.6\n    bumps:\n      wavenumber: 36\n    stall:\n      calibration_mode: fixed_speed\n/other:\n  ros__parameters:\n    wing:\n      semi_span: 1.0\n";
        let v = parse_params_file(text, "/flipper_lift").unwrap();
        assert_eq!(
            v,
            vec![
                ("wing.semi_span".to_string(), ParamValue::Double(3.6)),
                ("bumps.wavenumber".to_string(), ParamValue::Integer(36)),
                (
                    "stall.calibration_mode".to_string(),
                    ParamValue::String("fixed_speed".into())
                ),
            ]
        );
        assert_eq!(parse_params_file(text, "/other").unwrap().len(), 1);
        assert!(parse_params_file(text, "/nobody").unwrap().is_empty());
    }

    #[test]
    fn wildcards_and_namespaces() {
        assert!(key_matches_node("/**", "/a/b"));
        assert!(key_matches_node("flipper_lift", "/flipper_lift"));
        assert!(key_matches_node("/**/flipper_lift", "/ns/flipper_lift"));
        assert!(!key_matches_node("/flipper_lift", "/ns/flipper_lift"));
    }

    #[test]
    fn malformed_files_are_errors() {
        assert!(parse_params_file("/flipper_lift: [1, 2", "/flipper_lift").is_err());
        assert!(parse_params_file("- 1\n- 2\n", "/flipper_lift").is_err());
        assert!(parse_params_file("/flipper_lift:\n  params:\n    a: 1\n", "/flipper_lift").is_err());
        assert!(parse_params_file("/flipper_lift:\n  ros__parameters:\n    a: [1, 2]\n", "/flipper_lift").is_err());
    }
}
