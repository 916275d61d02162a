//! The adaptive stepper (`stepper = "adaptive"`): RODAS3 with error-controlled step lengths,
//! for the bristle models (LuGre, elasto-plastic, no friction; uniform or modulated by a
//! position variation or dwell stiction).
//!
//! Each step is the third-order L-stable Rosenbrock step of [`crate::stepping::rodas3`]
//! (on the block-elimination solve of ROS2), whose embedded estimate is the difference to
//! the second-order solution (`O(h^3)`). RODAS3 needs the exact Jacobian for its order, and
//! the sparse Jacobian leaves out the derivatives in `theta` of a contact that varies with
//! position: there ([`BristleFriction::jacobian_is_exact`] false) the step is ROS2's, a
//! W-method (second order with any Jacobian), whose estimate is the difference to the
//! first-order solution (`O(h^2)`; measured on the six paper steps with a 20 % variation:
//! RODAS3 1.7 nm from the fixed 1 us step at the default tolerance, ROS2 below 1 nm). The
//! estimate is measured in the max norm `err = max_j |e_j| / s_j`
//! with the scales (`tol` the step tolerance, mm, `G_r` the screw ratio, mm/rad):
//! * angle `theta` and bristle deflection `z`: `tol / G_r` rad (absolute: a position error is
//!   what the sensor sees, at any position);
//! * speed `omega`: `tol / G_r / SPEED_TIME` rad/s, plus `tol * RELATIVE_PER_MM |omega|`;
//! * current `i`: `tol / G_r / CURRENT_TIME` A, plus `tol * RELATIVE_PER_MM |i|`.
//!
//! A step with `err <= 1` is accepted, and the next is `h * clamp(SAFETY err^(-1/p), 1/5, 5)` (`p` = 3, 2 for ROS2),
//! at most the longest step `h_max` ([`MAX_SUBSTEP`], at most the sample period); a rejected
//! step is retried `h * clamp(SAFETY err^(-1/p), 1/5, 1)` long, down to [`MIN_STEP`], where it
//! is accepted whatever its error (a non-finite step is accepted too and ends the sample: the
//! sample's check stops the run). Steps get short by this control alone where the dynamics is
//! fast: breakaways, reversals, zero crossings of `z`, the current's response to a voltage
//! jump.
//!
//! Why RODAS3 and not ROS2 (the fixed step's method, this stepper's first version): on the
//! six paper steps ROS2 needed 18 000-31 000 steps at the tolerance meeting the accuracy bar
//! (1e-8 mm, worst 0.075 nm), RODAS3 3 400-4 300 at [`DEFAULT_STEP_TOLERANCE`] (worst 0.017
//! nm), each step costing about 1.5 ROS2 steps (three evaluations and four solves against
//! two and two): W1 went from 1.73 to 0.62 ms (`benches/compare.py`, BENCHMARKS.md). The
//! A-stable ROS3P (Lang and Verwer 2001) was tried too: it is not L-stable, and the stuck
//! contact's stiff damped mode rang at long steps (a 3 nm error whatever the tolerance).
//!
//! Sample instants are hit exactly: a step that would pass the end of the sample is
//! shortened to land on it (or, if it would leave less than one proposed step, the rest is
//! taken in two equal steps), and the proposal carried into the next sample is then not
//! shorter than the one before the shortening. The carried proposal is part of the state: the
//! step sequence depends only on the inputs, so runs are bit-identical in `simulate`, `Axis`
//! and sweeps at any thread count.
//!
//! Never-hang: every attempt (accepted or rejected) counts against the run's work budget
//! (the refinement budget of the fixed step at the same `substep`:
//! `simulation::refinement_budget`, at least 32 times the fixed step's own steps); the
//! cancel flag is asked after every [`SUBSTEP_CHUNK`] attempts.

use crate::dynamics::{ANGLE, BRISTLE, CURRENT, Motor, SPEED, State};
use crate::error::Result;
use crate::friction::BristleFriction;
use crate::simulation::{Cancel, HoldStop, MAX_SUBSTEP, SimulationConfig};
use crate::stepping::rodas3::rodas3_step;
use crate::stepping::ros2_step;
use crate::stepping::{Observation, PlantStepper, SUBSTEP_CHUNK, bristle_observation, finite};

/// The default step tolerance, mm (see the module documentation): meets issue 12's accuracy
/// bar (0.2 nm, identical readings) on the six paper steps.
pub const DEFAULT_STEP_TOLERANCE: f64 = 2e-9;

