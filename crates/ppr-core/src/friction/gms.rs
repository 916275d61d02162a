//! The Generalized Maxwell-Slip model (Lampaert, Al-Bender and Swevers 2003, "A generalized
//! Maxwell-slip friction model appropriate for control purposes"), direction-dependent, with
//! an optional stochastic asperity state. Stepped by [`crate::stepping::gms::GmsStepper`] (fixed
//! sub-step) and [`crate::stepping::gms::adaptive::AdaptiveGmsStepper`] (the default).

use super::Levels;
pub use super::gms_lag::LagLaw;
pub use super::gms_law::ElementLaw;
use super::stribeck::{LN2_HI, LN2_LO, exp_neg};
use super::variation::{DwellStiction, FrictionVariation, Modulated};
use crate::error::{Error, Result};

/// Most Maxwell-slip elements `N` (fixed-size arrays: the model stays `Copy`).
pub const MAX_ELEMENTS: usize = 16;
/// Largest `spread` exponent `p` (beyond it `(1/N)^p` of the first element is negligible).
pub const MAX_SPREAD: f64 = 20.0;
/// Largest Stribeck shape exponent `delta`.
pub const MAX_SHAPE: f64 = 10.0;

/// Generalized Maxwell-slip friction: `N` parallel elements of stiffness `k_i`, element
/// `i` (1-based) breaking away at the deflection `delta_i` with the force share
/// `alpha_i = k_i delta_i / T_s`, `sum_i alpha_i = 1`, by the [`ElementLaw`]: equal
/// stiffness `k_i = K_s / N` and `delta_i ∝ (i/N)^p` (the default), or equal force shares
/// `alpha_i = 1/N` with `k_i = K_s / i`, `delta_i = (i/N) T_s / K_s`.
///
/// * **Stuck** element: `F_i = k_i (theta - anchor_i)`, `k_i` from the side of its deflection.
///   It breaks away, in the direction `s = sign(F_i)` of the motion (`s omega > 0`), when
///   `|F_i|` reaches `alpha_i m_i s(omega)` on side `s`, `m_i` its asperity multiplier.
/// * **Slipping** element (direction `s`): `dF_i/dt = sign(v) C (alpha_i - F_i / s(v))` with
///   the signed Stribeck curve `s(v) = sign(v) (T_c + (T_s - T_c) exp(-|v/v_s|^delta))`:
///   `F_i` relaxes to `alpha_i s(v)` at the rate `C / |s(v)|` (the friction lag; the
///   [`LagLaw`] `lag_law`, with `"constant_rate"` at `relaxation_rate` instead). It sticks
///   again when `omega` reaches 0 or changes sign, with `F_i` continuous.
/// * `T_f = sum_i F_i + sum_stuck (k_i / sum_j k_j) sigma1 omega + sigma2 omega`.
///
/// Virgin presliding: `F(x) = sum_i k_i min(x, delta_i)`, piecewise linear and concave,
/// reaching `T_s` at `x = delta_N`; equal stiffness with `p = 0` (all elements alike) is
/// the stiction spring.
///
/// Asperities: every time an element sticks (and at `t = 0`) `m_i` is redrawn uniformly in
/// `[1 - a, 1 + a]` from a counter-based stream ([`asperity_multiplier`]: splitmix64 of
/// `(seed, i, count)`), bit-identical everywhere; `a = 0` gives `m_i = 1` exactly.
///
/// **Position field** (`variation`, a [`FrictionVariation`]: random texture and the screw's
/// periodic part, at the table position `y = start_position + G_r theta`): the levels
/// `T_s(y)`, `T_c(y)` of both sides are those of [`FrictionVariation`], and every element
/// sees them at once, through the Stribeck curve `s(v; y)`: a stuck element breaks away when
/// `|F_i|` reaches `alpha_i m_i |s(omega; y)|`, a slipping one relaxes to `alpha_i s(v; y)`
/// (at `C / |s(v; y)|` under Lampaert's law). The Maxwell-slip elements are the asperity
/// junctions of the one contact, which sits at one place of the track: what the track
/// varies along the travel (preload, lubrication, surface texture) is the strength of the
/// junctions, so it scales every element's break-away level by the same factor, while the
/// element stiffnesses `k_i` (the elastic asperities, Table 1's `K_s`) and the shares
/// `alpha_i` stay. An element's force is a state and never jumps with the position: a stuck
/// element whose level falls below its force along the motion breaks away there, a slipping
/// one follows the new level with its lag, and its break-away deflection `alpha_i T_s(y) /
/// k_i` follows the level. The stiffness field (`stiffness_amplitude`) is refused for that
/// reason. The levels are evaluated where each step needs them (the slipping targets at the
/// predicted mid-step position, the thresholds at the step's ends).
///
/// **Dwell** (`dwell`, a [`DwellStiction`], its meaning for the bristle models): the static
/// levels rise by `1 + gain tau / (tau + time_constant)` with the time `tau` the contact has
/// been stuck, `|omega| <= stuck_speed` at the end of a (sub-)step (partial slip of the
/// first elements in presliding counts as stuck, like a bristle's presliding), reset to 0
/// otherwise; updated after every accepted step, outside the step.
///
/// Without `variation` and `dwell` (both `None`) and with the default `lag_law` the model is
/// the uniform Lampaert model bit for bit; a variation with zero amplitudes too.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gms {
    /// `K_s` (total, all elements stuck) for positive deflection, N m/rad.
    pub stiffness_forward: f64,
    /// `K_s` for negative deflection, N m/rad.
    pub stiffness_backward: f64,
    /// `T_c` and `T_s` per side, N m.
    pub levels: Levels,
    /// `v_s`, rad/s.
    pub stribeck_velocity: f64,
    /// `delta`, the Stribeck exponent (2 is Gaussian).
    pub stribeck_shape: f64,
    /// `N`, 1..=16.
    pub elements: usize,
    /// How `K_s` and `T_s` are shared among the elements.
    pub element_law: ElementLaw,
    /// `p`: break-away deflections `delta_i ∝ (i/N)^p` (equal-stiffness law only).
    pub spread: f64,
    /// `C`, the attraction parameter, N m/s.
    pub attraction: f64,
    /// `sigma1`, total damping of the stuck elements (shared by stiffness), N m s/rad.
    pub bristle_damping: f64,
    /// `sigma2`, viscous friction, N m s/rad.
    pub viscous: f64,
    /// `a`: the asperity multipliers are uniform in `[1 - a, 1 + a]`, `0 <= a < 1`.
    pub asperity_spread: f64,
    /// Seed of the asperity stream.
    pub seed: u64,
    /// Levels varied along the travel (random texture, periodic part); `None`: uniform.
    pub variation: Option<FrictionVariation>,
    /// Static levels rising with the dwell time; `None`: constant.
    pub dwell: Option<DwellStiction>,
    /// How fast a slipping element relaxes: `C / |s(v)|` (Lampaert) or a constant rate.
    pub lag_law: LagLaw,
    /// The constant relaxation rate of [`LagLaw::ConstantRate`], 1/s (unused by Lampaert's).
    pub relaxation_rate: f64,
}

