//! The paper's closed-form results for a plant (Secs. 2-3). Each function returns
//! `(forward, backward)` values where the paper distinguishes the directions.

use crate::error::{Error, Result, positive};
use crate::plant::Plant;

/// Natural frequency and damping ratios of the P loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopModes {
    /// `omega_n`, Hz.
    pub natural_frequency: f64,
    /// `zeta` with `D` forward.
    pub damping_forward: f64,
    /// `zeta` with `D` backward.
    pub damping_backward: f64,
}

/// `omega_n` (Hz) and `zeta` of the P loop, Eqs. (8)-(9), inductance and friction neglected:
/// `omega_n^2 = K_p K_A K_T G_r / (R J)`, `2 zeta omega_n = (K_B K_T + R D) / (R J)`.
pub fn p_loop(plant: &Plant, kp: f64) -> Result<LoopModes> {
    plant.validate()?;
    positive("kp", kp, "V/mm")?;
    let rj = plant.resistance * plant.inertia;
    let wn = (kp * plant.amplifier_gain * plant.torque_constant * plant.screw_ratio / rj).sqrt();
    let zeta = |d: f64| {
        (plant.back_emf_constant * plant.torque_constant + plant.resistance * d) / (2.0 * rj * wn)
    };
    Ok(LoopModes {
        natural_frequency: wn / (2.0 * std::f64::consts::PI),
        damping_forward: zeta(plant.damping_forward),
        damping_backward: zeta(plant.damping_backward),
    })
}

fn levels(plant: &Plant) -> Result<crate::friction::Levels> {
    plant.validate()?;
    plant.friction.levels().copied().ok_or_else(|| {
        Error::invalid_text(
            "plant.friction",
            "None",
            "a friction model with static friction levels",
        )
    })
}

/// `u_m = T_s R / (K_A K_T)`: the command that starts the table moving, Eq. (5), V
/// (forward, backward magnitudes).
pub fn breakaway_voltage(plant: &Plant) -> Result<(f64, f64)> {
    let l = levels(plant)?;
    let per_volt = plant.torque_per_volt();
    Ok((l.static_forward / per_volt, l.static_backward / per_volt))
}

/// `(e_n, e_p)`: the band of P-control steady-state errors, Eq. (11), mm;
/// `e_n = -T_sb R / (K_p K_A K_T)` is negative, `e_p = T_sf R / (K_p K_A K_T)`.
pub fn steady_state_error_band(plant: &Plant, kp: f64) -> Result<(f64, f64)> {
    positive("kp", kp, "V/mm")?;
    let (forward, backward) = breakaway_voltage(plant)?;
    Ok((-backward / kp, forward / kp))
}

/// `y_pd = K_A K_T G_r u_m / (R K_s) = G_r T_s / K_s`: the presliding displacement at
/// breakaway, Eq. (24) with `u_r = u_m`, mm (forward, backward).
pub fn presliding_range(plant: &Plant) -> Result<(f64, f64)> {
    let l = levels(plant)?;
    let (kf, kb) = stiffness(plant)?;
    Ok((
        plant.screw_ratio * l.static_forward / kf,
        plant.screw_ratio * l.static_backward / kb,
    ))
}

fn stiffness(plant: &Plant) -> Result<(f64, f64)> {
    plant.friction.stiffness().ok_or_else(|| {
        Error::invalid_text(
            "plant.friction",
            "a model without contact stiffness",
            "LuGre, ElastoPlastic or StictionSpring (a model with presliding stiffness K_s)",
        )
    })
}

/// `tau_e = R K_s / (K_i K_A K_T G_r)`: time constant of the integral loop in the stuck state,
/// Eq. (27) (the paper writes `pi / 2` for `1 / G_r`), with the mean of forward and backward
/// `K_s`, s.
pub fn stick_time_constant(plant: &Plant, ki: f64) -> Result<f64> {
    plant.validate()?;
    positive("ki", ki, "V/(mm s)")?;
    let (kf, kb) = stiffness(plant)?;
    let ks = 0.5 * (kf + kb);
    Ok(plant.resistance * ks
        / (ki * plant.amplifier_gain * plant.torque_constant * plant.screw_ratio))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn paper_numbers() {
        let p = Plant::paper();
        let m = p_loop(&p, 1.0).unwrap();
        assert!(close(m.natural_frequency, 9.12, 0.005), "{m:?}");
        assert!(close(m.damping_forward, 0.847, 0.0005), "{m:?}");
        assert!(close(m.damping_backward, 0.689, 0.0005), "{m:?}");
        let (en, ep) = steady_state_error_band(&p, 1.0).unwrap();
        assert!(
            close(en * 1e3, -64.25, 0.005) && close(ep * 1e3, 42.20, 0.005),
            "{en} {ep}"
        );
        let (f, b) = presliding_range(&p).unwrap();
        assert!(
            close(f * 1e3, 3.89, 0.005) && close(b * 1e3, 5.40, 0.005),
            "{f} {b}"
        );
        assert!(close(stick_time_constant(&p, 10.0).unwrap(), 1.14, 0.005));
    }

    #[test]
    fn coulomb_has_no_presliding() {
        let p = Plant {
            friction: crate::Friction::Coulomb(crate::friction::Coulomb::paper()),
            ..Plant::paper()
        };
        assert_eq!(
            presliding_range(&p).unwrap_err().parameter(),
            "plant.friction"
        );
        assert!(breakaway_voltage(&p).is_ok());
    }
}
