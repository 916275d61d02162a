//! [`LuGrePlant`]: the right-hand side, Jacobian and `W = I - a J` solve of `N` inductive
//! plants with uniform LuGre friction on [`Lanes`], shared by the fixed-step kernel
//! ([`super::LuGreLanes`], ROS2) and the adaptive one ([`super::AdaptiveLuGreLanes`],
//! RODAS3).
//!
//! Every expression below is the scalar one of `PreparedLuGre::evaluate`, `Motor::rate`,
//! `Motor::sparse_jacobian` and `Ros2Factor`, in the same order, with branches turned into
//! selects, so each lane gets the scalar bits. The motor's torque ripple
//! ([`crate::ripple`]) is evaluated only when a lane has one, and selected per lane (a lane
//! without one keeps the scalar bits of no ripple).

// Lane loops index several per-lane arrays at once: an index reads clearest.
#![allow(clippy::needless_range_loop)]

use super::values::{Lanes, Mask, cos_turns, exp_neg};
use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED};
use crate::friction::{BristleFriction, PreparedLuGre};

/// The per-lane coefficients of plant and friction, as lanes.
#[derive(Debug, Clone, Copy)]
struct Coefficients<const N: usize> {
    gain_over_l: Lanes<N>,
    r_over_l: Lanes<N>,
    kb_over_l: Lanes<N>,
    torque_constant: Lanes<N>,
    inverse_inertia: Lanes<N>,
    damping_forward: Lanes<N>,
    damping_backward: Lanes<N>,
    coulomb_forward: Lanes<N>,
    coulomb_backward: Lanes<N>,
    static_forward: Lanes<N>,
    static_backward: Lanes<N>,
    stiffness_forward: Lanes<N>,
    stiffness_backward: Lanes<N>,
    bristle_damping: Lanes<N>,
    viscous: Lanes<N>,
    inverse_stribeck_velocity: Lanes<N>,
    exp_skip: Lanes<N>,
    low: Lanes<N>,
    high: Lanes<N>,
    z_scale: Lanes<N>,
    /// The lanes with a torque ripple, and its coefficients ([`crate::ripple::Ripple`]).
    rippled: Mask<N>,
    ripple_amplitude: Lanes<N>,
    ripple_turns_per_rad: Lanes<N>,
    ripple_phase_turns: Lanes<N>,
    ripple_peak_stiffness: Lanes<N>,
}

/// The state `[i, theta, omega, z]` of every lane.
#[derive(Debug, Clone, Copy)]
pub(super) struct LaneState<const N: usize>(pub(super) [Lanes<N>; 4]);

impl<const N: usize> LaneState<N> {
    /// Lane-wise `a + b`.
    #[inline(always)]
    pub(super) fn add(&self, b: &Self) -> Self {
        LaneState(std::array::from_fn(|j| self.0[j] + b.0[j]))
    }

    /// Lane-wise `a * s` (the same `s` for every entry of a lane).
    #[inline(always)]
    pub(super) fn scale(&self, s: Lanes<N>) -> Self {
        LaneState(std::array::from_fn(|j| self.0[j] * s))
    }

    /// Lane-wise `a * s`, one number for every lane.
    #[inline(always)]
    pub(super) fn times(&self, s: f64) -> Self {
        LaneState(std::array::from_fn(|j| self.0[j] * s))
    }

    /// Lane `l`'s entry `j`.
    #[inline(always)]
    pub(super) fn at(&self, j: usize, l: usize) -> f64 {
        self.0[j].0[l]
    }
}

/// The friction output the step uses (`z_rate`, `T_f` and the Jacobian terms).
pub(super) struct Eval<const N: usize> {
    z_rate: Lanes<N>,
    z_rate_d_omega: Lanes<N>,
    z_rate_d_z: Lanes<N>,
    torque: Lanes<N>,
    torque_d_omega: Lanes<N>,
    torque_d_z: Lanes<N>,
}

/// `W = I - a J` of every lane, factored by block elimination (`Ros2Factor` on lanes).
pub(super) struct LaneFactor<const N: usize> {
    a: Lanes<N>,
    inv_w_ii: Lanes<N>,
    w_i_omega: Lanes<N>,
    w_omega_i: Lanes<N>,
    w_omega_z: Lanes<N>,
    w_z_omega: Lanes<N>,
    w_omega_theta: Lanes<N>,
    angle_coupled: Mask<N>,
    any_ripple: bool,
    inv_w_zz: Lanes<N>,
    inv_schur: Lanes<N>,
}

impl<const N: usize> LaneFactor<N> {
    /// The lanes whose `W` the scalar `Ros2Factor::new` factors too (else the scalar step
    /// takes its dense-LU fallback).
    #[inline(always)]
    pub(super) fn factored(&self) -> Mask<N> {
        std::array::from_fn(|l| {
            self.inv_schur.0[l].is_finite()
                && self.inv_w_zz.0[l].is_finite()
                && self.inv_w_ii.0[l].is_finite()
        })
    }