crate::describe! {
    Gms: "gms", template = Gms::paper();
    stiffness_forward: real { unit: "N m/rad", range: crate::friction::lugre::STIFFNESS_RANGE, doc: "K_s (sigma0) for positive deflection" },
    stiffness_backward: real { unit: "N m/rad", range: crate::friction::lugre::STIFFNESS_RANGE, doc: "K_s (sigma0) for negative deflection" },
    levels: flatten(super::Levels),
    stribeck_velocity: real { unit: "rad/s", range: crate::parameters::Range::positive(), doc: "v_s: Stribeck velocity" },
    stribeck_shape: real { unit: "1", range: crate::parameters::Range::open_closed(0.0, MAX_SHAPE), doc: "delta: Stribeck exponent (2: Gaussian)" },
    elements: count { range: crate::parameters::Range::closed(1.0, MAX_ELEMENTS as f64), doc: "N: Maxwell-slip elements" },
    spread: real { unit: "1", range: crate::parameters::Range::closed(0.0, MAX_SPREAD), doc: "p: break-away deflections delta_i proportional to (i/N)^p" },
    attraction: real { unit: "N m/s", range: crate::parameters::Range::positive(), doc: "C: attraction parameter of the slipping elements (friction lag)" },
    bristle_damping: real { unit: "N m s/rad", range: crate::parameters::Range::non_negative(), doc: "sigma1: total damping of the stuck elements" },
    viscous: real { unit: "N m s/rad", range: crate::parameters::Range::non_negative(), doc: "sigma2: viscous friction" },
    asperity_spread: real { unit: "1", range: crate::parameters::Range::closed_open(0.0, 1.0), doc: "a: asperity multipliers uniform in [1 - a, 1 + a]" },
    seed: seed { doc: "seed of the asperity stream" },
    element_law: choice(ElementLaw) { doc: "how K_s and T_s are shared among the elements" },
    variation: optional(super::FrictionVariation) { doc: "levels varied along the travel: every element's break-away level scaled at the table position (none: uniform)" },
    dwell: optional(super::DwellStiction) { doc: "static levels rising with the dwell time (none: constant)" },
    lag_law: choice(LagLaw) { doc: "slip relaxation: rate C / |s(v)| (lampaert) or relaxation_rate (constant_rate)" },
    relaxation_rate: real { unit: "1/s", range: crate::parameters::Range::positive(), doc: "relaxation rate of a slipping element under lag_law constant_rate" },
}

