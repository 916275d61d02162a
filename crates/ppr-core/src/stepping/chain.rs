//! The measurement and actuation chain's bandwidths: the voltage amplifier's and the
//! position sensor's first-order lags, as two more states of the plant ODE, on the adaptive
//! steppers ([`super::adaptive`] for the bristle models, [`super::gms::adaptive`] for GMS,
//! whose frozen-mode steps take the chained state, the slipping forces' too on its RODAS3
//! steps).
//!
//! * **Amplifier** (`plant.amplifier_time_constant`, `tau_a` s): the held command `u` reaches
//!   the motor through `tau_a du_a/dt = u - u_a`, and the motor sees `K_A u_a` where it saw
//!   `K_A u` (Fig. 2(b)'s amplifier with a bandwidth of `1 / (2 pi tau_a)` Hz). `u_a` is 0 V at
//!   the start, the held voltage before the first sample.
//! * **Sensor** (`plant.sensor.time_constant`, `tau_s` s): the sensor's output follows the table
//!   through `tau_s dy_s/dt = G_r theta - y_s` (mm), and its noise and quantisation act on
//!   `y_s`; the recorded `position` stays the table's, `G_r theta`. `y_s` starts at the table's
//!   position.
//!
//! The chained state is `[i, theta, omega, z, u_a, y_s]` ([`ChainedState`]), stepped by the
//! same RODAS3 or ROS2 formulas ([`super::rodas3::rodas3_stages`],
//! [`super::ros2::ros2_stages_of`]) with the Jacobian extended by its exact chain entries:
//! `d(dx/dt)/du_a` (the motor's input column, [`Motor::input_column`]), `-1 / tau_a`,
//! `G_r / tau_s` in `theta` and `-1 / tau_s`. The amplifier feeds the plant and the sensor
//! reads it, so `W = I - a J` is block triangular and is solved by substitution: `k_a` first,
//! then the plant's four by [`Ros2Factor`] (or its dense fallback) with `a k_a` times the input
//! column added to their right-hand side, then `k_y` from `k_theta`. The error norm adds the
//! chain's two estimates: the sensor's on the position scale (the step tolerance, mm: its
//! output is what the controller reads), and the amplifier's through the current it makes,
//! on the current's scale. The bristle steppers count a `u_a` error as the current it makes
//! over the step, `K_A / R min(1, h R / L)` times it ([`Chain::step_current`]); the stall
//! current `K_A / R` would overstate a short step's by `L / (R h)`, 20x at 0.1 ms, and cost
//! steps (LuGre's six paper steps at 1 kHz: 4 926-6 506 steps against the plant's 3 388; with
//! the step's current 3 739-4 596, within the accuracy bar). The GMS stepper counts the step's
//! current too (the six steps of `GMS.paper()` replay within 0.020 nm with either lag or
//! both, `chain/replay_tests.rs`). While its slipping steps were ROS2's (the slipping forces
//! outside the state) it needed the stall current `K_A / R`: with the step's current, or ten
//! times it, or no term at all, `GMS.paper()`'s +0.1 mm step replayed 4.0 nm off (at
//! amplifier lags of 150-170 us; a slip reversal at 0.208 s), against 0.051 nm.
//! A lag of 0 is the ideal element: its state is not stepped (its increments are 0) and the
//! plant sees `u` (the sensor `G_r theta`) itself; with both lags 0 the chain is off and the
//! stepper runs its four-state step, bit for bit.

use super::rodas3::{self, rodas3_stages};
use super::ros2::{self, linearise, ros2_stages_of};
use super::{Ros2Factor, solve_dense};
use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED, SparseJacobian, State};
use crate::friction::BristleFriction;
use crate::plant::Plant;
use nalgebra::SVector;

/// The plant state with the chain's two: `[i, theta, omega, z, u_a, y_s]` (A, rad, rad/s,
/// rad, V, mm).
pub type ChainedState = SVector<f64, 6>;

