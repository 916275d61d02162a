//! The adaptive stepper of the GMS model (`stepper = "adaptive"` on [`Gms`] friction): the
//! frozen-mode step of [`GmsStepper`] with error-controlled lengths and located element
//! transitions.
//!
//! * **Method**: each attempt is one frozen step (`GmsStepper::frozen_step_with`), RODAS3's
//!   ([`crate::stepping::rodas3`], third order, its estimate the difference to the embedded
//!   second-order solution) with its exact Jacobian, controlled as the bristle models'
//!   RODAS3 steps are (the step tolerance, `p = 3`):
//!   * with every element stuck the contact is a piecewise-linear spring and damper (a
//!     position field or dwell changes only the levels, not the springs): the presliding
//!     motion of a contact that never breaks away (`GMS.paper()` under PPR) is smooth, and a
//!     third-order step follows it in far fewer steps than ROS2 (W1: 28 052 against 148 388);
//!     without a ripple, while every element's force is below its guard, the motion is
//!     instead advanced exactly to the sample's end or to the first guard
//!     (`super::stuck_exact`: no error to control, the sides of the springs and of `D`
//!     switched where they change; not where its detection grid would cost more than
//!     RODAS3's longest steps; W1 of `GMS.paper()` 14 766 steps -> 2 684, of which 580 exact
//!     advances), a lagging sensor's output with it, a lagging amplifier once its output has
//!     settled on the command (`stuck_exact/chained.rs`), and RODAS3's steps resume from a
//!     guard until one is accepted;
//!   * with elements slipping, the slipping forces are in the ODE state (`super::slipping`:
//!     their sum and the decay of their initial forces; the chain's lags and a position
//!     field included) (W1 of `gms_keeps_table1`: 1 582 slipping steps against ROS2's
//!     14 313).
//!
//!   A RODAS3 attempt whose end would make a transition is redone at once as ROS2's (second
//!   order, the slipping forces relaxed exactly for the frozen level outside the state, at
//!   [`ROS2_TOLERANCE_FACTOR`](crate::stepping::adaptive::ROS2_TOLERANCE_FACTOR) times the
//!   tolerance, as the bristle models' ROS2 steps; not counted as a rejection: at most one
//!   redo per attempt), so transitions are located on ROS2's steps: the linear interpolation
//!   of an event over a long third-order step misplaces a breakaway whose threshold falls
//!   with the speed. The tail of a transition (below) is held to the RODAS3 steps' scales,
//!   not ROS2's five times wider ones. One proposal is carried across both methods. Measured
//!   on the six paper steps (`replay_tests.rs`; BENCHMARKS.md, issue 23): within 0.011 nm of
//!   the replay at 1e-11 mm on `GMS.paper()`, 0.051 nm on `gms_keeps_table1`, the same
//!   sensor readings.
//! * **Error** of a ROS2 step (a located transition): its embedded estimate of
//!   `[i, theta, omega, z]` plus the motor's response to the slipping elements' first-order mean force (their relaxation
//!   `F_i -> alpha_i s(v)` at the start speed instead of the predicted mid-step speed, the
//!   difference between the second- and a first-order solution, as ROS2's estimate is); the
//!   slipping forces' own difference at the end counts as a torque error
//!   (`Scales::inverse_torque`: the speed error it makes over `SPEED_TIME`). A RODAS3 step's
//!   error is its embedded estimate, with the slipping forces' estimate counted as the
//!   deflection it leaves in the contact's springs once the element sticks (`dF / K_s` on the
//!   angle's scale, the smaller side's `K_s`; the larger weight of the two on Table 1's
//!   table by 28x: with the torque weight alone, open-loop pulses did not converge with the
//!   tolerance). Norm, scales, controller, landing on the sample instants, carried proposal
//!   and step range are those of [`crate::stepping::adaptive`] (its module documentation).
//! * **Transitions**: an attempt whose end would switch an element's mode (a slipping
//!   element's direction lost: `s omega <= 0`; a stuck one loaded along the motion to its
//!   threshold `alpha_i m_i |s(omega)|`) locates the switch by linear interpolation of its
//!   event function over the attempt (the speed; `s F_i - alpha_i m_i |s(omega)|` and the
//!   speed): the fraction `f` of the step before it. A stuck element whose event function
//!   is below 0 at both ends (or whose motion reversed by the end) is also checked at one
//!   interior instant (`AdaptiveGmsStepper::inside`: the speed's zero or the midpoint, the
//!   angle by cubic Hermite interpolation), so that a breakaway the ends do not show is
//!   located the same way (on `GMS.paper()`'s +0.1 mm step one such breakaway, missed, left
//!   0.28 nm). The part of the step after the switch, taken in the old mode, is the tail,
//!   whose state increment is about `(1 - f)` times the step's: if that is within the scales
//!   (`max_j (1 - f) |x'_j - x_j| / s_j <= 1`) the step is accepted and the switch taken at
//!   its end (`GmsStepper::transitions`: a breakaway's force clamped to its threshold at the
//!   interpolated crossing and relaxed over the tail). Otherwise the attempt is rejected and
//!   retried ending half the allowed tail past the predicted crossing (a secant step on the
//!   event; a retry that ends before the crossing is accepted as an ordinary step). The
//!   transitions are so placed to the step tolerance. After one, the proposal in use before
//!   the location resumes.
//!
//! Never-hang and determinism as [`crate::stepping::adaptive`]: every attempt (accepted,
//! rejected on its error or to locate a transition) counts against the run's work budget,
//! the cancel flag is asked every `SUBSTEP_CHUNK` attempts, steps are at least `MIN_STEP`
//! (accepted whatever their error or tail), and the step sequence depends only on the
//! inputs. No allocation; the element state is [`GmsStepper`]'s fixed-size arrays.

