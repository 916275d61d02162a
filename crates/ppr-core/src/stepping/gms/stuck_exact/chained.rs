//! The all-stuck advance with the measurement and actuation chain's lags
//! ([`crate::stepping::chain`]).
//!
//! * **The sensor's lag** feeds nothing back: its output `y_s` is a fourth state of the
//!   advance, `y_s' = (G_r theta - y_s) / tau_s`, advanced exactly with the plant's three
//!   (`StuckExact<4>`). The events are functions of `p` and `omega` alone, whose
//!   motion is the three-state one, so the detection grid stays the plant's: the sensor's pole
//!   enters only the propagators, which scale and square it exactly.
//! * **The amplifier's lag** feeds the motor through `u_a`, whose fast pole (`1 / tau_a`,
//!   6 283 1/s at 1 kHz) would need a detection grid of 32 intervals a millisecond, where
//!   RODAS3's longest steps are cheaper. The advance applies instead once the amplifier has
//!   settled on the held command: `|u_a - u| <= floor`. It then advances the plant under `u`
//!   itself and moves `u_a` exactly, `u_a(t) = u + (u_a(0) - u) exp(-t / tau_a)`. The
//!   transient it leaves out, `delta(t) = (u_a(0) - u) exp(-t / tau_a)`, changes the current
//!   by at most `K_A |delta(0)| / R min(1, R tau_a / L)` (a first-order lag of `L / R` driven by
//!   a decaying voltage), so with `floor = TORQUE_FLOOR max(1, L / (R tau_a))` V the torque it
//!   leaves out is below [`TORQUE_FLOOR`] of the torque per volt `K_A K_T / R`: the round-off
//!   floor below which the exact steppers leave a side switch to round-off too (about 1e-12
//!   N m on the paper's plant).

use super::{Advance, GmsStepper, StuckExact};
use crate::friction::Modulation;
use crate::friction::stribeck::exp_neg;
use crate::stepping::exact::modes::TORQUE_FLOOR;

/// The plant's three states, or with the sensor's output.
#[derive(Debug, Clone)]
enum States {
    Plain(StuckExact<3>),
    Sensed(StuckExact<4>),
}

/// A settled amplifier's lag: `1 / tau_a` (1/s) and the settling floor of `|u_a - u|` (V).
#[derive(Debug, Clone, Copy)]
struct Amplifier {
    rate: f64,
    floor: f64,
}

/// The all-stuck advance a stepper holds, with the chain's lags where they lag (the module
/// documentation).
#[derive(Debug, Clone)]
pub(crate) struct Exact {
    states: States,
    amplifier: Option<Amplifier>,
}

impl Exact {
    /// The advance of `contact` over propagators of `span` s ([`StuckExact::new`]), with its
    /// chain's lags: the sensor's output a fourth state where the sensor lags, the amplifier's
    /// settling floor where it does (the module documentation); `None` where it does not
    /// apply.
    pub(crate) fn new<M: Modulation>(contact: &GmsStepper<M>, span: f64) -> Option<Self> {
        let (amplifier_rate, sensor_rate) = contact.chain.lag_rates();
        let states = if sensor_rate > 0.0 {
            States::Sensed(StuckExact::new(contact, span)?)
        } else {
            States::Plain(StuckExact::new(contact, span)?)
        };
        let motor = &contact.motor;
        let amplifier = (amplifier_rate > 0.0).then(|| {
            // L / (R tau_a): the amplifier's pole over the electrical one
            let poles = if motor.inductive() {
                amplifier_rate / motor.electrical_rate()
            } else {
                0.0
            };
            Amplifier {
                rate: amplifier_rate,
                floor: TORQUE_FLOOR * poles.max(1.0),
            }
        });
        Some(Exact { states, amplifier })
    }

    /// [`StuckExact::advance`] of the held states, `None` too while a lagging amplifier has
    /// not settled on `u`; its output moved exactly to the end.
    #[inline(always)]
    pub(crate) fn advance<M: Modulation>(
        &mut self,
        contact: &GmsStepper<M>,
        u: f64,
        seconds: f64,
    ) -> Option<Advance> {
        let amplified = contact.chain_state[0];
        if let Some(a) = self.amplifier {
            // false for a NaN too
            let settled = (amplified - u).abs() <= a.floor;
            if !settled {
                return None;
            }
        }
        let mut advance = match &mut self.states {
            States::Plain(e) => e.advance(contact, u, seconds),
            States::Sensed(e) => e.advance(contact, u, seconds),
        }?;
        if let Some(a) = self.amplifier {
            let t = self.seconds(advance.ticks);
            advance.chain[0] = u + (amplified - u) * exp_neg(a.rate * t);
        }
        Some(advance)
    }

    /// [`StuckExact::seconds`].
    pub(crate) fn seconds(&self, ticks: u64) -> f64 {
        match &self.states {
            States::Plain(e) => e.seconds(ticks),
            States::Sensed(e) => e.seconds(ticks),
        }
    }

    /// [`StuckExact::counts`].
    pub(crate) fn counts(&self) -> (u64, u64, u64) {
        match &self.states {
            States::Plain(e) => e.counts(),
            States::Sensed(e) => e.counts(),
        }
    }
}
