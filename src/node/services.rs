//! The six `rcl_interfaces` parameter services' wire forms, shared by the DDS and the
//! Zenoh adapter (ros2-client's `rcl_interfaces` types are the same on both): conversions
//! between the wire types and the core's ([`crate::core::params`], [`ParamValue`]). The
//! node serves the services itself (ros2-client's own services answer
//! `describe_parameters` without descriptions or ranges and cannot validate a whole
//! geometry).

use crate::core::machine::Answer;
use crate::core::params::{Named, ParamList, SetValue};
use crate::params::{ParamKind, ParamSpec, ParamValue};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces as rcl;
use ros2_client::rcl_interfaces::ListParametersResult;

/// The wire response to one of the six services, built from the core's [`Answer`]: each
/// adapter only sends it on the server it names.
pub enum Response {
    SetAtomic(rcl::SetParametersAtomicallyResponse),
    Set(rcl::SetParametersResponse),
    Get(rcl::GetParametersResponse),
    Types(rcl::GetParameterTypesResponse),
    List(rcl::ListParametersResponse),
    Describe(rcl::DescribeParametersResponse),
}

impl From<Answer> for Response {
    fn from(a: Answer) -> Self {
        match a {
            Answer::Set {
                atomic: true, results, ..
            } => Response::SetAtomic(rcl::SetParametersAtomicallyResponse {
                result: set_result_atomic(results),
            }),
            Answer::Set { results, .. } => Response::Set(rcl::SetParametersResponse {
                results: set_results(results),
            }),
            Answer::Get(v) => Response::Get(rcl::GetParametersResponse { values: values(&v) }),
            Answer::Types(k) => Response::Types(rcl::GetParameterTypesResponse { values: types(&k) }),
            Answer::List(l) => Response::List(rcl::ListParametersResponse { result: list(l) }),
            Answer::Describe(d) => Response::Describe(rcl::DescribeParametersResponse {
                values: descriptors(&d),
            }),
        }
    }
}

/// Wire value → [`ParamValue`] (every type but byte arrays, which no parameter takes).
pub fn from_raw(name: &str, v: &raw::ParameterValue) -> Result<ParamValue, String> {
    Ok(match v.ptype {
        raw::ParameterType::BOOL => ParamValue::Bool(v.boolean_value),
        raw::ParameterType::INTEGER => ParamValue::Integer(v.int_value),
        raw::ParameterType::DOUBLE => ParamValue::Double(v.double_value),
        raw::ParameterType::STRING => ParamValue::String(v.string_value.clone()),
        raw::ParameterType::BOOL_ARRAY => ParamValue::BoolArray(v.bool_array.clone()),
        raw::ParameterType::INTEGER_ARRAY => ParamValue::IntegerArray(v.int_array.clone()),
        raw::ParameterType::DOUBLE_ARRAY => ParamValue::DoubleArray(v.double_array.clone()),
        raw::ParameterType::STRING_ARRAY => ParamValue::StringArray(v.string_array.clone()),
        raw::ParameterType::NOT_SET => {
            return Err(format!(
                "parameter '{name}' cannot be undeclared (every parameter of flipper_lift is declared)"
            ))
        }
        t => {
            return Err(format!(
                "parameter '{name}': type {t} (byte array or unknown) is not used by flipper_lift"
            ))
        }
    })
}

