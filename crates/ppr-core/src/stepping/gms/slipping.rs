//! The third-order step of a GMS contact with elements slipping ([`GmsStepper`]'s frozen step
//! on the adaptive stepper): RODAS3 with the slipping elements' forces in the ODE state.
//!
//! Every slipping element slips the way the axis moves (one that loses its direction
//! sticks), so all follow `dF_i/dt = r (s alpha_i sigma - F_i)` with one rate `r(sigma)`
//! ([`crate::friction::LagLaw`]) and one level `sigma = |s(omega)|` of side `s`. That is
//! linear in the forces with shared coefficients, so along any motion
//! `F_i(t) = P(t) F_i(0) + alpha_i G(t)`, with `P' = -r P` (`P(0) = 1`) and
//! `G' = r (s sigma - G)` (`G(0) = 0`), and the motor sees only their sum
//! `S = P S_0 + A G` (`S_0 = sum F_i(0)`, `A = sum alpha_i` over the slipping elements). The
//! step advances `[i, theta, omega, z, S, P]` (and the chain's `[u_a, y_s]` after them when
//! the amplifier or the sensor lags, [`crate::stepping::chain`]) by RODAS3
//! ([`rodas3_stages`]) with the exact Jacobian and recovers each element's force from `S`
//! and `P`. RODAS3 is linear in the forces' rows, so these are the forces RODAS3 gives on the
//! state with every element's force in it (a test checks it against that step, 1e-9). Its
//! estimate is RODAS3's embedded one: of `[i, theta, omega, z]`, of the chain, and of the
//! forces (the largest of `|e_S|` and each element's `|e_P F_i(0) + alpha_i e_G|`, N m).
//!
//! Under a position field the levels of `sigma` vary along the travel: each stage takes them
//! at its own angle (a field evaluation per stage), and the Jacobian's angle column
//! `dS'/dtheta`, `dP'/dtheta` is a forward difference of the levels (1e-7 relative; without
//! it the forces' local error is second order, a test); on a uniform contact that column
//! is 0.
//!
//! `W = I - gamma h J` is solved by eliminating the two force rows, whose diagonal is
//! `1 + gamma h r` and which couple only to the speed and the angle (`dS'/domega`,
//! `dP'/domega`, `dS'/dtheta`, `dP'/dtheta`): the speed's row of the plant's Jacobian takes
//! `-gamma h J^-1 dS'/d(omega, theta) / (1 + gamma h r)` and [`Ros2Factor`] solves the
//! plant's four rows as in every other RODAS3 step; the chain's rows are substituted around
//! that ([`Chain::solve_around`]: the amplifier feeds only the plant's rows, the sensor reads
//! only the angle).

// the element state is parallel fixed-size arrays, indexed together
#![allow(clippy::needless_range_loop)]

use super::frozen::Frozen;
use super::{FrozenStep, GmsStepper};
use crate::dynamics::{ANGLE, BRISTLE, SPEED, State};
use crate::friction::{BristleEval, BristleFriction, Modulation};
use crate::stepping::chain::Chain;
use crate::stepping::rodas3::{GAMMA, rodas3_stages};
use crate::stepping::{Ros2Factor, solve_dense};
use nalgebra::SVector;

/// The slipping elements' summed force `S`, N m, in the stepped state.
const SUM: usize = 4;
/// The decay `P` of a slipping element's initial force.
const DECAY: usize = 5;
/// The chain's `u_a` (V) and `y_s` (mm), in the state of a plant with the chain on.
const CHAIN: [usize; 2] = [6, 7];

/// The plant's part of a stepped state.
#[inline(always)]
fn plant<const N: usize>(y: &SVector<f64, N>) -> State {
    State::new(y[0], y[1], y[2], y[3])
}

/// The chain's part of a stepped state of 8 entries (`[0, 0]` for 6).
#[inline(always)]
fn chain_of<const N: usize>(y: &SVector<f64, N>) -> [f64; 2] {
    if N > CHAIN[1] {
        [y[CHAIN[0]], y[CHAIN[1]]]
    } else {
        [0.0; 2]
    }
}

/// A stepped state from its parts.
#[inline(always)]
fn join<const N: usize>(x: &State, sum: f64, decay: f64, chain: &[f64; 2]) -> SVector<f64, N> {
    let mut y = SVector::<f64, N>::zeros();
    y.fixed_rows_mut::<4>(0).copy_from(x);
    y[SUM] = sum;
    y[DECAY] = decay;
    if N > CHAIN[1] {
        y[CHAIN[0]] = chain[0];
        y[CHAIN[1]] = chain[1];
    }
    y
}

