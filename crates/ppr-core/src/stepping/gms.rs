//! The fixed-sub-step stepper of the Generalized Maxwell-Slip model ([`Gms`]).
//!
//! Scheme, per sub-step `h` (element modes frozen over it):
//!
//! * the slipping elements' forces are advanced by the exact solution of their relaxation
//!   `dF_i/dt = (C / |s|) (s_i alpha_i |s| - F_i)`, with `|s| = |s(v_mid)|` evaluated at the
//!   predicted mid-step speed `v_mid = omega + (h/2) domega/dt` (second order in `h`); the
//!   motor sees their mean over the sub-step (`target + (F_i - target) (1 - e^-r) / r`), which
//!   keeps the forced motor step second order;
//! * the stuck elements are a piecewise-linear spring in `z = theta - theta_start` (each with
//!   its own deflection side) plus their damping, the state `z` of a [`BristleFriction`]
//!   adapter, so that one [`ros2_step`] advances `[i, theta, omega, z]` with the spring's
//!   stiffness in its Jacobian (L-stable at any sub-step);
//! * transitions at the end of the sub-step: a slipping element whose direction the speed
//!   no longer has (`s omega <= 0`) sticks with its force unchanged (anchor moved); a stuck
//!   element loaded along the motion past its threshold `alpha_i m_i |s(omega)|` breaks
//!   away, its force set to the threshold at the crossing (linear interpolation of its
//!   force over the sub-step) and relaxed over the rest of the sub-step.
//!
//! * a reversal of the slipping elements' motion inside the sub-step is located by linear
//!   interpolation of the speed and the sub-step split there.
//!
//! Measured order (`tests/integration.rs`, `gms_substep_convergence`, a 0.2 s open-loop
//! pulse, `h` = 20 us to 1.25 us): final-position differences 8.5e-6, 3.5e-6, 8.9e-7,
//! 4.4e-7 mm per halving, observed orders 1.28, 1.97, 1.01 (mean 1.42): between 1 and 2, the
//! breakaways being placed at sub-step ends (their force is clamped and relaxed from the
//! interpolated crossing, but the motor step is not split there).
//! No allocation: fixed-size arrays of [`MAX_ELEMENTS`].
//!
//! A position field and dwell stiction ([`Gms::variation`], [`Gms::dwell`]) enter through
//! the stepper's [`Modulation`] (monomorphised: [`Uniform`], the default, is the plain
//! model): the slipping elements' targets and rates use the local levels at the predicted
//! mid-step position `theta + (h/2) omega`, the thresholds those at the step's end (the
//! error estimate's first-order relaxation those at its start); the dwell time is updated
//! after every step. The field is evaluated once per position: the contact at the state's
//! angle without the dwell ([`Modulation::at_position`]) is kept until the next commit, so
//! the end-of-step checks (the adaptive stepper's location of a transition, the
//! transitions) and the next step's start levels share one evaluation, the dwell applied
//! on top ([`Modulation::with_dwell`], the bits of [`Modulation::local`]); the fixed
//! stepper never needs the start levels. The lag law ([`crate::friction::LagLaw`]) gives
//! the rate.
//!
//! The frozen step, the commit and the transitions are also the steps of the adaptive GMS
//! stepper ([`adaptive`], `stepper = "adaptive"` and the default), which chooses their lengths
//! and places the transitions inside them, and takes a step with every element stuck (a
//! linear contact, its Jacobian exact) with RODAS3 instead of ROS2 or, below the guards of
//! `gms/stuck_exact.rs`, advances it exactly, and one with elements
//! slipping with RODAS3 on the state with their forces in it (`gms/slipping.rs`); this fixed
//! sub-step is `stepper = "fixed"`, ROS2 throughout.

// the element state is parallel fixed-size arrays, indexed together
#![allow(clippy::needless_range_loop)]

