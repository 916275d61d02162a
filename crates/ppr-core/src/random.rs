//! Random draws from a ChaCha8 stream, written out here so that every stream in ppr (sensor
//! noise, sweep draws, friction fields) is fixed by this code alone, not by a distribution
//! crate's version.

use rand::Rng;
use rand::rngs::ChaCha8Rng;

/// A uniform draw in [0, 1) with 53 random bits.
#[inline]
pub fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw by the Marsaglia polar method, with the logarithm `ln` (the
/// platform's `f64::ln`, or a portable one where results must not depend on the machine).
#[inline]
pub fn standard_normal_with(rng: &mut ChaCha8Rng, ln: impl Fn(f64) -> f64) -> f64 {
    loop {
        let a = unit(rng) * 2.0 - 1.0;
        let b = unit(rng) * 2.0 - 1.0;
        let s = a * a + b * b;
        if s > 0.0 && s < 1.0 {
            return a * (-2.0 * ln(s) / s).sqrt();
        }
    }
}

/// A standard normal draw with the platform logarithm.
#[inline]
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    standard_normal_with(rng, f64::ln)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn unit_is_in_the_half_open_interval_and_normal_is_standard() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let u: Vec<f64> = (0..10_000).map(|_| unit(&mut rng)).collect();
        assert!(u.iter().all(|&x| (0.0..1.0).contains(&x)));
        let z: Vec<f64> = (0..20_000).map(|_| standard_normal(&mut rng)).collect();
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / z.len() as f64;
        // 20 000 draws: standard errors 0.007 (mean) and 0.01 (variance)
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }
}
