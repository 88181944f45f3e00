//! Exact proximity queries between posed element shapes: clearance, and whether
//! two shapes interpenetrate.
//!
//! A posed shape is an element shape with world-space vertex positions (any
//! affine image of its rest vertices, index for index). Its primitives are its
//! edges (thick segments of radius `edge_radius`) and its faces (radius 0).

use super::aabb::Aabb;
use super::distance::{segment_segment_distance, segment_triangle_distance};
use super::exact::triangles_intersect;
use super::proximity_bvh::ProximityBvh;
use super::ElementShape;
use nalgebra::Vector3;

type V = Vector3<f64>;

/// A shape with world positions and a BVH over its primitives (edges first,
/// then faces), each box inflated by the primitive's radius. Build it once per
/// pose and query it against many others.
pub struct PosedShape<'a> {
    shape: &'a ElementShape,
    world: &'a [V],
    bvh: ProximityBvh,
    /// One vertex of each connected component (of the edge graph).
    component_seeds: Vec<usize>,
}

enum Primitive {
    Edge(usize),
    Face(usize),
}

impl<'a> PosedShape<'a> {
    /// Poses `shape` at `world` (mm).
    ///
    /// # Panics
    /// If `world` does not hold one position per shape vertex: a caller's
    /// programming error, never a consequence of user input.
    pub fn new(shape: &'a ElementShape, world: &'a [V]) -> PosedShape<'a> {
        assert_eq!(world.len(), shape.vertices.len(), "one world position per shape vertex");
        let mut boxes: Vec<Aabb> = shape
            .edges
            .iter()
            .zip(&shape.edge_radius)
            .map(|(e, &r)| Aabb::from_points([&world[e[0]], &world[e[1]]]).inflated(r))
            .collect();
        boxes.extend(shape.faces.iter().map(|f| Aabb::from_points(f.iter().map(|&i| &world[i]))));
        PosedShape { shape, world, bvh: ProximityBvh::build(boxes), component_seeds: component_seeds(shape) }
    }

    /// The box around the whole posed shape including radii (`None` if it has no primitives).
    pub fn aabb(&self) -> Option<Aabb> {
        self.bvh.root_box()
    }

    fn primitive(&self, index: usize) -> Primitive {
        let edges = self.shape.edges.len();
        if index < edges {
            Primitive::Edge(index)
        } else {
            Primitive::Face(index - edges)
        }
    }

    fn segment(&self, e: usize) -> (&V, &V, f64) {
        let [i, j] = self.shape.edges[e];
        (&self.world[i], &self.world[j], self.shape.edge_radius[e])
    }

    fn triangle(&self, f: usize) -> [&V; 3] {
        self.shape.faces[f].map(|i| &self.world[i])
    }

    /// Least distance minus summed radii over all edge–edge and edge–face pairs
    /// (mm); `f64::INFINITY` if either shape has no primitives. See [`clearance`].
    pub fn clearance(&self, other: &PosedShape) -> f64 {
        self.bvh.min_over_pairs(&other.bvh, &mut |i, j| match (self.primitive(i), other.primitive(j)) {
            (Primitive::Edge(a), Primitive::Edge(b)) => {
                let ((p0, p1, ra), (q0, q1, rb)) = (self.segment(a), other.segment(b));
                segment_segment_distance(p0, p1, q0, q1) - ra - rb
            }
            (Primitive::Edge(a), Primitive::Face(b)) => edge_face_clearance(self.segment(a), other.triangle(b)),
            (Primitive::Face(a), Primitive::Edge(b)) => edge_face_clearance(other.segment(b), self.triangle(a)),
            // Covered by the edge–face pairs: two triangles' closest points lie on an edge of one.
            (Primitive::Face(_), Primitive::Face(_)) => f64::INFINITY,
        })
    }

    /// Whether the two posed shapes interpenetrate. See [`shapes_intersect`].
    pub fn intersects(&self, other: &PosedShape) -> bool {
        match (self.aabb(), other.aabb()) {
            (Some(a), Some(b)) if a.overlaps(&b) => {}
            _ => return false,
        }
        let surfaces_meet =
            self.bvh.any_overlapping_pair(&other.bvh, &mut |i, j| match (self.primitive(i), other.primitive(j)) {
                (Primitive::Edge(a), Primitive::Edge(b)) => {
                    let ((p0, p1, ra), (q0, q1, rb)) = (self.segment(a), other.segment(b));
                    ra + rb > 0.0 && segment_segment_distance(p0, p1, q0, q1) < ra + rb
                }
                (Primitive::Edge(a), Primitive::Face(b)) => thick_edge_meets_face(self.segment(a), other.triangle(b)),
                (Primitive::Face(a), Primitive::Edge(b)) => thick_edge_meets_face(other.segment(b), self.triangle(a)),
                (Primitive::Face(a), Primitive::Face(b)) => triangles_intersect(self.triangle(a), other.triangle(b)),
            });
        surfaces_meet || self.has_component_inside(other) || other.has_component_inside(self)
    }

    /// Some connected component of `self` has a vertex strictly inside the closed
    /// faces of `other` (so, its surfaces not meeting, lies wholly inside).
    fn has_component_inside(&self, other: &PosedShape) -> bool {
        if other.shape.faces.is_empty() {
            return false;
        }
        let Some(bounds) = other.aabb() else { return false };
        self.component_seeds.iter().any(|&i| {
            let p = &self.world[i];
            bounds.overlaps(&Aabb::from_points([p])) && other.winding_number(p) > 0.5
        })
    }

    /// Generalized winding number of the faces around `p`: the sum of the
    /// triangles' signed solid angles over 4π (Van Oosterom & Strackee 1983,
    /// "The solid angle of a plane triangle", tan(Ω/2) formula). 1 inside an
    /// outward closed mesh, 0 outside.
    pub fn winding_number(&self, p: &V) -> f64 {
        let total: f64 = self
            .shape
            .faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| self.world[i] - p);
                let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
                let numerator = a.dot(&b.cross(&c));
                let denominator = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
                2.0 * numerator.atan2(denominator)
            })
            .sum();
        total / (4.0 * std::f64::consts::PI)
    }
}