use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED, State};
use crate::friction::stribeck::exp_neg;
use crate::friction::{
    BristleFriction, ElementLaw, Gms, Levels, LocalContact, MAX_ELEMENTS, Modulation, Uniform,
    asperity_multiplier,
};
use crate::stepping::chain::Chain;
use crate::stepping::rodas3::rodas3_step;
use crate::stepping::{Observation, PlantStepper, ros2_step};

mod frozen;
mod slipping;
mod stuck_exact;
use frozen::{Frozen, Relaxation};

/// One frozen-mode step ([`GmsStepper::frozen_step_with`]).
#[derive(Debug, Clone, Copy)]
struct FrozenStep {
    /// `[i, theta, omega, z]` at the end, `z` the angle increment.
    next: State,
    /// The element forces at the end, N m.
    forces: [f64; MAX_ELEMENTS],
    /// The chain's states `[u_a, y_s]` at the end, and their error estimate (the step's
    /// state unchanged and 0 with the chain off).
    chain: [f64; 2],
    chain_estimate: [f64; 2],
    /// The difference to a first-order solution, `[i, theta, omega, z]`: ROS2's embedded
    /// estimate plus the motor's response to the slipping elements' first-order mean force
    /// (their relaxation at the start speed instead of the mid-step one).
    estimate: State,
    /// `|sum_slipping (F_i - F_i^(1))|` at the end, the same first-order difference of the
    /// slipping elements' forces, N m.
    force_error: f64,
}

/// `k_i / sum_j k_j` per element (forward side; both sides' shares are equal under either law).
fn stiffness_shares(model: &Gms) -> [f64; MAX_ELEMENTS] {
    let k = model.element_stiffness(1.0);
    let total: f64 = k.iter().sum();
    k.map(|ki| ki / total)
}

/// Fixed-sub-step stepper of the GMS model with sub-step `h`, its contact given by `M`
/// ([`Uniform`]: the nominal levels everywhere); starts at rest, every element stuck and
/// unloaded.
#[derive(Debug, Clone)]
pub struct GmsStepper<M: Modulation = Uniform> {
    motor: Motor,
    model: Gms,
    /// The nominal contact (the model's levels and `K_s`).
    nominal: LocalContact,
    modulation: M,
    /// The contact at the current angle without the dwell ([`Modulation::at_position`]),
    /// once evaluated there (cleared by every commit): the end-of-step checks and the next
    /// step's start levels share one evaluation of the position field.
    at_here: Option<LocalContact>,
    /// The lowest levels any position and dwell give, N m ([`Gms::lowest_levels`]).
    lowest: Levels,
    n: usize,
    alpha: [f64; MAX_ELEMENTS],
    /// `k_i` per side ([`Gms::element_stiffness`]).
    k_forward: [f64; MAX_ELEMENTS],
    k_backward: [f64; MAX_ELEMENTS],
    /// `k_i / sum_j k_j` (equal-force law; the equal-stiffness share is `stuck / N`).
    share: [f64; MAX_ELEMENTS],
    h: f64,
    /// `[i, theta, omega, z]`, `z` = 0 between sub-steps.
    x: State,
    force: [f64; MAX_ELEMENTS],
    /// Stuck elements: `theta - anchor_i`, rad.
    deflection: [f64; MAX_ELEMENTS],
    /// 0 stuck, `+-1` slipping in that direction.
    slip: [f64; MAX_ELEMENTS],
    multiplier: [f64; MAX_ELEMENTS],
    sticks: [u64; MAX_ELEMENTS],
    /// The amplifier's and the sensor's lags ([`crate::stepping::chain`]; the adaptive
    /// stepper's only, off on the fixed step) and their states `[u_a, y_s]` (V, mm).
    chain: Chain,
    chain_state: [f64; 2],
}

impl GmsStepper {
    /// A stepper at rest with sub-step `h` (s) on the uniform contact (the model's
    /// `variation` and `dwell` are not applied: [`GmsStepper::with_modulation`] with
    /// [`Gms::modulation`] applies them); `model` assumed validated.
    pub fn new(motor: Motor, model: Gms, h: f64) -> Self {
        Self::with_modulation(motor, model, Uniform, h)
    }
}

