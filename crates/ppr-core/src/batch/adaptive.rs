//! The batched loop of the adaptive stepper: the trials of a sweep on uniform LuGre friction
//! stepped [`LANES`] at a time, each lane with its own step length, proposal, acceptance and
//! sample instants ([`simulate_adaptive_batch`]).
//!
//! Every attempt is one RODAS3 step of all lanes at once
//! ([`crate::stepping::lanes::AdaptiveLuGreLanes`], each lane the bits of the scalar step);
//! what follows it is each lane's own, in the scalar code of the adaptive stepper: accept or
//! reject, the next proposal (`Control::after_accepted`, `after_rejected`), the landing on
//! the sample instant (`landing`), the work budget and the cancel flag every
//! [`SUBSTEP_CHUNK`](crate::config::SUBSTEP_CHUNK) attempts of a sample (`checkpoint`). A
//! lane that lands on its sample instant runs its sampled side ([`SampledSide`]: sensor,
//! controller, zero-order hold, record) at once and goes on with the next interval; a lane
//! whose trial has ended takes the next trial of the batch. The lanes do not wait for each
//! other: a trial's steps, and so its bits, are those of its run alone
//! ([`crate::stepping::adaptive::AdaptiveStepper`] in the loop of [`crate::simulation`]),
//! whichever lane ran it and whatever ran beside it (tested).
//!
//! A trial that stops early (its run diverges or runs out of the work budget) leaves its
//! lane; its result is `None`, and the caller runs it alone, which reports the divergence.

// Lane loops index several per-lane arrays at once: an index reads clearest.
#![allow(clippy::needless_range_loop)]

use super::{LANES, Lane};
use crate::config::{DEFAULT_STEP_TOLERANCE, Stepper};
use crate::controller::AnyController;
use crate::divergence::refinement_budget;
use crate::dynamics::{Motor, State};
use crate::error::{Error, Result};
use crate::friction::{Friction, LuGre, PreparedLuGre};
use crate::plant::Plant;
use crate::sample_hold::SampledSide;
use crate::sensor::Sensor;
use crate::simulation::check_run;
use crate::stepping::adaptive::{Control, MIN_STEP, Scales, landing};
use crate::stepping::lanes::{AdaptiveLuGreLanes, attempt_dispatched};
use crate::stepping::{Cancel, HoldStop, bristle_observation};
use crate::trajectory::Trajectory;
use std::sync::atomic::AtomicBool;

/// Lanes of the batch.
const WIDTH: usize = LANES;

/// The step an empty lane computes (its results are ignored), s.
const IDLE_STEP: f64 = 1e-6;

/// A trial in a lane: its sampled side, its step control and where it is in its run.
struct Running<'a> {
    /// Its index in the batch.
    trial: usize,
    side: SampledSide<'a, AnyController>,
    control: Control,
    /// The interval being held, `[k T, (k+1) T)`, of `intervals`.
    k: usize,
    intervals: usize,
    /// The interval's length, s, and the time into it, s.
    span: f64,
    t: f64,
    /// The proposal, s, and the attempts of this interval, accepted and rejected.
    h: f64,
    steps: u64,
    rejected: u64,
    /// The run's work budget ([`refinement_budget`]).
    budget: u64,
}

/// What loading a trial into a lane gives.
enum Start<'a> {
    /// It runs: the trial, its plant, and the voltage held over its first interval.
    Running(Box<Running<'a>>, Motor, PreparedLuGre, f64),
    /// It has no interval to hold: its record.
    Done(Trajectory),
    /// It does not run here (an input fails its checks, or its first sample diverges).
    Alone,
}

/// Whether a lane's trial leaves it after an attempt: it goes on, it ended, or it must run
/// alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Leaves {
    No,
    Done,
    Alone,
}

