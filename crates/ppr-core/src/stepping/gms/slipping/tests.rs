//! Tests of the third-order slipping step: its order and estimate, and the recovered forces
//! against RODAS3 on the state with every force in it.

use super::*;
use crate::dynamics::Motor;
use crate::friction::Gms;
use crate::plant::Plant;
use crate::stepping::chain::Chain;

/// `s` with elements 0 and 1 slipping forward at `speed`, 2 and 3 stuck.
fn set_slipping<M: Modulation>(mut s: GmsStepper<M>, speed: f64) -> GmsStepper<M> {
    s.x[SPEED] = speed;
    s.x[0] = 0.3;
    s.slip[0] = 1.0;
    s.slip[1] = 1.0;
    s.force[0] = 0.5 * s.alpha[0] * 0.2;
    s.force[1] = 1.2 * s.alpha[1] * 0.2;
    for i in 2..4 {
        s.deflection[i] = 1e-5 * i as f64;
        s.force[i] = s.stiffness(i, s.deflection[i]) * s.deflection[i];
    }
    s
}

/// A uniform contact slipping as [`set_slipping`].
fn slipping(model: Gms, speed: f64) -> GmsStepper {
    set_slipping(
        GmsStepper::new(Motor::new(&Plant::paper()), model, 1e-6),
        speed,
    )
}

/// `n` chained steps of `h / n` of `step`, no transitions.
fn chained<M: Modulation>(
    s: &GmsStepper<M>,
    h: f64,
    n: usize,
    step: impl Fn(&GmsStepper<M>, f64) -> FrozenStep,
) -> (State, [f64; crate::friction::MAX_ELEMENTS]) {
    let mut c = s.clone();
    let mut angle = 0.0;
    for _ in 0..n {
        let r = step(&c, h / n as f64);
        angle += r.next[BRISTLE];
        c.commit(r.next, r.forces);
    }
    let mut x = c.x;
    x[BRISTLE] = angle;
    (x, c.force)
}

/// The adaptive stepper's frozen step (RODAS3 here: elements slipping).
fn third<M: Modulation>(c: &GmsStepper<M>, h: f64) -> FrozenStep {
    c.frozen_step_with::<true, true>(0.0, h)
}

/// Against ROS2's frozen step chained at 1/4096 of the step (its error far below): the
/// speed's and the slipping forces' errors fall as `h^4` (ratio 16 per halving, at least
/// 12), and the embedded estimate bounds them.
fn third_order_and_bounded<M: Modulation>(s: &GmsStepper<M>, name: &str) {
    let (mut last_speed, mut last_force) = (f64::NAN, f64::NAN);
    for h in [4e-4, 2e-4, 1e-4, 0.5e-4] {
        let (x, f) = chained(s, h, 1, third);
        let (xr, fr) = chained(s, h, 4096, |c, h| {
            c.frozen_step_with::<false, false>(0.0, h)
        });
        let speed = (x[SPEED] - xr[SPEED]).abs();
        let force = (0..2).map(|i| (f[i] - fr[i]).abs()).fold(0.0, f64::max);
        let step = third(s, h);
        println!(
            "{name} h {h:e}: speed {speed:.3e} (estimate {:.3e}), force {force:.3e} \
             (estimate {:.3e})",
            step.estimate[SPEED], step.force_error
        );
        assert!(speed < step.estimate[SPEED].abs(), "{name} {h:e}");
        assert!(force < step.force_error, "{name} {h:e}");
        if h < 4e-4 {
            assert!(
                last_speed / speed > 12.0,
                "{name} {h:e}: {}",
                last_speed / speed
            );
            assert!(
                last_force / force > 12.0,
                "{name} {h:e}: {}",
                last_force / force
            );
        }
        (last_speed, last_force) = (speed, force);
    }
}

