//! Broad phase: the candidate primitive pairs of two bodies, from a bounding
//! volume hierarchy over each body's primitive boxes, built once at rest (median
//! split on the longest axis of the box centres) and traversed in the current
//! placement: internal boxes are the rest boxes mapped through the body's affine
//! motion (conservative, no per-evaluation rebuild or refit), leaves the exact
//! boxes of the primitives where they are now (inflated by the barrier
//! activation distance and a step's motion), so the symbolic work is done once
//! and the numeric work per iteration only where it is needed.

use crate::geometry::aabb::Aabb;

#[derive(Clone, Copy, Debug)]
enum Children {
    Leaf { primitive: usize },
    Internal { left: usize, right: usize },
}

#[derive(Clone, Copy, Debug)]
struct Node {
    aabb: Aabb,
    children: Children,
}

/// A binary BVH with one primitive per leaf, root first.
#[derive(Clone, Debug)]
pub struct CandidateBvh {
    nodes: Vec<Node>,
    primitive_count: usize,
}

impl CandidateBvh {
    /// Builds the hierarchy over `boxes` (primitive `i` has box `boxes[i]`).
    pub fn build(boxes: &[Aabb]) -> Self {
        let mut nodes = Vec::with_capacity(2 * boxes.len());
        if !boxes.is_empty() {
            let mut primitives: Vec<usize> = (0..boxes.len()).collect();
            build_node(&mut nodes, boxes, &mut primitives);
        }
        Self { nodes, primitive_count: boxes.len() }
    }

    /// Number of primitives the hierarchy was built over.
    pub fn len(&self) -> usize {
        self.primitive_count
    }

    /// Whether the hierarchy holds no primitive.
    pub fn is_empty(&self) -> bool {
        self.primitive_count == 0
    }
}

/// Builds the subtree over `primitives` and returns its node index.
fn build_node(nodes: &mut Vec<Node>, boxes: &[Aabb], primitives: &mut [usize]) -> usize {
    let index = nodes.len();
    if let [primitive] = primitives {
        nodes.push(Node { aabb: boxes[*primitive], children: Children::Leaf { primitive: *primitive } });
        return index;
    }
    nodes.push(Node { aabb: Aabb::empty(), children: Children::Leaf { primitive: usize::MAX } });
    let centers = primitives.iter().fold(Aabb::empty(), |bounds, &i| {
        let center = boxes[i].center();
        Aabb { min: bounds.min.inf(&center), max: bounds.max.sup(&center) }
    });
    let axis = (centers.max - centers.min).imax();
    let middle = primitives.len() / 2;
    primitives.select_nth_unstable_by(middle, |&a, &b| boxes[a].center()[axis].total_cmp(&boxes[b].center()[axis]));
    let (low, high) = primitives.split_at_mut(middle);
    let left = build_node(nodes, boxes, low);
    let right = build_node(nodes, boxes, high);
    nodes[index] =
        Node { aabb: nodes[left].aabb.merged(&nodes[right].aabb), children: Children::Internal { left, right } };
    index
}

/// A hierarchy seen in a placement: `node_box` maps an internal node's build-time
/// box to a box containing every leaf box below it, `leaf_box(i)` is primitive
/// `i`'s box now.
pub struct PlacedCandidateBvh<'a, N, L> {
    /// The hierarchy, built once.
    pub(crate) tree: &'a CandidateBvh,
    /// Maps a node's build-time box to a box containing every current leaf box below it.
    pub(crate) node_box: N,
    /// Current box of primitive `i`.
    pub(crate) leaf_box: L,
}

impl<N: Fn(&Aabb) -> Aabb, L: Fn(usize) -> Aabb> PlacedCandidateBvh<'_, N, L> {
    /// The current box of node `index`.
    fn node_box(&self, index: usize) -> Aabb {
        let node = &self.tree.nodes[index];
        match node.children {
            Children::Leaf { primitive } => (self.leaf_box)(primitive),
            Children::Internal { .. } => (self.node_box)(&node.aabb),
        }
    }
}

