//! [`LuGreLanes`]: `N` inductive plants with uniform LuGre friction advanced together, the
//! ROS2 sub-step of [`crate::stepping::ros2_step`] written on [`Lanes`] (structure of
//! arrays: one SIMD instruction does the same operation for every trial).
//!
//! Every expression below is the scalar one of `PreparedLuGre::evaluate`, `Motor::rate`,
//! `Motor::sparse_jacobian`, `Ros2Factor` and `ros2_stages`, in the same order, with branches
//! turned into selects, so each lane gets the scalar bits (tested against single runs). The
//! motor's torque ripple ([`crate::ripple`]) is evaluated only when a lane has one, and
//! selected per lane (a lane without one keeps the scalar bits of no ripple). A
//! lane whose step the scalar code would treat specially (a singular `W`, or a step the
//! refinement test rejects) is redone by the scalar code itself from its saved state.

// Lane loops index several per-lane arrays at once: an index reads clearest.
#![allow(clippy::needless_range_loop)]

use super::values::{Lanes, Mask, cos_turns, exp_neg};
use crate::dynamics::{ANGLE, BRISTLE, Motor, SPEED, State};
use crate::friction::{BristleFriction, PreparedLuGre};
use crate::stepping::{
    GAMMA, Observation, PlantStepper, REFINE_ATOL, REFINE_RTOL, finite, refined_step, split_step,
};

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
struct LaneState<const N: usize>([Lanes<N>; 4]);

/// The friction output the step uses (`z_rate`, `T_f` and the Jacobian terms).
struct Eval<const N: usize> {
    z_rate: Lanes<N>,
    z_rate_d_omega: Lanes<N>,
    z_rate_d_z: Lanes<N>,
    torque: Lanes<N>,
    torque_d_omega: Lanes<N>,
    torque_d_z: Lanes<N>,
}

/// `N` inductive plants with uniform LuGre friction, stepped together.
#[derive(Debug, Clone)]
pub struct LuGreLanes<const N: usize> {
    motors: [Motor; N],
    frictions: [PreparedLuGre; N],
    c: Coefficients<N>,
    /// Whether any lane has a torque ripple.
    any_ripple: bool,
    h: f64,
    x: [State; N],
    refinements: [u64; N],
}

impl<const N: usize> LuGreLanes<N> {
    /// The lanes at rest with sub-step `h` (s); `None` unless every motor is inductive.
    pub fn new(motors: [Motor; N], frictions: [PreparedLuGre; N], h: f64) -> Option<Self> {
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
        Some(LuGreLanes {
            motors,
            frictions,
            any_ripple: c.rippled.iter().any(|r| *r),
            c,
            h,
            x: [State::zeros(); N],
            refinements: [0; N],
        })
    }

    /// Lane `l` as the scalar stepper sees it: its state after the sub-steps so far.
    pub fn state(&self, l: usize) -> &State {
        &self.x[l]
    }

