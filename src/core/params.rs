//! The node's parameter services, middleware-neutral: requests and answers in the
//! project's own types ([`ParamValue`], [`ParamSpec`]), decided on the parameter
//! declarations. The adapters turn `rcl_interfaces` wire values into these and back
//! (`crate::node::services`); nothing here knows DDS or Zenoh.

// the parameter registry of the node (pure functions); it moves under core/ with the
// parameter rework
use crate::node::params::{all_specs, spec, NodeConfig, READ_ONLY};
use crate::params::{ParamKind, ParamSpec, ParamValue};

/// A value of a `set_parameters` request as the adapter decoded it: a value of a type
/// flipper_lift uses, or the reason it is not one (unset, byte array, unknown type code).
pub type SetValue = Result<ParamValue, String>;

/// One parameter with its value (`None`: not set), as `/parameter_events` carries it.
pub type Named = (String, Option<ParamValue>);

/// The answer of `list_parameters`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParamList {
    pub names: Vec<String>,
    pub prefixes: Vec<String>,
}

/// The values of `names` (`None` for unknown names).
pub fn values(cfg: &NodeConfig, names: &[String]) -> Vec<Option<ParamValue>> {
    names.iter().map(|n| cfg.get(n)).collect()
}

/// The types of `names` (`None` for unknown names).
pub fn kinds(names: &[String]) -> Vec<Option<ParamKind>> {
    names.iter().map(|n| spec(n).map(|s| s.kind)).collect()
}

/// The declarations of `names` (`None` for unknown names), with the names asked for.
pub fn describe(names: &[String]) -> Vec<(String, Option<&'static ParamSpec>)> {
    names.iter().map(|n| (n.clone(), spec(n))).collect()
}

/// `list_parameters` with rclcpp's semantics (prefixes, depth).
pub fn list(prefixes: &[String], depth: u64) -> ParamList {
    let within = |s: &str| depth == 0 || (s.matches('.').count() as u64) < depth;
    let mut names = Vec::new();
    let mut out_prefixes: Vec<String> = Vec::new();
    for s in all_specs() {
        let name = s.name;
        let all = prefixes.is_empty() && within(name);
        let pm = prefixes.iter().any(|p| {
            name == p
                || name
                    .strip_prefix(p.as_str())
                    .and_then(|r| r.strip_prefix('.'))
                    .is_some_and(|r| within(&format!(".{r}")))
        });
        if all || pm {
            names.push(name.to_string());
            if let Some((ns, _)) = name.rsplit_once('.') {
                if !out_prefixes.iter().any(|p| p == ns) {
                    out_prefixes.push(ns.to_string());
                }
            }
        }
    }
    ParamList {
        names,
        prefixes: out_prefixes,
    }
}

/// Checks a requested change and returns the new configuration, or the reason of the
/// refusal (undeclared, a value of no parameter type, read-only, wrong type, out of range,
/// invalid geometry).
pub fn check_set(cfg: &NodeConfig, params: &[(String, SetValue)]) -> Result<NodeConfig, String> {
    let mut a = Vec::new();
    for (n, v) in params {
        if spec(n).is_none() {
            return Err(format!("parameter '{n}' is not declared by flipper_lift"));
        }
        let pv = v.clone()?;
        if READ_ONLY.contains(&n.as_str()) {
            if cfg.get(n).as_ref() == Some(&pv) {
                continue;
            }
            return Err(format!(
                "parameter '{n}' is read-only: it shapes the middleware's endpoints and is set at start (--ros-args -p {n}:=...)"
            ));
        }
        a.push((n.clone(), pv));
    }
    cfg.with(&a).map_err(|e| e.to_string())
}

/// The parameters whose values differ between `old` and `new`, with their new values: the
/// `changed_parameters` of a `/parameter_events` message.
pub fn changed(old: &NodeConfig, new: &NodeConfig) -> Vec<Named> {
    all_specs()
        .filter_map(|s| {
            let v = new.get(s.name);
            (v != old.get(s.name)).then(|| (s.name.to_string(), v))
        })
        .collect()
}

