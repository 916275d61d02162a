//! The adaptive stepper (`stepper = "adaptive"`): RODAS3 with error-controlled step lengths,
//! for the bristle models (LuGre, elasto-plastic, no friction; uniform or modulated by a
//! position variation or dwell stiction). GMS friction has its own adaptive stepper on the
//! same control ([`crate::stepping::gms::adaptive`]; the shared part is `control.rs`).
//!
//! Each step is the third-order L-stable Rosenbrock step of [`crate::stepping::rodas3`]
//! (on the block-elimination solve of ROS2), whose embedded estimate is the difference to
//! the second-order solution (`O(h^3)`). RODAS3 needs the exact Jacobian for its order, and
//! the sparse Jacobian leaves out the derivatives in `theta` of a contact that varies with
//! position: there ([`BristleFriction::jacobian_is_exact`] false) the step is ROS2's, a
//! W-method (second order with any Jacobian), whose estimate is the difference to the
//! first-order solution (`O(h^2)`; measured on the six paper steps with a 20 % variation:
//! RODAS3 1.7 nm from the fixed 1 us step at the default tolerance, ROS2 below 1 nm), at
//! [`ROS2_TOLERANCE_FACTOR`] times the tolerance. The estimate is measured in the max norm
//! `err = max_j |e_j| / s_j` with the scales (`tol` the step tolerance, mm, `G_r` the screw
//! ratio, mm/rad):
//! * angle `theta` and bristle deflection `z`: `tol / G_r` rad (absolute: a position error is
//!   what the sensor sees, at any position);
//! * speed `omega`: `tol / G_r / SPEED_TIME` rad/s, plus `tol * RELATIVE_PER_MM |omega|`;
//! * current `i`: `tol / G_r / CURRENT_TIME` A, plus `tol * RELATIVE_PER_MM |i|`.
//!
//! A step with `err <= 1` is accepted, and the next is `h * clamp(SAFETY err^(-1/p), 1/5, 5)` (`p` = 3, 2 for ROS2),
//! at most the longest step `h_max` ([`MAX_SUBSTEP`](crate::config::MAX_SUBSTEP), at most the sample period); a rejected
//! step is retried `h * clamp(SAFETY err^(-1/p), 1/5, 1)` long, down to [`MIN_STEP`], where it
//! is accepted whatever its error (a non-finite step is accepted too and ends the sample: the
//! sample's check stops the run). Steps get short by this control alone where the dynamics is
//! fast: breakaways, reversals, zero crossings of `z`, the current's response to a voltage
//! jump.
//!
//! Why RODAS3 and not ROS2 (the fixed step's method): on the six paper steps ROS2 needs
//! 18 000-31 000 steps at the tolerance meeting the accuracy bar (1e-8 mm, worst 0.075 nm),
//! RODAS3 3 400-4 300 at [`DEFAULT_STEP_TOLERANCE`](crate::config::DEFAULT_STEP_TOLERANCE)
//! (worst 0.017 nm), each step costing about 1.5 ROS2 steps (three evaluations and four
//! solves against two and two); the times are in BENCHMARKS.md (`benches/compare.py`). Why
//! not the A-stable ROS3P (Lang and Verwer 2001): it is not L-stable, and the stuck contact's
//! stiff damped mode rings at long steps (a 3 nm error whatever the tolerance).
//!
//! Sample instants are hit exactly: a step that would pass the end of the sample is
//! shortened to land on it (or, if it would leave less than one proposed step, the rest is
//! taken in two equal steps), and the proposal carried into the next sample is then not
//! shorter than the one before the shortening. The carried proposal is part of the state: the
//! step sequence depends only on the inputs, so runs are bit-identical in `simulate`, `Axis`
//! and sweeps at any thread count. Sweeps on uniform LuGre take the attempts of 8 trials at
//! once on SIMD lanes ([`crate::stepping::lanes::AdaptiveLuGreLanes`], `batch/adaptive.rs`),
//! each lane with its own steps and control: the same bits.
//!
//! Never-hang: every attempt (accepted or rejected) counts against the run's work budget
//! (the refinement budget of the fixed step at the same `substep`:
//! [`crate::divergence::refinement_budget`], at least 32 times the fixed step's own steps); the
//! cancel flag is asked after every [`SUBSTEP_CHUNK`](crate::config::SUBSTEP_CHUNK) attempts.

