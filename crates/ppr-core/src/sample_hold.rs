//! The sample-and-hold of the closed loop: the sampled side of one loop ([`SampledSide`]:
//! sensor, controller, velocity estimate, record and the per-sample divergence check) and
//! the zero-order hold in front of the plant ([`ZeroOrderHold`]: D/A resolution, voltage
//! limit and computation delay).
//!
//! The loop of [`crate::simulation`] and the batched loop ([`crate::batch`]) share
//! [`SampledSide`], so a trial gives the same bits whichever runs it; [`crate::axis::Axis`]
//! shares [`ZeroOrderHold`].

use crate::config::SimulationConfig;
use crate::controller::{Controller, VelocityEstimator};
use crate::divergence::{ABSURD, diverged, runaway};
use crate::error::{Error, Result};
use crate::plant::Plant;
use crate::sensor::SensorReader;
use crate::stepping::Observation;
use crate::trajectory::Trajectory;

/// The sampled side of one closed loop: sensor, controller, velocity estimate, zero-order
/// hold and the record. [`crate::simulation::run_loop`] and the batched loop
/// ([`crate::batch`]) share it, so a trial gives the same bits whichever runs it.
pub(crate) struct SampledSide<'a, C: Controller> {
    controller: C,
    sensor: SensorReader,
    velocity: VelocityEstimator,
    out: Trajectory,
    reference: &'a [f64],
    pub(crate) period: f64,
    screw_ratio: f64,
    hold: ZeroOrderHold,
    /// The voltage held over the current interval, V.
    pub(crate) applied: f64,
}

/// The zero-order hold in front of the plant: the D/A converter's resolution (the command
/// rounded to the nearest multiple of `plant.command_resolution`, half away from zero), the
/// voltage limit, and the computation delay that holds `u(k-1)` over `[k T, (k+1) T)` (0 V
/// over the first interval). Every controller's output passes it, the core's, a Python
/// controller's and `ppr.Axis`'s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ZeroOrderHold {
    resolution: f64,
    limit: f64,
    delay: bool,
    pending: f64,
}

impl ZeroOrderHold {
    /// The hold of `plant`'s voltage limit, with `delay` a computation delay.
    pub(crate) fn new(plant: &Plant, delay: bool) -> Self {
        ZeroOrderHold {
            resolution: plant.command_resolution,
            limit: plant.voltage_limit,
            delay,
            pending: 0.0,
        }
    }

    /// The voltage (V) to hold over this sample's interval for the controller output `u`
    /// (V): `u`, or the last sample's with a delay, quantised to the D/A resolution and
    /// clipped to the limit.
    #[inline(always)]
    pub(crate) fn apply(&mut self, u: f64) -> f64 {
        let next = if self.delay {
            std::mem::replace(&mut self.pending, u)
        } else {
            u
        };
        quantise_command(next, self.resolution).clamp(-self.limit, self.limit)
    }
}

/// `u` (V) rounded to the nearest multiple of `resolution` (V; half away from zero), or `u`
/// itself (the same bits) when `resolution` is 0: the D/A converter of the command.
#[inline(always)]
pub fn quantise_command(u: f64, resolution: f64) -> f64 {
    if resolution > 0.0 {
        (u / resolution).round() * resolution
    } else {
        u
    }
}

impl<'a, C: Controller> SampledSide<'a, C> {
    pub(crate) fn new(
        controller: C,
        plant: &Plant,
        reference: &'a [f64],
        config: &SimulationConfig,
    ) -> Self {
        let period = 1.0 / config.sample_rate;
        SampledSide {
            controller,
            sensor: SensorReader::new(plant.sensor, config.seed),
            velocity: VelocityEstimator::new(period),
            out: Trajectory::with_capacity(config.intervals() + 1),
            reference,
            period,
            screw_ratio: plant.screw_ratio,
            hold: ZeroOrderHold::new(plant, config.computation_delay),
            applied: 0.0,
        }
    }

    /// Sample `k` of the plant state `state`, the sensor seeing `sensed` (mm; `None`: the
    /// table's position): records it and returns the voltage to hold
    /// over `[k T, (k+1) T)` (also kept in `applied`), or [`Error::Diverged`] if a recorded
    /// value is not finite or a state or the held voltage passes [`ABSURD`].
    #[inline]
    pub(crate) fn sample(
        &mut self,
        k: usize,
        state: Observation,
        sensed: Option<f64>,
    ) -> Result<f64> {
        let r = if self.reference.len() == 1 {
            self.reference[0]
        } else {
            self.reference[k]
        };
        let position = self.screw_ratio * state.angle;
        let measured = self.sensor.read(sensed.unwrap_or(position));
        let u = self.controller.step(r, measured);
        let out = &mut self.out;
        out.time.push(k as f64 * self.period);
        out.reference.push(r);
        out.position.push(position);
        out.measured.push(measured);
        out.control.push(u);
        out.region.push(self.controller.region());
        out.velocity_estimate.push(self.velocity.update(measured));
        out.current.push(state.current);
        out.speed.push(state.speed);
        out.friction_torque.push(state.friction_torque);
        self.applied = self.hold.apply(u);
        let sane = |v: f64| v.abs() <= ABSURD;
        let estimate = *out.velocity_estimate.last().unwrap_or(&0.0);
        let ok = sane(position)
            & sane(state.speed)
            & sane(state.current)
            & sane(state.friction_torque)
            & sane(state.bristle)
            & sane(self.applied)
            & measured.is_finite()
            & estimate.is_finite()
            & u.is_finite();
        if ok {
            Ok(self.applied)
        } else {
            Err(self.diverge_at(k as f64 * self.period, &state, u))
        }
    }

