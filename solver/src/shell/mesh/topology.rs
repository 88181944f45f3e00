//! Edge adjacency of the sheet: the hinges (interior edges with their two
//! opposite vertices) that the shape operator needs, and the boundary nodes.

use crate::shell::ShellError;
use std::collections::HashMap;

/// An interior edge with its two faces, in the layout of [`crate::shell::energy::dihedral`]:
/// `nodes = [x0, x1, x2, x3]`, `(x0, x1, x2)` a counter-clockwise triangle and
/// `(x1, x0, x3)` the other one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hinge {
    /// Node indices `[x0, x1, x2, x3]`.
    pub nodes: [usize; 4],
}

/// Hinges of a sheet and, for every triangle, the hinge at each of its edges
/// (edge `i` is the one opposite corner `i`; `None` on the sheet's boundary).
#[derive(Clone, Debug)]
pub struct SheetTopology {
    /// All interior edges.
    pub hinges: Vec<Hinge>,
    /// `triangle_hinges[t][i]`: the hinge at edge `i` of triangle `t`.
    pub triangle_hinges: Vec<[Option<usize>; 3]>,
    /// `true` for nodes on a boundary edge.
    pub is_boundary_node: Vec<bool>,
}

impl SheetTopology {
    /// Builds the adjacency of a consistently oriented manifold triangle mesh.
    pub fn new(node_count: usize, triangles: &[[usize; 3]]) -> Result<Self, ShellError> {
        // Directed edge (from, to) → (triangle, local edge index).
        let mut directed: HashMap<(usize, usize), (usize, usize)> = HashMap::with_capacity(3 * triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            if tri.iter().any(|&v| v >= node_count) || tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(ShellError::Input(format!("triangle {t} has invalid or repeated node indices")));
            }
            for i in 0..3 {
                let key = (tri[(i + 1) % 3], tri[(i + 2) % 3]);
                if directed.insert(key, (t, i)).is_some() {
                    return Err(ShellError::Input(format!(
                        "edge {}–{} is used twice in the same direction: the sheet is non-manifold or inconsistently oriented",
                        key.0, key.1
                    )));
                }
            }
        }
        let mut hinges = Vec::new();
        let mut triangle_hinges = vec![[None; 3]; triangles.len()];
        let mut is_boundary_node = vec![false; node_count];
        let mut keys: Vec<_> = directed.keys().copied().collect();
        keys.sort_unstable();
        for (from, to) in keys {
            let (t, i) = directed[&(from, to)];
            match directed.get(&(to, from)) {
                Some(&(u, j)) => {
                    if from < to {
                        let hinge = hinges.len();
                        hinges.push(Hinge { nodes: [from, to, triangles[t][i], triangles[u][j]] });
                        triangle_hinges[t][i] = Some(hinge);
                        triangle_hinges[u][j] = Some(hinge);
                    }
                }
                None => {
                    is_boundary_node[from] = true;
                    is_boundary_node[to] = true;
                }
            }
        }
        Ok(Self { hinges, triangle_hinges, is_boundary_node })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_triangles_make_one_hinge() {
        let topology = SheetTopology::new(4, &[[0, 1, 2], [1, 0, 3]]).unwrap();
        assert_eq!(topology.hinges, vec![Hinge { nodes: [0, 1, 2, 3] }]);
        assert_eq!(topology.triangle_hinges, vec![[None, None, Some(0)], [None, None, Some(0)]]);
        assert!(topology.is_boundary_node.iter().all(|b| *b));
    }

    #[test]
    fn disk_interior_nodes_and_edge_count() {
        let disk = crate::shell::mesh::sheet::SheetMesh::disk(1.0, 3).unwrap();
        let topology = SheetTopology::new(disk.nodes.len(), &disk.triangles).unwrap();
        // Euler: V − E + F = 1 for a disk; interior edges = E − boundary edges (18).
        let edges = disk.nodes.len() + disk.triangles.len() - 1;
        assert_eq!(topology.hinges.len(), edges - 18);
        assert_eq!(topology.is_boundary_node.iter().filter(|b| **b).count(), 18);
    }

    #[test]
    fn inconsistent_orientation_is_an_error() {
        let result = SheetTopology::new(4, &[[0, 1, 2], [0, 1, 3]]);
        assert!(matches!(result, Err(ShellError::Input(m)) if m.contains("inconsistently")));
    }
}
