//! A minimal HTTP/1.1 client over a loopback socket, a PLY reader, and server start-up for
//! the API tests; real `dim` processes (`processes`) and the local PostgreSQL server's
//! stopping and starting (`cluster`) for the tests that kill one or take the other away.
#![allow(dead_code)] // each test binary uses a different part of this module

pub mod cluster;
#[path = "../../../worker/tests/common/mod.rs"]
pub mod fake;
pub mod processes;
pub mod webdriver;

use serde_json::Value;
pub use server::http::server::ServerConfig;
use server::http::server::{start, RunningServer};
use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use worker::{Pipeline, PoolConfig, QueueConfig};

/// A response read whole.
#[derive(Debug)]
pub struct Reply {
    pub status: u16,
    pub headers: HashMap<String, String>,
    pub body: Vec<u8>,
}

impl Reply {
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&self.body)))
    }

    pub fn text(&self) -> String {
        String::from_utf8(self.body.clone()).unwrap()
    }

    /// Asserts the documented error shape and returns (code, field).
    pub fn error(&self) -> (String, Option<String>) {
        let body = self.json();
        let error = &body["error"];
        assert!(error["message"].as_str().is_some_and(|m| !m.is_empty()), "{body}");
        (error["code"].as_str().unwrap().to_owned(), error["field"].as_str().map(str::to_owned))
    }
}

fn dechunk(mut body: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let line_end = body.windows(2).position(|w| w == b"\r\n").expect("chunk size line");
        let size = usize::from_str_radix(std::str::from_utf8(&body[..line_end]).unwrap().trim(), 16).unwrap();
        body = &body[line_end + 2..];
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&body[..size]);
        body = &body[size + 2..];
    }
}

/// Sends one request (`Connection: close`) and reads the whole reply.
pub async fn send(addr: SocketAddr, method: &str, path: &str, headers: &[(&str, &str)], body: Option<&[u8]>) -> Reply {
    let mut stream = tokio::net::TcpStream::connect(addr).await.expect("connect");
    let mut head = format!("{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n");
    for (name, value) in headers {
        head.push_str(&format!("{name}: {value}\r\n"));
    }
    if let Some(body) = body {
        head.push_str(&format!("Content-Length: {}\r\n", body.len()));
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes()).await.unwrap();
    if let Some(body) = body {
        // The server may answer (413) and close before reading everything.
        let _ = stream.write_all(body).await;
    }
    let mut raw = Vec::new();
    let _ = stream.read_to_end(&mut raw).await;
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").expect("a complete response head");
    let head = String::from_utf8_lossy(&raw[..split]).to_string();
    let mut lines = head.split("\r\n");
    let status = lines.next().unwrap().split(' ').nth(1).unwrap().parse().unwrap();
    let headers: HashMap<String, String> = lines
        .filter_map(|line| line.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_owned()))
        .collect();
    let mut body = raw[split + 4..].to_vec();
    if headers.get("transfer-encoding").is_some_and(|te| te.contains("chunked")) {
        body = dechunk(&body);
    }
    Reply { status, headers, body }
}

pub async fn get(addr: SocketAddr, path: &str) -> Reply {
    send(addr, "GET", path, &[], None).await
}

pub async fn post_json(addr: SocketAddr, path: &str, body: &Value, token: Option<&str>) -> Reply {
    let auth = token.map(|t| format!("Bearer {t}"));
    let mut headers = vec![("Content-Type", "application/json")];
    if let Some(auth) = &auth {
        headers.push(("Authorization", auth.as_str()));
    }
    send(addr, "POST", path, &headers, Some(body.to_string().as_bytes())).await
}

/// The test servers' configuration: a free loopback port, `threads` pool threads polling
/// every 5 ms, short retry backoff.
pub fn test_config(db_url: &str, threads: usize, token: Option<&str>) -> ServerConfig {
    ServerConfig {
        queue: QueueConfig { backoff_base_ms: 10, ..QueueConfig::default() },
        pool: PoolConfig {
            poll_interval: Duration::from_millis(5),
            shutdown_grace: Duration::ZERO,
            ..PoolConfig::new(threads)
        },
        token: token.map(str::to_owned),
        ..ServerConfig::new("127.0.0.1:0".parse().unwrap(), db_url, threads)
    }
}

/// Starts a server with [`test_config`].
pub async fn serve(db_url: &str, threads: usize, pipeline: Arc<dyn Pipeline>, token: Option<&str>) -> RunningServer {
    start(test_config(db_url, threads, token), pipeline).await.unwrap()
}

/// Vertices and triangles of an ASCII PLY file as `write_ply` produces it.
pub fn parse_ply(text: &str) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    let (header, data) = text.split_once("end_header\n").expect("PLY header");
    let count = |element: &str| -> usize {
        header.lines().find_map(|l| l.strip_prefix(&format!("element {element} "))).unwrap().parse().unwrap()
    };
    let (vertices, faces) = (count("vertex"), count("face"));
    let mut lines = data.lines();
    let numbers = |line: &str| -> Vec<f64> { line.split_whitespace().map(|t| t.parse().unwrap()).collect() };
    let v = (0..vertices)
        .map(|_| {
            let n = numbers(lines.next().unwrap());
            [n[0], n[1], n[2]]
        })
        .collect();
    let f = (0..faces)
        .map(|_| {
            let n = numbers(lines.next().unwrap());
            assert_eq!(n[0], 3.0);
            [n[1] as usize, n[2] as usize, n[3] as usize]
        })
        .collect();
    (v, f)
}

/// Polls a material until `status` is terminal; returns every progress.done seen and the last body.
pub async fn poll_until_terminal(addr: SocketAddr, location: &str, limit: Duration) -> (Vec<u64>, Value) {
    let start = std::time::Instant::now();
    let mut seen = Vec::new();
    loop {
        let reply = get(addr, location).await;
        assert_eq!(reply.status, 200);
        let body = reply.json();
        seen.push(body["progress"]["done"].as_u64().unwrap());
        let status = body["status"].as_str().unwrap().to_owned();
        if ["done", "failed", "cancelled"].contains(&status.as_str()) || start.elapsed() > limit {
            return (seen, body);
        }
        tokio::time::sleep(Duration::from_millis(15)).await;
    }
}
