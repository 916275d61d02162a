//! The LuGre friction model (Canudas de Wit, Olsson, Astrom, Lischinsky 1995).

use super::{BristleEval, BristleFriction, Levels, bristle_output, stribeck};
use crate::error::{Result, non_negative, positive, within};

/// Largest contact stiffness accepted, N m/rad: the integrator is tested stable up to here.
pub const MAX_STIFFNESS: f64 = 1e5;

/// LuGre friction with direction-dependent stiffness and levels.
///
/// `sigma0 = stiffness_forward` if `z >= 0` else `stiffness_backward`;
/// `g(v) = T_c + (T_s - T_c) exp(-(v / v_s)^2)` with `T_c`, `T_s` from the side of `v`;
/// `dz/dt = v - sigma0 |v| z / g(v)`; `T_f = sigma0 z + sigma1 dz/dt + sigma2 v`, `v = omega`.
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
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        within(
            "plant.friction.stiffness_forward",
            self.stiffness_forward,
            f64::MIN_POSITIVE,
            MAX_STIFFNESS,
            "N m/rad (> 0)",
        )?;
        within(
            "plant.friction.stiffness_backward",
            self.stiffness_backward,
            f64::MIN_POSITIVE,
            MAX_STIFFNESS,
            "N m/rad (> 0)",
        )?;
        self.levels.validate("plant.friction")?;
        positive(
            "plant.friction.stribeck_velocity",
            self.stribeck_velocity,
            "rad/s",
        )?;
        non_negative(
            "plant.friction.bristle_damping",
            self.bristle_damping,
            "N m s/rad",
        )?;
        non_negative("plant.friction.viscous", self.viscous, "N m s/rad")?;
        if self.levels.coulomb_forward <= 0.0 || self.levels.coulomb_backward <= 0.0 {
            let (name, value) = if self.levels.coulomb_forward <= 0.0 {
                (
                    "plant.friction.coulomb_forward",
                    self.levels.coulomb_forward,
                )
            } else {
                (
                    "plant.friction.coulomb_backward",
                    self.levels.coulomb_backward,
                )
            };
            return Err(crate::Error::invalid(
                name,
                value,
                "> 0 N m for LuGre (g(v) divides dz/dt; use friction=None for no friction)",
            ));
        }
        Ok(())
    }

    /// `sigma0` on the side of `z` (forward when `z >= 0`), N m/rad.
    #[inline(always)]
    pub fn stiffness(&self, z: f64) -> f64 {
        if z >= 0.0 {
            self.stiffness_forward
        } else {
            self.stiffness_backward
        }
    }

    /// The invariant interval of `z`, rad: for `z > 0`, `dz/dt < 0` once
    /// `sigma0 z >= T_sf >= g(v)` (any `v`), so `z <= T_sf / sigma0_f`; likewise
    /// `z >= -T_sb / sigma0_b`. The elasto-plastic model has the same bounds.
    #[inline(always)]
    pub fn deflection_bounds(&self) -> (f64, f64) {
        (
            -self.levels.static_backward / self.stiffness_backward,
            self.levels.static_forward / self.stiffness_forward,
        )
    }

    /// The model with reciprocals precomputed for the integrator.
    pub fn prepared(&self) -> PreparedLuGre {
        PreparedLuGre {
            model: *self,
            inverse_stribeck_velocity: 1.0 / self.stribeck_velocity,
        }
    }
}

/// [`LuGre`] ready for the hot loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreparedLuGre {
    model: LuGre,
    inverse_stribeck_velocity: f64,
}

impl BristleFriction for PreparedLuGre {
    #[inline(always)]
    fn deflection_bounds(&self) -> (f64, f64) {
        self.model.deflection_bounds()
    }

    #[inline(always)]
    fn evaluate(&self, omega: f64, z: f64) -> BristleEval {
        let m = &self.model;
        let sigma0 = m.stiffness(z);
        let (g, dg) = stribeck(&m.levels, self.inverse_stribeck_velocity, omega);
        let inv_g = 1.0 / g;
        let abs_v = omega.abs();
        let sign_v = if omega > 0.0 {
            1.0
        } else if omega < 0.0 {
            -1.0
        } else {
            0.0
        };
        let z_rate = omega - sigma0 * abs_v * z * inv_g;
        // d/dv (|v| / g(v)) = (sign(v) g - |v| g') / g^2
        let z_rate_d_omega = 1.0 - sigma0 * z * (sign_v * g - abs_v * dg) * inv_g * inv_g;
        let z_rate_d_z = -sigma0 * abs_v * inv_g;
        bristle_output(
            sigma0,
            m.bristle_damping,
            m.viscous,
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
        let e = m.evaluate(v, z);
        assert!(e.z_rate.abs() < 1e-12, "{}", e.z_rate);
        assert!((e.torque + 0.41).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let m = LuGre::paper().prepared();
        for &(v, z) in &[(2e-3, 3e-3), (-4e-3, -5e-3), (0.3, 1e-3), (-1e-3, 2e-3)] {
            let e = m.evaluate(v, z);
            let h = 1e-9;
            let dv = (m.evaluate(v + h, z).z_rate - m.evaluate(v - h, z).z_rate) / (2.0 * h);
            let dz = (m.evaluate(v, z + h).z_rate - m.evaluate(v, z - h).z_rate) / (2.0 * h);
            let tv = (m.evaluate(v + h, z).torque - m.evaluate(v - h, z).torque) / (2.0 * h);
            let tz = (m.evaluate(v, z + h).torque - m.evaluate(v, z - h).torque) / (2.0 * h);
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
    fn stiffness_above_the_tested_range_is_rejected() {
        let m = LuGre {
            stiffness_backward: 2e5,
            ..LuGre::paper()
        };
        let err = m.validate().unwrap_err();
        assert_eq!(err.parameter(), "plant.friction.stiffness_backward");
    }
}
