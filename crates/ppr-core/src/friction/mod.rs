//! Friction models of the load torque `T_f` (Fig. 1, Fig. 2(b)). Every level is
//! direction-dependent: `*_forward` applies for positive speed (or deflection), `*_backward`
//! for negative; all levels are magnitudes.
//!
//! * [`LuGre`] (Canudas de Wit et al. 1995) and [`ElastoPlastic`] (Dupont et al. 2002) have
//!   one internal state, the bristle deflection `z` (rad), and implement [`BristleFriction`]:
//!   the integrator treats their dynamics implicitly.
//! * [`Coulomb`] is the discontinuous static + Coulomb model of Fig. 1, with its own
//!   stick/slip stepper ([`crate::stepping::CoulombStepper`]).
//! * [`StictionSpring`] is a linear presliding spring up to breakaway and Coulomb friction in
//!   slip: piecewise affine, advanced exactly by [`crate::stepping::exact::ExactStepper`] or by the
//!   fixed sub-step of [`crate::stepping::stiction_spring::StictionSpringStepper`].
//! * [`Gms`] is the Generalized Maxwell-Slip model (Lampaert et al. 2003): `N` elastoplastic
//!   elements with friction lag and an optional stochastic asperity state, stepped by
//!   [`crate::stepping::gms::GmsStepper`] (fixed sub-step) or
//!   [`crate::stepping::gms::adaptive::AdaptiveGmsStepper`] (error-controlled, the default).
//!
//! Each model optionally varies its levels and stiffness with the table position
//! ([`FrictionVariation`]) and raises its static level with the dwell time
//! ([`DwellStiction`]): [`variation`]. Without both it is exactly the uniform model.

mod coulomb;
pub(crate) mod described;
mod elastoplastic;
pub mod gms;
mod gms_elements;
mod gms_lag;
mod gms_law;
mod lugre;
mod stiction_spring;
pub mod stribeck;
pub mod variation;

pub use coulomb::Coulomb;
pub use elastoplastic::ElastoPlastic;
pub use gms::{ElementLaw, Gms, LagLaw, MAX_ELEMENTS, asperity_multiplier};
pub use lugre::{LuGre, PreparedLuGre};
pub use stiction_spring::StictionSpring;
pub use variation::{
    DwellStiction, FrictionVariation, LocalContact, Modulated, Modulation, Uniform,
};

use crate::error::{Error, Result};

/// The friction model of a plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Friction {
    /// No friction: the plant is linear (apart from direction-dependent viscous damping).
    None,
    /// The LuGre model.
    LuGre(LuGre),
    /// The elasto-plastic model of Dupont et al.
    ElastoPlastic(ElastoPlastic),
    /// The classical static + Coulomb model.
    Coulomb(Coulomb),
    /// A presliding spring up to breakaway, Coulomb friction in slip (piecewise affine).
    StictionSpring(StictionSpring),
    /// The Generalized Maxwell-Slip model (Lampaert, Al-Bender and Swevers 2003).
    Gms(Gms),
}

impl Friction {
    /// Checks the model's parameters.
    pub fn validate(&self) -> Result<()> {
        match self {
            Friction::None => Ok(()),
            Friction::LuGre(m) => m.validate(),
            Friction::ElastoPlastic(m) => m.validate(),
            Friction::Coulomb(m) => m.validate(),
            Friction::StictionSpring(m) => m.validate(),
            Friction::Gms(m) => m.validate(),
        }
    }

    /// The position variation of the model, if it has one.
    pub fn variation(&self) -> Option<&FrictionVariation> {
        match self {
            Friction::None | Friction::StictionSpring(_) => None,
            Friction::Gms(m) => m.variation.as_ref(),
            Friction::LuGre(m) => m.variation.as_ref(),
            Friction::ElastoPlastic(m) => m.contact.variation.as_ref(),
            Friction::Coulomb(m) => m.variation.as_ref(),
        }
    }

