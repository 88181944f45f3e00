//! A bounding-volume hierarchy over the primitives of one posed shape, built per
//! pose, that prunes the exact pair tests of [`super::intersect`]: whether two
//! shapes' primitives meet, and their least clearance.

use super::aabb::Aabb;
use nalgebra::Vector3;

#[derive(Clone, Debug)]
enum Node {
    Leaf { aabb: Aabb, start: usize, end: usize },
    Inner { aabb: Aabb, left: usize, right: usize },
}

impl Node {
    fn aabb(&self) -> &Aabb {
        match self {
            Node::Leaf { aabb, .. } | Node::Inner { aabb, .. } => aabb,
        }
    }
}

/// A binary BVH over primitive boxes (median split along the widest axis of the
/// box centres; leaves of at most `LEAF_SIZE` primitives). Primitive indices are
/// those of the slice the tree was built from.
#[derive(Clone, Debug)]
pub struct ProximityBvh {
    nodes: Vec<Node>,
    order: Vec<usize>,
    boxes: Vec<Aabb>,
    centres: Vec<Vector3<f64>>,
}

const LEAF_SIZE: usize = 4;

impl ProximityBvh {
    /// Builds the tree over `boxes` (one per primitive).
    pub fn build(boxes: Vec<Aabb>) -> ProximityBvh {
        let centres = boxes.iter().map(Aabb::center).collect();
        let mut bvh = ProximityBvh { nodes: Vec::new(), order: (0..boxes.len()).collect(), boxes, centres };
        if !bvh.boxes.is_empty() {
            bvh.build_node(0, bvh.order.len());
        }
        bvh
    }

    /// The box of everything in the tree (`None` when empty).
    pub fn root_box(&self) -> Option<Aabb> {
        self.nodes.first().map(|n| *n.aabb())
    }

    fn build_node(&mut self, start: usize, end: usize) -> usize {
        let aabb = self.order[start..end]
            .iter()
            .map(|&i| self.boxes[i])
            .reduce(|a, b| a.merged(&b))
            .expect("a node holds at least one primitive");
        let index = self.nodes.len();
        self.nodes.push(Node::Leaf { aabb, start, end });
        if end - start > LEAF_SIZE {
            let spread = Aabb::from_points(self.order[start..end].iter().map(|&i| &self.centres[i]));
            let axis = (spread.max - spread.min).imax();
            let mid = (start + end) / 2;
            let centres = &self.centres;
            self.order[start..end]
                .select_nth_unstable_by(mid - start, |&a, &b| centres[a][axis].total_cmp(&centres[b][axis]));
            let left = self.build_node(start, mid);
            let right = self.build_node(mid, end);
            self.nodes[index] = Node::Inner { aabb, left, right };
        }
        index
    }

    /// Calls `visit(i, j)` for every pair of primitives of `self` and `other` whose
    /// boxes overlap, stopping as soon as `visit` returns true; returns whether it did.
    pub fn any_overlapping_pair(&self, other: &ProximityBvh, visit: &mut impl FnMut(usize, usize) -> bool) -> bool {
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return false;
        }
        self.any_pair_below(0, other, 0, visit)
    }

    fn any_pair_below(
        &self,
        a: usize,
        other: &ProximityBvh,
        b: usize,
        visit: &mut impl FnMut(usize, usize) -> bool,
    ) -> bool {
        let (na, nb) = (&self.nodes[a], &other.nodes[b]);
        if !na.aabb().overlaps(nb.aabb()) {
            return false;
        }
        match split(na, nb) {
            Split::Leaves(ra, rb) => {
                for &i in &self.order[ra.0..ra.1] {
                    for &j in &other.order[rb.0..rb.1] {
                        if self.boxes[i].overlaps(&other.boxes[j]) && visit(i, j) {
                            return true;
                        }
                    }
                }
                false
            }
            Split::First(l, r) => self.any_pair_below(l, other, b, visit) || self.any_pair_below(r, other, b, visit),
            Split::Second(l, r) => self.any_pair_below(a, other, l, visit) || self.any_pair_below(a, other, r, visit),
        }
    }

    /// The least of `value(i, j)` over all primitive pairs, by branch and bound:
    /// `value` must be bounded below by the distance of the two primitive boxes
    /// whenever that distance is positive (true for clearances when the boxes are
    /// inflated by the primitives' radii). `f64::INFINITY` when either tree is empty.
    pub fn min_over_pairs(&self, other: &ProximityBvh, value: &mut impl FnMut(usize, usize) -> f64) -> f64 {
        let mut best = f64::INFINITY;
        if !self.nodes.is_empty() && !other.nodes.is_empty() {
            self.min_below(0, other, 0, value, &mut best);
        }
        best
    }

    fn min_below(
        &self,
        a: usize,
        other: &ProximityBvh,
        b: usize,
        value: &mut impl FnMut(usize, usize) -> f64,
        best: &mut f64,
    ) {
        let (na, nb) = (&self.nodes[a], &other.nodes[b]);
        let gap = na.aabb().distance(nb.aabb());
        if gap > 0.0 && gap >= *best {
            return;
        }
        match split(na, nb) {
            Split::Leaves(ra, rb) => {
                for &i in &self.order[ra.0..ra.1] {
                    for &j in &other.order[rb.0..rb.1] {
                        *best = best.min(value(i, j));
                    }
                }
            }
            // Nearer child first, so that a good bound prunes the farther one.
            Split::First(l, r) => {
                let (near, far) = nearer_first(&self.nodes, l, r, nb.aabb());
                self.min_below(near, other, b, value, best);
                self.min_below(far, other, b, value, best);
            }
            Split::Second(l, r) => {
                let (near, far) = nearer_first(&other.nodes, l, r, na.aabb());
                self.min_below(a, other, near, value, best);
                self.min_below(a, other, far, value, best);
            }
        }
    }
}

