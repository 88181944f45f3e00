//! The worker pool: N slots in one process, each claiming a job (a material's plan, probe or
//! finish job, or a shell simulation's simulate job), running it through the [`Pipeline`] on
//! a blocking thread while renewing its lease every lease/3, and storing the outcome. A slot that finds nothing waits for
//! announced work ([`WorkSignal`], PostgreSQL) or its next poll. While the database is out of
//! reach (a restarting server, a lost network) every database step is retried with backoff,
//! and the outage is logged once ([`Outage`]).

use crate::error::QueueError;
use crate::outage::{retry_pause, Outage};
use crate::pipeline::{Artifact, Pipeline, ProbeOutcome};
use crate::queue::{ClaimedJob, JobKind, JobOutput, Queue};
use crate::time::now_millis;
use crate::work_signal::WorkSignal;
use serde_json::Value;
use std::collections::HashMap;
use std::future::Future;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::watch;
use tokio::task::JoinHandle;
use tokio::time::Instant;

/// How a pool runs.
#[derive(Debug, Clone)]
pub struct PoolConfig {
    /// Jobs run at once (one blocking thread each).
    pub threads: usize,
    /// Lease length; renewed every third of it.
    pub lease: Duration,
    /// Pause after finding no job, when new work is not announced (SQLite, or PostgreSQL while
    /// the pool's listener has no connection).
    pub poll_interval: Duration,
    /// Longest pause after finding no job while new work is announced (PostgreSQL): a slow poll
    /// that finds what nobody announces, jobs whose retry delay passed and expired leases.
    pub listening_poll_interval: Duration,
    /// On shutdown, how long running jobs may still finish before their leases are released.
    pub shutdown_grace: Duration,
    /// Prefix of the lease owner names, unique per process (host and process id by default).
    pub name: String,
}

impl PoolConfig {
    /// `threads` slots, 30 s leases, 100 ms polling (5 s while work is announced), 30 s
    /// shutdown grace.
    pub fn new(threads: usize) -> Self {
        let host = std::env::var("HOSTNAME").unwrap_or_else(|_| "worker".into());
        Self {
            threads,
            lease: Duration::from_secs(30),
            poll_interval: Duration::from_millis(100),
            listening_poll_interval: Duration::from_secs(5),
            shutdown_grace: Duration::from_secs(30),
            name: format!("{host}-{}-{:x}", std::process::id(), now_millis()),
        }
    }
}

/// What a pool did, summed over its slots.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PoolReport {
    /// Jobs completed successfully.
    pub completed: u64,
    /// Failed attempts recorded (retried or final).
    pub failed: u64,
    /// Leases given back at shutdown.
    pub released: u64,
    /// Jobs whose lease was lost (reclaimed elsewhere or cancelled); their work was dropped.
    pub lost: u64,
}

impl PoolReport {
    fn add(&mut self, other: PoolReport) {
        self.completed += other.completed;
        self.failed += other.failed;
        self.released += other.released;
        self.lost += other.lost;
    }
}

struct Context {
    queue: Queue,
    pipeline: Arc<dyn Pipeline>,
    config: PoolConfig,
    inputs: Mutex<HashMap<String, Arc<(Value, Value)>>>,
    /// Shared with the listener: one log line per outage for the whole pool.
    outage: Arc<Outage>,
}

/// Specs kept in memory per pool before the cache is emptied.
const INPUT_CACHE_SIZE: usize = 256;

/// A running pool; stop it with [`WorkerPool::shutdown`].
pub struct WorkerPool {
    stop: watch::Sender<bool>,
    slots: Vec<JoinHandle<PoolReport>>,
    /// The task listening for announced work (PostgreSQL).
    listener: Option<JoinHandle<()>>,
}

impl WorkerPool {
    /// Starts `config.threads` slots on the current Tokio runtime.
    pub fn start(queue: Queue, pipeline: Arc<dyn Pipeline>, config: PoolConfig) -> Self {
        let (stop, stopped) = watch::channel(false);
        let threads = config.threads;
        let outage = Arc::new(Outage::default());
        let (signal, listener) =
            WorkSignal::start(queue.database(), config.poll_interval, stopped.clone(), outage.clone());
        let context = Arc::new(Context { queue, pipeline, config, inputs: Mutex::new(HashMap::new()), outage });
        let slots = (0..threads)
            .map(|index| tokio::spawn(run_slot(context.clone(), index, stopped.clone(), signal.clone())))
            .collect();
        Self { stop, slots, listener }
    }

