//! Boundary meshes from analytic point sets: validity, vertices, convergence, errors.

use super::*;
use crate::mesh_io::parse_obj;
use std::f64::consts::PI;

/// `n` nearly uniform unit directions (Fibonacci lattice).
fn fibonacci_directions(n: usize) -> Vec<Vector3<f64>> {
    let golden = PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

fn ellipsoid(centre: Vector3<f64>, semi_axes: Vector3<f64>, n: usize) -> Vec<Vector3<f64>> {
    fibonacci_directions(n).iter().map(|u| centre + u.component_mul(&semi_axes)).collect()
}

/// An `m × m` grid on each face of the box [low, high]: with `on_edges`, the grid
/// spans the whole face (edges and corners repeat); otherwise it takes the cell
/// centres, so no sample lies on a box edge.
fn box_surface(low: Vector3<f64>, high: Vector3<f64>, m: usize, on_edges: bool) -> Vec<Vector3<f64>> {
    let fraction = |i: usize| {
        if on_edges {
            i as f64 / (m - 1) as f64
        } else {
            (i as f64 + 0.5) / m as f64
        }
    };
    let mut points = Vec::new();
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [low[axis], high[axis]] {
            for i in 0..m {
                for j in 0..m {
                    let mut p = Vector3::zeros();
                    p[axis] = side;
                    // (1 − t)·low + t·high is exact at both ends, so repeated
                    // edge and corner samples are bitwise equal.
                    let (s, t) = (fraction(i), fraction(j));
                    p[u] = (1.0 - s) * low[u] + s * high[u];
                    p[v] = (1.0 - t) * low[v] + t * high[v];
                    points.push(p);
                }
            }
        }
    }
    points
}

fn every_edge_shared_by_two(mesh: &BoundaryMesh) -> bool {
    let mut count = std::collections::HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    count.values().all(|&n| n == 2)
}

/// The asserted invariants of a good boundary, independent of `check`.
fn assert_valid(mesh: &BoundaryMesh) {
    mesh.check().unwrap();
    assert!(every_edge_shared_by_two(mesh));
    assert!(mesh.volume() > 0.0);
    // Origin inside: the cone over every triangle has positive volume.
    assert!(mesh.triangles.iter().all(|t| {
        let [a, b, c] = t.map(|i| mesh.vertices[i]);
        a.dot(&b.cross(&c)) > 0.0
    }));
    // Every sampled point is a vertex (each lies on the hull of the directions).
    assert!(mesh.points.iter().all(|p| mesh.vertices.contains(p)));
}

fn relative_volume_errors(exact: f64, meshes: &[BoundaryMesh]) -> Vec<f64> {
    meshes.iter().map(|m| (m.volume() - exact).abs() / exact).collect()
}

#[test]
fn sphere_meshes_are_valid_and_converge() {
    let radius = 0.05;
    let meshes: Vec<BoundaryMesh> = [100, 400, 1600]
        .iter()
        .map(|&n| {
            let points: Vec<_> = fibonacci_directions(n).iter().map(|u| u * radius).collect();
            build_boundary(StrainSpace::Stretch, &points).unwrap()
        })
        .collect();
    for (mesh, n) in meshes.iter().zip([100, 400, 1600]) {
        assert_valid(mesh);
        assert_eq!(mesh.vertices.len(), n);
        assert_eq!(mesh.triangles.len(), 2 * n - 4);
        assert_eq!((mesh.merged_points, mesh.inside_points), (0, 0));
    }
    let errors = relative_volume_errors(4.0 / 3.0 * PI * radius.powi(3), &meshes);
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 5e-3, "{errors:?}");
}

