//! The split step (`stepper = "split"`): a cheap explicit fixed sub-step for a contact that is
//! not stiff at the sub-step, for LuGre friction (uniform: no `variation`, no `dwell`) and
//! for no friction, with or without inductance.
//!
//! Each sub-step `h`, with the voltage `u` held:
//! 1. velocity predictor `w_m = omega + h/2 a`, `a` the previous sub-step's mean acceleration
//!    (0 at rest at the start);
//! 2. armature current: the exact exponential solution of `L di/dt = K_A u - R i - K_B w_m`
//!    for the frozen `w_m`, and its exact mean over the sub-step for the torque (with `L = 0`
//!    the algebraic `(K_A u - K_B w_m) / R`);
//! 3. LuGre bristle state: the exact exponential relaxation of
//!    `dz/dt = w_m - sigma0(z) |w_m| z / g(w_m)` for the frozen `w_m`, split at a zero crossing
//!    of `z`, where `sigma0` changes side; the mean friction is the trapezoid of
//!    `sigma0(z) z` (per piece), plus `sigma1 (z_new - z) / h`, plus `sigma2 w_m`;
//! 4. mechanics: `omega += h / J (K_T i_mean + T_r(theta_m) - D(w_m) w_m - T_f,mean)`, with
//!    the motor's torque ripple `T_r` ([`crate::ripple`], if any) at the predicted mid-step
//!    angle `theta_m = theta + h/2 omega`; `theta` by the trapezoid rule.
//!
//! It is second order in `h`, and costs one Stribeck exponential per sub-step (no Jacobian,
//! no solve).
//!
//! # Stability, checked per run ([`check_stable`])
//!
//! The mechanics is explicit. On the stuck contact (a spring `K_s`, N m/rad, with damping
//! `c`, N m s/rad, on the inertia `J`) the step is stable where, with `p = h sqrt(K_s / J)` and
//! `q = h c / J`, `q <= 1`, `p < ~1.7`, and `q` is above the scheme's own anti-damping of
//! about `p^4 / 4` (an undamped spring grows by `1 + p^4 / 8` per sub-step). A run is
//! accepted only inside that region with margins:
//! * `h sqrt(K_s,max / J) <= 0.5` ([`MAX_CONTACT_PHASE`]), `K_s,max` the larger stiffness;
//! * `h (sigma1 + sigma2 + D_max + K_T K_B / R) / J <= 0.5` ([`MAX_DAMPING_RATE`]);
//! * `h (sigma1 + sigma2 + D_min [+ K_T K_B / R if L = 0]) / J >= (h sqrt(K_s,max / J))^4`
//!   (the physical damping at least four times the anti-damping, [`ANTI_DAMPING_MARGIN`]).
//!
//! The bristle relaxation rate `sigma0 |v| / g(v)` needs no bound: its relaxation is exact
//! for the frozen speed, so `z` stays in its invariant interval and the mean friction is a
//! convex combination of values on it at any `sigma0 |v| h / g(v)`; a large rate costs
//! accuracy only in the sub-step where `z` jumps to its sliding value. The Python and CLI
//! names raise the error of [`check_stable`] (naming `substep` or
//! `plant.friction.bristle_damping` and the bound) instead of falling back to ROS2.

use crate::dynamics::{ANGLE, BRISTLE, CURRENT, Motor, SPEED, State};
use crate::error::{Error, Result};
use crate::friction::gms::portable_ln;
use crate::friction::stribeck::{exp_neg, stribeck};
use crate::friction::{BristleFriction, Friction, NoFriction, PreparedLuGre};
use crate::plant::Plant;
use crate::stepping::{Observation, PlantStepper};

/// Largest `h sqrt(K_s,max / J)` accepted (the step is unstable beyond about 1.7).
pub const MAX_CONTACT_PHASE: f64 = 0.5;
/// Largest `h c_max / J` accepted, `c_max = sigma1 + sigma2 + D_max + K_T K_B / R` (the step
/// is unstable beyond 1).
pub const MAX_DAMPING_RATE: f64 = 0.5;
/// Least ratio of the physical damping per sub-step `q = h c_min / J` to the scheme's
/// anti-damping `p^4 / 4`, `p = h sqrt(K_s,max / J)`.
pub const ANTI_DAMPING_MARGIN: f64 = 4.0;

/// `(1 - e^-x) / x` for `x >= 0`: a Taylor polynomial below 1/16 (first omitted term
/// below 5e-18), else from [`exp_neg`] (portable).
#[inline(always)]
pub(crate) fn relaxation_mean(x: f64) -> f64 {
    if x < 0.0625 {
        1.0 - x
            * (1.0 / 2.0
                - x * (1.0 / 6.0
                    - x * (1.0 / 24.0
                        - x * (1.0 / 120.0
                            - x * (1.0 / 720.0
                                - x * (1.0 / 5040.0 - x * (1.0 / 40320.0 - x / 362880.0)))))))
    } else {
        (1.0 - exp_neg(x)) / x
    }
}

