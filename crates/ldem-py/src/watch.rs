//! Work that runs on a thread of its own while Python's thread waits for it with the GIL let go
//! and takes Ctrl-C between waits (Python sees its signals on its main thread only): a
//! KeyboardInterrupt, or an error that a Python callback raised, sets the work's interrupt flag,
//! and is raised once the work has ended, as `ldem run` ends a run on Ctrl-C.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// The first error raised while the work ran, and the flag it set.
pub struct Raised<'a> {
    interrupt: &'a AtomicBool,
    first: Mutex<Option<PyErr>>,
}

impl<'a> Raised<'a> {
    /// None yet, for work that stops when `interrupt` is set.
    pub fn new(interrupt: &'a AtomicBool) -> Self {
        Raised {
            interrupt,
            first: Mutex::new(None),
        }
    }

    /// Keeps `e` (the first only) and stops the work.
    pub fn keep(&self, e: PyErr) {
        self.interrupt.store(true, Ordering::Relaxed);
        let mut first = self.first.lock().unwrap_or_else(|e| e.into_inner());
        first.get_or_insert(e);
    }

    /// Calls `f` with the GIL held; an error it raises is kept.
    pub fn call(&self, f: impl FnOnce(Python<'_>) -> PyResult<()>) {
        Python::attach(f).unwrap_or_else(|e| self.keep(e));
    }

    /// Runs `work` on its own thread until it ends, taking Ctrl-C meanwhile; returns its result,
    /// or the error kept (a KeyboardInterrupt, a callback's) once it has ended.
    pub fn run<T: Send>(&self, py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
        let result = std::thread::scope(|s| {
            let working = s.spawn(work);
            while !working.is_finished() {
                py.detach(|| std::thread::sleep(std::time::Duration::from_millis(20)));
                py.check_signals().unwrap_or_else(|e| self.keep(e));
            }
            working.join()
        });
        let done =
            result.map_err(|_| crate::errors::RunError::new_err("ldem's thread panicked"))?;
        match self.first.lock().unwrap_or_else(|e| e.into_inner()).take() {
            Some(e) => Err(e),
            None => Ok(done),
        }
    }
}
