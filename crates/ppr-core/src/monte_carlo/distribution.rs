//! [`Distribution`]: what a varied parameter is drawn from, its validation and its draws.
//!
//! Draws use only `next_u64` of the trial's ChaCha8 stream and arithmetic written out here,
//! so a table depends on this code alone, not on a distribution crate's version.

use crate::error::{Error, Result};
use crate::random::{standard_normal, unit};
use rand::Rng;
use rand::rngs::ChaCha8Rng;

/// Draws from the inner distribution of a [`Distribution::Truncated`] before giving up.
pub const TRUNCATION_TRIES: usize = 10_000;

/// The distribution of one varied parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Always `v`.
    Fixed(f64),
    /// Uniform on `[low, high)` (`low` when `low == high`).
    Uniform { low: f64, high: f64 },
    /// Gaussian with mean `mean` and standard deviation `std >= 0`.
    Normal { mean: f64, std: f64 },
    /// `exp(N(mu, sigma^2))`: `mu`, `sigma` are those of the underlying normal (numpy's
    /// `lognormal(mean, sigma)` convention).
    LogNormal { mu: f64, sigma: f64 },
    /// `inner` conditioned on `[low, high]`: drawn from `inner` until a value falls inside,
    /// at most [`TRUNCATION_TRIES`] times (then the trial has status 2).
    Truncated {
        inner: Box<Distribution>,
        low: f64,
        high: f64,
    },
    /// One of the values, each with equal probability.
    Choice(Vec<f64>),
    /// `+-U[low, high)`, `0 <= low <= high`: a magnitude uniform on `[low, high)` with a
    /// sign `+` or `-` of equal probability (steps of either direction, for example).
    SignedUniform { low: f64, high: f64 },
}

fn finite(name: &str, field: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(format!("{name}.{field}"), value, "finite"))
    }
}

fn ordered(name: &str, low: f64, high: f64) -> Result<()> {
    finite(name, "low", low)?;
    finite(name, "high", high)?;
    if low <= high {
        Ok(())
    } else {
        Err(Error::invalid(
            format!("{name}.low"),
            low,
            format!("<= high = {high}"),
        ))
    }
}

fn spread(name: &str, field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            format!("{name}.{field}"),
            value,
            "finite and >= 0",
        ))
    }
}

impl Distribution {
    /// Checks the parameters; errors are named `{name}.std` and so on (`name` is for example
    /// `vary["plant.inertia"]`; a truncated distribution's inner one is `{name}.inner`).
    pub fn validate(&self, name: &str) -> Result<()> {
        match self {
            Distribution::Fixed(v) => finite(name, "value", *v),
            Distribution::Uniform { low, high } => ordered(name, *low, *high),
            Distribution::Normal { mean, std } => {
                finite(name, "mean", *mean)?;
                spread(name, "std", *std)
            }
            Distribution::LogNormal { mu, sigma } => {
                finite(name, "mu", *mu)?;
                spread(name, "sigma", *sigma)
            }
            Distribution::Truncated { inner, low, high } => {
                inner.validate(&format!("{name}.inner"))?;
                ordered(name, *low, *high)?;
                let (lo, hi) = inner.support();
                if hi < *low || lo > *high {
                    return Err(Error::invalid_text(
                        format!("{name}.low"),
                        format!("[{low}, {high}]"),
                        format!(
                            "an interval that meets the support [{lo}, {hi}] of the inner distribution"
                        ),
                    ));
                }
                Ok(())
            }
            Distribution::SignedUniform { low, high } => {
                ordered(name, *low, *high)?;
                if *low < 0.0 {
                    return Err(Error::invalid(
                        format!("{name}.low"),
                        *low,
                        ">= 0 (the magnitude's lower bound)",
                    ));
                }
                Ok(())
            }
            Distribution::Choice(values) => {
                if values.is_empty() {
                    return Err(Error::invalid_text(
                        format!("{name}.values"),
                        "[]",
                        "a non-empty list of values",
                    ));
                }
                for (k, v) in values.iter().enumerate() {
                    finite(name, &format!("values[{k}]"), *v)?;
                }
                Ok(())
            }
        }
    }

