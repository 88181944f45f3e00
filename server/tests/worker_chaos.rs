//! Chaos on PostgreSQL: three real `dim worker` processes on one database characterize a small
//! real material (the square 4-in-1 at low resolution, through the pipeline `dim worker`
//! runs) while 20 SIGKILLs, at moments and on workers drawn from a seeded generator, kill one
//! worker at a time, each replaced by a fresh process. The material ends `done` with exactly
//! the probes its plan asks for, each stored once, and no attempt counted for the kills.
//! PostgreSQL only: `worker_crash.rs` kills `dim worker` processes on SQLite too, and a second
//! run of this one would double the longest test of the suite.

mod support;

use serde_json::json;
use std::os::unix::process::ExitStatusExt;
use std::time::{Duration, Instant};
use support::fake::TestDb;
use support::processes::{log_path, spawn_worker, wait_until_terminal, Characterization, Process};
use worker::queue::MaterialState;
use worker::{Database, Queue, QueueConfig};

/// SIGKILL's number.
const SIGKILL: i32 = 9;
/// The seed of the kill schedule: the same pauses and victims on every run.
const SEED: u64 = 0x5eed_0019;
const KILLS: usize = 20;
const WORKERS: usize = 3;
/// Pauses before each kill are drawn uniformly from this range, in milliseconds: some kills
/// land inside a probe, some inside a claim or a store, some on a worker still starting.
const PAUSE_MS: std::ops::Range<u64> = 30..300;
/// How long the material may take once the kills are over.
const FINISH_LIMIT: Duration = Duration::from_secs(40);

/// SplitMix64: a tiny seeded generator, so that a failing schedule can be replayed.
struct Schedule(u64);

impl Schedule {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A number in `range`.
    fn within(&mut self, range: std::ops::Range<u64>) -> u64 {
        range.start + self.next() % (range.end - range.start)
    }
}

/// A worker with one solver thread and 1 s leases (a killed worker's probe is reclaimed
/// within a second), named `chaos{generation}`.
fn spawn(db: &TestDb, generation: usize) -> Process {
    let log = log_path("chaos", &format!("w{generation}"));
    spawn_worker(&db.url(), &format!("chaos{generation}"), &log, &["--threads", "1", "--lease-secs", "1"])
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn twenty_random_kills_of_three_workers_lose_no_probe() {
    let Some(db) = TestDb::postgres_if_configured("chaos") else { return };
    let queue = Queue::new(Database::open(&db.url()).await.unwrap(), QueueConfig::default());
    // 64 stretch probes of about a quarter of a second each (test build): many kills land
    // inside one, and the characterization outlasts the kills.
    let characterization =
        Characterization::example("square-4in1", json!({ "directions": 8, "levels": 3, "spaces": ["stretch"] }));
    let id = characterization.submit(&queue).await;

    let mut schedule = Schedule(SEED);
    let mut workers: Vec<Process> = (0..WORKERS).map(|k| spawn(&db, k)).collect();
    let started = Instant::now();
    for kill in 0..KILLS {
        // The chaos's own timing, not a wait for anything.
        tokio::time::sleep(Duration::from_millis(schedule.within(PAUSE_MS))).await;
        let state = queue.status(&id).await.unwrap().unwrap();
        assert!(!state.is_terminal(), "the material was {state:?} after {kill} of {KILLS} kills (seed {SEED:#x})");
        let victim = usize::try_from(schedule.within(0..WORKERS as u64)).unwrap();
        let worker = &mut workers[victim];
        assert!(worker.is_running(), "a worker exited on its own:\n{}", worker.log());
        let status = worker.kill();
        assert_eq!(status.signal(), Some(SIGKILL), "the worker ended with {status}:\n{}", worker.log());
        worker.remove_log();
        workers[victim] = spawn(&db, WORKERS + kill);
    }
    let killing = started.elapsed();

    let state = wait_until_terminal(&queue, &id, FINISH_LIMIT).await;
    let logs: Vec<String> = workers.iter().map(Process::log).collect();
    assert_eq!(state, MaterialState::Done, "seed {SEED:#x}; the last workers' logs:\n{}", logs.join("\n"));
    for worker in &mut workers {
        worker.stop().await;
        worker.remove_log();
    }
    let lost_leases = characterization.assert_every_probe_stored_once(&queue, &id).await;
    // Kills that land inside a job cost it its lease (it is reclaimed, not failed).
    assert!(lost_leases > 0, "none of the {KILLS} kills interrupted a job (seed {SEED:#x})");
    eprintln!("{KILLS} kills in {killing:.1?}, done after {:.1?}; {lost_leases} leases lost", started.elapsed());
}