#[test]
fn box_meshes_are_valid_and_converge() {
    let (low, high) = (Vector3::new(-0.02, -0.03, -0.01), Vector3::new(0.05, 0.04, 0.012));
    let size = high - low;
    let exact = size.x * size.y * size.z;
    let sizes = [4, 8, 16];
    // Samples on every box edge: the radial triangulation reproduces the box.
    for m in sizes {
        let mesh = build_boundary(StrainSpace::Stretch, &box_surface(low, high, m, true)).unwrap();
        assert_valid(&mesh);
        // 6 m² samples; the 12 edges of m points each and the 8 corners repeat.
        let distinct = 6 * m * m - 12 * m + 8;
        assert_eq!(mesh.vertices.len(), distinct);
        assert_eq!(mesh.merged_points, 6 * m * m - distinct);
        assert!((mesh.volume() - exact).abs() < 1e-12 * exact);
    }
    // Cell centres only: triangles cut the box edges, less so as the grid refines.
    let meshes: Vec<BoundaryMesh> = sizes
        .iter()
        .map(|&m| build_boundary(StrainSpace::Stretch, &box_surface(low, high, m, false)).unwrap())
        .collect();
    for (mesh, m) in meshes.iter().zip(sizes) {
        assert_valid(mesh);
        assert_eq!(mesh.vertices.len(), 6 * m * m);
    }
    let errors = relative_volume_errors(exact, &meshes);
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 0.01, "{errors:?}");
}

#[test]
fn anisotropic_ellipsoid_meshes_are_valid_and_converge() {
    let (centre, semi) = (Vector3::new(0.1, -0.2, 0.05), Vector3::new(1.0, 0.4, 0.15));
    let meshes: Vec<BoundaryMesh> = [100, 400, 1600]
        .iter()
        .map(|&n| build_boundary(StrainSpace::Bend, &ellipsoid(centre, semi, n)).unwrap())
        .collect();
    for mesh in &meshes {
        assert_valid(mesh);
        assert_eq!((mesh.axes.clone(), mesh.units.as_str()), (StrainSpace::Bend.axes(), "1/mm"));
    }
    let errors = relative_volume_errors(4.0 / 3.0 * PI * semi.x * semi.y * semi.z, &meshes);
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 5e-3, "{errors:?}");
}

#[test]
fn a_dent_is_kept_and_a_point_behind_another_is_merged() {
    let mut points: Vec<_> = fibonacci_directions(200).iter().map(|u| u * 0.05).collect();
    let dent = Vector3::new(1.0, 1.0, 1.0).normalize() * 0.02;
    let behind = points[17] * 0.5;
    points.push(dent);
    points.push(behind);
    let mesh = build_boundary(StrainSpace::Stretch, &points).unwrap();
    mesh.check().unwrap();
    assert!(mesh.vertices.contains(&dent));
    assert!(!mesh.vertices.contains(&behind));
    assert_eq!(mesh.vertices.len(), 201);
    assert_eq!(mesh.merged_points, 1);
}

#[test]
fn bad_point_sets_are_errors() {
    let sphere: Vec<_> = fibonacci_directions(50).iter().map(|u| u * 0.05).collect();
    let upper: Vec<_> = sphere.iter().map(|p| Vector3::new(p.x, p.y, p.z.abs() + 0.01)).collect();
    assert_eq!(build_boundary(StrainSpace::Stretch, &upper), Err(BoundaryError::OriginOutside));
    let closed_half: Vec<_> = sphere.iter().map(|p| Vector3::new(p.x, p.y, p.z.abs())).collect();
    assert_eq!(build_boundary(StrainSpace::Stretch, &closed_half), Err(BoundaryError::OriginOutside));
    let mut with_nan = sphere.clone();
    with_nan[7].y = f64::NAN;
    assert_eq!(build_boundary(StrainSpace::Stretch, &with_nan), Err(BoundaryError::NotFinite { index: 7 }));
    assert_eq!(build_boundary(StrainSpace::Bend, &sphere[..3]), Err(BoundaryError::TooFewPoints { found: 3 }));
    let one_ray: Vec<_> = (1..6).map(|k| Vector3::new(1.0, 2.0, 3.0) * k as f64).collect();
    assert!(matches!(build_boundary(StrainSpace::Bend, &one_ray), Err(BoundaryError::TooFewPoints { found: 1 })));
    let mut with_origin = sphere.clone();
    with_origin[3] = Vector3::zeros();
    assert_eq!(build_boundary(StrainSpace::Stretch, &with_origin), Err(BoundaryError::AtOrigin { index: 3 }));
    let in_plane: Vec<_> = sphere.iter().map(|p| Vector3::new(p.x, p.y, 0.0)).collect();
    assert_eq!(build_boundary(StrainSpace::Stretch, &in_plane), Err(BoundaryError::ZeroRange { axis: "Exy".into() }));
    let tilted_plane: Vec<_> = sphere.iter().map(|p| Vector3::new(p.x, p.y, -p.x - p.y)).collect();
    assert_eq!(build_boundary(StrainSpace::Stretch, &tilted_plane), Err(BoundaryError::Flat));
    let message = BoundaryError::OriginOutside.to_string();
    assert!(message.contains("half-space"), "{message}");
}

