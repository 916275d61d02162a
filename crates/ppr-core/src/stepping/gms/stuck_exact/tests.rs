//! The exact all-stuck advance against an independent RK4 of the same ODE, its guards, where it
//! does not apply, and the closed loop with and without it.

use super::*;
use crate::dynamics::{BRISTLE, Motor};
use crate::friction::{ElementLaw, Friction, Gms};
use crate::plant::Plant;
use crate::stepping::PlantStepper;
use crate::stepping::chain::Chain;
use crate::stepping::exact::modes::TORQUE_FLOOR;
use crate::stepping::gms::adaptive::AdaptiveGmsStepper;

/// The span of the propagators, s (the adaptive stepper's default longest step).
const SPAN: f64 = 1e-3;

fn plant() -> Plant {
    plant_with(Gms::paper())
}

fn plant_with(model: Gms) -> Plant {
    Plant {
        friction: Friction::Gms(model),
        ..Plant::paper()
    }
}

/// The equal-force GMS of five elements.
fn equal_force() -> Gms {
    Gms {
        element_law: ElementLaw::EqualForce,
        elements: 5,
        ..Gms::paper()
    }
}

/// A `GMS.paper()` contact, every element stuck at deflection `fraction[i]` of its guard
/// deflection `alpha_i T_c / k_i` on the side of the fraction's sign, moving at `omega`.
fn loaded(fraction: [f64; 4], omega: f64) -> GmsStepper {
    loaded_on(Gms::paper(), &fraction, omega)
}

/// [`loaded`] on `model` (an element per fraction).
fn loaded_on(model: Gms, fraction: &[f64], omega: f64) -> GmsStepper {
    let p = plant_with(model);
    let mut c = GmsStepper::new(Motor::new(&p), model, 1e-6);
    for i in 0..fraction.len() {
        let f = fraction[i];
        let (k, level) = if f >= 0.0 {
            (c.k_forward[i], model.levels.coulomb_forward)
        } else {
            (c.k_backward[i], model.levels.coulomb_backward)
        };
        c.deflection[i] = f * c.alpha[i] * level / k;
        c.force[i] = c.stiffness(i, c.deflection[i]) * c.deflection[i];
    }
    c.x[SPEED] = omega;
    c
}

