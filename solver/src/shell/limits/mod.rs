//! The strain-space limits a sheet is held inside: a material's two boundaries
//! ([`material_limits`]), each a boundary mesh queried for signed distance
//! ([`strain_boundary`], accelerated by [`distance_grid`] and [`candidate_grid`], or replaced by
//! the C² spline of [`smooth_distance`]), the queries of one configuration kept for reuse
//! ([`queries`]), the unit conversion from native-scale boundaries ([`units`]) and simple
//! boundary shapes ([`boundary_shapes`]).

pub mod boundary_shapes;
pub mod candidate_grid;
pub mod distance_grid;
pub mod material_limits;
pub mod queries;
pub mod smooth_distance;
pub mod strain_boundary;
pub mod units;
