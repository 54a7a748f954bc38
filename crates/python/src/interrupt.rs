//! Long Rust runs that Ctrl-C stops. Python runs its signal handlers on the main thread only,
//! between bytecodes, so a run inside Rust would ignore Ctrl-C until it ends: [`interruptible`]
//! runs the work on a helper thread (the GIL released) and checks Python's signals on the
//! calling thread while it waits; on an exception (`KeyboardInterrupt`) it raises the
//! [`Stop`] flag, which the run's observer turns into a stop after the current generation,
//! waits for the run to return and raises the exception. A run that is not interrupted is
//! unchanged (the flag is only read), so results stay those of the same seed.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use skyfront_moo::{Observer, RunView};

/// How often the waiting thread checks Python's signals.
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(50);

/// The flag an interrupted run sees: an observer that stops the run once it is raised.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stop<'a>(&'a AtomicBool);

impl Stop<'_> {
    /// Whether the caller asked the run to stop.
    pub(crate) fn requested(self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

impl<O: ?Sized, R: ?Sized> Observer<O, R> for Stop<'_> {
    fn observe(
        &mut self,
        _: &RunView<'_, O, R>,
    ) -> skyfront_moo::Result<std::ops::ControlFlow<()>> {
        Ok(if self.requested() {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        })
    }
}

/// Runs `work` on a helper thread with the GIL released, checking Python's signals every
/// [`SIGNAL_CHECK_INTERVAL`] meanwhile. Returns what `work` returns, or the exception a
/// signal handler raised (after `work`, told to stop, has returned).
///
/// # Errors
/// The signal handler's exception (`KeyboardInterrupt`); a `RuntimeError` if `work` panics.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(Stop<'_>) -> T + Send,
) -> PyResult<T> {
    let flag = AtomicBool::new(false);
    let stop = Stop(&flag);
    std::thread::scope(|scope| {
        let (sender, mut receiver) = mpsc::channel();
        let worker = scope.spawn(move || {
            // A send fails only when the receiver is gone, which it is not before the join.
            let _ = sender.send(work(stop));
        });
        let mut interrupted = None;
        let outcome = loop {
            // The receiver goes to the detached closure and back (it is not `Sync`).
            let (back, received) = py.detach(move || {
                let received = receiver.recv_timeout(SIGNAL_CHECK_INTERVAL);
                (receiver, received)
            });
            receiver = back;
            match received {
                Ok(value) => break Some(value),
                Err(mpsc::RecvTimeoutError::Disconnected) => break None,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if interrupted.is_none()
                        && let Err(error) = py.check_signals()
                    {
                        flag.store(true, Ordering::Relaxed);
                        interrupted = Some(error);
                    }
                }
            }
        };
        let joined = py.detach(|| worker.join());
        if let Some(error) = interrupted {
            return Err(error);
        }
        match (outcome, joined) {
            (Some(value), Ok(())) => Ok(value),
            _ => Err(PyRuntimeError::new_err(
                "internal error: the run panicked (please report it)",
            )),
        }
    })
}
