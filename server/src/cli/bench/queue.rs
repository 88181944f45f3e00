//! `dim bench queue`: queue overhead per job (claim, heartbeat, store) with the trivial
//! pipeline's echo body, for 1, 2, 4, … concurrent claimers on either backend.

use super::QueueBenchArgs;
use serde_json::Value;
use std::time::{Duration, Instant};
use worker::db::redacted;
use worker::queue::{JobKind, JobOutput};
use worker::time::now_millis;
use worker::trivial::TrivialPipeline;
use worker::{Database, Pipeline, Queue, QueueConfig, QueueError};

/// What one run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct QueueBenchReport {
    pub jobs: u64,
    pub elapsed: Duration,
    /// How long each successful claim took, over all claimers.
    pub claims: Vec<Duration>,
}

impl QueueBenchReport {
    /// Probe jobs per second.
    pub fn jobs_per_second(&self) -> f64 {
        self.jobs as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }

    /// The 99th percentile of the claim latencies (nearest rank).
    pub fn claim_p99(&self) -> Duration {
        let mut sorted = self.claims.clone();
        sorted.sort();
        let rank = (sorted.len() * 99).div_ceil(100);
        sorted.get(rank.saturating_sub(1)).copied().unwrap_or_default()
    }
}

const LEASE_MS: i64 = 30_000;

/// Claims, heartbeats, runs and completes jobs until none is left (the closing plan and
/// finish jobs included); returns the probe jobs done and each claim's latency.
async fn drain(queue: Queue, owner: String, spec: Value, sampling: Value) -> Result<(u64, Vec<Duration>), String> {
    let pipeline = TrivialPipeline;
    let mut probes = 0;
    let mut claims = Vec::new();
    let text = |e: QueueError| e.to_string();
    loop {
        let start = Instant::now();
        let Some(job) = queue.claim(&owner, LEASE_MS, now_millis()).await.map_err(text)? else { break };
        claims.push(start.elapsed());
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
            // The benchmark's material is never simulated; a simulation would read nothing.
            JobKind::Simulate => JobOutput::Simulation(pipeline.simulate(&job.payload, &[])?),
        };
        queue.complete(&job, output, now_millis()).await.map_err(text)?;
    }
    Ok((probes, claims))
}

/// Submits a new trivial material of `jobs` probes to `queue`, plans it, then times `claimers`
/// draining it. Claims are limited to that material, so a database holding other work (an
/// earlier run's) measures the same.
pub async fn bench_queue(queue: &Queue, jobs: u64, claimers: usize) -> Result<QueueBenchReport, String> {
    let pipeline = TrivialPipeline;
    // A new material per run: a run never finds an earlier run's finished material.
    let spec = serde_json::json!({ "bench": "queue", "run": format!("{}-{:x}", std::process::id(), now_millis()) });
    let sampling = pipeline
        .validate_sampling(&serde_json::json!({ "jobs": jobs, "stages": 1 }))
        .map_err(|errors| format!("invalid --jobs: {}", errors[0].message))?;
    let material = queue.submit(&spec, &sampling, now_millis()).await.map_err(|e| e.to_string())?.material;
    let queue = queue.only_material(&material.id);
    let planner = queue.claim("bench-planner", LEASE_MS, now_millis()).await.map_err(|e| e.to_string())?;
    let planner = planner.filter(|job| job.kind == JobKind::Plan).ok_or("the benchmark's material has no plan job")?;
    let probes = pipeline.plan(&spec, &sampling, 0, &[])?;
    queue.complete(&planner, JobOutput::Plan(probes), now_millis()).await.map_err(|e| e.to_string())?;
    let start = Instant::now();
    let tasks: Vec<_> = (0..claimers.max(1))
        .map(|i| tokio::spawn(drain(queue.clone(), format!("bench-{i}"), spec.clone(), sampling.clone())))
        .collect();
    let mut report = QueueBenchReport { jobs: 0, elapsed: Duration::ZERO, claims: Vec::new() };
    for task in tasks {
        let (probes, claims) = task.await.map_err(|e| e.to_string())??;
        report.jobs += probes;
        report.claims.extend(claims);
    }
    report.elapsed = start.elapsed();
    Ok(report)
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Runs `dim bench queue` on a scratch SQLite file (or `--db`) for each claimer count and
/// prints the medians over the repeats.
pub fn run(args: &QueueBenchArgs) -> Result<(), String> {
    if args.claimers.contains(&0) {
        return Err("--claimers: every count must be at least 1".into());
    }
    let scratch = std::env::temp_dir().join(format!("dim-bench-{}-{:x}.db", std::process::id(), now_millis()));
    let url = args.db.clone().unwrap_or_else(|| scratch.display().to_string());
    let result = crate::cli::runtime::block_on(async {
        let db = Database::open(&url).await.map_err(|e| format!("cannot open {}: {e}", redacted(&url)))?;
        let backend = db.backend().name();
        let queue = Queue::new(db, QueueConfig::default());
        let mut result = Ok(());
        for &claimers in &args.claimers {
            let mut rates = Vec::new();
            let mut p99s = Vec::new();
            for _ in 0..args.repeats {
                match bench_queue(&queue, args.jobs, claimers).await {
                    Ok(report) => {
                        rates.push(report.jobs_per_second());
                        p99s.push(report.claim_p99().as_secs_f64() * 1e3);
                    }
                    Err(error) => result = Err(error),
                }
            }
            if result.is_err() {
                break;
            }
            println!(
                "queue ({backend}): {} jobs, {claimers} claimers: {:.0} jobs/s, claim p99 {:.2} ms \
                 (medians of {} runs; claim + heartbeat + store)",
                args.jobs,
                median(rates),
                median(p99s),
                args.repeats
            );
        }
        queue.database().close().await;
        result
    })?;
    if args.db.is_none() {
        for suffix in ["", "-wal", "-shm"] {
            let _ = std::fs::remove_file(format!("{url}{suffix}"));
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p99_is_the_nearest_rank() {
        let claims = (1..=200).map(Duration::from_millis).collect();
        let report = QueueBenchReport { jobs: 200, elapsed: Duration::from_secs(2), claims };
        assert_eq!(report.claim_p99(), Duration::from_millis(198));
        assert_eq!(report.jobs_per_second(), 100.0);
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
    }
}
