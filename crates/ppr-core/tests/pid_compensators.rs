//! The compensators on the PID (`controller::{AntiHuntPid, LuGreObserverPid, DitherPid}`)
//! through the public API: a loop over an [`Axis`] is `simulate` bit for bit, and each does on
//! Table 1 what it is documented to do.

use ppr_core::axis::Axis;
use ppr_core::controller::{
    AntiHuntPidParams, Controller, DitherPidParams, DitherWave, IntegratorReset,
    LuGreObserverPidParams, PidParams,
};
use ppr_core::{ControllerSpec, Plant, SimulationConfig, analysis, simulate};

const STEPS: [f64; 6] = [0.05, 0.1, 0.2, -0.05, -0.1, -0.2];

/// Positions and controls of a loop over an [`Axis`] driven by `spec`.
fn by_hand(
    plant: &Plant,
    spec: &ControllerSpec,
    r: f64,
    config: &SimulationConfig,
) -> (Vec<f64>, Vec<f64>) {
    let mut axis = Axis::new(plant, config).unwrap();
    let mut c = spec.build(axis.period()).unwrap();
    let (mut position, mut control) = (vec![], vec![]);
    let mut y = axis.measured();
    for k in 0..=config.intervals() {
        let u = c.step(r, y);
        position.push(axis.position());
        control.push(u);
        if k < config.intervals() {
            y = axis.step(u).unwrap();
        }
    }
    (position, control)
}

fn check_loop_is_simulate(spec: &ControllerSpec) {
    let plant = Plant::paper();
    let config = SimulationConfig::paper(1.0);
    for r in [0.05, -0.1] {
        let want = simulate(&plant, spec, &[r], &config).unwrap();
        let (position, control) = by_hand(&plant, spec, r, &config);
        assert_eq!(position, want.position, "{spec:?} {r}");
        assert_eq!(control, want.control, "{spec:?} {r}");
    }
}

/// Reversals of the measured position after 1 s of a 4 s run.
fn reversals(spec: &ControllerSpec, r: f64) -> usize {
    let run = simulate(&Plant::paper(), spec, &[r], &SimulationConfig::paper(4.0)).unwrap();
    let mut last = 0.0;
    let mut count = 0;
    for k in 1..run.time.len() {
        let change = run.measured[k] - run.measured[k - 1];
        if run.time[k] < 1.0 || change == 0.0 {
            continue;
        }
        if last != 0.0 && change.signum() != last {
            count += 1;
        }
        last = change.signum();
    }
    count
}

fn anti_hunt(reset: IntegratorReset) -> ControllerSpec {
    ControllerSpec::AntiHuntPid(AntiHuntPidParams {
        pid: PidParams::paper(),
        integration_band: 0.0,
        integral_limit: 0.1,
        reset,
    })
}

#[test]
fn anti_hunt_pid_loop_is_simulate_bit_for_bit() {
    check_loop_is_simulate(&anti_hunt(IntegratorReset::VelocityReversal));
    check_loop_is_simulate(&anti_hunt(IntegratorReset::ErrorCrossing));
}

#[test]
fn the_reset_at_velocity_reversal_removes_the_papers_pid_hunting() {
    let plain = ControllerSpec::Pid(PidParams::paper());
    let remedy = anti_hunt(IntegratorReset::VelocityReversal);
    let hunting: usize = STEPS.iter().map(|&r| reversals(&plain, r)).sum();
    let remedied: usize = STEPS.iter().map(|&r| reversals(&remedy, r)).sum();
    assert!(hunting >= 4, "{hunting}");
    assert_eq!(remedied, 0);
}

/// P control with the LuGre observer's feed-forward, Table 1 constants.
fn observer(observer_gain: f64) -> ControllerSpec {
    let pid = PidParams::proportional(1.0);
    ControllerSpec::LuGreObserverPid(LuGreObserverPidParams::paper(pid, observer_gain, 0.02))
}

#[test]
fn lugre_observer_pid_loop_is_simulate_bit_for_bit() {
    check_loop_is_simulate(&observer(3.0));
}

#[test]
fn the_observer_removes_the_p_control_stall_band() {
    let plant = Plant::paper();
    let (e_n, e_p) = analysis::steady_state_error_band(&plant, 1.0).unwrap();
    let config = SimulationConfig::paper(2.0);
    for r in STEPS {
        let p = simulate(
            &plant,
            &ControllerSpec::Pid(PidParams::proportional(1.0)),
            &[r],
            &config,
        )
        .unwrap();
        let stall = r - p.position.last().unwrap();
        assert!(
            e_n <= stall && stall <= e_p && stall.abs() > 0.01,
            "{r}: {stall}"
        );
        let o = simulate(&plant, &observer(3.0), &[r], &config).unwrap();
        let error = r - o.position.last().unwrap();
        assert!(error.abs() < 1e-3, "{r}: {error}");
    }
}

fn dithered(amplitude: f64, dither_wave: DitherWave) -> ControllerSpec {
    ControllerSpec::DitherPid(DitherPidParams {
        pid: PidParams::paper(),
        dither_amplitude: amplitude,
        dither_frequency: 125.0,
        dither_wave,
    })
}

#[test]
fn dither_pid_loop_is_simulate_bit_for_bit() {
    check_loop_is_simulate(&dithered(0.2, DitherWave::Square));
    check_loop_is_simulate(&ControllerSpec::DitherPid(DitherPidParams {
        pid: PidParams::paper(),
        dither_amplitude: 0.1,
        dither_frequency: 30.0,
        dither_wave: DitherWave::Sine,
    }));
}

#[test]
fn the_dither_moves_the_table_at_rest_and_the_plain_pid_does_not() {
    let config = SimulationConfig::paper(1.0);
    let travel = |spec: &ControllerSpec| {
        let run = simulate(&Plant::paper(), spec, &[0.0], &config).unwrap();
        let late = &run.position[run.position.len() / 2..];
        let (low, high) = late
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &y| (l.min(y), h.max(y)));
        high - low
    };
    assert_eq!(travel(&dithered(0.0, DitherWave::Square)), 0.0);
    assert!(travel(&dithered(0.2, DitherWave::Square)) > 0.5e-3);
    // at the Nyquist rate the sampled sine is zero: no motion
    assert_eq!(travel(&dithered(0.2, DitherWave::Sine)), 0.0);
}
