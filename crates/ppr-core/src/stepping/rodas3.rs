//! RODAS3, the four-stage Rosenbrock method of Sandu et al. (1997): third order,
//! L-stable and stiffly accurate, with an embedded second-order solution; the step of the
//! adaptive stepper ([`super::adaptive`]).
//!
//! In the form of Hairer and Wanner, with `W = I - gamma h J` (the matrix ROS2 factors, with
//! this method's `gamma = 1/2`) and the stage increments `K_i`:
//!
//! * `W K_i = gamma h f(Y_i) + gamma sum_j C_ij K_j`, `Y_i = x + sum_j A_ij K_j`;
//! * `x' = x + 2 K_1 + K_3 + K_4`; the error estimate is `K_4`, the difference to the
//!   embedded second-order solution.
//!
//! The second stage is evaluated at `x` (`A_2j = 0`): one Jacobian, one factorisation,
//! three evaluations of `f` and four solves per step (ROS2: two and two). L-stability
//! matters here: the stuck contact's damped mode is stiff at long steps, and an A-stable
//! method that is not L-stable (ROS3P, `R(-inf) = -0.73`) lets it ring (measured: a 3 nm
//! floor on the six paper steps whatever the tolerance). The bristle state of each stage
//! and of the result is projected onto the model's invariant interval, as in ROS2.

use super::ros2::linearise;
use super::{Ros2Factor, solve_dense};
use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED, State};
use crate::friction::BristleFriction;
use nalgebra::SVector;

/// `gamma`.
pub const GAMMA: f64 = 0.5;
/// `C_21`; `C_31`, `C_32`; `C_41`, `C_42`, `C_43` (`A_31 = A_41 = 2`, `A_43 = 1`, the other
/// `A_ij` are 0).
pub(crate) const C21: f64 = 4.0;
pub(crate) const C31: f64 = 1.0;
pub(crate) const C32: f64 = -1.0;
pub(crate) const C41: f64 = 1.0;
pub(crate) const C42: f64 = -1.0;
pub(crate) const C43: f64 = -8.0 / 3.0;

/// One RODAS3 step of length `h` from `x` under voltage `u` (V): the third-order solution
/// and the error estimate (its difference to the embedded second-order solution). `W` is
/// factored by block elimination ([`Ros2Factor`]), or by the pivoted dense LU if that meets
/// a singular pivot, as in [`super::ros2_step`].
#[inline(always)]
pub fn rodas3_step<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &State,
    u: f64,
    h: f64,
) -> (State, State) {
    let (f0, jac) = linearise(motor, friction, x, u);
    let a = GAMMA * h;
    match Ros2Factor::new(&jac, a) {
        Some(w) => stages(motor, friction, x, u, a, &f0, |f| w.solve(f)),
        None => stages(motor, friction, x, u, a, &f0, |f| solve_dense(&jac, a, f)),
    }
}

#[inline(always)]
fn stages<F: BristleFriction>(
    motor: &Motor,
    friction: &F,
    x: &State,
    u: f64,
    a: f64,
    f0: &State,
    solve: impl Fn(&State) -> State,
) -> (State, State) {
    let (low, high) = friction.deflection_bounds();
    let rate = |y: &mut State| {
        y[BRISTLE] = y[BRISTLE].clamp(low, high);
        let fe = friction.evaluate(y[ANGLE], y[SPEED], y[BRISTLE]);
        motor.rate(y, u, &fe) * a
    };
    rodas3_stages(x, a, f0, rate, solve, |y| {
        y[BRISTLE] = y[BRISTLE].clamp(low, high)
    })
}

