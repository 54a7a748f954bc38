//! A checkpointed `plan` stopped by a signal: the first SIGINT, SIGTERM or SIGHUP asks the
//! run to stop after the generation under way, whose checkpoint the plan then writes (so that
//! `--resume` continues it); a second one ends the process at once, as every signal does when
//! no checkpointed run is under way (`main`'s signal thread).

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// Whether a checkpointed run is under way and will stop itself on a signal.
static DEFERRING: AtomicBool = AtomicBool::new(false);

/// The signal that asked the run to stop (0: none yet).
static REQUESTED: AtomicI32 = AtomicI32::new(0);

/// The stop of a checkpointed plan by a signal, as the error `plan` returns: `main` prints it
/// and then ends as the signal would have (the shell sees 128 + its number).
#[derive(Debug)]
pub struct Interrupted {
    /// The signal's number.
    pub signal: i32,
    message: String,
}

impl Interrupted {
    /// The stop by `signal`, said in `message`.
    pub fn new(signal: i32, message: String) -> Self {
        Self { signal, message }
    }
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Interrupted {}

/// While alive, a signal asks the run to stop (see the module docs) instead of ending the
/// process. Dropping it restores the immediate end.
pub struct Deferral(());

impl Deferral {
    /// Starts deferring signals to the run.
    pub fn start() -> Self {
        REQUESTED.store(0, Ordering::SeqCst);
        DEFERRING.store(true, Ordering::SeqCst);
        Self(())
    }

    /// The signal that asked the run to stop, if one did.
    pub fn requested(&self) -> Option<i32> {
        requested()
    }
}

impl Drop for Deferral {
    fn drop(&mut self) {
        DEFERRING.store(false, Ordering::SeqCst);
    }
}

/// The signal that asked the run to stop, if one did.
pub fn requested() -> Option<i32> {
    match REQUESTED.load(Ordering::SeqCst) {
        0 => None,
        signal => Some(signal),
    }
}

/// For the signal thread: whether `signal` was taken as a request to stop the run (true: the
/// first signal while a run defers), or the process must end now (false).
pub fn take(signal: i32) -> bool {
    DEFERRING.load(Ordering::SeqCst)
        && REQUESTED
            .compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst)
            .is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One test, as the state is the process's.
    #[test]
    fn the_first_signal_under_a_deferral_is_taken_and_the_second_is_not() {
        assert!(!take(2), "no deferral: the process must end");
        let deferral = Deferral::start();
        assert_eq!(deferral.requested(), None);
        assert!(take(2));
        assert_eq!(deferral.requested(), Some(2));
        assert!(!take(15), "a second signal ends the process");
        assert_eq!(requested(), Some(2));
        drop(deferral);
        assert!(!take(2));
        let again = Deferral::start();
        assert_eq!(again.requested(), None, "a new deferral starts clear");
    }
}
