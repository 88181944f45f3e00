//! One test per validation rule: each bad input gives an error naming its field.

use super::limits::{
    MAX_DESCRIPTION_CHARS, MAX_ELEMENTS, MAX_INSTANCES_PER_CELL, MAX_NAME_CHARS, MAX_PARTS_PER_ELEMENT, MAX_SEGMENTS,
    MAX_VERTICES_PER_CELL, MAX_VERTICES_PER_ELEMENT,
};
use super::spec::{ElementSpec, InstanceSpec};
use super::{MaterialSpec, ValidationErrors};
use serde_json::{json, Value};

fn square() -> Value {
    serde_json::from_str(include_str!("../../../examples/square-4in1.json")).unwrap()
}

fn spec(value: &Value) -> MaterialSpec {
    MaterialSpec::from_json(&value.to_string()).unwrap()
}

fn errors(value: &Value) -> ValidationErrors {
    spec(value).validate().unwrap_err()
}

/// The fields of the errors, in order.
fn fields(value: &Value) -> Vec<String> {
    errors(value).0.into_iter().map(|e| e.field).collect()
}

#[test]
fn the_square_example_validates() {
    let m = spec(&square()).validate().unwrap();
    assert_eq!(m.shape_names, ["flat", "link"]);
    assert_eq!(m.instances.len(), 3);
    assert!((m.instances[1].rotation * nalgebra::Vector3::y() - nalgebra::Vector3::z()).norm() < 1e-15);
}

#[test]
fn json_errors_name_field_and_line() {
    let text = "{\"name\": \"x\",\n \"elements\": {\"flat\": {\"type\": \"torus\", \"major_radius\": 2.5}},\n \"cell\": {\"lattice\": [[1,0],[0,1]], \"instances\": []}}";
    let e = MaterialSpec::from_json(text).unwrap_err();
    assert!(e.message.starts_with("elements.flat"), "{}", e.message);
    assert!(e.message.contains("minor_radius") && e.message.contains("line 2"), "{}", e.message);
    let e = MaterialSpec::from_json(
        "{\"name\": \"x\", \"elements\": {}, \"cell\": {\"lattice\": [[1,0],[0,1]], \"instances\": [], \"extra\": 1}}",
    )
    .unwrap_err();
    assert!(e.message.contains("extra"), "{}", e.message);
    let e = MaterialSpec::from_json("{\"name\": \"x\", \"elements\": {\"a\": {\"type\": \"sphere\"}}, \"cell\": {\"lattice\": [[1,0],[0,1]], \"instances\": []}}").unwrap_err();
    assert!(e.message.contains("sphere"), "{}", e.message);
}

#[test]
fn spec_round_trips_through_json() {
    let original = spec(&square());
    assert_eq!(MaterialSpec::from_json(&original.to_json()).unwrap(), original);
}

#[test]
fn non_positive_and_non_finite_sizes() {
    let mut v = square();
    v["elements"]["flat"]["minor_radius"] = json!(-0.5);
    v["elements"]["link"]["major_radius"] = json!(0.0);
    assert_eq!(fields(&v), ["elements.flat.minor_radius", "elements.link.major_radius"]);
    // JSON has no NaN, but a spec built in code can.
    let mut s = spec(&square());
    s.elements.insert("flat".into(), ElementSpec::HexPlate { circumradius: f64::NAN, thickness: 1.0 });
    let e = s.validate().unwrap_err();
    assert_eq!(e.0[0].field, "elements.flat.circumradius");
    assert!(e.0[0].message.contains("finite"));
}

#[test]
fn self_intersecting_torus() {
    let mut v = square();
    v["elements"]["flat"]["minor_radius"] = json!(2.5);
    let e = errors(&v);
    assert_eq!(e.0[0].field, "elements.flat.minor_radius");
    assert!(e.0[0].message.contains("less than major_radius"));
}

