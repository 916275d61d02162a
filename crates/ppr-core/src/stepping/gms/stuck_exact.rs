//! The exact advance of the GMS contact with every element stuck, for the adaptive GMS
//! stepper (issue 23's route "the all-stuck contact treated exactly").
//!
//! With every element stuck and the voltage held, the plant is affine in `x = [i, p, omega]`
//! (`p` the angle since the advance began, rad; `i` a dummy with a zero row when `L = 0`):
//! `J omega' = K_T i - (D + sigma1 + sigma2) omega - sum_i k_i (d_i + p)`, each element's
//! stiffness `k_i` on the side of its deflection `d_i + p`, the motor damping `D` on the side
//! of `omega`. With the elements' stiffness equal per side (the equal-stiffness law) a mode is
//! the number `n_f` of elements deflected forward and the side of `D`: `2 (N + 1)` modes;
//! otherwise (the equal-force law, up to [`MOST_UNEQUAL_ELEMENTS`] elements) the set of
//! elements deflected forward and the side of `D`: `2^(N + 1)` modes. Each is advanced
//! exactly by the dyadic propagators of [`crate::stepping::exact::propagator`]
//! (built on first use, over the span of the adaptive stepper's longest step), on the
//! detection grid `rho(A) tau <= 0.2` and to `span / 2^45` by the binary descent of
//! [`crate::stepping::exact::locate`], as the stiction spring's exact stepper.
//!
//! Events (linear in `x`):
//! * `omega = 0`: `D` changes side (the side switches below a round-off floor of torque,
//!   [`TORQUE_FLOOR`], are left to round-off, as in the exact stepper);
//! * `p = -d_j` for the forward-deflected element of least deflection and the backward one of
//!   greatest: that element's stiffness changes side;
//! * the guards `p = p_hi`, `p = p_lo`: the first element whose spring force reaches
//!   `alpha_i m_i G` on its side. With every load below its share of the lowest Coulomb level
//!   any position gives ([`Gms::lowest_levels`](crate::friction::Gms::lowest_levels)), `G` is that level: a breakaway needs the
//!   force at its threshold `alpha_i m_i |s(omega)| >= alpha_i m_i T_c`, so below every guard
//!   none can happen, whatever the speed. A contact held after a motion has elements stuck
//!   above their Coulomb share; then `G` is the lowest levels' Stribeck curve at a guard speed
//!   `omega_g`, and `|omega| = omega_g` are two more guards (`StuckExact::guard_levels`).
//!   The advance ends at a guard (or after [`MAX_SWITCHES`] switches); the adaptive
//!   stepper's RODAS3 steps take over until every element is below its guards again, and
//!   place any breakaway as before.
//!
//! A position field or dwell changes only the levels, not the springs, so the advance applies
//! on them too, with the lowest levels as the guards'; the dwell time is updated once per
//! advance (from its end's speed, as after a RODAS3 step of that length).
//!
//! A side switch sets its coordinate exactly (`omega = 0`, `p = -d_j`) and takes the side
//! the coordinate departs to in the new mode (its first non-zero derivative), as the exact
//! stepper does.

// the element state is parallel fixed-size arrays, indexed together
#![allow(clippy::needless_range_loop)]

use super::GmsStepper;
use crate::dynamics::{ANGLE, BRISTLE, CURRENT, Motor, SPEED, State};
use crate::friction::BristleEval;
use crate::friction::gms::{portable_ln, portable_pow};
use crate::friction::{MAX_ELEMENTS, Modulation};
use crate::stepping::exact::locate::walk;
use crate::stepping::exact::modes::{Event, I, Kind, P, TORQUE_FLOOR, W, departure};
use crate::stepping::exact::propagator::{FINEST, Propagator, coarse_level, spectral_radius_bound};
use nalgebra::{Matrix3, SMatrix, SVector};

/// Most side switches in one advance; one that needs more ends there (the RODAS3 steps go on).
pub const MAX_SWITCHES: u32 = 64;

/// Most elements of a contact whose element stiffnesses differ (the equal-force law): its
/// `2^(N + 1)` modes are bounded at construction.
pub const MOST_UNEQUAL_ELEMENTS: usize = 8;

