//! The stiction spring: a linear presliding spring up to breakaway, Coulomb friction in slip.

use super::{Levels, LocalContact};
use crate::error::Result;

/// Stiction spring friction, direction-dependent: with the voltage held it makes the plant
/// piecewise affine, so it can be advanced exactly ([`crate::stepping::exact::ExactStepper`]) as well
/// as by the fixed sub-step ([`crate::stepping::stiction_spring::StictionSpringStepper`]).
///
/// * **Stuck**: `T_f = K_s delta + sigma1 omega` with `delta = theta - theta_anchor` (rad)
///   and `K_s` from the side of `delta` (`stiffness_forward` for `delta >= 0`). The contact
///   breaks away when `K_s delta` reaches `T_s` on that side, at `delta = T_sf / K_sf` or
///   `delta = -T_sb / K_sb`, and slips in that direction.
/// * **Slip** in direction `s = +-1`: `T_f = s T_c` (side `s`). Slip ends when `omega`
///   reaches 0; the contact sticks again with the anchor placed so that
///   `delta = s T_c / K_s`: the friction torque is continuous at the switch.
///
/// With the plant's direction-dependent `D` (forward for `omega > 0`) the model has four
/// stuck modes (sides of `delta` and `omega`) and two slip modes, all affine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StictionSpring {
    /// `K_s` for `delta >= 0`, N m/rad.
    pub stiffness_forward: f64,
    /// `K_s` for `delta < 0`, N m/rad.
    pub stiffness_backward: f64,
    /// `T_c` (slip) and `T_s` (breakaway) per side, N m.
    pub levels: Levels,
    /// `sigma1`: damping of the presliding spring while stuck, N m s/rad.
    pub bristle_damping: f64,
}

crate::describe! {
    StictionSpring: "stiction_spring", template = StictionSpring::paper();
    stiffness_forward: real { unit: "N m/rad", range: crate::friction::lugre::STIFFNESS_RANGE, doc: "K_s (sigma0) for positive deflection" },
    stiffness_backward: real { unit: "N m/rad", range: crate::friction::lugre::STIFFNESS_RANGE, doc: "K_s (sigma0) for negative deflection" },
    bristle_damping: real { unit: "N m s/rad", range: crate::parameters::Range::non_negative(), doc: "sigma1: damping of the presliding spring while stuck" },
    levels: flatten(super::Levels),
}

impl StictionSpring {
    /// Table 1: `K_s` 72 / 79 N m/rad, the levels of [`Levels::paper`], and the critical
    /// `sigma1 = 2 sqrt(mean K_s * J) = 0.781` N m s/rad of the LuGre preset.
    pub fn paper() -> Self {
        let lugre = super::LuGre::paper();
        StictionSpring {
            stiffness_forward: lugre.stiffness_forward,
            stiffness_backward: lugre.stiffness_backward,
            levels: Levels::paper(),
            bristle_damping: lugre.bristle_damping,
        }
    }

    /// Checks every field (names `plant.friction.<field>`).
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "plant.friction")?;
        self.levels.check_order("plant.friction")
    }

    /// The contact as levels and stiffness (what the bristle models call it).
    #[inline(always)]
    fn contact(&self) -> LocalContact {
        LocalContact {
            levels: self.levels,
            stiffness_forward: self.stiffness_forward,
            stiffness_backward: self.stiffness_backward,
        }
    }

    /// `K_s` on the side of `delta` (forward when `delta >= 0`), N m/rad.
    #[inline(always)]
    pub fn stiffness(&self, delta: f64) -> f64 {
        self.contact().stiffness(delta)
    }

    /// The breakaway deflections `(T_sf / K_sf, T_sb / K_sb)`, rad (magnitudes).
    pub fn breakaway_deflections(&self) -> (f64, f64) {
        let (low, high) = self.contact().deflection_bounds();
        (high, -low)
    }

    /// The deflection at which a slip in direction `s` (+-1) sticks again,
    /// `s T_c / K_s` (side `s`), rad.
    #[inline(always)]
    pub fn restick_deflection(&self, s: f64) -> f64 {
        s * self.levels.side(s).0 / self.stiffness(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_preset_is_valid_and_critically_damped() {
        let m = StictionSpring::paper();
        m.validate().unwrap();
        assert!((m.bristle_damping - 0.781).abs() < 1e-3);
        let (f, b) = m.breakaway_deflections();
        assert_eq!(f, 0.44 / 72.0);
        assert_eq!(b, 0.67 / 79.0);
        assert_eq!(m.restick_deflection(-1.0), -0.41 / 79.0);
    }

    #[test]
    fn bad_fields_are_named() {
        let cases = [
            (
                StictionSpring {
                    stiffness_forward: 0.0,
                    ..StictionSpring::paper()
                },
                "plant.friction.stiffness_forward",
            ),
            (
                StictionSpring {
                    stiffness_backward: 2e5,
                    ..StictionSpring::paper()
                },
                "plant.friction.stiffness_backward",
            ),
            (
                StictionSpring {
                    bristle_damping: f64::NAN,
                    ..StictionSpring::paper()
                },
                "plant.friction.bristle_damping",
            ),
            (
                StictionSpring {
                    levels: Levels {
                        static_forward: 0.1,
                        ..Levels::paper()
                    },
                    ..StictionSpring::paper()
                },
                "plant.friction.static_forward",
            ),
        ];
        for (model, name) in cases {
            assert_eq!(model.validate().unwrap_err().parameter(), name);
        }
    }
}
