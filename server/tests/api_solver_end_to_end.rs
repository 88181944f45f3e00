//! The real solver pipeline behind the HTTP API: a built-in material at a coarse resolution,
//! submitted, watched and fetched over a loopback port; invalid physical specs refused.

mod support;

use serde_json::{json, Value};
use solver::boundary::BoundaryMesh;
use std::time::Duration;
use support::fake::TestDb;
use support::{get, parse_ply, poll_until_terminal, post_json, serve};

fn example(name: &str) -> Value {
    let path = format!("{}/../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_real_material_is_characterized_over_http() {
    let db = TestDb::sqlite("solver-e2e");
    let server = serve(&db.url(), 2, server::pipeline_choice::default_pipeline(), None).await;
    let addr = server.addr;
    // The threefold chainmail: its bending probes (7 rings) take 1–3 s, the torus knot's 5–15 s.
    let submission =
        json!({ "spec": example("threefold-chainmail.json"), "sampling": { "directions": 4, "levels": 1 } });
    let reply = post_json(addr, "/v1/materials", &submission, None).await;
    assert_eq!(reply.status, 202, "{}", reply.text());
    let location = reply.headers["location"].clone();

    let (seen, last) = poll_until_terminal(addr, &location, Duration::from_secs(600)).await;
    assert_eq!(last["status"], "done", "{last}");
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "progress never goes back: {seen:?}");
    // 2 spaces × 4 directions × (2 uniaxial + 1 level × 2) probes, and 2 periodic-cylinder
    // probes per bending direction.
    assert_eq!(last["progress"]["total"], 40, "{last}");

    for space in ["stretch", "bend"] {
        let base = format!("{location}/boundaries/{space}");
        let json = get(addr, &format!("{base}?format=json")).await;
        assert_eq!(json.status, 200);
        // from_json re-runs the watertight / outward / origin-inside check.
        let mesh = BoundaryMesh::from_json(&json.json()).unwrap_or_else(|e| panic!("{space}: {e}"));
        assert!(mesh.volume() > 0.0);
        let obj = solver::mesh_io::parse_obj(&get(addr, &format!("{base}?format=obj")).await.text()).unwrap();
        let (ply_vertices, ply_triangles) = parse_ply(&get(addr, &format!("{base}?format=ply")).await.text());
        assert_eq!((obj.triangles.len(), ply_triangles.len()), (mesh.triangles.len(), mesh.triangles.len()));
        assert_eq!(ply_vertices.len(), mesh.vertices.len());
    }
    let limits = get(addr, &format!("{location}/limits")).await.json();
    let rows = limits["limits"]["in_plane"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    assert!(rows.iter().all(|r| r["stretch"].as_f64().unwrap() > 0.0 && r["compress"].as_f64().unwrap() < 0.0));
    server.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn physically_invalid_specs_are_refused_and_nothing_is_stored() {
    let db = TestDb::sqlite("solver-bad");
    let server = serve(&db.url(), 0, server::pipeline_choice::default_pipeline(), None).await;
    let addr = server.addr;
    let mut interpenetrating = example("square-4in1.json");
    interpenetrating["cell"]["instances"][1]["position"] = json!([2.5, 0, 0]);
    let mut negative = example("square-4in1.json");
    negative["elements"]["flat"]["minor_radius"] = json!(-0.5);
    for (spec, field) in [(interpenetrating, "spec.cell.instances"), (negative, "spec.elements.flat.minor_radius")] {
        let reply = post_json(addr, "/v1/materials", &json!({ "spec": spec }), None).await;
        assert_eq!(reply.status, 422, "{}", reply.text());
        let (code, got_field) = reply.error();
        assert_eq!(code, "invalid_input", "{}", reply.text());
        assert!(got_field.as_deref().is_some_and(|f| f.starts_with(field)), "{field}: {}", reply.text());
    }
    assert_eq!(get(addr, "/v1/materials").await.json()["materials"], json!([]));
    server.stop().await.unwrap();
}