/// [`ParamValue`] → wire value.
pub fn to_raw(v: Option<&ParamValue>) -> raw::ParameterValue {
    let mut r = raw::ParameterValue {
        ptype: raw::ParameterType::NOT_SET,
        boolean_value: false,
        int_value: 0,
        double_value: 0.0,
        string_value: String::new(),
        byte_array: vec![],
        bool_array: vec![],
        int_array: vec![],
        double_array: vec![],
        string_array: vec![],
    };
    match v {
        None => {}
        Some(ParamValue::Bool(b)) => {
            r.ptype = raw::ParameterType::BOOL;
            r.boolean_value = *b;
        }
        Some(ParamValue::Integer(i)) => {
            r.ptype = raw::ParameterType::INTEGER;
            r.int_value = *i;
        }
        Some(ParamValue::Double(d)) => {
            r.ptype = raw::ParameterType::DOUBLE;
            r.double_value = *d;
        }
        Some(ParamValue::String(s)) => {
            r.ptype = raw::ParameterType::STRING;
            r.string_value = s.clone();
        }
        Some(ParamValue::BoolArray(a)) => {
            r.ptype = raw::ParameterType::BOOL_ARRAY;
            r.bool_array = a.clone();
        }
        Some(ParamValue::IntegerArray(a)) => {
            r.ptype = raw::ParameterType::INTEGER_ARRAY;
            r.int_array = a.clone();
        }
        Some(ParamValue::DoubleArray(a)) => {
            r.ptype = raw::ParameterType::DOUBLE_ARRAY;
            r.double_array = a.clone();
        }
        Some(ParamValue::StringArray(a)) => {
            r.ptype = raw::ParameterType::STRING_ARRAY;
            r.string_array = a.clone();
        }
    }
    r
}

fn type_code(k: ParamKind) -> u8 {
    match k {
        ParamKind::Bool => raw::ParameterType::BOOL,
        ParamKind::Integer => raw::ParameterType::INTEGER,
        ParamKind::Double => raw::ParameterType::DOUBLE,
        ParamKind::String => raw::ParameterType::STRING,
        ParamKind::DoubleArray => raw::ParameterType::DOUBLE_ARRAY,
    }
}

/// The descriptor of a name that is no parameter.
fn unknown(name: &str) -> raw::ParameterDescriptor {
    raw::ParameterDescriptor {
        name: name.to_string(),
        r#type: raw::ParameterType::NOT_SET,
        description: "unknown parameter".into(),
        additional_constraints: String::new(),
        read_only: true,
        dynamic_typing: false,
        floating_point_range: vec![],
        integer_range: vec![],
    }
}

/// The descriptor of a parameter: description (with unit), choices, range, read-only.
fn descriptor(s: &ParamSpec) -> raw::ParameterDescriptor {
    let description = if s.unit.is_empty() {
        s.description.to_string()
    } else {
        format!("{} [{}]", s.description, s.unit)
    };
    let additional_constraints = if s.choices.is_empty() {
        String::new()
    } else {
        format!("one of: {}", s.choices.join(", "))
    };
    let (mut fr, mut ir) = (vec![], vec![]);
    if let Some((lo, hi)) = s.range {
        match s.kind {
            // rclcpp checks a double array's elements against the floating-point range too
            ParamKind::Double | ParamKind::DoubleArray => fr.push(raw::FloatingPointRange {
                from_value: lo,
                to_value: hi,
                step: 0.0,
            }),
            ParamKind::Integer => ir.push(raw::IntegerRange {
                from_value: lo as i64,
                to_value: hi as i64,
                step: 1,
            }),
            _ => {}
        }
    }
    raw::ParameterDescriptor {
        name: s.name.to_string(),
        r#type: type_code(s.kind),
        description,
        additional_constraints,
        read_only: s.read_only,
        dynamic_typing: false,
        floating_point_range: fr,
        integer_range: ir,
    }
}

/// The type codes of `kinds` (NOT_SET for unknown names).
pub fn types(kinds: &[Option<ParamKind>]) -> Vec<u8> {
    kinds
        .iter()
        .map(|k| k.map(type_code).unwrap_or(raw::ParameterType::NOT_SET))
        .collect()
}

/// The wire values of `values` (NOT_SET for `None`).
pub fn values(values: &[Option<ParamValue>]) -> Vec<raw::ParameterValue> {
    values.iter().map(|v| to_raw(v.as_ref())).collect()
}

/// The wire form of a `list_parameters` answer.
pub fn list(l: ParamList) -> ListParametersResult {
    ListParametersResult {
        names: l.names,
        prefixes: l.prefixes,
    }
}

