//! The lag law of a GMS model ([`LagLaw`]): the rate at which a slipping element's force
//! relaxes towards its target `alpha_i s(v)`.

/// How fast a slipping element of a [`super::Gms`] model relaxes: `dF_i/dt = rate (s_i
/// alpha_i |s(v)| - F_i)`, exactly solved over a frozen step (`F_i` follows the exponential
/// `e^(-rate t)` towards its target).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LagLaw {
    /// Lampaert, Al-Bender and Swevers (2003) literally: `dF_i/dt = sign(v) C (alpha_i -
    /// F_i / s(v))`, a rate `C / |s(v)|` (`C` = `attraction`, N m/s): faster where the
    /// friction level is lower.
    #[default]
    Lampaert,
    /// A constant rate `relaxation_rate` (1/s) whatever the level, the rule of the
    /// independent reference simulator (`../shared/refsim/`, its GMS at 300 1/s): there a
    /// slipping element follows `F_i -> s_i alpha_i s(v) + (F_i - target) e^(-rate h)`.
    /// Lampaert's law at attraction `C` relaxes like this one at `C / |s(v)|`: a constant
    /// 300 1/s is Lampaert's at 60-130 N m/s forward on Table 1's levels.
    ConstantRate,
}

crate::choice!(LagLaw, "plant.friction.lag_law" {
    Lampaert = "lampaert",
    ConstantRate = "constant_rate",
});

impl LagLaw {
    /// The relaxation rate, 1/s, of a slipping element at the Stribeck level `level` =
    /// `|s(v)|` (N m): `attraction / level` or `relaxation_rate`.
    #[inline(always)]
    pub fn rate(self, attraction: f64, relaxation_rate: f64, level: f64) -> f64 {
        match self {
            LagLaw::Lampaert => attraction / level,
            LagLaw::ConstantRate => relaxation_rate,
        }
    }

    /// [`Self::rate`] and its derivative in the speed, 1/s and 1/rad, at the level `level`
    /// whose own derivative in the speed is `level_slope` (N m s/rad).
    #[inline(always)]
    pub fn rate_and_slope(
        self,
        attraction: f64,
        relaxation_rate: f64,
        level: f64,
        level_slope: f64,
    ) -> (f64, f64) {
        match self {
            LagLaw::Lampaert => {
                let rate = attraction / level;
                (rate, -rate * level_slope / level)
            }
            LagLaw::ConstantRate => (relaxation_rate, 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_a_bad_name_is_named() {
        for law in [LagLaw::Lampaert, LagLaw::ConstantRate] {
            assert_eq!(LagLaw::from_name(law.name()).unwrap(), law);
        }
        let err = LagLaw::from_name("refsim").unwrap_err();
        assert_eq!(err.parameter(), "plant.friction.lag_law");
        assert!(err.to_string().contains("constant_rate"), "{err}");
    }

    #[test]
    fn rates_are_the_laws() {
        assert_eq!(LagLaw::Lampaert.rate(80.0, 300.0, 0.4), 80.0 / 0.4);
        assert_eq!(LagLaw::ConstantRate.rate(80.0, 300.0, 0.4), 300.0);
        assert_eq!(LagLaw::ConstantRate.rate(80.0, 300.0, 0.2), 300.0);
    }
}