/// Most detection intervals per span (the adaptive stepper's longest step) for the advance to
/// apply: a held contact that RODAS3 crosses in steps of the longest length costs about 130 ns
/// a step, the advance about 20 ns a detection interval (`GMS.paper()`, 4 intervals a span:
/// 339 ns a held 4 ms sample against RODAS3's 516 ns; the `gms` preset, its damping pole at
/// 1 090 1/s, 8 intervals: 615 ns against 516 ns), so a plant needing more intervals keeps
/// RODAS3's steps.
pub const MOST_INTERVALS_PER_SPAN: usize = 6;

/// The finest rung of the guard speeds, `1 - 2^-52` (a load closer to its static share than
/// that keeps RODAS3's steps).
const GUARD_RUNGS: usize = 52;

/// Ticks of the propagators' span in one advance at most (the rest is the next advance's).
const MOST_TICKS: u64 = 1 << 60;

/// The exact all-stuck advance of one GMS stepper (see the module documentation), on
/// `[i, p, omega]` (`D = 3`) or with a lagging sensor's output `y_s` after them (`D = 4`,
/// `stuck_exact/chained.rs`).
#[derive(Debug, Clone)]
pub(crate) struct StuckExact<const D: usize = 3> {
    /// The propagators' span, s: level 0.
    span: f64,
    /// The detection grid's level.
    coarse: usize,
    n: usize,
    /// Whether every element has the same stiffness on each side (the equal-stiffness law):
    /// a mode is then `2 n_f + side`, else `2 mask + side`, `mask` the set of forward-deflected
    /// elements.
    equal: bool,
    /// Each element's stiffness per side, N m/rad.
    k_forward: [f64; MAX_ELEMENTS],
    k_backward: [f64; MAX_ELEMENTS],
    /// The motor: a mode's `A` is its Jacobian ([`Motor::sparse_jacobian`]) with the stuck
    /// contact's stiffness and damping.
    motor: Motor,
    /// `sigma1 + sigma2`, the stuck contact's damping, N m s/rad.
    contact_damping: f64,
    /// `dx/dt` per volt ([`Motor::input_column`]; 0 for `y_s`).
    b: SVector<f64, D>,
    /// The sensor's lag `1 / tau_s` (1/s) and the screw ratio `G_r` (mm/rad): `tau_s dy_s/dt
    /// = G_r theta - y_s` ([`crate::stepping::chain`]); zeros for `D = 3`.
    sensor_rate: f64,
    screw_ratio: f64,
    /// The round-off bands of the side switches (`omega`, rad/s; each element's `p`, rad;
    /// infinite: no switch, the sides are equal).
    damping_floor: f64,
    spring_floor: [f64; MAX_ELEMENTS],
    /// The propagators of each mode (side 0 forward), built on first use.
    props: Vec<Option<Box<Propagator<D>>>>,
    /// The guards of each rung `j` of the Stribeck decay `1 - 2^-j`: speed, rad/s, and levels,
    /// N m ([`StuckExact::guard_levels`]), computed on first use.
    rungs: [Option<(f64, f64, f64)>; GUARD_RUNGS + 1],
    /// Side switches made so far.
    switches: u64,
    /// Advances made so far, and those that stopped at a guard or at the switch cap.
    advances: u64,
    stops: u64,
}

/// What one advance did.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Advance {
    /// Ticks of `span / 2^45` advanced.
    pub ticks: u64,
    /// The plant state `[i, theta, omega, z]` at the end, `z` the angle increment.
    pub next: State,
    /// The chain's states `[u_a, y_s]` at the end (V, mm): `y_s` advanced for `D = 4`, `u_a`
    /// by [`Exact`] where the amplifier lags, else the contact's as they were.
    pub chain: [f64; 2],
    /// Whether it ended before the asked time: at a guard, or at the switch cap.
    pub stopped: bool,
}