    /// `PreparedLuGre::evaluate` (uniform contact) on lanes.
    #[inline(always)]
    fn evaluate(&self, omega: Lanes<N>, z: Lanes<N>) -> Eval<N> {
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
    fn rate(&self, x: &LaneState<N>, u: Lanes<N>, fe: &Eval<N>) -> LaneState<N> {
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

    #[inline(always)]
    fn damping(&self, omega: Lanes<N>) -> Lanes<N> {
        let c = &self.c;
        Lanes::select(
            omega.test(|v| v > 0.0),
            c.damping_forward,
            c.damping_backward,
        )
    }

    /// One sub-step of every lane of `x` under `u` (V).
    #[inline(always)]
    fn substep(&mut self, x: &mut LaneState<N>, u: Lanes<N>) {
        let c = &self.c;
        let h = self.h;
        let fe = self.evaluate(x.0[SPEED], x.0[BRISTLE]);
        let f0 = self.rate(x, u, &fe);
        // Motor::sparse_jacobian (inductive)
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
        // Ros2Factor::new
        let a = GAMMA * h;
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
        let angle_coupled = w_omega_theta.test(|w| w != 0.0);
        let any_ripple = self.any_ripple;
        let schur_w_zz = (w_oo - w_omega_i * w_i_omega * inv_w_ii) * w_zz - w_omega_z * w_z_omega;
        let inv_schur = w_zz / schur_w_zz;
        let inv_w_zz = 1.0 / w_zz;
        let solve = |f: &LaneState<N>| {
            let [fi, ft, fo, fz] = f.0;
            let fo = if any_ripple {
                Lanes::select(angle_coupled, fo - w_omega_theta * ft, fo)
            } else {
                fo
            };
            let k_omega =
                (fo - w_omega_i * (fi * inv_w_ii) - w_omega_z * (fz * inv_w_zz)) * inv_schur;
            let k_i = (fi - w_i_omega * k_omega) * inv_w_ii;
            let k_z = (fz - w_z_omega * k_omega) * inv_w_zz;
            let k_theta = ft + a * k_omega;
            LaneState([k_i, k_theta, k_omega, k_z])
        };
        // ros2_stages
        let k1 = solve(&f0);
        let mut x1 = LaneState(std::array::from_fn(|j| x.0[j] + k1.0[j] * h));
        x1.0[BRISTLE] = x1.0[BRISTLE].clamp(c.low, c.high);
        let fe1 = self.evaluate(x1.0[SPEED], x1.0[BRISTLE]);
        let r1 = self.rate(&x1, u, &fe1);
        let rhs = LaneState(std::array::from_fn(|j| r1.0[j] - k1.0[j] * 2.0));
        let k2 = solve(&rhs);
        let mut next = LaneState(std::array::from_fn(|j| {
            x.0[j] + (k1.0[j] * 1.5 + k2.0[j] * 0.5) * h
        }));
        next.0[BRISTLE] = next.0[BRISTLE].clamp(c.low, c.high);
        let estimate: [Lanes<N>; 4] = std::array::from_fn(|j| (k1.0[j] + k2.0[j]) * (0.5 * h));
        // within_tolerance, and the cases the scalar code treats apart
        // the lanes whose W the scalar code factors too (else it takes its dense-LU fallback)
        let factored: Mask<N> = std::array::from_fn(|l| {
            inv_schur.0[l].is_finite() && inv_w_zz.0[l].is_finite() && inv_w_ii.0[l].is_finite()
        });
        let mut ok = factored;
        for (j, atol) in REFINE_ATOL.iter().enumerate() {
            let scale = *atol + REFINE_RTOL * x.0[j].abs().max(next.0[j].abs());
            let error = estimate[j].abs();
            for l in 0..N {
                ok[l] &= error.0[l] <= scale.0[l];
            }
        }
        for l in 0..N {
            let z_scale = c.z_scale.0[l];
            ok[l] &= estimate[BRISTLE].0[l].abs() <= z_scale || !z_scale.is_finite();
        }
        if ok.iter().all(|ok| *ok) {
            *x = next;
            return;
        }
        for l in 0..N {
            // as in the scalar `refined_step`: a non-finite step is accepted, not split
            if ok[l] || (factored[l] && !finite(&State::from_fn(|j, _| next.0[j].0[l]))) {
                for j in 0..4 {
                    x.0[j].0[l] = next.0[j].0[l];
                }
                continue;
            }
            // a lane the scalar code treats apart: let it redo the sub-step from the state
            let mut lane = State::from_fn(|j, _| x.0[j].0[l]);
            let (motor, friction) = (&self.motors[l], &self.frictions[l]);
            self.refinements[l] += if factored[l] {
                // rejected by the refinement test: two half steps
                split_step(motor, friction, &mut lane, u.0[l], h, 0)
            } else {
                // singular W: the scalar step's dense-LU fallback
                refined_step(motor, friction, &mut lane, u.0[l], h, 0)
            };
            for j in 0..4 {
                x.0[j].0[l] = lane[j];
            }
        }
    }
}

impl<const N: usize> LuGreLanes<N> {
    /// `substeps` sub-steps of every lane, lane `l` under `u[l]` (V).
    #[inline(always)]
    fn advance_lanes(&mut self, u: &[f64; N], substeps: usize) {
        let u = Lanes(*u);
        let mut x = LaneState(std::array::from_fn(|j| {
            Lanes(std::array::from_fn(|l| self.x[l][j]))
        }));
        for _ in 0..substeps {
            self.substep(&mut x, u);
        }
        for (l, state) in self.x.iter_mut().enumerate() {
            *state = State::from_fn(|j, _| x.0[j].0[l]);
        }
    }
}

/// Several plants advanced together, each observed on its own.
pub trait LaneStepper<const N: usize> {
    /// `substeps` sub-steps, lane `l` under `u[l]` (V).
    fn advance(&mut self, u: &[f64; N], substeps: usize);
    /// Lane `l`'s state, under the voltage `u` it holds.
    fn observe(&self, l: usize, u: f64) -> Observation;
    /// Lane `l`'s refinement count.
    fn refinements(&self, l: usize) -> u64;
}

impl<const N: usize> LaneStepper<N> for LuGreLanes<N> {
    fn advance(&mut self, u: &[f64; N], substeps: usize) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above). AVX changes the width of the
            // instructions, not the IEEE results (no FMA is enabled).
            unsafe { advance_avx(self, u, substeps) };
            return;
        }
        self.advance_lanes(u, substeps);
    }

    fn observe(&self, l: usize, u: f64) -> Observation {
        let x = &self.x[l];
        let fe = self.frictions[l].evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
        Observation {
            angle: x[ANGLE],
            speed: x[SPEED],
            current: self.motors[l].current(x, u),
            friction_torque: fe.torque,
            bristle: x[BRISTLE],
        }
    }

    fn refinements(&self, l: usize) -> u64 {
        self.refinements[l]
    }
}

