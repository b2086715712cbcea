//! The rules every number and list a controller is built from obeys, stated once: the
//! parameters ([`crate::ControllerParams`]), the limits, and the layers above (the plant,
//! a config) check their values with these.

/// A number out of its range. The message completes "`<field>` ...".
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ValueError {
    #[error("must be finite, got {0}")]
    NotFinite(f64),
    #[error("must be finite and positive, got {0}")]
    NotPositive(f64),
    #[error("must be positive, got {0}")]
    NotPositiveOrInfinite(f64),
    #[error("must be finite and non-negative, got {0}")]
    Negative(f64),
}

/// A finite number.
pub fn finite(v: f64) -> Result<f64, ValueError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ValueError::NotFinite(v))
    }
}

/// A finite, positive number.
pub fn positive(v: f64) -> Result<f64, ValueError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ValueError::NotPositive(v))
    }
}

/// A positive number, or `+∞` for none (a bound).
pub fn positive_or_infinite(v: f64) -> Result<f64, ValueError> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(ValueError::NotPositiveOrInfinite(v))
    }
}

/// A finite, non-negative number.
pub fn non_negative(v: f64) -> Result<f64, ValueError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(ValueError::Negative(v))
    }
}

/// A list with the wrong number of values, before anything runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what} needs {expected} values, got {got}")]
pub struct LengthError {
    pub what: &'static str,
    pub expected: usize,
    pub got: usize,
}

impl LengthError {
    /// `got == expected`, or the error that says what `what` needs.
    pub fn check(what: &'static str, got: usize, expected: usize) -> Result<(), LengthError> {
        if got == expected {
            Ok(())
        } else {
            Err(LengthError {
                what,
                expected,
                got,
            })
        }
    }
}
