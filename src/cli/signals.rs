//! Ctrl-C, SIGTERM and the other ending signals remove the temporary files of unfinished
//! outputs before the process ends as the signal would have ended it.

use splinetess::{output, Error};

/// The signals whose default action ends the process and that a process can catch: each of
/// them removes the temporary files first (SIGKILL and SIGSTOP cannot be caught; SIGSEGV, SIGBUS,
/// SIGILL and SIGFPE are the program's own faults, SIGPIPE is ignored by Rust programs).
pub const CLEANED_SIGNALS: [i32; 10] = {
    use signal_hook::consts::*;
    [
        SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGXFSZ, SIGXCPU, SIGVTALRM,
    ]
};

/// Starts a thread that, on any of [`CLEANED_SIGNALS`] (Ctrl-C, SIGTERM, SIGHUP, …), removes the
/// temporary files being written and then ends the process as the signal would have (for
/// the command line, which writes with [`output::write`]; a library embedding the crate decides
/// its own signal handling).
pub fn remove_temporaries_on_signals() -> Result<(), Error> {
    let mut signals = signal_hook::iterator::Signals::new(CLEANED_SIGNALS)
        .map_err(|e| Error::Gpu(format!("installing signal handlers: {e}")))?;
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            output::remove_temporaries_then(|| {
                let _ = signal_hook::low_level::emulate_default_handler(sig);
                std::process::exit(128 + sig);
            });
        }
    });
    Ok(())
}
