//! Exact propagators of one affine mode `x' = A x + w` (`w` held) over the dyadic steps
//! `tau_k = T / 2^k`: `x(tau_k) = Phi_k x(0) + Psi_k w` with `Phi_k = exp(A tau_k)` and
//! `Psi_k = int_0^tau_k exp(A s) ds`, the blocks of `exp([[A, I], [0, 0]] tau_k)`.

use nalgebra::{SMatrix, SVector};

/// Finest level: `T / 2^FINEST` (about 1e-16 s at 250 Hz) resolves an event time to round-off.
pub const FINEST: usize = 45;
/// Number of levels `0..=FINEST`.
pub const LEVELS: usize = FINEST + 1;
/// Finest detection grid: `T / 2^MAX_COARSE` (65 536 steps per sample). A plant whose
/// fastest mode needs a finer one is refused by the exact stepper.
pub const MAX_COARSE: usize = 16;
/// `rho(A) tau <= COARSE_PHASE` on the detection grid (`rho` the spectral radius): an event
/// function then has at most one extremum between grid points (an oscillation turns by at
/// most 0.2 rad, far from the pi between extrema). 0.2 gives half the grid of 0.1 (16 steps
/// per sample for the paper's stuck plant) with every test against the dense reference and
/// every closed-loop sensor sequence the same as at 0.1.
pub const COARSE_PHASE: f64 = 0.2;
/// `||A tau||_1` at or below which a level is summed as a Taylor series directly; coarser
/// levels are squared up from the first level below it.
const TAYLOR_NORM: f64 = 0.125;

/// `Phi_k`, `Psi_k` of one mode of `D` states for the levels `k = coarse..=FINEST` (entries
/// below `coarse` are unused and zero). `D = 3` (`[i, p, omega]`) for both exact steppers;
/// the all-stuck GMS advance with a lagging sensor adds the sensor's output (`D = 4`).
#[derive(Debug, Clone)]
pub struct Propagator<const D: usize = 3> {
    /// `exp(A tau_k)`.
    pub phi: [SMatrix<f64, D, D>; LEVELS],
    /// `int_0^tau_k exp(A s) ds`, s.
    pub psi: [SMatrix<f64, D, D>; LEVELS],
}

impl<const D: usize> Propagator<D> {
    /// The propagators of `a` (1/s) on the levels `coarse..=FINEST` of the span `span` (s).
    pub fn new(a: &SMatrix<f64, D, D>, span: f64, coarse: usize) -> Self {
        let mut phi = [SMatrix::zeros(); LEVELS];
        let mut psi = [SMatrix::zeros(); LEVELS];
        let norm = one_norm(a);
        let mut k = FINEST;
        loop {
            let tau = span / (1u64 << k) as f64;
            if k < coarse {
                break;
            }
            if norm * tau > TAYLOR_NORM && k < FINEST {
                // Phi(2 tau) = Phi(tau)^2, Psi(2 tau) = Psi(tau) + Phi(tau) Psi(tau)
                let (p, s) = (phi[k + 1], psi[k + 1]);
                phi[k] = p * p;
                psi[k] = s + p * s;
            } else {
                let (p, s) = taylor(a, tau, norm * tau);
                phi[k] = p;
                psi[k] = s;
            }
            if k == 0 {
                break;
            }
            k -= 1;
        }
        Propagator { phi, psi }
    }

    /// `x(tau_k)` from `x` under `w`.
    #[inline(always)]
    pub fn step(&self, k: usize, x: &SVector<f64, D>, w: &SVector<f64, D>) -> SVector<f64, D> {
        self.phi[k] * x + self.psi[k] * w
    }
}

/// `(exp(A tau), int_0^tau exp(A s) ds)` by the Taylor series of `F = sum (A tau)^n / (n+1)!`
/// (Horner), `Psi = tau F`, `Phi = I + A tau F`, for `nu = ||A tau||_1 <= TAYLOR_NORM`:
/// terms are added until the next is below 1e-18 of the first.
fn taylor<const D: usize>(
    a: &SMatrix<f64, D, D>,
    tau: f64,
    nu: f64,
) -> (SMatrix<f64, D, D>, SMatrix<f64, D, D>) {
    let mut terms = 1usize;
    let mut bound = nu / 2.0;
    while bound > 1e-18 && terms < 30 {
        terms += 1;
        bound *= nu / (terms + 1) as f64;
    }
    let at = a * tau;
    let mut f = SMatrix::<f64, D, D>::identity();
    for j in (1..=terms).rev() {
        f = SMatrix::<f64, D, D>::identity() + at * f / (j + 1) as f64;
    }
    (SMatrix::<f64, D, D>::identity() + at * f, f * tau)
}

