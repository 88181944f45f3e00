//! The `dim` command line: parses arguments and dispatches to [`server::cli`].

use clap::Parser;
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(name = "dim", about = "Characterize discrete interlocking materials")]
struct Cli {
    #[command(subcommand)]
    command: server::cli::Command,
}

fn main() -> ExitCode {
    tracing_subscriber::fmt().with_writer(std::io::stderr).init();
    match server::cli::run(Cli::parse().command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("dim: {message}");
            ExitCode::FAILURE
        }
    }
}
