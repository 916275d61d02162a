//! Fixed-sub-step integration of the plant under a held voltage.
//!
//! Bristle models (LuGre, elasto-plastic, no friction) are advanced by ROS2, the two-stage
//! L-stable Rosenbrock method of Verwer, Spee, Blom and Hundsdorfer (1999):
//! `W = I - gamma h J`, `W k1 = f(x)`, `W k2 = f(x + h k1) - 2 k1`,
//! `x' = x + h (3 k1 + k2) / 2`, `gamma = 1 + 1/sqrt(2)`. It is second order for any matrix
//! `J` and, being L-stable, damps the stiff contact and armature modes at any sub-step
//! (contact stiffness up to 1e5 N m/rad, sub-steps up to 1 ms). `W` is solved by block
//! elimination on the Jacobian's fixed sparsity ([`Ros2Factor`], two divides per sub-step),
//! on the stack: the loop allocates nothing, and is monomorphised over the friction model.
//!
//! The friction may vary with position (it is evaluated at each stage's angle) and carry a
//! discrete dwell state, updated after every sub-step outside the ODE
//! ([`BristleFriction::after_substep`]).
//!
//! The Coulomb model switches between stick and slip: [`CoulombStepper`].

use crate::dynamics::{ANGLE, BRISTLE, CURRENT, Motor, SPEED, State};
use crate::friction::{BristleEval, BristleFriction, Levels, LocalContact, Modulation, Uniform};
use crate::simulation::{Cancel, HoldStop};

mod ros2;
pub use ros2::{Ros2Factor, solve_dense};

/// `gamma` of ROS2.
pub(crate) const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

/// The plant's state as the closed loop sees it at a sample instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Motor angle, rad.
    pub angle: f64,
    /// Motor speed, rad/s.
    pub speed: f64,
    /// Armature current, A.
    pub current: f64,
    /// Friction torque `T_f`, N m.
    pub friction_torque: f64,
    /// Bristle deflection `z`, rad (0 for models without one).
    pub bristle: f64,
}

/// Sub-steps the loop advances at once between two looks at its cancel flag and refinement
/// budget: at most `SUBSTEP_CHUNK (2^(MAX_REFINEMENT+1) - 1)` ROS2 steps, a few ms.
pub const SUBSTEP_CHUNK: usize = 32;

/// Refinements a run may make per sub-step on average (the paper's runs make at most ~0.3 at
/// 1 ms sub-steps, a chattering stiff contact at 1 ms ~8; the most is 1023), beside [`REFINEMENT_FLOOR`]: see `simulation::refinement_budget`.
pub const REFINEMENT_BUDGET: u64 = 32;

/// Refinements every run may make whatever its length.
pub const REFINEMENT_FLOOR: u64 = 100_000;

/// Something that advances the plant over sub-steps of fixed length under a held voltage.
pub trait PlantStepper {
    /// Most sub-steps per [`PlantStepper::advance`] call from the loop; `usize::MAX` for a
    /// stepper whose advance over a sample must not be split (its cost is bounded apart).
    const CHUNK: usize = SUBSTEP_CHUNK;
    /// Advances `substeps` sub-steps under voltage `u` (V).
    fn advance(&mut self, u: f64, substeps: usize);
    /// The current state; `u` is the voltage being held (for an algebraic current).
    fn observe(&self, u: f64) -> Observation;
    /// Sub-steps split so far by the refinement test (0 for steppers without one).
    fn refinements(&self) -> u64 {
        0
    }
    /// Samples that hit a cap on the work per sample and were finished in a simpler way
    /// (the exact stepper's [`crate::exact::MAX_SWITCHES`]; 0 for steppers without one).
    fn capped_samples(&self) -> u64 {
        0
    }
    /// Steps of its own length the stepper accepted so far (the adaptive stepper's; 0 for
    /// steppers that do not count them).
    fn steps(&self) -> u64 {
        0
    }
    /// Holds voltage `u` (V) over one sample interval of `substeps` sub-steps: by default in
    /// chunks of at most [`PlantStepper::CHUNK`]; after each it checks
    /// [`PlantStepper::refinements`] against `budget` (a total for the run so far) and asks
    /// `cancel`. A stepper that chooses its own steps ([`crate::adaptive_stepper`]) makes the
    /// same checks on its own work.
    #[inline(always)]
    fn hold(
        &mut self,
        u: f64,
        substeps: usize,
        budget: u64,
        cancel: &dyn Cancel,
    ) -> std::result::Result<(), HoldStop> {
        let mut done = 0;
        while done < substeps {
            let n = (substeps - done).min(Self::CHUNK);
            self.advance(u, n);
            done += n;
            if self.refinements() > budget {
                return Err(HoldStop::OutOfBudget { done });
            }
            if cancel.cancelled() {
                return Err(HoldStop::Cancelled);
            }
        }
        Ok(())
    }
}

