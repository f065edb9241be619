//! The parameters: one declaration per parameter ([`decl`]), params files resolved as rcl
//! resolves them ([`file`]), and the one loader below every shell ([`load`]).
//!
//! - [`decl::PARAMS`]: every user-facing parameter's dotted name, type, unit, bounds or
//!   choices, description, where it lives in [`Config`] (get and set) and when the geometry
//!   ignores it. Registry lookup, `--set`, `-p`, params files, the ROS 2 parameter services,
//!   validation and the docs table ([`decl::markdown_table`]) all read this one table.
//! - [`file`]: YAML params files with rcl's node-name matching and merge order.
//! - [`load`]: files + `-p` + `--set` → the full [`Config`], plus the names that were
//!   ignored (undeclared, or unused by the chosen planform or spacing).
//!
//! Names are fixed (users rely on them); units are SI and angles radians (REP-103).

pub mod decl;
pub mod file;
pub mod load;

pub use decl::{
    all_specs, ignored_by_geometry, markdown_table, spec, Config, CurveSpec, ParamSpec, Reliability, DEFAULT_RATE_HZ,
    PARAMS,
};
pub use load::{default_params_file, default_params_file_here, load, Loaded, Source, DEFAULT_PARAMS_FILE};

use thiserror::Error;

/// A parameter value, as in ROS 2 (`rcl_interfaces/ParameterValue`, byte arrays left out:
/// a YAML params file cannot produce them).
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Bool(bool),
    Integer(i64),
    Double(f64),
    String(String),
    BoolArray(Vec<bool>),
    IntegerArray(Vec<i64>),
    DoubleArray(Vec<f64>),
    StringArray(Vec<String>),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        fn list<T: std::fmt::Display>(f: &mut std::fmt::Formatter<'_>, v: &[T]) -> std::fmt::Result {
            write!(f, "[")?;
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    write!(f, ", ")?;
                }
                write!(f, "{x}")?;
            }
            write!(f, "]")
        }
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Integer(i) => write!(f, "{i}"),
            ParamValue::Double(d) => write!(f, "{d}"),
            ParamValue::String(s) => write!(f, "{s}"),
            ParamValue::BoolArray(v) => list(f, v),
            ParamValue::IntegerArray(v) => list(f, v),
            ParamValue::DoubleArray(v) => list(f, v),
            ParamValue::StringArray(v) => list(f, v),
        }
    }
}

impl ParamValue {
    /// The value as a real (doubles and integers; NaN for anything else, which a checked
    /// value of a numeric parameter never is).
    pub fn as_f64(&self) -> f64 {
        match self {
            ParamValue::Double(d) => *d,
            ParamValue::Integer(i) => *i as f64,
            _ => f64::NAN,
        }
    }

    /// The value as an integer (0 for anything else).
    pub fn as_i64(&self) -> i64 {
        match self {
            ParamValue::Integer(i) => *i,
            _ => 0,
        }
    }

    /// The value as a string ("" for anything else).
    pub fn as_str(&self) -> &str {
        match self {
            ParamValue::String(s) => s,
            _ => "",
        }
    }

    /// The value as a bool (false for anything else).
    pub fn as_bool(&self) -> bool {
        matches!(self, ParamValue::Bool(true))
    }

    /// The value as a list of reals (empty for anything else).
    pub fn as_f64s(&self) -> Vec<f64> {
        match self {
            ParamValue::DoubleArray(v) => v.clone(),
            ParamValue::IntegerArray(v) => v.iter().map(|i| *i as f64).collect(),
            _ => Vec::new(),
        }
    }

    /// The ROS type name (`bool`, `integer`, `double`, `string`, `double_array`, ...).
    pub fn type_name(&self) -> &'static str {
        match self {
            ParamValue::Bool(_) => "bool",
            ParamValue::Integer(_) => "integer",
            ParamValue::Double(_) => "double",
            ParamValue::String(_) => "string",
            ParamValue::BoolArray(_) => "bool_array",
            ParamValue::IntegerArray(_) => "integer_array",
            ParamValue::DoubleArray(_) => "double_array",
            ParamValue::StringArray(_) => "string_array",
        }
    }
}

/// The declared type of a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    Bool,
    Integer,
    Double,
    String,
    /// `double[]` (ROS type 8).
    DoubleArray,
}

impl ParamKind {
    /// Lower-case name, as in error messages and `ros2 param describe`.
    pub fn name(self) -> &'static str {
        match self {
            ParamKind::Bool => "bool",
            ParamKind::Integer => "integer",
            ParamKind::Double => "double",
            ParamKind::String => "string",
            ParamKind::DoubleArray => "double_array",
        }
    }
}

