//! The `roverdyn` binary: [`roverdyn_cli::invoke_streaming`] with the process's arguments
//! (progress bars allowed on a terminal; a sweep's rows streamed to stdout), then print. On
//! SIGINT, SIGTERM or SIGHUP the temporary output files are removed before the process ends as
//! the signal would end it.

use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    remove_temporaries_on_signals();
    roverdyn_cli::enable_progress_bar();
    let outcome = roverdyn_cli::invoke_streaming(std::env::args_os(), &mut std::io::stdout());
    // Nothing to do if stderr itself is gone.
    let _ = std::io::stderr()
        .lock()
        .write_all(outcome.stderr.as_bytes());
    let mut out = std::io::stdout().lock();
    match out
        .write_all(outcome.stdout.as_bytes())
        .and_then(|()| out.flush())
    {
        Ok(()) => ExitCode::from(outcome.code),
        // A reader that went away (`roverdyn simulate … | head -1`) ends the run quietly.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::from(outcome.code),
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "error: cannot write to stdout: {e}");
            ExitCode::from(2)
        }
    }
}

/// A thread that waits for SIGINT, SIGTERM or SIGHUP, removes the run's temporary files
/// (`roverdyn_cli::remove_temporaries`) and ends the process by the signal's default action
/// (so a shell sees it killed by the signal, as without the handler).
#[cfg(unix)]
fn remove_temporaries_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    // Without the handler a signal still ends the run, only leaving its temporaries.
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            roverdyn_cli::remove_temporaries();
            let _ = signal_hook::low_level::emulate_default_handler(signal);
            // A signal the table does not know (none of the three): the shells' convention.
            std::process::exit(128 + signal);
        }
    });
}

#[cfg(not(unix))]
fn remove_temporaries_on_signals() {}
