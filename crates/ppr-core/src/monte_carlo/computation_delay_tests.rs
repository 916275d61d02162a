//! Tests of sweeps with a computation delay: every path a trial may take (the batched lanes
//! of the fixed step, the single runs of the other steppers, any thread count or range)
//! gives the row of the trial run alone with the delay.

use super::tests::{alone, exact_spec, run, spec};
use super::*;
use crate::config::Stepper;
use crate::friction::{Friction, Gms};

/// Every column of `table` equals, bit for bit, the metrics of the trial run alone.
fn assert_rows_are_the_single_runs(s: &SweepSpec, table: &SweepTable) {
    for (k, &trial) in table.trial.iter().enumerate() {
        assert_eq!(table.status[k], STATUS_OK, "trial {trial}");
        let single = alone(s, trial);
        let m = single.step_metrics(s.tolerance, s.stuck_band).unwrap();
        for ((name, column), v) in table
            .real_columns()
            .into_iter()
            .zip(super::run::real_metrics(&m))
        {
            assert_eq!(column[k].to_bits(), v.to_bits(), "trial {trial}: {name}");
        }
        let r = m.region_samples;
        let counts = [m.pulse_count, m.ramp_count, r[0], r[1], r[2], r[3]];
        for ((name, column), v) in table.count_columns().into_iter().zip(counts) {
            assert_eq!(column[k] as usize, v, "trial {trial}: {name}");
        }
        assert_eq!(
            u64::from(table.capped_samples[k]),
            single.capped_samples,
            "trial {trial}"
        );
    }
}

/// Every column of `table` as bits (NaN equals NaN of the same bits).
fn bits(table: &SweepTable) -> Vec<Vec<u64>> {
    let mut out = vec![table.trial.clone()];
    out.push(table.status.iter().map(|&v| u64::from(v)).collect());
    for (_, column) in table.values.iter() {
        out.push(column.iter().map(|v| v.to_bits()).collect());
    }
    for (_, column) in table.real_columns() {
        out.push(column.iter().map(|v| v.to_bits()).collect());
    }
    for (_, column) in table.count_columns() {
        out.push(column.iter().map(|&v| u64::from(v)).collect());
    }
    out
}

/// `s` with the delay: its 10 trials on 1 and 2 threads and in two ranges are the trials
/// run alone with the delay, and differ from the sweep without it.
fn check_delayed(mut s: SweepSpec) {
    let undelayed = run(&s, 0, 10, Some(1));
    s.config.computation_delay = true;
    let one = run(&s, 0, 10, Some(1));
    assert_rows_are_the_single_runs(&s, &one);
    assert_eq!(bits(&one), bits(&run(&s, 0, 10, Some(2))));
    let mut parts = run(&s, 0, 3, Some(2));
    parts.append(run(&s, 3, 10, None));
    assert_eq!(bits(&one), bits(&parts));
    assert_ne!(bits(&one), bits(&undelayed), "the delay changes the rows");
}

#[test]
fn a_delayed_fixed_step_lugre_sweep_runs_its_lanes_with_the_delay() {
    // trials 0..8 share a batch of lanes; 8 and 9 run alone
    let mut s = spec();
    s.config.stepper = Stepper::FixedStep;
    check_delayed(s);
}

#[test]
fn a_delayed_sweep_equals_its_single_runs_on_every_other_stepper() {
    for stepper in [Stepper::Auto, Stepper::Adaptive, Stepper::Split] {
        let mut s = spec();
        s.config.stepper = stepper;
        check_delayed(s);
    }
    check_delayed(exact_spec());
    let mut gms = spec();
    gms.plant.friction = Friction::Gms(Gms::paper());
    check_delayed(gms);
}