#[test]
fn degenerate_lattice() {
    let mut v = square();
    v["cell"]["lattice"] = json!([[7.0, 0.0], [14.0, 0.001]]);
    assert_eq!(fields(&v), ["cell.lattice"]);
    v["cell"]["lattice"] = json!([[0.0, 0.0], [0.0, 7.0]]);
    assert_eq!(fields(&v), ["cell.lattice[0]"]);
}

#[test]
fn unknown_element_name() {
    let mut v = square();
    v["cell"]["instances"][2]["element"] = json!("lnk");
    let e = errors(&v);
    assert_eq!(e.0[0].field, "cell.instances[2].element");
    assert!(e.0[0].message.contains("\"lnk\"") && e.0[0].message.contains("flat, link"));
}

#[test]
fn zero_instances() {
    let mut v = square();
    v["cell"]["instances"] = json!([]);
    assert_eq!(fields(&v), ["cell.instances"]);
}

#[test]
fn bad_rotation_axis() {
    let mut v = square();
    v["cell"]["instances"][1]["rotation"]["axis"] = json!([0, 0, 0]);
    assert_eq!(fields(&v), ["cell.instances[1].rotation.axis"]);
}

#[test]
fn units_other_than_mm() {
    let mut v = square();
    v["units"] = json!("inch");
    assert_eq!(fields(&v), ["units"]);
}

fn with_mesh(obj: &str) -> Value {
    let mut v = square();
    v["elements"]["flat"] = json!({"type": "mesh", "obj": obj});
    v
}

const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n\
f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";

#[test]
fn open_mesh() {
    let obj = CUBE_OBJ.rsplit_once("f 2 4 8 6").unwrap().0;
    let e = errors(&with_mesh(obj));
    assert_eq!(e.0[0].field, "elements.flat.obj");
    assert!(e.0[0].message.contains("open"));
}

#[test]
fn inverted_mesh() {
    let obj = CUBE_OBJ
        .replace("f 1 3 4 2", "f 2 4 3 1")
        .replace("f 5 6 8 7", "f 7 8 6 5")
        .replace("f 1 2 6 5", "f 5 6 2 1")
        .replace("f 3 7 8 4", "f 4 8 7 3")
        .replace("f 1 5 7 3", "f 3 7 5 1")
        .replace("f 2 4 8 6", "f 6 8 4 2");
    let e = errors(&with_mesh(&obj));
    assert_eq!(e.0[0].field, "elements.flat.obj");
    assert!(e.0[0].message.contains("inverted"), "{}", e.0[0].message);
}

#[test]
fn non_manifold_mesh() {
    // The cube plus a fin glued on edge 1–2: that edge is in three faces... and the fin's free edges are open.
    let obj = format!("{CUBE_OBJ}v 0.5 -1 0\nf 1 2 9\nf 2 1 9\n");
    let e = errors(&with_mesh(&obj));
    assert!(e.0.iter().any(|e| e.field == "elements.flat.obj" && e.message.contains("non-manifold")), "{e}");
}

#[test]
fn mesh_in_stl_base64_and_bad_base64() {
    use base64::Engine as _;
    let mesh = crate::mesh_io::parse_obj(CUBE_OBJ).unwrap();
    let mut ascii = String::from("solid cube\n");
    for t in &mesh.triangles {
        ascii.push_str("facet normal 0 0 0\nouter loop\n");
        for &i in t {
            let p = mesh.vertices[i];
            ascii.push_str(&format!("vertex {} {} {}\n", p.x, p.y, p.z));
        }
        ascii.push_str("endloop\nendfacet\n");
    }
    let mut v = square();
    v["elements"]["cube"] =
        json!({"type": "mesh", "stl_base64": base64::engine::general_purpose::STANDARD.encode(ascii)});
    v["cell"]["instances"].as_array_mut().unwrap().push(json!({"element": "cube", "position": [1, 1, 5]}));
    let m = spec(&v).validate().unwrap();
    assert!((m.shapes[m.shape_names.iter().position(|n| n == "cube").unwrap()].volume - 1.0).abs() < 1e-15);
    v["elements"]["cube"]["stl_base64"] = json!("not base64!");
    assert_eq!(fields(&v), ["elements.cube.stl_base64"]);
    v["elements"]["cube"] = json!({"type": "mesh"});
    assert_eq!(fields(&v), ["elements.cube"]);
}

