//! Quasi-rigid elements as affine bodies (Lan et al. 2022, "Affine Body Dynamics").
//!
//! Every body has 12 degrees of freedom `q = [p, a1, a2, a3]`: a translation `p` and the
//! three columns of a 3×3 matrix `A`. A surface point with rest offset `x̄` from the
//! body's centre of mass sits at `x = p + A·x̄`, which is *linear* in `q`; a stiff
//! orthogonality potential keeps `A` a rotation. Linearity is what lets ordinary
//! linear CCD certify a step and lets Hessians map through a constant Jacobian.

pub mod affine;
pub mod orthogonality;
