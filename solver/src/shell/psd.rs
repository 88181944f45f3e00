//! Projection of symmetric element matrices onto the PSD cone (eigenvalues
//! clamped at zero), which keeps Newton's system positive semi-definite
//! (Teran et al. 2005 style per-element projection).

use super::dihedral::Mat12;

/// The nearest PSD matrix (Frobenius norm) to the symmetric `m`.
pub fn project_psd_12(m: &Mat12) -> Mat12 {
    let eigen = m.symmetric_eigen();
    let mut out = Mat12::zeros();
    for (value, vector) in eigen.eigenvalues.iter().zip(eigen.eigenvectors.column_iter()) {
        if *value > 0.0 {
            out += vector * vector.transpose() * *value;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_psd_matrices_and_clamps_negative_directions() {
        let a = Mat12::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
        let psd = a * a.transpose();
        assert!((project_psd_12(&psd) - psd).norm() < 1e-9 * psd.norm());
        let indefinite = a + a.transpose();
        let projected = project_psd_12(&indefinite);
        assert!(projected.symmetric_eigen().eigenvalues.min() > -1e-10);
        // Positive eigen-directions are untouched: m − P(m) is negative semi-definite.
        assert!((indefinite - projected).symmetric_eigen().eigenvalues.max() < 1e-10);
    }
}