    /// `(lowest, highest)` value a draw can take (closed hull; infinite for unbounded tails).
    pub fn support(&self) -> (f64, f64) {
        match self {
            Distribution::Fixed(v) => (*v, *v),
            Distribution::Uniform { low, high } => (*low, *high),
            Distribution::Normal { mean, std } if *std == 0.0 => (*mean, *mean),
            Distribution::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Distribution::LogNormal { mu, sigma } if *sigma == 0.0 => (mu.exp(), mu.exp()),
            Distribution::LogNormal { .. } => (0.0, f64::INFINITY),
            Distribution::Truncated { inner, low, high } => {
                let (lo, hi) = inner.support();
                (lo.max(*low), hi.min(*high))
            }
            Distribution::SignedUniform { high, .. } => (-*high, *high),
            Distribution::Choice(values) => values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(*v), hi.max(*v))
                }),
        }
    }

    /// One draw, or `None` when a truncation gave up. Assumes [`Distribution::validate`] passed.
    pub fn sample(&self, rng: &mut ChaCha8Rng) -> Option<f64> {
        Some(match self {
            Distribution::Fixed(v) => *v,
            Distribution::Uniform { low, high } => {
                let x = low + (high - low) * unit(rng);
                // round-off may reach `high` for extreme bounds: keep the draw in [low, high]
                x.clamp(*low, *high)
            }
            Distribution::Normal { mean, std } => mean + std * standard_normal(rng),
            Distribution::LogNormal { mu, sigma } => (mu + sigma * standard_normal(rng)).exp(),
            Distribution::Truncated { inner, low, high } => {
                for _ in 0..TRUNCATION_TRIES {
                    let x = inner.sample(rng)?;
                    if (*low..=*high).contains(&x) {
                        return Some(x);
                    }
                }
                return None;
            }
            Distribution::Choice(values) => values[index(rng, values.len() as u64) as usize],
            Distribution::SignedUniform { low, high } => {
                let magnitude = (low + (high - low) * unit(rng)).clamp(*low, *high);
                // the sign from the top bit of the next draw
                if rng.next_u64() >> 63 == 0 {
                    magnitude
                } else {
                    -magnitude
                }
            }
        })
    }
}