fn small_sphere() -> BoundaryMesh {
    let points: Vec<_> = fibonacci_directions(60).iter().map(|u| u * 0.05).collect();
    build_boundary(StrainSpace::Stretch, &points).unwrap()
}

fn invalid_message(mesh: &BoundaryMesh) -> String {
    match mesh.check() {
        Err(BoundaryError::InvalidMesh(message)) => message,
        other => panic!("expected an invalid mesh, got {other:?}"),
    }
}

#[test]
fn check_rejects_broken_meshes() {
    let good = small_sphere();
    let mut flipped = good.clone();
    flipped.triangles[5].swap(0, 1);
    assert!(invalid_message(&flipped).contains("runs the same way"));
    let mut open = good.clone();
    open.triangles.pop();
    assert!(invalid_message(&open).contains("not closed"));
    let mut shifted = good.clone();
    shifted.vertices.iter_mut().for_each(|v| v.x += 0.08);
    assert!(invalid_message(&shifted).contains("does not face away from the origin"));
    let mut inverted = good.clone();
    inverted.triangles.iter_mut().for_each(|t| t.swap(0, 1));
    assert!(invalid_message(&inverted).contains("does not face away from the origin"));
    let mut twice = good.clone();
    let offset = good.vertices.len();
    twice.vertices.extend(good.vertices.iter().map(|v| v * 1.5));
    twice.triangles.extend(good.triangles.iter().map(|t| t.map(|i| i + offset)));
    assert!(invalid_message(&twice).contains("winds 2.000000 times"));
    let mut wrong_axes = good.clone();
    wrong_axes.space = StrainSpace::Bend;
    assert!(invalid_message(&wrong_axes).contains("do not match"));
}

#[test]
fn exports_round_trip() {
    let mesh = small_sphere();
    let parsed = parse_obj(&mesh.to_obj()).unwrap();
    assert_eq!((parsed.vertices, parsed.triangles), (mesh.vertices.clone(), mesh.triangles.clone()));
    let ply = mesh.to_ply();
    assert!(ply.starts_with("ply\nformat ascii 1.0\ncomment dim stretch boundary: axes Exx Eyy Exy in 1\n"));
    assert!(ply.contains(&format!("element vertex {}\n", mesh.vertices.len())));
    let json = mesh.to_json();
    assert_eq!(json["space"], "stretch");
    assert_eq!(json["axes"][2], "Exy");
    assert_eq!(BoundaryMesh::from_json(&json).unwrap(), mesh);
    let mut bad = json.clone();
    bad["triangles"].as_array_mut().unwrap().pop();
    assert!(matches!(BoundaryMesh::from_json(&bad), Err(BoundaryError::InvalidMesh(_))));
    let mut not_a_mesh = json;
    not_a_mesh["space"] = "twist".into();
    assert!(matches!(BoundaryMesh::from_json(&not_a_mesh), Err(BoundaryError::Json(_))));
}

#[test]
fn bounding_box_diagonal_of_a_box() {
    let (low, high) = (Vector3::new(-0.02, -0.03, -0.01), Vector3::new(0.05, 0.04, 0.012));
    let mesh = build_boundary(StrainSpace::Stretch, &box_surface(low, high, 3, true)).unwrap();
    assert!((mesh.bounding_box_diagonal() - (high - low).norm()).abs() < 1e-15);
}
