//! The command-line shells of the model: `curve` and `figures`, and parameter loading
//! shared by every command that takes `--params FILE --set NAME=VALUE`.

pub mod curve;
pub mod error;
pub mod figures;
pub mod plot;
pub mod span;

pub mod params;

use crate::model::ModelParams;
use crate::params::{load, Config, Loaded, ParamError, Source};
use std::path::Path;

/// The node name whose entries of a params file the commands read (as the node does by default).
pub const DEFAULT_FQN: &str = "/flipper_lift";

/// The whole configuration of a command that takes `--params FILE --set NAME=VALUE`: the
/// file (default: [`crate::params::default_params_file_here`], the install prefix's or the
/// checkout's `params/humpback_flipper.yaml`, else the built-in defaults, which are the same
/// values) as node `/flipper_lift` reads it, then the
/// `--set`s. Unknown names after `--set`, wrong types and out-of-range values are errors
/// naming them; names in the file that flipper_lift does not declare are returned in
/// [`Loaded::undeclared`].
pub fn load_config(file: Option<&Path>, sets: &[String]) -> Result<Loaded, ParamError> {
    let path = file
        .map(Path::to_path_buf)
        .or_else(crate::params::default_params_file_here);
    let sources: Vec<Source> = path
        .into_iter()
        .map(Source::File)
        .chain(sets.iter().map(|s| Source::Set(s.clone())))
        .collect();
    load(DEFAULT_FQN, &Config::default(), &sources)
}

/// [`load_config`], telling stderr once what was ignored (undeclared names, names the
/// geometry does not use).
pub fn load_config_noting(file: Option<&Path>, sets: &[String]) -> Result<Loaded, ParamError> {
    let l = load_config(file, sets)?;
    eprintln!("flipper_lift: {}", loaded_from(&l));
    for w in l.warnings() {
        eprintln!("flipper_lift: note: {w}");
    }
    Ok(l)
}

/// Tells stderr once when the wing's aspect ratio is below 4, where the lifting line loses
/// accuracy (MODEL.md §9: flagged, never refused), as the node's diagnostics do.
pub fn note_aspect_ratio(model: &crate::model::Model) {
    if let Some(w) = crate::core::diagnostics::low_aspect_ratio(model.aspect_ratio()) {
        eprintln!("flipper_lift: note: {w}");
    }
}

/// Which params files a load read, for the one line every command and the node print.
pub fn loaded_from(l: &Loaded) -> String {
    if l.files.is_empty() {
        "parameters: built-in defaults (no params file given or found)".into()
    } else {
        format!("parameters from {}", l.files.join(", "))
    }
}

/// The arguments `curve` and `span` share: the fin (`--params FILE`, `--set NAME=VALUE`) and the
/// flow speed.
#[derive(clap::Args, Debug)]
pub struct FinArgs {
    /// ROS 2 params file (default: the installed or the checkout's params/humpback_flipper.yaml).
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// Override one parameter, e.g. --set wing.planform=rectangular (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Flow speed, m/s.
    #[arg(long, default_value_t = 2.6, value_name = "M_PER_S", allow_negative_numbers = true)]
    pub speed: f64,
}

impl FinArgs {
    /// The model parameters ([`load_config_noting`]), after checking the speed.
    pub fn load(&self) -> error::Result<ModelParams> {
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return Err(error::arg(format!(
                "--speed must be a finite speed > 0 m/s, got {}",
                self.speed
            )));
        }
        Ok(load_config_noting(self.params.as_deref(), &self.set)?.config.model)
    }
}

/// The model parameters of [`load_config`].
pub fn load_model_params(file: Option<&Path>, sets: &[String]) -> Result<ModelParams, ParamError> {
    Ok(load_config(file, sets)?.config.model)
}
