//! `cargo bench --bench sweep`: W2, the Monte Carlo of 1000 W1 trials, on 1 and 2 threads
//! (measured on its first 64 trials, so a sample takes seconds, not minutes; the trials are
//! the same in both runs, so the ratio is the scaling).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ppr_core::monte_carlo::run_range;
use std::hint::black_box;
use std::sync::atomic::AtomicBool;

/// Trials per measured call.
const TRIALS: u64 = 64;

fn w2_sweep(c: &mut Criterion) {
    let spec = ppr_benches::w2();
    let cancel = AtomicBool::new(false);
    let mut group = c.benchmark_group("w2");
    group.sample_size(10);
    group.throughput(Throughput::Elements(TRIALS));
    for threads in [1, 2] {
        group.bench_function(format!("w2_{TRIALS}_trials_2s_{threads}_threads"), |b| {
            b.iter(|| run_range(black_box(&spec), 0, TRIALS, Some(threads), &cancel).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, w2_sweep);
criterion_main!(benches);
