//! Error types of the model: one enum per failure domain.

use thiserror::Error;

/// The parameters describe no valid wing (raised by [`super::ModelParams::validate`] and
/// [`super::Model::new`]).
#[derive(Debug, Clone, Error, PartialEq)]
pub enum GeometryError {
    /// A parameter is outside its bound.
    #[error("parameter {name} = {value} is out of range: {bound}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        bound: &'static str,
    },
    /// A numerical step of the model build failed; `what` says which and what to try.
    #[error("model build failed: {what}")]
    Numerical { what: String },
}

/// A query (flow speed, angle of attack) the model refuses to answer.
#[derive(Debug, Clone, Copy, Error, PartialEq)]
pub enum QueryError {
    /// Flow speed NaN or infinite.
    #[error("flow speed {0} m/s is not a finite number")]
    SpeedNotFinite(f64),
    /// Flow speed zero or negative.
    #[error("flow speed {0} m/s must be > 0")]
    SpeedNotPositive(f64),
    /// Angle of attack NaN or infinite.
    #[error("angle of attack {0} rad is not a finite number")]
    AngleNotFinite(f64),
    /// |α| ≥ 90°: outside any meaning of the model.
    #[error("angle of attack {0} rad has |alpha| >= pi/2 (90 deg)")]
    AngleTooLarge(f64),
}

/// Checks a query the way every entry point of the model does (MODEL.md §7).
pub fn check_query(speed: f64, alpha: f64) -> Result<(), QueryError> {
    if !speed.is_finite() {
        return Err(QueryError::SpeedNotFinite(speed));
    }
    if speed <= 0.0 {
        return Err(QueryError::SpeedNotPositive(speed));
    }
    if !alpha.is_finite() {
        return Err(QueryError::AngleNotFinite(alpha));
    }
    if alpha.abs() >= std::f64::consts::FRAC_PI_2 {
        return Err(QueryError::AngleTooLarge(alpha));
    }
    Ok(())
}
