//! The classical static + Coulomb friction model of Fig. 1.

use super::Levels;
use super::variation::{DwellStiction, FrictionVariation, Modulated};
use crate::error::Result;

/// Static + Coulomb friction (Fig. 1). At rest the contact sticks while the applied torque
/// `|T_a| <= T_s` (side of `T_a`) and the friction torque balances it; in slip the friction
/// is `T_c sign(omega)`. Stick and slip are switched by [`crate::stepping::CoulombStepper`]:
/// a zero crossing of the speed sticks the axis, which stays stuck until `|T_a|` exceeds
/// `T_s`. Because `T_s >= T_c` this hysteresis cannot chatter.
///
/// With `variation` both levels vary along the travel (its `stiffness_amplitude` is checked
/// but not applied: the model has no stiffness); with `dwell` the static level rises with
/// the time the axis has been stuck (the stepper's stick state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coulomb {
    /// Coulomb and static levels, N m.
    pub levels: Levels,
    /// Position-dependent variation of the levels; `None`: uniform.
    pub variation: Option<FrictionVariation>,
    /// Static friction rising with dwell time; `None`: constant.
    pub dwell: Option<DwellStiction>,
}

crate::describe! {
    Coulomb: "coulomb", template = Coulomb::paper();
    levels: flatten(super::Levels),
    variation: optional(super::FrictionVariation) { doc: "levels and stiffness varied along the travel (none: uniform)" },
    dwell: optional(super::DwellStiction) { doc: "static friction rising with the dwell time (none: constant)" },
}

impl Coulomb {
    /// Table 1's levels.
    pub fn paper() -> Self {
        Coulomb {
            levels: Levels::paper(),
            variation: None,
            dwell: None,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "plant.friction")?;
        self.levels.check_order("plant.friction")?;
        if let Some(v) = &self.variation {
            v.validate("plant.friction.variation")?;
        }
        if let Some(d) = &self.dwell {
            d.validate("plant.friction.dwell")?;
        }
        Ok(())
    }

    /// The modulation of `variation` and `dwell` on an axis of screw ratio `screw_ratio`
    /// (mm/rad), or `None` when both are `None`.
    pub fn modulation(&self, screw_ratio: f64) -> Option<Modulated> {
        Modulated::new(
            self.variation.as_ref(),
            self.dwell.as_ref(),
            screw_ratio,
            false,
        )
    }
}
