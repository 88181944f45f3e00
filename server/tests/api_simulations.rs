//! Shell simulations through the queue: a characterized material's boundaries, a scenario
//! posted over a loopback port, run by the worker pool with the real shell solver, its meshes
//! fetched; bad scenarios refused with nothing stored. The material's characterization is the
//! fake pipeline's (quick boundary meshes); its simulations are the solver pipeline's.

mod support;

use serde_json::{json, Value};
use std::sync::Arc;
use std::time::Duration;
use support::fake::{FakePipeline, TestDb};
use support::{get, post_json, send, serve};
use worker::solver_pipeline::SolverPipeline;
use worker::{Artifact, Backend, FieldError, Pipeline, ProbeOutcome, SimulationOutput};

/// The fake pipeline's characterization with the solver pipeline's shell simulations.
struct RealSimulations {
    characterization: FakePipeline,
    simulations: SolverPipeline,
}

impl Pipeline for RealSimulations {
    fn validate(&self, spec: &Value) -> Result<Value, Vec<FieldError>> {
        self.characterization.validate(spec)
    }
    fn validate_sampling(&self, sampling: &Value) -> Result<Value, Vec<FieldError>> {
        self.characterization.validate_sampling(sampling)
    }
    fn plan(&self, spec: &Value, sampling: &Value, stage: u32, earlier: &[ProbeOutcome]) -> Result<Vec<Value>, String> {
        self.characterization.plan(spec, sampling, stage, earlier)
    }
    fn run(&self, spec: &Value, job: &Value) -> Result<Value, String> {
        self.characterization.run(spec, job)
    }
    fn finish(&self, spec: &Value, sampling: &Value, results: &[ProbeOutcome]) -> Result<Vec<Artifact>, String> {
        self.characterization.finish(spec, sampling, results)
    }
    fn boundary_spaces(&self, sampling: &Value) -> Result<Vec<&'static str>, String> {
        self.characterization.boundary_spaces(sampling)
    }
    fn simulation_inputs(&self) -> &'static [&'static str] {
        self.simulations.simulation_inputs()
    }
    fn simulate(&self, scenario: &Value, inputs: &[Artifact]) -> Result<SimulationOutput, String> {
        self.simulations.simulate(scenario, inputs)
    }
}

async fn simulation_rows(server: &server::http::server::RunningServer) -> i64 {
    sqlx::query_scalar("SELECT COUNT(*) FROM simulations").fetch_one(server.queue.database().reader()).await.unwrap()
}

