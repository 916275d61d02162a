//! The exact stepper against an independent dense reference, the bristle stepper without
//! friction, and its switching semantics.

use super::modes::{Event, Kind, SLIP_BACKWARD, SLIP_FORWARD};
use super::*;
use crate::dynamics::{Motor, State};
use crate::friction::{BristleEval, NoFriction};
use crate::stepping::BristleStepper;
use nalgebra::{Matrix3, SMatrix};

const T: f64 = 4e-3;
const N: usize = 400;

fn u_m() -> f64 {
    0.44 / Plant::paper().torque_per_volt()
}

/// Open-loop voltages per sample that stick, slip both ways, and rest.
fn profile() -> Vec<f64> {
    let mut u: Vec<f64> = (0..100)
        .map(|k| 1.6 * u_m() * (2.0 * std::f64::consts::PI * k as f64 * T / 0.2).sin())
        .collect();
    u.extend(std::iter::repeat_n(0.0, 25));
    u
}

fn angles<S: PlantStepper>(s: &mut S, u: &[f64], substeps: usize) -> Vec<f64> {
    let mut out = vec![s.observe(0.0).angle];
    for &v in u {
        s.advance(v, substeps);
        out.push(s.observe(v).angle);
    }
    out
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn inductances() -> [Plant; 2] {
    [
        Plant::paper(),
        Plant {
            inductance: 0.0,
            ..Plant::paper()
        },
    ]
}

#[test]
fn friction_off_matches_the_bristle_stepper_at_1us() {
    for plant in inductances() {
        let u = profile();
        let exact = angles(&mut ExactStepper::new(&plant, None, T, N).unwrap(), &u, N);
        let motor = Motor::new(&plant);
        let fine = angles(&mut BristleStepper::new(motor, NoFriction, 1e-6), &u, 4000);
        let d = max_diff(&exact, &fine);
        assert!(d < 1e-9, "L = {}: {d:e} rad", plant.inductance);
        let travel = exact.iter().fold(0.0, |a: f64, b| a.max(b.abs()));
        assert!(travel > 0.05, "{travel}");
    }
}

#[test]
fn mode_table_is_the_plant_equations() {
    let model = StictionSpring::paper();
    for plant in inductances() {
        let t = ModeTable::new(&plant, Some(model));
        let motor = Motor::new(&plant);
        let u = 0.07;
        for m in 0..MODES {
            let (p, omega) = match stuck_sides(m) {
                Some((spring, damping)) => (
                    if spring { 2e-3 } else { -3e-3 },
                    if damping { 0.4 } else { -0.3 },
                ),
                None => (0.1, if m == SLIP_FORWARD { 0.5 } else { -0.5 }),
            };
            let torque = match stuck_sides(m) {
                Some(_) => model.stiffness(p) * p + model.bristle_damping * omega,
                None => omega.signum() * model.levels.side(omega).0,
            };
            let i = if plant.inductance > 0.0 { 1.3 } else { 0.0 };
            let x = Vector3::new(i, p, omega);
            let fe = BristleEval {
                torque,
                ..BristleEval::default()
            };
            let full = motor.rate(&State::new(i, p, omega, 0.0), u, &fe);
            let affine = t.a[m] * x + t.forcing(m, u);
            for (a, b) in [
                (affine[0], full[0]),
                (affine[1], full[1]),
                (affine[2], full[2]),
            ] {
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "mode {m}: {a} vs {b}"
                );
            }
        }
    }
}