/// Most elements a double-array parameter takes (a chord table of a few knots is typical).
pub const MAX_ARRAY_LEN: usize = 1000;

/// Why a parameter could not be read or set. Every variant names the parameter (or the
/// file, or the argument) it is about.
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
    #[error("parameter '{name}' has {len} elements; at most {max} are allowed")]
    TooLong { name: String, len: usize, max: usize },
    #[error("parameter '{name}' has {len} elements; it must have exactly {expected}")]
    WrongLength { name: String, len: usize, expected: usize },
    #[error("'{0}' is not of the form NAME=VALUE")]
    BadAssignment(String),
    #[error("params file: {0}")]
    File(String),
    #[error("{0}")]
    Invalid(String),
    /// An error with where it came from (a file, `-p ...`, `--set ...`). The cause is part
    /// of the message and not a `source`, so that `{:#}` (anyhow's chain) prints it once.
    #[error("{context}: {cause}")]
    Context { context: String, cause: Box<ParamError> },
}

impl ParamError {
    /// The same error, prefixed by where it came from.
    pub fn context(self, context: impl Into<String>) -> ParamError {
        ParamError::Context {
            context: context.into(),
            cause: Box::new(self),
        }
    }
}

/// Checks a value against its spec (type, range or choices, array length) and returns it
/// normalised: an integer given for a double becomes a double, an integer array given for a
/// double array becomes a double array. The range of an array bounds every element.
pub fn check_value(spec: &ParamSpec, value: &ParamValue) -> Result<ParamValue, ParamError> {
    let wrong = || ParamError::WrongType {
        name: spec.name.to_string(),
        expected: spec.kind.name(),
        got: format!("{value} ({})", value.type_name()),
    };
    let v = match (spec.kind, value) {
        (ParamKind::Bool, ParamValue::Bool(b)) => ParamValue::Bool(*b),
        (ParamKind::Integer, ParamValue::Integer(i)) => ParamValue::Integer(*i),
        (ParamKind::Double, ParamValue::Double(d)) => ParamValue::Double(*d),
        (ParamKind::Double, ParamValue::Integer(i)) => ParamValue::Double(*i as f64),
        (ParamKind::String, ParamValue::String(s)) => ParamValue::String(s.clone()),
        (ParamKind::DoubleArray, ParamValue::DoubleArray(_) | ParamValue::IntegerArray(_)) => {
            ParamValue::DoubleArray(value.as_f64s())
        }
        _ => return Err(wrong()),
    };
    let numbers = match &v {
        ParamValue::Integer(i) => vec![*i as f64],
        ParamValue::Double(d) => vec![*d],
        ParamValue::DoubleArray(a) => {
            if a.len() > MAX_ARRAY_LEN {
                return Err(ParamError::TooLong {
                    name: spec.name.to_string(),
                    len: a.len(),
                    max: MAX_ARRAY_LEN,
                });
            }
            if let Some(n) = spec.length.filter(|n| *n != a.len()) {
                return Err(ParamError::WrongLength {
                    name: spec.name.to_string(),
                    len: a.len(),
                    expected: n,
                });
            }
            a.clone()
        }
        _ => vec![],
    };
    if let Some((lo, hi)) = spec.range {
        if let Some(x) = numbers.iter().find(|x| !(x.is_finite() && **x >= lo && **x <= hi)) {
            return Err(ParamError::OutOfRange {
                name: spec.name.to_string(),
                value: *x,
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

/// Parses the text of a value given on a command line (`--set NAME=VALUE`,
/// `-p NAME:=VALUE`) into the type of `spec`: `true`/`false`, integers, reals, a string
/// (quotes stripped), or for arrays `[x, y, ...]` (brackets optional, elements separated by
/// commas, integers and reals alike).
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
        ParamKind::Double => ParamValue::Double(t.parse::<f64>().map_err(|_| wrong())?),
        ParamKind::String => ParamValue::String(t.trim_matches(|c| c == '"' || c == '\'').to_string()),
        ParamKind::DoubleArray => {
            let inner = t
                .strip_prefix('[')
                .and_then(|r| r.strip_suffix(']'))
                .unwrap_or(t)
                .trim();
            let items: Result<Vec<f64>, _> = if inner.is_empty() {
                Ok(Vec::new())
            } else {
                inner.split(',').map(|x| x.trim().parse::<f64>()).collect()
            };
            ParamValue::DoubleArray(items.map_err(|_| wrong())?)
        }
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
