//! The `dim` command line.

use clap::{Parser, Subcommand};

mod simulate;

/// Discrete interlocking materials: characterization and macro-scale simulation.
#[derive(Parser, Debug)]
#[command(name = "dim", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a macro-scale shell scenario (JSON) and write the deformed sheet.
    Simulate(simulate::SimulateArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Simulate(args) => simulate::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("dim: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}
