//! The Stribeck curve `g(v) = T_c + (T_s - T_c) exp(-(v / v_s)^2)` of the bristle models,
//! with a portable short-latency exponential and an exact skip of the exponential where it
//! cannot change the result.
//!
//! `exp` is on the critical path of every sub-step (twice per ROS2 step). [`exp_neg`] is
//! written with `+ - *` and bit operations only (IEEE-754 correctly rounded, no fused
//! multiply-add: Rust never contracts), so `g` is bit-identical on every machine, unlike a
//! platform `libm` call, and its dependency chain is short (Estrin's scheme).

use std::cell::Cell;
use std::ops::{Add, Mul};

/// `1.5 * 2^52`: `(t + M) - M` rounds `t` to the nearest integer for `|t| < 2^51`.
pub(crate) const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// `1 / ln 2`.
pub(crate) const INV_LN2: f64 = std::f64::consts::LOG2_E;
/// `ln 2` split for Cody-Waite reduction: `LN2_HI` has 32 trailing zero bits, so `n LN2_HI`
/// is exact for the `n <= 1010` used here (fdlibm's constants).
pub(crate) const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
pub(crate) const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);

/// Above this `t`, `exp(-t) < 1e-304` is returned as 0 (it is far below any friction level's
/// half ulp; the reduction needs `n <= 1022`).
pub const EXP_NEG_CUTOFF: f64 = 700.0;

/// `1 / k!`, `k = 0..=13`: on `|r| <= ln 2 / 2` the first omitted Taylor term of `e^r` is below
/// 4e-18 relative.
pub(crate) const EXP_COEFFICIENTS: [f64; 14] = [
    1.0,
    1.0,
    0.5,
    0.16666666666666666,
    0.041666666666666664,
    0.008333333333333333,
    0.001388888888888889,
    0.0001984126984126984,
    2.48015873015873e-05,
    2.7557319223985893e-06,
    2.755731922398589e-07,
    2.505210838544172e-08,
    2.08767569878681e-09,
    1.6059043836821613e-10,
];

/// Below this `t` [`exp_neg`] takes its short path: the degree-5 Taylor polynomial, whose
/// first omitted term `t^6 / 720` is below 5e-18 there.
pub const EXP_NEG_SHORT: f64 = 1.0 / 256.0;

/// `exp(-t)` for `t >= 0` (`t` NaN gives NaN), portable: below [`EXP_NEG_SHORT`] (an axis
/// at rest or in presliding, `|v| < v_s / 16`) the degree-5 Taylor polynomial of `e^-t`,
/// about half the latency; otherwise `t = n ln 2 - r` with `n` the nearest integer to
/// `t / ln 2` (exact Cody-Waite reduction, `|r| <= ln 2 / 2`), `exp(-t) = 2^-n e^r`, `e^r` by
/// its degree-13 Taylor polynomial. Both in Estrin's scheme (short dependency chains).
/// Within 2 ulp of the correctly rounded value (tested against `f64::exp`); 0 above
/// [`EXP_NEG_CUTOFF`].
#[inline(always)]
pub fn exp_neg(t: f64) -> f64 {
    let c = &EXP_COEFFICIENTS;
    if t < EXP_NEG_SHORT {
        let t2 = t * t;
        let p01 = c[0] - t;
        let p23 = c[2] - c[3] * t;
        let p45 = c[4] - c[5] * t;
        return p01 + (p23 + p45 * t2) * t2;
    }
    if t > EXP_NEG_CUTOFF {
        return 0.0;
    }
    let shifted = t * INV_LN2 + ROUND_MAGIC;
    let n = shifted - ROUND_MAGIC;
    // the low bits of `shifted` hold n (0..=1010) as an integer
    let n_int = shifted.to_bits() & 0x7ff;
    let r = (n * LN2_HI - t) + n * LN2_LO;
    let e_r = exp_taylor(r);
    e_r * f64::from_bits((1023 - n_int) << 52)
}

/// `e^r` by its degree-13 Taylor polynomial in Estrin's scheme, for `f64` and for lanes of
/// them alike (one source for both, so both give the same bits; `a * b` and `a + b` are
/// exactly commutative in IEEE-754, so writing `r * c + d` for `d + c r` changes nothing).
#[inline(always)]
pub(crate) fn exp_taylor<T>(r: T) -> T
where
    T: Copy + Add<Output = T> + Mul<Output = T> + Add<f64, Output = T> + Mul<f64, Output = T>,
{
    let c = &EXP_COEFFICIENTS;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let p01 = r * c[1] + c[0];
    let p23 = r * c[3] + c[2];
    let p45 = r * c[5] + c[4];
    let p67 = r * c[7] + c[6];
    let p89 = r * c[9] + c[8];
    let p1011 = r * c[11] + c[10];
    let p1213 = r * c[13] + c[12];
    let p03 = p23 * r2 + p01;
    let p47 = p67 * r2 + p45;
    let p811 = p1011 * r2 + p89;
    let p07 = p47 * r4 + p03;
    let p813 = p1213 * r4 + p811;
    p813 * r8 + p07
}

