//! Real `dim worker` and `dim serve` processes for the tests that kill them or take their
//! database away, each logging to its own file, and a small real characterization they run
//! with what the database must hold of it once done.

use serde_json::{json, Value};
use sqlx::Row;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};
use worker::queue::MaterialState;
use worker::time::now_millis;
use worker::{Pipeline, Queue};

/// A log file in the temporary directory for process `name` of test `test`.
pub fn log_path(test: &str, name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("dim-{test}-{}-{name}.log", std::process::id()))
}

/// The text of `log` (empty if it cannot be read), for failure messages.
pub fn read_log(log: &Path) -> String {
    std::fs::read_to_string(log).unwrap_or_default()
}

/// A `dim` process logging to a file, killed when dropped so that a failing test leaves none
/// behind working on a dropped database.
pub struct Process {
    child: Child,
    log: PathBuf,
}

impl Process {
    pub fn child(&mut self) -> &mut Child {
        &mut self.child
    }

    /// What it logged so far.
    pub fn log(&self) -> String {
        read_log(&self.log)
    }

    /// Whether it is still running.
    pub fn is_running(&mut self) -> bool {
        self.child.try_wait().unwrap().is_none()
    }

    /// Kills it with SIGKILL; how it ended.
    pub fn kill(&mut self) -> ExitStatus {
        self.child.kill().expect("SIGKILL"); // std sends SIGKILL on Unix
        self.child.wait().unwrap()
    }

    /// Stops it with SIGTERM and asserts that it exits cleanly within 40 s (a pool's 30 s
    /// shutdown grace and slack).
    pub async fn stop(&mut self) {
        sigterm(&self.child);
        let exited = wait_for_exit(&mut self.child, Duration::from_secs(40)).await;
        assert!(exited.is_some_and(|(status, _)| status.success()), "{exited:?} after SIGTERM:\n{}", self.log());
    }

    /// Removes its log file.
    pub fn remove_log(&self) {
        let _ = std::fs::remove_file(&self.log);
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        if self.is_running() {
            let _ = self.kill();
        }
    }
}

fn dim(args: &[&str], log: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_dim"));
    command
        .args(args)
        .env_remove("RUST_LOG")
        .env_remove("DIM_API_TOKEN")
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(log).unwrap());
    command
}

/// `dim worker --db db_url` with `args` added, logging to `log`; its lease owners start with
/// `name` (pool names begin with `HOSTNAME`).
pub fn spawn_worker(db_url: &str, name: &str, log: &Path, args: &[&str]) -> Process {
    let child =
        dim(&["worker", "--db", db_url], log).args(args).env("HOSTNAME", name).spawn().expect("start dim worker");
    Process { child, log: log.to_owned() }
}

/// The command `dim serve --workers 0` on `addr` over `db_url`, logging to `log`.
pub fn serve_command(db_url: &str, addr: SocketAddr, log: &Path) -> Command {
    dim(&["serve", "--workers", "0", "--addr", &addr.to_string(), "--db", db_url], log)
}

/// [`serve_command`] with `args` added, started.
pub fn spawn_serve(db_url: &str, addr: SocketAddr, log: &Path, args: &[&str]) -> Process {
    let child = serve_command(db_url, addr, log).args(args).spawn().expect("start dim serve");
    Process { child, log: log.to_owned() }
}

/// `dim characterize` of example `material` into `out` over the queue `db_url` with `args`
/// added (sampling, threads), logging to `log`.
pub fn spawn_characterize(db_url: &str, material: &str, out: &Path, log: &Path, args: &[&str]) -> Process {
    let spec = format!("{}/../examples/{material}.json", env!("CARGO_MANIFEST_DIR"));
    let out = out.to_str().expect("a UTF-8 output folder");
    let child = dim(&["characterize", &spec, "--out", out, "--db", db_url], log)
        .args(args)
        .spawn()
        .expect("start dim characterize");
    Process { child, log: log.to_owned() }
}

