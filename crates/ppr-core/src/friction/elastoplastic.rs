//! The elasto-plastic friction model (Dupont, Hayward, Armstrong, Altpeter 2002).

use super::stribeck::{NEVER_SKIP, stribeck};
use super::variation::{Modulated, Modulation, Uniform};
use super::{BristleEval, BristleFriction, LuGre, PreparedLuGre, bristle_output};
use crate::error::Result;
use std::f64::consts::PI;

/// Elasto-plastic friction: true stiction. Below the breakaway deflection `z_ba` the contact
/// is a linear spring (`dz/dt = v`, no drift under a constant force); between `z_ba` and the
/// steady-state deflection `z_ss(v) = g(v) / sigma0` it yields smoothly; at `z_ss` it slides.
///
/// `dz/dt = v (1 - alpha(z, v) z / z_ss(v))`, `T_f = sigma0 z + sigma1 dz/dt + sigma2 v`,
/// `alpha = 0` when `z` and `v` have opposite signs or `|z| <= z_ba`,
/// `alpha = (1 + sin(pi (|z| - (z_ss + z_ba) / 2) / (z_ss - z_ba))) / 2` between, `1` beyond.
/// Here `z_ba = breakaway_ratio * z_ss(v)`, so the elastic range scales with the Stribeck
/// curve and `0 < z_ba < z_ss` holds at every speed (Dupont et al.'s condition).
///
/// `contact.variation` and `contact.dwell` vary the levels and stiffness with position and
/// raise the static level with dwell time, as for [`LuGre`]; `z_ss` then follows the local
/// Stribeck curve and stiffness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElastoPlastic {
    /// Stiffness `sigma0` (forward for `z >= 0`), levels, Stribeck velocity, bristle damping
    /// `sigma1`, viscous `sigma2`, variation and dwell: the contact parameters the model
    /// shares with LuGre.
    pub contact: LuGre,
    /// `z_ba / z_ss`: the fraction of the steady-state deflection that is purely elastic, in (0, 1).
    pub breakaway_ratio: f64,
}

crate::describe! {
    ElastoPlastic: "elastoplastic", template = ElastoPlastic::paper();
    contact: flatten(super::LuGre),
    breakaway_ratio: real { unit: "1", range: crate::parameters::Range::open(0.0, 1.0), doc: "z_ba / z_ss: the purely elastic fraction of the steady-state deflection" },
}

impl ElastoPlastic {
    /// The LuGre paper preset's stiffness, levels, Stribeck velocity and damping, elastic up
    /// to 98 % of the steady-state deflection: the paper's contact is a linear spring up to
    /// breakaway (Eq. 22, Fig. 12), and a 2 % yield zone keeps Dupont's smooth transition.
    /// Under a slow torque ramp the axis then breaks away within 2 % of `T_s` after the
    /// presliding of Eq. (24), 3.89 / 5.40 um.
    pub fn paper() -> Self {
        ElastoPlastic {
            contact: LuGre::paper(),
            breakaway_ratio: 0.98,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        self.contact.validate()?;
        crate::parameters::check_fields(self, "plant.friction")
    }

    /// The modulation of the contact's `variation` and `dwell` on an axis of screw ratio
    /// `screw_ratio` (mm/rad), or `None` when both are `None`.
    pub fn modulation(&self, screw_ratio: f64) -> Option<Modulated> {
        self.contact.modulation(screw_ratio)
    }

    /// The nominal model (without `variation` and `dwell`) with constants precomputed for
    /// the integrator; [`ElastoPlastic::prepared_with`] for a modulated one.
    pub fn prepared(&self) -> PreparedElastoPlastic {
        self.prepared_with(Uniform)
    }

    /// The model for the integrator, with its contact given by `modulation`.
    pub fn prepared_with<M: Modulation>(&self, modulation: M) -> PreparedElastoPlastic<M> {
        PreparedElastoPlastic {
            contact: self.contact.prepared_with(modulation),
            breakaway_ratio: self.breakaway_ratio,
            inverse_width: 1.0 / (1.0 - self.breakaway_ratio),
            centre: 0.5 * (1.0 + self.breakaway_ratio),
        }
    }
}

/// [`ElastoPlastic`] ready for the hot loop, its contact given by `M`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreparedElastoPlastic<M: Modulation = Uniform> {
    contact: PreparedLuGre<M>,
    breakaway_ratio: f64,
    inverse_width: f64,
    centre: f64,
}

impl<M: Modulation> PreparedElastoPlastic<M> {
    /// `alpha(s)` and `d alpha / d s` at `s = |z| / z_ss`.
    #[inline(always)]
    fn alpha(&self, s: f64) -> (f64, f64) {
        if s <= self.breakaway_ratio {
            (0.0, 0.0)
        } else if s >= 1.0 {
            (1.0, 0.0)
        } else {
            let phase = PI * (s - self.centre) * self.inverse_width;
            (
                0.5 * (1.0 + phase.sin()),
                0.5 * PI * self.inverse_width * phase.cos(),
            )
        }
    }

