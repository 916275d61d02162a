//! The portable deterministic math of the field (see the notes of [`super`]): `cos(2 pi t)`
//! and `ln x` from `+ - * /` only, bit-identical on every IEEE-754 machine.

use std::f64::consts::TAU;

/// `1.5 * 2^52`: `(t + M) - M` rounds `t` to the nearest integer for `|t| < 2^51`.
pub(super) const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// Taylor coefficients `(-1)^k / (2k + 1)!`, `k = 0..=10`, of `sin x / x` in `x^2`: on
/// `|x| <= pi / 2` the first omitted term is below 1.3e-18.
pub(super) const SIN_COEFFICIENTS: [f64; 11] = [
    1.0,
    -0.16666666666666666,
    0.008333333333333333,
    -0.0001984126984126984,
    2.7557319223985893e-06,
    -2.505210838544172e-08,
    1.6059043836821613e-10,
    -7.647163731819816e-13,
    2.8114572543455206e-15,
    -8.22063524662433e-18,
    1.9572941063391263e-20,
];

/// `cos(2 pi t)` from `+ - *` only: reduces `t` to `u` in `[-1/2, 1/2]` turns (exactly), uses
/// `cos(2 pi u) = sin(2 pi (1/4 - |u|))` with `|1/4 - |u|| <= 1/4`, and the degree-21 Taylor
/// polynomial of the sine there, in Estrin's scheme (short dependency chains). Branch-free;
/// accurate to a few ulp; `|result| <= 1 + 1e-15` for every input (the reduced argument is
/// clamped), NaN for NaN.
#[inline(always)]
pub fn cos_turns(t: f64) -> f64 {
    cos_turns_of(t)
}

/// A value the portable cosine runs on: `f64`, or the SIMD lanes of the batch
/// (`stepping::lanes`), which get the scalar bits lane by lane from the same operations.
pub trait TurnsArithmetic:
    Copy
    + std::ops::Add<f64, Output = Self>
    + std::ops::Sub<Self, Output = Self>
    + std::ops::Sub<f64, Output = Self>
    + std::ops::Mul<Self, Output = Self>
    + std::ops::Mul<f64, Output = Self>
    + std::ops::Add<Self, Output = Self>
{
    /// `|x|`.
    fn magnitude(self) -> Self;
    /// `f64::clamp(-0.5, 0.5)`.
    fn clamp_half(self) -> Self;
    /// `a - self`.
    fn subtracted_from(self, a: f64) -> Self;
}

impl TurnsArithmetic for f64 {
    #[inline(always)]
    fn magnitude(self) -> Self {
        self.abs()
    }
    #[inline(always)]
    fn clamp_half(self) -> Self {
        self.clamp(-0.5, 0.5)
    }
    #[inline(always)]
    fn subtracted_from(self, a: f64) -> Self {
        a - self
    }
}

/// [`cos_turns`] on any [`TurnsArithmetic`] value: the one sequence of operations.
#[inline(always)]
pub fn cos_turns_of<T: TurnsArithmetic>(t: T) -> T {
    let c = &SIN_COEFFICIENTS;
    let nearest = (t + ROUND_MAGIC) - ROUND_MAGIC;
    let u = (t - nearest).clamp_half();
    let x = u.magnitude().subtracted_from(0.25) * TAU;
    let z = x * x;
    let z2 = z * z;
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let q0 = (z * c[1] + c[0]) + (z * c[3] + c[2]) * z2;
    let q1 = (z * c[5] + c[4]) + (z * c[7] + c[6]) * z2;
    let q2 = (z * c[9] + c[8]) + z2 * c[10];
    x * ((q0 + q1 * z4) + q2 * z8)
}

/// Natural logarithm of a positive normal number from `+ - * /` only: `x = 2^e m` with
/// `m` in `[sqrt(1/2), sqrt(2))` (exact bit manipulation), `ln m = 2 atanh(s)`,
/// `s = (m - 1) / (m + 1)`, `|s| <= 0.172`, by its series to `s^23`. Used for the polar
/// method's `ln s`, `s` in `(0, 1)`.
pub(super) fn portable_ln(x: f64) -> f64 {
    debug_assert!(x.is_normal() && x > 0.0);
    let bits = x.to_bits();
    let mut exponent = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mut m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        exponent += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    // 2 s sum_k s^(2k) / (2k + 1), k = 0..=11
    let mut p = 1.0 / 23.0;
    for k in (0..11).rev() {
        p = p * s2 + 1.0 / (2 * k + 1) as f64;
    }
    exponent as f64 * std::f64::consts::LN_2 + 2.0 * s * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn portable_cosine_and_logarithm_match_the_platform() {
        let mut worst: f64 = 0.0;
        for i in -20_000..20_000 {
            let t = i as f64 * 1.2345e-3 + 1e-7 * (i as f64).powi(2);
            let a = cos_turns(t);
            let b = (TAU * t).cos();
            worst = worst.max((a - b).abs());
            assert!(a.abs() <= 1.0 + 1e-15);
        }
        // the platform cos reduces 2 pi t after rounding it: both are within a few ulp of
        // the exact cos(2 pi t), relative to |2 pi t| <= 2e3
        assert!(worst < 1e-12, "worst {worst}");
        for &x in &[1e-300, 1e-20, 0.1, 0.5, 0.7, 0.99999, 1.0, 1.5, 3.0, 1e10] {
            let (a, b) = (portable_ln(x), x.ln());
            assert!((a - b).abs() <= 4e-16 * b.abs().max(1.0), "{x}: {a} vs {b}");
        }
        assert!(cos_turns(f64::NAN).is_nan());
        assert!(cos_turns(1e300).abs() <= 1.0 + 1e-15);
    }
}
