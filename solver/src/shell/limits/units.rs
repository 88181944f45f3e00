//! The one place where the shell's units meet the rest of the project.
//!
//! The macro-scale shell works in SI: metres, newtons, pascals, kilograms,
//! joules. Strain-space boundaries arrive from the native-scale pipeline in its
//! units (mm, N): stretch boundaries in dimensionless Green strain, bending
//! boundaries in curvature 1/mm. They are converted when loaded
//! ([`crate::shell::limits::strain_boundary::StrainBoundary::bending_from_mesh_per_mm`]).
//!
//! Penalty stiffness k (paper eq. 5, `k·Ā·d̂³` per triangle) is given in N/mm,
//! i.e. N·mm of energy per mm² of rest area, with d̂ the distance outside the
//! boundary divided by the boundary's bounding-box diagonal (the paper's
//! violation metric), so one k serves both strain spaces. The paper's k = 1e7
//! (N/mm) keeps violations below 0.01 % in its scenarios.

/// Metres per millimetre.
pub const METRES_PER_MM: f64 = 1e-3;

/// Curvature in 1/m of a curvature of 1/mm.
pub const PER_METRE_PER_PER_MM: f64 = 1e3;

/// A penalty stiffness in N/mm expressed in SI (N/m = J/m²).
pub fn penalty_stiffness_si(k_newton_per_mm: f64) -> f64 {
    k_newton_per_mm / METRES_PER_MM
}

#[cfg(test)]
mod tests {
    #[test]
    fn conversions() {
        assert_eq!(super::penalty_stiffness_si(1e7), 1e10);
        assert_eq!(super::PER_METRE_PER_PER_MM * super::METRES_PER_MM, 1.0);
    }
}
