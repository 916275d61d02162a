//! Batched closed loops: [`LANES`] trials of one sweep stepped together, sub-step by
//! sub-step, each with its own plant parameters, sensor and controller. The loop of
//! [`crate::simulation`] for a batch; the lane steppers it runs are
//! [`crate::stepping::lanes`]'s.
//!
//! A sub-step of one trial is a latency-bound chain (exponential, divide, solve, and again
//! for the second stage), so one trial leaves most of a core idle. Interleaving the
//! independent chains of several trials lets the core overlap them. Every lane runs exactly
//! the scalar code of a single run ([`BristleStepper::substep`], `SampledSide`), so a
//! trial's result is bit-identical whichever batch or lane ran it, or none (tested).
//!
//! A batch runs when all its trials use the same uniform bristle model (LuGre,
//! elasto-plastic or no friction, without position variation or dwell) and the same timing;
//! with the fixed-step integrator; otherwise [`simulate_batch`] returns `None` and the caller runs the trials one by one.
//! The adaptive stepper's trials on uniform LuGre have their own batched loop
//! ([`simulate_adaptive_batch`], `batch/adaptive.rs`): the lanes share each attempt, not
//! the step lengths or the sample instants.

use crate::config::{SUBSTEP_CHUNK, SimulationConfig, Stepper};
use crate::controller::{AnyController, ControllerSpec};
use crate::divergence::{out_of_budget, refinement_budget};
use crate::dynamics::Motor;
use crate::error::{Error, Result};
use crate::friction::{BristleFriction, Friction, NoFriction};
use crate::plant::Plant;
use crate::sample_hold::SampledSide;
use crate::simulation::check_run;
use crate::stepping::lanes::{LaneStepper, LuGreLanes};
use crate::stepping::{BristleStepper, Cancel};
use crate::trajectory::Trajectory;
use std::sync::atomic::AtomicBool;

mod adaptive;
pub use adaptive::simulate_adaptive_batch;

/// Trials per batch: 8, two AVX registers per value, measured fastest on W2 against 2, 4 and
/// 16 lanes.
pub const LANES: usize = 8;

/// The inputs of one trial of a batch.
#[derive(Debug, Clone, Copy)]
pub struct Lane<'a> {
    pub plant: &'a Plant,
    pub controller: &'a ControllerSpec,
    /// Reference, mm: one value or one per sample.
    pub reference: &'a [f64],
    pub config: &'a SimulationConfig,
}

