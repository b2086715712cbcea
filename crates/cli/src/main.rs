//! `oaca`: wires the library layers to the command line. The flags are in [`args`], each
//! command in [`cmd`]; the work is in the libraries.

mod args;
mod cmd;
mod progress;
mod timing;

use args::{Cli, Command};
use clap::Parser;
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut out = Stdout(std::io::stdout().lock());
    let result = run(cli.command, &mut out);
    // Flushed whatever the verdict, so the lines before an error are all out.
    let result = result.and(out.flush().map_err(anyhow::Error::from));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The one rule for a reader that stops early (`| head`): the output ends, quietly,
        // as a success. What a command prints is in its files already, and a verdict
        // (`oaca verify`, a run that stopped) is decided before its lines are printed.
        Err(e) if is_closed_stdout(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", message(&e));
            ExitCode::FAILURE
        }
    }
}

/// Runs `command`, its output on `out`.
fn run(command: Command, out: &mut dyn Write) -> anyhow::Result<()> {
    match command {
        Command::Paper(args) => cmd::paper::run(&args, out),
        Command::Run(args) => cmd::run::run(&args, out),
        Command::Dynamics(args) => cmd::dynamics::run(&args, out),
        Command::Bench(command) => cmd::bench::run(command, out),
        Command::Axis(args) => cmd::axis::run(&args, out),
        Command::Verify(command) => cmd::verify::run(command, out),
        Command::Sweep(command) => cmd::sweep::run(command, out),
    }
}

/// Standard output, whose errors say they are stdout's.
struct Stdout(std::io::StdoutLock<'static>);

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.write(buf).map_err(StdoutError::wrap)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush().map_err(StdoutError::wrap)
    }
}

/// A failed write to standard output, told apart from a library's own I/O errors.
#[derive(Debug, thiserror::Error)]
#[error("writing stdout: {0}")]
struct StdoutError(std::io::Error);

impl StdoutError {
    /// `e`, of the same kind, marked as stdout's.
    fn wrap(e: std::io::Error) -> std::io::Error {
        std::io::Error::new(e.kind(), StdoutError(e))
    }
}

/// Whether `e` is a write to a stdout whose reader has gone.
fn is_closed_stdout(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause.downcast_ref::<std::io::Error>().is_some_and(|io| {
            io.kind() == std::io::ErrorKind::BrokenPipe
                && io.get_ref().is_some_and(|inner| inner.is::<StdoutError>())
        })
    })
}

/// `e` and its causes, outermost first, joined by ": ", each said once: a library error
/// that quotes its cause (`writing x: No space left`) is not followed by it again.
fn message(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain().map(|c| c.to_string()) {
        if text.is_empty() {
            text = cause;
        } else if !text.ends_with(&cause) {
            text = format!("{text}: {cause}");
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Error, ErrorKind};

    #[test]
    fn only_stdout_s_closed_pipe_is_quiet() {
        let stdout = anyhow::Error::from(StdoutError::wrap(ErrorKind::BrokenPipe.into()));
        assert!(is_closed_stdout(&stdout.context("printing")));
        // A library's pipe, or stdout's full disk, is an error.
        assert!(!is_closed_stdout(
            &Error::from(ErrorKind::BrokenPipe).into()
        ));
        let full = anyhow::Error::from(StdoutError::wrap(Error::other("disk full")));
        assert!(!is_closed_stdout(&full));
        assert_eq!(message(&full), "writing stdout: disk full");
    }

    #[test]
    fn a_cause_the_message_quotes_is_not_said_twice() {
        let e = anyhow::Error::from(Error::other("no such file")).context("cannot read x");
        assert_eq!(message(&e), "cannot read x: no such file");
        let quoted = anyhow::Error::from(Error::other("disk full")).context("writing x: disk full");
        assert_eq!(message(&quoted), "writing x: disk full");
    }
}
