//! [`DwellStiction`]: the static level rising with the time the contact has been stuck.

use crate::error::Result;

/// Static friction rising with dwell time (see [`DwellStiction::factor`]).
///
/// "Stuck" is a discrete state updated after every integrator sub-step, outside the ODE:
/// the dwell time `tau` starts at `initial_dwell`; after a sub-step of length `h` it becomes
/// `tau + h` if the contact is stuck at the sub-step's end and 0 otherwise; the next
/// sub-step uses `T_s (1 + gain tau / (tau + time_constant))`. Stuck means
/// `|omega| <= stuck_speed` for the bristle models and GMS (presliding counts as stuck,
/// sliding resets; GMS updates after each of its steps) and the stepper's exact stick state for the Coulomb model (which ignores
/// `stuck_speed`). The rise applies to the (position-varied) static level only; the Coulomb
/// level stays, so `T_s >= T_c` still holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DwellStiction {
    /// Relative rise of `T_s` after a long dwell (`T_s (1 + gain)` as `tau -> inf`), >= 0.
    pub gain: f64,
    /// Dwell time of half the rise, s, > 0.
    pub time_constant: f64,
    /// Speed at or below which a bristle contact counts as stuck, rad/s, > 0.
    pub stuck_speed: f64,
    /// Dwell time already accumulated at `t = 0` (the axis starts at rest), s, >= 0.
    pub initial_dwell: f64,
}

crate::describe! {
    DwellStiction: "dwell_stiction", template = DwellStiction {
        gain: 0.0,
        time_constant: 1.0,
        stuck_speed: 1e-3,
        initial_dwell: 0.0,
    };
    gain: real { unit: "1", range: crate::parameters::Range::non_negative(), doc: "relative rise of T_s after a long dwell" },
    time_constant: real { unit: "s", range: crate::parameters::Range::positive(), doc: "dwell time of half the rise" },
    stuck_speed: real { unit: "rad/s", range: crate::parameters::Range::positive(), doc: "speed at or below which a bristle contact counts as stuck" },
    initial_dwell: real { unit: "s", range: crate::parameters::Range::non_negative(), doc: "dwell time accumulated at t = 0" },
}

impl DwellStiction {
    /// Default `stuck_speed`, rad/s: a fifth of the paper preset's Stribeck velocity
    /// (0.64 um/s at the table); the presliding creep of a slow torque ramp stays below it.
    pub const DEFAULT_STUCK_SPEED: f64 = 1e-3;

    /// Checks every field; names are `{prefix}.gain` and so on.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        crate::parameters::check_fields(self, prefix)
    }

    /// `1 + gain tau / (tau + time_constant)`: the factor of `T_s` after dwell `tau` (s).
    #[inline]
    pub fn factor(&self, tau: f64) -> f64 {
        1.0 + self.gain * tau / (tau + self.time_constant)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_dwell_parameters_are_named() {
        let law = DwellStiction {
            gain: 0.3,
            time_constant: 1.0,
            stuck_speed: 1e-3,
            initial_dwell: 0.0,
        };
        let p = "plant.friction.dwell";
        for (d, name) in [
            (DwellStiction { gain: -1.0, ..law }, "gain"),
            (
                DwellStiction {
                    time_constant: 0.0,
                    ..law
                },
                "time_constant",
            ),
            (
                DwellStiction {
                    stuck_speed: f64::NAN,
                    ..law
                },
                "stuck_speed",
            ),
            (
                DwellStiction {
                    initial_dwell: -1.0,
                    ..law
                },
                "initial_dwell",
            ),
        ] {
            assert_eq!(
                d.validate(p).unwrap_err().parameter(),
                format!("{p}.{name}")
            );
        }
    }
}
