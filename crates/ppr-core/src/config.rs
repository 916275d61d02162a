//! How to run the loop: the run configuration ([`SimulationConfig`]), its limits, the
//! budget constants of the loop and the stepper names ([`Stepper`]).
//!
//! A leaf: it imports nothing of the crate but [`crate::error`]. What each stepper runs (the
//! capability table) and the dispatch that builds it are [`crate::stepping`]'s.

use crate::error::{Error, Result, within};

/// Shortest sub-step, s.
pub const MIN_SUBSTEP: f64 = 1e-6;
/// Longest sub-step, s.
pub const MAX_SUBSTEP: f64 = 1e-3;
/// Longest run, s.
pub const MAX_DURATION: f64 = 3600.0;
/// Most samples in one run.
pub const MAX_SAMPLES: f64 = 1e7;

/// Lowest and highest sample rate, Hz.
pub const SAMPLE_RATE_RANGE: (f64, f64) = (1e-3, 1e6);

/// Sub-steps the loop advances at once between two looks at its cancel flag and refinement
/// budget: at most `SUBSTEP_CHUNK (2^(MAX_REFINEMENT+1) - 1)` ROS2 steps, a few ms.
pub const SUBSTEP_CHUNK: usize = 32;

/// Refinements a run may make per sub-step on average (the paper's runs make at most ~0.3 at
/// 1 ms sub-steps, a chattering stiff contact at 1 ms ~8; the most is 1023), beside
/// [`REFINEMENT_FLOOR`]: see [`crate::divergence::refinement_budget`].
pub const REFINEMENT_BUDGET: u64 = 32;

/// Refinements every run may make whatever its length.
pub const REFINEMENT_FLOOR: u64 = 100_000;

/// The default step tolerance of [`Stepper::Adaptive`], mm (see
/// [`crate::stepping::adaptive`]): meets issue 12's accuracy bar (0.2 nm, identical
/// readings) on the six paper steps.
pub const DEFAULT_STEP_TOLERANCE: f64 = 2e-9;

/// Smallest and largest step tolerance accepted, mm.
pub const STEP_TOLERANCE_RANGE: (f64, f64) = (1e-12, 1e-3);

/// Checks a controller sample rate (Hz) against [`SAMPLE_RATE_RANGE`].
pub fn check_sample_rate(sample_rate: f64) -> Result<()> {
    within(
        "sample_rate",
        sample_rate,
        SAMPLE_RATE_RANGE.0,
        SAMPLE_RATE_RANGE.1,
        "Hz",
    )
}

/// Checks a step tolerance (mm) against [`STEP_TOLERANCE_RANGE`].
pub fn check_tolerance(tolerance: f64) -> Result<()> {
    within(
        "step_tolerance",
        tolerance,
        STEP_TOLERANCE_RANGE.0,
        STEP_TOLERANCE_RANGE.1,
        "mm (the local error allowed per step of stepper=\"adaptive\")",
    )
}

/// How to run the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationConfig {
    /// Length of the run, s.
    pub duration: f64,
    /// `F_s`: controller sample rate, Hz (the paper: 250 Hz).
    pub sample_rate: f64,
    /// Requested integrator sub-step, s, in [1 us, 1 ms] and at most the sample period. The
    /// step used is the largest that is no longer and divides the sample period evenly.
    pub substep: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Apply `u(k)` one sample late, over `[(k+1) T, (k+2) T)`, as a computation delay.
    pub computation_delay: bool,
    /// The plant stepper.
    pub stepper: Stepper,
    /// Local error allowed per step of [`Stepper::Adaptive`], mm of table position (the
    /// scales of the other states follow from it: [`crate::stepping::adaptive`]), in
    /// [`STEP_TOLERANCE_RANGE`]; checked for every stepper, used by that one only.
    pub step_tolerance: f64,
}

impl SimulationConfig {
    /// A run of `duration` s at 250 Hz on the default stepper ([`Stepper::Auto`]), 10 us
    /// sub-steps where the fixed step runs.
    pub fn paper(duration: f64) -> Self {
        SimulationConfig {
            duration,
            sample_rate: 250.0,
            substep: 10e-6,
            seed: 0,
            computation_delay: false,
            stepper: Stepper::Auto,
            step_tolerance: DEFAULT_STEP_TOLERANCE,
        }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        check_sample_rate(self.sample_rate)?;
        check_tolerance(self.step_tolerance)?;
        let period = 1.0 / self.sample_rate;
        within(
            "substep",
            self.substep,
            MIN_SUBSTEP,
            MAX_SUBSTEP.min(period),
            "s (1 us to 1 ms, and at most the sample period 1/sample_rate)",
        )?;
        if !(self.duration > 0.0 && self.duration <= MAX_DURATION) {
            return Err(Error::invalid(
                "duration",
                self.duration,
                format!("> 0 and <= {MAX_DURATION} s"),
            ));
        }
        if self.duration * self.sample_rate > MAX_SAMPLES {
            return Err(Error::invalid(
                "duration",
                self.duration,
                format!(
                    "<= {:e} s at sample_rate {} Hz (at most {MAX_SAMPLES:e} samples)",
                    MAX_SAMPLES / self.sample_rate,
                    self.sample_rate
                ),
            ));
        }
        Ok(())
    }

    /// The sample times `k T`, `k = 0..=N` (s), after checking the configuration.
    pub fn sample_times(&self) -> Result<Vec<f64>> {
        self.validate()?;
        let period = 1.0 / self.sample_rate;
        Ok((0..=self.intervals()).map(|k| k as f64 * period).collect())
    }

