//! A request from outside to stop a long computation: the Python package's Ctrl-C.
//!
//! The command line never sets it (Ctrl-C ends the process there). The Python binding runs a
//! computation on a worker thread, polls Python's signal handlers, and on `KeyboardInterrupt`
//! calls [`request`]: the root finder, Monte Carlo and the simulation check [`requested`] at
//! points at most a few milliseconds apart and return their `Interrupted` error, which the
//! binding discards before it raises `KeyboardInterrupt` (no partial result is ever returned as
//! a result). The flag is process-wide because a computation's rayon tasks run on pool threads
//! that no token could follow without threading it through every analysis; the binding clears
//! it before each call.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every running computation to stop at its next check.
pub fn request() {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// Withdraws the request (before a new computation starts).
pub fn clear() {
    REQUESTED.store(false, Ordering::Relaxed);
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}
