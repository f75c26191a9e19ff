//! The library's one error type: a kind a caller can branch on and a message a person can read.

use std::fmt;

/// What went wrong, coarsely; the C ABI maps each kind to one status code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// A call's arguments do not fit together (sizes, strides, channel names).
    InvalidArgument,
    /// Sample data break the documented value policy (NaN, alpha outside [0, 1], Z > ZBack).
    InvalidValue,
    /// A size computed from the input does not fit in memory arithmetic.
    SizeOverflow,
    /// An allocation failed or would exceed the configured limit.
    OutOfMemory,
    /// The input asks for something this version does not do.
    Unsupported,
    /// A file could not be read or written.
    Io,
    /// A file is not a valid (deep) OpenEXR file.
    Format,
    /// The caller stopped the work (a file call's monitor said stop); nothing was written.
    Cancelled,
}

/// An error with its kind and a one-line explanation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    kind: ErrorKind,
    message: String,
}

impl Error {
    /// Builds an error of `kind` explained by `message`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Error {
            kind,
            message: message.into(),
        }
    }

    /// The coarse kind of the failure.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The human-readable explanation.
    pub fn message(&self) -> &str {
        &self.message
    }

    pub(crate) fn invalid_argument(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::InvalidArgument, message)
    }

    pub(crate) fn invalid_value(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::InvalidValue, message)
    }

    pub(crate) fn overflow(what: &str) -> Self {
        Self::new(ErrorKind::SizeOverflow, format!("{what} overflows"))
    }

    pub(crate) fn unsupported(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Unsupported, message)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;
