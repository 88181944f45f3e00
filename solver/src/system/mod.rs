//! A set of affine bodies and their copies, with the contact and orthogonality energies
//! of the whole set in one global dof vector.
//!
//! A *copy* is one placement of a body: the body itself, or a periodic image whose
//! points are shifted by a displacement that is linear in scalar dofs (the cell's
//! macroscopic stretches). Every point of every copy is therefore linear in the dofs:
//! `x = p_b + A_b·x̄ + Σ_t q_t·c_t`. Contact acts between the primitives of the copy
//! pairs a scenario lists.

mod assembly;
mod candidate_cache;
mod candidates;
mod contact_energy;

pub use assembly::{add_block_hessian, VertexJacobian};
pub use candidates::{Candidate, Configuration, PrimitiveTrees};

use crate::bodies::affine::{self, DOFS_PER_BODY};
use crate::geometry::ElementShape;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::sync::Arc;

/// Contact and body-model parameters.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ContactParams {
    /// Barrier activation distance d̂ (mm): contact forces act at gaps below it.
    pub d_hat: f64,
    /// Barrier stiffness κ (N·mm⁻¹): pairs get `κ·d̂²/ŝ²` times the squared-distance barrier,
    /// so that the energy `κ·d̂²·b(s, ŝ)/ŝ²` is a function of the gap fraction alone.
    pub barrier_stiffness: f64,
    /// Orthogonality stiffness κ_o (N/mm²), multiplied by each body's volume.
    pub orthogonality_stiffness: f64,
    /// Fraction of the CCD-certified time a step may take (additive CCD already keeps a
    /// tenth of each pair's gap at the certified time, see [`crate::contact::ccd`]).
    pub ccd_fraction: f64,
    /// Project per-primitive Hessians to PSD (Newton needs it; derivative checks turn it off).
    #[serde(default = "project_by_default")]
    pub project_hessians: bool,
}

fn project_by_default() -> bool {
    true
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            d_hat: 5e-3,
            barrier_stiffness: 40.0,
            orthogonality_stiffness: 1e4,
            ccd_fraction: 0.9,
            project_hessians: true,
        }
    }
}

/// One body: a shape placed at rest.
#[derive(Clone, Debug)]
pub struct Body {
    /// The body's element shape.
    pub shape: Arc<ElementShape>,
    /// Rest offsets x̄ of the shape's vertices from the centre of mass, in world axes.
    pub rest_offsets: Vec<Vector3<f64>>,
    /// Centre of mass at rest (world, mm).
    pub rest_center: Vector3<f64>,
    /// Rotation of the element frame at rest (world from element).
    pub rest_rotation: Matrix3<f64>,
    /// Hierarchies over the shape's primitives, built at rest and traversed through
    /// the body's motion at every evaluation: a quasi-rigid body keeps its
    /// primitives' neighbourhoods.
    pub primitive_trees: Arc<PrimitiveTrees>,
}

impl Body {
    /// A body whose element frame sits at `position` with `rotation`.
    pub fn placed(shape: Arc<ElementShape>, position: &Vector3<f64>, rotation: &Matrix3<f64>) -> Self {
        let rest_offsets: Vec<_> = shape.vertices.iter().map(|v| rotation * (v - shape.center_of_mass)).collect();
        let rest_center = position + rotation * shape.center_of_mass;
        let primitive_trees = Arc::new(PrimitiveTrees::at_rest(&shape, &rest_offsets));
        Self { shape, rest_offsets, rest_center, rest_rotation: *rotation, primitive_trees }
    }

    /// The body's size: the largest distance of a vertex from its centre of mass at rest,
    /// max |x̄| (mm), the radius of its bounding sphere about that centre.
    pub fn size(&self) -> f64 {
        self.rest_offsets.iter().map(|x| x.norm()).fold(0.0, f64::max)
    }

    /// World position of an element-frame point `v` when the body has dofs `q`.
    pub fn map_point(&self, q: &[f64], v: &Vector3<f64>) -> Vector3<f64> {
        affine::point_position(q, &(self.rest_rotation * (v - self.shape.center_of_mass)))
    }
}

/// `(A, t)`: the map `x = A·x̄ + t` of rest offsets to world points (mm).
pub type AffineMap = (Matrix3<f64>, Vector3<f64>);

/// A placement of a body whose points move with extra scalar dofs.
#[derive(Clone, Debug)]
pub struct BodyCopy {
    /// Index of the placed body in [`ContactSystem::bodies`].
    pub body: usize,
    /// `(dof, c)`: the copy's points are shifted by `q[dof]·c`.
    pub shift: Vec<(usize, Vector3<f64>)>,
}

