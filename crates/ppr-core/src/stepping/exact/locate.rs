//! Locating an event inside one grid interval by binary descent on the exact solution.
//!
//! From the interval's start, steps `tau_k` of the finer levels are tried in decreasing
//! order and each is taken when the predicate still holds at its end: one mat-vec pair per
//! level, and the result is the last point (to `T / 2^FINEST`) where it holds.
//! [`walk`] advances one mode along the detection grid to its first event, for both exact
//! steppers (the stiction spring's and the all-stuck GMS contact's).

use super::modes::{Event, P, W};
use super::propagator::{FINEST, Propagator};
use nalgebra::SVector;

/// A state inside an interval: ticks (units of `T / 2^FINEST`) from its start, and `x`.
pub type Point<const D: usize = 3> = (u64, SVector<f64, D>);

/// Ticks of level `k`.
#[inline(always)]
pub fn ticks(k: usize) -> u64 {
    1u64 << (FINEST - k)
}

/// The next interval of a grid walk at tick `t` of `total` (levels no coarser than the one of
/// `coarse_ticks`, each interval starting on a multiple of its own length, the last ones
/// finer to land on `total`): its ticks and its level.
#[inline(always)]
pub fn next_interval(t: u64, total: u64, coarse_ticks: u64) -> (u64, usize) {
    let remaining = total - t;
    let mut chunk = coarse_ticks.min(1u64 << (63 - remaining.leading_zeros()));
    if t != 0 {
        chunk = chunk.min(1u64 << t.trailing_zeros());
    }
    (chunk, FINEST - chunk.trailing_zeros() as usize)
}

/// The descent from `x0` over levels `first..=FINEST`, never beyond `limit` ticks: the last
/// point where `holds` is true (the start itself when no step keeps it).
#[inline]
fn descend<const D: usize>(
    prop: &Propagator<D>,
    x0: &SVector<f64, D>,
    w: &SVector<f64, D>,
    first: usize,
    limit: u64,
    holds: impl Fn(&SVector<f64, D>) -> bool,
) -> Point<D> {
    let mut x = *x0;
    let mut t = 0;
    for k in first..=FINEST {
        let step = ticks(k);
        if t + step > limit {
            continue;
        }
        let candidate = prop.step(k, &x, w);
        if holds(&candidate) {
            x = candidate;
            t += step;
        }
    }
    (t, x)
}

/// How an interval's end relates to an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    /// `e <= -floor` at the end: one crossing inside.
    Crossed,
    /// `e` holds at both ends but turns from approaching 0 to receding: maybe two crossings.
    Tangent,
    /// Nothing to locate.
    Clear,
}

/// The detection test of `event` on an interval with ends `x0`, `x1` and the rates of the
/// speed `rw0`, `rw1` (rad/s^2) there.
#[inline(always)]
pub fn classify<const D: usize>(
    event: &Event,
    x0: &SVector<f64, D>,
    x1: &SVector<f64, D>,
    rw0: f64,
    rw1: f64,
) -> Sign {
    if event.value(x1) <= -event.floor {
        return Sign::Crossed;
    }
    let (r0, r1) = if event.index == W {
        (rw0, rw1)
    } else {
        (x0[W], x1[W])
    };
    if event.sign * r0 <= 0.0 && event.sign * r1 > 0.0 {
        Sign::Tangent
    } else {
        Sign::Clear
    }
}