fn edge_face_clearance((p, q, r): (&V, &V, f64), [a, b, c]: [&V; 3]) -> f64 {
    segment_triangle_distance(p, q, a, b, c) - r
}

/// A thick edge reaches into a face; zero-radius edges are left to the exact
/// triangle–triangle test of the faces they bound.
fn thick_edge_meets_face(segment: (&V, &V, f64), triangle: [&V; 3]) -> bool {
    segment.2 > 0.0 && edge_face_clearance(segment, triangle) < 0.0
}

/// The lowest vertex of each connected component of the shape's edge graph.
fn component_seeds(shape: &ElementShape) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..shape.vertices.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for e in &shape.edges {
        let (a, b) = (root(&mut parent, e[0]), root(&mut parent, e[1]));
        parent[a.max(b)] = a.min(b);
    }
    (0..parent.len()).filter(|&i| root(&mut parent, i) == i).collect()
}

/// The clearance between two posed shapes (mm): the minimum, over primitive
/// pairs (segment–segment between edges, segment–triangle between an edge of
/// one and a face of the other, which includes point–triangle), of the exact
/// Euclidean distance minus `radius_a + radius_b`. Negative means the thick
/// primitives interpenetrate; for two radius-0 meshes it is ≥ 0 (0 when their
/// surfaces touch or cross), and a shape wholly inside another is not detected
/// here: use [`shapes_intersect`] for that verdict.
pub fn clearance(a: &ElementShape, a_world: &[V], b: &ElementShape, b_world: &[V]) -> f64 {
    PosedShape::new(a, a_world).clearance(&PosedShape::new(b, b_world))
}

