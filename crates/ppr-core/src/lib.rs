//! # ppr-core
//!
//! The pure-Rust core of `ppr`: a simulated precision pointing axis with stick-slip friction
//! (the experimental table of Huang, Chen and Lee, "Fast Pointing Control for Systems With
//! Stick-Slip Friction", JDSMC 2004, DOI 10.1115/1.1789977), and its controllers.
//!
//! Units are the paper's at every public boundary: positions mm, time s, voltage V,
//! torque N m, angles rad, speeds rad/s (motor shaft) or mm/s (table).
//!
//! * [`config`]: the run configuration, its limits and the stepper names (a leaf).
//! * [`plant`]: the DC motor, amplifier and ball screw of Fig. 2(b) and Table 1.
//! * [`friction`]: LuGre, elasto-plastic, Coulomb (Fig. 1), stiction-spring and GMS
//!   (generalized Maxwell-slip) friction, direction-dependent.
//! * [`sensor`]: quantisation and noise of the position sensor; [`ripple`]: the motor's
//!   torque ripple (cogging).
//! * [`dynamics`]: the plant's equations; [`stepping`]: every plant stepper (fixed-sub-step
//!   ROS2, error-controlled ROS2, the split step, the stick/slip steppers, GMS, the exact
//!   propagator, the SIMD lanes of sweeps) and the one choice among them.
//! * [`controller`]: PID, PPR (Table 2) and open-loop sample-by-sample controllers.
//! * [`simulation`]: the sampled closed loop (its sample-and-hold in `sample_hold.rs`, when it
//!   diverges in [`divergence`]); [`trajectory`] holds its output; [`axis`]: the plant stepped
//!   sample by sample from the caller's own loop; [`batch`]: the loop of several sweep trials
//!   stepped together.
//! * [`metrics`]: step-response metrics; [`analysis`]: the paper's closed-form results.
//! * [`monte_carlo`]: Monte Carlo runs and parameter sweeps of the step response.
//!
//! No module imports one that imports it back: [`error`] and [`config`] at the bottom, the
//! models and steppers above them, the loops ([`simulation`], [`axis`], [`batch`]) above
//! those, [`monte_carlo`] at the top.

pub mod analysis;
pub mod axis;
pub mod batch;
pub mod config;
pub mod controller;
pub mod divergence;
pub mod dynamics;
pub mod error;
pub mod friction;
pub mod metrics;
pub mod monte_carlo;
pub mod parameters;
pub mod plant;
pub mod random;
pub mod ripple;
mod sample_hold;
pub mod sensor;
pub mod simulation;
pub mod stepping;
pub mod trajectory;

pub use config::{SimulationConfig, Stepper};
pub use controller::{AnyController, Controller, ControllerSpec};
pub use error::{Error, Result};
pub use friction::Friction;
pub use metrics::StepMetrics;
pub use plant::Plant;
pub use sensor::Sensor;
pub use simulation::simulate;
pub use trajectory::Trajectory;
