//! Sample-by-sample controllers: measurement in (mm), voltage out (V), region recorded.
//!
//! The same code runs in simulation and against a real axis: build an [`AnyController`] from
//! a [`ControllerSpec`] and the sample period, and call [`Controller::step`] once per sample.

mod anti_hunt_pid;
mod described;
mod dither_pid;
mod impulsive;
mod lugre_observer_pid;
mod open_loop;
mod pid;
mod ppr;
mod variable_ppr;

pub use anti_hunt_pid::{AntiHuntPid, AntiHuntPidParams, IntegratorReset};
pub use dither_pid::{DitherPid, DitherPidParams, DitherWave};
pub use impulsive::{Impulsive, ImpulsiveParams};
pub use lugre_observer_pid::{LuGreObserverPid, LuGreObserverPidParams};
pub use open_loop::OpenLoop;
pub use pid::{DerivativeOn, Pid, PidParams};
pub use ppr::{FixedLevel, PulseLevel};
pub use ppr::{Ppr, PprParams, RampOnSignChange, RampReset, Region};
pub use variable_ppr::{GrowingLevel, VariablePpr, VariablePprParams};

use crate::error::{Result, positive};

/// A discrete-time controller.
pub trait Controller {
    /// The voltage `u(k)` (V) for reference `r(k)` and measured position `y(k)` (both mm).
    fn step(&mut self, reference: f64, measured: f64) -> f64;
    /// The region of the last step (0-3 for PPR and the pulse compensators, -1 for
    /// controllers without regions).
    fn region(&self) -> i8 {
        -1
    }
    /// Back to the state before the first sample.
    fn reset(&mut self);
}

/// What to build: a controller's parameters, independent of the sample rate.
// the LuGre observer's nominal model (with its optional variation) is the largest variant; a
// spec is built once per run, never in a hot loop, so it stays unboxed
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerSpec {
    /// Discrete PID.
    Pid(PidParams),
    /// The PPR controller of Table 2.
    Ppr(PprParams),
    /// A voltage sequence played one value per sample (V), the last value held.
    OpenLoop(Vec<f64>),
    /// PPR with a pulse level that grows while the axis stays stuck.
    VariablePpr(VariablePprParams),
    /// Impulsive (pulse-width) control after Yang and Tomizuka (1988).
    Impulsive(ImpulsiveParams),
    /// PID with conditional integration, clamping and integrator reset against hunting.
    AntiHuntPid(AntiHuntPidParams),
    /// A LuGre observer's friction estimate fed forward on a PD or PID.
    LuGreObserverPid(LuGreObserverPidParams),
    /// PID plus a dither voltage.
    DitherPid(DitherPidParams),
}

impl ControllerSpec {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<()> {
        match self {
            ControllerSpec::Pid(p) => p.validate(),
            ControllerSpec::Ppr(p) => p.validate(),
            ControllerSpec::OpenLoop(v) => open_loop::validate(v),
            ControllerSpec::VariablePpr(p) => p.validate(),
            ControllerSpec::Impulsive(p) => p.validate(),
            ControllerSpec::AntiHuntPid(p) => p.validate(),
            ControllerSpec::LuGreObserverPid(p) => p.validate(),
            ControllerSpec::DitherPid(p) => p.validate(),
        }
    }

    /// The controller for sample period `sample_period` (s).
    pub fn build(&self, sample_period: f64) -> Result<AnyController> {
        self.validate()?;
        positive("sample_period", sample_period, "s")?;
        Ok(match self {
            ControllerSpec::Pid(p) => AnyController::Pid(Pid::new(*p, sample_period)),
            ControllerSpec::Ppr(p) => AnyController::Ppr(Ppr::new(*p, sample_period)),
            ControllerSpec::OpenLoop(v) => AnyController::OpenLoop(OpenLoop::new(v.clone())),
            ControllerSpec::VariablePpr(p) => {
                AnyController::VariablePpr(Ppr::variable(*p, sample_period))
            }
            ControllerSpec::Impulsive(p) => {
                AnyController::Impulsive(Impulsive::new(*p, sample_period))
            }
            ControllerSpec::AntiHuntPid(p) => {
                AnyController::AntiHuntPid(AntiHuntPid::new(*p, sample_period))
            }
            ControllerSpec::LuGreObserverPid(p) => {
                AnyController::LuGreObserverPid(LuGreObserverPid::new(*p, sample_period))
            }
            ControllerSpec::DitherPid(p) => {
                AnyController::DitherPid(DitherPid::new(*p, sample_period)?)
            }
        })
    }
}

/// Any of the controllers, for callers that pick one at run time (bindings, real rigs).
/// The simulator dispatches on it once and then runs the concrete type.
#[derive(Debug, Clone)]
pub enum AnyController {
    /// Discrete PID.
    Pid(Pid),
    /// PPR.
    Ppr(Ppr),
    /// Open loop.
    OpenLoop(OpenLoop),
    /// PPR with a growing pulse level.
    VariablePpr(VariablePpr),
    /// Impulsive control.
    Impulsive(Impulsive),
    /// PID against hunting.
    AntiHuntPid(AntiHuntPid),
    /// PID with LuGre friction feed-forward.
    LuGreObserverPid(LuGreObserverPid),
    /// PID plus dither.
    DitherPid(DitherPid),
}

