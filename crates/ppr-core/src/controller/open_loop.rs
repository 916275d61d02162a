//! Open-loop voltage playback, for identification tests and replay.

use super::Controller;
use crate::error::{Error, Result};

/// Plays `voltages[k]` at sample `k` (V); past the end the last value is held.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenLoop {
    voltages: Vec<f64>,
    next: usize,
}

pub(super) fn validate(voltages: &[f64]) -> Result<()> {
    if voltages.is_empty() {
        return Err(Error::invalid_text(
            "controller.voltages",
            "an empty sequence",
            "at least one voltage (V)",
        ));
    }
    if let Some((k, v)) = voltages.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::invalid(
            format!("controller.voltages[{k}]"),
            *v,
            "finite (V)",
        ));
    }
    Ok(())
}

impl OpenLoop {
    /// Playback of `voltages` (V), assumed validated and non-empty.
    pub fn new(voltages: Vec<f64>) -> Self {
        OpenLoop { voltages, next: 0 }
    }
}

impl Controller for OpenLoop {
    #[inline]
    fn step(&mut self, _reference: f64, _measured: f64) -> f64 {
        let k = self.next.min(self.voltages.len() - 1);
        self.next = self.next.saturating_add(1);
        self.voltages[k]
    }

    fn reset(&mut self) {
        self.next = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plays_then_holds() {
        let mut c = OpenLoop::new(vec![1.0, 2.0]);
        let out: Vec<f64> = (0..4).map(|_| c.step(0.0, 0.0)).collect();
        assert_eq!(out, [1.0, 2.0, 2.0, 2.0]);
        c.reset();
        assert_eq!(c.step(0.0, 0.0), 1.0);
    }

    #[test]
    fn empty_and_nan_are_rejected() {
        assert!(validate(&[]).is_err());
        let err = validate(&[0.0, f64::NAN]).unwrap_err();
        assert_eq!(err.parameter(), "controller.voltages[1]");
    }
}
