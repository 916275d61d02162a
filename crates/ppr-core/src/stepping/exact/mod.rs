//! The exact stepper of the piecewise-affine plant: a stiction spring
//! ([`crate::friction::StictionSpring`]) or no friction.
//!
//! With the voltage held over a sample every mode is affine, `x' = A_m x + w`,
//! `w = b u + c_m`, and is advanced exactly by precomputed propagators
//! `x(tau_k) = Phi_k x + Psi_k w` on the dyadic steps `tau_k = T / 2^k` ([`propagator`]).
//! Mode switches are the zeros of linear event functions ([`modes`]): detected on a coarse
//! grid (`rho(A) tau <= 0.1`) by a sign change or a tangency test, located by binary descent
//! to `T / 2^45` ([`locate`]), the earliest event wins; its coordinate is then set exactly
//! (`omega = 0`, `delta = 0`, `delta = +-T_s / K_s`) and the mode switched.
//!
//! Round-off at rest: after a switch the side of the event coordinate is the side its first
//! non-zero time derivative (orders 1-3) in the new mode points to, not the sign of a
//! round-off residue; the side switches (of `D` at `omega = 0`, of `K_s` at `delta = 0`),
//! which only change the coefficient of a term that vanishes there, are detected only beyond
//! a round-off floor ([`modes::TORQUE_FLOOR`]). A state exactly at rest with zero net force
//! (all derivatives zero) stays where it is. At most [`MAX_SWITCHES`] switches are made per
//! sample; a sample that needs more (only a degenerate contact with `T_c = T_s` can ask for
//! that) finishes in the mode reached, without event detection, and is counted in
//! [`ExactStepper::capped_samples`].

pub mod locate;
pub mod modes;
pub mod propagator;
#[cfg(test)]
mod tests;

use crate::error::{Error, Result};
use crate::friction::StictionSpring;
use crate::plant::Plant;
use crate::stepping::{Observation, PlantStepper};
use locate::walk;
use modes::MODES;
use modes::{Kind, ModeTable, P, SLIP_BACKWARD, SLIP_FORWARD, W, stuck, stuck_sides};
use nalgebra::Vector3;
use propagator::{FINEST, MAX_COARSE, Propagator, coarse_level, spectral_radius_bound};

/// Most mode switches in one sample.
pub const MAX_SWITCHES: u32 = 64;

/// The exact stepper (see the module documentation).
///
/// Built for a span `T` (the sample period) of `substeps` sub-steps, it ignores the sub-step
/// for accuracy: `advance(u, n)` advances `n T / substeps` seconds exactly, as one interval
/// under `u`; `n = substeps` is one sample, `2^45` ticks of `T / 2^45`, other counts are
/// rounded to the nearest tick (1.1e-16 s at 250 Hz).
#[derive(Debug, Clone)]
pub struct ExactStepper {
    table: ModeTable,
    props: Box<[Propagator; MODES]>,
    coarse: usize,
    ticks_per_substep: f64,
    x: Vector3<f64>,
    /// `theta - p`, rad: the anchor while stuck.
    offset: f64,
    mode: usize,
    switches: u64,
    capped: u64,
    /// Seconds of a tick, `T / 2^FINEST`.
    tick: f64,
}

impl ExactStepper {
    /// A stepper at rest (stuck, anchored at 0) for `plant` (validated) with `contact`
    /// (`None`: no friction), for samples of `span` s made of `substeps` sub-steps.
    ///
    /// An error names `stepper` when the plant's fastest mode `rho` needs a detection grid
    /// finer than `T / 2^16` (`rho T > 6554`, e.g. a tiny inductance: `R / L` is a mode):
    /// the fixed step, or `L = 0`, is the tool for such a plant.
    pub fn new(
        plant: &Plant,
        contact: Option<StictionSpring>,
        span: f64,
        substeps: usize,
    ) -> Result<Self> {
        let table = ModeTable::new(plant, contact);
        let rho = (0..MODES)
            .filter(|&m| table.used[m])
            .map(|m| spectral_radius_bound(&table.a[m]))
            .fold(0.0, f64::max);
        let coarse = coarse_level(rho, span).ok_or_else(|| {
            Error::invalid_text(
                "stepper",
                "\"exact\"",
                format!(
                    "\"fixed\" for this plant: its fastest mode ({rho:e} 1/s) needs more than \
                     2^{MAX_COARSE} detection steps per sample of {span:e} s"
                ),
            )
        })?;
        let props = Box::new(std::array::from_fn(|m| {
            Propagator::new(
                &table.a[m],
                span,
                if table.used[m] { coarse } else { FINEST + 1 },
            )
        }));
        Ok(ExactStepper {
            table,
            props,
            coarse,
            ticks_per_substep: (1u64 << FINEST) as f64 / substeps.max(1) as f64,
            x: Vector3::zeros(),
            offset: 0.0,
            mode: stuck(true, false),
            switches: 0,
            capped: 0,
            tick: span / (1u64 << FINEST) as f64,
        })
    }

    /// The detection grid's level: `T / 2^coarse_level` is its step.
    pub fn coarse_level(&self) -> usize {
        self.coarse
    }

    /// Mode switches made so far.
    pub fn switches(&self) -> u64 {
        self.switches
    }

    /// Samples that hit [`MAX_SWITCHES`] and finished without event detection.
    pub fn capped_samples(&self) -> u64 {
        self.capped
    }

    /// Whether the contact is stuck (always true without friction: the two modes are the
    /// damping sides).
    pub fn is_stuck(&self) -> bool {
        self.mode < 4
    }

    /// The mode, `0..6` ([`modes`]).
    pub fn mode(&self) -> usize {
        self.mode
    }

    /// The state `[i, p, omega]` and the offset of `p` (rad).
    pub fn state(&self) -> (Vector3<f64>, f64) {
        (self.x, self.offset)
    }