/// Every parameter with its value: the `new_parameters` of the event published at start
/// (rclcpp publishes one for each parameter it declares).
pub fn declared(cfg: &NodeConfig) -> Vec<Named> {
    all_specs().map(|s| (s.name.to_string(), cfg.get(s.name))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(p: ParamValue) -> SetValue {
        Ok(p)
    }

    #[test]
    fn changed_lists_exactly_the_parameters_that_differ() {
        let c = NodeConfig::default();
        assert!(changed(&c, &c).is_empty());
        let n = check_set(
            &c,
            &[
                ("bumps.amplitude".into(), ok(ParamValue::Double(0.0))),
                ("cycle.rate_hz".into(), ok(ParamValue::Double(25.0))),
                // unchanged value: not an event
                ("wing.semi_span".into(), ok(c.get("wing.semi_span").unwrap())),
            ],
        )
        .unwrap();
        let ch = changed(&c, &n);
        let names: Vec<&str> = ch.iter().map(|p| p.0.as_str()).collect();
        assert_eq!(names, ["bumps.amplitude", "cycle.rate_hz"]);
        // the values set, exactly
        assert_eq!(ch[0].1, Some(ParamValue::Double(0.0)));
        assert_eq!(ch[1].1, Some(ParamValue::Double(25.0)));
        assert_eq!(declared(&c).len(), all_specs().count());
    }

    #[test]
    fn double_arrays_are_checked_element_by_element() {
        let c = NodeConfig::default();
        let table = [0.0, 0.3, 1.0];
        let n = check_set(
            &c,
            &[
                ("wing.planform".into(), ok(ParamValue::String("table".into()))),
                (
                    "wing.chord_table.span_fraction".into(),
                    ok(ParamValue::DoubleArray(table.to_vec())),
                ),
                (
                    "wing.chord_table.chord_fraction".into(),
                    ok(ParamValue::DoubleArray(vec![1.0, 0.9, 0.3])),
                ),
            ],
        )
        .unwrap();
        assert_eq!(n.model.wing.chord_table.span_fraction, table);
        let got = values(&n, &["wing.chord_table.span_fraction".to_string()]);
        assert_eq!(got[0], Some(ParamValue::DoubleArray(table.to_vec())));
        let e = changed(&c, &n);
        assert!(e.iter().any(|p| p.0 == "wing.chord_table.span_fraction"));
        // an element out of range is refused with the name
        let e = check_set(
            &c,
            &[(
                "wing.chord_table.span_fraction".into(),
                ok(ParamValue::DoubleArray(vec![0.0, 2.0])),
            )],
        )
        .unwrap_err();
        assert!(
            e.contains("wing.chord_table.span_fraction") && e.contains("out of range"),
            "{e}"
        );
        // a value the adapter could not decode is refused with its reason
        let e = check_set(&c, &[("wing.semi_span".into(), Err("byte array".into()))]).unwrap_err();
        assert_eq!(e, "byte array");
    }

    #[test]
    fn set_checks() {
        let c = NodeConfig::default();
        assert!(check_set(&c, &[("wing.semi_span".into(), ok(ParamValue::Double(2.0)))]).is_ok());
        let e = check_set(&c, &[("wing.semi_span".into(), ok(ParamValue::String("x".into())))]).unwrap_err();
        assert!(e.contains("type"), "{e}");
        let e = check_set(&c, &[("output.depth".into(), ok(ParamValue::Integer(3)))]).unwrap_err();
        assert!(e.contains("read-only"), "{e}");
        let e = check_set(&c, &[("no.such".into(), Err("unset".into()))]).unwrap_err();
        assert!(e.contains("not declared"), "undeclared comes first: {e}");
        let l = list(&[], 0);
        assert!(l.names.iter().any(|n| n == "use_sim_time"));
        assert!(l.prefixes.iter().any(|p| p == "wing"));
        assert_eq!(
            kinds(&["wing.semi_span".into(), "nope".into()]),
            [Some(ParamKind::Double), None]
        );
        let d = describe(&["nope".into()]);
        assert_eq!((d[0].0.as_str(), d[0].1.is_none()), ("nope", true));
    }
}