/// A uniform integer in `[0, n)`, `n >= 1`, without modulo bias (rejection).
fn index(rng: &mut ChaCha8Rng, n: u64) -> u64 {
    let limit = u64::MAX - u64::MAX % n;
    loop {
        let x = rng.next_u64();
        if x < limit {
            return x % n;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn draws(d: &Distribution, n: usize) -> Vec<f64> {
        d.validate("d").unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        (0..n).map(|_| d.sample(&mut rng).unwrap()).collect()
    }

    fn moments(xs: &[f64]) -> (f64, f64) {
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        (mean, var.sqrt())
    }

    #[test]
    fn bad_parameters_are_named_after_the_path() {
        let name = r#"vary["plant.inertia"]"#;
        let cases = [
            (
                Distribution::Normal {
                    mean: 1.0,
                    std: -1.0,
                },
                "std",
            ),
            (
                Distribution::Uniform {
                    low: 2.0,
                    high: 1.0,
                },
                "low",
            ),
            (
                Distribution::LogNormal {
                    mu: 0.0,
                    sigma: f64::NAN,
                },
                "sigma",
            ),
            (Distribution::Fixed(f64::INFINITY), "value"),
            (Distribution::Choice(vec![]), "values"),
            (
                Distribution::SignedUniform {
                    low: -0.1,
                    high: 0.2,
                },
                "low",
            ),
            (
                Distribution::SignedUniform {
                    low: 0.3,
                    high: 0.2,
                },
                "low",
            ),
            (Distribution::Choice(vec![1.0, f64::NAN]), "values[1]"),
            (
                Distribution::Truncated {
                    inner: Box::new(Distribution::Normal {
                        mean: 0.0,
                        std: -1.0,
                    }),
                    low: 0.0,
                    high: 1.0,
                },
                "inner.std",
            ),
            (
                Distribution::Truncated {
                    inner: Box::new(Distribution::Fixed(0.5)),
                    low: 1.0,
                    high: 0.0,
                },
                "low",
            ),
            (
                Distribution::Truncated {
                    inner: Box::new(Distribution::Uniform {
                        low: 0.0,
                        high: 1.0,
                    }),
                    low: 2.0,
                    high: 3.0,
                },
                "low",
            ),
        ];
        for (d, field) in cases {
            let err = d.validate(name).unwrap_err();
            assert_eq!(err.parameter(), format!("{name}.{field}"), "{d:?}");
        }
    }

    #[test]
    fn draws_lie_in_range_with_the_right_moments() {
        let n = 20_000;
        let u = draws(
            &Distribution::Uniform {
                low: 1.0,
                high: 3.0,
            },
            n,
        );
        assert!(u.iter().all(|x| (1.0..3.0).contains(x)));
        let (m, s) = moments(&u);
        assert!((m - 2.0).abs() < 0.03 && (s - 1.0 / 3f64.sqrt()).abs() < 0.02);

        let g = draws(
            &Distribution::Normal {
                mean: 5.0,
                std: 2.0,
            },
            n,
        );
        let (m, s) = moments(&g);
        assert!((m - 5.0).abs() < 0.06 && (s - 2.0).abs() < 0.06, "{m} {s}");

        let l = draws(
            &Distribution::LogNormal {
                mu: 0.0,
                sigma: 0.5,
            },
            n,
        );
        assert!(l.iter().all(|x| *x > 0.0));
        let logs: Vec<f64> = l.iter().map(|x| x.ln()).collect();
        let (m, s) = moments(&logs);
        assert!(m.abs() < 0.02 && (s - 0.5).abs() < 0.02, "{m} {s}");

        let t = draws(
            &Distribution::Truncated {
                inner: Box::new(Distribution::Normal {
                    mean: 0.0,
                    std: 1.0,
                }),
                low: 0.0,
                high: 0.5,
            },
            n,
        );
        assert!(t.iter().all(|x| (0.0..=0.5).contains(x)));

        let c = draws(&Distribution::Choice(vec![1.0, 2.0, 4.0]), n);
        for v in [1.0, 2.0, 4.0] {
            let share = c.iter().filter(|x| **x == v).count() as f64 / n as f64;
            assert!((share - 1.0 / 3.0).abs() < 0.02, "{v}: {share}");
        }
        assert_eq!(draws(&Distribution::Fixed(7.0), 3), vec![7.0; 3]);

        let s = draws(
            &Distribution::SignedUniform {
                low: 0.05,
                high: 0.2,
            },
            n,
        );
        assert!(s.iter().all(|x| (0.05..0.2).contains(&x.abs())));
        let positive = s.iter().filter(|x| **x > 0.0).count() as f64 / n as f64;
        assert!((positive - 0.5).abs() < 0.02, "{positive}");
        let (m, _) = moments(&s.iter().map(|x| x.abs()).collect::<Vec<_>>());
        assert!((m - 0.125).abs() < 0.002, "{m}");
    }

    #[test]
    fn a_hopeless_truncation_gives_up() {
        // validate passes (the normal's support is unbounded), but 8 sigma is never reached
        let d = Distribution::Truncated {
            inner: Box::new(Distribution::Normal {
                mean: 0.0,
                std: 1.0,
            }),
            low: 8.0,
            high: 9.0,
        };
        d.validate("d").unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        assert_eq!(d.sample(&mut rng), None);
    }
}