/// The Stribeck curve `g(v)` on the side of `v` and its derivative `g'(v)`, from the levels
/// `(T_c, T_s)` of that side and `1 / v_s`. Where `(v / v_s)^2 > skip_above` the exponential
/// is not computed: `(T_c, 0)` is returned (pass [`NEVER_SKIP`] to always compute it, or
/// [`exp_skip_threshold`] of the levels for a skip that changes no bit of the LuGre model).
#[inline(always)]
pub fn stribeck(
    (coulomb, stat): (f64, f64),
    inverse_stribeck_velocity: f64,
    v: f64,
    skip_above: f64,
) -> (f64, f64) {
    let x = v * inverse_stribeck_velocity;
    let t = x * x;
    if t > skip_above {
        return (coulomb, 0.0);
    }
    let drop = (stat - coulomb) * exp_neg(t);
    (coulomb + drop, -2.0 * x * inverse_stribeck_velocity * drop)
}

/// A `skip_above` of [`stribeck`] that never skips.
pub const NEVER_SKIP: f64 = f64::INFINITY;

/// The smallest `t = (v / v_s)^2` above which skipping the exponential leaves the LuGre
/// model's `g`, `T_f`, `dz/dt` and Jacobian bit-identical, for these levels (both sides).
///
/// Where `(T_s - T_c) e^-t max(1, 2 t) < ulp(T_c) / 4`: then `T_c + drop` rounds to `T_c`,
/// and the derivative enters only as `sign(v) g - |v| g' = sign(v) (g + 2 t drop)`, which
/// rounds to `sign(v) g` as well (a margin of 2 over the half ulp covers the few ulp of
/// `exp_neg` and of the products). Above about `t = 41` for Table 1's levels, i.e.
/// `|v| > 6.4 v_s`.
///
/// It costs about 115 `exp` calls, so each thread keeps the last levels' threshold: runs in a
/// row on one plant (an optimiser's, a notebook's) bisect once. The threshold is a function of
/// the levels' bits alone, so a kept one is the one the bisection would return.
pub fn exp_skip_threshold(levels: &super::Levels) -> f64 {
    thread_local! {
        static LAST: Cell<Option<([u64; 4], f64)>> = const { Cell::new(None) };
    }
    let key = [
        levels.coulomb_forward.to_bits(),
        levels.static_forward.to_bits(),
        levels.coulomb_backward.to_bits(),
        levels.static_backward.to_bits(),
    ];
    if let Some((last, threshold)) = LAST.get()
        && last == key
    {
        return threshold;
    }
    let threshold = bisected_threshold(levels);
    LAST.set(Some((key, threshold)));
    threshold
}

