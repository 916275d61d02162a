//! `cargo bench`: the closed loop.

use criterion::{Criterion, criterion_group, criterion_main};
use ppr_core::simulate;
use std::hint::black_box;

fn w1_ppr_step(c: &mut Criterion) {
    let (plant, spec, reference, config) = ppr_benches::w1();
    let mut group = c.benchmark_group("closed_loop");
    group.sample_size(20);
    group.bench_function("w1_ppr_step_2s_lugre_10us", |b| {
        b.iter(|| simulate(black_box(&plant), &spec, &reference, &config).unwrap())
    });
    group.finish();
}

criterion_group!(benches, w1_ppr_step);
criterion_main!(benches);