    /// Stops claiming, lets running jobs finish within the grace period (releasing the
    /// leases of those that do not), and returns what the pool did.
    pub async fn shutdown(self) -> PoolReport {
        let _ = self.stop.send(true);
        let mut report = PoolReport::default();
        for slot in self.slots {
            match slot.await {
                Ok(slot_report) => report.add(slot_report),
                Err(error) => tracing::error!("worker slot panicked: {error}"),
            }
        }
        if let Some(listener) = self.listener {
            if let Err(error) = listener.await {
                tracing::error!("the work listener panicked: {error}");
            }
        }
        report
    }
}

async fn idle(stopped: &mut watch::Receiver<bool>, pause: Duration) {
    tokio::select! {
        _ = tokio::time::sleep(pause) => {}
        _ = stopped.changed() => {}
    }
}

/// Waits after a claim found nothing: until work is announced, the pool stops, or the next poll.
async fn wait_for_work(context: &Context, stopped: &mut watch::Receiver<bool>, signal: &mut WorkSignal) {
    let config = &context.config;
    let pause = if signal.is_listening() { config.listening_poll_interval } else { config.poll_interval };
    tokio::select! {
        _ = idle(stopped, pause) => {}
        _ = signal.changed() => {}
    }
}

/// Claims a job, in the slot's order of preference: odd slots prefer simulations so that one
/// stays free for them during a long characterization.
async fn claim_next(
    context: &Context,
    owner: &str,
    lease_ms: i64,
    index: usize,
) -> Result<Option<ClaimedJob>, QueueError> {
    if index % 2 == 1 {
        context.queue.claim_preferring_simulations(owner, lease_ms, now_millis()).await
    } else {
        context.queue.claim(owner, lease_ms, now_millis()).await
    }
}

/// Runs the database step `attempt` until it succeeds, fails for another reason than the
/// database being out of reach ([`QueueError::is_busy`]), or the pool stops; pauses with
/// backoff (from the poll interval) between attempts. `what` names the step in the outage's
/// log line. Each step is one statement or transaction, so a retry does it once: a job's
/// result is stored after an outage instead of being recomputed once its lease expires.
async fn patiently<T, F>(
    context: &Context,
    what: &str,
    stopped: &mut watch::Receiver<bool>,
    mut attempt: impl FnMut() -> F,
) -> Result<T, QueueError>
where
    F: Future<Output = Result<T, QueueError>>,
{
    let mut failures = 0;
    loop {
        match attempt().await {
            Err(error) if error.is_busy() => {
                context.outage.failed(what, &error);
                if *stopped.borrow() {
                    return Err(error);
                }
                failures += 1;
                idle(stopped, retry_pause(context.config.poll_interval, failures)).await;
            }
            answered => {
                context.outage.reached();
                return answered;
            }
        }
    }
}

async fn run_slot(
    context: Arc<Context>,
    index: usize,
    mut stopped: watch::Receiver<bool>,
    mut signal: WorkSignal,
) -> PoolReport {
    let owner = format!("{}#{index}", context.config.name);
    let lease_ms = i64::try_from(context.config.lease.as_millis()).unwrap_or(i64::MAX);
    let mut report = PoolReport::default();
    let mut failed_claims = 0;
    while !*stopped.borrow() {
        // A job whose workers all died holds up its stage: fail it before claiming more work.
        match context.queue.fail_exhausted_leases(now_millis()).await {
            Ok(_) => {}
            Err(error) if error.is_busy() => context.outage.failed("failing abandoned jobs", &error),
            Err(error) => tracing::warn!("could not fail exhausted leases: {error}"),
        }
        signal.mark_seen();
        let claimed = claim_next(&context, &owner, lease_ms, index).await;
        if claimed.is_ok() {
            failed_claims = 0;
            context.outage.reached();
        }
        match claimed {
            Ok(Some(job)) => report.add(run_job(&context, job, &mut stopped).await),
            Ok(None) => wait_for_work(&context, &mut stopped, &mut signal).await,
            Err(error) => {
                failed_claims += 1;
                let pause = retry_pause(context.config.poll_interval, failed_claims);
                if error.is_busy() {
                    context.outage.failed("claiming work", &error);
                } else {
                    tracing::warn!("claim failed ({failed_claims} in a row; retrying in {pause:?}): {error}");
                }
                idle(&mut stopped, pause).await;
            }
        }
    }
    report
}