/// On Lampaert's and the constant-rate lag law, uniform; and on a position field (a
/// texture and the screw's periodic part, slipping at 5 rad/s, where `s(v) = T_c` and the
/// levels change along the travel only): its Jacobian's angle column, a forward
/// difference, keeps the third order (without it the forces' ratio is 4: first order).
#[test]
fn the_slipping_step_is_third_order_and_its_estimate_bounds_its_error() {
    let constant = Gms {
        lag_law: crate::friction::LagLaw::ConstantRate,
        relaxation_rate: 300.0,
        ..Gms::paper()
    };
    for model in [Gms::paper(), constant] {
        third_order_and_bounded(&slipping(model, 0.05), &format!("{:?}", model.lag_law));
    }
    let plant = Plant::paper();
    let model = Gms {
        variation: Some(crate::friction::FrictionVariation {
            static_amplitude: 0.2,
            coulomb_amplitude: 0.2,
            periodic_amplitude: 0.05,
            seed: 4,
            ..crate::friction::FrictionVariation::none()
        }),
        ..Gms::paper()
    };
    let field = model.modulation(plant.screw_ratio).unwrap();
    assert!(field.varies_with_position());
    let s = GmsStepper::with_modulation(Motor::new(&plant), model, field, 1e-6);
    third_order_and_bounded(&set_slipping(s, 5.0), "field");
}

/// The recovered element forces are RODAS3's on the state with every slipping force in
/// it: the same step by [`rodas3_stages`] on `[i, theta, omega, z, F_0, F_1, u_a, y_s]`
/// with a central-difference Jacobian and a dense LU (elements 0 and 1 slipping), without
/// the chain (its two rows idle) and with the amplifier's and the sensor's lags (0.2 ms).
#[test]
fn the_element_forces_are_rodas3_on_the_state_with_each_force() {
    type Full = SVector<f64, 8>;
    for lags in [false, true] {
        let mut s = slipping(Gms::paper(), 0.05);
        let tau = 2e-4;
        if lags {
            let mut plant = Plant {
                amplifier_time_constant: tau,
                ..Plant::paper()
            };
            plant.sensor.time_constant = tau;
            s.chain = Chain::new(&plant, &s.motor);
            s.chain_state = [0.7, s.chain.at_rest(s.x[ANGLE])[1] - 1e-5];
        }
        let (m, motor, h, u) = (&s.model, &s.motor, 2e-4, 1.5);
        let screw = Plant::paper().screw_ratio;
        let stuck = |y: &Full| {
            let mut t = 0.0;
            for i in 2..4 {
                let d = s.deflection[i] + y[BRISTLE];
                t += s.stiffness(i, d) * d;
            }
            t + (m.bristle_damping * 0.5 + m.viscous) * y[SPEED]
        };
        let f = |y: &Full| {
            let p = plant(y);
            let fe = crate::friction::BristleEval {
                z_rate: p[SPEED],
                torque: stuck(y) + y[4] + y[5],
                ..Default::default()
            };
            let fx = motor.rate(&p, if lags { y[6] } else { u }, &fe);
            let level = m.stribeck(1.0, p[SPEED]);
            let r = m.slip_rate(level);
            let mut out = Full::zeros();
            out.fixed_rows_mut::<4>(0).copy_from(&fx);
            out[4] = r * (s.alpha[0] * level - y[4]);
            out[5] = r * (s.alpha[1] * level - y[5]);
            if lags {
                out[6] = (u - y[6]) / tau;
                out[7] = (screw * p[ANGLE] - y[7]) / tau;
            }
            out
        };
        let mut y0 = Full::zeros();
        y0.fixed_rows_mut::<3>(0).copy_from(&s.x.fixed_rows::<3>(0));
        y0[4] = s.force[0];
        y0[5] = s.force[1];
        y0[6] = s.chain_state[0];
        y0[7] = s.chain_state[1];
        let mut jac = nalgebra::SMatrix::<f64, 8, 8>::zeros();
        for j in 0..8 {
            let e = 1e-7 * y0[j].abs().max(1e-3);
            let (mut up, mut down) = (y0, y0);
            up[j] += e;
            down[j] -= e;
            jac.set_column(j, &((f(&up) - f(&down)) / (2.0 * e)));
        }
        let a = GAMMA * h;
        let lu = (nalgebra::SMatrix::<f64, 8, 8>::identity() - jac * a).lu();
        let (full, _) = rodas3_stages(
            &y0,
            a,
            &f(&y0),
            |y| f(y) * a,
            |r| lu.solve(r).unwrap(),
            |_| {},
        );
        let step = s.frozen_step_with::<true, true>(u, h);
        let mut got = vec![step.next[SPEED], step.forces[0], step.forces[1]];
        let mut want = vec![full[SPEED], full[4], full[5]];
        if lags {
            got.extend(step.chain);
            want.extend([full[6], full[7]]);
        }
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            let off = (g - w).abs();
            println!("lags {lags}, entry {k}: {g} vs {w} ({off:e})");
            assert!(off < 1e-9 * w.abs(), "lags {lags}, entry {k}: {off:e}");
        }
    }
}