/// Index of the amplifier's output `u_a` (V of command) in [`ChainedState`].
pub const AMPLIFIER: usize = 4;
/// Index of the sensor's output `y_s` (mm) in [`ChainedState`].
pub const SENSOR: usize = 5;

/// The chain's lags of one plant, as rates (`1 / tau`, 1/s; 0 for an ideal element).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    /// `1 / tau_a`, 1/s; 0: the ideal amplifier.
    amplifier_rate: f64,
    /// `1 / tau_s`, 1/s; 0: the ideal sensor.
    sensor_rate: f64,
    /// `G_r`, mm/rad.
    screw_ratio: f64,
    /// `d(dx/dt)/du_a`, the motor's input column.
    input: State,
    /// `K_A / R`, A/V: the stall current per volt of `u_a`, for the error norm.
    stall_current_per_volt: f64,
    /// `R / L`, 1/s (infinite with an algebraic current).
    electrical_rate: f64,
}

impl Chain {
    /// The chain of `plant` (assumed validated), for its `motor`.
    pub fn new(plant: &Plant, motor: &Motor) -> Self {
        let rate = |tau: f64| if tau > 0.0 { 1.0 / tau } else { 0.0 };
        Chain {
            amplifier_rate: rate(plant.amplifier_time_constant),
            sensor_rate: rate(plant.sensor.time_constant),
            screw_ratio: plant.screw_ratio,
            input: motor.input_column(),
            stall_current_per_volt: motor.stall_current(1.0),
            electrical_rate: if motor.inductive() {
                motor.electrical_rate()
            } else {
                f64::INFINITY
            },
        }
    }

    /// The chain of a plant without lags: off.
    pub fn off() -> Self {
        Chain {
            amplifier_rate: 0.0,
            sensor_rate: 0.0,
            screw_ratio: 0.0,
            input: State::zeros(),
            stall_current_per_volt: 0.0,
            electrical_rate: 0.0,
        }
    }

    /// Whether either lag is on (else the stepper runs the plain four-state step).
    #[inline(always)]
    pub fn is_active(&self) -> bool {
        self.amplifier_rate > 0.0 || self.sensor_rate > 0.0
    }

    /// Whether the amplifier has a lag.
    #[inline(always)]
    pub fn amplifier_lags(&self) -> bool {
        self.amplifier_rate > 0.0
    }

    /// Whether the sensor has a lag.
    #[inline(always)]
    pub fn sensor_lags(&self) -> bool {
        self.sensor_rate > 0.0
    }

    /// `(1 / tau_a, 1 / tau_s)`, 1/s (0 for an ideal element).
    pub(crate) fn lag_rates(&self) -> (f64, f64) {
        (self.amplifier_rate, self.sensor_rate)
    }

    /// `G_r`, mm/rad.
    pub(crate) fn screw_ratio(&self) -> f64 {
        self.screw_ratio
    }

    /// The chained state of plant state `x` and chain states `[u_a, y_s]`.
    #[inline(always)]
    pub fn join(x: &State, chain: &[f64; 2]) -> ChainedState {
        ChainedState::new(x[0], x[1], x[2], x[3], chain[0], chain[1])
    }

    /// The plant state and chain states of `z`.
    #[inline(always)]
    pub fn split(z: &ChainedState) -> (State, [f64; 2]) {
        (
            State::new(z[0], z[1], z[2], z[3]),
            [z[AMPLIFIER], z[SENSOR]],
        )
    }

    /// The chain states at rest with the table at angle `theta` (rad): `u_a` 0 V, `y_s` the
    /// table's position.
    pub fn at_rest(&self, theta: f64) -> [f64; 2] {
        [0.0, self.screw_ratio * theta]
    }

    /// The voltage the motor sees at `z` under the held command `u` (V).
    #[inline(always)]
    pub fn motor_voltage(&self, z: &ChainedState, u: f64) -> f64 {
        self.voltage(&[z[AMPLIFIER], z[SENSOR]], u)
    }

