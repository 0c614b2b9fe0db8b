//! The `roverdyn` binary: [`roverdyn_cli::invoke`] with the process's arguments (progress bars
//! allowed on a terminal), then print.

use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    roverdyn_cli::enable_progress_bar();
    let outcome = roverdyn_cli::invoke(std::env::args_os());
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