    /// `W^-1 f` (`Ros2Factor::solve`).
    #[inline(always)]
    pub(super) fn solve(&self, f: &LaneState<N>) -> LaneState<N> {
        let [fi, ft, fo, fz] = f.0;
        let fo = if self.any_ripple {
            Lanes::select(self.angle_coupled, fo - self.w_omega_theta * ft, fo)
        } else {
            fo
        };
        let k_omega =
            (fo - self.w_omega_i * (fi * self.inv_w_ii) - self.w_omega_z * (fz * self.inv_w_zz))
                * self.inv_schur;
        let k_i = (fi - self.w_i_omega * k_omega) * self.inv_w_ii;
        let k_z = (fz - self.w_z_omega * k_omega) * self.inv_w_zz;
        let k_theta = ft + self.a * k_omega;
        LaneState([k_i, k_theta, k_omega, k_z])
    }
}

/// `N` inductive plants with uniform LuGre friction, as lanes.
#[derive(Debug, Clone, Copy)]
pub(super) struct LuGrePlant<const N: usize> {
    c: Coefficients<N>,
    /// Whether any lane has a torque ripple.
    any_ripple: bool,
}

impl<const N: usize> LuGrePlant<N> {
    /// The lanes of `motors` and `frictions`; `None` unless every motor is inductive.
    pub(super) fn new(motors: &[Motor; N], frictions: &[PreparedLuGre; N]) -> Option<Self> {
        if !motors.iter().all(|m| m.inductive) {
            return None;
        }
        let m = |f: fn(&Motor) -> f64| Lanes(std::array::from_fn(|l| f(&motors[l])));
        let fr = |f: fn(&PreparedLuGre) -> f64| Lanes(std::array::from_fn(|l| f(&frictions[l])));
        let c = Coefficients {
            gain_over_l: m(|m| m.gain_over_l),
            r_over_l: m(|m| m.r_over_l),
            kb_over_l: m(|m| m.kb_over_l),
            torque_constant: m(|m| m.torque_constant),
            inverse_inertia: m(|m| m.inverse_inertia),
            damping_forward: m(|m| m.damping_forward),
            damping_backward: m(|m| m.damping_backward),
            coulomb_forward: fr(|f| f.nominal.levels.coulomb_forward),
            coulomb_backward: fr(|f| f.nominal.levels.coulomb_backward),
            static_forward: fr(|f| f.nominal.levels.static_forward),
            static_backward: fr(|f| f.nominal.levels.static_backward),
            stiffness_forward: fr(|f| f.nominal.stiffness_forward),
            stiffness_backward: fr(|f| f.nominal.stiffness_backward),
            bristle_damping: fr(|f| f.bristle_damping),
            viscous: fr(|f| f.viscous),
            inverse_stribeck_velocity: fr(|f| f.inverse_stribeck_velocity),
            exp_skip: fr(|f| f.exp_skip),
            low: fr(|f| f.bounds.0),
            high: fr(|f| f.bounds.1),
            z_scale: fr(|f| 1e-2 * f.deflection_scale()),
            rippled: std::array::from_fn(|l| motors[l].ripple.is_active()),
            ripple_amplitude: m(|m| m.ripple.amplitude),
            ripple_turns_per_rad: m(|m| m.ripple.turns_per_rad),
            ripple_phase_turns: m(|m| m.ripple.phase_turns),
            ripple_peak_stiffness: m(|m| m.ripple.peak_stiffness),
        };
        Some(LuGrePlant {
            any_ripple: c.rippled.iter().any(|r| *r),
            c,
        })
    }

    /// The refinement test's deflection scale of every lane, rad.
    #[inline(always)]
    pub(super) fn z_scale(&self) -> Lanes<N> {
        self.c.z_scale
    }

    /// `z` projected onto every lane's invariant interval.
    #[inline(always)]
    pub(super) fn clamp_bristle(&self, x: &mut LaneState<N>) {
        x.0[BRISTLE] = x.0[BRISTLE].clamp(self.c.low, self.c.high);
    }

