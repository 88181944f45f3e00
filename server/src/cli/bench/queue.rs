//! `dim bench queue`: queue overhead per job (claim, heartbeat, store) with the trivial
//! pipeline's echo body.

use super::QueueBenchArgs;
use serde_json::Value;
use std::time::{Duration, Instant};
use worker::queue::{JobKind, JobOutput};
use worker::time::now_millis;
use worker::trivial::TrivialPipeline;
use worker::{Database, Pipeline, Queue, QueueConfig, QueueError};

/// What one run measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QueueBenchReport {
    pub jobs: u64,
    pub elapsed: Duration,
}

impl QueueBenchReport {
    /// Probe jobs per second.
    pub fn jobs_per_second(&self) -> f64 {
        self.jobs as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

const LEASE_MS: i64 = 30_000;

/// Claims, heartbeats, runs and completes jobs until none is left (the closing plan and
/// finish jobs included); returns the probe jobs done.
async fn drain(queue: Queue, owner: String, spec: Value, sampling: Value) -> Result<u64, String> {
    let pipeline = TrivialPipeline;
    let mut probes = 0;
    let text = |e: QueueError| e.to_string();
    while let Some(job) = queue.claim(&owner, LEASE_MS, now_millis()).await.map_err(text)? {
        queue.heartbeat(&job, LEASE_MS, now_millis()).await.map_err(text)?;
        let output = match job.kind {
            JobKind::Probe => {
                probes += 1;
                JobOutput::Probe(pipeline.run(&spec, &job.payload)?)
            }
            JobKind::Plan => JobOutput::Plan(pipeline.plan(&spec, &sampling, job.stage, &[])?),
            JobKind::Finish => {
                let outcomes = queue.outcomes(&job.material_id, None).await.map_err(text)?;
                JobOutput::Finish(pipeline.finish(&spec, &sampling, &outcomes)?)
            }
        };
        queue.complete(&job, output, now_millis()).await.map_err(text)?;
    }
    Ok(probes)
}

/// Submits one trivial material of `jobs` probes to `queue`, plans it, then times `threads`
/// claimers draining it.
pub async fn bench_queue(queue: &Queue, jobs: u64, threads: usize) -> Result<QueueBenchReport, String> {
    let pipeline = TrivialPipeline;
    let spec = serde_json::json!({ "bench": "queue" });
    let sampling = pipeline
        .validate_sampling(&serde_json::json!({ "jobs": jobs, "stages": 1 }))
        .map_err(|errors| format!("invalid --jobs: {}", errors[0].message))?;
    let material = queue.submit(&spec, &sampling, now_millis()).await.map_err(|e| e.to_string())?.material;
    let planner = queue.claim("bench-planner", LEASE_MS, now_millis()).await.map_err(|e| e.to_string())?;
    let planner = planner
        .filter(|job| job.kind == JobKind::Plan && job.material_id == material.id)
        .ok_or("the benchmark needs a fresh database")?;
    let probes = pipeline.plan(&spec, &sampling, 0, &[])?;
    queue.complete(&planner, JobOutput::Plan(probes), now_millis()).await.map_err(|e| e.to_string())?;
    let start = Instant::now();
    let claimers: Vec<_> = (0..threads.max(1))
        .map(|i| tokio::spawn(drain(queue.clone(), format!("bench-{i}"), spec.clone(), sampling.clone())))
        .collect();
    let mut done = 0;
    for claimer in claimers {
        done += claimer.await.map_err(|e| e.to_string())??;
    }
    Ok(QueueBenchReport { jobs: done, elapsed: start.elapsed() })
}

/// Runs `dim bench queue` on a scratch SQLite file (or `--db`) and prints its figures.
pub fn run(args: &QueueBenchArgs) -> Result<(), String> {
    let scratch = std::env::temp_dir().join(format!("dim-bench-{}-{:x}.db", std::process::id(), now_millis()));
    let path = args.db.clone().unwrap_or_else(|| scratch.display().to_string());
    let report = crate::cli::runtime::block_on(async {
        let db = Database::open(&path).await.map_err(|e| format!("cannot open {path}: {e}"))?;
        let queue = Queue::new(db, QueueConfig::default());
        let report = bench_queue(&queue, args.jobs, args.threads).await;
        queue.database().close().await;
        report
    })?;
    if args.db.is_none() {
        for suffix in ["", "-wal", "-shm"] {
            let _ = std::fs::remove_file(format!("{path}{suffix}"));
        }
    }
    let report = report?;
    println!(
        "queue: {} jobs in {:.3} s with {} claimers: {:.0} jobs/s (claim + heartbeat + store, SQLite WAL)",
        report.jobs,
        report.elapsed.as_secs_f64(),
        args.threads,
        report.jobs_per_second()
    );
    Ok(())
}