    /// The dwell stiction of the model, if it has one.
    pub fn dwell(&self) -> Option<&DwellStiction> {
        match self {
            Friction::None | Friction::StictionSpring(_) => None,
            Friction::Gms(m) => m.dwell.as_ref(),
            Friction::LuGre(m) => m.dwell.as_ref(),
            Friction::ElastoPlastic(m) => m.contact.dwell.as_ref(),
            Friction::Coulomb(m) => m.dwell.as_ref(),
        }
    }

    /// The nominal friction levels, if the model has any.
    pub fn levels(&self) -> Option<&Levels> {
        match self {
            Friction::None => None,
            Friction::LuGre(m) => Some(&m.levels),
            Friction::ElastoPlastic(m) => Some(&m.contact.levels),
            Friction::Coulomb(m) => Some(&m.levels),
            Friction::StictionSpring(m) => Some(&m.levels),
            Friction::Gms(m) => Some(&m.levels),
        }
    }

    /// Nominal tangential contact stiffness `K_s` (forward, backward), N m/rad, if the model
    /// has one.
    pub fn stiffness(&self) -> Option<(f64, f64)> {
        match self {
            Friction::LuGre(m) => Some((m.stiffness_forward, m.stiffness_backward)),
            Friction::ElastoPlastic(m) => {
                Some((m.contact.stiffness_forward, m.contact.stiffness_backward))
            }
            Friction::StictionSpring(m) => Some((m.stiffness_forward, m.stiffness_backward)),
            Friction::Gms(m) => Some((m.stiffness_forward, m.stiffness_backward)),
            Friction::None | Friction::Coulomb(_) => None,
        }
    }
}

/// Direction-dependent Coulomb and static friction levels (magnitudes), N m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    /// `T_cf`: Coulomb friction torque, forward, N m.
    pub coulomb_forward: f64,
    /// `|T_cb|`: Coulomb friction torque, backward, N m.
    pub coulomb_backward: f64,
    /// `T_sf`: maximum static friction torque, forward, N m.
    pub static_forward: f64,
    /// `|T_sb|`: maximum static friction torque, backward, N m.
    pub static_backward: f64,
}

crate::describe! {
    Levels: "levels", template = Levels::paper();
    coulomb_forward: real { unit: "N m", range: crate::parameters::Range::non_negative(), doc: "T_c forward: Coulomb friction torque" },
    coulomb_backward: real { unit: "N m", range: crate::parameters::Range::non_negative(), doc: "|T_c| backward: Coulomb friction torque" },
    static_forward: real { unit: "N m", range: crate::parameters::Range::non_negative(), doc: "T_s forward: maximum static friction torque (>= T_c)" },
    static_backward: real { unit: "N m", range: crate::parameters::Range::non_negative(), doc: "|T_s| backward: maximum static friction torque (>= T_c)" },
}

impl Levels {
    /// Table 1: `T_c` = +0.20 / -0.41 N m, `T_s` = +0.44 / -0.67 N m.
    pub fn paper() -> Self {
        Levels {
            coulomb_forward: 0.20,
            coulomb_backward: 0.41,
            static_forward: 0.44,
            static_backward: 0.67,
        }
    }

