//! The element law of a GMS model ([`ElementLaw`]): how its stiffness and static level are
//! shared among the elements, by name. What follows from it is `gms_elements.rs`'s.

/// The element law of a [`super::Gms`] model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ElementLaw {
    /// Equal stiffness `k_i = K_s / N`; element `i` (1-based) breaks at a deflection
    /// `delta_i ∝ (i/N)^p` (`p` = `spread`), so `alpha_i = (i/N)^p / sum_j (j/N)^p`. The
    /// initial stiffness is `K_s`; the last element breaks at `delta_N = alpha_N N T_s / K_s`
    /// (`T_s / K_s` only for `p = 0`).
    #[default]
    EqualStiffness,
    /// Equal force shares `alpha_i = 1 / N`; element `i` breaks at `i/N` of the presliding
    /// range `T_s / K_s` and has stiffness `k_i = K_s N alpha_i / i = K_s / i`, so the
    /// initial stiffness is `H_N K_s` (`H_N` the `N`-th harmonic number) and the virgin curve
    /// reaches `T_s` exactly at `T_s / K_s`, the Eq. 24 presliding range of a spring `K_s`.
    /// More concave than [`ElementLaw::EqualStiffness`]: `F(x) = m T_s / N + K_s x (H_N -
    /// H_m)` on `[delta_m, delta_{m+1}]`. `spread` is not used.
    EqualForce,
}

crate::choice!(ElementLaw, "plant.friction.element_law" {
    EqualStiffness = "equal_stiffness",
    EqualForce = "equal_force",
});

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_a_bad_name_is_named() {
        for law in [ElementLaw::EqualStiffness, ElementLaw::EqualForce] {
            assert_eq!(ElementLaw::from_name(law.name()).unwrap(), law);
        }
        let err = ElementLaw::from_name("harmonic").unwrap_err();
        assert_eq!(err.parameter(), "plant.friction.element_law");
        assert!(err.to_string().contains("equal_force"), "{err}");
    }
}