impl Context {
    async fn inputs(&self, material_id: &str) -> Result<Option<Arc<(Value, Value)>>, QueueError> {
        if let Some(found) = self.inputs.lock().map_err(|_| poisoned())?.get(material_id) {
            return Ok(Some(found.clone()));
        }
        let Some(inputs) = self.queue.inputs(material_id).await? else {
            return Ok(None);
        };
        let inputs = Arc::new(inputs);
        let mut cache = self.inputs.lock().map_err(|_| poisoned())?;
        if cache.len() >= INPUT_CACHE_SIZE {
            cache.clear();
        }
        cache.insert(material_id.to_owned(), inputs.clone());
        Ok(Some(inputs))
    }
}

fn poisoned() -> QueueError {
    QueueError::Corrupt("the worker's spec cache was poisoned by a panic".into())
}

/// What a job's pipeline step reads besides its payload, loaded while still async.
struct Inputs {
    /// The material's spec and sampling.
    material: Arc<(Value, Value)>,
    /// Earlier probes' outcomes (plan and finish jobs).
    outcomes: Vec<ProbeOutcome>,
    /// The material's stored artifacts a simulation reads (simulate jobs).
    artifacts: Vec<Artifact>,
}

/// Runs the pipeline step a job asks for (on a blocking thread).
fn execute(pipeline: &dyn Pipeline, job: &ClaimedJob, inputs: &Inputs) -> Result<JobOutput, String> {
    let (spec, sampling) = inputs.material.as_ref();
    match job.kind {
        JobKind::Plan => pipeline.plan(spec, sampling, job.stage, &inputs.outcomes).map(JobOutput::Plan),
        JobKind::Probe => pipeline.run(spec, &job.payload).map(JobOutput::Probe),
        JobKind::Finish => pipeline.finish(spec, sampling, &inputs.outcomes).map(JobOutput::Finish),
        JobKind::Simulate => pipeline.simulate(&job.payload, &inputs.artifacts).map(JobOutput::Simulation),
    }
}

/// Everything a blocking thread needs, loaded while still async (waiting out an outage).
async fn prepare(context: &Context, job: &ClaimedJob, stopped: &mut watch::Receiver<bool>) -> Result<Inputs, String> {
    let what = format!("loading the inputs of job {}", job.id);
    let material = patiently(context, &what, stopped, || context.inputs(&job.material_id))
        .await
        .map_err(|e| e.to_string())?
        .ok_or_else(|| format!("material {} is not in the database", job.material_id))?;
    let mut inputs = Inputs { material, outcomes: Vec::new(), artifacts: Vec::new() };
    let before_stage = match job.kind {
        JobKind::Plan => Some(job.stage),
        JobKind::Finish => None,
        JobKind::Probe => return Ok(inputs),
        JobKind::Simulate => {
            for &name in context.pipeline.simulation_inputs() {
                let stored = patiently(context, &what, stopped, || context.queue.artifact(&job.material_id, name))
                    .await
                    .map_err(|e| e.to_string())?
                    .ok_or_else(|| format!("material {} has no {name}", job.material_id))?;
                let (content_type, body) = (stored.content_type, stored.body);
                inputs.artifacts.push(Artifact { name: name.to_owned(), content_type, body });
            }
            return Ok(inputs);
        }
    };
    inputs.outcomes = patiently(context, &what, stopped, || context.queue.outcomes(&job.material_id, before_stage))
        .await
        .map_err(|e| e.to_string())?;
    Ok(inputs)
}

fn is_lost(error: &QueueError) -> bool {
    matches!(error, QueueError::LeaseLost { .. })
}

/// How supervised work ended: its result, or a report of a lost or released lease.
enum Supervised {
    Finished(Result<JobOutput, String>),
    Ended(PoolReport),
}