impl<M: Modulation> GmsStepper<M> {
    /// A stepper at rest with sub-step `h` (s), its contact given by `modulation` (from
    /// [`Gms::modulation`] for the model's own variation and dwell); `model` assumed
    /// validated.
    pub fn with_modulation(motor: Motor, model: Gms, modulation: M, h: f64) -> Self {
        let n = model.elements.clamp(1, MAX_ELEMENTS);
        let a = model.asperity_spread;
        let nominal = LocalContact {
            levels: model.levels,
            stiffness_forward: model.stiffness_forward,
            stiffness_backward: model.stiffness_backward,
        };
        GmsStepper {
            motor,
            model,
            nominal,
            modulation,
            at_here: None,
            lowest: model.lowest_levels(),
            n,
            alpha: model.alphas(),
            k_forward: model.element_stiffness(1.0),
            k_backward: model.element_stiffness(-1.0),
            share: stiffness_shares(&model),
            h,
            x: State::zeros(),
            force: [0.0; MAX_ELEMENTS],
            deflection: [0.0; MAX_ELEMENTS],
            slip: [0.0; MAX_ELEMENTS],
            multiplier: std::array::from_fn(|i| asperity_multiplier(model.seed, i, 0, a)),
            sticks: [0; MAX_ELEMENTS],
            chain: Chain::off(),
            chain_state: [0.0; 2],
        }
    }

    /// The state `[i, theta, omega, 0]`.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// The chain's states `[u_a, y_s]` (V, mm; meaningful while its lag is on).
    pub fn chain_state(&self) -> [f64; 2] {
        self.chain_state
    }

    /// The element forces `F_i`, N m (the first `N`).
    pub fn forces(&self) -> &[f64] {
        &self.force[..self.n]
    }

    /// How many elements are stuck.
    pub fn stuck(&self) -> usize {
        self.slip[..self.n].iter().filter(|s| **s == 0.0).count()
    }

    /// The contact's levels at motor angle `angle` (rad), N m: the nominal ones on a
    /// [`Uniform`] contact.
    #[inline(always)]
    pub fn levels_at(&self, angle: f64) -> Levels {
        self.modulation.local(&self.nominal, angle).levels
    }

    /// The contact's modulation (its dwell time, for one).
    pub fn modulation(&self) -> &M {
        &self.modulation
    }

    /// The contact at the current angle without the dwell, evaluated at most once per
    /// position (kept in `at_here`).
    #[inline(always)]
    pub(crate) fn contact_here(&mut self) -> LocalContact {
        match self.at_here {
            Some(c) => c,
            None => {
                let c = self.modulation.at_position(&self.nominal, self.x[ANGLE]);
                self.at_here = Some(c);
                c
            }
        }
    }

    /// The local levels at the current state with the current dwell, N m:
    /// [`Self::levels_at`] of its angle, bit for bit (from `at_here` if it was kept,
    /// [`Self::contact_here`], else evaluated now).
    #[inline(always)]
    fn start_levels(&self) -> Levels {
        match &self.at_here {
            Some(c) => self.modulation.with_dwell(c).levels,
            None => self.levels_at(self.x[ANGLE]),
        }
    }

    /// After a committed step of `h` s: the dwell time (stuck: `|omega| <= stuck_speed` at
    /// the step's end).
    #[inline(always)]
    fn after_step(&mut self, h: f64) {
        let stuck = self.modulation.stuck_at(self.x[SPEED]);
        self.modulation.after_substep(stuck, h);
    }

    /// The lowest Coulomb level any position gives on side `s` (forward for `s >= 0`), N m.
    #[inline(always)]
    fn lowest_coulomb_side(&self, s: f64) -> f64 {
        self.lowest.side(s).0
    }

