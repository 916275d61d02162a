//! [`Modulation`]: how a prepared friction model gets its [`LocalContact`]; [`Uniform`], the
//! nominal contact everywhere.

use crate::friction::Levels;

/// The contact parameters in force at one instant: both levels and both stiffnesses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalContact {
    /// Coulomb and static levels, N m.
    pub levels: Levels,
    /// Stiffness for `z >= 0`, N m/rad (0 for the Coulomb model).
    pub stiffness_forward: f64,
    /// Stiffness for `z < 0`, N m/rad (0 for the Coulomb model).
    pub stiffness_backward: f64,
}

impl LocalContact {
    /// Stiffness on the side of `z` (forward when `z >= 0`), N m/rad.
    #[inline(always)]
    pub fn stiffness(&self, z: f64) -> f64 {
        if z >= 0.0 {
            self.stiffness_forward
        } else {
            self.stiffness_backward
        }
    }

    /// `(lowest, highest)` deflection `(-T_sb / K_sb, T_sf / K_sf)`, rad.
    #[inline(always)]
    pub fn deflection_bounds(&self) -> (f64, f64) {
        (
            -self.levels.static_backward / self.stiffness_backward,
            self.levels.static_forward / self.stiffness_forward,
        )
    }
}

/// How a prepared friction model obtains its contact parameters: constant ([`Uniform`]) or
/// varying with position and dwell ([`Modulated`](super::Modulated)). The friction models
/// are generic over it (monomorphised: the uniform path is the plain model).
pub trait Modulation: Copy {
    /// The contact at motor angle `angle` (rad), given the nominal one:
    /// [`Self::with_dwell`] of [`Self::at_position`], bit for bit.
    #[inline(always)]
    fn local(&self, nominal: &LocalContact, angle: f64) -> LocalContact {
        self.with_dwell(&self.at_position(nominal, angle))
    }

    /// The contact at motor angle `angle` (rad) with the position's variation only, the
    /// dwell not applied: a function of the position alone, so a stepper may keep it for as
    /// long as the position stays (the dwell changes after every step).
    fn at_position(&self, nominal: &LocalContact, angle: f64) -> LocalContact;

    /// `contact` (from [`Self::at_position`]) with the current dwell applied.
    fn with_dwell(&self, contact: &LocalContact) -> LocalContact;

    /// Whether a bristle contact at speed `omega` (rad/s) counts as stuck.
    fn stuck_at(&self, omega: f64) -> bool;

    /// Updates the discrete state after a sub-step of `h` s that ended `stuck` or not.
    fn after_substep(&mut self, stuck: bool, h: f64);

    /// `(lowest, highest)` deflection any position and dwell can reach: an invariant
    /// interval of the exact dynamics (`sigma0(y) z > T_s(y, tau) >= g(v)` everywhere
    /// beyond it, so `dz/dt` points back inside).
    fn deflection_bounds(&self, nominal: &LocalContact) -> (f64, f64);

    /// Whether this is [`Uniform`]: the contact is the nominal one everywhere, always.
    fn is_uniform(&self) -> bool {
        false
    }

    /// Whether the contact varies with position (a dwell alone does not: it is a discrete
    /// state, constant within a step).
    fn varies_with_position(&self) -> bool {
        false
    }
}

/// The nominal contact everywhere, always: no variation, no dwell.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Uniform;

impl Modulation for Uniform {
    #[inline(always)]
    fn local(&self, nominal: &LocalContact, _angle: f64) -> LocalContact {
        *nominal
    }

    #[inline(always)]
    fn at_position(&self, nominal: &LocalContact, _angle: f64) -> LocalContact {
        *nominal
    }

    #[inline(always)]
    fn with_dwell(&self, contact: &LocalContact) -> LocalContact {
        *contact
    }

    #[inline(always)]
    fn stuck_at(&self, _omega: f64) -> bool {
        false
    }

    #[inline(always)]
    fn after_substep(&mut self, _stuck: bool, _h: f64) {}

    #[inline(always)]
    fn deflection_bounds(&self, nominal: &LocalContact) -> (f64, f64) {
        nominal.deflection_bounds()
    }

    fn is_uniform(&self) -> bool {
        true
    }
}