/// What to do with the concrete controller inside an [`AnyController`]: the closed loop
/// ([`crate::simulation`]) runs its loop on it.
pub trait WithController {
    /// What comes back.
    type Output;
    /// Takes the controller, monomorphised.
    fn with<C: Controller>(self, controller: C) -> Self::Output;
}

impl AnyController {
    /// The one controller dispatch: hands the concrete controller to `then`, so that what
    /// `then` runs is monomorphised over it (one match per run, not per sample).
    pub fn with<W: WithController>(self, then: W) -> W::Output {
        match self {
            AnyController::Pid(c) => then.with(c),
            AnyController::Ppr(c) => then.with(c),
            AnyController::OpenLoop(c) => then.with(c),
            AnyController::VariablePpr(c) => then.with(c),
            AnyController::Impulsive(c) => then.with(c),
            AnyController::AntiHuntPid(c) => then.with(c),
            AnyController::LuGreObserverPid(c) => then.with(c),
            AnyController::DitherPid(c) => then.with(c),
        }
    }
}

impl Controller for AnyController {
    #[inline]
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        match self {
            AnyController::Pid(c) => c.step(reference, measured),
            AnyController::Ppr(c) => c.step(reference, measured),
            AnyController::OpenLoop(c) => c.step(reference, measured),
            AnyController::VariablePpr(c) => c.step(reference, measured),
            AnyController::Impulsive(c) => c.step(reference, measured),
            AnyController::AntiHuntPid(c) => c.step(reference, measured),
            AnyController::LuGreObserverPid(c) => c.step(reference, measured),
            AnyController::DitherPid(c) => c.step(reference, measured),
        }
    }

    fn region(&self) -> i8 {
        match self {
            AnyController::Pid(c) => c.region(),
            AnyController::Ppr(c) => c.region(),
            AnyController::OpenLoop(c) => c.region(),
            AnyController::VariablePpr(c) => c.region(),
            AnyController::Impulsive(c) => c.region(),
            AnyController::AntiHuntPid(c) => c.region(),
            AnyController::LuGreObserverPid(c) => c.region(),
            AnyController::DitherPid(c) => c.region(),
        }
    }

    fn reset(&mut self) {
        match self {
            AnyController::Pid(c) => c.reset(),
            AnyController::Ppr(c) => c.reset(),
            AnyController::OpenLoop(c) => c.reset(),
            AnyController::VariablePpr(c) => c.reset(),
            AnyController::Impulsive(c) => c.reset(),
            AnyController::AntiHuntPid(c) => c.reset(),
            AnyController::LuGreObserverPid(c) => c.reset(),
            AnyController::DitherPid(c) => c.reset(),
        }
    }
}

/// Relative slack of the region thresholds: a quantised error that equals `E_I` or `E_II`
/// up to floating-point round-off (0.1 - 0.097 is 0.0030000000000000027) counts as equal.
pub(crate) const THRESHOLD_SLACK: f64 = 1e-9;

/// `x > limit`, with `x` within round-off of `limit` counting as equal.
#[inline(always)]
pub(crate) fn exceeds(x: f64, limit: f64) -> bool {
    x > limit * (1.0 + THRESHOLD_SLACK)
}

/// `sign(x)` with `sign(0) = 0`.
#[inline(always)]
pub(crate) fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The first-difference velocity estimate of Eq. (6), mm/s; the first sample reads 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityEstimator {
    sample_rate: f64,
    previous: Option<f64>,
}

impl VelocityEstimator {
    /// An estimator for sample period `sample_period` (s).
    pub fn new(sample_period: f64) -> Self {
        VelocityEstimator {
            sample_rate: 1.0 / sample_period,
            previous: None,
        }
    }

    /// `(y(k) - y(k-1)) / T` for the new measurement `y(k)` (mm).
    #[inline(always)]
    pub fn update(&mut self, measured: f64) -> f64 {
        let v = match self.previous {
            Some(p) => (measured - p) * self.sample_rate,
            None => 0.0,
        };
        self.previous = Some(measured);
        v
    }

    /// Forget the previous measurement.
    pub fn reset(&mut self) {
        self.previous = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_slack_absorbs_round_off_only() {
        let e = 0.1 - 0.097;
        assert!(e > 0.003);
        assert!(!exceeds(e, 0.003));
        assert!(exceeds(0.003001, 0.003));
    }

    #[test]
    fn velocity_is_the_first_difference() {
        let mut v = VelocityEstimator::new(4e-3);
        assert_eq!(v.update(1.0), 0.0);
        assert!((v.update(1.001) - 0.25).abs() < 1e-9);
        v.reset();
        assert_eq!(v.update(5.0), 0.0);
    }
}