/// The [`Observation`] of a bristle model's state `x` under voltage `u` (V): the steppers of
/// the bristle models ([`BristleStepper`], [`crate::adaptive_stepper::AdaptiveStepper`]).
#[inline]
pub(crate) fn bristle_observation<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &State,
    u: f64,
) -> Observation {
    let fe = friction.evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
    Observation {
        angle: x[ANGLE],
        speed: x[SPEED],
        current: motor.current(x, u),
        friction_torque: fe.torque,
        bristle: x[BRISTLE],
    }
}

/// One ROS2 step of length `h` from `x` under voltage `u`, with the bristle state projected
/// onto the model's invariant interval. Also returns the embedded error estimate
/// `h (k1 + k2) / 2` (the difference to the first-order solution `x + h k1`).
///
/// `W` is factored by block elimination on the Jacobian's sparsity ([`Ros2Factor`]), or by
/// a pivoted dense LU if that meets a singular pivot ([`ros2_step_dense`] is that path alone).
#[inline(always)]
pub fn ros2_step<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &State,
    u: f64,
    h: f64,
) -> (State, State) {
    let (f0, jac) = linearise(motor, friction, x, u);
    let a = GAMMA * h;
    match Ros2Factor::new(&jac, a) {
        Some(w) => ros2_stages(motor, friction, x, u, h, &f0, |f| w.solve(f)),
        None => ros2_stages(motor, friction, x, u, h, &f0, |f| solve_dense(&jac, a, f)),
    }
}

/// [`ros2_step`] with `W` always factored by nalgebra's pivoted dense LU: the plain
/// reference of the structured solve (tests, and the baseline of `cargo bench`).
pub fn ros2_step_dense<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &State,
    u: f64,
    h: f64,
) -> (State, State) {
    let (f0, jac) = linearise(motor, friction, x, u);
    let a = GAMMA * h;
    ros2_stages(motor, friction, x, u, h, &f0, |f| solve_dense(&jac, a, f))
}

/// `f(x)` and the Jacobian at `x`.
#[inline(always)]
fn linearise<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &State,
    u: f64,
) -> (State, crate::dynamics::SparseJacobian) {
    let fe = friction.evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
    (motor.rate(x, u, &fe), motor.sparse_jacobian(x, &fe))
}

/// The two stages of ROS2 from `f0 = f(x)`, with `solve` applying `W^-1`.
#[inline(always)]
fn ros2_stages<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &State,
    u: f64,
    h: f64,
    f0: &State,
    solve: impl Fn(&State) -> State,
) -> (State, State) {
    // W = I - gamma h J is singular only if J has the eigenvalue 1/(gamma h) > 0, an
    // instability faster than the sub-step; the explicit fallback keeps the step defined.
    let k1 = solve(f0);
    let (low, high) = friction.deflection_bounds();
    let mut x1 = x + k1 * h;
    x1[BRISTLE] = x1[BRISTLE].clamp(low, high);
    let fe1 = friction.evaluate(x1[ANGLE], x1[SPEED], x1[BRISTLE]);
    let rhs = motor.rate(&x1, u, &fe1) - k1 * 2.0;
    let k2 = solve(&rhs);
    let mut next = x + (k1 * 1.5 + k2 * 0.5) * h;
    next[BRISTLE] = next[BRISTLE].clamp(low, high);
    (next, (k1 + k2) * (0.5 * h))
}

/// Deepest refinement of one sub-step: `h / 2^MAX_REFINEMENT` (1 ms becomes ~1 us).
pub const MAX_REFINEMENT: u32 = 10;

/// Relative part of the refinement test.
pub(crate) const REFINE_RTOL: f64 = 1e-2;