/// Waits up to `limit` until a server on `addr` answers `/healthz`.
pub async fn wait_until_up(addr: SocketAddr, limit: Duration) {
    let start = Instant::now();
    while tokio::net::TcpStream::connect(addr).await.is_err() {
        assert!(start.elapsed() < limit, "dim serve did not listen on {addr} within {limit:?}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert_eq!(super::get(addr, "/healthz").await.status, 200);
}

/// A loopback address no one listens on right now.
pub fn free_addr() -> SocketAddr {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap()
}

/// Sends SIGTERM to `child`.
pub fn sigterm(child: &Child) {
    assert!(Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap().success());
}

/// Waits up to `limit` for `child` to exit; its exit status and how long it took, or `None`
/// (the child killed) when it did not exit in time.
pub async fn wait_for_exit(child: &mut Child, limit: Duration) -> Option<(ExitStatus, Duration)> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Some(status) = child.try_wait().unwrap() {
            return Some((status, start.elapsed()));
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// Waits up to `limit` for material `id` to be done, failed or cancelled; its last state.
pub async fn wait_until_terminal(queue: &Queue, id: &str, limit: Duration) -> MaterialState {
    let start = Instant::now();
    loop {
        let state = queue.status(id).await.unwrap().expect("the material vanished");
        if state.is_terminal() || start.elapsed() > limit {
            return state;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// A small real characterization, of the kind `dim worker` runs (the default pipeline): an
/// example material over a low-resolution sampling.
pub struct Characterization {
    pub pipeline: Arc<dyn Pipeline>,
    pub spec: Value,
    pub sampling: Value,
}

impl Characterization {
    /// `examples/{material}.json` over `sampling` (directions, levels, spaces).
    pub fn example(material: &str, sampling: Value) -> Self {
        let pipeline = server::pipeline_choice::default_pipeline();
        let path = format!("{}/../examples/{material}.json", env!("CARGO_MANIFEST_DIR"));
        let raw: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let spec = pipeline.validate(&raw).unwrap();
        let sampling = pipeline.validate_sampling(&sampling).unwrap();
        Self { pipeline, spec, sampling }
    }

    /// The body of `POST /v1/materials` that submits it.
    pub fn submission(&self) -> Value {
        json!({ "spec": self.spec, "sampling": self.sampling })
    }

    /// Submits it to `queue`; its id.
    pub async fn submit(&self, queue: &Queue) -> String {
        queue.submit(&self.spec, &self.sampling, now_millis()).await.unwrap().material.id
    }

    /// Asserts that material `id` is done with exactly the probes its pipeline plans (stage 0
    /// from nothing, stage 1 from stage 0's stored outcomes, nothing after), none missing and
    /// none twice, each done with one successful result, and no attempt counted beyond the
    /// first (a killed worker or a lost connection is not a failed attempt). Returns the leases
    /// the probes lost, summed.
    pub async fn assert_every_probe_stored_once(&self, queue: &Queue, id: &str) -> i64 {
        let material = queue.material(id).await.unwrap().unwrap();
        assert_eq!((material.status, material.progress.failed), (MaterialState::Done, 0), "{material:?}");
        let rows = sqlx::query(
            "SELECT j.stage, j.payload, j.state, j.attempts, j.lost_leases, r.outcome FROM jobs j \
             LEFT JOIN results r ON r.job_id = j.id WHERE j.material_id = $1 AND j.kind = 'probe' \
             ORDER BY j.stage, j.seq",
        )
        .bind(id)
        .fetch_all(queue.database().reader())
        .await
        .unwrap();
        // Payloads as stored text, which is the plan's text: JSON numbers parsed back may differ
        // in their last bit.
        let mut stored: Vec<Vec<String>> = vec![Vec::new(); 2];
        let mut lost_leases = 0;
        for row in &rows {
            let stage = usize::try_from(row.get::<i64, _>("stage")).unwrap();
            let payload: String = row.get("payload");
            let (state, outcome): (String, Option<String>) = (row.get("state"), row.get("outcome"));
            assert_eq!((state.as_str(), outcome.as_deref()), ("done", Some("ok")), "probe {payload}");
            assert_eq!(row.get::<i64, _>("attempts"), 1, "probe {payload} took more than one attempt");
            assert!(stage < stored.len(), "a probe of stage {stage}: {payload}");
            stored[stage].push(payload);
            lost_leases += row.get::<i64, _>("lost_leases");
        }
        let earlier = queue.outcomes(id, Some(1)).await.unwrap();
        let planned = [
            self.pipeline.plan(&self.spec, &self.sampling, 0, &[]).unwrap(),
            self.pipeline.plan(&self.spec, &self.sampling, 1, &earlier).unwrap(),
        ]
        .map(|probes| probes.iter().map(Value::to_string).collect::<Vec<_>>());
        assert!(!planned[1].is_empty(), "the sampling plans no level probes");
        for (stage, (stored, planned)) in stored.iter().zip(&planned).enumerate() {
            assert_eq!(stored, planned, "stage {stage}: the stored probes are not the planned ones");
        }
        let all = queue.outcomes(id, None).await.unwrap();
        assert_eq!(self.pipeline.plan(&self.spec, &self.sampling, 2, &all).unwrap(), Vec::<Value>::new());
        lost_leases
    }
}