    /// The voltage the motor sees with the chain's states `chain` (`[u_a, y_s]`) under the
    /// held command `u` (V): `u_a`, or `u` itself for an ideal amplifier.
    #[inline(always)]
    pub fn voltage(&self, chain: &[f64; 2], u: f64) -> f64 {
        if self.amplifier_lags() { chain[0] } else { u }
    }

    /// The sensor's output with the chain's states `chain`, mm; `None` for an ideal sensor
    /// (it sees the table's `G_r theta`).
    #[inline(always)]
    pub fn sensed(&self, chain: &[f64; 2]) -> Option<f64> {
        self.sensor_lags().then_some(chain[1])
    }

    /// `dz/dt` of the chain's two states at `z` under `u` (V).
    #[inline(always)]
    fn chain_rate(&self, z: &ChainedState, u: f64) -> (f64, f64) {
        self.rates(z[ANGLE], &[z[AMPLIFIER], z[SENSOR]], u)
    }

    /// `(du_a/dt, dy_s/dt)` with the table at angle `theta` (rad) and the chain's states
    /// `chain` (`[u_a, y_s]`) under `u` (V); 0 for an ideal element.
    #[inline(always)]
    pub(crate) fn rates(&self, theta: f64, chain: &[f64; 2], u: f64) -> (f64, f64) {
        let amplifier = if self.amplifier_lags() {
            self.amplifier_rate * (u - chain[0])
        } else {
            0.0
        };
        let sensor = if self.sensor_lags() {
            self.sensor_rate * (self.screw_ratio * theta - chain[1])
        } else {
            0.0
        };
        (amplifier, sensor)
    }

    /// `dz/dt` at `z` under `u` (V).
    #[inline(always)]
    fn rate<F: BristleFriction>(
        &self,
        motor: &Motor,
        friction: &F,
        z: &ChainedState,
        u: f64,
    ) -> ChainedState {
        let (x, _) = Self::split(z);
        let fe = friction.evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
        let fx = motor.rate(&x, self.motor_voltage(z, u), &fe);
        let (fa, fy) = self.chain_rate(z, u);
        Self::join(&fx, &[fa, fy])
    }

    /// `W^-1 r` for `W = I - a J` of the chained Jacobian, `plant` solving its four rows.
    #[inline(always)]
    fn solve(&self, a: f64, r: &ChainedState, plant: impl Fn(&State) -> State) -> ChainedState {
        let (rx, [ra, ry]) = Self::split(r);
        let (kx, (), k) = self.solve_around(a, &[ra, ry], &rx, |f| (plant(f), ()));
        Self::join(&kx, &k)
    }

    /// The substitution of [`Self::solve`] around a solve of the plant's rows and any rows
    /// beside them that `u_a` does not feed and `y_s` does not read (the slipping GMS
    /// forces): `k_a` from its row (`r_chain = [r_a, r_y]`), `inner` solving the plant's rows
    /// with `a k_a` times the input column added to `rx` (and returning the others'
    /// increments, `T`), then `k_y` from `k_theta`. Returns `(k_x, T, [k_a, k_y])`.
    #[inline(always)]
    pub(crate) fn solve_around<T>(
        &self,
        a: f64,
        r_chain: &[f64; 2],
        rx: &State,
        inner: impl FnOnce(&State) -> (State, T),
    ) -> (State, T, [f64; 2]) {
        let ka = r_chain[0] / (1.0 + a * self.amplifier_rate);
        let (kx, others) = inner(&(rx + self.input * (a * ka)));
        let ky = (r_chain[1] + a * self.sensor_rate * self.screw_ratio * kx[ANGLE])
            / (1.0 + a * self.sensor_rate);
        (kx, others, [ka, ky])
    }