/// Absolute floors of the refinement test for `[i, theta, omega]`: A, rad, rad/s.
pub(crate) const REFINE_ATOL: [f64; 3] = [1e-2, 1e-6, 1e-2];

/// One sub-step that refines itself where the fixed step cannot follow the dynamics.
///
/// A ROS2 step whose embedded error estimate exceeds `REFINE_RTOL |x| + REFINE_ATOL`
/// (for `z`: 1e-2 of the nominal contact's invariant bound) in any state is replaced by two half steps,
/// recursively, down to `h / 2^MAX_REFINEMENT`. The test is loose: at resolved step sizes it
/// never fires and the method is plain fixed-step ROS2; it fires when a long sub-step meets
/// a stiff contact, where the linearisation across a reversal of the speed (the kink of
/// `|v|`) would otherwise diverge. Returns the number of refinements made.
///
/// The unrefined case is inlined into the caller's loop (state in registers, the
/// `h`-dependent constants hoisted); only a refinement calls out.
#[inline(always)]
pub fn refined_step<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &mut State,
    u: f64,
    h: f64,
    depth: u32,
) -> u64 {
    let (next, estimate) = ros2_step(motor, friction, x, u, h);
    // a non-finite step is not refined (halving cannot repair it, and NaN fails every
    // test): it goes on to the sample, whose check stops the run; tested only on rejection
    if depth >= MAX_REFINEMENT || within_tolerance(friction, x, &next, &estimate) || !finite(&next)
    {
        *x = next;
        return 0;
    }
    split_step(motor, friction, x, u, h, depth)
}

/// Two refined half steps in place of the rejected step of length `h` at `depth`.
#[inline(never)]
#[cold]
pub(crate) fn split_step<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &mut State,
    u: f64,
    h: f64,
    depth: u32,
) -> u64 {
    1 + refined_step(motor, friction, x, u, 0.5 * h, depth + 1)
        + refined_step(motor, friction, x, u, 0.5 * h, depth + 1)
}

#[inline(always)]
fn within_tolerance<F: BristleFriction>(
    friction: &F,
    x: &State,
    next: &State,
    estimate: &State,
) -> bool {
    let mut ok = true;
    for j in 0..3 {
        let scale = REFINE_ATOL[j] + REFINE_RTOL * x[j].abs().max(next[j].abs());
        ok &= estimate[j].abs() <= scale;
    }
    let z_scale = 1e-2 * friction.deflection_scale();
    ok & (estimate[BRISTLE].abs() <= z_scale || !z_scale.is_finite())
}

/// Whether every entry of `x` is finite (`|x| < inf`, false for NaN).
#[inline(always)]
pub(crate) fn finite(x: &State) -> bool {
    (x[0].abs() + x[1].abs() + x[2].abs() + x[3].abs()) < f64::INFINITY
}

/// ROS2 stepper for a bristle friction model `F`.
#[derive(Debug, Clone)]
pub struct BristleStepper<F: BristleFriction> {
    motor: Motor,
    friction: F,
    h: f64,
    x: State,
    refinements: u64,
}

impl<F: BristleFriction> BristleStepper<F> {
    /// A stepper at rest (all states zero) with sub-step `h` (s).
    pub fn new(motor: Motor, friction: F, h: f64) -> Self {
        BristleStepper {
            motor,
            friction,
            h,
            x: State::zeros(),
            refinements: 0,
        }
    }

    /// The state vector `[i, theta, omega, z]`.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// The friction model with its discrete state.
    pub fn friction(&self) -> &F {
        &self.friction
    }

    /// One sub-step under voltage `u` (V): the body of [`PlantStepper::advance`], for callers
    /// that interleave several steppers sub-step by sub-step (the batched loop).
    #[inline(always)]
    pub fn substep(&mut self, u: f64) {
        self.refinements += refined_step(&self.motor, &self.friction, &mut self.x, u, self.h, 0);
        self.friction.after_substep(self.x[SPEED], self.h);
    }
}

impl<F: BristleFriction> PlantStepper for BristleStepper<F> {
    #[inline]
    fn advance(&mut self, u: f64, substeps: usize) {
        let mut x = self.x;
        let mut refinements = 0;
        for _ in 0..substeps {
            refinements += refined_step(&self.motor, &self.friction, &mut x, u, self.h, 0);
            self.friction.after_substep(x[SPEED], self.h);
        }
        self.x = x;
        self.refinements += refinements;
    }

