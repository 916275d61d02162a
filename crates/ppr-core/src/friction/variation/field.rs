//! [`RandomField`]: the seeded random field of the table position (see the notes of
//! [`super`]), and the draws of its modes from the ChaCha8 stream.

use super::portable_math::{cos_turns, portable_ln};
use crate::random::{standard_normal_with, unit};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use std::f64::consts::TAU;

/// Most Fourier modes a field may have (the modes live inline, so the prepared model stays
/// `Copy` and the hot loop allocates nothing).
pub const MAX_MODES: usize = 64;

/// A standard normal draw with the portable logarithm (the field is machine-independent).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    standard_normal_with(rng, portable_ln)
}

/// One realisation of the random field of the module notes: a function of the table
/// position `y` (mm) with unit variance and correlation length `l` (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomField {
    modes: usize,
    /// `kappa_j`, turns/mm (zero past `modes`).
    wavenumber: [f64; MAX_MODES],
    /// `phi_j`, turns (zero past `modes`).
    phase: [f64; MAX_MODES],
    /// `sqrt(2 / N)`.
    scale: f64,
}

impl RandomField {
    /// Draws `modes` (1..=[`MAX_MODES`]) modes of correlation length `correlation_length`
    /// (mm, > 0) from `rng`.
    pub fn draw(rng: &mut ChaCha8Rng, modes: usize, correlation_length: f64) -> Self {
        let modes = modes.clamp(1, MAX_MODES);
        let mut wavenumber = [0.0; MAX_MODES];
        let mut phase = [0.0; MAX_MODES];
        let per_turn = 1.0 / (TAU * correlation_length);
        for j in 0..modes {
            wavenumber[j] = standard_normal(rng) * per_turn;
            phase[j] = unit(rng);
        }
        RandomField {
            modes,
            wavenumber,
            phase,
            scale: (2.0 / modes as f64).sqrt(),
        }
    }

    /// A field seeded on its own: the first field of
    /// [`FrictionVariation`](super::FrictionVariation)'s stream.
    pub fn seeded(seed: u64, modes: usize, correlation_length: f64) -> Self {
        Self::draw(
            &mut ChaCha8Rng::seed_from_u64(seed),
            modes,
            correlation_length,
        )
    }

    /// Number of modes `N`.
    pub fn modes(&self) -> usize {
        self.modes
    }

    /// `max |f|`: `sqrt(2 N)` (every cosine at most 1), with a margin for rounding.
    pub fn bound(&self) -> f64 {
        (2.0 * self.modes as f64).sqrt() * (1.0 + 1e-12)
    }