/// The induced 1-norm (largest column sum), 1/s.
fn one_norm<const D: usize>(a: &SMatrix<f64, D, D>) -> f64 {
    (0..D)
        .map(|j| a.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// An upper bound of the spectral radius of `a`, 1/s: `||A^32||_1^(1/32)` (Gelfand's formula,
/// tight to the 32nd root of the non-normality), computed by five normalised squarings.
pub fn spectral_radius_bound<const D: usize>(a: &SMatrix<f64, D, D>) -> f64 {
    let mut m = *a;
    let mut log_scale = 0.0;
    for _ in 0..5 {
        let n = one_norm(&m);
        if n == 0.0 || !n.is_finite() {
            return if n == 0.0 { 0.0 } else { one_norm(a) };
        }
        m /= n;
        log_scale = 2.0 * (log_scale + n.ln());
        m = m * m;
    }
    let n = one_norm(&m);
    if n == 0.0 {
        return 0.0;
    }
    ((log_scale + n.ln()) / 32.0).exp()
}

/// The detection level: the coarsest `k` with `rho tau_k <= COARSE_PHASE` for the spectral
/// radius bound `rho` (1/s) over a span of `span` s; `None` when it would be finer than
/// [`MAX_COARSE`] (or `rho` is not finite).
pub fn coarse_level(rho: f64, span: f64) -> Option<usize> {
    if !(rho * span).is_finite() {
        return None;
    }
    (0..=MAX_COARSE).find(|&k| rho * span / (1u64 << k) as f64 <= COARSE_PHASE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn sample() -> Matrix3<f64> {
        // the inductive stuck mode of the paper's plant, roughly
        Matrix3::new(-481.8, 0.0, -252.7, 0.0, 0.0, 1.0, 137.6, -35644.0, -393.5)
    }

    #[test]
    fn levels_match_an_independent_series_and_each_other() {
        let a = sample();
        let span = 4e-3;
        let k0 = coarse_level(spectral_radius_bound(&a), span).unwrap();
        let p = Propagator::new(&a, span, k0);
        // consecutive levels: Phi_k = Phi_{k+1}^2 (the finer levels are summed directly)
        for k in k0..FINEST - 1 {
            let sq = p.phi[k + 1] * p.phi[k + 1];
            assert!(
                (sq - p.phi[k]).norm() <= 1e-13 * p.phi[k].norm(),
                "level {k}"
            );
        }
        // the coarse level against a plain 200-term series of exp with scaling
        let tau = span / (1u64 << k0) as f64;
        let small = a * (tau / 1024.0);
        let (mut e, mut f) = (Matrix3::identity(), Matrix3::identity());
        let (mut term, mut fterm) = (Matrix3::identity(), Matrix3::identity());
        for n in 1..40 {
            term = term * small / n as f64;
            fterm = fterm * small / (n + 1) as f64;
            e += term;
            f += fterm;
        }
        let mut psi = f * (tau / 1024.0);
        for _ in 0..10 {
            psi += e * psi;
            e = e * e;
        }
        assert!((e - p.phi[k0]).norm() <= 1e-12 * e.norm());
        assert!((psi - p.psi[k0]).norm() <= 1e-12 * psi.norm());
    }

    #[test]
    fn spectral_bound_is_an_upper_bound_close_to_the_radius() {
        let a = sample();
        let rho = a
            .complex_eigenvalues()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max);
        let bound = spectral_radius_bound(&a);
        assert!(bound >= rho && bound < 1.5 * rho, "{bound} vs {rho}");
        assert_eq!(spectral_radius_bound(&Matrix3::zeros()), 0.0);
        assert_eq!(coarse_level(0.0, 4e-3), Some(0));
        assert_eq!(coarse_level(f64::INFINITY, 4e-3), None);
        assert_eq!(coarse_level(1e9, 4e-3), None);
        let k = coarse_level(bound, 4e-3).unwrap();
        assert!(bound * 4e-3 / (1u64 << k) as f64 <= COARSE_PHASE);
        assert!(bound * 4e-3 / (1u64 << (k - 1)) as f64 > COARSE_PHASE);
    }
}
