//! Issue 12's accuracy bar with the chain's lags on: the closed-loop voltages of the paper's
//! six 2 s PPR steps at the default tolerance, replayed open loop at 1e-11 mm, come within
//! 0.2 nm with identical readings, for a 1 kHz amplifier, a 1 kHz sensor and both, on
//! `Plant::paper()` (LuGre, RODAS3) and on `GMS.paper()` (its frozen-mode steps).

use crate::config::SimulationConfig;
use crate::controller::{ControllerSpec, PprParams};
use crate::friction::{Friction, Gms};
use crate::plant::Plant;
use crate::simulation::simulate;

/// A 1 kHz first-order lag, s.
const LAG_1_KHZ: f64 = 1.0 / (2.0 * std::f64::consts::PI * 1000.0);

/// The worst position difference (mm) of the six steps against their replays and whether
/// every reading agreed.
fn replayed(plant: &Plant) -> (f64, bool) {
    let config = SimulationConfig::paper(2.0);
    let fine = SimulationConfig {
        step_tolerance: 1e-11,
        ..config
    };
    let ppr = ControllerSpec::Ppr(PprParams::paper());
    let (mut worst, mut same): (f64, bool) = (0.0, true);
    for step in [0.05, 0.1, 0.2, -0.05, -0.1, -0.2] {
        let run = simulate(plant, &ppr, &[step], &config).unwrap();
        let voltages = ControllerSpec::OpenLoop(run.control.clone());
        let reference = simulate(plant, &voltages, &[0.0], &fine).unwrap();
        for (a, b) in run.position.iter().zip(&reference.position) {
            worst = worst.max((a - b).abs());
        }
        same &= run.measured == reference.measured;
    }
    (worst, same)
}

fn lagged(friction: Friction, amplifier: bool, sensor: bool) -> Plant {
    let mut plant = Plant {
        friction,
        amplifier_time_constant: if amplifier { LAG_1_KHZ } else { 0.0 },
        ..Plant::paper()
    };
    plant.sensor.time_constant = if sensor { LAG_1_KHZ } else { 0.0 };
    plant
}

#[test]
fn the_six_steps_replay_within_the_bar_with_the_lags() {
    let lugre = Plant::paper().friction;
    for (friction, name) in [(lugre, "LuGre"), (Friction::Gms(Gms::paper()), "GMS")] {
        for (amplifier, sensor) in [(true, false), (false, true), (true, true)] {
            let (worst, same) = replayed(&lagged(friction, amplifier, sensor));
            println!(
                "{name} amplifier {amplifier} sensor {sensor}: worst {:.4} nm",
                worst * 1e6
            );
            assert!(
                worst < 0.2e-6,
                "{name} amplifier {amplifier} sensor {sensor}: {:.4} nm",
                worst * 1e6
            );
            assert!(
                same,
                "{name} amplifier {amplifier} sensor {sensor}: readings"
            );
        }
    }
}