/// Smallest and largest step tolerance accepted, mm.
pub const STEP_TOLERANCE_RANGE: (f64, f64) = (1e-12, 1e-3);

/// Shortest step, s: a step this short is accepted whatever its error.
pub const MIN_STEP: f64 = 1e-9;

/// Safety factor of the step-size controller.
const SAFETY: f64 = 0.9;
/// Most growth and shrinkage of the step per step.
const GROWTH: f64 = 5.0;
const SHRINK: f64 = 0.2;

/// The time (s) over which a speed error counts as a position error.
pub const SPEED_TIME: f64 = 1e-3;
/// The time (s) over which a current error counts as a position error, through the torque
/// (`K_T / J` is about 1e2 rad/(s^2 A) on the paper's table).
pub const CURRENT_TIME: f64 = 1e-3;
/// The relative part of the speed and current scales, per mm of tolerance.
pub const RELATIVE_PER_MM: f64 = 1e2;

/// Checks a step tolerance (mm) against [`STEP_TOLERANCE_RANGE`].
pub fn check_tolerance(tolerance: f64) -> Result<()> {
    crate::error::within(
        "step_tolerance",
        tolerance,
        STEP_TOLERANCE_RANGE.0,
        STEP_TOLERANCE_RANGE.1,
        "mm (the local error allowed per step of stepper=\"adaptive\")",
    )
}

/// The error scales of one step (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Scales {
    /// `1 / s_j` of the absolute parts, `[i, theta, omega, z]`.
    inverse_absolute: [f64; 4],
    /// The relative part of the speed and current scales.
    relative: f64,
}

impl Scales {
    fn new(tolerance: f64, screw_ratio: f64) -> Self {
        let angle = tolerance / screw_ratio;
        Scales {
            inverse_absolute: [
                CURRENT_TIME / angle,
                1.0 / angle,
                SPEED_TIME / angle,
                1.0 / angle,
            ],
            relative: tolerance * RELATIVE_PER_MM,
        }
    }

    /// `max_j |e_j| / s_j` of the estimate `e` of the step from `x` to `next`.
    #[inline(always)]
    fn error(&self, x: &State, next: &State, e: &State) -> f64 {
        let w = &self.inverse_absolute;
        let scaled = |j: usize| {
            let s = 1.0 + self.relative * w[j] * x[j].abs().max(next[j].abs());
            e[j].abs() * w[j] / s
        };
        scaled(CURRENT)
            .max(e[ANGLE].abs() * w[ANGLE])
            .max(scaled(SPEED))
            .max(e[BRISTLE].abs() * w[BRISTLE])
    }
}

/// The adaptive stepper for a bristle friction model `F` (see the module documentation).
#[derive(Debug, Clone)]
pub struct AdaptiveStepper<F: BristleFriction> {
    motor: Motor,
    friction: F,
    x: State,
    scales: Scales,
    /// The longest step, s.
    longest: f64,
    /// The step proposed for the next attempt, s (carried across samples).
    proposal: f64,
    /// Seconds of one sub-step of the loop's count (`advance(u, n)` advances `n` of them).
    substep: f64,
    steps: u64,
    rejected: u64,
    /// RODAS3 (the friction's Jacobian is exact), else ROS2 (a W-method: second order with
    /// the sparse Jacobian of a contact that varies with position).
    third_order: bool,
}

impl<F: BristleFriction> AdaptiveStepper<F> {
    /// A stepper at rest with step tolerance `tolerance` (mm, checked by [`check_tolerance`]),
    /// screw ratio `screw_ratio` (mm/rad), longest step `longest` (s), for a loop that counts
    /// time in sub-steps of `substep` s (the longest step is usually one).
    pub fn new(
        motor: Motor,
        friction: F,
        tolerance: f64,
        screw_ratio: f64,
        longest: f64,
        substep: f64,
    ) -> Self {
        AdaptiveStepper {
            motor,
            third_order: friction.jacobian_is_exact(),
            friction,
            x: State::zeros(),
            scales: Scales::new(tolerance, screw_ratio),
            longest,
            // the first step starts short: the voltage steps at t = 0
            proposal: (longest * 1e-2).max(MIN_STEP),
            substep,
            steps: 0,
            rejected: 0,
        }
    }

    /// The stepper of a run of `config` (checked): its `step_tolerance`, steps up to
    /// [`MAX_SUBSTEP`] (at most the sample period), time counted in the run's sub-steps.
    pub fn for_run(motor: Motor, friction: F, config: &SimulationConfig, screw_ratio: f64) -> Self {
        let longest = MAX_SUBSTEP.min(1.0 / config.sample_rate);
        let (_, substep) = config.substeps();
        Self::new(
            motor,
            friction,
            config.step_tolerance,
            screw_ratio,
            longest,
            substep,
        )
    }

