//! Stopping, starting and restarting the local PostgreSQL cluster the tests' database lives on
//! (`pg_ctlcluster 15 main`, as `.ci/run` starts it; through `sudo` unless the tests run as
//! root), for the tests of a database that goes away. Each such test is alone in its test
//! binary: cargo runs test binaries one after another, so no other test's connections drop.

use std::process::Command;

/// The cluster `.ci/run` starts.
const CLUSTER: [&str; 2] = ["15", "main"];

fn is_root() -> bool {
    let output = Command::new("id").arg("-u").output().expect("run id -u");
    String::from_utf8_lossy(&output.stdout).trim() == "0"
}

/// Runs `pg_ctlcluster 15 main <action>` (which waits for the server to be up after `start`
/// and `restart`); what went wrong if it failed.
fn run(action: &str) -> Result<(), String> {
    let mut command = Command::new(if is_root() { "pg_ctlcluster" } else { "sudo" });
    if !is_root() {
        command.args(["-n", "pg_ctlcluster"]);
    }
    let output = command.args(CLUSTER).arg(action).output().map_err(|e| format!("cannot run pg_ctlcluster: {e}"))?;
    if output.status.success() {
        return Ok(());
    }
    Err(format!(
        "pg_ctlcluster {} {action} failed ({}): {}{}",
        CLUSTER.join(" "),
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    ))
}

/// Runs `pg_ctlcluster 15 main <action>`; panics with its output if it fails.
pub fn pg_ctlcluster(action: &str) {
    run(action).unwrap_or_else(|error| panic!("{error}"));
}

/// Whether the cluster is up, as `pg_lsclusters` says.
fn online() -> bool {
    let Ok(output) = Command::new("pg_lsclusters").output() else { return false };
    String::from_utf8_lossy(&output.stdout).lines().any(|line| {
        let fields: Vec<&str> = line.split_whitespace().collect();
        fields.len() > 3 && fields[..2] == CLUSTER && fields[3] == "online"
    })
}

/// Starts the cluster when dropped if it is down, so that a test failing while it is stopped
/// leaves it running for the test binaries after it. Declare it after the test's `TestDb`,
/// whose drop needs the server.
pub struct StartedAtExit;

impl Drop for StartedAtExit {
    fn drop(&mut self) {
        if !online() {
            if let Err(error) = run("start") {
                eprintln!("could not start the PostgreSQL cluster again: {error}");
            }
        }
    }
}