#[test]
fn limits_on_instances_and_segments() {
    let mut v = square();
    v["elements"]["flat"]["segments"] = json!(MAX_SEGMENTS + 1);
    assert_eq!(fields(&v), ["elements.flat.segments"]);
    let mut s = spec(&square());
    let one = s.cell.instances[0].clone();
    s.cell.instances = vec![InstanceSpec { ..one }; MAX_INSTANCES_PER_CELL + 1];
    let e = s.validate().unwrap_err();
    assert_eq!(e.0[0].field, "cell.instances");
    assert!(e.0[0].message.contains("limit"));
}

#[test]
fn limits_on_extent_and_triangles() {
    let mut v = square();
    v["elements"]["flat"]["major_radius"] = json!(2000.0);
    assert_eq!(fields(&v), ["elements.flat.major_radius"]);
    let mut v = square();
    v["elements"]["flat"] = json!({"type": "tube", "curve": {"type": "circle", "radius": 2.5},
        "cross_section": {"semi_axes": [0.5, 0.4]}, "segments": 2000, "segments_around": 30});
    let e = errors(&v);
    assert_eq!(e.0[0].field, "elements.flat");
    assert!(e.0[0].message.contains("triangles"), "{e}");
}

#[test]
fn the_work_of_a_spec_is_bounded_before_it_is_built() {
    // A composite of 1,000 finely sampled tori: too many parts and vertices for one element.
    let torus = json!({"element": {"type": "torus", "major_radius": 2.5, "minor_radius": 0.5, "segments": 4096}});
    let mut v = square();
    v["elements"]["flat"] = json!({"type": "composite", "parts": vec![torus; 1000]});
    let e = errors(&v);
    let fields: Vec<&str> = e.0.iter().map(|e| e.field.as_str()).collect();
    assert_eq!(fields, ["elements.flat.parts", "elements.flat", "cell.instances"], "{e}");
    assert!(e.0[0].message.contains(&format!("1000 parts, more than the limit of {MAX_PARTS_PER_ELEMENT}")));
    assert!(e.0[1].message.contains(&format!("4096000 vertices, more than the limit of {MAX_VERTICES_PER_ELEMENT}")));

    // Each element within its limit, the cell over its own: every instance counts.
    let mut v = square();
    v["elements"]["flat"]["segments"] = json!(MAX_SEGMENTS);
    v["elements"]["link"]["segments"] = json!(MAX_SEGMENTS);
    let instances = v["cell"]["instances"].as_array().unwrap().clone();
    let per_instance = MAX_SEGMENTS;
    let needed = MAX_VERTICES_PER_CELL / per_instance + 1;
    v["cell"]["instances"] = json!(instances.iter().cycle().take(needed).collect::<Vec<_>>());
    let e = errors(&v);
    assert_eq!(e.0.len(), 1, "{e}");
    assert_eq!(e.0[0].field, "cell.instances");
    assert!(e.0[0].message.contains(&format!("{} vertices in all", needed * per_instance)), "{e}");

    // Elliptical tubes count segments along times around.
    let mut v = square();
    v["elements"]["flat"] = json!({"type": "tube", "curve": {"type": "circle", "radius": 2.5},
        "cross_section": {"semi_axes": [0.5, 0.4]}, "segments": 4096, "segments_around": 32});
    assert!(errors(&v).0[0].message.contains(&format!("{} vertices", 4096 * 32)));
}

