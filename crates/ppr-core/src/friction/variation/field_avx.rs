//! [`RandomField::value`] four modes at a time in 256-bit AVX registers: the portable cosine
//! of `portable_math.rs` written in AVX intrinsics, operation for operation (no FMA), so each
//! lane holds the scalar loop's bits and the sum is the same (the four partial sums of the
//! scalar loop are the four lanes). Chosen at run time where the CPU has AVX.

use super::portable_math::{ROUND_MAGIC, SIN_COEFFICIENTS};
use std::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_andnot_pd, _mm256_loadu_pd, _mm256_max_pd, _mm256_min_pd,
    _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd,
};
use std::f64::consts::TAU;

/// `cos(2 pi t)` of four turns, as `cos_turns_of`: every operation in its order.
#[inline]
#[target_feature(enable = "avx")]
fn cos_turns_avx(t: __m256d) -> __m256d {
    let c = &SIN_COEFFICIENTS;
    let s = _mm256_set1_pd;
    let nearest = _mm256_sub_pd(_mm256_add_pd(t, s(ROUND_MAGIC)), s(ROUND_MAGIC));
    // f64::clamp(-0.5, 0.5), NaN kept: max(lo, x) and min(hi, x) return x when x is NaN
    let u = _mm256_sub_pd(t, nearest);
    let u = _mm256_min_pd(s(0.5), _mm256_max_pd(s(-0.5), u));
    let magnitude = _mm256_andnot_pd(s(-0.0), u);
    let x = _mm256_mul_pd(_mm256_sub_pd(s(0.25), magnitude), s(TAU));
    let z = _mm256_mul_pd(x, x);
    let z2 = _mm256_mul_pd(z, z);
    let z4 = _mm256_mul_pd(z2, z2);
    let z8 = _mm256_mul_pd(z4, z4);
    // (z * c[a] + c[b]) + (z * c[d] + c[e]) * z2
    let pair = |a: usize, b: usize, d: usize, e: usize| {
        let first = _mm256_add_pd(_mm256_mul_pd(z, s(c[a])), s(c[b]));
        let second = _mm256_add_pd(_mm256_mul_pd(z, s(c[d])), s(c[e]));
        _mm256_add_pd(first, _mm256_mul_pd(second, z2))
    };
    let q0 = pair(1, 0, 3, 2);
    let q1 = pair(5, 4, 7, 6);
    let q2 = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(z, s(c[9])), s(c[8])),
        _mm256_mul_pd(z2, s(c[10])),
    );
    let sum = _mm256_add_pd(
        _mm256_add_pd(q0, _mm256_mul_pd(q1, z4)),
        _mm256_mul_pd(q2, z8),
    );
    _mm256_mul_pd(x, sum)
}

/// The four partial sums of [`RandomField::value`]'s whole chunks of four modes at `y` (mm).
///
/// # Safety
/// The CPU must have AVX; `wavenumber` and `phase` have equal lengths, a multiple of 4.
#[target_feature(enable = "avx")]
pub(super) unsafe fn partial_sums(wavenumber: &[f64], phase: &[f64], y: f64) -> [f64; 4] {
    let mut acc = _mm256_setzero_pd();
    let yv = _mm256_set1_pd(y);
    for (k, p) in wavenumber.chunks_exact(4).zip(phase.chunks_exact(4)) {
        // SAFETY: each chunk holds four f64 (unaligned loads)
        let (k, p) = unsafe { (_mm256_loadu_pd(k.as_ptr()), _mm256_loadu_pd(p.as_ptr())) };
        let t = _mm256_add_pd(_mm256_mul_pd(k, yv), p);
        acc = _mm256_add_pd(acc, cos_turns_avx(t));
    }
    let mut out = [0.0; 4];
    // SAFETY: `out` holds four f64
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), acc) };
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::variation::field::RandomField;
    use crate::friction::variation::portable_math::cos_turns;

    #[test]
    fn the_avx_cosine_and_sums_are_the_scalar_bits() {
        if !std::arch::is_x86_feature_detected!("avx") {
            return;
        }
        let mut worst = 0u64;
        let ts: Vec<f64> = (0..4000)
            .map(|i| (i as f64 - 2000.0) * 0.01373 + 1e-9 * i as f64)
            .chain([0.0, -0.0, 0.25, 0.5, -0.5, 0.75, 1e15, -1e15, f64::NAN])
            .collect();
        for chunk in ts.chunks_exact(4) {
            let mut got = [0.0; 4];
            // SAFETY: AVX checked above; four values
            unsafe {
                let v = cos_turns_avx(_mm256_loadu_pd(chunk.as_ptr()));
                _mm256_storeu_pd(got.as_mut_ptr(), v);
            }
            for (g, t) in got.iter().zip(chunk) {
                let want = cos_turns(*t);
                if want.is_nan() {
                    assert!(g.is_nan());
                } else {
                    worst = worst.max(g.to_bits().abs_diff(want.to_bits()));
                }
            }
        }
        assert_eq!(worst, 0);
        let f = RandomField::seeded(11, 36, 0.1);
        for i in 0..500 {
            let y = -2.0 + i as f64 * 0.0093;
            assert_eq!(f.value(y).to_bits(), f.value_scalar(y).to_bits(), "{y}");
        }
    }
}
