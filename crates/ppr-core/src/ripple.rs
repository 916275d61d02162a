//! Motor torque ripple (cogging): a torque that depends on the motor angle with the motor's
//! slot period, added to the motor's `K_T i`.
//!
//! `T_r(theta) = A sin(2 pi theta / p + phi)` (N m), `A` the amplitude
//! ([`crate::Plant::ripple_amplitude`], N m), `p` the slot period
//! ([`crate::Plant::ripple_period`], rad, e.g. `2 pi / slots`) and `phi` the phase
//! ([`crate::Plant::ripple_phase`], rad). Its stiffness, the derivative
//! `dT_r/dtheta = A (2 pi / p) cos(2 pi theta / p + phi)` (N m/rad), enters the Jacobian of
//! the implicit steppers. The sine is the field's portable [`cos_turns`] (`+ - *` only), so a
//! run gives the same bits on every machine. With `A = 0` (the default) no stepper evaluates
//! it: the run is bit-identical to a plant without the option.

use crate::friction::variation::cos_turns;
use crate::plant::Plant;

/// The ripple of a plant, with the divisions done once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ripple {
    /// `A`, N m (0: no ripple).
    pub(crate) amplitude: f64,
    /// `1 / p`, turns of the ripple per rad.
    pub(crate) turns_per_rad: f64,
    /// `phi / (2 pi)`, turns.
    pub(crate) phase_turns: f64,
    /// `A 2 pi / p`, N m/rad: the peak stiffness.
    pub(crate) peak_stiffness: f64,
}

impl Ripple {
    /// The ripple of `plant` (assumed validated).
    pub fn new(plant: &Plant) -> Self {
        let turns_per_rad = 1.0 / plant.ripple_period;
        Ripple {
            amplitude: plant.ripple_amplitude,
            turns_per_rad,
            phase_turns: plant.ripple_phase / std::f64::consts::TAU,
            peak_stiffness: plant.ripple_amplitude * std::f64::consts::TAU * turns_per_rad,
        }
    }

    /// No ripple.
    pub fn none() -> Self {
        Ripple {
            amplitude: 0.0,
            turns_per_rad: 0.0,
            phase_turns: 0.0,
            peak_stiffness: 0.0,
        }
    }

    /// Whether there is a ripple (`A != 0`); without one the steppers skip it.
    #[inline(always)]
    pub fn is_active(&self) -> bool {
        self.amplitude != 0.0
    }

    /// `T_r(theta)`, N m, at the motor angle `theta` (rad).
    #[inline(always)]
    pub fn torque(&self, theta: f64) -> f64 {
        // sin(2 pi t) = cos(2 pi (t - 1/4))
        self.amplitude * cos_turns(theta * self.turns_per_rad + self.phase_turns - 0.25)
    }

    /// `dT_r/dtheta`, N m/rad, at the motor angle `theta` (rad).
    #[inline(always)]
    pub fn stiffness(&self, theta: f64) -> f64 {
        self.peak_stiffness * cos_turns(theta * self.turns_per_rad + self.phase_turns)
    }

    /// `|A| 2 pi / p`, N m/rad: the largest `|dT_r/dtheta|` (for stability bounds).
    pub fn peak_stiffness(&self) -> f64 {
        self.peak_stiffness.abs()
    }
}

#[cfg(test)]
mod tests;