/// An independent reference: nalgebra's `exp` of the augmented matrix over steps of
/// `T / 2^14`, events found by a sign change after each step and bisected on `exp` at
/// arbitrary times, the switching rules written out again.
fn reference(plant: &Plant, model: StictionSpring, u: &[f64]) -> (Vec<f64>, [bool; MODES]) {
    let table = ModeTable::new(plant, Some(model));
    let flow = |m: usize, tau: f64| {
        let mut big = SMatrix::<f64, 6, 6>::zeros();
        big.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(table.a[m] * tau));
        big.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(Matrix3::identity() * tau));
        let e = big.exp();
        (
            e.fixed_view::<3, 3>(0, 0).into_owned(),
            e.fixed_view::<3, 3>(0, 3).into_owned(),
        )
    };
    let delta = T / 16384.0;
    let steps: Vec<_> = (0..MODES).map(|m| flow(m, delta)).collect();
    let (pf, pb) = model.breakaway_deflections();
    let (mut x, mut offset, mut mode) = (Vector3::zeros(), 0.0, stuck(true, false));
    let mut visited = [false; MODES];
    let mut out = vec![0.0];
    for &v in u {
        let mut left = T;
        let mut guard = 0;
        while left > 0.0 {
            guard += 1;
            assert!(guard < 100_000, "stuck at {x:?} mode {mode} left {left:e}");
            visited[mode] = true;
            let w = table.forcing(mode, v);
            let h = delta.min(left);
            let (phi, psi) = if h == delta {
                steps[mode]
            } else {
                flow(mode, h)
            };
            let x1 = phi * x + psi * w;
            let crossed: Vec<Event> = table.events[mode]
                .as_slice()
                .iter()
                .filter(|e| e.value(&x1) <= -e.floor)
                .copied()
                .collect();
            if crossed.is_empty() {
                (x, left) = (x1, left - h);
                continue;
            }
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                let (p, s) = flow(mode, mid);
                if crossed.iter().all(|e| e.value(&(p * x + s * w)) > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let (p, s) = flow(mode, hi);
            let x_hi = p * x + s * w;
            let kind = crossed
                .iter()
                .find(|e| e.value(&x_hi) <= 0.0)
                .map_or(crossed[0].kind, |e| e.kind);
            let (p, s) = flow(mode, lo);
            x = p * x + s * w;
            left -= lo;
            let side = |m: usize, x: &Vector3<f64>, i: usize| {
                table.departure(m, x, &table.forcing(m, v), i)
            };
            let (spring, damping) = stuck_sides(mode).unwrap_or((true, true));
            mode = match kind {
                Kind::DampingSide => {
                    x[W] = 0.0;
                    stuck(spring, side(mode, &x, W) > 0.0)
                }
                Kind::SpringSide => {
                    x[P] = 0.0;
                    stuck(side(mode, &x, P) >= 0.0, damping)
                }
                Kind::Breakaway { forward: true } => {
                    x[P] = pf;
                    SLIP_FORWARD
                }
                Kind::Breakaway { forward: false } => {
                    x[P] = -pb;
                    SLIP_BACKWARD
                }
                Kind::SlipEnd => {
                    let s = if mode == SLIP_FORWARD { 1.0 } else { -1.0 };
                    x[W] = 0.0;
                    let p = model.restick_deflection(s);
                    offset += x[P] - p;
                    x[P] = p;
                    stuck(s > 0.0, side(stuck(s > 0.0, false), &x, W) > 0.0)
                }
            };
        }
        out.push(offset + x[P]);
    }
    (out, visited)
}

#[test]
fn every_mode_matches_an_independent_dense_reference() {
    let model = StictionSpring::paper();
    for plant in inductances() {
        let u = profile();
        let (expected, visited) = reference(&plant, model, &u);
        assert_eq!(visited, [true; MODES], "L = {}", plant.inductance);
        let mut s = ExactStepper::new(&plant, Some(model), T, N).unwrap();
        let got = angles(&mut s, &u, N);
        let d = max_diff(&got, &expected);
        // 2e-12 rad is 1.3e-12 mm at the table
        assert!(d < 2e-12, "L = {}: {d:e} rad", plant.inductance);
        assert!(s.switches() >= 6 && s.capped_samples() == 0);
    }
}

/// A constant voltage whose stall torque `K_A K_T u / R` is `factor T_s` on the side of `s`.
fn stall_voltage(s: f64, factor: f64) -> f64 {
    let levels = crate::friction::Levels::paper();
    s * factor * levels.side(s).1 / Plant::paper().torque_per_volt()
}

