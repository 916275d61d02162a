//! The LuGre friction model (Canudas de Wit, Olsson, Astrom, Lischinsky 1995).

use super::stribeck::{NEVER_SKIP, exp_skip_threshold, stribeck};
use super::variation::{
    DwellStiction, FrictionVariation, LocalContact, Modulated, Modulation, Uniform,
};
use super::{BristleEval, BristleFriction, Levels, bristle_output};
use crate::error::Result;

/// Largest contact stiffness accepted, N m/rad: the integrator is tested stable up to here.
pub const MAX_STIFFNESS: f64 = 1e5;

/// The accepted contact stiffnesses, `(0, MAX_STIFFNESS]` N m/rad.
pub const STIFFNESS_RANGE: crate::parameters::Range =
    crate::parameters::Range::open_closed(0.0, MAX_STIFFNESS);

/// LuGre friction with direction-dependent stiffness and levels.
///
/// `sigma0 = stiffness_forward` if `z >= 0` else `stiffness_backward`;
/// `g(v) = T_c + (T_s - T_c) exp(-(v / v_s)^2)` with `T_c`, `T_s` from the side of `v`;
/// `dz/dt = v - sigma0 |v| z / g(v)`; `T_f = sigma0 z + sigma1 dz/dt + sigma2 v`, `v = omega`.
///
/// With `variation` the levels and `sigma0` vary along the travel, with `dwell` the static
/// level rises with the time stuck ([`FrictionVariation`], [`DwellStiction`]): the formulas
/// above then hold with the local values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGre {
    /// `sigma0` for `z >= 0` (`K_s` forward), N m/rad.
    pub stiffness_forward: f64,
    /// `sigma0` for `z < 0` (`K_s` backward), N m/rad.
    pub stiffness_backward: f64,
    /// Coulomb and static levels, N m.
    pub levels: Levels,
    /// `v_s`: Stribeck velocity, rad/s.
    pub stribeck_velocity: f64,
    /// `sigma1`: bristle damping, N m s/rad.
    pub bristle_damping: f64,
    /// `sigma2`: viscous friction, N m s/rad (0 in the paper preset: `D` is the viscous term).
    pub viscous: f64,
    /// Position-dependent variation of levels and stiffness; `None`: uniform.
    pub variation: Option<FrictionVariation>,
    /// Static friction rising with dwell time; `None`: constant.
    pub dwell: Option<DwellStiction>,
}

crate::describe! {
    LuGre: "lugre", template = LuGre::paper();
    stiffness_forward: real { unit: "N m/rad", range: crate::friction::lugre::STIFFNESS_RANGE, doc: "K_s (sigma0) for positive deflection" },
    stiffness_backward: real { unit: "N m/rad", range: crate::friction::lugre::STIFFNESS_RANGE, doc: "K_s (sigma0) for negative deflection" },
    stribeck_velocity: real { unit: "rad/s", range: crate::parameters::Range::positive(), doc: "v_s: Stribeck velocity" },
    bristle_damping: real { unit: "N m s/rad", range: crate::parameters::Range::non_negative(), doc: "sigma1: bristle damping" },
    viscous: real { unit: "N m s/rad", range: crate::parameters::Range::non_negative(), doc: "sigma2: viscous friction" },
    levels: flatten(super::Levels),
    variation: optional(super::FrictionVariation) { doc: "levels and stiffness varied along the travel (none: uniform)" },
    dwell: optional(super::DwellStiction) { doc: "static friction rising with the dwell time (none: constant)" },
}

impl LuGre {
    /// The paper preset. Stiffness 72 / 79 N m/rad is Table 1's `K_s`; the levels are Table 1's
    /// `T_c`, `T_s`. The paper gives no Stribeck velocity: 5e-3 rad/s (3.2 um/s at the table)
    /// puts the Stribeck drop below the slowest sliding of Fig. 12's 2 um/s ramp. The bristle
    /// damping `sigma1 = 2 sqrt(mean K_s * J) = 0.781 N m s/rad` makes the presliding
    /// oscillation of the inertia on the contact spring critically damped. `sigma2 = 0`
    /// because the plant's `D` already is the viscous term.
    pub fn paper() -> Self {
        LuGre {
            stiffness_forward: 72.0,
            stiffness_backward: 79.0,
            levels: Levels::paper(),
            stribeck_velocity: 5e-3,
            bristle_damping: 2.0 * (0.5 * (72.0 + 79.0) * 2.02e-3_f64).sqrt(),
            viscous: 0.0,
            variation: None,
            dwell: None,
        }
    }

