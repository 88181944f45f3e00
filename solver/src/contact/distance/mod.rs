//! Squared distances between contact primitives, with gradients and Hessians.
//!
//! Families side by side, each with value, gradient and Hessian: point–point,
//! point–line, point–plane and line–line (the smooth pieces), and point–edge,
//! point–triangle and edge–edge, whose closest feature (the distance *type*) is
//! chosen once and passed down (IPC Toolkit convention). All distances are
//! *squared* (mm²); gradients are in mm, Hessians dimensionless.

mod edge_edge;
mod line_line;
mod normal_projection;
mod point_edge;
mod point_line;
mod point_plane;
mod point_point;
mod point_triangle;

pub use edge_edge::{
    edge_edge_distance, edge_edge_distance_gradient, edge_edge_distance_hessian, edge_edge_distance_type,
    EdgeEdgeDistanceType,
};
pub use line_line::{line_line_distance, line_line_distance_gradient, line_line_distance_hessian};
pub use point_edge::{point_edge_distance, point_edge_distance_type, PointEdgeDistanceType};
pub use point_line::{point_line_distance, point_line_distance_gradient, point_line_distance_hessian};
pub use point_plane::{point_plane_distance, point_plane_distance_gradient, point_plane_distance_hessian};
pub use point_point::{point_point_distance, point_point_distance_gradient, point_point_distance_hessian};
pub use point_triangle::{
    point_triangle_distance, point_triangle_distance_gradient, point_triangle_distance_hessian,
    point_triangle_distance_type, PointTriangleDistanceType,
};
