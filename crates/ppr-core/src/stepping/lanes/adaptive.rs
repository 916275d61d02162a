//! [`AdaptiveLuGreLanes`]: the RODAS3 attempt of the adaptive stepper
//! ([`crate::stepping::rodas3::rodas3_step`] and the error norm `Scales::error` of
//! `adaptive/control.rs`) for `N` inductive plants with uniform LuGre friction at once, each
//! lane with its own state, voltage and step length. What to do with an attempt (accept or
//! reject it, the next proposal, the landing on the sample instant) stays per lane, in the
//! scalar code of the adaptive stepper's control: the batched loop of
//! [`crate::batch`] drives it.
//!
//! The plant on lanes is [`super::lugre_plant`]'s, the stages are those of the scalar
//! `rodas3::stages` in the same order, with the same constants, so each lane gets the scalar
//! bits (tested against the scalar step). A lane whose `W` the scalar block elimination
//! does not factor (the scalar step then takes its dense LU) is redone by the scalar step
//! itself.

// Lane loops index several per-lane arrays at once: an index reads clearest.
#![allow(clippy::needless_range_loop)]

use super::lugre_plant::{LaneState, LuGrePlant};
use super::values::{Lanes, Mask};
use crate::dynamics::{ANGLE, BRISTLE, CURRENT, Motor, SPEED, State};
use crate::friction::PreparedLuGre;
use crate::stepping::adaptive::{Scales, portable_cbrt_lanes};
use crate::stepping::rodas3::{C21, C31, C32, C41, C42, C43, GAMMA, rodas3_step};

/// One attempt of every lane: the third-order solution, its error `max_j |e_j| / s_j`, and
/// whether the solution is finite.
#[derive(Debug, Clone, Copy)]
pub struct Attempt<const N: usize> {
    /// The solution, lane by lane.
    pub next: [State; N],
    /// `Scales::error` of the estimate.
    pub error: [f64; N],
    /// Whether every entry of the solution is finite.
    pub finite: Mask<N>,
    /// `error^(1/3)` (`portable_cbrt`), for the next proposal.
    pub root: [f64; N],
}

/// `N` inductive plants with uniform LuGre friction and their error scales, for RODAS3
/// attempts on lanes.
#[derive(Debug, Clone)]
pub struct AdaptiveLuGreLanes<const N: usize> {
    motors: [Motor; N],
    frictions: [PreparedLuGre; N],
    plant: LuGrePlant<N>,
    /// `1 / s_j` of the absolute parts of the scales, and their relative part.
    inverse_absolute: [Lanes<N>; 4],
    relative: Lanes<N>,
}

impl<const N: usize> AdaptiveLuGreLanes<N> {
    /// The lanes of `motors`, `frictions` and the error scales `scales`; `None` unless every
    /// motor is inductive.
    pub(crate) fn new(
        motors: [Motor; N],
        frictions: [PreparedLuGre; N],
        scales: &[Scales; N],
    ) -> Option<Self> {
        Some(AdaptiveLuGreLanes {
            plant: LuGrePlant::new(&motors, &frictions)?,
            motors,
            frictions,
            inverse_absolute: std::array::from_fn(|j| {
                Lanes(std::array::from_fn(|l| scales[l].inverse_absolute[j]))
            }),
            relative: Lanes(std::array::from_fn(|l| scales[l].relative)),
        })
    }

    /// Lane `l`'s motor and friction.
    pub fn lane(&self, l: usize) -> (&Motor, &PreparedLuGre) {
        (&self.motors[l], &self.frictions[l])
    }