    /// Checks every field (named `plant.friction.<field>`).
    pub fn validate(&self) -> Result<()> {
        self.validate_as("plant.friction")
    }

    /// [`LuGre::validate`] with the fields named `<owner>.<field>` (a controller's nominal
    /// model: `controller.friction`).
    pub fn validate_as(&self, owner: &str) -> Result<()> {
        crate::parameters::check_fields(self, owner)?;
        self.levels.check_order(owner)?;
        if let Some(v) = &self.variation {
            v.validate(&format!("{owner}.variation"))?;
            let bound = 1.0 + v.stiffness_amplitude * (2.0 * v.modes as f64).sqrt();
            let stiffest = self.stiffness_forward.max(self.stiffness_backward) * bound;
            if stiffest > MAX_STIFFNESS {
                return Err(crate::Error::invalid(
                    format!("{owner}.variation.stiffness_amplitude"),
                    v.stiffness_amplitude,
                    format!(
                        "small enough that the stiffest contact the variation can produce, \
                         K_s (1 + amplitude sqrt(2 modes)) = {stiffest:e} N m/rad, stays <= {MAX_STIFFNESS:e} N m/rad"
                    ),
                ));
            }
        }
        if let Some(d) = &self.dwell {
            d.validate(&format!("{owner}.dwell"))?;
        }
        if self.levels.coulomb_forward <= 0.0 || self.levels.coulomb_backward <= 0.0 {
            let (side, value) = if self.levels.coulomb_forward <= 0.0 {
                ("forward", self.levels.coulomb_forward)
            } else {
                ("backward", self.levels.coulomb_backward)
            };
            return Err(crate::Error::invalid(
                format!("{owner}.coulomb_{side}"),
                value,
                "> 0 N m for LuGre (g(v) divides dz/dt; use friction=None for no friction)",
            ));
        }
        Ok(())
    }

    /// `sigma0` on the side of `z` (forward when `z >= 0`), N m/rad.
    #[inline(always)]
    pub fn stiffness(&self, z: f64) -> f64 {
        self.nominal().stiffness(z)
    }

    /// The invariant interval of `z`, rad: for `z > 0`, `dz/dt < 0` once
    /// `sigma0 z >= T_sf >= g(v)` (any `v`), so `z <= T_sf / sigma0_f`; likewise
    /// `z >= -T_sb / sigma0_b`. The elasto-plastic model has the same bounds. These are the
    /// nominal bounds; with variation or dwell the prepared model widens them to the largest
    /// static level and smallest stiffness that can occur.
    #[inline(always)]
    pub fn deflection_bounds(&self) -> (f64, f64) {
        self.nominal().deflection_bounds()
    }

    /// The nominal (unvaried) contact: Table-1 levels and stiffness.
    #[inline(always)]
    pub fn nominal(&self) -> LocalContact {
        LocalContact {
            levels: self.levels,
            stiffness_forward: self.stiffness_forward,
            stiffness_backward: self.stiffness_backward,
        }
    }

    /// The modulation of `variation` and `dwell` on an axis of screw ratio `screw_ratio`
    /// (mm/rad), or `None` when both are `None` (the model is uniform).
    pub fn modulation(&self, screw_ratio: f64) -> Option<Modulated> {
        Modulated::new(
            self.variation.as_ref(),
            self.dwell.as_ref(),
            screw_ratio,
            true,
        )
    }

    /// The nominal model (without `variation` and `dwell`) with reciprocals precomputed for
    /// the integrator; [`LuGre::prepared_with`] for a modulated one.
    pub fn prepared(&self) -> PreparedLuGre {
        self.prepared_with(Uniform)
    }

