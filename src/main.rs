//! The `sphstab` binary: parse the command line and dispatch; every failure is one line on
//! stderr with exit code 2 for bad input and 1 for a failure to produce output.

use clap::Parser;
use clap::error::ErrorKind;
use sphstab::cli::{Cli, one_line, run};

/// A closed pipe downstream (`sphstab kernels | head -1`) ends the process quietly, as it ends
/// any Unix filter, instead of a panic in `println!` (Rust starts programs ignoring SIGPIPE).
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: first thing in main, before any other thread exists; it only restores the
    // default disposition of one signal.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() {
    #[cfg(unix)]
    default_sigpipe();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            e.exit()
        }
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            std::process::exit(2);
        }
        Err(e) => {
            eprintln!("{}", one_line(&e));
            std::process::exit(2);
        }
    };
    if let Err(e) = run(cli) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