use crate::config::SimulationConfig;
use crate::dynamics::{Motor, SPEED, State};
use crate::friction::BristleFriction;
use crate::stepping::chain::Chain;
use crate::stepping::rodas3::rodas3_step;
use crate::stepping::{
    Cancel, HoldStop, Observation, PlantStepper, bristle_observation, finite, ros2_step,
};
use nalgebra::SVector;

mod control;
pub(crate) use control::{
    Control, Scales, adaptive_plant_stepper_methods, landing, portable_cbrt_lanes,
};

/// The factor on the step tolerance of the ROS2 steps (a contact that varies with position,
/// and GMS): ROS2's estimate is the difference to its first-order companion, which
/// overstates the error of its second-order solution more than RODAS3's estimate does. At
/// 5x, both meet issue 12's bar on the six paper steps with about the same margin per
/// step count measured (ROS2 at 1e-8 mm: worst 0.075 nm; RODAS3 at 2e-9 mm: 0.017 nm): at
/// the default tolerance the ROS2 steps run at 1e-8 mm, the tolerance calibrated for them.
pub const ROS2_TOLERANCE_FACTOR: f64 = 5.0;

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

/// The adaptive stepper for a bristle friction model `F` (see the module documentation).
#[derive(Debug, Clone)]
pub struct AdaptiveStepper<F: BristleFriction> {
    motor: Motor,
    friction: F,
    x: State,
    /// The step control; its `third_order`: RODAS3 (the friction's Jacobian is exact), else
    /// ROS2 (a W-method: second order with the sparse Jacobian of a contact that varies with
    /// position).
    control: Control,
    /// The amplifier's and the sensor's lags ([`crate::stepping::chain`]); off by default.
    chain: Chain,
    /// The chain's states `[u_a, y_s]` (V, mm), stepped while the chain is on.
    chain_state: [f64; 2],
}

impl<F: BristleFriction> AdaptiveStepper<F> {
    /// A stepper at rest with step tolerance `tolerance` (mm, checked by
    /// [`check_tolerance`](crate::config::check_tolerance)), screw ratio `screw_ratio` (mm/rad),
    /// longest step `longest` (s), for a loop that counts time in sub-steps of `substep` s (the
    /// longest step is usually one).
    pub fn new(
        motor: Motor,
        friction: F,
        tolerance: f64,
        screw_ratio: f64,
        longest: f64,
        substep: f64,
    ) -> Self {
        let third_order = friction.jacobian_is_exact();
        AdaptiveStepper {
            motor,
            friction,
            x: State::zeros(),
            control: Control::new(tolerance, screw_ratio, longest, substep, third_order),
            chain: Chain::off(),
            chain_state: [0.0; 2],
        }
    }

    /// The stepper of a run of `config` (checked): its `step_tolerance`, steps up to
    /// [`MAX_SUBSTEP`](crate::config::MAX_SUBSTEP) (at most the sample period), time counted in the run's sub-steps.
    pub fn for_run(motor: Motor, friction: F, config: &SimulationConfig, screw_ratio: f64) -> Self {
        let third_order = friction.jacobian_is_exact();
        AdaptiveStepper {
            motor,
            friction,
            x: State::zeros(),
            control: Control::for_run(config, screw_ratio, third_order),
            chain: Chain::off(),
            chain_state: [0.0; 2],
        }
    }

    /// This stepper with the measurement and actuation chain `chain` (its lags on the
    /// chained state, [`crate::stepping::chain`]), at rest.
    pub fn with_chain(mut self, chain: Chain) -> Self {
        self.chain_state = chain.at_rest(self.x[crate::dynamics::ANGLE]);
        self.chain = chain;
        self
    }

    /// The chain's states `[u_a, y_s]` (V, mm; meaningful while its lag is on).
    pub fn chain_state(&self) -> [f64; 2] {
        self.chain_state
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
        self.control.steps
    }

    /// Steps rejected (and retried shorter) so far.
    pub fn rejected(&self) -> u64 {
        self.control.rejected
    }

    /// The step the next attempt will try, s.
    pub fn proposal(&self) -> f64 {
        self.control.proposal
    }

