//! Axis-aligned bounding boxes (mm), shared by the exact proximity queries of
//! posed shapes and the contact broad phase.

use nalgebra::Vector3;

/// A closed axis-aligned box `[min, max]` (mm): boxes that touch overlap. The
/// empty box has `min = +∞`, `max = −∞` and overlaps nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The corner with the least coordinates (mm).
    pub min: Vector3<f64>,
    /// The corner with the greatest coordinates (mm).
    pub max: Vector3<f64>,
}

impl Aabb {
    /// The box containing no point.
    pub fn empty() -> Self {
        Self { min: Vector3::repeat(f64::INFINITY), max: Vector3::repeat(f64::NEG_INFINITY) }
    }

    /// The smallest box containing the points, e.g. a primitive's vertices at the
    /// start and end of a step (`Aabb::from_points(start.iter().chain(&end))`).
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Vector3<f64>>) -> Self {
        let mut aabb = Self::empty();
        for point in points {
            // Per coordinate rather than `Vector3::inf`/`sup`, which the broad phase's
            // leaf boxes spent a fifth of a bending probe in.
            for axis in 0..3 {
                aabb.min[axis] = aabb.min[axis].min(point[axis]);
                aabb.max[axis] = aabb.max[axis].max(point[axis]);
            }
        }
        aabb
    }

    /// The box grown by `margin` (mm) on every side, e.g. by a primitive's radius.
    pub fn inflated(&self, margin: f64) -> Self {
        Self { min: self.min.add_scalar(-margin), max: self.max.add_scalar(margin) }
    }

    /// The box moved by `shift` (mm), e.g. to a periodic image.
    pub fn translated(&self, shift: &Vector3<f64>) -> Self {
        Self { min: self.min + shift, max: self.max + shift }
    }

    /// The smallest box containing both boxes.
    pub fn merged(&self, other: &Aabb) -> Self {
        Self { min: self.min.inf(&other.min), max: self.max.sup(&other.max) }
    }

    /// Whether the closed boxes share a point (touching counts).
    pub fn overlaps(&self, other: &Aabb) -> bool {
        (0..3).all(|axis| self.min[axis] <= other.max[axis] && other.min[axis] <= self.max[axis])
    }

    /// Euclidean distance between the boxes (mm; 0 if they overlap): a lower bound
    /// on the distance between anything inside them.
    pub fn distance(&self, other: &Aabb) -> f64 {
        let gap = (self.min - other.max).sup(&(other.min - self.max)).sup(&Vector3::zeros());
        gap.norm()
    }

    /// Sum of the side lengths (mm), a size for choosing which box to split.
    pub fn extent_sum(&self) -> f64 {
        (self.max - self.min).sum()
    }

    /// The centre (mm); meaningless for the empty box.
    pub fn center(&self) -> Vector3<f64> {
        (self.min + self.max) / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box_at(x: f64) -> Aabb {
        Aabb::from_points(&[Vector3::new(x, 0., 0.), Vector3::new(x + 1., 1., 1.)])
    }

    #[test]
    fn box_distance_and_overlap() {
        let a = unit_box_at(0.0);
        assert!(a.overlaps(&unit_box_at(1.0)));
        assert!(!a.overlaps(&unit_box_at(1.5)));
        assert_eq!(a.distance(&unit_box_at(3.0)), 2.0);
        assert_eq!(a.distance(&unit_box_at(0.5)), 0.0);
    }

    #[test]
    fn boxes_bound_points_inflate_and_overlap() {
        let points = [Vector3::new(1.0, -2.0, 0.5), Vector3::new(-1.0, 3.0, 0.0)];
        let aabb = Aabb::from_points(&points);
        assert_eq!(aabb.min, Vector3::new(-1.0, -2.0, 0.0));
        assert_eq!(aabb.max, Vector3::new(1.0, 3.0, 0.5));
        let far = Aabb::from_points(&[Vector3::new(1.5, 0.0, 0.0)]);
        assert!(!aabb.overlaps(&far));
        assert!(aabb.inflated(0.5).overlaps(&far), "touching after inflation counts");
        assert!(!aabb.inflated(0.49).overlaps(&far));
        assert!(!Aabb::empty().overlaps(&aabb));
        assert_eq!(aabb.merged(&far).max.x, 1.5);
    }
}
