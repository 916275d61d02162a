//! [`Lanes`]: `N` f64 values, one per trial, with lane-wise IEEE arithmetic (`+ - * /` in
//! exactly the order written, no fused multiply-add), so an expression on `Lanes` gives in
//! each lane the bits the same expression gives on `f64`. The loops over lanes are what the
//! compiler turns into SIMD instructions (stable Rust, no intrinsics).

// Lane loops index several per-lane arrays at once: an index reads clearest.
#![allow(clippy::needless_range_loop)]

use crate::friction::stribeck::{
    EXP_COEFFICIENTS, EXP_NEG_CUTOFF, EXP_NEG_SHORT, INV_LN2, LN2_HI, LN2_LO, ROUND_MAGIC,
    exp_taylor,
};
use crate::friction::variation::{TurnsArithmetic, cos_turns_of};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// One f64 per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes<const N: usize>(pub [f64; N]);

/// One flag per lane (measured faster here than all-bits masks with bit-logic selects).
pub type Mask<const N: usize> = [bool; N];

/// A lane-wise `f` into a fresh array.
#[inline(always)]
fn each<const N: usize>(f: impl Fn(usize) -> f64) -> [f64; N] {
    std::array::from_fn(f)
}

impl<const N: usize> Lanes<N> {
    /// `v` in every lane.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Lanes([v; N])
    }

    /// Lane-wise `f`.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Lanes(each(|l| f(self.0[l])))
    }

    /// Lane-wise `f` of two.
    #[inline(always)]
    pub fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Lanes(each(|l| f(self.0[l], other.0[l])))
    }

    /// Lane-wise comparison.
    #[inline(always)]
    pub fn test(self, f: impl Fn(f64) -> bool) -> Mask<N> {
        std::array::from_fn(|l| f(self.0[l]))
    }

    /// Lane-wise comparison of two.
    #[inline(always)]
    pub fn test2(self, other: Self, f: impl Fn(f64, f64) -> bool) -> Mask<N> {
        std::array::from_fn(|l| f(self.0[l], other.0[l]))
    }

    /// `if mask { a } else { b }` lane by lane.
    #[inline(always)]
    pub fn select(mask: Mask<N>, a: Self, b: Self) -> Self {
        Lanes(each(|l| if mask[l] { a.0[l] } else { b.0[l] }))
    }

    /// `|x|`.
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64::abs)
    }

    /// `f64::max` lane by lane.
    #[inline(always)]
    pub fn max(self, other: Self) -> Self {
        self.zip(other, f64::max)
    }

    /// `f64::clamp(low, high)` lane by lane.
    #[inline(always)]
    pub fn clamp(self, low: Self, high: Self) -> Self {
        Lanes(each(|l| self.0[l].clamp(low.0[l], high.0[l])))
    }
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const N: usize> $trait for Lanes<N> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                Lanes(each(|l| self.0[l] $op rhs.0[l]))
            }
        }
        impl<const N: usize> $trait<f64> for Lanes<N> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: f64) -> Self {
                Lanes(each(|l| self.0[l] $op rhs))
            }
        }
        impl<const N: usize> $trait<Lanes<N>> for f64 {
            type Output = Lanes<N>;
            #[inline(always)]
            fn $method(self, rhs: Lanes<N>) -> Lanes<N> {
                Lanes(each(|l| self $op rhs.0[l]))
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|v| -v)
    }
}

