//! The macro-scale shell model (paper §3.4): internal energy of a
//! sheet = membrane regularizer + bending regularizer + strain-space limit
//! penalties, with gradient and PSD-safe Hessian over the node positions.

use crate::shell::energy::dihedral::{dihedral_angle, dihedral_angle_gradient, HingeAngle, Vec12};
use crate::shell::energy::membrane::membrane_gradient_hessian;
use crate::shell::energy::membrane::membrane_strain;
use crate::shell::energy::penalty::penalty_from_distance;
use crate::shell::energy::regularizer::{QuadraticDensity, Regularizer};
use crate::shell::energy::shape_operator::curvature_point;
use crate::shell::limits::material_limits::MaterialLimits;
use crate::shell::limits::queries::LimitQueries;
use crate::shell::limits::units::penalty_stiffness_si;
use crate::shell::linalg::hessian_sink::HessianSink;
use crate::shell::mesh::rest_state::{triangle_rest_states, TriangleRest};
use crate::shell::mesh::sheet::SheetMesh;
use crate::shell::mesh::topology::SheetTopology;
use crate::shell::ShellError;
use nalgebra::{SMatrix, Vector3};

/// Material parameters of the macro-scale model. Defaults are the paper's (§3.4, §4.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellMaterial {
    /// Regularizer Young's modulus (Pa); paper: 1250.
    pub young: f64,
    /// Regularizer Poisson's ratio; paper: 0.4.
    pub poisson: f64,
    /// Mass density (kg/m³); paper: 250.
    pub density: f64,
    /// Sheet thickness (m).
    pub thickness: f64,
    /// Limit penalty stiffness k in N/mm (see `shell::limits::units`); paper: 1e7.
    pub penalty_stiffness: f64,
    /// Angle of the material frame's x axis from the sheet's x axis (rad, CCW about +z).
    pub frame_angle: f64,
}

impl Default for ShellMaterial {
    fn default() -> Self {
        Self { young: 1250.0, poisson: 0.4, density: 250.0, thickness: 0.002, penalty_stiffness: 1e7, frame_angle: 0.0 }
    }
}

/// Strain and curvature points of every triangle with their limit distances.
#[derive(Clone, Debug)]
pub struct TriangleStates {
    /// Green strain `(Exx, Eyy, Exy)` per triangle (material frame).
    pub strain: Vec<Vector3<f64>>,
    /// Curvature `(κxx, κyy, κxy)` per triangle (1/m, material frame).
    pub curvature: Vec<Vector3<f64>>,
    /// Normalized signed distance d̂ of each strain point to the stretch boundary's
    /// mesh (the paper's metric, also when the penalty measures a spline of it).
    pub stretch_distance: Vec<f64>,
    /// Normalized signed distance d̂ of each curvature point to the bending boundary's mesh.
    pub bend_distance: Vec<f64>,
}

/// Which of a triangle's two limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// The Green strain against the stretch boundary.
    Stretch,
    /// The curvature point against the bending boundary.
    Bend,
}

/// A triangle's depth outside one limit, linearized in the node positions.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitDepth {
    /// The normalized signed distance d̂ (positive outside).
    pub depth: f64,
    /// `∂d̂/∂x` per node the depth depends on (1/m).
    pub nodes: Vec<(usize, Vector3<f64>)>,
    /// `Ā k` (J): the penalty term is `Ā k d̂³` for d̂ > 0.
    pub weight: f64,
}

/// A sheet with its material: everything needed to evaluate the internal energy.
#[derive(Clone, Debug)]
pub struct ShellModel {
    /// The rest sheet.
    pub sheet: SheetMesh,
    /// The sheet's hinges.
    pub topology: SheetTopology,
    /// Per-triangle rest data in the material frame.
    pub rest: Vec<TriangleRest>,
    /// The material parameters.
    pub material: ShellMaterial,
    /// The strain-space limits.
    pub limits: MaterialLimits,
    /// Lumped nodal masses (kg): a third of each adjacent triangle's mass.
    pub masses: Vec<f64>,
    membrane: QuadraticDensity,
    bending: QuadraticDensity,
    /// Penalty stiffness in use (J/m²): the material's, times the continuation scale.
    penalty: f64,
    /// Each triangle's bending stencil (fixed by the topology).
    stencils: Vec<Stencil>,
}