/// The four stages of RODAS3 on a state of `N` entries from `f0 = f(x)`, with `rate` giving
/// `a f(Y)` at a stage state (which it may project), `solve` applying `W^-1` and `project`
/// applied to the result: the bristle steps above and, on the plant with its measurement and
/// actuation chain, [`crate::stepping::chain`].
#[inline(always)]
pub(crate) fn rodas3_stages<const N: usize>(
    x: &SVector<f64, N>,
    a: f64,
    f0: &SVector<f64, N>,
    rate: impl Fn(&mut SVector<f64, N>) -> SVector<f64, N>,
    solve: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    project: impl Fn(&mut SVector<f64, N>),
) -> (SVector<f64, N>, SVector<f64, N>) {
    let f1 = f0 * a;
    let k1 = solve(&f1);
    let k2 = solve(&(f1 + k1 * (GAMMA * C21)));
    let f3 = rate(&mut (x + k1 * 2.0));
    let k3 = solve(&(f3 + k1 * (GAMMA * C31) + k2 * (GAMMA * C32)));
    let f4 = rate(&mut (x + k1 * 2.0 + k3));
    let k4 = solve(&(f4 + k1 * (GAMMA * C41) + k2 * (GAMMA * C42) + k3 * (GAMMA * C43)));
    let mut next = x + k1 * 2.0 + k3 + k4;
    project(&mut next);
    (next, k4)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::{LuGre, NoFriction};
    use crate::plant::Plant;

    /// Steps of `h` for `t` s under `u` (V) from rest.
    fn run<F: BristleFriction>(friction: &F, h: f64, t: f64, u: f64) -> State {
        let motor = Motor::new(&Plant::paper());
        let mut x = State::zeros();
        for _ in 0..(t / h).round() as usize {
            x = rodas3_step(&motor, friction, &x, u, h).0;
        }
        x
    }

    /// Both stability functions at `z`, by the stages on `y' = (z / h) y` from `y = 1`.
    fn stability(z: f64) -> (f64, f64) {
        let w = 1.0 - GAMMA * z;
        let stage = |y: f64, c: f64| (GAMMA * z * y + GAMMA * c) / w;
        let k1 = stage(1.0, 0.0);
        let k2 = stage(1.0, C21 * k1);
        let k3 = stage(1.0 + 2.0 * k1, C31 * k1 + C32 * k2);
        let k4 = stage(1.0 + 2.0 * k1 + k3, C41 * k1 + C42 * k2 + C43 * k3);
        let third = 1.0 + 2.0 * k1 + k3 + k4;
        (third, third - k4)
    }

    #[test]
    fn third_order_with_a_second_order_estimate_and_l_stable() {
        for z in [4e-2, -4e-2] {
            let local = |z: f64| {
                let (third, second) = stability(z);
                ((third - z.exp()).abs(), (second - z.exp()).abs())
            };
            let ((t1, s1), (t2, s2)) = (local(z), local(0.5 * z));
            let (order3, order2) = ((t1 / t2).log2(), (s1 / s2).log2());
            assert!(
                (3.8..4.3).contains(&order3),
                "solution: local order {order3} at z = {z}"
            );
            assert!(
                (2.8..3.3).contains(&order2),
                "embedded: local order {order2} at z = {z}"
            );
        }
        for z in [-1e3, -1e6, -1e9] {
            let (third, second) = stability(z);
            assert!(
                third.abs() < 1e-2 && second.abs() < 1e-2,
                "R({z}) = {third}, {second}"
            );
        }
    }

    #[test]
    fn it_is_third_order_on_the_plant_and_converges_with_friction() {
        let reference = run(&NoFriction, 0.5e-6, 0.02, 0.5)[ANGLE];
        let e1 = (run(&NoFriction, 80e-6, 0.02, 0.5)[ANGLE] - reference).abs();
        let e2 = (run(&NoFriction, 40e-6, 0.02, 0.5)[ANGLE] - reference).abs();
        let order = (e1 / e2).log2();
        assert!(
            (2.7..3.4).contains(&order),
            "order {order}, errors {e1:e} {e2:e}"
        );
        let lugre = LuGre::paper().prepared();
        let fine = run(&lugre, 1e-6, 0.05, 1.0)[ANGLE];
        let coarse = run(&lugre, 20e-6, 0.05, 1.0)[ANGLE];
        assert!((coarse - fine).abs() < 1e-6 * fine.abs(), "{coarse} {fine}");
    }
}
