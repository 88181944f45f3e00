//! Closed triangle meshes as element shapes (uploaded meshes, plates, elliptical
//! tubes), after checking that they bound a solid.

use super::error::{Problems, ShapeError};
use super::mass::mesh_volume_and_centroid;
use super::ElementShape;
use crate::mesh_io::TriangleMesh;
use nalgebra::Vector3;
use robust::{orient2d, Coord};
use std::collections::HashMap;

/// The three corners are collinear (exactly: all three coordinate-plane
/// projections have zero signed area by Shewchuk's orient2d).
fn collinear(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> bool {
    [(0, 1), (1, 2), (0, 2)].iter().all(|&(i, j)| {
        orient2d(Coord { x: a[i], y: a[j] }, Coord { x: b[i], y: b[j] }, Coord { x: c[i], y: c[j] }) == 0.0
    })
}

/// Records a problem of a kind found `count` times, quoting the first instance.
fn report(problems: &mut Problems, count: usize, what: &str, example: String) {
    if count > 0 {
        problems.add("", format!("{what}: {count} found (first: {example})"));
    }
}

/// Builds the shape of a closed solid bounded by `mesh` (element frame = the
/// mesh's own coordinates, mm). Vertices used by no face are dropped; vertices,
/// edges and faces carry radius 0. Volume and centre of mass are exact for the
/// mesh (divergence theorem).
///
/// The mesh must be closed (every edge in exactly two faces), edge- and
/// vertex-manifold (each vertex's faces form one fan), consistently oriented
/// (each shared edge traversed once each way), outward (positive signed volume)
/// and free of degenerate faces (repeated or exactly collinear corners). Every
/// kind of violation is reported with a count and a first example; problems
/// have an empty parameter name (they concern the mesh as a whole).
pub fn mesh_shape(mesh: &TriangleMesh) -> Result<ElementShape, ShapeError> {
    let mut problems = Problems::default();
    if mesh.triangles.is_empty() {
        problems.add("", "the mesh has no faces");
        problems.finish()?;
    }
    if let Some((f, t)) = mesh.triangles.iter().enumerate().find(|(_, t)| t.iter().any(|&i| i >= mesh.vertices.len())) {
        problems
            .add("", format!("face {f} refers to vertex {} of {}", t.iter().max().unwrap_or(&0), mesh.vertices.len()));
        problems.finish()?;
    }
    let v = &mesh.vertices;
    let degenerate: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&f| {
            let [a, b, c] = mesh.triangles[f];
            a == b || b == c || a == c || collinear(&v[a], &v[b], &v[c])
        })
        .collect();
    report(
        &mut problems,
        degenerate.len(),
        "degenerate faces (repeated or collinear corners)",
        degenerate.first().map(|f| format!("face {f}")).unwrap_or_default(),
    );

    // Directed uses of each undirected edge: (face, traversed from low to high index).
    let mut uses: HashMap<[usize; 2], Vec<bool>> = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            uses.entry([a.min(b), a.max(b)]).or_default().push(a < b);
        }
    }
    let mut edges: Vec<[usize; 2]> = uses.keys().copied().collect();
    edges.sort_unstable();
    let open: Vec<&[usize; 2]> = edges.iter().filter(|e| uses[*e].len() == 1).collect();
    let non_manifold: Vec<&[usize; 2]> = edges.iter().filter(|e| uses[*e].len() > 2).collect();
    let flipped: Vec<&[usize; 2]> =
        edges.iter().filter(|e| uses[*e].len() == 2 && uses[*e][0] == uses[*e][1]).collect();
    let name = |e: Option<&&[usize; 2]>| e.map(|e| format!("edge {}–{}", e[0], e[1])).unwrap_or_default();
    report(&mut problems, open.len(), "the mesh is open: edges in only one face", name(open.first()));
    report(
        &mut problems,
        non_manifold.len(),
        "the mesh is non-manifold: edges in more than two faces",
        name(non_manifold.first()),
    );
    report(
        &mut problems,
        flipped.len(),
        "the mesh is inconsistently oriented: edges traversed the same way by both faces",
        name(flipped.first()),
    );
    if problems.is_empty() {
        let pinched = pinched_vertices(mesh);
        report(
            &mut problems,
            pinched.len(),
            "the mesh is non-manifold: vertices whose faces form more than one fan",
            pinched.first().map(|i| format!("vertex {i}")).unwrap_or_default(),
        );
    }
    problems.finish()?;

    // Keep only vertices that faces use, in their original order.
    let mut used = vec![false; v.len()];
    mesh.triangles.iter().flatten().for_each(|&i| used[i] = true);
    let mut new_index = vec![0; v.len()];
    let mut vertices = Vec::new();
    for (i, _) in used.iter().enumerate().filter(|(_, &u)| u) {
        new_index[i] = vertices.len();
        vertices.push(v[i]);
    }
    let faces: Vec<[usize; 3]> = mesh.triangles.iter().map(|t| t.map(|i| new_index[i])).collect();
    let edges: Vec<[usize; 2]> = edges.iter().map(|e| e.map(|i| new_index[i])).collect();
    let (volume, center_of_mass) = mesh_volume_and_centroid(&vertices, &faces);
    if volume <= 0.0 {
        problems.add(
            "",
            if volume < 0.0 {
                format!("the mesh is inverted (faces oriented inward): signed volume {volume:.6} mm³")
            } else {
                "the mesh encloses no volume".to_string()
            },
        );
    }
    problems.finish()?;
    Ok(ElementShape {
        vertex_radius: vec![0.0; vertices.len()],
        edge_radius: vec![0.0; edges.len()],
        vertices,
        edges,
        faces,
        volume,
        center_of_mass,
    })
}

