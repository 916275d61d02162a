//! Impulsive control: pulse-width control after Yang and Tomizuka (1988), "Adaptive pulse
//! width control for precise positioning under the influence of stiction and Coulomb
//! friction", ASME JDSMC 110, 221-227; the family of the paper's refs [6, 15-17].
//!
//! The paper's comment (Sec. 1): "impulsive control can reduce the sensitivity of the system
//! to friction [3]. This scheme applies pulses to create a small displacement or a controlled
//! breakaway, leading to transition to another control schemes [2,6,15-17]. However, except
//! with an especially designed apparatus [18], it is not easy to precisely create the
//! designed displacement [6,15-17]." And (Sec. 3.4): these methods "assume that identical
//! pulses generate the same displacement. Our experiments, however, reveal a different
//! situation."

use super::{Controller, VelocityEstimator, exceeds, sign};
use crate::error::{Error, Result};

/// Impulsive-control parameters. Positions in mm, voltages in V, time in s.
///
/// Far from the target (`|e| > E_s`) a PD law `u = K_p e - K_d v` moves the axis. Near it,
/// once the measurement has not changed for `stop_time`, a pulse of height `h sign(e)` and
/// `w(e)` samples is fired, then `u = 0` until the axis has stopped again. The width comes
/// from the pulse-displacement model `d(w) = a w^2 + b` (mm; Yang and Tomizuka's: under
/// Coulomb friction a pulse of width `w` accelerates the axis for `w T` and the friction
/// stops it, so the travel grows with `w^2`) identified on the plant from open-loop pulses
/// (`ppr.pulse_compensators.identify_pulse_model`):
/// `w(e) = max(1, round(sqrt(max(0, |e| - b) / a)))` samples. A zero-order hold at sample
/// period `T` realises widths in whole samples only, so the achievable displacements are the
/// discrete `d(1), d(2), ...` (`a`, `4a`, `9a` ... plus `b`); errors below `d(1)` still get
/// one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpulsiveParams {
    /// `K_p` of the far-field PD law, V/mm.
    pub kp: f64,
    /// `K_d` of the far-field PD law (on the measurement), V s/mm.
    pub kd: f64,
    /// `E_s`: error below which pulses replace the PD law, mm.
    pub switch_error: f64,
    /// Error at or below which no pulse is fired, mm, `<= switch_error`.
    pub tolerance: f64,
    /// `h`: pulse height, V.
    pub pulse_height: f64,
    /// `a`: displacement per squared sample of pulse width, mm/sample^2.
    pub model_gain: f64,
    /// `b`: displacement offset of the model, mm.
    pub model_offset: f64,
    /// How long the measurement must stay unchanged before the next pulse, s.
    pub stop_time: f64,
}

crate::describe! {
    ImpulsiveParams: "impulsive", template = ImpulsiveParams::paper_tuned();
    kp: real { unit: "V/mm", range: crate::parameters::Range::non_negative(), doc: "K_p of the far-field PD law" },
    kd: real { unit: "V s/mm", range: crate::parameters::Range::non_negative(), doc: "K_d of the far-field PD law (on the measurement)" },
    switch_error: real { unit: "mm", range: crate::parameters::Range::positive(), doc: "E_s: error below which pulses replace the PD law" },
    tolerance: real { unit: "mm", range: crate::parameters::Range::non_negative(), doc: "error at or below which no pulse is fired, <= switch_error" },
    pulse_height: real { unit: "V", range: crate::parameters::Range::positive(), doc: "h: pulse height" },
    model_gain: real { unit: "mm/sample^2", range: crate::parameters::Range::positive(), doc: "a: displacement per squared sample of pulse width" },
    model_offset: real { unit: "mm", range: crate::parameters::Range::finite(), doc: "b: displacement offset of the pulse model" },
    stop_time: real { unit: "s", range: crate::parameters::Range::non_negative(), doc: "how long the measurement stays unchanged before the next pulse" },
}

impl ImpulsiveParams {
    /// The defaults of `ppr.ImpulsiveControl()`, tuned on Table 1 by `benches/tune_pulse.py`:
    /// the model identified at `h` = 0.06 V (`a` = 0.626 um/sample^2, `b` = 0.718 um), PD
    /// 2 V/mm and 0.01 V s/mm, pulses below 40 um, 20 ms of stillness between them, 0.5 um
    /// tolerance. The six paper steps settle to 1 um within 0.312 s, overshooting <= 1.27 um.
    pub fn paper_tuned() -> Self {
        ImpulsiveParams {
            kp: 2.0,
            kd: 0.01,
            switch_error: 0.04,
            tolerance: 0.5e-3,
            pulse_height: 0.06,
            model_gain: 0.000625668449197861,
            model_offset: 0.0007176470588235293,
            stop_time: 0.02,
        }
    }

    /// Checks every field and `tolerance <= switch_error`.
    pub fn validate(&self) -> Result<()> {
        crate::parameters::check_fields(self, "controller")?;
        if self.tolerance > self.switch_error {
            return Err(Error::invalid(
                "controller.tolerance",
                self.tolerance,
                format!("<= switch_error = {} mm", self.switch_error),
            ));
        }
        Ok(())
    }

    /// `w(e) = max(1, round(sqrt(max(0, |e| - b) / a)))`: the pulse width (samples) for
    /// error `e` (mm).
    pub fn pulse_width(&self, error: f64) -> u32 {
        // `as` saturates: a huge ratio is u32::MAX samples, never a wrap
        ((error.abs() - self.model_offset).max(0.0) / self.model_gain)
            .sqrt()
            .round()
            .max(1.0) as u32
    }
}