/// Whether `lane` runs on the adaptive stepper with uniform LuGre friction, an inductive
/// motor and no lag of the amplifier or the sensor, the plant the lane kernel steps. Every field of the plant and its sensor is named:
/// a field added to them does not compile here until it says whether the lanes step it.
fn supported(lane: &Lane<'_>) -> bool {
    let Plant {
        // the motor's coefficients, its torque ripple: the kernel's (`lugre_plant.rs`)
        inertia: _,
        damping_forward: _,
        damping_backward: _,
        screw_ratio: _,
        amplifier_gain: _,
        back_emf_constant: _,
        torque_constant: _,
        inductance,
        resistance: _,
        ripple_amplitude: _,
        ripple_period: _,
        ripple_phase: _,
        // the zero-order hold and the sensor: the sampled side's, shared with the single run
        voltage_limit: _,
        command_resolution: _,
        sensor:
            Sensor {
                resolution: _,
                noise_std: _,
                // the sensor's lag: a state the kernel does not step (`stepping::chain`)
                time_constant: sensor_lag,
            },
        // the amplifier's lag: likewise
        amplifier_time_constant: amplifier_lag,
        friction,
    } = lane.plant;
    let uniform = match friction {
        Friction::LuGre(LuGre {
            stiffness_forward: _,
            stiffness_backward: _,
            levels: _,
            stribeck_velocity: _,
            bristle_damping: _,
            viscous: _,
            variation,
            dwell,
        }) => variation.is_none() && dwell.is_none(),
        _ => false,
    };
    uniform
        && *inductance > 0.0
        && *sensor_lag == 0.0
        && *amplifier_lag == 0.0
        && lane.config.stepper.resolve(friction) == Stepper::Adaptive
}

/// Runs the trials of `trials` on [`LANES`] lanes, or returns `None` unless every trial is
/// one the lane kernel steps (adaptive stepper, uniform LuGre friction, an inductive motor).
/// Entry `i` of the result is trial `i`'s record, bit for bit that of its run alone, or
/// `None` when the trial must run alone (an input fails its checks, its run diverges or
/// runs out of the work budget); `Err(Cancelled)` once `cancel` is set.
pub fn simulate_adaptive_batch(
    trials: &[Lane<'_>],
    cancel: &AtomicBool,
) -> Option<Result<Vec<Option<Trajectory>>>> {
    if trials.is_empty() || !trials.iter().all(supported) {
        return None;
    }
    Some(run(trials, cancel))
}

/// Loads trial `i` of `trials`: its checks, its plant, its first sample.
fn start<'a>(trials: &[Lane<'a>], i: usize) -> Start<'a> {
    let lane = trials[i];
    let (plant, config) = (lane.plant, lane.config);
    let Ok(controller) = check_run(plant, lane.controller, lane.reference, config) else {
        return Start::Alone;
    };
    let Friction::LuGre(model) = plant.friction else {
        return Start::Alone;
    };
    let (motor, friction) = (Motor::new(plant), model.prepared());
    let mut side = SampledSide::new(controller, plant, lane.reference, config);
    let Ok(u) = side.sample(
        0,
        bristle_observation(&motor, &friction, &State::zeros(), 0.0),
        None,
    ) else {
        return Start::Alone;
    };
    let intervals = config.intervals();
    let control = Control::for_run(config, plant.screw_ratio, true);
    if intervals == 0 {
        return Start::Done(finish(side, &control));
    }
    let running = Running {
        trial: i,
        side,
        k: 0,
        intervals,
        span: config.substeps().0 as f64 * control.substep,
        t: 0.0,
        h: control.proposal,
        steps: 0,
        rejected: 0,
        budget: refinement_budget(config),
        control,
    };
    Start::Running(Box::new(running), motor, friction, u)
}

/// The record of a run that ended, as `run_loop` completes it.
fn finish(side: SampledSide<'_, AnyController>, control: &Control) -> Trajectory {
    let mut out = side.finish(control.rejected);
    out.capped_samples = 0;
    out.steps = control.steps;
    out
}