/// True if the two posed shapes interpenetrate (touching counts): a thick
/// primitive pair closer than its summed radii, two faces that meet (exact
/// triangle–triangle test on orientation predicates, no epsilon), or a component
/// of one strictly inside the closed faces of the other.
pub fn shapes_intersect(a: &ElementShape, a_world: &[V], b: &ElementShape, b_world: &[V]) -> bool {
    PosedShape::new(a, a_world).intersects(&PosedShape::new(b, b_world))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{hex_plate::hex_plate, torus::default_torus_segments, torus::torus};
    use nalgebra::{Rotation3, Vector3};
    use std::f64::consts::FRAC_PI_2;

    fn posed(shape: &ElementShape, rotation: Rotation3<f64>, shift: V) -> Vec<V> {
        shape.vertices.iter().map(|v| rotation * v + shift).collect()
    }

    #[test]
    fn coplanar_tori_clearance_is_hand_computed() {
        // Two rings in the xy plane, centres 8 apart along x: the vertices at φ = 0
        // and φ = π face each other, 8 − 2·3 apart, minus radii 0.5 + 0.25.
        let a = torus(3.0, 0.5, 64).unwrap();
        let b = torus(3.0, 0.25, 64).unwrap();
        let bw = posed(&b, Rotation3::identity(), V::new(8.0, 0.0, 0.0));
        let c = clearance(&a, &a.vertices, &b, &bw);
        assert!((c - (2.0 - 0.75)).abs() < 1e-12, "{c}");
        assert!(!shapes_intersect(&a, &a.vertices, &b, &bw));
        // Moved to 6.5 apart: −0.25, an interpenetration.
        let bw = posed(&b, Rotation3::identity(), V::new(6.5, 0.0, 0.0));
        assert!((clearance(&a, &a.vertices, &b, &bw) + 0.25).abs() < 1e-12);
        assert!(shapes_intersect(&a, &a.vertices, &b, &bw));
    }

    #[test]
    fn interlocked_tori_reach_the_centre_distance_limits() {
        // Torus B stands in the xz plane, hooked through A. Pulled along a direction
        // between vertices, the tubes touch at centre distance 2R − 2r; pushed, at 2r.
        let (big_r, r) = (2.5, 0.5);
        let n = default_torus_segments(big_r, r);
        let a = torus(big_r, r, n).unwrap();
        let half_step = std::f64::consts::PI / n as f64;
        let spin = Rotation3::from_axis_angle(&Vector3::z_axis(), half_step);
        let aw = posed(&a, spin, V::zeros());
        let stand = Rotation3::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
        let contact_distance = |lo: f64, hi: f64, gap_grows_with_d: bool| {
            let (mut lo, mut hi) = (lo, hi);
            for _ in 0..60 {
                let d = (lo + hi) / 2.0;
                let bw = posed(&a, stand, V::new(d, 0.0, 0.0));
                let positive = clearance(&a, &aw, &a, &bw) > 0.0;
                if positive == gap_grows_with_d {
                    hi = d;
                } else {
                    lo = d;
                }
            }
            (lo + hi) / 2.0
        };
        let far = contact_distance(big_r, 2.0 * big_r, false);
        let near = contact_distance(0.0, big_r, true);
        assert!((far / (2.0 * big_r - 2.0 * r) - 1.0).abs() < 0.01, "far limit {far}");
        assert!((near / (2.0 * r) - 1.0).abs() < 0.01, "near limit {near}");
        assert!(far < 2.0 * big_r - 2.0 * r && near > 2.0 * r, "a polygon only makes the hole smaller");
    }

    #[test]
    fn plates_touching_crossing_and_nested() {
        let big = hex_plate(2.0, 1.0).unwrap();
        let small = hex_plate(0.5, 0.2).unwrap();
        let id = Rotation3::identity();
        // Nested: no surfaces meet, but the small plate is inside.
        let inside = posed(&small, id, V::zeros());
        assert!(shapes_intersect(&big, &big.vertices, &small, &inside));
        assert!(shapes_intersect(&small, &inside, &big, &big.vertices));
        assert!(clearance(&big, &big.vertices, &small, &inside) > 0.0);
        // Stacked face to face: touching counts.
        let stacked = posed(&small, id, V::new(0.0, 0.0, 0.6));
        assert!(shapes_intersect(&big, &big.vertices, &small, &stacked));
        assert!(clearance(&big, &big.vertices, &small, &stacked).abs() < 1e-15);
        // Just above: apart, by exactly the gap.
        let above = posed(&small, id, V::new(0.0, 0.0, 0.75));
        assert!(!shapes_intersect(&big, &big.vertices, &small, &above));
        assert!((clearance(&big, &big.vertices, &small, &above) - 0.15).abs() < 1e-12);
        // Tilted through the rim.
        let tilt = Rotation3::from_axis_angle(&Vector3::y_axis(), 1.0);
        let crossing = posed(&small, tilt, V::new(2.0, 0.0, 0.0));
        assert!(shapes_intersect(&big, &big.vertices, &small, &crossing));
    }

    #[test]
    fn ring_through_a_plate_and_around_it() {
        let plate = hex_plate(1.0, 0.2).unwrap();
        // A hexagonal ring around the plate, corners aligned: the gap is between
        // edge midpoints, (3 − 1)·cos 30°, less the tube radius.
        let ring = torus(3.0, 0.3, 6).unwrap();
        assert!(!shapes_intersect(&plate, &plate.vertices, &ring, &ring.vertices));
        let expected = 2.0 * (std::f64::consts::PI / 6.0).cos() - 0.3;
        assert!((clearance(&plate, &plate.vertices, &ring, &ring.vertices) - expected).abs() < 1e-12);
        // A thin ring standing upright through the top face at (−0.3, 0.3), away
        // from every plate edge: only the edge–face test sees it.
        let ring = torus(3.0, 0.1, 64).unwrap();
        let stand = Rotation3::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
        let through = posed(&ring, stand, V::new(2.7, 0.3, 0.0));
        assert!(shapes_intersect(&plate, &plate.vertices, &ring, &through));
        assert!(clearance(&plate, &plate.vertices, &ring, &through) < 0.0);
        let beside = posed(&ring, stand, V::new(2.7, 1.3, 0.0));
        assert!(!shapes_intersect(&plate, &plate.vertices, &ring, &beside));
    }

    #[test]
    fn winding_number_inside_and_out() {
        let plate = hex_plate(1.0, 1.0).unwrap();
        let p = PosedShape::new(&plate, &plate.vertices);
        assert!((p.winding_number(&V::new(0.1, 0.2, 0.3)) - 1.0).abs() < 1e-12);
        assert!(p.winding_number(&V::new(3.0, 0.0, 0.0)).abs() < 1e-12);
    }

    #[test]
    fn dense_interlocked_rings_have_their_clearance_and_touch_when_closer() {
        use crate::geometry::curve::ClosedCurve;
        use crate::geometry::tube::{tube, CrossSection};
        // Two interlocked elliptical rings (6144 triangles each) hooked 0.05 mm
        // apart: B's inner arc, at x = 1.05 − 3, faces A's at x = −3, each 0.5 thick there.
        let shape =
            tube(&ClosedCurve::Circle { radius: 3.0 }, &CrossSection::Ellipse { semi_axes: [0.5, 0.4] }, 128, 24)
                .unwrap();
        let stand = Rotation3::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
        let other = posed(&shape, stand, V::new(1.05, 0.0, 0.0));
        let (a, b) = (PosedShape::new(&shape, &shape.vertices), PosedShape::new(&shape, &other));
        assert!(!a.intersects(&b));
        let c = a.clearance(&b);
        assert!((c - 0.05).abs() < 1e-3, "clearance {c}");
        let touching = posed(&shape, stand, V::new(0.95, 0.0, 0.0));
        assert!(shapes_intersect(&shape, &shape.vertices, &shape, &touching));
    }
}
