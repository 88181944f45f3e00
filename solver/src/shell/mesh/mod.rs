//! The sheet as a mesh: its rest shape ([`sheet`]), edge adjacency ([`topology`]) and the
//! per-triangle rest quantities in the material frame ([`rest_state`]).

pub mod rest_state;
pub mod sheet;
pub mod topology;
