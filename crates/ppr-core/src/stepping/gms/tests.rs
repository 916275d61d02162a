//! Unit tests of the GMS stepper against the model's closed forms.

use super::*;
use crate::friction::StictionSpring;
use crate::plant::Plant;
use crate::stepping::stiction_spring::StictionSpringStepper;

fn stepper(model: Gms, plant: &Plant) -> GmsStepper {
    model.validate().unwrap();
    GmsStepper::new(Motor::new(plant), model, 10e-6)
}

/// A slow voltage ramp to `top` times the forward breakaway voltage over `seconds`, then
/// back to 0 over the same time if `unload`; returns `(theta, sum F_i, stuck)` every 100 us
/// and the stepper.
fn ramp(model: Gms, top: f64, seconds: f64, unload: bool) -> (Vec<(f64, f64, usize)>, GmsStepper) {
    let plant = Plant::paper();
    let u_m = model.levels.static_forward / plant.torque_per_volt();
    let mut s = stepper(model, &plant);
    let blocks = (seconds / 100e-6) as usize;
    let mut out = Vec::new();
    let mut run = |s: &mut GmsStepper, k: usize| {
        let fraction = k as f64 / blocks as f64;
        s.advance(top * u_m * fraction, 10);
        out.push((s.x[ANGLE], s.forces().iter().sum::<f64>(), s.stuck()));
    };
    for k in 0..=blocks {
        run(&mut s, k);
    }
    if unload {
        for k in (0..=blocks).rev() {
            run(&mut s, k);
        }
        s.advance(0.0, 50_000);
    }
    (out, s)
}

/// Presliding tests: `v_s` large, so that `s(v) = T_s` at the ramp's crawl speeds.
fn presliding_model() -> Gms {
    Gms {
        stribeck_velocity: 10.0,
        ..Gms::paper()
    }
}

#[test]
fn virgin_loading_follows_the_piecewise_linear_presliding_curve_both_sides() {
    let model = presliding_model();
    let (path, _) = ramp(model, 0.995, 2.0, false);
    let mut worst: f64 = 0.0;
    for &(theta, f, stuck) in &path {
        assert!(stuck >= 1, "all slipped below T_s at theta {theta}");
        worst = worst.max((f - model.virgin_curve(theta)).abs());
    }
    // every element but the last has slipped near the top
    assert_eq!(path.last().unwrap().2, 1);
    println!("forward: worst |F - sum k_i min(x, delta_i)| = {worst:e} N m");
    assert!(worst < 2e-5, "{worst}");
    // the backward side of the same model: a negative ramp uses K_sb and T_sb
    let model = presliding_model();
    let plant = Plant::paper();
    let u_b = model.levels.static_backward / plant.torque_per_volt();
    let mut s = stepper(model, &plant);
    let mut worst: f64 = 0.0;
    for k in 0..=20_000 {
        s.advance(-0.995 * u_b * k as f64 / 20_000.0, 10);
        let f: f64 = s.forces().iter().sum();
        worst = worst.max((f - model.virgin_curve(s.x[ANGLE])).abs());
    }
    println!("backward: worst {worst:e} N m");
    assert!(worst < 2e-5, "{worst}");
    let top = model.breakaway_deflections(-1.0)[3];
    assert!((model.virgin_curve(-top) + 0.67).abs() < 1e-15);
}

#[test]
fn steady_sliding_reaches_the_stribeck_curve_and_lags_with_time_constant_s_over_c() {
    let mut plant = Plant::paper();
    plant.inertia = 1e3; // a flywheel: the speed stays put while the friction relaxes
    plant.inductance = 0.0;
    let model = Gms {
        viscous: 0.01,
        ..Gms::paper()
    };
    let mut s = stepper(model, &plant);
    let (v0, v1) = (0.05, 0.01);
    s.slip = [1.0; MAX_ELEMENTS];
    for i in 0..4 {
        s.force[i] = s.alpha[i] * model.stribeck(1.0, v0);
    }
    s.x[SPEED] = v1;
    let (sv0, sv1) = (model.stribeck(1.0, v0), model.stribeck(1.0, v1));
    let tau = sv1 / model.attraction;
    let u = (sv1 + 0.01 * v1) / plant.torque_per_volt()
        + plant.back_emf_constant * v1 / plant.amplifier_gain;
    let steps = (tau / 10e-6).round() as usize;
    s.advance(u, steps);
    let excess = s.friction_torque() - sv1 - 0.01 * s.x[SPEED];
    let ratio = excess / (sv0 - sv1);
    println!(
        "after tau = {tau} s: lag ratio {ratio} (e^-1 = {})",
        (-1.0f64).exp()
    );
    assert!((ratio - (-1.0f64).exp()).abs() < 0.01, "{ratio}");
    s.advance(u, 40 * steps);
    let v = s.x[SPEED];
    let steady = s.friction_torque() - model.stribeck(1.0, v) - 0.01 * v;
    // what is left is the lag behind the flywheel's slow drift of v (s'(v) dv/dt tau)
    println!("after 41 tau: T_f - s(v) - sigma2 v = {steady:e}");
    assert!(steady.abs() < 1e-7, "{steady}");
    assert!((v - v1).abs() < 1e-6, "{v}");
}