/// Where `event` fires in the interval of level `k` starting at `x0` (propagator `prop`,
/// forcing `w`): the last point before `e` reaches 0, or `None` for a tangency that stays
/// clear of the floor. `rate(x)` is `d x[event.index] / dt` at `x` in the interval's mode
/// (used for a tangency).
pub fn locate<const D: usize>(
    prop: &Propagator<D>,
    event: &Event,
    sign: Sign,
    x0: &SVector<f64, D>,
    w: &SVector<f64, D>,
    k: usize,
    rate: impl Fn(&SVector<f64, D>) -> f64,
) -> Option<Point<D>> {
    let limit = match sign {
        Sign::Clear => return None,
        Sign::Crossed => ticks(k),
        Sign::Tangent => {
            // the extremum of e: the last point where it still approaches 0
            let (t_star, x_star) = descend(prop, x0, w, k + 1, ticks(k), |x| {
                event.sign * rate(x) <= 0.0
            });
            if event.value(&x_star) > -event.floor {
                return None;
            }
            t_star
        }
    };
    Some(descend(prop, x0, w, k + 1, limit, |x| event.value(x) > 0.0))
}

/// Whether an angle event `e` that [`classify`] finds tangent on an interval of `seconds` s
/// with ends `x0`, `x1` (speed rates `rw0`, `rw1`) stays clear of 0 on it without its descent:
/// with the speed monotone on the interval (its rate of one sign at both ends: an interval of
/// the detection grid has at most one extremum of any linear function of the state) the angle
/// moves at most `M s` in `s` seconds, `M = max(|omega_0|, |omega_1|)`, so `e >= (e_0 + e_1 -
/// seconds M) / 2` throughout. The descent would find no crossing there either: skipping it
/// changes no bit.
#[inline(always)]
fn clear_of<const D: usize>(
    e: &Event,
    x0: &SVector<f64, D>,
    x1: &SVector<f64, D>,
    rw0: f64,
    rw1: f64,
    seconds: f64,
) -> bool {
    let speed = x0[W].abs().max(x1[W].abs());
    rw0 * rw1 > 0.0 && e.value(x0) + e.value(x1) > seconds * speed
}

/// Walks one mode (propagators `prop`, forcing `w`, the speed's rate `rate_w(x)`) along the
/// detection grid of level `coarse` from tick `t` and state `x` toward tick `total` (ticks of
/// `tick` s), testing `events` on every interval ([`classify`], a tangent angle event cleared
/// without its descent where it cannot reach its level, [`clear_of`]) and locating those
/// that may fire ([`locate`]): the earliest event, with `t` and `x` at the last point before
/// it, or `None` with `t = total` and `x` there.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn walk<'e, const D: usize>(
    prop: &Propagator<D>,
    w: &SVector<f64, D>,
    coarse: usize,
    tick: f64,
    events: &'e [Event],
    total: u64,
    t: &mut u64,
    x: &mut SVector<f64, D>,
    rate_w: impl Fn(&SVector<f64, D>) -> f64,
) -> Option<&'e Event> {
    let coarse_ticks = ticks(coarse);
    let g = prop.psi[coarse] * w;
    let mut rw0 = rate_w(x);
    while *t < total {
        let (chunk, k) = next_interval(*t, total, coarse_ticks);
        let x1 = if k == coarse {
            prop.phi[k] * *x + g
        } else {
            prop.step(k, x, w)
        };
        let rw1 = rate_w(&x1);
        let mut first: Option<(u64, SVector<f64, D>, &Event)> = None;
        for e in events {
            let sign = classify(e, x, &x1, rw0, rw1);
            if sign == Sign::Clear
                || (sign == Sign::Tangent
                    && e.index == P
                    && clear_of(e, x, &x1, rw0, rw1, chunk as f64 * tick))
            {
                continue;
            }
            let rate = |y: &SVector<f64, D>| if e.index == P { y[W] } else { rate_w(y) };
            if let Some((dt, xe)) = locate(prop, e, sign, x, w, k, rate)
                && first.is_none_or(|(best, _, _)| dt < best)
            {
                first = Some((dt, xe, e));
            }
        }
        match first {
            None => {
                *x = x1;
                rw0 = rw1;
                *t += chunk;
            }
            Some((dt, xe, e)) => {
                *t += dt;
                *x = xe;
                return Some(e);
            }
        }
    }
    None
}