/// Runs the [`LANES`] trials of `lanes` together, or returns `None` when they cannot share
/// a batch (different friction kinds, a modulated contact, a Coulomb model, different
/// timing, or an input that fails its checks: the caller then runs each with
/// [`crate::simulation::simulate_cancellable`], which reports the error). Each result
/// equals that of the single run bit for bit; `Err(Cancelled)` once `cancel` is set, and
/// [`Error::Diverged`] (of the first lane that diverges) if any lane does: the caller then
/// runs the lanes one by one to tell which.
pub fn simulate_batch(
    lanes: &[Lane<'_>; LANES],
    cancel: &AtomicBool,
) -> Option<Result<[Trajectory; LANES]>> {
    let first = lanes[0].config;
    let mut controllers = Vec::with_capacity(LANES);
    for lane in lanes {
        let c = lane.config;
        let same_timing = c.duration == first.duration
            && c.sample_rate == first.sample_rate
            && c.substep == first.substep
            && c.stepper.resolve(&lane.plant.friction) == Stepper::FixedStep;
        if !same_timing {
            return None;
        }
        controllers.push(check_run(lane.plant, lane.controller, lane.reference, c).ok()?);
    }
    let controllers: [AnyController; LANES] = controllers.try_into().ok()?;
    let (_, h) = first.substeps();
    let motors: [Motor; LANES] = std::array::from_fn(|l| Motor::new(lanes[l].plant));
    match lanes[0].plant.friction {
        Friction::None => {
            let models = uniform_models(lanes, |f, _| {
                matches!(f, Friction::None).then_some(NoFriction)
            })?;
            Some(run(
                lanes,
                steppers(&motors, models, h),
                controllers,
                cancel,
            ))
        }
        Friction::LuGre(_) => {
            let models = uniform_models(lanes, |f, g| match f {
                Friction::LuGre(m) if m.modulation(g).is_none() => Some(m.prepared()),
                _ => None,
            })?;
            Some(match LuGreLanes::new(motors, models, h) {
                Some(kernel) => run(lanes, kernel, controllers, cancel),
                None => run(lanes, steppers(&motors, models, h), controllers, cancel),
            })
        }
        Friction::ElastoPlastic(_) => {
            let models = uniform_models(lanes, |f, g| match f {
                Friction::ElastoPlastic(m) if m.modulation(g).is_none() => Some(m.prepared()),
                _ => None,
            })?;
            Some(run(
                lanes,
                steppers(&motors, models, h),
                controllers,
                cancel,
            ))
        }
        // Coulomb switches between stick and slip, the stiction spring and GMS have
        // their own steppers: each trial runs alone
        Friction::Coulomb(_) | Friction::StictionSpring(_) | Friction::Gms(_) => None,
    }
}

/// Every lane's prepared model by `pick` (friction, screw ratio mm/rad), or `None` if a lane
/// has none (another kind, or a modulated contact).
fn uniform_models<F: Copy>(
    lanes: &[Lane<'_>; LANES],
    pick: impl Fn(&Friction, f64) -> Option<F>,
) -> Option<[F; LANES]> {
    let models: [Option<F>; LANES] =
        std::array::from_fn(|l| pick(&lanes[l].plant.friction, lanes[l].plant.screw_ratio));
    if models.iter().any(Option::is_none) {
        return None;
    }
    Some(models.map(|m| m.expect("checked above")))
}

/// Scalar steppers side by side, one per lane.
fn steppers<F: BristleFriction>(
    motors: &[Motor; LANES],
    models: [F; LANES],
    h: f64,
) -> [BristleStepper<F>; LANES] {
    std::array::from_fn(|l| BristleStepper::new(motors[l], models[l], h))
}

/// The batched loop: per sample every lane's sampled side, then the sub-steps of all lanes
/// together.
fn run<S: LaneStepper<LANES>>(
    lanes: &[Lane<'_>; LANES],
    mut steppers: S,
    controllers: [AnyController; LANES],
    cancel: &AtomicBool,
) -> Result<[Trajectory; LANES]> {
    let config = lanes[0].config;
    let intervals = config.intervals();
    let (substeps, _) = config.substeps();
    let mut controllers = controllers.into_iter();
    let mut sides: [SampledSide<'_, AnyController>; LANES] = std::array::from_fn(|l| {
        let controller = controllers.next().expect("one controller per lane");
        SampledSide::new(
            controller,
            lanes[l].plant,
            lanes[l].reference,
            lanes[l].config,
        )
    });
    let mut u = [0.0; LANES];
    let (budget, h) = (refinement_budget(config), config.substeps().1);
    for k in 0..=intervals {
        if cancel.cancelled() {
            return Err(Error::Cancelled);
        }
        for l in 0..LANES {
            u[l] = sides[l].sample(k, steppers.observe(l, sides[l].applied), None)?;
        }
        let mut done = 0;
        while k < intervals && done < substeps {
            let n = (substeps - done).min(SUBSTEP_CHUNK);
            steppers.advance(&u, n);
            done += n;
            if let Some(l) = (0..LANES).find(|&l| steppers.refinements(l) > budget) {
                let t = k as f64 * sides[l].period + done as f64 * h;
                let state = steppers.observe(l, u[l]);
                return Err(sides[l].diverged(t, state, out_of_budget(budget)));
            }
            if cancel.cancelled() {
                return Err(Error::Cancelled);
            }
        }
    }
    let mut l = 0;
    Ok(sides.map(|side| {
        l += 1;
        side.finish(steppers.refinements(l - 1))
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`SimulationConfig::paper`] on the fixed step, the stepper the lanes serve.
    fn fixed_step(duration: f64) -> SimulationConfig {
        SimulationConfig {
            stepper: Stepper::FixedStep,
            ..SimulationConfig::paper(duration)
        }
    }
    use crate::controller::{PidParams, PprParams};
    use crate::friction::{Coulomb, ElastoPlastic, Gms, LuGre};
    use crate::simulation::simulate;

    fn plants(friction: impl Fn(usize) -> Friction) -> Vec<Plant> {
        (0..LANES)
            .map(|l| Plant {
                damping_forward: 50.46e-3 * (0.9 + 0.05 * l as f64),
                friction: friction(l),
                ..Plant::paper()
            })
            .collect()
    }

    fn check_lanes_equal_single_runs(plants: &[Plant], controller: &ControllerSpec, delay: bool) {
        let references: Vec<[f64; 1]> = (0..LANES)
            .map(|l| [[0.1, -0.05, 0.2, -0.15][l % 4] * (1.0 + 0.1 * (l / 4) as f64)])
            .collect();
        let configs: Vec<SimulationConfig> = (0..LANES)
            .map(|l| SimulationConfig {
                seed: l as u64,
                computation_delay: delay,
                ..fixed_step(0.6)
            })
            .collect();
        let lanes: [Lane<'_>; LANES] = std::array::from_fn(|l| Lane {
            plant: &plants[l],
            controller,
            reference: &references[l],
            config: &configs[l],
        });
        let batch = simulate_batch(&lanes, &AtomicBool::new(false))
            .expect("batchable")
            .unwrap();
        for l in 0..LANES {
            let single = simulate(&plants[l], controller, &references[l], &configs[l]).unwrap();
            assert_eq!(batch[l], single, "lane {l}");
        }
    }

    #[test]
    fn every_lane_equals_its_single_run_bit_for_bit() {
        let ppr = ControllerSpec::Ppr(PprParams::paper());
        let lugre = |l: usize| {
            Friction::LuGre(LuGre {
                stiffness_forward: 72.0 * (1.0 + 0.03 * l as f64),
                ..LuGre::paper()
            })
        };
        let pid = ControllerSpec::Pid(PidParams::paper());
        // the computation delay is the sampled side's (its zero-order hold), which every lane
        // shares with the single run
        for delay in [false, true] {
            check_lanes_equal_single_runs(&plants(lugre), &ppr, delay);
            check_lanes_equal_single_runs(&plants(lugre), &pid, delay);
            check_lanes_equal_single_runs(
                &plants(|_| Friction::ElastoPlastic(ElastoPlastic::paper())),
                &ppr,
                delay,
            );
            check_lanes_equal_single_runs(&plants(|_| Friction::None), &pid, delay);
        }
    }

    #[test]
    fn lanes_that_refine_equal_their_single_runs() {
        // a stiff contact at a long sub-step: the refinement test fires, the lanes that
        // need it are redone by the scalar code
        let stiff = |l: usize| {
            Friction::LuGre(LuGre {
                stiffness_forward: 2e4 * (1.0 + 0.1 * l as f64),
                stiffness_backward: 2e4,
                ..LuGre::paper()
            })
        };
        let plants = plants(stiff);
        let ppr = ControllerSpec::Ppr(PprParams::paper());
        let config = SimulationConfig {
            substep: 1e-3,
            ..fixed_step(0.3)
        };
        let reference = [0.1];
        let lanes: [Lane<'_>; LANES] = std::array::from_fn(|l| Lane {
            plant: &plants[l],
            controller: &ppr,
            reference: &reference,
            config: &config,
        });
        let batch = simulate_batch(&lanes, &AtomicBool::new(false))
            .unwrap()
            .unwrap();
        for l in 0..LANES {
            let single = simulate(&plants[l], &ppr, &reference, &config).unwrap();
            assert!(single.refinements > 0);
            assert_eq!(batch[l], single, "lane {l}");
        }
    }

    #[test]
    fn mixed_or_unsupported_batches_fall_back() {
        let ppr = ControllerSpec::Ppr(PprParams::paper());
        let config = fixed_step(0.1);
        let reference = [0.1];
        let check = |plants: &[Plant]| {
            let lanes: [Lane<'_>; LANES] = std::array::from_fn(|l| Lane {
                plant: &plants[l],
                controller: &ppr,
                reference: &reference,
                config: &config,
            });
            simulate_batch(&lanes, &AtomicBool::new(false)).is_none()
        };
        let mixed = plants(|l| {
            if l == 2 {
                Friction::None
            } else {
                Friction::LuGre(LuGre::paper())
            }
        });
        assert!(check(&mixed));
        assert!(check(&plants(|_| Friction::Coulomb(Coulomb::paper()))));
        // GMS lanes run the scalar per-trial stepper
        assert!(check(&plants(|_| Friction::Gms(Gms::paper()))));
        let mut invalid = plants(|_| Friction::LuGre(LuGre::paper()));
        invalid[1].inertia = -1.0;
        assert!(check(&invalid));
    }

    #[test]
    fn a_set_cancel_flag_stops_the_batch() {
        let plants = plants(|_| Friction::LuGre(LuGre::paper()));
        let ppr = ControllerSpec::Ppr(PprParams::paper());
        let config = fixed_step(0.5);
        let lanes: [Lane<'_>; LANES] = std::array::from_fn(|l| Lane {
            plant: &plants[l],
            controller: &ppr,
            reference: &[0.1],
            config: &config,
        });
        let result = simulate_batch(&lanes, &AtomicBool::new(true)).unwrap();
        assert_eq!(result.unwrap_err(), Error::Cancelled);
    }
}