    /// The model for the integrator, with its contact given by `modulation`.
    pub fn prepared_with<M: Modulation>(&self, modulation: M) -> PreparedLuGre<M> {
        let nominal = self.nominal();
        let bounds = modulation.deflection_bounds(&nominal);
        let (low, high) = nominal.deflection_bounds();
        // the skip is exact for the nominal levels only; a modulated contact always computes
        let exp_skip = if modulation.is_uniform() {
            exp_skip_threshold(&nominal.levels)
        } else {
            NEVER_SKIP
        };
        PreparedLuGre {
            nominal,
            exp_skip,
            bristle_damping: self.bristle_damping,
            viscous: self.viscous,
            inverse_stribeck_velocity: 1.0 / self.stribeck_velocity,
            bounds,
            scale: high.max(-low),
            modulation,
        }
    }
}

/// [`LuGre`] ready for the hot loop, its contact given by `M` ([`Uniform`]: the nominal one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreparedLuGre<M: Modulation = Uniform> {
    pub(crate) nominal: LocalContact,
    /// `(v / v_s)^2` above which the Stribeck exponential is skipped (bit-identically).
    pub(crate) exp_skip: f64,
    pub(crate) bristle_damping: f64,
    pub(crate) viscous: f64,
    pub(crate) inverse_stribeck_velocity: f64,
    /// Invariant interval of `z` for every position and dwell, rad.
    pub(crate) bounds: (f64, f64),
    /// `max(T_sf / K_sf, T_sb / K_sb)` of the nominal contact, rad.
    pub(crate) scale: f64,
    pub(crate) modulation: M,
}

impl<M: Modulation> PreparedLuGre<M> {
    /// The contact in force at motor angle `angle` (rad).
    #[inline(always)]
    pub fn local(&self, angle: f64) -> LocalContact {
        self.modulation.local(&self.nominal, angle)
    }

    /// The modulation (its dwell state, ...).
    pub fn modulation(&self) -> &M {
        &self.modulation
    }
}

impl<M: Modulation> BristleFriction for PreparedLuGre<M> {
    fn jacobian_is_exact(&self) -> bool {
        !self.modulation.varies_with_position()
    }

    #[inline(always)]
    fn deflection_bounds(&self) -> (f64, f64) {
        self.bounds
    }

    #[inline(always)]
    fn deflection_scale(&self) -> f64 {
        self.scale
    }

    #[inline(always)]
    fn after_substep(&mut self, omega: f64, h: f64) {
        let stuck = self.modulation.stuck_at(omega);
        self.modulation.after_substep(stuck, h);
    }

