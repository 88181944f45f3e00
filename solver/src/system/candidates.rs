//! Broad phase: the primitive pairs of two copies that may be within the barrier's
//! reach (or, for CCD, may meet along a step).

use super::ContactSystem;
use crate::contact::broad_phase::{for_each_overlapping_pair, CandidateBvh, PlacedCandidateBvh};
use crate::geometry::aabb::Aabb;
use crate::geometry::ElementShape;
use nalgebra::{DVector, Vector3};
use std::cell::OnceCell;

/// A primitive pair: point–triangle (the point from `copies.0`) or edge–edge. Ordered by
/// kind, then copies and primitives, the canonical order pairs are evaluated in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Candidate {
    /// A vertex of one copy against a triangle of another.
    PointTriangle {
        /// Copy of the vertex.
        point_copy: usize,
        /// Vertex index in its shape.
        vertex: usize,
        /// Copy of the triangle.
        triangle_copy: usize,
        /// Face index in its shape.
        face: usize,
    },
    /// An edge of one copy against an edge of another.
    EdgeEdge {
        /// Copy of the first edge.
        copy_a: usize,
        /// First edge's index in its shape.
        edge_a: usize,
        /// Copy of the second edge.
        copy_b: usize,
        /// Second edge's index in its shape.
        edge_b: usize,
    },
}

impl Candidate {
    /// The four (copy, vertex) pairs in the order the contact functions expect.
    pub fn vertices(&self, system: &ContactSystem) -> [(usize, usize); 4] {
        match *self {
            Candidate::PointTriangle { point_copy, vertex, triangle_copy, face } => {
                let f = system.bodies[system.copies[triangle_copy].body].shape.faces[face];
                [(point_copy, vertex), (triangle_copy, f[0]), (triangle_copy, f[1]), (triangle_copy, f[2])]
            }
            Candidate::EdgeEdge { copy_a, edge_a, copy_b, edge_b } => {
                let ea = system.bodies[system.copies[copy_a].body].shape.edges[edge_a];
                let eb = system.bodies[system.copies[copy_b].body].shape.edges[edge_b];
                [(copy_a, ea[0]), (copy_a, ea[1]), (copy_b, eb[0]), (copy_b, eb[1])]
            }
        }
    }

    /// The pair's place in the canonical order as one integer: the derived order (kind, then
    /// the fields in turn) packed 31 bits a field: integers sort faster than variants compared
    /// field by field.
    fn canonical_key(&self) -> u128 {
        let (kind, fields) = match *self {
            Candidate::PointTriangle { point_copy, vertex, triangle_copy, face } => {
                (0, [point_copy, vertex, triangle_copy, face])
            }
            Candidate::EdgeEdge { copy_a, edge_a, copy_b, edge_b } => (1, [copy_a, edge_a, copy_b, edge_b]),
        };
        fields.iter().fold(kind, |key, &field| {
            debug_assert!(field < 1 << 31, "a copy or primitive index beyond 31 bits");
            (key << 31) | field as u128
        })
    }

    /// The pair's copies: the point's and the triangle's, or edge a's and edge b's.
    pub fn copies(&self) -> (usize, usize) {
        match *self {
            Candidate::PointTriangle { point_copy, triangle_copy, .. } => (point_copy, triangle_copy),
            Candidate::EdgeEdge { copy_a, copy_b, .. } => (copy_a, copy_b),
        }
    }

    /// The broad phase's test: whether the first primitive's box grown by `margin`
    /// overlaps the second's, with the copies seen through `first` and `second`.
    pub(super) fn boxes_overlap(&self, first: &CopyView, second: &CopyView, margin: f64) -> bool {
        let (box_a, box_b) = match *self {
            Candidate::PointTriangle { vertex, face, .. } => (first.vertex_box(vertex), second.face_box(face)),
            Candidate::EdgeEdge { edge_a, edge_b, .. } => (first.edge_box(edge_a), second.edge_box(edge_b)),
        };
        box_a.inflated(margin).overlaps(&box_b)
    }

    /// Minimum distance of the pair: the sum of the primitives' thickness radii.
    pub fn min_distance(&self, system: &ContactSystem) -> f64 {
        let shape = |c: usize| &system.bodies[system.copies[c].body].shape;
        match *self {
            Candidate::PointTriangle { point_copy, vertex, .. } => shape(point_copy).vertex_radius[vertex],
            Candidate::EdgeEdge { copy_a, edge_a, copy_b, edge_b } => {
                shape(copy_a).edge_radius[edge_a] + shape(copy_b).edge_radius[edge_b]
            }
        }
    }
}