    /// One RODAS3 attempt of every lane: lane `l` from `x[l]` under `u[l]` (V), `step[l]` s
    /// long. Each lane's solution and error are the bits of `rodas3_step` and
    /// `Scales::error`.
    #[inline(always)]
    pub fn attempt(&self, x: &[State; N], u: &[f64; N], step: &[f64; N]) -> Attempt<N> {
        let lanes = LaneState(std::array::from_fn(|j| {
            Lanes(std::array::from_fn(|l| x[l][j]))
        }));
        let (next, estimate, factored) = self.stages(&lanes, Lanes(*u), Lanes(*step));
        let error = self.error(&lanes, &next, &estimate);
        let mut out = Attempt {
            next: std::array::from_fn(|l| State::from_fn(|j, _| next.at(j, l))),
            error: error.0,
            finite: std::array::from_fn(|l| {
                let s = |j| next.at(j, l).abs();
                (s(0) + s(1) + s(2) + s(3)) < f64::INFINITY
            }),
            root: [0.0; N],
        };
        for l in 0..N {
            if !factored[l] {
                // the scalar step's dense-LU fallback, by the scalar step itself
                let (motor, friction) = (&self.motors[l], &self.frictions[l]);
                let (next, estimate) = rodas3_step(motor, friction, &x[l], u[l], step[l]);
                out.next[l] = next;
                out.error[l] = self.scales(l).error(&x[l], &next, &estimate);
                out.finite[l] = crate::stepping::finite(&next);
            }
        }
        out.root = portable_cbrt_lanes(out.error);
        out
    }

    /// Lane `l`'s error scales.
    fn scales(&self, l: usize) -> Scales {
        Scales {
            inverse_absolute: std::array::from_fn(|j| self.inverse_absolute[j].0[l]),
            relative: self.relative.0[l],
        }
    }

    /// `rodas3::stages` on lanes: the solution, the estimate `K_4`, and the lanes whose `W`
    /// the block elimination factors.
    #[inline(always)]
    fn stages(
        &self,
        x: &LaneState<N>,
        u: Lanes<N>,
        h: Lanes<N>,
    ) -> (LaneState<N>, LaneState<N>, Mask<N>) {
        let plant = &self.plant;
        // linearise
        let fe = plant.evaluate(x.0[SPEED], x.0[BRISTLE]);
        let f0 = plant.rate(x, u, &fe);
        let a = GAMMA * h;
        let w = plant.factor(x, &fe, a);
        let f1 = f0.scale(a);
        let k1 = w.solve(&f1);
        let k2 = w.solve(&f1.add(&k1.times(GAMMA * C21)));
        let f3 = self.stage_rate(x.add(&k1.times(2.0)), u, a);
        let k3 = w.solve(&f3.add(&k1.times(GAMMA * C31)).add(&k2.times(GAMMA * C32)));
        let f4 = self.stage_rate(x.add(&k1.times(2.0)).add(&k3), u, a);
        let k4 = w.solve(
            &f4.add(&k1.times(GAMMA * C41))
                .add(&k2.times(GAMMA * C42))
                .add(&k3.times(GAMMA * C43)),
        );
        let mut next = x.add(&k1.times(2.0)).add(&k3).add(&k4);
        plant.clamp_bristle(&mut next);
        (next, k4, w.factored())
    }

    /// `a f(y)` with `z` projected onto its interval first: the `rate` of `rodas3::stages`
    /// (a method, not a closure, so that it is inlined into the AVX build).
    #[inline(always)]
    fn stage_rate(&self, mut y: LaneState<N>, u: Lanes<N>, a: Lanes<N>) -> LaneState<N> {
        self.plant.clamp_bristle(&mut y);
        self.plant.rate_at(&y, u).scale(a)
    }

    /// `Scales::error` on lanes: `max_j |e_j| / s_j` of the estimate `e` of the step from `x`
    /// to `next`.
    #[inline(always)]
    fn error(&self, x: &LaneState<N>, next: &LaneState<N>, e: &LaneState<N>) -> Lanes<N> {
        let w = &self.inverse_absolute;
        self.scaled(CURRENT, x, next, e)
            .max(e.0[ANGLE].abs() * w[ANGLE])
            .max(self.scaled(SPEED, x, next, e))
            .max(e.0[BRISTLE].abs() * w[BRISTLE])
    }