    /// Number of sample intervals `N`; the run records samples `0..=N`.
    pub fn intervals(&self) -> usize {
        (self.duration * self.sample_rate).round().max(1.0) as usize
    }

    /// Sub-steps per sample interval and the sub-step used, s.
    pub fn substeps(&self) -> (usize, f64) {
        let period = 1.0 / self.sample_rate;
        let n = (period / self.substep * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        (n, period / n as f64)
    }
}

/// Which plant stepper advances the plant over a sample. Which friction models each runs
/// (the capability table) is [`Stepper::check`]'s, in [`crate::stepping`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stepper {
    /// The default: chosen per run from the friction model ([`Stepper::resolve`]):
    /// [`Stepper::Adaptive`] for the bristle models (LuGre, elasto-plastic, uniform or
    /// modulated), GMS and no friction, [`Stepper::FixedStep`] for the others (Coulomb,
    /// stiction spring). On the paper preset (LuGre) that is the adaptive step, whose readings
    /// on the paper's six steps equal the fixed 1 us and 10 us steps' (`tests/test_adaptive.py`,
    /// `tests/test_simulation.py`); on GMS its final and peak errors on those steps are below
    /// the fixed 10 us step's (`stepping/gms/adaptive/tests.rs`).
    #[default]
    Auto,
    /// The fixed sub-step of `SimulationConfig::substep` (ROS2; stick/slip steppers for the
    /// Coulomb and stiction-spring models). Every friction model; the reference of the tests.
    FixedStep,
    /// The exact stepper ([`crate::stepping::exact::ExactStepper`]): matrix exponentials and
    /// located mode switches, exact to round-off; the sub-step is not used. Only for
    /// [`crate::Friction::StictionSpring`] and [`crate::Friction::None`].
    Exact,
    /// The split step ([`crate::stepping::split`]): explicit mechanics, exact current and
    /// bristle relaxations for a predicted speed, at the fixed sub-step. Only for uniform
    /// [`crate::Friction::LuGre`] and [`crate::Friction::None`], and only where its stability
    /// bounds hold ([`crate::stepping::split::check_stable`]).
    Split,
    /// Error-controlled step lengths ([`crate::stepping::adaptive`]: RODAS3, or ROS2 where the
    /// contact varies with position):
    /// `SimulationConfig::step_tolerance` sets the local error allowed per step; steps are
    /// between [`crate::stepping::adaptive::MIN_STEP`] and [`MAX_SUBSTEP`] (at most the sample
    /// period), the sub-step only sets the work budget (that of the fixed step). Only for
    /// the bristle models ([`crate::Friction::LuGre`], [`crate::Friction::ElastoPlastic`],
    /// uniform or modulated), [`crate::Friction::Gms`] ([`crate::stepping::gms::adaptive`]: its
    /// element transitions located inside the steps) and [`crate::Friction::None`].
    Adaptive,
}

impl Stepper {
    /// Every stepper, in the order of their names.
    pub const ALL: [Stepper; 5] = [
        Stepper::Auto,
        Stepper::FixedStep,
        Stepper::Exact,
        Stepper::Split,
        Stepper::Adaptive,
    ];

    /// `"auto"`, `"fixed"`, `"exact"`, `"split"` or `"adaptive"`.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "auto" => Ok(Stepper::Auto),
            "fixed" => Ok(Stepper::FixedStep),
            "exact" => Ok(Stepper::Exact),
            "split" => Ok(Stepper::Split),
            "adaptive" => Ok(Stepper::Adaptive),
            other => Err(Error::invalid_text(
                "stepper",
                format!("{other:?}"),
                "\"auto\", \"fixed\", \"exact\", \"split\" or \"adaptive\"",
            )),
        }
    }

    /// The name [`Stepper::from_name`] reads.
    pub fn name(&self) -> &'static str {
        match self {
            Stepper::Auto => "auto",
            Stepper::FixedStep => "fixed",
            Stepper::Exact => "exact",
            Stepper::Split => "split",
            Stepper::Adaptive => "adaptive",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substep_divides_the_sample_period() {
        let c = SimulationConfig {
            substep: 3e-6,
            ..SimulationConfig::paper(1.0)
        };
        let (n, h) = c.substeps();
        assert_eq!(n, 1334);
        assert!(h <= 3e-6 && (h * n as f64 - 4e-3).abs() < 1e-15);
        assert_eq!(SimulationConfig::paper(1.0).substeps().0, 400);
    }

    #[test]
    fn bad_config_names_the_parameter() {
        let bad = [
            (
                SimulationConfig {
                    sample_rate: 0.0,
                    ..SimulationConfig::paper(1.0)
                },
                "sample_rate",
            ),
            (
                SimulationConfig {
                    substep: 5e-3,
                    ..SimulationConfig::paper(1.0)
                },
                "substep",
            ),
            (
                SimulationConfig {
                    duration: -1.0,
                    ..SimulationConfig::paper(1.0)
                },
                "duration",
            ),
            (
                SimulationConfig {
                    duration: 1e9,
                    ..SimulationConfig::paper(1.0)
                },
                "duration",
            ),
            (
                SimulationConfig {
                    sample_rate: 1e5,
                    ..SimulationConfig::paper(200.0)
                },
                "duration",
            ),
        ];
        for (config, name) in bad {
            assert_eq!(config.validate().unwrap_err().parameter(), name);
        }
    }

    #[test]
    fn names_round_trip() {
        for stepper in Stepper::ALL {
            assert_eq!(Stepper::from_name(stepper.name()).unwrap(), stepper);
        }
        assert_eq!(
            Stepper::from_name("rk4").unwrap_err().parameter(),
            "stepper"
        );
    }
}