    /// Stuck element `i`'s spring force once the angle has moved `increment` rad from the
    /// state's: `k_i d` on the side of its deflection `d` there, N m.
    #[inline(always)]
    fn spring_force(&self, i: usize, increment: f64) -> f64 {
        let d = self.deflection[i] + increment;
        self.stiffness(i, d) * d
    }

    /// `forces` with every stuck element's force its [`Self::spring_force`] after the angle
    /// moved `increment` rad.
    #[inline(always)]
    fn with_stuck_forces(
        &self,
        mut forces: [f64; MAX_ELEMENTS],
        increment: f64,
    ) -> [f64; MAX_ELEMENTS] {
        for i in 0..self.n {
            if self.slip[i] == 0.0 {
                forces[i] = self.spring_force(i, increment);
            }
        }
        forces
    }

    /// Element `i`'s stiffness on the side of its deflection `d`.
    #[inline(always)]
    fn stiffness(&self, i: usize, d: f64) -> f64 {
        if d >= 0.0 {
            self.k_forward[i]
        } else {
            self.k_backward[i]
        }
    }

    /// The stuck elements' share of `sigma1`: `stuck / N` (equal stiffness), `sum_stuck k_i
    /// / sum_j k_j` (equal force).
    #[inline(always)]
    fn damping_share(&self) -> f64 {
        match self.model.element_law {
            ElementLaw::EqualStiffness => self.stuck() as f64 / self.n as f64,
            ElementLaw::EqualForce => (0..self.n)
                .filter(|i| self.slip[*i] == 0.0)
                .map(|i| self.share[i])
                .sum(),
        }
    }

    /// One frozen-mode step of length `h` from the current state: the plant state at its end
    /// (`z` = the angle increment) and the element forces there.
    #[inline(always)]
    fn frozen_step(&self, u: f64, h: f64) -> (State, [f64; MAX_ELEMENTS]) {
        let step = self.frozen_step_with::<false, false>(u, h);
        (step.next, step.forces)
    }

    /// Whether every element is stuck: the contact is then a piecewise-linear spring and
    /// damper, and its frozen step has the exact Jacobian.
    #[inline(always)]
    pub(crate) fn all_stuck(&self) -> bool {
        self.slip[..self.n].iter().all(|s| *s == 0.0)
    }