/// Hierarchies over a body's vertices, edges and faces, built once over its rest
/// offsets x̄ and refit to each placement of each copy.
#[derive(Clone, Debug)]
pub struct PrimitiveTrees {
    vertices: CandidateBvh,
    edges: CandidateBvh,
    faces: CandidateBvh,
    /// Largest distance of a vertex from the centre of mass at rest, max |x̄| (mm).
    largest_offset: f64,
}

impl PrimitiveTrees {
    /// Trees over the primitives of `shape` with vertices at the rest offsets `rest`.
    pub fn at_rest(shape: &ElementShape, rest: &[Vector3<f64>]) -> Self {
        let boxes = |primitives: &mut dyn Iterator<Item = &[usize]>| -> Vec<Aabb> {
            primitives.map(|vertices| Aabb::from_points(vertices.iter().map(|&v| &rest[v]))).collect()
        };
        let vertex_indices: Vec<[usize; 1]> = (0..rest.len()).map(|v| [v]).collect();
        Self {
            vertices: CandidateBvh::build(&boxes(&mut vertex_indices.iter().map(|v| &v[..]))),
            edges: CandidateBvh::build(&boxes(&mut shape.edges.iter().map(|e| &e[..]))),
            faces: CandidateBvh::build(&boxes(&mut shape.faces.iter().map(|f| &f[..]))),
            largest_offset: rest.iter().map(|x| x.norm()).fold(0.0, f64::max),
        }
    }

    /// Largest distance of a vertex from the centre of mass at rest, max |x̄| (mm):
    /// a change `ΔA` of the linear part moves no vertex further than `‖ΔA‖·max|x̄|`.
    pub fn largest_offset(&self) -> f64 {
        self.largest_offset
    }
}

/// The system at one configuration: its dofs and every copy's vertex positions
/// (as [`ContactSystem::all_copy_vertices`] gives them).
#[derive(Clone, Copy)]
pub struct Configuration<'a> {
    /// The system's dofs.
    pub(crate) q: &'a DVector<f64>,
    /// Vertex positions of every copy (mm), by copy.
    pub(crate) positions: &'a [Vec<Vector3<f64>>],
}

/// One copy seen at the start of a step and, for a swept query, at its end.
pub(super) struct CopyView<'a> {
    trees: &'a PrimitiveTrees,
    shape: &'a ElementShape,
    start: &'a [Vector3<f64>],
    end: Option<&'a [Vector3<f64>]>,
    /// The trees refit to this placement, on first use.
    placed: [OnceCell<PlacedCandidateBvh<'a>>; 3],
}

impl<'a> CopyView<'a> {
    pub(super) fn new(
        system: &'a ContactSystem,
        c: usize,
        start: Configuration<'a>,
        end: Option<Configuration<'a>>,
    ) -> Self {
        let body = &system.bodies[system.copies[c].body];
        Self {
            trees: &body.primitive_trees,
            shape: &body.shape,
            start: &start.positions[c],
            end: end.map(|e| e.positions[c].as_slice()),
            placed: Default::default(),
        }
    }

    /// The exact box of a primitive with `vertices` over the step, grown by `radius`.
    fn leaf_box(&self, vertices: &[usize], radius: f64) -> Aabb {
        let at_start = Aabb::from_points(vertices.iter().map(|&v| &self.start[v]));
        let swept = match self.end {
            Some(end) => at_start.merged(&Aabb::from_points(vertices.iter().map(|&v| &end[v]))),
            None => at_start,
        };
        swept.inflated(radius)
    }

    fn vertex_box(&self, v: usize) -> Aabb {
        self.leaf_box(&[v], self.shape.vertex_radius[v])
    }

    fn edge_box(&self, e: usize) -> Aabb {
        self.leaf_box(&self.shape.edges[e], self.shape.edge_radius[e])
    }

    fn face_box(&self, f: usize) -> Aabb {
        self.leaf_box(&self.shape.faces[f], 0.0)
    }

    fn vertices(&self) -> &PlacedCandidateBvh<'a> {
        self.placed[0].get_or_init(|| self.trees.vertices.placed(|v| self.vertex_box(v)))
    }

    fn edges(&self) -> &PlacedCandidateBvh<'a> {
        self.placed[1].get_or_init(|| self.trees.edges.placed(|e| self.edge_box(e)))
    }

    fn faces(&self) -> &PlacedCandidateBvh<'a> {
        self.placed[2].get_or_init(|| self.trees.faces.placed(|f| self.face_box(f)))
    }
}

