//! The affine modes of the plant with a stiction spring (or without friction) and the linear
//! event functions that end them.
//!
//! State `x = [i, p, omega]`: armature current (A; a dummy with a zero row when `L = 0`),
//! `p = theta - offset` (rad; the offset is the spring's anchor while stuck, so `p` is the
//! deflection `delta`), motor speed (rad/s). Mode `m`: `x' = A_m x + b u + c_m`.

use crate::friction::StictionSpring;
use crate::plant::Plant;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Index of the current in the exact stepper's state.
pub const I: usize = 0;
/// Index of `p = theta - offset`.
pub const P: usize = 1;
/// Index of the speed.
pub const W: usize = 2;

/// Number of modes: four stuck (side of `delta` x side of `omega`), two slip.
pub const MODES: usize = 6;
/// Slip forward (`omega > 0`, `T_f = T_cf`).
pub const SLIP_FORWARD: usize = 4;
/// Slip backward (`omega < 0`, `T_f = -T_cb`).
pub const SLIP_BACKWARD: usize = 5;

/// The stuck mode with the spring on side `spring` and the damping on side `damping`
/// (`true`: forward, `delta >= 0` / `omega > 0`).
#[inline(always)]
pub fn stuck(spring_forward: bool, damping_forward: bool) -> usize {
    2 * usize::from(!spring_forward) + usize::from(!damping_forward)
}

/// Whether mode `m` is stuck, and its sides.
#[inline(always)]
pub fn stuck_sides(m: usize) -> Option<(bool, bool)> {
    (m < 4).then_some((m & 2 == 0, m & 1 == 0))
}

/// What an event does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `omega = 0` while stuck (or without friction): the damping `D` changes side.
    DampingSide,
    /// `delta = 0` while stuck: `K_s` changes side.
    SpringSide,
    /// `K_s delta = T_s` (`forward`) or `-T_sb` (backward): breakaway into slip.
    Breakaway { forward: bool },
    /// `omega = 0` in slip: stick with `delta = s T_c / K_s`.
    SlipEnd,
}

/// A linear event function `e(x) = sign (x[index] - level)`, positive while the mode holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// [`P`] or [`W`].
    pub index: usize,
    /// The boundary, rad or rad/s.
    pub level: f64,
    /// +1 or -1: the side on which the mode holds.
    pub sign: f64,
    /// Detection floor (same unit as `level`): the mode ends once `e <= -floor`. Zero for
    /// the switches that change the motion (breakaway, slip end); for the side switches,
    /// which only change the coefficient of a term that vanishes at the switch, the round-off
    /// band in which a wrong side costs less than [`TORQUE_FLOOR`] of torque.
    pub floor: f64,
    /// What happens when it fires.
    pub kind: Kind,
}

impl Event {
    /// `e(x)`.
    #[inline(always)]
    pub fn value<const D: usize>(&self, x: &SVector<f64, D>) -> f64 {
        self.sign * (x[self.index] - self.level)
    }
}

/// Torque (relative to the plant's torque per volt `K_A K_T / R` times 1 V) below which a
/// side switch is left to round-off: `1e-13`, about 1e-12 N m on the paper's plant.
pub const TORQUE_FLOOR: f64 = 1e-13;

/// The events of one mode (at most four).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Events {
    pub list: [Event; 4],
    pub len: usize,
}

impl Events {
    fn push(&mut self, e: Event) {
        self.list[self.len] = e;
        self.len += 1;
    }

    /// The events as a slice.
    #[inline(always)]
    pub fn as_slice(&self) -> &[Event] {
        &self.list[..self.len]
    }
}

/// Every mode's `A_m`, `c_m` and events, the input vector `b`, and the contact (None: no
/// friction, two modes).
#[derive(Debug, Clone)]
pub struct ModeTable {
    pub a: [Matrix3<f64>; MODES],
    pub c: [Vector3<f64>; MODES],
    pub events: [Events; MODES],
    /// `dx/dt` per volt of `u`.
    pub b: Vector3<f64>,
    /// Whether the mode can occur (without friction only the stuck modes with the spring
    /// forward, i.e. the two damping sides, are used).
    pub used: [bool; MODES],
    pub contact: Option<StictionSpring>,
    pub inductive: bool,
    /// `K_A / R`, `K_B / R` for the algebraic current.
    pub gain_over_r: f64,
    pub kb_over_r: f64,
}