/// Nodes of a triangle's bending stencil (its corners, then the opposite corners
/// of its hinges) and, per edge, where the hinge's four nodes sit in it.
#[derive(Clone, Copy, Debug)]
struct Stencil {
    nodes: [usize; 6],
    len: usize,
    slots: [Option<(usize, [usize; 4])>; 3],
}

/// Jθ: the 3 × (3·stencil) Jacobian of a triangle's edge angles over its
/// stencil's nodes, from each edge's hinge-angle gradient (`None` on the rim).
fn edge_angle_jacobian(stencil: &Stencil, hinge_gradients: [Option<&Vec12>; 3]) -> SMatrix<f64, 3, 18> {
    let mut jacobian = SMatrix::<f64, 3, 18>::zeros();
    for (i, (slot, gradient)) in stencil.slots.iter().zip(hinge_gradients).enumerate() {
        if let (Some((_, map)), Some(gradient)) = (slot, gradient) {
            for (k, &s) in map.iter().enumerate() {
                for c in 0..3 {
                    jacobian[(i, 3 * s + c)] = gradient[3 * k + c];
                }
            }
        }
    }
    jacobian
}

/// The bending stencil of triangle `t`.
fn stencil(sheet: &SheetMesh, topology: &SheetTopology, t: usize) -> Stencil {
    let tri = sheet.triangles[t];
    let mut nodes = [tri[0], tri[1], tri[2], 0, 0, 0];
    let mut len = 3;
    let mut slots = [None; 3];
    for (i, slot) in slots.iter_mut().enumerate() {
        if let Some(h) = topology.triangle_hinges[t][i] {
            let hinge = topology.hinges[h].nodes;
            let mut map = [0; 4];
            for (k, node) in hinge.iter().enumerate() {
                map[k] = match nodes[..len].iter().position(|n| n == node) {
                    Some(p) => p,
                    None => {
                        nodes[len] = *node;
                        len += 1;
                        len - 1
                    }
                };
            }
            *slot = Some((h, map));
        }
    }
    Stencil { nodes, len, slots }
}