/// Default [`Gms::relaxation_rate`], 1/s: the reference simulator's GMS.
pub const DEFAULT_RELAXATION_RATE: f64 = 300.0;

impl Gms {
    /// A starting point (not calibrated): Table 1's levels and `K_s`, `N = 4`, equal
    /// stiffness with `p = 1`,
    /// `C = 20` N m/s, `v_s = 5e-3` rad/s, `delta = 2`, the LuGre preset's critical `sigma1`,
    /// `sigma2 = 0`, no asperity spread, no variation or dwell, Lampaert's lag law.
    pub fn paper() -> Self {
        let lugre = super::LuGre::paper();
        Gms {
            stiffness_forward: lugre.stiffness_forward,
            stiffness_backward: lugre.stiffness_backward,
            levels: Levels::paper(),
            stribeck_velocity: 5e-3,
            stribeck_shape: 2.0,
            elements: 4,
            element_law: ElementLaw::EqualStiffness,
            spread: 1.0,
            attraction: 20.0,
            bristle_damping: lugre.bristle_damping,
            viscous: 0.0,
            asperity_spread: 0.0,
            seed: 0,
            variation: None,
            dwell: None,
            lag_law: LagLaw::Lampaert,
            relaxation_rate: DEFAULT_RELAXATION_RATE,
        }
    }

