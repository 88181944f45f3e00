//! The `dim` command line: parses arguments and dispatches to the command modules.

use clap::{Parser, Subcommand};
use server::{bench, serve, worker_command};
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(name = "dim", about = "Characterize discrete interlocking materials")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Serve the HTTP API (and run a worker pool unless --workers 0).
    Serve(serve::ServeArgs),
    /// Run a worker process on a shared queue database.
    Worker(worker_command::WorkerArgs),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .init();
    let result = match Cli::parse().command {
        Command::Serve(args) => serve::run(args),
        Command::Worker(args) => worker_command::run(args),
        Command::Bench(command) => bench::run(command),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("dim: {message}");
            ExitCode::FAILURE
        }
    }
}