impl<const D: usize> StuckExact<D> {
    /// The exact advance of `contact`'s all-stuck plant over propagators of `span` s, or
    /// `None` where it does not apply: a torque ripple, more than [`MOST_UNEQUAL_ELEMENTS`]
    /// elements of unequal stiffness, or a plant whose fastest mode needs a detection grid
    /// finer than `span / MOST_INTERVALS_PER_SPAN` (where RODAS3's longest steps are cheaper).
    /// A position field and dwell change only the levels, so they apply (the guards take the
    /// lowest levels any position and dwell give). For `D = 4` the fourth state is the
    /// output of `contact`'s lagging sensor (`stuck_exact/chained.rs`); the grid is the
    /// plant's either way.
    pub(crate) fn new<M: Modulation>(contact: &GmsStepper<M>, span: f64) -> Option<Self> {
        let (motor, model, n) = (&contact.motor, &contact.model, contact.n);
        let same = |k: &[f64; MAX_ELEMENTS]| k[..n].iter().all(|v| *v == k[0]);
        let equal = same(&contact.k_forward) && same(&contact.k_backward);
        let applies = !motor.ripple().is_active()
            && (equal || n <= MOST_UNEQUAL_ELEMENTS)
            && span > 0.0
            && span.is_finite();
        if !applies {
            return None;
        }
        let input = motor.input_column();
        let (_, sensor_rate) = contact.chain.lag_rates();
        let sensed = D > 3;
        let torque = motor.torque_constant * motor.gain_over_r * TORQUE_FLOOR;
        let modes = if equal { 2 * (n + 1) } else { 2 << n };
        let mut exact = StuckExact {
            span,
            coarse: 0,
            n,
            equal,
            k_forward: contact.k_forward,
            k_backward: contact.k_backward,
            motor: *motor,
            contact_damping: model.bristle_damping + model.viscous,
            b: SVector::from_fn(|r, _| [input[CURRENT], input[BRISTLE], input[SPEED], 0.0][r]),
            sensor_rate: if sensed { sensor_rate } else { 0.0 },
            screw_ratio: if sensed {
                contact.chain.screw_ratio()
            } else {
                0.0
            },
            damping_floor: torque / (motor.damping_forward - motor.damping_backward).abs(),
            spring_floor: std::array::from_fn(|i| {
                torque / (contact.k_forward[i] - contact.k_backward[i]).abs()
            }),
            props: vec![None; modes],
            rungs: [None; GUARD_RUNGS + 1],
            switches: 0,
            advances: 0,
            stops: 0,
        };
        let rho = (0..modes)
            .map(|m| spectral_radius_bound(&exact.plant_matrix(m)))
            .fold(0.0, f64::max);
        exact.coarse = coarse_level(rho, span)?;
        (1usize << exact.coarse <= MOST_INTERVALS_PER_SPAN).then_some(exact)
    }

    /// `(advances, stops, switches)` so far: the advances made, those that stopped at a
    /// guard or at the switch cap, and the side switches inside them.
    pub(crate) fn counts(&self) -> (u64, u64, u64) {
        (self.advances, self.stops, self.switches)
    }

    /// Seconds of `ticks` ticks.
    pub(crate) fn seconds(&self, ticks: u64) -> f64 {
        ticks as f64 * (self.span / (1u64 << FINEST) as f64)
    }

    /// `A` of mode `m` on the advance's `D` states: [`Self::plant_matrix`], and for `D = 4`
    /// the sensor's row `(0, sensor_rate G_r, 0, -sensor_rate)` (its column zero above it).
    fn matrix(&self, m: usize) -> SMatrix<f64, D, D> {
        let plant = self.plant_matrix(m);
        SMatrix::from_fn(|r, c| match (r, c) {
            (r, c) if r < 3 && c < 3 => plant[(r, c)],
            (3, P) => self.sensor_rate * self.screw_ratio,
            (3, 3) => -self.sensor_rate,
            _ => 0.0,
        })
    }