/// `[i, theta, omega]` after `seconds` under `u` from `c`'s state by RK4 at `h` on the plant's
/// own parameters (not the stepper's coefficients): every spring on its deflection's side and
/// the motor damping on the speed's, evaluated at each stage. Also the least angle increment
/// on the way. With `sensor = (1 / tau_s, y_s(0))` a fourth state, the sensor's output
/// `tau_s y_s' = G_r theta - y_s` (mm); else it stays 0.
fn rk4(
    c: &GmsStepper,
    m: Gms,
    u: f64,
    seconds: f64,
    h: f64,
    sensor: Option<(f64, f64)>,
) -> ([f64; 4], f64) {
    let p = plant_with(m);
    let n = m.elements;
    let (kf, kb) = (m.element_stiffness(1.0), m.element_stiffness(-1.0));
    let (sensor_rate, sensed) = sensor.unwrap_or((0.0, 0.0));
    let rate = |x: [f64; 4]| {
        let [i, theta, omega, y] = x;
        let mut spring = 0.0;
        for e in 0..n {
            let d = c.deflection[e] + theta;
            spring += if d >= 0.0 { kf[e] } else { kb[e] } * d;
        }
        let d = if omega > 0.0 {
            p.damping_forward
        } else {
            p.damping_backward
        };
        [
            (p.amplifier_gain * u - p.resistance * i - p.back_emf_constant * omega) / p.inductance,
            omega,
            (p.torque_constant * i - (d + m.bristle_damping + m.viscous) * omega - spring)
                / p.inertia,
            sensor_rate * (p.screw_ratio * (c.x[ANGLE] + theta) - y),
        ]
    };
    let add = |x: [f64; 4], k: [f64; 4], s: f64| std::array::from_fn(|j| x[j] + s * k[j]);
    let mut x = [c.x[CURRENT], 0.0, c.x[SPEED], sensed];
    let steps = (seconds / h).round() as usize;
    let mut least = 0.0f64;
    for _ in 0..steps {
        let k1 = rate(x);
        let k2 = rate(add(x, k1, 0.5 * h));
        let k3 = rate(add(x, k2, 0.5 * h));
        let k4 = rate(add(x, k3, h));
        x = std::array::from_fn(|j| x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
        least = least.min(x[1]);
    }
    (x, least)
}

#[test]
fn an_all_stuck_motion_with_side_switches_is_the_dense_solution() {
    // moving backward, pushed forward: the speed reverses, and the elements of small
    // deflection pass their zeros both ways
    dense_solution(Gms::paper(), &[0.5, -0.3, 0.04, -0.02]);
}

#[test]
fn on_the_equal_force_law_too() {
    // five elements of five stiffnesses: the modes are the sets of forward-deflected ones
    dense_solution(equal_force(), &[0.5, -0.3, 0.04, -0.02, 0.2]);
}

fn dense_solution(model: Gms, fraction: &[f64]) {
    let c = loaded_on(model, fraction, -0.25);
    let mut exact = StuckExact::<3>::new(&c, SPAN).expect("applies");
    let (u, seconds) = (0.04, 4e-3);
    let a = exact
        .advance(&c, u, seconds)
        .expect("every element below its guard");
    assert!(!a.stopped, "no guard reached");
    assert_eq!(exact.seconds(a.ticks), seconds);
    let (_, _, switches) = exact.counts();
    assert!(switches >= 3, "{switches} side switches");
    let (reference, least) = rk4(&c, model, u, seconds, 2e-8, None);
    let (coarse, _) = rk4(&c, model, u, seconds, 4e-8, None);
    // the motion the test is for: the speed reverses (D's side switches), and the element of
    // deflection 0.04 g passes its zero and comes back (its stiffness's side, twice)
    assert!(reference[2] > 0.0 && -least > c.deflection[2] && reference[1] > -c.deflection[2]);
    // the reference's own error (its kinks make RK4 first order across them) bounds the
    // comparison: 20x the difference between its two step sizes, and above round-off
    for (j, (got, want)) in [(CURRENT, 0usize), (BRISTLE, 1), (SPEED, 2)]
        .into_iter()
        .enumerate()
    {
        let x = a.next[got];
        let own: f64 = (reference[want] - coarse[want]).abs();
        let scale: f64 = reference[want].abs().max(1e-30);
        let bound = (20.0 * own).max(1e-12 * scale);
        assert!(
            (x - reference[want]).abs() <= bound,
            "state {j}: {x} vs {} (RK4's own {own:e})",
            reference[want]
        );
    }
    assert_eq!(a.next[ANGLE], c.x[ANGLE] + a.next[BRISTLE]);
}

#[test]
fn a_lagging_sensor_is_advanced_with_the_motion() {
    // the motion of the dense test with a 1 kHz sensor, its output off the table's by 3 um
    // at the start: the plant's states as the three-state advance's (the events do not see
    // the sensor), the output as the dense solution's
    let (model, fraction) = (Gms::paper(), [0.5, -0.3, 0.04, -0.02]);
    let mut c = loaded_on(model, &fraction, -0.25);
    c.x[ANGLE] = 0.01;
    let mut sensing = plant();
    sensing.sensor.time_constant = 1.0 / (2.0 * std::f64::consts::PI * 1000.0);
    c.chain = Chain::new(&sensing, &c.motor);
    let (screw_ratio, sensor_rate) = (sensing.screw_ratio, 1.0 / sensing.sensor.time_constant);
    let sensed = screw_ratio * c.x[ANGLE] + 3e-3;
    c.chain_state = [0.0, sensed];
    let (u, seconds) = (0.04, 4e-3);
    let mut plain = StuckExact::<3>::new(&c, SPAN).expect("applies");
    let mut lagged = StuckExact::<4>::new(&c, SPAN).expect("applies");
    let a = plain.advance(&c, u, seconds).expect("below the guards");
    let b = lagged.advance(&c, u, seconds).expect("below the guards");
    assert!(a.chain == c.chain_state && !b.stopped && b.ticks == a.ticks);
    assert_eq!(lagged.counts(), plain.counts(), "the same switches");
    for j in [CURRENT, ANGLE, SPEED, BRISTLE] {
        let scale = a.next[j].abs().max(1e-300);
        assert!(
            (b.next[j] - a.next[j]).abs() <= 1e-12 * scale,
            "state {j}: {} vs {}",
            b.next[j],
            a.next[j]
        );
    }
    let sensor = Some((sensor_rate, sensed));
    let (reference, _) = rk4(&c, model, u, seconds, 2e-8, sensor);
    let (coarse, _) = rk4(&c, model, u, seconds, 4e-8, sensor);
    let y = b.chain[1];
    let bound = (20.0 * (reference[3] - coarse[3]).abs()).max(1e-12 * reference[3].abs());
    assert!(
        (y - reference[3]).abs() <= bound,
        "y_s {y} vs {} (RK4's own {:e})",
        reference[3],
        (reference[3] - coarse[3]).abs()
    );
    // 25 time constants: the 3 um it started off are gone, the output trails the table by
    // about its steady lag G_r omega tau_s (25 nm; the speed changes, so within 10 %)
    let trail = screw_ratio * b.next[ANGLE] - y;
    let steady = screw_ratio * b.next[SPEED] / sensor_rate;
    assert!((trail - steady).abs() < 0.1 * steady, "{trail} vs {steady}");
}

#[test]
fn the_advance_stops_at_the_first_guard_and_no_threshold_is_passed() {
    // loaded toward its Coulomb share (no speed guard) and pushed further
    let c = loaded([0.9, 0.6, 0.3, 0.1], 0.0);
    let mut exact = StuckExact::<3>::new(&c, SPAN).unwrap();
    let a = exact.advance(&c, 0.3, 4e-3).expect("below the guards");
    assert!(a.stopped, "a guard reached");
    let p = a.next[BRISTLE];
    let forces = c.with_stuck_forces(c.force, p);
    let m = Gms::paper();
    // the first element reaches alpha_1 T_c, to the descent's resolution
    let ratio: Vec<f64> = (0..4)
        .map(|i| forces[i] / (c.alpha[i] * m.levels.coulomb_forward))
        .collect();
    let top = ratio.iter().cloned().fold(f64::MIN, f64::max);
    assert!(top < 1.0 && top > 1.0 - 1e-9, "{ratio:?}");
    assert_eq!(exact.counts().1, 1);
    // at the guard nothing more: the next advance is refused there
    let mut after = c.clone();
    after.commit(a.next, forces);
    assert!(
        exact
            .advance(&after, 0.3, 4e-3)
            .is_none_or(|b| b.ticks == 0 && b.stopped)
    );
}

#[test]
fn a_contact_held_above_its_coulomb_share_has_a_speed_guard_below_its_thresholds() {
    // an element stuck at 1.3 times its Coulomb share (below its static one: 0.44/0.20 = 2.2)
    let c = loaded([1.3, 0.4, 0.2, 0.1], 0.0);
    let mut exact = StuckExact::<3>::new(&c, SPAN).unwrap();
    let (speed, g_forward, g_backward) = exact.guard_levels(&c).expect("a guard exists");
    let m = Gms::paper();
    assert!(speed.is_finite() && speed > 0.0 && speed < m.stribeck_velocity);
    // at the guard speed the threshold is above the load, so below it no breakaway can be
    let load = c.force[0] / c.alpha[0];
    let at = m.stribeck_pair_with(&m.levels, speed);
    assert_eq!((at.side(1.0), at.side(-1.0)), (g_forward, g_backward));
    assert!(g_forward > load && load > m.levels.coulomb_forward);
    // the first rung 1 - 2^-j at or above halfway in decay between the load's and 1
    let decay =
        (load - m.levels.coulomb_forward) / (m.levels.static_forward - m.levels.coulomb_forward);
    let (e, half) = (m.stribeck_decay(speed), 0.5 * (1.0 + decay));
    assert!(e > half - 1e-12 && e < 0.5 * (1.0 + half), "{e} {decay}");
    let rung = -(1.0 - e).log2();
    assert!(
        (rung - rung.round()).abs() < 1e-6,
        "{e}: a rung 1 - 2^-{rung}"
    );
    // held still under the voltage that balances it (its steady current), the contact
    // advances a whole sample in one advance and stays where it is
    let mut held = c.clone();
    let p = plant();
    let spring: f64 = held.force[..4].iter().sum();
    let u = spring * p.resistance / (p.torque_constant * p.amplifier_gain);
    held.x[CURRENT] = p.amplifier_gain * u / p.resistance;
    let a = exact.advance(&held, u, 4e-3).expect("below the guards");
    assert!(!a.stopped && exact.seconds(a.ticks) == 4e-3, "{a:?}");
    assert!(
        a.next[BRISTLE].abs() < 1e-12 && a.next[SPEED].abs() < 1e-9,
        "{a:?}"
    );
    // at the static share there is none
    let c = loaded([2.2, 0.4, 0.2, 0.1], 0.0);
    assert!(exact.guard_levels(&c).is_none());
}

#[test]
fn it_does_not_apply_to_a_ripple_many_unequal_elements_or_a_fine_grid() {
    let base = plant();
    let model = Gms::paper();
    let with = |p: &Plant, model: Gms| {
        StuckExact::<3>::new(&GmsStepper::new(Motor::new(p), model, 1e-6), SPAN).is_some()
    };
    assert!(with(&base, model));
    let ripple = Plant {
        ripple_amplitude: 1e-3,
        ..base
    };
    assert!(!with(&ripple, model));
    assert!(with(&base, equal_force()));
    let many = Gms {
        elements: MOST_UNEQUAL_ELEMENTS + 1,
        ..equal_force()
    };
    assert!(!with(&base, many));
    // a plant like the calibrated `gms` preset (its K_s and sigma1 rounded): its damping pole
    // (about 1 090 1/s) needs 8 intervals a span
    let damped = Gms {
        stiffness_forward: 226.6,
        stiffness_backward: 240.5,
        bristle_damping: 2.187,
        ..model
    };
    assert!(!with(&base, damped));
    // the chain's lags keep it: the sensor as a fourth state, the amplifier once settled
    for (amplifier, sensor) in [(1e-4, 0.0), (0.0, 1e-4), (1e-4, 1e-4)] {
        let mut lagging = Plant {
            amplifier_time_constant: amplifier,
            ..base
        };
        lagging.sensor.time_constant = sensor;
        let motor = Motor::new(&lagging);
        let stepper = AdaptiveGmsStepper::new(motor, model, 1e-6, lagging.screw_ratio, SPAN, 1e-5)
            .with_chain(Chain::new(&lagging, &motor));
        assert!(stepper.exact_counts().is_some(), "{amplifier} {sensor}");
    }
}

#[test]
fn a_lagging_amplifier_is_advanced_once_settled_on_the_command() {
    // the settling floor: TORQUE_FLOOR max(1, L / (R tau_a)) V
    let mut p = plant();
    p.amplifier_time_constant = 1.0 / (2.0 * std::f64::consts::PI * 1000.0);
    let motor = Motor::new(&p);
    let rate = 1.0 / p.amplifier_time_constant;
    let floor = TORQUE_FLOOR * (rate * p.inductance / p.resistance).max(1.0);
    let mut c = loaded_on(Gms::paper(), &[0.5, -0.3, 0.04, -0.02], -0.25);
    let (u, seconds) = (0.04, 4e-3);
    c.chain = Chain::new(&p, &motor);
    let plain = StuckExact::<3>::new(&c, SPAN).expect("applies");
    let mut lagged = Exact::new(&c, SPAN).expect("applies");
    c.chain_state[0] = u + 1.01 * floor;
    assert!(lagged.advance(&c, u, seconds).is_none(), "not settled");
    c.chain_state[0] = u - 0.99 * floor;
    let a = lagged.advance(&c, u, seconds).expect("settled");
    // the plant's states are the ideal amplifier's bit for bit, u_a moves exactly
    let b = plain.clone().advance(&c, u, seconds).expect("applies");
    assert_eq!((a.next, a.ticks, a.stopped), (b.next, b.ticks, b.stopped));
    let settled = u - 0.99 * floor * (-rate * seconds).exp();
    assert!((a.chain[0] - settled).abs() <= 1e-15 * u);
    assert!(b.chain == c.chain_state && a.chain[1] == c.chain_state[1]);
    c.chain_state[0] = u;
    let a = lagged.advance(&c, u, seconds).expect("settled");
    assert_eq!(a.chain[0], u, "settled exactly, it stays");
}

#[test]
fn open_loop_pulses_agree_with_the_steps_it_replaces() {
    // the same voltages on the adaptive stepper with and without the exact advance, at a
    // tight tolerance: the sampled positions agree to 0.01 nm, a twentieth of the replay bar
    // (measured: 9.7e-10 mm), with the chain's 1 kHz lags too (the sensor's output as well)
    let lag = 1.0 / (2.0 * std::f64::consts::PI * 1000.0);
    for (amplifier, sensor) in [(0.0, 0.0), (lag, 0.0), (0.0, lag), (lag, lag)] {
        let mut p = plant();
        p.amplifier_time_constant = amplifier;
        p.sensor.time_constant = sensor;
        let (with, counts) = pulses(&p, true);
        let (without, none) = pulses(&p, false);
        assert!(none.is_none());
        let (advances, stops, _) = counts.expect("applies");
        assert!(
            advances > 100 && stops > 0,
            "{amplifier} {sensor}: {counts:?}"
        );
        let worst = with
            .iter()
            .zip(&without)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("amplifier {amplifier:e} sensor {sensor:e}: {worst:e} mm, {counts:?}");
        assert!(worst < 1e-8, "{amplifier} {sensor}: {worst:e} mm");
    }
}

/// The table's sampled positions (mm) of open-loop pulses on `p` with or without the exact
/// advance (with the sensor's outputs after them when it lags), and the advance's counts.
fn pulses(p: &Plant, exact: bool) -> (Vec<f64>, Option<(u64, u64, u64)>) {
    let motor = Motor::new(p);
    let mut s = AdaptiveGmsStepper::new(motor, Gms::paper(), 1e-9, p.screw_ratio, SPAN, 1e-5)
        .with_chain(Chain::new(p, &motor));
    if !exact {
        s = s.without_exact();
    }
    let (mut out, mut sensed) = (Vec::new(), Vec::new());
    for k in 0..250 {
        // presliding (0.21 N m), a push past T_s (0.62 N m) that breaks elements away, a
        // hold, a pull and a hold
        let u = match k {
            0..40 => 0.02,
            40..60 => 0.06,
            150..170 => -0.08,
            _ => 0.0,
        };
        s.advance(u, 400);
        out.push(s.contact().state()[ANGLE] * p.screw_ratio);
        sensed.extend(s.sensed_position());
    }
    out.extend(sensed);
    (out, s.exact_counts())
}

#[test]
fn under_a_texture_the_guards_are_below_every_local_threshold() {
    // a +-20 % texture: the guard levels are below the local levels' Stribeck curve at the
    // guard speed at every position (20 m of travel sampled every 1 mrad). The bound of
    // 32 modes is loose (the factors' floor), so a texture stops the advance early
    let model = Gms {
        variation: Some(crate::friction::FrictionVariation {
            static_amplitude: 0.2,
            coulomb_amplitude: 0.2,
            ..crate::friction::FrictionVariation::none()
        }),
        ..Gms::paper()
    };
    let p = Plant {
        friction: Friction::Gms(model),
        ..Plant::paper()
    };
    let modulation = model.modulation(p.screw_ratio).expect("a field");
    let mut c = GmsStepper::with_modulation(Motor::new(&p), model, modulation, 1e-6);
    let mut exact = StuckExact::<3>::new(&c, SPAN).expect("a field changes only the levels");
    for (i, f) in [0.9, 0.5, 0.3, 0.1].into_iter().enumerate() {
        let level = model.lowest_levels().static_forward;
        c.deflection[i] = f * c.alpha[i] * level / c.k_forward[i];
        c.force[i] = c.k_forward[i] * c.deflection[i];
    }
    let (speed, g_forward, g_backward) = exact.guard_levels(&c).expect("below static");
    assert!(speed.is_finite());
    let mut lowest = (f64::INFINITY, f64::INFINITY);
    for k in 0..20_000 {
        let angle = k as f64 * 1e-3;
        let local = c.levels_at(angle);
        let at = model.stribeck_pair_with(&local, speed);
        lowest = (lowest.0.min(at.side(1.0)), lowest.1.min(at.side(-1.0)));
    }
    assert!(
        lowest.0 >= g_forward && lowest.1 >= g_backward,
        "{lowest:?} {g_forward} {g_backward}"
    );
}