#[test]
fn sizes_have_a_lower_bound_and_texts_a_length_cap() {
    let mut v = square();
    v["elements"]["flat"]["minor_radius"] = json!(5e-324);
    let e = errors(&v);
    assert_eq!(e.0[0].field, "elements.flat.minor_radius", "{e}");
    assert!(e.0[0].message.contains("below the smallest size"), "{e}");
    let mut v = square();
    v["elements"]["flat"] = json!({"type": "tube", "curve": {"type": "circle", "radius": 2.5},
        "cross_section": {"radius": 1e-9}});
    assert_eq!(fields(&v), ["elements.flat.cross_section.radius"]);

    let mut v = square();
    v["name"] = json!("n".repeat(MAX_NAME_CHARS + 1));
    v["description"] = json!("d".repeat(MAX_DESCRIPTION_CHARS + 1));
    assert_eq!(fields(&v), ["name", "description"]);

    let mut v = square();
    for k in 0..MAX_ELEMENTS {
        v["elements"][format!("spare{k}")] = v["elements"]["flat"].clone();
    }
    assert_eq!(fields(&v), ["elements"]);
}

#[test]
fn interpenetration_in_the_cell() {
    let mut v = square();
    // The link moved to the flat ring's centre, lifted: it crosses the flat's tube
    // near x = ±2.45, 0.05 mm from its centreline.
    v["cell"]["instances"][1]["position"] = json!([0, 0, 0.5]);
    let e = errors(&v);
    assert!(
        e.0.iter().any(|e| e.field == "cell.instances[1]" && e.message == "interpenetrates instance 0 at rest"),
        "{e}"
    );
}

#[test]
fn interpenetration_with_a_periodic_image_only() {
    let mut v = square();
    // A lattice too short along x: flat rings overlap their own images, nothing else changes in the cell.
    v["cell"]["lattice"] = json!([[5.5, 0.0], [0.0, 7.0]]);
    let e = errors(&v);
    assert!(e.0.iter().all(|e| e.message.contains("lattice offset")), "{e}");
    assert!(
        e.0.iter()
            .any(|e| e.field == "cell.instances[0]"
                && e.message.contains("image of instance 0 at lattice offset [1, 0]")),
        "{e}"
    );
}

#[test]
fn every_problem_is_reported_at_once() {
    let mut v = square();
    v["units"] = json!("cm");
    v["elements"]["flat"]["minor_radius"] = json!(0.0);
    v["cell"]["lattice"] = json!([[1.0, 0.0], [2.0, 0.0]]);
    v["cell"]["instances"][0]["element"] = json!("nope");
    assert_eq!(fields(&v), ["units", "elements.flat.minor_radius", "cell.lattice", "cell.instances[0].element"]);
    assert!(errors(&v).to_string().contains("units: only \"mm\" is supported, got \"cm\"; elements.flat.minor_radius"));
}

#[test]
fn neighbour_offsets_and_rotation_helpers() {
    let m = spec(&square()).validate().unwrap();
    let offsets = m.neighbour_offsets();
    // Cell box spans x, y ∈ [−3, 6.5] (with radii): images up to one cell away touch it.
    assert_eq!(offsets, [[-1, -1], [-1, 0], [-1, 1], [0, -1], [0, 1], [1, -1], [1, 0], [1, 1]]);
    let w = m.instance_world_vertices(1, [1, -1]);
    assert!((w[0] - nalgebra::Vector3::new(3.5 + 2.5 + 7.0, -7.0, 0.0)).norm() < 1e-12);
    let r = m.rotated_in_plane(std::f64::consts::FRAC_PI_2);
    assert!((r.lattice[0] - nalgebra::Vector2::new(0.0, 7.0)).norm() < 1e-12);
    let wr = r.instance_world_vertices(1, [1, -1]);
    assert!((wr[0] - nalgebra::Vector3::new(7.0, 13.0, 0.0)).norm() < 1e-12);
}
