//! `cargo bench`: the closed loop and the controller alone.

use criterion::{Criterion, criterion_group, criterion_main};
use ppr_core::controller::{Controller, PprParams};
use ppr_core::{ControllerSpec, simulate};
use std::hint::black_box;

/// W1: one 2 s closed-loop PPR step (200 000 sub-steps).
fn w1_ppr_step(c: &mut Criterion) {
    let (plant, spec, reference, config) = ppr_benches::w1();
    let mut group = c.benchmark_group("closed_loop");
    group.sample_size(20);
    group.bench_function("w1_ppr_step_2s_lugre_10us", |b| {
        b.iter(|| simulate(black_box(&plant), &spec, &reference, &config).unwrap())
    });
    group.finish();
}

/// W3: the PPR state machine for one sample, as a real-rig stepper runs it.
fn w3_ppr_sample(c: &mut Criterion) {
    let mut ppr = ControllerSpec::Ppr(PprParams::paper()).build(4e-3).unwrap();
    let measured: Vec<f64> = (0..1024)
        .map(|k| 0.1 - 4e-3 * (-(k as f64) / 50.0).exp())
        .collect();
    let mut k = 0usize;
    c.bench_function("w3_ppr_sample", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            black_box(ppr.step(black_box(0.1), measured[k]))
        })
    });
}

criterion_group!(benches, w1_ppr_step, w3_ppr_sample);
criterion_main!(benches);