    /// Checks every field (names `plant.friction.<field>`).
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "plant.friction")?;
        self.levels.check_order("plant.friction")?;
        // s(v) divides the attraction rate C / |s(v)|: a zero static level is refused
        for (side, s) in [
            ("forward", self.levels.static_forward),
            ("backward", self.levels.static_backward),
        ] {
            if s <= 0.0 {
                return Err(Error::invalid(
                    format!("plant.friction.static_{side}"),
                    s,
                    "> 0 N m (the GMS slip rate is C / s(v))",
                ));
            }
        }
        if let Some(v) = &self.variation {
            v.validate("plant.friction.variation")?;
            if v.stiffness_amplitude != 0.0 {
                return Err(Error::invalid(
                    "plant.friction.variation.stiffness_amplitude",
                    v.stiffness_amplitude,
                    "0 for GMS friction (the field scales the elements' break-away levels; \
                     their stiffnesses are not varied)",
                ));
            }
        }
        if let Some(d) = &self.dwell {
            d.validate("plant.friction.dwell")?;
        }
        Ok(())
    }

    /// The modulation of `variation` and `dwell` on an axis of screw ratio `screw_ratio`
    /// (mm/rad), or `None` when both are `None` (the model is uniform).
    pub fn modulation(&self, screw_ratio: f64) -> Option<Modulated> {
        Modulated::new(
            self.variation.as_ref(),
            self.dwell.as_ref(),
            screw_ratio,
            false,
        )
    }

    /// The lowest Coulomb level of each side any position can give, N m: the nominal one
    /// without a variation, else a lower bound ([`FrictionVariation::lowest_level_factors`];
    /// dwell raises only the static level).
    pub fn lowest_coulomb(&self) -> (f64, f64) {
        let l = &self.levels;
        match &self.variation {
            None => (l.coulomb_forward, l.coulomb_backward),
            Some(v) => {
                let (s, c) = v.lowest_level_factors();
                (
                    (l.coulomb_forward * c).min(l.static_forward * s),
                    (l.coulomb_backward * c).min(l.static_backward * s),
                )
            }
        }
    }

    /// The lowest levels of each side any position and dwell can give, N m: the nominal ones
    /// without a variation (bit for bit), else lower bounds: the static level's by
    /// [`FrictionVariation::lowest_level_factors`] (dwell only raises it), the Coulomb level's
    /// [`Gms::lowest_coulomb`].
    pub fn lowest_levels(&self) -> Levels {
        let (coulomb_forward, coulomb_backward) = self.lowest_coulomb();
        let l = &self.levels;
        let s = self
            .variation
            .as_ref()
            .map_or(1.0, |v| v.lowest_level_factors().0);
        Levels {
            coulomb_forward,
            coulomb_backward,
            static_forward: l.static_forward * s,
            static_backward: l.static_backward * s,
        }
    }

    /// The relaxation rate of a slipping element at Stribeck level `level` (N m), 1/s
    /// ([`LagLaw::rate`]).
    #[inline(always)]
    pub fn slip_rate(&self, level: f64) -> f64 {
        self.lag_law
            .rate(self.attraction, self.relaxation_rate, level)
    }

    /// [`Self::slip_rate`] and its derivative in the speed (1/rad) at the level `level` whose
    /// derivative in the speed is `level_slope` (N m s/rad).
    #[inline(always)]
    pub fn slip_rate_and_slope(&self, level: f64, level_slope: f64) -> (f64, f64) {
        self.lag_law
            .rate_and_slope(self.attraction, self.relaxation_rate, level, level_slope)
    }

    /// `|s(v)|`: `T_c + (T_s - T_c) exp(-|v/v_s|^delta)` with the levels of side `side`
    /// (forward for `side >= 0`), N m. `delta = 2` and `1` are exact fast paths; otherwise
    /// `|x|^delta` by [`portable_pow`]. Every exponential is the portable [`exp_neg`].
    #[inline(always)]
    pub fn stribeck(&self, side: f64, v: f64) -> f64 {
        let (c, s) = self.levels.side(side);
        c + (s - c) * self.stribeck_decay(v)
    }

    /// `exp(-|v / v_s|^delta)` (the bits of [`Self::stribeck_pair_with`]'s) and its
    /// derivative in `v`, s/rad: `-delta t e / v`, `t = |v / v_s|^delta` (0 at `v = 0`,
    /// where it is 0 for `delta > 1` and the curve has a kink otherwise).
    #[inline(always)]
    pub(crate) fn stribeck_decay_and_slope(&self, v: f64) -> (f64, f64) {
        let t = self.stribeck_exponent(v);
        let e = exp_neg(t);
        let slope = if v != 0.0 {
            -self.stribeck_shape * t * e / v
        } else {
            0.0
        };
        (e, slope)
    }

    /// `exp(-|v / v_s|^delta)`, the part of `|s(v)|` both sides share.
    #[inline(always)]
    pub(crate) fn stribeck_decay(&self, v: f64) -> f64 {
        exp_neg(self.stribeck_exponent(v))
    }

    /// `|v / v_s|^delta`; `delta = 2` and `1` are exact fast paths, otherwise
    /// [`portable_pow`].
    #[inline(always)]
    fn stribeck_exponent(&self, v: f64) -> f64 {
        let x = (v / self.stribeck_velocity).abs();
        if self.stribeck_shape == 2.0 {
            x * x
        } else if self.stribeck_shape == 1.0 {
            x
        } else {
            portable_pow(x, self.stribeck_shape)
        }
    }

    /// `|s(v)|` of both sides at speed `v` with the levels `l` (the model's own, or the local
    /// ones of a varied contact), the exponential computed once (with the model's levels each
    /// side equals [`Gms::stribeck`] bit for bit).
    #[inline(always)]
    pub(crate) fn stribeck_pair_with(&self, l: &Levels, v: f64) -> StribeckPair {
        let e = self.stribeck_decay(v);
        StribeckPair {
            forward: l.coulomb_forward + (l.static_forward - l.coulomb_forward) * e,
            backward: l.coulomb_backward + (l.static_backward - l.coulomb_backward) * e,
        }
    }
}

/// `|s(v)|` on both sides at one speed ([`Gms::stribeck_pair_with`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct StribeckPair {
    forward: f64,
    backward: f64,
}