/// [`exp_skip_threshold`] computed: the bound bisected on each side.
fn bisected_threshold(levels: &super::Levels) -> f64 {
    let side = |coulomb: f64, stat: f64| -> f64 {
        let drop = stat - coulomb;
        if drop <= 0.0 {
            return 0.0;
        }
        let quarter_ulp = 0.25 * (f64::from_bits(coulomb.to_bits() + 1) - coulomb);
        // bound(t) = drop e^-t max(1, 2t) decreases for t >= 1/2: bisect for bound = quarter ulp
        let bound = |t: f64| drop * (-t).exp() * (2.0 * t).max(1.0);
        let (mut low, mut high) = (0.5, EXP_NEG_CUTOFF);
        if bound(low) < quarter_ulp {
            return low;
        }
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            let next = if bound(mid) < quarter_ulp {
                (low, mid)
            } else {
                (mid, high)
            };
            // a halving that moves neither end is a fixed point: every later one would
            // return the same bracket (about 57 halvings reach it from this interval)
            if next == (low, high) {
                break;
            }
            (low, high) = next;
        }
        // a further margin of 1 in t (a factor e) for the libm `exp` of the bound
        high + 1.0
    };
    side(levels.coulomb_forward, levels.static_forward)
        .max(side(levels.coulomb_backward, levels.static_backward))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::Levels;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn exp_neg_is_within_two_ulp_of_libm() {
        let mut worst = 0;
        let mut t = 0.0;
        while t < 700.0 {
            worst = worst.max(ulps(exp_neg(t), (-t).exp()));
            t += 0.000_731 + t * 1e-4;
        }
        let mut t = 1e-12;
        while t < 2.0 * EXP_NEG_SHORT {
            worst = worst.max(ulps(exp_neg(t), (-t).exp()));
            t *= 1.001;
        }
        for t in [
            0.0,
            1e-300,
            1e-17,
            EXP_NEG_SHORT,
            0.5 * std::f64::consts::LN_2,
            1.0,
            40.0,
            699.9,
        ] {
            worst = worst.max(ulps(exp_neg(t), (-t).exp()));
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(701.0), 0.0);
        assert!(exp_neg(f64::NAN).is_nan());
    }

    #[test]
    fn stribeck_curve_runs_from_static_to_coulomb() {
        let levels = Levels::paper();
        let (g0, d0) = stribeck(levels.side(0.0), 1.0 / 5e-3, 0.0, NEVER_SKIP);
        assert_eq!(g0, 0.44);
        assert_eq!(d0, 0.0);
        let (g_fast, _) = stribeck(levels.side(-1.0), 1.0 / 5e-3, -1.0, NEVER_SKIP);
        assert!((g_fast - 0.41).abs() < 1e-15);
        // derivative against a central difference
        let v = 3e-3;
        let h = 1e-8;
        let (_, d) = stribeck(levels.side(v), 1.0 / 5e-3, v, NEVER_SKIP);
        let g = |v: f64| stribeck(levels.side(v), 200.0, v, NEVER_SKIP).0;
        let fd = (g(v + h) - g(v - h)) / (2.0 * h);
        assert!((d - fd).abs() < 1e-6 * d.abs(), "{d} vs {fd}");
    }

    /// [`exp_skip_threshold`] with all 200 halvings, none skipped.
    fn threshold_of_all_halvings(levels: &Levels) -> f64 {
        let side = |coulomb: f64, stat: f64| -> f64 {
            let drop = stat - coulomb;
            if drop <= 0.0 {
                return 0.0;
            }
            let quarter_ulp = 0.25 * (f64::from_bits(coulomb.to_bits() + 1) - coulomb);
            let bound = |t: f64| drop * (-t).exp() * (2.0 * t).max(1.0);
            let (mut low, mut high) = (0.5, EXP_NEG_CUTOFF);
            if bound(low) < quarter_ulp {
                return low;
            }
            for _ in 0..200 {
                let mid = 0.5 * (low + high);
                if bound(mid) < quarter_ulp {
                    high = mid;
                } else {
                    low = mid;
                }
            }
            high + 1.0
        };
        side(levels.coulomb_forward, levels.static_forward)
            .max(side(levels.coulomb_backward, levels.static_backward))
    }

    #[test]
    fn the_threshold_stopping_at_its_fixed_point_or_kept_is_that_of_all_200_halvings() {
        let paper = Levels::paper();
        assert_eq!(
            exp_skip_threshold(&paper).to_bits(),
            threshold_of_all_halvings(&paper).to_bits()
        );
        // levels from 1e-9 to 1e6 N m, drops from 1e-12 relative to 1e6 times the level
        for c in [1e-9, 3.7e-4, 0.2, 0.41, 1.0, 7.3, 1e3, 1e6] {
            for ratio in [1.0 + 1e-12, 1.0 + 1e-6, 1.1, 2.2, 10.0, 1e3, 1e6] {
                let levels = Levels {
                    coulomb_forward: c,
                    static_forward: c * ratio,
                    coulomb_backward: 0.5 * c,
                    static_backward: 0.5 * c * ratio.sqrt(),
                };
                let full = threshold_of_all_halvings(&levels);
                // computed (new levels on this thread), then kept (the same levels again)
                for _ in 0..2 {
                    let fast = exp_skip_threshold(&levels);
                    assert_eq!(fast.to_bits(), full.to_bits(), "{levels:?}");
                }
                assert_eq!(bisected_threshold(&levels).to_bits(), full.to_bits());
            }
        }
    }

    #[test]
    fn skip_threshold_is_tight_and_the_skip_changes_no_bit_of_g() {
        let levels = Levels::paper();
        let threshold = exp_skip_threshold(&levels);
        assert!((35.0..50.0).contains(&threshold), "{threshold}");
        let inv_vs = 1.0 / 5e-3;
        // just above the threshold on both sides: same g, and g + 2 t drop rounds to g
        for sign in [1.0, -1.0] {
            for k in 1..2000 {
                let t = threshold * (1.0 + k as f64 * 1e-3);
                let v = sign * t.sqrt() / inv_vs;
                let (full, dg) = stribeck(levels.side(v), inv_vs, v, NEVER_SKIP);
                let (skipped, zero) = stribeck(levels.side(v), inv_vs, v, threshold);
                assert_eq!(full, skipped, "t = {t}");
                assert_eq!(zero, 0.0);
                let sign_v = v.signum();
                assert_eq!(sign_v * full - v.abs() * dg, sign_v * skipped);
            }
        }
        // and the exponential still matters below it
        let v = (0.5 * threshold).sqrt() / inv_vs;
        assert!(stribeck(levels.side(v), inv_vs, v, NEVER_SKIP).0 > levels.coulomb_forward);
        let equal = Levels {
            static_forward: 0.2,
            static_backward: 0.41,
            ..levels
        };
        assert_eq!(exp_skip_threshold(&equal), 0.0);
    }
}