    /// [`Self::frozen_step`] with, if `ESTIMATE`, its error estimate
    /// ([`FrozenStep::estimate`], [`FrozenStep::force_error`]); the state and forces are the
    /// same bits either way. With `THIRD_ORDER` a step with every element stuck is RODAS3's
    /// ([`rodas3_step`], third order: the stuck contact's Jacobian is exact), its estimate the
    /// difference to RODAS3's embedded second-order solution, and so is one with elements
    /// slipping ([`Self::slipping_step`]: their forces in the state); otherwise every step is
    /// ROS2's.
    #[inline(always)]
    fn frozen_step_with<const ESTIMATE: bool, const THIRD_ORDER: bool>(
        &self,
        u: f64,
        h: f64,
    ) -> FrozenStep {
        let (n, m) = (self.n, self.model);
        let mut frozen = Frozen {
            deflection: [0.0; MAX_ELEMENTS],
            index: [0; MAX_ELEMENTS],
            k_forward: &self.k_forward,
            k_backward: &self.k_backward,
            stuck: 0,
            damping: 0.0,
            offset: 0.0,
        };
        let mut slipping = false;
        let mut share = 0.0;
        for i in 0..n {
            if self.slip[i] == 0.0 {
                frozen.deflection[frozen.stuck] = self.deflection[i];
                frozen.index[frozen.stuck] = i as u8;
                frozen.stuck += 1;
                share += self.share[i];
            } else {
                frozen.offset += self.force[i];
                slipping = true;
            }
        }
        // the stuck elements' share of sigma1 (Self::damping_share, without a second pass)
        if m.element_law == ElementLaw::EqualStiffness {
            share = frozen.stuck as f64 / n as f64;
        }
        frozen.damping = m.bristle_damping * share + m.viscous;
        if THIRD_ORDER && slipping {
            let sum = frozen.offset;
            frozen.offset = 0.0;
            return self.slipping_step(&frozen, sum, u, h);
        }
        let mut end = self.force;
        // the first-order (start-speed) relaxation's differences: of the mean, of the end
        let (mut mean_delta, mut end_delta) = (0.0, 0.0);
        if slipping {
            let omega = self.x[SPEED];
            let fe = frozen.evaluate(self.x[ANGLE], omega, 0.0);
            let motor_u = self.chain.voltage(&self.chain_state, u);
            let v_mid = omega + 0.5 * h * self.motor.rate(&self.x, motor_u, &fe)[SPEED];
            let mut mean = 0.0;
            let levels = self.levels_at(self.x[ANGLE] + 0.5 * h * omega);
            let mut mid = Relaxation::new(m.stribeck_pair_with(&levels, v_mid), &m, h);
            let mut start = if ESTIMATE {
                Relaxation::new(m.stribeck_pair_with(&self.start_levels(), omega), &m, h)
            } else {
                mid
            };
            for i in 0..n {
                let s = self.slip[i];
                if s == 0.0 {
                    continue;
                }
                let (f_end, f_mean) = mid.advance(s, self.alpha[i], self.force[i]);
                end[i] = f_end;
                mean += f_mean;
                if ESTIMATE {
                    let (first_end, first_mean) = start.advance(s, self.alpha[i], self.force[i]);
                    end_delta += f_end - first_end;
                    mean_delta += f_mean - first_mean;
                }
            }
            frozen.offset = mean;
        }
        let (next, mut estimate, chain, chain_estimate) = if self.chain.is_active() {
            let z = Chain::join(&self.x, &self.chain_state);
            let (z_next, z_estimate) = if THIRD_ORDER {
                self.chain.rodas3_step(&self.motor, &frozen, &z, u, h)
            } else {
                self.chain.ros2_step(&self.motor, &frozen, &z, u, h)
            };
            let ((next, chain), (estimate, chain_estimate)) =
                (Chain::split(&z_next), Chain::split(&z_estimate));
            (next, estimate, chain, chain_estimate)
        } else {
            let (next, estimate) = if THIRD_ORDER {
                rodas3_step(&self.motor, &frozen, &self.x, u, h)
            } else {
                ros2_step(&self.motor, &frozen, &self.x, u, h)
            };
            (next, estimate, self.chain_state, [0.0; 2])
        };
        let end = self.with_stuck_forces(end, next[BRISTLE]);
        if ESTIMATE && slipping {
            // the first-order solution's motor sees the start-speed mean force
            let speed = -h * mean_delta * self.motor.inverse_inertia;
            estimate[SPEED] += speed;
            estimate[ANGLE] += 0.5 * h * speed;
            estimate[BRISTLE] += 0.5 * h * speed;
        }
        FrozenStep {
            next,
            forces: end,
            chain,
            chain_estimate,
            estimate,
            force_error: end_delta.abs(),
        }
    }

    /// Takes the result of [`Self::frozen_step`] as the new state.
    #[inline(always)]
    fn commit(&mut self, mut next: State, forces: [f64; MAX_ELEMENTS]) {
        let dtheta = next[BRISTLE];
        next[BRISTLE] = 0.0;
        self.x = next;
        self.at_here = None;
        for i in 0..self.n {
            if self.slip[i] == 0.0 {
                self.deflection[i] += dtheta;
            }
        }
        self.force = forces;
    }