    /// `A` of mode `m` (`2 n_f + side`, or `2 mask + side`) on `[i, p, omega]`: the rows and
    /// columns `[i, z, omega]` of the plant's Jacobian, its contact the stuck springs (their
    /// stiffness in the mode) and damping, at a speed on the mode's side (the ripple is off).
    fn plant_matrix(&self, m: usize) -> Matrix3<f64> {
        let (forward, side) = (m / 2, m % 2);
        let stiffness = if self.equal {
            forward as f64 * self.k_forward[0] + (self.n - forward) as f64 * self.k_backward[0]
        } else {
            (0..self.n)
                .map(|i| {
                    if forward & (1 << i) != 0 {
                        self.k_forward[i]
                    } else {
                        self.k_backward[i]
                    }
                })
                .sum()
        };
        let contact = BristleEval {
            z_rate: 0.0,
            z_rate_d_omega: 1.0,
            z_rate_d_z: 0.0,
            torque: 0.0,
            torque_d_omega: self.contact_damping,
            torque_d_z: stiffness,
        };
        let speed = if side == 0 { 1.0 } else { -1.0 };
        let jac = self
            .motor
            .jacobian(&State::new(0.0, 0.0, speed, 0.0), &contact);
        let rows = [CURRENT, BRISTLE, SPEED];
        Matrix3::from_fn(|r, c| jac[(rows[r], rows[c])])
    }

    /// Builds mode `m`'s propagators if they are not yet.
    fn build(&mut self, m: usize) {
        if self.props[m].is_none() {
            self.props[m] = Some(Box::new(Propagator::new(
                &self.matrix(m),
                self.span,
                self.coarse,
            )));
        }
    }

    /// The guards of an advance from `contact`'s state: a speed `omega_g` (rad/s, infinite:
    /// none) and the levels `G` per side (N m, per unit of `alpha_i m_i`) with `|s(omega)| >=
    /// G` on that side for every `|omega| <= omega_g`, at every position and dwell. With every
    /// element's load below its share of the lowest Coulomb level, `G` is that level and there
    /// is no speed guard. Otherwise the guard speed is where the Stribeck decay `e(omega_g)` is
    /// the first rung `1 - 2^-j` at or above halfway from the decay the most loaded element
    /// (per unit share) needs to 1 (each rung's speed and levels computed once, on first use),
    /// and `G` the lowest levels' Stribeck curve there (`Gms::stribeck_pair_with`, the
    /// thresholds' own evaluation; a local curve `T_c(y) + (T_s(y) - T_c(y)) e` is above it,
    /// both levels being above their lowest): a contact held after a motion, its elements
    /// stuck at loads between their shares of `T_c` and `T_s`, advances exactly too. `None` if
    /// a load is at the lowest static level.
    fn guard_levels<M: Modulation>(&mut self, contact: &GmsStepper<M>) -> Option<(f64, f64, f64)> {
        let model = &contact.model;
        let l = &contact.lowest;
        let (mut load_forward, mut load_backward) = (0.0f64, 0.0f64);
        for i in 0..self.n {
            let load = contact.force[i] / (contact.alpha[i] * contact.multiplier[i]);
            load_forward = load_forward.max(load);
            load_backward = load_backward.max(-load);
        }
        let (low_forward, low_backward) = (l.coulomb_forward, l.coulomb_backward);
        if load_forward < low_forward && load_backward < low_backward {
            return Some((f64::INFINITY, low_forward, low_backward));
        }
        let need = |load: f64, coulomb: f64, stat: f64| {
            if stat > coulomb {
                (load - coulomb) / (stat - coulomb)
            } else {
                f64::INFINITY
            }
        };
        let decay = need(load_forward, l.coulomb_forward, l.static_forward)
            .max(need(load_backward, l.coulomb_backward, l.static_backward))
            .max(0.0);
        if decay >= 1.0 {
            return None;
        }
        // the first rung 1 - 2^-j at or above halfway from the decay needed to 1
        let half = 0.5 * (1.0 + decay);
        let (mut rung, mut gap) = (1, 0.5);
        while 1.0 - gap < half {
            if rung == GUARD_RUNGS {
                return None;
            }
            rung += 1;
            gap *= 0.5;
        }
        let (speed, g_forward, g_backward) = *self.rungs[rung].get_or_insert_with(|| {
            let speed = model.stribeck_velocity
                * portable_pow(-portable_ln(1.0 - gap), 1.0 / model.stribeck_shape);
            let levels = model.stribeck_pair_with(l, speed);
            (speed, levels.side(1.0), levels.side(-1.0))
        });
        (speed > 0.0 && g_forward > load_forward && g_backward > load_backward)
            .then_some((speed, g_forward, g_backward))
    }

