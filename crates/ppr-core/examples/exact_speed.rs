//! W1 and a W2-like batch on the stiction spring: the fixed 10 us step against the exact
//! stepper (time ratio, accuracy against a 1 us fixed-step run, sensor agreement).
//!
//! `cargo run --release -p ppr-core --example exact_speed` (run it on a quiet machine).
//!
//! It prints, for W1 and for the batch, the median time of each stepper and their ratio, the
//! largest position difference and the sensor agreement; the figures of a run are in
//! BENCHMARKS.md ("Exact stepper of the piecewise-affine plant"). The fixed 10 us step places
//! each switch inside its sub-step; it is within 3.3e-8 mm of the exact run on W1 and reads
//! the same sensor sequence on W1 and on 99 of the 100 trials.

use ppr_core::controller::PprParams;
use ppr_core::friction::StictionSpring;
use ppr_core::{ControllerSpec, Friction, Plant, SimulationConfig, Stepper, Trajectory, simulate};
use std::time::Instant;

fn config(stepper: Stepper, substep: f64) -> SimulationConfig {
    SimulationConfig {
        stepper,
        substep,
        ..SimulationConfig::paper(2.0)
    }
}

fn max_diff(a: &Trajectory, b: &Trajectory) -> f64 {
    a.position
        .iter()
        .zip(&b.position)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Median wall time (s) of `runs` calls of `f`.
fn median(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[runs / 2]
}

/// Trial `k` of the batch: levels, K_s and D scaled by factors in [0.9, 1.1] and a step of
/// +-(0.05..0.2) mm, from a fixed low-discrepancy sequence (golden-ratio multiples).
fn trial(k: usize) -> (Plant, f64) {
    let draw = |j: usize| ((k * 7 + j) as f64 * 0.618_033_988_749_895).fract();
    let f = |j: usize| 0.9 + 0.2 * draw(j);
    let mut m = StictionSpring::paper();
    m.levels.coulomb_forward *= f(0);
    m.levels.coulomb_backward *= f(1);
    m.levels.static_forward = (m.levels.static_forward * f(2)).max(m.levels.coulomb_forward);
    m.levels.static_backward = (m.levels.static_backward * f(3)).max(m.levels.coulomb_backward);
    m.stiffness_forward *= f(4);
    m.stiffness_backward *= f(5);
    let mut plant = Plant {
        friction: Friction::StictionSpring(m),
        ..Plant::paper()
    };
    plant.damping_forward *= f(6);
    plant.damping_backward *= f(7);
    let size = 0.05 + 0.15 * draw(8);
    (plant, if k.is_multiple_of(2) { size } else { -size })
}

fn main() {
    let spec = ControllerSpec::Ppr(PprParams::paper());
    let plant = Plant {
        friction: Friction::StictionSpring(StictionSpring::paper()),
        ..Plant::paper()
    };
    let run =
        |plant: &Plant, r: f64, c: SimulationConfig| simulate(plant, &spec, &[r], &c).unwrap();
    let exact = run(&plant, 0.1, config(Stepper::Exact, 10e-6));
    let fixed = run(&plant, 0.1, config(Stepper::FixedStep, 10e-6));
    let fine = run(&plant, 0.1, config(Stepper::FixedStep, 1e-6));
    println!("W1 (+0.1 mm, 2 s, PPR Table 2, stiction spring, 250 Hz)");
    println!(
        "  max |y - y_1us|: fixed 10 us {:.3e} mm, exact {:.3e} mm; fixed 10 us vs exact {:.3e} mm",
        max_diff(&fixed, &fine),
        max_diff(&exact, &fine),
        max_diff(&fixed, &exact)
    );
    let first = |a: &Trajectory, b: &Trajectory| {
        a.measured.iter().zip(&b.measured).position(|(x, y)| x != y)
    };
    println!(
        "  first differing sensor sample: fixed 10 us vs exact {:?}, 1 us vs exact {:?}",
        first(&fixed, &exact),
        first(&fine, &exact)
    );
    let until = |a: &Trajectory, b: &Trajectory| {
        let n = first(a, b).unwrap_or(a.len());
        (0..n)
            .map(|k| (a.position[k] - b.position[k]).abs())
            .fold(0.0, f64::max)
    };
    println!(
        "  while the sensor sequences agree: max |y_fixed10 - y_exact| {:.3e} mm, max |y_1us - y_exact| {:.3e} mm",
        until(&fixed, &exact),
        until(&fine, &exact)
    );
    let runs = 7;
    let t_fixed = median(runs, || {
        std::hint::black_box(run(&plant, 0.1, config(Stepper::FixedStep, 10e-6)));
    });
    let t_exact = median(runs, || {
        std::hint::black_box(run(&plant, 0.1, config(Stepper::Exact, 10e-6)));
    });
    println!(
        "  median of {runs}: fixed 10 us {:.3} ms, exact {:.3} ms, ratio {:.1}x",
        t_fixed * 1e3,
        t_exact * 1e3,
        t_fixed / t_exact
    );
    let trials: Vec<(Plant, f64)> = (0..100).map(trial).collect();
    let batch = |stepper| {
        for (p, r) in &trials {
            std::hint::black_box(run(p, *r, config(stepper, 10e-6)));
        }
    };
    let mut agree = 0;
    for (p, r) in &trials {
        agree += usize::from(
            first(
                &run(p, *r, config(Stepper::FixedStep, 10e-6)),
                &run(p, *r, config(Stepper::Exact, 10e-6)),
            )
            .is_none(),
        );
    }
    let b_fixed = median(5, || batch(Stepper::FixedStep));
    let b_exact = median(5, || batch(Stepper::Exact));
    println!("W2-like (100 trials, +-10 % levels/K_s/D, steps +-(0.05..0.2) mm, one thread)");
    println!(
        "  median of 5: fixed 10 us {:.1} ms, exact {:.1} ms, ratio {:.1}x; same sensor sequence in {agree} of 100",
        b_fixed * 1e3,
        b_exact * 1e3,
        b_fixed / b_exact
    );
}
