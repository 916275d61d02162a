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
    /// Longest stuck period, s: the longest run of consecutive samples over which the
    /// measured position does not change and the measured error `|r - y_m|` stays within the
    /// [`StuckBand`] (the long-lasting 2-3 um PID errors of Sec. 4), from the run's first
    /// sample to the first sample after it (or the last sample); 0 if there is none, NaN
    /// without measurements.
    pub longest_stuck: f64,
}

/// The band of measured error magnitudes `low <= |r - y_m| <= high` (mm, edges inclusive
/// to 1e-9 mm) in which a stuck
/// period counts for [`StepMetrics::longest_stuck`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StuckBand {
    /// Lowest error magnitude, mm.
    pub low: f64,
    /// Highest error magnitude, mm.
    pub high: f64,
}

impl StuckBand {
    /// 1.5-4 um: the "long-lasting 2-3 um errors" of the paper's PID (Sec. 4) with a 1 um
    /// sensor, where errors of 2, 3 and 4 counts qualify.
    pub fn paper() -> Self {
        StuckBand {
            low: 1.5e-3,
            high: 4e-3,
        }
    }

    /// Checks `0 <= low <= high`, both finite.
    pub fn validate(&self) -> Result<()> {
        if !(self.low.is_finite() && self.low >= 0.0) {
            return Err(Error::invalid(
                "stuck_band.low",
                self.low,
                "finite and >= 0 (mm)",
            ));
        }
        if !(self.high.is_finite() && self.high >= self.low) {
            return Err(Error::invalid(
                "stuck_band.high",
                self.high,
                format!("finite and >= stuck_band.low ({} mm)", self.low),
            ));
        }
        Ok(())
    }
}

/// Slack of the [`StuckBand`] edges, mm: far below any sensor resolution, above the
/// round-off of a quantised reading subtracted from a reference.
const EDGE_SLACK: f64 = 1e-9;

/// [`StepMetrics::longest_stuck`] of `measured` against `reference` at `time`.
fn longest_stuck(time: &[f64], reference: &[f64], measured: &[f64], band: StuckBand) -> f64 {
    if measured.is_empty() {
        return f64::NAN;
    }
    let n = time.len();
    // edges inclusive up to EDGE_SLACK: quantised readings carry round-off
    let inside = |k: usize| {
        let e = (reference[k] - measured[k]).abs();
        band.low - EDGE_SLACK <= e && e <= band.high + EDGE_SLACK
    };
    let mut longest = 0.0f64;
    let mut k = 0;
    while k < n {
        if !inside(k) {
            k += 1;
            continue;
        }
        let start = k;
        while k + 1 < n && measured[k + 1] == measured[start] && inside(k + 1) {
            k += 1;
        }
        let end = if k + 1 < n { time[k + 1] } else { time[k] };
        longest = longest.max(end - time[start]);
        k += 1;
    }
    longest
}

/// Metrics of `position` (true) and `measured` (the sensor's reading) against `reference`
/// (mm) at `time` (s), settled within `tolerance` (mm), stuck periods within `stuck_band`.
/// `region` and `measured` may be empty (no region counts; `longest_stuck` NaN).
pub fn step_metrics(
    time: &[f64],
    reference: &[f64],
    position: &[f64],
    measured: &[f64],
    region: &[i8],
    tolerance: f64,
    stuck_band: StuckBand,
) -> Result<StepMetrics> {
    positive("tolerance", tolerance, "mm")?;
    stuck_band.validate()?;
    let n = time.len();
    if n == 0
        || reference.len() != n
        || position.len() != n
        || (region.len() != n && !region.is_empty())
        || (measured.len() != n && !measured.is_empty())
    {
        return Err(Error::invalid_text(
            "trajectory",
            format!(
                "lengths time {n}, reference {}, position {}, measured {}, region {}",
                reference.len(),
                position.len(),
                measured.len(),
                region.len()
            ),
            "non-empty arrays of equal length (measured and region may be empty)",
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
        longest_stuck: longest_stuck(time, reference, measured, stuck_band),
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
        let m = step_metrics(
            &time,
            &reference,
            &position,
            &[],
            &region,
            0.05,
            StuckBand::paper(),
        )
        .unwrap();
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
        let band = StuckBand::paper();
        let m = step_metrics(&time, &[-1.0; 3], &[0.0, -1.1, -0.5], &[], &[], 0.01, band).unwrap();
        assert!(m.longest_stuck.is_nan());
        assert!(m.settling_time.is_nan());
        assert!((m.overshoot - 10.0).abs() < 1e-9);
        assert!((m.final_error + 0.5).abs() < 1e-12);
        assert_eq!(m.pulse_count, 0);
    }

    #[test]
    fn bad_input_is_rejected() {
        let band = StuckBand::paper();
        assert!(step_metrics(&[0.0], &[1.0], &[0.0], &[], &[], 0.0, band).is_err());
        assert!(step_metrics(&[0.0, 1.0], &[1.0], &[0.0, 1.0], &[], &[], 0.1, band).is_err());
        assert!(step_metrics(&[0.0, 1.0], &[1.0; 2], &[0.0; 2], &[0.0], &[], 0.1, band).is_err());
        let inverted = StuckBand {
            low: 2e-3,
            high: 1e-3,
        };
        let err = step_metrics(&[0.0], &[1.0], &[0.0], &[], &[], 0.1, inverted).unwrap_err();
        assert_eq!(err.parameter(), "stuck_band.high");
    }

    #[test]
    fn longest_stuck_counts_unchanged_readings_inside_the_band() {
        // r = 0.1 mm; readings in um: moving, then 3 um short for 4 samples (0.3..0.7 s),
        // then 2 um short for 2 samples, then 1 um short (outside the band) to the end.
        let time: Vec<f64> = (0..10).map(|k| 0.1 * k as f64).collect();
        let um = [0.0, 50.0, 90.0, 97.0, 97.0, 97.0, 97.0, 98.0, 98.0, 99.0];
        let measured: Vec<f64> = um.iter().map(|v| v * 1e-3).collect();
        let reference = [0.1; 10];
        let m = step_metrics(
            &time,
            &reference,
            &measured,
            &measured,
            &[],
            1e-3,
            StuckBand::paper(),
        )
        .unwrap();
        assert!((m.longest_stuck - 0.4).abs() < 1e-12, "{m:?}");
        // a run that lasts to the end counts up to the last sample
        let stuck_to_end = [0.0, 97.0, 97.0, 97.0].map(|v: f64| v * 1e-3);
        let t = [0.0, 0.1, 0.2, 0.3];
        let m = step_metrics(
            &t,
            &[0.1; 4],
            &stuck_to_end,
            &stuck_to_end,
            &[],
            1e-3,
            StuckBand::paper(),
        )
        .unwrap();
        assert!((m.longest_stuck - 0.2).abs() < 1e-12, "{m:?}");
        // never in the band: 0
        let m = step_metrics(
            &t,
            &[0.0; 4],
            &[0.0; 4],
            &[0.0; 4],
            &[],
            1e-3,
            StuckBand::paper(),
        )
        .unwrap();
        assert_eq!(m.longest_stuck, 0.0);
    }
}
