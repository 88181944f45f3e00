//! The limits of one material: its stretch and bending boundaries in shell
//! units, and their splines.

use crate::shell::limits::strain_boundary::StrainBoundary;
use serde::Serialize;

/// The two strain-space boundaries of a characterized material, in shell units.
#[derive(Clone, Debug)]
pub struct MaterialLimits {
    /// In-plane limit on `(Exx, Eyy, Exy)`.
    pub stretch: StrainBoundary,
    /// Bending limit on `(κxx, κyy, κxy)` in 1/m.
    pub bend: StrainBoundary,
}

impl MaterialLimits {
    /// Both boundaries with their splines ([`StrainBoundary::smoothed`], `cells`
    /// cells), and how far each departs from its mesh's distance.
    pub fn smoothed(&self, cells: usize) -> (Self, SplineDeparture) {
        let (stretch, stretch_departure) = self.stretch.clone().smoothed(cells);
        let (bend, bend_departure) = self.bend.clone().smoothed(cells);
        let departure =
            SplineDeparture { stretch: stretch_departure / stretch.diagonal(), bend: bend_departure / bend.diagonal() };
        (Self { stretch, bend }, departure)
    }
}

/// How far the splines of [`MaterialLimits::smoothed`] depart from the boundary
/// meshes' distances, as fractions of the boundaries' diagonals.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SplineDeparture {
    /// Stretch boundary.
    pub stretch: f64,
    /// Bending boundary.
    pub bend: f64,
}
