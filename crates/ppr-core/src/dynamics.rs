//! The right-hand side of the plant ODE and its Jacobian, for a bristle friction model.
//!
//! State `x = [i, theta, omega, z]`: armature current (A), motor angle (rad), speed (rad/s),
//! bristle deflection (rad). With zero inductance the current is algebraic and its row is zero.

use crate::friction::{BristleEval, BristleFriction};
use crate::plant::Plant;
use crate::ripple::Ripple;
use nalgebra::{SMatrix, SVector};

/// Plant state `[i, theta, omega, z]`.
pub type State = SVector<f64, 4>;
/// Jacobian of the right-hand side.
pub type Jacobian = SMatrix<f64, 4, 4>;

/// Index of the armature current in [`State`].
pub const CURRENT: usize = 0;
/// Index of the motor angle in [`State`].
pub const ANGLE: usize = 1;
/// Index of the motor speed in [`State`].
pub const SPEED: usize = 2;
/// Index of the bristle deflection in [`State`].
pub const BRISTLE: usize = 3;

/// The plant's coefficients, with the divisions done once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motor {
    pub(crate) inductive: bool,
    /// `K_A / L`, `R / L`, `K_B / L` (inductive case).
    pub(crate) gain_over_l: f64,
    pub(crate) r_over_l: f64,
    pub(crate) kb_over_l: f64,
    /// `K_A / R`, `K_B / R` (algebraic current).
    pub(crate) gain_over_r: f64,
    pub(crate) kb_over_r: f64,
    pub(crate) torque_constant: f64,
    pub(crate) inverse_inertia: f64,
    pub(crate) damping_forward: f64,
    pub(crate) damping_backward: f64,
    /// The torque ripple `T_r(theta)` added to `K_T i` ([`crate::ripple`]).
    pub(crate) ripple: Ripple,
}