impl ShellModel {
    /// Builds the model; errors name invalid parameters or meshes.
    pub fn new(sheet: SheetMesh, material: ShellMaterial, limits: MaterialLimits) -> Result<Self, ShellError> {
        let positive = |v: f64, name: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ShellError::Input(format!("{name} must be positive and finite, got {v}")))
            }
        };
        positive(material.young, "young")?;
        positive(material.density, "density")?;
        positive(material.thickness, "thickness")?;
        positive(material.penalty_stiffness, "penalty_stiffness")?;
        if !(material.poisson > -1.0 && material.poisson < 0.5) {
            return Err(ShellError::Input(format!("poisson must lie in (-1, 0.5), got {}", material.poisson)));
        }
        if !material.frame_angle.is_finite() {
            return Err(ShellError::Input("frame_angle must be finite".into()));
        }
        let topology = SheetTopology::new(sheet.nodes.len(), &sheet.triangles)?;
        let rest = triangle_rest_states(&sheet, material.frame_angle);
        let mut masses = vec![0.0; sheet.nodes.len()];
        for (t, r) in sheet.triangles.iter().zip(&rest) {
            for &v in t {
                masses[v] += material.density * material.thickness * r.area / 3.0;
            }
        }
        let regularizer =
            Regularizer { young: material.young, poisson: material.poisson, thickness: material.thickness };
        let stencils = (0..sheet.triangles.len()).map(|t| stencil(&sheet, &topology, t)).collect();
        Ok(Self {
            membrane: regularizer.membrane(),
            bending: regularizer.bending(),
            penalty: penalty_stiffness_si(material.penalty_stiffness),
            sheet,
            topology,
            rest,
            material,
            limits,
            masses,
            stencils,
        })
    }

    /// Sets the penalty stiffness to `scale` times the material's (continuation).
    pub fn set_penalty_scale(&mut self, scale: f64) {
        self.penalty = scale * penalty_stiffness_si(self.material.penalty_stiffness);
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.sheet.nodes.len()
    }

    /// Node sets whose coordinates the Hessian couples (one per triangle: its
    /// bending stencil, which contains its membrane and hinge couplings).
    pub fn coupled_node_sets(&self) -> Vec<Vec<usize>> {
        (0..self.sheet.triangles.len())
            .map(|t| {
                let s = &self.stencils[t];
                s.nodes[..s.len].to_vec()
            })
            .collect()
    }

    /// Internal energy (J) at world positions `x` (m); `+∞` if a hinge degenerates.
    pub fn energy(&self, x: &[Vector3<f64>]) -> f64 {
        self.energy_impl(x, None)
    }

    /// [`Self::energy`], recording every triangle's limit queries in `record`
    /// for a later [`Self::energy_gradient_reusing`] at the same `x`.
    pub fn energy_recording(&self, x: &[Vector3<f64>], record: &mut LimitQueries) -> f64 {
        self.energy_impl(x, Some(record))
    }

    fn energy_impl(&self, x: &[Vector3<f64>], mut record: Option<&mut LimitQueries>) -> f64 {
        let angles: Vec<f64> = self.topology.hinges.iter().map(|h| dihedral_angle(&h.nodes.map(|i| x[i]))).collect();
        if let Some(record) = record.as_deref_mut() {
            record.start(x);
        }
        let (stretch, bend) = (&self.limits.stretch, &self.limits.bend);
        let mut energy = 0.0;
        for (t, tri) in self.sheet.triangles.iter().enumerate() {
            let rest = &self.rest[t];
            let strain = membrane_strain(&tri.map(|i| x[i]), rest).strain;
            let signed = stretch.signed_distance_bound(&strain);
            let pen = penalty_from_distance(&signed, stretch.diagonal(), self.penalty);
            energy += rest.area * (self.membrane.evaluate(&strain).0 + pen.value);
            let theta = Vector3::from_fn(|i, _| self.topology.triangle_hinges[t][i].map_or(0.0, |h| angles[h]));
            let kappa = curvature_point(rest, &theta);
            let signed_bend = bend.signed_distance_bound(&kappa);
            let pen = penalty_from_distance(&signed_bend, bend.diagonal(), self.penalty);
            energy += rest.area * (self.bending.evaluate(&kappa).0 + pen.value);
            if let Some(record) = record.as_deref_mut() {
                record.stretch.push(signed);
                record.bend.push(signed_bend);
            }
        }
        if energy.is_finite() {
            energy
        } else {
            f64::INFINITY
        }
    }

    /// Internal energy (J), its gradient (N, per node) and, if `hessian` is given,
    /// its PSD-safe Hessian (N/m) delivered block by block.
    ///
    /// PSD safety: strain-space Hessians are PSD (quadratic regularizers and the
    /// Gauss–Newton penalty); the membrane's geometric stiffness uses the
    /// clamped stress; bending is Gauss–Newton in the hinge angles,
    /// `Jθᵀ (Wᵀ ∇²ψ W) Jθ`, dropping `Σ_e (∂E/∂θ_e) ∇²θ_e`, whose size relative
    /// to the kept term is of the order of the hinge angles (regularizer) or of
    /// d̂·D·h (penalty), both small. Fails if a hinge has degenerated.
    pub fn energy_gradient<'s>(
        &self,
        x: &[Vector3<f64>],
        hessian: Option<&mut (dyn HessianSink + 's)>,
    ) -> Result<(f64, Vec<Vector3<f64>>), ShellError> {
        self.energy_gradient_reusing(x, None, hessian)
    }

    /// [`Self::energy_gradient`], taking the triangles' limit queries from
    /// `known` when it holds those of exactly `x` (recorded by
    /// [`Self::energy_recording`]) instead of querying the boundaries: same
    /// result, bit for bit.
    pub fn energy_gradient_reusing<'s>(
        &self,
        x: &[Vector3<f64>],
        known: Option<&LimitQueries>,
        mut hessian: Option<&mut (dyn HessianSink + 's)>,
    ) -> Result<(f64, Vec<Vector3<f64>>), ShellError> {
        let known = known.filter(|k| k.holds(x, self.sheet.triangles.len()));
        let (stretch, bend) = (&self.limits.stretch, &self.limits.bend);
        let hinges: Vec<HingeAngle> = self
            .topology
            .hinges
            .iter()
            .enumerate()
            .map(|(k, h)| {
                dihedral_angle_gradient(&h.nodes.map(|i| x[i]))
                    .ok_or_else(|| ShellError::Numerical(format!("hinge {k} has degenerated (collapsed triangle)")))
            })
            .collect::<Result<_, _>>()?;
        let mut gradient = vec![Vector3::zeros(); x.len()];
        let mut energy = 0.0;
        for (t, tri) in self.sheet.triangles.iter().enumerate() {
            let rest = &self.rest[t];
            // Membrane: Ā(ψ_m + k d̂³) on the Green strain.
            let strain = membrane_strain(&tri.map(|i| x[i]), rest);
            let signed = known.map_or_else(|| stretch.signed_distance_bound(&strain.strain), |k| k.stretch[t]);
            let pen = penalty_from_distance(&signed, stretch.diagonal(), self.penalty);
            let (psi, dpsi) = self.membrane.evaluate(&strain.strain);
            energy += rest.area * (psi + pen.value);
            let (g, h) = membrane_gradient_hessian(
                &strain,
                rest,
                &(dpsi + pen.gradient),
                &(self.membrane.stiffness + pen.hessian),
            );
            for (a, &na) in tri.iter().enumerate() {
                gradient[na] += g.fixed_rows::<3>(3 * a);
            }
            if let Some(sink) = hessian.as_deref_mut() {
                // The lower block triangle by node index ([`HessianSink`]).
                for (a, &na) in tri.iter().enumerate() {
                    for (b, &nb) in tri.iter().enumerate().filter(|&(_, &nb)| nb <= na) {
                        sink.add_block(na, nb, &h.fixed_view::<3, 3>(3 * a, 3 * b).into_owned());
                    }
                }
            }
            // Bending: Ā(ψ_b + k d̂³) on the curvature point κ = W θ.
            let stencil = &self.stencils[t];
            let theta = Vector3::from_fn(|i, _| stencil.slots[i].map_or(0.0, |(hinge, _)| hinges[hinge].theta));
            let kappa = curvature_point(rest, &theta);
            let signed = known.map_or_else(|| bend.signed_distance_bound(&kappa), |k| k.bend[t]);
            let pen = penalty_from_distance(&signed, bend.diagonal(), self.penalty);
            let (psi, dpsi) = self.bending.evaluate(&kappa);
            energy += rest.area * (psi + pen.value);
            let w = &rest.curvature_weights;
            let g_theta = w.transpose() * (dpsi + pen.gradient) * rest.area;
            let h_theta = w.transpose() * (self.bending.stiffness + pen.hessian) * w * rest.area;
            let jacobian =
                edge_angle_jacobian(stencil, stencil.slots.map(|slot| slot.map(|(h, _)| &hinges[h].gradient)));
            let g_local = jacobian.transpose() * g_theta;
            for (s, &node) in stencil.nodes[..stencil.len].iter().enumerate() {
                gradient[node] += g_local.fixed_rows::<3>(3 * s);
            }
            if let Some(sink) = hessian.as_deref_mut() {
                // Block (a, b) of Jθᵀ H Jθ is J_aᵀ (H J_b) with J_a the 3×3 columns
                // of node a; each pair a ≥ b of stencil slots is computed once and
                // delivered as the lower block by node index ([`HessianSink`]).
                let nodes = &stencil.nodes[..stencil.len];
                let column = |a: usize| jacobian.fixed_view::<3, 3>(0, 3 * a).into_owned();
                for (b, &nb) in nodes.iter().enumerate() {
                    let weighted = h_theta * column(b);
                    for (a, &na) in nodes.iter().enumerate().skip(b) {
                        let block = column(a).transpose() * weighted;
                        if na >= nb {
                            sink.add_block(na, nb, &block);
                        } else {
                            sink.add_block(nb, na, &block.transpose());
                        }
                    }
                }
            }
        }
        if !energy.is_finite() {
            return Err(ShellError::Numerical("the internal energy is not finite".into()));
        }
        Ok((energy, gradient))
    }

    /// Triangle `t`'s normalized signed distance d̂ to a limit, its gradient
    /// with respect to the positions of the nodes it depends on (the Jacobian
    /// of the strain or curvature point, Gauss–Newton in the hinge angles as
    /// in [`Self::energy_gradient`]), and the penalty's weight `Ā k` (the term is
    /// `Ā k d̂³` outside). `None` if a hinge has degenerated.
    pub fn limit_depth(&self, x: &[Vector3<f64>], t: usize, limit: Limit) -> Option<LimitDepth> {
        let rest = &self.rest[t];
        let weight = rest.area * self.penalty;
        match limit {
            Limit::Stretch => {
                let tri = self.sheet.triangles[t];
                let strain = membrane_strain(&tri.map(|i| x[i]), rest);
                let boundary = &self.limits.stretch;
                let signed = boundary.signed_distance(&strain.strain);
                let g = strain.jacobian.transpose() * (signed.gradient / boundary.diagonal());
                let nodes = (0..3).map(|a| (tri[a], Vector3::new(g[3 * a], g[3 * a + 1], g[3 * a + 2]))).collect();
                Some(LimitDepth { depth: signed.distance / boundary.diagonal(), nodes, weight })
            }
            Limit::Bend => {
                let stencil = &self.stencils[t];
                let mut angles = [None, None, None];
                for (angle, slot) in angles.iter_mut().zip(&stencil.slots) {
                    if let Some((hinge, _)) = slot {
                        *angle = Some(dihedral_angle_gradient(&self.topology.hinges[*hinge].nodes.map(|n| x[n]))?);
                    }
                }
                let theta = Vector3::from_fn(|i, _| angles[i].as_ref().map_or(0.0, |a| a.theta));
                let boundary = &self.limits.bend;
                let signed = boundary.signed_distance(&curvature_point(rest, &theta));
                let g_theta = rest.curvature_weights.transpose() * (signed.gradient / boundary.diagonal());
                let jacobian = edge_angle_jacobian(stencil, angles.each_ref().map(|a| a.as_ref().map(|a| &a.gradient)));
                let g = jacobian.transpose() * g_theta;
                let nodes = stencil.nodes[..stencil.len]
                    .iter()
                    .enumerate()
                    .map(|(s, &n)| (n, g.fixed_rows::<3>(3 * s).into_owned()))
                    .collect();
                Some(LimitDepth { depth: signed.distance / boundary.diagonal(), nodes, weight })
            }
        }
    }

    /// Strain and curvature points of every triangle and their normalized
    /// distances to the limits.
    pub fn triangle_states(&self, x: &[Vector3<f64>]) -> TriangleStates {
        let angles: Vec<f64> = self.topology.hinges.iter().map(|h| dihedral_angle(&h.nodes.map(|i| x[i]))).collect();
        let mut states = TriangleStates {
            strain: Vec::with_capacity(self.rest.len()),
            curvature: Vec::with_capacity(self.rest.len()),
            stretch_distance: Vec::with_capacity(self.rest.len()),
            bend_distance: Vec::with_capacity(self.rest.len()),
        };
        for (t, tri) in self.sheet.triangles.iter().enumerate() {
            let strain = membrane_strain(&tri.map(|i| x[i]), &self.rest[t]).strain;
            let theta = Vector3::from_fn(|i, _| self.topology.triangle_hinges[t][i].map_or(0.0, |h| angles[h]));
            let kappa = curvature_point(&self.rest[t], &theta);
            states
                .stretch_distance
                .push(self.limits.stretch.mesh_signed_distance(&strain).distance / self.limits.stretch.diagonal());
            states
                .bend_distance
                .push(self.limits.bend.mesh_signed_distance(&kappa).distance / self.limits.bend.diagonal());
            states.strain.push(strain);
            states.curvature.push(kappa);
        }
        states
    }
}