/// `W^-1 r` by eliminating the force rows (see the module documentation): their diagonal
/// `1 + a r` (`inverse_diagonal` its inverse) and their derivatives in the speed and the
/// angle, the speed row's coupling `a J^-1 / (1 + a r)`; the chain's rows around it (8
/// entries).
#[derive(Clone, Copy)]
struct Elimination<'a> {
    a: f64,
    coupling: f64,
    inverse_diagonal: f64,
    sum_slope: f64,
    decay_slope: f64,
    sum_angle: f64,
    decay_angle: f64,
    chain: &'a Chain,
}

impl Elimination<'_> {
    #[inline(always)]
    fn solve<const N: usize>(
        &self,
        r: &SVector<f64, N>,
        plant_solve: impl Fn(&State) -> State,
    ) -> SVector<f64, N> {
        let inner = |rx: &State| {
            let mut rx = *rx;
            rx[SPEED] -= self.coupling * r[SUM];
            let kx = plant_solve(&rx);
            // (a sum_slope) k_omega first: on a uniform contact the angle's term is +0
            let k_sum = (r[SUM]
                + self.a * self.sum_slope * kx[SPEED]
                + self.a * self.sum_angle * kx[ANGLE])
                * self.inverse_diagonal;
            let k_decay = (r[DECAY]
                + self.a * self.decay_slope * kx[SPEED]
                + self.a * self.decay_angle * kx[ANGLE])
                * self.inverse_diagonal;
            (kx, (k_sum, k_decay))
        };
        let (kx, (k_sum, k_decay), k_chain) = if N > CHAIN[1] {
            self.chain
                .solve_around(self.a, &chain_of(r), &plant(r), inner)
        } else {
            let (kx, others) = inner(&plant(r));
            (kx, others, [0.0; 2])
        };
        join(&kx, k_sum, k_decay, &k_chain)
    }
}

impl<M: Modulation> GmsStepper<M> {
    /// The RODAS3 step of length `h` under `u` (V) from the current state, `frozen` the stuck
    /// elements (its `offset` 0) and `sum` the slipping elements' summed force `S_0` (N m);
    /// with the measurement and actuation chain's two states when it is on.
    #[inline(always)]
    pub(super) fn slipping_step(&self, frozen: &Frozen, sum: f64, u: f64, h: f64) -> FrozenStep {
        if self.chain.is_active() {
            self.slipping_step_of::<8>(frozen, sum, u, h)
        } else {
            self.slipping_step_of::<6>(frozen, sum, u, h)
        }
    }

