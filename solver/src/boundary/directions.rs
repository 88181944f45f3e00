//! Unit directions of strain-space points after normalizing each axis by its range
//! (paper §3.3), with duplicate directions merged.

use super::BoundaryError;
use nalgebra::Vector3;
use std::collections::HashMap;

/// Directions closer than this (chord length on the unit sphere, ≈ radians) are one
/// direction. It is far above rounding (1e-16), so every kept direction is a strict
/// extreme point of the hull of all kept directions (the sagitta 1e-12 of the sphere
/// between neighbours dominates rounding).
pub const DIRECTION_TOLERANCE: f64 = 1e-6;

/// The distinct directions of a point set.
pub(super) struct Directions {
    /// For each distinct direction, the index of the input point kept for it: the one
    /// farthest out in normalized coordinates.
    pub kept: Vec<usize>,
    /// The unit direction of each kept point, in normalized coordinates.
    pub unit: Vec<Vector3<f64>>,
    /// How many input points were merged into another point's direction.
    pub merged: usize,
}

/// Per-axis range (max − min) of the points; an error names an axis with no range.
pub(super) fn axis_ranges(points: &[Vector3<f64>], axes: &[String; 3]) -> Result<Vector3<f64>, BoundaryError> {
    let mut range = Vector3::zeros();
    for k in 0..3 {
        let (low, high) =
            points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[k]), hi.max(p[k])));
        range[k] = high - low;
        if range[k] <= 0.0 {
            return Err(BoundaryError::ZeroRange { axis: axes[k].clone() });
        }
    }
    Ok(range)
}

fn cell_of(direction: &Vector3<f64>) -> [i64; 3] {
    direction.map(|c| (c / DIRECTION_TOLERANCE).floor() as i64).into()
}

/// Unit directions of `points / range` (component-wise), duplicates merged. Points
/// must be finite and none at the origin.
pub(super) fn distinct_directions(points: &[Vector3<f64>], range: &Vector3<f64>) -> Directions {
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    let mut kept: Vec<usize> = Vec::new();
    let mut unit: Vec<Vector3<f64>> = Vec::new();
    let mut radius: Vec<f64> = Vec::new();
    let mut merged = 0;
    for (index, point) in points.iter().enumerate() {
        let scaled = point.component_div(range);
        let length = scaled.norm();
        let direction = scaled / length;
        let cell = cell_of(&direction);
        let mut twin = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [cell[0] + dx, cell[1] + dy, cell[2] + dz];
                    for &slot in grid.get(&key).map(Vec::as_slice).unwrap_or(&[]) {
                        if (unit[slot] - direction).norm() < DIRECTION_TOLERANCE {
                            twin = Some(slot);
                            break 'search;
                        }
                    }
                }
            }
        }
        match twin {
            Some(slot) => {
                merged += 1;
                if length > radius[slot] {
                    kept[slot] = index;
                    radius[slot] = length;
                }
            }
            None => {
                grid.entry(cell).or_default().push(kept.len());
                kept.push(index);
                unit.push(direction);
                radius.push(length);
            }
        }
    }
    Directions { kept, unit, merged }
}