    /// Stuck on a side boundary exactly (at rest, or at the start): the side the coordinate
    /// departs to under the new forcing.
    fn refresh_sides(&mut self, u: f64) {
        let Some((mut spring, mut damping)) = stuck_sides(self.mode) else {
            return;
        };
        let w = self.table.forcing(self.mode, u);
        if self.x[W] == 0.0 {
            damping = self.table.departure(self.mode, &self.x, &w, W) > 0.0;
        }
        if self.x[P] == 0.0 && self.table.contact.is_some() {
            spring = self.table.departure(self.mode, &self.x, &w, P) >= 0.0;
        }
        self.mode = stuck(spring, damping);
    }

    /// Applies event `kind` at the located state: sets its coordinate exactly and switches.
    fn switch(&mut self, kind: Kind, u: f64) {
        let m = self.mode;
        match kind {
            Kind::DampingSide => {
                self.x[W] = 0.0;
                let (spring, _) = stuck_sides(m).unwrap_or((true, true));
                let w = self.table.forcing(m, u);
                let forward = self.table.departure(m, &self.x, &w, W) > 0.0;
                self.mode = stuck(spring, forward);
            }
            Kind::SpringSide => {
                self.x[P] = 0.0;
                let (_, damping) = stuck_sides(m).unwrap_or((true, true));
                let w = self.table.forcing(m, u);
                let forward = self.table.departure(m, &self.x, &w, P) >= 0.0;
                self.mode = stuck(forward, damping);
            }
            Kind::Breakaway { forward } => {
                let contact = self.table.contact.expect("breakaway needs a contact");
                let (pf, pb) = contact.breakaway_deflections();
                self.x[P] = if forward { pf } else { -pb };
                self.mode = if forward { SLIP_FORWARD } else { SLIP_BACKWARD };
            }
            Kind::SlipEnd => {
                let contact = self.table.contact.expect("slip needs a contact");
                let s = if m == SLIP_FORWARD { 1.0 } else { -1.0 };
                self.x[W] = 0.0;
                let p = contact.restick_deflection(s);
                self.offset += self.x[P] - p;
                self.x[P] = p;
                let landing = stuck(s > 0.0, false);
                let w = self.table.forcing(landing, u);
                let forward = self.table.departure(landing, &self.x, &w, W) > 0.0;
                self.mode = stuck(s > 0.0, forward);
            }
        }
    }

    /// A hard event (breakaway, slip end) of the current mode that holds no longer at the
    /// state itself: on the wrong side, or on the boundary and not departing from it.
    fn violated(&self, u: f64) -> Option<Kind> {
        let w = self.table.forcing(self.mode, u);
        self.table.events[self.mode]
            .as_slice()
            .iter()
            .filter(|e| e.floor == 0.0)
            .find(|e| {
                let v = e.value(&self.x);
                v < 0.0
                    || (v == 0.0
                        && e.sign * self.table.departure(self.mode, &self.x, &w, e.index) <= 0.0)
            })
            .map(|e| e.kind)
    }

    /// Advances `total` ticks under `u`, allowing `budget` switches.
    fn run(&mut self, u: f64, total: u64, budget: u32) {
        let mut switches = 0u32;
        let mut detect = true;
        let mut t = 0u64;
        let mut x = self.x;
        loop {
            let m = self.mode;
            let w = self.table.forcing(m, u);
            let events = if detect {
                self.table.events[m].as_slice()
            } else {
                &[]
            };
            let rate_w = |x: &Vector3<f64>| self.table.rate(m, x, &w, W);
            let Some(kind) = walk(
                &self.props[m],
                &w,
                self.coarse,
                self.tick,
                events,
                total,
                &mut t,
                &mut x,
                rate_w,
            )
            .map(|e| e.kind) else {
                break;
            };
            self.x = x;
            let mut next = Some(kind);
            while let Some(kind) = next {
                self.switch(kind, u);
                switches += 1;
                next = if switches < budget {
                    self.violated(u)
                } else {
                    None
                };
            }
            if switches >= budget {
                detect = false;
                self.capped += 1;
            }
            x = self.x;
        }
        self.x = x;
        self.switches += u64::from(switches);
    }
}

impl PlantStepper for ExactStepper {
    /// A sample is one propagation (its mode switches are bounded by `MAX_SWITCHES`).
    const CHUNK: usize = usize::MAX;

    #[inline]
    fn advance(&mut self, u: f64, substeps: usize) {
        let total = (substeps as f64 * self.ticks_per_substep).round() as u64;
        let samples = (total >> FINEST).max(1) as u32;
        self.refresh_sides(u);
        self.run(u, total, MAX_SWITCHES.saturating_mul(samples));
    }

    fn capped_samples(&self) -> u64 {
        self.capped
    }

    fn observe(&self, u: f64) -> Observation {
        let t = &self.table;
        let current = if t.inductive {
            self.x[modes::I]
        } else {
            t.gain_over_r * u - t.kb_over_r * self.x[W]
        };
        let (friction_torque, bristle) = match (t.contact, stuck_sides(self.mode)) {
            (None, _) => (0.0, 0.0),
            (Some(c), Some((spring, _))) => {
                let k = if spring {
                    c.stiffness_forward
                } else {
                    c.stiffness_backward
                };
                (k * self.x[P] + c.bristle_damping * self.x[W], self.x[P])
            }
            (Some(c), None) => {
                let s = if self.mode == SLIP_FORWARD { 1.0 } else { -1.0 };
                (s * c.levels.side(s).0, c.restick_deflection(s))
            }
        };
        Observation {
            angle: self.offset + self.x[P],
            speed: self.x[W],
            current,
            friction_torque,
            bristle,
        }
    }
}