    /// Checks `coulomb <= static` on both sides (the ranges of the levels are their owner's
    /// description); `prefix` names the owner.
    pub fn check_order(&self, prefix: &str) -> Result<()> {
        for (name, stat, coul) in [
            ("static_forward", self.static_forward, self.coulomb_forward),
            (
                "static_backward",
                self.static_backward,
                self.coulomb_backward,
            ),
        ] {
            if !(stat.is_finite() && stat >= coul) {
                return Err(Error::invalid(
                    format!("{prefix}.{name}"),
                    stat,
                    format!(
                        "finite and >= the Coulomb level on that side ({coul} N m): static friction is at least Coulomb friction"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// `(T_c, T_s)` on the side of `v` (forward when `v >= 0`), N m.
    #[inline(always)]
    pub fn side(&self, v: f64) -> (f64, f64) {
        if v >= 0.0 {
            (self.coulomb_forward, self.static_forward)
        } else {
            (self.coulomb_backward, self.static_backward)
        }
    }
}

/// Value and partial derivatives of a bristle model at `(theta, omega, z)` (the derivatives
/// with respect to the angle `theta`, through the position-varying contact, are not part of
/// it: see [`crate::dynamics::Motor::jacobian`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BristleEval {
    /// `dz/dt`, rad/s.
    pub z_rate: f64,
    /// `d(dz/dt)/d omega`.
    pub z_rate_d_omega: f64,
    /// `d(dz/dt)/d z`, 1/s.
    pub z_rate_d_z: f64,
    /// `T_f`, N m.
    pub torque: f64,
    /// `d T_f / d omega`, N m s/rad.
    pub torque_d_omega: f64,
    /// `d T_f / d z`, N m/rad.
    pub torque_d_z: f64,
}

/// A friction model with one internal state `z` (rad) and a smooth-enough right-hand side:
/// the integrator is generic over it (monomorphised, no dynamic dispatch per sub-step).
pub trait BristleFriction: Copy {
    /// `dz/dt`, `T_f` and their partial derivatives in `omega` and `z` at motor angle `angle`
    /// (rad; the contact may vary with position), speed `omega` (rad/s) and state `z`.
    fn evaluate(&self, angle: f64, omega: f64, z: f64) -> BristleEval;

    /// `(lowest, highest)` deflection the exact dynamics can reach from `z = 0`, rad: an
    /// invariant interval that the integrator projects its stages onto.
    fn deflection_bounds(&self) -> (f64, f64) {
        (f64::NEG_INFINITY, f64::INFINITY)
    }

    /// Deflection scale of the refinement test, rad: the half-width of the invariant
    /// interval of the nominal contact.
    #[inline(always)]
    fn deflection_scale(&self) -> f64 {
        let (low, high) = self.deflection_bounds();
        high.max(-low)
    }

    /// Updates the model's discrete state (dwell time) after a sub-step of `h` s that ended
    /// at speed `omega` (rad/s). Outside the ODE: constant within a sub-step.
    #[inline(always)]
    fn after_substep(&mut self, _omega: f64, _h: f64) {}

    /// Whether the partial derivatives of [`BristleFriction::evaluate`] are the whole
    /// Jacobian of the model's ODE: false when the contact varies with position (`dT_f /
    /// dtheta` and `d(dz/dt) / dtheta` are left out of the sparse Jacobian). Methods that need
    /// the exact Jacobian for their order (the adaptive stepper's RODAS3) ask it.
    fn jacobian_is_exact(&self) -> bool {
        true
    }
}

/// No friction at all (`z` stays 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoFriction;

impl BristleFriction for NoFriction {
    #[inline(always)]
    fn evaluate(&self, _angle: f64, _omega: f64, _z: f64) -> BristleEval {
        BristleEval::default()
    }
}

/// `T_f = sigma0 z + sigma1 dz/dt + sigma2 v` and its derivatives, from `dz/dt` and its
/// derivatives: the output shared by the bristle models.
#[inline(always)]
pub(crate) fn bristle_output(
    stiffness: f64,
    bristle_damping: f64,
    viscous: f64,
    omega: f64,
    z: f64,
    (z_rate, z_rate_d_omega, z_rate_d_z): (f64, f64, f64),
) -> BristleEval {
    BristleEval {
        z_rate,
        z_rate_d_omega,
        z_rate_d_z,
        torque: stiffness * z + bristle_damping * z_rate + viscous * omega,
        torque_d_omega: bristle_damping * z_rate_d_omega + viscous,
        torque_d_z: stiffness + bristle_damping * z_rate_d_z,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_below_coulomb_is_rejected_with_its_name() {
        let levels = Levels {
            static_backward: 0.3,
            ..Levels::paper()
        };
        let err = levels.check_order("plant.friction").unwrap_err();
        assert_eq!(err.parameter(), "plant.friction.static_backward");
        assert!(err.to_string().contains("0.41"), "{err}");
    }
}