/// The two child nodes `l`, `r` ordered by box distance to `target`.
fn nearer_first(nodes: &[Node], l: usize, r: usize, target: &Aabb) -> (usize, usize) {
    if nodes[l].aabb().distance(target) <= nodes[r].aabb().distance(target) {
        (l, r)
    } else {
        (r, l)
    }
}

/// The next step of a dual traversal of two nodes.
enum Split {
    /// Both are leaves: test their primitive ranges (start, end) against each other.
    Leaves((usize, usize), (usize, usize)),
    /// Descend into the children of the first node.
    First(usize, usize),
    /// Descend into the children of the second node.
    Second(usize, usize),
}

/// Splits the inner node of an inner–leaf pair, or the larger of two inner nodes.
fn split(a: &Node, b: &Node) -> Split {
    match (a, b) {
        (Node::Leaf { start: sa, end: ea, .. }, Node::Leaf { start: sb, end: eb, .. }) => {
            Split::Leaves((*sa, *ea), (*sb, *eb))
        }
        (Node::Inner { left, right, .. }, Node::Leaf { .. }) => Split::First(*left, *right),
        (Node::Leaf { .. }, Node::Inner { left, right, .. }) => Split::Second(*left, *right),
        (Node::Inner { aabb: x, left, right }, Node::Inner { aabb: y, left: l2, right: r2 }) => {
            if (x.max - x.min).norm() >= (y.max - y.min).norm() {
                Split::First(*left, *right)
            } else {
                Split::Second(*l2, *r2)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box_at(x: f64) -> Aabb {
        Aabb::from_points(&[Vector3::new(x, 0., 0.), Vector3::new(x + 1., 1., 1.)])
    }

    #[test]
    fn tree_queries_match_brute_force() {
        let xs: Vec<f64> = (0..40).map(|i| (i as f64 * 0.7).sin() * 20.0).collect();
        let ys: Vec<f64> = (0..30).map(|i| (i as f64 * 1.3).cos() * 20.0 + 5.0).collect();
        let a = ProximityBvh::build(xs.iter().map(|&x| unit_box_at(x)).collect());
        let b = ProximityBvh::build(ys.iter().map(|&y| unit_box_at(y)).collect());
        let dist = |i: usize, j: usize| unit_box_at(xs[i]).distance(&unit_box_at(ys[j])) + (xs[i] - ys[j]).abs();
        let brute = (0..xs.len())
            .flat_map(|i| (0..ys.len()).map(move |j| (i, j)))
            .map(|(i, j)| dist(i, j))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(a.min_over_pairs(&b, &mut |i, j| dist(i, j)), brute);
        let mut overlapping = 0;
        a.any_overlapping_pair(&b, &mut |_, _| {
            overlapping += 1;
            false
        });
        let brute_overlapping = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |&y| (x, y)))
            .filter(|&(x, y)| unit_box_at(x).overlaps(&unit_box_at(y)))
            .count();
        assert_eq!(overlapping, brute_overlapping);
        assert!(brute_overlapping > 0);
    }
}
