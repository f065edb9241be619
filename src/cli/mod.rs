//! The command-line shells of the model: `curve` and `figures`, and parameter loading
//! shared by every command that takes `--params FILE --set NAME=VALUE`.

pub mod curve;
pub mod figures;
pub mod plot;

use crate::model::ModelParams;
use crate::params::{apply_model_params, find_spec, parse_value_text, split_assignment, ParamValue, MODEL_PARAMS};
use crate::params_file::parse_params_file;
use anyhow::Context;
use std::path::{Path, PathBuf};

/// The params file used when none is given.
pub const DEFAULT_PARAMS: &str = "params/humpback_flipper.yaml";

/// The default params file: `params/humpback_flipper.yaml` under the current directory if
/// it exists, else the copy next to the crate sources.
pub fn default_params_path() -> PathBuf {
    let here = PathBuf::from(DEFAULT_PARAMS);
    if here.exists() {
        here
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_PARAMS)
    }
}

/// Reads model parameters from a params file (node `/flipper_lift`) and `NAME=VALUE`
/// overrides. Unknown names, wrong types and out-of-range values are errors naming them.
/// Non-model names in the file (the node's own) are ignored here.
pub fn load_model_params(file: Option<&Path>, sets: &[String]) -> anyhow::Result<ModelParams> {
    let path = file.map(Path::to_path_buf).unwrap_or_else(default_params_path);
    let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read params file {}", path.display()))?;
    let mut assignments =
        parse_params_file(&text, "/flipper_lift").with_context(|| format!("in params file {}", path.display()))?;
    assignments.retain(|(n, _)| find_spec(MODEL_PARAMS, n).is_some());
    for s in sets {
        let (name, value) = split_assignment(s)?;
        let spec =
            find_spec(MODEL_PARAMS, name).ok_or_else(|| anyhow::anyhow!("--set {s}: unknown parameter '{name}'"))?;
        let v: ParamValue = parse_value_text(spec, value).with_context(|| format!("--set {s}"))?;
        assignments.push((name.to_string(), v));
    }
    let (p, _) = apply_model_params(&ModelParams::default(), &assignments)
        .with_context(|| format!("parameters from {}", path.display()))?;
    Ok(p)
}