/// Polls `location` until its status is done or failed.
async fn wait_for(addr: std::net::SocketAddr, location: &str) -> Value {
    let start = std::time::Instant::now();
    loop {
        let body = get(addr, location).await.json();
        if ["done", "failed"].contains(&body["status"].as_str().unwrap()) || start.elapsed() > Duration::from_secs(120)
        {
            return body;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

fn disk_scenario(material: &str) -> Value {
    json!({
        "sheet": {"disk": {"radius": 0.01, "rings": 3}},
        "material": {"stored": {"id": material}},
        "gravity": [0, 0, -9.81],
        "point_loads": [{"position": [0, 0], "force": [0, 0, -0.05]}],
        "clamps": ["boundary"],
        "solve": {"static": {"max_iterations": 400}}
    })
}

async fn a_scenario_runs_on_a_characterized_material_and_matches_a_local_run(backend: Backend) {
    let db = TestDb::new(backend, "simulations");
    let characterization = FakePipeline { sleep: Duration::from_millis(200), ..Default::default() };
    let pipeline = RealSimulations { characterization, simulations: SolverPipeline::new(Default::default()) };
    let server = serve(&db.url(), 2, Arc::new(pipeline), None).await;
    let addr = server.addr;

    let material =
        post_json(addr, "/v1/materials", &json!({"spec": {"size": 1.0}, "sampling": {"jobs": 4}}), None).await;
    let material_location = material.headers["location"].clone();
    let material_id = material.json()["id"].as_str().unwrap().to_owned();

    // Not characterized yet: 409, nothing stored.
    let early = post_json(addr, "/v1/simulations", &disk_scenario(&material_id), None).await;
    assert_eq!((early.status, early.error()), (409, ("not_ready".into(), Some("material.stored.id".into()))));
    assert_eq!(simulation_rows(&server).await, 0);

    let material = support::poll_until_terminal(addr, &material_location, Duration::from_secs(60)).await.1;
    assert_eq!(material["status"], "done", "{material}");

    let scenario = disk_scenario(&material_id);
    let reply = post_json(addr, "/v1/simulations", &scenario, None).await;
    assert_eq!(reply.status, 202, "{}", reply.text());
    let location = reply.headers["location"].clone();
    let id = reply.json()["id"].as_str().unwrap().to_owned();
    assert_eq!(location, format!("/v1/simulations/{id}"));
    let done = wait_for(addr, &location).await;
    assert_eq!(done["status"], "done", "{done}");
    let report = &done["report"];
    assert_eq!(report["converged"], true, "{report}");
    assert_eq!(report["nodes"], 37);
    assert!(report["max_stretch_violation"].as_f64().unwrap() < 1e-4, "{report}");
    assert_eq!(done["files"], json!(["final.obj", "limit_closeness.json"]));

    // The service ran the same physics as a local run over the same boundary meshes.
    let served = get(addr, &format!("{location}/files/final.obj")).await;
    assert_eq!((served.status, served.headers["content-type"].as_str()), (200, "model/obj"));
    let boundary = |space: &str| {
        let url = format!("{material_location}/boundaries/{space}?format=obj");
        async move { get(addr, &url).await.body }
    };
    let (stretch, bend) = (boundary("stretch").await, boundary("bend").await);
    let local = worker::simulation::run_simulation(&done["scenario"], &stretch, &bend).unwrap();
    let local_final = local.files.iter().find(|f| f.name == "final.obj").unwrap();
    assert_eq!(served.body, local_final.body);
    let sheet = solver::mesh_io::parse_obj(&served.text()).unwrap();
    assert_eq!(sheet.vertices.len(), 37);
    assert!(sheet.vertices[0].z < -1e-4, "the loaded centre node sags: z = {}", sheet.vertices[0].z);

    // Every triangle's closeness to its limits: 0 at rest, 1 on the boundary (below 0 deeper
    // inside than at rest). The converged sheet lies inside both boundaries (violations below
    // 1e-4), and the load bends it.
    let closeness = get(addr, &format!("{location}/files/limit_closeness.json")).await.json();
    for space in ["stretch", "bend"] {
        let values: Vec<f64> = closeness[space].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(values.len(), report["triangles"].as_u64().unwrap() as usize, "{space}");
        assert!(values.iter().all(|&c| c.is_finite() && c <= 1.001), "{space}: {values:?}");
        assert!(values.iter().any(|&c| c > 0.01), "{space}: the loaded sheet is not at rest: {values:?}");
    }

    // The material's canonical spec, and the simulation in the listing.
    let spec = get(addr, &format!("{material_location}/spec")).await;
    assert_eq!((spec.status, spec.json()), (200, json!({"size": 1.0, "name": null})));
    let listed = get(addr, "/v1/simulations").await.json();
    assert_eq!(listed["simulations"].as_array().unwrap().len(), 1);
    assert_eq!(listed["simulations"][0]["id"], id.as_str());
    assert_eq!(listed["simulations"][0]["links"]["files"]["final.obj"], format!("{location}/files/final.obj"));

    // Identical resubmission: the same simulation, 200.
    let again = post_json(addr, "/v1/simulations", &scenario, None).await;
    assert_eq!((again.status, again.json()["id"].as_str().unwrap()), (200, id.as_str()));

    // A dynamic run stores one mesh per step.
    let mut dynamic = disk_scenario(&material_id);
    dynamic["solve"] = json!({"dynamic": {"time_step": 0.01, "steps": 3}});
    let reply = post_json(addr, "/v1/simulations", &dynamic, None).await;
    assert_eq!(reply.status, 202, "{}", reply.text());
    let done = wait_for(addr, &reply.headers["location"]).await;
    assert_eq!(
        done["files"],
        json!(["final.obj", "frame_0000.obj", "frame_0001.obj", "frame_0002.obj", "limit_closeness.json"]),
        "{done}"
    );
    assert_eq!(done["report"]["frames"], 3);
    let listed = get(addr, "/v1/simulations?limit=1").await.json();
    assert_eq!(listed["simulations"].as_array().unwrap().len(), 1);
    assert_eq!(listed["simulations"][0]["id"], done["id"], "newest first");
    server.stop().await.unwrap();
}

async fn bad_scenarios_are_refused_and_store_nothing(backend: Backend) {
    let db = TestDb::new(backend, "simulations-bad");
    let server = serve(&db.url(), 0, Arc::new(FakePipeline::default()), None).await;
    let addr = server.addr;
    let json_header = [("Content-Type", "application/json")];

    let mut negative = disk_scenario("m");
    negative["sheet"]["disk"]["radius"] = json!(-0.01);
    let mut files = disk_scenario("m");
    files["material"] = json!({"files": {"stretch": "/etc/passwd", "bend": "b.obj"}});
    let mut huge = disk_scenario("m");
    huge["sheet"] = json!({"rectangle": {"width": 1, "height": 1, "nx": 100000, "ny": 100000}});
    let mut unknown_field = disk_scenario("m");
    unknown_field["colour"] = json!("red");
    let cases = [
        ("negative radius", post_json(addr, "/v1/simulations", &negative, None).await, 422, Some("sheet.disk.radius")),
        ("file paths", post_json(addr, "/v1/simulations", &files, None).await, 422, Some("material")),
        ("huge sheet", post_json(addr, "/v1/simulations", &huge, None).await, 422, Some("sheet")),
        ("unknown field", post_json(addr, "/v1/simulations", &unknown_field, None).await, 422, Some("colour")),
        (
            "unknown material",
            post_json(addr, "/v1/simulations", &disk_scenario("0123"), None).await,
            422,
            Some("material.stored.id"),
        ),
        ("malformed", send(addr, "POST", "/v1/simulations", &json_header, Some(b"{\"sheet\":")).await, 400, None),
        ("unknown id", get(addr, "/v1/simulations/feedbeef").await, 404, Some("id")),
        ("unknown file", get(addr, "/v1/simulations/feedbeef/files/final.obj").await, 404, Some("id")),
    ];
    for (case, reply, status, field) in cases {
        assert_eq!(reply.status, status, "{case}: {}", reply.text());
        assert_eq!(reply.error().1.as_deref(), field, "{case}");
    }
    assert_eq!(simulation_rows(&server).await, 0);
    server.stop().await.unwrap();
}

on_both_backends! {
    #[tokio::test(flavor = "multi_thread", worker_threads = 4)]
    a_scenario_runs_on_a_characterized_material_and_matches_a_local_run,
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    bad_scenarios_are_refused_and_store_nothing,
}
