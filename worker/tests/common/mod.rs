//! A fake pipeline and a scratch database for the queue tests.
#![allow(dead_code)] // each test binary uses a different part of this module

use serde_json::{json, Value};
use solver::boundary::StrainSpace;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Duration;
use worker::{Artifact, FieldError, Pipeline, ProbeOutcome, SimulationOutput};

/// The variable naming the PostgreSQL server (a URL whose user may create databases) that the
/// Postgres variants of the suites run on. Unset, those variants say so and pass; set, they fail
/// when the server cannot be reached.
pub const POSTGRES_URL: &str = "DIM_TEST_POSTGRES_URL";

/// Runs each listed test, an `async fn(Backend)`, once per backend: as `sqlite::name` and as
/// `postgres::name`, each under the given test attribute.
#[macro_export]
macro_rules! on_both_backends {
    ($(#[$test:meta] $name:ident),* $(,)?) => {
        mod sqlite {
            $(#[$test] async fn $name() { super::$name(worker::Backend::Sqlite).await })*
        }
        mod postgres {
            $(#[$test] async fn $name() {
                if std::env::var_os("DIM_TEST_POSTGRES_URL").is_none() {
                    eprintln!("DIM_TEST_POSTGRES_URL is not set: the PostgreSQL variant did not run");
                    return;
                }
                super::$name(worker::Backend::Postgres).await
            })*
        }
    };
}

static NEXT: AtomicUsize = AtomicUsize::new(0);

/// A name no other scratch database of any test process has.
fn unique(name: &str) -> String {
    let next = NEXT.fetch_add(1, Ordering::Relaxed);
    format!("dim-{name}-{}-{}-{next}", std::process::id(), worker::time::now_millis())
}

/// An empty database for one test, removed when dropped: a SQLite file (with its WAL files) in
/// the temporary directory, or a new database on the server of [`POSTGRES_URL`].
pub struct TestDb {
    url: String,
    scratch: Scratch,
}

enum Scratch {
    Sqlite(PathBuf),
    Postgres { server: String, name: String },
}

/// `url` with its database name replaced by `name`.
fn with_database(url: &str, name: &str) -> String {
    let (base, query) = url.split_once('?').map_or((url, None), |(base, query)| (base, Some(query)));
    let (server, _) = base.rsplit_once('/').filter(|(server, _)| server.contains("//")).unwrap_or((base, ""));
    match query {
        Some(query) => format!("{server}/{name}?{query}"),
        None => format!("{server}/{name}"),
    }
}

/// Runs `statement` on the server of `url` (a fresh connection, so that any runtime can call it).
fn on_server(url: &str, statement: String) -> Result<(), String> {
    let url = url.to_owned();
    std::thread::spawn(move || {
        let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().map_err(|e| e.to_string())?;
        runtime.block_on(async {
            use sqlx::{Connection, Executor};
            let mut connection = sqlx::postgres::PgConnection::connect(&url).await.map_err(|e| e.to_string())?;
            connection.execute(sqlx::AssertSqlSafe(statement)).await.map_err(|e| e.to_string())?;
            connection.close().await.map_err(|e| e.to_string())
        })
    })
    .join()
    .map_err(|_| "the database thread panicked".to_owned())?
}

impl TestDb {
    /// A new SQLite file.
    pub fn sqlite(name: &str) -> Self {
        let path = std::env::temp_dir().join(format!("{}.db", unique(name)));
        Self { url: format!("sqlite://{}", path.display()), scratch: Scratch::Sqlite(path) }
    }

    /// A new database on `backend`. Panics (failing the test) when the Postgres server of
    /// [`POSTGRES_URL`] is unset or cannot be reached.
    pub fn new(backend: worker::Backend, name: &str) -> Self {
        match backend {
            worker::Backend::Sqlite => Self::sqlite(name),
            worker::Backend::Postgres => {
                let server = std::env::var(POSTGRES_URL).unwrap_or_else(|_| panic!("{POSTGRES_URL} is not set"));
                let name = unique(name).replace('-', "_");
                on_server(&server, format!("CREATE DATABASE {name}"))
                    .unwrap_or_else(|error| panic!("cannot create a test database on {POSTGRES_URL}: {error}"));
                Self { url: with_database(&server, &name), scratch: Scratch::Postgres { server, name } }
            }
        }
    }

    /// A new database on the PostgreSQL server of [`POSTGRES_URL`], or `None` (saying so) when
    /// the variable is unset: for tests that run on PostgreSQL only.
    pub fn postgres_if_configured(name: &str) -> Option<Self> {
        if std::env::var_os(POSTGRES_URL).is_none() {
            eprintln!("{POSTGRES_URL} is not set: the PostgreSQL test did not run");
            return None;
        }
        Some(Self::new(worker::Backend::Postgres, name))
    }

    pub fn url(&self) -> String {
        self.url.clone()
    }

    /// The SQLite file (tests that copy or inspect it as a file).
    pub fn path(&self) -> &Path {
        match &self.scratch {
            Scratch::Sqlite(path) => path,
            Scratch::Postgres { .. } => panic!("a PostgreSQL database has no file"),
        }
    }
}

impl Drop for TestDb {
    fn drop(&mut self) {
        match &self.scratch {
            Scratch::Sqlite(path) => {
                for suffix in ["", "-wal", "-shm"] {
                    let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
                }
            }
            Scratch::Postgres { server, name } => {
                if let Err(error) = on_server(server, format!("DROP DATABASE IF EXISTS {name} WITH (FORCE)")) {
                    eprintln!("could not drop test database {name}: {error}");
                }
            }
        }
    }
}

/// Spec `{"size": x, "overlap": false}` with x > 0 (`overlap: true` stands for an
/// interpenetrating rest state). Sampling `{"stages": s, "jobs": n, "spaces": [...]}` (spaces
/// default to both; finish builds the boundaries of those only). Probe `i` of any stage
/// fails when `i` is in `failing`; probes sleep `sleep`. Counts calls per (kind, stage).
#[derive(Default)]
pub struct FakePipeline {
    pub failing: Vec<u64>,
    pub sleep: Duration,
    pub fail_plan: bool,
    pub calls: Mutex<HashMap<String, usize>>,
}

impl FakePipeline {
    fn count(&self, key: String) {
        *self.calls.lock().unwrap().entry(key).or_default() += 1;
    }

    pub fn calls(&self, key: &str) -> usize {
        self.calls.lock().unwrap().get(key).copied().unwrap_or(0)
    }
}

impl Pipeline for FakePipeline {
    fn validate(&self, spec: &Value) -> Result<Value, Vec<FieldError>> {
        let mut errors = Vec::new();
        let size = spec["size"].as_f64().unwrap_or(-1.0);
        if size <= 0.0 {
            errors.push(FieldError::new("size", "must be a positive number of millimetres"));
        }
        if spec["overlap"] == json!(true) {
            errors.push(FieldError::new("elements", "the rest state interpenetrates"));
        }
        if errors.is_empty() {
            Ok(json!({ "size": size, "name": spec["name"] }))
        } else {
            Err(errors)
        }
    }

    fn validate_sampling(&self, sampling: &Value) -> Result<Value, Vec<FieldError>> {
        if !sampling.is_object() {
            return Err(vec![FieldError::new("", "must be an object")]);
        }
        let stages = sampling["stages"].as_u64().unwrap_or(2);
        let jobs = sampling["jobs"].as_u64().unwrap_or(3);
        if jobs == 0 || jobs > 10_000 {
            return Err(vec![FieldError::new("jobs", "must be from 1 to 10000")]);
        }
        let spaces = sampling.get("spaces").cloned().unwrap_or_else(|| json!(["stretch", "bend"]));
        let known = |space: &Value| space == "stretch" || space == "bend";
        if !spaces.as_array().is_some_and(|list| !list.is_empty() && list.iter().all(known)) {
            return Err(vec![FieldError::new("spaces", "must list \"stretch\" and/or \"bend\"")]);
        }
        Ok(json!({ "stages": stages, "jobs": jobs, "spaces": spaces }))
    }

    fn plan(&self, spec: &Value, sampling: &Value, stage: u32, earlier: &[ProbeOutcome]) -> Result<Vec<Value>, String> {
        self.count(format!("plan{stage}:{}", spec["name"]));
        if self.fail_plan {
            return Err("planning refused".into());
        }
        let jobs = sampling["jobs"].as_u64().unwrap();
        // Each stage sees every earlier stage's outcomes.
        if earlier.len() as u64 != jobs * u64::from(stage) {
            return Err(format!("stage {stage} saw {} earlier outcomes", earlier.len()));
        }
        if u64::from(stage) >= sampling["stages"].as_u64().unwrap() {
            return Ok(Vec::new());
        }
        Ok((0..jobs).map(|i| json!({ "stage": stage, "i": i })).collect())
    }

    fn run(&self, _spec: &Value, job: &Value) -> Result<Value, String> {
        std::thread::sleep(self.sleep);
        let i = job["i"].as_u64().unwrap();
        if self.failing.contains(&i) {
            return Err(format!("probe {i} diverged"));
        }
        Ok(json!({ "square": i * i }))
    }

    fn finish(&self, spec: &Value, sampling: &Value, results: &[ProbeOutcome]) -> Result<Vec<Artifact>, String> {
        self.count(format!("finish:{}", spec["name"]));
        let ok = results.iter().filter(|r| r.result.is_ok()).count();
        // A tetrahedron around the origin.
        let corners = [
            solver::Vector3::new(1.0, 0.0, 0.0),
            solver::Vector3::new(0.0, 1.0, 0.0),
            solver::Vector3::new(0.0, 0.0, 1.0),
            solver::Vector3::new(-1.0, -1.0, -1.0),
        ];
        let mut artifacts = Vec::new();
        for space in self.boundary_spaces(sampling)? {
            let space = if space == "stretch" { StrainSpace::Stretch } else { StrainSpace::Bend };
            artifacts.extend(worker::pipeline::boundary_artifacts(space, &corners)?);
        }
        artifacts.push(Artifact {
            name: "limits.json".into(),
            content_type: "application/json".into(),
            body: json!({ "ok": ok, "total": results.len() }).to_string().into_bytes(),
        });
        artifacts.push(Artifact {
            name: "limits.svg".into(),
            content_type: "image/svg+xml".into(),
            body: b"<svg/>".to_vec(),
        });
        Ok(artifacts)
    }

    fn boundary_spaces(&self, sampling: &Value) -> Result<Vec<&'static str>, String> {
        let spaces = sampling["spaces"].as_array().ok_or("sampling.spaces is not canonical")?;
        Ok(["stretch", "bend"].into_iter().filter(|name| spaces.iter().any(|s| s == name)).collect())
    }

    fn simulation_inputs(&self) -> &'static [&'static str] {
        &["stretch.obj", "bend.obj"]
    }

    /// Sleeps `sleep`; fails for a scenario with `"fail": true`; else reports the scenario and
    /// the sizes of the inputs it read, with one file, `final.obj`.
    fn simulate(&self, scenario: &Value, inputs: &[Artifact]) -> Result<SimulationOutput, String> {
        self.count("simulate".into());
        std::thread::sleep(self.sleep);
        if scenario["fail"] == json!(true) {
            return Err("the sheet diverged".into());
        }
        let sizes: Vec<usize> = inputs.iter().map(|input| input.body.len()).collect();
        let file = Artifact { name: "final.obj".into(), content_type: "model/obj".into(), body: b"v 0 0 0\n".to_vec() };
        Ok(SimulationOutput { report: json!({ "scenario": scenario, "input_bytes": sizes }), files: vec![file] })
    }
}
