//! `dim characterize`: a full characterization on a local worker pool, through the same
//! queue as the server: an embedded SQLite file in the output folder, or (`--db`) a shared
//! queue whose remote `dim worker`s serve the probes too. Interrupted and rerun with the same
//! queue, it continues: finished probes are kept in the queue. The local pool claims only this
//! material's jobs, whatever else the queue holds.

use crate::cli::input_files::read_material_json;
use crate::pipeline_choice::default_pipeline;
use clap::Args;
use serde_json::json;
use solver::sampling::Space;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use worker::db::redacted;
use worker::outage::retry_pause;
use worker::queue::{MaterialState, MaterialStatus};
use worker::time::now_millis;
use worker::{Database, PoolConfig, Queue, QueueConfig, WorkerPool};

#[derive(Args, Debug)]
pub struct CharacterizeArgs {
    /// Material specification (JSON).
    pub material: PathBuf,
    /// Output folder (holds `queue.db`, the boundary meshes, limits and plots).
    #[arg(long)]
    pub out: PathBuf,
    /// Directions θ in [0, π).
    #[arg(long, default_value_t = 12)]
    pub directions: usize,
    /// Principal levels between the uniaxial limits.
    #[arg(long, default_value_t = 3)]
    pub levels: usize,
    /// Strain spaces to sample.
    #[arg(long, value_delimiter = ',', default_value = "stretch,bend")]
    pub spaces: Vec<String>,
    /// Solver threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Queue database (default: `queue.db` in the output folder): a SQLite file or
    /// postgres://user:password@host:port/db URL, which `dim worker`s elsewhere may serve too.
    #[arg(long)]
    pub db: Option<String>,
}

pub fn run(args: &CharacterizeArgs) -> Result<(), String> {
    let spaces: Vec<Space> = args
        .spaces
        .iter()
        .map(|s| serde_json::from_value(json!(s)).map_err(|_| format!("--spaces: unknown space '{s}' (stretch, bend)")))
        .collect::<Result<_, _>>()?;
    let pipeline = default_pipeline();
    let spec = pipeline.validate(&read_material_json(&args.material)?).map_err(|errors| {
        let lines: Vec<String> = errors.iter().map(|e| format!("  {}: {}", e.field, e.message)).collect();
        format!("{}: invalid material:\n{}", args.material.display(), lines.join("\n"))
    })?;
    let sampling = pipeline
        .validate_sampling(&json!({ "directions": args.directions, "levels": args.levels, "spaces": spaces }))
        .map_err(|errors| {
            errors.iter().map(|e| format!("{}: {}", e.field, e.message)).collect::<Vec<_>>().join("; ")
        })?;
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let db_url = args.db.clone().unwrap_or_else(|| args.out.join("queue.db").display().to_string());
    let threads = args.threads.unwrap_or_else(crate::cli::runtime::cores).max(1);
    crate::cli::runtime::block_on(async {
        let db = Database::open(&db_url).await.map_err(|e| format!("{}: {e}", redacted(&db_url)))?;
        let queue = Queue::new(db, QueueConfig::default());
        let submitted = queue.submit(&spec, &sampling, now_millis()).await.map_err(|e| e.to_string())?;
        let id = submitted.material.id.clone();
        let state = if submitted.material.status.is_terminal() {
            println!(
                "{}: already {} in {}",
                args.material.display(),
                submitted.material.status.as_str(),
                redacted(&db_url)
            );
            submitted.material.status
        } else {
            // Only this material's jobs: the queue may hold other materials' work (another
            // material characterized into the same folder, or a server using the queue).
            let pool = WorkerPool::start(queue.only_material(&id), pipeline, PoolConfig::new(threads));
            let state = watch(&queue, &id).await;
            pool.shutdown().await;
            state?
        };
        let result = match state {
            MaterialState::Done => export(&queue, &id, &args.out).await,
            other => {
                let status = queue.material(&id).await.map_err(|e| e.to_string())?;
                let reason = status.and_then(|s| s.error).unwrap_or_else(|| "no reason recorded".into());
                Err(format!("characterization {}: {reason}", other.as_str()))
            }
        };
        queue.database().close().await;
        result
    })?
}

