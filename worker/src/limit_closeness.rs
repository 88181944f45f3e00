//! How close each triangle of a simulated sheet is to the material's limits, for the
//! simulation page's colouring.
//!
//! A triangle's closeness to a boundary is `1 − d / d_rest`, where `d` is the normalized
//! signed distance of its strain (or curvature) point to the boundary mesh (the paper's
//! violation metric, §4.3, negative inside) and `d_rest` that of its rest state: 0 at rest,
//! 1 on the boundary, above 1 outside, below 0 deeper inside than the rest state (the origin is
//! not the boundary's centre).

use nalgebra::Vector3;
use serde::Serialize;
use solver::shell::{PreparedScenario, ShellMaterial, ShellModel};

/// Per-triangle closeness to both limits (`None` where the rest state is not strictly inside,
/// so the ratio means nothing).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitCloseness {
    pub stretch: Vec<Option<f64>>,
    pub bend: Vec<Option<f64>>,
}

/// The closeness of every triangle of `prepared`'s sheet at `positions` (m). Strains and
/// curvatures are invariant under rigid motions, so world-frame positions do.
pub fn limit_closeness(prepared: &PreparedScenario, positions: &[Vector3<f64>]) -> Result<LimitCloseness, String> {
    // Only the material frame enters the triangles' strain and curvature points; the
    // remaining parameters (stiffness, density) do not change them.
    let material =
        ShellMaterial { frame_angle: prepared.scenario.frame_angle_deg.to_radians(), ..ShellMaterial::default() };
    let model =
        ShellModel::new(prepared.sheet.clone(), material, prepared.limits.clone()).map_err(|e| e.to_string())?;
    let rest = model.triangle_states(&model.sheet.nodes);
    let now = model.triangle_states(positions);
    let ratio = |d: &[f64], d_rest: &[f64]| -> Vec<Option<f64>> {
        d.iter().zip(d_rest).map(|(&d, &r)| (r < 0.0 && d.is_finite()).then(|| 1.0 - d / r)).collect()
    };
    Ok(LimitCloseness {
        stretch: ratio(&now.stretch_distance, &rest.stretch_distance),
        bend: ratio(&now.bend_distance, &rest.bend_distance),
    })
}
