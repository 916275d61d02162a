//! The linear algebra of one ROS2 step: `W = I - gamma h J` solved by block elimination on
//! the Jacobian's fixed sparsity ([`SparseJacobian`]), and the dense-LU reference.
//!
//! With the state `[i, theta, omega, z]` the only couplings are `i <-> omega`,
//! `omega <-> z`, `theta <- omega` and, with a motor torque ripple, `omega <- theta`, so
//! `W k = f` reduces to one scalar equation in `k_omega` (its Schur complement; the angle
//! row `k_theta = f_theta + a k_omega` substituted into the speed row): `k_i` and `k_z`
//! follow from it, `k_theta` last. Without a ripple (`d(domega/dt)/dtheta = 0` exactly) the
//! substitution changes no bit. Per
//! sub-step that is two divides (issued together, both depending only on `W_zz`) instead of
//! a pivoted 4x4 LU, and `1 / W_ii` depends on `h` only (hoisted out of the sub-step loop).

use crate::dynamics::{ANGLE, BRISTLE, CURRENT, SPEED, SparseJacobian, State};

/// `W = I - a J`, `a = gamma h`, factored for [`Ros2Factor::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ros2Factor {
    a: f64,
    inv_w_ii: f64,
    /// `W_i,omega`, `W_omega,i`, `W_omega,z`, `W_z,omega` (off-diagonal entries of `W`).
    w_i_omega: f64,
    w_omega_i: f64,
    w_omega_z: f64,
    w_z_omega: f64,
    /// `W_omega,theta = -a (dT_r/dtheta) / J` (0 without a ripple).
    w_omega_theta: f64,
    inv_w_zz: f64,
    /// `1 / S`, `S = W_oo - W_oi W_io / W_ii - W_oz W_zo / W_zz` the Schur complement.
    inv_schur: f64,
}

impl Ros2Factor {
    /// Factors `I - a J`; `None` when it is singular or not finite (then the caller falls back
    /// to the dense LU, whose own fallback is the explicit stage).
    #[inline(always)]
    pub fn new(jac: &SparseJacobian, a: f64) -> Option<Self> {
        let inv_w_ii = 1.0 / (1.0 - a * jac.current_current);
        let w_i_omega = -a * jac.current_speed;
        let w_omega_i = -a * jac.speed_current;
        let w_omega_z = -a * jac.speed_bristle;
        let w_z_omega = -a * jac.bristle_speed;
        let w_zz = 1.0 - a * jac.bristle_bristle;
        let w_omega_theta = -a * jac.speed_angle;
        // W_oo + a W_o,theta: the angle row substituted (exactly W_oo without a ripple)
        let w_oo = 1.0 - a * jac.speed_speed - (a * a) * jac.speed_angle;
        // S W_zz, so that 1/S = W_zz / (S W_zz) and 1/W_zz are two independent divides
        let schur_w_zz = (w_oo - w_omega_i * w_i_omega * inv_w_ii) * w_zz - w_omega_z * w_z_omega;
        let inv_schur = w_zz / schur_w_zz;
        let inv_w_zz = 1.0 / w_zz;
        if !(inv_schur.is_finite() && inv_w_zz.is_finite() && inv_w_ii.is_finite()) {
            return None;
        }
        Some(Ros2Factor {
            a,
            inv_w_ii,
            w_i_omega,
            w_omega_i,
            w_omega_z,
            w_z_omega,
            w_omega_theta,
            inv_w_zz,
            inv_schur,
        })
    }

    /// `W^-1 f`.
    #[inline(always)]
    pub fn solve(&self, f: &State) -> State {
        let (fi, ft, fo, fz) = (f[CURRENT], f[ANGLE], f[SPEED], f[BRISTLE]);
        // the angle row substituted; a select, so that no ripple leaves `fo`'s bits alone
        let fo = if self.w_omega_theta != 0.0 {
            fo - self.w_omega_theta * ft
        } else {
            fo
        };
        let k_omega =
            (fo - self.w_omega_i * (fi * self.inv_w_ii) - self.w_omega_z * (fz * self.inv_w_zz))
                * self.inv_schur;
        let k_i = (fi - self.w_i_omega * k_omega) * self.inv_w_ii;
        let k_z = (fz - self.w_z_omega * k_omega) * self.inv_w_zz;
        let k_theta = ft + self.a * k_omega;
        State::new(k_i, k_theta, k_omega, k_z)
    }
}

/// `W^-1 f` by nalgebra's pivoted LU of the dense `W = I - a J`, or `f` itself when `W` is
/// singular: the reference of [`Ros2Factor`] (tests, the baseline bench and the fallback).
pub fn solve_dense(jac: &SparseJacobian, a: f64, f: &State) -> State {
    let w = nalgebra::SMatrix::<f64, 4, 4>::identity() - jac.dense() * a;
    w.lu().solve(f).unwrap_or(*f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Motor;
    use crate::friction::{BristleFriction, ElastoPlastic, LuGre};
    use crate::plant::Plant;

    #[test]
    fn block_elimination_equals_the_pivoted_lu() {
        let lugre = LuGre::paper().prepared();
        let elastic = ElastoPlastic::paper().prepared();
        let mut worst: f64 = 0.0;
        for (inductance, ripple_amplitude) in [(1.1e-3, 0.0), (0.0, 0.0), (1.1e-3, 0.3), (0.0, 0.3)]
        {
            let motor = Motor::new(&Plant {
                inductance,
                ripple_amplitude,
                ..Plant::paper()
            });
            for &omega in &[0.0, 1e-4, -3e-3, 0.2, -5.0, 40.0] {
                for &z in &[0.0, 2e-3, -4e-3, 6.1e-3, -8.4e-3] {
                    for h in [1e-6, 1e-5, 1e-3] {
                        let x = State::new(0.4, 0.1, omega, z);
                        let f = State::new(3.0, -0.2, 7.0, 1e-3);
                        for fe in [
                            lugre.evaluate(0.1, omega, z),
                            elastic.evaluate(0.1, omega, z),
                        ] {
                            let jac = motor.sparse_jacobian(&x, &fe);
                            let a = 1.7 * h;
                            let fast = Ros2Factor::new(&jac, a).unwrap().solve(&f);
                            let dense = solve_dense(&jac, a, &f);
                            for j in 0..4 {
                                let e = (fast[j] - dense[j]).abs() / (1.0 + dense[j].abs());
                                worst = worst.max(e);
                            }
                        }
                    }
                }
            }
        }
        assert!(worst < 1e-14, "worst relative difference {worst:e}");
    }

    #[test]
    fn a_singular_matrix_has_no_factor() {
        let jac = SparseJacobian {
            current_current: 0.0,
            current_speed: 0.0,
            speed_current: 0.0,
            speed_angle: 0.0,
            speed_speed: 1.0,
            speed_bristle: 0.0,
            bristle_speed: 0.0,
            bristle_bristle: 0.0,
        };
        // W_omega,omega = 1 - a = 0
        assert!(Ros2Factor::new(&jac, 1.0).is_none());
        assert!(Ros2Factor::new(&jac, 0.5).is_some());
    }
}
