//! The one place the CLI draws progress: an `indicatif` bar on stderr when it is a terminal,
//! hidden otherwise (logs and pipes keep their lines), fed by the library's
//! [`crate::progress::Progress`] observer. A bar may also carry the flag a signal handler sets,
//! which the library polls as [`Progress::should_stop`].

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressStyle};

use crate::progress::Progress;

/// A progress bar labelled `what` ("map", "simulate", "modes"): a bar with an estimate where
/// the total is known, a spinner with the elapsed time where it is not.
pub struct Bar {
    bar: ProgressBar,
    what: &'static str,
    unit: &'static str,
    stop: Option<&'static AtomicBool>,
}

impl Bar {
    /// A bar for `what`, counting `unit`s ("rows", "steps", "iterations").
    pub fn new(what: &'static str, unit: &'static str) -> Bar {
        let bar = if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new_spinner();
            bar.set_style(spinner_style(what, unit));
            bar.enable_steady_tick(std::time::Duration::from_millis(500));
            bar
        } else {
            ProgressBar::hidden()
        };
        Bar {
            bar,
            what,
            unit,
            stop: None,
        }
    }

    /// The bar, asking the work to stop once `flag` is set (by a Ctrl-C/SIGTERM handler).
    pub fn stop_on(mut self, flag: &'static AtomicBool) -> Bar {
        self.stop = Some(flag);
        self
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

fn spinner_style(what: &str, unit: &str) -> ProgressStyle {
    ProgressStyle::with_template(&format!(
        "{what} {{spinner}} {{pos}} {unit} {{msg}} ({{elapsed}})"
    ))
    .expect("valid template")
}

impl Progress for Bar {
    fn advance(&self, done: u64, total: Option<u64>) {
        if let Some(total) = total
            && self.bar.length() != Some(total)
        {
            self.bar.set_length(total);
            self.bar.set_style(
                ProgressStyle::with_template(&format!(
                    "{} {{bar:40}} {{pos}}/{{len}} {}, eta {{eta}} {{msg}}",
                    self.what, self.unit
                ))
                .expect("valid template"),
            );
        }
        self.bar.set_position(done);
    }

    fn note(&self, text: &str) {
        self.bar.set_message(text.to_string());
    }

    fn should_stop(&self) -> bool {
        self.stop.is_some_and(|f| f.load(Ordering::SeqCst))
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
