//! Progress of long work. The library reports through a [`Progress`] observer; the caller
//! decides what to show (the CLI's bar on a terminal, a Python callback, nothing). Numerics
//! never draw or print.

/// An observer of long work: a map's rows, a solver's steps, an iteration's sweeps.
///
/// The library may call it from its worker threads, so it is `Sync`; calls are cheap enough to
/// make once per unit of work (a map row, a time step), not once per flop.
pub trait Progress: Sync {
    /// `done` units of work are finished, of `total` where the count is known in advance
    /// (`None` for an iteration run to convergence or a run to an end time with a varying step).
    fn advance(&self, done: u64, total: Option<u64>);

    /// One short line on the current state, e.g. `"t = 1.25"` or `"residual 3e-9"`. Ignored
    /// unless the observer shows it.
    fn note(&self, _text: &str) {}

    /// Whether the caller asks the work to stop (Ctrl-C in a notebook). Work that can stop
    /// cleanly polls it between units and returns what it has; the default never asks.
    fn should_stop(&self) -> bool {
        false
    }
}

/// The observer that shows nothing and never asks to stop.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn advance(&self, _done: u64, _total: Option<u64>) {}
}

/// Any `Fn(done, total)` closure is an observer.
impl<F: Fn(u64, Option<u64>) + Sync> Progress for F {
    fn advance(&self, done: u64, total: Option<u64>) {
        self(done, total)
    }
}