    fn observe(&self, u: f64) -> Observation {
        bristle_observation(&self.motor, &self.friction, &self.x, u)
    }

    fn refinements(&self) -> u64 {
        self.refinements
    }
}

/// The friction torque during slip, `direction T_c(theta)`, for ROS2: the Coulomb level on
/// the side of `direction` at each stage's angle (constant for the uniform model).
#[derive(Debug, Clone, Copy)]
struct SlipTorque<'a, M: Modulation> {
    direction: f64,
    nominal: &'a LocalContact,
    modulation: &'a M,
}

impl<M: Modulation> BristleFriction for SlipTorque<'_, M> {
    #[inline(always)]
    fn evaluate(&self, angle: f64, _omega: f64, _z: f64) -> BristleEval {
        let (coulomb, _) = self
            .modulation
            .local(self.nominal, angle)
            .levels
            .side(self.direction);
        BristleEval {
            torque: self.direction * coulomb,
            ..BristleEval::default()
        }
    }
}

/// Stick/slip stepper of the static + Coulomb model (Fig. 1), its levels given by `M`
/// ([`Uniform`]: constant).
///
/// Stuck: `omega = 0`, the angle is frozen, the current follows `L di/dt = K_A u - R i`
/// exactly; the contact breaks away in the direction of the applied torque `K_T i` when
/// `|K_T i| > T_s` on that side. Slipping in direction `s`: the friction is `s T_c` and the
/// plant is advanced by ROS2; when the speed reaches zero or changes sign within a sub-step
/// the axis sticks with `omega = 0`. Sticking needs the applied torque to exceed `T_s >= T_c`
/// before slip resumes, so the switch has hysteresis and does not chatter. With a
/// position-varying contact the levels are those at the current angle (`T_s(y) >= T_c(y)`
/// everywhere, so the hysteresis remains); the dwell time counts the sub-steps that end
/// stuck.
#[derive(Debug, Clone)]
pub struct CoulombStepper<M: Modulation = Uniform> {
    motor: Motor,
    nominal: LocalContact,
    modulation: M,
    h: f64,
    /// `exp(-R h / L)`: exact decay of the current over one sub-step at standstill.
    current_decay: f64,
    x: State,
    stuck: bool,
    /// Direction of slip, +1 or -1 (meaningful when not stuck).
    direction: f64,
}

impl CoulombStepper {
    /// A stepper with constant `levels`, stuck at rest, with sub-step `h` (s).
    pub fn new(motor: Motor, levels: Levels, h: f64) -> Self {
        Self::with_modulation(motor, levels, Uniform, h)
    }
}

impl<M: Modulation> CoulombStepper<M> {
    /// A stepper stuck at rest with sub-step `h` (s), its levels `levels` modulated by
    /// `modulation`.
    pub fn with_modulation(motor: Motor, levels: Levels, modulation: M, h: f64) -> Self {
        CoulombStepper {
            motor,
            nominal: LocalContact {
                levels,
                stiffness_forward: 0.0,
                stiffness_backward: 0.0,
            },
            modulation,
            h,
            current_decay: (-motor.electrical_rate() * h).exp(),
            x: State::zeros(),
            stuck: true,
            direction: 1.0,
        }
    }

    /// Whether the contact is stuck.
    pub fn is_stuck(&self) -> bool {
        self.stuck
    }

    /// The modulation (its dwell state, ...).
    pub fn modulation(&self) -> &M {
        &self.modulation
    }

    /// The levels in force now (at the current angle and dwell), N m.
    #[inline(always)]
    fn levels(&self) -> Levels {
        self.modulation.local(&self.nominal, self.x[ANGLE]).levels
    }