// the element state is parallel fixed-size arrays, indexed together
#![allow(clippy::needless_range_loop)]

use super::stuck_exact::Exact;
use super::{FrozenStep, GmsStepper};
use crate::config::SimulationConfig;
use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED};
use crate::friction::{Gms, LocalContact, Modulation, Uniform};
use crate::stepping::adaptive::{Control, MIN_STEP, adaptive_plant_stepper_methods, landing};
use crate::stepping::chain::Chain;
use crate::stepping::{Cancel, HoldStop};
use crate::stepping::{Observation, PlantStepper, finite};

/// The adaptive GMS stepper (see the module documentation), its contact given by `M`
/// ([`Uniform`]: the nominal levels everywhere); starts at rest, every element stuck and
/// unloaded.
#[derive(Debug, Clone)]
pub struct AdaptiveGmsStepper<M: Modulation = Uniform> {
    contact: GmsStepper<M>,
    /// The control of the run: proposal, counts, and the scales and order (ROS2) of the steps
    /// with an element slipping.
    control: Control,
    /// The scales and order (RODAS3) of the third-order steps; only its scales and proposal
    /// rule are used.
    third_order: Control,
    /// `1 / s_T`, 1/(N m) (`Scales::inverse_torque` of `crate::stepping::adaptive`): the
    /// weight of a ROS2 step's slipping-force error.
    inverse_torque: f64,
    /// The weight of a RODAS3 step's slipping-force error, 1/(N m): the larger of
    /// `inverse_torque` (of the RODAS3 scales) and `1 / (s_theta K_s)`, the deflection of the
    /// contact's springs (the smaller side's `K_s`) that the error leaves once the element
    /// sticks, on the angle's scale.
    inverse_anchor: f64,
    /// The exact advance while every element is stuck and below its guard
    /// (`super::stuck_exact`), with the chain's lags where they lag (the amplifier's once it
    /// has settled); `None` where it does not apply.
    exact: Option<Exact>,
}

impl AdaptiveGmsStepper {
    /// A stepper at rest with step tolerance `tolerance` (mm), screw ratio `screw_ratio`
    /// (mm/rad), longest step `longest` (s), for a loop counting sub-steps of `substep` s,
    /// on the uniform contact (the model's `variation` and `dwell` are not applied:
    /// [`AdaptiveGmsStepper::for_run_with`]); `model` assumed validated.
    pub fn new(
        motor: Motor,
        model: Gms,
        tolerance: f64,
        screw_ratio: f64,
        longest: f64,
        substep: f64,
    ) -> Self {
        Self::with_control(
            motor,
            model,
            Uniform,
            Control::new(tolerance, screw_ratio, longest, substep, false),
            Control::new(tolerance, screw_ratio, longest, substep, true),
        )
    }

