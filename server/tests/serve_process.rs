//! A real `dim serve` process on a loopback port: a spec whose work is over the limits is
//! refused fast with the process's peak memory bounded, a stalled client does not hold
//! shutdown past its deadline, an empty token is refused, and the log is plain text with one
//! access line per request and honours `RUST_LOG`.

mod support;

use serde_json::json;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use support::fake::TestDb;
use support::{get, post_json};
use tokio::io::AsyncWriteExt;

/// A loopback address no one listens on right now.
fn free_addr() -> SocketAddr {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap()
}

fn log_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("dim-serve-{}-{name}.log", std::process::id()))
}

/// `dim serve --workers 0` on `addr`, logging to `log`, with `env` set.
fn spawn_serve(db: &TestDb, addr: SocketAddr, log: &PathBuf, env: &[(&str, &str)]) -> Child {
    let mut command = Command::new(env!("CARGO_BIN_EXE_dim"));
    command
        .args(["serve", "--workers", "0", "--addr", &addr.to_string(), "--db", &db.url()])
        .env_remove("RUST_LOG")
        .env_remove("DIM_API_TOKEN")
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(log).unwrap());
    for (name, value) in env {
        command.env(name, value);
    }
    command.spawn().expect("start dim serve")
}

/// Waits until the server answers `/healthz`.
async fn wait_until_up(addr: SocketAddr) {
    let start = Instant::now();
    while tokio::net::TcpStream::connect(addr).await.is_err() {
        assert!(start.elapsed() < Duration::from_secs(30), "dim serve never listened on {addr}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert_eq!(get(addr, "/healthz").await.status, 200);
}

fn sigterm(child: &Child) {
    assert!(Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap().success());
}

/// Waits up to `limit` for `child` to exit; its exit status and how long it took.
async fn wait_for_exit(child: &mut Child, limit: Duration) -> Option<(std::process::ExitStatus, Duration)> {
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

/// Peak resident memory of process `pid` (VmHWM), in KiB.
fn peak_memory_kib(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let line = status.lines().find(|line| line.starts_with("VmHWM:")).expect("VmHWM in /proc/PID/status");
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stalled_client_does_not_hold_shutdown_past_its_deadline() {
    let db = TestDb::sqlite("serve-stall");
    let (addr, log) = (free_addr(), log_path("stall"));
    let mut server = spawn_serve(&db, addr, &log, &[]);
    wait_until_up(addr).await;
    // One client sends nothing; another promises a body it never sends.
    let _silent = tokio::net::TcpStream::connect(addr).await.unwrap();
    let mut stalled = tokio::net::TcpStream::connect(addr).await.unwrap();
    let head = "POST /v1/materials HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 1000\r\n\r\n{\"spec\"";
    stalled.write_all(head.as_bytes()).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;

    sigterm(&server);
    let exited = wait_for_exit(&mut server, Duration::from_secs(30)).await;
    let log = std::fs::read_to_string(&log).unwrap();
    let (status, took) = exited.unwrap_or_else(|| panic!("dim serve did not exit within 30 s of SIGTERM:\n{log}"));
    assert!(status.success(), "{status}:\n{log}");
    // The default shutdown deadline is 10 s; the rest is the runtime's own 1 s and slack.
    assert!(took < Duration::from_secs(14), "exit took {took:?}:\n{log}");
    assert!(log.contains("still open"), "no warning about the connections dropped at the deadline:\n{log}");

    // One access line per request, plain text.
    let access = log
        .lines()
        .find(|line| line.contains("uri=/healthz") && line.contains("status=200"))
        .unwrap_or_else(|| panic!("no access line for GET /healthz:\n{log}"));
    assert!(access.contains("INFO") && access.contains("method=GET") && access.contains("latency="), "{access}");
    assert!(!log.contains('\u{1b}'), "ANSI escapes in a log file:\n{log}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_spec_over_the_work_limits_is_refused_fast_in_bounded_memory() {
    let db = TestDb::sqlite("serve-bounded");
    let (addr, log) = (free_addr(), log_path("bounded"));
    let mut server = spawn_serve(&db, addr, &log, &[("RUST_LOG", "warn")]);
    wait_until_up(addr).await;
    // 92 KB of JSON asking for a composite of 1,000 tori × 4,096 segments (4 million vertices).
    let torus = json!({"element": {"type": "torus", "major_radius": 2.5, "minor_radius": 0.5, "segments": 4096}});
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/square-4in1.json");
    let mut spec: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    spec["elements"]["flat"] = json!({"type": "composite", "parts": vec![torus; 1000]});
    let before = peak_memory_kib(server.id());
    let start = Instant::now();
    let reply = post_json(addr, "/v1/materials", &json!({ "spec": spec }), None).await;
    let took = start.elapsed();
    let peak = peak_memory_kib(server.id());
    assert_eq!((reply.status, reply.error()), (422, ("invalid_input".into(), Some("spec.elements.flat.parts".into()))));
    assert!(reply.json()["error"]["details"].to_string().contains("4096000 vertices"), "{}", reply.text());
    assert!(took < Duration::from_secs(2), "refused after {took:?}");
    assert!(peak < before + 100 * 1024, "peak memory grew from {before} KiB to {peak} KiB");
    sigterm(&server);
    assert!(wait_for_exit(&mut server, Duration::from_secs(20)).await.is_some_and(|(status, _)| status.success()));
    // RUST_LOG=warn: no access lines nor start-up info.
    let log = std::fs::read_to_string(&log).unwrap();
    assert!(!log.contains("INFO"), "RUST_LOG=warn was not honoured:\n{log}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_empty_token_is_refused() {
    let db = TestDb::sqlite("serve-empty-token");
    let (addr, log) = (free_addr(), log_path("empty-token"));
    let mut server = spawn_serve(&db, addr, &log, &[("DIM_API_TOKEN", "")]);
    let (status, _) = wait_for_exit(&mut server, Duration::from_secs(20)).await.expect("dim serve exits");
    let log = std::fs::read_to_string(&log).unwrap();
    assert!(!status.success());
    assert!(log.contains("DIM_API_TOKEN is set but empty"), "{log}");
    assert!(tokio::net::TcpStream::connect(addr).await.is_err(), "it listened anyway");
}
