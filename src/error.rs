//! The one error type of the library.
//!
//! Every variant says *which input* (file, field or argument), *which value* and *what range*
//! was allowed, so that a user can fix the input without reading the source. The CLI prints an
//! error on one line and exits with code 2 for every variant (bad input); see `src/main.rs`.

use std::path::PathBuf;

/// Result alias used across the crate.
pub type Result<T> = std::result::Result<T, Error>;

/// All failures of the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A model file is not valid TOML or does not match the expected schema
    /// (missing field, unknown field, wrong type).
    #[error("{file}: {message}")]
    Parse {
        /// The file (or `<string>` for in-memory input), with `:line:column` when known.
        file: String,
        /// What is wrong, on one line.
        message: String,
    },
    /// A numeric parameter is outside its physical range.
    #[error("{file}field `{field}` = {} is out of range: {allowed}", fmt_value(*.value))]
    OutOfRange {
        /// `"path: "` prefix, or empty for values that did not come from a file.
        file: String,
        /// The field or argument name, as written in the file or on the command line.
        field: String,
        /// The offending value.
        value: f64,
        /// The allowed range in words, e.g. `must be finite and > 0`.
        allowed: String,
    },
    /// A command-line argument or API argument is invalid.
    #[error("invalid {what}: {message}")]
    InvalidArgument {
        /// The argument, in the library's own terms (e.g. `fmin_hz`); the CLI reports its flag.
        what: String,
        /// Why it is invalid.
        message: String,
    },
    /// A numerical method failed (singular matrix, no convergence, step failure).
    #[error("numerical failure in {what}: {message}")]
    Numerical {
        /// The method or analysis.
        what: String,
        /// Details, with the quantities that failed.
        message: String,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidArgument`].
    pub fn invalid(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidArgument {
            what: what.into(),
            message: message.into(),
        }
    }

    /// Shorthand for [`Error::Numerical`].
    pub fn numerical(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Numerical {
            what: what.into(),
            message: message.into(),
        }
    }

    /// Attach a file name to a range error raised while validating values loaded from it.
    pub fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            Error::OutOfRange {
                field,
                value,
                allowed,
                ..
            } => Error::OutOfRange {
                file: format!("{}: ", path.display()),
                field,
                value,
                allowed,
            },
            other => other,
        }
    }

    /// An [`Error::OutOfRange`] not (yet) tied to a file: the file prefix is added by
    /// [`Error::in_file`] where the value came from one.
    pub fn out_of_range(field: impl Into<String>, value: f64, allowed: impl Into<String>) -> Self {
        Error::OutOfRange {
            file: String::new(),
            field: field.into(),
            value,
            allowed: allowed.into(),
        }
    }
}

/// Format a number for messages: plain for moderate magnitudes, scientific otherwise.
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Check that `value` is finite and strictly positive.
pub fn require_positive(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::out_of_range(field, value, "must be finite and > 0"))
    }
}

/// Check that `value` is finite, > 0 and within the plausible magnitudes `[lo, hi]` of a
/// physical quantity (outside them a value is a unit or typing error).
pub fn require_magnitude(field: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    require_positive(field, value)?;
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(Error::out_of_range(
            field,
            value,
            format!(
                "must be between {} and {} (SI units); a value outside is a unit error",
                fmt_value(lo),
                fmt_value(hi)
            ),
        ))
    }
}

/// Check that `value` is finite and `>= 0`.
pub fn require_non_negative(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::out_of_range(field, value, "must be finite and >= 0"))
    }
}

/// Check that `value` lies in the half-open interval `(lo, hi]`.
pub fn require_in_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if value.is_finite() && value > lo && value <= hi {
        Ok(())
    } else {
        Err(Error::out_of_range(
            field,
            value,
            format!("must be in ({lo}, {hi}]"),
        ))
    }
}
