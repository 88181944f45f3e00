//! A bounding volume hierarchy over primitive boxes: built once (median split on
//! the longest axis of the box centres), refitted bottom-up as primitives move
//! while keeping its topology (the faer lesson: symbolic work once, numeric work
//! per iteration).

use super::aabb::Aabb;

/// Why a refit was refused.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BvhError {
    #[error("refit got {given} boxes but the hierarchy was built over {expected}")]
    BoxCount { expected: usize, given: usize },
}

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

/// A binary BVH with one primitive per leaf. Nodes are stored parent before
/// children, so a reverse sweep refits every node after its children.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    primitive_count: usize,
}

/// Traversal stack depth: median splits give depth ≤ ⌈log₂ n⌉ + 1 ≤ 65.
const STACK_DEPTH: usize = 128;

impl Bvh {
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

    /// Replaces the primitive boxes and recomputes every internal box, keeping
    /// the tree's topology.
    pub fn refit(&mut self, boxes: &[Aabb]) -> Result<(), BvhError> {
        if boxes.len() != self.primitive_count {
            return Err(BvhError::BoxCount { expected: self.primitive_count, given: boxes.len() });
        }
        for index in (0..self.nodes.len()).rev() {
            self.nodes[index].aabb = match self.nodes[index].children {
                Children::Leaf { primitive } => boxes[primitive],
                Children::Internal { left, right } => self.nodes[left].aabb.merged(&self.nodes[right].aabb),
            };
        }
        Ok(())
    }

    /// Calls `visit(i)` for every primitive `i` whose box overlaps `query`.
    pub fn for_each_overlap(&self, query: &Aabb, mut visit: impl FnMut(usize)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0usize; STACK_DEPTH];
        let mut size = 1;
        while size > 0 {
            size -= 1;
            let node = &self.nodes[stack[size]];
            if !node.aabb.overlaps(query) {
                continue;
            }
            match node.children {
                Children::Leaf { primitive } => visit(primitive),
                Children::Internal { left, right } => {
                    stack[size] = left;
                    stack[size + 1] = right;
                    size += 2;
                }
            }
        }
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

/// All pairs `(i, j)` with box `i` of `a` overlapping box `j` of `b`, by a
/// simultaneous descent of both trees (each pair once, in no particular order).
pub fn overlapping_pairs(a: &Bvh, b: &Bvh) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    if a.nodes.is_empty() || b.nodes.is_empty() {
        return pairs;
    }
    let mut stack = vec![(0usize, 0usize)];
    while let Some((i, j)) = stack.pop() {
        let (node_a, node_b) = (&a.nodes[i], &b.nodes[j]);
        if !node_a.aabb.overlaps(&node_b.aabb) {
            continue;
        }
        match (node_a.children, node_b.children) {
            (Children::Leaf { primitive: pa }, Children::Leaf { primitive: pb }) => pairs.push((pa, pb)),
            (Children::Internal { left, right }, Children::Leaf { .. }) => stack.extend([(left, j), (right, j)]),
            (Children::Leaf { .. }, Children::Internal { left, right }) => stack.extend([(i, left), (i, right)]),
            (Children::Internal { left: la, right: ra }, Children::Internal { left: lb, right: rb }) => {
                stack.extend([(la, lb), (la, rb), (ra, lb), (ra, rb)]);
            }
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::Rng;

    fn random_boxes(rng: &mut Rng, count: usize) -> Vec<Aabb> {
        (0..count)
            .map(|_| {
                let corner = rng.vector(-5.0, 5.0);
                Aabb::from_points(&[corner, corner + rng.vector(0.0, 1.0)])
            })
            .collect()
    }

    fn brute_force_pairs(a: &[Aabb], b: &[Aabb]) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        for (i, box_a) in a.iter().enumerate() {
            for (j, box_b) in b.iter().enumerate() {
                if box_a.overlaps(box_b) {
                    pairs.push((i, j));
                }
            }
        }
        pairs
    }

    fn sorted(mut pairs: Vec<(usize, usize)>) -> Vec<(usize, usize)> {
        pairs.sort_unstable();
        pairs
    }

    #[test]
    fn overlaps_equal_brute_force_before_and_after_refit() {
        let mut rng = Rng::new(71);
        for (count_a, count_b) in [(1, 1), (2, 7), (60, 45), (300, 200)] {
            let (boxes_a, boxes_b) = (random_boxes(&mut rng, count_a), random_boxes(&mut rng, count_b));
            let (mut bvh_a, bvh_b) = (Bvh::build(&boxes_a), Bvh::build(&boxes_b));
            let expected = brute_force_pairs(&boxes_a, &boxes_b);
            assert!(count_a < 60 || !expected.is_empty(), "test must have overlaps");
            assert_eq!(sorted(overlapping_pairs(&bvh_a, &bvh_b)), expected);
            // Query by single box.
            for (j, query) in boxes_b.iter().enumerate().take(20) {
                let mut found = Vec::new();
                bvh_a.for_each_overlap(query, |i| found.push((i, j)));
                let brute: Vec<_> = expected.iter().copied().filter(|&(_, jj)| jj == j).collect();
                assert_eq!(sorted(found), brute);
            }
            // Move every box: the refitted tree (old topology) must still be exact.
            let moved: Vec<Aabb> =
                boxes_a.iter().map(|b| Aabb { min: b.min * 0.5, max: b.max * 0.5 + rng.vector(0.0, 1.0) }).collect();
            bvh_a.refit(&moved).unwrap();
            assert_eq!(sorted(overlapping_pairs(&bvh_a, &bvh_b)), brute_force_pairs(&moved, &boxes_b));
        }
    }

    #[test]
    fn empty_hierarchies_and_bad_refits() {
        let empty = Bvh::build(&[]);
        assert!(empty.is_empty());
        let one = Bvh::build(&[Aabb::from_points(&[nalgebra::Vector3::zeros()])]);
        assert!(overlapping_pairs(&empty, &one).is_empty());
        let mut called = false;
        empty.for_each_overlap(&Aabb::empty().inflated(1e9), |_| called = true);
        assert!(!called);
        let mut one = one;
        assert_eq!(one.refit(&[]), Err(BvhError::BoxCount { expected: 1, given: 0 }));
        assert_eq!(one.len(), 1);
    }

    #[test]
    fn identical_boxes_build_a_balanced_tree() {
        // Median splits keep the depth logarithmic even for coincident centres.
        let boxes = vec![Aabb::from_points(&[nalgebra::Vector3::zeros()]); 10_000];
        let bvh = Bvh::build(&boxes);
        let mut count = 0;
        bvh.for_each_overlap(&boxes[0], |_| count += 1);
        assert_eq!(count, 10_000);
    }
}