/// The friction as the split step sees it.
pub trait SplitContact: Copy {
    /// The bristle state after `h` s at the frozen speed `v` (rad/s) from `z` (rad), and the
    /// mean friction torque over the sub-step, N m.
    fn relax(&self, z: f64, v: f64, h: f64, inv_h: f64) -> (f64, f64);
    /// `T_f` at speed `omega` (rad/s) and state `z` (rad), N m (for the record).
    fn torque(&self, omega: f64, z: f64) -> f64;
}

impl SplitContact for NoFriction {
    #[inline(always)]
    fn relax(&self, z: f64, _v: f64, _h: f64, _inv_h: f64) -> (f64, f64) {
        (z, 0.0)
    }
    fn torque(&self, _omega: f64, _z: f64) -> f64 {
        0.0
    }
}

impl SplitContact for PreparedLuGre {
    #[inline(always)]
    fn relax(&self, z0: f64, v: f64, h: f64, inv_h: f64) -> (f64, f64) {
        let c = &self.nominal;
        let (g, _) = stribeck(
            c.levels.side(v),
            self.inverse_stribeck_velocity,
            v,
            self.exp_skip,
        );
        let rate = v.abs() / g;
        // the side z is on, or heads to from z = 0 (sigma0 is forward for z >= 0)
        let forward = z0 > 0.0 || (z0 == 0.0 && v >= 0.0);
        let (s_a, s_b) = if forward {
            (c.stiffness_forward, c.stiffness_backward)
        } else {
            (c.stiffness_backward, c.stiffness_forward)
        };
        let lambda_a = s_a * rate;
        // z0 + (z_inf - z0)(1 - e^(-lambda h)), z_inf = v / lambda, without dividing by lambda
        let z_end = z0 + h * (v - lambda_a * z0) * relaxation_mean(lambda_a * h);
        let crosses = z0 * v < 0.0 && (z_end == 0.0 || (z_end > 0.0) != (z0 > 0.0));
        let (z1, stiff_mean) = if crosses {
            // z = z_inf + (z0 - z_inf) e^(-lambda_a t) is 0 at t_c = ln(1 + |z0| / |z_inf|) / lambda_a
            let t_c = (portable_ln(1.0 + z0.abs() * s_a / g) / lambda_a).clamp(0.0, h);
            let tau = h - t_c;
            let z1 = tau * v * relaxation_mean(s_b * rate * tau);
            (z1, 0.5 * (t_c * s_a * z0 + tau * s_b * z1) * inv_h)
        } else {
            (z_end, 0.5 * s_a * (z0 + z_end))
        };
        let (low, high) = self.bounds;
        let z1 = z1.clamp(low, high);
        let mean = stiff_mean + self.bristle_damping * (z1 - z0) * inv_h + self.viscous * v;
        (z1, mean)
    }

    fn torque(&self, omega: f64, z: f64) -> f64 {
        self.evaluate(0.0, omega, z).torque
    }
}

/// The split stepper with contact `C` ([`NoFriction`] or uniform [`PreparedLuGre`]), sub-step
/// `h`; starts at rest.
#[derive(Debug, Clone)]
pub struct SplitStepper<C: SplitContact> {
    motor: Motor,
    contact: C,
    h: f64,
    inv_h: f64,
    /// `exp(-h R / L)` and `(1 - exp(-h R / L)) / (h R / L)` (0 and 1 with `L = 0`).
    decay: f64,
    mean_decay: f64,
    x: State,
    /// The previous sub-step's mean acceleration, rad/s^2.
    acceleration: f64,
}

impl<C: SplitContact> SplitStepper<C> {
    /// A stepper at rest with sub-step `h` (s); the caller has checked [`check_stable`].
    pub fn new(motor: Motor, contact: C, h: f64) -> Self {
        let r = motor.electrical_rate() * h;
        SplitStepper {
            motor,
            contact,
            h,
            inv_h: 1.0 / h,
            decay: exp_neg(r),
            mean_decay: relaxation_mean(r),
            x: State::zeros(),
            acceleration: 0.0,
        }
    }

    /// The state `[i, theta, omega, z]`.
    pub fn state(&self) -> &State {
        &self.x
    }
}

