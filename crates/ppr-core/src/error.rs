//! Errors of the core: every one carries the data a user needs to fix the input.

use thiserror::Error;

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, Error>;

/// What can go wrong in `ppr-core`. Bad input never panics: it comes back as one of these.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter outside its allowed range.
    ///
    /// `name` is the parameter's public name (for example `plant.inertia`), `value` the offending
    /// value as given, `allowed` the range it must lie in, in words and with units.
    #[error("invalid parameter {name} = {value}: must be {allowed}")]
    InvalidParameter {
        name: String,
        value: String,
        allowed: String,
    },
    /// The run ran away: its refinement budget ran out, or its state or voltage became
    /// non-finite or absurd ([`crate::divergence::ABSURD`]). Raised at the first sample
    /// (or sub-step chunk) where it shows, with the state there.
    #[error(
        "simulation diverged at t = {time} s: {reason}; state there: position {position} mm, \
         speed {speed} rad/s, current {current} A, controller output {control} V. To avoid \
         it, bound the voltage (plant.voltage_limit), use smaller controller gains, or a \
         shorter sub-step"
    )]
    Diverged {
        /// Time of the sample where it showed, s.
        time: f64,
        /// What ran away, in words.
        reason: String,
        /// Table position, mm.
        position: f64,
        /// Motor speed, rad/s.
        speed: f64,
        /// Armature current, A.
        current: f64,
        /// The controller output at that sample (before the voltage limit), V.
        control: f64,
    },
    /// The run was stopped from outside (Ctrl-C in Python) before it finished.
    #[error("cancelled before the run finished")]
    Cancelled,
}

impl Error {
    /// An [`Error::InvalidParameter`] for a numeric value.
    pub fn invalid(name: impl Into<String>, value: f64, allowed: impl Into<String>) -> Self {
        Error::InvalidParameter {
            name: name.into(),
            value: format!("{value:?}"),
            allowed: allowed.into(),
        }
    }

    /// An [`Error::InvalidParameter`] for a non-numeric value (a length, a name).
    pub fn invalid_text(
        name: impl Into<String>,
        value: impl Into<String>,
        allowed: impl Into<String>,
    ) -> Self {
        Error::InvalidParameter {
            name: name.into(),
            value: value.into(),
            allowed: allowed.into(),
        }
    }

    /// The parameter's public name (empty for [`Error::Diverged`] and [`Error::Cancelled`]).
    pub fn parameter(&self) -> &str {
        match self {
            Error::InvalidParameter { name, .. } => name,
            Error::Diverged { .. } | Error::Cancelled => "",
        }
    }
}

/// Checks that `value` is finite and `> 0`.
pub fn positive(name: &str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            value,
            format!("finite and > 0 {unit}"),
        ))
    }
}

/// Checks that `value` is finite and `>= 0`.
pub fn non_negative(name: &str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            value,
            format!("finite and >= 0 {unit}"),
        ))
    }
}

/// Checks that `value` lies in the closed range `[low, high]`.
pub fn within(name: &str, value: f64, low: f64, high: f64, unit: &str) -> Result<()> {
    if value.is_finite() && (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            value,
            format!("in [{low:e}, {high:e}] {unit}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_names_parameter_value_and_range() {
        let err = positive("plant.inertia", -1.0, "N m s^2").unwrap_err();
        let text = err.to_string();
        assert!(text.contains("plant.inertia"), "{text}");
        assert!(text.contains("-1.0"), "{text}");
        assert!(text.contains("> 0 N m s^2"), "{text}");
        assert_eq!(err.parameter(), "plant.inertia");
    }

    #[test]
    fn nan_and_infinity_are_rejected() {
        assert!(positive("x", f64::NAN, "").is_err());
        assert!(non_negative("x", f64::INFINITY, "").is_err());
        assert!(within("x", f64::NAN, 0.0, 1.0, "").is_err());
        assert!(within("x", 0.5, 0.0, 1.0, "").is_ok());
        assert!(non_negative("x", 0.0, "").is_ok());
        assert!(positive("x", 0.0, "").is_err());
    }
}
