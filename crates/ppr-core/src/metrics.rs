//! Step-response metrics of a sampled run.

use crate::error::{Error, Result, positive};

/// Metrics of a step from the initial position `y(0)` to the final reference `r(N)`.
///
/// Correspondence with python-control's `step_info`: `settling_time` ~ `SettlingTime` (but
/// with an absolute band in mm, not 2 % of the step), `overshoot` = `Overshoot` (percent),
/// `rise_time` = `RiseTime` (10-90 %), `peak` / `peak_time` = `Peak` / `PeakTime`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMetrics {
    /// First sample time from which `|r - y| <= tolerance` holds to the end (true position), s;
    /// NaN if it never does.
    pub settling_time: f64,
    /// Largest excursion beyond the final reference, in percent of the step.
    pub overshoot: f64,
    /// Largest excursion beyond the final reference, mm.
    pub overshoot_abs: f64,
    /// `r - y` at the last sample, mm.
    pub final_error: f64,
    /// Time from first reaching 10 % of the step to first reaching 90 %, s; NaN if not reached.
    pub rise_time: f64,
    /// Largest `|y - y(0)|` in the direction of the step, mm.
    pub peak: f64,
    /// Time of `peak`, s.
    pub peak_time: f64,
    /// Samples spent in PPR regions 0, I, II and III.
    pub region_samples: [usize; 4],
    /// Number of pulses: maximal runs of consecutive region-I samples (a run of `n` is one
    /// pulse `n T` wide, Sec. 3.4).
    pub pulse_count: usize,
    /// Number of ramps: runs of region-II samples; single region-0 samples (count changes
    /// while the ramp pushes) do not split a ramp, a region-I or region-III sample does.
    pub ramp_count: usize,
}

/// Metrics of `position` against `reference` (mm) at `time` (s), within `tolerance` (mm).
pub fn step_metrics(
    time: &[f64],
    reference: &[f64],
    position: &[f64],
    region: &[i8],
    tolerance: f64,
) -> Result<StepMetrics> {
    positive("tolerance", tolerance, "mm")?;
    let n = time.len();
    if n == 0
        || reference.len() != n
        || position.len() != n
        || (region.len() != n && !region.is_empty())
    {
        return Err(Error::invalid_text(
            "trajectory",
            format!(
                "lengths time {n}, reference {}, position {}, region {}",
                reference.len(),
                position.len(),
                region.len()
            ),
            "non-empty arrays of equal length (region may be empty)",
        ));
    }
    let start = position[0];
    let target = reference[n - 1];
    let step = target - start;
    let direction = step.signum();

    let mut settling_time = f64::NAN;
    for k in (0..n).rev() {
        if (reference[k] - position[k]).abs() > tolerance {
            break;
        }
        settling_time = time[k];
    }

    let (mut overshoot_abs, mut peak, mut peak_time) = (0.0f64, 0.0f64, time[0]);
    let (mut t10, mut t90) = (f64::NAN, f64::NAN);
    for k in 0..n {
        let travelled = (position[k] - start) * direction;
        overshoot_abs = overshoot_abs.max((position[k] - target) * direction);
        if travelled > peak {
            peak = travelled;
            peak_time = time[k];
        }
        if t10.is_nan() && travelled >= 0.1 * step.abs() {
            t10 = time[k];
        }
        if t90.is_nan() && travelled >= 0.9 * step.abs() {
            t90 = time[k];
        }
    }
    let (overshoot, rise_time) = if step == 0.0 {
        (f64::NAN, f64::NAN)
    } else {
        (100.0 * overshoot_abs / step.abs(), t90 - t10)
    };

    let mut region_samples = [0usize; 4];
    let (mut pulse_count, mut ramp_count) = (0, 0);
    let mut previous: i8 = -1;
    let mut last_stuck: i8 = -1;
    for &r in region {
        if (0..4).contains(&r) {
            region_samples[r as usize] += 1;
        }
        if r == 1 && previous != 1 {
            pulse_count += 1;
        }
        if r == 2 && last_stuck != 2 {
            ramp_count += 1;
        }
        if r != 0 {
            last_stuck = r;
        }
        previous = r;
    }
    Ok(StepMetrics {
        settling_time,
        overshoot,
        overshoot_abs,
        final_error: reference[n - 1] - position[n - 1],
        rise_time,
        peak,
        peak_time,
        region_samples,
        pulse_count,
        ramp_count,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_a_hand_made_response() {
        let time = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let reference = [1.0; 6];
        let position = [0.0, 0.5, 0.95, 1.2, 1.01, 1.0];
        let region = [1, 0, 1, 2, 0, 2];
        let m = step_metrics(&time, &reference, &position, &region, 0.05).unwrap();
        assert_eq!(m.settling_time, 4.0);
        assert!((m.overshoot - 20.0).abs() < 1e-12);
        assert!((m.overshoot_abs - 0.2).abs() < 1e-12);
        assert_eq!(m.final_error, 0.0);
        assert_eq!(m.rise_time, 1.0);
        assert_eq!(m.peak_time, 3.0);
        assert_eq!(m.region_samples, [2, 2, 2, 0]);
        assert_eq!(m.pulse_count, 2);
        assert_eq!(m.ramp_count, 1);
    }

    #[test]
    fn never_settling_is_nan_and_negative_steps_work() {
        let time = [0.0, 1.0, 2.0];
        let m = step_metrics(&time, &[-1.0; 3], &[0.0, -1.1, -0.5], &[], 0.01).unwrap();
        assert!(m.settling_time.is_nan());
        assert!((m.overshoot - 10.0).abs() < 1e-9);
        assert!((m.final_error + 0.5).abs() < 1e-12);
        assert_eq!(m.pulse_count, 0);
    }

    #[test]
    fn bad_input_is_rejected() {
        assert!(step_metrics(&[0.0], &[1.0], &[0.0], &[], 0.0).is_err());
        assert!(step_metrics(&[0.0, 1.0], &[1.0], &[0.0, 1.0], &[], 0.1).is_err());
    }
}