    /// Advances `contact` (every element stuck) under voltage `u` for `seconds` s, or less:
    /// up to the first guard. `None` if an element is at or past its guard at the start (the
    /// RODAS3 steps' region).
    pub(crate) fn advance<M: Modulation>(
        &mut self,
        contact: &GmsStepper<M>,
        u: f64,
        seconds: f64,
    ) -> Option<Advance> {
        let n = self.n;
        let (speed_guard, guard_forward, guard_backward) = self.guard_levels(contact)?;
        // the force guards: the element forces reach alpha_i m_i G at p_hi, p_lo
        let (mut p_hi, mut p_lo) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            let scale = contact.alpha[i] * contact.multiplier[i];
            let di = contact.deflection[i];
            p_hi = p_hi.min(scale * guard_forward / self.k_forward[i] - di);
            p_lo = p_lo.max(-scale * guard_backward / self.k_backward[i] - di);
        }
        let omega = contact.x[SPEED];
        if !(p_lo < 0.0 && p_hi > 0.0 && omega.abs() < speed_guard) {
            return None;
        }
        // the deflections, largest first, and their elements
        let mut order = [0usize; MAX_ELEMENTS];
        for (j, o) in order.iter_mut().enumerate() {
            *o = j;
        }
        let deflection = &contact.deflection;
        order[..n].sort_unstable_by(|a, b| deflection[*b].total_cmp(&deflection[*a]));
        let d: [f64; MAX_ELEMENTS] = std::array::from_fn(|j| deflection[order[j]]);
        // for every n_f: the sum of the n_f largest deflections (equal stiffness), or the sums
        // of k d forward and backward over them, and the set of their elements
        let (mut prefix, mut forward_sum, mut backward_sum) = (
            [0.0; MAX_ELEMENTS + 1],
            [0.0; MAX_ELEMENTS + 1],
            [0.0; MAX_ELEMENTS + 1],
        );
        let mut mask = [0usize; MAX_ELEMENTS + 1];
        for j in 0..n {
            let i = order[j];
            prefix[j + 1] = prefix[j] + d[j];
            forward_sum[j + 1] = forward_sum[j] + self.k_forward[i] * d[j];
            backward_sum[j + 1] = backward_sum[j] + self.k_backward[i] * d[j];
            mask[j + 1] = mask[j] | (1 << i);
        }
        let (kf, kb, bu, ij, equal) = (
            self.k_forward[0],
            self.k_backward[0],
            self.b * u,
            self.motor.inverse_inertia,
            self.equal,
        );
        let start = &contact.x;
        // the sensor's forcing sensor_rate G_r theta_0 (p counts from theta_0)
        let sensed_forcing = self.sensor_rate * self.screw_ratio * start[ANGLE];
        let forcing = |forward: usize| {
            let spring = if equal {
                kf * prefix[forward] + kb * (prefix[n] - prefix[forward])
            } else {
                forward_sum[forward] + (backward_sum[n] - backward_sum[forward])
            };
            let mut w = bu;
            w[W] -= spring * ij;
            if D > 3 {
                w[3] = sensed_forcing;
            }
            w
        };
        let mode =
            |forward: usize, side: usize| 2 * if equal { forward } else { mask[forward] } + side;
        let wanted = ((seconds / self.span) * (1u64 << FINEST) as f64)
            .round()
            .max(0.0);
        let total = wanted.min(MOST_TICKS as f64) as u64;
        let mut chain = contact.chain_state;
        let mut x = SVector::<f64, D>::zeros();
        (x[I], x[W]) = (start[CURRENT], start[SPEED]);
        if D > 3 {
            x[3] = chain[1];
        }
        // the sides at the start: on a boundary, the side departed to
        let mut forward = d[..n].iter().filter(|v| **v > 0.0).count();
        let zeros = d[..n].iter().filter(|v| **v == 0.0).count();
        let mut side = usize::from(x[W] <= 0.0);
        if zeros > 0 || x[W] == 0.0 {
            let m = mode(forward + zeros, side);
            let (a, w) = (self.matrix(m), forcing(forward + zeros));
            if departure(&a, &x, &w, P) >= 0.0 {
                forward += zeros;
            }
            if x[W] == 0.0 {
                side = usize::from(departure(&a, &x, &w, W) <= 0.0);
            }
        }
        let tick = self.span / (1u64 << FINEST) as f64;
        let mut switches = 0u32;
        let mut t = 0u64;
        let mut stopped = false;
        loop {
            let m = mode(forward, side);
            let a = self.matrix(m);
            let w = forcing(forward);
            let rate_w = |x: &SVector<f64, D>| a.row(W).transpose().dot(x) + w[W];
            let mut events = [Event {
                index: P,
                level: p_hi,
                sign: -1.0,
                floor: 0.0,
                kind: Kind::Breakaway { forward: true },
            }; 7];
            events[1] = Event {
                level: p_lo,
                sign: 1.0,
                kind: Kind::Breakaway { forward: false },
                ..events[0]
            };
            let mut len = 2;
            if speed_guard.is_finite() {
                let guard = |level: f64, sign: f64| Event {
                    index: W,
                    level,
                    sign,
                    floor: 0.0,
                    kind: Kind::Breakaway {
                        forward: sign < 0.0,
                    },
                };
                events[len] = guard(speed_guard, -1.0);
                events[len + 1] = guard(-speed_guard, 1.0);
                len += 2;
            }
            if self.damping_floor.is_finite() {
                events[len] = Event {
                    index: W,
                    level: 0.0,
                    sign: if side == 0 { 1.0 } else { -1.0 },
                    floor: self.damping_floor,
                    kind: Kind::DampingSide,
                };
                len += 1;
            }
            // the forward-deflected element of least deflection, the backward one of greatest
            for (j, sign) in [(forward.wrapping_sub(1), 1.0), (forward, -1.0)] {
                if j < n && self.spring_floor[order[j]].is_finite() {
                    events[len] = Event {
                        index: P,
                        level: -d[j],
                        sign,
                        floor: self.spring_floor[order[j]],
                        kind: Kind::SpringSide,
                    };
                    len += 1;
                }
            }
            let events = &events[..len];
            self.build(m);
            let prop = self.props[m].as_ref().expect("built");
            let Some(e) = walk(
                prop,
                &w,
                self.coarse,
                tick,
                events,
                total,
                &mut t,
                &mut x,
                rate_w,
            ) else {
                break;
            };
            if matches!(e.kind, Kind::Breakaway { .. }) || switches >= MAX_SWITCHES {
                stopped = true;
                break;
            }
            switches += 1;
            x[e.index] = e.level;
            if e.kind == Kind::DampingSide {
                side = usize::from(departure(&a, &x, &w, W) <= 0.0);
            } else {
                // the elements at this deflection change side together
                let at = -e.level;
                let above = d[..n].iter().filter(|v| **v > at).count();
                let on = d[..n].iter().filter(|v| **v == at).count();
                forward = above
                    + if departure(&a, &x, &w, P) >= 0.0 {
                        on
                    } else {
                        0
                    };
            }
        }
        self.switches += u64::from(switches);
        let stopped = stopped || (t as f64) < wanted;
        self.advances += 1;
        self.stops += u64::from(stopped);
        let p = x[P];
        if D > 3 {
            chain[1] = x[3];
        }
        Some(Advance {
            ticks: t,
            next: State::new(x[I], start[ANGLE] + p, x[W], p),
            chain,
            stopped,
        })
    }
}

#[path = "stuck_exact/chained.rs"]
mod chained;
pub(crate) use chained::Exact;

#[cfg(test)]
#[path = "stuck_exact/tests.rs"]
mod tests;