    #[inline(always)]
    fn evaluate(&self, angle: f64, omega: f64, z: f64) -> BristleEval {
        let c = self.local(angle);
        let sigma0 = c.stiffness(z);
        let (g, dg) = stribeck(
            c.levels.side(omega),
            self.inverse_stribeck_velocity,
            omega,
            self.exp_skip,
        );
        let inv_g = 1.0 / g;
        let abs_v = omega.abs();
        // sign(v) in {-1, 0, 1}, branch-free: at rest the sign of v is noise, a branch on it
        // would be mispredicted half the time
        let sign_v = ((omega > 0.0) as i32 - (omega < 0.0) as i32) as f64;
        let z_rate = omega - sigma0 * abs_v * z * inv_g;
        // d/dv (|v| / g(v)) = (sign(v) g - |v| g') / g^2
        let z_rate_d_omega = 1.0 - sigma0 * z * (sign_v * g - abs_v * dg) * inv_g * inv_g;
        let z_rate_d_z = -sigma0 * abs_v * inv_g;
        bristle_output(
            sigma0,
            self.bristle_damping,
            self.viscous,
            omega,
            z,
            (z_rate, z_rate_d_omega, z_rate_d_z),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_bristle_damping_is_critical() {
        let m = LuGre::paper();
        assert!(
            (m.bristle_damping - 0.781).abs() < 5e-4,
            "{}",
            m.bristle_damping
        );
        m.validate().unwrap();
    }

    #[test]
    fn steady_sliding_gives_stribeck_level() {
        // In steady sliding dz/dt = 0, so z = g(v) / sigma0 and T_f = g(v) + sigma2 v.
        let m = LuGre::paper().prepared();
        let v = -0.2;
        let z = -LuGre::paper().levels.coulomb_backward / 79.0;
        let e = m.evaluate(0.0, v, z);
        assert!(e.z_rate.abs() < 1e-12, "{}", e.z_rate);
        assert!((e.torque + 0.41).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let m = LuGre::paper().prepared();
        for &(v, z) in &[(2e-3, 3e-3), (-4e-3, -5e-3), (0.3, 1e-3), (-1e-3, 2e-3)] {
            let e = m.evaluate(0.0, v, z);
            let h = 1e-9;
            let dv =
                (m.evaluate(0.0, v + h, z).z_rate - m.evaluate(0.0, v - h, z).z_rate) / (2.0 * h);
            let dz =
                (m.evaluate(0.0, v, z + h).z_rate - m.evaluate(0.0, v, z - h).z_rate) / (2.0 * h);
            let tv =
                (m.evaluate(0.0, v + h, z).torque - m.evaluate(0.0, v - h, z).torque) / (2.0 * h);
            let tz =
                (m.evaluate(0.0, v, z + h).torque - m.evaluate(0.0, v, z - h).torque) / (2.0 * h);
            for (a, b) in [
                (e.z_rate_d_omega, dv),
                (e.z_rate_d_z, dz),
                (e.torque_d_omega, tv),
                (e.torque_d_z, tz),
            ] {
                assert!(
                    (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                    "{a} vs {b} at {v}, {z}"
                );
            }
        }
    }

    #[test]
    fn varied_contact_keeps_exact_omega_and_z_derivatives_at_the_local_levels() {
        let model = LuGre {
            variation: Some(FrictionVariation {
                static_amplitude: 0.3,
                coulomb_amplitude: 0.3,
                stiffness_amplitude: 0.3,
                correlation_length: 0.05,
                ..FrictionVariation::none()
            }),
            ..LuGre::paper()
        };
        model.validate().unwrap();
        let m = model.prepared_with(model.modulation(std::f64::consts::FRAC_2_PI).unwrap());
        let uniform = LuGre::paper().prepared();
        let mut differs = false;
        for &(angle, v, z) in &[(0.01, 2e-3, 3e-3), (0.2, -4e-3, -5e-3), (-0.3, 0.3, 1e-3)] {
            let e = m.evaluate(angle, v, z);
            differs |= e != uniform.evaluate(angle, v, z);
            let h = 1e-9;
            let dv = (m.evaluate(angle, v + h, z).z_rate - m.evaluate(angle, v - h, z).z_rate)
                / (2.0 * h);
            let dz = (m.evaluate(angle, v, z + h).z_rate - m.evaluate(angle, v, z - h).z_rate)
                / (2.0 * h);
            let tz = (m.evaluate(angle, v, z + h).torque - m.evaluate(angle, v, z - h).torque)
                / (2.0 * h);
            for (a, b) in [
                (e.z_rate_d_omega, dv),
                (e.z_rate_d_z, dz),
                (e.torque_d_z, tz),
            ] {
                assert!(
                    (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                    "{a} vs {b} at {angle}"
                );
            }
        }
        assert!(differs, "the variation changes the friction");
        // bounds: the widened interval contains the local one everywhere
        let (low, high) = m.deflection_bounds();
        for i in 0..2000 {
            let (l, h) = m.local(i as f64 * 1e-3 - 1.0).deflection_bounds();
            assert!(low <= l && h <= high);
        }
        assert_eq!(m.deflection_scale(), uniform.deflection_scale());
    }

    #[test]
    fn variation_may_not_push_the_stiffness_past_the_tested_range() {
        let m = LuGre {
            stiffness_forward: 9e4,
            variation: Some(FrictionVariation {
                stiffness_amplitude: 0.2,
                ..FrictionVariation::none()
            }),
            ..LuGre::paper()
        };
        let err = m.validate().unwrap_err();
        assert_eq!(
            err.parameter(),
            "plant.friction.variation.stiffness_amplitude"
        );
        let m = LuGre {
            dwell: Some(DwellStiction {
                gain: 0.3,
                time_constant: -1.0,
                stuck_speed: 1e-3,
                initial_dwell: 0.0,
            }),
            ..LuGre::paper()
        };
        assert_eq!(
            m.validate().unwrap_err().parameter(),
            "plant.friction.dwell.time_constant"
        );
    }

    #[test]
    fn stiffness_above_the_tested_range_is_rejected() {
        let m = LuGre {
            stiffness_backward: 2e5,
            ..LuGre::paper()
        };
        let err = m.validate().unwrap_err();
        assert_eq!(err.parameter(), "plant.friction.stiffness_backward");
    }
}
