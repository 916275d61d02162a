//! Plants of several trials stepped together in SIMD lanes, for the batched loop of sweeps
//! ([`crate::batch`]): [`Lanes`], `N` f64 values with lane-wise IEEE arithmetic;
//! [`LuGreLanes`], the ROS2 sub-step of uniform LuGre written on them; and [`LaneStepper`],
//! what the batched loop steps (those, or scalar steppers side by side).

mod adaptive;
mod lugre;
mod lugre_plant;
mod values;

pub use adaptive::{AdaptiveLuGreLanes, Attempt, attempt_dispatched};
pub use lugre::{LaneStepper, LuGreLanes};
pub use values::Lanes;