    /// [`Error::Diverged`] at time `t` (s) with the stepper's state `state` under the held
    /// voltage (out of the refinement budget, between samples).
    #[cold]
    pub(crate) fn diverged(&self, t: f64, state: Observation, reason: String) -> Error {
        let control = *self.out.control.last().unwrap_or(&0.0);
        diverged(t, reason, self.screw_ratio, &state, control)
    }

    /// [`Error::Diverged`] at sample time `t` (s): names what is not finite or absurd.
    #[cold]
    fn diverge_at(&self, t: f64, state: &Observation, u: f64) -> Error {
        let out = &self.out;
        let last = |v: &Vec<f64>| *v.last().unwrap_or(&0.0);
        // (name, value, whether it is bounded by ABSURD or only needs to be finite)
        let values = [
            ("the position (mm)", last(&out.position), true),
            ("the measured position (mm)", last(&out.measured), false),
            (
                "the velocity estimate (mm/s)",
                last(&out.velocity_estimate),
                false,
            ),
            ("the speed (rad/s)", state.speed, true),
            ("the current (A)", state.current, true),
            ("the friction torque (N m)", state.friction_torque, true),
            ("the bristle deflection (rad)", state.bristle, true),
            ("the controller output (V)", u, false),
            ("the held voltage (V)", self.applied, true),
        ];
        let reason = runaway(&values).unwrap_or_default();
        self.diverged(t, *state, reason)
    }

    /// The record, with the stepper's refinement count.
    pub(crate) fn finish(mut self, refinements: u64) -> Trajectory {
        self.out.refinements = refinements;
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{ControllerSpec, PidParams};

    #[test]
    fn the_sample_check_names_what_is_not_finite() {
        let plant = Plant::paper();
        let config = SimulationConfig::paper(0.1);
        let controller = ControllerSpec::Pid(PidParams::proportional(1.0))
            .build(1.0 / config.sample_rate)
            .unwrap();
        let mut side = SampledSide::new(controller, &plant, &[0.1], &config);
        let fine = Observation {
            angle: 0.0,
            speed: 0.0,
            current: 0.0,
            friction_torque: 0.0,
            bristle: 0.0,
        };
        assert!(side.sample(0, fine, None).is_ok());
        let err = side
            .sample(
                1,
                Observation {
                    speed: f64::NAN,
                    ..fine
                },
                None,
            )
            .unwrap_err();
        assert!(err.to_string().contains("speed (rad/s) is NaN"), "{err}");
        let err = side
            .sample(
                2,
                Observation {
                    current: 2.0 * ABSURD,
                    ..fine
                },
                None,
            )
            .unwrap_err();
        assert!(err.to_string().contains("current (A) is 2e12"), "{err}");
        assert!(err.to_string().contains("voltage_limit"), "{err}");
    }

    #[test]
    fn the_hold_quantises_the_command_to_the_d_a_resolution() {
        // a 2^-10 V step: the multiples are exact binary fractions
        let step = 1.0 / 1024.0;
        let plant = Plant {
            command_resolution: step,
            ..Plant::paper()
        };
        let mut hold = ZeroOrderHold::new(&plant, false);
        for (u, held) in [
            (0.3, 307.0 / 1024.0),
            (-0.7, -717.0 / 1024.0),
            (2.5 / 1024.0, 3.0 / 1024.0),
            (-2.5 / 1024.0, -3.0 / 1024.0),
            (0.4 / 1024.0, 0.0),
            (5.0, 5.0),
        ] {
            assert_eq!(hold.apply(u), held, "{u}");
        }
        // quantised, then limited; delayed by one sample with a computation delay
        let limited = Plant {
            voltage_limit: 0.2,
            ..plant
        };
        assert_eq!(ZeroOrderHold::new(&limited, false).apply(0.3), 0.2);
        let mut delayed = ZeroOrderHold::new(&plant, true);
        assert_eq!(delayed.apply(0.3), 0.0);
        assert_eq!(delayed.apply(0.0), 307.0 / 1024.0);
        // 0 resolution: the command's own bits
        let mut exact = ZeroOrderHold::new(&Plant::paper(), false);
        for u in [0.1, -0.0, 1e-300, 0.30000000000000004] {
            assert_eq!(exact.apply(u).to_bits(), u.to_bits());
        }
    }
}