impl ModeTable {
    /// The modes of `plant` (assumed validated) with `contact` (or no friction).
    pub fn new(plant: &Plant, contact: Option<StictionSpring>) -> Self {
        let inductive = plant.inductance > 0.0;
        let j = plant.inertia;
        let (kt, kb, r) = (
            plant.torque_constant,
            plant.back_emf_constant,
            plant.resistance,
        );
        let mut base = Matrix3::zeros();
        let mut b = Vector3::zeros();
        base[(P, W)] = 1.0;
        if inductive {
            let l = plant.inductance;
            base[(I, I)] = -r / l;
            base[(I, W)] = -kb / l;
            base[(W, I)] = kt / j;
            b[I] = plant.amplifier_gain / l;
        } else {
            base[(W, W)] = -kt * kb / (r * j);
            b[W] = kt * plant.amplifier_gain / (r * j);
        }
        let torque_scale = plant.torque_per_volt() * TORQUE_FLOOR;
        let (kf, kbk, sigma1) = match contact {
            Some(m) => (m.stiffness_forward, m.stiffness_backward, m.bristle_damping),
            None => (0.0, 0.0, 0.0),
        };
        let damping_floor = torque_scale / (plant.damping_forward - plant.damping_backward).abs();
        let spring_floor = torque_scale / (kf - kbk).abs();
        let mut a = [base; MODES];
        let mut c = [Vector3::zeros(); MODES];
        let empty = Events {
            list: [Event {
                index: W,
                level: 0.0,
                sign: 1.0,
                floor: 0.0,
                kind: Kind::SlipEnd,
            }; 4],
            len: 0,
        };
        let mut events = [empty; MODES];
        let mut used = [false; MODES];
        for m in 0..MODES {
            let (damping_forward, slip) = match stuck_sides(m) {
                Some((_, d)) => (d, None),
                None => (
                    m == SLIP_FORWARD,
                    Some(if m == SLIP_FORWARD { 1.0 } else { -1.0 }),
                ),
            };
            let d = if damping_forward {
                plant.damping_forward
            } else {
                plant.damping_backward
            };
            let ev = &mut events[m];
            match (stuck_sides(m), slip) {
                (Some((spring_forward, _)), _) => {
                    let k = if spring_forward { kf } else { kbk };
                    a[m][(W, P)] = -k / j;
                    a[m][(W, W)] -= (d + sigma1) / j;
                    used[m] = contact.is_some() || spring_forward;
                    if damping_floor.is_finite() {
                        ev.push(Event {
                            index: W,
                            level: 0.0,
                            sign: if damping_forward { 1.0 } else { -1.0 },
                            floor: damping_floor,
                            kind: Kind::DampingSide,
                        });
                    }
                    if let Some(model) = contact {
                        if spring_floor.is_finite() {
                            ev.push(Event {
                                index: P,
                                level: 0.0,
                                sign: if spring_forward { 1.0 } else { -1.0 },
                                floor: spring_floor,
                                kind: Kind::SpringSide,
                            });
                        }
                        let (pf, pb) = model.breakaway_deflections();
                        ev.push(Event {
                            index: P,
                            level: pf,
                            sign: -1.0,
                            floor: 0.0,
                            kind: Kind::Breakaway { forward: true },
                        });
                        ev.push(Event {
                            index: P,
                            level: -pb,
                            sign: 1.0,
                            floor: 0.0,
                            kind: Kind::Breakaway { forward: false },
                        });
                    }
                }
                (None, Some(s)) => {
                    a[m][(W, W)] -= d / j;
                    if let Some(model) = contact {
                        c[m][W] = -s * model.levels.side(s).0 / j;
                        used[m] = true;
                    }
                    ev.push(Event {
                        index: W,
                        level: 0.0,
                        sign: s,
                        floor: 0.0,
                        kind: Kind::SlipEnd,
                    });
                }
                (None, None) => unreachable!("a mode is stuck or slipping"),
            }
        }
        ModeTable {
            a,
            c,
            events,
            b,
            used,
            contact,
            inductive,
            gain_over_r: plant.amplifier_gain / r,
            kb_over_r: kb / r,
        }
    }

    /// `w = b u + c_m`.
    #[inline(always)]
    pub fn forcing(&self, m: usize, u: f64) -> Vector3<f64> {
        self.b * u + self.c[m]
    }

    /// `d x[index] / dt` in mode `m` under `w`.
    #[inline(always)]
    pub fn rate(&self, m: usize, x: &Vector3<f64>, w: &Vector3<f64>, index: usize) -> f64 {
        if index == P {
            x[W]
        } else {
            self.a[m].row(index).dot(&x.transpose()) + w[index]
        }
    }

    /// The sign (+1, -1, or 0) of the first non-zero time derivative of `x[index]`, orders
    /// 1 to 3, in mode `m` under `w` at `x`: the side a coordinate sitting exactly on a
    /// boundary moves to (0: it stays, the state is at rest there).
    pub fn departure(&self, m: usize, x: &Vector3<f64>, w: &Vector3<f64>, index: usize) -> f64 {
        departure(&self.a[m], x, w, index)
    }
}

/// The sign (+1, -1, or 0) of the first non-zero time derivative of `x[index]`, orders 1 to
/// 3, of `x' = a x + w` at `x`: the side a coordinate sitting exactly on a boundary moves to
/// (0: it stays, the state is at rest there).
pub fn departure<const D: usize>(
    a: &SMatrix<f64, D, D>,
    x: &SVector<f64, D>,
    w: &SVector<f64, D>,
    index: usize,
) -> f64 {
    let mut v = a * x + w;
    for _ in 0..3 {
        if v[index] != 0.0 {
            return v[index].signum();
        }
        v = a * v;
    }
    0.0
}
