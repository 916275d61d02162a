//! The position sensor: quantisation to its resolution and optional Gaussian noise.

use crate::error::Result;
use crate::random::standard_normal;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

/// Sensor parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    /// Quantisation step, mm (the paper's IDS: 1e-3 mm); 0 means exact.
    pub resolution: f64,
    /// Standard deviation of additive Gaussian noise before quantisation, mm; 0 means none.
    pub noise_std: f64,
    /// `tau_s`: the sensor's first-order lag, s (bandwidth `1 / (2 pi tau_s)` Hz):
    /// `tau_s dy_s/dt = G_r theta - y_s`, noise and quantisation act on `y_s`; 0 means none
    /// ([`crate::stepping::chain`]).
    pub time_constant: f64,
}

crate::describe! {
    Sensor: "sensor", template = Sensor::paper();
    resolution: real { unit: "mm", range: crate::parameters::Range::non_negative(), doc: "quantisation step (0: exact)" },
    noise_std: real { unit: "mm", range: crate::parameters::Range::non_negative(), doc: "standard deviation of Gaussian noise before quantisation" },
    time_constant: real { unit: "s", range: crate::parameters::Range::non_negative(), doc: "tau_s: the sensor's first-order lag, bandwidth 1/(2 pi tau_s) (0: none; the adaptive steppers)" },
}

impl Sensor {
    /// The inductive displacement sensor of the paper: 1 um resolution, no noise.
    pub fn paper() -> Self {
        Sensor {
            resolution: 1e-3,
            noise_std: 0.0,
            time_constant: 0.0,
        }
    }

    /// An exact sensor (no quantisation, no noise).
    pub fn exact() -> Self {
        Sensor {
            resolution: 0.0,
            noise_std: 0.0,
            time_constant: 0.0,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "plant.sensor")
    }

    /// Quantises a position (mm) to the nearest multiple of the resolution.
    #[inline]
    pub fn quantise(&self, position: f64) -> f64 {
        if self.resolution > 0.0 {
            (position / self.resolution).round() * self.resolution
        } else {
            position
        }
    }
}

/// A sensor with its noise stream: one instance per simulation run.
#[derive(Debug)]
pub struct SensorReader {
    sensor: Sensor,
    rng: ChaCha8Rng,
}

impl SensorReader {
    /// A reader whose noise is drawn from ChaCha8 seeded with `seed`.
    pub fn new(sensor: Sensor, seed: u64) -> Self {
        SensorReader {
            sensor,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The measurement of the true position `position` (mm).
    #[inline]
    pub fn read(&mut self, position: f64) -> f64 {
        let noisy = if self.sensor.noise_std > 0.0 {
            position + self.sensor.noise_std * standard_normal(&mut self.rng)
        } else {
            position
        };
        self.sensor.quantise(noisy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantises_to_nearest_count() {
        let s = Sensor::paper();
        assert_eq!(s.quantise(0.0014), 1e-3);
        assert_eq!(s.quantise(-0.0016), -2e-3);
        assert_eq!(Sensor::exact().quantise(0.123456), 0.123456);
    }

    #[test]
    fn noise_is_seeded_and_roughly_standard() {
        let sensor = Sensor {
            resolution: 0.0,
            noise_std: 1.0,
            time_constant: 0.0,
        };
        let mut a = SensorReader::new(sensor, 7);
        let mut b = SensorReader::new(sensor, 7);
        let xs: Vec<f64> = (0..20_000).map(|_| a.read(0.0)).collect();
        let ys: Vec<f64> = (0..20_000).map(|_| b.read(0.0)).collect();
        assert_eq!(xs, ys);
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        // 20 000 draws: the standard error of the mean is 0.007, of the variance 0.01.
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
    }
}
