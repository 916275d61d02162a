//! `cargo bench --bench closed_loop`: W1 (one closed-loop trial) under LuGre and under GMS,
//! W3 (the PPR controller alone) and the cost of one sub-step per friction model.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ppr_core::batch::LANES;
use ppr_core::controller::{Controller, PprParams};
use ppr_core::dynamics::{Motor, State};
use ppr_core::friction::{ElastoPlastic, Gms, Levels, LuGre, NoFriction};
use ppr_core::stepping::gms::GmsStepper;
use ppr_core::stepping::lanes::{LaneStepper, LuGreLanes};
use ppr_core::stepping::{BristleStepper, CoulombStepper, PlantStepper, ros2_step_dense};
use ppr_core::{ControllerSpec, Friction, Plant, SimulationConfig, Stepper, simulate};
use std::hint::black_box;

/// W1: one 2 s closed-loop PPR step, on the default stepper and on the fixed 10 us step
/// (200 000 sub-steps; the throughput counts those for every leg).
fn w1_ppr_step(c: &mut Criterion) {
    let (plant, spec, reference, config) = ppr_benches::w1();
    let mut group = c.benchmark_group("closed_loop");
    group.sample_size(20);
    group.throughput(Throughput::Elements(200_000));
    // the default path (Stepper::Auto: error-controlled ROS2 on LuGre)
    group.bench_function("w1_ppr_step_2s_lugre_default", |b| {
        b.iter(|| simulate(black_box(&plant), &spec, &reference, &config).unwrap())
    });
    let fixed = SimulationConfig {
        stepper: Stepper::FixedStep,
        ..config
    };
    group.bench_function("w1_ppr_step_2s_lugre_fixed_10us", |b| {
        b.iter(|| simulate(black_box(&plant), &spec, &reference, &fixed).unwrap())
    });
    // issue 12: GMS must cost at most 2x LuGre per trial (Table 1's levels kept): the default
    // (Stepper::Auto: the adaptive GMS stepper) and the fixed 10 us step
    let gms = Plant {
        friction: Friction::Gms(Gms::paper()),
        ..plant
    };
    group.bench_function("w1_ppr_step_2s_gms_default", |b| {
        b.iter(|| simulate(black_box(&gms), &spec, &reference, &config).unwrap())
    });
    group.bench_function("w1_ppr_step_2s_gms_fixed_10us", |b| {
        b.iter(|| simulate(black_box(&gms), &spec, &reference, &fixed).unwrap())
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

/// Sub-steps per measured call: one 4 ms sample at 10 us.
const SUBSTEPS: usize = 400;

/// Times `SUBSTEPS` sub-steps of `stepper` under +-0.3 V reversed every call (slip, reversal
/// and presliding all occur), reported per sub-step.
fn per_substep<S: PlantStepper>(c: &mut Criterion, name: &str, stepper: S) {
    let mut group = c.benchmark_group("substep");
    group.throughput(Throughput::Elements(SUBSTEPS as u64));
    let mut s = stepper;
    let mut k = 0u32;
    group.bench_function(name, |b| {
        b.iter(|| {
            k += 1;
            // 32 ms forward, 32 ms backward: slip, reversal and presliding all occur
            let u = if (k / 8).is_multiple_of(2) { 0.3 } else { -0.3 };
            s.advance(black_box(u), SUBSTEPS);
        })
    });
    group.finish();
}

/// The ROS2 sub-step with `W` solved by the plain pivoted dense LU (the baseline of the
/// block elimination `substep/lugre` uses), on the same drive.
fn substep_dense_baseline(c: &mut Criterion) {
    let motor = Motor::new(&Plant::paper());
    let friction = LuGre::paper().prepared();
    let mut x = State::zeros();
    let mut k = 0u32;
    let mut group = c.benchmark_group("substep");
    group.throughput(Throughput::Elements(SUBSTEPS as u64));
    group.bench_function("lugre_dense_lu_baseline", |b| {
        b.iter(|| {
            k += 1;
            let u = if (k / 8).is_multiple_of(2) { 0.3 } else { -0.3 };
            for _ in 0..SUBSTEPS {
                x = ros2_step_dense(&motor, &friction, &x, black_box(u), 10e-6).0;
            }
        })
    });
    group.finish();
}

/// One sub-step of 10 us per friction model (paper presets, inductive motor).
fn substep_per_model(c: &mut Criterion) {
    let plant = Plant::paper();
    let motor = Motor::new(&plant);
    let h = 10e-6;
    per_substep(
        c,
        "lugre",
        BristleStepper::new(motor, LuGre::paper().prepared(), h),
    );
    per_substep(
        c,
        "elastoplastic",
        BristleStepper::new(motor, ElastoPlastic::paper().prepared(), h),
    );
    per_substep(c, "none", BristleStepper::new(motor, NoFriction, h));
    per_substep(c, "coulomb", CoulombStepper::new(motor, Levels::paper(), h));
    per_substep(c, "gms", GmsStepper::new(motor, Gms::paper(), h));
}

/// One sub-step of the LANES-lane LuGre kernel (per trial-sub-step), against LANES scalar steppers
/// side by side on the same lanes.
fn substep_batched(c: &mut Criterion) {
    let plant = Plant::paper();
    let motor = Motor::new(&plant);
    let h = 10e-6;
    let frictions: [_; LANES] = std::array::from_fn(|l| {
        LuGre {
            stiffness_forward: 72.0 * (1.0 + 0.02 * l as f64),
            ..LuGre::paper()
        }
        .prepared()
    });
    let mut group = c.benchmark_group("substep");
    group.throughput(Throughput::Elements((SUBSTEPS * LANES) as u64));
    let mut kernel = LuGreLanes::new([motor; LANES], frictions, h).unwrap();
    let mut scalar: [_; LANES] =
        std::array::from_fn(|l| BristleStepper::new(motor, frictions[l], h));
    let mut k = 0u32;
    group.bench_function("lugre_lanes_kernel", |b| {
        b.iter(|| {
            k += 1;
            let u = if (k / 8).is_multiple_of(2) { 0.3 } else { -0.3 };
            LaneStepper::advance(&mut kernel, &[black_box(u); LANES], SUBSTEPS);
        })
    });
    group.bench_function("lugre_lanes_scalar", |b| {
        b.iter(|| {
            k += 1;
            let u = if (k / 8).is_multiple_of(2) { 0.3 } else { -0.3 };
            LaneStepper::advance(&mut scalar, &[black_box(u); LANES], SUBSTEPS);
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    w1_ppr_step,
    w3_ppr_sample,
    substep_per_model,
    substep_dense_baseline,
    substep_batched
);
criterion_main!(benches);