/// Runs `work` on a blocking thread while renewing the lease of `job` every lease/3; on
/// shutdown the work may finish within the grace period, else the lease is given back.
async fn supervise(
    context: &Context,
    job: &ClaimedJob,
    work: impl FnOnce() -> Result<JobOutput, String> + Send + 'static,
    stopped: &mut watch::Receiver<bool>,
) -> Supervised {
    let lease_ms = i64::try_from(context.config.lease.as_millis()).unwrap_or(i64::MAX);
    let mut work = tokio::task::spawn_blocking(work);
    let mut beat = tokio::time::interval(context.config.lease / 3);
    beat.tick().await;
    let mut deadline: Option<Instant> = None;
    loop {
        tokio::select! {
            joined = &mut work => {
                return Supervised::Finished(joined.unwrap_or_else(|panic| Err(format!("the job panicked: {panic}"))));
            }
            _ = beat.tick() => match context.queue.heartbeat(job, lease_ms, now_millis()).await {
                Ok(_) => context.outage.reached(),
                Err(error) if is_lost(&error) => {
                    tracing::warn!("lost the lease of job {} (reclaimed elsewhere or cancelled); its result will be dropped", job.id);
                    // The result can no longer be stored, but the blocking thread keeps its core
                    // busy: hold the slot until it ends (or the pool stops), so that no more than
                    // `threads` solves ever run at once.
                    tokio::select! {
                        _ = &mut work => {}
                        _ = stopped.changed() => {}
                    }
                    return Supervised::Ended(PoolReport { lost: 1, ..Default::default() });
                }
                // The next beat tries again; a lease outlives a server's restart.
                Err(error) if error.is_busy() => {
                    context.outage.failed(&format!("renewing the lease of job {}", job.id), &error);
                }
                Err(error) => tracing::warn!("heartbeat of job {} failed: {error}", job.id),
            },
            _ = stopped.changed(), if deadline.is_none() => {
                deadline = Some(Instant::now() + context.config.shutdown_grace);
            }
            _ = tokio::time::sleep_until(deadline.unwrap_or_else(Instant::now)), if deadline.is_some() => {
                return Supervised::Ended(match context.queue.release(job).await {
                    Ok(()) => PoolReport { released: 1, ..Default::default() },
                    Err(error) => {
                        tracing::warn!("could not release job {}: {error}", job.id);
                        PoolReport { lost: 1, ..Default::default() }
                    }
                });
            }
        }
    }
}

/// The pool's report for storing an outcome (`failed` says which way it went).
fn stored_report(stored: Result<(), QueueError>, failed: bool, job: &ClaimedJob) -> PoolReport {
    match stored {
        Ok(()) if failed => PoolReport { failed: 1, ..Default::default() },
        Ok(()) => PoolReport { completed: 1, ..Default::default() },
        Err(error) => {
            if !is_lost(&error) {
                tracing::warn!("could not store the outcome of job {}: {error}", job.id);
            }
            PoolReport { lost: 1, ..Default::default() }
        }
    }
}

/// How a job's attempt failed, which decides whether it is tried again.
enum Failure {
    /// Its inputs could not be loaded (database trouble): another attempt may succeed.
    Inputs(String),
    /// The pipeline's answer. The pipeline is deterministic, so another attempt would fail
    /// the same way (a solve that does not converge, a boundary that cannot be built).
    Pipeline(String),
}

async fn run_job(context: &Arc<Context>, job: ClaimedJob, stopped: &mut watch::Receiver<bool>) -> PoolReport {
    let result = match prepare(context, &job, stopped).await {
        Err(error) => Err(Failure::Inputs(error)),
        Ok(inputs) => {
            let pipeline = context.pipeline.clone();
            let claimed = job.clone();
            let work = move || execute(pipeline.as_ref(), &claimed, &inputs);
            match supervise(context, &job, work, stopped).await {
                Supervised::Finished(result) => result.map_err(Failure::Pipeline),
                Supervised::Ended(report) => return report,
            }
        }
    };
    let failed = result.is_err();
    if let Err(Failure::Inputs(error) | Failure::Pipeline(error)) = &result {
        tracing::warn!(
            job = job.id,
            material = %job.material_id,
            kind = job.kind.as_str(),
            attempt = job.attempt,
            %error,
            "job attempt failed"
        );
    }
    let (queue, claimed, result) = (&context.queue, &job, &result);
    let what = format!("storing the outcome of job {}", job.id);
    // A store whose commit reached the database but whose answer was lost finds the job
    // finished on its retry: reported as a lost lease, stored once.
    let stored = patiently(context, &what, stopped, || async move {
        match result {
            Ok(output) => queue.complete(claimed, output.clone(), now_millis()).await,
            Err(Failure::Inputs(error)) => queue.fail(claimed, error, now_millis()).await,
            Err(Failure::Pipeline(error)) => queue.fail_finally(claimed, error, now_millis()).await,
        }
    })
    .await;
    stored_report(stored, failed, &job)
}
