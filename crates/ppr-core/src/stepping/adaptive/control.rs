//! The step-size control the adaptive steppers share ([`super::AdaptiveStepper`] and
//! [`crate::stepping::gms::adaptive::AdaptiveGmsStepper`]): the error scales and norm, the
//! proposal after an accepted or a rejected step, the landing on the sample instant, and the
//! never-hang checkpoint (see the module documentation of [`super`]).

use super::{
    CURRENT_TIME, GROWTH, MIN_STEP, RELATIVE_PER_MM, ROS2_TOLERANCE_FACTOR, SAFETY, SHRINK,
    SPEED_TIME,
};
use crate::config::{MAX_SUBSTEP, SUBSTEP_CHUNK, SimulationConfig};
use crate::dynamics::{ANGLE, BRISTLE, CURRENT, SPEED, State};
use crate::stepping::{Cancel, HoldStop};

/// The error scales of one step (see the module documentation of [`super`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scales {
    /// `1 / s_j` of the absolute parts, `[i, theta, omega, z]`.
    pub(crate) inverse_absolute: [f64; 4],
    /// The relative part of the speed and current scales.
    pub(crate) relative: f64,
}

impl Scales {
    /// The scales of tolerance `tolerance` (mm) on a screw of ratio `screw_ratio` (`G_r`,
    /// mm/rad).
    pub(crate) fn new(tolerance: f64, screw_ratio: f64) -> Self {
        let angle = tolerance / screw_ratio;
        Scales {
            inverse_absolute: [
                CURRENT_TIME / angle,
                1.0 / angle,
                SPEED_TIME / angle,
                1.0 / angle,
            ],
            relative: tolerance * RELATIVE_PER_MM,
        }
    }

    /// `max_j |e_j| / s_j` of the estimate `e` of the step from `x` to `next`.
    #[inline(always)]
    pub(crate) fn error(&self, x: &State, next: &State, e: &State) -> f64 {
        let w = &self.inverse_absolute;
        let scaled = |j: usize| {
            let s = 1.0 + self.relative * w[j] * x[j].abs().max(next[j].abs());
            e[j].abs() * w[j] / s
        };
        scaled(CURRENT)
            .max(e[ANGLE].abs() * w[ANGLE])
            .max(scaled(SPEED))
            .max(e[BRISTLE].abs() * w[BRISTLE])
    }

    /// `1 / s_i` of the current's absolute part, 1/A.
    pub(crate) fn inverse_current(&self) -> f64 {
        self.inverse_absolute[CURRENT]
    }

    /// `1 / s_theta`, 1/rad.
    pub(crate) fn inverse_angle(&self) -> f64 {
        self.inverse_absolute[ANGLE]
    }

    /// `1 / s_T` of a friction torque error, 1/(N m), for inertia `1 / inverse_inertia`
    /// (`J`): a torque error `dT` counts as the speed error `dT SPEED_TIME / J` it makes
    /// over [`SPEED_TIME`] (absolute part of the speed scale).
    pub(crate) fn inverse_torque(&self, inverse_inertia: f64) -> f64 {
        self.inverse_absolute[SPEED] * SPEED_TIME * inverse_inertia
    }
}

/// The step-size controller's state, carried across samples: the scales, the longest step,
/// the proposal, and the counts of accepted and rejected steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Control {
    pub(crate) scales: Scales,
    /// The longest step, s.
    pub(crate) longest: f64,
    /// The step proposed for the next attempt, s.
    pub(crate) proposal: f64,
    /// Seconds of one sub-step of the loop's count (`advance(u, n)` advances `n` of them).
    pub(crate) substep: f64,
    pub(crate) steps: u64,
    pub(crate) rejected: u64,
    /// The order `p` of the error estimate in `h`, 3 (RODAS3) or 2 (ROS2): the proposal
    /// scales the step by `err^(-1/p)`.
    pub(crate) third_order: bool,
}

impl Control {
    /// At rest, for step tolerance `tolerance` (mm), screw ratio `screw_ratio` (mm/rad), the
    /// longest step `longest` (s), the loop's sub-step `substep` (s) and an estimate of
    /// order 3 (`third_order`, RODAS3) or 2 (ROS2, whose scales are those of
    /// [`ROS2_TOLERANCE_FACTOR`] times the tolerance).
    pub(crate) fn new(
        tolerance: f64,
        screw_ratio: f64,
        longest: f64,
        substep: f64,
        third_order: bool,
    ) -> Self {
        let tolerance = if third_order {
            tolerance
        } else {
            tolerance * ROS2_TOLERANCE_FACTOR
        };
        Control {
            scales: Scales::new(tolerance, screw_ratio),
            longest,
            // the first step starts short: the voltage steps at t = 0
            proposal: (longest * 1e-2).max(MIN_STEP),
            substep,
            steps: 0,
            rejected: 0,
            third_order,
        }
    }

