//! `dim bench queue | native | shell`: the benchmarks' arguments and dispatch.

mod native;
mod queue;
mod shell;

/// `dim bench …`.
#[derive(Debug, clap::Subcommand)]
pub enum BenchCommand {
    /// Jobs per second and p99 claim latency through claim + heartbeat + store, for 1, 2 and 4
    /// claimers, on a fresh SQLite file or a given database.
    Queue(QueueBenchArgs),
    /// Native-scale solver: contact evaluation, a stretch and a bending probe, a 61-element patch.
    Native(NativeBenchArgs),
    /// Macro-scale shell: the 217-node disk and a large sheet to static equilibrium.
    Shell(ShellBenchArgs),
}

/// Arguments of `dim bench shell`.
#[derive(Debug, clap::Args)]
pub struct ShellBenchArgs {
    /// Repeats of the 217-node disk (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub repeats: u64,
    /// Nodes along each side of the square sheet (100: 10,000 nodes).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(2..=500))]
    pub side: u64,
    /// How the sheet's strain points are measured against the limits: `spline`
    /// (the C² spline of the mesh distance) or `mesh` (the paper's mesh
    /// distance, minutes at 10,000 nodes). The disk runs with both.
    #[arg(long, default_value = "spline", value_parser = ["spline", "mesh"])]
    pub sheet_limits: String,
}

/// Arguments of `dim bench native`.
#[derive(Debug, clap::Args)]
pub struct NativeBenchArgs {
    /// Material to benchmark.
    #[arg(long, default_value = "examples/square-4in1.json")]
    pub material: std::path::PathBuf,
    /// Repeats of each timing (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub repeats: u64,
}

/// Arguments of `dim bench queue`.
#[derive(Debug, clap::Args)]
pub struct QueueBenchArgs {
    /// Probe jobs to push through per run.
    #[arg(long, default_value_t = 5_000)]
    pub jobs: u64,
    /// Concurrent claimers, one run each (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "1,2,4")]
    pub claimers: Vec<usize>,
    /// Runs per claimer count (the medians are reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub repeats: u64,
    /// Queue database: a SQLite file or postgres:// URL (default: a new SQLite file in the
    /// temporary directory, removed after). Each run adds a material of its own.
    #[arg(long)]
    pub db: Option<String>,
}

/// Runs a benchmark command and prints its figures.
pub fn run(command: BenchCommand) -> Result<(), String> {
    match command {
        BenchCommand::Queue(args) => queue::run(&args),
        BenchCommand::Native(args) => native::run(&args.material, args.repeats as usize),
        BenchCommand::Shell(args) => shell::run(args.repeats as usize, args.side as usize, args.sheet_limits == "mesh"),
    }
}