    /// `PreparedLuGre::evaluate` (uniform contact) on lanes.
    #[inline(always)]
    pub(super) fn evaluate(&self, omega: Lanes<N>, z: Lanes<N>) -> Eval<N> {
        let c = &self.c;
        let sigma0 = Lanes::select(
            z.test(|z| z >= 0.0),
            c.stiffness_forward,
            c.stiffness_backward,
        );
        let forward = omega.test(|v| v >= 0.0);
        let coulomb = Lanes::select(forward, c.coulomb_forward, c.coulomb_backward);
        let stat = Lanes::select(forward, c.static_forward, c.static_backward);
        // stribeck()
        let x = omega * c.inverse_stribeck_velocity;
        let t = x * x;
        let drop = (stat - coulomb) * exp_neg(t);
        let skip: Mask<N> = t.test2(c.exp_skip, |t, skip| t > skip);
        let g = Lanes::select(skip, coulomb, coulomb + drop);
        let dg = Lanes::select(
            skip,
            Lanes::splat(0.0),
            -2.0 * x * c.inverse_stribeck_velocity * drop,
        );
        let inv_g = 1.0 / g;
        let abs_v = omega.abs();
        let sign_v = omega.map(|v| ((v > 0.0) as i32 - (v < 0.0) as i32) as f64);
        let z_rate = omega - sigma0 * abs_v * z * inv_g;
        let z_rate_d_omega = 1.0 - sigma0 * z * (sign_v * g - abs_v * dg) * inv_g * inv_g;
        let z_rate_d_z = -sigma0 * abs_v * inv_g;
        // bristle_output()
        Eval {
            z_rate,
            z_rate_d_omega,
            z_rate_d_z,
            torque: sigma0 * z + c.bristle_damping * z_rate + c.viscous * omega,
            torque_d_omega: c.bristle_damping * z_rate_d_omega + c.viscous,
            torque_d_z: sigma0 + c.bristle_damping * z_rate_d_z,
        }
    }

    /// `Motor::rate` (inductive) on lanes.
    #[inline(always)]
    pub(super) fn rate(&self, x: &LaneState<N>, u: Lanes<N>, fe: &Eval<N>) -> LaneState<N> {
        let c = &self.c;
        let [i, theta, omega, _] = x.0;
        let di = c.gain_over_l * u - c.r_over_l * i - c.kb_over_l * omega;
        let d = self.damping(omega);
        // Motor::torque
        let electric = c.torque_constant * i;
        let drive = if self.any_ripple {
            let turns = theta * c.ripple_turns_per_rad + c.ripple_phase_turns - 0.25;
            let ripple = c.ripple_amplitude * cos_turns(turns);
            Lanes::select(c.rippled, electric + ripple, electric)
        } else {
            electric
        };
        let domega = (drive - d * omega - fe.torque) * c.inverse_inertia;
        LaneState([di, omega, domega, fe.z_rate])
    }

    /// `rate` of `x` with its friction evaluated there (`dynamics::rate`).
    #[inline(always)]
    pub(super) fn rate_at(&self, x: &LaneState<N>, u: Lanes<N>) -> LaneState<N> {
        let fe = self.evaluate(x.0[SPEED], x.0[BRISTLE]);
        self.rate(x, u, &fe)
    }

    #[inline(always)]
    fn damping(&self, omega: Lanes<N>) -> Lanes<N> {
        let c = &self.c;
        Lanes::select(
            omega.test(|v| v > 0.0),
            c.damping_forward,
            c.damping_backward,
        )
    }

    /// `W = I - a J` at `x` (friction evaluated there, `fe`), factored:
    /// `Motor::sparse_jacobian` (inductive) and `Ros2Factor::new` on lanes.
    #[inline(always)]
    pub(super) fn factor(&self, x: &LaneState<N>, fe: &Eval<N>, a: Lanes<N>) -> LaneFactor<N> {
        let c = &self.c;
        let d = self.damping(x.0[SPEED]);
        let ij = c.inverse_inertia;
        let current_current = -c.r_over_l;
        let current_speed = -c.kb_over_l;
        let speed_current = c.torque_constant * ij;
        let speed_speed = (-0.0 - d - fe.torque_d_omega) * ij;
        let speed_bristle = -fe.torque_d_z * ij;
        let speed_angle = if self.any_ripple {
            let turns = x.0[ANGLE] * c.ripple_turns_per_rad + c.ripple_phase_turns;
            let stiffness = c.ripple_peak_stiffness * cos_turns(turns);
            Lanes::select(c.rippled, stiffness * ij, Lanes::splat(0.0))
        } else {
            Lanes::splat(0.0)
        };
        let inv_w_ii = 1.0 / (1.0 - a * current_current);
        let w_i_omega = -a * current_speed;
        let w_omega_i = -a * speed_current;
        let w_omega_z = -a * speed_bristle;
        let w_z_omega = -a * fe.z_rate_d_omega;
        let w_zz = 1.0 - a * fe.z_rate_d_z;
        let w_omega_theta = -a * speed_angle;
        let w_oo = if self.any_ripple {
            1.0 - a * speed_speed - (a * a) * speed_angle
        } else {
            1.0 - a * speed_speed
        };
        let schur_w_zz = (w_oo - w_omega_i * w_i_omega * inv_w_ii) * w_zz - w_omega_z * w_z_omega;
        LaneFactor {
            a,
            inv_w_ii,
            w_i_omega,
            w_omega_i,
            w_omega_z,
            w_z_omega,
            w_omega_theta,
            angle_coupled: w_omega_theta.test(|w| w != 0.0),
            any_ripple: self.any_ripple,
            inv_w_zz: 1.0 / w_zz,
            inv_schur: w_zz / schur_w_zz,
        }
    }
}