    /// [`Self::slipping_step`] on `[i, theta, omega, z, S, P]` (`N = 6`) or with `[u_a, y_s]`
    /// after them (`N = 8`).
    #[inline(always)]
    fn slipping_step_of<const N: usize>(
        &self,
        frozen: &Frozen,
        sum: f64,
        u: f64,
        h: f64,
    ) -> FrozenStep {
        let (n, m, motor, chain) = (self.n, &self.model, &self.motor, &self.chain);
        let x = self.x;
        let mut side = 0.0;
        let mut alphas = 0.0;
        for i in 0..n {
            if self.slip[i] != 0.0 {
                side = self.slip[i];
                alphas += self.alpha[i];
            }
        }
        let (coulomb, stat) = self.start_levels().side(side);
        let varies = self.modulation.varies_with_position();
        // sigma and r at speed omega on the levels `(T_c, T_s - T_c)` (at the start, the bits
        // of the derivatives' `stribeck_decay_and_slope` and `slip_rate_and_slope` below)
        let relax = |(coulomb, drop): (f64, f64), omega: f64| {
            let level = coulomb + drop * m.stribeck_decay(omega);
            (level, m.slip_rate(level))
        };
        let start = (coulomb, stat - coulomb);
        // the levels at angle theta (the start's on a uniform contact)
        let levels = |theta: f64| {
            if varies {
                let (c, s) = self.levels_at(theta).side(side);
                (c, s - c)
            } else {
                start
            }
        };
        // f(y) with the friction `fe` of y's plant state and sigma and r at y: the motor
        // under the stuck springs and S, S' and P', the chain's rates
        let f_with = |y: &SVector<f64, N>, fe: &BristleEval, (level, r): (f64, f64)| {
            let p = plant(y);
            let c = chain_of(y);
            let voltage = if N > CHAIN[1] {
                chain.voltage(&c, u)
            } else {
                u
            };
            let fx = motor.rate(&p, voltage, fe);
            let rates = if N > CHAIN[1] {
                let (fa, fy) = chain.rates(p[ANGLE], &c, u);
                [fa, fy]
            } else {
                [0.0; 2]
            };
            join::<N>(
                &fx,
                r * (side * alphas * level - y[SUM]),
                -r * y[DECAY],
                &rates,
            )
        };
        // the stuck springs' friction with S added
        let friction = |p: &State, sum: f64| {
            let mut fe = frozen.evaluate(p[ANGLE], p[SPEED], p[BRISTLE]);
            fe.torque += sum;
            fe
        };
        let a = GAMMA * h;
        let y0 = join::<N>(&x, sum, 1.0, &self.chain_state);
        let fe = friction(&x, sum);
        // sigma, r and their derivatives in the speed at the start
        let (e, slope) = m.stribeck_decay_and_slope(x[SPEED]);
        let (level, level_slope) = (start.0 + start.1 * e, start.1 * slope);
        let (r, rate_slope) = m.slip_rate_and_slope(level, level_slope);
        let f0 = f_with(&y0, &fe, (level, r));
        let mut jac = motor.sparse_jacobian(&x, &fe);
        // dS'/dtheta and dP'/dtheta through a position field's levels, by a forward
        // difference (1e-7 relative; 0 on a uniform contact)
        let (sum_angle, decay_angle) = if varies {
            let d = 1e-7 * x[ANGLE].abs().max(1e-3);
            let (ahead, r_ahead) = relax(levels(x[ANGLE] + d), x[SPEED]);
            let (level_angle, rate_angle) = ((ahead - level) / d, (r_ahead - r) / d);
            (
                rate_angle * (side * alphas * level - sum) + r * side * alphas * level_angle,
                -rate_angle,
            )
        } else {
            (0.0, 0.0)
        };
        let inverse_diagonal = 1.0 / (1.0 + a * r);
        let elimination = Elimination {
            a,
            coupling: a * motor.inverse_inertia * inverse_diagonal,
            inverse_diagonal,
            // dS'/domega and dP'/domega at the start (P = 1)
            sum_slope: rate_slope * (side * alphas * level - sum) + r * side * alphas * level_slope,
            decay_slope: -rate_slope,
            sum_angle,
            decay_angle,
            chain,
        };
        jac.speed_speed -= elimination.coupling * elimination.sum_slope;
        jac.speed_angle -= elimination.coupling * sum_angle;
        let rate = |y: &mut SVector<f64, N>| {
            let p = plant(y);
            f_with(y, &friction(&p, y[SUM]), relax(levels(p[ANGLE]), p[SPEED])) * a
        };
        let (next, estimate) = match Ros2Factor::new(&jac, a) {
            Some(w) => rodas3_stages(
                &y0,
                a,
                &f0,
                rate,
                |r| elimination.solve(r, |x| w.solve(x)),
                |_| {},
            ),
            None => rodas3_stages(
                &y0,
                a,
                &f0,
                rate,
                |r| elimination.solve(r, |x| solve_dense(&jac, a, x)),
                |_| {},
            ),
        };
        let (decay, sum_error, decay_error) = (next[DECAY], estimate[SUM], estimate[DECAY]);
        let shared = (next[SUM] - sum * decay) / alphas;
        let shared_error = (sum_error - sum * decay_error) / alphas;
        let mut forces = self.force;
        let mut force_error = sum_error.abs();
        let dtheta = next[BRISTLE];
        for i in 0..n {
            if self.slip[i] != 0.0 {
                forces[i] = decay * self.force[i] + self.alpha[i] * shared;
                force_error = force_error
                    .max((decay_error * self.force[i] + self.alpha[i] * shared_error).abs());
            } else {
                forces[i] = self.spring_force(i, dtheta);
            }
        }
        let chained = N > CHAIN[1];
        FrozenStep {
            next: plant(&next),
            forces,
            chain: if chained {
                chain_of(&next)
            } else {
                self.chain_state
            },
            chain_estimate: chain_of(&estimate),
            estimate: plant(&estimate),
            force_error,
        }
    }
}

#[cfg(test)]
mod tests;