    /// The state vector `[i, theta, omega, z]`.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// The friction model with its discrete state.
    pub fn friction(&self) -> &F {
        &self.friction
    }

    /// Steps accepted so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Steps rejected (and retried shorter) so far.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// The step the next attempt will try, s.
    pub fn proposal(&self) -> f64 {
        self.proposal
    }

    /// `err^(1/p)`, `p` the order of the estimate (3 for RODAS3, 2 for ROS2).
    #[inline(always)]
    fn root(&self, err: f64) -> f64 {
        if self.third_order {
            err.cbrt()
        } else {
            err.sqrt()
        }
    }

    /// Advances `span` s under voltage `u`, ending exactly at `span`; after every
    /// [`SUBSTEP_CHUNK`] attempts it checks the attempts so far against `budget` and asks
    /// `cancel`. On a stop, `done` counts the whole sub-steps of `self.substep` advanced.
    #[inline]
    fn integrate(
        &mut self,
        u: f64,
        span: f64,
        budget: u64,
        cancel: Option<&dyn Cancel>,
    ) -> std::result::Result<(), HoldStop> {
        let mut x = self.x;
        let mut h = self.proposal;
        let mut t = 0.0;
        let (mut steps, mut rejected) = (0u64, 0u64);
        let stop = loop {
            let remaining = span - t;
            // land on the sample: the rest in one step, or in two equal ones
            let (step, last) = if h >= remaining {
                (remaining, true)
            } else if 2.0 * h > remaining {
                (0.5 * remaining, false)
            } else {
                (h, false)
            };
            let (next, estimate) = if self.third_order {
                rodas3_step(&self.motor, &self.friction, &x, u, step)
            } else {
                ros2_step(&self.motor, &self.friction, &x, u, step)
            };
            let err = self.scales.error(&x, &next, &estimate);
            if err <= 1.0 || step <= MIN_STEP || !finite(&next) {
                x = next;
                self.friction.after_substep(x[SPEED], step);
                steps += 1;
                // err^(-1/order) with err = 0 the largest growth; NaN (a non-finite step) too
                let factor = if err > 0.0 {
                    (SAFETY / self.root(err)).clamp(SHRINK, GROWTH)
                } else {
                    GROWTH
                };
                let grown = (step * factor).min(self.longest);
                h = if step < h { grown.max(h) } else { grown };
                if last || !finite(&x) {
                    break None;
                }
                t += step;
            } else {
                rejected += 1;
                h = (step * (SAFETY / self.root(err)).clamp(SHRINK, 1.0)).max(MIN_STEP);
            }
            if (steps + rejected).is_multiple_of(SUBSTEP_CHUNK as u64) {
                let work = self.steps + self.rejected + steps + rejected;
                if work > budget {
                    break Some(HoldStop::OutOfBudget {
                        done: (t / self.substep) as usize,
                    });
                }
                if cancel.is_some_and(|c| c.cancelled()) {
                    break Some(HoldStop::Cancelled);
                }
            }
        };
        self.x = x;
        self.proposal = h;
        self.steps += steps;
        self.rejected += rejected;
        stop.map_or(Ok(()), Err)
    }
}

impl<F: BristleFriction> PlantStepper for AdaptiveStepper<F> {
    /// Advances `n` sub-steps' time; the loop calls [`PlantStepper::hold`].
    fn advance(&mut self, u: f64, substeps: usize) {
        let _ = self.integrate(u, substeps as f64 * self.substep, u64::MAX, None);
    }

    /// One sample of `substeps` sub-steps' time, with the budget on every attempt (accepted
    /// or rejected) and the cancel flag asked every [`SUBSTEP_CHUNK`] attempts.
    fn hold(
        &mut self,
        u: f64,
        substeps: usize,
        budget: u64,
        cancel: &dyn Cancel,
    ) -> std::result::Result<(), HoldStop> {
        self.integrate(u, substeps as f64 * self.substep, budget, Some(cancel))
    }

    fn observe(&self, u: f64) -> Observation {
        bristle_observation(&self.motor, &self.friction, &self.x, u)
    }

    /// Rejected steps (each retried shorter).
    fn refinements(&self) -> u64 {
        self.rejected
    }

    fn steps(&self) -> u64 {
        self.steps
    }
}

#[cfg(test)]
mod tests;