    /// The stepper of a run of `config` (checked) on the uniform contact, as
    /// [`crate::stepping::adaptive::AdaptiveStepper::for_run`].
    pub fn for_run(motor: Motor, model: Gms, config: &SimulationConfig, screw_ratio: f64) -> Self {
        Self::for_run_with(motor, model, Uniform, config, screw_ratio)
    }
}

impl<M: Modulation> AdaptiveGmsStepper<M> {
    /// The stepper of a run of `config` (checked), its contact given by `modulation`
    /// ([`Gms::modulation`] for the model's own variation and dwell).
    pub fn for_run_with(
        motor: Motor,
        model: Gms,
        modulation: M,
        config: &SimulationConfig,
        screw_ratio: f64,
    ) -> Self {
        Self::with_control(
            motor,
            model,
            modulation,
            Control::for_run(config, screw_ratio, false),
            Control::for_run(config, screw_ratio, true),
        )
    }

    fn with_control(
        motor: Motor,
        model: Gms,
        modulation: M,
        control: Control,
        third_order: Control,
    ) -> Self {
        let stiffness = model.stiffness_forward.min(model.stiffness_backward);
        let contact = GmsStepper::with_modulation(motor, model, modulation, control.longest);
        AdaptiveGmsStepper {
            exact: Exact::new(&contact, control.longest),
            contact,
            inverse_torque: control.scales.inverse_torque(motor.inverse_inertia),
            inverse_anchor: third_order
                .scales
                .inverse_torque(motor.inverse_inertia)
                .max(third_order.scales.inverse_angle() / stiffness),
            control,
            third_order,
        }
    }

    /// This stepper with the measurement and actuation chain `chain` (its lags on the
    /// chained state, [`crate::stepping::chain`]), at rest.
    pub fn with_chain(mut self, chain: Chain) -> Self {
        self.contact.chain_state = chain.at_rest(self.contact.x[ANGLE]);
        self.contact.chain = chain;
        if chain.is_active() {
            self.exact = Exact::new(&self.contact, self.control.longest);
        }
        self
    }

    /// This stepper without the exact all-stuck advance: RODAS3 steps throughout.
    #[cfg(test)]
    pub(crate) fn without_exact(mut self) -> Self {
        self.exact = None;
        self
    }

    /// The exact all-stuck advances so far (`super::stuck_exact`): `(advances, stops,
    /// switches)`, the advances made, those that stopped at a guard (or at the switch cap)
    /// and the side switches inside them; `None` where they do not apply.
    pub fn exact_counts(&self) -> Option<(u64, u64, u64)> {
        self.exact.as_ref().map(Exact::counts)
    }

    /// The contact: state, element forces and modes ([`GmsStepper::state`],
    /// [`GmsStepper::forces`], [`GmsStepper::stuck`]).
    pub fn contact(&self) -> &GmsStepper<M> {
        &self.contact
    }

    /// The contact, to set a state in tests.
    #[cfg(test)]
    pub(crate) fn contact_mut(&mut self) -> &mut GmsStepper<M> {
        &mut self.contact
    }

    /// The step the next attempt will try, s (the steps accepted and the attempts rejected,
    /// on their error or to locate a transition, are [`PlantStepper::steps`] and
    /// [`PlantStepper::refinements`]).
    pub fn proposal(&self) -> f64 {
        self.control.proposal
    }