/// [`crate::friction::stribeck::exp_neg`] lane by lane, bit for bit: both of its paths are
/// computed in every lane and the one the scalar function takes is selected.
#[inline(always)]
pub fn exp_neg<const N: usize>(t: Lanes<N>) -> Lanes<N> {
    let c = &EXP_COEFFICIENTS;
    let t2 = t * t;
    let p01 = c[0] - t;
    let p23 = c[2] - c[3] * t;
    let p45 = c[4] - c[5] * t;
    let short = p01 + (p23 + p45 * t2) * t2;

    // the reduced path on t clamped to its range (NaN stays NaN): a lane beyond it is
    // discarded below, but garbage there could be subnormal and stall every lane
    let t_full = Lanes::select(
        t.test(|t| t > EXP_NEG_CUTOFF),
        Lanes::splat(EXP_NEG_CUTOFF),
        t,
    );
    let shifted = t_full * INV_LN2 + ROUND_MAGIC;
    let n = shifted - ROUND_MAGIC;
    let r = (n * LN2_HI - t_full) + n * LN2_LO;
    let e_r = exp_taylor(r);
    // 2^-n; outside the reduced path's range the lane is discarded below
    let scale = Lanes(each(|l| {
        let n_int = shifted.0[l].to_bits() & 0x7ff;
        f64::from_bits(1023u64.wrapping_sub(n_int) << 52)
    }));
    let full = e_r * scale;
    let full = Lanes::select(t.test(|t| t > EXP_NEG_CUTOFF), Lanes::splat(0.0), full);
    Lanes::select(t.test(|t| t < EXP_NEG_SHORT), short, full)
}

/// [`crate::friction::variation::cos_turns`] (`cos(2 pi t)`) lane by lane, bit for bit: the
/// one sequence of operations ([`cos_turns_of`]) on every lane at once.
#[inline(always)]
pub fn cos_turns<const N: usize>(t: Lanes<N>) -> Lanes<N> {
    cos_turns_of(t)
}

impl<const N: usize> TurnsArithmetic for Lanes<N> {
    #[inline(always)]
    fn magnitude(self) -> Self {
        self.abs()
    }
    #[inline(always)]
    fn clamp_half(self) -> Self {
        Lanes(each(|l| self.0[l].clamp(-0.5, 0.5)))
    }
    #[inline(always)]
    fn subtracted_from(self, a: f64) -> Self {
        a - self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::stribeck;

    #[test]
    fn lane_exp_equals_the_scalar_exp_bit_for_bit() {
        let mut t = 1e-20;
        while t < 1e6 {
            let lanes = Lanes([t, 0.5 * t, t * 1.37, f64::NAN]);
            let e = exp_neg(lanes);
            for l in 0..3 {
                assert_eq!(
                    e.0[l].to_bits(),
                    stribeck::exp_neg(lanes.0[l]).to_bits(),
                    "t = {}",
                    lanes.0[l]
                );
            }
            assert!(e.0[3].is_nan());
            t *= 1.01;
        }
        let zero = exp_neg(Lanes([0.0; 2]));
        assert_eq!(zero.0, [1.0, 1.0]);
    }

    #[test]
    fn lane_cosine_equals_the_scalar_cosine_bit_for_bit() {
        use crate::friction::variation;
        for i in -30_000..30_000 {
            let t = i as f64 * 1.2345e-3 + 1e-7 * (i as f64).powi(2);
            let lanes = Lanes([t, -t, 0.25 * t + 0.125, t * 1e6, f64::NAN]);
            let c = cos_turns(lanes);
            for l in 0..4 {
                let scalar = variation::cos_turns(lanes.0[l]);
                assert_eq!(c.0[l].to_bits(), scalar.to_bits(), "t = {}", lanes.0[l]);
            }
            assert!(c.0[4].is_nan());
        }
    }

    #[test]
    fn lane_arithmetic_is_the_scalar_arithmetic() {
        let a = Lanes([1.0, -2.5, 3.0e-300, 7.0]);
        let b = Lanes([3.0, 0.1, 1e300, -0.0]);
        let r = (a * b - a / b + 2.0) * (-a) + 1.0 / b;
        for l in 0..4 {
            let (x, y) = (a.0[l], b.0[l]);
            let s = (x * y - x / y + 2.0) * (-x) + 1.0 / y;
            assert_eq!(r.0[l].to_bits(), s.to_bits());
        }
        let m = a.test(|v| v > 0.0);
        assert_eq!(Lanes::select(m, a, b).0, [1.0, 0.1, 3.0e-300, 7.0]);
        let nan = Lanes([f64::NAN, 1.0]);
        let picked = Lanes::select(nan.test(|v| v.is_nan()), nan, Lanes([2.0, 3.0]));
        assert!(picked.0[0].is_nan() && picked.0[1] == 3.0);
    }
}
