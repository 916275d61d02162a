//! The classical static + Coulomb friction model of Fig. 1.

use super::Levels;

/// Static + Coulomb friction (Fig. 1). At rest the contact sticks while the applied torque
/// `|T_a| <= T_s` (side of `T_a`) and the friction torque balances it; in slip the friction
/// is `T_c sign(omega)`. Stick and slip are switched by [`crate::integrator::CoulombStepper`]:
/// a zero crossing of the speed sticks the axis, which stays stuck until `|T_a|` exceeds
/// `T_s`. Because `T_s >= T_c` this hysteresis cannot chatter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coulomb {
    /// Coulomb and static levels, N m.
    pub levels: Levels,
}

impl Coulomb {
    /// Table 1's levels.
    pub fn paper() -> Self {
        Coulomb {
            levels: Levels::paper(),
        }
    }
}