impl StribeckPair {
    /// The level of side `side` (forward when `side >= 0`, as [`Levels::side`]).
    #[inline(always)]
    pub(crate) fn side(&self, side: f64) -> f64 {
        if side >= 0.0 {
            self.forward
        } else {
            self.backward
        }
    }
}

/// splitmix64's finaliser.
#[inline(always)]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The asperity multiplier of element `element`'s `count`-th sticking: uniform in
/// `[1 - a, 1 + a]` from `splitmix64(splitmix64(seed + golden * (element + 1)) ^ count)`
/// (53 bits), integer and IEEE operations only: bit-identical on every machine.
/// `a = 0` returns exactly 1.
#[inline]
pub fn asperity_multiplier(seed: u64, element: usize, count: u64, a: f64) -> f64 {
    const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;
    let key = mix64(seed.wrapping_add(GOLDEN.wrapping_mul(element as u64 + 1)));
    let bits = mix64(key ^ count.wrapping_mul(GOLDEN)) >> 11;
    let u = bits as f64 * (1.0 / (1u64 << 53) as f64);
    1.0 + a * (2.0 * u - 1.0)
}

/// `1 / (2 k + 1)` for `k = 0..=12`, [`portable_ln`]'s series coefficients, each the
/// correctly rounded IEEE quotient (constant evaluation rounds as the division at run time
/// does, so the logarithm's bits are those of dividing in the loop; the table only spares
/// the 12 divisions a call, which the compiler did not fold).
const ATANH_SERIES: [f64; 13] = {
    let mut c = [0.0; 13];
    let mut k = 0;
    while k < 13 {
        c[k] = 1.0 / (2 * k + 1) as f64;
        k += 1;
    }
    c
};

/// `ln x` for finite `x > 0`, portable: `x = 2^e m`, `m` in `[sqrt(1/2), sqrt(2))`,
/// `ln m = 2 atanh(z)`, `z = (m - 1)/(m + 1)`, `|z| < 0.172`, by its series to `z^25`
/// (first omitted term below 1e-19 relative), `e ln 2` in Cody-Waite halves. A few ulp.
/// `ln 0 = -inf`.
pub fn portable_ln(x: f64) -> f64 {
    if x == 0.0 {
        return f64::NEG_INFINITY;
    }
    let (x, bias) = if x < f64::MIN_POSITIVE {
        (x * (1u64 << 54) as f64, 54)
    } else {
        (x, 0)
    };
    let bits = x.to_bits();
    let mut e = ((bits >> 52) & 0x7ff) as i64 - 1023 - bias;
    let mut m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let z = (m - 1.0) / (m + 1.0);
    let z2 = z * z;
    let mut p = 0.0;
    for k in (1..=12).rev() {
        p = (p + ATANH_SERIES[k]) * z2;
    }
    let e = e as f64;
    e * LN2_HI + (e * LN2_LO + 2.0 * z * (1.0 + p))
}

