//! # ppr-core
//!
//! The pure-Rust core of `ppr`: a simulated precision pointing axis with stick-slip friction
//! (the experimental table of Huang, Chen and Lee, "Fast Pointing Control for Systems With
//! Stick-Slip Friction", JDSMC 2004, DOI 10.1115/1.1789977), and its controllers.
//!
//! Units are the paper's at every public boundary: positions mm, time s, voltage V,
//! torque N m, angles rad, speeds rad/s (motor shaft) or mm/s (table).
//!
//! * [`plant`]: the DC motor, amplifier and ball screw of Fig. 2(b) and Table 1.
//! * [`friction`]: LuGre, elasto-plastic, Coulomb (Fig. 1), stiction-spring and GMS
//!   (generalized Maxwell-slip) friction, direction-dependent; [`gms_stepper`] steps GMS.
//! * [`sensor`]: quantisation and noise of the position sensor.
//! * [`dynamics`] and [`integrator`]: the stiff fixed-sub-step integrator (ROS2 Rosenbrock);
//!   [`stiction_stepper`]: its stick/slip stepper for the stiction spring; [`split_stepper`]:
//!   the cheaper explicit split step where the contact is not stiff at the sub-step;
//!   [`adaptive_stepper`]: ROS2 with error-controlled step lengths for the bristle models.
//! * [`exact`]: the exact (matrix-exponential, event-locating) stepper of the piecewise-affine
//!   plant: stiction spring or no friction.
//! * [`controller`]: PID, PPR (Table 2) and open-loop sample-by-sample controllers.
//! * [`simulation`]: the sampled closed loop; [`trajectory`] holds its output; [`axis`]: the
//!   plant stepped sample by sample from the caller's own loop.
//! * [`metrics`]: step-response metrics; [`analysis`]: the paper's closed-form results.
//! * [`monte_carlo`]: Monte Carlo runs and parameter sweeps of the step response.

pub mod adaptive_stepper;
pub mod analysis;
pub mod axis;
pub mod batch;
pub mod controller;
pub mod dynamics;
pub mod error;
pub mod exact;
pub mod friction;
pub mod gms_stepper;
pub mod integrator;
pub mod metrics;
pub mod monte_carlo;
pub mod plant;
pub mod random;
pub mod sensor;
pub mod simulation;
pub mod split_stepper;
pub mod stiction_stepper;
pub mod trajectory;

pub use controller::{AnyController, Controller, ControllerSpec};
pub use error::{Error, Result};
pub use friction::Friction;
pub use metrics::StepMetrics;
pub use plant::Plant;
pub use sensor::Sensor;
pub use simulation::{SimulationConfig, Stepper, simulate};
pub use trajectory::Trajectory;
