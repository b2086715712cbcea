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
    let result = run(cli.command, &mut out).and_then(|()| Ok(out.flush()?));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stops early (`| head`) ends the output, quietly: what a command
        // prints after its work is in its files already.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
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

/// Standard output, whose errors say where they happened.
struct Stdout(std::io::StdoutLock<'static>);

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.write(buf).map_err(stdout_error)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush().map_err(stdout_error)
    }
}

/// `e`, of the same kind, saying it is stdout's.
fn stdout_error(e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("writing stdout: {e}"))
}

/// Whether `e` is a write to a closed pipe.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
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
