//! Where the periodic cylinder's axis sits and how a lattice offset maps onto it.
//!
//! The sheet bends along dp about an axis parallel to do at height 1/κ above the apex (the
//! cell's rest centre). The image at lattice offset `t`, with `a = dp·t` and `b = do·t`, is
//! the cell turned by the angle `φ = κa` about that axis and moved by `λo·b` along it:
//! `x ↦ c + R(φ)(x − c) + (sin φ/κ)·dp + ((1 − cos φ)/κ)·ẑ + λo·b·do`, where `c` is the apex
//! and `R(φ)` turns dp toward +ẑ. The translation is the apex's own path on the circle of
//! curvature κ, finite as κ → 0, where the map becomes the flat cell's translation by `t`.

use crate::scenarios::cylinder_wrap::{CylinderWrap, WrapHeights};
use crate::scenarios::jet::Jet;
use nalgebra::Vector3;

/// Below this |φ| the apex path uses its series (truncation φ⁶/5040, against a cancellation
/// of ~1e-16/φ² in `1 − cos φ`).
const SERIES_BELOW: f64 = 1e-2;

/// The cylinder's axes and the dofs of its two unknowns.
#[derive(Clone, Debug)]
pub(super) struct CylinderFrame {
    /// Bending direction dp (unit, in-plane).
    pub dp: Vector3<f64>,
    /// Axis direction do (unit, in-plane).
    pub dor: Vector3<f64>,
    /// The apex c: the cell's rest centre (mm).
    pub apex: Vector3<f64>,
    /// Index of κ (1/mm) in the dof vector; the axial stretch λo follows it.
    pub kappa_dof: usize,
}

impl CylinderFrame {
    /// The flat sheet's wrap onto this cylinder.
    pub fn wrap(&self) -> CylinderWrap {
        CylinderWrap {
            dp: self.dp.xy(),
            dor: self.dor.xy(),
            apex: self.apex.xy(),
            kappa_dof: self.kappa_dof,
            heights: WrapHeights::AlongNormal { apex_height: self.apex.z },
        }
    }
}

/// The rigid motion of one image at angle φ = κa, as jets: `cos φ`, `sin φ` and the apex's
/// displacement `(sin φ/κ, (1 − cos φ)/κ)` along dp and ẑ.
pub(super) struct ImageTurn<const N: usize> {
    pub cos: Jet<N>,
    pub sin: Jet<N>,
    pub along: Jet<N>,
    pub up: Jet<N>,
}

impl<const N: usize> ImageTurn<N> {
    /// The turn of the image at offset `a` (mm) along dp, for curvature `kappa`.
    pub fn new(kappa: Jet<N>, a: f64) -> Self {
        let angle = kappa * a;
        let (cos, sin) = (angle.cos(), angle.sin());
        if angle.value.abs() < SERIES_BELOW {
            // sin φ/κ = a(1 − φ²/6 + φ⁴/120), (1 − cos φ)/κ = aφ/2·(1 − φ²/12 + φ⁴/360).
            let a2 = angle * angle;
            let along = (a2 * (a2 * (1.0 / 120.0) + (-1.0 / 6.0)) + 1.0) * a;
            let up = angle * (a2 * (a2 * (1.0 / 360.0) + (-1.0 / 12.0)) + 1.0) * (0.5 * a);
            return Self { cos, sin, along, up };
        }
        let inverse = kappa.recip();
        Self { along: sin * inverse, up: (-cos + 1.0) * inverse, cos, sin }
    }

    /// `R(φ)·w` for a vector `w` given by its world components.
    pub fn rotate(&self, frame: &CylinderFrame, w: [Jet<N>; 3]) -> [Jet<N>; 3] {
        let along = |d: &Vector3<f64>| w[0] * d.x + w[1] * d.y + w[2] * d.z;
        let (alpha, beta, gamma) = (along(&frame.dp), along(&frame.dor), w[2]);
        let turned_along = alpha * self.cos - gamma * self.sin;
        let turned_up = alpha * self.sin + gamma * self.cos;
        std::array::from_fn(|k| turned_along * frame.dp[k] + beta * frame.dor[k] + turned_up * (k == 2) as u8 as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(theta: f64) -> CylinderFrame {
        CylinderFrame {
            dp: Vector3::new(theta.cos(), theta.sin(), 0.0),
            dor: Vector3::new(-theta.sin(), theta.cos(), 0.0),
            apex: Vector3::new(0.4, -0.3, 0.1),
            kappa_dof: 0,
        }
    }

    #[test]
    fn the_turn_carries_the_apex_along_the_circle_and_rotates_rigidly() {
        let f = frame(0.6);
        for (kappa, a) in [(0.3, 5.0), (-0.2, 7.0), (1e-5, 6.0), (0.0, 4.0)] {
            let turn = ImageTurn::<1>::new(Jet::constant(kappa), a);
            // The apex's path: a point of the circle of curvature κ at arc length a.
            let (along, up) = if kappa == 0.0 {
                (a, 0.0)
            } else {
                (f64::sin(kappa * a) / kappa, 2.0 * f64::sin(0.5 * kappa * a).powi(2) / kappa)
            };
            assert!((turn.along.value - along).abs() < 1e-13 && (turn.up.value - up).abs() < 1e-13, "{kappa} {a}");
            // R keeps lengths and do, and turns dp by φ toward +z.
            let w = [Jet::constant(0.3), Jet::constant(-1.2), Jet::constant(0.7)];
            let turned = turn.rotate(&f, w).map(|j| j.value);
            let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!((norm(turned) - norm(w.map(|j| j.value))).abs() < 1e-13);
            let dp = turn.rotate(&f, [f.dp.x, f.dp.y, 0.0].map(Jet::constant)).map(|j| j.value);
            let angle = kappa * a;
            assert!((dp[2] - angle.sin()).abs() < 1e-13 && (dp[0] - angle.cos() * f.dp.x).abs() < 1e-13);
            let dor = turn.rotate(&f, [f.dor.x, f.dor.y, 0.0].map(Jet::constant)).map(|j| j.value);
            assert!((dor[0] - f.dor.x).abs() < 1e-15 && dor[2].abs() < 1e-15);
        }
    }

    #[test]
    fn the_turn_is_smooth_through_the_series_switch() {
        // Central differences in κ of the apex path on both sides of |φ| = 1e-2.
        for kappa in [1.9e-3, 2.1e-3, 0.05] {
            let a = 5.0;
            let turn = ImageTurn::<1>::new(Jet::variable(kappa, 0), a);
            let h = 1e-6;
            let value = |k: f64| {
                let t = ImageTurn::<1>::new(Jet::constant(k), a);
                (t.along.value, t.up.value)
            };
            let (plus, minus) = (value(kappa + h), value(kappa - h));
            let fd = ((plus.0 - minus.0) / (2.0 * h), (plus.1 - minus.1) / (2.0 * h));
            assert!((fd.0 - turn.along.gradient[0]).abs() < 1e-6, "{kappa}: {} vs {}", fd.0, turn.along.gradient[0]);
            assert!((fd.1 - turn.up.gradient[0]).abs() < 1e-6, "{kappa}: {} vs {}", fd.1, turn.up.gradient[0]);
            let h2 = 1e-4;
            let second = (value(kappa + h2).1 - 2.0 * value(kappa).1 + value(kappa - h2).1) / (h2 * h2);
            assert!(
                (second - turn.up.hessian[(0, 0)]).abs() < 1e-4,
                "{kappa}: {second} vs {}",
                turn.up.hessian[(0, 0)]
            );
        }
    }
}
