//! The `dim` command line: parses arguments and dispatches to the command modules.

use clap::{Parser, Subcommand};
use server::{bench, characterize, compare, probe, serve, simulate, validate, worker_command};
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(name = "dim", about = "Characterize discrete interlocking materials")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one uniaxial in-plane probe of a material's periodic cell.
    Probe(probe::ProbeArgs),
    /// Report every problem of a material specification.
    Validate(validate::ValidateArgs),
    /// Characterize a material: every probe on a local pool, then boundaries, limits, plots.
    Characterize(characterize::CharacterizeArgs),
    /// Run a macro-scale shell scenario (JSON) and write the deformed sheet.
    Simulate(simulate::SimulateArgs),
    /// Solve one point-loaded disk patch at both scales and compare (paper Fig. 9).
    Compare(compare::CompareArgs),
    /// Serve the HTTP API (and run a worker pool unless --workers 0).
    Serve(serve::ServeArgs),
    /// Run a worker process on a shared queue database.
    Worker(worker_command::WorkerArgs),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
}

fn main() -> ExitCode {
    tracing_subscriber::fmt().with_writer(std::io::stderr).init();
    let result = match Cli::parse().command {
        Command::Probe(args) => probe::run(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Characterize(args) => characterize::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Compare(args) => compare::run(&args),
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
