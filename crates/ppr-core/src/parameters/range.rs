//! [`Range`]: the values a real (or integer) parameter accepts, and the check that names it.

use crate::error::{Error, Result};

/// An interval of accepted values, each end open or closed. Infinite ends are never reached
/// unless the end is closed: `Range::positive()` is `(0, inf)` (finite and > 0), while
/// `Range::positive_or_infinite()` is `(0, inf]` (the voltage limit: infinite means none).
/// NaN is never accepted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub low: f64,
    /// Whether `low` itself is accepted.
    pub low_closed: bool,
    /// Upper end.
    pub high: f64,
    /// Whether `high` itself is accepted.
    pub high_closed: bool,
}

impl Range {
    /// `(0, inf)`: finite and > 0.
    pub const fn positive() -> Self {
        Range::open(0.0, f64::INFINITY)
    }

    /// `[0, inf)`: finite and >= 0.
    pub const fn non_negative() -> Self {
        Range::closed_open(0.0, f64::INFINITY)
    }

    /// `(0, inf]`: > 0, infinite allowed (and meaning "none").
    pub const fn positive_or_infinite() -> Self {
        Range::open_closed(0.0, f64::INFINITY)
    }

    /// `(-inf, inf)`: any finite value.
    pub const fn finite() -> Self {
        Range::open(f64::NEG_INFINITY, f64::INFINITY)
    }

    /// `[low, high]`.
    pub const fn closed(low: f64, high: f64) -> Self {
        Range {
            low,
            low_closed: true,
            high,
            high_closed: true,
        }
    }

    /// `(low, high)`.
    pub const fn open(low: f64, high: f64) -> Self {
        Range {
            low,
            low_closed: false,
            high,
            high_closed: false,
        }
    }

    /// `[low, high)`.
    pub const fn closed_open(low: f64, high: f64) -> Self {
        Range {
            low,
            low_closed: true,
            high,
            high_closed: false,
        }
    }

    /// `(low, high]`.
    pub const fn open_closed(low: f64, high: f64) -> Self {
        Range {
            low,
            low_closed: false,
            high,
            high_closed: true,
        }
    }

    /// Whether `value` lies in the range.
    pub fn contains(&self, value: f64) -> bool {
        let above = if self.low_closed {
            value >= self.low
        } else {
            value > self.low
        };
        let below = if self.high_closed {
            value <= self.high
        } else {
            value < self.high
        };
        above && below
    }

    /// The range in words, with `unit` ("1": dimensionless, left out), as errors state it:
    /// "finite and > 0 N m", "in [0, 1)", "> 0 V, or infinite for none".
    pub fn describe(&self, unit: &str) -> String {
        let unit = if unit == "1" || unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        let (lo, hi) = (self.low, self.high);
        match (lo, hi) {
            (f64::NEG_INFINITY, f64::INFINITY) if unit.is_empty() => "finite".to_string(),
            (f64::NEG_INFINITY, f64::INFINITY) => format!("finite ({})", unit.trim_start()),
            (0.0, f64::INFINITY) if self.high_closed => {
                format!("> 0{unit}, or infinite for none")
            }
            (_, f64::INFINITY) => {
                let op = if self.low_closed { ">=" } else { ">" };
                format!("finite and {op} {}{unit}", number(lo))
            }
            _ => format!(
                "in {}{}, {}{}{unit}",
                if self.low_closed { "[" } else { "(" },
                number(lo),
                number(hi),
                if self.high_closed { "]" } else { ")" },
            ),
        }
    }

    /// `Ok` if `value` lies in the range; otherwise an [`Error::InvalidParameter`] naming
    /// `name`, `value` and the range in `unit`.
    pub fn check(&self, name: &str, value: f64, unit: &str) -> Result<()> {
        if self.contains(value) {
            Ok(())
        } else {
            Err(Error::invalid(name, value, self.describe(unit)))
        }
    }

    /// [`Range::check`] for an integer field: the error says "an integer in [1, 16]".
    pub fn check_integer(&self, name: &str, value: u64) -> Result<()> {
        if self.contains(value as f64) {
            Ok(())
        } else {
            Err(Error::invalid_text(
                name,
                value.to_string(),
                format!("an integer {}", self.describe("1")),
            ))
        }
    }
}

/// A range end as errors print it: `{:e}` from 1e4 up and below 1e-3, otherwise plainly.
fn number(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e4 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_open_and_closed() {
        let r = Range::closed_open(0.0, 1.0);
        assert!(r.contains(0.0) && r.contains(0.5) && !r.contains(1.0));
        assert!(!r.contains(f64::NAN));
        assert!(!Range::positive().contains(f64::INFINITY));
        assert!(Range::positive_or_infinite().contains(f64::INFINITY));
        assert!(!Range::positive_or_infinite().contains(0.0));
        assert!(!Range::finite().contains(f64::NEG_INFINITY));
        assert!(Range::finite().contains(-3.0));
    }

    #[test]
    fn errors_name_value_and_range() {
        let e = Range::positive()
            .check("plant.inertia", -1.0, "N m s^2")
            .unwrap_err();
        assert_eq!(e.parameter(), "plant.inertia");
        let text = e.to_string();
        assert!(
            text.contains("-1.0") && text.contains("finite and > 0 N m s^2"),
            "{text}"
        );
        let text = Range::closed_open(0.0, 1.0)
            .check("a", 2.0, "1")
            .unwrap_err()
            .to_string();
        assert!(text.ends_with("must be in [0, 1)"), "{text}");
        let text = Range::closed(1.0, 16.0)
            .check_integer("n", 0)
            .unwrap_err()
            .to_string();
        assert!(text.ends_with("an integer in [1, 16]"), "{text}");
        let text = Range::open_closed(0.0, 1e5).describe("N m/rad");
        assert_eq!(text, "in (0, 1e5] N m/rad");
    }
}