impl<C: SplitContact> PlantStepper for SplitStepper<C> {
    #[inline]
    fn advance(&mut self, u: f64, substeps: usize) {
        let m = self.motor;
        let (h, half_h, inv_h) = (self.h, 0.5 * self.h, self.inv_h);
        let (mut i, mut theta, mut omega, mut z) = (
            self.x[CURRENT],
            self.x[ANGLE],
            self.x[SPEED],
            self.x[BRISTLE],
        );
        let mut a = self.acceleration;
        let drive = m.gain_over_r * u;
        for _ in 0..substeps {
            let w_m = omega + half_h * a;
            let steady = drive - m.kb_over_r * w_m;
            let current_mean = if m.inductive {
                let d = i - steady;
                i = steady + d * self.decay;
                steady + d * self.mean_decay
            } else {
                steady
            };
            let (z1, friction) = self.contact.relax(z, w_m, h, inv_h);
            let damping = if w_m > 0.0 {
                m.damping_forward
            } else {
                m.damping_backward
            };
            let drive = m.torque(current_mean, theta + half_h * omega);
            a = (drive - damping * w_m - friction) * m.inverse_inertia;
            let omega1 = omega + h * a;
            theta += half_h * (omega + omega1);
            omega = omega1;
            z = z1;
        }
        self.x = State::new(i, theta, omega, z);
        self.acceleration = a;
    }

    fn observe(&self, u: f64) -> Observation {
        let x = &self.x;
        Observation {
            angle: x[ANGLE],
            speed: x[SPEED],
            current: self.motor.current(x, u),
            friction_torque: self.contact.torque(x[SPEED], x[BRISTLE]),
            bristle: x[BRISTLE],
        }
    }
}

/// Checks the stability bounds of the module docs for `plant` (validated, friction accepted
/// by the capability table of [`crate::Stepper::check`]) at sub-step `h` (s, the one used). The error names `substep` (for
/// the stiffness and damping bounds) or `plant.friction.bristle_damping` (too little damping
/// for the scheme's anti-damping), with the bound.
pub fn check_stable(plant: &Plant, h: f64) -> Result<()> {
    let j = plant.inertia;
    let (stiffness, side, added) = match &plant.friction {
        Friction::LuGre(m) => {
            let side = if m.stiffness_forward >= m.stiffness_backward {
                "forward"
            } else {
                "backward"
            };
            (
                m.stiffness_forward.max(m.stiffness_backward),
                side,
                m.bristle_damping + m.viscous,
            )
        }
        _ => (0.0, "", 0.0),
    };
    let electrical = plant.torque_constant * plant.back_emf_constant / plant.resistance;
    // the torque ripple is a spring too, of stiffness up to |A| 2 pi / p
    let stiffness = stiffness + crate::ripple::Ripple::new(plant).peak_stiffness();
    let phase = h * (stiffness / j).sqrt();
    if phase > MAX_CONTACT_PHASE {
        return Err(Error::invalid(
            "substep",
            h,
            format!(
                "<= {:e} s for stepper=\"split\" with this contact: h sqrt(K_s / J) = {phase:.3} \
                 must be <= {MAX_CONTACT_PHASE} (K_s = plant.friction.stiffness_{side} plus the \
                 torque ripple's 2 pi |A| / p = {stiffness:e} N m/rad, J = plant.inertia = {j:e} N m s^2; the explicit \
                 mechanics is unstable beyond about 1.7). Use stepper=\"fixed\" for a stiff \
                 contact",
                MAX_CONTACT_PHASE * (j / stiffness).sqrt()
            ),
        ));
    }
    let most = added + plant.damping_forward.max(plant.damping_backward) + electrical;
    let rate = h * most / j;
    if rate > MAX_DAMPING_RATE {
        return Err(Error::invalid(
            "substep",
            h,
            format!(
                "<= {:e} s for stepper=\"split\": h c / J = {rate:.3} must be <= \
                 {MAX_DAMPING_RATE}, c = sigma1 + sigma2 + D_max + K_T K_B / R = {most:e} \
                 N m s/rad (plant.friction.bristle_damping, viscous, plant.damping_*, back \
                 EMF). Use stepper=\"fixed\"",
                MAX_DAMPING_RATE * j / most
            ),
        ));
    }
    let least = added
        + plant.damping_forward.min(plant.damping_backward)
        + if plant.inductance > 0.0 {
            0.0
        } else {
            electrical
        };
    let anti = ANTI_DAMPING_MARGIN * phase.powi(4) / 4.0;
    if stiffness > 0.0 && h * least / j < anti {
        let bristle = match &plant.friction {
            Friction::LuGre(m) => m.bristle_damping,
            _ => 0.0,
        };
        return Err(Error::invalid(
            "plant.friction.bristle_damping",
            bristle,
            format!(
                "large enough for stepper=\"split\" at substep {h:e} s: the contact's damping \
                 c = sigma1 + sigma2 + D_min = {least:e} N m s/rad gives h c / J = {:.3e}, \
                 below (h sqrt(K_s / J))^4 = {anti:.3e}, the bound that keeps the scheme's \
                 anti-damping a quarter of the physical damping. Use a shorter substep or \
                 stepper=\"fixed\"",
                h * least / j
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