/// Calls `visit(i, j)` once for every primitive `i` of `a` and `j` of `b` whose
/// boxes, `a`'s grown by `margin`, overlap: a simultaneous descent that splits
/// the larger of two overlapping internal boxes. Each stacked pair carries both
/// boxes, so a visit maps one new box, not two.
pub fn for_each_overlapping_pair<NA, LA, NB, LB>(
    a: &PlacedCandidateBvh<'_, NA, LA>,
    b: &PlacedCandidateBvh<'_, NB, LB>,
    margin: f64,
    mut visit: impl FnMut(usize, usize),
) where
    NA: Fn(&Aabb) -> Aabb,
    LA: Fn(usize) -> Aabb,
    NB: Fn(&Aabb) -> Aabb,
    LB: Fn(usize) -> Aabb,
{
    if a.tree.nodes.is_empty() || b.tree.nodes.is_empty() {
        return;
    }
    let grown = |index: usize| a.node_box(index).inflated(margin);
    let mut stack = Vec::with_capacity(64);
    stack.push((0usize, grown(0), 0usize, b.node_box(0)));
    while let Some((i, box_a, j, box_b)) = stack.pop() {
        if !box_a.overlaps(&box_b) {
            continue;
        }
        match (a.tree.nodes[i].children, b.tree.nodes[j].children) {
            (Children::Leaf { primitive: pa }, Children::Leaf { primitive: pb }) => visit(pa, pb),
            (Children::Internal { left, right }, Children::Leaf { .. }) => {
                stack.extend([(left, grown(left), j, box_b), (right, grown(right), j, box_b)]);
            }
            (Children::Leaf { .. }, Children::Internal { left, right }) => {
                stack.extend([(i, box_a, left, b.node_box(left)), (i, box_a, right, b.node_box(right))]);
            }
            (Children::Internal { left: la, right: ra }, Children::Internal { left: lb, right: rb }) => {
                if box_a.extent_sum() >= box_b.extent_sum() {
                    stack.extend([(la, grown(la), j, box_b), (ra, grown(ra), j, box_b)]);
                } else {
                    stack.extend([(i, box_a, lb, b.node_box(lb)), (i, box_a, rb, b.node_box(rb))]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::Rng;
    use nalgebra::{Matrix3, Vector3};

    /// Random primitives: each a few random points (its "vertices").
    fn random_primitives(rng: &mut Rng, count: usize) -> Vec<Vec<Vector3<f64>>> {
        (0..count)
            .map(|_| {
                let corner = rng.vector(-5.0, 5.0);
                (0..3).map(|_| corner + rng.vector(0.0, 1.0)).collect()
            })
            .collect()
    }

    fn boxes_of(primitives: &[Vec<Vector3<f64>>], map: &dyn Fn(&Vector3<f64>) -> Vector3<f64>) -> Vec<Aabb> {
        primitives.iter().map(|points| Aabb::from_points(&points.iter().map(map).collect::<Vec<_>>())).collect()
    }

    fn brute_force_pairs(a: &[Aabb], b: &[Aabb], margin: f64) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        for (i, box_a) in a.iter().enumerate() {
            for (j, box_b) in b.iter().enumerate() {
                if box_a.inflated(margin).overlaps(box_b) {
                    pairs.push((i, j));
                }
            }
        }
        pairs
    }

    /// Mapped pairs of a tree built over `a` at rest, with internal boxes mapped as
    /// the contact system maps them (`A·c + t ± |A|·h`) and exact leaf boxes.
    fn placed_pairs(
        tree_a: &CandidateBvh,
        leaves_a: &[Aabb],
        (linear, translation): (Matrix3<f64>, Vector3<f64>),
        tree_b: &CandidateBvh,
        leaves_b: &[Aabb],
        margin: f64,
    ) -> Vec<(usize, usize)> {
        let image = |rest: &Aabb| {
            let (center, reach) = (linear * rest.center() + translation, linear.abs() * ((rest.max - rest.min) / 2.0));
            Aabb { min: center - reach, max: center + reach }.inflated(1e-9)
        };
        let a = PlacedCandidateBvh { tree: tree_a, node_box: image, leaf_box: |i: usize| leaves_a[i] };
        let b = PlacedCandidateBvh { tree: tree_b, node_box: |rest: &Aabb| *rest, leaf_box: |j: usize| leaves_b[j] };
        let mut pairs = Vec::new();
        for_each_overlapping_pair(&a, &b, margin, |i, j| pairs.push((i, j)));
        pairs.sort_unstable();
        pairs
    }

    #[test]
    fn placed_descent_finds_exactly_the_overlapping_pairs() {
        let mut rng = Rng::new(71);
        for (count_a, count_b) in [(1, 1), (2, 7), (60, 45), (300, 200)] {
            let (primitives_a, primitives_b) =
                (random_primitives(&mut rng, count_a), random_primitives(&mut rng, count_b));
            let rest_a = boxes_of(&primitives_a, &|x| *x);
            let boxes_b = boxes_of(&primitives_b, &|x| *x);
            let (tree_a, tree_b) = (CandidateBvh::build(&rest_a), CandidateBvh::build(&boxes_b));
            // At rest and moved by a rotation with a stretch (the boxes of the moved
            // primitives are not the moved boxes: the tree must still find them all).
            let rotation = nalgebra::Rotation3::from_euler_angles(0.7, -0.4, 1.9).into_inner();
            let stretch = Matrix3::new(1.05, 0.02, 0.0, 0.0, 0.97, -0.03, 0.01, 0.0, 1.02);
            for (linear, translation) in
                [(Matrix3::identity(), Vector3::zeros()), (rotation * stretch, Vector3::new(0.3, -0.2, 0.5))]
            {
                let moved_a = boxes_of(&primitives_a, &|x| linear * x + translation);
                for margin in [0.0, 0.3] {
                    let expected = brute_force_pairs(&moved_a, &boxes_b, margin);
                    assert!(count_a < 60 || !expected.is_empty(), "test must have overlaps");
                    let found = placed_pairs(&tree_a, &moved_a, (linear, translation), &tree_b, &boxes_b, margin);
                    assert_eq!(found, expected, "{count_a}×{count_b}, margin {margin}");
                }
            }
        }
    }

    #[test]
    fn empty_hierarchies_have_no_pairs() {
        let empty = CandidateBvh::build(&[]);
        assert!(empty.is_empty());
        let boxes = [Aabb::from_points(&[Vector3::zeros()])];
        let one = CandidateBvh::build(&boxes);
        assert_eq!(one.len(), 1);
        let identity = (Matrix3::identity(), Vector3::zeros());
        assert!(placed_pairs(&empty, &[], identity, &one, &boxes, 1e9).is_empty());
        assert!(placed_pairs(&one, &boxes, identity, &empty, &[], 1e9).is_empty());
        assert_eq!(placed_pairs(&one, &boxes, identity, &one, &boxes, 0.0), vec![(0, 0)]);
    }

    #[test]
    fn identical_boxes_build_a_balanced_tree() {
        // Median splits keep the depth logarithmic even for coincident centres.
        let boxes = vec![Aabb::from_points(&[Vector3::zeros()]); 10_000];
        let bvh = CandidateBvh::build(&boxes);
        let single = [boxes[0]];
        let found = placed_pairs(
            &bvh,
            &boxes,
            (Matrix3::identity(), Vector3::zeros()),
            &CandidateBvh::build(&single),
            &single,
            0.0,
        );
        assert_eq!(found.len(), 10_000);
    }
}