    /// `SAFETY err^(-1/p)` clamped to `[SHRINK, largest]`. The root is skipped where the
    /// clamp certainly decides (beyond 1 % of the error at either edge), so the bits are those
    /// of the clamped root, at no root's cost on the steps the growth limit sets (an axis at
    /// rest: nearly all of them).
    /// `root` gives `err^(1/p)` when it is needed.
    #[inline(always)]
    fn factor(&self, err: f64, largest: f64, root: impl FnOnce() -> f64) -> f64 {
        let edge = |f: f64| {
            let e = SAFETY / f;
            if self.third_order { e * e * e } else { e * e }
        };
        if err > 1.01 * edge(SHRINK) {
            SHRINK
        } else if err < 0.99 * edge(largest) {
            largest
        } else {
            (SAFETY / root()).clamp(SHRINK, largest)
        }
    }

    /// `err^(1/p)`, `p` the order of the estimate.
    #[inline(always)]
    fn root(&self, err: f64) -> f64 {
        if self.third_order {
            portable_cbrt(err)
        } else {
            err.sqrt()
        }
    }

    /// The control of a run of `config` (checked): its `step_tolerance`, steps up to
    /// [`MAX_SUBSTEP`] (at most the sample period), time counted in the run's sub-steps.
    pub(crate) fn for_run(config: &SimulationConfig, screw_ratio: f64, third_order: bool) -> Self {
        let longest = MAX_SUBSTEP.min(1.0 / config.sample_rate);
        let (_, substep) = config.substeps();
        Self::new(
            config.step_tolerance,
            screw_ratio,
            longest,
            substep,
            third_order,
        )
    }

    /// The proposal after a step of `step` s accepted with error `err`, `h` the proposal it
    /// was taken under (longer when the step was shortened to land on the sample: then the
    /// proposal is not shortened).
    #[inline(always)]
    pub(crate) fn after_accepted(&self, err: f64, step: f64, h: f64) -> f64 {
        self.after_accepted_rooted(err, || self.root(err), step, h)
    }

    /// [`Control::after_accepted`] with `root` giving `err^(1/p)` (the adaptive lanes
    /// compute it for every lane at once: the same bits).
    #[inline(always)]
    pub(crate) fn after_accepted_rooted(
        &self,
        err: f64,
        root: impl FnOnce() -> f64,
        step: f64,
        h: f64,
    ) -> f64 {
        // err^(-1/p) with err = 0 the largest growth; NaN (a non-finite step) too
        let factor = if err > 0.0 {
            self.factor(err, GROWTH, root)
        } else {
            GROWTH
        };
        let grown = (step * factor).min(self.longest);
        if step < h { grown.max(h) } else { grown }
    }

    /// The proposal after a step of `step` s rejected with error `err`.
    #[inline(always)]
    pub(crate) fn after_rejected(&self, err: f64, step: f64) -> f64 {
        self.after_rejected_rooted(err, || self.root(err), step)
    }

    /// [`Control::after_rejected`] with `root` giving `err^(1/p)`.
    #[inline(always)]
    pub(crate) fn after_rejected_rooted(
        &self,
        err: f64,
        root: impl FnOnce() -> f64,
        step: f64,
    ) -> f64 {
        (step * self.factor(err, 1.0, root)).max(MIN_STEP)
    }

    /// Records a sample's (or a stopped part's) work: `steps` accepted, `rejected`, and the
    /// proposal `h` carried into the next.
    #[inline(always)]
    pub(crate) fn record(&mut self, h: f64, steps: u64, rejected: u64) {
        self.proposal = h;
        self.steps += steps;
        self.rejected += rejected;
    }

    /// After every [`SUBSTEP_CHUNK`] attempts of this sample (`attempts`) at time `t` into
    /// it: the work so far against `budget`, and `cancel`.
    #[inline(always)]
    pub(crate) fn checkpoint(
        &self,
        attempts: u64,
        t: f64,
        budget: u64,
        cancel: Option<&dyn Cancel>,
    ) -> Option<HoldStop> {
        if !attempts.is_multiple_of(SUBSTEP_CHUNK as u64) {
            return None;
        }
        if self.steps + self.rejected + attempts > budget {
            return Some(HoldStop::OutOfBudget {
                done: (t / self.substep) as usize,
            });
        }
        if cancel.is_some_and(|c| c.cancelled()) {
            return Some(HoldStop::Cancelled);
        }
        None
    }
}

/// The next step under proposal `h` with `remaining` s left to the sample instant, and
/// whether it lands there: the rest in one step, or in two equal ones.
#[inline(always)]
pub(crate) fn landing(h: f64, remaining: f64) -> (f64, bool) {
    if h >= remaining {
        (remaining, true)
    } else if 2.0 * h > remaining {
        (0.5 * remaining, false)
    } else {
        (h, false)
    }
}