#[test]
fn breakaway_happens_at_exactly_the_static_level() {
    let model = StictionSpring::paper();
    for s in [1.0, -1.0] {
        for (factor, slips) in [(1.0 - 1e-6, false), (1.0 + 1e-6, true)] {
            let mut st = ExactStepper::new(&Plant::paper(), Some(model), T, N).unwrap();
            let u = stall_voltage(s, factor);
            let mut slipped = false;
            for _ in 0..250 {
                st.advance(u, N);
                slipped |= !st.is_stuck();
            }
            assert_eq!(slipped, slips, "side {s}, load {factor} T_s");
            if !slips {
                // settled on the spring at the load: K_s delta = factor T_s
                let o = st.observe(u);
                let expected = s * factor * model.levels.side(s).1;
                assert!((o.friction_torque - expected).abs() < 1e-9, "{o:?}");
            }
        }
    }
}

#[test]
fn slip_to_stick_keeps_the_friction_torque_continuous() {
    let model = StictionSpring::paper();
    let plant = Plant::paper();
    // 1 us per advance: the friction torque over one step changes by at most ~1e-4 N m
    let mut st = ExactStepper::new(&plant, Some(model), T, 4000).unwrap();
    let mut sticks = 0;
    let mut last = st.observe(0.0);
    let mut was_stuck = true;
    for k in 0..400_000 {
        let u = if (k / 40_000) % 2 == 0 {
            stall_voltage(1.0, 1.3)
        } else {
            0.0
        };
        st.advance(u, 1);
        let now = st.observe(u);
        if st.is_stuck() && !was_stuck {
            sticks += 1;
            assert!(
                (now.friction_torque - last.friction_torque).abs() < 1e-3,
                "{last:?} -> {now:?}"
            );
        }
        was_stuck = st.is_stuck();
        last = now;
    }
    assert!(sticks >= 3, "{sticks}");
}

#[test]
fn rest_does_not_chatter() {
    let model = StictionSpring::paper();
    let plant = Plant::paper();
    let ten_seconds = 2500;
    // exactly at rest with no load: stays exactly there, no switch at all
    let mut st = ExactStepper::new(&plant, Some(model), T, N).unwrap();
    for _ in 0..ten_seconds {
        st.advance(0.0, N);
    }
    assert_eq!(st.observe(0.0).angle, 0.0);
    assert_eq!(st.switches(), 0);
    // after motion, held below breakaway, then released: a bounded few switches in 10 s
    for hold in [stall_voltage(1.0, 0.5), stall_voltage(-1.0, 0.9), 0.0] {
        for contact in [Some(model), None] {
            let mut st = ExactStepper::new(&plant, contact, T, N).unwrap();
            for v in profile() {
                st.advance(v, N);
            }
            for _ in 0..250 {
                st.advance(hold, N);
            }
            let before = st.switches();
            for _ in 0..ten_seconds {
                st.advance(hold, N);
            }
            let extra = st.switches() - before;
            assert!(extra <= 2, "hold {hold} V, {contact:?}: {extra} switches");
            assert_eq!(st.capped_samples(), 0);
        }
    }
}

#[test]
fn runs_are_bit_identical() {
    let model = StictionSpring::paper();
    let run = || {
        let mut st = ExactStepper::new(&Plant::paper(), Some(model), T, N).unwrap();
        angles(&mut st, &profile(), N)
    };
    assert_eq!(run(), run());
}

#[test]
fn a_plant_too_fast_for_the_detection_grid_is_refused_by_name() {
    let plant = Plant {
        inductance: 1e-9,
        ..Plant::paper()
    };
    let err = ExactStepper::new(&plant, Some(StictionSpring::paper()), T, N).unwrap_err();
    assert_eq!(err.parameter(), "stepper");
    assert!(err.to_string().contains("fastest mode"), "{err}");
    // the paper's plant: 16 detection steps per sample with the spring, 8 without friction
    let spring = ExactStepper::new(&Plant::paper(), Some(StictionSpring::paper()), T, N);
    assert_eq!(spring.unwrap().coarse_level(), 4);
    let free = ExactStepper::new(&Plant::paper(), None, T, N).unwrap();
    assert_eq!(free.coarse_level(), 3);
}
