//! Long calls: the work runs on its own thread with the GIL released, while the calling thread
//! waits, polls for Ctrl-C (`KeyboardInterrupt` is only delivered to the main thread) and lets
//! the work call a Python `progress(done, total)` callback. A stop asked for (Ctrl-C, or an
//! exception raised by the callback) reaches the library as [`Progress::should_stop`]; work that
//! polls it stops between units, and the call raises the exception.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;

use sphstab::progress::Progress;

/// The observer the library sees.
pub struct PyProgress {
    callback: Option<Py<PyAny>>,
    stop: AtomicBool,
    error: Mutex<Option<PyErr>>,
}

impl PyProgress {
    fn fail(&self, e: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert(e);
        self.stop.store(true, Ordering::SeqCst);
    }
}

impl Progress for PyProgress {
    fn advance(&self, done: u64, total: Option<u64>) {
        if self.stop.load(Ordering::SeqCst) {
            return;
        }
        if let Some(cb) = &self.callback {
            let r = Python::attach(|py| cb.call1(py, (done, total)).map(drop));
            if let Err(e) = r {
                self.fail(e);
            }
        }
    }

    fn should_stop(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }
}

/// Runs `work` with the GIL released (module docs) and returns its result, or the exception
/// that stopped it (`KeyboardInterrupt`, or the callback's).
pub fn run<T: Send>(
    py: Python<'_>,
    callback: Option<Py<PyAny>>,
    work: impl FnOnce(&PyProgress) -> T + Send,
) -> PyResult<T> {
    let observer = PyProgress {
        callback,
        stop: AtomicBool::new(false),
        error: Mutex::new(None),
    };
    let result = std::thread::scope(|s| -> PyResult<T> {
        let (done, mut finished) = std::sync::mpsc::channel::<()>();
        let observer = &observer;
        let handle = s.spawn(move || {
            let out = work(observer);
            let _ = done.send(());
            out
        });
        // Wakes as soon as the work ends, and every 20 ms to look for Ctrl-C.
        loop {
            let (woke, rx) =
                py.detach(move || (finished.recv_timeout(Duration::from_millis(20)), finished));
            finished = rx;
            if woke.is_ok() {
                break;
            }
            if let Err(e) = py.check_signals() {
                observer.fail(e);
            }
            if handle.is_finished() {
                break;
            }
        }
        handle
            .join()
            .map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("sphstab: internal panic"))
    })?;
    if let Some(e) = observer
        .error
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
    {
        return Err(e);
    }
    Ok(result)
}
