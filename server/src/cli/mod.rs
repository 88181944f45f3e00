//! The `dim` commands: each module parses one command's arguments and runs it; [`run`]
//! dispatches. `serve` starts the [HTTP server](crate::http::server), `view` the material page
//! over a folder; the others work on files
//! and, for `characterize` and `worker`, on a queue database.

pub mod bench;
pub mod characterize;
pub mod compare;
pub mod input_files;
pub mod probe;
pub mod runtime;
pub mod serve;
pub mod signal;
pub mod simulate;
pub mod validate;
pub mod view;
pub mod worker;

use clap::Subcommand;

/// The `dim` commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one uniaxial probe of a material: in-plane on its periodic cell, or bending on a finite patch.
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
    /// Serve the material page over a `dim characterize` output folder (read only).
    View(view::ViewArgs),
    /// Run a worker process on a shared queue database.
    Worker(worker::WorkerArgs),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
}

/// Runs `command`; the error is the message `dim` prints before exiting with failure.
pub fn run(command: Command) -> Result<(), String> {
    match command {
        Command::Probe(args) => probe::run(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Characterize(args) => characterize::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Serve(args) => serve::run(args),
        Command::View(args) => view::run(args),
        Command::Worker(args) => worker::run(args),
        Command::Bench(command) => bench::run(command),
    }
}