    /// `f(y)`, dimensionless, at table position `y` (mm). Four interleaved partial sums (a
    /// fixed order, so still deterministic): on a CPU with AVX the whole chunks of four modes
    /// run in 256-bit registers (`field_avx.rs`, the same operations lane by lane, the same
    /// bits), else the compiler's SIMD lanes of the scalar loop ([`Self::value_scalar`]).
    #[inline]
    pub fn value(&self, y: f64) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            return self.sum(y, |k, p| {
                // SAFETY: the CPU has AVX (checked just above); `sum` passes equal lengths,
                // a multiple of 4
                unsafe { super::field_avx::partial_sums(k, p, y) }
            });
        }
        self.value_scalar(y)
    }

    /// [`Self::value`] by the scalar loop alone (the reference of the AVX path).
    #[inline]
    pub fn value_scalar(&self, y: f64) -> f64 {
        self.sum(y, |k, p| {
            let mut acc = [0.0; 4];
            for (ck, cp) in k.chunks_exact(4).zip(p.chunks_exact(4)) {
                for lane in 0..4 {
                    acc[lane] += cos_turns(ck[lane] * y + cp[lane]);
                }
            }
            acc
        })
    }

    /// `f(y)` from `whole`, the four partial sums of the whole chunks of four modes (given
    /// their wavenumbers and phases), the remaining modes added to the first.
    #[inline(always)]
    fn sum(&self, y: f64, whole: impl Fn(&[f64], &[f64]) -> [f64; 4]) -> f64 {
        let n = self.modes;
        let chunked = n - n % 4;
        let mut acc = whole(&self.wavenumber[..chunked], &self.phase[..chunked]);
        for j in chunked..n {
            acc[0] += cos_turns(self.wavenumber[j] * y + self.phase[j]);
        }
        self.scale * ((acc[0] + acc[1]) + (acc[2] + acc[3]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_is_seeded_and_reproducible_to_the_bit() {
        let a = RandomField::seeded(7, 32, 0.1);
        let b = RandomField::seeded(7, 32, 0.1);
        let c = RandomField::seeded(8, 32, 0.1);
        assert_eq!(a, b);
        let ys: Vec<f64> = (0..1000).map(|i| i as f64 * 1e-3).collect();
        let va: Vec<u64> = ys.iter().map(|&y| a.value(y).to_bits()).collect();
        let vb: Vec<u64> = ys.iter().map(|&y| b.value(y).to_bits()).collect();
        assert_eq!(va, vb);
        assert!(ys.iter().any(|&y| a.value(y) != c.value(y)));
        // pinned values: a change of the construction (or of the random stream) shows here.
        // They are produced by IEEE-754 + - * / and sqrt only, so they hold on any machine.
        let pinned = [a.value(0.0), a.value(0.25), a.value(-3.5)];
        assert_eq!(
            pinned.map(f64::to_bits),
            PINNED_BITS,
            "field values {pinned:?} changed"
        );
    }

    /// `RandomField::seeded(7, 32, 0.1).value(y)` at `y = 0, 0.25, -3.5` mm.
    const PINNED_BITS: [u64; 3] = [
        13819558563539533740,
        4594913125430249971,
        4608436495601714353,
    ];

    #[test]
    fn field_equals_its_defining_sum() {
        let f = RandomField::seeded(3, 16, 0.2);
        for i in 0..200 {
            let y = -1.0 + i as f64 * 0.01;
            let exact: f64 = (0..16)
                .map(|j| (TAU * (f.wavenumber[j] * y + f.phase[j])).cos())
                .sum::<f64>()
                * f.scale;
            assert!((f.value(y) - exact).abs() < 1e-12);
        }
        assert_eq!(f.wavenumber[16..], [0.0; MAX_MODES - 16]);
    }

    #[test]
    fn field_is_smooth() {
        let l = 0.1;
        let f = RandomField::seeded(11, 32, l);
        // slope bound of a sum of cosines: |f'| <= sqrt(2/N) sum 2 pi |kappa_j|
        let slope: f64 = f.wavenumber.iter().map(|k| TAU * k.abs()).sum::<f64>() * f.scale;
        let d = l * 1e-3;
        let mut prev = f.value(0.0);
        let mut roughness: f64 = 0.0;
        for i in 1..20_000 {
            let y = i as f64 * d;
            let v = f.value(y);
            assert!(
                (v - prev).abs() <= slope * d * (1.0 + 1e-6) + 1e-14,
                "jump at {y}"
            );
            prev = v;
            // second difference / d^2 stays bounded by sqrt(2/N) sum (2 pi kappa)^2
            let second = (f.value(y + d) - 2.0 * v + f.value(y - d)) / (d * d);
            roughness = roughness.max(second.abs());
        }
        let curvature: f64 = f.wavenumber.iter().map(|k| (TAU * k).powi(2)).sum::<f64>() * f.scale;
        assert!(
            roughness <= 1.01 * curvature + 1e-3,
            "{roughness} vs {curvature}"
        );
        // central differences converge to second order: the field is differentiable
        let y = 0.37;
        let fd = |h: f64| (f.value(y + h) - f.value(y - h)) / (2.0 * h);
        let (e1, e2) = ((fd(4e-3) - fd(1e-5)).abs(), (fd(2e-3) - fd(1e-5)).abs());
        assert!((3.5..4.5).contains(&(e1 / e2)), "{e1} {e2}");
    }

    #[test]
    fn unit_variance_and_gaussian_correlation_over_many_draws() {
        let l = 0.1;
        let draws = 4000;
        let lags = [0.0, 0.5 * l, l, 2.0 * l, 3.0 * l];
        let mut sum = 0.0;
        let mut square = 0.0;
        let mut products = [0.0; 5];
        for seed in 0..draws {
            let f = RandomField::seeded(seed, 32, l);
            let y0 = 0.123;
            let v0 = f.value(y0);
            sum += v0;
            square += v0 * v0;
            for (p, r) in products.iter_mut().zip(lags) {
                *p += v0 * f.value(y0 + r);
            }
        }
        let n = draws as f64;
        let mean = sum / n;
        let variance = square / n - mean * mean;
        // 4000 draws: standard error of the mean 0.016, of the variance about 0.022
        assert!(mean.abs() < 0.06, "mean {mean}");
        assert!((variance - 1.0).abs() < 0.08, "variance {variance}");
        for (p, r) in products.iter().zip(lags) {
            let correlation = p / n;
            let expected = (-r * r / (2.0 * l * l)).exp();
            assert!(
                (correlation - expected).abs() < 0.08,
                "lag {r}: {correlation} vs {expected}"
            );
        }
        // and along one realisation: the spatial mean square of a long stretch is about 1
        let f = RandomField::seeded(99, 64, l);
        let m: f64 = (0..100_000)
            .map(|i| f.value(i as f64 * 0.01).powi(2))
            .sum::<f64>()
            / 1e5;
        assert!((m - 1.0).abs() < 0.15, "spatial mean square {m}");
    }
}
