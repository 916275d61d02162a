//! Stiction that varies with position and dwell time (the spread of the pulse responses of
//! Figs. 9-11; the paper, Sec. 2: `T_s` "depends on several factors such as dwell time,
//! position, temperature, lubrication, loading conditions").
//!
//! * [`RandomField`]: a seeded, smooth, stationary Gaussian-like random function of the table
//!   position `y` (mm) with zero mean, unit variance and correlation
//!   `exp(-r^2 / (2 l^2))` at separation `r`, `l` the correlation length.
//! * [`FrictionVariation`]: three independent fields scale the static level, the Coulomb
//!   level and the contact stiffness along the travel.
//! * [`DwellStiction`]: the static level rises with the time the contact has been stuck.
//! * [`Modulation`]: how a prepared friction model gets its local contact parameters;
//!   [`Uniform`] (the nominal contact, a zero-sized no-op: the default path compiles to the
//!   model without any of this) or [`Modulated`].
//!
//! # Construction of the field (bit-identical on every IEEE-754 machine)
//!
//! `f(y) = sqrt(2 / N) sum_{j=1..N} cos(2 pi (kappa_j y + phi_j))`, with `N = modes`,
//! phases `phi_j` uniform in `[0, 1)` turns and wavenumbers `2 pi kappa_j` (rad/mm) drawn
//! from the Gaussian spectrum `N(0, 1 / l^2)`: then over the draws `E f = 0`,
//! `E f(y)^2 = 1` and `E f(y) f(y + r) = E cos(2 pi kappa r) = exp(-r^2 / (2 l^2))` exactly,
//! for any `N`; the marginal tends to a Gaussian as `N` grows (central limit). Every
//! realisation is an analytic function of `y` bounded by `|f| <= sqrt(2 N)`.
//!
//! The draws come from ChaCha8 (`rand::rngs::ChaCha8Rng::seed_from_u64(seed)`, a portable
//! stream): per field, per mode, first a standard normal by the Marsaglia polar method
//! (uniforms with 53 random bits from `next_u64`), then the phase (one more uniform). The
//! three fields of a [`FrictionVariation`] are drawn one after the other (static, Coulomb,
//! stiffness) from the one stream, always all three, so a field depends only on `seed`,
//! `modes` and `correlation_length`, not on the other amplitudes. The logarithm of the
//! polar method and the cosine of the sum are evaluated here with `+ - * /` and `sqrt` only
//! (IEEE-754 correctly rounded, no fused multiply-add: Rust never contracts), not with the
//! platform's `libm`, so the field is bit-identical for the same seed on any machine.

mod dwell;
mod field;
#[cfg(target_arch = "x86_64")]
mod field_avx;
mod modulated;
mod modulation;
mod portable_math;
mod position;

pub use dwell::DwellStiction;
pub use field::{MAX_MODES, RandomField};
pub use modulated::Modulated;
pub use modulation::{LocalContact, Modulation, Uniform};
pub use portable_math::{TurnsArithmetic, cos_turns, cos_turns_of};
pub use position::{
    CORRELATION_LENGTH_RANGE, DEFAULT_MODES, FrictionVariation, MAX_POSITION, MIN_FACTOR,
};
