//! Ctrl-C during long calls: the one place the bindings look for Python's signals.
//!
//! polars' pattern: long work runs with the GIL released ([`detached`], [`on_worker`]), and
//! between chunks of it one function, [`raised_signal`], takes the GIL back and runs Python's
//! signal handlers (`Python::check_signals`). A handler that raises (Ctrl-C:
//! `KeyboardInterrupt`) cancels the work, and its exception is the call's.

use ppr_core::stepping::Cancel;
use pyo3::prelude::*;
use std::cell::{Cell, RefCell};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// How often long work looks for Ctrl-C and runs Python's signal handlers.
pub const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Questions between two clock reads of [`SignalPoll`]: a chunk is at most a few ms, usually
/// a few us.
const CLOCK_EVERY: u32 = 4;

/// Runs Python's signal handlers (taking the GIL if this thread does not hold it); the
/// exception one raised, if any.
pub fn raised_signal() -> Option<PyErr> {
    Python::attach(|py| py.check_signals()).err()
}

/// The cancel question of work on the calling thread: every [`SIGNAL_POLL`] (the clock read
/// every [`CLOCK_EVERY`] questions, a chunk of sub-steps each) it asks [`raised_signal`]; an
/// exception cancels the work and is kept for the call to raise.
pub struct SignalPoll {
    asked: Cell<u32>,
    last: Cell<Instant>,
    raised: RefCell<Option<PyErr>>,
}

impl SignalPoll {
    fn new() -> Self {
        SignalPoll {
            asked: Cell::new(0),
            last: Cell::new(Instant::now()),
            raised: RefCell::new(None),
        }
    }
}

impl Cancel for SignalPoll {
    fn cancelled(&self) -> bool {
        let asked = self.asked.get().wrapping_add(1);
        self.asked.set(asked);
        if !asked.is_multiple_of(CLOCK_EVERY) || self.last.get().elapsed() < SIGNAL_POLL {
            return false;
        }
        self.last.set(Instant::now());
        match raised_signal() {
            None => false,
            Some(e) => {
                self.raised.borrow_mut().get_or_insert(e);
                true
            }
        }
    }
}

/// Runs `work` on this thread with a [`SignalPoll`] as its cancel question; when `work`
/// fails after a signal handler raised, the handler's exception is the result (the work's
/// own error is then its `Cancelled`).
pub fn polled<T>(work: impl FnOnce(&SignalPoll) -> PyResult<T>) -> PyResult<T> {
    let poll = SignalPoll::new();
    let out = work(&poll);
    raised_or(out, poll.raised.into_inner())
}

/// [`polled`] with the GIL released: long work on this thread that does not call Python.
pub fn detached<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&SignalPoll) -> PyResult<T> + Send,
) -> PyResult<T> {
    py.detach(|| polled(work))
}

/// Runs `work` on a worker thread with the GIL released, while this thread wakes as soon as
/// it is done and every [`SIGNAL_POLL`] meanwhile to ask [`raised_signal`]; an exception sets
/// the flag `work` is given and, when `work` then fails (its `Cancelled`), is the result.
pub fn on_worker<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> PyResult<T> + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let mut raised = None;
    let out = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = mpsc::channel::<()>();
            let cancel = &cancel;
            let worker = scope.spawn(move || {
                let out = work(cancel);
                let _ = done.send(());
                out
            });
            while let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(SIGNAL_POLL) {
                if let Some(e) = raised_signal() {
                    raised.get_or_insert(e);
                    cancel.store(true, Ordering::Relaxed);
                }
            }
            worker.join().unwrap_or_else(|_| {
                Err(pyo3::exceptions::PyRuntimeError::new_err(
                    "internal error in the ppr core: worker thread failed",
                ))
            })
        })
    });
    raised_or(out, raised)
}

/// The result of work that a signal handler may have cancelled: the handler's exception
/// `raised` when the work failed (its `Cancelled`) after it, else the work's `out`.
fn raised_or<T>(out: PyResult<T>, raised: Option<PyErr>) -> PyResult<T> {
    match (out, raised) {
        (Err(_), Some(raised)) => Err(raised),
        (out, _) => out,
    }
}