    #[inline(always)]
    fn step(&mut self, u: f64) {
        if self.stuck {
            if self.motor.inductive() {
                let steady = self.motor.stall_current(u);
                self.x[CURRENT] = steady + (self.x[CURRENT] - steady) * self.current_decay;
            }
            let applied = self.motor.torque_constant() * self.motor.current(&self.x, u);
            let (_, stat) = self.levels().side(applied);
            if applied.abs() > stat {
                self.stuck = false;
                self.direction = applied.signum();
            }
        } else {
            let friction = SlipTorque {
                direction: self.direction,
                nominal: &self.nominal,
                modulation: &self.modulation,
            };
            let (mut next, _) = ros2_step(&self.motor, &friction, &self.x, u, self.h);
            if next[SPEED] * self.direction <= 0.0 {
                next[SPEED] = 0.0;
                self.stuck = true;
            }
            self.x = next;
        }
        self.modulation.after_substep(self.stuck, self.h);
    }
}

impl<M: Modulation> PlantStepper for CoulombStepper<M> {
    #[inline]
    fn advance(&mut self, u: f64, substeps: usize) {
        for _ in 0..substeps {
            self.step(u);
        }
    }

    fn observe(&self, u: f64) -> Observation {
        let current = self.motor.current(&self.x, u);
        let levels = self.levels();
        let friction_torque = if self.stuck {
            let applied = self.motor.torque_constant() * current;
            let (_, stat) = levels.side(applied);
            applied.clamp(-stat, stat)
        } else {
            self.direction * levels.side(self.direction).0
        };
        Observation {
            angle: self.x[ANGLE],
            speed: self.x[SPEED],
            current,
            friction_torque,
            bristle: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::{LuGre, NoFriction};
    use crate::plant::Plant;

    #[test]
    fn ros2_is_second_order_on_the_linear_plant() {
        let motor = Motor::new(&Plant::paper());
        let run = |h: f64| {
            let mut s = BristleStepper::new(motor, NoFriction, h);
            s.advance(0.5, (0.02 / h).round() as usize);
            s.state()[ANGLE]
        };
        let reference = run(0.25e-6);
        let e1 = (run(40e-6) - reference).abs();
        let e2 = (run(20e-6) - reference).abs();
        let order = (e1 / e2).log2();
        assert!(
            (1.8..2.3).contains(&order),
            "order {order}, errors {e1} {e2}"
        );
    }

    /// Drives the axis with +-0.2 V reversals every 0.2 s for 2 s at sub-step `h`.
    fn reversals<F: BristleFriction>(friction: F, h: f64) -> BristleStepper<F> {
        let motor = Motor::new(&Plant::paper());
        let mut s = BristleStepper::new(motor, friction, h);
        let per_segment = (0.2 / h).round() as usize;
        for k in 0..10 {
            let u = if k % 2 == 0 { 0.2 } else { -0.2 };
            s.advance(u, per_segment);
            assert!(s.state().iter().all(|v| v.is_finite()), "{:?}", s.state());
        }
        s
    }

    #[test]
    fn stiff_contact_stays_stable_at_every_allowed_substep() {
        let model = LuGre {
            stiffness_forward: 1e5,
            stiffness_backward: 1e5,
            ..LuGre::paper()
        }
        .prepared();
        let reference = reversals(model, 1e-6).state()[ANGLE];
        for h in [1e-3, 1e-4, 1e-5] {
            let s = reversals(model, h);
            let error = (s.state()[ANGLE] - reference).abs();
            // under-resolved contact modes are damped, not followed: the angle stays within
            // 3e-4 rad (0.19 um at the table, a fifth of a sensor count) of the 1 us run
            assert!(error < 3e-4, "h = {h}: angle error {error} rad");
        }
    }

    #[test]
    fn structured_and_dense_steps_follow_the_same_trajectory() {
        // the fast path (block elimination) against the plain dense LU, 2 s of reversals
        for inductance in [1.1e-3, 0.0] {
            let motor = Motor::new(&Plant {
                inductance,
                ..Plant::paper()
            });
            let f = LuGre::paper().prepared();
            let (mut fast, mut dense) = (State::zeros(), State::zeros());
            let mut worst: f64 = 0.0;
            for k in 0..200_000 {
                let u = if (k / 20_000_u32).is_multiple_of(2) {
                    0.2
                } else {
                    -0.2
                };
                fast = ros2_step(&motor, &f, &fast, u, 10e-6).0;
                dense = ros2_step_dense(&motor, &f, &dense, u, 10e-6).0;
                worst = worst.max((fast[ANGLE] - dense[ANGLE]).abs());
            }
            // round-off only: 1e-12 rad is 6e-13 mm at the table
            assert!(worst < 1e-12, "L = {inductance}: {worst:e} rad");
        }
    }

    #[test]
    fn paper_contact_at_the_default_substep_is_never_refined() {
        let s = reversals(LuGre::paper().prepared(), 10e-6);
        assert_eq!(s.refinements(), 0);
        let stiff = LuGre {
            stiffness_forward: 1e5,
            stiffness_backward: 1e5,
            ..LuGre::paper()
        };
        assert!(reversals(stiff.prepared(), 1e-3).refinements() > 0);
    }

    #[test]
    fn zero_amplitude_variation_reproduces_the_uniform_model_bit_for_bit() {
        let model = LuGre {
            variation: Some(crate::friction::FrictionVariation::none()),
            ..LuGre::paper()
        };
        let uniform = reversals(LuGre::paper().prepared(), 10e-6);
        let varied = reversals(
            model.prepared_with(model.modulation(std::f64::consts::FRAC_2_PI).unwrap()),
            10e-6,
        );
        assert_eq!(uniform.state(), varied.state());
    }

    #[test]
    fn varied_contact_stays_in_its_invariant_interval_and_stable() {
        let model = LuGre {
            stiffness_forward: 2e4,
            stiffness_backward: 2e4,
            variation: Some(crate::friction::FrictionVariation {
                static_amplitude: 0.3,
                coulomb_amplitude: 0.3,
                stiffness_amplitude: 0.3,
                correlation_length: 0.02,
                ..crate::friction::FrictionVariation::none()
            }),
            ..LuGre::paper()
        };
        model.validate().unwrap();
        let prepared = model.prepared_with(model.modulation(std::f64::consts::FRAC_2_PI).unwrap());
        let (low, high) = prepared.deflection_bounds();
        for h in [1e-3, 1e-5] {
            let s = reversals(prepared, h);
            let z = s.state()[BRISTLE];
            assert!(low <= z && z <= high);
        }
    }

    #[test]
    fn dwell_raises_the_coulomb_breakaway_torque_by_the_law() {
        use crate::friction::{DwellStiction, Modulated};
        let plant = Plant::paper();
        let motor = Motor::new(&plant);
        let law = DwellStiction {
            gain: 0.3,
            time_constant: 0.1,
            stuck_speed: 1e-3,
            initial_dwell: 0.0,
        };
        let h = 10e-6;
        // rest for 0.3 s, then hold a voltage just above the nominal breakaway: still stuck
        let m = Modulated::new(None, Some(&law), plant.screw_ratio, false).unwrap();
        let mut s = CoulombStepper::with_modulation(motor, Levels::paper(), m, h);
        s.advance(0.0, 30_000);
        assert!((s.modulation().dwell_time() - 0.3).abs() < 1e-9);
        let u_m = 0.44 / plant.torque_per_volt();
        s.advance(1.05 * u_m, 20_000);
        assert!(s.is_stuck());
        // T_s (1 + 0.3 * 0.5 / 0.6) = 1.25 T_s: 1.2 u_m holds, 1.3 u_m breaks away
        s.advance(1.2 * u_m, 10_000);
        assert!(s.is_stuck());
        s.advance(1.3 * u_m, 1_000);
        assert!(!s.is_stuck());
        assert_eq!(s.modulation().dwell_time(), 0.0);
    }

    #[test]
    fn coulomb_axis_sticks_below_static_and_slips_above() {
        let plant = Plant::paper();
        let motor = Motor::new(&plant);
        let mut s = CoulombStepper::new(motor, crate::friction::Levels::paper(), 10e-6);
        let u_m = 0.44 / plant.torque_per_volt();
        s.advance(0.99 * u_m, 20_000);
        assert!(s.is_stuck());
        assert_eq!(s.observe(0.99 * u_m).angle, 0.0);
        s.advance(1.01 * u_m, 2_000);
        assert!(!s.is_stuck());
        assert!(s.observe(1.01 * u_m).speed > 0.0);
        // switch the drive off: it slows down, sticks and stays stuck without chattering
        s.advance(0.0, 100_000);
        assert!(s.is_stuck());
        let rest = s.observe(0.0).angle;
        s.advance(0.0, 10_000);
        assert_eq!(s.observe(0.0).angle, rest);
    }
}