    /// One sub-step (see the module documentation). When the slipping elements' motion
    /// reverses inside it, the reversal is placed by linear interpolation of the speed: a
    /// frozen step up to it, the speed set to 0 and those elements stuck, a frozen step of
    /// the rest (second order where the axis stops, instead of first).
    #[inline(always)]
    fn step(&mut self, u: f64) {
        let h = self.h;
        let previous = self.force;
        let omega0 = self.x[SPEED];
        let (next, forces) = self.frozen_step(u, h);
        let omega1 = next[SPEED];
        let reverses = self.slip[..self.n]
            .iter()
            .any(|s| *s != 0.0 && s * omega1 <= 0.0);
        if reverses && omega0 != omega1 {
            let fraction = omega0 / (omega0 - omega1);
            if fraction > 0.0 && fraction < 1.0 {
                let (mid, mid_forces) = self.frozen_step(u, fraction * h);
                self.commit(mid, mid_forces);
                self.x[SPEED] = 0.0;
                self.transitions(&previous, h);
                self.after_step(fraction * h);
                let (end, end_forces) = self.frozen_step(u, (1.0 - fraction) * h);
                self.commit(end, end_forces);
                self.transitions(&previous, h);
                self.after_step((1.0 - fraction) * h);
                return;
            }
        }
        self.commit(next, forces);
        self.transitions(&previous, h);
        self.after_step(h);
    }

    /// Stick/slip switches at the end of a sub-step of length `h`; `previous` the forces at
    /// its start.
    #[inline(always)]
    fn transitions(&mut self, previous: &[f64; MAX_ELEMENTS], h: f64) {
        let omega = self.x[SPEED];
        let m = self.model;
        // |s(omega)| of both sides at the local levels, computed at the first element that
        // needs it
        let mut levels = None;
        for i in 0..self.n {
            let f = self.force[i];
            if self.slip[i] != 0.0 {
                if self.slip[i] * omega <= 0.0 {
                    // the motion stopped or reversed: stick, the force unchanged
                    self.slip[i] = 0.0;
                    self.deflection[i] = f / self.stiffness(i, f);
                    self.sticks[i] += 1;
                    self.multiplier[i] =
                        asperity_multiplier(m.seed, i, self.sticks[i], m.asperity_spread);
                }
                continue;
            }
            let s = if f >= 0.0 { 1.0 } else { -1.0 };
            if s * omega <= 0.0 {
                continue;
            }
            let level = levels
                .get_or_insert_with(|| {
                    let c = self.contact_here();
                    m.stribeck_pair_with(&self.modulation.with_dwell(&c).levels, omega)
                })
                .side(s);
            let threshold = self.alpha[i] * self.multiplier[i] * level;
            if s * f < threshold {
                continue;
            }
            let before = s * previous[i];
            let rise = s * f - before;
            let crossed = if rise > 0.0 {
                ((threshold - before) / rise).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let target = s * self.alpha[i] * level;
            let r = m.slip_rate(level) * (1.0 - crossed) * h;
            self.force[i] = target + (s * threshold - target) * exp_neg(r);
            self.slip[i] = s;
        }
    }

    /// `T_f = sum F_i + (sigma1 (stuck share) + sigma2) omega`, N m.
    pub fn friction_torque(&self) -> f64 {
        let sum: f64 = self.force[..self.n].iter().sum();
        let share = self.damping_share();
        sum + (self.model.bristle_damping * share + self.model.viscous) * self.x[SPEED]
    }
}

impl<M: Modulation> PlantStepper for GmsStepper<M> {
    #[inline]
    fn advance(&mut self, u: f64, substeps: usize) {
        for _ in 0..substeps {
            self.step(u);
        }
    }

    fn observe(&self, u: f64) -> Observation {
        let sum: f64 = self.force[..self.n].iter().sum();
        let k = if sum >= 0.0 {
            self.model.stiffness_forward
        } else {
            self.model.stiffness_backward
        };
        Observation {
            angle: self.x[ANGLE],
            speed: self.x[SPEED],
            current: self
                .motor
                .current(&self.x, self.chain.voltage(&self.chain_state, u)),
            friction_torque: self.friction_torque(),
            // the equivalent presliding deflection sum F_i / K_s
            bristle: sum / k,
        }
    }
}

pub mod adaptive;

#[cfg(test)]
mod options_tests;
#[cfg(test)]
mod tests;
