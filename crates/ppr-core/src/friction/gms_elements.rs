//! How a [`Gms`] model shares its stiffness `K_s` and static level `T_s` among its `N`
//! elements: what follows from its [`ElementLaw`] (force shares `alpha_i`, element
//! stiffnesses `k_i`, break-away deflections `delta_i = alpha_i T_s / k_i`, the virgin
//! presliding curve).

use super::gms::{Gms, MAX_ELEMENTS, portable_pow};
use super::gms_law::ElementLaw;

impl Gms {
    /// `N`, clamped to `[1, MAX_ELEMENTS]`.
    #[inline]
    fn count(&self) -> usize {
        self.elements.clamp(1, MAX_ELEMENTS)
    }

    /// The force shares `alpha_i`, `i = 1..=N` (the rest 0), summing to 1: `(i/N)^p /
    /// sum_j (j/N)^p` (equal stiffness; portable, bit-identical on every machine through
    /// [`portable_pow`]) or `1/N` (equal force).
    pub fn alphas(&self) -> [f64; MAX_ELEMENTS] {
        let n = self.count();
        let mut w = [0.0; MAX_ELEMENTS];
        if self.element_law == ElementLaw::EqualForce {
            w[..n].fill(1.0 / n as f64);
            return w;
        }
        let mut sum = 0.0;
        for (i, wi) in w.iter_mut().enumerate().take(n) {
            *wi = portable_pow((i + 1) as f64 / n as f64, self.spread);
            sum += *wi;
        }
        for wi in w.iter_mut().take(n) {
            *wi /= sum;
        }
        w
    }

    /// The element stiffnesses `k_i` on side `s` (forward for `s >= 0`), N m/rad: `K_s / N`
    /// (equal stiffness) or `K_s / i` (equal force); the rest 0.
    pub fn element_stiffness(&self, s: f64) -> [f64; MAX_ELEMENTS] {
        let k = if s >= 0.0 {
            self.stiffness_forward
        } else {
            self.stiffness_backward
        };
        let n = self.count();
        let mut out = [0.0; MAX_ELEMENTS];
        for (i, ki) in out.iter_mut().enumerate().take(n) {
            *ki = match self.element_law {
                ElementLaw::EqualStiffness => k / n as f64,
                ElementLaw::EqualForce => k / (i + 1) as f64,
            };
        }
        out
    }

    /// The virgin break-away deflections `delta_i = alpha_i T_s / k_i` on side `s` (+-1),
    /// rad (magnitudes): `alpha_i T_s N / K_s` (equal stiffness), `(i/N) T_s / K_s` (equal
    /// force).
    pub fn breakaway_deflections(&self, s: f64) -> [f64; MAX_ELEMENTS] {
        let (k, t_s) = if s >= 0.0 {
            (self.stiffness_forward, self.levels.static_forward)
        } else {
            (self.stiffness_backward, self.levels.static_backward)
        };
        let n = self.count();
        match self.element_law {
            ElementLaw::EqualStiffness => self.alphas().map(|a| a * t_s * n as f64 / k),
            ElementLaw::EqualForce => std::array::from_fn(|i| {
                if i < n {
                    (i + 1) as f64 / n as f64 * t_s / k
                } else {
                    0.0
                }
            }),
        }
    }

    /// The virgin presliding curve `F(x) = sum_i k_i min(|x|, delta_i)` (signed), N m.
    pub fn virgin_curve(&self, x: f64) -> f64 {
        let s = if x >= 0.0 { 1.0 } else { -1.0 };
        let k = self.element_stiffness(s);
        let deltas = self.breakaway_deflections(s);
        let n = self.count();
        s * (0..n).map(|i| k[i] * x.abs().min(deltas[i])).sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn equal_force(n: usize) -> Gms {
        Gms {
            elements: n,
            element_law: ElementLaw::EqualForce,
            ..Gms::paper()
        }
    }

    /// `H_m = sum_{j <= m} 1/j`.
    fn harmonic(m: usize) -> f64 {
        (1..=m).map(|j| 1.0 / j as f64).sum()
    }

    #[test]
    fn equal_force_virgin_curve_is_its_closed_form() {
        for n in [1, 2, 4, 7, 16] {
            let m = equal_force(n);
            m.validate().unwrap();
            for (side, k, t_s) in [(1.0, 72.0, 0.44), (-1.0, 79.0, 0.67)] {
                let range = t_s / k;
                let mut worst = 0.0f64;
                for step in 0..=400 {
                    let x = range * 1.2 * step as f64 / 400.0;
                    // elements 1..=j broken where x >= j range / N
                    let broken = ((x / range * n as f64).floor() as usize).min(n);
                    let closed = if broken >= n {
                        t_s
                    } else {
                        broken as f64 * t_s / n as f64 + k * x * (harmonic(n) - harmonic(broken))
                    };
                    let f = side * m.virgin_curve(side * x);
                    worst = worst.max((f - closed).abs());
                }
                assert!(worst < 1e-14, "N = {n}, side {side}: {worst:e}");
                // initial stiffness H_N K_s, breakaway exactly at the presliding range
                let slope = m.element_stiffness(side).iter().sum::<f64>();
                assert!((slope - harmonic(n) * k).abs() < 1e-12 * k);
                assert!((side * m.virgin_curve(side * range) - t_s).abs() < 1e-15);
                let d = m.breakaway_deflections(side);
                assert!((d[n - 1] - range).abs() < 1e-18);
            }
        }
    }

    #[test]
    fn shares_sum_to_one_and_spread_is_ignored_by_equal_force() {
        let m = equal_force(4);
        assert_eq!(m.alphas()[..4], [0.25; 4]);
        assert_eq!(m.alphas()[4..], [0.0; 12]);
        let spread = Gms { spread: 3.0, ..m };
        assert_eq!(spread.alphas(), m.alphas());
        assert_eq!(spread.virgin_curve(2e-3), m.virgin_curve(2e-3));
    }

    #[test]
    fn equal_stiffness_keeps_its_formulas() {
        // the law of the first GMS version, bit for bit: k = K_s / N, delta = alpha T_s N / K_s
        let m = Gms::paper();
        assert_eq!(m.element_law, ElementLaw::EqualStiffness);
        let a = m.alphas();
        let d = m.breakaway_deflections(-1.0);
        for i in 0..4 {
            assert_eq!(m.element_stiffness(1.0)[i], 72.0 / 4.0);
            assert_eq!(d[i], a[i] * 0.67 * 4.0 / 79.0);
        }
    }
}