/// [`LuGreLanes::advance_lanes`] compiled with AVX (4 f64 per instruction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn advance_avx<const N: usize>(lanes: &mut LuGreLanes<N>, u: &[f64; N], substeps: usize) {
    lanes.advance_lanes(u, substeps);
}

/// Scalar steppers side by side: the batch of the models without a lane kernel.
impl<F: BristleFriction, const N: usize> LaneStepper<N>
    for [crate::stepping::BristleStepper<F>; N]
{
    fn advance(&mut self, u: &[f64; N], substeps: usize) {
        for _ in 0..substeps {
            for (s, u) in self.iter_mut().zip(u) {
                s.substep(*u);
            }
        }
    }

    fn observe(&self, l: usize, u: f64) -> Observation {
        PlantStepper::observe(&self[l], u)
    }

    fn refinements(&self, l: usize) -> u64 {
        PlantStepper::refinements(&self[l])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::LuGre;
    use crate::plant::Plant;
    use crate::stepping::BristleStepper;

    #[test]
    fn the_kernel_with_and_without_avx_equals_scalar_steppers() {
        let motor = Motor::new(&Plant::paper());
        let frictions: [PreparedLuGre; 4] = std::array::from_fn(|l| {
            LuGre {
                stiffness_backward: 79.0 * (1.0 + 0.05 * l as f64),
                ..LuGre::paper()
            }
            .prepared()
        });
        let mut dispatched = LuGreLanes::new([motor; 4], frictions, 10e-6).unwrap();
        let mut plain = dispatched.clone();
        let mut scalar: [_; 4] =
            std::array::from_fn(|l| BristleStepper::new(motor, frictions[l], 10e-6));
        for k in 0..60 {
            let u: [f64; 4] =
                std::array::from_fn(|l| if (k / 5 + l) % 2 == 0 { 0.3 } else { -0.2 });
            LaneStepper::advance(&mut dispatched, &u, 400);
            plain.advance_lanes(&u, 400);
            LaneStepper::advance(&mut scalar, &u, 400);
            for l in 0..4 {
                assert_eq!(
                    dispatched.state(l),
                    scalar[l].state(),
                    "sample {k} lane {l}"
                );
                assert_eq!(plain.state(l), scalar[l].state(), "sample {k} lane {l}");
            }
        }
        // lanes with and without a torque ripple, side by side
        let rippled: [Motor; 4] = std::array::from_fn(|l| {
            Motor::new(&Plant {
                ripple_amplitude: [0.0, 0.05, -0.02, 0.0][l],
                ripple_phase: 0.3 * l as f64,
                ..Plant::paper()
            })
        });
        let mut lanes = LuGreLanes::new(rippled, frictions, 10e-6).unwrap();
        let mut scalar: [_; 4] =
            std::array::from_fn(|l| BristleStepper::new(rippled[l], frictions[l], 10e-6));
        for k in 0..60 {
            let u: [f64; 4] =
                std::array::from_fn(|l| if (k / 5 + l) % 2 == 0 { 0.3 } else { -0.2 });
            LaneStepper::advance(&mut lanes, &u, 400);
            LaneStepper::advance(&mut scalar, &u, 400);
            for l in 0..4 {
                assert_eq!(lanes.state(l), scalar[l].state(), "rippled {k} lane {l}");
            }
        }
        // an algebraic current has no kernel
        let algebraic = Motor::new(&Plant {
            inductance: 0.0,
            ..Plant::paper()
        });
        assert!(LuGreLanes::new([algebraic; 4], frictions, 10e-6).is_none());
    }
}