    /// `|e_j| / s_j` of an entry with a relative part.
    #[inline(always)]
    fn scaled(
        &self,
        j: usize,
        x: &LaneState<N>,
        next: &LaneState<N>,
        e: &LaneState<N>,
    ) -> Lanes<N> {
        let w = &self.inverse_absolute;
        let s = 1.0 + self.relative * w[j] * x.0[j].abs().max(next.0[j].abs());
        e.0[j].abs() * w[j] / s
    }
}

/// [`AdaptiveLuGreLanes::attempt`] compiled with AVX (4 f64 per instruction), when the CPU
/// has it: AVX changes the width of the instructions, not the IEEE results (no FMA is
/// enabled).
#[inline(always)]
pub fn attempt_dispatched<const N: usize>(
    lanes: &AdaptiveLuGreLanes<N>,
    x: &[State; N],
    u: &[f64; N],
    step: &[f64; N],
) -> Attempt<N> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        return unsafe { attempt_avx(lanes, x, u, step) };
    }
    lanes.attempt(x, u, step)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn attempt_avx<const N: usize>(
    lanes: &AdaptiveLuGreLanes<N>,
    x: &[State; N],
    u: &[f64; N],
    step: &[f64; N],
) -> Attempt<N> {
    lanes.attempt(x, u, step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::LuGre;
    use crate::plant::Plant;

    #[test]
    fn an_attempt_on_lanes_is_the_scalar_step_and_error_bit_for_bit() {
        let motors: [Motor; 4] = std::array::from_fn(|l| {
            Motor::new(&Plant {
                ripple_amplitude: [0.0, 0.05, 0.0, -0.02][l],
                damping_forward: 50e-3 * (1.0 + 0.1 * l as f64),
                ..Plant::paper()
            })
        });
        let frictions: [PreparedLuGre; 4] = std::array::from_fn(|l| {
            LuGre {
                stiffness_forward: 72.0 * (1.0 + 0.07 * l as f64),
                ..LuGre::paper()
            }
            .prepared()
        });
        let scales: [Scales; 4] =
            std::array::from_fn(|l| Scales::new(2e-9 * (1.0 + l as f64), 0.1));
        let kernel = AdaptiveLuGreLanes::new(motors, frictions, &scales).unwrap();
        let mut checked = 0;
        for &omega in &[0.0, 1e-4, -3e-3, 0.2, -5.0, 40.0] {
            for &z in &[0.0, 2e-3, -4e-3, 6.1e-3, -8.4e-3] {
                for &step in &[1e-9, 3e-7, 1e-5, 1e-3] {
                    let x: [State; 4] = std::array::from_fn(|l| {
                        State::new(0.4 - 0.1 * l as f64, 0.1 * l as f64, omega, z * l as f64)
                    });
                    let u = [0.3, -1.0, 2.0, 0.0];
                    let steps = [step, 2.0 * step, 0.5 * step, step];
                    for attempt in [
                        kernel.attempt(&x, &u, &steps),
                        attempt_dispatched(&kernel, &x, &u, &steps),
                    ] {
                        for l in 0..4 {
                            let (next, e) =
                                rodas3_step(&motors[l], &frictions[l], &x[l], u[l], steps[l]);
                            let err = scales[l].error(&x[l], &next, &e);
                            for j in 0..4 {
                                assert_eq!(attempt.next[l][j].to_bits(), next[j].to_bits());
                            }
                            assert_eq!(attempt.error[l].to_bits(), err.to_bits());
                            assert_eq!(attempt.finite[l], crate::stepping::finite(&next));
                            let root = crate::stepping::adaptive::portable_cbrt_lanes([err])[0];
                            assert_eq!(attempt.root[l].to_bits(), root.to_bits());
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 6 * 5 * 4 * 2 * 4);
        let algebraic = Motor::new(&Plant {
            inductance: 0.0,
            ..Plant::paper()
        });
        assert!(AdaptiveLuGreLanes::new([algebraic; 4], frictions, &scales).is_none());
    }
}