    /// `f(z)` and the plant's Jacobian at `z` under `u`.
    #[inline(always)]
    fn linearise<F: BristleFriction>(
        &self,
        motor: &Motor,
        friction: &F,
        z: &ChainedState,
        u: f64,
    ) -> (ChainedState, SparseJacobian) {
        let (x, _) = Self::split(z);
        let (fx, jac) = linearise(motor, friction, &x, self.motor_voltage(z, u));
        let (fa, fy) = self.chain_rate(z, u);
        (Self::join(&fx, &[fa, fy]), jac)
    }

    /// The chain's part of the error norm of a step of `h` s: `u_a`'s estimate through the
    /// current it makes over the step ([`Self::step_current`]) on the current's scale
    /// (`inverse_current`, 1/A), and `y_s`'s on the position scale (`inverse_angle / G_r`,
    /// 1/mm; `inverse_angle` the angle's `1 / s_theta`); see the module documentation.
    #[inline(always)]
    pub(crate) fn error(
        &self,
        e: &[f64; 2],
        h: f64,
        inverse_current: f64,
        inverse_angle: f64,
    ) -> f64 {
        (e[0].abs() * self.step_current(h) * inverse_current)
            .max(e[1].abs() * inverse_angle / self.screw_ratio)
    }

    /// `K_A / R min(1, h R / L)`, A/V: the current a volt of `u_a` makes over a step of `h` s
    /// (the stall current with an algebraic current).
    #[inline(always)]
    fn step_current(&self, h: f64) -> f64 {
        self.stall_current_per_volt * (h * self.electrical_rate).min(1.0)
    }

    /// One RODAS3 step of length `h` from `z` under `u` (V): the third-order solution and its
    /// error estimate ([`super::rodas3::rodas3_step`] on the chained state).
    #[inline(always)]
    pub fn rodas3_step<F: BristleFriction>(
        &self,
        motor: &Motor,
        friction: &F,
        z: &ChainedState,
        u: f64,
        h: f64,
    ) -> (ChainedState, ChainedState) {
        let (f0, jac) = self.linearise(motor, friction, z, u);
        let a = rodas3::GAMMA * h;
        let (low, high) = friction.deflection_bounds();
        let project = |y: &mut ChainedState| y[BRISTLE] = y[BRISTLE].clamp(low, high);
        let rate = |y: &mut ChainedState| {
            project(y);
            self.rate(motor, friction, y, u) * a
        };
        match Ros2Factor::new(&jac, a) {
            Some(w) => rodas3_stages(
                z,
                a,
                &f0,
                rate,
                |r| self.solve(a, r, |f| w.solve(f)),
                project,
            ),
            None => rodas3_stages(
                z,
                a,
                &f0,
                rate,
                |r| self.solve(a, r, |f| solve_dense(&jac, a, f)),
                project,
            ),
        }
    }

    /// One ROS2 step of length `h` from `z` under `u` (V): the solution and its error
    /// estimate ([`super::ros2_step`] on the chained state).
    #[inline(always)]
    pub fn ros2_step<F: BristleFriction>(
        &self,
        motor: &Motor,
        friction: &F,
        z: &ChainedState,
        u: f64,
        h: f64,
    ) -> (ChainedState, ChainedState) {
        let (f0, jac) = self.linearise(motor, friction, z, u);
        let a = ros2::GAMMA * h;
        let (low, high) = friction.deflection_bounds();
        let project = |y: &mut ChainedState| y[BRISTLE] = y[BRISTLE].clamp(low, high);
        let rate = |y: &ChainedState| self.rate(motor, friction, y, u);
        match Ros2Factor::new(&jac, a) {
            Some(w) => ros2_stages_of(
                z,
                h,
                &f0,
                rate,
                |r| self.solve(a, r, |f| w.solve(f)),
                project,
            ),
            None => ros2_stages_of(
                z,
                h,
                &f0,
                rate,
                |r| self.solve(a, r, |f| solve_dense(&jac, a, f)),
                project,
            ),
        }
    }
}

#[cfg(test)]
mod replay_tests;
#[cfg(test)]
mod tests;
