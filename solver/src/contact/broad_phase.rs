//! Broad phase: the candidate primitive pairs of two bodies, from a bounding
//! volume hierarchy over each body's primitives, built once at rest (median split on
//! the longest axis of the box centres) and refit in each placement: the leaves get
//! the primitives' exact boxes where they are now (inflated by their thickness and, for
//! a step, swept over it), internal nodes the union of their children's, bottom-up. The
//! topology is built once; refitting is one pass over the primitives, and the boxes stay
//! as tight for a turned body as for one at rest (mapping rest boxes through a rotation
//! grows them by up to √3 and makes interlocked rings descend far deeper).

use crate::geometry::aabb::Aabb;

#[derive(Clone, Copy, Debug)]
enum Children {
    Leaf { primitive: usize },
    Internal { left: usize, right: usize },
}

/// A binary BVH with one primitive per leaf, root first, every node before its children.
#[derive(Clone, Debug)]
pub struct CandidateBvh {
    nodes: Vec<Children>,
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

    /// The hierarchy in a placement where primitive `i` has box `leaf_box(i)`.
    pub fn placed(&self, leaf_box: impl Fn(usize) -> Aabb) -> PlacedCandidateBvh<'_> {
        let mut boxes = vec![Aabb::empty(); self.nodes.len()];
        // Children come after their parent: a reverse pass meets them first.
        for index in (0..self.nodes.len()).rev() {
            boxes[index] = match self.nodes[index] {
                Children::Leaf { primitive } => leaf_box(primitive),
                Children::Internal { left, right } => boxes[left].merged(&boxes[right]),
            };
        }
        PlacedCandidateBvh { tree: self, boxes }
    }
}

/// Builds the subtree over `primitives` and returns its node index.
fn build_node(nodes: &mut Vec<Children>, boxes: &[Aabb], primitives: &mut [usize]) -> usize {
    let index = nodes.len();
    if let [primitive] = primitives {
        nodes.push(Children::Leaf { primitive: *primitive });
        return index;
    }
    nodes.push(Children::Leaf { primitive: usize::MAX });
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
    nodes[index] = Children::Internal { left, right };
    index
}

/// A hierarchy in one placement: every node's box, refit from its leaves' boxes.
pub struct PlacedCandidateBvh<'a> {
    tree: &'a CandidateBvh,
    boxes: Vec<Aabb>,
}

/// Calls `visit(i, j)` once for every primitive `i` of `a` and `j` of `b` whose
/// boxes, `a`'s grown by `margin`, overlap: a simultaneous descent that splits
/// the larger of two overlapping internal boxes.
pub fn for_each_overlapping_pair(
    a: &PlacedCandidateBvh<'_>,
    b: &PlacedCandidateBvh<'_>,
    margin: f64,
    mut visit: impl FnMut(usize, usize),
) {
    if a.boxes.is_empty() || b.boxes.is_empty() {
        return;
    }
    let mut stack = Vec::with_capacity(64);
    stack.push((0usize, 0usize));
    while let Some((i, j)) = stack.pop() {
        let (box_a, box_b) = (a.boxes[i].inflated(margin), &b.boxes[j]);
        if !box_a.overlaps(box_b) {
            continue;
        }
        match (a.tree.nodes[i], b.tree.nodes[j]) {
            (Children::Leaf { primitive: pa }, Children::Leaf { primitive: pb }) => visit(pa, pb),
            (Children::Internal { left, right }, Children::Leaf { .. }) => stack.extend([(left, j), (right, j)]),
            (Children::Leaf { .. }, Children::Internal { left, right }) => stack.extend([(i, left), (i, right)]),
            (Children::Internal { left: la, right: ra }, Children::Internal { left: lb, right: rb }) => {
                if box_a.extent_sum() >= box_b.extent_sum() {
                    stack.extend([(la, j), (ra, j)]);
                } else {
                    stack.extend([(i, lb), (i, rb)]);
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

    /// Pairs of a tree built over `a` at rest, refit to the boxes `leaves_a` of its moved
    /// primitives, against `tree_b` with boxes `leaves_b`.
    fn placed_pairs(
        tree_a: &CandidateBvh,
        leaves_a: &[Aabb],
        tree_b: &CandidateBvh,
        leaves_b: &[Aabb],
        margin: f64,
    ) -> Vec<(usize, usize)> {
        let (a, b) = (tree_a.placed(|i| leaves_a[i]), tree_b.placed(|j| leaves_b[j]));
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
                    let found = placed_pairs(&tree_a, &moved_a, &tree_b, &boxes_b, margin);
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
        assert!(placed_pairs(&empty, &[], &one, &boxes, 1e9).is_empty());
        assert!(placed_pairs(&one, &boxes, &empty, &[], 1e9).is_empty());
        assert_eq!(placed_pairs(&one, &boxes, &one, &boxes, 0.0), vec![(0, 0)]);
    }

    #[test]
    fn identical_boxes_build_a_balanced_tree() {
        // Median splits keep the depth logarithmic even for coincident centres.
        let boxes = vec![Aabb::from_points(&[Vector3::zeros()]); 10_000];
        let bvh = CandidateBvh::build(&boxes);
        let single = [boxes[0]];
        let found = placed_pairs(&bvh, &boxes, &CandidateBvh::build(&single), &single, 0.0);
        assert_eq!(found.len(), 10_000);
    }
}