    /// The prepared contact (its modulation and dwell state).
    pub fn contact(&self) -> &PreparedLuGre<M> {
        &self.contact
    }
}

impl<M: Modulation> BristleFriction for PreparedElastoPlastic<M> {
    fn jacobian_is_exact(&self) -> bool {
        !self.contact.modulation.varies_with_position()
    }

    #[inline(always)]
    fn deflection_bounds(&self) -> (f64, f64) {
        self.contact.deflection_bounds()
    }

    #[inline(always)]
    fn deflection_scale(&self) -> f64 {
        self.contact.deflection_scale()
    }

    #[inline(always)]
    fn after_substep(&mut self, omega: f64, h: f64) {
        self.contact.after_substep(omega, h);
    }

    #[inline(always)]
    fn evaluate(&self, angle: f64, omega: f64, z: f64) -> BristleEval {
        let m = &self.contact;
        let c = m.local(angle);
        let sigma0 = c.stiffness(z);
        let same_direction = (z > 0.0 && omega > 0.0) || (z < 0.0 && omega < 0.0);
        let (z_rate, z_rate_d_omega, z_rate_d_z) = if same_direction {
            // no skip: the derivative enters where terms cancel, so skipping would change bits
            let (g, dg) = stribeck(
                c.levels.side(omega),
                m.inverse_stribeck_velocity,
                omega,
                NEVER_SKIP,
            );
            let inv_g = 1.0 / g;
            let abs_v = omega.abs();
            let sign_v = omega.signum();
            let s = sigma0 * z.abs() * inv_g;
            let (alpha, d_alpha) = self.alpha(s);
            // q = sigma0 |v| z / g, the LuGre term; dz/dt = v - alpha(s) q.
            let q = sigma0 * abs_v * z * inv_g;
            let ds_dz = sigma0 * z.signum() * inv_g;
            let ds_dv = -s * dg * inv_g;
            let dq_dv = sigma0 * z * (sign_v * g - abs_v * dg) * inv_g * inv_g;
            let dq_dz = sigma0 * abs_v * inv_g;
            (
                omega - alpha * q,
                1.0 - d_alpha * ds_dv * q - alpha * dq_dv,
                -d_alpha * ds_dz * q - alpha * dq_dz,
            )
        } else {
            (omega, 1.0, 0.0)
        };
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
    fn below_breakaway_the_contact_is_a_pure_spring() {
        let m = ElastoPlastic::paper().prepared();
        // 80 % of the forward static deflection, still moving forward: no plastic slip.
        let z = 0.8 * 0.44 / 72.0;
        let e = m.evaluate(0.0, 1e-4, z);
        assert_eq!(e.z_rate, 1e-4);
        // beyond z_ss it slides: dz/dt has the opposite sign of the overshoot
        let e = m.evaluate(0.0, 1e-4, 1.01 * 0.44 / 72.0);
        assert!(e.z_rate < 0.0);
        // unloading (opposite signs) is elastic
        assert_eq!(m.evaluate(0.0, -1e-4, z).z_rate, -1e-4);
    }

    #[test]
    fn jacobian_matches_finite_differences_in_the_yield_zone() {
        let m = ElastoPlastic::paper().prepared();
        let z_ss = 0.44 / 72.0;
        for &(v, z) in &[
            (1e-4, 0.99 * z_ss),
            (2e-4, 0.985 * z_ss),
            (-1e-4, -0.99 * 0.67 / 79.0),
        ] {
            let e = m.evaluate(0.0, v, z);
            // inside the yield zone: partly plastic, 0 < (dz/dt) / v < 1
            let share = e.z_rate / v;
            assert!(share > 0.0 && share < 1.0, "{share} at {v}, {z}");
            let h = 1e-10;
            let dv =
                (m.evaluate(0.0, v + h, z).z_rate - m.evaluate(0.0, v - h, z).z_rate) / (2.0 * h);
            let dz =
                (m.evaluate(0.0, v, z + h).z_rate - m.evaluate(0.0, v, z - h).z_rate) / (2.0 * h);
            assert!(
                (e.z_rate_d_omega - dv).abs() < 1e-4 * (1.0 + dv.abs()),
                "{} {dv}",
                e.z_rate_d_omega
            );
            assert!(
                (e.z_rate_d_z - dz).abs() < 1e-4 * (1.0 + dz.abs()),
                "{} {dz}",
                e.z_rate_d_z
            );
        }
    }

    #[test]
    fn ratio_must_lie_inside_the_unit_interval() {
        for bad in [0.0, 1.0, f64::NAN] {
            let m = ElastoPlastic {
                breakaway_ratio: bad,
                ..ElastoPlastic::paper()
            };
            assert_eq!(
                m.validate().unwrap_err().parameter(),
                "plant.friction.breakaway_ratio"
            );
        }
    }
}