/// Every candidate pair of the system's copy pairs whose (swept, when `end` is given)
/// primitive boxes come within `margin` of each other, in the canonical order (sorted): sums
/// over them (energies, forces) do not depend on the order the descent met them in.
pub fn gather_candidates(
    system: &ContactSystem,
    start: Configuration<'_>,
    end: Option<Configuration<'_>>,
    margin: f64,
) -> Vec<Candidate> {
    let views: Vec<CopyView> = (0..system.copies.len()).map(|c| CopyView::new(system, c, start, end)).collect();
    let mut candidates = Vec::new();
    for &(a, b) in &system.copy_pairs {
        for_each_overlapping_pair(views[a].edges(), views[b].edges(), margin, |edge_a, edge_b| {
            candidates.push(Candidate::EdgeEdge { copy_a: a, edge_a, copy_b: b, edge_b });
        });
        for (point_copy, triangle_copy) in [(a, b), (b, a)] {
            let (points, triangles) = (&views[point_copy], &views[triangle_copy]);
            if triangles.shape.faces.is_empty() {
                continue; // thick polylines: no refit of a vertex tree that meets nothing
            }
            for_each_overlapping_pair(points.vertices(), triangles.faces(), margin, |vertex, face| {
                candidates.push(Candidate::PointTriangle { point_copy, vertex, triangle_copy, face });
            });
        }
    }
    candidates.sort_by_cached_key(Candidate::canonical_key);
    candidates
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bodies::affine::DOFS_PER_BODY;
    use crate::contact::test_support::Rng;
    use crate::material::MaterialSpec;
    use crate::scenarios::periodic_cell::cell_system;
    use nalgebra::Matrix3;
    use std::collections::BTreeSet;

    /// A periodic cell of the threefold chainmail (copies shifted by the cell's stretch
    /// dofs) with coarse tubes: elliptical mesh tubes (vertices, edges and faces) or
    /// circular thick polylines (edges and vertices with a thickness radius).
    fn coarse_cell(file: &str) -> ContactSystem {
        let path = format!("{}/../examples/{file}", env!("CARGO_MANIFEST_DIR"));
        let mut spec: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        spec["elements"]["ring"]["segments"] = 24.into();
        if spec["elements"]["ring"]["segments_around"].is_number() {
            spec["elements"]["ring"]["segments_around"] = 6.into();
        }
        let material = MaterialSpec::from_json(&spec.to_string()).unwrap().validate().unwrap();
        cell_system(&material, 0.3, Default::default())
    }

    /// Rest dofs with every body turned, stretched a little and moved, and the cell strained.
    fn moved(system: &ContactSystem, rng: &mut Rng, size: f64) -> DVector<f64> {
        let mut q = system.rest_dofs();
        for b in 0..system.bodies.len() {
            let turn = rng.vector(-size, size);
            let linear = nalgebra::Rotation3::new(turn).into_inner()
                * (Matrix3::identity() + Matrix3::from_fn(|_, _| 0.05 * size * rng.uniform(-1.0, 1.0)));
            let center = system.bodies[b].rest_center + rng.vector(-size, size);
            q.rows_mut(DOFS_PER_BODY * b, DOFS_PER_BODY)
                .copy_from_slice(&crate::bodies::affine::dofs_from(&center, &linear));
        }
        for t in system.first_extra_dof()..system.dofs() {
            q[t] = rng.uniform(-0.1, 0.1) * size;
        }
        q
    }

    /// Every primitive pair of every copy pair whose exact boxes overlap, by brute force.
    fn brute_force(
        system: &ContactSystem,
        start: Configuration,
        end: Option<Configuration>,
        margin: f64,
    ) -> BTreeSet<String> {
        let views: Vec<CopyView> = (0..system.copies.len()).map(|c| CopyView::new(system, c, start, end)).collect();
        let mut pairs = BTreeSet::new();
        for &(a, b) in &system.copy_pairs {
            let (shape_a, shape_b) = (views[a].shape, views[b].shape);
            for (ea, edge_a) in shape_a.edges.iter().enumerate() {
                let box_a = views[a].leaf_box(edge_a, shape_a.edge_radius[ea]).inflated(margin);
                for (eb, edge_b) in shape_b.edges.iter().enumerate() {
                    if box_a.overlaps(&views[b].leaf_box(edge_b, shape_b.edge_radius[eb])) {
                        pairs.insert(format!(
                            "{:?}",
                            Candidate::EdgeEdge { copy_a: a, edge_a: ea, copy_b: b, edge_b: eb }
                        ));
                    }
                }
            }
            for (point_copy, triangle_copy) in [(a, b), (b, a)] {
                let (points, triangles) = (&views[point_copy], &views[triangle_copy]);
                for vertex in 0..points.start.len() {
                    let box_v = points.leaf_box(&[vertex], points.shape.vertex_radius[vertex]).inflated(margin);
                    for (face, f) in triangles.shape.faces.iter().enumerate() {
                        if box_v.overlaps(&triangles.leaf_box(f, 0.0)) {
                            pairs.insert(format!(
                                "{:?}",
                                Candidate::PointTriangle { point_copy, vertex, triangle_copy, face }
                            ));
                        }
                    }
                }
            }
        }
        pairs
    }

    #[test]
    fn the_canonical_key_orders_pairs_as_their_derived_order() {
        let mut rng = Rng::new(3);
        let mut index = |top: f64| rng.uniform(0.0, top) as usize;
        let mut pairs: Vec<Candidate> = (0..500)
            .map(|i| {
                let fields = [index(4.0), index(3.0e9), index(4.0), index(2.0e9)];
                match i % 2 {
                    0 => Candidate::PointTriangle {
                        point_copy: fields[0],
                        vertex: fields[1] % (1 << 31),
                        triangle_copy: fields[2],
                        face: fields[3],
                    },
                    _ => Candidate::EdgeEdge {
                        copy_a: fields[0],
                        edge_a: fields[1] % 7,
                        copy_b: fields[2],
                        edge_b: fields[3],
                    },
                }
            })
            .collect();
        let mut by_key = pairs.clone();
        pairs.sort_unstable();
        by_key.sort_by_cached_key(Candidate::canonical_key);
        assert_eq!(pairs, by_key);
    }

    #[test]
    fn candidates_are_exactly_the_overlapping_primitive_pairs_of_moved_bodies() {
        let mesh = coarse_cell("threefold-chainmail-elliptical.json");
        assert!(!mesh.bodies[0].shape.faces.is_empty(), "mesh bodies");
        let tube = coarse_cell("threefold-chainmail.json");
        assert!(tube.bodies[0].shape.edge_radius[0] > 0.0, "thick bodies");
        for system in [mesh, tube] {
            check_against_brute_force(&system);
        }
    }

    fn check_against_brute_force(system: &ContactSystem) {
        let mut rng = Rng::new(5);
        let mut found_any = [false; 2];
        for size in [0.0, 0.1, 0.4] {
            let (q, q_end) = (moved(system, &mut rng, size), moved(system, &mut rng, size));
            let (positions, positions_end) = (system.all_copy_vertices(&q), system.all_copy_vertices(&q_end));
            let start = Configuration { q: &q, positions: &positions };
            let end = Configuration { q: &q_end, positions: &positions_end };
            for (step, margin) in [(None, 0.3), (Some(end), 0.0), (Some(end), 0.05)] {
                let expected = brute_force(system, start, step, margin);
                let candidates = gather_candidates(system, start, step, margin);
                let found: BTreeSet<String> = candidates.iter().map(|c| format!("{c:?}")).collect();
                assert_eq!(found.len(), candidates.len(), "each pair once");
                assert_eq!(found, expected, "size {size}, swept {}, margin {margin}", step.is_some());
                found_any[usize::from(step.is_some())] |= !expected.is_empty();
            }
        }
        assert_eq!(found_any, [true, true], "the configurations must bring primitives close");
    }

    #[test]
    fn cached_candidates_equal_a_fresh_gather_in_order_along_a_walk() {
        let system = coarse_cell("threefold-chainmail-elliptical.json");
        let mut rng = Rng::new(9);
        let mut q = moved(&system, &mut rng, 0.4);
        let d_hat = system.params.d_hat;
        let (mut served, mut gathered, mut pairs) = (0, 0, 0);
        // Micrometre moves (served from the list), then a jump of 0.1 mm (a new list).
        for step in 0..40 {
            let size = if step % 10 == 9 { 0.1 } else { 1e-3 * d_hat };
            let move_by = DVector::from_fn(q.len(), |_, _| rng.uniform(-size, size));
            let before = system.cached_list_placements();
            let next = &q + &move_by;
            let (positions, positions_next) = (system.all_copy_vertices(&q), system.all_copy_vertices(&next));
            let now = Configuration { q: &q, positions: &positions };
            let then = Configuration { q: &next, positions: &positions_next };
            for (end, margin) in [(None, d_hat), (Some(then), 0.0)] {
                let as_set = |candidates: Vec<Candidate>| -> BTreeSet<String> {
                    candidates.iter().map(|c| format!("{c:?}")).collect()
                };
                let served = system.candidates(now, end, margin);
                // In the same order as a system with no list gathers them.
                assert_eq!(served, system.clone().candidates(now, end, margin), "step {step}");
                let cached = as_set(served);
                pairs += cached.len();
                assert_eq!(cached, as_set(gather_candidates(&system, now, end, margin)), "step {step}");
            }
            if before.is_some() && before == system.cached_list_placements() {
                served += 1;
            } else {
                gathered += 1;
            }
            q = next;
        }
        assert!(served >= 30 && gathered >= 4, "served {served}, gathered {gathered}");
        assert!(pairs > 0, "the walk must bring primitives within reach");
    }
}