#[test]
fn one_element_with_fast_attraction_is_the_stiction_spring() {
    let plant = Plant::paper();
    let spring = StictionSpring::paper();
    let gms = Gms {
        elements: 1,
        spread: 0.0,
        attraction: 1e4,
        // far above the presliding crawl (6e-4 rad/s), far below the slip speeds (~4 rad/s)
        stribeck_velocity: 0.05,
        ..Gms::paper()
    };
    let mut a = stepper(gms, &plant);
    let mut b = StictionSpringStepper::new(Motor::new(&plant), spring, 10e-6);
    let u_m = 0.44 / plant.torque_per_volt();
    // a slow ramp to breakaway: the angles and torques where each slips
    let (mut at_a, mut at_b) = (None, None);
    for k in 0..2_000_000 {
        let u = u_m * k as f64 / 1_000_000.0;
        if at_a.is_none() {
            let f = a.friction_torque();
            a.advance(u, 1);
            if a.stuck() == 0 {
                at_a = Some((k, a.x[ANGLE], f));
            }
        }
        if at_b.is_none() {
            let f = b.observe(u).friction_torque;
            b.advance(u, 1);
            if !b.is_stuck() {
                at_b = Some((k, b.state()[ANGLE], f));
            }
        }
    }
    let (ka, xa, fa) = at_a.unwrap();
    let (kb, xb, fb) = at_b.unwrap();
    println!("breakaway GMS {ka} {xa} {fa}, spring {kb} {xb} {fb}");
    // measured: 0.0061106 against 0.0061111 rad, 0.44044 against 0.44048 N m
    assert!((xa / xb - 1.0).abs() < 2e-4, "{xa} {xb}");
    assert!((fa - fb).abs() < 1e-4, "{fa} {fb}");
    // then a pulse: the displacements agree
    let (x0a, x0b) = (a.x[ANGLE], b.state()[ANGLE]);
    a.advance(1.5 * u_m, 2_000);
    b.advance(1.5 * u_m, 2_000);
    a.advance(0.0, 20_000);
    b.advance(0.0, 20_000);
    let (da, db) = (a.x[ANGLE] - x0a, b.state()[ANGLE] - x0b);
    // measured 0.0320 against 0.0366 rad (-12.5 %): a genuine model difference, not lag. At
    // breakaway the spring's friction jumps to T_c; the GMS friction follows s(v), which
    // stays near T_s until v passes v_s, so the axis starts slower (speeds 0.18 against
    // 0.31 rad/s after 2 ms, then the same acceleration)
    println!("pulse: GMS {da} rad, stiction spring {db} rad");
    assert!((da / db - 1.0).abs() < 0.15, "{da} {db}");
    assert!(da < db);
}

#[test]
fn a_load_unload_cycle_below_breakaway_leaves_a_residual_displacement_when_p_is_positive() {
    let (_, s) = ramp(presliding_model(), 0.7, 0.5, true);
    let residual = s.x[ANGLE];
    println!("p = 1: residual {residual} rad, stuck {}", s.stuck());
    assert!(residual > 1e-4, "{residual}");
    let uniform = Gms {
        spread: 0.0,
        ..presliding_model()
    };
    let (_, s) = ramp(uniform, 0.7, 0.5, true);
    println!("p = 0: residual {} rad", s.x[ANGLE]);
    assert!(s.x[ANGLE].abs() < 1e-9, "{}", s.x[ANGLE]);
}

/// The equal-force element law ([`ElementLaw::EqualForce`]) under the stepper: a slow virgin
/// loading follows its closed-form curve `m T_s / N + K_s x (H_N - H_m)`, the elements break
/// away one by one at `i/N` of the presliding range `T_s / K_s`, and the last one at `T_s`.
#[test]
fn equal_force_law_loads_along_its_closed_form_and_breaks_away_at_t_s() {
    let model = Gms {
        element_law: ElementLaw::EqualForce,
        ..presliding_model()
    };
    let (k, t_s, n) = (72.0, 0.44, 4usize);
    let harmonic = |m: usize| (1..=m).map(|j| 1.0 / j as f64).sum::<f64>();
    let closed = |x: f64| {
        let broken = ((x / (t_s / k) * n as f64).floor() as usize).min(n);
        broken as f64 * t_s / n as f64 + k * x * (harmonic(n) - harmonic(broken))
    };
    let plant = Plant::paper();
    let u_m = t_s / plant.torque_per_volt();
    let mut s = stepper(model, &plant);
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    let mut broke_at = Vec::new();
    for step in 0..=400_000 {
        let stuck = s.stuck();
        peak = peak.max(s.forces().iter().sum::<f64>());
        s.advance(1.2 * u_m * step as f64 / 400_000.0, 1);
        if s.stuck() < stuck {
            broke_at.push(s.x[ANGLE]);
        }
        if s.stuck() == 0 {
            break;
        }
        let f: f64 = s.forces().iter().sum();
        if s.stuck() == n {
            worst = worst.max((f - closed(s.x[ANGLE])).abs());
        }
    }
    println!("equal force: worst {worst:e} N m, peak {peak} N m, breakaways at {broke_at:?}");
    // before the first break-away the elements are one spring H_N K_s
    assert!(worst < 1e-6, "{worst}");
    assert_eq!(broke_at.len(), n, "{broke_at:?}");
    for (i, theta) in broke_at.iter().enumerate() {
        let expect = (i + 1) as f64 / n as f64 * t_s / k;
        assert!(
            (theta - expect).abs() < 1e-4 * expect,
            "element {i}: {theta} vs {expect}"
        );
    }
    // the friction peak before the last element slips is T_s (to the ramp's crawl)
    assert!((peak - t_s).abs() < 1e-4 * t_s, "{peak}");
}
