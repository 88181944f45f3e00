//! The `dim` command line: parses arguments and dispatches to [`server::cli`].

use clap::Parser;
use std::io::IsTerminal;
use std::process::ExitCode;
use tracing_subscriber::EnvFilter;

#[derive(Debug, Parser)]
#[command(name = "dim", about = "Characterize discrete interlocking materials")]
struct Cli {
    #[command(subcommand)]
    command: server::cli::Command,
}

fn main() -> ExitCode {
    // `RUST_LOG` chooses what is logged (default: info, and sqlx's own lines only from warnings
    // up: its notices and pings of dropped connections would bury an outage's one line);
    // colours only on a terminal.
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info,sqlx=warn"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr)
        .init();
    match server::cli::run(Cli::parse().command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("dim: {message}");
            ExitCode::FAILURE
        }
    }
}
