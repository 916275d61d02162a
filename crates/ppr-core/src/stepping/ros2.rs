//! The ROS2 step shared by the bristle steppers.
//!
//! Bristle models (LuGre, elasto-plastic, no friction) are advanced by ROS2, the two-stage
//! L-stable Rosenbrock method of Verwer, Spee, Blom and Hundsdorfer (1999):
//! `W = I - gamma h J`, `W k1 = f(x)`, `W k2 = f(x + h k1) - 2 k1`,
//! `x' = x + h (3 k1 + k2) / 2`, `gamma = 1 + 1/sqrt(2)`. It is second order for any matrix
//! `J` and, being L-stable, damps the stiff contact and armature modes at any sub-step
//! (contact stiffness up to 1e5 N m/rad, sub-steps up to 1 ms). `W` is solved by block
//! elimination on the Jacobian's fixed sparsity ([`Ros2Factor`], two divides per sub-step),
//! on the stack: the loop allocates nothing, and is monomorphised over the friction model.

use super::{Ros2Factor, finite, solve_dense};
use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED, State};
use crate::friction::BristleFriction;
use nalgebra::SVector;

/// `gamma` of ROS2.
pub(crate) const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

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
pub(crate) fn linearise<F: BristleFriction>(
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
    let (low, high) = friction.deflection_bounds();
    let project = |y: &mut State| y[BRISTLE] = y[BRISTLE].clamp(low, high);
    let rate = |y: &State| {
        let fe = friction.evaluate(y[ANGLE], y[SPEED], y[BRISTLE]);
        motor.rate(y, u, &fe)
    };
    ros2_stages_of(x, h, f0, rate, solve, project)
}

/// The two stages of ROS2 on a state of `N` entries from `f0 = f(x)`: `rate` gives `f(Y)`,
/// `solve` applies `W^-1`, `project` maps the first stage's state and the result onto the
/// invariant set; the bristle steps above and [`crate::stepping::chain`].
#[inline(always)]
pub(crate) fn ros2_stages_of<const N: usize>(
    x: &SVector<f64, N>,
    h: f64,
    f0: &SVector<f64, N>,
    rate: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    solve: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    project: impl Fn(&mut SVector<f64, N>),
) -> (SVector<f64, N>, SVector<f64, N>) {
    // W = I - gamma h J is singular only if J has the eigenvalue 1/(gamma h) > 0, an
    // instability faster than the sub-step; the explicit fallback keeps the step defined.
    let k1 = solve(f0);
    let mut x1 = x + k1 * h;
    project(&mut x1);
    let rhs = rate(&x1) - k1 * 2.0;
    let k2 = solve(&rhs);
    let mut next = x + (k1 * 1.5 + k2 * 0.5) * h;
    project(&mut next);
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
