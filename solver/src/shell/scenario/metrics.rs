//! The paper's constraint-violation metric (§4.3, Fig. 13): the largest
//! per-triangle distance outside a boundary divided by that boundary's
//! bounding-box diagonal (0 when every point is inside).

use crate::shell::energy::model::TriangleStates;

/// Largest normalized violations of the two boundaries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Violations {
    /// Stretch boundary (dimensionless fraction of its diagonal).
    pub max_stretch: f64,
    /// Bending boundary (dimensionless fraction of its diagonal).
    pub max_bend: f64,
}

/// The violations of a set of triangle states.
pub fn violations(states: &TriangleStates) -> Violations {
    let worst = |d: &[f64]| d.iter().copied().fold(0.0, f64::max);
    Violations { max_stretch: worst(&states.stretch_distance), max_bend: worst(&states.bend_distance) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_points_count_as_zero() {
        let states = TriangleStates {
            strain: vec![],
            curvature: vec![],
            stretch_distance: vec![-0.3, 2e-5, -0.1],
            bend_distance: vec![-0.2, -0.4],
        };
        assert_eq!(violations(&states), Violations { max_stretch: 2e-5, max_bend: 0.0 });
    }
}