/// Bodies, copies, the copy pairs that may touch, and the dof layout
/// `[body 0 (12), body 1 (12), …, extra scalar dofs]`.
#[derive(Clone, Debug)]
pub struct ContactSystem {
    /// The bodies, each with 12 dofs.
    pub bodies: Vec<Body>,
    /// Placements of the bodies; contacts are between copies.
    pub copies: Vec<BodyCopy>,
    /// Pairs of copy indices whose primitives may touch.
    pub copy_pairs: Vec<(usize, usize)>,
    /// Number of extra scalar dofs after the bodies' dofs.
    pub extra_dofs: usize,
    /// Barrier, orthogonality and CCD parameters.
    pub params: ContactParams,
    candidate_cache: candidate_cache::CandidateCache,
}

impl ContactSystem {
    /// A system of `bodies` placed as `copies`, with contact between the `copy_pairs`
    /// and `extra_dofs` scalar dofs after the bodies'.
    pub fn new(
        bodies: Vec<Body>,
        copies: Vec<BodyCopy>,
        copy_pairs: Vec<(usize, usize)>,
        extra_dofs: usize,
        params: ContactParams,
    ) -> Self {
        Self { bodies, copies, copy_pairs, extra_dofs, params, candidate_cache: Default::default() }
    }

    /// Total number of dofs.
    pub fn dofs(&self) -> usize {
        DOFS_PER_BODY * self.bodies.len() + self.extra_dofs
    }

    /// Index of the first extra (scalar) dof.
    pub fn first_extra_dof(&self) -> usize {
        DOFS_PER_BODY * self.bodies.len()
    }

    /// The rest state: every body at its rest centre with `A = I`; extra dofs zero.
    pub fn rest_dofs(&self) -> DVector<f64> {
        let mut q = DVector::zeros(self.dofs());
        for (b, body) in self.bodies.iter().enumerate() {
            let dofs = affine::dofs_from(&body.rest_center, &Matrix3::identity());
            q.rows_mut(DOFS_PER_BODY * b, DOFS_PER_BODY).copy_from_slice(&dofs);
        }
        q
    }

    /// The dofs of body `b`.
    pub fn body_dofs<'a>(&self, q: &'a DVector<f64>, b: usize) -> &'a [f64] {
        &q.as_slice()[DOFS_PER_BODY * b..DOFS_PER_BODY * (b + 1)]
    }

    /// World positions of the vertices of copy `c`.
    pub fn copy_vertices(&self, q: &DVector<f64>, c: usize) -> Vec<Vector3<f64>> {
        let copy = &self.copies[c];
        let dofs = self.body_dofs(q, copy.body);
        let shift: Vector3<f64> = copy.shift.iter().map(|(t, coefficient)| q[*t] * coefficient).sum();
        self.bodies[copy.body].rest_offsets.iter().map(|x| affine::point_position(dofs, x) + shift).collect()
    }

    /// The affine map `x = A·x̄ + t` of copy `c`'s rest offsets at `q`.
    pub fn copy_affine_map(&self, q: &DVector<f64>, c: usize) -> AffineMap {
        let copy = &self.copies[c];
        let dofs = self.body_dofs(q, copy.body);
        let shift: Vector3<f64> = copy.shift.iter().map(|(t, coefficient)| q[*t] * coefficient).sum();
        (affine::linear_part(dofs), affine::translation(dofs) + shift)
    }

    /// World positions of every copy's vertices.
    pub fn all_copy_vertices(&self, q: &DVector<f64>) -> Vec<Vec<Vector3<f64>>> {
        (0..self.copies.len()).map(|c| self.copy_vertices(q, c)).collect()
    }

    /// The Jacobian of vertex `v` of copy `c` (constant: positions are linear in q).
    pub fn vertex_jacobian(&self, c: usize, v: usize) -> VertexJacobian<'_> {
        let copy = &self.copies[c];
        VertexJacobian {
            body: copy.body,
            coefficients: affine::point_coefficients(&self.bodies[copy.body].rest_offsets[v]),
            shift: &copy.shift,
        }
    }

    /// Length scale of each dof (mm per unit), for stopping rules: 1 for translations,
    /// the body size for the linear part, `extra_scales` for the extra dofs.
    pub fn dof_scales(&self, extra_scales: &[f64]) -> DVector<f64> {
        let mut scales = DVector::from_element(self.dofs(), 1.0);
        for (b, body) in self.bodies.iter().enumerate() {
            scales.rows_mut(DOFS_PER_BODY * b + 3, 9).fill(body.size());
        }
        scales.rows_mut(self.first_extra_dof(), self.extra_dofs).copy_from_slice(extra_scales);
        scales
    }

    /// Orthogonality potential of all bodies, added into `gradient`/`hessian` when given
    /// (the Hessian PSD-projected as the parameters say).
    pub fn orthogonality(&self, q: &DVector<f64>, derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        self.orthogonality_projected(q, derivatives, self.params.project_hessians)
    }

    /// [`ContactSystem::orthogonality`] with its Hessian projected or not by `project`.
    pub fn orthogonality_projected(
        &self,
        q: &DVector<f64>,
        mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>,
        project: bool,
    ) -> f64 {
        let mut energy = 0.0;
        for (b, body) in self.bodies.iter().enumerate() {
            let a = affine::linear_part(self.body_dofs(q, b));
            let stiffness_volume = self.params.orthogonality_stiffness * body.shape.volume;
            let (e, g, h) = crate::bodies::orthogonality::orthogonality_potential(&a, stiffness_volume);
            energy += e;
            if let Some((gradient, hessian)) = derivatives.as_mut() {
                let first = DOFS_PER_BODY * b + 3;
                let mut gradient_rows = gradient.rows_mut(first, 9);
                gradient_rows += g;
                let h = if project { crate::contact::project_to_psd(&h) } else { h };
                let mut block = hessian.view_mut((first, first), (9, 9));
                block += h;
            }
        }
        energy
    }
}

