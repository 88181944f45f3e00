//! The frame of a bending patch: each body centre's coordinates from the target's apex
//! (`u`, `v` along dp, do, `z` above its rest height) and the target's two curvatures, as
//! jets of the local variables (x, y, z, κp, κo) that both ties differentiate.

use super::bent_surface::ImplicitSurface;
use crate::bodies::affine::DOFS_PER_BODY;
use crate::scenarios::cylinder_wrap::{CylinderWrap, WrapHeights};
use crate::scenarios::jet::Jet;
use nalgebra::{DVector, Vector2};

/// Where a patch's target surface sits and which dofs carry its curvatures.
pub(super) struct PatchFrame {
    /// Principal direction dp (unit, in-plane).
    pub dp: Vector2<f64>,
    /// Orthogonal direction do (unit, in-plane).
    pub dor: Vector2<f64>,
    /// In-plane centre of the patch (the surface's apex), world (mm).
    pub center: Vector2<f64>,
    /// Rest height z̄_b of each body's centre (mm).
    pub rest_heights: Vec<f64>,
    /// Index of κp in the dof vector (κo follows it).
    pub kappa_dof: usize,
}

/// One body centre in the frame of the apex, with the target's curvatures.
pub(super) struct LocalPoint {
    pub u: Jet<5>,
    pub v: Jet<5>,
    pub z: Jet<5>,
    pub kappa_p: Jet<5>,
    pub kappa_o: Jet<5>,
}

impl PatchFrame {
    /// Body `body`'s centre at `q` in the frame, `(u, v, z)` as jets whose local variables
    /// 0, 1, 2 are its centre's x, y, z, and those three dof indices.
    pub fn offset<const N: usize>(&self, q: &DVector<f64>, body: usize) -> ([Jet<N>; 3], [usize; 3]) {
        let index = Self::centre_dofs(body);
        let [x, y, z]: [Jet<N>; 3] = std::array::from_fn(|i| Jet::variable(q[index[i]], i));
        let (x, y) = (x + (-self.center.x), y + (-self.center.y));
        let offset = [x * self.dp.x + y * self.dp.y, x * self.dor.x + y * self.dor.y, z + (-self.rest_heights[body])];
        (offset, index)
    }

    /// The dof indices of body `body`'s centre (x, y, z).
    pub fn centre_dofs(body: usize) -> [usize; 3] {
        let base = DOFS_PER_BODY * body;
        [base, base + 1, base + 2]
    }

    /// Body `body`'s centre at `q` in the frame, and the dof indices of the local variables
    /// (its centre's x, y, z, then κp, κo).
    pub fn local(&self, q: &DVector<f64>, body: usize) -> (LocalPoint, [usize; 5]) {
        let ([u, v, z], [x, y, height]) = self.offset::<5>(q, body);
        let index = [x, y, height, self.kappa_dof, self.kappa_dof + 1];
        let point = LocalPoint {
            u,
            v,
            z,
            kappa_p: Jet::variable(q[self.kappa_dof], 3),
            kappa_o: Jet::variable(q[self.kappa_dof + 1], 4),
        };
        (point, index)
    }

    /// Smallest distance of a body centre at `q` from the singular set of `surface` (the
    /// torus's sweep axis; mm, infinite for κo = 0 and for the paraboloid).
    pub fn axis_clearance(&self, q: &DVector<f64>, surface: ImplicitSurface) -> f64 {
        (0..self.bodies())
            .map(|body| {
                let (point, _) = self.local(q, body);
                surface.singular_clearance(point.v.value, point.z.value, point.kappa_o.value)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The cylinder of curvature κp this frame's target is under uniaxial bending.
    pub fn wrap(&self) -> CylinderWrap {
        CylinderWrap {
            dp: self.dp,
            dor: self.dor,
            apex: self.center,
            kappa_dof: self.kappa_dof,
            heights: WrapHeights::Vertical,
        }
    }

    /// Number of bodies.
    pub fn bodies(&self) -> usize {
        self.rest_heights.len()
    }
}