/// The impulsive controller. [`Controller::region`] reports 0 for the PD law, 1 during a
/// pulse, 2 while waiting for the axis to stop, 3 on target (so the step metrics' pulse
/// count counts pulses).
#[derive(Debug, Clone)]
pub struct Impulsive {
    params: ImpulsiveParams,
    stop_samples: u32,
    velocity: VelocityEstimator,
    /// Consecutive samples with an unchanged measurement.
    still: u32,
    /// Samples of the current pulse still to come, and its sign.
    remaining: u32,
    direction: f64,
    region: i8,
}

impl Impulsive {
    /// A controller at rest for sample period `sample_period` (s).
    pub fn new(params: ImpulsiveParams, sample_period: f64) -> Self {
        Impulsive {
            params,
            stop_samples: (params.stop_time / sample_period).ceil() as u32,
            velocity: VelocityEstimator::new(sample_period),
            still: 0,
            remaining: 0,
            direction: 0.0,
            region: 3,
        }
    }
}

impl Controller for Impulsive {
    #[inline]
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        let p = &self.params;
        let error = reference - measured;
        let speed = self.velocity.update(measured);
        self.still = if speed == 0.0 {
            self.still.saturating_add(1)
        } else {
            0
        };
        if self.remaining > 0 {
            self.remaining -= 1;
            self.still = 0;
            self.region = 1;
            return p.pulse_height * self.direction;
        }
        if exceeds(error.abs(), p.switch_error) {
            self.region = 0;
            return p.kp * error - p.kd * speed;
        }
        if self.still < self.stop_samples {
            self.region = 2;
            return 0.0;
        }
        if !exceeds(error.abs(), p.tolerance) {
            self.region = 3;
            return 0.0;
        }
        self.direction = sign(error);
        self.remaining = p.pulse_width(error) - 1;
        self.still = 0;
        self.region = 1;
        p.pulse_height * self.direction
    }

    fn region(&self) -> i8 {
        self.region
    }

    fn reset(&mut self) {
        self.velocity.reset();
        self.still = 0;
        self.remaining = 0;
        self.direction = 0.0;
        self.region = 3;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 4e-3;

    fn params() -> ImpulsiveParams {
        ImpulsiveParams {
            kp: 1.0,
            kd: 0.0,
            switch_error: 10e-3,
            tolerance: 0.5e-3,
            pulse_height: 1.0,
            model_gain: 0.5e-3,
            model_offset: 0.0,
            stop_time: 8e-3,
        }
    }

    #[test]
    fn the_width_comes_from_the_model_in_whole_samples() {
        let p = params();
        // sqrt(4.5 / 0.5) = 3, sqrt(2 / 0.5) = 2, sqrt(0.1 / 0.5) rounds to 0: one sample
        assert_eq!(p.pulse_width(4.5e-3), 3);
        assert_eq!(p.pulse_width(-2e-3), 2);
        assert_eq!(p.pulse_width(0.1e-3), 1);
        let offset = ImpulsiveParams {
            model_offset: 2.5e-3,
            ..p
        };
        assert_eq!(offset.pulse_width(4.5e-3), 2);
        assert_eq!(offset.pulse_width(1e-3), 1);
        let tiny = ImpulsiveParams {
            model_gain: 1e-300,
            ..p
        };
        assert_eq!(tiny.pulse_width(1.0), u32::MAX);
    }

    #[test]
    fn pd_far_then_a_pulse_after_the_axis_stops_then_wait() {
        let mut c = Impulsive::new(params(), T);
        let u = c.step(0.1, 0.0);
        assert_eq!(c.region(), 0);
        assert!((u - 0.1).abs() < 1e-15);
        // inside E_s but just moved: wait two samples (stop_time 8 ms) with u = 0
        assert_eq!(c.step(0.1, 0.0965), 0.0);
        assert_eq!(c.region(), 2);
        assert_eq!(c.step(0.1, 0.0965), 0.0);
        assert_eq!(c.region(), 2);
        // stopped for 8 ms: 3.5 um -> sqrt(7) -> a 3-sample pulse of + h
        let pulse: Vec<f64> = (0..3).map(|_| c.step(0.1, 0.0965)).collect();
        assert_eq!(pulse, [1.0, 1.0, 1.0]);
        assert_eq!(c.region(), 1);
        // then zero until it has stopped again, then on target
        assert_eq!(c.step(0.1, 0.0999), 0.0);
        assert_eq!(c.region(), 2);
        c.step(0.1, 0.0999);
        c.step(0.1, 0.0999);
        assert_eq!(c.step(0.1, 0.0999), 0.0);
        assert_eq!(c.region(), 3);
        c.reset();
        assert_eq!(c.region(), 3);
        assert!((c.step(-0.1, 0.0) + 0.1).abs() < 1e-15);
    }

    #[test]
    fn bad_parameters_are_named() {
        let bad = |f: fn(&mut ImpulsiveParams)| {
            let mut p = params();
            f(&mut p);
            p.validate().unwrap_err().parameter().to_string()
        };
        assert!(params().validate().is_ok());
        assert_eq!(bad(|p| p.switch_error = 0.0), "controller.switch_error");
        assert_eq!(bad(|p| p.tolerance = 0.02), "controller.tolerance");
        assert_eq!(bad(|p| p.pulse_height = -1.0), "controller.pulse_height");
        assert_eq!(bad(|p| p.model_gain = 0.0), "controller.model_gain");
        assert_eq!(
            bad(|p| p.model_offset = f64::NAN),
            "controller.model_offset"
        );
        assert_eq!(bad(|p| p.stop_time = f64::INFINITY), "controller.stop_time");
        assert_eq!(bad(|p| p.kd = -1.0), "controller.kd");
    }
}
