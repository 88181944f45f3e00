//! A fill-reducing elimination order for the Newton system of a flat sheet:
//! geometric nested dissection (George 1973, "Nested dissection of a regular
//! finite element mesh"; the coordinate-bisection variant of Heath & Raghavan
//! 1995). Nodes are split at the median of their rest coordinate along the
//! longer side of their bounding box; the nodes of the upper half coupled to
//! the lower half form a separator, numbered after both halves, which are
//! ordered the same way in turn. On a planar mesh the separators are
//! O(√n) nodes long, which bounds the Cholesky fill at O(n log n).

use nalgebra::Vector3;

/// Below this many nodes a part is numbered as it is (its fill is small).
const LEAF_NODES: usize = 16;

/// The nodes of `nodes` in nested-dissection elimination order. `positions`
/// are the rest positions (m, only x and y are used) and `neighbours[v]` the
/// nodes coupled to v (symmetric; others than `nodes` are ignored).
pub fn nested_dissection(nodes: &[usize], positions: &[Vector3<f64>], neighbours: &[Vec<usize>]) -> Vec<usize> {
    let mut order = Vec::with_capacity(nodes.len());
    // Which part each node is in while a part is split: 0 none, 1 lower, 2 upper.
    let mut side = vec![0u8; positions.len()];
    dissect(nodes.to_vec(), positions, neighbours, &mut side, &mut order);
    order
}

fn dissect(
    mut part: Vec<usize>,
    positions: &[Vector3<f64>],
    neighbours: &[Vec<usize>],
    side: &mut [u8],
    order: &mut Vec<usize>,
) {
    if part.len() <= LEAF_NODES {
        order.extend(part);
        return;
    }
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for &v in &part {
        lo = lo.inf(&positions[v]);
        hi = hi.sup(&positions[v]);
    }
    let axis = if hi.x - lo.x >= hi.y - lo.y { 0 } else { 1 };
    part.sort_unstable_by(|&a, &b| positions[a][axis].total_cmp(&positions[b][axis]).then(a.cmp(&b)));
    let upper = part.split_off(part.len() / 2);
    let lower = part;
    lower.iter().for_each(|&v| side[v] = 1);
    upper.iter().for_each(|&v| side[v] = 2);
    let (separator, upper): (Vec<usize>, Vec<usize>) =
        upper.into_iter().partition(|&v| neighbours[v].iter().any(|&n| side[n] == 1));
    lower.iter().chain(&upper).chain(&separator).for_each(|&v| side[v] = 0);
    dissect(lower, positions, neighbours, side, order);
    dissect(upper, positions, neighbours, side, order);
    order.extend(separator);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4-neighbour grid of `n × n` nodes, spacing 1.
    fn grid(n: usize) -> (Vec<Vector3<f64>>, Vec<Vec<usize>>) {
        let positions = (0..n * n).map(|v| Vector3::new((v % n) as f64, (v / n) as f64, 0.0)).collect();
        let neighbours = (0..n * n)
            .map(|v| {
                let (i, j) = (v % n, v / n);
                let mut list = Vec::new();
                if i > 0 {
                    list.push(v - 1);
                }
                if i + 1 < n {
                    list.push(v + 1);
                }
                if j > 0 {
                    list.push(v - n);
                }
                if j + 1 < n {
                    list.push(v + n);
                }
                list
            })
            .collect();
        (positions, neighbours)
    }

    #[test]
    fn the_order_is_a_permutation_ending_with_the_top_separator() {
        let n = 20;
        let (positions, neighbours) = grid(n);
        let nodes: Vec<usize> = (0..n * n).collect();
        let order = nested_dissection(&nodes, &positions, &neighbours);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, nodes);
        // The first cut is at x = 10 (the median of 0..19 along x); its
        // separator, the column x = 10, is eliminated last.
        let last: Vec<usize> = order[order.len() - n..].to_vec();
        assert!(last.iter().all(|&v| v % n == 10), "{last:?}");
        // Separated parts never meet: no node of the left half (x < 10) is a
        // neighbour of one of the right half (x > 10).
        for v in (0..n * n).filter(|v| v % n < 10) {
            assert!(neighbours[v].iter().all(|&w| w % n <= 10));
        }
    }

    #[test]
    fn nodes_outside_the_given_set_are_left_out() {
        let (positions, neighbours) = grid(12);
        let nodes: Vec<usize> = (0..144).filter(|v| v % 3 != 0).collect();
        let order = nested_dissection(&nodes, &positions, &neighbours);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, nodes);
    }
}
