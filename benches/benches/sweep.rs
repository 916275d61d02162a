//! `cargo bench --bench sweep`: a Monte Carlo sweep of 16 short PPR steps on 1 and 2 threads.

use criterion::{Criterion, criterion_group, criterion_main};
use ppr_core::controller::PprParams;
use ppr_core::monte_carlo::{Distribution, SweepSpec, run_range};
use ppr_core::{ControllerSpec, Plant, SimulationConfig};
use std::hint::black_box;
use std::sync::atomic::AtomicBool;

/// W4: 16 trials of a 0.2 s +0.1 mm PPR step (paper presets, 10 us sub-step), inertia and
/// pulse level drawn.
fn w4() -> SweepSpec {
    SweepSpec {
        plant: Plant::paper(),
        controller: ControllerSpec::Ppr(PprParams::paper()),
        reference: 0.1,
        config: SimulationConfig::paper(0.2),
        tolerance: 1e-3,
        seed: 1,
        varied: vec![
            (
                "plant.inertia".into(),
                Distribution::Truncated {
                    inner: Box::new(Distribution::Normal {
                        mean: 2.02e-3,
                        std: 2e-4,
                    }),
                    low: 1e-3,
                    high: 3e-3,
                },
            ),
            (
                "controller.pulse_level".into(),
                Distribution::Uniform {
                    low: 0.05,
                    high: 0.2,
                },
            ),
        ],
        grid: vec![],
    }
}

fn w4_sweep(c: &mut Criterion) {
    let spec = w4();
    let cancel = AtomicBool::new(false);
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    for threads in [1, 2] {
        group.bench_function(format!("w4_16_trials_0.2s_{threads}_threads"), |b| {
            b.iter(|| run_range(black_box(&spec), 0, 16, Some(threads), &cancel).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, w4_sweep);
criterion_main!(benches);
