//! Probe jobs as plain, serializable values.

use serde::{Deserialize, Serialize};

/// Which strain space a probe samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Space {
    /// In-plane Green strain (periodic cell).
    Stretch,
    /// Curvature (paraboloid patch).
    Bend,
}

/// Toward larger (stretch, positive curvature) or smaller values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sign {
    /// Toward larger values.
    Positive,
    /// Toward smaller values.
    Negative,
}

impl Sign {
    /// +1 for [`Sign::Positive`], −1 for [`Sign::Negative`].
    pub fn factor(self) -> f64 {
        match self {
            Sign::Positive => 1.0,
            Sign::Negative => -1.0,
        }
    }
}

/// What a probe extremizes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ProbeKind {
    /// The principal value toward `direction`, the orthogonal one free.
    Uniaxial {
        /// Which way the principal value is driven.
        direction: Sign,
    },
    /// The principal value held at `level` (principal strain λp − 1, or κp in 1/mm), the
    /// orthogonal one toward `direction`.
    Level {
        /// Zero-based index of the level: level `i` lies at fraction (i + 1) / (levels + 1) from the
        /// negative to the positive uniaxial limit.
        level_index: usize,
        /// The held principal value.
        level: f64,
        /// Which way the orthogonal value is driven.
        direction: Sign,
    },
    /// Bending only: the uniaxial curvature limit toward `direction` on the periodic cylinder
    /// ([`crate::scenarios::periodic_cylinder`]), the size-independent reference reported
    /// beside the patch's limits (not a point of the patch-measured boundary).
    Periodic {
        /// Which way the curvature is driven.
        direction: Sign,
    },
}

/// One probe job: `(space, θ, kind)` of a material; it can be serialized, run anywhere,
/// and retried.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    /// The strain space probed.
    pub space: Space,
    /// Zero-based index of the direction θ in the plan.
    pub direction_index: usize,
    /// Principal direction in the material frame (radians, in [0, π)).
    pub theta: f64,
    #[serde(flatten)]
    /// What the probe extremizes.
    pub kind: ProbeKind,
}

impl Probe {
    /// A stable, human-readable key, unique within one plan.
    pub fn key(&self) -> String {
        let space = match self.space {
            Space::Stretch => "stretch",
            Space::Bend => "bend",
        };
        let sign = |s: Sign| if s == Sign::Positive { "pos" } else { "neg" };
        match self.kind {
            ProbeKind::Uniaxial { direction } => {
                format!("{space}/d{}/uniaxial-{}", self.direction_index, sign(direction))
            }
            ProbeKind::Level { level_index, direction, .. } => {
                format!("{space}/d{}/level{level_index}-{}", self.direction_index, sign(direction))
            }
            ProbeKind::Periodic { direction } => {
                format!("{space}/d{}/periodic-{}", self.direction_index, sign(direction))
            }
        }
    }
}

/// Sampling resolution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// Number of directions θ in [0, π).
    #[serde(default = "default_directions")]
    pub directions: usize,
    /// Number of principal levels strictly between the uniaxial limits.
    #[serde(default = "default_levels")]
    pub levels: usize,
    /// Which spaces to sample.
    #[serde(default = "default_spaces")]
    pub spaces: Vec<Space>,
}

fn default_directions() -> usize {
    12
}
fn default_levels() -> usize {
    3
}
fn default_spaces() -> Vec<Space> {
    vec![Space::Stretch, Space::Bend]
}

impl Default for Sampling {
    fn default() -> Self {
        Self { directions: default_directions(), levels: default_levels(), spaces: default_spaces() }
    }
}

/// Largest accepted resolution: 180 directions × 20 levels is ~15,000 probes per space.
pub const MAX_DIRECTIONS: usize = 180;
pub const MAX_LEVELS: usize = 20;

impl Sampling {
    /// Every problem with this resolution, as `(field, message)`.
    pub fn problems(&self) -> Vec<(String, String)> {
        let mut problems = Vec::new();
        if self.directions < 3 || self.directions > MAX_DIRECTIONS {
            problems.push((
                "directions".into(),
                format!("must be between 3 and {MAX_DIRECTIONS}, got {}", self.directions),
            ));
        }
        if self.levels > MAX_LEVELS {
            problems.push(("levels".into(), format!("must be at most {MAX_LEVELS}, got {}", self.levels)));
        }
        if self.spaces.is_empty() {
            problems.push(("spaces".into(), "must name at least one of \"stretch\", \"bend\"".into()));
        }
        problems
    }

