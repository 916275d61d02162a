//! Dither on top of PID: a periodic voltage added to the PID output to keep the contact
//! moving (Armstrong-Helouvry, Dupont, Canudas de Wit 1994, Sec. 5.4 "Dither").
//!
//! The paper (Sec. 1): "Using dither signals is a very popular, almost standard, technique
//! for hydraulic servo actuators to reduce the impact of friction, but it is not recommended
//! for electromechanical systems." It gives no reason; the simulation shows one
//! (`benches/tune_pid_compensators.py dither`): on the motor the dither is a torque that moves
//! the table at rest, jitter at the sensor and current in the winding, for settling that it
//! does not make faster.

use super::{Controller, Pid, PidParams};
use crate::error::{Error, Result};
use crate::friction::variation::cos_turns;

/// The dither's wave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DitherWave {
    /// `+A` for the first half of each period, `-A` for the second.
    Square,
    /// `A sin(2 pi f t)`.
    Sine,
}

crate::choice!(DitherWave, "controller.dither_wave" {
    Square = "square",
    Sine = "sine",
});

/// Parameters of [`DitherPid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DitherPidParams {
    /// The PID, positions mm, output V.
    pub pid: PidParams,
    /// `A`: dither amplitude, V.
    pub dither_amplitude: f64,
    /// `f`: dither frequency, Hz, at most half the sample rate.
    pub dither_frequency: f64,
    /// Its wave.
    pub dither_wave: DitherWave,
}

crate::describe! {
    DitherPidParams: "dither_pid", template = DitherPidParams {
        pid: PidParams::paper(),
        dither_amplitude: 0.0,
        dither_frequency: 1.0,
        dither_wave: DitherWave::Square,
    };
    pid: flatten(super::PidParams),
    dither_amplitude: real { unit: "V", range: crate::parameters::Range::non_negative(), doc: "A: dither amplitude" },
    dither_frequency: real { unit: "Hz", range: crate::parameters::Range::positive(), doc: "f: dither frequency, at most half the sample rate" },
    dither_wave: choice(DitherWave) { doc: "the dither's wave" },
}

impl DitherPidParams {
    /// Checks every field that does not depend on the sample rate.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "controller")
    }

    /// [`Self::validate`] and `f <= 1 / (2 T)` for sample period `sample_period` (s).
    pub fn validate_at(&self, sample_period: f64) -> Result<()> {
        self.validate()?;
        let nyquist = 0.5 / sample_period;
        if self.dither_frequency > nyquist * (1.0 + super::THRESHOLD_SLACK) {
            return Err(Error::invalid(
                "controller.dither_frequency",
                self.dither_frequency,
                format!(
                    "<= sample_rate / 2 = {nyquist} Hz (the dither is sampled at the controller rate)"
                ),
            ));
        }
        Ok(())
    }
}

/// `u(k) = u_PID(k) + d(k)`, `d(k)` the wave at `t_k = k T` (`k` counts the steps since the
/// last reset): square `+A` while `frac(f t_k) < 1/2`, else `-A`; sine `A sin(2 pi f t_k)`
/// (from `+ - *` only, the same bits on every machine). At `f = 1 / (2 T)` the square wave
/// alternates `+A, -A` and the sine reads 0 at every sample.
#[derive(Debug, Clone)]
pub struct DitherPid {
    pid: Pid,
    amplitude: f64,
    /// `f T`, turns per sample.
    turns_per_sample: f64,
    wave: DitherWave,
    sample: u64,
}

impl DitherPid {
    /// A controller at rest for sample period `sample_period` (s); checks `f <= 1 / (2 T)`.
    pub fn new(params: DitherPidParams, sample_period: f64) -> Result<Self> {
        params.validate_at(sample_period)?;
        Ok(DitherPid {
            pid: Pid::new(params.pid, sample_period),
            amplitude: params.dither_amplitude,
            turns_per_sample: params.dither_frequency * sample_period,
            wave: params.dither_wave,
            sample: 0,
        })
    }

    /// The dither of sample `k`, V.
    #[inline(always)]
    fn dither(&self, k: u64) -> f64 {
        let turns = (k as f64 * self.turns_per_sample).fract();
        match self.wave {
            DitherWave::Square => {
                if turns < 0.5 {
                    self.amplitude
                } else {
                    -self.amplitude
                }
            }
            DitherWave::Sine => self.amplitude * cos_turns(turns - 0.25),
        }
    }
}

impl Controller for DitherPid {
    #[inline]
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        let d = self.dither(self.sample);
        self.sample += 1;
        self.pid.step(reference, measured) + d
    }

    fn reset(&mut self) {
        self.pid.reset();
        self.sample = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(wave: DitherWave, frequency: f64) -> DitherPidParams {
        DitherPidParams {
            pid: PidParams::proportional(0.0),
            dither_amplitude: 0.2,
            dither_frequency: frequency,
            dither_wave: wave,
        }
    }

    #[test]
    fn square_at_nyquist_alternates() {
        let mut c = DitherPid::new(params(DitherWave::Square, 125.0), 4e-3).unwrap();
        let u: Vec<f64> = (0..4).map(|_| c.step(0.0, 0.0)).collect();
        assert_eq!(u, [0.2, -0.2, 0.2, -0.2]);
        c.reset();
        assert_eq!(c.step(0.0, 0.0), 0.2);
    }

    #[test]
    fn sine_follows_the_sine() {
        let mut c = DitherPid::new(params(DitherWave::Sine, 10.0), 4e-3).unwrap();
        for k in 0..100 {
            let want = 0.2 * (std::f64::consts::TAU * 10.0 * 4e-3 * k as f64).sin();
            assert!((c.step(0.0, 0.0) - want).abs() < 1e-12, "{k}");
        }
    }

    #[test]
    fn bad_input_names_the_field() {
        let err = DitherPid::new(params(DitherWave::Square, 126.0), 4e-3).unwrap_err();
        assert_eq!(err.parameter(), "controller.dither_frequency");
        assert!(err.to_string().contains("125"), "{err}");
        let p = DitherPidParams {
            dither_amplitude: -0.1,
            ..params(DitherWave::Sine, 10.0)
        };
        assert_eq!(
            p.validate().unwrap_err().parameter(),
            "controller.dither_amplitude"
        );
        assert_eq!(
            params(DitherWave::Sine, 0.0)
                .validate()
                .unwrap_err()
                .parameter(),
            "controller.dither_frequency"
        );
        assert_eq!(
            DitherWave::from_name("triangle").unwrap_err().parameter(),
            "controller.dither_wave"
        );
    }
}
