//! Plants of several trials stepped together in SIMD lanes, for the batched loops of sweeps
//! ([`crate::batch`]): [`Lanes`], `N` f64 values with lane-wise IEEE arithmetic;
//! `lugre_plant.rs`, uniform LuGre's rate, Jacobian and solve of `W` on them;
//! [`LuGreLanes`], the fixed step's ROS2 sub-step on that plant, and [`LaneStepper`], what
//! the fixed-step batched loop steps (those, or scalar steppers side by side);
//! [`AdaptiveLuGreLanes`], the adaptive stepper's RODAS3 attempt and error norm, each lane
//! its own step length.

mod adaptive;
mod lugre;
mod lugre_plant;
mod values;

pub use adaptive::{AdaptiveLuGreLanes, Attempt, attempt_dispatched};
pub use lugre::{LaneStepper, LuGreLanes};
pub use values::Lanes;