/// The loop: per attempt every lane's RODAS3 step, then each lane's control; a lane that
/// lands samples, a lane whose trial ends takes the next.
fn run(trials: &[Lane<'_>], cancel: &AtomicBool) -> Result<Vec<Option<Trajectory>>> {
    let mut results: Vec<Option<Trajectory>> = (0..trials.len()).map(|_| None).collect();
    let idle = Plant::paper();
    let mut motors = [Motor::new(&idle); WIDTH];
    let mut frictions = [LuGre::paper().prepared(); WIDTH];
    let mut scales = [Scales::new(DEFAULT_STEP_TOLERANCE, idle.screw_ratio); WIDTH];
    let mut slots: [Option<Box<Running<'_>>>; WIDTH] = std::array::from_fn(|_| None);
    let (mut x, mut u, mut step) = ([State::zeros(); WIDTH], [0.0; WIDTH], [IDLE_STEP; WIDTH]);
    let mut lands = [false; WIDTH];
    let mut next_trial = 0;
    let mut kernel = None;
    loop {
        // every empty lane takes the next trial that runs
        for l in 0..WIDTH {
            while slots[l].is_none() && next_trial < trials.len() {
                let i = next_trial;
                next_trial += 1;
                match start(trials, i) {
                    Start::Running(running, motor, friction, held) => {
                        (motors[l], frictions[l]) = (motor, friction);
                        scales[l] = running.control.scales;
                        (x[l], u[l]) = (State::zeros(), held);
                        slots[l] = Some(running);
                        kernel = None;
                    }
                    Start::Done(out) => results[i] = Some(out),
                    Start::Alone => {}
                }
            }
        }
        if slots.iter().all(Option::is_none) {
            return Ok(results);
        }
        let lanes: &AdaptiveLuGreLanes<WIDTH> = match &kernel {
            Some(k) => k,
            None => kernel.insert(
                AdaptiveLuGreLanes::new(motors, frictions, &scales)
                    .expect("supported() admits inductive motors only"),
            ),
        };
        for l in 0..WIDTH {
            (step[l], lands[l]) = match &slots[l] {
                Some(r) => landing(r.h, r.span - r.t),
                None => (IDLE_STEP, false),
            };
        }
        let attempt = attempt_dispatched(lanes, &x, &u, &step);
        for l in 0..WIDTH {
            let Some(r) = slots[l].as_mut() else {
                continue;
            };
            // AdaptiveStepper::integrate, one attempt (the uniform contact's `after_substep`
            // does nothing)
            let (err, finite) = (attempt.error[l], attempt.finite[l]);
            let mut landed = false;
            if err <= 1.0 || step[l] <= MIN_STEP || !finite {
                x[l] = attempt.next[l];
                r.steps += 1;
                r.h = r
                    .control
                    .after_accepted_rooted(err, || attempt.root[l], step[l], r.h);
                if lands[l] || !finite {
                    landed = true;
                } else {
                    r.t += step[l];
                }
            } else {
                r.rejected += 1;
                r.h = r
                    .control
                    .after_rejected_rooted(err, || attempt.root[l], step[l]);
            }
            let leaves = if landed {
                r.control.record(r.h, r.steps, r.rejected);
                (r.steps, r.rejected, r.t) = (0, 0, 0.0);
                // run_loop: the next sample
                if cancel.cancelled() {
                    return Err(Error::Cancelled);
                }
                r.k += 1;
                let state = bristle_observation(&motors[l], &frictions[l], &x[l], r.side.applied);
                match r.side.sample(r.k, state, None) {
                    Ok(_) if r.k == r.intervals => Leaves::Done,
                    Ok(held) => {
                        u[l] = held;
                        Leaves::No
                    }
                    // diverged: its run alone reports it
                    Err(_) => Leaves::Alone,
                }
            } else {
                match r
                    .control
                    .checkpoint(r.steps + r.rejected, r.t, r.budget, Some(cancel))
                {
                    None => Leaves::No,
                    Some(HoldStop::Cancelled) => return Err(Error::Cancelled),
                    Some(HoldStop::OutOfBudget { .. }) => Leaves::Alone,
                }
            };
            if leaves != Leaves::No {
                let r = *slots[l].take().expect("the lane runs a trial");
                if leaves == Leaves::Done {
                    results[r.trial] = Some(finish(r.side, &r.control));
                }
                (x[l], u[l]) = (State::zeros(), 0.0);
            }
        }
    }
}

#[cfg(test)]
mod tests;