/// Prints progress until the material reaches a terminal state: a redrawn bar on a
/// terminal, a line every few seconds otherwise.
async fn watch(queue: &Queue, id: &str) -> Result<MaterialState, String> {
    let terminal = std::io::stderr().is_terminal();
    let start = Instant::now();
    let mut last_line = Instant::now() - Duration::from_secs(60);
    loop {
        let status = material_patiently(queue, id).await?.ok_or("the material vanished from the queue")?;
        let p = status.progress;
        let finished = p.done + p.failed;
        if terminal {
            let width = 30;
            let filled = (width as u64 * finished).checked_div(p.total).unwrap_or(0) as usize;
            eprint!(
                "\r[{}{}] {finished}/{} probes, {} running, {} failed, stage {}, {:.0} s ",
                "#".repeat(filled),
                " ".repeat(width - filled),
                p.total,
                p.running,
                p.failed,
                status.stage,
                start.elapsed().as_secs_f64()
            );
            let _ = std::io::stderr().flush();
        } else if last_line.elapsed() >= Duration::from_secs(5) || status.status.is_terminal() {
            eprintln!(
                "progress: {finished}/{} probes done ({} failed, {} running), stage {}, {:.0} s",
                p.total,
                p.failed,
                p.running,
                status.stage,
                start.elapsed().as_secs_f64()
            );
            last_line = Instant::now();
        }
        if status.status.is_terminal() {
            if terminal {
                eprintln!();
            }
            for failure in &status.probe_errors {
                eprintln!("failed probe {}: {}", failure.job, failure.error);
            }
            return Ok(status.status);
        }
        tokio::time::sleep(Duration::from_millis(250)).await;
    }
}

/// How long the progress display waits out a queue database that is out of reach (a
/// PostgreSQL server restarting, the network gone) before giving up; the pool's workers keep
/// their own retries meanwhile.
const OUTAGE_LIMIT: Duration = Duration::from_secs(300);

/// The status of material `id`, asked again with backoff while the database is out of reach
/// (logged when the outage starts and when it ends), for at most [`OUTAGE_LIMIT`].
async fn material_patiently(queue: &Queue, id: &str) -> Result<Option<MaterialStatus>, String> {
    let mut outage: Option<(Instant, u32)> = None;
    loop {
        match queue.material(id).await {
            Err(error) if error.is_busy() => {
                let (since, failures) = outage.get_or_insert_with(|| {
                    tracing::warn!("lost the queue database while reading progress ({error}); retrying with backoff");
                    (Instant::now(), 0)
                });
                if since.elapsed() >= OUTAGE_LIMIT {
                    return Err(format!(
                        "the queue database stayed out of reach for {} s ({error}); rerun to continue, finished \
                         probes are kept",
                        OUTAGE_LIMIT.as_secs()
                    ));
                }
                *failures += 1;
                tokio::time::sleep(retry_pause(Duration::from_millis(250), *failures)).await;
            }
            answered => {
                if let Some((since, _)) = outage {
                    tracing::info!(
                        "the queue database is reachable again after {:.1} s",
                        since.elapsed().as_secs_f64()
                    );
                }
                return answered.map_err(|e| e.to_string());
            }
        }
    }
}

/// Writes every stored artifact of material `id` into `out`, and removes the boundary files
/// an earlier run over other spaces left there (so that `dim simulate` and `dim compare` never
/// pick up a boundary from another run).
async fn export(queue: &Queue, id: &str, out: &Path) -> Result<(), String> {
    let names = queue.artifact_names(id).await.map_err(|e| e.to_string())?;
    for name in &names {
        let artifact =
            queue.artifact(id, name).await.map_err(|e| e.to_string())?.ok_or(format!("artifact {name} vanished"))?;
        let path = out.join(name);
        std::fs::write(&path, &artifact.body).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    let entries = std::fs::read_dir(out).map_err(|e| format!("{}: {e}", out.display()))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let space_file = ["stretch", "bend"].iter().any(|space| name.starts_with(space));
        if space_file && !names.contains(&name) {
            std::fs::remove_file(entry.path()).map_err(|e| format!("{}: {e}", entry.path().display()))?;
            println!("removed {} (from an earlier run over other spaces)", entry.path().display());
        }
    }
    Ok(())
}