impl ContactSystem {
    /// Copy pairs that interpenetrate at `q`, by the exact intersection tests of
    /// [`crate::geometry`] (not by trusting the barrier).
    pub fn intersecting_pairs(&self, q: &DVector<f64>) -> Vec<(usize, usize)> {
        let positions = self.all_copy_vertices(q);
        self.copy_pairs
            .iter()
            .copied()
            .filter(|&(a, b)| {
                let shape = |c: usize| &*self.bodies[self.copies[c].body].shape;
                crate::geometry::shapes_intersect(shape(a), &positions[a], shape(b), &positions[b])
            })
            .collect()
    }
}

impl ContactSystem {
    /// The deformed surfaces of `copies` as one triangle mesh, with one named group
    /// (`body{b}` or `body{b}_image{c}`) per copy, for output.
    pub fn surfaces(&self, q: &DVector<f64>, copies: &[usize]) -> (crate::mesh_io::TriangleMesh, Vec<(String, usize)>) {
        let mut mesh = crate::mesh_io::TriangleMesh::default();
        let mut groups = Vec::new();
        for &c in copies {
            let copy = &self.copies[c];
            let body = &self.bodies[copy.body];
            let surface = body.shape.surface(SURFACE_SEGMENTS_AROUND);
            let dofs = self.body_dofs(q, copy.body);
            let shift: Vector3<f64> = copy.shift.iter().map(|(t, s)| q[*t] * s).sum();
            let name =
                if c == copy.body { format!("body{}", copy.body) } else { format!("body{}_image{c}", copy.body) };
            groups.push((name, mesh.triangles.len()));
            let first = mesh.vertices.len();
            mesh.vertices.extend(surface.vertices.iter().map(|v| body.map_point(dofs, v) + shift));
            mesh.triangles.extend(surface.triangles.iter().map(|t| t.map(|i| i + first)));
        }
        (mesh, groups)
    }
}

/// Facets around a tube's cross-section in output surfaces.
const SURFACE_SEGMENTS_AROUND: usize = 12;

impl ContactSystem {
    /// `q` with every body's linear part replaced by its nearest rotation (polar
    /// decomposition), which leaves the body exactly rigid.
    pub fn rigid_projection(&self, q: &DVector<f64>) -> DVector<f64> {
        let mut projected = q.clone();
        for b in 0..self.bodies.len() {
            let a = affine::linear_part(self.body_dofs(q, b));
            let svd = a.svd(true, true);
            let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else { continue };
            let rotation = u * v_t;
            if rotation.determinant() < 0.0 {
                continue; // an inverted body has no nearby rotation; leave it to the energy
            }
            projected.rows_mut(DOFS_PER_BODY * b + 3, 9).copy_from_slice(rotation.as_slice());
        }
        projected
    }
}
