//! Your own controller on the simulated table: a PD loop with a friction feed-forward bump,
//! written outside `ppr-core`, run against `Plant::paper()` (Table 1) through the public
//! [`ppr_core::simulation::simulate_with`], with its step metrics printed beside PPR's.
//!
//! `cargo run --release -p ppr-core --example custom_controller`
//!
//! It prints, for the six paper steps, the 1 um settling time, overshoot and final error of
//! the PD + feed-forward loop and of Table 2's PPR. With the simulated plant's exact Coulomb
//! levels (0.019 V forward, 0.039 V backward) the bump settles every step within 0.1 s, but
//! overshoots 3.8 um at -0.2 mm; on a rig the levels have to be identified, the difficulty
//! the paper raises against model-based compensation (Sec. 1, ref. [13]).
//!
//! # How to add your own controller
//!
//! 1. Write a type holding the controller's state and implement
//!    [`ppr_core::Controller`] for it: `step(reference, measured) -> voltage` is called once
//!    per sample with the reference and the sensor's reading (mm) and returns the command
//!    (V); `reset()` returns to the state before the first sample; `region()` is optional
//!    (it is recorded in `Trajectory::region`, -1 by default).
//! 2. Build it for the sample period you run at (`1 / SimulationConfig::sample_rate`, s).
//! 3. Call `simulate_with(&plant, controller, &reference, &config, &cancel)`: the same loop,
//!    checks (finite output, runaway) and plant steppers as the built-in controllers, with
//!    your type statically dispatched. `reference` is one value (a step) or one per sample.
//! 4. Compute metrics with `Trajectory::step_metrics` (or [`ppr_core::metrics::step_metrics`]).
//!
//! The same type then runs against a real axis: call `step` from your sampling loop. To make
//! a controller available from Python and in sweeps, it has to be added to the crate
//! (`ControllerSpec`, `AnyController`, the bindings); see README's architecture section.

use ppr_core::controller::{PprParams, VelocityEstimator};
use ppr_core::metrics::{StepMetrics, StuckBand};
use ppr_core::simulation::simulate_with;
use ppr_core::{Controller, ControllerSpec, Plant, Result, SimulationConfig, Trajectory, simulate};
use std::sync::atomic::AtomicBool;

/// PD with a friction feed-forward bump:
/// `u = K_p e - K_d v + u_ff sign(e)` while `|e| > band`, `u = K_p e - K_d v` inside it,
/// with `v` the first-difference speed (mm/s) and `u_ff` the voltage whose standstill
/// torque `K_A K_T u / R` equals the Coulomb level `T_c` of the side `e` points to.
struct FeedForwardPd {
    /// `K_p`, V/mm.
    kp: f64,
    /// `K_d`, V s/mm.
    kd: f64,
    /// `u_ff` forward and backward, V (both >= 0).
    bump: (f64, f64),
    /// Error below which the bump is off, mm.
    band: f64,
    velocity: VelocityEstimator,
}

impl FeedForwardPd {
    /// The bumps from `plant`'s Coulomb levels, for sample period `period` (s).
    fn new(plant: &Plant, period: f64) -> Self {
        let volts = 1.0 / plant.torque_per_volt();
        let (forward, backward) = plant
            .friction
            .levels()
            .map_or((0.0, 0.0), |l| (l.coulomb_forward, l.coulomb_backward));
        FeedForwardPd {
            kp: 1.0,
            kd: 0.003,
            bump: (forward * volts, backward * volts),
            band: 0.5e-3,
            velocity: VelocityEstimator::new(period),
        }
    }
}

impl Controller for FeedForwardPd {
    fn step(&mut self, reference: f64, measured: f64) -> f64 {
        let error = reference - measured;
        let speed = self.velocity.update(measured);
        let bump = if error > self.band {
            self.bump.0
        } else if error < -self.band {
            -self.bump.1
        } else {
            0.0
        };
        self.kp * error - self.kd * speed + bump
    }

    fn reset(&mut self) {
        self.velocity.reset();
    }
}

/// The 1 um step metrics of `run`.
fn metrics(run: &Trajectory) -> Result<StepMetrics> {
    run.step_metrics(1e-3, StuckBand::paper())
}

fn main() -> Result<()> {
    let plant = Plant::paper();
    let config = SimulationConfig::paper(2.0);
    let period = 1.0 / config.sample_rate;
    let never = AtomicBool::new(false);
    let ppr = ControllerSpec::Ppr(PprParams::paper());
    let bump = FeedForwardPd::new(&plant, period).bump;
    println!(
        "feed-forward bump {:.4} V forward, {:.4} V backward; 1 um settling time (s), \
         overshoot (um), final error (um)",
        bump.0, bump.1
    );
    println!("step mm   PD+feed-forward            PPR (Table 2)");
    for step in [0.05, 0.1, 0.2, -0.05, -0.1, -0.2] {
        let own = simulate_with(
            &plant,
            FeedForwardPd::new(&plant, period),
            &[step],
            &config,
            &never,
        )?;
        let mine = metrics(&own)?;
        let theirs = metrics(&simulate(&plant, &ppr, &[step], &config)?)?;
        let cell = |m: &StepMetrics| {
            format!(
                "{:6.3} {:6.2} {:+6.2}",
                m.settling_time,
                m.overshoot_abs * 1e3,
                m.final_error * 1e3
            )
        };
        println!("{step:+6.2}    {}      {}", cell(&mine), cell(&theirs));
    }
    Ok(())
}
