//! `workloads`: wall-clock timings of W1 (and optionally W2) run straight from Rust, printed
//! as one JSON object on stdout, so that `benches/compare.py` and `benches/python_boundary.py`
//! can set the core against its peers and against the Python boundary in the same run.
//!
//! ```text
//! cargo build --release -p ppr-benches --bin workloads
//! target/release/workloads [--repeats N] [--durations 2.0,0.004] [--substep S]
//!                           [--w2-trials M] [--threads 1,2]
//! ```
//!
//! * `--repeats N` (default 10): timed repeats of each workload; the JSON has every time and
//!   the median, after one untimed warm-up run.
//! * `--durations LIST` (default `2.0`): W1 with these durations, s (W1 proper is 2.0; a very
//!   short one exposes the fixed per-call cost).
//! * `--substep S` (default W1's 10e-6): the W1 runs' sub-step, s (with fewer sub-steps per
//!   sample, costs per sample and per sub-step can be told apart).
//! * `--w2-trials M` (default 0: skip W2): trials `0..M` of W2 ([`ppr_benches::w2`]).
//! * `--threads LIST` (default `1,2`): W2 thread counts.

use ppr_core::metrics::step_metrics;
use ppr_core::monte_carlo::run_range;
use ppr_core::{SimulationConfig, simulate};
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Options from the command line.
struct Options {
    repeats: usize,
    durations: Vec<f64>,
    substep: Option<f64>,
    w2_trials: u64,
    threads: Vec<usize>,
}

fn parse_list<T: std::str::FromStr>(text: &str, flag: &str) -> Result<Vec<T>, String> {
    text.split(',')
        .map(|s| {
            s.trim()
                .parse::<T>()
                .map_err(|_| format!("{flag}: cannot parse {s:?}"))
        })
        .collect()
}

fn parse_options() -> Result<Options, String> {
    let mut options = Options {
        repeats: 10,
        durations: vec![2.0],
        substep: None,
        w2_trials: 0,
        threads: vec![1, 2],
    };
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let mut value = || args.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--repeats" => {
                options.repeats = value()?
                    .parse()
                    .map_err(|_| "--repeats: not a number".to_string())?
            }
            "--durations" => options.durations = parse_list(&value()?, "--durations")?,
            "--substep" => {
                options.substep = Some(
                    value()?
                        .parse()
                        .map_err(|_| "--substep: not a number".to_string())?,
                )
            }
            "--w2-trials" => {
                options.w2_trials = value()?
                    .parse()
                    .map_err(|_| "--w2-trials: not a number".to_string())?
            }
            "--threads" => options.threads = parse_list(&value()?, "--threads")?,
            "-h" | "--help" => {
                println!(
                    "workloads [--repeats N] [--durations 2.0,0.004] [--substep S] [--w2-trials M] [--threads 1,2]"
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    if options.repeats == 0 {
        return Err("--repeats must be >= 1".into());
    }
    Ok(options)
}

/// Median of `values` (sorted copy; mean of the middle two for an even count).
fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Seconds per call of `f`, `repeats` times after one warm-up call.
fn time_repeats(repeats: usize, mut f: impl FnMut()) -> Vec<f64> {
    f();
    (0..repeats)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect()
}

fn json_list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:e}")).collect();
    format!("[{}]", items.join(", "))
}

/// JSON for a float that may be NaN (as `null`).
fn json_number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        "null".into()
    }
}

/// W1 at `duration` s: timings and the step metrics of the run (to check it is the same run).
fn w1_entry(duration: f64, substep: Option<f64>, repeats: usize) -> Result<String, String> {
    let (plant, spec, reference, config) = ppr_benches::w1();
    let config = SimulationConfig {
        duration,
        substep: substep.unwrap_or(config.substep),
        ..config
    };
    let run = || simulate(&plant, &spec, &reference, &config).map_err(|e| e.to_string());
    let trajectory = run()?;
    let m = step_metrics(
        &trajectory.time,
        &trajectory.reference,
        &trajectory.position,
        &trajectory.measured,
        &trajectory.region,
        1e-3,
        ppr_core::metrics::StuckBand::paper(),
    )
    .map_err(|e| e.to_string())?;
    let times = time_repeats(repeats, || {
        black_box(simulate(black_box(&plant), &spec, &reference, &config).unwrap());
    });
    let (per_sample, _) = config.substeps();
    let substeps = per_sample * config.intervals();
    Ok(format!(
        "{{\"duration\": {duration:e}, \"substeps\": {substeps}, \"median_s\": {:e}, \
         \"times_s\": {}, \"settling_time\": {}, \"peak\": {}, \"final_error\": {}, \
         \"refinements\": {}}}",
        median(&times),
        json_list(&times),
        json_number(m.settling_time),
        json_number(m.peak),
        json_number(m.final_error),
        trajectory.refinements,
    ))
}

/// W2 trials `0..trials` on `threads` threads.
fn w2_entry(trials: u64, threads: usize, repeats: usize) -> Result<String, String> {
    let spec = ppr_benches::w2();
    let cancel = AtomicBool::new(false);
    let table = run_range(&spec, 0, trials, Some(threads), &cancel).map_err(|e| e.to_string())?;
    let settled = table.settling_time.iter().filter(|t| t.is_finite()).count();
    let times = time_repeats(repeats, || {
        black_box(run_range(black_box(&spec), 0, trials, Some(threads), &cancel).unwrap());
    });
    Ok(format!(
        "{{\"threads\": {threads}, \"trials\": {trials}, \"median_s\": {:e}, \"times_s\": {}, \
         \"settled_trials\": {settled}}}",
        median(&times),
        json_list(&times),
    ))
}

fn main() {
    let options = match parse_options() {
        Ok(o) => o,
        Err(message) => {
            eprintln!("workloads: {message}");
            std::process::exit(2);
        }
    };
    let result = (|| -> Result<String, String> {
        let w1: Vec<String> = options
            .durations
            .iter()
            .map(|&d| w1_entry(d, options.substep, options.repeats))
            .collect::<Result<_, _>>()?;
        let w2: Vec<String> = if options.w2_trials > 0 {
            options
                .threads
                .iter()
                .map(|&t| w2_entry(options.w2_trials, t, options.repeats))
                .collect::<Result<_, _>>()?
        } else {
            Vec::new()
        };
        Ok(format!(
            "{{\"repeats\": {}, \"w1\": [{}], \"w2\": [{}]}}",
            options.repeats,
            w1.join(", "),
            w2.join(", ")
        ))
    })();
    match result {
        Ok(json) => println!("{json}"),
        Err(message) => {
            eprintln!("workloads: {message}");
            std::process::exit(1);
        }
    }
}
