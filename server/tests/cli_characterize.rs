//! `dim characterize` as a user runs it: a finished folder is reused without running a probe,
//! boundary files of an earlier run over other spaces do not survive a new export, and other
//! materials' jobs in the folder's `queue.db` are left alone.

use sqlx::Row;
use std::path::{Path, PathBuf};
use std::process::Command;
use worker::{Database, Queue, QueueConfig};

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dim-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `dim characterize` on the torus knot's in-plane space at a coarse resolution.
fn characterize(out: &Path) -> String {
    let material = format!("{}/../examples/torus-knot.json", env!("CARGO_MANIFEST_DIR"));
    let output = Command::new(env!("CARGO_BIN_EXE_dim"))
        .args(["characterize", &material, "--out"])
        .arg(out)
        .args(["--directions", "3", "--levels", "1", "--spaces", "stretch", "--threads", "2"])
        .output()
        .expect("run dim characterize");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(output.status.success(), "dim characterize failed: {stdout}\n{}", String::from_utf8_lossy(&output.stderr));
    stdout
}

/// Claims made of every probe job so far (one per run of the probe).
async fn probe_claims(out: &Path) -> Vec<i64> {
    let db = Database::open(&out.join("queue.db").display().to_string()).await.unwrap();
    let rows =
        sqlx::query("SELECT attempts FROM jobs WHERE kind = 'probe' ORDER BY id").fetch_all(db.reader()).await.unwrap();
    let claims = rows.iter().map(|row| row.get::<i64, _>("attempts")).collect();
    db.close().await;
    claims
}

#[tokio::test]
async fn a_finished_folder_is_reused_and_stale_boundaries_are_removed() {
    let out = scratch_dir("rerun");
    let first = characterize(&out);
    assert!(first.contains("stretch.obj"), "{first}");
    let claims = probe_claims(&out).await;
    assert!(claims.len() >= 6 && claims.iter().all(|&n| n == 1), "{claims:?}");
    let boundary = std::fs::read(out.join("stretch.obj")).unwrap();
    // A bending boundary left over from some other run in the same folder.
    std::fs::write(out.join("bend.obj"), "v 0 0 0\n").unwrap();

    let second = characterize(&out);
    assert!(second.contains("already done"), "{second}");
    assert_eq!(probe_claims(&out).await, claims, "the rerun claimed a probe");
    assert_eq!(std::fs::read(out.join("stretch.obj")).unwrap(), boundary);
    assert!(!out.join("bend.obj").exists(), "the stale bending boundary is still there");
    std::fs::remove_dir_all(&out).unwrap();
}

#[tokio::test]
async fn another_materials_jobs_in_the_same_queue_are_not_run() {
    let out = scratch_dir("foreign");
    std::fs::create_dir_all(&out).unwrap();
    let db = Database::open(&out.join("queue.db").display().to_string()).await.unwrap();
    let queue = Queue::new(db, QueueConfig::default());
    let foreign = queue.submit(&serde_json::json!({ "elsewhere": true }), &serde_json::json!({}), 0).await.unwrap();
    queue.database().close().await;

    let stdout = characterize(&out);
    assert!(stdout.contains("stretch.obj"), "{stdout}");
    let db = Database::open(&out.join("queue.db").display().to_string()).await.unwrap();
    let claims: Vec<i64> = sqlx::query_scalar("SELECT attempts FROM jobs WHERE material_id = $1")
        .bind(&foreign.material.id)
        .fetch_all(db.reader())
        .await
        .unwrap();
    assert_eq!(claims, [0], "the other material's plan job was claimed");
    let status: String = sqlx::query_scalar("SELECT status FROM materials WHERE id = $1")
        .bind(&foreign.material.id)
        .fetch_one(db.reader())
        .await
        .unwrap();
    assert_eq!(status, "queued");
    db.close().await;
    std::fs::remove_dir_all(&out).unwrap();
}