    /// Advances `span` s under voltage `u`, ending exactly at `span`; after every
    /// [`SUBSTEP_CHUNK`](crate::config::SUBSTEP_CHUNK) attempts it checks the attempts so far against `budget` and asks
    /// `cancel`. On a stop, `done` counts the whole sub-steps of `self.substep` advanced. With
    /// the chain on, the chained state is stepped ([`Chain::rodas3_step`], [`Chain::ros2_step`]).
    #[inline]
    fn integrate(
        &mut self,
        u: f64,
        span: f64,
        budget: u64,
        cancel: Option<&dyn Cancel>,
    ) -> std::result::Result<(), HoldStop> {
        if !self.chain.is_active() {
            let mut x = self.x;
            let stop = self.integrate_state(&mut x, span, budget, cancel, |s, x, h| {
                let (next, estimate) = if s.control.third_order {
                    rodas3_step(&s.motor, &s.friction, x, u, h)
                } else {
                    ros2_step(&s.motor, &s.friction, x, u, h)
                };
                (next, s.control.scales.error(x, &next, &estimate))
            });
            self.x = x;
            return stop;
        }
        let mut z = Chain::join(&self.x, &self.chain_state);
        let stop = self.integrate_state(&mut z, span, budget, cancel, |s, z, h| {
            let (next, estimate) = if s.control.third_order {
                s.chain.rodas3_step(&s.motor, &s.friction, z, u, h)
            } else {
                s.chain.ros2_step(&s.motor, &s.friction, z, u, h)
            };
            let (x, _) = Chain::split(z);
            let (x_next, _) = Chain::split(&next);
            let (x_estimate, chain_estimate) = Chain::split(&estimate);
            let scales = &s.control.scales;
            let err = scales.error(&x, &x_next, &x_estimate).max(s.chain.error(
                &chain_estimate,
                h,
                scales.inverse_current(),
                scales.inverse_angle(),
            ));
            (next, err)
        });
        (self.x, self.chain_state) = Chain::split(&z);
        stop
    }

    /// The step loop of [`Self::integrate`] on a state of `N` entries (the plant's four, or
    /// the chained six), `attempt` giving a step's solution and its error.
    #[inline(always)]
    fn integrate_state<const N: usize>(
        &mut self,
        state: &mut SVector<f64, N>,
        span: f64,
        budget: u64,
        cancel: Option<&dyn Cancel>,
        attempt: impl Fn(&Self, &SVector<f64, N>, f64) -> (SVector<f64, N>, f64),
    ) -> std::result::Result<(), HoldStop> {
        let mut x = *state;
        let mut h = self.control.proposal;
        let mut t = 0.0;
        let (mut steps, mut rejected) = (0u64, 0u64);
        let stop = loop {
            let (step, last) = landing(h, span - t);
            let (next, err) = attempt(self, &x, step);
            if err <= 1.0 || step <= MIN_STEP || !finite_entries(&next) {
                x = next;
                self.friction.after_substep(x[SPEED], step);
                steps += 1;
                h = self.control.after_accepted(err, step, h);
                if last || !finite_entries(&x) {
                    break None;
                }
                t += step;
            } else {
                rejected += 1;
                h = self.control.after_rejected(err, step);
            }
            if let Some(stop) = self.control.checkpoint(steps + rejected, t, budget, cancel) {
                break Some(stop);
            }
        };
        *state = x;
        self.control.record(h, steps, rejected);
        stop.map_or(Ok(()), Err)
    }
}

/// Whether the plant's four entries of `x` are finite (those of [`finite`]; the chain's
/// follow from them).
#[inline(always)]
fn finite_entries<const N: usize>(x: &SVector<f64, N>) -> bool {
    finite(&State::new(x[0], x[1], x[2], x[3]))
}

impl<F: BristleFriction> PlantStepper for AdaptiveStepper<F> {
    adaptive_plant_stepper_methods!();

    fn observe(&self, u: f64) -> Observation {
        let u = if self.chain.amplifier_lags() {
            self.chain_state[0]
        } else {
            u
        };
        bristle_observation(&self.motor, &self.friction, &self.x, u)
    }

    fn sensed_position(&self) -> Option<f64> {
        self.chain.sensor_lags().then_some(self.chain_state[1])
    }
}

#[cfg(test)]
pub(crate) mod tests;
