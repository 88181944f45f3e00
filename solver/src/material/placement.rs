//! Checked placements (position and rotation) of parts and instances.

use super::errors::Report;
use super::limits::MAX_EXTENT;
use super::spec::RotationSpec;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// The position as a vector, or `None` after reporting a non-finite or
/// out-of-range coordinate under `field`.
pub(crate) fn checked_position(position: &[f64; 3], field: &str, report: &mut Report) -> Option<Vector3<f64>> {
    if let Some(k) = position.iter().position(|c| !c.is_finite() || c.abs() > MAX_EXTENT) {
        report.add(
            format!("{field}[{k}]"),
            format!("must be a finite coordinate within ±{MAX_EXTENT} mm, got {}", position[k]),
        );
        return None;
    }
    Some(Vector3::from(*position))
}

/// The rotation matrix (identity when absent), or `None` after reporting a
/// zero or non-finite axis or a non-finite angle under `field`.
pub(crate) fn checked_rotation(
    rotation: &Option<RotationSpec>,
    field: &str,
    report: &mut Report,
) -> Option<Matrix3<f64>> {
    let Some(r) = rotation else { return Some(Matrix3::identity()) };
    let axis = Vector3::from(r.axis);
    let mut ok = true;
    if !axis.iter().all(|c| c.is_finite()) || axis.norm() == 0.0 {
        report.add(format!("{field}.axis"), format!("must be a finite, non-zero vector, got {:?}", r.axis));
        ok = false;
    }
    if !r.degrees.is_finite() {
        report.add(format!("{field}.degrees"), format!("must be a finite angle, got {}", r.degrees));
        ok = false;
    }
    ok.then(|| *Rotation3::from_axis_angle(&Unit::new_normalize(axis), r.degrees.to_radians()).matrix())
}
