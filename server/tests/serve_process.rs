//! A real `dim serve` process on a loopback port: a spec whose work is over the limits is
//! refused fast with the process's peak memory bounded, a stalled client does not hold
//! shutdown past its deadline, an empty token is refused, a database that cannot be reached is
//! waited for until a deadline and then named in a clear error (by `dim worker` too), and the
//! log is plain text with one access line per request and honours `RUST_LOG`.

mod support;

use serde_json::json;
use std::net::SocketAddr;
use std::path::Path;
use std::process::Child;
use std::time::{Duration, Instant};
use support::fake::TestDb;
use support::post_json;
use support::processes::{
    free_addr, log_path, sigterm, spawn_serve, spawn_worker, wait_for_exit, wait_until_up, Process,
};
use tokio::io::AsyncWriteExt;

/// How long a server may take to listen.
const UP: Duration = Duration::from_secs(30);

/// `dim serve --workers 0` on `addr`, logging to `log`, with `env` set.
fn serve_with_env(db: &TestDb, addr: SocketAddr, log: &Path, env: &[(&str, &str)]) -> Child {
    let mut command = support::processes::serve_command(&db.url(), addr, log);
    for (name, value) in env {
        command.env(name, value);
    }
    command.spawn().expect("start dim serve")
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
    let (addr, log) = (free_addr(), log_path("serve", "stall"));
    let mut server = serve_with_env(&db, addr, &log, &[]);
    wait_until_up(addr, UP).await;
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
    let (addr, log) = (free_addr(), log_path("serve", "bounded"));
    let mut server = serve_with_env(&db, addr, &log, &[("RUST_LOG", "warn")]);
    wait_until_up(addr, UP).await;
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
    let (addr, log) = (free_addr(), log_path("serve", "empty-token"));
    let mut server = serve_with_env(&db, addr, &log, &[("DIM_API_TOKEN", "")]);
    let (status, _) = wait_for_exit(&mut server, Duration::from_secs(20)).await.expect("dim serve exits");
    let log = std::fs::read_to_string(&log).unwrap();
    assert!(!status.success());
    assert!(log.contains("DIM_API_TOKEN is set but empty"), "{log}");
    assert!(tokio::net::TcpStream::connect(addr).await.is_err(), "it listened anyway");
}

/// Asserts that `process`, given `--db-wait-secs 2` and a database that refuses every
/// connection, keeps trying for those 2 s, warning once, then exits with an error that names
/// the database (its password hidden) and the wait.
async fn assert_gives_up_after_two_seconds(mut process: Process) {
    let exited = wait_for_exit(process.child(), Duration::from_secs(20)).await;
    let text = process.log();
    let (status, took) = exited.unwrap_or_else(|| panic!("did not give up within 20 s:\n{text}"));
    assert!(!status.success(), "{status}:\n{text}");
    assert!(took >= Duration::from_secs(2) && took < Duration::from_secs(10), "gave up after {took:?}:\n{text}");
    assert_eq!(text.matches("cannot reach the database").count(), 1, "{text}");
    let error = text.lines().last().unwrap_or_default();
    assert!(error.starts_with("dim: cannot open postgres://dim:***@127.0.0.1:"), "{text}");
    assert!(error.contains("the database could not be reached within 2s (last error: "), "{text}");
    assert!(!text.contains("secret-password"), "the password was logged:\n{text}");
    process.remove_log();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn serve_and_worker_wait_for_an_unreachable_database_until_their_deadline() {
    // Nothing listens on this port: every connection is refused, as by a server still starting.
    let url = format!("postgres://dim:secret-password@127.0.0.1:{}/dim", free_addr().port());
    let wait = ["--db-wait-secs", "2"];
    // One after the other, so that each one's wait is timed from its start.
    let serve = spawn_serve(&url, free_addr(), &log_path("serve", "unreachable"), &wait);
    assert_gives_up_after_two_seconds(serve).await;
    let worker = spawn_worker(&url, "unreachable", &log_path("serve", "unreachable-worker"), &wait);
    assert_gives_up_after_two_seconds(worker).await;
}
