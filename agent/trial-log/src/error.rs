//! The error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong while writing a trial log or reading one back.
///
/// Every variant names the log file, so an error from one of many parallel trials can be traced
/// back to its file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// The file could not be created (missing parent directory, permissions, ...).
    #[error("cannot create trial log {}: {source}", path.display())]
    Create {
        /// The log file.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Writing to the file failed (disk full, file system gone, ...). The log is incomplete.
    #[error("writing trial log {} failed: {source}", path.display())]
    Write {
        /// The log file.
        path: PathBuf,
        /// The first I/O error seen on this file.
        #[source]
        source: std::io::Error,
    },
    /// The Foxglove SDK or the MCAP writer reported an error.
    #[error("trial log {}: MCAP writer error: {source}", path.display())]
    Mcap {
        /// The log file.
        path: PathBuf,
        /// The SDK error.
        #[source]
        source: foxglove::FoxgloveError,
    },
    /// A simulated time that cannot be a log timestamp: not finite, negative, or 2³² s or later.
    #[error(
        "trial log {}: simulated time {t} s is not a finite number of seconds in [0, 2^32)",
        path.display()
    )]
    InvalidTime {
        /// The log file.
        path: PathBuf,
        /// The rejected time, seconds.
        t: f64,
    },
    /// Arguments were rejected before anything was written: mismatched lengths, duplicate keys,
    /// mesh indices out of range, a reserved topic, ... The log itself is still intact.
    #[error("trial log {}: {reason}", path.display())]
    InvalidInput {
        /// The log file.
        path: PathBuf,
        /// What was wrong with the arguments.
        reason: String,
    },
    /// A log read back is not a complete MCAP file, or a record in it cannot be decoded.
    #[error("log {} cannot be read: {reason}", path.display())]
    Read {
        /// The log file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}