/// Vertices whose incident faces do not form a single fan (for a closed,
/// consistently oriented, edge-manifold mesh): following, around each vertex,
/// the edge opposite it from face to face must visit all of its faces.
fn pinched_vertices(mesh: &TriangleMesh) -> Vec<usize> {
    // For each vertex: the link edges (next corner → corner after) of its faces.
    let mut link: HashMap<usize, HashMap<usize, usize>> = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            link.entry(t[k]).or_default().insert(t[(k + 1) % 3], t[(k + 2) % 3]);
        }
    }
    let mut pinched: Vec<usize> = link
        .iter()
        .filter(|(_, next)| {
            let start = *next.keys().next().expect("a used vertex has a face");
            let (mut at, mut steps) = (start, 0);
            loop {
                at = next[&at];
                steps += 1;
                if at == start || steps > next.len() {
                    break;
                }
            }
            steps != next.len()
        })
        .map(|(&vertex, _)| vertex)
        .collect();
    pinched.sort_unstable();
    pinched
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> TriangleMesh {
        let vertices =
            (0..8).map(|i| Vector3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64)).collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let triangles = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
        TriangleMesh { vertices, triangles }
    }

    fn messages(mesh: &TriangleMesh) -> String {
        mesh_shape(mesh).unwrap_err().to_string()
    }

    #[test]
    fn cube_volume_and_centroid_are_exact() {
        let mut mesh = cube();
        mesh.vertices.push(Vector3::new(9.0, 9.0, 9.0)); // unused, dropped
        let s = mesh_shape(&mesh).unwrap();
        assert!((s.volume - 1.0).abs() < 1e-15);
        assert!((s.center_of_mass - Vector3::new(0.5, 0.5, 0.5)).norm() < 1e-15);
        assert_eq!((s.vertices.len(), s.edges.len(), s.faces.len()), (8, 18, 12));
    }

    #[test]
    fn open_mesh_is_rejected() {
        let mut mesh = cube();
        mesh.triangles.pop();
        assert!(messages(&mesh).contains("the mesh is open: edges in only one face: 3 found"));
    }

    #[test]
    fn non_manifold_edge_is_rejected() {
        // Two cubes sharing the edge 3–7 (x = y = 1).
        let mut mesh = cube();
        let shift = Vector3::new(1.0, 1.0, 0.0);
        let map = [3, 8, 9, 10, 7, 11, 12, 13];
        for i in [1, 2, 3, 5, 6, 7] {
            mesh.vertices.push(mesh.vertices[i] + shift);
        }
        let extra: Vec<[usize; 3]> = cube().triangles.iter().map(|t| t.map(|i| map[i])).collect();
        mesh.triangles.extend(extra);
        assert!(messages(&mesh).contains("non-manifold: edges in more than two faces: 1 found"));
    }

    #[test]
    fn pinched_vertex_is_rejected() {
        // Two cubes sharing only vertex 7 = (1, 1, 1).
        let mut mesh = cube();
        let base = mesh.vertices.len();
        for i in 1..8 {
            mesh.vertices.push(mesh.vertices[i] + Vector3::new(1.0, 1.0, 1.0));
        }
        let map = |i: usize| if i == 0 { 7 } else { base + i - 1 };
        let extra: Vec<[usize; 3]> = cube().triangles.iter().map(|t| t.map(map)).collect();
        mesh.triangles.extend(extra);
        assert!(messages(&mesh).contains("vertices whose faces form more than one fan: 1 found (first: vertex 7)"));
    }

    #[test]
    fn inverted_and_inconsistent_meshes_are_rejected() {
        let mut mesh = cube();
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
        assert!(messages(&mesh).contains("inverted"));
        let mut mesh = cube();
        mesh.triangles[0].swap(1, 2);
        assert!(messages(&mesh).contains("inconsistently oriented"));
    }

    #[test]
    fn degenerate_face_is_rejected() {
        let mut mesh = cube();
        mesh.vertices.push(Vector3::new(0.5, 0.0, 0.0)); // on edge 0–1
        mesh.triangles.push([0, 8, 1]);
        assert!(messages(&mesh).contains("degenerate faces (repeated or collinear corners): 1 found (first: face 12)"));
        assert!(messages(&TriangleMesh::default()).contains("no faces"));
    }
}
