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
//! step advances `[i, theta, omega, z, S, P]` by RODAS3 ([`rodas3_stages`]) with the exact
//! Jacobian (the contact uniform along the travel: `sigma` depends on `omega` alone) and
//! recovers each element's force from `S` and `P`; RODAS3 is linear in the forces' rows, so
//! these are the forces RODAS3 gives on the state with every element's force in it. Its
//! estimate is RODAS3's embedded one: of `[i, theta, omega, z]`, and of the forces (the
//! largest of `|e_S|` and each element's `|e_P F_i(0) + alpha_i e_G|`, N m).
//!
//! `W = I - gamma h J` is solved by eliminating the two force rows, whose diagonal is
//! `1 + gamma h r` and which couple only to the speed (`dS'/domega`, `dP'/domega`): the
//! speed's row of the plant's Jacobian takes `-gamma h J^-1 dS'/domega / (1 + gamma h r)`
//! and [`Ros2Factor`] solves the plant's four rows as in every other RODAS3 step.

// the element state is parallel fixed-size arrays, indexed together
#![allow(clippy::needless_range_loop)]

use super::frozen::Frozen;
use super::{FrozenStep, GmsStepper};
use crate::dynamics::{ANGLE, BRISTLE, SPEED, State};
use crate::friction::{BristleFriction, Modulation};
use crate::stepping::rodas3::{GAMMA, rodas3_stages};
use crate::stepping::{Ros2Factor, solve_dense};
use nalgebra::SVector;

/// `[i, theta, omega, z, S, P]`.
type Slipping = SVector<f64, 6>;
/// The slipping elements' summed force `S`, N m.
const SUM: usize = 4;
/// The decay `P` of a slipping element's initial force.
const DECAY: usize = 5;

/// The plant's part of a [`Slipping`] state.
#[inline(always)]
fn plant(y: &Slipping) -> State {
    State::new(y[0], y[1], y[2], y[3])
}

impl<M: Modulation> GmsStepper<M> {
    /// Whether a step with elements slipping is RODAS3's ([`Self::slipping_step`]): the
    /// contact uniform along the travel (a position field would put `dsigma/dtheta` in the
    /// Jacobian) and the measurement and actuation chain off.
    #[inline(always)]
    pub(super) fn slipping_third_order(&self) -> bool {
        !self.chain.is_active() && !self.modulation.varies_with_position()
    }