/// The [`crate::stepping::PlantStepper`] methods of an adaptive stepper with a `control:
/// Control` field and an `integrate(u, span, budget, cancel)` method: `advance`, `hold`
/// (the budget on every attempt, accepted or rejected, the cancel flag asked every
/// [`SUBSTEP_CHUNK`] attempts), `refinements` (the rejected attempts) and `steps`.
macro_rules! adaptive_plant_stepper_methods {
    () => {
        /// Advances `n` sub-steps' time; the loop calls [`PlantStepper::hold`].
        fn advance(&mut self, u: f64, substeps: usize) {
            let span = substeps as f64 * self.control.substep;
            let _ = self.integrate(u, span, u64::MAX, None);
        }

        /// One sample of `substeps` sub-steps' time, with the budget on every attempt
        /// (accepted or rejected) and the cancel flag asked every `SUBSTEP_CHUNK` attempts.
        fn hold(
            &mut self,
            u: f64,
            substeps: usize,
            budget: u64,
            cancel: &dyn $crate::stepping::Cancel,
        ) -> std::result::Result<(), $crate::stepping::HoldStop> {
            let span = substeps as f64 * self.control.substep;
            self.integrate(u, span, budget, Some(cancel))
        }

        /// Rejected attempts (each retried shorter).
        fn refinements(&self) -> u64 {
            self.control.rejected
        }

        fn steps(&self) -> u64 {
            self.control.steps
        }
    };
}
pub(crate) use adaptive_plant_stepper_methods;

/// `x^(1/3)` for `x >= 0` by IEEE-754 operations only: the exponent split off exactly, then
/// six Newton steps `y = (2 y + a / y^2) / 3` from the chord of `[1, 8]`, so the step sequence
/// of RODAS3 is the same on every machine (libm's `cbrt` is not correctly rounded and may
/// differ between platforms; `sqrt` is). Within 1 ulp of `cbrt` (tested); 0, `inf` and NaN
/// are returned as they are.
#[inline]
pub(crate) fn portable_cbrt(x: f64) -> f64 {
    if !(x > 0.0 && x < f64::INFINITY) {
        return x;
    }
    positive_cbrt(x)
}

/// [`portable_cbrt`] of every lane of `x`, each the bits of the scalar function: the same
/// operations, on all lanes at once (no branch per lane, so that they overlap).
#[inline(always)]
pub(crate) fn portable_cbrt_lanes<const N: usize>(x: [f64; N]) -> [f64; N] {
    std::array::from_fn(|l| {
        let v = x[l];
        let special = !(v > 0.0 && v < f64::INFINITY);
        // a special lane's own root is computed on 1 and discarded
        let root = positive_cbrt(if special { 1.0 } else { v });
        if special { v } else { root }
    })
}

/// The root of [`portable_cbrt`] for `0 < x < inf`.
#[inline(always)]
fn positive_cbrt(x: f64) -> f64 {
    // subnormals scaled into the normal range: 2^54, whose cube root is 2^18
    let (x, scale) = if x < f64::MIN_POSITIVE {
        (x * 18_014_398_509_481_984.0, 1.0 / 262_144.0)
    } else {
        (x, 1.0)
    };
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mantissa = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    let (k, r) = (exponent.div_euclid(3), exponent.rem_euclid(3));
    let a = mantissa * [1.0, 2.0, 4.0][r as usize];
    let mut y = 1.0 + (a - 1.0) / 7.0;
    for _ in 0..6 {
        y = (2.0 * y + a / (y * y)) / 3.0;
    }
    y * f64::from_bits(((k + 1023) as u64) << 52) * scale
}

#[cfg(test)]
mod tests {
    use super::portable_cbrt;

    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn portable_cbrt_is_within_one_ulp_of_libm_and_keeps_the_special_values() {
        let mut worst = 0;
        let mut x = 1e-320_f64;
        while x < 1e300 {
            for m in [1.0, 1.37, 2.0, 2.9, 4.0, 6.1, 7.99] {
                let v = x * m;
                worst = worst.max(ulps(portable_cbrt(v), v.cbrt()));
            }
            x *= 3.7;
        }
        assert!(worst <= 1, "worst {worst} ulp");
        for (v, root) in [(8.0, 2.0), (27.0, 3.0), (1.0, 1.0), (0.125, 0.5)] {
            assert!(ulps(portable_cbrt(v), root) <= 1, "{v}");
        }
        assert_eq!(portable_cbrt(0.0), 0.0);
        assert_eq!(portable_cbrt(f64::INFINITY), f64::INFINITY);
        assert!(portable_cbrt(f64::NAN).is_nan());
        // the lanes: the scalar bits, special values included
        let mut x = 1e-320_f64;
        while x < 1e300 {
            let v = [
                x,
                0.0,
                x * 2.9,
                f64::INFINITY,
                x * 7.99,
                f64::NAN,
                -x,
                x * 1.37,
            ];
            let lanes = super::portable_cbrt_lanes(v);
            for l in 0..8 {
                assert_eq!(
                    lanes[l].to_bits(),
                    portable_cbrt(v[l]).to_bits(),
                    "{}",
                    v[l]
                );
            }
            x *= 3.7;
        }
    }
}