/// `x^y` for finite `x >= 0`, `y >= 0`, portable (`exp(y ln x)` by [`portable_ln`] and
/// [`exp_neg`]); `x^0 = 1`, `0^y = 0` for `y > 0`.
pub fn portable_pow(x: f64, y: f64) -> f64 {
    if y == 0.0 || x == 1.0 {
        return 1.0;
    }
    if x == 0.0 {
        return 0.0;
    }
    let l = y * portable_ln(x);
    if l <= 0.0 {
        exp_neg(-l)
    } else {
        let e = exp_neg(l);
        if e == 0.0 { f64::INFINITY } else { 1.0 / e }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_preset_is_valid_and_alphas_sum_to_one() {
        let m = Gms::paper();
        m.validate().unwrap();
        let a = m.alphas();
        for (i, x) in [0.1, 0.2, 0.3, 0.4].iter().enumerate() {
            assert!((a[i] - x).abs() < 1e-16, "{a:?}");
        }
        assert!((a.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        let d = m.breakaway_deflections(1.0);
        assert!((d[3] - 0.4 * 0.44 * 4.0 / 72.0).abs() < 1e-17);
        assert!((m.virgin_curve(d[3]) - 0.44).abs() < 1e-15);
        assert!((m.virgin_curve(-1.0) + 0.67).abs() < 1e-15);
        let p0 = Gms { spread: 0.0, ..m };
        assert_eq!(p0.alphas()[..4], [0.25; 4]);
    }

    #[test]
    fn portable_ln_and_pow_match_libm() {
        let mut worst = 0.0f64;
        let mut x = 1e-300;
        while x < 1e300 {
            worst = worst.max(((portable_ln(x) - x.ln()) / x.ln().abs().max(1.0)).abs());
            x *= 1.37;
        }
        assert!(worst < 4e-16, "{worst}");
        for (x, y) in [
            (0.25, 1.0),
            (0.5, 3.7),
            (2.0, 0.5),
            (1e-3, 2.0),
            (10.0, 1.5),
        ] {
            let r = portable_pow(x, y);
            assert!((r / x.powf(y) - 1.0).abs() < 1e-14, "{x} {y} {r}");
        }
        assert_eq!(portable_pow(0.3, 0.0), 1.0);
        assert_eq!(portable_pow(0.0, 2.0), 0.0);
    }

    #[test]
    fn the_series_table_holds_the_run_time_quotients_bit_for_bit() {
        for (k, c) in ATANH_SERIES.iter().enumerate() {
            let odd = std::hint::black_box((2 * k + 1) as f64);
            assert_eq!(c.to_bits(), (1.0 / odd).to_bits(), "k = {k}");
        }
    }

    #[test]
    fn stribeck_runs_from_static_to_coulomb_per_side() {
        let m = Gms::paper();
        assert_eq!(m.stribeck(1.0, 0.0), 0.44);
        assert_eq!(m.stribeck(-1.0, 0.0), 0.67);
        assert!((m.stribeck(-1.0, -1.0) - 0.41).abs() < 1e-15);
        let general = Gms {
            stribeck_shape: 1.5,
            ..m
        };
        let v = 4e-3;
        let expect = 0.2 + 0.24 * (-(0.8f64).powf(1.5)).exp();
        assert!((general.stribeck(1.0, v) - expect).abs() < 1e-15);
    }

    #[test]
    fn asperity_multipliers_are_in_range_and_exact_at_zero_spread() {
        for c in 0..100 {
            let m = asperity_multiplier(7, 3, c, 0.2);
            assert!((0.8..=1.2).contains(&m), "{m}");
            assert_eq!(asperity_multiplier(7, 3, c, 0.0), 1.0);
        }
        assert_ne!(
            asperity_multiplier(7, 3, 0, 0.2),
            asperity_multiplier(7, 3, 1, 0.2)
        );
        assert_ne!(
            asperity_multiplier(7, 2, 0, 0.2),
            asperity_multiplier(7, 3, 0, 0.2)
        );
    }

    #[test]
    fn bad_fields_are_named() {
        let p = Gms::paper();
        let cases = [
            (
                Gms {
                    stiffness_forward: 0.0,
                    ..p
                },
                "stiffness_forward",
            ),
            (
                Gms {
                    stiffness_backward: 2e5,
                    ..p
                },
                "stiffness_backward",
            ),
            (
                Gms {
                    stribeck_velocity: 0.0,
                    ..p
                },
                "stribeck_velocity",
            ),
            (
                Gms {
                    stribeck_shape: 0.0,
                    ..p
                },
                "stribeck_shape",
            ),
            (
                Gms {
                    stribeck_shape: 11.0,
                    ..p
                },
                "stribeck_shape",
            ),
            (Gms { elements: 0, ..p }, "elements"),
            (Gms { elements: 17, ..p }, "elements"),
            (Gms { spread: -1.0, ..p }, "spread"),
            (
                Gms {
                    spread: f64::NAN,
                    ..p
                },
                "spread",
            ),
            (
                Gms {
                    attraction: 0.0,
                    ..p
                },
                "attraction",
            ),
            (
                Gms {
                    bristle_damping: -1.0,
                    ..p
                },
                "bristle_damping",
            ),
            (
                Gms {
                    viscous: f64::INFINITY,
                    ..p
                },
                "viscous",
            ),
            (
                Gms {
                    asperity_spread: 1.0,
                    ..p
                },
                "asperity_spread",
            ),
            (
                Gms {
                    levels: Levels {
                        static_forward: 0.1,
                        ..Levels::paper()
                    },
                    ..p
                },
                "static_forward",
            ),
        ];
        for (model, name) in cases {
            let err = model.validate().unwrap_err();
            assert_eq!(err.parameter(), format!("plant.friction.{name}"), "{err}");
        }
    }
}
