//! The frozen contact of one GMS step ([`super::GmsStepper`]): the stuck elements as springs
//! and the slipping ones as their mean force ([`Frozen`], a bristle friction for the ROS2 and
//! RODAS3 motor steps), and the exact relaxation of a slipping element's force toward its slip
//! target over the step ([`Relaxation`]).

// the element state is parallel fixed-size arrays, indexed together
#![allow(clippy::needless_range_loop)]

use crate::friction::gms::StribeckPair;
use crate::friction::stribeck::{EXP_NEG_SHORT, exp_neg};
use crate::friction::{BristleEval, BristleFriction, Gms, MAX_ELEMENTS};

/// One sub-step's frozen contact: the stuck elements as springs in `z = theta -
/// theta_start` (deflections at the start, packed), the slipping ones as their mean force.
#[derive(Debug, Clone, Copy)]
pub(super) struct Frozen<'a> {
    pub(super) deflection: [f64; MAX_ELEMENTS],
    /// The stuck elements' indices, packed like `deflection`.
    pub(super) index: [u8; MAX_ELEMENTS],
    /// Every element's stiffness per side (the stepper's).
    pub(super) k_forward: &'a [f64; MAX_ELEMENTS],
    pub(super) k_backward: &'a [f64; MAX_ELEMENTS],
    pub(super) stuck: usize,
    /// `sigma1 (stuck share) + sigma2`.
    pub(super) damping: f64,
    /// The slipping elements' mean force over the sub-step.
    pub(super) offset: f64,
}

impl BristleFriction for Frozen<'_> {
    #[inline(always)]
    fn evaluate(&self, _angle: f64, omega: f64, z: f64) -> BristleEval {
        let mut torque = self.offset;
        let mut stiffness = 0.0;
        for j in 0..self.stuck {
            let d = self.deflection[j] + z;
            let i = self.index[j] as usize;
            let k = if d >= 0.0 {
                self.k_forward[i]
            } else {
                self.k_backward[i]
            };
            torque += k * d;
            stiffness += k;
        }
        BristleEval {
            z_rate: omega,
            z_rate_d_omega: 1.0,
            z_rate_d_z: 0.0,
            torque: torque + self.damping * omega,
            torque_d_omega: self.damping,
            torque_d_z: stiffness,
        }
    }
}

/// `(e^-r, (1 - e^-r) / r)` for `r >= 0` (the series of the second below [`EXP_NEG_SHORT`]).
#[inline(always)]
fn relaxation(r: f64) -> (f64, f64) {
    let decay = exp_neg(r);
    let mean = if r < EXP_NEG_SHORT {
        1.0 - r * (0.5 - r * (1.0 / 6.0 - r * (1.0 / 24.0 - r * (1.0 / 120.0))))
    } else {
        (1.0 - decay) / r
    };
    (decay, mean)
}

/// The slipping elements' relaxation over a frozen step of length `h` at the Stribeck level
/// `|s(v)|` of a speed `v`: `F_i -> alpha_i s(v)` at the rate of the lag law
/// ([`Gms::slip_rate`]: `C / |s(v)|` or constant). The exponentials of the side last asked
/// for are kept (every slipping element slips the same way).
#[derive(Debug, Clone, Copy)]
pub(super) struct Relaxation<'a> {
    levels: StribeckPair,
    model: &'a Gms,
    h: f64,
    /// The side the fields below are of (0: none yet).
    side: f64,
    level: f64,
    /// `e^-r` and `(1 - e^-r) / r`, `r = C h / |s(v)|`.
    decay: f64,
    mean: f64,
}

impl<'a> Relaxation<'a> {
    #[inline(always)]
    pub(super) fn new(levels: StribeckPair, model: &'a Gms, h: f64) -> Self {
        Relaxation {
            levels,
            model,
            h,
            side: 0.0,
            level: 0.0,
            decay: 0.0,
            mean: 0.0,
        }
    }

    /// Element force `f` slipping in direction `s` with share `alpha`, relaxing to its target
    /// `s alpha |s(v)|`: its value at the step's end and its mean over the step.
    #[inline(always)]
    pub(super) fn advance(&mut self, s: f64, alpha: f64, f: f64) -> (f64, f64) {
        if s != self.side {
            self.side = s;
            self.level = self.levels.side(s);
            (self.decay, self.mean) = relaxation(self.model.slip_rate(self.level) * self.h);
        }
        let target = s * alpha * self.level;
        (
            target + (f - target) * self.decay,
            target + (f - target) * self.mean,
        )
    }
}