    /// θ of direction `i`.
    pub fn theta(&self, i: usize) -> f64 {
        std::f64::consts::PI * i as f64 / self.directions as f64
    }
}

/// Stage 0: the uniaxial probes of every sampled space and direction, and for bending also
/// the periodic-cylinder probes of each direction.
pub fn uniaxial_probes(sampling: &Sampling) -> Vec<Probe> {
    let mut probes = Vec::new();
    for &space in &sampling.spaces {
        for direction_index in 0..sampling.directions {
            let theta = sampling.theta(direction_index);
            for direction in [Sign::Positive, Sign::Negative] {
                probes.push(Probe { space, direction_index, theta, kind: ProbeKind::Uniaxial { direction } });
                if space == Space::Bend {
                    probes.push(Probe { space, direction_index, theta, kind: ProbeKind::Periodic { direction } });
                }
            }
        }
    }
    probes
}

/// Stage 1: level probes, from the principal values the uniaxial probes reached
/// (`(probe, principal value)`; probes that failed are simply absent, and a direction
/// missing either limit gets no levels).
pub fn level_probes(sampling: &Sampling, uniaxial: &[(Probe, f64)]) -> Vec<Probe> {
    let mut probes = Vec::new();
    for &space in &sampling.spaces {
        for direction_index in 0..sampling.directions {
            let limit = |sign: Sign| {
                uniaxial.iter().find_map(|(p, value)| {
                    (p.space == space
                        && p.direction_index == direction_index
                        && p.kind == ProbeKind::Uniaxial { direction: sign })
                    .then_some(*value)
                })
            };
            let (Some(high), Some(low)) = (limit(Sign::Positive), limit(Sign::Negative)) else { continue };
            for level_index in 0..sampling.levels {
                let fraction = (level_index + 1) as f64 / (sampling.levels + 1) as f64;
                let level = low + fraction * (high - low);
                for direction in [Sign::Positive, Sign::Negative] {
                    probes.push(Probe {
                        space,
                        direction_index,
                        theta: sampling.theta(direction_index),
                        kind: ProbeKind::Level { level_index, level, direction },
                    });
                }
            }
        }
    }
    probes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_counts_and_levels_lie_strictly_between_the_limits() {
        let both = Sampling { directions: 4, levels: 3, spaces: vec![Space::Stretch, Space::Bend] };
        let periodic = uniaxial_probes(&both).iter().filter(|p| matches!(p.kind, ProbeKind::Periodic { .. })).count();
        assert_eq!((uniaxial_probes(&both).len(), periodic), (8 + 16, 8), "bending adds periodic probes");
        let sampling = Sampling { directions: 4, levels: 3, spaces: vec![Space::Stretch] };
        let stage0 = uniaxial_probes(&sampling);
        assert_eq!(stage0.len(), 8);
        let reached: Vec<(Probe, f64)> = stage0
            .iter()
            .map(|p| (*p, if p.kind == (ProbeKind::Uniaxial { direction: Sign::Positive }) { 0.2 } else { -0.1 }))
            .collect();
        let stage1 = level_probes(&sampling, &reached[1..]); // direction 0 lost its stretch limit
        assert_eq!(stage1.len(), 3 * 3 * 2);
        for p in &stage1 {
            let ProbeKind::Level { level, .. } = p.kind else { panic!("not a level probe") };
            assert!(level > -0.1 && level < 0.2 && p.direction_index != 0);
        }
        let keys: std::collections::HashSet<_> = stage0.iter().chain(&stage1).map(Probe::key).collect();
        assert_eq!(keys.len(), stage0.len() + stage1.len());
    }

    #[test]
    fn probes_round_trip_through_json() {
        let p = Probe {
            space: Space::Bend,
            direction_index: 2,
            theta: 0.5,
            kind: ProbeKind::Level { level_index: 1, level: -0.02, direction: Sign::Negative },
        };
        let text = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<Probe>(&text).unwrap(), p);
    }

    #[test]
    fn bad_resolutions_are_named() {
        let s = Sampling { directions: 1, levels: 99, spaces: vec![] };
        let fields: Vec<_> = s.problems().into_iter().map(|(f, _)| f).collect();
        assert_eq!(fields, ["directions", "levels", "spaces"]);
    }
}
