//! The closed centreline loops of an element shape.

use super::ElementShape;

impl ElementShape {
    /// The closed loops formed by the thick edges (radius > 0): each loop lists
    /// its vertex indices in edge order, starting at its lowest-numbered vertex.
    /// These are the centrelines of round tubes. Thick edges that do not close
    /// into a simple loop (no constructor makes them) belong to no loop.
    pub fn thick_loops(&self) -> Vec<Vec<usize>> {
        let n = self.vertices.len();
        let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (e, r) in self.edges.iter().zip(&self.edge_radius) {
            if *r > 0.0 {
                neighbours[e[0]].push(e[1]);
                neighbours[e[1]].push(e[0]);
            }
        }
        let mut seen = vec![false; n];
        let mut loops = Vec::new();
        for start in 0..n {
            if seen[start] || neighbours[start].len() != 2 {
                continue;
            }
            let mut cycle = vec![start];
            seen[start] = true;
            let (mut previous, mut at) = (start, neighbours[start][0]);
            let closed = loop {
                if at == start {
                    break true;
                }
                if seen[at] || neighbours[at].len() != 2 {
                    break false;
                }
                seen[at] = true;
                cycle.push(at);
                let next = if neighbours[at][0] == previous { neighbours[at][1] } else { neighbours[at][0] };
                (previous, at) = (at, next);
            };
            if closed {
                loops.push(cycle);
            }
        }
        loops
    }
}

#[cfg(test)]
mod tests {
    use crate::geometry::composite::{composite, Part};
    use crate::geometry::{hex_plate::hex_plate, torus::torus};
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn loops_of_a_composite_skip_mesh_edges() {
        let part = |shape, z: f64| Part { shape, rotation: Matrix3::identity(), position: Vector3::new(0.0, 0.0, z) };
        let shape = composite(&[
            part(torus(3.0, 0.5, 8).unwrap(), 0.0),
            part(hex_plate(2.0, 0.3).unwrap(), 2.0),
            part(torus(3.0, 0.5, 6).unwrap(), 4.0),
        ]);
        let loops = shape.thick_loops();
        assert_eq!(loops, vec![(0..8).collect::<Vec<_>>(), (20..26).collect::<Vec<_>>()]);
    }
}