    /// The fraction of `step`'s length before the earliest element transition its end
    /// would make, by linear interpolation of the event functions; `None` if its end makes
    /// none. Mirrors the conditions of [`GmsStepper::transitions`]. Also the contact at the
    /// step's end without the dwell ([`Modulation::at_position`]), if it was evaluated: the
    /// state's once the step is committed.
    #[inline(always)]
    fn crossing(&self, step: &FrozenStep, h: f64) -> (Option<f64>, Option<LocalContact>) {
        let c = &self.contact;
        let m = c.model;
        let (omega0, omega1) = (c.x[SPEED], step.next[SPEED]);
        // the local levels at the step's start and end (the start's are the contact's)
        let mut at_end = None;
        // where the speed passes 0 (linear), for a motion that ends in direction -s
        let speed_zero = || {
            if omega0 != omega1 {
                (omega0 / (omega0 - omega1)).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let mut earliest: Option<f64> = None;
        let (mut start, mut end) = (None, None);
        for i in 0..c.n {
            // a breakaway of a stuck element inside the step, where its end shows none
            let interior = || self.inside(i, step, h, omega0, omega1);
            let event = 'event: {
                if c.slip[i] != 0.0 {
                    break 'event if c.slip[i] * omega1 > 0.0 {
                        None
                    } else {
                        Some(speed_zero())
                    };
                }
                let f = step.forces[i];
                let s = if f >= 0.0 { 1.0 } else { -1.0 };
                if s * omega1 <= 0.0 {
                    // loaded against the motion at the end: inside only if it reversed
                    break 'event if omega0 * omega1 < 0.0 {
                        interior()
                    } else {
                        None
                    };
                }
                let scale = c.alpha[i] * c.multiplier[i];
                // below the threshold at the lowest Coulomb level at the end, below it at
                // every speed and position there (inside the step it may not be)
                if s * f < scale * c.lowest_coulomb_side(s) {
                    break 'event interior();
                }
                let level = end
                    .get_or_insert_with(|| {
                        let e = c.modulation.at_position(&c.nominal, step.next[ANGLE]);
                        at_end = Some(e);
                        m.stribeck_pair_with(&c.modulation.with_dwell(&e).levels, omega1)
                    })
                    .side(s);
                let g1 = s * f - scale * level;
                if g1 < 0.0 {
                    break 'event interior();
                }
                // the force reaches the threshold, and the motion runs along s
                let level = start
                    .get_or_insert_with(|| m.stribeck_pair_with(&c.start_levels(), omega0))
                    .side(s);
                let g0 = s * c.force[i] - scale * level;
                let loaded = if g0 < 0.0 { g0 / (g0 - g1) } else { 0.0 };
                let moving = if s * omega0 > 0.0 { 0.0 } else { speed_zero() };
                Some(loaded.max(moving))
            };
            if let Some(fraction) = event {
                earliest = Some(earliest.map_or(fraction, |e| e.min(fraction)));
            }
        }
        (earliest, at_end)
    }

    /// A breakaway of stuck element `i` inside the step that its end does not show (the
    /// event function below 0 at both ends, or the motion reversed by the end): the event
    /// function at one interior instant, the speed's zero if the speed changes sign (there
    /// the element's force peaks and the threshold is `alpha_i m_i T_s`, its highest), else
    /// the midpoint. The angle increment there is the cubic Hermite interpolant's (the
    /// step's end values and speeds), the speed the linear one, the levels the step's
    /// start's. If the element is loaded there to its threshold along the motion, the
    /// breakaway is placed by linear interpolation of the event function between the start
    /// and that instant: the fraction of the step before it.
    #[inline(always)]
    fn inside(&self, i: usize, step: &FrozenStep, h: f64, omega0: f64, omega1: f64) -> Option<f64> {
        let c = &self.contact;
        let s = if omega0 > 0.0 { 1.0 } else { -1.0 };
        if omega0 == 0.0 {
            return None;
        }
        let (tau, omega) = if s * omega1 <= 0.0 {
            (omega0 / (omega0 - omega1), 0.0)
        } else {
            (0.5, 0.5 * (omega0 + omega1))
        };
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let z = (t3 - 2.0 * t2 + tau) * h * omega0
            + (3.0 * t2 - 2.0 * t3) * step.next[BRISTLE]
            + (t3 - t2) * h * omega1;
        let force = c.spring_force(i, z);
        let scale = c.alpha[i] * c.multiplier[i];
        if s * force < scale * c.lowest_coulomb_side(s) {
            return None;
        }
        let levels = c.start_levels();
        let threshold = |omega: f64| scale * c.model.stribeck_pair_with(&levels, omega).side(s);
        let g = s * force - threshold(omega);
        if g < 0.0 {
            return None;
        }
        let g0 = s * c.force[i] - threshold(omega0);
        Some(if g0 < 0.0 { tau * g0 / (g0 - g) } else { 0.0 })
    }

    /// Advances `span` s under voltage `u`, ending exactly at `span`, with the budget and
    /// cancel checks of [`Control::checkpoint`].
    #[inline]
    fn integrate(
        &mut self,
        u: f64,
        span: f64,
        budget: u64,
        cancel: Option<&dyn Cancel>,
    ) -> std::result::Result<(), HoldStop> {
        let mut h = self.control.proposal;
        // the proposal before a transition's location began
        let mut resume = None;
        let mut t = 0.0;
        let (mut steps, mut rejected) = (0u64, 0u64);
        // an exact advance stopped at a guard: RODAS3 steps until one is accepted
        let mut guarded = false;
        let stop = loop {
            if !guarded
                && resume.is_none()
                && self.contact.all_stuck()
                && let Some(exact) = self.exact.as_mut()
                && let Some(advance) = exact.advance(&self.contact, u, span - t)
            {
                let seconds = exact.seconds(advance.ticks);
                let forces = self
                    .contact
                    .with_stuck_forces(self.contact.force, advance.next[BRISTLE]);
                self.contact.commit(advance.next, forces);
                self.contact.chain_state = advance.chain;
                self.contact.after_step(seconds);
                steps += 1;
                if !advance.stopped {
                    break None;
                }
                guarded = true;
                t += seconds;
                if let Some(stop) = self.control.checkpoint(steps + rejected, t, budget, cancel) {
                    break Some(stop);
                }
                continue;
            }
            let (step, last) = if resume.is_some() {
                let remaining = span - t;
                (h.min(remaining), h >= remaining)
            } else {
                landing(h, span - t)
            };
            if !self.contact.all_stuck() {
                // every attempt from here needs the start's levels (the slipping forces'
                // targets and, on ROS2's redo, its first-order estimate)
                self.contact.contact_here();
            }
            let x = self.contact.x;
            // RODAS3 (every element stuck, or the slipping forces in the state); an attempt
            // whose end would make a transition is redone as ROS2's
            let mut third = true;
            let (attempt, control, err, fits, crossing, at_end) = loop {
                let (attempt, control, force_weight) = if third {
                    let a = self.contact.frozen_step_with::<true, true>(u, step);
                    (a, &self.third_order, self.inverse_anchor)
                } else {
                    let a = self.contact.frozen_step_with::<true, false>(u, step);
                    (a, &self.control, self.inverse_torque)
                };
                let scales = &control.scales;
                let err = scales
                    .error(&x, &attempt.next, &attempt.estimate)
                    .max(attempt.force_error * force_weight)
                    .max(self.contact.chain.error(
                        &attempt.chain_estimate,
                        step,
                        scales.inverse_current(),
                        scales.inverse_angle(),
                    ));
                let fits = err <= 1.0 || step <= MIN_STEP || !finite(&attempt.next);
                let (crossing, at_end) = if fits {
                    self.crossing(&attempt, step)
                } else {
                    (None, None)
                };
                if third && crossing.is_some() {
                    third = false;
                    continue;
                }
                break (attempt, control, err, fits, crossing, at_end);
            };
            let next = attempt.next;
            // the tail after the transition, in the error norm of the RODAS3 steps
            let tail = crossing.map(|f| {
                let increment = (next - x) * (1.0 - f);
                (f, self.third_order.scales.error(&x, &next, &increment))
            });
            match tail {
                _ if !fits => {
                    rejected += 1;
                    h = control.after_rejected(err, step);
                }
                Some((f, e)) if e > 1.0 && step > MIN_STEP && finite(&next) => {
                    rejected += 1;
                    resume = resume.or(Some(h));
                    h = (f * step + 0.5 * (1.0 - f) * step / e).max(MIN_STEP);
                }
                _ => {
                    let previous = self.contact.force;
                    self.contact.commit(next, attempt.forces);
                    self.contact.chain_state = attempt.chain;
                    self.contact.at_here = at_end;
                    steps += 1;
                    guarded = false;
                    h = control.after_accepted(err, step, h);
                    if crossing.is_some() {
                        self.contact.transitions(&previous, step);
                        h = resume.take().map_or(h, |r| r.max(h));
                    }
                    self.contact.after_step(step);
                    if last || !finite(&self.contact.x) {
                        break None;
                    }
                    t += step;
                }
            }
            if let Some(stop) = self.control.checkpoint(steps + rejected, t, budget, cancel) {
                break Some(stop);
            }
        };
        self.control.record(h, steps, rejected);
        stop.map_or(Ok(()), Err)
    }
}

impl<M: Modulation> PlantStepper for AdaptiveGmsStepper<M> {
    adaptive_plant_stepper_methods!();

    fn observe(&self, u: f64) -> Observation {
        self.contact.observe(u)
    }

    fn sensed_position(&self) -> Option<f64> {
        self.contact.chain.sensed(&self.contact.chain_state)
    }
}

#[cfg(test)]
mod replay_tests;
#[cfg(test)]
mod tests;