/// The descriptors of a `describe_parameters` answer.
pub fn descriptors(d: &[(String, Option<&'static ParamSpec>)]) -> Vec<raw::ParameterDescriptor> {
    d.iter()
        .map(|(n, s)| s.map_or_else(|| unknown(n), descriptor))
        .collect()
}

/// A `set_parameters` request's parameters as the core takes them.
pub fn set_request(parameters: Vec<raw::Parameter>) -> Vec<(String, SetValue)> {
    parameters
        .into_iter()
        .map(|p| {
            let v = from_raw(&p.name, &p.value);
            (p.name, v)
        })
        .collect()
}

/// The wire results of a set (`Ok` or the reason of the refusal).
pub fn set_results(results: Vec<Result<(), String>>) -> Vec<raw::SetParametersResult> {
    results
        .into_iter()
        .map(|r| raw::SetParametersResult {
            successful: r.is_ok(),
            reason: r.err().unwrap_or_default(),
        })
        .collect()
}

/// The one wire result of an atomic set (success if the core sent none).
pub fn set_result_atomic(results: Vec<Result<(), String>>) -> raw::SetParametersResult {
    set_results(results)
        .into_iter()
        .next()
        .unwrap_or(raw::SetParametersResult {
            successful: true,
            reason: String::new(),
        })
}

fn parameters(p: Vec<Named>) -> Vec<raw::Parameter> {
    p.into_iter()
        .map(|(name, v)| raw::Parameter {
            name,
            value: to_raw(v.as_ref()),
        })
        .collect()
}

/// A `rcl_interfaces/msg/ParameterEvent` of node `node` (fully qualified) at `stamp_ns`.
pub fn event(
    node: &str,
    stamp_ns: i64,
    new_parameters: Vec<Named>,
    changed_parameters: Vec<Named>,
) -> raw::ParameterEvent {
    raw::ParameterEvent {
        stamp: ros2_client::builtin_interfaces::Time::from_nanos(stamp_ns),
        node: node.to_string(),
        new_parameters: parameters(new_parameters),
        changed_parameters: parameters(changed_parameters),
        deleted_parameters: vec![],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::node::params::spec;

    #[test]
    fn describe_has_description_unit_and_range() {
        let d = |n: &str| descriptors(&[(n.to_string(), spec(n))]).remove(0);
        let w = d("wing.semi_span");
        assert!(w.description.contains("[m]"), "{}", w.description);
        assert_eq!(w.floating_point_range.len(), 1);
        assert_eq!(d("bumps.wavenumber").integer_range.len(), 1);
        assert!(d("inputs.reliability").read_only);
        assert!(d("stall.calibration_mode")
            .additional_constraints
            .contains("fixed_speed"));
        let t = d("wing.chord_table.span_fraction");
        assert_eq!(t.r#type, raw::ParameterType::DOUBLE_ARRAY);
        assert_eq!(t.r#type, 8); // rcl_interfaces/ParameterType PARAMETER_DOUBLE_ARRAY
        assert_eq!(
            (t.floating_point_range[0].from_value, t.floating_point_range[0].to_value),
            (0.0, 1.0)
        );
        let u = d("nope");
        assert_eq!(
            (u.r#type, u.description.as_str()),
            (raw::ParameterType::NOT_SET, "unknown parameter")
        );
    }

    #[test]
    fn values_cross_the_wire_both_ways() {
        let table = [0.0, 0.3, 1.0];
        let w = to_raw(Some(&ParamValue::DoubleArray(table.to_vec())));
        assert_eq!((w.ptype, w.double_array.as_slice()), (8, table.as_slice()));
        assert_eq!(from_raw("x", &w), Ok(ParamValue::DoubleArray(table.to_vec())));
        assert_eq!(values(&[None])[0].ptype, raw::ParameterType::NOT_SET);
        assert_eq!(types(&[Some(ParamKind::Double), None]), [3, 0]);
        // a byte array and an unset value are refused with the name
        let mut b = to_raw(None);
        assert!(from_raw("wing.semi_span", &b).unwrap_err().contains("wing.semi_span"));
        b.ptype = raw::ParameterType::BYTE_ARRAY;
        let r = set_request(vec![raw::Parameter {
            name: "wing.semi_span".into(),
            value: b,
        }]);
        assert!(r[0].1.as_ref().unwrap_err().contains("wing.semi_span"));
        let s = set_results(vec![Ok(()), Err("no".into())]);
        assert_eq!(
            (s[0].successful, s[1].successful, s[1].reason.as_str()),
            (true, false, "no")
        );
    }
}