impl Motor {
    /// The coefficients of `plant` (assumed validated).
    pub fn new(plant: &Plant) -> Self {
        let l = plant.inductance;
        let (gain_over_l, r_over_l, kb_over_l) = if l > 0.0 {
            (
                plant.amplifier_gain / l,
                plant.resistance / l,
                plant.back_emf_constant / l,
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        Motor {
            inductive: l > 0.0,
            gain_over_l,
            r_over_l,
            kb_over_l,
            gain_over_r: plant.amplifier_gain / plant.resistance,
            kb_over_r: plant.back_emf_constant / plant.resistance,
            torque_constant: plant.torque_constant,
            inverse_inertia: 1.0 / plant.inertia,
            damping_forward: plant.damping_forward,
            damping_backward: plant.damping_backward,
            ripple: Ripple::new(plant),
        }
    }

    /// Whether the current is a state (`L > 0`) or algebraic.
    #[inline(always)]
    pub fn inductive(&self) -> bool {
        self.inductive
    }

    /// The armature current: the state itself, or `(K_A u - K_B omega) / R` when `L = 0`.
    #[inline(always)]
    pub fn current(&self, x: &State, u: f64) -> f64 {
        if self.inductive {
            x[CURRENT]
        } else {
            self.gain_over_r * u - self.kb_over_r * x[SPEED]
        }
    }

    /// Steady current at standstill under voltage `u`, `K_A u / R`, A.
    #[inline(always)]
    pub fn stall_current(&self, u: f64) -> f64 {
        self.gain_over_r * u
    }

    /// `d(dx/dt)/du`, the column of the held voltage `u` in the plant ODE: `K_A / L` in the
    /// current's row, or `K_T K_A / (R J)` in the speed's with an algebraic current.
    pub fn input_column(&self) -> State {
        if self.inductive {
            State::new(self.gain_over_l, 0.0, 0.0, 0.0)
        } else {
            State::new(
                0.0,
                0.0,
                self.torque_constant * self.gain_over_r * self.inverse_inertia,
                0.0,
            )
        }
    }

    /// `R / L`, 1/s (0 when the current is algebraic).
    #[inline(always)]
    pub fn electrical_rate(&self) -> f64 {
        self.r_over_l
    }

    /// `K_T`, N m/A.
    #[inline(always)]
    pub fn torque_constant(&self) -> f64 {
        self.torque_constant
    }

    /// The motor's torque ripple.
    #[inline(always)]
    pub fn ripple(&self) -> &Ripple {
        &self.ripple
    }

    /// The motor's torque `K_T i + T_r(theta)` at current `current` (A) and angle `theta`
    /// (rad), N m (`K_T i` alone, the same bits, without a ripple).
    #[inline(always)]
    pub fn torque(&self, current: f64, theta: f64) -> f64 {
        let electric = self.torque_constant * current;
        if self.ripple.is_active() {
            electric + self.ripple.torque(theta)
        } else {
            electric
        }
    }

    #[inline(always)]
    fn damping(&self, omega: f64) -> f64 {
        if omega > 0.0 {
            self.damping_forward
        } else {
            self.damping_backward
        }
    }

    /// `dx/dt` under held voltage `u`, with the friction already evaluated at `x` (`fe`).
    #[inline(always)]
    pub fn rate(&self, x: &State, u: f64, fe: &BristleEval) -> State {
        let omega = x[SPEED];
        let (di, current) = if self.inductive {
            let i = x[CURRENT];
            (
                self.gain_over_l * u - self.r_over_l * i - self.kb_over_l * omega,
                i,
            )
        } else {
            (0.0, self.gain_over_r * u - self.kb_over_r * omega)
        };
        let domega = (self.torque(current, x[ANGLE]) - self.damping(omega) * omega - fe.torque)
            * self.inverse_inertia;
        State::new(di, omega, domega, fe.z_rate)
    }

    /// The Jacobian `d(dx/dt)/dx` at `x`, with the friction evaluated there (`fe`), as its
    /// non-zero entries ([`SparseJacobian`]).
    ///
    /// The derivatives with respect to the angle through a position-varying contact
    /// (`d T_f / d theta`, `d(dz/dt) / d theta`, from [`crate::friction::FrictionVariation`])
    /// are left out, those two entries are 0: ROS2 is a W-method, second order for any
    /// matrix in place of the Jacobian, and the variation is smooth and slow (its
    /// derivative is of order `a T_s G_r / l`, far below the contact stiffness), so leaving
    /// it out costs neither order nor stability. The stiff terms, the derivatives in `omega`
    /// and `z` at the local levels and stiffness, are exact. The motor's torque ripple's
    /// derivative `dT_r/dtheta / J` is in (`speed_angle`, exactly 0 without a ripple).
    #[inline(always)]
    pub fn sparse_jacobian(&self, x: &State, fe: &BristleEval) -> SparseJacobian {
        let d = self.damping(x[SPEED]);
        let ij = self.inverse_inertia;
        let (current_current, current_speed, speed_current, electrical_damping) = if self.inductive
        {
            (
                -self.r_over_l,
                -self.kb_over_l,
                self.torque_constant * ij,
                0.0,
            )
        } else {
            (0.0, 0.0, 0.0, self.torque_constant * self.kb_over_r)
        };
        SparseJacobian {
            current_current,
            current_speed,
            speed_current,
            speed_angle: if self.ripple.is_active() {
                self.ripple.stiffness(x[ANGLE]) * ij
            } else {
                0.0
            },
            speed_speed: (-electrical_damping - d - fe.torque_d_omega) * ij,
            speed_bristle: -fe.torque_d_z * ij,
            bristle_speed: fe.z_rate_d_omega,
            bristle_bristle: fe.z_rate_d_z,
        }
    }

    /// The dense Jacobian `d(dx/dt)/dx` of [`Motor::sparse_jacobian`].
    pub fn jacobian(&self, x: &State, fe: &BristleEval) -> Jacobian {
        self.sparse_jacobian(x, fe).dense()
    }
}

/// The entries of the plant Jacobian that can be non-zero, the same for every bristle model:
/// `d(di/dt)/d(i, omega)`, `d(dtheta/dt)/d omega = 1`, `d(domega/dt)/d(i, theta, omega, z)`,
/// `d(dz/dt)/d(omega, z)`. Units follow the state (A, rad, rad/s, rad) and 1/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparseJacobian {
    /// `-R / L` (0 with an algebraic current).
    pub current_current: f64,
    /// `-K_B / L` (0 with an algebraic current).
    pub current_speed: f64,
    /// `K_T / J` (0 with an algebraic current).
    pub speed_current: f64,
    /// `(dT_r/dtheta) / J`, the motor's torque ripple (exactly 0 without one).
    pub speed_angle: f64,
    /// `-(K_T K_B / R [if L = 0] + D + dT_f/domega) / J`.
    pub speed_speed: f64,
    /// `-(dT_f/dz) / J`.
    pub speed_bristle: f64,
    /// `d(dz/dt)/domega`.
    pub bristle_speed: f64,
    /// `d(dz/dt)/dz`.
    pub bristle_bristle: f64,
}

impl SparseJacobian {
    /// The 4x4 matrix.
    pub fn dense(&self) -> Jacobian {
        let mut jac = Jacobian::zeros();
        jac[(CURRENT, CURRENT)] = self.current_current;
        jac[(CURRENT, SPEED)] = self.current_speed;
        jac[(ANGLE, SPEED)] = 1.0;
        jac[(SPEED, CURRENT)] = self.speed_current;
        jac[(SPEED, ANGLE)] = self.speed_angle;
        jac[(SPEED, SPEED)] = self.speed_speed;
        jac[(SPEED, BRISTLE)] = self.speed_bristle;
        jac[(BRISTLE, SPEED)] = self.bristle_speed;
        jac[(BRISTLE, BRISTLE)] = self.bristle_bristle;
        jac
    }
}

/// `dx/dt` for a bristle model: evaluates the friction at `x` itself.
#[inline(always)]
pub fn rate<F: BristleFriction>(motor: &Motor, friction: &F, x: &State, u: f64) -> State {
    let fe = friction.evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
    motor.rate(x, u, &fe)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::LuGre;

    #[test]
    fn jacobian_matches_finite_differences() {
        for (inductance, ripple_amplitude) in
            [(1.1e-3, 0.0), (0.0, 0.0), (1.1e-3, 0.04), (0.0, 0.04)]
        {
            let plant = Plant {
                inductance,
                ripple_amplitude,
                ..Plant::paper()
            };
            let motor = Motor::new(&plant);
            let f = LuGre::paper().prepared();
            let x = State::new(0.3, 1e-3, 2e-3, 3e-3);
            let u = 0.05;
            let fe = f.evaluate(x[ANGLE], x[SPEED], x[BRISTLE]);
            let jac = motor.jacobian(&x, &fe);
            for col in 0..4 {
                let h = 1e-9;
                let mut xp = x;
                let mut xm = x;
                xp[col] += h;
                xm[col] -= h;
                let fd = (rate(&motor, &f, &xp, u) - rate(&motor, &f, &xm, u)) / (2.0 * h);
                for row in 0..4 {
                    let (a, b) = (jac[(row, col)], fd[row]);
                    assert!(
                        (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                        "L={inductance} A={ripple_amplitude} d{row}/d{col}: {a} vs {b}"
                    );
                }
            }
        }
    }
}
