//! The rest shape of a flat sheet: nodes in the world xy plane (metres) and
//! triangles ordered counter-clockwise seen from +z, so the sheet's +normal (the
//! material's +z side) is world +z at rest.

use crate::mesh_io::TriangleMesh;
use crate::shell::ShellError;
use nalgebra::Vector3;

/// A flat triangle mesh of the sheet at rest. Positions in metres, `z = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct SheetMesh {
    /// Rest positions (m), all with `z = 0`.
    pub nodes: Vec<Vector3<f64>>,
    /// Counter-clockwise (seen from +z) triangles of node indices.
    pub triangles: Vec<[usize; 3]>,
}

fn signed_area(nodes: &[Vector3<f64>], t: &[usize; 3]) -> f64 {
    let (a, b, c) = (nodes[t[0]], nodes[t[1]], nodes[t[2]]);
    0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x))
}

impl SheetMesh {
    /// A disk of the given radius (m) with `rings` concentric rings of nodes:
    /// ring k has 6k nodes, so there are `1 + 3·rings·(rings+1)` nodes and
    /// `6·rings²` triangles (8 rings: the paper's 217 nodes and 384 faces, Fig. 9).
    pub fn disk(radius: f64, rings: usize) -> Result<Self, ShellError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(ShellError::Input(format!("disk radius must be positive, got {radius}")));
        }
        if rings == 0 {
            return Err(ShellError::Input("a disk needs at least one ring".into()));
        }
        let mut nodes = vec![Vector3::zeros()];
        let ring_start = |k: usize| if k == 0 { 0 } else { 1 + 3 * k * (k - 1) };
        for k in 1..=rings {
            let r = radius * k as f64 / rings as f64;
            for j in 0..6 * k {
                let angle = std::f64::consts::TAU * j as f64 / (6 * k) as f64;
                nodes.push(Vector3::new(r * angle.cos(), r * angle.sin(), 0.0));
            }
        }
        let mut triangles = Vec::with_capacity(6 * rings * rings);
        for k in 1..=rings {
            let outer = |m: usize| ring_start(k) + m % (6 * k);
            let inner = |m: usize| {
                if k == 1 {
                    0
                } else {
                    ring_start(k - 1) + m % (6 * (k - 1))
                }
            };
            for sector in 0..6 {
                for m in 0..k {
                    triangles.push([outer(sector * k + m), outer(sector * k + m + 1), inner(sector * (k - 1) + m)]);
                }
                for m in 0..k - 1 {
                    let i = sector * (k - 1) + m;
                    triangles.push([inner(i), outer(sector * k + m + 1), inner(i + 1)]);
                }
            }
        }
        Self::oriented(nodes, triangles)
    }

    /// A `width × height` rectangle (m) centred on the origin, `nx × ny` cells,
    /// each cell split along alternating diagonals.
    pub fn rectangle(width: f64, height: f64, nx: usize, ny: usize) -> Result<Self, ShellError> {
        if !(width.is_finite() && width > 0.0 && height.is_finite() && height > 0.0) {
            return Err(ShellError::Input(format!("rectangle size must be positive, got {width} × {height}")));
        }
        if nx == 0 || ny == 0 {
            return Err(ShellError::Input("a rectangle needs at least one cell in each direction".into()));
        }
        let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
        for j in 0..=ny {
            for i in 0..=nx {
                let x = width * (i as f64 / nx as f64 - 0.5);
                let y = height * (j as f64 / ny as f64 - 0.5);
                nodes.push(Vector3::new(x, y, 0.0));
            }
        }
        let id = |i: usize, j: usize| j * (nx + 1) + i;
        let mut triangles = Vec::with_capacity(2 * nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if (i + j) % 2 == 0 {
                    triangles.push([a, b, c]);
                    triangles.push([a, c, d]);
                } else {
                    triangles.push([a, b, d]);
                    triangles.push([b, c, d]);
                }
            }
        }
        Self::oriented(nodes, triangles)
    }

    /// A sheet from a flat triangle mesh already in metres (scale it first).
    /// The mesh must lie in a plane `z = const` (it is moved to `z = 0`) and be
    /// consistently oriented; clockwise meshes are reversed.
    pub fn from_mesh(mesh: &TriangleMesh) -> Result<Self, ShellError> {
        if mesh.vertices.is_empty() || mesh.triangles.is_empty() {
            return Err(ShellError::Input("the sheet mesh is empty".into()));
        }
        let z0 = mesh.vertices[0].z;
        let extent = mesh
            .vertices
            .iter()
            .map(|v| (v.x - mesh.vertices[0].x).abs().max((v.y - mesh.vertices[0].y).abs()))
            .fold(0.0, f64::max);
        if mesh.vertices.iter().any(|v| (v.z - z0).abs() > 1e-9 * extent.max(1e-12)) {
            return Err(ShellError::Input("the sheet mesh must be flat, in a plane z = const".into()));
        }
        for t in &mesh.triangles {
            if t.iter().any(|&i| i >= mesh.vertices.len()) {
                return Err(ShellError::Input("a sheet triangle refers to a missing vertex".into()));
            }
        }
        let nodes = mesh.vertices.iter().map(|v| Vector3::new(v.x, v.y, 0.0)).collect();
        Self::oriented(nodes, mesh.triangles.clone())
    }

    /// Orients all triangles counter-clockwise; rejects degenerate triangles and
    /// meshes whose triangles disagree on orientation.
    fn oriented(nodes: Vec<Vector3<f64>>, mut triangles: Vec<[usize; 3]>) -> Result<Self, ShellError> {
        let areas: Vec<f64> = triangles.iter().map(|t| signed_area(&nodes, t)).collect();
        let largest = areas.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
        if let Some(index) = areas.iter().position(|a| a.abs() <= 1e-12 * largest) {
            return Err(ShellError::Input(format!("sheet triangle {index} is degenerate (zero area)")));
        }
        let positive = areas.iter().filter(|a| **a > 0.0).count();
        if positive != 0 && positive != areas.len() {
            return Err(ShellError::Input("sheet triangles are not consistently oriented".into()));
        }
        if positive == 0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        Ok(Self { nodes, triangles })
    }

    /// Total rest area (m²).
    pub fn area(&self) -> f64 {
        self.triangles.iter().map(|t| signed_area(&self.nodes, t)).sum()
    }

    /// The index of the node nearest to the rest position `(x, y)` (m).
    pub fn nearest_node(&self, x: f64, y: f64) -> usize {
        let mut best = (0, f64::INFINITY);
        for (i, p) in self.nodes.iter().enumerate() {
            let d = (p.x - x).powi(2) + (p.y - y).powi(2);
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    /// The length of the rest bounding box's diagonal (m).
    pub fn diagonal(&self) -> f64 {
        let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
        for p in &self.nodes {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        (hi - lo).norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disk_with_eight_rings_is_the_papers_mesh() {
        let disk = SheetMesh::disk(0.014, 8).unwrap();
        assert_eq!(disk.nodes.len(), 217);
        assert_eq!(disk.triangles.len(), 384);
        // The inscribed 48-gon of the outer ring: area slightly below π R².
        let polygon = 0.5 * 48.0 * 0.014_f64.powi(2) * (std::f64::consts::TAU / 48.0).sin();
        assert!((disk.area() - polygon).abs() < 1e-12);
        assert!(disk.triangles.iter().all(|t| signed_area(&disk.nodes, t) > 0.0));
    }

    #[test]
    fn rectangle_counts_and_area() {
        let sheet = SheetMesh::rectangle(0.2, 0.1, 4, 3).unwrap();
        assert_eq!(sheet.nodes.len(), 20);
        assert_eq!(sheet.triangles.len(), 24);
        assert!((sheet.area() - 0.02).abs() < 1e-15);
        assert_eq!(sheet.nearest_node(0.1, 0.05), 19);
    }

    #[test]
    fn clockwise_mesh_is_reversed_and_bad_input_is_named() {
        let mesh = TriangleMesh {
            vertices: vec![Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 1.0, 1.0), Vector3::new(1.0, 0.0, 1.0)],
            triangles: vec![[0, 1, 2]],
        };
        let sheet = SheetMesh::from_mesh(&mesh).unwrap();
        assert_eq!(sheet.triangles, vec![[0, 2, 1]]);
        assert_eq!(sheet.nodes[0].z, 0.0);
        let mut bent = mesh.clone();
        bent.vertices[2].z = 1.5;
        assert!(matches!(SheetMesh::from_mesh(&bent), Err(ShellError::Input(m)) if m.contains("flat")));
        assert!(SheetMesh::disk(-1.0, 3).is_err());
        assert!(SheetMesh::rectangle(1.0, 1.0, 0, 2).is_err());
    }
}