    /// The RODAS3 step of length `h` under `u` (V) from the current state, `frozen` the stuck
    /// elements (its `offset` 0) and `sum` the slipping elements' summed force `S_0` (N m).
    #[inline(always)]
    pub(super) fn slipping_step(&self, frozen: &Frozen, sum: f64, u: f64, h: f64) -> FrozenStep {
        let (n, m, motor) = (self.n, &self.model, &self.motor);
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
        let drop = stat - coulomb;
        // sigma, r and the force rates at speed omega
        let relax = |omega: f64| {
            let (e, slope) = m.stribeck_decay_and_slope(omega);
            let level = coulomb + drop * e;
            let level_slope = drop * slope;
            let (rate, rate_slope) = m.slip_rate_and_slope(level, level_slope);
            (level, level_slope, rate, rate_slope)
        };
        let a = GAMMA * h;
        let ij = motor.inverse_inertia;
        let rate = |y: &mut Slipping| {
            let p = plant(y);
            let mut fe = frozen.evaluate(p[ANGLE], p[SPEED], p[BRISTLE]);
            fe.torque += y[SUM];
            let fx = motor.rate(&p, u, &fe);
            let (level, _, r, _) = relax(p[SPEED]);
            Slipping::new(
                fx[0],
                fx[1],
                fx[2],
                fx[3],
                r * (side * alphas * level - y[SUM]),
                -r * y[DECAY],
            ) * a
        };
        let mut fe = frozen.evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
        fe.torque += sum;
        let fx = motor.rate(&x, u, &fe);
        let mut jac = motor.sparse_jacobian(&x, &fe);
        let (level, level_slope, r, rate_slope) = relax(x[SPEED]);
        // dS'/domega and dP'/domega at the start (P = 1)
        let sum_slope =
            rate_slope * (side * alphas * level - sum) + r * side * alphas * level_slope;
        let decay_slope = -rate_slope;
        let inverse_diagonal = 1.0 / (1.0 + a * r);
        let coupling = a * ij * inverse_diagonal;
        jac.speed_speed -= coupling * sum_slope;
        let f0 = Slipping::new(
            fx[0],
            fx[1],
            fx[2],
            fx[3],
            r * (side * alphas * level - sum),
            -r,
        );
        let mut y0 = Slipping::zeros();
        y0.fixed_rows_mut::<4>(0).copy_from(&x);
        y0[SUM] = sum;
        y0[DECAY] = 1.0;
        let solve_with = |r6: &Slipping, plant_solve: &dyn Fn(&State) -> State| {
            let mut rx = plant(r6);
            rx[SPEED] -= coupling * r6[SUM];
            let kx = plant_solve(&rx);
            let k_sum = (r6[SUM] + a * sum_slope * kx[SPEED]) * inverse_diagonal;
            let k_decay = (r6[DECAY] + a * decay_slope * kx[SPEED]) * inverse_diagonal;
            Slipping::new(kx[0], kx[1], kx[2], kx[3], k_sum, k_decay)
        };
        let (next, estimate) = match Ros2Factor::new(&jac, a) {
            Some(w) => rodas3_stages(
                &y0,
                a,
                &f0,
                rate,
                |r6| solve_with(r6, &|f| w.solve(f)),
                |_| {},
            ),
            None => rodas3_stages(
                &y0,
                a,
                &f0,
                rate,
                |r6| solve_with(r6, &|f| solve_dense(&jac, a, f)),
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
                let d = self.deflection[i] + dtheta;
                forces[i] = self.stiffness(i, d) * d;
            }
        }
        FrozenStep {
            next: plant(&next),
            forces,
            chain: self.chain_state,
            chain_estimate: [0.0; 2],
            estimate: plant(&estimate),
            force_error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Motor;
    use crate::friction::Gms;
    use crate::plant::Plant;

    /// A contact with elements 0 and 1 slipping forward at `speed`, 2 and 3 stuck.
    fn slipping(model: Gms, speed: f64) -> GmsStepper {
        let plant = Plant::paper();
        let mut s = GmsStepper::new(Motor::new(&plant), model, 1e-6);
        s.x[SPEED] = speed;
        s.x[0] = 0.3;
        s.slip[0] = 1.0;
        s.slip[1] = 1.0;
        s.force[0] = 0.5 * s.alpha[0] * 0.2;
        s.force[1] = 1.2 * s.alpha[1] * 0.2;
        for i in 2..4 {
            s.deflection[i] = 1e-5 * i as f64;
            s.force[i] = s.stiffness(i, s.deflection[i]) * s.deflection[i];
        }
        s
    }

    /// `n` chained steps of `h / n` of `step`, no transitions.
    fn chained(
        s: &GmsStepper,
        h: f64,
        n: usize,
        step: impl Fn(&GmsStepper, f64) -> FrozenStep,
    ) -> (State, [f64; crate::friction::MAX_ELEMENTS]) {
        let mut c = s.clone();
        let mut angle = 0.0;
        for _ in 0..n {
            let r = step(&c, h / n as f64);
            angle += r.next[BRISTLE];
            c.commit(r.next, r.forces);
        }
        let mut x = c.x;
        x[BRISTLE] = angle;
        (x, c.force)
    }

    /// The adaptive stepper's frozen step (RODAS3 here: elements slipping, uniform contact).
    fn third(c: &GmsStepper, h: f64) -> FrozenStep {
        c.frozen_step_with::<true, true>(0.0, h)
    }

    /// Against ROS2's frozen step chained at 1/4096 of the step (its error far below): the
    /// speed's and the slipping forces' errors fall as `h^4` (ratio 16 per halving, at least 12), and
    /// the embedded estimate bounds them.
    #[test]
    fn the_slipping_step_is_third_order_and_its_estimate_bounds_its_error() {
        let constant = Gms {
            lag_law: crate::friction::LagLaw::ConstantRate,
            relaxation_rate: 300.0,
            ..Gms::paper()
        };
        for model in [Gms::paper(), constant] {
            let s = slipping(model, 0.05);
            assert!(s.slipping_third_order());
            let (mut last_speed, mut last_force) = (f64::NAN, f64::NAN);
            for h in [4e-4, 2e-4, 1e-4, 0.5e-4] {
                let (x, f) = chained(&s, h, 1, third);
                let (xr, fr) = chained(&s, h, 4096, |c, h| {
                    c.frozen_step_with::<false, false>(0.0, h)
                });
                let speed = (x[SPEED] - xr[SPEED]).abs();
                let force = (0..2).map(|i| (f[i] - fr[i]).abs()).fold(0.0, f64::max);
                let step = third(&s, h);
                println!(
                    "{:?} h {h:e}: speed {speed:.3e} (estimate {:.3e}), force {force:.3e} \
                     (estimate {:.3e})",
                    model.lag_law, step.estimate[SPEED], step.force_error
                );
                assert!(speed < step.estimate[SPEED].abs(), "{h:e}");
                assert!(force < step.force_error, "{h:e}");
                if h < 4e-4 {
                    assert!(last_speed / speed > 12.0, "{h:e}: {}", last_speed / speed);
                    assert!(last_force / force > 12.0, "{h:e}: {}", last_force / force);
                }
                (last_speed, last_force) = (speed, force);
            }
        }
    }

    /// The recovered element forces are RODAS3's on the state with every slipping force in
    /// it: the same step by [`rodas3_stages`] on `[i, theta, omega, z, F_0, F_1]` with a
    /// central-difference Jacobian and a dense LU (elements 0 and 1 slipping).
    #[test]
    fn the_element_forces_are_rodas3_on_the_state_with_each_force() {
        type Full = SVector<f64, 6>;
        let s = slipping(Gms::paper(), 0.05);
        let (m, motor, h, u) = (&s.model, &s.motor, 2e-4, 1.5);
        let stuck = |y: &Full| {
            let mut t = 0.0;
            for i in 2..4 {
                let d = s.deflection[i] + y[BRISTLE];
                t += s.stiffness(i, d) * d;
            }
            t + (m.bristle_damping * 0.5 + m.viscous) * y[SPEED]
        };
        let f = |y: &Full| {
            let p = plant(y);
            let fe = crate::friction::BristleEval {
                z_rate: p[SPEED],
                torque: stuck(y) + y[4] + y[5],
                ..Default::default()
            };
            let fx = motor.rate(&p, u, &fe);
            let level = m.stribeck(1.0, p[SPEED]);
            let r = m.slip_rate(level);
            Full::new(
                fx[0],
                fx[1],
                fx[2],
                fx[3],
                r * (s.alpha[0] * level - y[4]),
                r * (s.alpha[1] * level - y[5]),
            )
        };
        let y0 = Full::new(s.x[0], s.x[1], s.x[2], 0.0, s.force[0], s.force[1]);
        let mut jac = nalgebra::SMatrix::<f64, 6, 6>::zeros();
        for j in 0..6 {
            let e = 1e-7 * y0[j].abs().max(1e-3);
            let (mut up, mut down) = (y0, y0);
            up[j] += e;
            down[j] -= e;
            jac.set_column(j, &((f(&up) - f(&down)) / (2.0 * e)));
        }
        let a = GAMMA * h;
        let lu = (nalgebra::SMatrix::<f64, 6, 6>::identity() - jac * a).lu();
        let (full, _) = rodas3_stages(
            &y0,
            a,
            &f(&y0),
            |y| f(y) * a,
            |r| lu.solve(r).unwrap(),
            |_| {},
        );
        let step = s.frozen_step_with::<true, true>(u, h);
        for (i, j) in [(0, 4), (1, 5)] {
            let off = (step.forces[i] - full[j]).abs();
            println!("element {i}: {} vs {} ({off:e})", step.forces[i], full[j]);
            assert!(off < 1e-9 * full[j].abs(), "element {i}: {off:e}");
        }
        let speed = (step.next[SPEED] - full[SPEED]).abs();
        assert!(speed < 1e-9 * full[SPEED].abs(), "speed {speed:e}");
    }
}
